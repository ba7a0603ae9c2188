//! The running record of the ASV's approach to one obstacle: the CPA itself, swept over every
//! physics step, and, judged once per control period, when the encounter was decided and as
//! what, the track the ASV then held, its departures from it and their effect on the predicted
//! CPA, and the stand-on phases of Rule 17.

use super::classify::{
    ChannelTrack, classify, classify_in_river, classify_two_sided, course, gives_way_in_crossing, meeting_soon,
};
use super::{
    ACTION_THRESHOLD, CPA_CHANGE, EXTREMIS_DWELL, EXTREMIS_TIME, Encounter, MAY_ACT_TIME, PASSED_MARGIN,
    RISK_CLEARANCE, RISK_HORIZON, STAND_ON_TOLERANCE, Seen, Side, predicted_cpa,
};
use crate::geom::{Vec2, cross, unit};
use crate::river::Frame;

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
    /// When the encounter was decided (see [`super::classify()`]), s.
    pub decided_at: Option<f64>,
    /// The ASV's lateral offset at the decision, m: the track it stands on or departs from.
    pub track_offset: f64,
    /// The ASV's along-channel speed over ground at the decision, m/s (positive downstream):
    /// with [`EncounterRecord::track_offset`], the track its departures are measured against.
    pub track_speed: f64,
    /// Whether the own vessel is a ferry ([`EncounterRecord::crossing`]): its track is then the
    /// straight line in the river frame from where it was at the decision, at
    /// [`EncounterRecord::track_station`] and [`EncounterRecord::track_offset`], along its
    /// course over ground then, [`EncounterRecord::track_speed`] along the channel and
    /// [`EncounterRecord::track_cross`] across it. Otherwise its track is the lane it held, at the
    /// offset it held.
    pub crosses: bool,
    /// Whether the other vessel is an agent too (set by the world): the encounter is judged from
    /// both sides, its type decided symmetrically ([`classify_two_sided`], which a ferry's records
    /// use of every vessel).
    pub two_sided: bool,
    /// Whether the other vessel is a ferry that is an agent (set by the world): its intended track
    /// is its crossing, whatever the encounter's type.
    pub other_crosses: bool,
    /// A ferry's station at the decision, m.
    pub track_station: f64,
    /// A ferry's across-channel speed over ground at the decision, m/s (positive to the left
    /// looking downstream).
    pub track_cross: f64,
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
    /// Whether the obstacle was within the planner's influence range at the last
    /// [`EncounterRecord::update`] (the end of the last control period, or the physics step that
    /// ended the episode).
    pub in_influence: bool,
    /// The gap between the hulls at the last [`EncounterRecord::update`], m.
    pub gap: f64,
    /// The CPA is behind: the gap has grown [`PASSED_MARGIN`] past its minimum since.
    pub passed_cpa: bool,
    /// The ASV's own collision or grounding ended the episode before this encounter's CPA:
    /// judged as failed for every rule that asks for a safe passage.
    pub cut_off: bool,
    /// Time of first entry into the influence range, s.
    pub entered_at: Option<f64>,
    /// Smallest gap between the hulls so far, swept between physics steps, m.
    pub min_distance: f64,
    /// Time of that smallest gap, s.
    pub cpa_time: f64,
    /// The two as seen at the CPA, from which the side, the open-water type and whether the ASV
    /// was astern are judged when asked (not every physics step of an approach).
    at_cpa: Option<(Fix, Fix)>,
    /// The CPA is the last sample, and `at_cpa` not yet the two as they were there.
    fix_due: bool,
}

