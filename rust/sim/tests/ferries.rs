//! Ferries as agents: a ferry steered from outside reads its way along its route (start to
//! landing), lands, and is judged against its crossing; holding it as the stand-on vessel is
//! lawful, turning away is not, and every planner takes it across.

use asv_sim::colreg::{Encounter, Fault};
use asv_sim::geom::wrap_angle;
use asv_sim::planners::Method;
use asv_sim::scenario::Scenario;
use asv_sim::task::{AgentStep, EpisodeMetrics, Episodes, MultiTask, TaskConfig};
use asv_sim::traffic::AGENT_LANDING_RADIUS;
use asv_sim::world::{EndReason, Thing};

/// A ferry agent at `station` from `from` m off the centreline to `to`, with the ASV at station
/// 100 m of a straight river 120–150 m wide.
fn ferry(station: f64, from: f64, to: f64, speed: f64) -> MultiTask {
    scenario_task(
        serde_json::json!([{"station": station, "offset": from, "landing_offset": to, "speed": speed,
                            "conduct": "agent"}]),
        serde_json::json!({"sim": {"max_time": 600.0}}),
    )
}

/// A task on the straight river 120–150 m wide with the ASV at station 100 m, `targets`, and the
/// scenario's other fields from `rest`.
fn scenario_task(targets: serde_json::Value, rest: serde_json::Value) -> MultiTask {
    let mut spec = serde_json::json!({
        "river": {"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 120.0,
                  "width_max": 150.0, "max_curvature": 0.0002},
        "asv": {"station": 100.0},
        "targets": targets,
    });
    spec.as_object_mut().unwrap().extend(rest.as_object().unwrap().clone());
    let s: Scenario = serde_json::from_value(spec).unwrap();
    MultiTask::new(TaskConfig::default(), Episodes::fixed(s).unwrap(), 0).unwrap()
}

/// Steps the episode to its end, the ASV by `asv` and the ferry by `ferry` (given the task, the
/// action), and returns both agents' metrics.
fn run(
    task: &mut MultiTask,
    asv: Method,
    mut ferry: impl FnMut(&mut MultiTask) -> f64,
) -> (EpisodeMetrics, EpisodeMetrics) {
    let mut out: Vec<AgentStep> = Vec::new();
    while !task.done() {
        let a0 = task.expert_action(0, asv).unwrap();
        let a1 = ferry(task);
        task.step(&[a0, a1], &mut out).unwrap();
    }
    (task.metrics(0).unwrap(), task.metrics(1).unwrap())
}

/// The action that turns the ferry towards heading `aim` (rad).
fn steer_for(task: &MultiTask, aim: f64) -> f64 {
    let psi = task.world().vessel(1).state.psi;
    (wrap_angle(aim - psi) / TaskConfig::default().max_turn_deg.to_radians()).clamp(-1.0, 1.0)
}

#[test]
fn a_ferry_reads_its_way_along_its_route_and_lands() {
    // Far from the ASV: nothing to meet. From the right bank (offset −50 m) to the left (+50 m).
    let mut task = ferry(900.0, -50.0, 50.0, 1.5);
    let names = task.observation_names();
    let at = |n: &str| names.iter().position(|x| x == n).unwrap();
    let mut obs = vec![0.0f32; task.observation_size()];
    task.observe(1, &mut obs).unwrap();
    // Heading for its landing, on its route, nothing covered; the bank ahead is its landing's,
    // further than the bank astern it has just left.
    assert!(obs[at("heading_error_sin")].abs() < 1e-6, "{obs:?}");
    assert!((obs[at("heading_error_cos")] - 1.0).abs() < 1e-6);
    assert!(obs[at("offset")].abs() < 1e-6);
    assert!(obs[at("progress")].abs() < 1e-6);
    assert!(obs[at("bank_left")] > 3.0 * obs[at("bank_right")], "{obs:?}");
    for method in [Method::Balance, Method::ColregApf, Method::Vo, Method::Sbmpc] {
        // 1.4 m/s: its landing radius falls between two physics steps' ends.
        let mut task = ferry(900.0, -50.0, 50.0, 1.4);
        let mut progress = Vec::new();
        let (_, m) = run(&mut task, Method::ColregApf, |t| {
            t.observe(1, &mut obs).unwrap();
            progress.push(obs[at("progress")]);
            t.expert_action(1, method).unwrap()
        });
        assert_eq!(m.end_reason, Some(EndReason::Landed), "{method:?}: {m:?}");
        assert!(m.is_success && m.progress > 0.85, "{method:?}: {m:?}");
        // A crossing has no side of the channel to keep: no Rule 9 score.
        assert_eq!(m.rule_9, None);
        // Progress climbs to the landing; the episode's return is mostly the progress term's.
        assert!(
            progress.windows(2).all(|w| w[1] >= w[0] - 1e-3),
            "{method:?}: {progress:?}"
        );
        assert!(m.episode_return > 0.5 * 100.0 / 1.5, "{method:?}: {m:?}");
        let w = task.world();
        let landing = w.targets()[0].landing.unwrap();
        // It lies where it reached the landing radius, not where the physics step ended.
        let d = (w.vessel(1).state.position() - landing).length();
        assert!(
            (d - AGENT_LANDING_RADIUS).abs() < 1e-9,
            "{method:?}: {d} m from its landing"
        );
        // Landed, it lies moored: a hull, no longer under way, not gone.
        assert!(!w.under_way(1) && !w.gone(1));
    }
}

