//! How the batch scales with N and with threads, measured so that the host's other tenants move
//! every figure alike: for each N and ray count, one batch is stepped in turn on a one-thread and
//! a two-thread rayon pool, for a short slice each, many times over, and the median of each is
//! kept. Prints a Markdown table of env-steps/s per N (one thread, two threads, their ratio) and
//! how far the fastest one-thread figure over N ≥ 64 lies above the slowest.
//!
//! `cargo run --release -p asv-sim --example scaling -- [SLICE_SECONDS] [REPEATS]`; every
//! environment steered by the COLREGs-APF expert (`Batch::expert_actions`, then `Batch::step`)
//! on the default random scenario.

mod common;

use asv_sim::batch::{Batch, Buffers};
use asv_sim::planners::Method;
use std::time::Instant;

/// A batch with its buffers, stepped with the expert's actions.
struct Run {
    batch: Batch,
    actions: Vec<f64>,
    out: Buffers,
}

impl Run {
    fn new(n: usize, rays: usize) -> Run {
        let (batch, out) = common::default_random_batch(n, rays, 0);
        Run {
            batch,
            actions: vec![0.0; n],
            out,
        }
    }

    /// Env-steps per second over about `seconds`.
    fn rate(&mut self, seconds: f64) -> f64 {
        let n = self.batch.len();
        let start = Instant::now();
        let mut steps = 0usize;
        while steps == 0 || start.elapsed().as_secs_f64() < seconds {
            self.batch
                .expert_actions(Method::ColregApf, &mut self.actions)
                .expect("expert");
            self.out.step(&mut self.batch, &self.actions).expect("step");
            steps += n;
        }
        steps as f64 / start.elapsed().as_secs_f64()
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let slice: f64 = args.get(1).map_or(0.5, |a| a.parse().expect("SLICE_SECONDS"));
    let repeats: usize = args.get(2).map_or(7, |a| a.parse().expect("REPEATS"));
    let pools: Vec<rayon::ThreadPool> = [1, 2]
        .iter()
        .map(|&t| rayon::ThreadPoolBuilder::new().num_threads(t).build().expect("pool"))
        .collect();
    println!("slices of {slice} s, {repeats} of each, medians\n");
    println!("| rays | N | one thread, env-steps/s | two threads, env-steps/s | two / one |");
    println!("|---|---|---|---|---|");
    for rays in [0, 9] {
        let mut per_core = Vec::new();
        for n in [1, 64, 1024, 4096] {
            let mut run = Run::new(n, rays);
            pools[1].install(|| run.rate(slice));
            let (mut one, mut two) = (Vec::new(), Vec::new());
            for _ in 0..repeats {
                one.push(pools[0].install(|| run.rate(slice)));
                two.push(pools[1].install(|| run.rate(slice)));
            }
            let (one, two) = (common::median(one), common::median(two));
            if n >= 64 {
                per_core.push(one);
            }
            println!("| {rays} | {n} | {one:.0} | {two:.0} | {:.2} |", two / one);
        }
        let (lo, hi) = per_core
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        println!(
            "| {rays} | 64 to 4096 | one thread varies by {:.0} % | | |",
            100.0 * (hi / lo - 1.0)
        );
    }
}
