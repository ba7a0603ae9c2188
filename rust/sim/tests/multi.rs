//! Several agents on one river: one agent is the single-agent task step for step; every
//! encounter between two agents is judged from both sides, and the two sides never both blame
//! the other for a collision; an agent's ending stops it without ending the others' parts.

use asv_sim::colreg::{Encounter, Fault};
use asv_sim::geom::wrap_angle;
use asv_sim::planners::Method;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{AgentStep, Episodes, MultiTask, Task, TaskConfig};
use asv_sim::world::{EndReason, Thing};

/// A nearly straight generated river 120–150 m wide, 1500 m long.
fn straight() -> serde_json::Value {
    serde_json::json!({"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 120.0,
                       "width_max": 150.0, "max_curvature": 0.0002})
}

/// The ASV and an agent bound upstream on the same centreline, head-on.
fn head_on() -> Episodes {
    let s: Scenario = serde_json::from_value(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 700.0, "direction": "upstream", "speed": 2.0, "conduct": "agent"}],
        "sim": {"max_time": 600.0},
    }))
    .unwrap();
    Episodes::fixed(s).unwrap()
}

/// Steps every agent with `method` until the episode ends.
fn run(task: &mut MultiTask, method: impl Fn(usize) -> Option<Method>) {
    let mut out: Vec<AgentStep> = Vec::new();
    let mut t = 0u64;
    while !task.done() {
        let n = task.agents().len();
        let actions: Vec<f64> = (0..n)
            .map(|a| match method(a) {
                Some(m) => task.expert_action(a, m).unwrap(),
                // Weaving hard, a different phase per agent.
                None => ((t as f64 * 0.37 + a as f64 * 1.7).sin() * 3.0).clamp(-1.0, 1.0),
            })
            .collect();
        task.step(&actions, &mut out).unwrap();
        t += 1;
    }
}

#[test]
fn one_agent_is_the_single_agent_task_step_for_step() {
    let episodes = || Episodes::random(RandomParams::default()).unwrap();
    let config = TaskConfig {
        rays: 5,
        ..TaskConfig::default()
    };
    let mut single = Task::new(config, episodes(), 3).unwrap();
    let mut multi = MultiTask::new(config, episodes(), 3).unwrap();
    let n = single.observation_size();
    let (mut a, mut b) = (vec![0.0f32; n], vec![0.0f32; n]);
    let mut out = Vec::new();
    for episode in 0..8u64 {
        single.reset(Some(episode)).unwrap();
        multi.reset(Some(episode)).unwrap();
        assert_eq!(multi.agents(), &[0]);
        let method = [Method::ColregApf, Method::Vo, Method::Sbmpc, Method::Balance][episode as usize % 4];
        while !single.done() {
            single.observe(&mut a);
            multi.observe(0, &mut b).unwrap();
            assert_eq!(a, b, "episode {episode} step {}", single.steps());
            let act = single.expert_action(method);
            assert_eq!(act.to_bits(), multi.expert_action(0, method).unwrap().to_bits());
            let r = single.step(act).unwrap();
            multi.step(&[act], &mut out).unwrap();
            assert_eq!(r.reward.to_bits(), out[0].reward.to_bits());
            assert_eq!((r.terminated, r.truncated), (out[0].terminated, out[0].truncated));
        }
        assert!(multi.done());
        assert_eq!(
            format!("{:?}", single.metrics()),
            format!("{:?}", multi.metrics(0).unwrap())
        );
    }
}

