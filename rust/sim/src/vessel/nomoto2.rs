//! Second-order Nomoto model with constant surge speed:
//! `T₁ T₂ r̈ + (T₁ + T₂) ṙ + r = K (δ + T₃ δ̇)` (K. Nomoto, K. Taguchi, K. Honda and S. Hirano,
//! *On the steering qualities of ships*, International Shipbuilding Progress 4, 1957; Fossen
//! 2021, §7.2).
//!
//! Its parameters are the Otter's, identified as Nomoto did: the sway–yaw equations linearised
//! about straight running (here the Otter's closed yaw-rate loop, its shafts taken as instant),
//! with the sway eliminated, are exactly this model ([`Nomoto2::identified`]). For the Otter the
//! two time constants are a complex pair (a damping ratio of 0.82), so the model keeps their
//! product and sum, `T₁ T₂` and `T₁ + T₂`, which are real.
//!
//! It is stepped in closed form: in the state `x = (x₁, x₂)` of `x₁' = x₂`,
//! `T₁ T₂ x₂' = δ − x₁ − (T₁ + T₂) x₂` with `r = K (x₁ + T₃ x₂)`, the demand held over a step
//! moves the rest point to `(δ, 0)`, the deviation from it goes as `e^(A t)` and its integral
//! (the heading) as `A⁻¹ (e^(A t) − I)`, both exact for the 2 × 2 matrix `A` (nalgebra's
//! `Matrix2`); the position is taken from the headings and yaw rates at the segment's two ends,
//! as for the first-order model.

use super::nomoto::hermite;
use super::otter::Otter;
use super::{Bearing, ControlInput, VesselModel, VesselState, default_max_yaw_rate};
use crate::geom::Vec2;
use nalgebra::{Matrix2, Vector2};

/// Second-order Nomoto parameters and the model's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nomoto2 {
    /// Gain `K` (dimensionless).
    pub gain: f64,
    /// `T₁ T₂`, s², and `T₁ + T₂`, s.
    pub t1_t2: f64,
    pub t1_plus_t2: f64,
    /// The zero's time constant `T₃`, s.
    pub t3: f64,
    /// Yaw-rate limit of the autopilot's demand, rad/s.
    pub max_yaw_rate: f64,
    /// The state `(x₁, x₂)`, whose `K (x₁ + T₃ x₂)` is the yaw rate.
    pub x: [f64; 2],
}

/// The ASV's speed the default model is identified at, m/s.
pub const IDENTIFIED_AT: f64 = 2.5;

/// The default model, identified once.
static IDENTIFIED: std::sync::LazyLock<Nomoto2> =
    std::sync::LazyLock::new(|| Nomoto2::identified(&Otter::default(), IDENTIFIED_AT));

impl Default for Nomoto2 {
    fn default() -> Self {
        *IDENTIFIED
    }
}

/// `e^(A t)` and `∫₀ᵗ e^(A s) ds` of a 2 × 2 matrix, from `(A − σ I)² = (σ² − det A) I`:
/// `e^(At) = c I + s (A − σ I)` with, for real eigenvalues `σ ± w`, `c` and `s` formed from
/// `e^((σ ± w) t)` directly (so that no `cosh` overflows where the product does not), and
/// `e^(σt) (cos, sin(w t)/w)` for a complex pair.
fn exponential(a: &Matrix2<f64>, t: f64) -> (Matrix2<f64>, Matrix2<f64>) {
    let sigma = 0.5 * a.trace();
    let d = sigma * sigma - a.determinant();
    let n = a - Matrix2::identity() * sigma;
    let (c, s) = if d > 1e-12 {
        let w = d.sqrt();
        let (fast, slow) = (((sigma - w) * t).exp(), ((sigma + w) * t).exp());
        (0.5 * (slow + fast), 0.5 * (slow - fast) / w)
    } else if d < -1e-12 {
        let (w, e) = ((-d).sqrt(), (sigma * t).exp());
        (e * (w * t).cos(), e * (w * t).sin() / w)
    } else {
        let e = (sigma * t).exp();
        (e, e * t)
    };
    let exp = Matrix2::identity() * c + n * s;
    // A is invertible for a stable model (det A = 1 / (T₁ T₂) > 0).
    let integral = a.try_inverse().unwrap_or_else(Matrix2::zeros) * (exp - Matrix2::identity());
    (exp, integral)
}

