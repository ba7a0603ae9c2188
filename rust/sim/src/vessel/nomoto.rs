//! First-order Nomoto model with constant surge speed.
//!
//! `T ṙ + r = K δ`, `u` equal to the setpoint, no sway. With `K = 1` and `T = 1 s` (docs/design.md §2,
//! matching the Otter's yaw time constant `T_yaw = 1 s` in Fossen's Python Vehicle Simulator)
//! a constant demand `δ` gives the yaw-rate step response `r(t) = K δ (1 − e^(−t/T))`.
//!
//! [`Nomoto::advance`] integrates one physics step with the demand held: the yaw in closed form
//! and the position by Simpson's rule on the exact heading, as cheaply as the model allows.

use super::{Bearing, ControlInput, VesselModel, VesselState, default_max_yaw_rate};
use crate::geom::Vec2;

/// The state after a physics step of `dt` s at constant surge and sway, in water moving at
/// `current`, whose headings at the start, the middle and the end are `bearings`: the position
/// by Simpson's rule on them, the heading the end's, the yaw rate `r`.
#[inline]
pub(super) fn simpson(state: &VesselState, bearings: [Bearing; 3], current: Vec2, dt: f64, r: f64) -> VesselState {
    let [start, half, end] = bearings;
    let (u, v) = (state.u, state.v);
    let cos = start.cos() + 4.0 * half.cos() + end.cos();
    let sin = start.sin() + 4.0 * half.sin() + end.sin();
    let w = dt * (1.0 / 6.0);
    VesselState {
        x: state.x + (dt * current.x + w * (u * cos - v * sin)),
        y: state.y + (dt * current.y + w * (u * sin + v * cos)),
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
    /// `e^(−dt/2T) − 1`, the yaw's decay over half a step of `dt` seconds less one, which
    /// [`Nomoto::advance`] takes (a vessel keeps it for its step length).
    pub fn half_decay(&self, dt: f64) -> f64 {
        (-0.5 * dt / self.time_constant).exp_m1()
    }

    /// One physics step of `dt` seconds under the yaw-rate demand `delta`, held over the step,
    /// in water moving at `current`; `bearing` is `state`'s heading with its cosine and sine,
    /// and `m` is [`Nomoto::half_decay`] of `dt`. Returns the state and bearing after the step.
    ///
    /// The yaw is the model's exact solution: with `a = K δ` and `E(t) = e^(−t/T)`,
    /// `r(t) = a + (r₀ − a) E(t)` and `ψ(t) = ψ₀ + a t + (r₀ − a) T (1 − E(t))`. Surge and sway
    /// are constant, so the position is the integral of `u cos ψ − v sin ψ + c` over the step,
    /// taken by Simpson's rule at the start, the middle and the end (error `dt⁵/2880` times the
    /// integrand's fourth derivative: at 2.5 m/s and `dt` = 0.1 s about 10⁻¹¹ m per step in a
    /// steady 10°/s turn, up to 5·10⁻⁹ m while the yaw rate swings across its range, where
    /// RK4's is 8·10⁻⁸ m).
    /// The cosines and sines at the middle and the end are the start's turned by the heading
    /// change ([`Bearing::turned`]).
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
        // With m = E(dt/2) − 1, 1 − E(dt/2) = −m and 1 − E(dt) = −m (2 + m) keep their digits.
        let half = bearing.turned(0.5 * a * dt - d * t * m);
        let end = bearing.turned(a * dt - d * t * m * (2.0 + m));
        let next = simpson(
            state,
            [bearing, half, end],
            current,
            dt,
            a + d * ((1.0 + m) * (1.0 + m)),
        );
        (next, end)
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
