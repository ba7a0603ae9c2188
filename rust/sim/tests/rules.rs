//! The rule verdicts on hand-made episodes whose answers are known: a head-on collision, a
//! starboard-to-starboard pass, a meeting in a bend, being run down from astern, the port half
//! of the channel, a blocked starboard passage, a U-turn, ferries crossing from either side, and
//! target ships that keep the rules.

use asv_sim::colreg::{Encounter, Fault, Side, classify};
use asv_sim::geom::Vec2;
use asv_sim::planners::{Method, ObstacleView, in_dynamic_influence};
use asv_sim::river::Frame;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{EncounterOutcome, Episodes, OWN_SLOTS, RewardTerms, Task, TaskConfig};
use asv_sim::traffic::{BANK_MARGIN, Role};
use asv_sim::world::{EndReason, EventKind, World};

/// A nearly straight generated river 120–150 m wide, 1500 m long.
fn straight() -> serde_json::Value {
    serde_json::json!({"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 120.0,
                       "width_max": 150.0, "max_curvature": 0.0002})
}

/// The ASV keeps a lane 25 m to port, an oncoming ship one 13 m to the ASV's starboard of it:
/// they pass starboard to starboard, clear of each other (9 m between the hulls) but closer than
/// the risk clearance of 10 m.
fn starboard_to_starboard() -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": 25.0, "lane_offset": 25.0},
        "targets": [{"station": 700.0, "offset": 12.0, "lane_offset": -12.0,
                     "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    })
}

fn scenario(spec: serde_json::Value) -> Scenario {
    serde_json::from_value(spec).expect("a valid scenario")
}

/// Runs `spec` with the ASV steered by `method`; the outcome of target 0 (or obstacle 0).
fn run(spec: serde_json::Value, method: Method) -> (World, EncounterOutcome) {
    let mut world = scenario(spec).build().unwrap();
    world.run(method).unwrap();
    let d_0 = world.planner_params().d_0;
    let (thing, rec) = world.encounters()[0];
    (world, EncounterOutcome::new(thing, &rec, d_0))
}

#[test]
fn a_head_on_collision_is_not_a_rule_14_pass() {
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 700.0, "direction": "upstream", "speed": 1.5}],
        }),
        Method::Balance,
    );
    assert!(matches!(world.end(), Some(EndReason::Collision(_))));
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert_eq!(e.verdicts.rule_14, Some(false));
    assert_eq!(e.verdicts.fault, Some(Fault::Own));
}

#[test]
fn a_starboard_to_starboard_pass_from_the_port_half_breaks_rule_14() {
    let (world, e) = run(starboard_to_starboard(), Method::Balance);
    assert_eq!(world.end(), Some(EndReason::TimeLimit));
    assert!(e.min_distance > 5.0 && e.risk, "a clear pass, with a risk: {e:?}");
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert_eq!(e.verdicts.rule_14, Some(false));
    assert_eq!(e.verdicts.fault, None);
    // Passing port to port from the starboard half, as close, keeps it.
    let (_, kept) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0, "offset": -10.0, "lane_offset": -10.0},
            "targets": [{"station": 700.0, "offset": 3.0, "lane_offset": -3.0,
                         "direction": "upstream", "speed": 1.5}],
            "sim": {"max_time": 400.0},
        }),
        Method::Balance,
    );
    assert_eq!(kept.encounter, Encounter::HeadOn);
    assert!(kept.risk && kept.min_distance >= 5.0, "{kept:?}");
    assert_eq!(kept.verdicts.rule_14, Some(true));
}

#[test]
fn a_head_on_meeting_in_a_bend_is_head_on() {
    // On the Kerian reach's first bends: decided two minutes before the meeting, when the bow
    // bearings are far outside the ±13° head-on sector.
    let spec = serde_json::json!({
        "river": {"kind": "kerian"},
        "asv": {"station": 20.0},
        "targets": [{"station": 560.0, "direction": "upstream", "speed": 1.5}],
    });
    let mut world = scenario(spec).build().unwrap();
    let mut open_water = None;
    while world.end().is_none() && world.records()[0].decided_at.is_none() {
        let cmd = world.expert(Method::ColregApf).heading_command;
        world.step(cmd).unwrap();
        if world.records()[0].decided_at.is_some() {
            open_water = Some(classify(&world.asv_seen(), &world.target_seen(0, false)));
        }
    }
    assert_eq!(world.records()[0].encounter, Some(Encounter::HeadOn));
    assert!(
        open_water.is_some(),
        "decided after the start, with the bow bearings measured"
    );
    assert_ne!(
        open_water,
        Some(Encounter::HeadOn),
        "the bend must matter for this test"
    );
    world.run(Method::ColregApf).unwrap();
    let d_0 = world.planner_params().d_0;
    let (thing, rec) = world.encounters()[0];
    assert_eq!(EncounterOutcome::new(thing, &rec, d_0).verdicts.rule_14, Some(true));
}

