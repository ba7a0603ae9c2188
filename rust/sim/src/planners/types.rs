//! The planners' shared vocabulary: which law ([`Method`]), its parameters ([`ApfParams`]), what a
//! planner sees ([`OwnShip`], [`ObstacleView`]) and what it decides ([`Decision`]).

use crate::error::{Result, within};
use crate::geom::{Vec2, deg};
use serde::{Deserialize, Serialize};

/// Which heading law a planner applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Balance control only: keep the lane, ignore obstacles.
    Balance,
    /// Balance control plus the static repulsion of the paper's eq. 1.
    KhatibApf,
    /// Balance control plus Ge & Cui's dynamic repulsion (eq. 9).
    GecuiApf,
    /// Ge & Cui's repulsion with the offset forced to starboard (eq. 10).
    ColregApf,
    /// Eq. 10 with the Rule 2(b) exception: to port where the starboard passage is blocked.
    ColregApfR2,
    /// COLREGs-constrained velocity obstacles ([`super::vo`]).
    Vo,
    /// Scenario-based model predictive control ([`super::sbmpc`]).
    Sbmpc,
}

impl Method {
    /// All methods, in a fixed order.
    pub const ALL: [Method; 7] = [
        Method::Balance,
        Method::KhatibApf,
        Method::GecuiApf,
        Method::ColregApf,
        Method::ColregApfR2,
        Method::Vo,
        Method::Sbmpc,
    ];

    /// The name used in scenario files and on the Python side.
    pub fn name(self) -> &'static str {
        match self {
            Method::Balance => "balance",
            Method::KhatibApf => "khatib-apf",
            Method::GecuiApf => "gecui-apf",
            Method::ColregApf => "colreg-apf",
            Method::ColregApfR2 => "colreg-apf-r2",
            Method::Vo => "vo",
            Method::Sbmpc => "sbmpc",
        }
    }

    /// Parses a name (see [`Method::name`]).
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Planner parameters, in one place. The paper gives no values; these reproduce its outcomes
/// (docs/design.md §2 and the `paper` command), and each of their one-step neighbours does too in the
/// independent spike.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfParams {
    /// Balance gain `K_ott`, rad per metre of `D_L − D_R` (0.3°/m).
    pub k_ott: f64,
    /// Balance derivative gain `K_dott`, rad·s/m (4°·s/m).
    pub k_dott: f64,
    /// Magnitude `K_a` of the attractive unit vector along the balance heading.
    pub k_a: f64,
    /// Ge & Cui's repulsion gain `η`, m².
    pub eta: f64,
    /// Ge & Cui's largest deceleration `a_max`, m/s².
    pub a_max: f64,
    /// Ge & Cui's influence range `ρ_0` beyond the stopping distance, m.
    pub rho_0: f64,
    /// Eq. 1's gain `K_r`, m².
    pub k_r: f64,
    /// Eq. 1's influence range `d_m` (gap between hulls), m.
    pub d_m: f64,
    /// Eq. 1's minimum safety distance `d_0` (gap between hulls), m; also the near-miss distance.
    pub d_0: f64,
    /// Largest heading change per control step, rad (10°: the full yaw rate over a 1 s step).
    pub max_turn: f64,
}

impl Default for ApfParams {
    fn default() -> Self {
        ApfParams {
            k_ott: deg(0.3),
            k_dott: deg(4.0),
            k_a: 1.0,
            eta: 20.0,
            a_max: 0.3,
            rho_0: 20.0,
            k_r: 100.0,
            d_m: 30.0,
            d_0: 5.0,
            max_turn: deg(10.0),
        }
    }
}

impl ApfParams {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let f = |n: &'static str| crate::error::Field(prefix, n);
        within(f("k_ott"), self.k_ott, 0.0, 1e3)?;
        within(f("k_dott"), self.k_dott, 0.0, 1e3)?;
        within(f("k_a"), self.k_a, 1e-6, 1e6)?;
        within(f("eta"), self.eta, 0.0, 1e6)?;
        within(f("a_max"), self.a_max, 1e-3, 100.0)?;
        within(f("rho_0"), self.rho_0, 1e-3, 1e4)?;
        within(f("k_r"), self.k_r, 0.0, 1e6)?;
        within(f("d_0"), self.d_0, 0.0, 1e3)?;
        within(f("max_turn"), self.max_turn, 1e-6, 1e3)?;
        if !(self.d_m.is_finite() && self.d_m > self.d_0 && self.d_m <= 1e4) {
            return Err(crate::Error::invalid(
                f("d_m"),
                self.d_m,
                format!(
                    "must be finite, greater than `{}` ({}) and at most 10000",
                    f("d_0"),
                    self.d_0
                ),
            ));
        }
        Ok(())
    }
}

/// What the planner knows of one obstacle (static or moving).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleView {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: f64,
    /// A static obstacle that leaves too little water between it and the starboard bank, for
    /// the ASV's direction of travel, for its hull plus `d_0`: the starboard passage is blocked
    /// (read from the river frame by the world; false for ships, whose water changes).
    pub starboard_blocked: bool,
}

/// The planning vessel's own state as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    pub position: Vec2,
    /// Velocity over ground, m/s.
    pub velocity: Vec2,
    /// Heading, rad.
    pub heading: f64,
    pub radius: f64,
    /// Bank distance on the port side, m.
    pub d_left: f64,
    /// Bank distance on the starboard side, m.
    pub d_right: f64,
    /// Rate of `d_left − d_right`, m/s.
    pub d_rate: f64,
    /// Lane offset, m, positive to port.
    pub lane_offset: f64,
    /// Heading of the channel in the vessel's direction of travel, rad.
    pub channel_heading: f64,
    /// Distance to a bank astern, against the channel's heading, m: the bank a ferry left, whose
    /// way across is its channel (infinite for a ship on a lane, whose banks lie abeam).
    pub d_astern: f64,
}

/// The outcome of one planning step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decision {
    /// Commanded heading for the autopilot, rad.
    pub heading_command: f64,
    /// Heading change applied, rad (after saturation).
    pub turn: f64,
    /// Balance-control part `Δψ_bal`, rad.
    pub balance_turn: f64,
    /// Repulsion offset `α` (eq. 9), rad; after eq. 10's `−|α|` for the COLREGs law.
    pub offset: f64,
    /// Whether some obstacle made the collision unavoidable (hardest starboard turn).
    pub unavoidable: bool,
}
