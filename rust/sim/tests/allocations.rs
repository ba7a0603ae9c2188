//! Stepping a batch allocates nothing, the expert's decisions and the observations included:
//! only the end of an episode (its metrics, the next episode's world) allocates. A counting
//! allocator watches every thread; this file holds one test, so nothing else runs beside it.

use asv_sim::batch::{Autoreset, Batch, Buffers};
use asv_sim::env::{Episodes, TaskConfig};
use asv_sim::planner::Method;
use asv_sim::scenario::RandomParams;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on to the system allocator unchanged; the count is a side effect.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn steps_that_end_no_episode_allocate_nothing() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for (method, rays) in [(Method::ColregApf, 0), (Method::Vo, 9), (Method::Sbmpc, 0)] {
        let config = TaskConfig {
            rays,
            ..TaskConfig::default()
        };
        let episodes = Episodes::random(RandomParams::default()).unwrap();
        let mut batch = Batch::new(config, episodes, 16, 3, Autoreset::SameStep).unwrap();
        let mut out = Buffers::for_batch(&batch);
        let seeds: Vec<Option<u64>> = (0..16).map(Some).collect();
        batch.reset(&seeds, None, &mut out.obs).unwrap();
        let mut actions = vec![0.0; batch.len()];
        let (mut quiet, mut allocating) = (0, Vec::new());
        pool.install(|| {
            for k in 0..300 {
                let before = ALLOCATIONS.load(Ordering::SeqCst);
                batch.expert_actions(method, &mut actions).unwrap();
                out.step(&mut batch, &actions).unwrap();
                let made = ALLOCATIONS.load(Ordering::SeqCst) - before;
                let ended = out.terminated.iter().chain(&out.truncated).any(|&d| d);
                // The first steps warm up the pool's threads.
                if !ended && k >= 5 {
                    quiet += 1;
                    if made > 0 {
                        allocating.push((k, made));
                    }
                }
            }
        });
        assert!(quiet > 100, "{method:?}: only {quiet} steps ended no episode");
        assert!(allocating.is_empty(), "{method:?}: (step, allocations) {allocating:?}");
    }
}
