//! Traffic: static circular obstacles and target ships, and how a target ship steers.
//!
//! A target ship either follows a lane (the centreline plus a lateral offset, positive to its own
//! port) by balance control, downstream or upstream, or is a **ferry** that crosses the river from
//! its start to a landing on the other bank and moors there. It sails at constant speed.
//!
//! Its **conduct** towards the ASV is one of:
//! - it ignores the rules (the default, as in the source paper's scenarios): it keeps its lane or
//!   its crossing whatever the ASV does; it may instead be given an APF method, with which it
//!   avoids every vessel and obstacle without regard to the rules;
//! - it keeps the rules of the COLREGs towards the ASV. Each time the two would meet soon
//!   ([`colreg::meeting_soon`], the same test that decides the ASV's encounters), it takes the
//!   role the rules give it and keeps it until the closest point of approach is past and clear:
//!   - head-on (Rule 14): give way, shifting its lane to its own starboard so that the two pass
//!     port to port at least [`GIVE_WAY_CLEARANCE`] apart between the hulls;
//!   - overtaking the ASV (Rule 13): give way, shifting its lane [`GIVE_WAY_CLEARANCE`] clear on
//!     the side it is on if that has room, else on the side with more water, and back to its lane
//!     only once 30 m clear ahead along the channel;
//!   - crossing as the give-way vessel ([`colreg::gives_way_in_crossing`], in the river frame:
//!     the ASV on its own starboard side), still to cross the ASV's track ahead of it (Rule 15,
//!     read across the channel): give way by holding off the ASV's track, on the line
//!     [`GIVE_WAY_CLEARANCE`] clear of it (never nearer its bank than [`BANK_MARGIN`]), until
//!     the ASV is past and clear, when it makes for its landing across the ASV's wake (if the
//!     encounter lasts until the ASV is that far past, it steers for a point that far astern of
//!     the ASV until it is across the track: [`TargetShip::steering`]);
//!   - being overtaken, crossing as the stand-on vessel, or already across the ASV's track
//!     (Rule 17): stand on, holding its lane or its crossing.
//!
//!   A ship already clear of the ASV's track keeps that side rather than cross ahead of it; one
//!   whose side has no room for the clearance passes on the side that has; one that has still to
//!   cross the ASV's track keeps the offset it chose (it never chases the ASV across the
//!   channel) and stays on its own side if the ASV moves away far enough to clear it. The
//!   manoeuvres are planned early and made substantially, as Rules 8 and 16 ask of a give-way
//!   vessel; lane shifts stop [`BANK_MARGIN`] short of the banks;
//! - it is an **agent** ([`Conduct::Agent`]): steered from outside, as the ASV is, and judged
//!   from its own side towards every vessel (see [`crate::task::MultiTask`]).

use crate::colreg::{self, Encounter, PASSED_MARGIN, Seen};
use crate::geom::{Vec2, heading_of};
use crate::planners::Method;
use crate::river::Frame;
use crate::vessel::Vessel;
use serde::{Deserialize, Serialize};

/// Least lateral gap between the hulls a give-way target plans for, m.
pub const GIVE_WAY_CLEARANCE: f64 = 15.0;
/// Least water a give-way target leaves between its hull and a bank when it shifts its lane, m.
pub const BANK_MARGIN: f64 = 8.0;

/// How far ahead along the channel a ship holding off the ASV's track steers for its line, m
/// (see [`TargetShip::steering`]).
pub const HOLD_LOOKAHEAD: f64 = 30.0;
/// Distance from its landing at which a ferry has arrived and moors, m.
pub const LANDING_RADIUS: f64 = 3.0;
/// Distance from its landing at which a ferry that is an agent has landed, m: wider than a
/// scripted ferry's [`LANDING_RADIUS`], since a policy steers it by heading commands once a
/// second rather than straight at the point.
pub const AGENT_LANDING_RADIUS: f64 = 10.0;

