//! N multi-agent worlds stepped together into flat, agent-major, caller-owned buffers,
//! rayon-parallel, each world reset as soon as its episode ends.
//!
//! World `w` holds [`MultiBatch::agent_slots`] slots, `w·K + j` for its `j`-th agent
//! ([`MultiTask::agents`]); slots past an episode's agents are empty. Each world is a
//! [`MultiTask`] with its own seeded generator (world `w` seeded `seed + w`), so a world computes
//! exactly what it computes alone, whatever the thread count or the batch it sits in.
//!
//! A step, per slot:
//!
//! | slot | reward, flags | observation |
//! |---|---|---|
//! | agent running | its reward, `terminated`, `truncated` | its observation |
//! | agent whose part ends at this step | the same; its final observation and metrics are kept for the caller | zeros while the world runs on |
//! | agent whose part had ended, one the scenario pilots ([`MultiTask::pilot`]), or an empty slot | 0, false, false | zeros |
//!
//! and a world whose every agent's part has ended is reset at once (Gymnasium's same-step
//! autoreset): its slots then hold the first observations of its next episode. A trainer that
//! shares one policy between all agents (stable-baselines3 through `asv_gym.multi`) sees each
//! slot as an environment; `alive` says which slots held a running agent after the step (the
//! zeros of the others are SuperSuit's "black death" padding).

use crate::error::{Error, Result, check_len};
use crate::planners::Method;
use crate::task::{AgentStep, EpisodeMetrics, Episodes, MultiTask, REWARD_TERMS, TaskConfig};
use rayon::prelude::*;

/// Most worlds in one multi-agent batch.
pub const MAX_WORLDS: usize = 16_384;

/// Number of reward terms written per slot.
const TERMS: usize = REWARD_TERMS.len();

/// One world of the batch with its per-step bookkeeping.
#[derive(Debug, Clone)]
struct World {
    task: MultiTask,
    /// The agents' outcomes of the last step, reused.
    out: Vec<AgentStep>,
    /// Each agent's action this step, and whether it was running when the step began, reused.
    actions: Vec<f64>,
    running: Vec<bool>,
    /// Per slot: the metrics of the part that ended on the last step.
    final_metrics: Vec<Option<EpisodeMetrics>>,
}

/// Caller-owned output buffers of one step: `N·K` slots (`K` = [`MultiBatch::agent_slots`]).
pub struct MultiBuffers<'a> {
    /// `N·K × observation_size` observations.
    pub obs: &'a mut [f32],
    pub rewards: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    /// Whether the slot holds an agent a policy steers, running after the step (or starting a
    /// new episode).
    pub alive: &'a mut [bool],
    /// The final observations of the agents whose part ended at this step (`N·K ×
    /// observation_size`; the other rows are left as they were).
    pub final_obs: &'a mut [f32],
    /// The reward terms, `N·K × TERMS` in [`REWARD_TERMS`] order.
    pub terms: &'a mut [f64],
}

/// A batch of multi-agent worlds.
#[derive(Debug, Clone)]
pub struct MultiBatch {
    worlds: Vec<World>,
    slots: usize,
    obs_size: usize,
}

