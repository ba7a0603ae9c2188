//! What the batch's cache hints are worth: one batch per N and ray count, stepped on one thread
//! in short slices with the hints on and off in turn (so that the host's other tenants move both
//! alike), many times over. Prints a Markdown table of the median env-steps/s of each and the
//! median and range of the ratio of neighbouring slices.
//!
//! `cargo run --release -p asv-sim --example prefetch -- [SLICE_SECONDS] [REPEATS]`; every
//! environment steered by the COLREGs-APF expert on the default random scenario.

mod common;

use asv_sim::planners::Method;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let slice: f64 = args.get(1).map_or(0.2, |a| a.parse().expect("SLICE_SECONDS"));
    let repeats: usize = args.get(2).map_or(25, |a| a.parse().expect("REPEATS"));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    println!("one thread, slices of {slice} s, {repeats} of each, medians\n");
    println!("| rays | N | hints off, env-steps/s | hints on, env-steps/s | on / off (range) |");
    println!("|---|---|---|---|---|");
    for rays in [0, 9] {
        for n in [64, 1024, 4096] {
            let (mut batch, mut out) = common::default_random_batch(n, rays, 0);
            let mut actions = vec![0.0; n];
            let mut rate = |on: bool| {
                batch.set_prefetch(on);
                let start = Instant::now();
                let mut steps = 0usize;
                while steps == 0 || start.elapsed().as_secs_f64() < slice {
                    batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
                    out.step(&mut batch, &actions).expect("step");
                    steps += n;
                }
                steps as f64 / start.elapsed().as_secs_f64()
            };
            pool.install(|| rate(true));
            let (mut off, mut on, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
            for k in 0..repeats {
                // Alternate which goes first, so that neither always follows the other.
                let (a, b) = if k % 2 == 0 {
                    let a = pool.install(|| rate(false));
                    (a, pool.install(|| rate(true)))
                } else {
                    let b = pool.install(|| rate(true));
                    (pool.install(|| rate(false)), b)
                };
                off.push(a);
                on.push(b);
                ratio.push(b / a);
            }
            let (lo, hi) = ratio
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
            println!(
                "| {rays} | {n} | {:.0} | {:.0} | {:.3} ({lo:.2}-{hi:.2}) |",
                common::median(off),
                common::median(on),
                common::median(ratio)
            );
        }
    }
}
