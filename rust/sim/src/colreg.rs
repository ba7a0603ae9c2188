//! COLREGs analysis of an episode: for each obstacle, the encounter type, the closest point of
//! approach (CPA), the side the ASV evaded to, and the verdict of each rule that applies.
//!
//! **When an encounter is decided.** At the first instant that either the obstacle comes within
//! the planner's influence range, or, in the river frame, the two would meet within
//! [`DECISION_HORIZON`] (the along-channel gap over the along-channel closing speed) with their
//! tracks laterally overlapping (the lateral gap between the hulls at most [`OVERLAP`]); for a
//! crossing, within the horizon and [`OVERLAP`] at their river-frame closest approach
//! ([`meeting_soon`]). Target ships that keep the rules use the same test. The type is fixed
//! then, so it is decided early (by time to the meeting, not at the planner's
//! range) and stays stable through a bend.
//!
//! **Types in the river frame** (both vessels on the reach; `u` is the along-channel and `c` the
//! across-channel velocity, `s` the station):
//! - `static`: the obstacle moves slower than 0.05 m/s;
//! - `crossing` (Rule 15): the target moves more across the channel than along it, `|c| > |u|`;
//! - `head-on` (Rule 14): they move in opposite directions along the channel;
//! - `overtaking` (Rule 13): the same direction, the target ahead (the ASV closes on it);
//! - `overtaken` (Rule 17 for the ASV): the same direction, the target astern closing on the ASV.
//!
//! **Open-water fallback**, where a vessel is off the reach (relative bearing `β` of the obstacle
//! from the ASV's bow, `β_t` of the ASV from the obstacle's bow, both in (−180°, 180°]):
//! - `static`: the obstacle moves slower than 0.05 m/s;
//! - `overtaking` (the ASV overtakes, Rule 13): the ASV comes from more than 22.5° abaft the
//!   target's beam, `|β_t| > 112.5°`, and closes on it;
//! - `overtaken`: the target comes from more than 22.5° abaft the ASV's beam, `|β| > 112.5°`;
//! - `head-on` (Rule 14): each lies within ±13° of the other's bow, `|β| ≤ 13°` and `|β_t| ≤ 13°`;
//! - `crossing` (Rule 15): anything else.
//!
//! Passing side: at the CPA the obstacle lies on the ASV's port side (`β > 0`) when the ASV
//! evaded to starboard, on its starboard side when it evaded to port.

use crate::geom::{Vec2, cross, heading_of, unit, wrap_angle};
use crate::planner::ObstacleView;
use crate::river::Frame;
use serde::{Deserialize, Serialize};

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
/// Time within which the two, holding their present courses and speeds, would come closer than
/// the safety gap `d_0`, from which an encounter is in extremis, s: from then on the stand-on
/// vessel must act too (Rule 17(b)), so its departures no longer count against standing on.
pub const EXTREMIS_TIME: f64 = 15.0;

/// One vessel or obstacle as the encounter analysis sees it at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    pub position: Vec2,
    /// Velocity over ground, m/s.
    pub velocity: Vec2,
    /// Heading, rad.
    pub heading: f64,
    pub radius: f64,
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

    /// Along-channel and across-channel velocity (positive downstream, to port).
    fn channel_velocity(&self, f: &Frame) -> (f64, f64) {
        let t = f.tangent;
        (self.velocity.dot(t), cross(t, self.velocity))
    }
}

/// The unit course over ground of `v` (its heading when it barely moves).
pub fn course_of(v: &Seen) -> Vec2 {
    course(v.velocity, v.heading)
}

/// [`course_of`] a vessel with this velocity over ground and heading.
fn course(velocity: Vec2, heading: f64) -> Vec2 {
    if velocity.length() > STATIC_SPEED {
        velocity.normalize_or_zero()
    } else {
        unit(heading)
    }
}

/// What the verdicts read of a vessel at the CPA: its position, velocity over ground and
/// heading (a [`Seen`] without its river frame, which is most of its size).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fix {
    position: Vec2,
    velocity: Vec2,
    heading: f64,
}