/// A ferry's crossing: the straight line from where it starts to its landing, the frame in
/// which an agent ferry's observation, reward and planners read its way (its heading relative
/// to the route, its offset from it, its progress along it), as a ship on a lane reads the
/// channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Route {
    pub start: Vec2,
    pub landing: Vec2,
}

impl Route {
    /// Length from start to landing, m.
    pub fn length(&self) -> f64 {
        (self.landing - self.start).length()
    }

    /// Unit direction from start to landing (zero for a route of no length).
    pub fn direction(&self) -> Vec2 {
        (self.landing - self.start).normalize_or_zero()
    }

    /// Heading from start to landing, rad.
    pub fn heading(&self) -> f64 {
        heading_of(self.landing - self.start)
    }

    /// Distance of `p` along the route from its start, m (negative behind the start).
    pub fn along(&self, p: Vec2) -> f64 {
        (p - self.start).dot(self.direction())
    }

    /// Offset of `p` from the route's line, m, positive to port of its direction.
    pub fn offset(&self, p: Vec2) -> f64 {
        crate::geom::cross(self.direction(), p - self.start)
    }

    /// Whether it crosses towards the river's left bank, seen in the river frame `f`.
    pub fn towards_left(&self, f: &Frame) -> bool {
        crate::geom::cross(f.tangent, self.direction()) > 0.0
    }
}

/// A static circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre, m.
    pub position: Vec2,
    /// Radius, m.
    pub radius: f64,
}

/// How a target ship behaves towards the ASV under the COLREGs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Conduct {
    /// It keeps its lane or crossing whatever the ASV does (or avoids with its APF method).
    #[default]
    IgnoresRules,
    /// It gives way where the rules make it the give-way vessel, and stands on otherwise.
    KeepsRules,
    /// It is an agent, as the ASV is: steered from outside each control period (a policy, or a
    /// planner on its own side, see [`crate::task::MultiTask`]), its encounters judged from its own side,
    /// its own ending (grounding, collision, either end of the reach) stopping it without ending
    /// the episode.
    Agent,
}

/// A target ship's part in the encounter with the ASV it is in now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// Holding its lane or crossing.
    StandOn,
    /// Giving way by sailing at this lateral offset (m, river frame, positive to the left looking
    /// downstream) until past and clear; `to_left` is the side it shifts to.
    ShiftLane { offset: f64, to_left: bool },
    /// Giving way by holding off the ASV's track until the ASV is past, then steering for a point
    /// astern of it ([`TargetShip::steering`]) until it has crossed the ASV's track, which it had
    /// on the side `left_of_track` (left looking along the ASV's course) at the start.
    PassAstern { left_of_track: bool },
}

/// The encounter a target that keeps the rules is in: its role and the closest approach so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engagement {
    pub role: Role,
    /// Smallest gap between the hulls since the encounter began, m.
    pub min_gap: f64,
}

/// A target ship.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetShip {
    pub vessel: Vessel,
    /// Lane offset from the centreline, m, positive to the ship's own port side.
    pub lane_offset: f64,
    /// Whether it sails downstream (towards increasing station).
    pub downstream: bool,
    /// A ferry's landing: it steers straight for it instead of following a lane, and moors there.
    pub landing: Option<Vec2>,
    /// Where it started: with the landing, a ferry's [`Route`].
    pub start: Vec2,
    /// How it avoids others; `Method::Balance` keeps its lane and ignores them.
    pub avoidance: Method,
    /// Whether it keeps the rules towards the ASV.
    pub conduct: Conduct,
    /// The encounter with the ASV it is in now, if it keeps the rules.
    pub engagement: Option<Engagement>,
    /// False once it has left the reach, run aground, hit an obstacle or moored: it then stays put.
    pub active: bool,
    /// It has left the reach: it is no longer there to meet, see or hit.
    pub gone: bool,
}

/// The lane offset (positive to the ship's own port) at which balance control holds a vessel at
/// river offset `offset` in the frame `f`: balance control centres on the middle between the
/// banks, which lies `(half_left − half_right)/2` left of the centreline.
pub fn lane_for_offset(offset: f64, f: &Frame, downstream: bool) -> f64 {
    let sense = if downstream { 1.0 } else { -1.0 };
    sense * (offset - (f.half_left - f.half_right) / 2.0)
}

