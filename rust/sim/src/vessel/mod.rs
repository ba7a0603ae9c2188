//! Vessel dynamics behind one trait, the heading autopilot, and their integration: the Nomoto
//! models in closed form ([`Nomoto::advance`], [`Nomoto2::advance`]), the Otter by classical RK4
//! with its shaft speeds ([`Otter::advance`]); docs/vessels.md compares them.
//!
//! Every model shares the state `[x, y, ψ, u, v, r]`: position (m), heading (rad), surge and sway
//! speed through the water (m/s) and yaw rate (rad/s). The water itself moves with the river
//! current `c`, so the kinematics are `ẋ = u cos ψ − v sin ψ + c_x`, `ẏ = u sin ψ + v cos ψ + c_y`
//! (the relative-velocity formulation for an irrotational current, Fossen 2021 §10.3). The
//! current is given for each physics step (the world reads it at the step's middle) and held over
//! that step.
//!
//! Every model takes the same input: a yaw-rate demand `δ` (rad/s) from the autopilot, sampled
//! at 10 Hz, and a surge-speed setpoint (m/s). Each model's yaw responds to `δ` with unit
//! steady-state gain and a time constant of about 1 s, so one autopilot tuning serves all.

pub mod dynamics;
mod nomoto;
mod nomoto2;
mod otter;

pub use nomoto::Nomoto;
pub use nomoto2::Nomoto2;
pub use otter::{OTTER_MAX_DT, Otter, OtterParams};

use crate::error::{Error, Result};
use crate::geom::{Vec2, deg, wrap_angle};
use serde::{Deserialize, Serialize};

/// State of one vessel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VesselState {
    /// East position, m.
    pub x: f64,
    /// North position, m.
    pub y: f64,
    /// Heading, rad (not wrapped: it accumulates turns, so the autopilot error is wrapped instead).
    pub psi: f64,
    /// Surge speed through the water, m/s.
    pub u: f64,
    /// Sway speed through the water, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
}

impl VesselState {
    /// Position.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Velocity over ground when the water moves with `current`.
    pub fn ground_velocity(&self, current: Vec2) -> Vec2 {
        self.ground_velocity_on(Bearing::of(self.psi), current)
    }

    /// [`VesselState::ground_velocity`] with the heading's cosine and sine given as `bearing`.
    fn ground_velocity_on(&self, bearing: Bearing, current: Vec2) -> Vec2 {
        let (c, s) = (bearing.cos, bearing.sin);
        Vec2::new(self.u * c - self.v * s, self.u * s + self.v * c) + current
    }

    fn to_array(self) -> [f64; 6] {
        [self.x, self.y, self.psi, self.u, self.v, self.r]
    }

    fn from_array(a: [f64; 6]) -> Self {
        VesselState {
            x: a[0],
            y: a[1],
            psi: a[2],
            u: a[3],
            v: a[4],
            r: a[5],
        }
    }
}

/// A heading with its cosine and sine, so that a vessel turning in small steps rotates them by
/// each turn ([`Bearing::turned`]) instead of computing them again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bearing {
    psi: f64,
    cos: f64,
    sin: f64,
    /// Turns since `cos` and `sin` were last computed from `psi` itself.
    turns: u8,
}

impl Bearing {
    /// Largest turn, rad, that [`Bearing::turned`] rotates by (a physics step of the default
    /// models turns at most 10°/s × `dt`); a larger one computes the sine and cosine.
    const MAX_ROTATION: f64 = 1.0 / 16.0;
    /// Rotations in a row before the sine and cosine are computed afresh, which bounds the
    /// rounding they gather: each turn rounds `psi + by` and the rotation does not, so they
    /// part from the stored heading's by at most about this many half units in its last place.
    const REFRESH: u8 = 16;

    /// `psi` with its cosine and sine.
    pub fn of(psi: f64) -> Bearing {
        let (sin, cos) = psi.sin_cos();
        Bearing {
            psi,
            cos,
            sin,
            turns: 0,
        }
    }

    /// This bearing if it is `psi`'s (bit for bit), else [`Bearing::of`] `psi`.
    pub fn at(self, psi: f64) -> Bearing {
        if self.psi.to_bits() == psi.to_bits() {
            self
        } else {
            Bearing::of(psi)
        }
    }

    /// The heading, rad.
    pub fn psi(&self) -> f64 {
        self.psi
    }