impl Fix {
    fn of(v: &Seen) -> Fix {
        Fix {
            position: v.position,
            velocity: v.velocity,
            heading: v.heading,
        }
    }
}

/// Who caused a collision, under the rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fault {
    /// The ASV: every collision but being run down while standing on.
    Own,
    /// The other vessel: the ASV was the stand-on vessel (being overtaken, Rules 13 and 17, or
    /// crossing with the other on its port side, Rules 15 and 17) and stood on.
    Other,
}

/// The type of the encounter between `own` and `ob` in the river frame, or `None` when either
/// is off the reach.
pub fn classify_in_river(own: &Seen, ob: &Seen) -> Option<Encounter> {
    if ob.velocity.length() < STATIC_SPEED {
        return Some(Encounter::Static);
    }
    let (fo, ft) = (own.frame?, ob.frame?);
    let (u_own, _) = own.channel_velocity(&fo);
    let (u_ob, c_ob) = ob.channel_velocity(&ft);
    if c_ob.abs() > u_ob.abs() {
        return Some(Encounter::Crossing);
    }
    if u_own * u_ob < 0.0 {
        return Some(Encounter::HeadOn);
    }
    let ahead = (ft.s - fo.s) * u_own.signum() > 0.0;
    Some(if ahead {
        Encounter::Overtaking
    } else {
        Encounter::Overtaken
    })
}

/// Whether, in the river frame, `own` and `ob` would meet within [`DECISION_HORIZON`] with
/// overlapping tracks. Along the channel: the along-channel gap closes within the horizon and
/// the lateral gap between the hulls is at most [`OVERLAP`]. Where either moves more across the
/// channel than along it (a crossing), also: their stations and offsets, moving straight at
/// their channel velocities, come within [`OVERLAP`] of each other within the horizon.
// Inlined into the records' update, as the probes' `nearest_segment` is.
#[inline(always)]
pub fn meeting_soon(own: &Seen, ob: &Seen) -> bool {
    let (Some(fo), Some(ft)) = (&own.frame, &ob.frame) else {
        return false;
    };
    let gap = ft.s - fo.s;
    let radii = own.radius + ob.radius;
    // Too far apart along the channel to meet within the horizon whichever way they head, the
    // test that settles most encounters while they are far off. Both tests below need
    // `|gap| ≤ w·DECISION_HORIZON + radii + OVERLAP`, with `w` the along-channel closing speed or
    // the river-frame relative speed, each at most `|v_own| + |v_ob| ≤ √(2(|v_own|² + |v_ob|²))`
    // (the frames' axes are unit vectors); the factor `1 + 1e-9` covers their rounding, so this
    // returns false only where they would.
    let reach = (gap.abs() - radii - OVERLAP) / DECISION_HORIZON;
    if reach > 0.0
        && reach * reach > 2.0 * (own.velocity.length_squared() + ob.velocity.length_squared()) * (1.0 + 1e-9)
    {
        return false;
    }
    meets_within_horizon(own, fo, ob, ft, gap, radii)
}

/// The tests of [`meeting_soon`] for two vessels on the reach, in frames `fo` and `ft`, `gap`
/// apart along the channel, their hulls' radii summing to `radii`.
fn meets_within_horizon(own: &Seen, fo: &Frame, ob: &Seen, ft: &Frame, gap: f64, radii: f64) -> bool {
    let (u_own, c_own) = own.channel_velocity(fo);
    let (u_ob, c_ob) = ob.channel_velocity(ft);
    // Along-channel closing speed: positive when the along-channel gap shrinks.
    let closing = (u_own - u_ob) * gap.signum();
    let lateral = (ft.offset - fo.offset).abs() - radii;
    if closing > 1e-3 && gap.abs() / closing <= DECISION_HORIZON && lateral <= OVERLAP {
        return true;
    }
    if c_own.abs() <= u_own.abs() && c_ob.abs() <= u_ob.abs() {
        return false;
    }
    let d = Vec2::new(gap, ft.offset - fo.offset);
    let v = Vec2::new(u_ob - u_own, c_ob - c_own);
    let vv = v.length_squared();
    if vv < 1e-6 {
        return false;
    }
    let t = -d.dot(v) / vv;
    t > 0.0 && t <= DECISION_HORIZON && (d + v * t).length() - radii <= OVERLAP
}

