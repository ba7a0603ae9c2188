//! What an encounter is, who gives way, and when two vessels would meet soon.
//!
//! **When an encounter is decided.** At the first instant that either the obstacle comes within
//! the planner's influence range, or, in the river frame, the two would meet within
//! [`DECISION_HORIZON`] (the along-channel gap over the along-channel closing speed) with their
//! tracks laterally overlapping (the lateral gap between the hulls at most [`OVERLAP`]); for a
//! crossing, within the horizon and [`OVERLAP`] at their river-frame closest approach
//! ([`meeting_soon`]). Target ships that keep the rules use the same test. The type is fixed
//! then, so it is decided early (by time to the meeting, not at the planner's range) and stays
//! stable through a bend.
//!
//! **Types in the river frame** (both vessels on the reach). The aspect is judged from each
//! vessel's course through the water, its heading (a ship stemming a current is under way
//! whatever its speed over ground): `u` and `c` are the along-channel and across-channel
//! components of its heading, `s` its station.
//! - `static`: the obstacle is not under way (a static obstacle, a moored or stopped ship);
//! - `crossing` (Rule 15): the target heads more across the channel than along it, `|c| > |u|`;
//! - `head-on` (Rule 14): they head in opposite directions along the channel;
//! - `overtaking` (Rule 13): the same direction, the target ahead;
//! - `overtaken` (Rule 17 for the ASV): the same direction, the target astern.
//!
//! **Open-water fallback**, where a vessel is off the reach (relative bearing `β` of the obstacle
//! from the ASV's bow, `β_t` of the ASV from the obstacle's bow, both in (−180°, 180°]):
//! - `static`: the obstacle is not under way;
//! - `overtaking` (the ASV overtakes, Rule 13): the ASV comes from more than 22.5° abaft the
//!   target's beam, `|β_t| > 112.5°`, and closes on it;
//! - `overtaken`: the target comes from more than 22.5° abaft the ASV's beam, `|β| > 112.5°`;
//! - `head-on` (Rule 14): each lies within ±13° of the other's bow, `|β| ≤ 13°` and `|β_t| ≤ 13°`;
//! - `crossing` (Rule 15): anything else.
//!
//! **Who gives way in a crossing** ([`gives_way_in_crossing`]), in the river frame: the vessel
//! that moves along the channel gives way to a crossing vessel that comes from her starboard
//! side, i.e. one heading across the channel towards her port side (which bank it leaves,
//! relative to her direction of travel), and stands on for one heading the other way; the
//! crossing vessel takes the other role. Round a bend the bow bearing of a ferry can put it on
//! the wrong side; the channel cannot. Rule-keeping traffic asks the same function, so that
//! exactly one of the two gives way.
//!
//! **Judged from both sides** (two agents, [`classify_two_sided`]): crossing where exactly one of
//! the two heads more across the channel than along it, whichever; two vessels heading across it
//! (ferries) meet along their crossings as two ships meet along the channel. Each side then finds
//! the mirror of the other's type.

use super::{ABAFT_BEAM, DECISION_HORIZON, Encounter, HEAD_ON_SECTOR, OVERLAP, STATIC_SPEED, Seen};
use crate::geom::{Vec2, cross, heading_of, unit, wrap_angle};
use crate::river::Frame;

/// The unit course over ground of `v` (its heading when it barely moves).
pub fn course_of(v: &Seen) -> Vec2 {
    course(v.velocity, v.heading)
}

/// [`course_of`] a vessel with this velocity over ground and heading.
pub(super) fn course(velocity: Vec2, heading: f64) -> Vec2 {
    if velocity.length() > STATIC_SPEED {
        velocity.normalize_or_zero()
    } else {
        unit(heading)
    }
}

/// Along-channel and across-channel components of the unit heading of `v` in the frame `f`.
fn aspect(v: &Seen, f: &Frame) -> (f64, f64) {
    let h = unit(v.heading);
    (h.dot(f.tangent), cross(f.tangent, h))
}

