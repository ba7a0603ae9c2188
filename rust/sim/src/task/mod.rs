//! The reinforcement-learning task on a world: actions, observations, rewards, endings and
//! episode metrics. The Gymnasium environment of the Python package is a thin view of this, and
//! a batch of environments is a batch of these, so a single environment and a vector of them
//! compute the same numbers by construction.
//!
//! **Action**: one number `a` in [−1, 1] (values outside are clipped): the commanded heading is
//! `ψ + a · max_turn`, held by the autopilot for one control period.
//!
//! **Observation** (f32, every slot clipped to ±[`OBS_BOUND`]) and **reward** (each term with its
//! weight from [`RewardWeights`]): the slots are declared once, in [`observation::OWN`],
//! [`observation::RAY`] and [`observation::OBSTACLE`], in the order [`Task::observe`] writes them;
//! the terms in [`REWARD_TERMS`] and [`REWARD_DOCS`]; [`schema::schema`] gathers them, with the
//! metrics' keys, end reasons and planners, as the environment's contract.
//!
//! **Endings**: collision, grounding and the end of the reach *terminate*; the step limit, the
//! scenario's time limit and a target ship hitting an obstacle (when the scenario ends on it)
//! *truncate*.

mod config;
mod episodes;
mod metrics;
mod multi;
pub mod observation;
mod reward;
pub mod schema;
mod tally;
#[cfg(test)]
mod tests;

pub use config::TaskConfig;
pub use episodes::Episodes;
pub use metrics::{EncounterOutcome, EpisodeMetrics};
pub use multi::{AgentStep, MultiTask};
pub use observation::{OBS_BOUND, OBSTACLE_SLOTS, OWN_SLOTS};
pub use reward::{MAX_REWARD_WEIGHT, REWARD_DOCS, REWARD_TERMS, RewardTerms, RewardWeights};

use observation::Scratch;
use tally::Tally;

use crate::error::{Error, Result};
use crate::geom::{Vec2, deg};
use crate::planners::Method;
use crate::scenario::Scenario;
use crate::world::{Contacts, EndReason, World, reserve_total};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// Control steps of recent track kept for rendering.
pub const TRAIL: usize = 600;

/// Gymnasium's autoreset modes, as [`crate::batch::Batch`] implements them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autoreset {
    NextStep,
    SameStep,
}

impl Autoreset {
    pub const ALL: [Autoreset; 2] = [Autoreset::NextStep, Autoreset::SameStep];

    /// The mode's name: the value of Gymnasium's `AutoresetMode` member.
    pub fn name(self) -> &'static str {
        match self {
            Autoreset::NextStep => "NextStep",
            Autoreset::SameStep => "SameStep",
        }
    }

    /// The mode named `name` (see [`Autoreset::name`]).
    pub fn from_name(name: &str) -> Option<Autoreset> {
        Autoreset::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The outcome of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    pub reward: f64,
    pub terms: RewardTerms,
    pub terminated: bool,
    pub truncated: bool,
}

/// One environment: the episodes, the current world and the reward bookkeeping.
#[derive(Debug)]
pub struct Task {
    config: TaskConfig,
    episodes: Episodes,
    rng: Pcg64Mcg,
    world: World,
    /// Where the next episode's obstacles and ships are placed before they are swapped into
    /// the world, so that a reset that fails leaves the world whole (boxed, as `drawn`: only a
    /// reset reads it).
    contacts: Box<Contacts>,
    /// The random family's last drawn scenario, kept for its lists (boxed: a step never reads
    /// it, and it stays out of the batch's array of tasks).
    drawn: Box<Scenario>,
    river_seed: Option<u64>,
    /// The running episode's counts.
    tally: Tally,
    /// The buffers of `observe` and the experts, kept so that stepping allocates nothing.
    scratch: Scratch,
}

/// The same state, with every buffer sized again as [`Task::new`] sizes it.
impl Clone for Task {
    fn clone(&self) -> Task {
        let mut t = Task {
            config: self.config,
            episodes: self.episodes.clone(),
            rng: self.rng.clone(),
            world: self.world.clone(),
            contacts: self.contacts.clone(),
            drawn: self.drawn.clone(),
            river_seed: self.river_seed,
            tally: self.tally.clone(),
            scratch: self.scratch.clone(),
        };
        t.reserve_buffers();
        t
    }
}

impl Task {
    /// A task over `episodes`, seeded with `seed` (further resets continue its stream).
    pub fn new(config: TaskConfig, episodes: Episodes, seed: u64) -> Result<Task> {
        config.validate()?;
        if let Some((field, value)) = episodes.agents_setting() {
            return Err(Error::invalid(
                field,
                value,
                "makes target ships agents: a task with agents besides the ASV is a MultiTask (asv_gym.multi)",
            ));
        }
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let (world, river_seed) = episodes.draw(&mut rng)?;
        let mut t = Task {
            config,
            episodes,
            rng,
            world,
            contacts: Box::default(),
            drawn: Box::default(),
            river_seed,
            tally: Tally::default(),
            scratch: Scratch::new(&config),
        };
        t.reserve_buffers();
        t.begin_episode();
        Ok(t)
    }