/// Speed below which an obstacle counts as static, m/s.
pub const STATIC_SPEED: f64 = 0.05;
/// Half-width of the head-on sector, rad (13°).
pub const HEAD_ON_SECTOR: f64 = 13.0 * std::f64::consts::PI / 180.0;
/// Bearing beyond which a vessel comes from abaft the other's beam, rad (112.5°).
pub const ABAFT_BEAM: f64 = 112.5 * std::f64::consts::PI / 180.0;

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

/// The side the ASV evaded to.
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

/// Relative bearing of `to` seen from `from` with heading `course`, in (−π, π].
pub fn relative_bearing(from: Vec2, course: f64, to: Vec2) -> f64 {
    wrap_angle(heading_of(to - from) - course)
}

/// Classifies the encounter between the ASV (`own_*`) and an obstacle (`ob_*`); courses are the
/// directions of the velocities over ground.
pub fn classify(own_pos: Vec2, own_vel: Vec2, ob_pos: Vec2, ob_vel: Vec2) -> Encounter {
    if ob_vel.length() < STATIC_SPEED {
        return Encounter::Static;
    }
    let own_course = heading_of(own_vel);
    let ob_course = heading_of(ob_vel);
    let beta = relative_bearing(own_pos, own_course, ob_pos);
    let beta_t = relative_bearing(ob_pos, ob_course, own_pos);
    let closing = (own_vel - ob_vel).dot(ob_pos - own_pos) > 0.0;
    if beta_t.abs() > ABAFT_BEAM && closing {
        Encounter::Overtaking
    } else if beta.abs() > ABAFT_BEAM {
        Encounter::Overtaken
    } else if beta.abs() <= HEAD_ON_SECTOR && beta_t.abs() <= HEAD_ON_SECTOR {
        Encounter::HeadOn
    } else {
        Encounter::Crossing
    }
}

/// Running record of the ASV's approach to one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterRecord {
    /// Encounter type, fixed when the encounter is decided (or at the CPA if it never was).
    pub encounter: Option<Encounter>,
    /// When the encounter was decided (see the module docs), s.
    pub decided_at: Option<f64>,
    /// The ASV's lateral offset at the decision, m: the track it stands on or departs from.
    pub track_offset: f64,
    /// Largest departure from that track up to the CPA, m.
    pub departure_at_cpa: f64,
    /// Largest departure from that track up to the moment the encounter was first in extremis
    /// (see [`EXTREMIS_TIME`]), m.
    pub departure_at_extremis: Option<f64>,
    /// The safety gap `d_0` between the hulls, m (the planner's; for the extremis test).
    pub safe_gap: f64,
    /// Largest departure from that track so far, m.
    departure: f64,
    /// First time after the decision that the ASV departed [`ACTION_THRESHOLD`] from its track.
    pub action_at: Option<f64>,
    /// In a crossing: the target was on the ASV's starboard side at the decision, so the ASV
    /// gives way (Rule 15).
    pub give_way: bool,
    /// For a static obstacle: too little water between it and the starboard bank for the hull
    /// plus `d_0`, so passing to port is the correct departure (Rule 2(b)). Set by the world.
    pub starboard_blocked: bool,
    /// Whether the obstacle is within the planner's influence range: now, when the last update
    /// settled (see [`EncounterRecord::update`]; the world settles on the last physics step of
    /// each control period and on the one that ends the episode).
    pub in_influence: bool,
    /// The gap between the hulls now, m.
    pub gap: f64,
    /// The CPA is behind: the gap has grown [`PASSED_MARGIN`] past its minimum since.
    pub passed_cpa: bool,
    /// Time of first entry into the influence range, s.
    pub entered_at: Option<f64>,
    /// Smallest gap between the hulls so far, m.
    pub min_distance: f64,
    /// Time of that smallest gap, s.
    pub cpa_time: f64,
    /// The two as seen at the CPA, from which the side, the open-water type and whether the ASV
    /// was astern are judged when asked (not every physics step of an approach).
    at_cpa: Option<(Fix, Fix)>,
}