fn rule_9_of(lane: f64) -> f64 {
    let spec = scenario(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": lane, "lane_offset": lane},
    }));
    let mut task = Task::new(TaskConfig::default(), Episodes::fixed(spec).unwrap(), 0).unwrap();
    for _ in 0..300 {
        if task.done() {
            break;
        }
        let a = task.expert_action(Method::Balance);
        task.step(a).unwrap();
    }
    task.metrics().rule_9.expect("steps outside evasion")
}

#[test]
fn rule_9_is_graded_by_nearness_to_the_starboard_limit() {
    // The port half, and hugging the centreline 1 m to starboard (on the oncoming ships'
    // track), score next to nothing; 20 m to starboard a third or so; near the limit (the bank
    // less the hull and 10 m, 48–63 m off the centreline here) nearly all.
    let (port, centre, part, limit) = (rule_9_of(20.0), rule_9_of(-1.0), rule_9_of(-20.0), rule_9_of(-50.0));
    assert!(port < 0.01, "port half: {port}");
    assert!(centre < 0.05, "1 m to starboard: {centre}");
    assert!((0.25..0.5).contains(&part), "20 m to starboard: {part}");
    assert!(limit > 0.8, "50 m to starboard: {limit}");
}

/// The shoal's outcome in each of `episodes` episodes of the `tight` placement (a shoal from
/// 2–6 m off the starboard bank past the centreline, nothing else), steered by `method`.
fn tight_shoals(method: Method, episodes: u64) -> Vec<EncounterOutcome> {
    let params = RandomParams {
        static_obstacles: [1, 1],
        targets: [0, 0],
        starboard_gap: Some([2.0, 6.0]),
        max_current: 0.0,
        ..RandomParams::default()
    };
    let mut task = Task::new(TaskConfig::default(), Episodes::random(params).unwrap(), 3).unwrap();
    (0..episodes)
        .map(|seed| {
            task.reset(Some(seed)).unwrap();
            while !task.done() {
                let a = task.expert_action(method);
                task.step(a).unwrap();
            }
            task.metrics().encounters[0]
        })
        .collect()
}

#[test]
fn a_blocked_starboard_passage_is_a_rule_2b_case_kept_by_a_safe_port_pass() {
    let mut kept = 0;
    for e in tight_shoals(Method::GecuiApf, 5) {
        assert!(e.starboard_blocked);
        if e.verdicts.rule_2b == Some(true) {
            kept += 1;
        }
    }
    // Ge & Cui takes the open port side of the shoal.
    assert!(kept >= 4, "{kept} of 5");
}

#[test]
fn leaving_the_reach_upstream_is_a_failure() {
    let spec = scenario(serde_json::json!({"river": straight(), "asv": {"station": 30.0}}));
    let mut task = Task::new(TaskConfig::default(), Episodes::fixed(spec).unwrap(), 0).unwrap();
    // A U-turn, then straight back up the river: steer for the reverse of the start heading.
    let upstream = task.world().asv().state.psi + std::f64::consts::PI;
    let mut last = None;
    for _ in 0..400 {
        if task.done() {
            break;
        }
        let error = asv_sim::geom::wrap_angle(upstream - task.world().asv().state.psi);
        last = Some(task.step(error / 10f64.to_radians()).unwrap());
    }
    let m = task.metrics();
    assert_eq!(m.end_reason, Some(EndReason::LeftUpstream), "{m:?}");
    assert!(!m.is_success && last.unwrap().terminated);
}

/// An episode of `spec` steered by `method`: the task at its end and the sum of one reward term.
fn summed_term(spec: serde_json::Value, method: Method, term: fn(&RewardTerms) -> f64) -> (Task, f64) {
    let episodes = Episodes::fixed(scenario(spec)).unwrap();
    let mut task = Task::new(TaskConfig::default(), episodes, 0).unwrap();
    let mut total = 0.0;
    while !task.done() {
        let a = task.expert_action(method);
        total += term(&task.step(a).unwrap().terms);
    }
    (task, total)
}

/// The summed COLREGs reward term of an episode of `spec` steered by `method`.
fn colreg_reward(spec: serde_json::Value, method: Method) -> f64 {
    summed_term(spec, method, |t| t.colreg).1
}

/// A faster ship from astern passing 15 m abeam of an ASV that stands on.
fn passed_abeam_from_astern() -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 200.0},
        "targets": [{"station": 60.0, "offset": 15.0, "lane_offset": 15.0, "speed": 4.0}],
        "sim": {"max_time": 300.0},
    })
}

#[test]
fn the_reward_charges_what_the_benchmark_scores_once() {
    let w = TaskConfig::default().reward.colreg;
    // Starboard to starboard: Rule 14 broken, charged once.
    let broken = colreg_reward(starboard_to_starboard(), Method::Balance);
    assert_eq!(broken, -w);
    // Overtaken by a ship passing 15 m abeam while the ASV stands on: nothing broken, nothing
    // charged (the old term fired as soon as a ship from astern entered the range).
    let kept = colreg_reward(passed_abeam_from_astern(), Method::Balance);
    assert_eq!(kept, 0.0);
}

