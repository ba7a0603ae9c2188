//! Placing a scenario's ASV, obstacles and ships on a river, and the errors that name the fields
//! that placed them.

use super::{AsvSpec, Direction, ObstacleSpec, TargetSpec};
use crate::error::{Error, MAX_COORDINATE, Result, within};
use crate::geom::{Vec2, deg};
use crate::river::River;
use crate::traffic::{Obstacle, TargetShip};
use crate::vessel::{Model, Vessel};
use std::fmt::Display;

/// A place in the river: an absolute `position`, or a `station` and lateral `offset` (the three
/// fields every ASV, obstacle and target spec carries). The specs repeat the three fields rather
/// than flatten this struct into them because serde's `flatten` cannot be combined with
/// `deny_unknown_fields`, and rejecting unknown keys matters more.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Placement {
    position: Option<[f64; 2]>,
    station: Option<f64>,
    offset: f64,
}

pub(super) fn place(position: Option<[f64; 2]>, station: Option<f64>, offset: f64) -> Placement {
    Placement {
        position,
        station,
        offset,
    }
}

impl Placement {
    /// The fields that placed the point, for an error about where it lies: `position`, or
    /// `station` and `offset`.
    pub(super) fn fields<F: Display>(&self, field: F) -> PlacedBy<F> {
        PlacedBy {
            field,
            position: self.position.is_some(),
        }
    }

    /// The values of [`Placement::fields`] for an error about the point `q` they placed
    /// (`default_station` where the station was left out), written out only when displayed.
    pub(super) fn values(&self, default_station: f64, q: Vec2) -> PlacedAt {
        PlacedAt {
            position: self.position.is_some(),
            station: self.station.unwrap_or(default_station),
            offset: self.offset,
            point: q,
        }
    }

    pub(super) fn resolve(&self, field: impl Display, river: &River, default_station: f64) -> Result<Vec2> {
        if let Some([x, y]) = self.position {
            within(format_args!("{field}.position[0]"), x, -MAX_COORDINATE, MAX_COORDINATE)?;
            within(format_args!("{field}.position[1]"), y, -MAX_COORDINATE, MAX_COORDINATE)?;
            return Ok(Vec2::new(x, y));
        }
        let s = self.station.unwrap_or(default_station);
        within(format_args!("{field}.station"), s, -MAX_COORDINATE, MAX_COORDINATE)?;
        within(format_args!("{field}.offset"), self.offset, -1e4, 1e4)?;
        if !(0.0..=river.length()).contains(&s) {
            return Err(Error::invalid(
                format!("{field}.station"),
                s,
                format!("must lie on the reach, 0 to {:.1} m", river.length()),
            ));
        }
        Ok(river.point_at(s, self.offset))
    }
}

/// The values that placed a point (see [`Placement::values`]).
pub(super) struct PlacedAt {
    position: bool,
    station: f64,
    offset: f64,
    point: Vec2,
}

impl Display for PlacedAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.point;
        if self.position {
            write!(f, "[{:.3}, {:.3}]", p.x, p.y)
        } else {
            write!(
                f,
                "{}, {} (the point [{:.3}, {:.3}])",
                self.station, self.offset, p.x, p.y
            )
        }
    }
}

/// The fields that placed a point (see [`Placement::fields`]), written out only when displayed.
pub(super) struct PlacedBy<F> {
    field: F,
    position: bool,
}

impl<F: Display> Display for PlacedBy<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let field = &self.field;
        if self.position {
            write!(f, "{field}.position")
        } else {
            write!(f, "{field}.station`, `{field}.offset")
        }
    }
}

pub(super) fn heading_along(river: &River, p: Vec2, direction: Direction) -> f64 {
    let h = river.frame(p).tangent_heading;
    match direction {
        Direction::Downstream => h,
        Direction::Upstream => h + std::f64::consts::PI,
    }
}

/// Fails, naming `field` and showing `value`, unless `p` lies on the reach, between the banks and
/// more than `clearance` from both.
pub(super) fn check_in_water(
    field: impl Display,
    value: impl Display,
    river: &River,
    p: Vec2,
    (clearance, radius_field): (f64, impl Display),
) -> Result<()> {
    let probe = river.probe_global(p);
    let f = probe.frame;
    if !(f.between_banks() && f.s >= 0.0 && f.s <= river.length()) {
        return Err(Error::invalid(field, value, "is not in the river"));
    }
    let (dl, dr) = ((probe.left - p).length(), (probe.right - p).length());
    if dl.min(dr) <= clearance {
        return Err(Error::invalid(
            field,
            value,
            if clearance > 0.0 {
                format!("lies within {clearance} m of a bank, the hull's radius (`{radius_field}`)")
            } else {
                "lies on a bank".to_string()
            },
        ));
    }
    Ok(())
}

