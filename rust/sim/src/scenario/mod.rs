//! Scenario specifications: plain data (serde), read from TOML, from JSON or from a Python dict,
//! with every unknown key rejected and every value checked before a world is built.
//!
//! ```toml
//! name = "example"
//! [river]
//! kind = "generated"      # or "kerian", "geojson", "csv", "banks"
//! seed = 7
//! length = 1200.0
//! [current]
//! max_speed = 0.5
//! [asv]
//! station = 10.0          # or position = [x, y]
//! speed = 2.5
//! [[obstacles]]
//! station = 400.0
//! offset = -3.0
//! radius = 5.0
//! [[targets]]
//! station = 900.0
//! direction = "upstream"
//! speed = 1.5
//! ```
//!
//! The built-in scenarios of the source paper are [`Scenario::paper_overtaking`] and
//! [`Scenario::paper_head_on`].

use crate::error::{Error, MAX_COORDINATE, MAX_SPEED, Result, within};
use crate::geom::{Vec2, deg};
use crate::planners::{ApfParams, Method};
use crate::river::{Crs, Current, GeneratorParams, River, kerian_reach};

mod random;
use crate::traffic::{Conduct, Obstacle, TargetShip};
use crate::vessel::{Autopilot, Model, ModelKind, Vessel};
use crate::world::{Contacts, SimParams, World};
pub use random::{RandomParams, Split};
use serde::{Deserialize, Serialize};
use std::fmt::Display;
use std::sync::Arc;

/// Where the river comes from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RiverSpec {
    /// The built-in Kerian reach of the paper.
    #[default]
    Kerian,
    /// A procedural river.
    Generated(GeneratorParams),
    /// Bank lines from a GeoJSON file, in longitude and latitude (RFC 7946) unless `crs` is
    /// `"planar"` or the document declares a projected CRS (see [`crate::river::Crs`]).
    Geojson {
        path: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        crs: Option<Crs>,
    },
    /// Bank lines from a CSV file (`bank,x,y`).
    Csv { path: String },
    /// Bank lines given inline, upstream to downstream.
    Banks { left: Vec<[f64; 2]>, right: Vec<[f64; 2]> },
}

impl RiverSpec {
    /// Builds the river.
    pub fn build(&self) -> Result<River> {
        let pts = |v: &[[f64; 2]]| v.iter().map(|p| Vec2::new(p[0], p[1])).collect::<Vec<_>>();
        match self {
            RiverSpec::Kerian => kerian_reach(),
            RiverSpec::Generated(p) => {
                p.validate("river.")?;
                p.generate()
            }
            RiverSpec::Geojson { path, crs } => River::from_geojson_file(path, *crs),
            RiverSpec::Csv { path } => River::from_csv_file(path),
            RiverSpec::Banks { left, right } => River::from_banks(pts(left), pts(right)),
        }
    }
}

/// Direction of travel along the river.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    #[default]
    Downstream,
    Upstream,
}

/// A place in the river: an absolute `position`, or a `station` and lateral `offset` (the three
/// fields every ASV, obstacle and target spec carries). The specs repeat the three fields rather
/// than flatten this struct into them because serde's `flatten` cannot be combined with
/// `deny_unknown_fields`, and rejecting unknown keys matters more.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Placement {
    position: Option<[f64; 2]>,
    station: Option<f64>,
    offset: f64,
}

fn place(position: Option<[f64; 2]>, station: Option<f64>, offset: f64) -> Placement {
    Placement {
        position,
        station,
        offset,
    }
}

impl Placement {
    /// The fields that placed the point, for an error about where it lies: `position`, or
    /// `station` and `offset`.
    fn fields<F: Display>(&self, field: F) -> PlacedBy<F> {
        PlacedBy {
            field,
            position: self.position.is_some(),
        }
    }