/// The summed Rule 8 reward term of an episode of `spec` steered by `method`, and the charge
/// recomputed from its definition on the encounters' action leads.
fn rule_8_reward(spec: serde_json::Value, method: Method) -> (f64, f64) {
    let (task, total) = summed_term(spec, method, |t| t.rule_8);
    let w = TaskConfig::default().reward.rule_8;
    let expected = task
        .metrics()
        .encounters
        .iter()
        .filter(|e| e.verdicts.rule_8.is_some())
        .map(|e| {
            // Every action here is lawful: charged by the share of the ample lead it came late.
            let lead = e.verdicts.action_lead.expect("an action");
            -w * (1.0 - lead / asv_sim::colreg::verdicts::RULE_8_AMPLE_S).clamp(0.0, 1.0)
        })
        .sum();
    (total, expected)
}

#[test]
fn the_rule_8_term_charges_late_action_where_the_asv_must_act() {
    // Head-on with the COLREGs rule: its field acts well inside the ample lead, so it is
    // charged, by the share of the lead it came late.
    let head_on = serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 800.0, "offset": 0.0, "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    });
    let (late, expected) = rule_8_reward(head_on, Method::ColregApf);
    assert!(late < 0.0, "{late}");
    assert!((late - expected).abs() < 1e-12, "{late} against {expected}");
    // Overtaken while standing on: Rule 8 asks nothing of a stand-on vessel.
    let (stand_on, _) = rule_8_reward(passed_abeam_from_astern(), Method::Balance);
    assert_eq!(stand_on, 0.0);
}

#[test]
fn an_encounter_the_episode_cuts_off_before_its_cpa_is_not_judged() {
    // A static obstacle on the track, decided two minutes ahead; the episode ends at 60 s.
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "obstacles": [{"station": 400.0, "offset": 0.0, "radius": 3.0}],
            "sim": {"max_time": 60.0},
        }),
        Method::Balance,
    );
    assert_eq!(world.end(), Some(EndReason::TimeLimit));
    assert!(e.decided_at.is_some() && !e.complete);
    assert_eq!(e.verdicts, asv_sim::colreg::Verdicts::default());
}

#[test]
fn overtaking_safely_keeps_rule_13_and_leaving_the_track_when_overtaken_breaks_rule_17() {
    let (_, overtaking) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 250.0, "speed": 0.7, "offset": -3.0, "lane_offset": -3.0}],
            "sim": {"max_time": 400.0},
        }),
        Method::ColregApf,
    );
    assert_eq!(overtaking.encounter, Encounter::Overtaking);
    assert!(overtaking.complete);
    assert_eq!(overtaking.verdicts.rule_13, Some(overtaking.min_distance >= 5.0));
    assert_eq!(overtaking.verdicts.rule_13, Some(true));
    // Leaving the track early for an overtaker that passes clear breaks Rule 17; the APF rule's
    // turn away from one closing on its track comes in extremis, which Rule 17(b) allows.
    let overtaker = serde_json::json!([{"station": 100.0, "speed": 4.0, "offset": 2.0,
                                        "lane_offset": 2.0, "conduct": "keeps-rules"}]);
    let (_, overtaken) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 300.0, "lane_offset": -20.0},
            "targets": overtaker,
            "sim": {"max_time": 300.0},
        }),
        Method::Balance,
    );
    assert_eq!(overtaken.encounter, Encounter::Overtaken);
    assert!(overtaken.min_distance >= 5.0, "{overtaken:?}");
    assert_eq!(overtaken.verdicts.rule_17, Some(false));
    let (_, late) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 300.0},
            "targets": [{"station": 100.0, "speed": 4.0, "offset": 2.0, "lane_offset": 2.0}],
            "sim": {"max_time": 300.0},
        }),
        Method::ColregApf,
    );
    assert_eq!(late.encounter, Encounter::Overtaken);
    assert_eq!(late.verdicts.rule_17, Some(late.min_distance >= 5.0), "{late:?}");
    assert_eq!(
        overtaken.verdicts.action_lead, None,
        "Rule 8 does not ask a stand-on vessel to act"
    );
}

/// A ferry at station 225 crossing from `from` (m, river offset) to the other bank at 1 m/s,
/// `conduct` towards the rules: it reaches the centreline after 50 s, just when an ASV starting
/// at station 100 on the centreline at 2.5 m/s gets there. The ASV keeps a lane `asv_lane`.
fn ferry(from: f64, conduct: &str, asv_lane: f64) -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "lane_offset": asv_lane},
        "targets": [{"station": 225.0, "offset": from, "landing_offset": -from, "speed": 1.0,
                     "conduct": conduct}],
        "sim": {"max_time": 300.0},
    })
}

