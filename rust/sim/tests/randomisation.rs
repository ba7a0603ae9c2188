//! Domain randomisation of the vessel models: the parameters a scenario sets and the ranges the
//! random family draws them from, by name (`vessel::dynamics`).

use asv_sim::geom::Vec2;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::vessel::dynamics::{Dynamics, DynamicsRanges, PARAMETERS};
use asv_sim::vessel::{ControlInput, Model, ModelKind, Otter, VesselState};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn otter_family(ranges: DynamicsRanges) -> RandomParams {
    RandomParams {
        asv_model: ModelKind::Otter,
        asv_dynamics: ranges,
        ..RandomParams::default()
    }
}

type Pool = Vec<(Option<u64>, std::sync::Arc<asv_sim::river::River>)>;

fn draw(params: &RandomParams, pool: &Pool, seed: u64) -> Scenario {
    params.draw(pool, &mut Pcg64Mcg::seed_from_u64(seed)).unwrap().1
}

#[test]
fn each_episode_draws_the_named_parameters_within_their_ranges_and_nothing_else_moves() {
    let ranges = DynamicsRanges {
        mass: Some([40.0, 70.0]),
        thrust_scale: Some([0.8, 1.2]),
        ..DynamicsRanges::default()
    };
    let params = otter_family(ranges);
    params.validate("").unwrap();
    let plain = otter_family(DynamicsRanges::default());
    let pool = params.river_pool().unwrap();
    let mut masses = Vec::new();
    for seed in 0..50 {
        let with = draw(&params, &pool, seed);
        let d = with.asv.dynamics;
        let mass = d.mass.unwrap();
        assert!((40.0..=70.0).contains(&mass) && (0.8..=1.2).contains(&d.thrust_scale.unwrap()));
        assert_eq!(d.payload, None, "a parameter without a range keeps its default");
        masses.push(mass);
        // Drawn last: the same seed places the same river, obstacles and ships as without ranges.
        let without = draw(&plain, &pool, seed);
        assert_eq!(with.obstacles, without.obstacles);
        assert_eq!(with.targets, without.targets);
        assert_eq!(with.river, without.river);
        assert_eq!(without.asv.dynamics, Dynamics::default());
        // And the same seed, the same draw.
        assert_eq!(draw(&params, &pool, seed).asv.dynamics, d);
    }
    masses.sort_by(f64::total_cmp);
    assert!(
        masses[0] < 45.0 && masses[49] > 65.0,
        "spread over the range: {masses:?}"
    );
}

#[test]
fn a_parameter_sets_the_model_it_names() {
    // The top speed at full thrust is what the surge damping is made from.
    let d = Dynamics {
        top_speed: Some(2.0),
        ..Dynamics::default()
    };
    let Model::Otter(mut otter) = Model::build(ModelKind::Otter, &d) else {
        panic!("an Otter")
    };
    let full = otter.propellers.n_max;
    let mut s = VesselState::default();
    for _ in 0..2000 {
        s = otter.advance_revs(&s, [full, full], Vec2::ZERO, 0.1);
    }
    assert!((s.u - 2.0).abs() < 1e-6, "{}", s.u);
    // Unset, the default's parameters, shared.
    let Model::Otter(plain) = Model::build(ModelKind::Otter, &Dynamics::default()) else {
        panic!("an Otter")
    };
    assert!(std::sync::Arc::ptr_eq(&plain.params, &Otter::default().params));
    // A heavier Otter answers a yaw-rate demand the same in the end (the loop holds K = 1).
    let heavy = Dynamics {
        mass: Some(110.0),
        ..Dynamics::default()
    };
    let Model::Otter(mut otter) = Model::build(ModelKind::Otter, &heavy) else {
        panic!("an Otter")
    };
    let mut otter = {
        otter = otter.cruising(2.0);
        otter
    };
    // Surge mass: hull and payload, with the hull's 10 % added mass.
    assert!((otter.hull.m[(0, 0)] - (110.0 + 25.0 + 0.1 * 110.0)).abs() < 1e-9);
    let mut s = VesselState {
        u: 2.0,
        ..VesselState::default()
    };
    let input = ControlInput {
        delta: 5f64.to_radians(),
        surge: 2.0,
    };
    for _ in 0..300 {
        s = otter.advance(&s, &input, Vec2::ZERO, 0.1);
    }
    assert!((s.r - input.delta).abs() < 1e-3 * input.delta);
    // The Nomoto models take theirs.
    let d = Dynamics {
        gain: Some(2.0),
        time_constant: Some(3.0),
        ..Dynamics::default()
    };
    let Model::Nomoto(n) = Model::build(ModelKind::Nomoto, &d) else {
        panic!("a Nomoto model")
    };
    assert_eq!((n.gain, n.time_constant), (2.0, 3.0));
}