    /// Sizes every buffer for the largest episode the task's family can draw, so that neither a
    /// step nor a reset allocates (a `Vec`'s clone keeps its contents but not its spare room,
    /// so a clone of a task does this again).
    fn reserve_buffers(&mut self) {
        let (obstacles, targets) = self.episodes.capacity();
        let things = obstacles + targets;
        self.world.reserve(obstacles, targets);
        self.contacts.reserve(obstacles, targets);
        reserve_total(&mut self.drawn.obstacles, obstacles);
        reserve_total(&mut self.drawn.targets, targets);
        self.tally.reserve(things);
        self.scratch.reserve(things);
    }

    /// Asks the cache for the buffers the next step reads: its world's, the scratch the
    /// observation and the experts fill, the tally's (the batch asks for the next environment
    /// while it steps this one; the array of tasks itself is read in order, which the
    /// processor's own prefetchers follow).
    pub(crate) fn prefetch(&self) {
        self.world.prefetch();
        self.scratch.prefetch();
        crate::prefetch::slice(&self.tally.charged);
    }

    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn done(&self) -> bool {
        self.tally.done
    }
    pub fn observation_size(&self) -> usize {
        self.config.observation_size()
    }
    /// Control steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.tally.steps
    }
    /// How the episode ended: the world's ending, or the step limit; `None` while it runs.
    pub fn end_reason(&self) -> Option<EndReason> {
        self.world
            .end()
            .or(self.tally.step_limit.then_some(EndReason::StepLimit))
    }

    fn begin_episode(&mut self) {
        let w = &self.world;
        let things = w.obstacles().len() + w.targets().len();
        self.tally
            .begin(w.asv_probe().frame.s, w.asv().state.position(), things);
    }

    /// The ASV's recent positions, one per control step (at most [`TRAIL`]), oldest first.
    pub fn trail(&self) -> &VecDeque<Vec2> {
        &self.tally.trail
    }

    /// Starts a new episode; with `Some(seed)` the generator is reseeded first. The episode is
    /// drawn and built into the world in place, reusing every buffer (a reset allocates
    /// nothing); its obstacles and ships are placed aside first, so that on an error the world
    /// stays as it was.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<()> {
        if let Some(s) = seed {
            self.rng = Pcg64Mcg::seed_from_u64(s);
        }
        self.river_seed =
            self.episodes
                .draw_into(&mut self.rng, &mut self.drawn, &mut self.contacts, &mut self.world)?;
        self.begin_episode();
        Ok(())
    }

    /// The action `method` would take now, in [−1, 1].
    pub fn expert_action(&mut self, method: Method) -> f64 {
        let d = self.world.expert_with(method, &mut self.scratch.views);
        (d.turn / deg(self.config.max_turn_deg)).clamp(-1.0, 1.0)
    }

    /// Advances one control period under `action` (clipped to [−1, 1]).
    pub fn step(&mut self, action: f64) -> Result<StepResult> {
        if !action.is_finite() {
            return Err(Error::invalid("action", action, "must be a finite number"));
        }
        if self.tally.done {
            return Err(Error::invalid("step", "after the episode ended", "call reset() first"));
        }
        let a = action.clamp(-1.0, 1.0);
        let psi = self.world.asv().state.psi;
        let end = self.world.step(psi + a * deg(self.config.max_turn_deg))?;
        self.tally.record_step(self.world.asv().state.position());

        let mut terms = self.conduct_terms(a);
        let (terminated, truncated) = self.ending(end);
        if terminated && !end.is_some_and(EndReason::arrived) {
            terms.collision = -self.config.reward.collision;
        }
        self.tally.done = terminated || truncated;
        self.charge_verdicts(&mut terms);
        let reward = terms.total();
        self.tally.episode_return += reward;
        Ok(StepResult {
            reward,
            terms,
            terminated,
            truncated,
        })
    }

    /// Whether the world's `end` (or the step limit) terminates or truncates the episode.
    fn ending(&mut self, end: Option<EndReason>) -> (bool, bool) {
        let (terminated, truncated, step_limit) = ending(end, self.tally.steps, self.config.max_steps);
        self.tally.step_limit |= step_limit;
        (terminated, truncated)
    }

    /// The most obstacles and ships one of this task's episodes can hold.
    pub fn max_things(&self) -> usize {
        let (obstacles, targets) = self.episodes.capacity();
        obstacles + targets
    }
}

/// Whether an agent's part, ended for `end` (`None`: still running) after `steps` control
/// steps, terminates or truncates, and whether the step limit `max_steps` ended it: collision,
/// grounding, either end of the reach and a ferry's landing terminate; the time and step limits and a target ship
/// hitting an obstacle (when the scenario ends on it) truncate.
fn ending(end: Option<EndReason>, steps: u32, max_steps: u32) -> (bool, bool, bool) {
    let (terminated, truncated) = match end {
        Some(
            EndReason::Grounding
            | EndReason::Collision(_)
            | EndReason::LeftUpstream
            | EndReason::LeftDownstream
            | EndReason::EndOfReach
            | EndReason::Landed,
        ) => (true, false),
        Some(EndReason::TimeLimit | EndReason::StepLimit | EndReason::TargetCollision { .. }) => (false, true),
        None => (false, false),
    };
    if !terminated && !truncated && steps >= max_steps {
        return (false, true, true);
    }
    (terminated, truncated, false)
}