impl MultiBatch {
    /// `n` worlds over `episodes`, world `w` seeded with `seed + w`.
    pub fn new(config: TaskConfig, episodes: Episodes, n: usize, seed: u64) -> Result<MultiBatch> {
        if n == 0 || n > MAX_WORLDS {
            return Err(Error::invalid(
                "num_worlds",
                n,
                format!("must be from 1 to {MAX_WORLDS}"),
            ));
        }
        let worlds = (0..n)
            .map(|w| {
                MultiTask::new(config, episodes.clone(), seed.wrapping_add(w as u64)).map(|task| World {
                    final_metrics: vec![None; task.max_agents()],
                    out: Vec::new(),
                    actions: Vec::new(),
                    running: Vec::new(),
                    task,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(MultiBatch {
            slots: worlds[0].task.max_agents(),
            obs_size: config.observation_size(),
            worlds,
        })
    }

    /// Number of worlds.
    pub fn len(&self) -> usize {
        self.worlds.len()
    }
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }
    /// Agent slots per world: the most agents one episode can hold.
    pub fn agent_slots(&self) -> usize {
        self.slots
    }
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }
    /// World `w`.
    pub fn task(&self, w: usize) -> &MultiTask {
        &self.worlds[w].task
    }
    /// The metrics of the part that ended on the last step in slot `j` of world `w`, if one did.
    pub fn final_metrics(&self, w: usize, j: usize) -> Option<&EpisodeMetrics> {
        self.worlds[w].final_metrics.get(j)?.as_ref()
    }

    /// Resets every world, reseeding world `w` with `seeds[w]` where given, and writes every
    /// slot's observation into `obs` and whether it holds an agent into `alive`.
    pub fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [f32], alive: &mut [bool]) -> Result<()> {
        let (n, k, d) = (self.len(), self.slots, self.obs_size);
        check_len("seeds", seeds.len(), n)?;
        check_len("observations", obs.len(), n * k * d)?;
        check_len("alive", alive.len(), n * k)?;
        self.worlds
            .par_iter_mut()
            .zip(obs.par_chunks_mut(k * d))
            .zip(alive.par_chunks_mut(k))
            .zip(seeds.par_iter())
            .try_for_each(|(((world, o), al), seed)| -> Result<()> {
                world.task.reset(*seed)?;
                world.final_metrics.iter_mut().for_each(|m| *m = None);
                first_observations(&mut world.task, o, al, d)
            })
    }

    /// Steps every world, slot `w·K + j`'s action for agent `j` of world `w` (ignored, and not
    /// checked, where the slot holds no agent a policy steers), writing results into `out` (see
    /// the module docs).
    pub fn step(&mut self, actions: &[f64], out: MultiBuffers<'_>) -> Result<()> {
        let (n, k, d) = (self.len(), self.slots, self.obs_size);
        check_len("actions", actions.len(), n * k)?;
        check_len("observations", out.obs.len(), n * k * d)?;
        check_len("rewards", out.rewards.len(), n * k)?;
        check_len("terminated", out.terminated.len(), n * k)?;
        check_len("truncated", out.truncated.len(), n * k)?;
        check_len("alive", out.alive.len(), n * k)?;
        check_len("final observations", out.final_obs.len(), n * k * d)?;
        check_len("reward terms", out.terms.len(), n * k * TERMS)?;
        // Only the slots whose agents take their actions are read, and checked.
        for (w, world) in self.worlds.iter().enumerate() {
            if let Some(j) = (0..k).find(|&j| steered(&world.task, j) && !actions[w * k + j].is_finite()) {
                return Err(Error::invalid(
                    format!("actions[{}]", w * k + j),
                    actions[w * k + j],
                    "must be a finite number",
                ));
            }
        }
        self.worlds
            .par_iter_mut()
            .zip(actions.par_chunks(k))
            .zip(out.obs.par_chunks_mut(k * d).zip(out.final_obs.par_chunks_mut(k * d)))
            .zip(out.rewards.par_chunks_mut(k).zip(out.terms.par_chunks_mut(k * TERMS)))
            .zip(out.terminated.par_chunks_mut(k).zip(out.truncated.par_chunks_mut(k)))
            .zip(out.alive.par_chunks_mut(k))
            .try_for_each(|(((((world, a), (o, fo)), (r, terms)), (te, tr)), al)| -> Result<()> {
                step_world(world, a, o, fo, r, terms, te, tr, al, d)
            })
    }

    /// The action `method` would take now for every slot's agent (0 for a slot without a
    /// running agent), written into `out`.
    pub fn expert_actions(&mut self, method: Method, out: &mut [f64]) -> Result<()> {
        let k = self.slots;
        check_len("actions", out.len(), self.len() * k)?;
        self.worlds
            .par_iter_mut()
            .zip(out.par_chunks_mut(k))
            .try_for_each(|(world, o)| -> Result<()> {
                o.fill(0.0);
                for (j, o) in o.iter_mut().enumerate().take(world.task.agents().len()) {
                    if !world.task.agent_done(j) {
                        *o = world.task.expert_action(j, method)?;
                    }
                }
                Ok(())
            })
    }
}

/// Whether slot `j` of `task` holds an agent a policy steers and whose part runs: not one
/// the scenario pilots ([`MultiTask::pilot`]), whose slot is padding.
fn steered(task: &MultiTask, j: usize) -> bool {
    j < task.agents().len() && task.takes_action(j)
}

/// Writes each slot's first observation of `task`'s episode into `obs` (zeros for empty slots)
/// and whether it holds an agent a policy steers into `alive`.
fn first_observations(task: &mut MultiTask, obs: &mut [f32], alive: &mut [bool], d: usize) -> Result<()> {
    for (j, (o, al)) in obs.chunks_exact_mut(d).zip(alive.iter_mut()).enumerate() {
        *al = steered(task, j);
        if *al {
            task.observe(j, o)?;
        } else {
            o.fill(0.0);
        }
    }
    Ok(())
}

/// One world's step into its slots of the buffers (see [`MultiBatch::step`]).
#[allow(clippy::too_many_arguments)]
fn step_world(
    world: &mut World,
    actions: &[f64],
    obs: &mut [f32],
    final_obs: &mut [f32],
    rewards: &mut [f64],
    terms: &mut [f64],
    terminated: &mut [bool],
    truncated: &mut [bool],
    alive: &mut [bool],
    d: usize,
) -> Result<()> {
    let task = &mut world.task;
    let n = task.agents().len();
    world.running.clear();
    world.running.extend((0..n).map(|j| steered(task, j)));
    world.actions.clear();
    world.actions.extend_from_slice(&actions[..n]);
    task.step(&world.actions, &mut world.out)?;
    rewards.fill(0.0);
    terms.fill(0.0);
    terminated.fill(false);
    truncated.fill(false);
    for (j, m) in world.final_metrics.iter_mut().enumerate() {
        *m = None;
        if j >= n || !world.running[j] {
            continue;
        }
        let r = world.out[j];
        rewards[j] = r.reward;
        for (t, (_, v)) in terms[j * TERMS..(j + 1) * TERMS].iter_mut().zip(r.terms.named()) {
            *t = v;
        }
        (terminated[j], truncated[j]) = (r.terminated, r.truncated);
        if r.terminated || r.truncated {
            task.observe(j, &mut final_obs[j * d..(j + 1) * d])?;
            *m = Some(task.metrics(j)?);
        }
    }
    if task.done() {
        task.reset(None)?;
        return first_observations(task, obs, alive, d);
    }
    for (j, (o, al)) in obs.chunks_exact_mut(d).zip(alive.iter_mut()).enumerate() {
        *al = steered(task, j);
        if *al {
            task.observe(j, o)?;
        } else {
            o.fill(0.0);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::RandomParams;

    fn episodes() -> Episodes {
        Episodes::random(RandomParams {
            agents: 1.0,
            targets: [1, 3],
            ..RandomParams::default()
        })
        .unwrap()
    }

    fn config() -> TaskConfig {
        TaskConfig {
            max_steps: 60,
            rays: 3,
            ..TaskConfig::default()
        }
    }

    fn action(t: usize, i: usize) -> f64 {
        ((t * 7 + i * 3) as f64 * 0.37).sin()
    }

    /// Every buffer of `steps` steps of `b`, flattened.
    fn run(b: &mut MultiBatch, steps: usize) -> (Vec<f32>, Vec<f64>, Vec<bool>) {
        let (n, k, d) = (b.len(), b.agent_slots(), b.observation_size());
        let (mut obs, mut fo) = (vec![0.0f32; n * k * d], vec![0.0f32; n * k * d]);
        let (mut r, mut terms) = (vec![0.0; n * k], vec![0.0; n * k * TERMS]);
        let (mut te, mut tr, mut al) = (vec![false; n * k], vec![false; n * k], vec![false; n * k]);
        let seeds: Vec<Option<u64>> = (0..n).map(|w| Some(100 + w as u64)).collect();
        b.reset(&seeds, &mut obs, &mut al).unwrap();
        let (mut all_obs, mut all_r, mut all_flags) = (obs.clone(), Vec::new(), Vec::new());
        for t in 0..steps {
            let actions: Vec<f64> = (0..n * k).map(|i| action(t, i)).collect();
            let out = MultiBuffers {
                obs: &mut obs,
                rewards: &mut r,
                terminated: &mut te,
                truncated: &mut tr,
                alive: &mut al,
                final_obs: &mut fo,
                terms: &mut terms,
            };
            b.step(&actions, out).unwrap();
            all_obs.extend_from_slice(&obs);
            all_obs.extend_from_slice(&fo);
            all_r.extend_from_slice(&r);
            all_r.extend_from_slice(&terms);
            all_flags.extend(te.iter().chain(&tr).chain(&al));
        }
        (all_obs, all_r, all_flags)
    }

    #[test]
    fn thread_count_does_not_change_results() {
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let mk = || MultiBatch::new(config(), episodes(), 5, 0).unwrap();
        let a = one.install(|| run(&mut mk(), 150));
        let b = two.install(|| run(&mut mk(), 150));
        assert_eq!(a, b);
    }

    #[test]
    fn the_batch_equals_the_worlds_stepped_one_at_a_time() {
        let (n, steps) = (4, 150);
        let mut batch = MultiBatch::new(config(), episodes(), n, 7).unwrap();
        let k = batch.agent_slots();
        let (big_obs, big_r, _) = run(&mut batch, steps);
        let d = batch.observation_size();
        let mut resets = 0;
        for w in 0..n {
            // World w alone: constructed with seed 7 + w, reset with 100 + w, reset again at
            // once whenever every agent's part has ended.
            let mut task = MultiTask::new(config(), episodes(), 7 + w as u64).unwrap();
            task.reset(Some(100 + w as u64)).unwrap();
            let mut out = Vec::new();
            let mut o = vec![0.0f32; d];
            // Step t's observations and final observations in `run`'s record.
            let obs_at = |t: usize, j: usize| ((1 + 2 * t) * n * k + w * k + j) * d;
            let final_at = |t: usize, j: usize| ((2 + 2 * t) * n * k + w * k + j) * d;
            for t in 0..steps {
                let m = task.agents().len();
                let before: Vec<bool> = (0..m).map(|j| !task.agent_done(j)).collect();
                let actions: Vec<f64> = (0..m).map(|j| action(t, w * k + j)).collect();
                task.step(&actions, &mut out).unwrap();
                for j in 0..m {
                    let reward = big_r[t * n * k * (1 + TERMS) + w * k + j];
                    let want = if before[j] { out[j].reward } else { 0.0 };
                    assert_eq!(reward.to_bits(), want.to_bits(), "world {w} step {t} agent {j}");
                    if before[j] && task.agent_done(j) {
                        task.observe(j, &mut o).unwrap();
                        let f = final_at(t, j);
                        assert_eq!(&big_obs[f..f + d], &o[..], "world {w} step {t} agent {j}");
                    }
                }
                if task.done() {
                    task.reset(None).unwrap();
                    resets += 1;
                }
                for j in 0..task.agents().len() {
                    if !task.agent_done(j) {
                        task.observe(j, &mut o).unwrap();
                        let at = obs_at(t, j);
                        assert_eq!(&big_obs[at..at + d], &o[..], "world {w} step {t} agent {j}");
                    }
                }
            }
        }
        assert!(resets >= 4, "only {resets} episodes ended");
    }
}
