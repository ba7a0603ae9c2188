//! COLREGs analysis of an episode: for each obstacle, the encounter type, the closest point of
//! approach (CPA), the side the ASV evaded to, and the verdict of each rule that applies.
//!
//! - [`classify`](mod@classify): what an encounter is and who gives way, in the river frame (with an
//!   open-water fallback), and when two vessels would meet soon;
//! - [`record`]: the running record of the ASV's approach to one obstacle, updated every
//!   physics step;
//! - [`verdicts`]: the rules' verdicts, graded scores and fault, read off a record.
//!
//! The rules are judged so that no simple behaviour games them (the project's design, §7.1,
//! after B. Woerner, M. R. Benjamin, M. Novitzky and J. J. Leonard, "Quantifying protocol
//! evaluation for autonomous collision avoidance", *Autonomous Robots* 43, 2019; and "Safety and
//! COLREG evaluation for marine collision avoidance algorithms", *Ocean Engineering*, 2023):
//! a rule applies only where there was a risk of collision ([`RISK_CLEARANCE`] on the vessels'
//! intended tracks); an action counts only if it is readily apparent ([`ACTION_THRESHOLD`]) and
//! lawful or opening the predicted CPA; the stand-on vessel's duty has the three phases of Rule
//! 17, judged with the ASV on the track it decided on, so that it cannot create them itself;
//! and a collision's fault is the ASV's own, shared or the other's ([`Fault`]).

pub mod classify;
pub mod record;
pub mod verdicts;

pub use classify::{
    ChannelTrack, classify, classify_in_river, course_of, gives_way_in_crossing, meeting_soon, predicted_cpa,
    relative_bearing,
};
pub use record::{Duty, EncounterRecord};
pub use verdicts::Verdicts;

use crate::geom::{Vec2, cross};
use crate::planners::ObstacleView;
use crate::river::Frame;
use serde::{Deserialize, Serialize};

/// Version of the rules' verdicts: raised with every change to what a verdict, a score or a
/// fault means, so that results scored by different versions are never compared. 2: fault own,
/// shared or other; river-frame crossing roles; aspect from the heading; the entry criterion of
/// Rules 8 and 14; the graded Rule 8; Rule 17's three phases; encounters cut off by the ASV's own
/// crash judged. 3: Rule 9 falls from 1 at the starboard limit to 0 at the bank, and an episode
/// that ends aground scores Rule 9 0; Rule 8 credits only an action that passes safely (8(d)).
pub const VERDICTS_VERSION: u32 = 3;