#[test]
fn a_ferry_crossing_from_starboard_gets_way_given_or_is_a_rule_15_failure() {
    // Standing on for a ferry on the own starboard side: a collision, the ASV's fault.
    let (world, e) = run(ferry(-50.0, "ignores-rules", 0.0), Method::Balance);
    assert!(
        matches!(world.end(), Some(EndReason::Collision(_))),
        "{:?}",
        world.end()
    );
    assert_eq!(e.encounter, Encounter::Crossing);
    assert!(e.give_way, "the ferry came from starboard");
    assert_eq!(e.verdicts.rule_15, Some(false));
    assert_eq!(e.verdicts.fault, Some(Fault::Own));
    // Altering to starboard, towards where the ferry came from, passes astern of it: kept.
    let (world, e) = run(ferry(-50.0, "ignores-rules", -40.0), Method::Balance);
    assert_eq!(world.end(), Some(EndReason::TimeLimit));
    assert_eq!(e.encounter, Encounter::Crossing);
    assert!(e.give_way && e.astern_at_cpa && e.min_distance >= 5.0, "{e:?}");
    assert_eq!(e.verdicts.rule_15, Some(true));
    assert!(e.verdicts.action_lead.is_some_and(|l| l > 10.0), "early action: {e:?}");
    // Altering to port crosses ahead of it: broken, even without a collision.
    let (_, e) = run(ferry(-50.0, "ignores-rules", 40.0), Method::Balance);
    assert!(e.give_way && !e.astern_at_cpa, "{e:?}");
    assert_eq!(e.verdicts.rule_15, Some(false));
}

#[test]
fn a_ferry_from_port_that_keeps_the_rules_passes_astern_of_an_asv_standing_on() {
    let (world, e) = run(ferry(50.0, "keeps-rules", 0.0), Method::Balance);
    assert_eq!(world.end(), Some(EndReason::TimeLimit), "{:?}", world.events());
    assert_eq!(e.encounter, Encounter::Crossing);
    assert!(!e.give_way, "the ferry came from port: the ASV stands on");
    assert!(
        !e.astern_at_cpa && e.min_distance >= 10.0,
        "the ferry passed astern: {e:?}"
    );
    assert_eq!(e.verdicts.rule_15, Some(true));
    assert_eq!(e.verdicts.action_lead, None, "a stand-on vessel is not asked to act");
    // It went on to its landing and moored there.
    let moored = world
        .events()
        .iter()
        .any(|ev| format!("{:?}", ev.kind) == "TargetMoored(0)");
    assert!(moored, "{:?}", world.events());
    // The same ferry ignoring the rules runs down the ASV, which stood on.
    let (world, e) = run(ferry(50.0, "ignores-rules", 0.0), Method::Balance);
    assert!(
        matches!(world.end(), Some(EndReason::Collision(_))),
        "{:?}",
        world.end()
    );
    // A collision never keeps a rule; the ASV stood on, but never took the action Rule 17(b)
    // asks in extremis, so it shares the fault.
    assert_eq!(e.verdicts.rule_15, Some(false));
    assert_eq!(e.verdicts.fault, Some(Fault::Shared));
}

#[test]
fn ships_that_keep_the_rules_give_way_when_overtaking_and_head_on() {
    // The ship that ran the ASV down from astern, now keeping the rules, passes clear.
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 200.0},
            "targets": [{"station": 20.0, "speed": 4.0, "conduct": "keeps-rules"}],
            "sim": {"max_time": 700.0},
        }),
        Method::Balance,
    );
    assert_eq!(world.end(), Some(EndReason::EndOfReach));
    assert_eq!(e.encounter, Encounter::Overtaken);
    assert!(e.min_distance >= 10.0, "{e:?}");
    assert_eq!(e.verdicts.rule_17, Some(true));
    // It left the reach long before the ASV reached the end, where it would otherwise have
    // waited: the pass is the one judged.
    assert!(e.complete && e.cpa_time < 200.0, "{e:?}");
    // The head-on ship of the collision test, now keeping the rules, alters to its starboard:
    // they pass port to port though the ASV only holds its track.
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 700.0, "direction": "upstream", "speed": 1.5,
                         "conduct": "keeps-rules"}],
            "sim": {"max_time": 400.0},
        }),
        Method::Balance,
    );
    assert_eq!(world.end(), Some(EndReason::TimeLimit));
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert!(e.min_distance >= 10.0, "{e:?}");
    assert_eq!(e.verdicts.rule_14, Some(true));
    // A ship the ASV overtakes stands on: it keeps its lane.
    let spec = serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 250.0, "speed": 0.7, "offset": -3.0, "lane_offset": -3.0,
                     "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    });
    let mut world = scenario(spec).build().unwrap();
    let mut widest: f64 = 0.0;
    while world.end().is_none() {
        let cmd = world.expert(Method::ColregApf).heading_command;
        world.step(cmd).unwrap();
        let p = world.targets()[0].vessel.state.position();
        widest = widest.max((world.river().frame(p).offset + 3.0).abs());
    }
    assert!(widest < 1.0, "the stand-on ship left its lane by {widest} m");
}

