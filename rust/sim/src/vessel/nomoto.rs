//! First-order Nomoto model with constant surge speed.
//!
//! `T ṙ + r = K δ`, `u` equal to the setpoint, no sway. With `K = 1` and `T = 1 s` (docs/design.md §2,
//! matching the Otter's yaw time constant `T_yaw = 1 s` in Fossen's Python Vehicle Simulator)
//! a constant demand `δ` gives the yaw-rate step response `r(t) = K δ (1 − e^(−t/T))`.
//!
//! [`Nomoto::advance`] integrates one autopilot segment with the demand held: the yaw in closed
//! form and the position from the exact heading and yaw rate at the segment's two ends, as
//! cheaply as the model allows.

use super::{Bearing, ControlInput, VesselModel, VesselState, default_max_yaw_rate};
use crate::geom::Vec2;

/// The state after a segment of `dt` s at constant surge and sway, in water moving at
/// `current`, whose headings at the start and the end are `start` and `end` and whose yaw
/// rate goes from the state's `r` to `r`: the position by the trapezoidal rule with its
/// end correction (Euler–Maclaurin to the first derivative), exact for integrands of degree
/// three like Simpson's rule, but from the two ends alone. With `f = u cos ψ − v sin ψ` and
/// `g = u sin ψ + v cos ψ`, `f' = −r g` and `g' = r f`, so
/// `∫ f ≈ dt (f₀ + f₁)/2 + dt² (r₁ g₁ − r₀ g₀)/12` and `∫ g ≈ dt (g₀ + g₁)/2 − dt² (r₁ f₁ − r₀ f₀)/12`,
/// with the error `dt⁵/720` times the integrand's fourth derivative (about 2·10⁻⁸ m a 0.1 s
/// segment while the yaw rate swings across its range at 2.5 m/s).
#[inline]
pub(super) fn hermite(
    state: &VesselState,
    start: Bearing,
    end: Bearing,
    current: Vec2,
    dt: f64,
    r: f64,
) -> VesselState {
    let (u, v) = (state.u, state.v);
    let (f0, g0) = (u * start.cos() - v * start.sin(), u * start.sin() + v * start.cos());
    let (f1, g1) = (u * end.cos() - v * end.sin(), u * end.sin() + v * end.cos());
    let (half, w) = (0.5 * dt, dt * dt * (1.0 / 12.0));
    VesselState {
        x: state.x + (dt * current.x + (half * (f0 + f1) + w * (r * g1 - state.r * g0))),
        y: state.y + (dt * current.y + (half * (g0 + g1) - w * (r * f1 - state.r * f0))),
        psi: end.psi(),
        u,
        v,
        r,
    }
}

/// Nomoto parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nomoto {
    /// Gain `K` from yaw-rate demand to steady yaw rate (dimensionless).
    pub gain: f64,
    /// Time constant `T`, s.
    pub time_constant: f64,
    /// Yaw-rate limit, rad/s.
    pub max_yaw_rate: f64,
}

impl Default for Nomoto {
    fn default() -> Self {
        Nomoto {
            gain: 1.0,
            time_constant: 1.0,
            max_yaw_rate: default_max_yaw_rate(),
        }
    }
}

impl Nomoto {
    /// `e^(−dt/T) − 1`, the yaw's decay over a segment of `dt` seconds less one, which
    /// [`Nomoto::advance`] takes (a vessel keeps it for its segment length).
    pub fn decay(&self, dt: f64) -> f64 {
        (-dt / self.time_constant).exp_m1()
    }

    /// One segment of `dt` seconds under the yaw-rate demand `delta`, held over it, in water
    /// moving at `current`; `bearing` is `state`'s heading with its cosine and sine, and `m` is
    /// [`Nomoto::decay`] of `dt`. Returns the state and bearing after the segment.
    ///
    /// The yaw is the model's exact solution: with `a = K δ` and `E(t) = e^(−t/T)`,
    /// `r(t) = a + (r₀ − a) E(t)` and `ψ(t) = ψ₀ + a t + (r₀ − a) T (1 − E(t))`. Surge and sway
    /// are constant, so the position is the integral of `u cos ψ − v sin ψ + c` over the
    /// segment, taken from its two ends with the yaw rates there (the trapezoidal rule with its
    /// end correction, exact for integrands of degree three, error `dt⁵/720` times the fourth
    /// derivative). The end's cosine and sine are the start's turned by the heading change
    /// ([`Bearing::turned`]).
    pub fn advance(
        &self,
        state: &VesselState,
        bearing: Bearing,
        delta: f64,
        current: Vec2,
        dt: f64,
        m: f64,
    ) -> (VesselState, Bearing) {
        debug_assert_eq!(
            bearing.psi().to_bits(),
            state.psi.to_bits(),
            "the bearing is the state's"
        );
        let (a, t) = (self.gain * delta, self.time_constant);
        let d = state.r - a;
        // With m = E(dt) − 1, 1 − E(dt) = −m keeps its digits.
        let end = bearing.turned(a * dt - d * t * m);
        (hermite(state, bearing, end, current, dt, a + d * (1.0 + m)), end)
    }
}

impl VesselModel for Nomoto {
    fn accelerations(&self, state: &VesselState, input: &ControlInput) -> [f64; 3] {
        // Surge is held at the setpoint exactly: u̇ = 0 with u initialised to the setpoint.
        let _ = input.surge;
        [0.0, 0.0, (self.gain * input.delta - state.r) / self.time_constant]
    }

    fn max_yaw_rate(&self) -> f64 {
        self.max_yaw_rate / self.gain
    }
}
