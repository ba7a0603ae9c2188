//! The whole input surface of the core, under proptest: random-family parameters, scenario specs,
//! generator parameters, bank lines and actions. Each case either builds and runs (finite
//! observations and rewards, whatever the seed) or fails with an `Error` naming a field. A panic
//! anywhere fails the test, and so does a non-finite output.

use asv_sim::river::{GeneratorParams, River};
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{Episodes, Task, TaskConfig};
use asv_sim::{Error, geom::Vec2};
use proptest::prelude::*;

/// Awkward numbers: ordinary values mixed with zero, negatives, tiny, huge and non-finite ones.
/// Boxed, so that the large tuples of them below stay small on the test thread's stack.
fn awkward(lo: f64, hi: f64) -> BoxedStrategy<f64> {
    prop_oneof![
        6 => lo..hi,
        1 => Just(0.0),
        1 => -1e3..0.0f64,
        1 => prop_oneof![Just(1e-300), Just(1e-9), Just(1e200), Just(1e308), Just(f64::MAX)],
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ]
    .boxed()
}

fn count_range() -> BoxedStrategy<[usize; 2]> {
    prop_oneof![
        4 => (0usize..4, 0usize..4).prop_map(|(a, b)| [a.min(b), a.max(b)]),
        1 => (0usize..100, 0usize..100).prop_map(|(a, b)| [a, b]),
    ]
    .boxed()
}

fn random_params() -> BoxedStrategy<RandomParams> {
    (
        (
            any::<u64>(),
            awkward(300.0, 3000.0),
            awkward(40.0, 120.0),
            awkward(0.0, 80.0),
            awkward(100.0, 400.0),
            awkward(50.0, 400.0),
            awkward(0.5, 4.0),
        ),
        (
            prop_oneof![4 => 1usize..4, 1 => 0usize..400],
            count_range(),
            count_range(),
            awkward(0.0, 1.5),
            awkward(0.0, 40.0),
            proptest::option::of((awkward(0.0, 8.0), awkward(0.0, 8.0))),
            awkward(0.5, 5.0),
            awkward(0.0, 400.0),
        ),
    )
        .prop_map(
            |(
                (seed, length, width_min, extra, radius, knots, spacing),
                (pool, statics, targets, current, clearance, gap, speed, station),
            )| RandomParams {
                river: GeneratorParams {
                    seed,
                    length,
                    width_min,
                    width_max: width_min + extra,
                    max_curvature: 1.0 / radius,
                    width_knot_spacing: knots,
                    spacing,
                },
                river_pool: pool,
                static_obstacles: statics,
                targets,
                max_current: current,
                starboard_clearance: clearance,
                starboard_gap: gap.map(|(a, b)| [a, a + b]),
                asv_speed: speed,
                asv_station: station,
                ..RandomParams::default()
            },
        )
        .boxed()
}

fn assert_names_a_field(e: &Error) {
    let msg = e.to_string();
    assert!(
        msg.contains('`') || msg.contains("could not"),
        "error names no field: {msg}"
    );
}

