//! What happens in an episode: the things in it, its endings, its events and its recorded
//! trajectory.

use crate::geom::Vec2;
use crate::vessel::VesselState;
use serde::{Deserialize, Serialize};

/// One of the things a vessel can meet: static obstacle `i`, target ship `i`, or (met by a target
/// ship that is an agent, [`crate::traffic::Conduct::Agent`]) the ASV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Thing {
    Obstacle(usize),
    Target(usize),
    Asv,
}

impl Thing {
    /// `"static"` for a static obstacle, `"target"` for a target ship, `"asv"` for the ASV.
    pub fn kind(self) -> &'static str {
        match self {
            Thing::Obstacle(_) => "static",
            Thing::Target(_) => "target",
            Thing::Asv => "asv",
        }
    }

    /// Index among the things of its kind (0 for the ASV).
    pub fn index(self) -> usize {
        match self {
            Thing::Obstacle(i) | Thing::Target(i) => i,
            Thing::Asv => 0,
        }
    }

    /// A short label, `obstacle 0`, `target 1` or `asv`.
    pub fn label(self) -> String {
        match self {
            Thing::Obstacle(i) => format!("obstacle {i}"),
            Thing::Target(i) => format!("target {i}"),
            Thing::Asv => "asv".to_string(),
        }
    }

    /// The vessel it is, in the world's numbering (0 the ASV, `i + 1` target ship `i`); `None`
    /// for a static obstacle.
    pub fn vessel(self) -> Option<usize> {
        match self {
            Thing::Obstacle(_) => None,
            Thing::Target(i) => Some(i + 1),
            Thing::Asv => Some(0),
        }
    }
}

/// Why an episode ended; among several agents ([`crate::traffic::Conduct::Agent`]), also why one
/// agent's part in it ended, the "ASV" of each variant then being that agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndReason {
    /// The ASV touched a bank.
    Grounding,
    /// The ASV hit an obstacle or a ship.
    Collision(Thing),
    /// A target ship hit a static obstacle (with `end_on_target_collision`).
    TargetCollision { target: usize, obstacle: usize },
    /// The ASV reached the downstream end of the reach.
    EndOfReach,
    /// The ASV left the reach upstream (turned back): a failure.
    LeftUpstream,
    /// An agent bound upstream left the reach downstream (turned back): a failure.
    LeftDownstream,
    /// A ferry that is an agent reached its landing (within
    /// [`crate::traffic::AGENT_LANDING_RADIUS`]): its success, as the end of the reach is a
    /// lane ship's. It moors there, a hull the others can still hit.
    Landed,
    /// The time limit ran out.
    TimeLimit,
    /// The task's step limit (`max_steps`) ran out; set by [`crate::task::Task`], never by a world.
    StepLimit,
}

impl Serialize for EndReason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl EndReason {
    /// Every name [`EndReason::name`] gives.
    pub const NAMES: [&str; 9] = [
        "grounding",
        "collision",
        "target-collision",
        "end-of-reach",
        "left-upstream",
        "left-downstream",
        "landed",
        "time-limit",
        "step-limit",
    ];

    /// Name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Grounding => "grounding",
            EndReason::Collision(_) => "collision",
            EndReason::TargetCollision { .. } => "target-collision",
            EndReason::EndOfReach => "end-of-reach",
            EndReason::LeftUpstream => "left-upstream",
            EndReason::LeftDownstream => "left-downstream",
            EndReason::Landed => "landed",
            EndReason::TimeLimit => "time-limit",
            EndReason::StepLimit => "step-limit",
        }
    }
}

/// Something that happened during the episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Time, s.
    pub time: f64,
    pub kind: EventKind,
}

/// The kinds of [`Event`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    AsvGrounding,
    AsvCollision(Thing),
    TargetCollision {
        target: usize,
        obstacle: usize,
    },
    TargetGrounding(usize),
    TargetLeftReach(usize),
    /// A ferry reached its landing.
    TargetMoored(usize),
    /// Target ship `target`, an agent, hit an obstacle or a ship.
    AgentCollision {
        target: usize,
        with: Thing,
    },
}

impl EndReason {
    /// Whether the vessel arrived where it was bound: the end of the reach, or a ferry's
    /// landing.
    pub fn arrived(self) -> bool {
        matches!(self, EndReason::EndOfReach | EndReason::Landed)
    }

    /// Whether it ends the vessel's part by its own failure, cutting off the encounters whose
    /// CPA it did not reach ([`crate::colreg::EncounterRecord::cut_off`]).
    pub fn cuts_off(self) -> bool {
        matches!(
            self,
            EndReason::Grounding | EndReason::Collision(_) | EndReason::LeftUpstream | EndReason::LeftDownstream
        )
    }

    /// Whether the vessel has left the reach: no longer there to meet, see or hit.
    pub fn leaves_reach(self) -> bool {
        matches!(
            self,
            EndReason::EndOfReach | EndReason::LeftUpstream | EndReason::LeftDownstream
        )
    }
}

/// As a record: `time_s`, `kind` (`asv-grounding`, `asv-collision`, `target-collision`,
/// `target-grounding`, `target-left-reach`, `target-moored`, `agent-collision`) and the things
/// involved (`with`, `target`, `obstacle`).
impl Serialize for Event {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("time_s", &self.time)?;
        match self.kind {
            EventKind::AsvGrounding => m.serialize_entry("kind", "asv-grounding")?,
            EventKind::AsvCollision(t) => {
                m.serialize_entry("kind", "asv-collision")?;
                m.serialize_entry("with", &t.label())?;
            }
            EventKind::TargetCollision { target, obstacle } => {
                m.serialize_entry("kind", "target-collision")?;
                m.serialize_entry("target", &target)?;
                m.serialize_entry("obstacle", &obstacle)?;
            }
            EventKind::TargetGrounding(i) => {
                m.serialize_entry("kind", "target-grounding")?;
                m.serialize_entry("target", &i)?;
            }
            EventKind::TargetLeftReach(i) => {
                m.serialize_entry("kind", "target-left-reach")?;
                m.serialize_entry("target", &i)?;
            }
            EventKind::TargetMoored(i) => {
                m.serialize_entry("kind", "target-moored")?;
                m.serialize_entry("target", &i)?;
            }
            EventKind::AgentCollision { target, with } => {
                m.serialize_entry("kind", "agent-collision")?;
                m.serialize_entry("target", &target)?;
                m.serialize_entry("with", &with.label())?;
            }
        }
        m.end()
    }
}

/// Recorded trajectory, one sample per physics step (and the initial state).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub time: Vec<f64>,
    pub asv: Vec<VesselState>,
    /// Station and lateral offset of the ASV, m.
    pub asv_frame: Vec<(f64, f64)>,
    /// Positions of each target ship.
    pub targets: Vec<Vec<Vec2>>,
}

impl Trajectory {
    /// Root-mean-square lateral offset of the ASV over samples whose x lies in `[lo, hi)`,
    /// or `None` when the ASV was never there.
    pub fn rms_offset_over_x(&self, lo: f64, hi: f64) -> Option<f64> {
        let (mut sum, mut n) = (0.0, 0usize);
        for (st, (_, off)) in self.asv.iter().zip(&self.asv_frame) {
            if st.x >= lo && st.x < hi {
                sum += off * off;
                n += 1;
            }
        }
        (n > 0).then(|| (sum / n as f64).sqrt())
    }
}
