//! Vessel dynamics against closed forms.

use asv_sim::geom::Vec2;
use asv_sim::vessel::{Bearing, ControlInput, Model, Nomoto, Nomoto2, Otter, VesselModel, VesselState, rk4};

fn integrate<M: VesselModel>(
    m: &M,
    mut s: VesselState,
    input: ControlInput,
    current: Vec2,
    dt: f64,
    steps: usize,
) -> Vec<VesselState> {
    let mut out = vec![s];
    for _ in 0..steps {
        s = rk4(m, &s, &input, current, dt);
        out.push(s);
    }
    out
}

#[test]
fn nomoto_yaw_rate_step_response() {
    let m = Nomoto::default();
    let delta = 0.1;
    let states = integrate(
        &m,
        VesselState {
            u: 2.5,
            ..Default::default()
        },
        ControlInput { delta, surge: 2.5 },
        Vec2::ZERO,
        0.1,
        200,
    );
    for (k, s) in states.iter().enumerate() {
        let t = k as f64 * 0.1;
        let exact = m.gain * delta * (1.0 - (-t / m.time_constant).exp());
        assert!((s.r - exact).abs() < 1e-6, "t = {t}: {} vs {exact}", s.r);
        // Heading is the integral of the yaw rate.
        let psi = m.gain * delta * (t - m.time_constant * (1.0 - (-t / m.time_constant).exp()));
        assert!((s.psi - psi).abs() < 1e-6);
    }
}

#[test]
fn straight_line_at_constant_speed_in_still_water() {
    // The Otter's shafts turning as 2.5 m/s needs (held: `rk4` integrates the hull alone).
    for model in [
        Model::Nomoto(Nomoto::default()),
        Model::Otter(Otter::default().cruising(2.5)),
    ] {
        let psi = 0.7f64;
        let s0 = VesselState {
            x: 3.0,
            y: -4.0,
            psi,
            u: 2.5,
            ..Default::default()
        };
        let states = integrate(
            &model,
            s0,
            ControlInput { delta: 0.0, surge: 2.5 },
            Vec2::ZERO,
            0.1,
            1000,
        );
        let last = states.last().unwrap();
        let t = 100.0;
        assert!((last.x - (3.0 + 2.5 * t * psi.cos())).abs() < 1e-9, "{model:?}");
        assert!((last.y - (-4.0 + 2.5 * t * psi.sin())).abs() < 1e-9);
        assert_eq!(last.psi, psi);
    }
}

#[test]
fn drift_equals_current_with_zero_surge() {
    let current = Vec2::new(0.4, -0.3);
    for model in [
        Model::Nomoto(Nomoto::default()),
        Model::Nomoto2(Nomoto2::default()),
        Model::Otter(Otter::default()),
    ] {
        let s0 = VesselState {
            x: 10.0,
            y: 20.0,
            psi: 1.2,
            ..Default::default()
        };
        let states = integrate(&model, s0, ControlInput { delta: 0.0, surge: 0.0 }, current, 0.1, 500);
        let last = states.last().unwrap();
        assert!((last.x - (10.0 + 0.4 * 50.0)).abs() < 1e-9, "{model:?} {last:?}");
        assert!((last.y - (20.0 - 0.3 * 50.0)).abs() < 1e-9);
    }
}