#[test]
fn a_ferry_that_misses_its_landing_fails() {
    // Steering upstream along the channel, away from its landing: it leaves the reach at its
    // upstream end, or grounds; it never lands.
    let mut task = ferry(200.0, -50.0, 50.0, 2.5);
    let (_, m) = run(&mut task, Method::ColregApf, |t| {
        let aim = t.world().probe_of(1).frame.tangent_heading + std::f64::consts::PI;
        steer_for(t, aim)
    });
    assert!(
        matches!(m.end_reason, Some(EndReason::LeftUpstream | EndReason::Grounding)),
        "{m:?}"
    );
    assert!(!m.is_success);
}

/// The ferry's and the ASV's verdicts on their crossing, the ferry crossing ahead of the ASV
/// from its starboard side (so the ASV gives way, the ferry stands on) and steered by
/// `ferry_action`.
fn stand_on_crossing(ferry_action: impl FnMut(&mut MultiTask) -> f64) -> (EpisodeMetrics, EpisodeMetrics) {
    // From the right bank, heading for the left: from the starboard side of the ASV bound
    // downstream, on a collision course; the ASV gives way by SB-MPC.
    let mut task = ferry(220.0, -50.0, 50.0, 1.0);
    run(&mut task, Method::Sbmpc, ferry_action)
}

#[test]
fn a_ferry_holding_its_crossing_stands_on_lawfully() {
    let (asv, ferry) = stand_on_crossing(|t| t.expert_action(1, Method::Balance).unwrap());
    let (ea, ef) = (&asv.encounters[0], &ferry.encounters[0]);
    assert_eq!((ea.thing, ef.thing), (Thing::Target(0), Thing::Asv));
    // One crossing, from both sides: the ASV gives way, the ferry stands on.
    assert_eq!(ea.encounter, Encounter::Crossing, "{ea:?}");
    assert_eq!(ef.encounter, Encounter::Crossing, "{ef:?}");
    assert!(ea.decided_at.is_some() && ef.decided_at.is_some());
    assert!(ea.give_way && !ef.give_way, "{ea:?} {ef:?}");
    assert!(ea.risk && ef.risk, "{ea:?} {ef:?}");
    assert!(ea.min_distance > 0.0, "{ea:?}");
    // Holding its course across the channel is keeping its course (Rules 15 and 17(a)(i)),
    // though its offset from the centreline changed by tens of metres meanwhile.
    assert!(ef.stand_on.unwrap().departure_before < 1.0, "{ef:?}");
    assert_eq!(ef.verdicts.rule_15, Some(true), "{ef:?}");
    assert_eq!(ferry.end_reason, Some(EndReason::Landed));
}

#[test]
fn a_ferry_that_turns_into_the_give_way_ships_way_breaks_rule_15() {
    // Once the crossing is decided, the ferry turns 60° to starboard, downstream along the
    // ASV's way: a departure from the course it stands on that closes the predicted CPA.
    let (_, ferry) = stand_on_crossing(|t| {
        let decided = t.world().records_of(1).iter().any(|r| r.decided_at.is_some());
        if decided {
            let route = t.world().route(1).unwrap();
            steer_for(t, route.heading() - 60f64.to_radians())
        } else {
            t.expert_action(1, Method::Balance).unwrap()
        }
    });
    let ef = &ferry.encounters[0];
    assert_eq!(ef.encounter, Encounter::Crossing);
    assert!(ef.stand_on.unwrap().closed, "{ef:?}");
    assert_eq!(ef.verdicts.rule_15, Some(false), "{ef:?}");
}