#[test]
fn a_parameter_of_another_model_or_out_of_its_bounds_is_refused_by_name() {
    let mass = Dynamics {
        mass: Some(60.0),
        ..Dynamics::default()
    };
    let e = mass
        .validate(ModelKind::Nomoto, "asv.dynamics.")
        .unwrap_err()
        .to_string();
    assert!(e.contains("asv.dynamics.mass") && e.contains("otter"), "{e}");
    let heavy = Dynamics {
        mass: Some(1e6),
        ..Dynamics::default()
    };
    let e = heavy
        .validate(ModelKind::Otter, "asv.dynamics.")
        .unwrap_err()
        .to_string();
    assert!(e.contains("asv.dynamics.mass"), "{e}");
    for (ranges, field) in [
        (
            DynamicsRanges {
                gain: Some([2.0, 1.0]),
                ..DynamicsRanges::default()
            },
            "asv_dynamics.gain",
        ),
        (
            DynamicsRanges {
                t3: Some([0.0, 1.0]),
                ..DynamicsRanges::default()
            },
            "asv_dynamics.t3",
        ),
        (
            DynamicsRanges {
                time_constant: Some([0.0, 1.0]),
                ..DynamicsRanges::default()
            },
            "asv_dynamics.time_constant[0]",
        ),
    ] {
        let params = RandomParams {
            asv_dynamics: ranges,
            ..RandomParams::default()
        };
        let e = params.validate("").unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    // Every parameter belongs to some model and has finite bounds.
    assert!(
        PARAMETERS
            .iter()
            .all(|p| !p.models.is_empty() && p.bounds[0] < p.bounds[1])
    );
}

#[test]
fn every_model_stays_finite_at_the_ends_of_its_parameters_ranges() {
    use asv_sim::vessel::Vessel;
    // Each parameter at either end of its bounds, one at a time and all at once, under a
    // weaving autopilot, at physics steps from 0.01 s to 1 s.
    for kind in [ModelKind::Nomoto, ModelKind::Nomoto2, ModelKind::Otter] {
        let mine: Vec<_> = PARAMETERS.iter().filter(|p| p.models.contains(&kind)).collect();
        let steps: &[f64] = &[0.01, 0.1, 0.5, 1.0];
        let mut settings: Vec<Vec<(&str, f64)>> = Vec::new();
        for end in 0..2 {
            for p in &mine {
                settings.push(vec![(p.name, p.bounds[end])]);
            }
            settings.push(mine.iter().map(|p| (p.name, p.bounds[end])).collect());
        }
        for set in &settings {
            let mut d = Dynamics::default();
            for (name, value) in set {
                let mut json = serde_json::to_value(d).unwrap();
                json[*name] = serde_json::json!(value);
                d = serde_json::from_value(json).unwrap();
            }
            d.validate(kind, "asv.dynamics.").unwrap();
            for &dt in steps {
                let mut v = Vessel::new(Model::build(kind, &d), Vec2::ZERO, 0.0, 2.5, 2.0).unwrap();
                for k in 0..(300.0 / dt) as usize {
                    if k % (1.0 / dt).round().max(1.0) as usize == 0 {
                        v.heading_command = (k as f64 * dt / 10.0).sin();
                    }
                    v.step(dt, Vec2::new(0.3, 0.1));
                }
                let s = v.state;
                assert!(
                    [s.x, s.y, s.psi, s.u, s.v, s.r]
                        .iter()
                        .all(|x| x.is_finite() && x.abs() < 1e4),
                    "{kind:?} {set:?} at dt = {dt}: {s:?}"
                );
            }
        }
    }
}