/// Runs a few episodes of `task`, checking every output is finite.
fn run_episodes(task: &mut Task, seed: u64, steps: usize) -> Result<(), TestCaseError> {
    let mut obs = vec![0.0f32; task.observation_size()];
    for ep in 0..3 {
        task.reset(Some(seed.wrapping_add(ep)))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        for k in 0..steps {
            if task.done() {
                break;
            }
            let r = task
                .step(((k as f64) * 0.7).sin())
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            task.observe(&mut obs);
            prop_assert!(r.reward.is_finite(), "reward {}", r.reward);
            prop_assert!(obs.iter().all(|v| v.is_finite()), "observation {obs:?}");
        }
        let m = task.metrics();
        prop_assert!(m.episode_return.is_finite() && m.progress.is_finite() && m.rms_offset.is_finite());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn random_family_builds_and_runs_or_names_the_field(p in random_params(), seed in any::<u64>()) {
        let config = TaskConfig { rays: 5, ..TaskConfig::default() };
        match Episodes::random(p).and_then(|e| Task::new(config, e, seed)) {
            Err(e) => assert_names_a_field(&e),
            Ok(mut task) => run_episodes(&mut task, seed, 30)?,
        }
    }

    #[test]
    fn generator_never_panics(
        seed in any::<u64>(),
        length in awkward(10.0, 5000.0),
        width_min in awkward(1.0, 200.0),
        width_max in awkward(1.0, 300.0),
        curvature in awkward(1e-4, 0.05),
        knots in awkward(1.0, 500.0),
        spacing in awkward(0.5, 10.0),
    ) {
        let p = GeneratorParams {
            seed, length, width_min, width_max, max_curvature: curvature,
            width_knot_spacing: knots, spacing,
        };
        match p.generate() {
            Err(e) => assert_names_a_field(&e),
            Ok(r) => {
                prop_assert!(r.length().is_finite() && r.length() > 0.0);
                prop_assert!(r.left_bank().iter().chain(r.right_bank()).all(|v| v.x.is_finite() && v.y.is_finite()));
            }
        }
    }

    #[test]
    fn bank_lines_build_or_name_the_field(
        left in proptest::collection::vec((awkward(-500.0, 500.0), awkward(-500.0, 500.0)), 0..12),
        right in proptest::collection::vec((awkward(-500.0, 500.0), awkward(-500.0, 500.0)), 0..12),
    ) {
        let pts = |v: &[(f64, f64)]| v.iter().map(|(x, y)| Vec2::new(*x, *y)).collect::<Vec<_>>();
        if let Err(e) = River::from_banks(pts(&left), pts(&right)) {
            assert_names_a_field(&e);
        }
    }

    #[test]
    fn scenario_specs_build_and_run_or_name_the_field(
        asv_speed in awkward(0.5, 4.0),
        asv_radius in awkward(0.5, 5.0),
        lane in awkward(-10.0, 10.0),
        heading in proptest::option::of(awkward(-180.0, 180.0)),
        obstacle in proptest::option::of((awkward(0.0, 1000.0), awkward(-30.0, 30.0), awkward(1.0, 10.0))),
        target in proptest::option::of((awkward(0.0, 1000.0), awkward(0.0, 3.0), any::<bool>())),
        current in awkward(-1.0, 1.0),
        dt in awkward(0.05, 0.2),
        max_time in awkward(10.0, 200.0),
        eta in awkward(1.0, 50.0),
        seed in any::<u64>(),
    ) {
        let mut spec = serde_json::json!({
            "asv": {"speed": asv_speed, "radius": asv_radius, "lane_offset": lane},
            "current": {"max_speed": current},
            "sim": {"dt": dt, "control_dt": 1.0, "max_time": max_time},
            "planner": {"eta": eta},
        });
        if let Some(h) = heading {
            spec["asv"]["heading_deg"] = h.into();
        }
        if let Some((s, off, r)) = obstacle {
            spec["obstacles"] = serde_json::json!([{"station": s, "offset": off, "radius": r}]);
        }
        if let Some((s, v, up)) = target {
            let dir = if up { "upstream" } else { "downstream" };
            spec["targets"] = serde_json::json!([{"station": s, "speed": v, "direction": dir}]);
        }
        // serde_json cannot hold non-finite numbers: those become null, which the spec refuses.
        let parsed: Result<Scenario, _> = serde_json::from_value(spec);
        let Ok(scenario) = parsed else { return Ok(()) };
        match Episodes::fixed(scenario).and_then(|e| Task::new(TaskConfig::default(), e, seed)) {
            Err(e) => assert_names_a_field(&e),
            Ok(mut task) => run_episodes(&mut task, seed, 50)?,
        }
    }

    #[test]
    fn actions_of_any_value_step_or_are_refused_losing_nothing(actions in proptest::collection::vec(awkward(-2.0, 2.0), 1..40)) {
        let episodes = Episodes::fixed(Scenario::builtin("paper-head-on").unwrap()).unwrap();
        let mut task = Task::new(TaskConfig::default(), episodes, 0).unwrap();
        let mut obs = vec![0.0f32; task.observation_size()];
        for a in actions {
            let before = task.world().asv().state;
            match task.step(a) {
                Ok(r) => prop_assert!(r.reward.is_finite()),
                Err(e) => {
                    prop_assert!(!a.is_finite(), "finite action {a} refused: {e}");
                    prop_assert_eq!(task.world().asv().state, before);
                }
            }
            task.observe(&mut obs);
            prop_assert!(obs.iter().all(|v| v.is_finite()));
            if task.done() {
                break;
            }
        }
    }
}

#[test]
fn overtaken_and_head_on_placements_need_room_and_never_panic() {
    // The reproducers of the empty-range panics: an ASV starting 10 m down a reach (no room for a
    // ship astern) and a reach just 400 m longer than the start station (no room ahead).
    for (station, length) in [(10.0, 1500.0), (100.0, 500.0), (0.0, 400.0)] {
        let p = RandomParams {
            asv_station: station,
            river: GeneratorParams {
                length,
                width_min: 70.0,
                width_max: 150.0,
                ..GeneratorParams::default()
            },
            targets: [2, 2],
            encounter_weights: [0.0, 1.0, 1.0, 1.0],
            ..RandomParams::default()
        };
        let mut task = Task::new(TaskConfig::default(), Episodes::random(p).unwrap(), 0).unwrap();
        for seed in 0..50 {
            task.reset(Some(seed)).unwrap();
        }
    }
}

#[test]
fn tiny_knot_spacing_and_huge_widths_are_refused_not_aborted() {
    for p in [
        GeneratorParams {
            width_knot_spacing: 1e-9,
            ..GeneratorParams::default()
        },
        GeneratorParams {
            width_knot_spacing: 1e-300,
            ..GeneratorParams::default()
        },
        GeneratorParams {
            width_min: 1e200,
            width_max: 1e200,
            ..GeneratorParams::default()
        },
    ] {
        let e = p.generate().unwrap_err().to_string();
        assert!(e.contains("width_knot_spacing") || e.contains("width_min"), "{e}");
    }
}

#[test]
fn a_north_south_river_of_many_points_is_checked_quickly() {
    // 40 000 vertices a bank, flowing south: the crossing check sweeps along y, so this takes
    // well under a second instead of minutes.
    let n = 40_000;
    let left: Vec<Vec2> = (0..n)
        .map(|i| Vec2::new(20.0 + (i as f64 * 0.01).sin(), -(i as f64)))
        .collect();
    let right: Vec<Vec2> = (0..n)
        .map(|i| Vec2::new(-20.0 + (i as f64 * 0.01).sin(), -(i as f64)))
        .collect();
    // Looking downstream (south), the left bank is to the east.
    let river = River::from_banks(left, right).unwrap();
    assert!((river.length() - (n - 1) as f64).abs() < 5.0);
}