    /// The values of [`Placement::fields`] for an error about the point `q` they placed
    /// (`default_station` where the station was left out), written out only when displayed.
    fn values(&self, default_station: f64, q: Vec2) -> PlacedAt {
        PlacedAt {
            position: self.position.is_some(),
            station: self.station.unwrap_or(default_station),
            offset: self.offset,
            point: q,
        }
    }

    fn resolve(&self, field: impl Display, river: &River, default_station: f64) -> Result<Vec2> {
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
struct PlacedAt {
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
struct PlacedBy<F> {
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

/// The ASV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AsvSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    pub offset: f64,
    /// Initial heading, degrees (counter-clockwise from east); default: along the river.
    pub heading_deg: Option<f64>,
    /// Constant surge-speed setpoint, m/s.
    pub speed: f64,
    /// Hull radius for collisions, m.
    pub radius: f64,
    /// Dynamics model.
    pub model: ModelKind,
    /// Lane the expert planners keep, m from the centreline, positive to port.
    pub lane_offset: f64,
    /// Heading autopilot gains.
    pub autopilot: Autopilot,
}

impl Default for AsvSpec {
    fn default() -> Self {
        AsvSpec {
            position: None,
            station: None,
            offset: 0.0,
            heading_deg: None,
            speed: 2.5,
            radius: 2.0,
            model: ModelKind::Nomoto,
            lane_offset: 0.0,
            autopilot: Autopilot::default(),
        }
    }
}

/// A static circular obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    #[serde(default)]
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    #[serde(default)]
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    #[serde(default)]
    pub offset: f64,
    /// Radius, m.
    pub radius: f64,
}

/// A target ship.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Absolute position `[x, y]`, m; wins over `station`/`offset`.
    #[serde(default)]
    pub position: Option<[f64; 2]>,
    /// Station along the centreline, m.
    #[serde(default)]
    pub station: Option<f64>,
    /// Lateral offset from the centreline, m, positive to the left looking downstream.
    #[serde(default)]
    pub offset: f64,
    /// Direction of travel.
    #[serde(default)]
    pub direction: Direction,
    /// Constant speed through the water, m/s.
    pub speed: f64,
    /// Lane offset, m from the centreline, positive to the target's own port side.
    #[serde(default)]
    pub lane_offset: f64,
    /// Hull radius, m (ASV-sized by default).
    #[serde(default = "default_radius")]
    pub radius: f64,
    /// Initial heading, degrees; default: along the river in its direction of travel.
    #[serde(default)]
    pub heading_deg: Option<f64>,
    /// How it avoids others: "balance" (no avoidance, default) or an APF method, with which it
    /// avoids everything without regard to the rules.
    #[serde(default = "default_avoidance")]
    pub avoidance: Method,
    /// Its conduct towards the ASV: "ignores-rules" (default: it holds its lane or crossing) or
    /// "keeps-rules" (it gives way where the COLREGs make it the give-way vessel and stands on
    /// otherwise; see `traffic`). A ship that keeps the rules steers itself: `avoidance` must be
    /// "balance".
    #[serde(default)]
    pub conduct: Conduct,
    /// Makes it a ferry: instead of a lane, it steers straight for a landing at its starting
    /// station, this far from the centreline (m, positive to the left looking downstream), and
    /// moors there. Its heading defaults to the landing's bearing.
    #[serde(default)]
    pub landing_offset: Option<f64>,
    /// Dynamics model.
    #[serde(default = "default_model")]
    pub model: ModelKind,
}

impl Default for TargetSpec {
    /// An ASV-sized ship on the centreline, sailing downstream at rest, that ignores the rules.
    fn default() -> Self {
        TargetSpec {
            position: None,
            station: None,
            offset: 0.0,
            direction: Direction::Downstream,
            speed: 0.0,
            lane_offset: 0.0,
            radius: default_radius(),
            heading_deg: None,
            avoidance: default_avoidance(),
            conduct: Conduct::IgnoresRules,
            landing_offset: None,
            model: default_model(),
        }
    }
}

fn default_radius() -> f64 {
    2.0
}
fn default_avoidance() -> Method {
    Method::Balance
}
fn default_model() -> ModelKind {
    ModelKind::Nomoto
}

/// Most static obstacles, and most target ships, in one scenario.
pub const MAX_CONTACTS: usize = 64;

/// A whole scenario.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub name: String,
    pub river: RiverSpec,
    pub current: Current,
    pub asv: AsvSpec,
    pub obstacles: Vec<ObstacleSpec>,
    pub targets: Vec<TargetSpec>,
    pub sim: SimParams,
    /// Planner parameters, for the expert policies and for targets that avoid.
    pub planner: ApfParams,
}

