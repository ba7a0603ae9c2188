//! What the examples share: a batch of the default random scenario, reset and ready to step.

use asv_sim::batch::{Autoreset, Batch, Buffers};
use asv_sim::scenario::RandomParams;
use asv_sim::task::{Episodes, TaskConfig};

/// `n` environments of the default random scenario with `rays` rangefinder rays (same-step
/// autoreset, environment `i` built with seed `seed + i` and reset with seed `i`), and buffers
/// holding their first observations.
pub fn default_random_batch(n: usize, rays: usize, seed: u64) -> (Batch, Buffers) {
    let config = TaskConfig {
        rays,
        ..TaskConfig::default()
    };
    let episodes = Episodes::random(RandomParams::default()).expect("default random family");
    let mut batch = Batch::new(config, episodes, n, seed, Autoreset::SameStep).expect("batch");
    let mut out = Buffers::for_batch(&batch);
    let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
    batch.reset(&seeds, None, &mut out.obs).expect("reset");
    (batch, out)
}
