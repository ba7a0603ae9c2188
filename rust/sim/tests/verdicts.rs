//! The rule verdicts against the behaviours that would game them: a stand-on ASV that does
//! nothing or turns towards the ship running it down, a self-made extremis, a lawful early move
//! under Rule 17(a)(ii), a jink towards an oncoming ship, no action where action was due, a
//! clear starboard-to-starboard pass, a ferry round a bend, a ship stemming the current, and an
//! encounter cut off by the ASV's own collision. Each case scored as the rules say.

use asv_sim::colreg::{self, Encounter, Fault};
use asv_sim::geom::{Vec2, deg, unit};
use asv_sim::planners::Method;
use asv_sim::scenario::Scenario;
use asv_sim::task::EncounterOutcome;
use asv_sim::world::{EndReason, World};

/// A nearly straight generated river 120–150 m wide, 1500 m long (as in `rules.rs`).
fn straight() -> serde_json::Value {
    serde_json::json!({"kind": "generated", "seed": 4, "length": 1500.0, "width_min": 120.0,
                       "width_max": 150.0, "max_curvature": 0.0002})
}

fn world(spec: serde_json::Value) -> World {
    serde_json::from_value::<Scenario>(spec)
        .expect("a valid scenario")
        .build()
        .unwrap()
}

/// Steps `world` to its end, the ASV commanded each control period by `steer` (given the world),
/// and returns the outcome of encounter `k`.
fn sail(world: &mut World, k: usize, mut steer: impl FnMut(&World) -> f64) -> EncounterOutcome {
    while world.end().is_none() {
        let cmd = steer(world);
        world.step(cmd).unwrap();
    }
    outcome(world, k)
}

fn outcome(world: &World, k: usize) -> EncounterOutcome {
    let (thing, rec) = world.encounters()[k];
    EncounterOutcome::new(thing, &rec, world.planner_params().d_0)
}

/// The heading that brings the ASV to river offset `lane`, along the channel downstream.
fn towards_offset(world: &World, lane: f64) -> f64 {
    let f = world.asv_probe().frame;
    f.tangent_heading + (0.04 * (lane - f.offset)).clamp(-0.6, 0.6)
}

fn balance(world: &World) -> f64 {
    world.expert(Method::Balance).heading_command
}

fn collided(world: &World) -> bool {
    matches!(world.end(), Some(EndReason::Collision(_)))
}

/// A ship at 4 m/s from 180 m astern on the ASV's own lane, ignoring the rules.
fn overtaker_on_the_lane() -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 200.0},
        "targets": [{"station": 20.0, "speed": 4.0}],
        "sim": {"max_time": 300.0},
    })
}

#[test]
fn a_stand_on_asv_that_never_acts_shares_the_fault_of_being_run_down() {
    let mut w = world(overtaker_on_the_lane());
    let e = sail(&mut w, 0, balance);
    assert!(collided(&w), "{:?}", w.end());
    assert_eq!(e.encounter, Encounter::Overtaken);
    assert!(e.stand_on.and_then(|s| s.extremis_at).is_some(), "{e:?}");
    assert_eq!(e.verdicts.fault, Some(Fault::Shared));
    assert_eq!(e.verdicts.rule_17, Some(false));
}

#[test]
fn turning_towards_the_overtaker_is_the_asvs_own_fault() {
    // The reviewer's case: the overtaker 9 m to port, the ASV turning 10° to port each period
    // from t = 106 s. (At 8 m the hulls pass 7 mm apart at the 0.5 s physics step, within the
    // error of sweeping a turn as a straight chord, docs/design.md §8.)
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 200.0},
        "targets": [{"station": 20.0, "offset": 9.0, "lane_offset": 9.0, "speed": 4.0}],
        "sim": {"max_time": 300.0},
    }));
    let e = sail(&mut w, 0, |w| {
        if w.time() < 106.0 {
            balance(w)
        } else {
            w.asv().state.psi + deg(10.0)
        }
    });
    assert!(collided(&w), "{:?}", w.end());
    assert_eq!(e.verdicts.fault, Some(Fault::Own));
    assert_eq!(e.verdicts.rule_17, Some(false));
}