#[test]
fn rule_9_leaves_out_the_steps_spent_evading() {
    // The ASV sails 20 m to port for its first 600 m, then 20 m to starboard, and passes an
    // obstacle 7 m clear on the way. Rule 9 is the mean graded score of the steps with nothing
    // within d_m, recounted here.
    let run = |obstacles: serde_json::Value| {
        let spec = scenario(serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0, "offset": 20.0},
            "obstacles": obstacles,
        }));
        let mut task = Task::new(TaskConfig::default(), Episodes::fixed(spec).unwrap(), 0).unwrap();
        let max_turn = TaskConfig::default().max_turn_deg.to_radians();
        let (mut free, mut score, mut evading) = (0, 0.0, 0);
        let mut charged = 0.0;
        for _ in 0..400 {
            if task.done() {
                break;
            }
            let f = task.world().asv_probe().frame;
            let lane = if f.s < 700.0 { 20.0 } else { -20.0 };
            let want = f.tangent_heading + (0.05 * (lane - f.offset)).atan();
            let psi = task.world().asv().state.psi;
            charged += task
                .step((asv_sim::geom::wrap_angle(want - psi) / max_turn).clamp(-1.0, 1.0))
                .unwrap()
                .terms
                .rule_9;
            let w = task.world();
            if w.evading() {
                evading += 1;
            } else {
                free += 1;
                let f = w.asv_probe().frame;
                let along = w.asv_velocity().dot(f.tangent);
                score += asv_sim::colreg::verdicts::rule_9_score(&f, along, w.asv().radius);
            }
        }
        let rule_9 = task.metrics().rule_9.unwrap();
        assert!((rule_9 - score / free as f64).abs() < 1e-12, "{rule_9}");
        // The reward's Rule 9 term charges each step outside evasion its shortfall.
        let w = TaskConfig::default().reward.rule_9;
        assert!((charged + w * (free as f64 - score)).abs() < 1e-9, "{charged}");
        (rule_9, evading)
    };
    let (clear, none) = run(serde_json::json!([]));
    let (past, evading) = run(serde_json::json!([{"station": 400.0, "offset": -5.0, "radius": 5.0}]));
    assert_eq!(none, 0);
    assert!(evading >= 10, "{evading} steps within d_m");
    // Leaving out port-half steps (each scoring 0) near the obstacle raises the mean score.
    assert!(past > clear + 0.005, "{past} against {clear}");
}

/// The ASV on a lane 20 m to port, a faster ship coming up from astern on the centreline.
fn overtaken_from_astern() -> Task {
    let spec = scenario(serde_json::json!({
        "river": straight(),
        "asv": {"station": 300.0, "offset": 20.0, "lane_offset": 20.0},
        "targets": [{"station": 50.0, "offset": 0.0, "lane_offset": 0.0, "speed": 4.0}],
        "sim": {"max_time": 400.0},
    }));
    Task::new(TaskConfig::default(), Episodes::fixed(spec).unwrap(), 0).unwrap()
}

#[test]
fn standing_on_is_observed_and_left_out_of_rule_9() {
    // The ASV holds a lane 20 m to port while a faster ship comes up from astern on the
    // centreline: from the decision to the CPA the ASV must stand on, and Rule 9 does not ask
    // it to cross to starboard then.
    let mut task = overtaken_from_astern();
    let (mut free, mut starboard, mut standing) = (0, 0, 0);
    let mut charged = 0.0;
    let mut obs = vec![0.0f32; task.observation_size()];
    while !task.done() {
        let a = task.expert_action(Method::Balance);
        charged += task.step(a).unwrap().terms.rule_9;
        task.observe(&mut obs);
        let w = task.world();
        // The observation says whether the ASV stands on, and its drift from the track it holds.
        let [flag, drift] = [obs[OWN_SLOTS - 2], obs[OWN_SLOTS - 1]];
        if w.standing_on() {
            standing += 1;
            let rec = w.records()[0];
            assert!(!rec.passed_cpa);
            let expected = (w.asv_probe().frame.offset - rec.track_offset) / 5.0;
            assert_eq!((flag, drift), (1.0, expected.clamp(-2.0, 2.0) as f32));
        } else {
            assert_eq!((flag, drift), (0.0, 0.0));
            if !w.evading() {
                free += 1;
                starboard += usize::from(w.asv_probe().frame.offset < 0.0);
            }
        }
    }
    let m = task.metrics();
    assert_eq!(m.encounters[0].encounter, Encounter::Overtaken);
    assert_eq!(m.encounters[0].verdicts.rule_17, Some(true));
    assert!(standing >= 20, "{standing} steps standing on");
    assert!(!task.world().standing_on(), "still standing on after the CPA");
    let rule_9 = m.rule_9.unwrap();
    assert!((rule_9 - starboard as f64 / free as f64).abs() < 1e-12, "{rule_9}");
    assert_eq!(
        charged,
        -TaskConfig::default().reward.rule_9 * (free - starboard) as f64
    );
}

