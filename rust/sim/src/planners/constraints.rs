//! The tests `vo` and `sbmpc` share: the relative motion of a contact, whether a heading keeps
//! clear of the banks, and whether it breaks Rule 14 or 15 towards a contact (the constraints'
//! form is Y. Kuwata, M. T. Wolf, D. Zarzhitsky and T. L. Huntsberger, "Safe maritime autonomous
//! navigation with COLREGS, using velocity obstacles", IEEE Journal of Oceanic Engineering 39(1):
//! 110–119, 2014; the horizon and margins are this project's).

use super::types::{ApfParams, ObstacleView, OwnShip};
use crate::geom::{Vec2, cross, unit};

/// Look-ahead for the velocity obstacles and the COLREGs constraints, s.
pub const HORIZON: f64 = 60.0;
/// A closest approach nearer than `d_0` plus this is a risk of collision, m.
pub const RISK_MARGIN: f64 = 20.0;
/// Speed below which a contact is static (no COLREGs constraint), m/s.
const STATIC_SPEED: f64 = 0.05;

/// Relative motion of a contact: time and gap between the hulls at the closest approach within
/// `[0, horizon]`, and the first time the gap falls to `gap`, if it does within the horizon.
pub(crate) fn approach(rel: Vec2, v_rel: Vec2, radii: f64, gap: f64, horizon: f64) -> (f64, f64, Option<f64>) {
    let vv = v_rel.length_squared();
    let t_cpa = if vv > 0.0 {
        (-rel.dot(v_rel) / vv).clamp(0.0, horizon)
    } else {
        0.0
    };
    let miss = (rel + v_rel * t_cpa).length() - radii;
    // |rel + v t| = radii + gap: the smaller root.
    let r = radii + gap;
    let (b, c) = (rel.dot(v_rel), rel.length_squared() - r * r);
    let hit = if c <= 0.0 {
        // Already within the gap: a hit only if still closing, so opening headings stay open.
        (b < 0.0).then_some(0.0)
    } else if vv > 0.0 && b < 0.0 && b * b - vv * c >= 0.0 {
        Some((-b - (b * b - vv * c).sqrt()) / vv).filter(|t| *t <= horizon)
    } else {
        None
    };
    (t_cpa, miss, hit)
}

/// Whether sailing `theta` for `horizon` keeps the hull of `own` (with channel heading `channel`)
/// `d_0` clear of both banks: its lateral displacement `u sin(θ − channel) · horizon` (positive to
/// port) against the present bank distances, and, where there is a bank astern (a ferry's), its
/// displacement back along the channel against that bank's distance.
pub(crate) fn clear_of_banks(p: &ApfParams, own: &OwnShip, channel: f64, theta: f64, horizon: f64) -> bool {
    let lateral = own.velocity.length() * (theta - channel).sin() * horizon;
    let room = own.radius + p.d_0;
    lateral < own.d_left - room
        && -lateral < own.d_right - room
        && (own.d_astern.is_infinite()
            || -own.velocity.length() * (theta - channel).cos() * horizon < own.d_astern - room)
}

/// Whether heading `theta` (at the present speed) breaks a rule towards `ob`: with a risk of
/// collision on the present course (closing, a closest approach within [`HORIZON`] nearer than
/// `d_0 +` [`RISK_MARGIN`]), passing a head-on contact (opposite direction along the channel,
/// unit vector `along`) with it not on the port side at the closest approach (Rule 14), or
/// crossing ahead of a crossing contact on the starboard side (Rule 15). Static contacts have no
/// rule.
pub(crate) fn breaks_colregs(p: &ApfParams, own: &OwnShip, along: Vec2, theta: f64, ob: &ObstacleView) -> bool {
    if ob.velocity.length() < STATIC_SPEED {
        return false;
    }
    let rel = ob.position - own.position;
    let radii = own.radius + ob.radius;
    let (_, miss_now, _) = approach(rel, ob.velocity - own.velocity, radii, 0.0, HORIZON);
    if miss_now >= p.d_0 + RISK_MARGIN || rel.dot(own.velocity - ob.velocity) <= 0.0 {
        return false;
    }
    let v = unit(theta) * own.velocity.length();
    let (t_cpa, _, _) = approach(rel, ob.velocity - v, radii, 0.0, HORIZON);
    if t_cpa <= 0.0 {
        // The heading opens the range from now on: it passes on no side and crosses no track.
        return false;
    }
    let at_cpa = rel + (ob.velocity - v) * t_cpa;
    let (u_ob, c_ob) = (ob.velocity.dot(along), cross(along, ob.velocity));
    let own_course = own.velocity.normalize_or_zero();
    if u_ob < 0.0 && u_ob.abs() >= c_ob.abs() {
        cross(unit(theta), at_cpa) <= 0.0
    } else if c_ob.abs() > u_ob.abs() && cross(own_course, rel) < 0.0 {
        (-at_cpa).dot(ob.velocity.normalize_or_zero()) >= 0.0
    } else {
        false
    }
}