impl TargetShip {
    /// A ferry's crossing, from its start to its landing (`None` for a ship on a lane).
    pub fn route(&self) -> Option<Route> {
        self.landing.map(|landing| Route {
            start: self.start,
            landing,
        })
    }

    /// Updates the encounter with the ASV of a target that keeps the rules: ends it once past and
    /// clear, begins one when the two would meet soon (never in the call that ended one), and
    /// follows the ASV in a lane shift. `me` and `asv` are the two as the COLREGs analysis sees
    /// them, with river frames.
    pub fn update_engagement(&mut self, me: &Seen, asv: &Seen) {
        let gap = (asv.position - me.position).length() - me.radius - asv.radius;
        if let Some(e) = &mut self.engagement {
            e.min_gap = e.min_gap.min(gap);
            let passed = gap > e.min_gap + PASSED_MARGIN;
            let astern = (me.position - asv.position).dot(colreg::course_of(asv)) < 0.0;
            let over = match e.role {
                Role::StandOn => passed,
                // Back to its lane only when clear ahead or astern along the channel.
                Role::ShiftLane { .. } => passed && along_gap(me, asv) >= 2.0 * GIVE_WAY_CLEARANCE,
                Role::PassAstern { left_of_track } => passed || astern && left_of(asv, me.position) != left_of_track,
            };
            if over {
                self.engagement = None;
                return;
            }
        }
        if self.engagement.is_none() && colreg::meeting_soon(me, asv) {
            self.engagement = Some(Engagement {
                role: self.role_towards(me, asv),
                min_gap: gap,
            });
        }
        if let (Some(e), Some(fm), Some(fa)) = (&mut self.engagement, me.frame, asv.frame)
            && let Role::ShiftLane { offset, to_left } = &mut e.role
        {
            let need = me.radius + asv.radius + GIVE_WAY_CLEARANCE;
            if (fm.offset > fa.offset) != *to_left {
                // Still to cross the ASV's track: it never chases the ASV across the channel.
                // If the ASV has moved away far enough that this side is clear, it stays here.
                if (fm.offset - fa.offset).abs() >= need {
                    *to_left = !*to_left;
                    *offset = fm.offset;
                }
            } else {
                // On its side: further out as the ASV moves towards it (never back).
                let want = shift_target(&fm, &fa, me.radius, asv.radius, *to_left);
                *offset = if *to_left { offset.max(want) } else { offset.min(want) };
            }
            // Never nearer a bank than the margin, also where the river narrows.
            let cap = bank_cap(&fm, me.radius, *to_left);
            *offset = if *to_left { offset.min(cap) } else { offset.max(cap) };
        }
    }

    /// The role the rules give this ship in a new encounter with the ASV.
    fn role_towards(&self, me: &Seen, asv: &Seen) -> Role {
        let (Some(fm), Some(fa)) = (me.frame, asv.frame) else {
            return Role::StandOn;
        };
        if self.landing.is_some() {
            return self.ferry_role(me, asv);
        }
        let need = me.radius + asv.radius + GIVE_WAY_CLEARANCE;
        let left_now = fm.offset > fa.offset;
        // A shift to `to_left` that gets `need` clear of the ASV's track within the bank margin.
        let fits = |to_left: bool| (shift_target(&fm, &fa, me.radius, asv.radius, to_left) - fa.offset).abs() >= need;
        let shift = |to_left: bool| {
            let want = shift_target(&fm, &fa, me.radius, asv.radius, to_left);
            // Never towards the ASV: a ship already further out stays where it is.
            let offset = if to_left {
                want.max(fm.offset)
            } else {
                want.min(fm.offset)
            };
            Role::ShiftLane { offset, to_left }
        };
        let clear_now = (fm.offset - fa.offset).abs() >= need;
        match colreg::classify_in_river(me, asv) {
            Some(Encounter::HeadOn) => {
                // Its starboard is the river's left when it sails upstream. Already clear on the
                // other side, there is no risk of collision to give way to: it keeps that side
                // (never crossing ahead of the ASV) and the clearance; where its starboard side
                // has no room for the clearance, it passes on the side that has.
                let starboard = !self.downstream;
                if clear_now || !fits(starboard) && fits(!starboard) {
                    shift(if clear_now { left_now } else { !starboard })
                } else {
                    shift(starboard)
                }
            }
            Some(Encounter::Overtaking) => {
                // On the side it is on, where that has room; else on the side with more water.
                if clear_now || fits(left_now) {
                    shift(left_now)
                } else if fits(!left_now) {
                    shift(!left_now)
                } else {
                    shift(fa.half_left - fa.offset >= fa.offset + fa.half_right)
                }
            }
            Some(Encounter::Crossing) if self.gives_way_crossing_ahead(me, asv) => Role::PassAstern {
                left_of_track: left_of(asv, me.position),
            },
            _ => Role::StandOn,
        }
    }