impl Default for EncounterRecord {
    fn default() -> Self {
        EncounterRecord {
            encounter: None,
            decided_at: None,
            track_offset: 0.0,
            departure_at_cpa: 0.0,
            departure_at_extremis: None,
            safe_gap: crate::planner::ApfParams::default().d_0,
            departure: 0.0,
            action_at: None,
            give_way: false,
            starboard_blocked: false,
            in_influence: false,
            gap: f64::INFINITY,
            passed_cpa: false,
            entered_at: None,
            min_distance: f64::INFINITY,
            cpa_time: 0.0,
            at_cpa: None,
        }
    }
}

impl EncounterRecord {
    /// A record with nothing seen yet, judged with the safety gap `d_0`.
    pub fn new(d_0: f64) -> Self {
        EncounterRecord {
            safe_gap: d_0,
            ..EncounterRecord::default()
        }
    }

    /// Updates the record with the state at time `t`; `in_influence` tells whether the
    /// planner's field acts on the ASV from this obstacle now. It is asked only where its answer
    /// counts: until the range is first entered (entering decides the encounter), and when
    /// `settle` marks an instant whose [`EncounterRecord::in_influence`] is read afterwards (the
    /// world's last physics step of a control period, or the one that ended the episode);
    /// otherwise that field keeps its last answer. `ob.frame` is read only while the encounter
    /// is undecided.
    pub fn update(&mut self, t: f64, own: &Seen, ob: &Seen, settle: bool, in_influence: impl FnOnce() -> bool) {
        let asked = settle || self.entered_at.is_none();
        let in_influence = asked && in_influence();
        if asked {
            self.in_influence = in_influence;
        }
        if self.decided_at.is_none() && (in_influence || meeting_soon(own, ob)) {
            self.encounter = Some(
                classify_in_river(own, ob)
                    .unwrap_or_else(|| classify(own.position, own.velocity, ob.position, ob.velocity)),
            );
            self.decided_at = Some(t);
            self.track_offset = own.frame.map_or(0.0, |f| f.offset);
            self.give_way = relative_bearing(own.position, own.heading, ob.position) < 0.0;
        }
        if in_influence && self.entered_at.is_none() {
            self.entered_at = Some(t);
        }
        if self.decided_at.is_some()
            && let Some(f) = own.frame
        {
            let dep = (f.offset - self.track_offset).abs();
            self.departure = self.departure.max(dep);
            if self.action_at.is_none() && dep > ACTION_THRESHOLD {
                self.action_at = Some(t);
            }
        }
        let gap = (ob.position - own.position).length() - own.radius - ob.radius;
        self.gap = gap;
        if self.departure_at_extremis.is_none() && self.decided_at.is_some() && self.in_extremis(own, ob) {
            self.departure_at_extremis = Some(self.departure);
        }
        if gap > self.min_distance + PASSED_MARGIN {
            self.passed_cpa = true;
        }
        if gap < self.min_distance {
            self.passed_cpa = false;
            self.min_distance = gap;
            self.cpa_time = t;
            self.at_cpa = Some((Fix::of(own), Fix::of(ob)));
            self.departure_at_cpa = self.departure;
        }
    }

    /// Side the ASV evaded to, judged at the CPA: starboard when the other lay on its port side
    /// (starboard before any CPA).
    pub fn evaded_to(&self) -> Side {
        match self.at_cpa {
            Some((own, ob)) if cross(unit(own.heading), ob.position - own.position) <= 0.0 => Side::Port,
            _ => Side::Starboard,
        }
    }

    /// In a crossing: at the CPA the ASV was astern of the other, along the other's course over
    /// ground (it did not cross ahead).
    pub fn astern_at_cpa(&self) -> bool {
        self.at_cpa
            .is_some_and(|(own, ob)| (own.position - ob.position).dot(course(ob.velocity, ob.heading)) < 0.0)
    }

    /// The other vessel has left the reach: nothing is near any more. An encounter it left
    /// before its CPA stays incomplete and is not judged.
    pub fn left_reach(&mut self) {
        self.gap = f64::INFINITY;
        self.in_influence = false;
    }