    /// Its cosine.
    pub fn cos(&self) -> f64 {
        self.cos
    }

    /// Its sine.
    pub fn sin(&self) -> f64 {
        self.sin
    }

    /// The bearing `by` radians on, `psi + by`: for a small turn, this one's cosine and sine
    /// rotated by `by`, whose own are Taylor polynomials (truncation below 10⁻¹⁹ for
    /// `|by| ≤ 1/16`); otherwise, and every `Bearing::REFRESH` turns, computed afresh.
    pub fn turned(self, by: f64) -> Bearing {
        let psi = self.psi + by;
        if by.abs() > Self::MAX_ROTATION || self.turns >= Self::REFRESH {
            return Bearing::of(psi);
        }
        // Horner's form in z = by², by the reciprocals of the factors (no division).
        let z = by * by;
        let h = |k: f64, rest: f64| 1.0 - z * (1.0 / k) * rest;
        let sin_by = by * h(6.0, h(20.0, h(42.0, h(72.0, 1.0))));
        // cos(by) − 1, so that the rotation adds a small correction to the start's values.
        let cos_by_m1 = -0.5 * z * h(12.0, h(30.0, h(56.0, h(90.0, 1.0))));
        Bearing {
            psi,
            cos: self.cos + (self.cos * cos_by_m1 - self.sin * sin_by),
            sin: self.sin + (self.sin * cos_by_m1 + self.cos * sin_by),
            turns: self.turns + 1,
        }
    }
}

/// Control input shared by all models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput {
    /// Yaw-rate demand, rad/s.
    pub delta: f64,
    /// Surge-speed setpoint, m/s.
    pub surge: f64,
}

/// A vessel's equations of motion.
pub trait VesselModel {
    /// Time derivative of the body velocities `(u̇, v̇, ṙ)` for `state` under `input`.
    fn accelerations(&self, state: &VesselState, input: &ControlInput) -> [f64; 3];

    /// Largest yaw-rate demand `|δ|`, rad/s, the autopilot may issue: the one whose steady yaw
    /// rate is the model's yaw-rate limit.
    fn max_yaw_rate(&self) -> f64;

    /// Full state derivative, with the current `current` drifting the vessel.
    fn derivative(&self, state: &VesselState, input: &ControlInput, current: Vec2) -> [f64; 6] {
        let vel = state.ground_velocity(current);
        let [du, dv, dr] = self.accelerations(state, input);
        [vel.x, vel.y, state.r, du, dv, dr]
    }
}

/// The available vessel models (static dispatch).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// First-order Nomoto yaw with constant surge speed.
    Nomoto,
    /// Second-order Nomoto yaw with constant surge speed, identified from the Otter.
    Nomoto2,
    /// Fossen's Otter in the horizontal plane, with its propellers.
    Otter,
}

/// A concrete model.
#[derive(Debug, Clone, PartialEq)]
pub enum Model {
    Nomoto(Nomoto),
    Nomoto2(Nomoto2),
    Otter(Otter),
}

impl ModelKind {
    /// The model's name in scenarios and settings.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Nomoto => "nomoto",
            ModelKind::Nomoto2 => "nomoto2",
            ModelKind::Otter => "otter",
        }
    }
}

impl Model {
    /// The default-parameter model of `kind`.
    pub fn of_kind(kind: ModelKind) -> Model {
        Model::build(kind, &dynamics::Dynamics::default())
    }

    /// The model of `kind` with the parameters `d` sets (checked by
    /// [`dynamics::Dynamics::validate`]), the others its defaults.
    pub fn build(kind: ModelKind, d: &dynamics::Dynamics) -> Model {
        match kind {
            ModelKind::Nomoto => {
                let m = Nomoto::default();
                Model::Nomoto(Nomoto {
                    gain: d.gain.unwrap_or(m.gain),
                    time_constant: d.time_constant.unwrap_or(m.time_constant),
                    ..m
                })
            }
            ModelKind::Nomoto2 => {
                let m = Nomoto2::default();
                Model::Nomoto2(Nomoto2 {
                    gain: d.gain.unwrap_or(m.gain),
                    t1_t2: d.t1_t2.unwrap_or(m.t1_t2),
                    t1_plus_t2: d.t1_plus_t2.unwrap_or(m.t1_plus_t2),
                    t3: d.t3.unwrap_or(m.t3),
                    ..m
                })
            }
            ModelKind::Otter => Model::Otter(Otter::with(d)),
        }
    }
}

