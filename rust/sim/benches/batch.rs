//! Throughput of the Rust batch alone (no Python): env-steps per second of `Batch::step` on the
//! default random scenario, with and without rangefinder rays.
//!
//! `cargo bench -p asv-sim --bench batch`; `RAYON_NUM_THREADS=1` measures one core.

use asv_sim::batch::{Autoreset, Batch, Buffers};
use asv_sim::scenario::RandomParams;
use asv_sim::task::{Episodes, TaskConfig};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_batch(c: &mut Criterion) {
    let mut group = c.benchmark_group("batch_step");
    for (label, rays) in [("no_rays", 0), ("9_rays", 9)] {
        let n = 256;
        let config = TaskConfig {
            rays,
            ..TaskConfig::default()
        };
        let mut batch = Batch::new(
            config,
            Episodes::random(RandomParams::default()).unwrap(),
            n,
            0,
            Autoreset::SameStep,
        )
        .unwrap();
        let mut out = Buffers::for_batch(&batch);
        let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
        batch.reset(&seeds, None, &mut out.obs).unwrap();
        let actions: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.1).sin() * 0.2).collect();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("{label}_n{n}"), |b| {
            b.iter(|| out.step(&mut batch, black_box(&actions)).unwrap())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench_batch
}
criterion_main!(benches);
