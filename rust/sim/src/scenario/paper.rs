//! The source paper's scenarios (docs/design.md §1).

use super::{AsvSpec, Direction, ObstacleSpec, RiverSpec, Scenario, TargetSpec};
use crate::error::{Error, Result};
use crate::world::SimParams;

impl Scenario {
    /// A built-in scenario by name: `paper-overtaking`, `paper-head-on` or `paper-free`.
    pub fn builtin(name: &str) -> Result<Scenario> {
        match name {
            "paper-overtaking" => Ok(Self::paper_overtaking()),
            "paper-head-on" => Ok(Self::paper_head_on()),
            "paper-free" => Ok(Self::paper_free()),
            other => Err(Error::invalid(
                "scenario",
                format!("{other:?}"),
                "unknown built-in scenario; known: paper-overtaking, paper-head-on, paper-free",
            )),
        }
    }

    /// Names of the built-in scenarios.
    pub const BUILTIN: [&'static str; 3] = ["paper-overtaking", "paper-head-on", "paper-free"];

    fn paper_base(name: &str) -> Scenario {
        Scenario {
            name: name.to_string(),
            river: RiverSpec::Kerian,
            asv: AsvSpec {
                position: Some([0.0, 10.0]),
                heading_deg: Some(0.0),
                ..AsvSpec::default()
            },
            sim: SimParams {
                end_on_target_collision: true,
                max_time: 700.0,
                ..SimParams::default()
            },
            ..Scenario::default()
        }
    }

    /// The static obstacle of both paper scenarios: diameter 10 m at (440, −215), nudged 1.5 m
    /// south so that it lies 3 m to starboard of the ASV's natural track (docs/design.md §1).
    fn paper_obstacle() -> ObstacleSpec {
        ObstacleSpec {
            position: Some([440.0, -216.5]),
            station: None,
            offset: 0.0,
            radius: 5.0,
        }
    }

    /// Paper Figures 3–4: the ASV overtakes a target ship sailing west to east at 0.7 m/s from
    /// (200, −240) on a lane 3 m to its own starboard, with one static obstacle.
    pub fn paper_overtaking() -> Scenario {
        let mut s = Self::paper_base("paper-overtaking");
        s.obstacles = vec![Self::paper_obstacle()];
        s.targets = vec![TargetSpec {
            position: Some([200.0, -240.0]),
            speed: 0.7,
            lane_offset: -3.0,
            ..TargetSpec::default()
        }];
        s
    }

    /// Paper Figures 5–6: head-on. The ASV keeps a lane 3 m to port; the target ship sails east
    /// to west at 1.5 m/s from (1000, −130) on the centreline, so the tracks overlap at the meeting.
    pub fn paper_head_on() -> Scenario {
        let mut s = Self::paper_base("paper-head-on");
        s.asv.lane_offset = 3.0;
        s.obstacles = vec![Self::paper_obstacle()];
        s.targets = vec![TargetSpec {
            position: Some([1000.0, -130.0]),
            direction: Direction::Upstream,
            speed: 1.5,
            ..TargetSpec::default()
        }];
        s
    }

    /// The Kerian reach with no obstacles: balance control alone, sailing to the end.
    pub fn paper_free() -> Scenario {
        let mut s = Self::paper_base("paper-free");
        s.sim.end_on_target_collision = false;
        s
    }
}