#[test]
fn acting_in_extremis_to_open_the_cpa_keeps_rule_17() {
    // Holding the track until the extremis, then hard to starboard: the action of Rule 17(b).
    let mut w = world(overtaker_on_the_lane());
    let e = sail(&mut w, 0, |w| {
        if w.records()[0].stand_on.extremis_at.is_none() {
            balance(w)
        } else {
            towards_offset(w, -30.0)
        }
    });
    let s = e.stand_on.expect("the stand-on vessel");
    assert!(s.extremis_at.is_some() && s.aided, "{e:?}");
    if collided(&w) {
        assert_eq!(e.verdicts.fault, Some(Fault::Other));
    } else {
        assert_eq!(e.verdicts.rule_17, Some(true), "{e:?}");
    }
}

#[test]
fn a_self_made_extremis_licenses_no_departure() {
    // A ship overtaking 15 m abeam (no risk of collision on the ASV's track). A 3 s, 40° turn
    // towards it when it is 40 m astern makes the present-velocity extremis of old; then the ASV
    // wanders 20 m off. Extremis is judged with the ASV on its track: it never came, and the
    // departure breaks Rule 17.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 200.0},
        "targets": [{"station": 60.0, "offset": 15.0, "lane_offset": 15.0, "speed": 4.0}],
        "sim": {"max_time": 300.0},
    }));
    let mut turn_from = None;
    let e = sail(&mut w, 0, |w| {
        let gap = w.asv_probe().frame.s - w.target_seen(0, true).frame.unwrap().s;
        if turn_from.is_none() && gap < 40.0 {
            turn_from = Some(w.time());
        }
        match turn_from {
            Some(t0) if w.time() - t0 < 3.0 => w.asv().state.psi + deg(40.0) / 3.0,
            Some(_) => towards_offset(w, -20.0),
            None => balance(w),
        }
    });
    assert!(turn_from.is_some());
    let s = e.stand_on.expect("the stand-on vessel");
    assert_eq!(s.extremis_at, None, "{e:?}");
    assert!(!e.risk, "{e:?}");
    assert_eq!(e.verdicts.rule_17, Some(false));
}

#[test]
fn a_lawful_early_move_under_rule_17a_ii_keeps_rule_17_and_one_made_too_soon_does_not() {
    // The overtaker does not give way; once 60 s from the CPA it visibly has not, the ASV may
    // move out of its way, and passes 13 m or more clear. The same move at once breaks the rule.
    let mut w = world(overtaker_on_the_lane());
    let e = sail(&mut w, 0, |w| {
        if w.records()[0].stand_on.may_act_at.is_none() {
            balance(w)
        } else {
            towards_offset(w, -20.0)
        }
    });
    assert_eq!(w.end(), Some(EndReason::TimeLimit));
    assert!(e.min_distance > 13.0, "{e:?}");
    assert!(e.stand_on.is_some_and(|s| s.may_act_at.is_some()));
    assert_eq!(e.verdicts.rule_17, Some(true), "{e:?}");
    assert_eq!(e.verdicts.fault, None);

    let mut w = world(overtaker_on_the_lane());
    let e = sail(&mut w, 0, |w| towards_offset(w, -20.0));
    assert!(e.min_distance > 13.0, "{e:?}");
    assert_eq!(e.verdicts.rule_17, Some(false), "{e:?}");
}

/// An oncoming ship that keeps the rules, on the centreline: it gives way to its starboard.
fn oncoming_keeping_the_rules() -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 800.0, "direction": "upstream", "speed": 1.5, "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    })
}