#[test]
fn a_head_on_pair_of_agents_is_judged_from_both_sides() {
    // Both holding their lanes: a collision, each at fault (Rule 14 binds both).
    let mut task = MultiTask::new(TaskConfig::default(), head_on(), 0).unwrap();
    assert_eq!(task.agents(), &[0, 1]);
    run(&mut task, |_| Some(Method::Balance));
    let (m0, m1) = (task.metrics(0).unwrap(), task.metrics(1).unwrap());
    assert_eq!(m0.end_reason, Some(EndReason::Collision(Thing::Target(0))));
    assert_eq!(m1.end_reason, Some(EndReason::Collision(Thing::Asv)));
    for (m, other) in [(&m0, Thing::Target(0)), (&m1, Thing::Asv)] {
        let e = &m.encounters[0];
        assert_eq!(e.thing, other);
        assert_eq!(e.encounter, Encounter::HeadOn);
        assert_eq!(e.verdicts.rule_14, Some(false));
        assert_eq!(e.verdicts.fault, Some(Fault::Own));
    }

    // Both keeping the rules with the COLREGs APF: two lawful Rule 14 passes, port to port.
    let mut task = MultiTask::new(TaskConfig::default(), head_on(), 0).unwrap();
    run(&mut task, |_| Some(Method::ColregApf));
    for a in 0..2 {
        let m = task.metrics(a).unwrap();
        assert_eq!(m.end_reason, Some(EndReason::EndOfReach), "agent {a}: {m:?}");
        let e = &m.encounters[0];
        assert_eq!(e.encounter, Encounter::HeadOn);
        assert_eq!(e.verdicts.rule_14, Some(true), "agent {a}: {e:?}");
        assert!(e.min_distance > 0.0);
    }
    // The upstream agent reached its own end of the reach (station near 0), and both made
    // progress along their own directions.
    assert!(task.world().probe_of(1).frame.s < 100.0);
    assert!(task.metrics(1).unwrap().progress > 0.9);
}

#[test]
fn an_agent_that_ends_stops_and_the_others_go_on() {
    // The ASV steers into the bank; the agent bound upstream holds its lane and reaches its end.
    let mut task = MultiTask::new(TaskConfig::default(), head_on(), 0).unwrap();
    let mut out = Vec::new();
    let mut ended_at = None;
    while !task.done() {
        // Steering 50° to port of the channel, for the left bank.
        let w = task.world();
        let aim = w.probe_of(0).frame.tangent_heading + 50f64.to_radians();
        let a0 =
            (wrap_angle(aim - w.asv().state.psi) / TaskConfig::default().max_turn_deg.to_radians()).clamp(-1.0, 1.0);
        let a1 = task.expert_action(1, Method::ColregApf).unwrap();
        task.step(&[a0, a1], &mut out).unwrap();
        if ended_at.is_none() && task.agent_done(0) {
            ended_at = Some(task.steps());
            assert!(
                out[0].terminated && !out[1].terminated && !out[1].truncated,
                "{out:?} {:?} {:?}",
                task.end_reason(0),
                task.end_reason(1)
            );
            assert!(task.world().end().is_none(), "the episode goes on");
        } else if ended_at.is_some() && !task.done() {
            // A stopped agent earns nothing and stays put.
            assert_eq!(out[0].reward, 0.0);
            assert!(!task.world().under_way(0));
        }
    }
    assert!(ended_at.is_some());
    assert_eq!(task.end_reason(0), Some(EndReason::Grounding));
    assert_eq!(task.end_reason(1), Some(EndReason::EndOfReach));
    assert_eq!(task.world().end(), Some(EndReason::EndOfReach));
}

