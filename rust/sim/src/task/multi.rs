//! The task with several agents on one river: the ASV and every target ship whose conduct is
//! [`Conduct::Agent`](crate::traffic::Conduct::Agent), each with the single-agent task's action,
//! observation and reward from its own side (see [`crate::world`]'s agents).
//!
//! Each agent's part ends as the single-agent episode does, and its step then says so:
//! collision, grounding and either end of the reach *terminate* it; the episode's time limit,
//! the step limit and a target ship hitting an obstacle (when the scenario ends on it)
//! *truncate* every agent still running. An agent whose part has ended stays in the world as a
//! stopped hull (or, past an end of the reach, gone) and takes no more steps. With the ASV the
//! only agent, the task is [`Task`](super::Task) step for step.

use super::metrics::metrics_into;
use super::observation::{Scratch, observation_names, observe, way_of};
use super::reward::{charge_verdicts, conduct_terms};
use super::tally::Tally;
use super::{EpisodeMetrics, Episodes, RewardTerms, TaskConfig, ending};
use crate::error::{Error, Result};
use crate::geom::{Vec2, deg};
use crate::planners::Method;
use crate::scenario::Scenario;
use crate::world::{Contacts, EndReason, World, reserve_total};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// One agent's outcome of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentStep {
    pub reward: f64,
    pub terms: RewardTerms,
    pub terminated: bool,
    pub truncated: bool,
}

/// Several agents on one world: the episodes, the world and each agent's reward bookkeeping.
#[derive(Debug, Clone)]
pub struct MultiTask {
    config: TaskConfig,
    episodes: Episodes,
    rng: Pcg64Mcg,
    world: World,
    /// Where the next episode's obstacles and ships are placed first (see [`super::Task`]).
    contacts: Box<Contacts>,
    drawn: Box<Scenario>,
    river_seed: Option<u64>,
    /// Each agent's counts, in the order of [`World::agents`].
    tallies: Vec<Tally>,
    scratch: Scratch,
    /// Control steps taken in this episode.
    steps: u32,
    /// Each agent's action (clipped, or its pilot's) and heading command, reused.
    actions: Vec<f64>,
    commands: Vec<f64>,
}

impl MultiTask {
    /// A task over `episodes`, seeded with `seed` (further resets continue its stream).
    pub fn new(config: TaskConfig, episodes: Episodes, seed: u64) -> Result<MultiTask> {
        config.validate()?;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let (world, river_seed) = episodes.draw(&mut rng)?;
        let mut t = MultiTask {
            config,
            episodes,
            rng,
            world,
            contacts: Box::default(),
            drawn: Box::default(),
            river_seed,
            tallies: Vec::new(),
            scratch: Scratch::new(&config),
            steps: 0,
            actions: Vec::new(),
            commands: Vec::new(),
        };
        let (obstacles, targets) = t.episodes.capacity();
        t.world.reserve(obstacles, targets);
        t.contacts.reserve(obstacles, targets);
        reserve_total(&mut t.drawn.obstacles, obstacles);
        reserve_total(&mut t.drawn.targets, targets);
        t.scratch.reserve(obstacles + targets);
        t.begin_episode();
        Ok(t)
    }

    /// Starts a new episode; with `Some(seed)` the generator is reseeded first. On an error the
    /// world stays as it was.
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

    fn begin_episode(&mut self) {
        let w = &self.world;
        let n = w.agents().len();
        self.tallies.resize_with(n, Tally::default);
        for (a, &k) in w.agents().iter().enumerate() {
            self.tallies[a].begin(
                way_of(w, k, &w.probe_of(k).frame).station,
                w.vessel(k).state.position(),
                w.records_of(k).len(),
            );
        }
        self.steps = 0;
    }

    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn observation_size(&self) -> usize {
        self.config.observation_size()
    }
    /// Names of the observation slots, in order (the single-agent task's).
    pub fn observation_names(&self) -> Vec<String> {
        observation_names(&self.config)
    }
    /// Control steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }
    /// The agents of this episode: their vessels (0 the ASV, `i + 1` target ship `i`).
    pub fn agents(&self) -> &[usize] {
        self.world.agents()
    }
    /// The most agents one of this task's episodes can hold.
    pub fn max_agents(&self) -> usize {
        1 + self.episodes.capacity().1
    }
    /// Whether agent `a`'s part has ended (by the index of [`MultiTask::agents`]).
    pub fn agent_done(&self, a: usize) -> bool {
        self.tallies[a].done
    }
    /// Whether every agent's part has ended.
    pub fn done(&self) -> bool {
        self.tallies.iter().all(|t| t.done)
    }

    /// How agent `a`'s part ended: its own ending, the episode's, or the step limit; `None`
    /// while it runs.
    pub fn end_reason(&self, a: usize) -> Option<EndReason> {
        self.world
            .agent_end(self.world.agents()[a])
            .or(self.tallies[a].step_limit.then_some(EndReason::StepLimit))
    }

    fn check_agent(&self, a: usize) -> Result<usize> {
        self.world.agents().get(a).copied().ok_or_else(|| {
            Error::invalid(
                "agent",
                a,
                format!("this episode has {} agents", self.world.agents().len()),
            )
        })
    }

