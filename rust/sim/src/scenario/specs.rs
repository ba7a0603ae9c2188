//! The parts of a scenario as plain data: where the river comes from, the ASV, the obstacles and
//! the target ships.

use crate::error::Result;
use crate::geom::Vec2;
use crate::planners::Method;
use crate::river::{Crs, GeneratorParams, River, kerian_reach};
use crate::traffic::Conduct;
use crate::vessel::dynamics::Dynamics;
use crate::vessel::{Autopilot, ModelKind};
use serde::{Deserialize, Serialize};

/// Where the river comes from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RiverSpec {
    /// The built-in Kerian reach of the paper.
    #[default]
    Kerian,
    /// A procedural river.
    Generated(GeneratorParams),
    /// Bank lines from a GeoJSON file, in longitude and latitude (RFC 7946) unless `crs` is
    /// `"planar"` or the document declares a projected CRS (see [`crate::river::Crs`]).
    Geojson {
        path: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        crs: Option<Crs>,
    },
    /// Bank lines from a CSV file (`bank,x,y`).
    Csv { path: String },
    /// Bank lines given inline, upstream to downstream.
    Banks { left: Vec<[f64; 2]>, right: Vec<[f64; 2]> },
}

impl RiverSpec {
    /// Builds the river.
    pub fn build(&self) -> Result<River> {
        let pts = |v: &[[f64; 2]]| v.iter().map(|p| Vec2::new(p[0], p[1])).collect::<Vec<_>>();
        match self {
            RiverSpec::Kerian => kerian_reach(),
            RiverSpec::Generated(p) => {
                p.validate("river.")?;
                p.generate()
            }
            RiverSpec::Geojson { path, crs } => River::from_geojson_file(path, *crs),
            RiverSpec::Csv { path } => River::from_csv_file(path),
            RiverSpec::Banks { left, right } => River::from_banks(pts(left), pts(right)),
        }
    }
}

/// Direction of travel along the river.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    #[default]
    Downstream,
    Upstream,
}

/// The ASV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AsvSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    pub offset: f64,
    /// Initial heading, degrees (counter-clockwise from east); default: along the river.
    pub heading_deg: Option<f64>,
    /// Constant surge-speed setpoint, m/s.
    pub speed: f64,
    /// Hull radius for collisions, m.
    pub radius: f64,
    /// Dynamics model: `nomoto`, `nomoto2` or `otter` (docs/vessels.md).
    pub model: ModelKind,
    /// Lane the expert planners keep, m from the centreline, positive to port.
    pub lane_offset: f64,
    /// Heading autopilot gains.
    pub autopilot: Autopilot,
    /// Values of the model's parameters (docs/vessels.md); those left out keep its defaults.
    pub dynamics: Dynamics,
}

impl Default for AsvSpec {
    fn default() -> Self {
        AsvSpec {
            position: None,
            station: None,
            offset: 0.0,
            heading_deg: None,
            speed: 2.5,
            radius: 2.0,
            model: ModelKind::Nomoto,
            lane_offset: 0.0,
            autopilot: Autopilot::default(),
            dynamics: Dynamics::default(),
        }
    }
}

/// A static circular obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    #[serde(default)]
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    #[serde(default)]
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    #[serde(default)]
    pub offset: f64,
    /// Radius, m.
    pub radius: f64,
}

/// A target ship.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    #[serde(default)]
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    #[serde(default)]
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    #[serde(default)]
    pub offset: f64,
    /// Direction of travel.
    #[serde(default)]
    pub direction: Direction,
    /// Constant speed through the water, m/s.
    pub speed: f64,
    /// Lane offset, m from the centreline, positive to the target's own port side.
    #[serde(default)]
    pub lane_offset: f64,
    /// Hull radius, m (ASV-sized by default).
    #[serde(default = "default_radius")]
    pub radius: f64,
    /// Initial heading, degrees; default: along the river in its direction of travel.
    #[serde(default)]
    pub heading_deg: Option<f64>,
    /// How it avoids others: "balance" (no avoidance, default) or an APF method, with which it
    /// avoids everything without regard to the rules. For an agent: "balance" leaves it to a
    /// policy; any other planner pilots it from its own side (`asv_gym.multi`).
    #[serde(default = "default_avoidance")]
    pub avoidance: Method,
    /// Its conduct towards the ASV: "ignores-rules" (default: it holds its lane or crossing) or
    /// "keeps-rules" (it gives way where the COLREGs make it the give-way vessel and stands on
    /// otherwise; see `traffic`) or "agent" (steered from outside as the ASV is, in a
    /// multi-agent task, `asv_gym.multi`). A ship that keeps the rules steers itself and an
    /// agent is steered (by a policy, or by its `avoidance` planner): a ship that keeps the
    /// rules needs `avoidance` "balance".
    #[serde(default)]
    pub conduct: Conduct,
    /// Makes it a ferry: instead of a lane, it steers straight for a landing at its starting
    /// station, this far from the centreline (m, positive to the left looking downstream), and
    /// moors there. Its heading defaults to the landing's bearing. A ferry that is an agent is
    /// steered instead, and its part ends when it lands (within
    /// [`crate::traffic::AGENT_LANDING_RADIUS`]).
    #[serde(default)]
    pub landing_offset: Option<f64>,
    /// Dynamics model.
    #[serde(default = "default_model")]
    pub model: ModelKind,
}

impl Default for TargetSpec {
    /// An ASV-sized ship on the centreline, sailing downstream at rest, that ignores the rules.
    fn default() -> Self {
        TargetSpec {
            position: None,
            station: None,
            offset: 0.0,
            direction: Direction::Downstream,
            speed: 0.0,
            lane_offset: 0.0,
            radius: default_radius(),
            heading_deg: None,
            avoidance: default_avoidance(),
            conduct: Conduct::IgnoresRules,
            landing_offset: None,
            model: default_model(),
        }
    }
}

fn default_radius() -> f64 {
    2.0
}
fn default_avoidance() -> Method {
    Method::Balance
}
fn default_model() -> ModelKind {
    ModelKind::Nomoto
}