impl VesselModel for Model {
    fn accelerations(&self, state: &VesselState, input: &ControlInput) -> [f64; 3] {
        match self {
            Model::Nomoto(m) => m.accelerations(state, input),
            Model::Nomoto2(m) => m.accelerations(state, input),
            Model::Otter(m) => m.accelerations(state, input),
        }
    }
    fn max_yaw_rate(&self) -> f64 {
        match self {
            Model::Nomoto(m) => m.max_yaw_rate(),
            Model::Nomoto2(m) => m.max_yaw_rate(),
            Model::Otter(m) => m.max_yaw_rate(),
        }
    }
}

/// One classical RK4 step of length `dt` with the input and current held constant.
pub fn rk4<M: VesselModel + ?Sized>(
    model: &M,
    state: &VesselState,
    input: &ControlInput,
    current: Vec2,
    dt: f64,
) -> VesselState {
    let x0 = state.to_array();
    let add = |a: [f64; 6], k: [f64; 6], h: f64| std::array::from_fn(|i| a[i] + h * k[i]);
    let k1 = model.derivative(state, input, current);
    let k2 = model.derivative(&VesselState::from_array(add(x0, k1, dt / 2.0)), input, current);
    let k3 = model.derivative(&VesselState::from_array(add(x0, k2, dt / 2.0)), input, current);
    let k4 = model.derivative(&VesselState::from_array(add(x0, k3, dt)), input, current);
    VesselState::from_array(std::array::from_fn(|i| {
        x0[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    }))
}

/// PD heading autopilot: `δ = sat(kp · wrap(ψ_d − ψ) − kd · r, r_max)`, a digital controller
/// sampled every `period` seconds — at each multiple of it, within a physics step where one
/// falls there ([`Vessel::step`]), so without drift whatever the physics step — and its demand
/// held in between.
///
/// With a unit-gain, 1 s yaw response, `kp = 3 s⁻¹` and `kd = 1.5` give a well-damped heading
/// loop that follows a 10° step in about 2 s (the tuning that reproduced the paper, docs/design.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Autopilot {
    /// Proportional gain, 1/s.
    pub kp: f64,
    /// Derivative gain on the yaw rate (dimensionless).
    pub kd: f64,
    /// Sample period, s (10 Hz): part of the vessel, not of the simulation's discretisation, so
    /// that a finer physics step integrates the same closed loop (docs/design.md §8).
    pub period: f64,
}

impl Default for Autopilot {
    fn default() -> Self {
        Autopilot {
            kp: 3.0,
            kd: 1.5,
            period: 0.1,
        }
    }
}

impl Autopilot {
    /// Yaw-rate demand to steer `state` towards heading `psi_d`, saturated to `max_rate`.
    pub fn demand(&self, state: &VesselState, psi_d: f64, max_rate: f64) -> f64 {
        let e = wrap_angle(psi_d - state.psi);
        (self.kp * e - self.kd * state.r).clamp(-max_rate, max_rate)
    }

    /// Checks the gains.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        crate::error::within(format_args!("{prefix}kp"), self.kp, 0.0, 1e3)?;
        crate::error::within(format_args!("{prefix}kd"), self.kd, 0.0, 1e3)?;
        crate::error::within(format_args!("{prefix}period"), self.period, 1e-3, 10.0)?;
        Ok(())
    }
}

/// A vessel: model, state, autopilot, speed setpoint and hull radius.
#[derive(Debug, Clone, PartialEq)]
pub struct Vessel {
    pub model: Model,
    pub state: VesselState,
    /// The state's heading with its cosine and sine, as the last step left them (stale when
    /// the state was set since; [`Bearing::at`] tells).
    bearing: Bearing,
    /// A physics step's length (s) and a Nomoto time constant (s), and the yaw's
    /// [`Nomoto::decay`] for them, kept from the last step (all zero before the first).
    decay: (f64, f64, f64),
    pub autopilot: Autopilot,
    /// Surge-speed setpoint, m/s.
    pub speed: f64,
    /// Radius of the circle standing for the hull in collision checks, m.
    pub radius: f64,
    /// Heading the autopilot steers for, rad.
    pub heading_command: f64,
    /// The autopilot's demand, rad/s, and the time left until its next sample, s (zero before
    /// the first sample: it is due).
    demand: (f64, f64),
}

