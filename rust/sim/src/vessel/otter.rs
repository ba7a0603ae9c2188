//! 3-DOF surge–sway–yaw model of an Otter-class ASV.
//!
//! `M ν̇ + C(ν) ν + D ν = τ` with `ν = [u, v, r]` relative to the water, after Fossen's
//! `otter.py` in the Python Vehicle Simulator (T. I. Fossen, *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, 2nd ed., Wiley 2021). Kept from there: the masses, the
//! added-mass ratios, the surge damping and the yaw time constant, and the neglect of the Munk
//! moment. Simplified here: the centre of gravity is taken at the origin (Fossen's is 0.14 m
//! forward), damping is linear (his adds cross-flow drag and a quadratic yaw term), and thrusters
//! are replaced by an ideal force and moment. With those choices the model is
//!
//! ```text
//! m11 u̇ = τ_X + m22 v r − d11 u
//! m22 v̇ = −m11 u r − d22 v
//! m33 ṙ = τ_N − d33 r
//! ```
//!
//! whose steady turn under constant `τ_N` is `r = τ_N / d33`, `v = −m11 u r / d22` (tested).
//! The surge force is a speed controller with feedforward, `τ_X = d11 U + m11 (U − u)/T_u −
//! m22 v r`, so `u` settles on the setpoint `U` even while turning; the yaw moment is
//! `τ_N = d33 δ`, which gives unit gain from the yaw-rate demand `δ` and a time constant
//! `m33 / d33 = 1 s`.

use super::{ControlInput, VesselModel, VesselState, default_max_yaw_rate};

/// Acceleration of gravity, m/s².
const G: f64 = 9.81;

/// Otter parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Otter {
    /// Surge mass incl. added mass, kg: hull 55 kg + payload 25 kg (Fossen), `X_u̇ = −0.1 · 55`.
    pub m11: f64,
    /// Sway mass incl. added mass, kg: 80 kg, `Y_v̇ = −1.5 · 55` (Fossen).
    pub m22: f64,
    /// Yaw inertia incl. added mass, kg·m²: 41.4 (Fossen's heading autopilot, "moment of inertia
    /// in yaw including added mass").
    pub m33: f64,
    /// Linear surge damping, N·s/m: `24.4 g / U_max` with `U_max` = 6 knots (Fossen).
    pub d11: f64,
    /// Linear sway damping, N·s/m: `m22 / T_sway` with `T_sway` = 1 s (our choice: Fossen damps
    /// sway by cross-flow drag only).
    pub d22: f64,
    /// Linear yaw damping, N·m·s: `m33 / T_yaw` with `T_yaw` = 1 s (Fossen).
    pub d33: f64,
    /// Time constant of the surge-speed controller, s.
    pub surge_time_constant: f64,
    /// Yaw-rate limit, rad/s (10°/s, Fossen's `r_max`).
    pub max_yaw_rate: f64,
}

impl Default for Otter {
    fn default() -> Self {
        let m = 55.0;
        let payload = 25.0;
        let m33 = 41.4;
        let m22 = m + payload + 1.5 * m;
        Otter {
            m11: m + payload + 0.1 * m,
            m22,
            m33,
            d11: 24.4 * G / (6.0 * 0.5144),
            d22: m22 / 1.0,
            d33: m33 / 1.0,
            surge_time_constant: 2.0,
            max_yaw_rate: default_max_yaw_rate(),
        }
    }
}

impl Otter {
    /// Surge force of the speed controller, N.
    pub fn surge_force(&self, s: &VesselState, setpoint: f64) -> f64 {
        self.d11 * setpoint + self.m11 * (setpoint - s.u) / self.surge_time_constant - self.m22 * s.v * s.r
    }

    /// Yaw moment for yaw-rate demand `delta`, N·m.
    pub fn yaw_moment(&self, delta: f64) -> f64 {
        self.d33 * delta
    }

    /// Analytic steady turn `(u, v, r)` at surge setpoint `speed` under constant demand `delta`.
    pub fn steady_turn(&self, speed: f64, delta: f64) -> (f64, f64, f64) {
        let r = self.yaw_moment(delta) / self.d33;
        (speed, -self.m11 * speed * r / self.d22, r)
    }
}

impl VesselModel for Otter {
    fn accelerations(&self, s: &VesselState, input: &ControlInput) -> [f64; 3] {
        let tau_x = self.surge_force(s, input.surge);
        let tau_n = self.yaw_moment(input.delta);
        [
            (tau_x + self.m22 * s.v * s.r - self.d11 * s.u) / self.m11,
            (-self.m11 * s.u * s.r - self.d22 * s.v) / self.m22,
            (tau_n - self.d33 * s.r) / self.m33,
        ]
    }

    fn max_yaw_rate(&self) -> f64 {
        self.max_yaw_rate
    }
}