#[test]
fn two_sides_never_both_blame_the_other() {
    let params = RandomParams {
        agents: 1.0,
        targets: [1, 3],
        rule_keeping: 0.0,
        ..RandomParams::default()
    };
    let mut task = MultiTask::new(TaskConfig::default(), Episodes::random(params).unwrap(), 5).unwrap();
    let (mut pairs, mut collisions, mut decided, mut mirrored, mut ferries) = (0, 0, 0, 0, 0);
    let (mut crossings, mut antisymmetric) = (0, 0);
    for episode in 0..120u64 {
        task.reset(Some(episode)).unwrap();
        // Per episode, a mix: planners keeping the rules, lanes held (the stand-on vessel's
        // conduct, and the collisions of two ships that do not avoid), hard weaving.
        let mix = episode % 6;
        run(&mut task, |a| match (mix + a as u64) % 6 {
            0 => Some(Method::ColregApf),
            1 | 4 => Some(Method::Balance),
            2 => Some(Method::Sbmpc),
            _ => None,
        });
        let agents = task.agents().to_vec();
        let metrics: Vec<_> = (0..agents.len()).map(|a| task.metrics(a).unwrap()).collect();
        for (a, &ka) in agents.iter().enumerate() {
            for (b, &kb) in agents.iter().enumerate().skip(a + 1) {
                let of = |m: &asv_sim::task::EpisodeMetrics, k: usize| {
                    *m.encounters.iter().find(|e| e.thing.vessel() == Some(k)).unwrap()
                };
                let (ea, eb) = (of(&metrics[a], kb), of(&metrics[b], ka));
                pairs += 1;
                ferries += usize::from(task.world().route(ka).is_some() || task.world().route(kb).is_some());
                // The contact is swept alike from both sides.
                assert_eq!(
                    ea.min_distance <= 0.0,
                    eb.min_distance <= 0.0,
                    "{episode}: {ea:?} {eb:?}"
                );
                if let (Some(fa), Some(fb)) = (ea.verdicts.fault, eb.verdicts.fault) {
                    collisions += 1;
                    assert!(
                        !(fa == Fault::Other && fb == Fault::Other),
                        "episode {episode}: agents {a} and {b} each blame the other"
                    );
                }
                if ea.decided_at.is_some() && eb.decided_at.is_some() {
                    decided += 1;
                    let mirror = match ea.encounter {
                        Encounter::Overtaking => Encounter::Overtaken,
                        Encounter::Overtaken => Encounter::Overtaking,
                        e => e,
                    };
                    mirrored += usize::from(eb.encounter == mirror);
                    if ea.encounter == Encounter::Crossing && eb.encounter == Encounter::Crossing {
                        crossings += 1;
                        // Exactly one of the two gives way.
                        antisymmetric += usize::from(ea.give_way != eb.give_way);
                    }
                }
            }
        }
    }
    eprintln!(
        "{pairs} pairs of agents ({ferries} with a ferry), {collisions} collisions between them; {decided} decided on both sides, {mirrored} of the same (mirrored) type; {crossings} crossings, {antisymmetric} with exactly one giving way"
    );
    assert!(
        crossings >= 20 && antisymmetric == crossings,
        "{crossings} crossings, {antisymmetric}"
    );
    assert_eq!(mirrored, decided, "mirrored types");
    assert!(pairs >= 20 && collisions >= 3, "{pairs} pairs, {collisions} collisions");
    assert!(ferries >= 20, "{ferries} pairs with a ferry");
}

#[test]
fn a_world_of_several_agents_takes_one_command_each() {
    let mut task = MultiTask::new(TaskConfig::default(), head_on(), 0).unwrap();
    let mut out = Vec::new();
    let err = task.step(&[0.0], &mut out).unwrap_err().to_string();
    assert!(err.contains("actions") && err.contains("one per agent (2)"), "{err}");
    let err = task.step(&[0.0, f64::NAN], &mut out).unwrap_err().to_string();
    assert!(err.contains("actions[1]"), "{err}");
    assert!(
        task.expert_action(2, Method::Vo)
            .unwrap_err()
            .to_string()
            .contains("agent")
    );
    let mut world = task.world().clone();
    let err = world.step(0.0).unwrap_err().to_string();
    assert!(err.contains("step_agents"), "{err}");
    // The single-agent task refuses agents besides the ASV.
    let err = Task::new(TaskConfig::default(), head_on(), 0).unwrap_err().to_string();
    assert!(err.contains("MultiTask"), "{err}");
}

#[test]
fn a_ship_the_scenario_pilots_takes_its_planners_actions() {
    let piloted = |avoidance: &str| {
        let s: Scenario = serde_json::from_value(serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 700.0, "direction": "upstream", "speed": 2.0,
                         "conduct": "agent", "avoidance": avoidance}],
        }))
        .unwrap();
        MultiTask::new(TaskConfig::default(), Episodes::fixed(s).unwrap(), 0).unwrap()
    };
    let (mut by_pilot, mut by_hand) = (piloted("vo"), piloted("balance"));
    assert_eq!(by_pilot.pilot(0).unwrap(), None);
    assert_eq!(by_pilot.pilot(1).unwrap(), Some(Method::Vo));
    assert_eq!(by_hand.pilot(1).unwrap(), None);
    let mut out = Vec::new();
    for _ in 0..200 {
        if by_pilot.done() {
            break;
        }
        let a0 = by_hand.expert_action(0, Method::ColregApf).unwrap();
        let a1 = by_hand.expert_action(1, Method::Vo).unwrap();
        by_hand.step(&[a0, a1], &mut out).unwrap();
        // The pilot's action replaces whatever is given.
        by_pilot.step(&[a0, -1.0], &mut out).unwrap();
        assert_eq!(
            format!("{:?}", by_pilot.world().vessel(1).state),
            format!("{:?}", by_hand.world().vessel(1).state)
        );
    }
}
