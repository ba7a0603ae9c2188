//! The running record of the ASV's approach to one obstacle, updated every physics step: when
//! the encounter was decided and as what, the track the ASV then held, its departures from it
//! and their effect on the predicted CPA, the stand-on phases of Rule 17, and the CPA itself.

use super::classify::{ChannelTrack, classify, classify_in_river, course, gives_way_in_crossing, meeting_soon};
use super::{
    ACTION_THRESHOLD, CPA_CHANGE, EXTREMIS_DWELL, EXTREMIS_TIME, Encounter, MAY_ACT_TIME, PASSED_MARGIN,
    RISK_CLEARANCE, RISK_HORIZON, STAND_ON_TOLERANCE, Seen, Side, predicted_cpa,
};
use crate::geom::{Vec2, cross, unit};

/// What the verdicts read of a vessel at the CPA: its position, velocity over ground and
/// heading (a [`Seen`] without its river frame, which is most of its size).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fix {
    position: Vec2,
    velocity: Vec2,
    heading: f64,
    under_way: bool,
}

impl Fix {
    fn of(v: &Seen) -> Fix {
        Fix {
            position: v.position,
            velocity: v.velocity,
            heading: v.heading,
            under_way: v.under_way,
        }
    }

    fn seen(&self) -> Seen {
        Seen {
            position: self.position,
            velocity: self.velocity,
            heading: self.heading,
            radius: 0.0,
            under_way: self.under_way,
            frame: None,
        }
    }
}

/// What one vessel of an encounter must do towards the other (see
/// [`EncounterRecord::other_duty`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Duty {
    GiveWay,
    StandOn,
    None,
}

/// The stand-on vessel's conduct under Rule 17, judged with the ASV on the track it decided on
/// (so that its own manoeuvres cannot change which phase it is in): (a)(i) keep course and speed;
/// (a)(ii) it *may* act, once the give-way vessel has visibly not acted ([`MAY_ACT_TIME`]);
/// (b) it *shall* act in extremis ([`EXTREMIS_TIME`], held for [`EXTREMIS_DWELL`]); (c) in a
/// crossing, not by a turn to port.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StandOn {
    /// When it might first act under Rule 17(a)(ii), s.
    pub may_act_at: Option<f64>,
    /// When the encounter was first in extremis, s.
    pub extremis_at: Option<f64>,
    /// Since when the extremis prediction has held without a break, s.
    extremis_since: Option<f64>,
    /// Largest departure from the track before it might act, m: above [`STAND_ON_TOLERANCE`]
    /// it did not keep its course.
    pub departure_before: f64,
    /// Once it might act, it departed from the track so as to close the predicted CPA below the
    /// safety gap.
    pub closed: bool,
    /// In a crossing, it departed to port (Rule 17(c)).
    pub to_port: bool,
    /// In extremis, it departed so as to open the predicted CPA by [`CPA_CHANGE`] (not to port
    /// in a crossing): the action of Rule 17(b).
    pub aided: bool,
    /// Whether it was still so departing at the last instant judged (the CPA, or the
    /// collision): what the fault of a collision asks, so that a wiggle and back is no aid.
    pub aiding: bool,
    /// It departed from the track while another encounter required it to act (a ship it gives
    /// way to, an obstacle ahead): a conflict of duties, in which the departure is no breach of
    /// this one.
    pub conflict: bool,
}

impl StandOn {
    /// Whether the rules of this encounter allow it to depart from its track now.
    pub fn may_act(&self) -> bool {
        self.may_act_at.is_some() || self.extremis_at.is_some()
    }

    /// Kept course and speed until it might act, and acted lawfully since.
    pub fn lawful(&self) -> bool {
        self.departure_before <= STAND_ON_TOLERANCE && !self.closed && !self.to_port
    }
}

