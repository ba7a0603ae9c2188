//! Steps a batch of the default random scenario for a few seconds, for a profiler:
//! `cargo run --release -p asv-sim --example step_profile -- [N] [SECONDS] [RAYS] [ACTIONS] [DT]`,
//! e.g. under `perf record -g` with `RAYON_NUM_THREADS=1`. ACTIONS is `expert` (the COLREGs-APF
//! expert's, computed each step by the batch, the default) or `sine` (a fixed small turn per
//! environment), DT the physics step (the random family's `physics_dt`; its default unless
//! given). Prints env-steps per second. SECONDS written as `200steps` runs that many batch
//! steps instead, whatever they take: the same work every run, for counting tools such as
//! `valgrind --tool=cachegrind`, whose instruction and cache-miss counts the host's load does
//! not move.

mod common;

use asv_sim::planners::Method;
use asv_sim::scenario::RandomParams;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(1024, |a| a.parse().expect("N"));
    let (seconds, max_steps) = match args.get(2) {
        Some(a) if a.ends_with("steps") => (f64::INFINITY, a.trim_end_matches("steps").parse().expect("STEPS")),
        a => (a.map_or(5.0, |a| a.parse().expect("SECONDS")), u64::MAX),
    };
    let rays: usize = args.get(3).map_or(0, |a| a.parse().expect("RAYS"));
    let expert = args.get(4).is_none_or(|a| a == "expert");
    let mut params = RandomParams::default();
    if let Some(dt) = args.get(5) {
        params.physics_dt = dt.parse().expect("DT");
    }
    let (mut batch, mut out) = common::random_batch(n, rays, 0, params);
    let mut actions: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.1).sin() * 0.2).collect();
    let start = Instant::now();
    let mut steps = 0u64;
    while start.elapsed().as_secs_f64() < seconds && steps < max_steps.saturating_mul(n as u64) {
        if expert {
            batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
        }
        out.step(&mut batch, &actions).expect("step");
        steps += n as u64;
    }
    let rate = steps as f64 / start.elapsed().as_secs_f64();
    let what = if expert { "expert" } else { "sine" };
    println!("N = {n}, rays = {rays}, {what} actions: {rate:.0} env-steps/s");
}