impl Nomoto2 {
    /// The model of `otter`'s yaw response at `speed`: its closed-loop sway and yaw
    /// accelerations, linearised about straight running by central differences,
    /// `ẋ = A x + b δ` with `x = (v, r)`, whose transfer function to `r`,
    /// `(b₂ s + a₂₁ b₁ − a₁₁ b₂) / (s² − tr A s + det A)`, is Nomoto's.
    pub fn identified(otter: &Otter, speed: f64) -> Nomoto2 {
        let accel = |v: f64, r: f64, delta: f64| {
            let s = VesselState {
                u: speed,
                v,
                r,
                ..VesselState::default()
            };
            let input = ControlInput { delta, surge: speed };
            let [_, dv, dr] = otter.accelerations_at(&s, otter.commands(&s, &input));
            (dv, dr)
        };
        let h = 1e-6;
        let diff = |f: &dyn Fn(f64) -> (f64, f64)| {
            let (p, m) = (f(h), f(-h));
            ((p.0 - m.0) / (2.0 * h), (p.1 - m.1) / (2.0 * h))
        };
        let (a11, a21) = diff(&|x| accel(x, 0.0, 0.0));
        let (a12, a22) = diff(&|x| accel(0.0, x, 0.0));
        let (b1, b2) = diff(&|x| accel(0.0, 0.0, x));
        let (trace, det) = (a11 + a22, a11 * a22 - a12 * a21);
        let n0 = a21 * b1 - a11 * b2;
        Nomoto2 {
            gain: n0 / det,
            t1_t2: 1.0 / det,
            t1_plus_t2: -trace / det,
            t3: b2 / n0,
            max_yaw_rate: default_max_yaw_rate(),
            x: [0.0; 2],
        }
    }

    /// The natural frequency `1/√(T₁ T₂)`, rad/s, and damping ratio `(T₁ + T₂) / (2 √(T₁ T₂))`.
    pub fn frequency_and_damping(&self) -> (f64, f64) {
        let root = self.t1_t2.sqrt();
        (1.0 / root, self.t1_plus_t2 / (2.0 * root))
    }

    /// The state matrix `A` of `x`.
    fn matrix(&self) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, -1.0 / self.t1_t2, -self.t1_plus_t2 / self.t1_t2)
    }

    /// The yaw rate of state `x`, rad/s.
    fn rate(&self, x: Vector2<f64>) -> f64 {
        self.gain * (x.x + self.t3 * x.y)
    }

    /// One autopilot segment of `dt` seconds under the yaw-rate demand `delta`, held over it,
    /// in water moving at `current` (see [`super::Nomoto::advance`], whose position rule this
    /// is).
    pub fn advance(
        &mut self,
        state: &VesselState,
        bearing: Bearing,
        delta: f64,
        current: Vec2,
        dt: f64,
    ) -> (VesselState, Bearing) {
        let a = self.matrix();
        let rest = Vector2::new(delta, 0.0);
        let e0 = Vector2::new(self.x[0], self.x[1]) - rest;
        // The heading gained after t: K (δ t + (1, T₃) · ∫ e).
        let turned = |t: f64, integral: Matrix2<f64>| {
            let e = integral * e0;
            self.gain * (delta * t + e.x + self.t3 * e.y)
        };
        let (exp, integral) = exponential(&a, dt);
        let end = bearing.turned(turned(dt, integral));
        let x = rest + exp * e0;
        self.x = [x.x, x.y];
        (hermite(state, bearing, end, current, dt, self.rate(x)), end)
    }
}

impl VesselModel for Nomoto2 {
    fn accelerations(&self, _state: &VesselState, input: &ControlInput) -> [f64; 3] {
        let x = Vector2::new(self.x[0], self.x[1]);
        let dx = self.matrix() * x + Vector2::new(0.0, input.delta / self.t1_t2);
        [0.0, 0.0, self.gain * (dx.x + self.t3 * dx.y)]
    }

    fn max_yaw_rate(&self) -> f64 {
        self.max_yaw_rate / self.gain
    }
}