/// Default yaw-rate limit of both models: 10°/s (Fossen's Otter reference model, `r_max`).
pub fn default_max_yaw_rate() -> f64 {
    deg(10.0)
}

impl Vessel {
    /// A vessel at `position` heading `psi`, already moving at `speed`.
    pub fn new(model: Model, position: Vec2, psi: f64, speed: f64, radius: f64) -> Result<Vessel> {
        crate::error::finite("heading", psi)?;
        crate::error::non_negative("speed", speed)?;
        crate::error::positive("radius", radius)?;
        if !(position.x.is_finite() && position.y.is_finite()) {
            return Err(Error::invalid(
                "position",
                format!("[{}, {}]", position.x, position.y),
                "must be finite",
            ));
        }
        let model = match model {
            // Already moving: its shafts turn as that speed needs.
            Model::Otter(o) => Model::Otter(o.cruising(speed)),
            other => other,
        };
        Ok(Vessel {
            model,
            state: VesselState {
                x: position.x,
                y: position.y,
                psi,
                u: speed,
                v: 0.0,
                r: 0.0,
            },
            bearing: Bearing::of(psi),
            decay: (0.0, 0.0, 0.0),
            autopilot: Autopilot::default(),
            speed,
            radius,
            heading_command: psi,
            demand: (0.0, 0.0),
        })
    }

    /// The state's heading with its cosine and sine.
    pub fn bearing(&self) -> Bearing {
        self.bearing.at(self.state.psi)
    }

    /// Velocity over ground when the water moves with `current`.
    pub fn ground_velocity(&self, current: Vec2) -> Vec2 {
        self.state.ground_velocity_on(self.bearing(), current)
    }

    /// Advances one physics step of `dt` seconds in water moving at `current`: the closed loop
    /// of the autopilot, sampled at each multiple of its period within the step and its demand
    /// held in between, whatever the step's length. Each stretch between two samples is one
    /// segment: the Nomoto models in closed form ([`Nomoto::advance`]), the Otter by RK4 with
    /// its shaft speeds ([`Otter::advance`]) in segments of at most [`OTTER_MAX_DT`]. A step of
    /// the period or a divisor of it is one segment; a step of a multiple of it is segments of
    /// the period exactly, so it gives the period's states bit for bit. The current is held
    /// over the step. A step that is not a positive, finite length does nothing.
    pub fn step(&mut self, dt: f64, current: Vec2) {
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        let (mut state, mut bearing) = (self.state, self.bearing());
        let max_rate = self.model.max_yaw_rate();
        let longest = if matches!(self.model, Model::Otter(_)) {
            OTTER_MAX_DT
        } else {
            f64::INFINITY
        };
        let (mut delta, mut left) = self.demand;
        let mut rest = dt;
        loop {
            // Sampled where the time left until the sample has run out (to within rounding of
            // the segments' sum), the next sample a whole period later.
            if left <= 1e-9 {
                delta = self.autopilot.demand(&state, self.heading_command, max_rate);
                left = self.autopilot.period;
            }
            // A sample at the step's end, to within the rounding of what is left of it, ends
            // the segment at the sample: the period's own length, not the rounding's.
            let h = if left <= rest + 1e-9 { left } else { rest }.min(longest);
            (state, bearing) = self.segment(&state, bearing, h, delta, current);
            left -= h;
            rest -= h;
            if rest <= 1e-9 {
                break;
            }
        }
        (self.state, self.bearing, self.demand) = (state, bearing, (delta, left));
    }

    /// One segment of `dt` seconds from `state`, heading `bearing`, under the yaw-rate demand
    /// `delta`: the state and bearing after it.
    fn segment(
        &mut self,
        state: &VesselState,
        bearing: Bearing,
        dt: f64,
        delta: f64,
        current: Vec2,
    ) -> (VesselState, Bearing) {
        match &mut self.model {
            Model::Nomoto(m) => {
                let (step, t, _) = self.decay;
                if step.to_bits() != dt.to_bits() || t.to_bits() != m.time_constant.to_bits() {
                    self.decay = (dt, m.time_constant, m.decay(dt));
                }
                m.advance(state, bearing, delta, current, dt, self.decay.2)
            }
            Model::Nomoto2(m) => m.advance(state, bearing, delta, current, dt),
            Model::Otter(m) => {
                let input = ControlInput {
                    delta,
                    surge: self.speed,
                };
                let next = m.advance(state, &input, current, dt);
                (next, Bearing::of(next.psi))
            }
        }
    }
}