    /// A ferry gives way (Rule 15) while the rules make it the give-way vessel of the crossing
    /// and it has still to cross the ASV's track ahead of it; otherwise it stands on (a ship that
    /// has crossed is not the give-way vessel of a crossing any more).
    fn ferry_role(&self, me: &Seen, asv: &Seen) -> Role {
        if self.gives_way_crossing_ahead(me, asv) {
            Role::PassAstern {
                left_of_track: left_of(asv, me.position),
            }
        } else {
            Role::StandOn
        }
    }

    /// Whether this ship gives way to the ASV in a crossing ([`colreg::gives_way_in_crossing`],
    /// the function the ASV's verdicts ask, so that exactly one of the two gives way) and is
    /// ahead of the ASV heading for its track, not yet across it: along and across the channel
    /// where both are on the reach (the ASV's track follows the river round a bend, where a
    /// straight line along its course would leave a ferry bound for it on the outside), else
    /// along the ASV's course over ground.
    fn gives_way_crossing_ahead(&self, me: &Seen, asv: &Seen) -> bool {
        let (ahead, towards_track) = match (me.frame, asv.frame) {
            (Some(fm), Some(fa)) => {
                let (asv_along, _) = asv.channel_velocity(&fa);
                let (_, me_across) = me.channel_velocity(&fm);
                (
                    (fm.s - fa.s) * asv_along > 0.0,
                    (fa.offset - fm.offset) * me_across > 0.0,
                )
            }
            _ => {
                let course = colreg::course_of(asv);
                let side = crate::geom::cross(course, me.position - asv.position);
                (
                    (me.position - asv.position).dot(course) > 0.0,
                    side * crate::geom::cross(course, me.velocity) < 0.0,
                )
            }
        };
        colreg::gives_way_in_crossing(me, asv) && ahead && towards_track
    }

