//! The Otter, a 2 m catamaran ASV (Maritime Robotics), after `otter.py` in T. I. Fossen's Python
//! Vehicle Simulator (commit c717e07, 2025; T. I. Fossen, *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, 2nd ed., Wiley 2021): its 3-DOF horizontal-plane model
//!
//! ```text
//! M ν̇ + C_RB(ν) ν + C_A(ν) ν + D ν + d_N(r) = τ_cf(ν) + τ(n)
//! ```
//!
//! with `ν = (u, v, r)` relative to the water, the rigid-body and added-mass matrices with the
//! centre of gravity 0.153 m forward of the origin ([`hull`]), linear damping, quadratic yaw
//! damping and strip-theory cross-flow drag, and the thrust `τ(n)` of two propellers whose
//! shaft speeds `n` follow their commands with a 0.1 s time constant and saturate
//! ([`propellers`]). `otter.py` is a 6-DOF model; this is it with heave, roll and pitch held at
//! rest (docs/vessels.md compares the two).
//!
//! The input is the shared yaw-rate demand `δ` and surge setpoint `U`. A computed-torque law
//! asks for the surge and yaw accelerations `(U − u)/T_u` and `(δ − r)/T_r` (the sway is not
//! actuated), `τ = M a − F(ν)` in surge and yaw with `F` the hull's forces, and the allocation
//! turns that force and moment into shaft-speed commands, held over the physics step. So the
//! yaw rate follows the demand with unit gain and time constant `T_r` = 1 s (the first-order
//! Nomoto model's, and the autopilot's tuning) until the propellers saturate, and then the
//! Otter turns more slowly and loses speed in the turn.

pub mod hull;
pub mod propellers;

use super::dynamics::Dynamics;
use super::{ControlInput, VesselModel, VesselState, default_max_yaw_rate};
use crate::geom::Vec2;
use hull::Hull;
use hull::HullSpec;
use nalgebra::Vector3;
use propellers::Propellers;
use std::sync::{Arc, LazyLock};

/// The longest integration segment the Otter takes, s ([`crate::vessel::Vessel::step`] splits
/// a longer physics step): its controller acts once a segment, and with its fastest loop and
/// damping time constants (0.2 s, the parameters' bounds) a longer one would make the loop or
/// RK4 unstable.
pub const OTTER_MAX_DT: f64 = 0.1;

/// The Otter's parameters: its hull, propellers and controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtterParams {
    pub hull: Hull,
    pub propellers: Propellers,
    /// Time constant of the surge-speed loop, s.
    pub surge_time_constant: f64,
    /// Time constant of the yaw-rate loop, s.
    pub yaw_time_constant: f64,
    /// Yaw-rate limit of the autopilot's demand, rad/s (10°/s, `otter.py`'s `r_max`).
    pub max_yaw_rate: f64,
}

impl OtterParams {
    /// `otter.py`'s Otter with this project's controller.
    pub fn fossen() -> OtterParams {
        OtterParams::with(&Dynamics::default())
    }

    /// The Otter with the parameters `d` sets (see [`crate::vessel::dynamics`]), the others
    /// `otter.py`'s and the controller's defaults.
    pub fn with(d: &Dynamics) -> OtterParams {
        let base = HullSpec::default();
        let hull = Hull::new(&HullSpec {
            mass: d.mass.unwrap_or(base.mass),
            payload: d.payload.unwrap_or(base.payload),
            top_speed: d.top_speed.unwrap_or(base.top_speed),
            sway_time_constant: d.sway_time_constant.unwrap_or(base.sway_time_constant),
            yaw_time_constant: d.yaw_time_constant.unwrap_or(base.yaw_time_constant),
        });
        let mut propellers = Propellers::default();
        propellers.time_constant = d.shaft_time_constant.unwrap_or(propellers.time_constant);
        // The shaft-speed limits stay; the thrust at each speed scales.
        let scale = d.thrust_scale.unwrap_or(1.0);
        propellers.k_ahead *= scale;
        propellers.k_astern *= scale;
        OtterParams {
            hull,
            propellers,
            surge_time_constant: d.surge_loop_time_constant.unwrap_or(2.0),
            yaw_time_constant: d.yaw_loop_time_constant.unwrap_or(1.0),
            max_yaw_rate: default_max_yaw_rate(),
        }
    }
}

/// The parameters every default Otter shares, built once.
static FOSSEN: LazyLock<Arc<OtterParams>> = LazyLock::new(|| Arc::new(OtterParams::fossen()));

/// An Otter: its parameters (shared, so that a vessel stays small) and its shaft speeds, its
/// own state.
#[derive(Debug, Clone, PartialEq)]
pub struct Otter {
    pub params: Arc<OtterParams>,
    /// Shaft speeds now, port and starboard, rad/s.
    pub revs: [f64; 2],
}

impl Default for Otter {
    fn default() -> Self {
        Otter {
            params: FOSSEN.clone(),
            revs: [0.0; 2],
        }
    }
}