/// Time to the meeting, in the river frame, within which an encounter is decided, s.
pub const DECISION_HORIZON: f64 = 120.0;
/// Largest lateral gap between the hulls at which two tracks count as overlapping, m.
pub const OVERLAP: f64 = 30.0;
/// Largest lateral departure from its track at the decision for a vessel that stands on, m.
pub const STAND_ON_TOLERANCE: f64 = 5.0;
/// Lateral departure from the track at the decision that counts as evasive action, m: the
/// most a vessel that stands on may depart ([`STAND_ON_TOLERANCE`]), so that the tracking error
/// of balance control in a bend (about 2 m) is not taken for an action (Rule 8 asks for action
/// "large enough to be readily apparent").
pub const ACTION_THRESHOLD: f64 = STAND_ON_TOLERANCE;
/// Growth of the gap past its minimum after which the CPA counts as passed, m.
pub const PASSED_MARGIN: f64 = 5.0;
/// Predicted gap between the hulls at the CPA, on the vessels' intended tracks (the ASV on the
/// track it decided on, the other as it moves), below which there is a risk of collision, m:
/// the entry criterion of Rules 8 and 14 and of the stand-on vessel's Rule 17(a)(ii). Two
/// thirds of the clearance a give-way target plans for ([`crate::traffic::GIVE_WAY_CLEARANCE`]),
/// so that a ship which has given way is seen to have.
pub const RISK_CLEARANCE: f64 = 10.0;
/// How far ahead the risk of collision is predicted, s.
pub const RISK_HORIZON: f64 = 2.0 * DECISION_HORIZON;
/// Time to the predicted CPA at which a give-way vessel that still leaves a risk of collision
/// has visibly not taken the action the rules ask: from then on the stand-on vessel may act to
/// avoid collision by her manoeuvre alone (Rule 17(a)(ii)), by a departure that opens the
/// predicted CPA, s.
pub const MAY_ACT_TIME: f64 = 60.0;
/// Time within which the give-way vessel, with the ASV on the track it decided on, would come
/// closer than the safety gap `d_0`, from which an encounter is in extremis, s: from then on the
/// stand-on vessel shall act (Rule 17(b)).
pub const EXTREMIS_TIME: f64 = 15.0;
/// How long the extremis prediction must hold without a break before it counts, s: a moment's
/// yaw of the other ship does not make an extremis.
pub const EXTREMIS_DWELL: f64 = 1.0;
/// Change of the predicted gap at the CPA by which a departure from the track counts as opening
/// (or closing) it, m.
pub const CPA_CHANGE: f64 = 2.0;
/// Speed below which a vessel's course over ground is taken from its heading, m/s.
pub const STATIC_SPEED: f64 = 0.05;
/// Half-width of the head-on sector, rad (13°).
pub const HEAD_ON_SECTOR: f64 = 13.0 * std::f64::consts::PI / 180.0;
/// Bearing beyond which a vessel comes from abaft the other's beam, rad (112.5°).
pub const ABAFT_BEAM: f64 = 112.5 * std::f64::consts::PI / 180.0;

/// One vessel or obstacle as the encounter analysis sees it at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    pub position: Vec2,
    /// Velocity over ground, m/s.
    pub velocity: Vec2,
    /// Heading, rad: its course through the water, from which its aspect is judged.
    pub heading: f64,
    pub radius: f64,
    /// Whether it is under way (a vessel making way; not a static obstacle, a moored ferry or a
    /// ship that has stopped).
    pub under_way: bool,
    /// Its place in the river frame, when it lies on the reach.
    pub frame: Option<Frame>,
}

impl Seen {
    /// This vessel or obstacle as a planner sees an obstacle (no passage blocked beside it).
    pub fn view(&self) -> ObstacleView {
        ObstacleView {
            position: self.position,
            velocity: self.velocity,
            radius: self.radius,
            starboard_blocked: false,
        }
    }

    /// Along-channel and across-channel velocity over ground (positive downstream, to port).
    pub fn channel_velocity(&self, f: &Frame) -> (f64, f64) {
        let t = f.tangent;
        (self.velocity.dot(t), cross(t, self.velocity))
    }
}

/// Who caused a collision, under the rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fault {
    /// The ASV: every collision in which it had to keep out of the way, and one it stood on for
    /// but made worse (a departure before the rules allowed it, or one closing the CPA).
    Own,
    /// Both: the ASV was the stand-on vessel and kept its course lawfully, but did not take the
    /// action Rule 17(b) asks once in extremis (a departure opening the predicted CPA, not to
    /// port for a vessel crossing from port).
    Shared,
    /// The other vessel: the ASV was the stand-on vessel, kept its course lawfully and acted in
    /// extremis.
    Other,
}

/// The kind of encounter with one obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Encounter {
    Static,
    HeadOn,
    Overtaking,
    Overtaken,
    Crossing,
}

impl Encounter {
    /// Name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Encounter::Static => "static",
            Encounter::HeadOn => "head-on",
            Encounter::Overtaking => "overtaking",
            Encounter::Overtaken => "overtaken",
            Encounter::Crossing => "crossing",
        }
    }
}

/// The side the ASV evaded or altered course to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    Port,
    Starboard,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Port => "port",
            Side::Starboard => "starboard",
        }
    }
}