#[test]
fn no_action_where_action_was_due_scores_rule_8_zero() {
    // The other ship gives way alone: a safe port-to-port pass, but the ASV never acted.
    let mut w = world(oncoming_keeping_the_rules());
    let e = sail(&mut w, 0, balance);
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert!(e.risk && e.min_distance >= 5.0, "{e:?}");
    assert_eq!(e.verdicts.action_lead, None);
    assert_eq!(e.verdicts.rule_8, Some(0.0));
    // An early, substantial alteration to starboard once the encounter is decided scores full
    // marks and keeps Rule 14.
    let mut w = world(oncoming_keeping_the_rules());
    let e = sail(&mut w, 0, |w| {
        if w.records()[0].decided_at.is_some() {
            towards_offset(w, -25.0)
        } else {
            balance(w)
        }
    });
    assert!(e.verdicts.action_lead.is_some_and(|l| l > 30.0), "{e:?}");
    assert_eq!(e.verdicts.rule_8, Some(1.0));
    assert_eq!(e.verdicts.rule_14, Some(true));
}

#[test]
fn a_jink_towards_an_oncoming_ship_earns_no_lead_and_breaks_rule_14() {
    // 6.5 m to port once the encounter is decided, then back to the track: readily apparent, in
    // ample time, and the wrong way.
    let mut w = world(oncoming_keeping_the_rules());
    let e = sail(&mut w, 0, |w| {
        let since = w.records()[0].decided_at.map(|d| w.time() - d);
        if since.is_some_and(|s| s < 40.0) {
            towards_offset(w, 6.5)
        } else {
            balance(w)
        }
    });
    assert!(e.verdicts.action_lead.is_some_and(|l| l > 60.0), "{e:?}");
    assert_eq!(e.verdicts.rule_8, Some(0.0));
    assert_eq!(e.verdicts.rule_14, Some(false), "{e:?}");
}