    /// The planner the scenario pilots agent `a` with (its `avoidance`, when not `balance`), or
    /// `None` for an agent a policy steers (the ASV always).
    pub fn pilot(&self, a: usize) -> Result<Option<Method>> {
        let k = self.check_agent(a)?;
        Ok((k > 0)
            .then(|| self.world.targets()[k - 1].avoidance)
            .filter(|m| *m != Method::Balance))
    }

    /// Whether agent `a` takes its action from the caller this step: its part runs and the
    /// scenario does not pilot it.
    pub fn takes_action(&self, a: usize) -> bool {
        !self.tallies[a].done && self.pilot(a).is_ok_and(|p| p.is_none())
    }

    /// The action `method` would take now for agent `a`, in [−1, 1].
    pub fn expert_action(&mut self, a: usize, method: Method) -> Result<f64> {
        let k = self.check_agent(a)?;
        let d = self.world.expert_of(k, method, &mut self.scratch.views);
        Ok((d.turn / deg(self.config.max_turn_deg)).clamp(-1.0, 1.0))
    }

    /// Writes agent `a`'s observation into `out` (length [`MultiTask::observation_size`]).
    pub fn observe(&mut self, a: usize, out: &mut [f32]) -> Result<()> {
        let k = self.check_agent(a)?;
        if out.len() != self.observation_size() {
            return Err(Error::invalid(
                "out",
                format!("{} slots", out.len()),
                format!("must hold {}", self.observation_size()),
            ));
        }
        observe(&self.config, &self.world, k, &self.tallies[a], &mut self.scratch, out);
        Ok(())
    }

    /// Agent `a`'s recent positions, one per control step (at most [`super::TRAIL`]), oldest
    /// first, and its vessel (0 the ASV, `i + 1` target ship `i`).
    pub fn trail(&self, a: usize) -> Result<(usize, &VecDeque<Vec2>)> {
        Ok((self.check_agent(a)?, &self.tallies[a].trail))
    }

    /// Agent `a`'s metrics so far (complete once its part has ended).
    pub fn metrics(&self, a: usize) -> Result<EpisodeMetrics> {
        let k = self.check_agent(a)?;
        let mut m = EpisodeMetrics::default();
        metrics_into(
            &self.world,
            k,
            &self.tallies[a],
            self.end_reason(a),
            self.river_seed,
            &mut m,
        );
        Ok(m)
    }

    /// Advances one control period, agent `a` under `actions[a]` (clipped to [−1, 1]; an agent
    /// whose part has ended ignores its own, and one the scenario pilots ([`MultiTask::pilot`])
    /// takes its planner's), and writes each agent's outcome into `out`: for an agent whose part
    /// had already ended, a zero reward and its ending as before.
    pub fn step(&mut self, actions: &[f64], out: &mut Vec<AgentStep>) -> Result<()> {
        let n = self.world.agents().len();
        if actions.len() != n {
            return Err(Error::invalid(
                "actions",
                format!("{} actions", actions.len()),
                format!("must hold one per agent ({n})"),
            ));
        }
        if let Some(a) = (0..n).find(|&a| self.takes_action(a) && !actions[a].is_finite()) {
            return Err(Error::invalid(
                format!("actions[{a}]"),
                actions[a],
                "must be a finite number",
            ));
        }
        if self.done() {
            return Err(Error::invalid("step", "after the episode ended", "call reset() first"));
        }
        let turn = deg(self.config.max_turn_deg);
        self.actions.clear();
        for (a, &action) in actions.iter().enumerate() {
            let act = match self.pilot(a)? {
                _ if self.tallies[a].done => 0.0,
                Some(m) => self.expert_action(a, m)?,
                None => action.clamp(-1.0, 1.0),
            };
            self.actions.push(act);
        }
        self.commands.clear();
        for (a, &k) in self.world.agents().iter().enumerate() {
            self.commands
                .push(self.world.vessel(k).state.psi + self.actions[a] * turn);
        }
        self.world.step_agents(&self.commands)?;
        self.steps += 1;
        out.clear();
        for a in 0..n {
            let (k, act) = (self.world.agents()[a], self.actions[a]);
            let tally = &mut self.tallies[a];
            if tally.done {
                let (terminated, truncated, _) = ending(self.end_reason(a), 0, u32::MAX);
                out.push(AgentStep {
                    reward: 0.0,
                    terms: RewardTerms::zero(),
                    terminated,
                    truncated,
                });
                continue;
            }
            tally.record_step(self.world.vessel(k).state.position());
            let mut terms = conduct_terms(&self.config, &self.world, k, tally, act);
            let end = self.world.agent_end(k);
            let (terminated, truncated, step_limit) = ending(end, self.steps, self.config.max_steps);
            tally.step_limit |= step_limit;
            if terminated && !end.is_some_and(EndReason::arrived) {
                terms.collision = -self.config.reward.collision;
            }
            tally.done = terminated || truncated;
            if tally.done {
                tally.end_time = Some(self.world.agent_end_time(k).unwrap_or(self.world.time()));
            }
            charge_verdicts(&self.config, &self.world, k, tally, &mut terms);
            let reward = terms.total();
            tally.episode_return += reward;
            out.push(AgentStep {
                reward,
                terms,
                terminated,
                truncated,
            });
        }
        Ok(())
    }
}