/// The type of the encounter between `own` and `ob` in the river frame, or `None` when either
/// is off the reach (a static obstacle is static anywhere).
pub fn classify_in_river(own: &Seen, ob: &Seen) -> Option<Encounter> {
    if !ob.under_way {
        return Some(Encounter::Static);
    }
    let (fo, ft) = (own.frame?, ob.frame?);
    let (u_own, _) = aspect(own, &fo);
    let (u_ob, c_ob) = aspect(ob, &ft);
    if c_ob.abs() > u_ob.abs() {
        return Some(Encounter::Crossing);
    }
    Some(along_a_way(u_own, u_ob, ft.s - fo.s))
}

/// Two vessels heading along one way (the channel, or, for two ferries, the crossing), with
/// components `way_own` and `way_ob` of their headings along it and the other `gap` further
/// along it: head-on in opposite directions, else overtaking the one ahead or overtaken.
fn along_a_way(way_own: f64, way_ob: f64, gap: f64) -> Encounter {
    if way_own * way_ob < 0.0 {
        Encounter::HeadOn
    } else if gap * way_own.signum() > 0.0 {
        Encounter::Overtaking
    } else {
        Encounter::Overtaken
    }
}

/// [`classify_in_river`] for an encounter judged from both sides (the other vessel an agent
/// too), symmetric in the two: crossing where exactly one of them heads more across the channel
/// than along it; where both do (two ferries), as two ships along the channel with the axes
/// swapped, the crossing their way: head-on when they head towards opposite banks, else
/// overtaking or overtaken by which is further across. So each side finds the mirror of the
/// other's type (both on the reach; off it, the open-water fallback [`classify`] is not
/// symmetric), and in a crossing exactly one of the two gives way ([`gives_way_in_crossing`]).
/// A ferry's records use it of every vessel: a ferry heading across meets a ship on a lane in a
/// crossing whether or not that ship judges it too.
pub fn classify_two_sided(own: &Seen, ob: &Seen) -> Option<Encounter> {
    if !ob.under_way {
        return Some(Encounter::Static);
    }
    let (fo, ft) = (own.frame?, ob.frame?);
    let (u_own, c_own) = aspect(own, &fo);
    let (u_ob, c_ob) = aspect(ob, &ft);
    let own_across = c_own.abs() > u_own.abs();
    if own_across != (c_ob.abs() > u_ob.abs()) {
        return Some(Encounter::Crossing);
    }
    // Level along the way, which of the two is ahead is told across it, so that exactly one
    // side finds the other ahead.
    let (along, across) = if own_across {
        (ft.offset - fo.offset, ft.s - fo.s)
    } else {
        (ft.s - fo.s, ft.offset - fo.offset)
    };
    let gap = if along != 0.0 { along } else { across };
    Some(if own_across {
        along_a_way(c_own, c_ob, gap)
    } else {
        along_a_way(u_own, u_ob, gap)
    })
}

/// The open-water type of the encounter between `own` and `ob`, from the bow bearings.
pub fn classify(own: &Seen, ob: &Seen) -> Encounter {
    if !ob.under_way {
        return Encounter::Static;
    }
    let beta = relative_bearing(own.position, own.heading, ob.position);
    let beta_t = relative_bearing(ob.position, ob.heading, own.position);
    let closing = (own.velocity - ob.velocity).dot(ob.position - own.position) > 0.0;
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

/// Whether `own` gives way to `other` in a crossing (see the module docs): in the river frame
/// where one of the two moves along the channel and the other across it, else (both off the
/// reach, or both crossing) by the bow bearing, `other` lying to starboard of `own`'s heading.
/// For two vessels in a crossing, exactly one of `gives_way_in_crossing(a, b)` and
/// `gives_way_in_crossing(b, a)` is true wherever the river frame decides.
pub fn gives_way_in_crossing(own: &Seen, other: &Seen) -> bool {
    if let (Some(fo), Some(ft)) = (own.frame, other.frame) {
        let (u_own, c_own) = aspect(own, &fo);
        let (u_other, c_other) = aspect(other, &ft);
        let (own_along, other_along) = (c_own.abs() <= u_own.abs(), c_other.abs() <= u_other.abs());
        if own_along && !other_along {
            // The crossing vessel heads towards own's port side: it comes from her starboard.
            return c_other * u_own.signum() > 0.0;
        }
        if !own_along && other_along {
            return c_own * u_other.signum() <= 0.0;
        }
    }
    relative_bearing(own.position, own.heading, other.position) < 0.0
}

/// Relative bearing of `to` seen from `from` with heading `course`, in (−π, π].
pub fn relative_bearing(from: Vec2, course: f64, to: Vec2) -> f64 {
    wrap_angle(heading_of(to - from) - course)
}

/// A vessel's place and velocity in the river frame: station, lateral offset (positive to the
/// left looking downstream), along-channel and across-channel velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelTrack {
    pub s: f64,
    pub offset: f64,
    pub u: f64,
    pub c: f64,
}