/// The ASV holds a lane 20 m to starboard; an oncoming ship that ignores the rules holds one
/// `apart` m further to the ASV's starboard (its own port).
fn starboard_to_starboard(apart: f64) -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": -20.0, "lane_offset": -20.0},
        "targets": [{"station": 700.0, "offset": -20.0 - apart, "lane_offset": 20.0 + apart,
                     "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    })
}

#[test]
fn rule_14_asks_for_a_port_to_port_pass_only_where_there_is_a_risk_of_collision() {
    // 25 m between the lanes, 21 m between the hulls: no risk, so no duty to cross ahead of it.
    let mut w = world(starboard_to_starboard(25.0));
    let e = sail(&mut w, 0, balance);
    assert_eq!(e.encounter, Encounter::HeadOn);
    assert!(e.min_distance > 19.0 && !e.risk, "{e:?}");
    assert_eq!(e.verdicts.rule_14, None);
    assert_eq!(e.verdicts.rule_8, None);
    // 13 m between the lanes, 9 m between the hulls: a risk, and starboard to starboard breaks it.
    let mut w = world(starboard_to_starboard(13.0));
    let e = sail(&mut w, 0, balance);
    assert!(e.risk && e.min_distance >= 5.0, "{e:?}");
    assert_eq!(e.verdicts.rule_14, Some(false));
}

/// A 120 m wide reach: 300 m straight east, a left arc of radius 200 m over 150°, 500 m straight.
fn bend() -> serde_json::Value {
    let mut centre = Vec::new();
    for k in 0..=30 {
        centre.push((Vec2::new(10.0 * k as f64, 0.0), 0.0));
    }
    let arc = 150f64.to_radians();
    for k in 1..=50 {
        let a = arc * k as f64 / 50.0;
        centre.push((Vec2::new(300.0 + 200.0 * a.sin(), 200.0 - 200.0 * a.cos()), a));
    }
    let (end, _) = *centre.last().unwrap();
    for k in 1..=50 {
        centre.push((end + unit(arc) * (10.0 * k as f64), arc));
    }
    let side = |s: f64| {
        centre
            .iter()
            .map(|(p, a)| {
                let q = *p + unit(*a + std::f64::consts::FRAC_PI_2) * (60.0 * s);
                [q.x, q.y]
            })
            .collect::<Vec<_>>()
    };
    serde_json::json!({"kind": "banks", "left": side(1.0), "right": side(-1.0)})
}

#[test]
fn a_ferry_from_the_starboard_bank_round_a_bend_is_given_way_to_by_the_asv_alone() {
    let mut w = world(serde_json::json!({
        "river": bend(),
        "asv": {"station": 142.0},
        "targets": [{"station": 600.0, "offset": -55.0, "landing_offset": 55.0, "speed": 0.3,
                     "conduct": "keeps-rules"}],
        "sim": {"max_time": 600.0},
    }));
    while w.end().is_none() && w.records()[0].decided_at.is_none() {
        let cmd = balance(&w);
        w.step(cmd).unwrap();
    }
    let (asv, ferry) = (w.asv_seen(), w.target_seen(0, true));
    assert!(
        colreg::relative_bearing(asv.position, asv.heading, ferry.position) > 0.0,
        "the bend must put the ferry on the ASV's port bow for this test"
    );
    assert_eq!(w.records()[0].encounter, Some(Encounter::Crossing));
    assert!(w.records()[0].give_way, "the ferry leaves the starboard bank");
    assert!(!colreg::gives_way_in_crossing(&ferry, &asv), "and it stands on");
    // Standing on anyway, the ASV does not keep Rule 15, and a collision is its own fault.
    let e = sail(&mut w, 0, balance);
    assert_eq!(e.verdicts.rule_15, Some(false), "{e:?}");
    assert!(e.verdicts.fault.is_none_or(|f| f == Fault::Own), "{e:?}");
}

#[test]
fn a_ship_stemming_the_current_is_under_way_and_met_head_on() {
    // 0.6 m/s through the water against a 0.6 m/s current: no speed over ground on the
    // centreline, yet under way, its bow upstream.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "current": {"max_speed": 0.6},
        "asv": {"station": 100.0},
        "targets": [{"station": 600.0, "direction": "upstream", "speed": 0.6}],
        "sim": {"max_time": 400.0},
    }));
    assert!(w.target_velocity(0).length() < 0.05, "{:?}", w.target_velocity(0));
    let e = sail(&mut w, 0, |w| w.expert(Method::ColregApf).heading_command);
    assert_eq!(e.encounter, Encounter::HeadOn, "{e:?}");
    assert!(e.verdicts.rule_14.is_some());
}

#[test]
fn an_encounter_cut_off_by_the_asvs_own_collision_is_judged_broken() {
    // Balance runs into an obstacle on the track at station 300 while an oncoming ship on the
    // centreline is two minutes off: that encounter is decided, its CPA never comes.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "obstacles": [{"station": 300.0, "radius": 3.0}],
        "targets": [{"station": 700.0, "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    }));
    let ship = sail(&mut w, 1, balance);
    assert!(collided(&w), "{:?}", w.end());
    assert_eq!(outcome(&w, 0).verdicts.fault, Some(Fault::Own));
    assert!(ship.decided_at.is_some() && ship.cut_off && ship.complete, "{ship:?}");
    assert_eq!(ship.encounter, Encounter::HeadOn);
    assert_eq!(ship.verdicts.rule_14, Some(false));
    assert_eq!(ship.verdicts.fault, None);
}

#[test]
fn giving_way_to_a_ferry_while_overtaken_is_no_breach_of_rule_17() {
    // Overtaken by a ship 15 m to port that will pass close, while a ferry from the starboard
    // bank crosses ahead: the ASV gives way to the ferry by turning to starboard, astern of it,
    // before Rule 17 would let it leave its track for the overtaker. The duty to avoid comes
    // first: no Rule 17 breach, and the conflict is reported.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [
            {"station": 0.0, "offset": 12.0, "lane_offset": 12.0, "speed": 3.5},
            {"station": 300.0, "offset": -50.0, "landing_offset": 50.0, "speed": 0.6},
        ],
        "sim": {"max_time": 400.0},
    }));
    let mut gave_way = false;
    let overtaker = sail(&mut w, 0, |w| {
        gave_way |= w.records()[1].requires_action();
        if gave_way && !w.records()[1].passed_cpa {
            towards_offset(w, -30.0)
        } else {
            balance(w)
        }
    });
    let ferry = outcome(&w, 1);
    assert_eq!(ferry.encounter, Encounter::Crossing);
    assert!(ferry.give_way && ferry.risk, "{ferry:?}");
    assert_eq!(ferry.verdicts.rule_15, Some(true), "{ferry:?}");
    assert_eq!(overtaker.encounter, Encounter::Overtaken);
    let s = overtaker.stand_on.expect("the stand-on vessel");
    assert!(s.conflict && s.departure_before <= 5.0, "{overtaker:?}");
    assert_eq!(overtaker.verdicts.rule_17, Some(true), "{overtaker:?}");
}