#[test]
fn the_otter_saturates_its_propellers_and_loses_speed_in_a_hard_turn() {
    // Near its top speed (3.09 m/s flat out), a turn at the 10°/s limit asks for more thrust
    // than the outer propeller has: the yaw rate is held and the surge gives.
    let mut otter = Otter::default().cruising(3.0);
    let mut s = VesselState {
        u: 3.0,
        ..Default::default()
    };
    let input = ControlInput {
        delta: 10f64.to_radians(),
        surge: 3.0,
    };
    for _ in 0..600 {
        s = otter.advance(&s, &input, Vec2::ZERO, 0.1);
    }
    let full = otter.propellers.n_max;
    // The port shaft: the Munk moment of the slipping hull helps the turn, so the thrust
    // difference needed is small, and the surge asks for all of it.
    assert!(
        otter.revs.iter().any(|n| (n - full).abs() < 1e-6 * full),
        "a shaft at its limit: {:?}",
        otter.revs
    );
    assert!(s.u < 2.9, "speed lost in the turn: {}", s.u);
    assert!(
        (s.r - input.delta).abs() < 0.01 * input.delta,
        "the yaw rate held: {}",
        s.r.to_degrees()
    );
    // Turning to port, the hull slips to starboard.
    assert!(s.v < 0.0);
    // Straight on again, it recovers its speed.
    let straight = ControlInput { delta: 0.0, surge: 3.0 };
    for _ in 0..600 {
        s = otter.advance(&s, &straight, Vec2::ZERO, 0.1);
    }
    assert!((s.u - 3.0).abs() < 1e-3, "{}", s.u);
}

#[test]
fn yaw_rate_stays_within_the_limit_under_the_autopilot() {
    use asv_sim::vessel::Vessel;
    // The autopilot's demand is held to 10°/s; the first-order Nomoto model follows it without
    // overshoot, the second-order one (the Otter's underdamped yaw) and the Otter, whose shafts
    // lag and whose sway pulls at its yaw, by up to 10 % more.
    for (model, over) in [
        (Model::Nomoto(Nomoto::default()), 1e-12),
        (Model::Nomoto2(Nomoto2::default()), 0.1),
        (Model::Otter(Otter::default()), 0.1),
    ] {
        let mut v = Vessel::new(model.clone(), Vec2::ZERO, 0.0, 2.5, 2.0).unwrap();
        v.heading_command = 3.0;
        let mut peak = 0.0f64;
        for _ in 0..300 {
            v.step(0.1, Vec2::ZERO);
            peak = peak.max(v.state.r.abs());
        }
        assert!(
            peak <= 10f64.to_radians() * (1.0 + over),
            "{model:?}: {}",
            peak.to_degrees()
        );
        assert!(
            (v.state.psi - 3.0).abs() < 1e-3,
            "{model:?} settles on the command: {}",
            v.state.psi
        );
    }
}

#[test]
fn a_long_physics_step_integrates_the_same_closed_loop_as_short_ones() {
    use asv_sim::vessel::Vessel;
    // The autopilot samples at each multiple of its 0.1 s period inside a step, so the steps'
    // length does not change the loop: a multiple of the period gives the period's states bit
    // for bit (0.3 s too, whose rest after two periods rounds to just under one), and for the
    // closed-form models a step that splits a period (0.25 s, 0.04 s) the same to within the
    // position rule's error. (The Otter's own shaft controller acts once a segment, so a split
    // period changes its loop.)
    let current = Vec2::new(0.3, -0.1);
    for model in [
        Model::Nomoto(Nomoto::default()),
        Model::Nomoto2(Nomoto2::default()),
        Model::Otter(Otter::default()),
    ] {
        let run = |dt: f64| {
            let mut v = Vessel::new(model.clone(), Vec2::ZERO, 0.0, 2.5, 2.0).unwrap();
            let mut states = Vec::new();
            // A new command, and a state kept, every 3 s: a whole number of every step here.
            let every = (3.0 / dt).round() as usize;
            for k in 0..(60.0 / dt).round() as usize {
                if k % every == 0 {
                    v.heading_command = (k as f64 * dt / 7.0).sin() * 1.5;
                }
                v.step(dt, current);
                if (k + 1) % every == 0 {
                    states.push(v.state);
                }
            }
            states
        };
        let base = run(0.1);
        assert_eq!(base.len(), 20);
        for dt in [0.2, 0.3, 0.5, 1.0] {
            assert_eq!(run(dt), base, "{model:?} at dt = {dt}");
        }
        if matches!(model, Model::Otter(_)) {
            continue;
        }
        for dt in [0.25, 0.04] {
            for (a, b) in run(dt).iter().zip(&base) {
                let gap = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                assert!(
                    gap < 1e-6 && (a.psi - b.psi).abs() < 1e-6,
                    "{model:?} at dt = {dt}: {a:?} against {b:?}"
                );
            }
        }
    }
}

