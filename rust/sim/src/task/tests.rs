use super::*;
use crate::colreg::Side;
use crate::scenario::RandomParams;
use std::sync::Arc;

fn paper_task(name: &str) -> Task {
    Task::new(
        TaskConfig::default(),
        Episodes::fixed(Scenario::builtin(name).unwrap()).unwrap(),
        0,
    )
    .unwrap()
}

#[test]
fn expert_through_the_task_matches_the_world_run() {
    let mut task = paper_task("paper-head-on");
    while !task.done() {
        let a = task.expert_action(Method::ColregApf);
        task.step(a).unwrap();
    }
    let mut world = Scenario::builtin("paper-head-on").unwrap().build().unwrap();
    world.run(Method::ColregApf).unwrap();
    // The expert's turn is at most max_turn, so the action is exact and the runs agree.
    assert_eq!(task.world().asv().state, world.asv().state);
    let m = task.metrics();
    assert!(m.encounters.iter().all(|e| e.evaded_to == Side::Starboard));
    assert!(!m.collision && m.progress > 0.3);
}

#[test]
fn random_episodes_are_seeded() {
    let mk = || {
        Task::new(
            TaskConfig::default(),
            Episodes::random(RandomParams::default()).unwrap(),
            7,
        )
        .unwrap()
    };
    let (mut a, mut b) = (mk(), mk());
    let mut oa = vec![0.0f32; a.observation_size()];
    let mut ob = oa.clone();
    for ep in 0..5 {
        a.reset(Some(ep)).unwrap();
        b.reset(Some(ep)).unwrap();
        for _ in 0..20 {
            if a.done() {
                break;
            }
            let ra = a.step(0.3).unwrap();
            let rb = b.step(0.3).unwrap();
            a.observe(&mut oa);
            b.observe(&mut ob);
            assert_eq!(oa, ob);
            assert_eq!(ra, rb);
        }
    }
}

#[test]
fn a_reset_builds_the_world_a_fresh_build_would() {
    // A fixed scenario that records its trajectory, each episode run aground first (an early
    // end, with an event logged).
    let mut scenario = Scenario::builtin("paper-head-on").unwrap();
    scenario.sim.record = true;
    let fixed = Episodes::fixed(scenario.clone()).unwrap();
    let mut task = Task::new(TaskConfig::default(), fixed, 0).unwrap();
    for _ in 0..3 {
        // Turn 90° to port, then straight on into the bank.
        while !task.done() {
            task.step(if task.tally.steps < 9 { 1.0 } else { 0.0 }).unwrap();
        }
        assert!(task.metrics().grounding && !task.world().events().is_empty());
        task.reset(None).unwrap();
        let fresh = scenario.build().unwrap();
        assert_eq!(format!("{:?}", task.world()), format!("{fresh:?}"));
    }

    let episodes = Episodes::random(RandomParams::default()).unwrap();
    // A copy, so that its buffers are the ones a clone sized.
    let mut task = Task::new(TaskConfig::default(), episodes.clone(), 1).unwrap().clone();
    for ep in 0..12 {
        // Part of an episode first, so that the reused buffers hold another episode's state.
        for _ in 0..25 {
            if task.done() {
                break;
            }
            task.step(0.4).unwrap();
        }
        task.reset(Some(ep)).unwrap();
        let (fresh, seed) = episodes.draw(&mut Pcg64Mcg::seed_from_u64(ep)).unwrap();
        // The whole state, every list included (capacities aside), on the same pool river.
        assert_eq!(format!("{:?}", task.world()), format!("{fresh:?}"), "episode {ep}");
        assert!(Arc::ptr_eq(task.world().river(), fresh.river()));
        assert_eq!(task.river_seed, seed);
    }
}

#[test]
fn collision_is_penalised_and_terminal() {
    let mut task = paper_task("paper-overtaking");
    // Turn 90° to port, then straight on into the bank.
    let mut last = None;
    while !task.done() {
        last = Some(task.step(if task.tally.steps < 9 { 1.0 } else { 0.0 }).unwrap());
    }
    let r = last.unwrap();
    assert!(r.terminated && !r.truncated);
    assert_eq!(r.terms.collision, -RewardWeights::default().collision);
    assert!(task.metrics().grounding);
    assert!(task.step(0.0).is_err());
}
