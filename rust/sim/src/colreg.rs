//! COLREGs analysis of an episode: for each obstacle, the encounter type when it first comes
//! within the planner's influence range, the closest point of approach (CPA), and the side the
//! ASV evaded to.
//!
//! Encounter types (relative bearing `β` of the obstacle from the ASV's bow, `β_t` of the ASV from
//! the obstacle's bow, both in (−180°, 180°]):
//! - `static`: the obstacle moves slower than 0.05 m/s;
//! - `overtaking` (the ASV overtakes, Rule 13): the ASV comes from more than 22.5° abaft the
//!   target's beam, `|β_t| > 112.5°`, and closes on it;
//! - `overtaken`: the target comes from more than 22.5° abaft the ASV's beam, `|β| > 112.5°`;
//! - `head-on` (Rule 14): each lies within ±13° of the other's bow, `|β| ≤ 13°` and `|β_t| ≤ 13°`;
//! - `crossing` (Rule 15): anything else.
//!
//! Passing side: at the CPA the obstacle lies on the ASV's port side (`β > 0`) when the ASV
//! evaded to starboard, on its starboard side when it evaded to port.

use crate::geom::{Vec2, cross, heading_of, wrap_angle};
use serde::{Deserialize, Serialize};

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
    /// Encounter type, fixed at first entry into the influence range (or at the CPA if the
    /// obstacle never entered it).
    pub encounter: Option<Encounter>,
    /// Time of first entry into the influence range, s.
    pub entered_at: Option<f64>,
    /// Smallest gap between the hulls so far, m.
    pub min_distance: f64,
    /// Time of that smallest gap, s.
    pub cpa_time: f64,
    /// Side the ASV evaded to, judged at the CPA.
    pub evaded_to: Side,
    /// Side the ASV passed to, judged the first time the obstacle fell abaft the ASV's beam
    /// after entering the influence range (what the reward's COLREGs term looks at).
    pub passed: Option<Side>,
    /// Encounter type as it would be classified at the CPA (used when never entered).
    cpa_encounter: Encounter,
}

impl Default for EncounterRecord {
    fn default() -> Self {
        EncounterRecord {
            encounter: None,
            entered_at: None,
            min_distance: f64::INFINITY,
            cpa_time: 0.0,
            evaded_to: Side::Starboard,
            passed: None,
            cpa_encounter: Encounter::Static,
        }
    }
}

impl EncounterRecord {
    /// Updates the record with the state at time `t`; `in_influence` tells whether the
    /// planner's field acts on the ASV from this obstacle now.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        t: f64,
        own_pos: Vec2,
        own_heading: f64,
        own_vel: Vec2,
        own_radius: f64,
        ob_pos: Vec2,
        ob_vel: Vec2,
        ob_radius: f64,
        in_influence: bool,
    ) {
        if self.encounter.is_none() && in_influence {
            self.encounter = Some(classify(own_pos, own_vel, ob_pos, ob_vel));
            self.entered_at = Some(t);
        }
        let side_of = |rel: Vec2| {
            if cross(crate::geom::unit(own_heading), rel) > 0.0 {
                Side::Starboard
            } else {
                Side::Port
            }
        };
        if self.entered_at.is_some() && self.passed.is_none() {
            let rel = ob_pos - own_pos;
            if rel.dot(crate::geom::unit(own_heading)) < 0.0 {
                self.passed = Some(side_of(rel));
            }
        }
        let gap = (ob_pos - own_pos).length() - own_radius - ob_radius;
        if gap < self.min_distance {
            self.min_distance = gap;
            self.cpa_time = t;
            self.evaded_to = side_of(ob_pos - own_pos);
            self.cpa_encounter = classify(own_pos, own_vel, ob_pos, ob_vel);
        }
    }

    /// The encounter type: at entry, or at the CPA when the obstacle never came within range.
    pub fn encounter_type(&self) -> Encounter {
        self.encounter.unwrap_or(self.cpa_encounter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
                own,
                0.0,
                Vec2::new(1.0, 0.0),
                1.0,
                Vec2::new(50.0, 6.0),
                Vec2::ZERO,
                1.0,
                false,
            );
        }
        assert_eq!(rec.evaded_to, Side::Starboard);
        assert_eq!(rec.cpa_time, 50.0);
        assert!((rec.min_distance - 4.0).abs() < 1e-12);
        assert_eq!(rec.encounter_type(), Encounter::Static);
        // Never within the influence range: never judged as passed.
        assert_eq!(rec.passed, None);
    }

    #[test]
    fn passed_side_is_judged_once_abaft_the_beam() {
        let mut rec = EncounterRecord::default();
        for k in 0..100 {
            let t = k as f64;
            let own = Vec2::new(t, 0.0);
            let inside = (30.0..60.0).contains(&t);
            rec.update(
                t,
                own,
                0.0,
                Vec2::new(1.0, 0.0),
                1.0,
                Vec2::new(50.0, -6.0),
                Vec2::ZERO,
                1.0,
                inside,
            );
            if t <= 50.0 {
                assert_eq!(rec.passed, None, "t = {t}");
            }
        }
        assert_eq!(rec.passed, Some(Side::Port));
        assert_eq!(rec.evaded_to, Side::Port);
    }
}