/// `Nomoto::advance` from a state with a yaw rate, under a constant demand, `steps` times.
fn advance_nomoto(m: &Nomoto, s0: VesselState, delta: f64, current: Vec2, dt: f64, steps: usize) -> VesselState {
    let (mut s, mut b) = (s0, Bearing::of(s0.psi));
    for _ in 0..steps {
        (s, b) = m.advance(&s, b, delta, current, dt, m.decay(dt));
        assert_eq!(b.psi().to_bits(), s.psi.to_bits(), "the bearing is the state's heading");
    }
    s
}

#[test]
fn nomoto_closed_form_yaw_is_exact_and_its_position_converges() {
    let m = Nomoto::default();
    let (delta, r0, dt) = (-0.15, 0.12, 0.1);
    let s0 = VesselState {
        x: 5.0,
        y: -2.0,
        psi: 0.4,
        u: 2.5,
        r: r0,
        ..Default::default()
    };
    let current = Vec2::new(0.3, -0.2);
    let s = advance_nomoto(&m, s0, delta, current, dt, 300);
    // The yaw: the model's own solution, to rounding.
    let (a, t) = (m.gain * delta, 30.0);
    let e = (-t / m.time_constant).exp();
    assert!((s.r - (a + (r0 - a) * e)).abs() < 1e-15, "r {}", s.r);
    let psi = 0.4 + a * t + (r0 - a) * m.time_constant * (1.0 - e);
    assert!((s.psi - psi).abs() < 1e-12, "psi {} vs {psi}", s.psi);
    // The position: RK4 at a hundredth of the step as the reference; the closed-form step is
    // closer to it than RK4 at the same step is.
    let input = ControlInput { delta, surge: 2.5 };
    let fine = *integrate(&m, s0, input, current, dt / 100.0, 30_000).last().unwrap();
    let rk4_coarse = *integrate(&m, s0, input, current, dt, 300).last().unwrap();
    let err = (s.position() - fine.position()).length();
    let err_rk4 = (rk4_coarse.position() - fine.position()).length();
    assert!(
        err < 1e-7 && err <= err_rk4,
        "closed form off by {err} m, RK4 by {err_rk4} m"
    );
}

#[test]
fn the_second_order_model_s_position_converges_from_the_segments_ends() {
    // Nomoto2's heading is exact whatever the segment; its position, taken from each segment's
    // two ends, must agree at 0.1 s with a hundred times finer segments to the rule's error
    // (about 2·10⁻⁸ m a segment in a swing), far below a rule without the end correction (about
    // dt³ u r² / 12, 5·10⁻⁶ m a segment here).
    let run = |dt: f64, steps: usize| {
        let mut m = Nomoto2 {
            x: [0.1, -0.05],
            ..Default::default()
        };
        let mut s = VesselState {
            x: 5.0,
            y: -2.0,
            psi: 0.4,
            u: 2.5,
            r: m.gain * (m.x[0] + m.t3 * m.x[1]),
            ..Default::default()
        };
        let mut b = Bearing::of(s.psi);
        let current = Vec2::new(0.3, -0.2);
        let per = (3.0 / dt).round() as usize;
        for k in 0..steps {
            // A demand that swings sign every 3 s, so the yaw rate crosses its range.
            let delta = if (k / per).is_multiple_of(2) { -0.15 } else { 0.15 };
            (s, b) = m.advance(&s, b, delta, current, dt);
        }
        s
    };
    let (coarse, fine) = (run(0.1, 300), run(0.001, 30_000));
    assert!(
        (coarse.psi - fine.psi).abs() < 1e-9,
        "heading {} vs {}",
        coarse.psi,
        fine.psi
    );
    let err = (coarse.position() - fine.position()).length();
    assert!(err < 1e-6, "position off by {err} m over 300 segments");
}