    /// The encounter type: at the decision, or at the CPA when it was never decided.
    pub fn encounter_type(&self) -> Encounter {
        self.encounter.unwrap_or_else(|| match self.at_cpa {
            Some((own, ob)) => classify(own.position, own.velocity, ob.position, ob.velocity),
            None => Encounter::Static,
        })
    }

    /// Passed without a collision and without a near miss: the gap never fell below `d_0`.
    pub fn safe(&self, d_0: f64) -> bool {
        self.min_distance >= d_0
    }

    /// Whether the two, on their present courses and speeds, would come closer than the safety
    /// gap within [`EXTREMIS_TIME`].
    fn in_extremis(&self, own: &Seen, ob: &Seen) -> bool {
        let d = ob.position - own.position;
        let v = ob.velocity - own.velocity;
        let vv = v.length_squared();
        let t = if vv > 0.0 {
            (-d.dot(v) / vv).clamp(0.0, EXTREMIS_TIME)
        } else {
            0.0
        };
        (d + v * t).length() - own.radius - ob.radius < self.safe_gap
    }

    /// Whether the ASV kept its track (within [`STAND_ON_TOLERANCE`]) up to the CPA, or up to the
    /// moment the encounter was in extremis if that came first (Rule 17(b) then asks it to act).
    pub fn stood_on(&self) -> bool {
        self.departure_at_cpa
            .min(self.departure_at_extremis.unwrap_or(f64::INFINITY))
            <= STAND_ON_TOLERANCE
    }

    /// Whether the ASV is the stand-on vessel of this encounter: being overtaken, or crossing
    /// with the other on its port side (Rules 13, 15 and 17).
    pub fn stand_on_role(&self) -> bool {
        let kind = self.encounter_type();
        kind == Encounter::Overtaken || kind == Encounter::Crossing && !self.give_way
    }

    /// Whether the ASV must stand on now: the encounter decided with the ASV the stand-on
    /// vessel, the other still in the reach, and neither the CPA nor extremis reached yet (until
    /// then Rule 17(a) holds it to its course, ahead of Rule 9's starboard side).
    pub fn standing_on(&self) -> bool {
        self.decided_at.is_some()
            && self.stand_on_role()
            && !self.passed_cpa
            && self.min_distance > 0.0
            && self.departure_at_extremis.is_none()
            && self.gap.is_finite()
    }

    /// Whether the encounter is over and can be judged: decided, and its CPA passed or a
    /// collision with this obstacle (an encounter the episode cut off before its CPA is not).
    pub fn complete(&self) -> bool {
        self.decided_at.is_some() && (self.passed_cpa || self.min_distance <= 0.0)
    }

    /// The verdict of each rule that applies to this encounter (`None` where none does, and for
    /// all rules while the encounter is not [`EncounterRecord::complete`]).
    pub fn verdicts(&self, d_0: f64) -> Verdicts {
        let safe = self.safe(d_0);
        let kind = self.encounter_type();
        let decided = self.complete();
        let when = |k: Encounter, v: bool| (decided && kind == k).then_some(v);
        // The give-way vessel passes astern; the stand-on vessel holds its track until in
        // extremis; safely either way (a collision it stood on for is the other's fault).
        let crossing_kept = safe
            && if self.give_way {
                self.astern_at_cpa()
            } else {
                self.stood_on()
            };
        let stand_on = self.stand_on_role();
        Verdicts {
            rule_14: when(Encounter::HeadOn, safe && self.evaded_to() == Side::Starboard),
            rule_13: when(Encounter::Overtaking, safe),
            rule_17: when(Encounter::Overtaken, safe && self.stood_on()),
            rule_15: when(Encounter::Crossing, crossing_kept),
            rule_2b: (decided && kind == Encounter::Static && self.starboard_blocked).then_some(safe),
            fault: (self.min_distance <= 0.0).then(|| {
                if stand_on && self.stood_on() {
                    Fault::Other
                } else {
                    Fault::Own
                }
            }),
            // Rule 8 asks early action of a vessel that must act: not of a stand-on vessel.
            action_lead: if decided && !stand_on {
                self.action_at.map(|a| self.cpa_time - a).filter(|l| *l >= 0.0)
            } else {
                None
            },
        }
    }
}

