//! A digest of everything a batch computes over a fixed run, to show that a change to the core
//! left every result the same, bit for bit: build it before and after, run both and compare.
//!
//! `cargo run --release -p asv-sim --example digest -- [N] [STEPS]` steps N environments of the
//! default random scenario (obstacles, target ships of every kind, currents) for STEPS steps,
//! once with the COLREGs-APF expert's actions and nine rays, once with a weave that runs many
//! episodes aground, and prints a 64-bit FNV-1a digest of every observation, reward, reward term,
//! flag and finished episode's metrics (as JSON) of each run.

use asv_sim::batch::{Autoreset, Batch, StepBuffers, TERMS};
use asv_sim::env::{Episodes, TaskConfig};
use asv_sim::planner::Method;
use asv_sim::scenario::RandomParams;

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn run(n: usize, steps: usize, expert: bool) -> u64 {
    let config = TaskConfig {
        rays: if expert { 9 } else { 0 },
        ..TaskConfig::default()
    };
    let episodes = Episodes::random(RandomParams::default()).expect("default random family");
    let mut batch = Batch::new(config, episodes, n, 7, Autoreset::SameStep).expect("batch");
    let d = batch.observation_size();
    let mut obs = vec![0.0f32; n * d];
    let mut final_obs = obs.clone();
    let (mut rewards, mut term, mut trunc, mut terms) =
        (vec![0.0; n], vec![false; n], vec![false; n], vec![0.0; n * TERMS]);
    let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
    batch.reset(&seeds, None, &mut obs).expect("reset");
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut actions = vec![0.0; n];
    for k in 0..steps {
        if expert {
            batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
        } else {
            for (i, a) in actions.iter_mut().enumerate() {
                *a = 0.6 * ((k as f64 + 3.0 * i as f64) * 0.05).sin();
            }
        }
        batch
            .step(
                &actions,
                StepBuffers {
                    obs: &mut obs,
                    rewards: &mut rewards,
                    terminated: &mut term,
                    truncated: &mut trunc,
                    final_obs: &mut final_obs,
                    terms: &mut terms,
                },
            )
            .expect("step");
        obs.iter().for_each(|x| h.bytes(&x.to_le_bytes()));
        rewards.iter().chain(&terms).for_each(|x| h.bytes(&x.to_le_bytes()));
        term.iter().chain(&trunc).for_each(|&b| h.bytes(&[u8::from(b)]));
        for i in 0..n {
            if let Some(m) = batch.final_metrics(i) {
                h.bytes(serde_json::to_string(m).expect("metrics as JSON").as_bytes());
                final_obs[i * d..(i + 1) * d]
                    .iter()
                    .for_each(|x| h.bytes(&x.to_le_bytes()));
            }
        }
    }
    h.0
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(256, |a| a.parse().expect("N"));
    let steps: usize = args.get(2).map_or(1500, |a| a.parse().expect("STEPS"));
    println!("expert, 9 rays: {:016x}", run(n, steps, true));
    println!("weave, no rays: {:016x}", run(n, steps, false));
}