impl ChannelTrack {
    /// A vessel at `f` moving over ground at `velocity`.
    pub fn of(f: &Frame, velocity: Vec2) -> ChannelTrack {
        ChannelTrack {
            s: f.s,
            offset: f.offset,
            u: velocity.dot(f.tangent),
            c: cross(f.tangent, velocity),
        }
    }
}

/// The closest approach of `a` and `b` moving straight in the river frame within `horizon` s
/// from now: the gap between hulls whose radii sum to `radii`, m, and its time, s. Straight in
/// the river frame is along the bends of the channel, so that two ships each keeping a lane are
/// predicted to pass their lanes' distance apart.
pub fn predicted_cpa(a: &ChannelTrack, b: &ChannelTrack, radii: f64, horizon: f64) -> (f64, f64) {
    let d = Vec2::new(b.s - a.s, b.offset - a.offset);
    let v = Vec2::new(b.u - a.u, b.c - a.c);
    let vv = v.length_squared();
    let t = if vv > 1e-12 {
        (-d.dot(v) / vv).clamp(0.0, horizon)
    } else {
        0.0
    };
    ((d + v * t).length() - radii, t)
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A vessel of radius 1 heading along its velocity (under way if it moves), off any river.
    pub(crate) fn seen(position: Vec2, velocity: Vec2) -> Seen {
        Seen {
            position,
            velocity,
            heading: heading_of(velocity),
            radius: 1.0,
            under_way: velocity.length() > STATIC_SPEED,
            frame: None,
        }
    }

    /// A straight reach along x, 200 m wide: `position` in its frame.
    pub(crate) fn on_straight(position: Vec2) -> Frame {
        Frame {
            s: position.x,
            offset: position.y,
            tangent_heading: 0.0,
            tangent: Vec2::X,
            half_left: 100.0,
            half_right: 100.0,
        }
    }

    #[test]
    fn classification_of_textbook_geometries() {
        let own = seen(Vec2::ZERO, Vec2::new(2.5, 0.0));
        let at = |x: f64, y: f64, vx: f64, vy: f64| seen(Vec2::new(x, y), Vec2::new(vx, vy));
        assert_eq!(classify(&own, &at(40.0, 1.0, 0.0, 0.0)), Encounter::Static);
        assert_eq!(classify(&own, &at(40.0, 2.0, -1.5, 0.0)), Encounter::HeadOn);
        assert_eq!(classify(&own, &at(40.0, 2.0, 0.7, 0.0)), Encounter::Overtaking);
        assert_eq!(classify(&own, &at(-40.0, 2.0, 4.0, 0.0)), Encounter::Overtaken);
        assert_eq!(classify(&own, &at(40.0, 40.0, 0.0, -2.0)), Encounter::Crossing);
    }

    #[test]
    fn the_aspect_is_the_heading_and_a_ship_stemming_the_current_is_under_way() {
        // Heading upstream (−x) at 0.6 m/s through the water against a 0.6 m/s current: no speed
        // over ground, yet under way and meeting the ASV head-on; and one barely making way
        // against a stronger current, carried downstream, still heads upstream.
        let own = Seen {
            frame: Some(on_straight(Vec2::ZERO)),
            ..seen(Vec2::ZERO, Vec2::new(2.0, 0.0))
        };
        for over_ground in [0.0, 0.3] {
            let ob = Seen {
                heading: std::f64::consts::PI,
                under_way: true,
                frame: Some(on_straight(Vec2::new(300.0, 0.0))),
                ..seen(Vec2::new(300.0, 0.0), Vec2::new(over_ground, 0.0))
            };
            assert_eq!(classify_in_river(&own, &ob), Some(Encounter::HeadOn));
            assert_eq!(classify(&own, &ob), Encounter::HeadOn);
        }
        let moored = Seen {
            under_way: false,
            ..seen(Vec2::new(300.0, 0.0), Vec2::new(0.3, 0.0))
        };
        assert_eq!(classify_in_river(&own, &moored), Some(Encounter::Static));
    }

    /// A vessel at `s`, `offset` of a reach whose channel heads `channel` there, heading
    /// `heading` at 1 m/s.
    fn in_bend(s: f64, offset: f64, channel: f64, heading: f64) -> Seen {
        Seen {
            position: Vec2::new(s, offset),
            velocity: unit(heading),
            heading,
            radius: 1.0,
            under_way: true,
            frame: Some(Frame {
                s,
                offset,
                tangent_heading: channel,
                tangent: unit(channel),
                half_left: 60.0,
                half_right: 60.0,
            }),
        }
    }

    #[test]
    fn crossing_roles_come_from_the_channel_and_exactly_one_vessel_gives_way() {
        use std::f64::consts::FRAC_PI_2;
        // A ferry leaving the right bank (heading across to the left, +90° from the channel) is
        // on the starboard hand of a vessel going downstream and on the port hand of one going
        // upstream, wherever the bend turns the two frames and whatever the bow bearing says.
        for (channel_own, channel_ferry) in [(0.0, 0.0), (0.0, 1.2), (0.0, -1.2), (2.0, 0.4)] {
            for downstream in [true, false] {
                let own_heading = channel_own + if downstream { 0.0 } else { std::f64::consts::PI };
                let own = in_bend(0.0, 0.0, channel_own, own_heading);
                for (from_right, ferry_heading) in [(true, FRAC_PI_2), (false, -FRAC_PI_2)] {
                    let ferry = in_bend(150.0, 0.0, channel_ferry, channel_ferry + ferry_heading);
                    let asv_gives_way = gives_way_in_crossing(&own, &ferry);
                    assert_eq!(asv_gives_way, from_right == downstream, "{channel_ferry} {downstream}");
                    assert_ne!(asv_gives_way, gives_way_in_crossing(&ferry, &own));
                }
            }
        }
        // Round a left bend a ferry from the starboard bank can bear to port of the bow: the
        // bearing would make the ASV the stand-on vessel, the channel does not.
        let own = in_bend(0.0, 0.0, 0.0, 0.0);
        let ferry = Seen {
            position: Vec2::new(150.0, 80.0),
            ..in_bend(150.0, -40.0, 1.5, 1.5 + FRAC_PI_2)
        };
        assert!(relative_bearing(own.position, own.heading, ferry.position) > 0.0);
        assert!(gives_way_in_crossing(&own, &ferry));
        assert!(!gives_way_in_crossing(&ferry, &own));
    }

    #[test]
    fn the_predicted_cpa_follows_the_channel() {
        let a = ChannelTrack {
            s: 0.0,
            offset: 0.0,
            u: 2.0,
            c: 0.0,
        };
        let b = ChannelTrack {
            s: 200.0,
            offset: 12.0,
            u: -1.0,
            c: 0.0,
        };
        let (gap, t) = predicted_cpa(&a, &b, 2.0, 600.0);
        assert!((gap - 10.0).abs() < 1e-9 && (t - 200.0 / 3.0).abs() < 1e-9, "{gap} {t}");
        // Cut at the horizon, and at the present when they separate.
        let (gap, t) = predicted_cpa(&a, &b, 2.0, 30.0);
        assert!((t - 30.0).abs() < 1e-12 && gap > 100.0);
        let (_, t) = predicted_cpa(&b, &ChannelTrack { s: 300.0, ..b }, 0.0, 60.0);
        assert_eq!(t, 0.0);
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
                    under_way: true,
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