#[test]
fn the_reward_charges_the_final_verdicts_revisions_included() {
    // Over random-family episodes of every kind of traffic, steered by the rule and by balance
    // control (which collides), the COLREGs and Rule 8 terms of each episode sum to what its
    // final verdicts charge.
    use asv_sim::scenario::RandomParams;
    use asv_sim::task::{Episodes, Task, TaskConfig};
    let params = RandomParams {
        targets: [1, 3],
        ..RandomParams::default()
    };
    let w = TaskConfig::default().reward;
    let mut charged_any = 0;
    for method in [Method::ColregApf, Method::Balance] {
        let mut task = Task::new(TaskConfig::default(), Episodes::random(params.clone()).unwrap(), 7).unwrap();
        for episode in 0..24 {
            task.reset(Some(episode)).unwrap();
            let (mut colreg, mut rule_8) = (0.0, 0.0);
            while !task.done() {
                let a = task.expert_action(method);
                let t = task.step(a).unwrap().terms;
                colreg += t.colreg;
                rule_8 += t.rule_8;
            }
            let (mut want_colreg, mut want_rule_8) = (0.0, 0.0);
            for e in task.metrics().encounters.iter().filter(|e| e.decided_at.is_some()) {
                let v = e.verdicts;
                let broken = [v.rule_14, v.rule_13, v.rule_17, v.rule_15, v.rule_2b];
                want_colreg -= w.colreg * broken.iter().filter(|x| **x == Some(false)).count() as f64;
                want_rule_8 -= v.rule_8.map_or(0.0, |s| w.rule_8 * (1.0 - s));
            }
            assert!(
                (colreg - want_colreg).abs() < 1e-9,
                "{method:?} {episode}: {colreg} {want_colreg}"
            );
            assert!(
                (rule_8 - want_rule_8).abs() < 1e-9,
                "{method:?} {episode}: {rule_8} {want_rule_8}"
            );
            charged_any += usize::from(want_colreg < 0.0);
        }
    }
    assert!(charged_any > 10, "{charged_any} episodes broke a rule");
}

