//! N environments stepped together: flat caller-owned buffers, rayon-parallel steps, autoreset
//! inside.
//!
//! Each environment is a [`Task`] with its own seeded generator, so results do not depend on the
//! number of threads or on the batch an environment sits in: environment `i` of a batch computes
//! exactly what a single environment with the same seeds computes. Rivers are shared (`Arc`)
//! between all environments. Nothing is allocated after construction, resets included: each
//! task builds its next episode into buffers sized for the largest episode its family can draw
//! (see [`Task::reset`]), and the metrics of a finished episode go into a buffer of the slot.
//!
//! A loop that asks for a planner's actions before every step (an expert driving, or labelling
//! the states a learner visits) gets them computed by the step before, in its pass over the
//! environments while each one's state is still in cache, instead of in a second pass: a step
//! that follows a call of [`Batch::expert_actions`], as the step before it did, computes the
//! last-called planner's decisions for the states it leaves, and the next call for the same
//! planner copies them, unless a reset came between. They are the same numbers a pass of their
//! own computes, bit for bit; the saving is the second walk through every environment's
//! memory, which counts once the batch outgrows the cache (N = 4096 on this project's machine).
//! Asking for two steps in a row before anything is computed ahead keeps a loop that asks
//! only now and then from paying for unused passes: one that asks every other step pays none,
//! and the worst, two steps asked and one not, pays one for every two calls.
//!
//! A step walks the environments in runs of up to 32 (one rayon task each), and while it steps
//! one it asks the cache for the next one's buffers ([`Task`]'s ships, encounter records,
//! probes and scratch, scattered on the heap where the processor's own prefetchers cannot
//! follow), so that they arrive while this one computes: about a tenth faster from N = 1024 on
//! this project's machine, where the batch's state no longer fits the second-level cache
//! (BENCHMARKS.md). The hints change no value.
//!
//! Autoreset, per Gymnasium's two modes (`done` = terminated or truncated):
//!
//! | mode | step where an episode ends | next step |
//! |---|---|---|
//! | next-step | returns the final observation, reward and flags | resets that environment, ignores its action, returns the first observation with reward 0 and both flags false |
//! | same-step | resets at once: returns the *first* observation of the next episode with the final reward and flags; the final observation and metrics are kept for the caller | steps normally |

use crate::error::{Error, Result, check_len};
use crate::planners::Method;
pub use crate::task::Autoreset;
use crate::task::{EpisodeMetrics, Episodes, StepResult, Task, TaskConfig};
use crate::world::reserve_total;
use rayon::prelude::*;

/// One environment of the batch with its per-step bookkeeping.
#[derive(Debug)]
struct Slot {
    task: Task,
    /// Next-step mode: this environment's episode ended on the previous step.
    pending_reset: bool,
    /// Whether an episode ended on the last step.
    ended: bool,
    /// The metrics of the episode that ended last (in a buffer reused from episode to episode;
    /// boxed, so that the batch's array of slots holds only what a step reads).
    final_metrics: Box<EpisodeMetrics>,
}

/// Where one environment's step writes its results.
struct SlotOut<'a> {
    obs: &'a mut [f32],
    final_obs: &'a mut [f32],
    terms: &'a mut [f64],
    reward: &'a mut f64,
    terminated: &'a mut bool,
    truncated: &'a mut bool,
}