impl AsvSpec {
    /// The ASV placed on `river`: on the reach, in the water and clear of the banks by its radius.
    pub(crate) fn place(&self, river: &River) -> Result<Vessel> {
        let at = place(self.position, self.station, self.offset);
        let p = at.resolve("asv", river, 10.0)?;
        check_in_water(
            at.fields("asv"),
            at.values(10.0, p),
            river,
            p,
            (self.radius, "asv.radius"),
        )?;
        let psi = self
            .heading_deg
            .map(deg)
            .unwrap_or_else(|| heading_along(river, p, Direction::Downstream));
        let mut asv = Vessel::new(
            Model::build(self.model, &self.dynamics),
            p,
            psi,
            self.speed,
            self.radius,
        )?;
        asv.autopilot = self.autopilot;
        Ok(asv)
    }
}

/// Fails when a contact of `radius` placed at `at` overlaps `asv` at the start.
fn clear_of_asv(
    field: Indexed,
    at: &Placement,
    q: Vec2,
    default_station: f64,
    radius: f64,
    asv: &Vessel,
) -> Result<()> {
    if (q - asv.state.position()).length() <= radius + asv.radius {
        return Err(Error::invalid(
            at.fields(field),
            at.values(default_station, q),
            "overlaps the ASV at the start",
        ));
    }
    Ok(())
}

impl ObstacleSpec {
    /// The obstacle placed on `river` as entry `field` of a scenario: centred in the water and
    /// clear of `asv`.
    pub(crate) fn place(&self, field: Indexed, river: &River, asv: &Vessel) -> Result<Obstacle> {
        let at = place(self.position, self.station, self.offset);
        let mid = river.length() / 2.0;
        let q = at.resolve(field, river, mid)?;
        check_in_water(at.fields(field), at.values(mid, q), river, q, (0.0, ""))?;
        clear_of_asv(field, &at, q, mid, self.radius, asv)?;
        Ok(Obstacle {
            position: q,
            radius: self.radius,
        })
    }
}

impl TargetSpec {
    /// The ship placed on `river` as entry `field` of a scenario: in the water and clear of the
    /// banks by its radius, clear of `asv`, and a ferry's landing in the water too.
    pub(crate) fn place(&self, field: Indexed, river: &River, asv: &Vessel) -> Result<TargetShip> {
        let at = place(self.position, self.station, self.offset);
        let mid = river.length() / 2.0;
        let q = at.resolve(field, river, mid)?;
        let radius = format_args!("{field}.radius");
        check_in_water(at.fields(field), at.values(mid, q), river, q, (self.radius, radius))?;
        clear_of_asv(field, &at, q, mid, self.radius, asv)?;
        let landing = match self.landing_offset {
            Some(o) => {
                let l = river.point_at(river.frame(q).s, o);
                let shown = format_args!("{o} (the point [{:.3}, {:.3}])", l.x, l.y);
                let radius = format_args!("{field}.radius");
                check_in_water(
                    format_args!("{field}.landing_offset"),
                    shown,
                    river,
                    l,
                    (self.radius, radius),
                )?;
                Some(l)
            }
            None => None,
        };
        let psi = match (self.heading_deg, landing) {
            (Some(h), _) => deg(h),
            (None, Some(l)) => crate::geom::heading_of(l - q),
            (None, None) => heading_along(river, q, self.direction),
        };
        Ok(TargetShip {
            vessel: Vessel::new(Model::of_kind(self.model), q, psi, self.speed, self.radius)?,
            lane_offset: self.lane_offset,
            downstream: self.direction == Direction::Downstream,
            landing,
            start: q,
            avoidance: self.avoidance,
            conduct: self.conduct,
            engagement: None,
            active: true,
            gone: false,
        })
    }
}

/// The name of entry `i` of a list field, `obstacles[2]`, written out only when displayed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Indexed(pub(crate) &'static str, pub(crate) usize);

impl Display for Indexed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}]", self.0, self.1)
    }
}
