//! A random-family setting that is accepted draws only episodes that build: every reset of every
//! seed succeeds, for as long as a run goes on. A setting that cannot give a valid episode is
//! refused when the family is made, naming its parameters.
//!
//! The settings below are all *valid* (inside every documented range), biased to the corners
//! where a placement can fit on paper and not in the water: narrow rivers, no starboard
//! clearance, obstacles as wide as the river, fixed rivers narrower or shorter than the family
//! assumes, many ships.

use asv_sim::river::GeneratorParams;
use asv_sim::scenario::{RandomParams, RiverSpec};
use asv_sim::task::{Episodes, Task, TaskConfig};
use proptest::prelude::*;

/// Straight parallel banks, `width` apart and `length` long, flowing east.
fn straight(width: f64, length: f64) -> RiverSpec {
    let bank = |y: f64| vec![[0.0, y], [length / 2.0, y], [length, y]];
    RiverSpec::Banks {
        left: bank(width / 2.0),
        right: bank(-width / 2.0),
    }
}

fn valid_params() -> BoxedStrategy<RandomParams> {
    let river = (
        any::<u64>(),
        0.0f64..60.0,
        prop_oneof![2 => Just(0.0), 1 => 0.0f64..300.0],
        prop_oneof![1 => 0.0f64..2600.0, 1 => 0.0f64..200.0],
        20.0f64..600.0,
        proptest::option::of((3.0f64..120.0, 0.0f64..2500.0, any::<bool>())),
    );
    let traffic = (
        (0usize..5, 0usize..5),
        (0usize..5, 0usize..5),
        (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.1f64..1.0),
        0.0f64..1.0,
        0.0f64..1.5,
    );
    let placement = (
        prop_oneof![3 => 0.5f64..8.0, 1 => 1e-3f64..1000.0],
        prop_oneof![3 => 0.0f64..10.0, 1 => 0.0f64..1000.0],
        prop_oneof![3 => Just(25.0), 1 => Just(0.0), 2 => 0.0f64..40.0],
        proptest::option::of((0.0f64..60.0, 0.0f64..40.0)),
        0.5f64..5.0,
        prop_oneof![2 => Just(100.0), 1 => 0.0f64..400.0],
    );
    (river, traffic, placement)
        .prop_map(|(river, traffic, placement)| {
            let (seed, width_extra, width_spread, length_extra, bend_radius, fixed) = river;
            let (statics, targets, weights, keeping, current) = traffic;
            let (radius, radius_spread, clearance, gap, speed, station) = placement;
            let width_min = (2.0 * clearance).max(4.1) + width_extra;
            RandomParams {
                river: GeneratorParams {
                    seed: seed % (1 << 40),
                    length: station + 400.0 + length_extra,
                    width_min,
                    width_max: width_min + width_spread,
                    max_curvature: 1.0 / bend_radius,
                    ..GeneratorParams::default()
                },
                river_pool: 3,
                fixed_river: fixed.map(|(w, extra, kerian)| {
                    if kerian {
                        RiverSpec::Kerian
                    } else {
                        straight(w, station + 10.0 + extra)
                    }
                }),
                static_obstacles: [statics.0.min(statics.1), statics.0.max(statics.1)],
                targets: [targets.0.min(targets.1), targets.0.max(targets.1)],
                encounter_weights: [weights.0, weights.1, weights.2, weights.3],
                rule_keeping: keeping,
                max_current: current,
                obstacle_radius: [radius, (radius + radius_spread).min(1000.0)],
                starboard_clearance: clearance,
                starboard_gap: gap.map(|(lo, spread)| [lo, lo + spread]),
                asv_speed: speed,
                asv_station: station,
                ..RandomParams::default()
            }
        })
        .boxed()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn an_accepted_setting_never_fails_a_reset(p in valid_params(), seed in any::<u64>()) {
        let episodes = match Episodes::random(p.clone()) {
            Ok(e) => e,
            Err(e) => {
                // Refused at construction, naming the parameters it cannot meet.
                let msg = e.to_string();
                prop_assert!(msg.contains('`'), "error names no field: {msg}");
                return Ok(());
            }
        };
        let mut task = Task::new(TaskConfig::default(), episodes, seed)
            .map_err(|e| TestCaseError::fail(format!("first reset of {p:?}: {e}")))?;
        // Sixty episodes a setting, each stepped a little: a run that goes on.
        for k in 0..60u64 {
            task.reset(Some(seed.wrapping_add(k)))
                .map_err(|e| TestCaseError::fail(format!("reset {k} of {p:?}: {e}")))?;
            for i in 0..5 {
                if task.done() {
                    break;
                }
                task.step(((i as f64) * 0.9).sin()).map_err(|e| TestCaseError::fail(e.to_string()))?;
            }
        }
    }
}

/// The reproducers, each of which once failed later resets.
#[test]
fn the_reported_settings_draw_only_episodes_that_build() {
    let narrow = RandomParams {
        starboard_clearance: 0.0,
        targets: [1, 1],
        river: GeneratorParams {
            width_min: 10.0,
            width_max: 10.0,
            ..RandomParams::default().river
        },
        ..RandomParams::default()
    };
    let wide_obstacles = RandomParams {
        obstacle_radius: [100.0, 1000.0],
        river: GeneratorParams {
            width_min: 200.0,
            width_max: 600.0,
            ..RandomParams::default().river
        },
        ..RandomParams::default()
    };
    for p in [narrow, wide_obstacles] {
        let mut task = Task::new(TaskConfig::default(), Episodes::random(p.clone()).unwrap(), 0).unwrap();
        for seed in 0..300 {
            if let Err(e) = task.reset(Some(seed)) {
                panic!("seed {seed} of {p:?}: {e}");
            }
        }
    }
}

/// A fixed river on which the ASV itself cannot start is refused when the family is made.
#[test]
fn a_fixed_river_the_asv_cannot_start_on_is_refused_at_construction() {
    for (river, needle) in [
        (straight(3.0, 2000.0), "asv_station"),
        (straight(60.0, 50.0), "asv_station"),
    ] {
        let p = RandomParams {
            fixed_river: Some(river),
            ..RandomParams::default()
        };
        let Err(e) = Episodes::random(p) else {
            panic!("accepted");
        };
        let e = e.to_string();
        assert!(e.contains(needle) && e.contains("fixed_river"), "{e}");
    }
}