/// The rules' verdicts on one encounter: `Some(true)` kept, `Some(false)` broken, `None` where
/// the rule does not apply. A collision or a near miss (a gap under `d_0`) never keeps a rule
/// that asks for a safe passage.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Verdicts {
    /// Head-on: passed port to port, safely.
    pub rule_14: Option<bool>,
    /// Overtaking: kept clear (safe passage); the side is free.
    pub rule_13: Option<bool>,
    /// Being overtaken: stood on (kept the track within 5 m up to the CPA, or until in
    /// extremis), safely.
    pub rule_17: Option<bool>,
    /// Crossing: gave way by passing astern of a target on the own starboard side, or stood on
    /// for one on the port side; safely either way.
    pub rule_15: Option<bool>,
    /// A static obstacle with the starboard passage blocked: passed safely, on either side.
    pub rule_2b: Option<bool>,
    /// Who caused a collision (`None` without one).
    pub fault: Option<Fault>,
    /// Rule 8: time from the first evasive departure from the track to the CPA, s, for the
    /// encounters where the ASV must act (all but being overtaken and standing on in a crossing).
    pub action_lead: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vessel of radius 1 heading along its velocity, off any river.
    fn seen(position: Vec2, velocity: Vec2) -> Seen {
        Seen {
            position,
            velocity,
            heading: 0.0,
            radius: 1.0,
            frame: None,
        }
    }

    #[test]
    fn classification_of_textbook_geometries() {
        let own = Vec2::ZERO;
        let v = Vec2::new(2.5, 0.0);
        assert_eq!(classify(own, v, Vec2::new(40.0, 1.0), Vec2::ZERO), Encounter::Static);
        assert_eq!(
            classify(own, v, Vec2::new(40.0, 2.0), Vec2::new(-1.5, 0.0)),
            Encounter::HeadOn
        );
        assert_eq!(
            classify(own, v, Vec2::new(40.0, 2.0), Vec2::new(0.7, 0.0)),
            Encounter::Overtaking
        );
        assert_eq!(
            classify(own, v, Vec2::new(-40.0, 2.0), Vec2::new(4.0, 0.0)),
            Encounter::Overtaken
        );
        assert_eq!(
            classify(own, v, Vec2::new(40.0, 40.0), Vec2::new(0.0, -2.0)),
            Encounter::Crossing
        );
    }

    #[test]
    fn passing_side_at_cpa() {
        // Obstacle passes on the ASV's port side: the ASV evaded to starboard.
        let mut rec = EncounterRecord::default();
        for k in 0..100 {
            let t = k as f64;
            let own = Vec2::new(t, 0.0);
            rec.update(
                t,
                &seen(own, Vec2::new(1.0, 0.0)),
                &seen(Vec2::new(50.0, 6.0), Vec2::ZERO),
                true,
                || false,
            );
        }
        assert_eq!(rec.evaded_to(), Side::Starboard);
        assert_eq!(rec.cpa_time, 50.0);
        assert!((rec.min_distance - 4.0).abs() < 1e-12);
        assert_eq!(rec.encounter_type(), Encounter::Static);
        // Never within the influence range, off any river: never decided.
        assert_eq!(rec.decided_at, None);
    }

    #[test]
    fn decided_on_entering_the_influence_range() {
        let mut rec = EncounterRecord::default();
        for k in 0..100 {
            let t = k as f64;
            let own = Vec2::new(t, 0.0);
            let inside = (30.0..60.0).contains(&t);
            rec.update(
                t,
                &seen(own, Vec2::new(1.0, 0.0)),
                &seen(Vec2::new(50.0, -6.0), Vec2::ZERO),
                true,
                || inside,
            );
            if t < 30.0 {
                assert_eq!(rec.decided_at, None, "t = {t}");
            }
        }
        assert_eq!(rec.decided_at, Some(30.0));
        assert_eq!(rec.encounter_type(), Encounter::Static);
        assert_eq!(rec.evaded_to(), Side::Port);
    }

    #[test]
    fn the_influence_range_is_asked_at_every_instant_a_record_hangs_on_it() {
        // On a straight reach along x: decided at once (closing along the channel within the
        // horizon, tracks overlapping), entering the influence range at t = 33 and leaving it at
        // t = 47, with `settle` only every tenth instant.
        let framed = |position: Vec2, velocity: Vec2| Seen {
            frame: Some(Frame {
                s: position.x,
                offset: position.y,
                tangent_heading: 0.0,
                tangent: Vec2::X,
                half_left: 100.0,
                half_right: 100.0,
            }),
            ..seen(position, velocity)
        };
        let mut rec = EncounterRecord::default();
        let (mut asked, mut kept) = (Vec::new(), false);
        for k in 0..60 {
            let t = k as f64;
            let inside = (33.0..47.0).contains(&t);
            if k % 10 == 0 || k <= 33 {
                kept = inside;
            }
            rec.update(
                t,
                &framed(Vec2::new(t, 0.0), Vec2::new(1.0, 0.0)),
                &framed(Vec2::new(80.0, 6.0), Vec2::ZERO),
                k % 10 == 0,
                || {
                    asked.push(k);
                    inside
                },
            );
            assert_eq!(rec.in_influence, kept, "t = {t}");
        }
        assert_eq!(rec.decided_at, Some(0.0));
        assert_eq!(rec.entered_at, Some(33.0));
        // Until the entry every instant, then only the settling ones.
        let expected: Vec<i32> = (0..=33).chain([40, 50]).collect();
        assert_eq!(asked, expected);
    }

    /// The far-off test of [`meeting_soon`] answers only where its full tests would: on random
    /// pairs on the reach (speeds to 6 m/s, headings along the channel either way or anywhere,
    /// the channel's direction differing between the two frames as in a bend, stations up to
    /// 1.2 km apart), many of them meeting just inside the horizon.
    #[test]
    fn the_far_off_test_of_meeting_soon_agrees_with_its_full_tests() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let (mut far, mut met, mut met_far) = (0, 0, 0);
        for k in 0..200_000 {
            let channel: f64 = rng.random_range(-3.0..3.0);
            let vessel = |rng: &mut rand_pcg::Pcg64Mcg, s: f64, offset: f64| {
                let tangent_heading = channel + if k % 2 == 0 { 0.0 } else { rng.random_range(-0.5..0.5) };
                let along = if rng.random_bool(0.5) {
                    0.0
                } else {
                    std::f64::consts::PI
                };
                let heading = tangent_heading
                    + if k % 3 == 0 {
                        rng.random_range(-3.2..3.2)
                    } else {
                        along + rng.random_range(-0.1..0.1)
                    };
                Seen {
                    position: Vec2::new(s, offset),
                    velocity: unit(heading) * rng.random_range(0.0..6.0),
                    heading,
                    radius: rng.random_range(0.5..10.0),
                    frame: Some(Frame {
                        s,
                        offset,
                        tangent_heading,
                        tangent: unit(tangent_heading),
                        half_left: 100.0,
                        half_right: 100.0,
                    }),
                }
            };
            let (offset, s) = (rng.random_range(-60.0..60.0), rng.random_range(-1200.0..1200.0));
            let own = vessel(&mut rng, 0.0, offset);
            let offset = rng.random_range(-60.0..60.0);
            let ob = vessel(&mut rng, s, offset);
            let (fo, ft) = (own.frame.unwrap(), ob.frame.unwrap());
            let (gap, radii) = (ft.s - fo.s, own.radius + ob.radius);
            let full = meets_within_horizon(&own, &fo, &ob, &ft, gap, radii);
            assert_eq!(meeting_soon(&own, &ob), full, "{own:?} {ob:?}");
            // Beyond what the fastest of them could close alone: only the far-off test's bound
            // (the sum of the speeds) allows meeting there.
            let beyond =
                gap.abs() - radii - OVERLAP > DECISION_HORIZON * own.velocity.length().max(ob.velocity.length());
            far += usize::from(beyond);
            met += usize::from(full);
            met_far += usize::from(full && beyond);
        }
        assert!(far > 20_000 && met > 5_000 && met_far > 500, "{far} {met} {met_far}");
    }
}