#[test]
fn a_bearing_turned_in_small_steps_keeps_to_its_heading() {
    // Turns like a vessel's at 10°/s in 0.1 s steps and larger ones, both ways, over many refreshes.
    for by in [1e-3, -0.0174, 0.05, -1.0 / 16.0, 0.2, -3.0] {
        let mut b = Bearing::of(1.0);
        for _ in 0..1000 {
            b = b.turned(by);
            let (sin, cos) = b.psi().sin_cos();
            // Each turn's sum `psi + by` is rounded, by half a unit in the last place of `psi`,
            // and the rotation is not: over the 16 turns between refreshes they part by that much.
            let tol = 16.0 * b.psi().abs().max(1.0) * f64::EPSILON;
            assert!(
                (b.cos() - cos).abs() < tol && (b.sin() - sin).abs() < tol,
                "{by}: {b:?}"
            );
        }
    }
    let b = Bearing::of(0.3);
    assert_eq!(b.at(0.3), b);
    assert_eq!(b.at(0.7), Bearing::of(0.7), "a stale bearing is computed afresh");
}

#[test]
fn the_otter_allocation_gives_what_is_asked_within_the_limits_and_the_moment_first() {
    let p = Otter::default().propellers;
    let (most, least) = (p.thrust(p.n_max), p.thrust(p.n_min));
    for i in -40..=40 {
        for j in -40..=40 {
            let (x, n) = (i as f64 * 8.0, j as f64 * 3.0);
            let revs = p.allocate(x, n);
            assert!(
                revs.iter().all(|r| (p.n_min..=p.n_max).contains(r)),
                "({x}, {n}): {revs:?}"
            );
            let (gx, gn) = p.force(revs);
            // What both shafts can give, ahead and astern: exactly that.
            let (tp, ts) = (0.5 * (x - n / p.arm), 0.5 * (x + n / p.arm));
            if (least..=most).contains(&tp) && (least..=most).contains(&ts) {
                assert!(
                    (gx - x).abs() < 1e-9 && (gn - n).abs() < 1e-9,
                    "({x}, {n}) gave ({gx}, {gn})"
                );
            } else if n.abs() / p.arm <= most - least {
                assert!((gn - n).abs() < 1e-9, "the moment kept: ({x}, {n}) gave ({gx}, {gn})");
            } else {
                assert!(
                    (gn.abs() - p.arm * (most - least)).abs() < 1e-9 && gn * n > 0.0,
                    "({x}, {n}): {gn}"
                );
            }
        }
    }
    // Past any limit, and not a number: still within the limits, no panic.
    for (x, n) in [(1e9, 1e9), (-1e9, 93.0), (0.0, 100.0), (f64::NAN, 1.0), (1.0, f64::NAN)] {
        let revs = p.allocate(x, n);
        assert!(
            revs.iter().all(|r| (p.n_min..=p.n_max).contains(r)),
            "({x}, {n}): {revs:?}"
        );
    }
}

#[test]
fn the_otter_holds_its_yaw_rate_at_low_speed_with_a_shaft_astern() {
    // At rest a turn needs one shaft astern: the allocation inverts its astern curve.
    for speed in [0.0, 0.3, 0.5] {
        let mut otter = Otter::default().cruising(speed);
        let mut s = VesselState {
            u: speed,
            ..Default::default()
        };
        let input = ControlInput {
            delta: 10f64.to_radians(),
            surge: speed,
        };
        for _ in 0..600 {
            s = otter.advance(&s, &input, Vec2::ZERO, 0.1);
        }
        assert!(
            (s.r - input.delta).abs() < 0.02 * input.delta,
            "{speed} m/s: {}°/s",
            s.r.to_degrees()
        );
    }
}
