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
pub mod observation;
mod reward;
pub mod schema;
#[cfg(test)]
mod tests;

pub use config::TaskConfig;
pub use episodes::Episodes;
pub use metrics::{EncounterOutcome, EpisodeMetrics};
pub use observation::{OBS_BOUND, OBSTACLE_SLOTS, OWN_SLOTS};
pub use reward::{MAX_REWARD_WEIGHT, REWARD_DOCS, REWARD_TERMS, RewardTerms, RewardWeights};

use crate::colreg::STAND_ON_TOLERANCE;
use crate::colreg::verdicts::rule_9_score;
use crate::error::{Error, Result};
use crate::geom::{Vec2, deg};
use crate::planners::{Method, ObstacleView};
use crate::scenario::Scenario;
use crate::world::{Contacts, EndReason, World, reserve_total};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// Time after its CPA at which an encounter is over, when the obstacle is also out of range, s.
const ENCOUNTER_OVER: f64 = 10.0;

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
    steps: u32,
    last_action: f64,
    start_station: f64,
    last_station: f64,
    /// Per encounter, the COLREGs and Rule 8 terms charged for it so far.
    charged: Vec<Option<(f64, f64)>>,
    sum_sq_offset: f64,
    near_miss_steps: u32,
    episode_return: f64,
    done: bool,
    /// The episode was truncated by `max_steps`.
    step_limit: bool,
    /// Control steps free for Rule 9 (not evading, not standing on).
    free_steps: u32,
    /// Sum of the free steps' graded Rule 9 scores.
    rule_9_sum: f64,
    // Scratch buffers of `observe`, kept so that stepping allocates nothing.
    circles: Vec<(Vec2, f64)>,
    rays: Vec<f64>,
    views: Vec<ObstacleView>,
    order: Vec<(f64, usize)>,
    trail: VecDeque<Vec2>,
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
            steps: self.steps,
            last_action: self.last_action,
            start_station: self.start_station,
            last_station: self.last_station,
            charged: self.charged.clone(),
            sum_sq_offset: self.sum_sq_offset,
            near_miss_steps: self.near_miss_steps,
            episode_return: self.episode_return,
            done: self.done,
            step_limit: self.step_limit,
            free_steps: self.free_steps,
            rule_9_sum: self.rule_9_sum,
            circles: self.circles.clone(),
            rays: self.rays.clone(),
            views: self.views.clone(),
            order: self.order.clone(),
            trail: self.trail.clone(),
        };
        t.reserve_buffers();
        t
    }
}

impl Task {
    /// A task over `episodes`, seeded with `seed` (further resets continue its stream).
    pub fn new(config: TaskConfig, episodes: Episodes, seed: u64) -> Result<Task> {
        config.validate()?;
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
            steps: 0,
            last_action: 0.0,
            start_station: 0.0,
            last_station: 0.0,
            charged: Vec::new(),
            sum_sq_offset: 0.0,
            near_miss_steps: 0,
            episode_return: 0.0,
            done: false,
            step_limit: false,
            free_steps: 0,
            rule_9_sum: 0.0,
            circles: Vec::new(),
            rays: vec![0.0; config.rays],
            views: Vec::new(),
            order: Vec::new(),
            trail: VecDeque::new(),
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
        reserve_total(&mut self.charged, things);
        reserve_total(&mut self.circles, things);
        reserve_total(&mut self.views, things);
        reserve_total(&mut self.order, things);
        self.trail.reserve(TRAIL.saturating_sub(self.trail.len()));
    }

    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn done(&self) -> bool {
        self.done
    }
    pub fn observation_size(&self) -> usize {
        self.config.observation_size()
    }

    fn begin_episode(&mut self) {
        self.steps = 0;
        self.last_action = 0.0;
        let s = self.world.asv_probe().frame.s;
        self.start_station = s;
        self.last_station = s;
        self.charged.clear();
        self.charged
            .resize(self.world.obstacles().len() + self.world.targets().len(), None);
        self.sum_sq_offset = 0.0;
        self.near_miss_steps = 0;
        self.episode_return = 0.0;
        self.done = false;
        self.step_limit = false;
        self.free_steps = 0;
        self.rule_9_sum = 0.0;
        self.trail.clear();
        self.trail.push_back(self.world.asv().state.position());
    }

    /// The ASV's recent positions, one per control step, oldest first.
    pub fn trail(&self) -> &VecDeque<Vec2> {
        &self.trail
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
        let d = self.world.expert_with(method, &mut self.views);
        (d.turn / deg(self.config.max_turn_deg)).clamp(-1.0, 1.0)
    }

