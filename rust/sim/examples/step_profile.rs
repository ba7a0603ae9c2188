//! Steps a batch of the default random scenario for a few seconds, for a profiler:
//! `cargo run --release -p asv-sim --example step_profile -- [N] [SECONDS] [RAYS] [ACTIONS]`,
//! e.g. under `perf record -g` with `RAYON_NUM_THREADS=1`. ACTIONS is `expert` (the COLREGs-APF
//! expert's, computed each step by the batch, the default) or `sine` (a fixed small turn per
//! environment). Prints env-steps per second.

use asv_sim::batch::{Autoreset, Batch, StepBuffers, TERMS};
use asv_sim::env::{Episodes, TaskConfig};
use asv_sim::planner::Method;
use asv_sim::scenario::RandomParams;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(1024, |a| a.parse().expect("N"));
    let seconds: f64 = args.get(2).map_or(5.0, |a| a.parse().expect("SECONDS"));
    let rays: usize = args.get(3).map_or(0, |a| a.parse().expect("RAYS"));
    let expert = args.get(4).is_none_or(|a| a == "expert");
    let config = TaskConfig {
        rays,
        ..TaskConfig::default()
    };
    let episodes = Episodes::random(RandomParams::default()).expect("default random family");
    let mut batch = Batch::new(config, episodes, n, 0, Autoreset::SameStep).expect("batch");
    let d = batch.observation_size();
    let mut obs = vec![0.0f32; n * d];
    let mut final_obs = obs.clone();
    let (mut rewards, mut term, mut trunc, mut terms) =
        (vec![0.0; n], vec![false; n], vec![false; n], vec![0.0; n * TERMS]);
    let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
    batch.reset(&seeds, None, &mut obs).expect("reset");
    let mut actions: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.1).sin() * 0.2).collect();
    let start = Instant::now();
    let mut steps = 0u64;
    while start.elapsed().as_secs_f64() < seconds {
        if expert {
            batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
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
        steps += n as u64;
    }
    let rate = steps as f64 / start.elapsed().as_secs_f64();
    let what = if expert { "expert" } else { "sine" };
    println!("N = {n}, rays = {rays}, {what} actions: {rate:.0} env-steps/s");
}