impl Slot {
    /// Steps this environment with `action`, resetting it first or after as `mode` says.
    fn step(&mut self, action: f64, out: SlotOut<'_>, mode: Autoreset) -> Result<()> {
        self.ended = false;
        if self.pending_reset {
            self.task.reset(None)?;
            self.pending_reset = false;
            self.task.observe(out.obs);
            *out.reward = 0.0;
            *out.terminated = false;
            *out.truncated = false;
            out.terms.fill(0.0);
            return Ok(());
        }
        let r: StepResult = self.task.step(action)?;
        *out.reward = r.reward;
        *out.terminated = r.terminated;
        *out.truncated = r.truncated;
        for (t, (_, v)) in out.terms.iter_mut().zip(r.terms.named()) {
            *t = v;
        }
        if r.terminated || r.truncated {
            self.ended = true;
            self.task.metrics_into(&mut self.final_metrics);
            match mode {
                Autoreset::NextStep => {
                    self.pending_reset = true;
                    self.task.observe(out.obs);
                }
                Autoreset::SameStep => {
                    self.task.observe(out.final_obs);
                    self.task.reset(None)?;
                    self.task.observe(out.obs);
                }
            }
        } else {
            self.task.observe(out.obs);
        }
        Ok(())
    }
}

/// Environments one rayon task steps in turn, each asking for the next one's state (see
/// [`Batch::step`]): up to 32, fewer in a small batch so that every thread still gets several.
fn chunk(n: usize) -> usize {
    (n / (4 * rayon::current_num_threads())).clamp(1, 32)
}

/// The same state, the metrics' buffer sized again (as the task's buffers are).
impl Clone for Slot {
    fn clone(&self) -> Slot {
        let mut final_metrics = self.final_metrics.clone();
        reserve_total(&mut final_metrics.encounters, self.task.max_things());
        Slot {
            task: self.task.clone(),
            pending_reset: self.pending_reset,
            ended: self.ended,
            final_metrics,
        }
    }
}

/// Caller-owned output buffers of one batch step.
pub struct StepBuffers<'a> {
    /// `n × observation_size` observations.
    pub obs: &'a mut [f32],
    pub rewards: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    /// Same-step mode: the final observations of environments whose episode ended (`n ×
    /// observation_size`; rows of the others are left as they were).
    pub final_obs: &'a mut [f32],
    /// The reward terms, `n × TERMS` in [`crate::task::REWARD_TERMS`] order.
    pub terms: &'a mut [f64],
}

/// A batch's output buffers held in `Vec`s, for Rust callers (benchmarks, examples, tests); the
/// Python binding lends NumPy arrays as [`StepBuffers`] instead.
#[derive(Debug, Clone, PartialEq)]
pub struct Buffers {
    pub obs: Vec<f32>,
    pub final_obs: Vec<f32>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub terms: Vec<f64>,
}

impl Buffers {
    /// Zeroed buffers sized for `batch`.
    pub fn for_batch(batch: &Batch) -> Buffers {
        let (n, d) = (batch.len(), batch.observation_size());
        Buffers {
            obs: vec![0.0; n * d],
            final_obs: vec![0.0; n * d],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            terms: vec![0.0; n * TERMS],
        }
    }

    /// [`Batch::step`] into these buffers.
    pub fn step(&mut self, batch: &mut Batch, actions: &[f64]) -> Result<()> {
        batch.step(
            actions,
            StepBuffers {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                terminated: &mut self.terminated,
                truncated: &mut self.truncated,
                final_obs: &mut self.final_obs,
                terms: &mut self.terms,
            },
        )
    }
}

/// A batch of environments.
#[derive(Debug, Clone)]
pub struct Batch {
    slots: Vec<Slot>,
    obs_size: usize,
    mode: Autoreset,
    /// The planner [`Batch::expert_actions`] was last called for (see the module docs).
    ahead: Option<Method>,
    /// Whether it was called since the last step, and before the last step: the next step
    /// computes `ahead`'s decisions for the states it leaves when both hold.
    asked: bool,
    asked_last: bool,
    /// Those decisions, one per environment.
    decisions: Vec<f64>,
    /// The planner whose decisions `decisions` holds for every environment's present state:
    /// set by a step that computed them, cleared by any step or reset that did not.
    ready: Option<Method>,
    /// Whether a step asks the cache for the next environment's state while it steps one.
    prefetch: bool,
}

/// Most environments in one batch (each holds its own world and scratch buffers).
pub const MAX_ENVS: usize = 65_536;

