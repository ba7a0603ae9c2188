//! Frames that explain themselves: each ship drawn in the colour of its duty towards the ASV,
//! the rays only when the observation has them, the panels of text, and the encounter labels
//! saying what the rules ask and, once judged, the verdict.

use asv_sim::colreg::{Duty, EncounterRecord};
use asv_sim::planners::Method;
use asv_sim::render::{encounter_label, palette, render};
use asv_sim::scenario::Scenario;
use asv_sim::task::{Episodes, Task, TaskConfig};

fn task(name: &str, rays: usize) -> Task {
    let config = TaskConfig {
        rays,
        ..TaskConfig::default()
    };
    Task::new(config, Episodes::fixed(Scenario::builtin(name).unwrap()).unwrap(), 0).unwrap()
}

/// Sails the expert until `until` holds of the target ship's encounter record (or the end).
fn sail_until(task: &mut Task, until: impl Fn(&EncounterRecord) -> bool) {
    while !task.done() && !task.world().records().last().is_some_and(&until) {
        let a = task.expert_action(Method::ColregApf);
        task.step(a).unwrap();
    }
    assert!(!task.done(), "the episode ended first");
}

/// Pixels of exactly `colour` in a 640 × 480 RGB frame, the legend's corner (bottom left) apart.
fn count(frame: &[u8], colour: palette::Swatch) -> usize {
    frame
        .chunks_exact(3)
        .enumerate()
        .filter(|(i, px)| !(i % 640 < 240 && i / 640 > 330) && *px == colour.rgb)
        .count()
}

#[test]
fn a_ship_is_drawn_in_the_colour_of_its_duty_towards_the_asv() {
    // Head-on, the other ship must give way as well; the ship the ASV overtakes stands on.
    for (scenario, duty, colour) in [
        ("paper-head-on", Duty::GiveWay, palette::GIVE_WAY),
        ("paper-overtaking", Duty::StandOn, palette::STAND_ON),
    ] {
        let mut t = task(scenario, 0);
        let before = render(&t, 640, 480, 400.0).unwrap();
        assert_eq!(count(&before, colour), 0, "{scenario}: no duty before the decision");
        sail_until(&mut t, |r| r.decided_at.is_some());
        assert_eq!(t.world().records().last().unwrap().other_duty(), duty, "{scenario}");
        // Near enough to be on screen.
        sail_until(&mut t, |r| r.gap < 100.0);
        assert_eq!(t.world().records().last().unwrap().other_duty(), duty, "{scenario}");
        let frame = render(&t, 640, 480, 400.0).unwrap();
        assert!(
            count(&frame, colour) > 20,
            "{scenario}: the ship is filled with its duty's colour"
        );
        // Once passed, the encounter asks nothing more of the ship.
        sail_until(&mut t, |r| r.passed_cpa);
        assert_eq!(t.world().records().last().unwrap().other_duty(), Duty::None);
    }
}

#[test]
fn rays_are_drawn_only_when_the_observation_has_them() {
    let with = render(&task("paper-head-on", 9), 640, 480, 200.0).unwrap();
    let without = render(&task("paper-head-on", 0), 640, 480, 200.0).unwrap();
    assert!(count(&with, palette::RAY) > 100);
    assert_eq!(count(&without, palette::RAY), 0);
}

#[test]
fn the_clock_scale_bar_and_legend_are_written_and_small_frames_drop_the_legend() {
    let t = task("paper-head-on", 0);
    let frame = render(&t, 640, 480, 200.0).unwrap();
    let ink_in = |x0: usize, x1: usize, y0: usize, y1: usize, w: usize| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (y * w + x) * 3))
            .filter(|&i| frame[i..i + 3] == palette::INK.rgb)
            .count()
    };
    assert!(ink_in(0, 200, 0, 40, 640) > 50, "the clock, top left");
    assert!(ink_in(540, 640, 440, 480, 640) > 20, "the scale bar, bottom right");
    assert!(ink_in(0, 220, 360, 480, 640) > 200, "the legend, bottom left");
    let no_duty = |f: &[u8]| f.chunks_exact(3).filter(|px| *px == palette::NO_DUTY.rgb).count();
    assert!(no_duty(&frame) > 0, "the legend's swatch of a ship without duty");
    let small = render(&t, 200, 150, 200.0).unwrap();
    assert_eq!(
        no_duty(&small),
        0,
        "no legend (nor a ship without duty) on a 200 × 150 frame"
    );
}

#[test]
fn an_encounter_label_says_what_the_rule_asks_and_then_the_verdict() {
    let mut t = task("paper-head-on", 0);
    let d_0 = t.world().planner_params().d_0;
    assert_eq!(
        encounter_label(t.world().records().last().unwrap(), d_0),
        None,
        "not decided"
    );
    sail_until(&mut t, |r| r.decided_at.is_some());
    let (live, colour) = encounter_label(t.world().records().last().unwrap(), d_0).unwrap();
    assert!(live.starts_with("head-on R14: give way"), "{live}");
    assert_eq!(colour, palette::INK);
    sail_until(&mut t, EncounterRecord::complete);
    let record = t.world().records().last().unwrap();
    let (judged, colour) = encounter_label(record, d_0).unwrap();
    let expected = match record.verdicts(d_0).rule_14 {
        Some(true) => ("head-on R14 kept", palette::KEPT),
        Some(false) => ("head-on R14 broken", palette::BROKEN),
        None => ("head-on R14 no risk", palette::INK),
    };
    assert_eq!((judged.as_str(), colour), expected);
}