/// Running record of the ASV's approach to one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterRecord {
    /// Encounter type, fixed when the encounter is decided (or at the CPA if it never was).
    pub encounter: Option<Encounter>,
    /// When the encounter was decided (see [`super::classify`]), s.
    pub decided_at: Option<f64>,
    /// The ASV's lateral offset at the decision, m: the track it stands on or departs from.
    pub track_offset: f64,
    /// The ASV's along-channel speed over ground at the decision, m/s (positive downstream):
    /// with [`EncounterRecord::track_offset`], the track its departures are measured against.
    pub track_speed: f64,
    /// The safety gap `d_0` between the hulls, m (the planner's; for the extremis test).
    pub safe_gap: f64,
    /// First time after the decision that the ASV departed [`ACTION_THRESHOLD`] from its track.
    pub action_at: Option<f64>,
    /// The side of that first departure.
    pub action_side: Option<Side>,
    /// Whether the ASV gave up that first departure (came back within [`ACTION_THRESHOLD`] of
    /// the track, or crossed it) while the track still held a risk of collision ahead (the
    /// predicted CPA still to come): a jink and back, not an action.
    pub action_dropped: bool,
    /// Whether that first departure opened the predicted CPA by [`CPA_CHANGE`] against the
    /// track (where both were on the reach).
    pub action_opened: bool,
    /// There was a risk of collision: at some instant between the decision and the CPA, with the
    /// ASV on its track and the other on its intended track (its lane, or its crossing), the
    /// predicted gap at the CPA was below [`RISK_CLEARANCE`].
    pub risk: bool,
    /// The ASV made a close-quarters situation itself: where its track held none, a departure
    /// from it brought the predicted gap at the CPA under [`RISK_CLEARANCE`] (crossing ahead of
    /// a ship to reach the other side, say). Rule 8(c): an action to avoid one collision shall
    /// not result in another close-quarters situation.
    pub made_risk: bool,
    /// Whether the ASV's present motion keeps the predicted CPA with this obstacle at least as
    /// open as its track would (as of the last update): a departure that serves this
    /// encounter, while it requires action.
    pub serving: bool,
    /// The CPA has been passed once: the encounter is judged even if the gap closes again.
    pub judged: bool,
    /// The stand-on phases, where the ASV is the stand-on vessel.
    pub stand_on: StandOn,
    /// In a crossing: the ASV gives way (Rule 15; see [`gives_way_in_crossing`]), judged at the
    /// decision.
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
    /// The ASV's own collision or grounding ended the episode before this encounter's CPA:
    /// judged as failed for every rule that asks for a safe passage.
    pub cut_off: bool,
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
            track_speed: 0.0,
            safe_gap: crate::planners::ApfParams::default().d_0,
            action_at: None,
            action_side: None,
            action_dropped: false,
            action_opened: false,
            risk: false,
            made_risk: false,
            serving: false,
            judged: false,
            stand_on: StandOn::default(),
            give_way: false,
            starboard_blocked: false,
            in_influence: false,
            gap: f64::INFINITY,
            passed_cpa: false,
            cut_off: false,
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

    /// Whether the next update reads the other's river frame: until the CPA is passed (the
    /// decision, the risk, the departures' effect and the stand-on phases all need it).
    pub fn reads_frames(&self) -> bool {
        !self.passed_cpa
    }

    /// Updates the record with the state at time `t`; `in_influence` tells whether the
    /// planner's field acts on the ASV from this obstacle now. It is asked only where its answer
    /// counts: until the range is first entered (entering decides the encounter), and when
    /// `settle` marks an instant whose [`EncounterRecord::in_influence`] is read afterwards (the
    /// world's last physics step of a control period, or the one that ended the episode);
    /// otherwise that field keeps its last answer. `ob.frame` is read only while
    /// [`EncounterRecord::reads_frames`]. `other_duty` tells that another encounter requires
    /// the ASV to act now and its motion serves that encounter ([`EncounterRecord::excuses`]):
    /// a departure it makes then is no breach of this encounter's duty to stand on (Rule 17 gives
    /// way to the duty to avoid), nor, before the ASV has acted for this encounter, its
    /// alteration: the track it is judged against follows the ASV meanwhile.
    pub fn update(
        &mut self,
        t: f64,
        own: &Seen,
        ob: &Seen,
        settle: bool,
        other_duty: bool,
        in_influence: impl FnOnce() -> bool,
    ) {
        let asked = settle || self.entered_at.is_none();
        let in_influence = asked && in_influence();
        if asked {
            self.in_influence = in_influence;
        }
        if self.decided_at.is_none() && (in_influence || meeting_soon(own, ob)) {
            self.encounter = Some(classify_in_river(own, ob).unwrap_or_else(|| classify(own, ob)));
            self.decided_at = Some(t);
            self.track_offset = own.frame.map_or(0.0, |f| f.offset);
            self.track_speed = own.frame.map_or(0.0, |f| own.velocity.dot(f.tangent));
            self.give_way = gives_way_in_crossing(own, ob);
        }
        if in_influence && self.entered_at.is_none() {
            self.entered_at = Some(t);
        }
        let gap = (ob.position - own.position).length() - own.radius - ob.radius;
        self.gap = gap;
        if self.decided_at.is_some()
            && let Some(f) = own.frame
        {
            let dep = (f.offset - self.track_offset).abs();
            if !self.passed_cpa && self.min_distance > 0.0 {
                self.judge_departure(t, own, ob, dep, other_duty);
            }
        }
        if gap > self.min_distance + PASSED_MARGIN {
            self.passed_cpa = true;
            self.judged |= self.decided_at.is_some();
        }
        if gap < self.min_distance {
            self.passed_cpa = false;
            self.min_distance = gap;
            self.cpa_time = t;
            self.at_cpa = Some((Fix::of(own), Fix::of(ob)));
        }
    }

    /// The part of [`EncounterRecord::update`] between the decision and the CPA: the risk of
    /// collision, the first action and, for the stand-on vessel, the phases of Rule 17. `dep`
    /// is the ASV's departure from its track now, m.
    fn judge_departure(&mut self, t: f64, own: &Seen, ob: &Seen, dep: f64, other_duty: bool) {
        let (Some(fo), Some(ft)) = (own.frame, ob.frame) else {
            if self.action_at.is_none() && dep > ACTION_THRESHOLD && !other_duty {
                self.action_at = Some(t);
            }
            return;
        };
        let stand_on = self.stand_on_role();
        if other_duty && self.action_at.is_none() && !stand_on {
            // Busy with another duty before acting for this one: its track follows the ASV, so
            // that what the other duty asks is not taken for this one's alteration. (A stand-on
            // vessel keeps its track, to resume once the other duty is done; its departures
            // meanwhile are excused below.)
            self.track_offset = fo.offset;
            self.track_speed = own.velocity.dot(fo.tangent);
        }
        let dep = (fo.offset - self.track_offset).abs();
        let departed = dep > ACTION_THRESHOLD;
        let first_action = departed && self.action_at.is_none();
        let radii = own.radius + ob.radius;
        let other = ChannelTrack::of(&ft, ob.velocity);
        let on_track = ChannelTrack {
            s: fo.s,
            offset: self.track_offset,
            u: self.track_speed,
            c: 0.0,
        };
        let (held, held_at) = predicted_cpa(&on_track, &other, radii, RISK_HORIZON);
        if !self.risk {
            // The risk on the intended tracks: a ship sailing along the channel intends its
            // lane (its present offset), whatever it is doing to give way; a crossing one its
            // crossing.
            let intended = if self.encounter == Some(Encounter::Crossing) {
                held
            } else {
                predicted_cpa(&on_track, &ChannelTrack { c: 0.0, ..other }, radii, RISK_HORIZON).0
            };
            self.risk = intended < RISK_CLEARANCE;
        }
        let moving = ChannelTrack::of(&fo, own.velocity);
        let actual = predicted_cpa(&moving, &other, radii, RISK_HORIZON).0;
        self.serving = actual >= held;
        let side = self.side_of(fo.offset);
        // Given up while the track still holds a risk ahead: not once the other is abeam or
        // astern of the track (the predicted CPA is now), where returning to the lane is due.
        if self.action_side.is_some_and(|first| !departed || side != first) && held < RISK_CLEARANCE && held_at > 0.0 {
            self.action_dropped = true;
        }
        if !(departed || stand_on) {
            return;
        }
        if first_action {
            self.action_at = Some(t);
            self.action_side = Some(side);
            self.action_opened = actual >= held + CPA_CHANGE;
        }
        // A close-quarters situation of its own making, judged on the offset it has reached
        // (its sideways speed, extrapolated for minutes, would see one in any return to a lane).
        if departed
            && !self.risk
            && predicted_cpa(&ChannelTrack { c: 0.0, ..moving }, &other, radii, RISK_HORIZON).0 < RISK_CLEARANCE
        {
            self.made_risk = true;
        }
        if !stand_on {
            return;
        }
        let s = &mut self.stand_on;
        if !s.may_act() {
            if other_duty {
                s.conflict |= dep > STAND_ON_TOLERANCE;
            } else {
                s.departure_before = s.departure_before.max(dep);
            }
        }
        if s.may_act_at.is_none() && held < RISK_CLEARANCE && held_at <= MAY_ACT_TIME {
            s.may_act_at = Some(t);
        }
        if s.extremis_at.is_none() {
            if predicted_cpa(&on_track, &other, radii, EXTREMIS_TIME).0 < self.safe_gap {
                let since = *s.extremis_since.get_or_insert(t);
                if t - since >= EXTREMIS_DWELL - 1e-9 {
                    s.extremis_at = Some(t);
                }
            } else {
                s.extremis_since = None;
            }
        }
        if !(s.may_act() || other_duty) {
            return;
        }
        let crossing = self.encounter == Some(Encounter::Crossing);
        let to_port = crossing && side == Side::Port;
        if dep > STAND_ON_TOLERANCE {
            s.closed |= actual < held - CPA_CHANGE && actual < self.safe_gap;
            // Rule 17(c) holds "if the circumstances of the case admit": not while another
            // duty requires the ASV to act.
            s.to_port |= to_port && !other_duty;
        }
        if s.extremis_at.is_some() {
            s.aiding = actual >= held + CPA_CHANGE && !to_port;
            s.aided |= s.aiding;
        }
    }

    /// The side of the track (its direction of travel) a river offset lies on.
    fn side_of(&self, offset: f64) -> Side {
        if (offset - self.track_offset) * self.track_speed.signum() > 0.0 {
            Side::Port
        } else {
            Side::Starboard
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

    /// The ASV's own collision or grounding has ended the episode: a decided encounter whose
    /// CPA it did not reach is judged, as cut off.
    pub fn cut_off(&mut self) {
        if self.decided_at.is_some() && !self.complete() {
            self.cut_off = true;
        }
    }

    /// The encounter type: at the decision, or at the CPA when it was never decided.
    pub fn encounter_type(&self) -> Encounter {
        self.encounter.unwrap_or_else(|| match self.at_cpa {
            Some((own, ob)) => classify(&own.seen(), &ob.seen()),
            None => Encounter::Static,
        })
    }

    /// Passed without a collision and without a near miss: the gap never fell below `d_0`, and
    /// the encounter was not cut off.
    pub fn safe(&self, d_0: f64) -> bool {
        self.min_distance >= d_0 && !self.cut_off
    }

    /// Whether the ASV is the stand-on vessel of this encounter: being overtaken, or crossing
    /// with the other on its port side (Rules 13, 15 and 17).
    pub fn stand_on_role(&self) -> bool {
        let kind = self.encounter_type();
        kind == Encounter::Overtaken || kind == Encounter::Crossing && !self.give_way
    }

    /// The other vessel's duty towards the ASV now, under the COLREGs: while the encounter is
    /// decided and its CPA not yet passed, a ship meeting the ASV head-on, overtaking it or
    /// crossing from its port side must keep out of its way (both give way head-on), and one the
    /// ASV overtakes or that crosses from the ASV's starboard side stands on; otherwise (a static
    /// obstacle, an encounter not decided or over) none.
    pub fn other_duty(&self) -> Duty {
        if self.decided_at.is_none() || self.passed_cpa || self.complete() {
            return Duty::None;
        }
        match self.encounter_type() {
            Encounter::HeadOn | Encounter::Overtaken => Duty::GiveWay,
            Encounter::Overtaking => Duty::StandOn,
            Encounter::Crossing if self.give_way => Duty::StandOn,
            Encounter::Crossing => Duty::GiveWay,
            Encounter::Static => Duty::None,
        }
    }

    /// Whether the ASV must act for this encounter now: decided, with a risk of collision, the
    /// ASV not the stand-on vessel, and the CPA not yet passed (with the other still on the
    /// reach).
    pub fn requires_action(&self) -> bool {
        self.decided_at.is_some()
            && self.risk
            && !self.stand_on_role()
            && !self.passed_cpa
            && self.min_distance > 0.0
            && self.gap.is_finite()
    }

    /// Whether this encounter excuses the ASV's departures from the tracks of the others: it
    /// requires action, and the ASV's present motion serves it (see
    /// [`EncounterRecord::serving`]), so that a policy cannot license a wander by passing near
    /// an obstacle.
    pub fn excuses(&self) -> bool {
        self.requires_action() && self.serving
    }

    /// Whether the ASV must stand on now: the encounter decided with the ASV the stand-on
    /// vessel, the other still in the reach, and neither the CPA reached nor the moment the
    /// rules let it act (until then Rule 17(a)(i) holds it to its course, ahead of Rule 9's
    /// starboard side).
    pub fn standing_on(&self) -> bool {
        self.decided_at.is_some()
            && self.stand_on_role()
            && !self.passed_cpa
            && self.min_distance > 0.0
            && !self.stand_on.may_act()
            && self.gap.is_finite()
    }

    /// Whether the encounter is over and can be judged: decided, and its CPA passed, a
    /// collision with this obstacle, or cut off by the ASV's own collision or grounding (an
    /// encounter that the end of the reach or the time limit cut off before its CPA is not).
    pub fn complete(&self) -> bool {
        self.decided_at.is_some() && (self.judged || self.min_distance <= 0.0 || self.cut_off)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colreg::classify::tests::{on_straight, seen};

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
                false,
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
                false,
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
            frame: Some(on_straight(position)),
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
                false,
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
        // The obstacle lies 6 m to port of the track, hulls 4 m apart: a risk of collision.
        assert!(rec.risk);
    }
}