#[test]
fn a_ferry_and_a_ship_that_both_hold_their_tracks_collide_with_the_give_way_ship_at_fault() {
    // The ASV holds its lane through the ferry's crossing from its starboard side: it gives way
    // and did not; the ferry, standing on, did not act in extremis either (Rule 17(b)): the
    // ASV's fault, shared by the ferry.
    let mut task = ferry(220.0, -50.0, 50.0, 1.0);
    let (asv, ferry) = run(&mut task, Method::Balance, |t| {
        t.expert_action(1, Method::Balance).unwrap()
    });
    assert_eq!(asv.end_reason, Some(EndReason::Collision(Thing::Target(0))), "{asv:?}");
    assert_eq!(ferry.end_reason, Some(EndReason::Collision(Thing::Asv)), "{ferry:?}");
    let (ea, ef) = (&asv.encounters[0], &ferry.encounters[0]);
    assert_eq!(ea.verdicts.fault, Some(Fault::Own), "{ea:?}");
    assert_eq!(ef.verdicts.fault, Some(Fault::Shared), "{ef:?}");
    assert!(ef.stand_on.unwrap().extremis_at.is_some() && !ef.stand_on.unwrap().aided);
    assert_eq!((ea.verdicts.rule_15, ef.verdicts.rule_15), (Some(false), Some(false)));
}

/// [`scenario_task`] with a current of `current` m/s mid-channel and 900 s to run.
fn task_with(targets: serde_json::Value, current: f64) -> MultiTask {
    scenario_task(
        targets,
        serde_json::json!({"current": {"max_speed": current}, "sim": {"max_time": 900.0}}),
    )
}

#[test]
fn two_ferries_crossing_opposite_ways_meet_head_on_from_both_sides() {
    // Reciprocal crossings a few metres apart in station, both held: head-on from both sides
    // (Rule 14 binds both), whichever is upstream; never a crossing in which both or neither
    // give way.
    for (a, b) in [(900.0, 902.0), (902.0, 900.0), (900.0, 906.0)] {
        let mut task = task_with(
            serde_json::json!([
                {"station": a, "offset": -50.0, "landing_offset": 50.0, "speed": 1.5, "conduct": "agent"},
                {"station": b, "offset": 50.0, "landing_offset": -50.0, "speed": 1.5, "conduct": "agent"},
            ]),
            0.0,
        );
        let mut out = Vec::new();
        while !task.done() {
            let actions: Vec<f64> = (0..3)
                .map(|k| task.expert_action(k, Method::Balance).unwrap())
                .collect();
            task.step(&actions, &mut out).unwrap();
        }
        let (m1, m2) = (task.metrics(1).unwrap(), task.metrics(2).unwrap());
        let of = |m: &EpisodeMetrics, k: usize| *m.encounters.iter().find(|e| e.thing.vessel() == Some(k)).unwrap();
        let (e1, e2) = (of(&m1, 2), of(&m2, 1));
        assert_eq!(
            (e1.encounter, e2.encounter),
            (Encounter::HeadOn, Encounter::HeadOn),
            "{a} {b}: {e1:?} {e2:?}"
        );
        if e1.min_distance <= 0.0 {
            assert_eq!(
                (e1.verdicts.fault, e2.verdicts.fault),
                (Some(Fault::Own), Some(Fault::Own))
            );
        }
        // The risk of collision is judged alike from both sides, and with it Rule 14.
        assert!(e1.risk && e2.risk, "{a} {b}: {e1:?} {e2:?}");
        assert!(e1.verdicts.rule_14.is_some() && e2.verdicts.rule_14.is_some());
    }
}

#[test]
fn a_ferry_stemming_a_current_is_judged_alike_from_both_sides() {
    // In a current a ferry heads up the channel to hold its crossing, more or less across it:
    // both sides find the same type (crossing, or the mirror types of two ships along the
    // channel), and in a crossing exactly one of the two gives way.
    let (mut checked, mut crossings) = (0, 0);
    for (current, station, speed, from) in crossings_in_current() {
        let mut task = task_with(
            serde_json::json!([{"station": station, "offset": -50.0 * from, "landing_offset": 50.0 * from,
                                "speed": speed, "conduct": "agent"}]),
            current,
        );
        let (ma, mf) = run(&mut task, Method::ColregApf, |t| {
            t.expert_action(1, Method::ColregApf).unwrap()
        });
        let (ea, ef) = (&ma.encounters[0], &mf.encounters[0]);
        if ea.decided_at.is_none() || ef.decided_at.is_none() {
            continue;
        }
        checked += 1;
        let at = format!("{current} {station} {speed} {from}: {ea:?} {ef:?}");
        let mirror = match ea.encounter {
            Encounter::Overtaking => Encounter::Overtaken,
            Encounter::Overtaken => Encounter::Overtaking,
            e => e,
        };
        assert_eq!(ef.encounter, mirror, "{at}");
        if ea.encounter == Encounter::Crossing {
            crossings += 1;
            assert_ne!(ea.give_way, ef.give_way, "{at}");
        }
    }
    eprintln!("{checked} decided on both sides, {crossings} crossings");
    assert!(checked >= 8 && crossings >= 4, "{checked} {crossings}");
}

