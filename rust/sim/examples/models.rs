//! Throughput of each vessel model: N environments of the default random scenario, the ASV of
//! each model, stepped under the COLREGs-APF expert on one thread, in turns of a short slice
//! each, many times over; prints the median env-steps/s of each model and their ratio to the
//! Nomoto model's, with the spread over the repeats.
//!
//! `cargo run --release -p asv-sim --example models -- [N] [SLICE_SECONDS] [REPEATS]`

mod common;

use asv_sim::planners::Method;
use asv_sim::scenario::RandomParams;
use asv_sim::vessel::ModelKind;
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let n = args.first().copied().unwrap_or(256.0) as usize;
    let slice = args.get(1).copied().unwrap_or(0.5);
    let repeats = args.get(2).copied().unwrap_or(7.0) as usize;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let kinds = [
        ("nomoto", ModelKind::Nomoto),
        ("nomoto2", ModelKind::Nomoto2),
        ("otter", ModelKind::Otter),
    ];
    let mut runs: Vec<_> = kinds
        .iter()
        .map(|(_, kind)| {
            let params = RandomParams {
                asv_model: *kind,
                ..RandomParams::default()
            };
            common::random_batch(n, 0, 0, params)
        })
        .collect();
    let mut rates = vec![Vec::new(); kinds.len()];
    let mut actions = vec![0.0; n];
    for _ in 0..repeats {
        for (k, (batch, out)) in runs.iter_mut().enumerate() {
            let start = Instant::now();
            let mut steps = 0usize;
            pool.install(|| {
                while start.elapsed().as_secs_f64() < slice {
                    batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
                    out.step(batch, &actions).expect("step");
                    steps += n;
                }
            });
            rates[k].push(steps as f64 / start.elapsed().as_secs_f64());
        }
    }
    println!("| model | N | env-steps/s, one thread (median, min–max of {repeats}) | of Nomoto |");
    println!("|---|---|---|---|");
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = median(&mut rates[0].clone());
    for ((name, _), r) in kinds.iter().zip(rates.iter_mut()) {
        let m = median(r);
        println!(
            "| {name} | {n} | {:.0} k ({:.0}–{:.0} k) | {:.2} |",
            m / 1e3,
            r[0] / 1e3,
            r[r.len() - 1] / 1e3,
            m / base
        );
    }
}