    /// The heading this ship steers for when it does not avoid with an APF method, or `None`
    /// when balance control along its lane ([`TargetShip::lane_now`]) steers it. `me` is this
    /// ship as the COLREGs analysis sees it, given for one that keeps the rules.
    ///
    /// Passing astern of the ASV, it holds off the ASV's track until the ASV is past: while the
    /// ASV has not drawn [`GIVE_WAY_CLEARANCE`] ahead of it along the channel, it steers for
    /// the line that clearance (and the two radii) off the track on its own side (never nearer
    /// its bank than [`BANK_MARGIN`]), sailing along it towards the ASV ([`HOLD_LOOKAHEAD`]
    /// ahead: a turn to starboard, the ASV being on its starboard side), and only then for the
    /// point that far astern of the ASV. Steering for that point from further ahead would take
    /// it across the ASV's bow. (The encounter usually ends first, once the gap opens past its
    /// least, and the ferry makes for its landing.)
    pub fn steering(&self, me: Option<&Seen>, asv: &Seen) -> Option<f64> {
        let here = self.vessel.state.position();
        if let Some(Engagement {
            role: Role::PassAstern { .. },
            ..
        }) = self.engagement
        {
            let need = asv.radius + self.vessel.radius + GIVE_WAY_CLEARANCE;
            if let (Some(fm), Some(fa)) = (me.and_then(|m| m.frame), asv.frame) {
                let (asv_along, _) = asv.channel_velocity(&fa);
                let towards_asv = if asv_along >= 0.0 { -1.0 } else { 1.0 };
                // How far the ASV still has to sail along the channel to be `need` past it.
                if (fa.s - fm.s) * -towards_asv < need {
                    let on_left = fm.offset >= fa.offset;
                    let side = if on_left { 1.0 } else { -1.0 };
                    // Never nearer its bank than the margin, as a lane shift: where its side is
                    // narrower than the clearance it holds as far off the track as the margin
                    // allows, and inside the margin already it keeps its offset (never moving
                    // towards the track for it).
                    let cap = bank_cap(&fm, self.vessel.radius, on_left);
                    let want = fa.offset + side * need;
                    let hold = if on_left {
                        want.min(cap).max(fm.offset.min(want))
                    } else {
                        want.max(cap).min(fm.offset.max(want))
                    };
                    let left = Vec2::new(-fm.tangent.y, fm.tangent.x);
                    let aim = here + fm.tangent * (towards_asv * HOLD_LOOKAHEAD) + left * (hold - fm.offset);
                    return Some(heading_toward(self.vessel.state.psi, here, aim));
                }
            }
            let aim = asv.position - colreg::course_of(asv) * need;
            return Some(heading_toward(self.vessel.state.psi, here, aim));
        }
        self.landing.map(|l| heading_toward(self.vessel.state.psi, here, l))
    }

    /// The lane offset balance control steers for now (its own sense).
    pub fn lane_now(&self, f: &Frame) -> f64 {
        match self.engagement {
            Some(Engagement {
                role: Role::ShiftLane { offset, .. },
                ..
            }) => lane_for_offset(offset, f, self.downstream),
            _ => self.lane_offset,
        }
    }
}

/// Whether `q` lies left of the track of `v` (looking along its course over ground).
fn left_of(v: &Seen, q: Vec2) -> bool {
    crate::geom::cross(colreg::course_of(v), q - v.position) > 0.0
}

/// The along-channel gap between the hulls of `me` and `asv`, m (infinite off the reach).
fn along_gap(me: &Seen, asv: &Seen) -> f64 {
    match (me.frame, asv.frame) {
        (Some(fm), Some(fa)) => (fm.s - fa.s).abs() - me.radius - asv.radius,
        _ => f64::INFINITY,
    }
}

/// The furthest river offset a ship of `radius` at frame `f` shifts to on its left when
/// `to_left` (else on its right): [`BANK_MARGIN`] short of the bank.
fn bank_cap(f: &Frame, radius: f64, to_left: bool) -> f64 {
    if to_left {
        f.half_left - radius - BANK_MARGIN
    } else {
        -f.half_right + radius + BANK_MARGIN
    }
}

/// The heading from `from` to `to`, unwrapped to lie within π of `psi` (headings accumulate turns).
fn heading_toward(psi: f64, from: Vec2, to: Vec2) -> f64 {
    psi + crate::geom::wrap_angle(heading_of(to - from) - psi)
}

/// The river offset a give-way ship at frame `fm` shifts to, to pass the ASV at `fa` with
/// [`GIVE_WAY_CLEARANCE`] between the hulls, on its left when `to_left`, stopping
/// [`BANK_MARGIN`] short of the bank.
fn shift_target(fm: &Frame, fa: &Frame, own_radius: f64, asv_radius: f64, to_left: bool) -> f64 {
    let need = own_radius + asv_radius + GIVE_WAY_CLEARANCE;
    let cap = bank_cap(fm, own_radius, to_left);
    if to_left {
        (fa.offset + need).min(cap)
    } else {
        (fa.offset - need).max(cap)
    }
}