fn heading_along(river: &River, p: Vec2, direction: Direction) -> f64 {
    let h = river.frame(p).tangent_heading;
    match direction {
        Direction::Downstream => h,
        Direction::Upstream => h + std::f64::consts::PI,
    }
}

/// Fails, naming `field` and showing `value`, unless `p` lies on the reach, between the banks and
/// more than `clearance` from both.
fn check_in_water(field: impl Display, value: impl Display, river: &River, p: Vec2, clearance: f64) -> Result<()> {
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
            format!("lies within {clearance} m of a bank"),
        ));
    }
    Ok(())
}

impl Scenario {
    /// Parses a scenario from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Scenario> {
        toml::from_str(text)
            .map_err(|e| Error::parse("scenario TOML", e.message().to_string() + &span_hint(text, e.span())))
    }

    /// Parses a scenario from JSON text.
    pub fn from_json_str(text: &str) -> Result<Scenario> {
        serde_json::from_str(text).map_err(|e| Error::parse("scenario JSON", e))
    }

    /// A built-in scenario by name: `paper-overtaking`, `paper-head-on` or `paper-free`.
    pub fn builtin(name: &str) -> Result<Scenario> {
        match name {
            "paper-overtaking" => Ok(Self::paper_overtaking()),
            "paper-head-on" => Ok(Self::paper_head_on()),
            "paper-free" => Ok(Self::paper_free()),
            other => Err(Error::invalid(
                "scenario",
                format!("{other:?}"),
                "unknown built-in scenario; known: paper-overtaking, paper-head-on, paper-free",
            )),
        }
    }

    /// Names of the built-in scenarios.
    pub const BUILTIN: [&'static str; 3] = ["paper-overtaking", "paper-head-on", "paper-free"];

    fn paper_base(name: &str) -> Scenario {
        Scenario {
            name: name.to_string(),
            river: RiverSpec::Kerian,
            asv: AsvSpec {
                position: Some([0.0, 10.0]),
                heading_deg: Some(0.0),
                ..AsvSpec::default()
            },
            sim: SimParams {
                end_on_target_collision: true,
                max_time: 700.0,
                ..SimParams::default()
            },
            ..Scenario::default()
        }
    }

    /// The static obstacle of both paper scenarios: diameter 10 m at (440, −215), nudged 1.5 m
    /// south so that it lies 3 m to starboard of the ASV's natural track (docs/design.md §1).
    fn paper_obstacle() -> ObstacleSpec {
        ObstacleSpec {
            position: Some([440.0, -216.5]),
            station: None,
            offset: 0.0,
            radius: 5.0,
        }
    }

    /// Paper Figures 3–4: the ASV overtakes a target ship sailing west to east at 0.7 m/s from
    /// (200, −240) on a lane 3 m to its own starboard, with one static obstacle.
    pub fn paper_overtaking() -> Scenario {
        let mut s = Self::paper_base("paper-overtaking");
        s.obstacles = vec![Self::paper_obstacle()];
        s.targets = vec![TargetSpec {
            position: Some([200.0, -240.0]),
            speed: 0.7,
            lane_offset: -3.0,
            ..TargetSpec::default()
        }];
        s
    }

    /// Paper Figures 5–6: head-on. The ASV keeps a lane 3 m to port; the target ship sails east
    /// to west at 1.5 m/s from (1000, −130) on the centreline, so the tracks overlap at the meeting.
    pub fn paper_head_on() -> Scenario {
        let mut s = Self::paper_base("paper-head-on");
        s.asv.lane_offset = 3.0;
        s.obstacles = vec![Self::paper_obstacle()];
        s.targets = vec![TargetSpec {
            position: Some([1000.0, -130.0]),
            direction: Direction::Upstream,
            speed: 1.5,
            ..TargetSpec::default()
        }];
        s
    }

    /// The Kerian reach with no obstacles: balance control alone, sailing to the end.
    pub fn paper_free() -> Scenario {
        let mut s = Self::paper_base("paper-free");
        s.sim.end_on_target_collision = false;
        s
    }

    /// Checks the values that do not need the river.
    pub fn validate(&self) -> Result<()> {
        self.current.validate("current.")?;
        self.sim.validate("sim.")?;
        self.planner.validate("planner.")?;
        self.asv.autopilot.validate("asv.autopilot.")?;
        within("asv.speed", self.asv.speed, 0.0, MAX_SPEED)?;
        within("asv.radius", self.asv.radius, 1e-3, 1e3)?;
        within("asv.lane_offset", self.asv.lane_offset, -1e4, 1e4)?;
        if let Some(h) = self.asv.heading_deg {
            within("asv.heading_deg", h, -1e4, 1e4)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            within(format_args!("obstacles[{i}].radius"), o.radius, 1e-3, 1e4)?;
        }
        for (i, t) in self.targets.iter().enumerate() {
            within(format_args!("targets[{i}].speed"), t.speed, 0.0, MAX_SPEED)?;
            within(format_args!("targets[{i}].radius"), t.radius, 1e-3, 1e3)?;
            within(format_args!("targets[{i}].lane_offset"), t.lane_offset, -1e4, 1e4)?;
            if let Some(o) = t.landing_offset {
                within(format_args!("targets[{i}].landing_offset"), o, -1e4, 1e4)?;
            }
            if t.landing_offset.is_some() && t.avoidance != Method::Balance {
                return Err(Error::invalid(
                    format!("targets[{i}].avoidance"),
                    t.avoidance.name(),
                    "must be \"balance\" for a ferry (it steers for its landing)",
                ));
            }
            if t.conduct == Conduct::KeepsRules && t.avoidance != Method::Balance {
                return Err(Error::invalid(
                    format!("targets[{i}].avoidance"),
                    t.avoidance.name(),
                    "must be \"balance\" for a ship that keeps the rules (it makes its own manoeuvres)",
                ));
            }
            if let Some(h) = t.heading_deg {
                within(format_args!("targets[{i}].heading_deg"), h, -1e4, 1e4)?;
            }
        }
        if self.obstacles.len() > MAX_CONTACTS || self.targets.len() > MAX_CONTACTS {
            return Err(Error::invalid(
                if self.obstacles.len() > MAX_CONTACTS {
                    "obstacles"
                } else {
                    "targets"
                },
                format!("{} entries", self.obstacles.len().max(self.targets.len())),
                format!("at most {MAX_CONTACTS} of each are supported"),
            ));
        }
        Ok(())
    }

    /// Builds the river and the world.
    pub fn build(&self) -> Result<World> {
        self.validate()?;
        let river = Arc::new(self.river.build()?);
        self.build_on(river)
    }

    /// Builds the world on an already built river (which must be the one `river` describes).
    pub fn build_on(&self, river: Arc<River>) -> Result<World> {
        let asv = self.place_asv(&river)?;
        let mut world = World::empty(river.clone(), asv);
        world.reserve(self.obstacles.len(), self.targets.len());
        let mut contacts = Contacts::default();
        contacts.reserve(self.obstacles.len(), self.targets.len());
        self.fill(asv, river, &mut world, &mut contacts)?;
        Ok(world)
    }

    /// [`Scenario::build_on`] into `world`, reusing its buffers, the obstacles and ships placed
    /// in `contacts` first: with room for this scenario's obstacles and ships in both (see
    /// [`World::reserve`]) it allocates nothing. On an error the world is as it was.
    pub(crate) fn build_into(&self, river: Arc<River>, world: &mut World, contacts: &mut Contacts) -> Result<()> {
        let asv = self.place_asv(&river)?;
        self.fill(asv, river, world, contacts)
    }

    /// Places the obstacles and target ships on `river` in `contacts` and starts `world` with
    /// them and `asv` (the scenario checked and its ASV placed by [`Scenario::place_asv`]).
    fn fill(&self, asv: Vessel, river: Arc<River>, world: &mut World, contacts: &mut Contacts) -> Result<()> {
        let Contacts { obstacles, targets } = contacts;
        obstacles.clear();
        for (i, o) in self.obstacles.iter().enumerate() {
            obstacles.push(o.place(Indexed("obstacles", i), &river, &asv)?);
        }
        targets.clear();
        for (i, t) in self.targets.iter().enumerate() {
            targets.push(t.place(Indexed("targets", i), &river, &asv)?);
        }
        world.start(
            river,
            self.current,
            self.sim,
            self.planner,
            asv,
            self.asv.lane_offset,
            contacts,
        )
    }

    /// The scenario checked and its ASV placed on `river`.
    fn place_asv(&self, river: &River) -> Result<Vessel> {
        self.validate()?;
        self.asv.place(river)
    }
}