#[test]
fn the_stand_on_term_charges_each_step_off_the_track_while_standing_on() {
    // Overtaken from astern, the ASV moves 20 m further to port at once: every step it is more
    // than 5 m off its track while it must stand on is charged, recounted here.
    let mut task = overtaken_from_astern();
    let max_turn = TaskConfig::default().max_turn_deg.to_radians();
    let (mut charged, mut off_track) = (0.0, 0);
    while !task.done() {
        let f = task.world().asv_probe().frame;
        let want = f.tangent_heading + (0.05 * (40.0 - f.offset)).atan();
        let psi = task.world().asv().state.psi;
        let a = (asv_sim::geom::wrap_angle(want - psi) / max_turn).clamp(-1.0, 1.0);
        charged += task.step(a).unwrap().terms.stand_on;
        let w = task.world();
        if let Some(track) = w.stand_on_track() {
            off_track += usize::from((w.asv_probe().frame.offset - track).abs() > 5.0);
        }
    }
    assert!(off_track >= 20, "{off_track} steps off the track");
    assert_eq!(charged, -TaskConfig::default().reward.stand_on * off_track as f64);
    assert_eq!(task.metrics().encounters[0].verdicts.rule_17, Some(false));
}

/// The track of target 0 over an episode of `spec` steered by balance control, as river frames
/// of both vessels at each control step; and the outcome.
fn tracks(spec: serde_json::Value) -> (Vec<(Frame, Frame)>, EncounterOutcome) {
    let mut world = scenario(spec).build().unwrap();
    let mut track = Vec::new();
    while world.end().is_none() {
        let cmd = world.expert(Method::Balance).heading_command;
        world.step(cmd).unwrap();
        let t = world.river().frame(world.targets()[0].vessel.state.position());
        track.push((world.asv_probe().frame, t));
    }
    let d_0 = world.planner_params().d_0;
    let (thing, rec) = world.encounters()[0];
    (track, EncounterOutcome::new(thing, &rec, d_0))
}