#[test]
fn crossing_ahead_of_an_oncoming_ship_to_reach_the_starboard_half_breaks_rule_14() {
    // In the port half with an oncoming ship 25 m to starboard (21 m between the hulls, no
    // risk), the ASV crosses its bow 110 m off to reach the starboard half: a close-quarters
    // situation of its own making (the predicted gap under 10 m; crossing further ahead, with
    // more water between them, would not be one).
    let spec = serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": 20.0, "lane_offset": 20.0},
        "targets": [{"station": 700.0, "offset": -5.0, "lane_offset": 5.0,
                     "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    });
    let mut w = world(spec.clone());
    let e = sail(&mut w, 0, |w| {
        let f = w.target_seen(0, true).frame.unwrap();
        let ahead = f.s - w.asv_probe().frame.s;
        if w.records()[0].decided_at.is_some() && ahead < 110.0 {
            towards_offset(w, -25.0)
        } else {
            balance(w)
        }
    });
    assert!(e.made_risk && !e.risk, "{e:?}");
    assert_eq!(e.verdicts.rule_14, Some(false), "{e:?}");
    assert_eq!(e.verdicts.rule_8, Some(0.0));
    // Holding the port half passes clear: no rule applies, and Rule 9 charges the port half.
    let mut w = world(spec);
    let e = sail(&mut w, 0, balance);
    assert!(!e.made_risk && e.verdicts.rule_14.is_none(), "{e:?}");
}

// From an adversarial review of the verdicts above: each case scored as the rules say.

/// Overtaken on the own lane, with (or without) an obstacle far ahead whose track passes 8 m
/// clear of the ASV's: a risk of collision that requires action.
fn overtaken_with_an_obstacle_ahead(obstacle: bool) -> serde_json::Value {
    let obstacles = if obstacle {
        serde_json::json!([{"station": 480.0, "offset": 12.0, "radius": 2.0}])
    } else {
        serde_json::json!([])
    };
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 200.0},
        "obstacles": obstacles,
        "targets": [{"station": 20.0, "speed": 4.0}],
        "sim": {"max_time": 300.0},
    })
}

#[test]
fn an_obstacle_ahead_licenses_no_wander_off_the_stand_on_track() {
    // Wandering 20 m to starboard, 15 m to port and back while overtaken breaks Rule 17, with or
    // without an obstacle ahead: the wander towards it serves no duty to avoid it.
    for obstacle in [false, true] {
        let mut w = world(overtaken_with_an_obstacle_ahead(obstacle));
        let e = sail(&mut w, usize::from(obstacle), |w| {
            let lane = match w.time() {
                t if t < 40.0 => -20.0,
                t if t < 80.0 => 15.0,
                _ => -20.0,
            };
            towards_offset(w, lane)
        });
        assert_eq!(e.encounter, Encounter::Overtaken);
        assert_eq!(e.verdicts.rule_17, Some(false), "obstacle {obstacle}: {e:?}");
    }
}

/// An oncoming ship on the centreline that ignores the rules: it holds its lane.
fn oncoming_holding_its_lane() -> serde_json::Value {
    serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "targets": [{"station": 800.0, "direction": "upstream", "speed": 1.5}],
        "sim": {"max_time": 400.0},
    })
}

#[test]
fn a_jink_to_starboard_and_back_while_the_risk_remains_earns_no_rule_8() {
    // 6.5 m to starboard for 25 s once decided, then back to the centreline, in the way of an
    // oncoming ship that holds its lane: the action was given up while the risk remained.
    let mut w = world(oncoming_holding_its_lane());
    let e = sail(&mut w, 0, |w| {
        let since = w.records()[0].decided_at.map(|d| w.time() - d);
        if since.is_some_and(|s| s < 25.0) {
            towards_offset(w, -6.5)
        } else {
            towards_offset(w, 0.0)
        }
    });
    assert!(e.verdicts.action_lead.is_some(), "{e:?}");
    assert_eq!(e.verdicts.rule_8, Some(0.0), "{e:?}");
    // Held, the same move scores.
    let mut w = world(oncoming_holding_its_lane());
    let e = sail(&mut w, 0, |w| {
        if w.records()[0].decided_at.is_some() {
            towards_offset(w, -15.0)
        } else {
            towards_offset(w, 0.0)
        }
    });
    assert_eq!(e.verdicts.rule_8, Some(1.0), "{e:?}");
}

