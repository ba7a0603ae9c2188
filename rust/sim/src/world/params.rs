//! The simulation's settings: steps, limits and what ends an episode.

use crate::error::{Error, Result, within};
use crate::sensors::BankSensor;
use serde::{Deserialize, Serialize};

/// Longest simulated time of one episode, s (about 11.6 days): bounds the work of `World::run`.
pub const MAX_TIME: f64 = 1e6;

/// Simulation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Physics step, s: how often the contacts are swept, the encounters' departures judged and
    /// the current a vessel sails in read (at the step's middle, held over the step). The
    /// vessels integrate their autopilot's closed loop at its own 10 Hz within it
    /// ([`crate::vessel::Vessel::step`]). The default of 0.5 s is the fidelity study's
    /// (docs/design.md §8, BENCHMARKS.md "Fidelity").
    pub dt: f64,
    /// Control period (one `step`), s; a whole number of physics steps.
    pub control_dt: f64,
    /// Time limit, s.
    pub max_time: f64,
    /// End the episode when a target ship hits a static obstacle (the paper's runs do).
    pub end_on_target_collision: bool,
    /// The ASV has reached the end of the reach within this distance of its last station, m.
    pub end_margin: f64,
    /// How the planners measure the bank distances.
    pub bank_sensor: BankSensor,
    /// Keep the trajectory of every physics step.
    pub record: bool,
    /// Track every vessel on the river, check the endings that read its frame and decide the
    /// encounters after every physics step instead of once per control period: the fine
    /// reference of the fidelity contract (docs/design.md §8), several times slower. The
    /// contacts are checked after every physics step either way.
    pub check_every_physics_step: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            dt: 0.5,
            control_dt: 1.0,
            max_time: 1000.0,
            end_on_target_collision: false,
            end_margin: 5.0,
            bank_sensor: BankSensor::Nearest,
            record: false,
            check_every_physics_step: false,
        }
    }
}

impl SimParams {
    /// Number of physics steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_dt / self.dt).round() as usize
    }

    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        within(format_args!("{prefix}dt"), self.dt, 1e-4, 10.0)?;
        within(format_args!("{prefix}control_dt"), self.control_dt, 1e-4, 100.0)?;
        within(format_args!("{prefix}max_time"), self.max_time, 1e-3, MAX_TIME)?;
        within(format_args!("{prefix}end_margin"), self.end_margin, 0.0, 1e4)?;
        if self.max_time / self.dt > 1e8 {
            return Err(Error::invalid(
                format!("{prefix}max_time"),
                self.max_time,
                format!("needs more than 10^8 physics steps of `{prefix}dt` = {}", self.dt),
            ));
        }
        let n = self.control_dt / self.dt;
        if n.round() < 1.0 || (n - n.round()).abs() > 1e-6 {
            return Err(Error::invalid(
                format!("{prefix}control_dt"),
                self.control_dt,
                format!("must be a whole multiple of `{prefix}dt` ({})", self.dt),
            ));
        }
        if n > 10_000.0 {
            return Err(Error::invalid(
                format!("{prefix}control_dt"),
                self.control_dt,
                format!("needs more than 10000 physics steps of `{prefix}dt` = {}", self.dt),
            ));
        }
        Ok(())
    }
}