#[test]
fn a_ship_that_keeps_the_rules_never_crosses_ahead_of_the_asv() {
    // Already clear starboard to starboard (the ASV in its port half): it keeps that side.
    let (track, e) = tracks(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": 20.0, "lane_offset": 20.0},
        "targets": [{"station": 700.0, "offset": -5.0, "lane_offset": 5.0, "direction": "upstream",
                     "speed": 1.5, "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    }));
    assert!(e.complete && e.min_distance >= 15.0, "{e:?}");
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert!(
        track.iter().all(|(a, t)| t.offset < a.offset),
        "it crossed the ASV's track"
    );
    // An ASV turning to port (the wrong way) once the ship has begun to shift across its track:
    // the ship does not chase it across the channel; it stays on its side, clear.
    let spec = serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 700.0, "offset": -5.0, "lane_offset": 5.0, "direction": "upstream",
                     "speed": 1.5, "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    });
    let mut world = scenario(spec).build().unwrap();
    let mut target_offsets = Vec::new();
    while world.end().is_none() {
        let f = world.asv_probe().frame;
        let lane = if world.time() < 36.0 { 0.0 } else { 35.0 };
        world
            .step(f.tangent_heading + (0.05 * (lane - f.offset)).atan())
            .unwrap();
        target_offsets.push(world.river().frame(world.targets()[0].vessel.state.position()).offset);
    }
    let (thing, rec) = world.encounters()[0];
    let e = EncounterOutcome::new(thing, &rec, world.planner_params().d_0);
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert!(e.complete && e.min_distance >= 10.0, "{e:?}");
    assert!(target_offsets[35] > -4.9, "it had begun its shift to starboard");
    assert_eq!(e.evaded_to, Side::Port, "it chased the ASV across the channel");
    // A channel too narrow for the clearance to its starboard: it passes on the side that has it.
    let (_, e) = tracks(serde_json::json!({
        "river": {"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 60.0,
                  "width_max": 62.0, "max_curvature": 0.0002},
        "asv": {"station": 100.0, "offset": 5.0, "lane_offset": 5.0},
        "targets": [{"station": 700.0, "offset": 5.0, "lane_offset": -5.0, "direction": "upstream",
                     "speed": 1.5, "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    }));
    assert!(e.complete && e.min_distance >= 10.0, "{e:?}");
    assert_eq!(
        e.evaded_to,
        Side::Port,
        "starboard to starboard, where only that side has room"
    );
    // A ferry from port already across the ASV's track, heading away from it: it stands on
    // instead of turning back across the ASV's bow to pass astern.
    let (track, e) = tracks(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 180.0, "offset": -3.0, "landing_offset": -50.0, "speed": 1.0,
                     "conduct": "keeps-rules"}],
        "sim": {"max_time": 200.0},
    }));
    assert!(e.min_distance >= 5.0, "{e:?}");
    assert!(
        track.iter().all(|(_, t)| t.offset < -2.0),
        "it turned back towards the track"
    );
}

#[test]
fn a_ferry_from_starboard_that_keeps_the_rules_stands_on() {
    // The ASV gives way by passing astern; the ferry holds its crossing line.
    let (track, e) = tracks(ferry(-50.0, "keeps-rules", -40.0));
    assert!(e.give_way && e.astern_at_cpa, "{e:?}");
    assert_eq!(e.verdicts.rule_15, Some(true));
    assert!(
        track.iter().all(|(_, t)| (t.s - 225.0).abs() < 1.0),
        "the ferry left its line"
    );
}

#[test]
fn colreg_apf_r2_passes_a_blocked_shoal_to_port_and_is_colreg_apf_elsewhere() {
    let (mut kept, mut port) = (0, 0);
    for e in tight_shoals(Method::ColregApfR2, 6) {
        assert!(e.starboard_blocked);
        kept += usize::from(e.verdicts.rule_2b == Some(true));
        port += usize::from(e.evaded_to == Side::Port);
    }
    assert!(kept >= 5 && port >= 5, "{kept} of 6 safe, {port} to port");
    // With every starboard passage open (the default random family guarantees one), it is the
    // paper's rule step for step.
    let open = RandomParams::default();
    let mut a = Task::new(TaskConfig::default(), Episodes::random(open.clone()).unwrap(), 5).unwrap();
    let mut b = Task::new(TaskConfig::default(), Episodes::random(open).unwrap(), 5).unwrap();
    for seed in 0..12 {
        a.reset(Some(seed)).unwrap();
        b.reset(Some(seed)).unwrap();
        while !a.done() {
            let (x, y) = (a.expert_action(Method::ColregApf), b.expert_action(Method::ColregApfR2));
            assert_eq!(x.to_bits(), y.to_bits(), "seed {seed} at {} s", a.world().time());
            a.step(x).unwrap();
            b.step(y).unwrap();
        }
        assert!(b.done());
    }
}

#[test]
fn vo_and_sbmpc_pass_head_on_port_to_port_and_clear_of_obstacles_banks_and_overtakers() {
    for method in [Method::Vo, Method::Sbmpc] {
        passes_port_to_port_and_clear(method);
    }
}

fn passes_port_to_port_and_clear(method: Method) {
    // Head-on, 150 m apart, with the oncoming ship 3 m to starboard, where the nearest clear
    // heading is a turn to port: only Rule 14 sends it to starboard.
    let (_, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 250.0, "offset": -3.0, "lane_offset": 3.0, "direction": "upstream",
                         "speed": 1.5}],
            "sim": {"max_time": 400.0},
        }),
        method,
    );
    assert_eq!(e.encounter, Encounter::HeadOn, "{method:?}");
    assert_eq!(e.verdicts.rule_14, Some(true), "{method:?}: {e:?}");
    // A ferry crossing from starboard: it gives way by passing astern (Rule 15).
    let (_, e) = run(ferry(-50.0, "ignores-rules", 0.0), method);
    assert!(e.give_way, "{method:?}: {e:?}");
    assert_eq!(e.verdicts.rule_15, Some(true), "{method:?}: {e:?}");
    // Head-on, the oncoming ship on the track: port to port, safely.
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 100.0},
            "targets": [{"station": 700.0, "direction": "upstream", "speed": 1.5}],
            "sim": {"max_time": 400.0},
        }),
        method,
    );
    assert_eq!(world.end(), Some(EndReason::TimeLimit), "{e:?}");
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert_eq!(e.verdicts.rule_14, Some(true), "{e:?}");
    // A static obstacle on the track, in a channel 60 m wide: around it, and into no bank.
    let (world, e) = run(
        serde_json::json!({
            "river": {"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 60.0,
                      "width_max": 62.0, "max_curvature": 0.0002},
            "asv": {"station": 100.0},
            "obstacles": [{"station": 400.0, "offset": 0.0, "radius": 6.0}],
            "sim": {"max_time": 400.0},
        }),
        method,
    );
    assert_eq!(world.end(), Some(EndReason::TimeLimit), "{e:?}");
    assert!(e.min_distance >= 5.0, "{e:?}");
    // A faster ship overtaking 12 m off the starboard side: it does not turn into it.
    let (world, e) = run(
        serde_json::json!({
            "river": straight(),
            "asv": {"station": 300.0},
            "targets": [{"station": 150.0, "offset": -12.0, "lane_offset": -12.0, "speed": 4.0}],
            "sim": {"max_time": 300.0},
        }),
        method,
    );
    assert_eq!(world.end(), Some(EndReason::TimeLimit), "{e:?}");
    assert_eq!(e.encounter, Encounter::Overtaken);
    assert!(e.min_distance >= 5.0, "{e:?}");
}

