//! What the examples share: a batch of the default random scenario, reset and ready to step.

use asv_sim::batch::{Autoreset, Batch, Buffers};
use asv_sim::scenario::RandomParams;
use asv_sim::task::{Episodes, TaskConfig};

/// `n` environments of the default random scenario with `rays` rangefinder rays (same-step
/// autoreset, environment `i` built with seed `seed + i` and reset with seed `i`), and buffers
/// holding their first observations.
#[allow(dead_code)] // Not every example uses every helper.
pub fn default_random_batch(n: usize, rays: usize, seed: u64) -> (Batch, Buffers) {
    random_batch(n, rays, seed, RandomParams::default())
}

/// [`default_random_batch`] of the random family `params`.
#[allow(dead_code)] // Not every example uses every helper.
pub fn random_batch(n: usize, rays: usize, seed: u64, params: RandomParams) -> (Batch, Buffers) {
    let config = TaskConfig {
        rays,
        ..TaskConfig::default()
    };
    let episodes = Episodes::random(params).expect("random family");
    let mut batch = Batch::new(config, episodes, n, seed, Autoreset::SameStep).expect("batch");
    let mut out = Buffers::for_batch(&batch);
    let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
    batch.reset(&seeds, None, &mut out.obs).expect("reset");
    (batch, out)
}

/// The median of `v`.
#[allow(dead_code)] // Not every example uses every helper.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}
