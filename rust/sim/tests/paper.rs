//! The source paper's outcomes (docs/design.md §1), reproduced by the built-in scenarios.

use asv_sim::colreg::{Encounter, Side};
use asv_sim::planners::Method;
use asv_sim::scenario::Scenario;
use asv_sim::world::{EndReason, Thing, World};

fn run(name: &str, method: Method) -> World {
    let mut s = Scenario::builtin(name).unwrap();
    s.sim.record = true;
    let mut w = s.build().unwrap();
    w.run(method).unwrap();
    w
}

fn describe(w: &World) -> String {
    let mut out = format!("end {:?} at {:.1} s;", w.end().unwrap(), w.time());
    for (thing, r) in w.encounters() {
        out += &format!(
            " {}: {:?} evaded {:?} min {:.2} m at {:.1} s;",
            thing.label(),
            r.encounter_type(),
            r.evaded_to(),
            r.min_distance,
            r.cpa_time
        );
    }
    out
}

fn side(w: &World, thing: Thing) -> Side {
    w.encounters()
        .into_iter()
        .find(|(t, _)| *t == thing)
        .unwrap()
        .1
        .evaded_to()
}

#[test]
fn colreg_apf_evades_everything_to_starboard() {
    let d_0 = asv_sim::planners::ApfParams::default().d_0;
    // The Rule 2(b) variant too: the paper's obstacle leaves its starboard passage open.
    for (name, method) in [
        ("paper-overtaking", Method::ColregApf),
        ("paper-head-on", Method::ColregApf),
        ("paper-overtaking", Method::ColregApfR2),
        ("paper-head-on", Method::ColregApfR2),
    ] {
        let w = run(name, method);
        let info = describe(&w);
        assert!(
            matches!(w.end(), Some(EndReason::TargetCollision { .. })),
            "{name}: {info}"
        );
        for (_, r) in w.encounters() {
            assert_eq!(r.evaded_to(), Side::Starboard, "{name}: {info}");
            assert!(r.min_distance >= d_0, "{name}: {info}");
        }
    }
}

#[test]
fn gecui_apf_evades_as_in_the_paper() {
    let w = run("paper-overtaking", Method::GecuiApf);
    let info = describe(&w);
    assert!(matches!(w.end(), Some(EndReason::TargetCollision { .. })), "{info}");
    assert_eq!(side(&w, Thing::Obstacle(0)), Side::Port, "{info}");
    assert_eq!(side(&w, Thing::Target(0)), Side::Port, "{info}");
    let w = run("paper-head-on", Method::GecuiApf);
    let info = describe(&w);
    assert!(matches!(w.end(), Some(EndReason::TargetCollision { .. })), "{info}");
    assert_eq!(side(&w, Thing::Obstacle(0)), Side::Port, "{info}");
}

#[test]
fn encounter_types_match_the_scenarios() {
    let w = run("paper-overtaking", Method::ColregApf);
    let e: Vec<_> = w.encounters().into_iter().map(|(_, r)| r.encounter_type()).collect();
    assert_eq!(e, vec![Encounter::Static, Encounter::Overtaking], "{}", describe(&w));
    let w = run("paper-head-on", Method::ColregApf);
    let e: Vec<_> = w.encounters().into_iter().map(|(_, r)| r.encounter_type()).collect();
    assert_eq!(e, vec![Encounter::Static, Encounter::HeadOn], "{}", describe(&w));
}

#[test]
fn free_run_tracks_worse_on_the_bends() {
    let w = run("paper-free", Method::Balance);
    assert_eq!(w.end(), Some(EndReason::EndOfReach), "{}", describe(&w));
    let tr = w.trajectory().unwrap();
    let rms = |lo, hi| tr.rms_offset_over_x(lo, hi).unwrap();
    let (a, b, c) = (rms(0.0, 400.0), rms(400.0, 800.0), rms(800.0, 1000.0));
    assert!(a > b && c > b, "RMS {a:.2} / {b:.2} / {c:.2}");
}

#[test]
fn same_scenario_same_trajectory_bit_for_bit() {
    let a = run("paper-head-on", Method::ColregApf);
    let b = run("paper-head-on", Method::ColregApf);
    assert_eq!(a.trajectory(), b.trajectory());
}
