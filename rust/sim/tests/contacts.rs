//! A vessel stopped by a contact lies where the contact began, whatever the physics step: a
//! ship that hits an obstacle touches it, one that runs aground touches the bank, one that
//! moors lies at its mooring radius (docs/design.md §8).

use asv_sim::planners::Method;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{Episodes, Task, TaskConfig};
use asv_sim::traffic::LANDING_RADIUS;
use asv_sim::world::{EndReason, EventKind, Thing, World};

#[test]
fn a_ship_that_hits_an_obstacle_stops_touching_it_at_any_physics_step() {
    let (mut stops, mut gaps) = (Vec::new(), Vec::new());
    for dt in [0.01, 0.1, 0.5, 1.0] {
        let mut s = Scenario::builtin("paper-overtaking").unwrap();
        s.sim.dt = dt;
        let mut w = s.build().unwrap();
        w.run(Method::ColregApf).unwrap();
        let Some(EndReason::TargetCollision { target, obstacle }) = w.end() else {
            panic!("dt = {dt}: {:?}", w.end());
        };
        let t = &w.targets()[target].vessel;
        let o = &w.obstacles()[obstacle];
        let gap = (t.state.position() - o.position).length() - (t.radius + o.radius);
        // Hulls that had overlapped by the step's travel (2.5 m/s × dt) touch.
        assert!(gap.abs() < 1e-9, "dt = {dt}: gap {gap} m");
        stops.push(t.state.position());
        let (_, r) = w
            .encounters()
            .into_iter()
            .find(|(th, _)| *th == Thing::Target(target))
            .unwrap();
        gaps.push(r.min_distance);
    }
    for p in &stops[1..] {
        assert!((*p - stops[0]).length() < 0.05, "{stops:?}");
    }
    // The ASV's closest approach to it, swept to where it stopped.
    assert!(gaps.iter().all(|g| (g - gaps[0]).abs() < 0.05), "{gaps:?}");
}

/// The distance from `p` to the nearer bank of `w`'s river, m.
fn bank_clearance(w: &World, p: asv_sim::geom::Vec2) -> f64 {
    let probe = w.river().probe_global(p);
    (probe.left - p).length().min((probe.right - p).length())
}

#[test]
fn ships_that_run_aground_or_moor_stop_where_the_contact_began() {
    // Coarse physics steps, zero actions (the ASV grounds at the first bend) or the expert's,
    // and busy traffic with ferries: every grounding and mooring found at a step's end is put
    // back to where it began, within the bisection's micrometre. (The random family's ships seldom
    // ground; the next test runs one aground.)
    let params = RandomParams {
        physics_dt: 0.5,
        targets: [3, 4],
        max_current: 1.5,
        ..RandomParams::default()
    };
    let mut task = Task::new(TaskConfig::default(), Episodes::random(params).unwrap(), 5).unwrap();
    let (mut grounded, mut moored) = (0, 0);
    for episode in 0..120 {
        task.reset(Some(episode)).unwrap();
        while !task.done() {
            let action = if episode % 2 == 0 {
                0.0
            } else {
                task.expert_action(Method::ColregApf)
            };
            task.step(action).unwrap();
        }
        let w = task.world();
        for e in w.events() {
            let aground = match e.kind {
                EventKind::AsvGrounding => Some(w.asv()),
                EventKind::TargetGrounding(i) => Some(&w.targets()[i].vessel),
                _ => None,
            };
            if let Some(v) = aground {
                let c = bank_clearance(w, v.state.position());
                assert!(
                    (c - v.radius).abs() < 1e-4,
                    "episode {episode}: {:?}, {c} m from the bank",
                    e.kind
                );
                grounded += 1;
            }
            if let EventKind::TargetMoored(i) = e.kind {
                let t = &w.targets()[i];
                let d = (t.landing.unwrap() - t.vessel.state.position()).length();
                assert!(
                    (d - LANDING_RADIUS).abs() < 1e-9,
                    "episode {episode}: target {i} {d} m from its landing"
                );
                moored += 1;
            }
        }
    }
    assert!(
        grounded >= 20 && moored >= 20,
        "{grounded} groundings, {moored} moorings"
    );
}

#[test]
fn a_ship_heading_into_the_bank_runs_aground_in_the_same_place_at_any_physics_step() {
    let mut stops = Vec::new();
    for dt in [0.01, 0.1, 0.5, 1.0] {
        let mut s = Scenario::builtin("paper-head-on").unwrap();
        s.sim.dt = dt;
        s.sim.end_on_target_collision = false;
        // It starts 6 m off the left bank, heading for it at 70° from the channel: it cannot
        // turn back to its lane in time.
        let f = s.clone().build().unwrap().target_seen(0, true).frame.unwrap();
        (s.targets[0].position, s.targets[0].station) = (None, Some(f.s));
        s.targets[0].offset = f.half_left - 6.0;
        s.targets[0].heading_deg = Some(f.tangent_heading.to_degrees() + 70.0);
        let mut w = s.build().unwrap();
        for _ in 0..120 {
            if w.step(w.asv().state.psi).unwrap().is_some() {
                break;
            }
        }
        assert!(
            w.events()
                .iter()
                .any(|e| matches!(e.kind, EventKind::TargetGrounding(0))),
            "dt = {dt}: {:?}",
            w.events()
        );
        let v = &w.targets()[0].vessel;
        let c = bank_clearance(&w, v.state.position());
        assert!((c - v.radius).abs() < 1e-4, "dt = {dt}: {c} m from the bank");
        stops.push(v.state.position());
    }
    for p in &stops[1..] {
        assert!((*p - stops[0]).length() < 0.05, "{stops:?}");
    }
}