/// Number of reward terms written per environment.
pub const TERMS: usize = crate::task::REWARD_TERMS.len();

impl Batch {
    /// `n` environments over `episodes`, environment `i` seeded with `seed + i`.
    pub fn new(config: TaskConfig, episodes: Episodes, n: usize, seed: u64, mode: Autoreset) -> Result<Batch> {
        if n == 0 || n > MAX_ENVS {
            return Err(Error::invalid("num_envs", n, format!("must be from 1 to {MAX_ENVS}")));
        }
        let slots = (0..n)
            .map(|i| {
                Task::new(config, episodes.clone(), seed.wrapping_add(i as u64)).map(|task| {
                    let mut final_metrics = EpisodeMetrics::default();
                    final_metrics.encounters.reserve(task.max_things());
                    Slot {
                        task,
                        pending_reset: false,
                        ended: false,
                        final_metrics: Box::new(final_metrics),
                    }
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Batch {
            obs_size: config.observation_size(),
            slots,
            mode,
            ahead: None,
            asked: false,
            asked_last: false,
            decisions: vec![0.0; n],
            ready: None,
            prefetch: true,
        })
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }
    pub fn mode(&self) -> Autoreset {
        self.mode
    }

    /// Environment `i`.
    pub fn task(&self, i: usize) -> &Task {
        &self.slots[i].task
    }

    /// Metrics of the episode environment `i` finished on the last step, if it finished one.
    pub fn final_metrics(&self, i: usize) -> Option<&EpisodeMetrics> {
        let slot = &self.slots[i];
        slot.ended.then_some(&*slot.final_metrics)
    }

    /// Resets the environments where `mask` is true (all when `None`), reseeding environment `i`
    /// with `seeds[i]` where given, and writes every observation into `obs`.
    pub fn reset(&mut self, seeds: &[Option<u64>], mask: Option<&[bool]>, obs: &mut [f32]) -> Result<()> {
        let n = self.len();
        check_len("seeds", seeds.len(), n)?;
        check_len("observations", obs.len(), n * self.obs_size)?;
        if let Some(m) = mask {
            check_len("reset_mask", m.len(), n)?;
        }
        self.ready = None;
        self.slots
            .par_iter_mut()
            .zip(obs.par_chunks_mut(self.obs_size))
            .enumerate()
            .try_for_each(|(i, (slot, o))| -> Result<()> {
                if mask.is_none_or(|m| m[i]) {
                    slot.task.reset(seeds[i])?;
                    slot.pending_reset = false;
                    slot.ended = false;
                }
                slot.task.observe(o);
                Ok(())
            })
    }

    /// Turns the cache hints of [`Batch::step`] on (the default) or off; results are the same
    /// either way. For measuring what the hints are worth (`examples/prefetch.rs`).
    #[doc(hidden)]
    pub fn set_prefetch(&mut self, on: bool) {
        self.prefetch = on;
    }

    /// Steps every environment with its action, writing results into `out`.
    pub fn step(&mut self, actions: &[f64], out: StepBuffers<'_>) -> Result<()> {
        let n = self.len();
        let d = self.obs_size;
        check_len("actions", actions.len(), n)?;
        check_len("observations", out.obs.len(), n * d)?;
        check_len("rewards", out.rewards.len(), n)?;
        check_len("terminated", out.terminated.len(), n)?;
        check_len("truncated", out.truncated.len(), n)?;
        check_len("final observations", out.final_obs.len(), n * d)?;
        check_len("reward terms", out.terms.len(), n * TERMS)?;
        if let Some((i, a)) = actions.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(Error::invalid(format!("actions[{i}]"), a, "must be a finite number"));
        }
        let mode = self.mode;
        // Decisions are computed ahead once two steps in a row were asked for (module docs).
        let ahead = if self.asked && self.asked_last {
            self.ahead
        } else {
            None
        };
        (self.asked_last, self.asked, self.ready) = (self.asked, false, None);
        let c = chunk(n);
        let prefetch = self.prefetch;
        self.slots
            .par_chunks_mut(c)
            .zip(out.obs.par_chunks_mut(c * d))
            .zip(out.final_obs.par_chunks_mut(c * d))
            .zip(out.terms.par_chunks_mut(c * TERMS))
            .zip(out.rewards.par_chunks_mut(c))
            .zip(out.terminated.par_chunks_mut(c).zip(out.truncated.par_chunks_mut(c)))
            .zip(actions.par_chunks(c).zip(self.decisions.par_chunks_mut(c)))
            .try_for_each(
                |((((((slots, o), fo), terms), rewards), (term, trunc)), (a, decisions))| -> Result<()> {
                    let outs = o
                        .chunks_mut(d)
                        .zip(fo.chunks_mut(d))
                        .zip(terms.chunks_mut(TERMS))
                        .zip(rewards.iter_mut())
                        .zip(term.iter_mut().zip(trunc.iter_mut()))
                        .zip(a.iter().zip(decisions.iter_mut()));
                    for (j, (((((o, fo), terms), reward), (term, trunc)), (a, decision))) in outs.enumerate() {
                        // The next environment's state is on its way while this one steps.
                        if let Some(next) = slots.get(j + 1).filter(|_| prefetch) {
                            next.task.prefetch();
                        }
                        let slot = &mut slots[j];
                        let out = SlotOut {
                            obs: o,
                            final_obs: fo,
                            terms,
                            reward,
                            terminated: term,
                            truncated: trunc,
                        };
                        slot.step(*a, out, mode)?;
                        if let Some(m) = ahead {
                            *decision = slot.task.expert_action(m);
                        }
                    }
                    Ok(())
                },
            )?;
        self.ready = ahead;
        Ok(())
    }

    /// The action `method` would take now in each environment, written into `out`: copied
    /// when the last step computed them (it and the step before followed calls, the last for
    /// `method`, and no reset came since), else computed now (see the module docs).
    pub fn expert_actions(&mut self, method: Method, out: &mut [f64]) -> Result<()> {
        check_len("actions", out.len(), self.len())?;
        if self.ready == Some(method) {
            out.copy_from_slice(&self.decisions);
        } else {
            self.slots
                .par_iter_mut()
                .zip(out.par_iter_mut())
                .for_each(|(s, o)| *o = s.task.expert_action(method));
        }
        (self.ahead, self.asked) = (Some(method), true);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::RandomParams;

    fn batch(n: usize, seed: u64, mode: Autoreset) -> Batch {
        let config = TaskConfig {
            max_steps: 40,
            ..TaskConfig::default()
        };
        Batch::new(
            config,
            Episodes::random(RandomParams::default()).unwrap(),
            n,
            seed,
            mode,
        )
        .unwrap()
    }

    /// The action of environment `i` at step `k` in these tests.
    fn action(k: usize, i: usize) -> f64 {
        ((k * 7 + i * 3) as f64 * 0.37).sin()
    }

    fn run(b: &mut Batch, steps: usize) -> (Vec<f32>, Vec<f64>) {
        let mut buf = Buffers::for_batch(b);
        let seeds: Vec<Option<u64>> = (0..b.len()).map(|i| Some(100 + i as u64)).collect();
        b.reset(&seeds, None, &mut buf.obs).unwrap();
        let (mut all_obs, mut all_r) = (Vec::new(), Vec::new());
        for k in 0..steps {
            let actions: Vec<f64> = (0..b.len()).map(|i| action(k, i)).collect();
            buf.step(b, &actions).unwrap();
            all_obs.extend_from_slice(&buf.obs);
            all_r.extend_from_slice(&buf.rewards);
        }
        (all_obs, all_r)
    }

    #[test]
    fn thread_count_does_not_change_results() {
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = one.install(|| run(&mut batch(6, 0, Autoreset::NextStep), 100));
        let b = two.install(|| run(&mut batch(6, 0, Autoreset::NextStep), 100));
        assert_eq!(a, b);
    }

    /// A batch big enough for runs of several environments, where each step asks the cache for
    /// the next one's state: every buffer a step writes, the expert's decisions computed ahead
    /// and the final metrics come out the same with the hints off and on two threads, in both
    /// autoreset modes (each environment ends several episodes in 120 steps of 40), and an
    /// environment inside a run computes what it computes alone.
    #[test]
    fn cache_hints_change_no_result() {
        let n = 100;
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        assert!(
            one.install(|| chunk(n)) > 1 && two.install(|| chunk(n)) > 1,
            "runs of one ask for nothing"
        );
        let everything = |b: &mut Batch| {
            let mut buf = Buffers::for_batch(b);
            let seeds: Vec<Option<u64>> = (0..b.len()).map(|i| Some(300 + i as u64)).collect();
            b.reset(&seeds, None, &mut buf.obs).unwrap();
            let mut actions = vec![0.0; b.len()];
            let (mut out, mut ended, mut env_37) = (Vec::new(), 0, Vec::new());
            let d = b.observation_size();
            for _ in 0..120 {
                b.expert_actions(Method::ColregApf, &mut actions).unwrap();
                buf.step(b, &actions).unwrap();
                env_37.push((buf.obs[37 * d..38 * d].to_vec(), buf.rewards[37]));
                out.push(format!(
                    "{:?}",
                    (
                        &buf.obs,
                        &buf.final_obs,
                        &buf.terms,
                        &buf.rewards,
                        &buf.terminated,
                        &buf.truncated,
                        &actions
                    )
                ));
                for i in 0..b.len() {
                    if let Some(m) = b.final_metrics(i) {
                        out.push(format!("{i} {m:?}"));
                        ended += 1;
                    }
                }
            }
            (out, ended, env_37)
        };
        for mode in [Autoreset::NextStep, Autoreset::SameStep] {
            let (hinted, ended, env_37) = one.install(|| everything(&mut batch(n, 0, mode)));
            assert!(ended > n, "{ended} episodes ended");
            // Environment 37 alone: construction seed 37, reset with seed 337.
            let mut alone = batch(1, 37, mode);
            let mut buf = Buffers::for_batch(&alone);
            alone.reset(&[Some(337)], None, &mut buf.obs).unwrap();
            let mut action = [0.0];
            for (k, (obs, reward)) in env_37.iter().enumerate() {
                alone.expert_actions(Method::ColregApf, &mut action).unwrap();
                buf.step(&mut alone, &action).unwrap();
                assert!(buf.obs == *obs && buf.rewards[0] == *reward, "{mode:?}: step {k}");
            }
            let mut plain = batch(n, 0, mode);
            plain.set_prefetch(false);
            assert!(
                hinted == one.install(|| everything(&mut plain)).0,
                "{mode:?}: hints off"
            );
            assert!(
                hinted == two.install(|| everything(&mut batch(n, 0, mode))).0,
                "{mode:?}: two threads"
            );
        }
    }

    #[test]
    fn an_environment_computes_the_same_in_any_batch() {
        let n = 5;
        let (big_obs, big_r) = run(&mut batch(n, 0, Autoreset::SameStep), 90);
        // Environment 3 of the batch, alone, with the same seeds (construction seed 3, reset 103).
        let mut alone = batch(1, 3, Autoreset::SameStep);
        let mut buf = Buffers::for_batch(&alone);
        let d = alone.observation_size();
        alone.reset(&[Some(103)], None, &mut buf.obs).unwrap();
        for k in 0..90 {
            buf.step(&mut alone, &[action(k, 3)]).unwrap();
            assert_eq!(&buf.obs[..], &big_obs[(k * n + 3) * d..(k * n + 4) * d], "step {k}");
            assert_eq!(buf.rewards[0], big_r[k * n + 3]);
        }
    }

    /// Steps with the expert's decisions asked for before most steps, computed ahead by the step
    /// before, and checks each against a pass of its own over a copy: through episode ends in
    /// both autoreset modes, a change of planner, steps not asked for (which stop the
    /// computing ahead) and a partial reset.
    #[test]
    fn decisions_computed_ahead_are_those_a_pass_of_their_own_computes() {
        for mode in [Autoreset::NextStep, Autoreset::SameStep] {
            let mut b = batch(5, 0, mode);
            let mut buf = Buffers::for_batch(&b);
            let seeds: Vec<Option<u64>> = (0..b.len()).map(|i| Some(200 + i as u64)).collect();
            b.reset(&seeds, None, &mut buf.obs).unwrap();
            // Copies that a copy of the other planner's decisions would not match, per planner.
            let (mut asked, mut ahead, mut told_apart) = (0, 0, [0, 0]);
            for k in 0..150 {
                // After two steps asked for the same planner, so the copy is ready to be stale.
                if k == 69 {
                    let mask = [false, false, true, false, false];
                    b.reset(&[None; 5], Some(&mask), &mut buf.obs).unwrap();
                }
                let mut actions: Vec<f64> = (0..b.len()).map(|i| action(k, i)).collect();
                if k % 7 != 3 {
                    // The planners take turns in runs of eight steps, so each one's are copied.
                    let (method, other) = if (k / 8) % 2 == 1 {
                        (Method::Balance, Method::ColregApf)
                    } else {
                        (Method::ColregApf, Method::Balance)
                    };
                    let fresh = |m: Method| {
                        let mut c = b.clone();
                        c.ready = None;
                        let mut v = vec![0.0; b.len()];
                        c.expert_actions(m, &mut v).unwrap();
                        v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                    };
                    let (want, others) = (fresh(method), fresh(other));
                    let copied = b.ready == Some(method);
                    asked += 1;
                    ahead += usize::from(copied);
                    told_apart[usize::from(method == Method::Balance)] += usize::from(copied && want != others);
                    let mut got = vec![0.0; b.len()];
                    b.expert_actions(method, &mut got).unwrap();
                    let bits: Vec<u64> = got.iter().map(|x| x.to_bits()).collect();
                    assert_eq!(bits, want, "{mode:?}, step {k}");
                    // The expert steers three of the five, so the states follow its decisions.
                    actions[..3].copy_from_slice(&got[..3]);
                }
                buf.step(&mut b, &actions).unwrap();
            }
            assert!(ahead * 2 >= asked, "{mode:?}: {ahead} of {asked} computed ahead");
            assert!(ahead < asked, "{mode:?}: some were computed in a pass of their own");
            assert!(told_apart.iter().all(|&t| t > 0), "{mode:?}: {told_apart:?} told apart");
        }
    }

    /// A loop asking for the expert's decisions before every other step gets none computed
    /// ahead (which it would not use), and one asking before every step gets them from the
    /// third call on.
    #[test]
    fn decisions_are_computed_ahead_only_for_a_loop_that_asks_every_step() {
        for every in [1, 2] {
            let mut b = batch(3, 0, Autoreset::SameStep);
            let mut buf = Buffers::for_batch(&b);
            b.reset(&[Some(1), Some(2), Some(3)], None, &mut buf.obs).unwrap();
            let mut out = vec![0.0; b.len()];
            for k in 0..12 {
                if k % every == 0 {
                    let want = every == 1 && k >= 2;
                    assert_eq!(b.ready == Some(Method::ColregApf), want, "every {every}, step {k}");
                    b.expert_actions(Method::ColregApf, &mut out).unwrap();
                }
                buf.step(&mut b, &[0.1, -0.2, 0.3]).unwrap();
            }
        }
    }
}