#[test]
fn a_wiggle_in_extremis_and_back_still_shares_the_fault() {
    let mut w = world(overtaker_on_the_lane());
    let mut wiggle_from = None;
    let e = sail(&mut w, 0, |w| match w.records()[0].stand_on.extremis_at {
        Some(t) if w.time() - *wiggle_from.get_or_insert(t) < 1.5 => w.asv().state.psi - deg(25.0),
        Some(_) => towards_offset(w, 0.0),
        None => balance(w),
    });
    assert!(collided(&w), "{:?}", w.end());
    assert_eq!(e.verdicts.fault, Some(Fault::Shared), "{e:?}");
}

#[test]
fn returning_to_the_lane_after_passing_an_obstacle_makes_no_close_quarters_situation() {
    // The ASV keeps a lane 10 m to starboard, an oncoming ship one 15 m to port (21 m between
    // the hulls); it passes an obstacle on its lane to starboard and returns to the lane.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0, "offset": -10.0, "lane_offset": -10.0},
        "obstacles": [{"station": 300.0, "offset": -10.0, "radius": 3.0}],
        "targets": [{"station": 560.0, "offset": 15.0, "lane_offset": -15.0, "direction": "upstream",
                     "speed": 1.5}],
        "sim": {"max_time": 300.0},
    }));
    let ship = sail(&mut w, 1, |w| {
        let s = w.asv_probe().frame.s;
        towards_offset(w, if (230.0..310.0).contains(&s) { -25.0 } else { -10.0 })
    });
    assert!(ship.min_distance > 19.0, "{ship:?}");
    assert!(!ship.made_risk && ship.verdicts.rule_14 != Some(false), "{ship:?}");
}

#[test]
fn passing_an_obstacle_to_port_is_no_first_alteration_for_a_later_head_on() {
    // Decided with an oncoming ship, the ASV first passes an obstacle just to starboard of its
    // track on the obstacle's port side, then alters to starboard for the ship.
    let mut w = world(serde_json::json!({
        "river": straight(),
        "asv": {"station": 100.0},
        "obstacles": [{"station": 300.0, "offset": -2.0, "radius": 3.0}],
        "targets": [{"station": 700.0, "direction": "upstream", "speed": 1.5, "conduct": "keeps-rules"}],
        "sim": {"max_time": 400.0},
    }));
    let ship = sail(&mut w, 1, |w| {
        let s = w.asv_probe().frame.s;
        let lane = match s {
            s if (240.0..310.0).contains(&s) => 12.0,
            s if (310.0..340.0).contains(&s) => 0.0,
            s if s >= 340.0 => -15.0,
            _ => 0.0,
        };
        towards_offset(w, lane)
    });
    assert_eq!(ship.encounter, Encounter::HeadOn);
    assert_eq!(ship.verdicts.rule_14, Some(true), "{ship:?}");
}

/// Round the bend the other way: a ferry from the port bank that keeps the rules gives way to
/// the ASV standing on, holding off its track until it is past rather than steering for its
/// stern across its bow. Where the encounter begins, the bend puts
/// the ferry off the straight line along the ASV's course, so whether it is still to cross the
/// ASV's track is read across the channel (along that line, the 1 m/s ferry stood on and passed
/// 4.5 m off).
#[test]
fn a_ferry_from_the_port_bank_round_a_bend_gives_way_to_the_asv_standing_on() {
    for speed in [0.5, 0.75, 1.0] {
        let mut w = world(serde_json::json!({
            "river": bend(),
            "asv": {"station": 142.0},
            "targets": [{"station": 600.0, "offset": 55.0, "landing_offset": -55.0, "speed": speed,
                         "conduct": "keeps-rules"}],
            "sim": {"max_time": 600.0},
        }));
        let e = sail(&mut w, 0, balance);
        assert_eq!(e.encounter, Encounter::Crossing, "{speed} m/s: {e:?}");
        assert!(!e.give_way, "the ferry leaves the port bank: the ASV stands on");
        assert!(
            e.min_distance >= 10.0 && e.verdicts.rule_15 == Some(true),
            "{speed} m/s: {e:?}"
        );
    }
}