impl Otter {
    /// An Otter with the parameters `d` sets (the default's shared ones when it sets none).
    pub fn with(d: &Dynamics) -> Otter {
        if !d.sets_any(crate::vessel::ModelKind::Otter) {
            return Otter::default();
        }
        Otter {
            params: Arc::new(OtterParams::with(d)),
            revs: [0.0; 2],
        }
    }
}

impl std::ops::Deref for Otter {
    type Target = OtterParams;
    fn deref(&self) -> &OtterParams {
        &self.params
    }
}

/// The hull's state, as RK4 integrates it.
type Hull6 = [f64; 6];

impl Otter {
    /// An Otter moving straight ahead at `speed` with the shafts turning as that needs.
    pub fn cruising(mut self, speed: f64) -> Otter {
        let force = self.hull.damping.x * speed;
        self.revs = self.propellers.allocate(force, 0.0);
        self
    }

    /// The shaft-speed commands for yaw-rate demand `input.delta` and surge setpoint
    /// `input.surge` in `state`.
    pub fn commands(&self, state: &VesselState, input: &ControlInput) -> [f64; 2] {
        let nu = Vector3::new(state.u, state.v, state.r);
        let wanted = Vector3::new(
            (input.surge - state.u) / self.surge_time_constant,
            0.0,
            (input.delta - state.r) / self.yaw_time_constant,
        );
        let tau = self.hull.m * wanted - self.hull.forces(nu);
        self.propellers.allocate(tau.x, tau.z)
    }

    /// `(u̇, v̇, ṙ)` with the shafts at `revs`.
    pub fn accelerations_at(&self, state: &VesselState, revs: [f64; 2]) -> [f64; 3] {
        let nu = Vector3::new(state.u, state.v, state.r);
        let (x, n) = self.propellers.force(revs);
        let a = self.hull.m_inv * (self.hull.forces(nu) + Vector3::new(x, 0.0, n));
        [a.x, a.y, a.z]
    }

    fn derivative(&self, s: &Hull6, revs: [f64; 2], current: Vec2) -> Hull6 {
        let state = VesselState {
            x: s[0],
            y: s[1],
            psi: s[2],
            u: s[3],
            v: s[4],
            r: s[5],
        };
        let vel = state.ground_velocity(current);
        let [du, dv, dr] = self.accelerations_at(&state, revs);
        [vel.x, vel.y, s[5], du, dv, dr]
    }

    /// One step of `dt` seconds with the shaft-speed `commands` (held to the limits) held, in
    /// water moving at `current`. The shafts follow their first-order lag exactly,
    /// `n(t) = c + (n₀ − c) e^(−t/τ)` (stable for any time constant and step), and the hull is
    /// integrated by RK4 under the thrust of the shaft speeds at each stage's instant.
    pub fn advance_revs(&mut self, state: &VesselState, commands: [f64; 2], current: Vec2, dt: f64) -> VesselState {
        let p = &self.propellers;
        let commands = commands.map(|n| n.max(p.n_min).min(p.n_max));
        let (n0, tau) = (self.revs, p.time_constant);
        let at = |t: f64| -> [f64; 2] {
            let e = (-t / tau).exp();
            [
                commands[0] + (n0[0] - commands[0]) * e,
                commands[1] + (n0[1] - commands[1]) * e,
            ]
        };
        let (half, end) = (at(0.5 * dt), at(dt));
        let x0: Hull6 = [state.x, state.y, state.psi, state.u, state.v, state.r];
        let add = |a: &Hull6, k: &Hull6, h: f64| -> Hull6 { std::array::from_fn(|i| a[i] + h * k[i]) };
        let k1 = self.derivative(&x0, n0, current);
        let k2 = self.derivative(&add(&x0, &k1, dt / 2.0), half, current);
        let k3 = self.derivative(&add(&x0, &k2, dt / 2.0), half, current);
        let k4 = self.derivative(&add(&x0, &k3, dt), end, current);
        let x: Hull6 = std::array::from_fn(|i| x0[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        self.revs = end;
        VesselState {
            x: x[0],
            y: x[1],
            psi: x[2],
            u: x[3],
            v: x[4],
            r: x[5],
        }
    }

    /// One physics step under the autopilot's demand: the commands of [`Otter::commands`] at
    /// the step's start, held over it.
    pub fn advance(&mut self, state: &VesselState, input: &ControlInput, current: Vec2, dt: f64) -> VesselState {
        let commands = self.commands(state, input);
        self.advance_revs(state, commands, current, dt)
    }
}

impl VesselModel for Otter {
    /// The accelerations with the shafts at their present speeds (what [`Otter::advance`]
    /// integrates, the shafts' own lag apart).
    fn accelerations(&self, state: &VesselState, _input: &ControlInput) -> [f64; 3] {
        self.accelerations_at(state, self.revs)
    }

    fn max_yaw_rate(&self) -> f64 {
        self.params.max_yaw_rate
    }
}