    /// Advances one control period under `action` (clipped to [−1, 1]).
    pub fn step(&mut self, action: f64) -> Result<StepResult> {
        if !action.is_finite() {
            return Err(Error::invalid("action", action, "must be a finite number"));
        }
        if self.done {
            return Err(Error::invalid("step", "after the episode ended", "call reset() first"));
        }
        let a = action.clamp(-1.0, 1.0);
        let psi = self.world.asv().state.psi;
        let end = self.world.step(psi + a * deg(self.config.max_turn_deg))?;
        self.steps += 1;
        if self.trail.len() == TRAIL {
            self.trail.pop_front();
        }
        self.trail.push_back(self.world.asv().state.position());

        let w = self.config.reward;
        let asv = *self.world.asv();
        let f = self.world.asv_probe().frame;
        let lane_offset = f.offset - self.world.asv_lane();
        let half = if lane_offset >= 0.0 { f.half_left } else { f.half_right };
        self.sum_sq_offset += lane_offset * lane_offset;
        let sailed = asv.speed.max(0.1) * self.world.sim().control_dt;
        let mut terms = RewardTerms {
            progress: w.progress * (f.s - self.last_station) / sailed,
            smooth: -w.smooth * (a - self.last_action).powi(2),
            ..RewardTerms::zero()
        };
        let centre = -w.centre * (lane_offset / half).powi(2).min(1.0);
        self.last_station = f.s;
        self.last_action = a;
        // Rules 15 and 17, step by step: while the ASV must stand on, each step it is more than
        // the stand-on tolerance off the track it must hold is charged (the verdict, at the
        // encounter's end, is the colreg term's).
        let stand_on = self.world.stand_on_track();
        if stand_on.is_some_and(|track| (f.offset - track).abs() > STAND_ON_TOLERANCE) {
            terms.stand_on = -w.stand_on;
        }
        // Rule 9 asks for the starboard limit where the ASV is free to choose: not while evading
        // (something within d_m), while an encounter requires it to act, nor while it must stand
        // on for a ship. Its graded score is
        // charged for what it falls short of 1; where it is weighted, the centre term, which
        // pulls towards the lane, is not charged on those steps (the two would contradict).
        if !self.world.evading() && !self.world.acting() && stand_on.is_none() {
            let along = self.world.asv_velocity().dot(f.tangent);
            let score = rule_9_score(&f, along, asv.radius);
            self.free_steps += 1;
            self.rule_9_sum += score;
            terms.rule_9 = -w.rule_9 * (1.0 - score);
            if w.rule_9 == 0.0 {
                terms.centre = centre;
            }
        } else {
            terms.centre = centre;
        }

        let d_0 = self.world.planner_params().d_0;
        let p = asv.state.position();
        let gaps = self
            .world
            .obstacles()
            .iter()
            .map(|o| (o.position - p).length() - o.radius)
            .chain(
                self.world
                    .present_targets()
                    .map(|(_, t)| (t.vessel.state.position() - p).length() - t.vessel.radius),
            );
        let near = gaps.filter(|g| g - asv.radius < d_0).count() as u32;
        self.near_miss_steps += near;
        terms.near_miss = -w.near_miss * near as f64;

        let (terminated, mut truncated) = match end {
            Some(EndReason::Grounding | EndReason::Collision(_) | EndReason::LeftUpstream) => {
                terms.collision = -w.collision;
                (true, false)
            }
            Some(EndReason::EndOfReach) => (true, false),
            Some(EndReason::TimeLimit | EndReason::StepLimit | EndReason::TargetCollision { .. }) => (false, true),
            None => (false, false),
        };
        if !terminated && !truncated && self.steps >= self.config.max_steps {
            truncated = true;
            self.step_limit = true;
        }
        self.done = terminated || truncated;
        // The COLREGs term charges each rule verdict the benchmark scores as broken, once, when
        // the encounter is over (past its CPA and out of the planner's range) or the episode
        // ends. A passage that was the only safe one (Rule 2(b)) is kept, so never charged.
        // The Rule 8 term charges, at the same time, an encounter where the ASV had to act, with
        // a risk of collision, for what its Rule 8 score falls short of 1: in full where it did
        // not act, or not lawfully ([`Verdicts::rule_8`]).
        // A verdict revised after it was charged (a gap that closes again after the CPA seemed
        // passed) is charged again at the episode's end for the difference, so that an
        // episode's terms sum to what its final verdicts say.
        let now = self.world.time();
        for (k, rec) in self.world.records().iter().enumerate() {
            let over = rec.complete() && now - rec.cpa_time >= ENCOUNTER_OVER && !rec.in_influence;
            if rec.decided_at.is_none() || !(over || self.done) || self.charged[k].is_some() && !self.done {
                continue;
            }
            let v = rec.verdicts(d_0);
            let broken = [v.rule_14, v.rule_13, v.rule_17, v.rule_15, v.rule_2b]
                .iter()
                .filter(|x| **x == Some(false))
                .count();
            let colreg = -w.colreg * broken as f64;
            let rule_8 = v.rule_8.map_or(0.0, |score| -w.rule_8 * (1.0 - score));
            let (colreg_before, rule_8_before) = self.charged[k].unwrap_or((0.0, 0.0));
            terms.colreg += colreg - colreg_before;
            terms.rule_8 += rule_8 - rule_8_before;
            self.charged[k] = Some((colreg, rule_8));
        }
        let reward = terms.total();
        self.episode_return += reward;
        Ok(StepResult {
            reward,
            terms,
            terminated,
            truncated,
        })
    }

    /// The most obstacles and ships one of this task's episodes can hold.
    pub fn max_things(&self) -> usize {
        let (obstacles, targets) = self.episodes.capacity();
        obstacles + targets
    }
}