impl AsvSpec {
    /// The ASV placed on `river`: on the reach, in the water and clear of the banks by its radius.
    pub(crate) fn place(&self, river: &River) -> Result<Vessel> {
        let at = place(self.position, self.station, self.offset);
        let p = at.resolve("asv", river, 10.0)?;
        check_in_water(at.fields("asv"), at.values(10.0, p), river, p, self.radius)?;
        let psi = self
            .heading_deg
            .map(deg)
            .unwrap_or_else(|| heading_along(river, p, Direction::Downstream));
        let mut asv = Vessel::new(Model::of_kind(self.model), p, psi, self.speed, self.radius)?;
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
        check_in_water(at.fields(field), at.values(mid, q), river, q, 0.0)?;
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
        check_in_water(at.fields(field), at.values(mid, q), river, q, self.radius)?;
        clear_of_asv(field, &at, q, mid, self.radius, asv)?;
        let landing = match self.landing_offset {
            Some(o) => {
                let l = river.point_at(river.frame(q).s, o);
                let shown = format_args!("{o} (the point [{:.3}, {:.3}])", l.x, l.y);
                check_in_water(format_args!("{field}.landing_offset"), shown, river, l, self.radius)?;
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

/// A "(line L, column C)" hint for a TOML error span.
fn span_hint(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span {
        Some(r) => {
            let before = &text[..r.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!(" (line {line}, column {col})")
        }
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_build_that_fails_leaves_the_world_as_it_was() {
        let good = Scenario::builtin("paper-head-on").unwrap();
        let mut world = good.build().unwrap();
        for _ in 0..20 {
            world.step(world.asv().state.psi + 0.1).unwrap();
        }
        let before = format!("{world:?}");
        let river = world.river().clone();
        // The second obstacle lies on the bank: placing it fails after the first is placed.
        let mut bad = good.clone();
        bad.obstacles = vec![
            ObstacleSpec {
                position: None,
                station: Some(300.0),
                offset: 0.0,
                radius: 3.0,
            },
            ObstacleSpec {
                position: None,
                station: Some(400.0),
                offset: 5e3,
                radius: 3.0,
            },
        ];
        let mut contacts = Contacts::default();
        let err = bad.build_into(river.clone(), &mut world, &mut contacts).unwrap_err();
        assert!(err.to_string().contains("obstacles[1]"), "{err}");
        assert_eq!(format!("{world:?}"), before);
        // And the world still builds and steps.
        good.build_into(river, &mut world, &mut contacts).unwrap();
        assert_eq!(format!("{world:?}"), format!("{:?}", good.build().unwrap()));
    }
}
