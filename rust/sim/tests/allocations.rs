//! Stepping a batch allocates nothing, the expert's decisions, the observations and the ends of
//! episodes included (their metrics and the next episode, drawn and built into buffers kept
//! from construction); only a world that records its trajectory (`sim.record`) allocates. A
//! counting allocator counts the allocations of the batch's pool threads.

use asv_sim::batch::{Autoreset, Batch, Buffers};
use asv_sim::planners::Method;
use asv_sim::scenario::RandomParams;
use asv_sim::scenario::Scenario;
use asv_sim::task::{Episodes, TaskConfig};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the threads of the pool that steps the batch: only their allocations count.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTED.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is passed on to the system allocator unchanged; the count is a side effect.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A fixed scenario whose target ships avoid with APF methods (the random family's sail by
/// balance control or keep the rules), so that their views are built every step too.
fn apf_targets() -> Episodes {
    let spec = serde_json::json!({
        "river": {"kind": "generated", "seed": 5, "length": 1500.0},
        "obstacles": [{"station": 400.0, "offset": 3.0, "radius": 4.0}],
        "targets": [
            {"station": 900.0, "direction": "upstream", "speed": 1.5, "avoidance": "colreg-apf"},
            {"station": 250.0, "speed": 0.8, "avoidance": "gecui-apf"},
        ],
    });
    Episodes::fixed(serde_json::from_value::<Scenario>(spec).unwrap()).unwrap()
}

#[test]
fn stepping_allocates_nothing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .start_handler(|_| COUNTED.with(|c| c.set(true)))
        .build()
        .unwrap();
    let random = || Episodes::random(RandomParams::default()).unwrap();
    for (label, episodes, method, rays, mode) in [
        (
            "random, colreg-apf",
            random(),
            Method::ColregApf,
            0,
            Autoreset::SameStep,
        ),
        ("random, vo, 9 rays", random(), Method::Vo, 9, Autoreset::NextStep),
        ("random, sbmpc", random(), Method::Sbmpc, 0, Autoreset::SameStep),
        (
            "APF targets, colreg-apf",
            apf_targets(),
            Method::ColregApf,
            3,
            Autoreset::NextStep,
        ),
    ] {
        let (most_obstacles, most_targets) = episodes.capacity();
        // Short episodes, so that many steps are the first of a new world.
        let config = TaskConfig {
            rays,
            max_steps: 40,
            ..TaskConfig::default()
        };
        // A copy: its buffers are sized by the clone, not by the constructor.
        let mut batch = Batch::new(config, episodes, 16, 3, mode).unwrap().clone();
        let mut out = Buffers::for_batch(&batch);
        let seeds: Vec<Option<u64>> = (0..16).map(Some).collect();
        batch.reset(&seeds, None, &mut out.obs).unwrap();
        let mut actions = vec![0.0; batch.len()];
        let (mut ends, mut allocating, mut largest) = (0, Vec::new(), (0, 0));
        pool.install(|| {
            for k in 0..300 {
                let before = ALLOCATIONS.load(Ordering::SeqCst);
                batch.expert_actions(method, &mut actions).unwrap();
                out.step(&mut batch, &actions).unwrap();
                let made = ALLOCATIONS.load(Ordering::SeqCst) - before;
                ends += out.terminated.iter().chain(&out.truncated).filter(|&&d| d).count();
                for i in 0..batch.len() {
                    let w = batch.task(i).world();
                    largest = largest.max((w.obstacles().len(), w.targets().len()));
                }
                // The first steps warm up the pool's threads (their work-stealing state).
                if k >= 20 && made > 0 {
                    allocating.push((k, made));
                }
            }
        });
        // Every environment ends an episode at least every 40 steps, and resets at once.
        assert!(ends >= 16 * (300 / 40), "{label}: only {ends} episodes ended");
        // Episodes as large as the family draws were among them.
        assert_eq!(largest, (most_obstacles, most_targets), "{label}");
        assert!(allocating.is_empty(), "{label}: (step, allocations) {allocating:?}");
    }
}