/// Currents, ferry stations, speeds and banks of departure (1 the right bank, −1 the left).
fn crossings_in_current() -> Vec<(f64, f64, f64, f64)> {
    let mut v = Vec::new();
    for current in [0.8, 1.2] {
        for station in [350.0, 450.0, 550.0] {
            for speed in [1.0, 1.5] {
                for from in [1.0, -1.0] {
                    v.push((current, station, speed, from));
                }
            }
        }
    }
    v
}

#[test]
fn planners_take_ferries_across_without_grounding() {
    // The multi suite's six-ferries family, every vessel steered by one planner.
    use asv_sim::scenario::RandomParams;
    for current in [0.0, 0.5, 1.0] {
        for method in [Method::ColregApf, Method::Vo, Method::Sbmpc] {
            let params = RandomParams {
                agents: 1.0,
                targets: [6, 6],
                encounter_weights: [1.0, 1.0, 1.0, 1.0],
                max_current: current,
                ..RandomParams::default()
            };
            let mut task = MultiTask::new(TaskConfig::default(), Episodes::random(params).unwrap(), 7).unwrap();
            let (mut ferries, mut aground, mut landed) = (0, 0, 0);
            let mut out = Vec::new();
            for episode in 0..30u64 {
                task.reset(Some(episode)).unwrap();
                while !task.done() {
                    let n = task.agents().len();
                    let actions: Vec<f64> = (0..n).map(|a| task.expert_action(a, method).unwrap()).collect();
                    task.step(&actions, &mut out).unwrap();
                }
                for (a, &k) in task.agents().to_vec().iter().enumerate() {
                    if task.world().route(k).is_some() {
                        ferries += 1;
                        let end = task.end_reason(a);
                        aground += usize::from(end == Some(EndReason::Grounding));
                        landed += usize::from(end == Some(EndReason::Landed));
                    }
                }
            }
            // A planner sees the bank its ferry left astern: at most one ferry in eight aground,
            // even in a current of 1 m/s, and at least half landed.
            let at = format!("{current} m/s, {method:?}: {ferries} ferries, {aground} aground, {landed} landed");
            eprintln!("{at}");
            assert!(ferries >= 30 && aground * 8 <= ferries && landed * 2 >= ferries, "{at}");
        }
    }
}

#[test]
fn a_ferry_meets_a_scripted_ship_on_a_lane_in_a_crossing() {
    // Only the ferry judges (a scripted ship keeps no records): its heading across decides,
    // whichever way the ship is bound.
    for (station, direction) in [(930.0, "upstream"), (700.0, "downstream")] {
        let mut task = task_with(
            serde_json::json!([
                {"station": 800.0, "offset": -50.0, "landing_offset": 50.0, "speed": 1.0, "conduct": "agent"},
                {"station": station, "direction": direction, "speed": 2.0},
            ]),
            0.0,
        );
        let (_, ferry) = run(&mut task, Method::Balance, |t| {
            t.expert_action(1, Method::Balance).unwrap()
        });
        let e = ferry.encounters.iter().find(|e| e.thing == Thing::Target(1)).unwrap();
        assert!(e.decided_at.is_some(), "{direction}: {e:?}");
        assert_eq!(e.encounter, Encounter::Crossing, "{direction}: {e:?}");
    }
}

#[test]
fn two_agents_level_along_the_channel_are_one_overtaking_and_one_overtaken() {
    // Side by side at the same station, bound the same way: which is ahead is told across the
    // channel, so the two sides find mirror types, never both overtaken.
    for (offset, speed) in [(10.0, 3.0), (15.0, 1.5), (20.0, 3.0)] {
        let s: Scenario = serde_json::from_value(serde_json::json!({
            "river": {"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 120.0,
                      "width_max": 150.0, "max_curvature": 0.0002},
            "asv": {"station": 300.0},
            "targets": [{"station": 300.0, "offset": offset, "speed": speed, "conduct": "agent"}],
            "sim": {"max_time": 600.0},
        }))
        .unwrap();
        let mut task = MultiTask::new(TaskConfig::default(), Episodes::fixed(s).unwrap(), 0).unwrap();
        let (asv, ship) = run(&mut task, Method::Balance, |t| {
            t.expert_action(1, Method::Balance).unwrap()
        });
        let (ea, es) = (asv.encounters[0], ship.encounters[0]);
        if ea.decided_at.is_some() && es.decided_at.is_some() {
            let pair = (ea.encounter, es.encounter);
            assert!(
                pair == (Encounter::Overtaking, Encounter::Overtaken)
                    || pair == (Encounter::Overtaken, Encounter::Overtaking),
                "{offset} {speed}: {pair:?}"
            );
        }
    }
}
