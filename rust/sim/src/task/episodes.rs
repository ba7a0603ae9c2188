//! Where a task's episodes come from: one fixed scenario, or the random family's seeded draws.

use crate::error::Result;
use crate::river::River;
use crate::scenario::{RandomParams, Scenario};
use crate::traffic::Conduct;
use crate::world::{Contacts, World};
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

/// Where episodes come from.
#[derive(Debug, Clone)]
pub enum Episodes {
    /// The same scenario every episode, its river built once.
    Fixed { scenario: Box<Scenario>, river: Arc<River> },
    /// A seeded draw from the random family each episode, rivers from a pool built once.
    Random {
        params: Box<RandomParams>,
        /// The rivers with their generator seeds (`None` for a fixed river).
        pool: Vec<(Option<u64>, Arc<River>)>,
    },
}

impl Episodes {
    /// A fixed scenario.
    pub fn fixed(scenario: Scenario) -> Result<Episodes> {
        scenario.validate()?;
        let river = Arc::new(scenario.river.build()?);
        // Build once now so a bad placement fails here, not at the first reset.
        scenario.build_on(river.clone())?;
        Ok(Episodes::Fixed {
            scenario: Box::new(scenario),
            river,
        })
    }

    /// The random family.
    pub fn random(params: RandomParams) -> Result<Episodes> {
        let pool = params.river_pool()?;
        Ok(Episodes::Random {
            params: Box::new(params),
            pool,
        })
    }

    /// The next episode's world, and the generator seed of its river when it was drawn from a
    /// procedural pool.
    pub(super) fn draw(&self, rng: &mut Pcg64Mcg) -> Result<(World, Option<u64>)> {
        match self {
            Episodes::Fixed { scenario, river } => Ok((scenario.build_on(river.clone())?, None)),
            Episodes::Random { params, pool } => {
                let (k, scenario) = params.draw(pool, rng)?;
                let (seed, river) = &pool[k];
                Ok((scenario.build_on(river.clone())?, *seed))
            }
        }
    }

    /// [`Episodes::draw`] into `world`, reusing its buffers, those of `contacts` for placing the
    /// obstacles and ships and, for the random family, those of `drawn` for the scenario drawn;
    /// returns the river's generator seed. With room for [`Episodes::capacity`] in all three, it
    /// allocates nothing. On an error the world is as it was.
    pub(super) fn draw_into(
        &self,
        rng: &mut Pcg64Mcg,
        drawn: &mut Scenario,
        contacts: &mut Contacts,
        world: &mut World,
    ) -> Result<Option<u64>> {
        match self {
            Episodes::Fixed { scenario, river } => {
                scenario.build_into(river.clone(), world, contacts)?;
                Ok(None)
            }
            Episodes::Random { params, pool } => {
                let k = params.draw_into(pool, rng, drawn)?;
                let (seed, river) = &pool[k];
                drawn.build_into(river.clone(), world, contacts)?;
                Ok(*seed)
            }
        }
    }

    /// The setting that lets its episodes hold agents other than the ASV (target ships whose
    /// conduct is [`crate::traffic::Conduct::Agent`]), with its value: `targets[i].conduct` of a
    /// fixed scenario, the random family's `agents`; `None` when they hold none.
    pub fn agents_setting(&self) -> Option<(String, String)> {
        match self {
            Episodes::Fixed { scenario, .. } => scenario
                .targets
                .iter()
                .position(|t| t.conduct == Conduct::Agent)
                .map(|i| (format!("targets[{i}].conduct"), "\"agent\"".to_string())),
            Episodes::Random { params, .. } => (params.agents > 0.0 && params.targets[1] > 0)
                .then(|| ("agents".to_string(), params.agents.to_string())),
        }
    }

    /// The most static obstacles and the most target ships one episode can hold.
    pub fn capacity(&self) -> (usize, usize) {
        match self {
            Episodes::Fixed { scenario, .. } => (scenario.obstacles.len(), scenario.targets.len()),
            Episodes::Random { params, .. } => (params.static_obstacles[1], params.targets[1]),
        }
    }
}
