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

mod paper;
mod placement;
mod random;
mod specs;

pub(crate) use placement::Indexed;
use placement::check_in_water;
pub use random::{RandomParams, Split, TargetKind};
pub use specs::{AsvSpec, Direction, ObstacleSpec, RiverSpec, TargetSpec};

use crate::error::{Error, MAX_SPEED, Result, within};
use crate::planners::{ApfParams, Method};
use crate::river::{Current, River};
use crate::traffic::Conduct;
use crate::vessel::Vessel;
use crate::world::{Contacts, SimParams, World};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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

impl Scenario {
    /// Parses a scenario from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Scenario> {
        toml::from_str(text)
            .map_err(|e| Error::parse("scenario TOML", e.message().to_string() + &span_hint(text, e.span())))
    }

    /// Checks the values that do not need the river.
    pub fn validate(&self) -> Result<()> {
        self.current.validate("current.")?;
        self.sim.validate("sim.")?;
        self.planner.validate("planner.")?;
        self.asv.autopilot.validate("asv.autopilot.")?;
        self.asv.dynamics.validate(self.asv.model, "asv.dynamics.")?;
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
            if t.landing_offset.is_some() && t.avoidance != Method::Balance && t.conduct != Conduct::Agent {
                return Err(Error::invalid(
                    format!("targets[{i}].avoidance"),
                    t.avoidance.name(),
                    "must be \"balance\" for a ferry that is not an agent (it steers for its landing)",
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
        let mut world = World::empty(river.clone(), asv.clone());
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