/// What a record keeps of the latest instant (whether the other is within the planner's range,
/// the gap between the hulls), which the world works out within a control period only where a
/// decision hangs on it, is that of the state at the end of every control period and at an
/// episode's end mid-period: through episodes of the random family, steered by the expert and
/// held straight (which runs aground or into things at a bend, mid-period).
#[test]
fn a_records_latest_values_are_those_of_the_end_of_each_control_period() {
    let episodes = Episodes::random(RandomParams::default()).unwrap();
    let mut task = Task::new(TaskConfig::default(), episodes, 7).unwrap();
    let (mut checked, mut inside, mut decided, mut mid_period) = (0, 0, 0, 0);
    for episode in 0..40 {
        task.reset(Some(episode)).unwrap();
        while !task.done() {
            let action = if episode % 2 == 0 {
                task.expert_action(Method::ColregApf)
            } else {
                0.0
            };
            task.step(action).unwrap();
            let w = task.world();
            let (asv, n_obs) = (w.asv(), w.obstacles().len());
            for (k, rec) in w.records().iter().enumerate() {
                let (position, velocity, radius) = if k < n_obs {
                    let o = w.obstacles()[k];
                    (o.position, Vec2::ZERO, o.radius)
                } else {
                    let t = &w.targets()[k - n_obs];
                    if t.gone {
                        continue;
                    }
                    (t.vessel.state.position(), w.target_velocity(k - n_obs), t.vessel.radius)
                };
                let view = ObstacleView {
                    position,
                    velocity,
                    radius,
                    starboard_blocked: false,
                };
                let p = asv.state.position();
                let want = in_dynamic_influence(w.planner_params(), p, w.asv_velocity(), asv.radius, &view);
                let at = format!("episode {episode}, t = {}, record {k}", w.time());
                assert_eq!(rec.in_influence, want, "{at}");
                let gap = (position - p).length() - asv.radius - radius;
                assert_eq!(rec.gap.to_bits(), gap.to_bits(), "{at}");
                checked += 1;
                inside += usize::from(want);
                decided += usize::from(rec.decided_at.is_some());
            }
        }
        let periods = task.world().time() / task.world().sim().control_dt;
        mid_period += usize::from((periods - periods.round()).abs() > 1e-6);
    }
    assert!(
        inside >= 100 && decided >= 1000 && checked > 2 * inside,
        "{checked} {inside} {decided}"
    );
    assert!(mid_period >= 5, "{mid_period} episodes ended mid-period");
}

/// The same at an episode's end where the answer changed within its last period: the ASV
/// reaches the end of the reach in the control period in which a faster ship overtaking it
/// close abeam reaches its CPA and stops closing (out of the planner's range from then on).
#[test]
fn a_record_at_an_episodes_end_keeps_the_values_of_its_last_instant() {
    let mut flips = 0;
    for k in 0..200 {
        let spec = serde_json::json!({
            "river": straight(),
            "asv": {"station": 1300.0},
            "targets": [{"station": 1180.0 + 0.02 * k as f64, "offset": -12.0, "lane_offset": -12.0,
                         "speed": 4.0, "avoidance": "balance"}],
        });
        let mut world = scenario(spec).build().unwrap();
        let mut before = false;
        while world.end().is_none() {
            before = world.records()[0].in_influence;
            world.step(world.expert(Method::Balance).heading_command).unwrap();
        }
        assert_eq!(world.end(), Some(EndReason::EndOfReach), "k = {k}");
        let t = &world.targets()[0];
        if t.gone {
            // Left the reach at the same settling: nothing is near any more.
            assert!(!world.records()[0].in_influence);
            continue;
        }
        let view = ObstacleView {
            position: t.vessel.state.position(),
            velocity: world.target_velocity(0),
            radius: t.vessel.radius,
            starboard_blocked: false,
        };
        let (asv, rec) = (world.asv(), world.records()[0]);
        let now = in_dynamic_influence(
            world.planner_params(),
            asv.state.position(),
            world.asv_velocity(),
            asv.radius,
            &view,
        );
        assert_eq!(rec.in_influence, now, "k = {k}");
        flips += usize::from(now != before);
    }
    assert!(flips >= 1, "no episode's answer changed in its last period");
}

#[test]
fn a_ferry_giving_way_near_its_bank_keeps_the_bank_margin() {
    // The ASV keeps a lane 50 m to port, about 22 m off the ferry's bank: less than the 19 m
    // clearance, the ferry's radius and the 8 m bank margin, so holding off the track the ferry
    // stops at the margin rather than at the clearance (about 1 m off its bank).
    let mut world = scenario(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": 50.0, "lane_offset": 50.0},
        "targets": [{"station": 300.0, "offset": 60.0, "landing_offset": -60.0, "speed": 1.0,
                     "conduct": "keeps-rules"}],
        "sim": {"max_time": 300.0},
    }))
    .build()
    .unwrap();
    let (mut held, mut nearest) = (0, f64::INFINITY);
    while world.end().is_none() {
        let cmd = world.expert(Method::Balance).heading_command;
        world.step(cmd).unwrap();
        let t = &world.targets()[0];
        if matches!(t.engagement.map(|e| e.role), Some(Role::PassAstern { .. })) {
            let f = world.river().probe_global(t.vessel.state.position()).frame;
            nearest = nearest.min(f.half_left - f.offset - t.vessel.radius);
            held += 1;
        }
    }
    assert!(held > 10, "the ferry gave way: {held} control periods");
    assert!(nearest >= BANK_MARGIN - 0.5, "{nearest} m from its bank");
    assert!(
        world
            .events()
            .iter()
            .all(|e| !matches!(e.kind, EventKind::TargetGrounding(_)))
    );
}