impl Default for EncounterRecord {
    fn default() -> Self {
        EncounterRecord {
            encounter: None,
            decided_at: None,
            track_offset: 0.0,
            track_speed: 0.0,
            crosses: false,
            two_sided: false,
            other_crosses: false,
            track_station: 0.0,
            track_cross: 0.0,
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
            fix_due: false,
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

    /// A record for a ferry's side of its encounters, judged with the safety gap `d_0`: its track
    /// is its crossing (see [`EncounterRecord::crosses`]).
    pub fn crossing(d_0: f64) -> Self {
        EncounterRecord {
            crosses: true,
            ..EncounterRecord::new(d_0)
        }
    }

    /// Sets the track to the own vessel's at frame `f` moving over ground at `velocity`.
    fn set_track(&mut self, f: &Frame, velocity: Vec2) {
        self.track_offset = f.offset;
        self.track_speed = velocity.dot(f.tangent);
        if self.crosses {
            self.track_station = f.s;
            self.track_cross = cross(f.tangent, velocity);
        }
    }

    /// The own vessel's departure at frame `f` from its track, m: along the channel, its offset
    /// less the track's (positive to the left looking downstream); for a ferry, its distance
    /// from the track's line, positive to port of the track's direction.
    #[inline]
    pub fn departure(&self, f: &Frame) -> f64 {
        if self.crosses {
            let n = self.track_speed.hypot(self.track_cross);
            if n > 0.0 {
                return (self.track_speed * (f.offset - self.track_offset)
                    - self.track_cross * (f.s - self.track_station))
                    / n;
            }
        }
        f.offset - self.track_offset
    }

    /// The own vessel's track abeam of it at frame `f`, moving as the track does.
    #[inline]
    fn on_track(&self, f: &Frame) -> ChannelTrack {
        let (u, c) = (self.track_speed, self.track_cross);
        if self.crosses && u * u + c * c > 0.0 {
            let tau = (u * (f.s - self.track_station) + c * (f.offset - self.track_offset)) / (u * u + c * c);
            return ChannelTrack {
                s: self.track_station + u * tau,
                offset: self.track_offset + c * tau,
                u,
                c,
            };
        }
        ChannelTrack {
            s: f.s,
            offset: self.track_offset,
            u,
            c: 0.0,
        }
    }

    /// `moving` back on its track's direction from where it is: a ship on a lane sailing along
    /// the channel, a ferry on its crossing's course.
    fn resumed(&self, moving: &ChannelTrack) -> ChannelTrack {
        if self.crosses {
            ChannelTrack {
                u: self.track_speed,
                c: self.track_cross,
                ..*moving
            }
        } else {
            ChannelTrack { c: 0.0, ..*moving }
        }
    }

    /// Whether the next update reads the other's river frame: until the CPA is passed (the
    /// decision, the risk, the departures' effect and the stand-on phases all need it).
    pub fn reads_frames(&self) -> bool {
        !self.passed_cpa
    }

    /// Follows the gap between the hulls over one physics step from `t0` to `t0 + dt`, in which
    /// the other's position relative to the ASV moved from `rel0` to `rel1` (m; `radii` the two
    /// hulls' radii). The smallest gap is swept, not sampled: the relative motion is taken as
    /// straight over the step, so a CPA between two samples is found, and a contact cannot
    /// tunnel through a step; a contact is taken at the instant the hulls first touch (a gap of
    /// zero), not at the overlap the step ends in. Returns whether the hulls touched in this
    /// step and, when the two as they were at the CPA are due to be kept
    /// ([`EncounterRecord::fix_cpa`]), the fraction of this step at which they were there: a new
    /// smallest gap within the step, or the step's start when the smallest gap was the last
    /// sample (kept only once the gap has stopped closing, so that an approach keeps them once,
    /// not at every step). A square root is taken only for a new smallest gap.
    #[inline]
    pub fn sweep(&mut self, t0: f64, dt: f64, rel0: Vec2, rel1: Vec2, radii: f64) -> (bool, Option<f64>) {
        let d = rel1 - rel0;
        let r1sq = rel1.length_squared();
        // The nearest point of the step's straight relative motion, and its fraction of the step:
        // its end while still closing there; none new while opening from its start (the start
        // is the last step's end, already followed); else where the motion is square to it.
        let (r0d, dd) = (rel0.dot(d), d.length_squared());
        let (near, tau) = if rel1.dot(d) <= 0.0 {
            (r1sq, 1.0)
        } else if r0d >= 0.0 {
            (f64::INFINITY, 0.0)
        } else {
            let tau = -r0d / dd;
            ((rel0 + d * tau).length_squared(), tau)
        };
        let reach = self.min_distance + radii;
        let mut fix = None;
        // In contact at the step's nearest point, its end or its start (an overlap the episode
        // began in, which no new smallest gap would show and a step may leave).
        let mut touched = near.min(r1sq).min(rel0.length_squared()) <= radii * radii;
        if near < reach * reach {
            let (mut swept, mut tau) = (near.sqrt() - radii, tau);
            let c = rel0.length_squared() - radii * radii;
            if swept < 0.0 && c > 0.0 {
                // The hulls first touch where |rel0 + τ d| = radii (the smaller root), before the
                // overlap the step ends in.
                tau = (-r0d - (r0d * r0d - dd * c).max(0.0).sqrt()) / dd;
                swept = 0.0;
            }
            touched |= swept <= 0.0;
            self.passed_cpa = false;
            self.min_distance = swept;
            self.cpa_time = t0 + tau * dt;
            self.fix_due = tau == 1.0;
            if tau < 1.0 {
                fix = Some(tau);
            }
        } else if self.fix_due {
            fix = Some(0.0);
        }
        let open = self.min_distance + radii + PASSED_MARGIN;
        if open < 0.0 || r1sq > open * open {
            self.passed_cpa = true;
            self.judged |= self.decided_at.is_some();
        }
        (touched, fix)
    }

    /// Keeps the two vessels as they were at the CPA that [`EncounterRecord::sweep`] found.
    pub fn fix_cpa(&mut self, own: &Seen, ob: &Seen) {
        self.at_cpa = Some((Fix::of(own), Fix::of(ob)));
        self.fix_due = false;
    }

    /// Whether the smallest gap so far is the last sample's and the two as they are now are
    /// still to be kept ([`EncounterRecord::fix_cpa`]): the world keeps them before the record
    /// is read.
    pub fn fix_due(&self) -> bool {
        self.fix_due
    }

    /// Judges the encounter on the state at time `t`, once per control period (after the
    /// period's [`EncounterRecord::sweep`]s): the decision, the entry into the planner's
    /// influence range (`in_influence` tells whether its field acts on the ASV from this
    /// obstacle now) and, between the decision and the CPA, the departures from the track.
    /// `ob.frame` is read only while [`EncounterRecord::reads_frames`]. `other_duty` tells that
    /// another encounter requires the ASV to act now and its motion serves that encounter
    /// ([`EncounterRecord::excuses`]): a departure it makes then is no breach of this
    /// encounter's duty to stand on (Rule 17 gives way to the duty to avoid), nor, before the ASV
    /// has acted for this encounter, its alteration: the track it is judged against follows the
    /// ASV meanwhile.
    pub fn update(&mut self, t: f64, own: &Seen, ob: &Seen, other_duty: bool, in_influence: impl FnOnce() -> bool) {
        self.gap = (ob.position - own.position).length() - own.radius - ob.radius;
        let in_influence = in_influence();
        self.in_influence = in_influence;
        if self.decided_at.is_none() && (in_influence || meeting_soon(own, ob)) {
            let in_river = if self.two_sided || self.crosses {
                classify_two_sided(own, ob)
            } else {
                classify_in_river(own, ob)
            };
            self.encounter = Some(in_river.unwrap_or_else(|| classify(own, ob)));
            self.decided_at = Some(t);
            match own.frame {
                Some(f) => self.set_track(&f, own.velocity),
                None => (self.track_offset, self.track_speed) = (0.0, 0.0),
            }
            self.give_way = gives_way_in_crossing(own, ob);
            // Decided after its CPA had passed: judged from now on.
            self.judged |= self.passed_cpa;
        }
        if in_influence && self.entered_at.is_none() {
            self.entered_at = Some(t);
        }
        self.judge(t, own, ob, other_duty);
    }

    /// Whether the ASV's departures are being judged: between the decision and the CPA.
    pub fn judging(&self) -> bool {
        self.decided_at.is_some() && !self.passed_cpa && self.min_distance > 0.0
    }

    /// While [`EncounterRecord::judging`], judges the state at time `t`: the risk of collision,
    /// the first action and, for the stand-on vessel, the phases of Rule 17 (the part of
    /// [`EncounterRecord::update`] the world also runs at the physics steps between two
    /// control periods' ends, on river frames carried from the last probes).
    pub fn judge(&mut self, t: f64, own: &Seen, ob: &Seen, other_duty: bool) {
        if self.judging()
            && let Some(f) = own.frame
        {
            let dep = self.departure(&f).abs();
            self.judge_departure(t, own, ob, dep, other_duty);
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
            self.set_track(&fo, own.velocity);
        }
        let dep = self.departure(&fo).abs();
        let departed = dep > ACTION_THRESHOLD;
        let first_action = departed && self.action_at.is_none();
        let radii = own.radius + ob.radius;
        let other = ChannelTrack::of(&ft, ob.velocity);
        let on_track = self.on_track(&fo);
        let (held, held_at) = predicted_cpa(&on_track, &other, radii, RISK_HORIZON);
        if !self.risk {
            // The risk on the intended tracks: a ship sailing along the channel intends its
            // lane (its present offset), whatever it is doing to give way; a crossing one, or a
            // ferry, its crossing.
            let intended = if self.encounter == Some(Encounter::Crossing) || self.other_crosses {
                held
            } else {
                predicted_cpa(&on_track, &ChannelTrack { c: 0.0, ..other }, radii, RISK_HORIZON).0
            };
            self.risk = intended < RISK_CLEARANCE;
        }
        let moving = ChannelTrack::of(&fo, own.velocity);
        let actual = predicted_cpa(&moving, &other, radii, RISK_HORIZON).0;
        self.serving = actual >= held;
        let side = self.side_of(&fo);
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
            && predicted_cpa(&self.resumed(&moving), &other, radii, RISK_HORIZON).0 < RISK_CLEARANCE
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

    /// The side of the track (its direction of travel) the own vessel at frame `f` lies on.
    fn side_of(&self, f: &Frame) -> Side {
        let port = if self.crosses {
            self.departure(f) > 0.0
        } else {
            (f.offset - self.track_offset) * self.track_speed.signum() > 0.0
        };
        if port { Side::Port } else { Side::Starboard }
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

    /// One control period of `dt` s ending at `t` as the world runs it: the sweep from where the
    /// two were (`last`, ASV first) to `own` and `ob`, then the judgement.
    fn period(rec: &mut EncounterRecord, t: f64, dt: f64, last: (Vec2, Vec2), own: &Seen, ob: &Seen, inside: bool) {
        let (rel0, rel1) = (last.1 - last.0, ob.position - own.position);
        if let (_, Some(tau)) = rec.sweep(t - dt, dt, rel0, rel1, own.radius + ob.radius) {
            let at = |s: &Seen, p0: Vec2| Seen {
                position: p0 + (s.position - p0) * tau,
                ..*s
            };
            rec.fix_cpa(&at(own, last.0), &at(ob, last.1));
        }
        if rec.fix_due() {
            rec.fix_cpa(own, ob);
        }
        rec.update(t, own, ob, false, || inside);
    }

    /// The period ending at `t` of an ASV sailing along x at 1 m/s from the origin, past `ob`.
    fn along_x(rec: &mut EncounterRecord, t: f64, ob: &Seen, inside: bool) {
        let own = seen(Vec2::new(t, 0.0), Vec2::new(1.0, 0.0));
        let last = (Vec2::new((t - 1.0).max(0.0), 0.0), ob.position);
        period(rec, t, 1.0, last, &own, ob, inside);
    }

    #[test]
    fn passing_side_at_cpa() {
        // Obstacle passes on the ASV's port side: the ASV evaded to starboard.
        let mut rec = EncounterRecord::default();
        let ob = seen(Vec2::new(50.0, 6.0), Vec2::ZERO);
        for k in 0..100 {
            let t = k as f64;
            along_x(&mut rec, t, &ob, false);
        }
        assert_eq!(rec.evaded_to(), Side::Starboard);
        assert_eq!(rec.cpa_time, 50.0);
        assert!((rec.min_distance - 4.0).abs() < 1e-12);
        assert_eq!(rec.encounter_type(), Encounter::Static);
        // Never within the influence range, off any river: never decided.
        assert_eq!(rec.decided_at, None);
    }

    #[test]
    fn the_cpa_between_two_samples_is_swept() {
        // A ship crossing the ASV's bow 3 m ahead at 6 m/s, sampled every 1 s at +-3 m: the
        // sampled gap would never fall below 3 * sqrt(2) - radii.
        let mut rec = EncounterRecord::default();
        let own = seen(Vec2::ZERO, Vec2::ZERO);
        let at = |t: f64| seen(Vec2::new(3.0, -6.0 * t), Vec2::new(0.0, -6.0));
        for k in 0..4 {
            let t = k as f64 - 1.5;
            period(
                &mut rec,
                t,
                1.0,
                (Vec2::ZERO, at(t - 1.0).position),
                &own,
                &at(t),
                false,
            );
        }
        assert!((rec.min_distance - (3.0 - 2.0)).abs() < 1e-12, "{}", rec.min_distance);
        assert!((rec.cpa_time - 0.0).abs() < 1e-12);
        // Judged at the interpolated instant: the ship passed ahead on the ASV's port side
        // (moving to -y from x = 3 along the ASV's heading 0).
        assert!(rec.at_cpa.is_some_and(|(_, o)| o.position.y.abs() < 1e-12));
        // Passed: 1.5 s after the CPA the gap has opened by more than the margin.
        assert!(rec.passed_cpa);
    }

    #[test]
    fn a_contact_within_a_step_cannot_tunnel() {
        // Straight through the ASV between two samples 8 m either side: a collision.
        let mut rec = EncounterRecord::default();
        let (touched, fix) = rec.sweep(0.0, 1.0, Vec2::new(-8.0, 0.5), Vec2::new(8.0, 0.5), 2.0);
        // Touching where 16 tau - 8 = -sqrt(4 - 0.25).
        assert!(touched);
        assert_eq!(rec.min_distance, 0.0);
        let first = (8.0 - 3.75f64.sqrt()) / 16.0;
        assert!(fix.is_some_and(|t| (t - first).abs() < 1e-12), "{fix:?}");
        assert!((rec.cpa_time - first).abs() < 1e-12);
        // A step opening from where the last one ended finds nothing new.
        assert_eq!(
            rec.sweep(1.0, 1.0, Vec2::new(8.0, 0.5), Vec2::new(9.0, 0.5), 2.0),
            (false, None)
        );
    }

    #[test]
    fn decided_on_entering_the_influence_range() {
        let mut rec = EncounterRecord::default();
        let ob = seen(Vec2::new(50.0, -6.0), Vec2::ZERO);
        for k in 0..100 {
            let t = k as f64;
            let inside = (30.0..60.0).contains(&t);
            along_x(&mut rec, t, &ob, inside);
            if t < 30.0 {
                assert_eq!(rec.decided_at, None, "t = {t}");
            }
        }
        assert_eq!(rec.decided_at, Some(30.0));
        assert_eq!(rec.entered_at, Some(30.0));
        assert_eq!(rec.encounter_type(), Encounter::Static);
        assert_eq!(rec.evaded_to(), Side::Port);
    }

    #[test]
    fn decided_at_once_when_meeting_soon() {
        // On a straight reach along x: decided at once (closing along the channel within the
        // horizon, tracks overlapping), entering the influence range at t = 33.
        let framed = |position: Vec2, velocity: Vec2| Seen {
            frame: Some(on_straight(position)),
            ..seen(position, velocity)
        };
        let mut rec = EncounterRecord::default();
        let ob = framed(Vec2::new(80.0, 6.0), Vec2::ZERO);
        for k in 0..60 {
            let t = k as f64;
            let last = (Vec2::new((t - 1.0).max(0.0), 0.0), ob.position);
            let inside = (33.0..47.0).contains(&t);
            period(
                &mut rec,
                t,
                1.0,
                last,
                &framed(Vec2::new(t, 0.0), Vec2::new(1.0, 0.0)),
                &ob,
                inside,
            );
            assert_eq!(rec.in_influence, inside, "t = {t}");
        }
        assert_eq!(rec.decided_at, Some(0.0));
        assert_eq!(rec.entered_at, Some(33.0));
        // The obstacle lies 6 m to port of the track, hulls 4 m apart: a risk of collision.
        assert!(rec.risk);
    }
}
