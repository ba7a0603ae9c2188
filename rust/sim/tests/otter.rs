//! The Otter against Fossen's own `otter.py` (tests/data/otter/reference.py says how its time
//! histories were made): the same open-loop propeller commands, the standard manoeuvres'
//! measures compared within stated tolerances — tight against `otter.py` restricted to the
//! horizontal plane (the model implemented: only the integrators differ), looser against the
//! full 6-DOF `otter.py` (what holding heave, roll and pitch at rest costs).
//!
//! `cargo test --release -p asv-sim --test otter -- --nocapture` prints the table of
//! docs/vessels.md.

use asv_sim::geom::Vec2;
use asv_sim::vessel::{Otter, VesselState};
use std::path::Path;

/// One sample: t, x, y, psi, u, v, r, n_port, n_starboard.
type Row = [f64; 9];

const APPROACH: f64 = 60.0;
const DT: f64 = 0.1;

fn reference(name: &str) -> Vec<Row> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/otter/{name}.csv"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
            std::array::from_fn(|i| v[i])
        })
        .collect()
}

/// The manoeuvre `name` sailed by the project's Otter at the environment's physics step, with
/// the commands of reference.py.
fn sail(name: &str) -> Vec<Row> {
    let mut otter = Otter::default();
    let full = otter.propellers.n_max;
    let duration = match name {
        "turn" => 120.0,
        "stop" => 30.0,
        _ => 90.0,
    };
    let mut s = VesselState::default();
    let mut sign = 1.0;
    let mut rows = Vec::new();
    let steps = ((APPROACH + duration) / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let n = if t < APPROACH - 1e-9 {
            if name == "turn" || name == "stop" {
                [full, full]
            } else {
                [0.8 * full, 0.8 * full]
            }
        } else if name == "turn" {
            [full, 0.8 * full]
        } else if name == "stop" {
            [otter.propellers.n_min; 2]
        } else {
            let limit = (if name == "zigzag10" { 10.0f64 } else { 20.0 }).to_radians();
            if sign > 0.0 && s.psi <= -limit {
                sign = -1.0;
            } else if sign < 0.0 && s.psi >= limit {
                sign = 1.0;
            }
            [0.8 * full + sign * 0.2 * full, 0.8 * full - sign * 0.2 * full]
        };
        rows.push([t, s.x, s.y, s.psi, s.u, s.v, s.r, n[0], n[1]]);
        if k < steps {
            s = otter.advance_revs(&s, n, Vec2::ZERO, DT);
        }
    }
    rows
}

/// Writes a history where docs/img/otter.py plots it from (`target/tmp/otter/`).
fn write_history(name: &str, rows: &[Row]) {
    let folder = Path::new(env!("CARGO_TARGET_TMPDIR")).join("otter");
    std::fs::create_dir_all(&folder).unwrap();
    let mut text = String::from("t,x,y,psi,u,v,r,n_port,n_starboard\n");
    for r in rows {
        text += &r.map(|x| x.to_string()).join(",");
        text.push('\n');
    }
    std::fs::write(folder.join(format!("{name}.csv")), text).unwrap();
}

/// The measures of a manoeuvre, by name, in the units printed.
fn measures(name: &str, rows: &[Row]) -> Vec<(&'static str, f64)> {
    let start = rows.iter().position(|r| r[0] >= APPROACH - 1e-9).unwrap();
    let at = &rows[start];
    let after = &rows[start..];
    let approach_speed = ("approach speed, m/s", at[4]);
    match name {
        "turn" => {
            // Advance and transfer at 90° of heading change, tactical diameter at 180°.
            let turned = |deg: f64| after.iter().find(|r| (r[3] - at[3]).abs() >= deg.to_radians()).unwrap();
            let (q, h) = (turned(90.0), turned(180.0));
            let last = &rows[rows.len() - 200..];
            let mean = |i: usize| last.iter().map(|r| r[i]).sum::<f64>() / last.len() as f64;
            vec![
                approach_speed,
                ("advance, m", q[1] - at[1]),
                ("transfer, m", (q[2] - at[2]).abs()),
                ("tactical diameter, m", (h[2] - at[2]).abs()),
                ("speed in the turn, m/s", mean(4).hypot(mean(5))),
                ("yaw rate in the turn, °/s", mean(6).abs().to_degrees()),
                ("drift angle, °", mean(5).atan2(mean(4)).to_degrees()),
            ]
        }
        "stop" => {
            let stopped = after.iter().find(|r| r[4] <= 0.0).unwrap();
            vec![
                approach_speed,
                ("head reach, m", stopped[1] - at[1]),
                ("time to stop, s", stopped[0] - at[0]),
            ]
        }
        _ => {
            // Overshoots: the heading's excursion beyond the limit after each switch.
            let limit = if name == "zigzag10" { 10.0 } else { 20.0 };
            let mut overshoots = Vec::new();
            let mut peak = 0.0f64;
            let mut side = -1.0;
            for r in after {
                let h = r[3].to_degrees();
                if side * h > peak {
                    peak = side * h;
                }
                // The turn back has begun once the heading crosses zero the other way.
                if side * h < 0.0 && peak > 0.0 {
                    overshoots.push(peak - limit);
                    peak = 0.0;
                    side = -side;
                }
            }
            let first_switch = after.iter().find(|r| r[7] < r[8]).unwrap()[0] - at[0];
            vec![
                approach_speed,
                ("time to the first switch, s", first_switch),
                ("first overshoot, °", overshoots[0]),
                ("second overshoot, °", overshoots[1]),
            ]
        }
    }
}

/// RMS differences of heading (°), surge and sway (m/s) and yaw rate (°/s) over the samples
/// both histories hold.
fn histories(a: &[Row], b: &[Row]) -> [f64; 4] {
    let n = a.len().min(b.len()) as f64;
    let rms = |i: usize, k: f64| (a.iter().zip(b).map(|(x, y)| ((x[i] - y[i]) * k).powi(2)).sum::<f64>() / n).sqrt();
    [
        rms(3, 57.29577951308232),
        rms(4, 1.0),
        rms(5, 1.0),
        rms(6, 57.29577951308232),
    ]
}

/// Relative tolerance on each measure against the planar reference, and against the 6-DOF one.
fn tolerance(measure: &str) -> (f64, f64) {
    match measure {
        m if m.contains("overshoot") => (0.05, 0.2),
        m if m.contains("yaw rate") || m.contains("drift") => (0.02, 0.12),
        m if m.contains("speed") => (0.01, 0.06),
        _ => (0.02, 0.12),
    }
}

#[test]
fn the_otter_sails_the_standard_manoeuvres_as_fossens_otter_does() {
    println!("| manoeuvre | measure | this project | otter.py, planar | otter.py, 6-DOF |");
    println!("|---|---|---|---|---|");
    let mut failures = Vec::new();
    for name in ["turn", "zigzag10", "zigzag20", "stop"] {
        let ours = sail(name);
        write_history(name, &ours);
        let (planar, full) = (reference(&format!("{name}-3dof")), reference(&format!("{name}-6dof")));
        assert_eq!(ours.len(), planar.len(), "{name}: the same samples");
        let m = measures(name, &ours);
        let (mp, mf) = (measures(name, &planar), measures(name, &full));
        for ((key, value), ((_, p), (_, f))) in m.iter().zip(mp.iter().zip(&mf)) {
            println!("| {name} | {key} | {value:.3} | {p:.3} | {f:.3} |");
            let (tight, loose) = tolerance(key);
            // Overshoots are small angles: their tolerance is relative with a floor of 0.2°.
            let within =
                |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs() + if key.contains('°') { 0.2 } else { 1e-3 };
            if !within(*value, *p, tight) {
                failures.push(format!("{name} {key}: {value:.4} vs the planar otter.py's {p:.4}"));
            }
            if !within(*value, *f, loose) {
                failures.push(format!("{name} {key}: {value:.4} vs the 6-DOF otter.py's {f:.4}"));
            }
        }
        let [psi, u, v, r] = histories(&ours, &planar);
        println!(
            "| {name} | RMS against the planar otter.py: ψ {psi:.3}°, u {u:.4} m/s, v {v:.4} m/s, r {r:.3}°/s | | | |"
        );
        if psi > 1.0 || u > 0.02 || v > 0.01 || r > 0.2 {
            failures.push(format!(
                "{name}: time histories apart from the planar otter.py's: {psi} {u} {v} {r}"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_otter_matrices_are_otter_py_s() {
    let o = Otter::default();
    // otter.py's M and D, their surge, sway and yaw rows and columns (printed from otter()).
    let m = [[85.5, 0.0, 0.0], [0.0, 162.5, 12.25], [0.0, 12.25, 42.6514502]];
    for (i, row) in m.iter().enumerate() {
        for (j, want) in row.iter().enumerate() {
            assert!(
                (o.hull.m[(i, j)] - want).abs() < 1e-6,
                "M[{i}][{j}] = {}",
                o.hull.m[(i, j)]
            );
        }
    }
    let d = [77.55443235, 162.5, 42.6514502];
    for (k, want) in d.iter().enumerate() {
        assert!((o.hull.damping[k] - want).abs() < 1e-6, "D[{k}]");
    }
    assert!((o.propellers.n_max - 103.93086427398005).abs() < 1e-9);
    assert!((o.propellers.n_min + 101.73666550381692).abs() < 1e-9);
}

#[test]
fn the_first_order_nomoto_model_is_the_otter_s_yaw_response_identified_by_a_step() {
    use asv_sim::vessel::{ControlInput, Nomoto};
    // A step of the yaw-rate demand from straight running, at the ASV's speed and slower: the
    // Otter's yaw rate settles at the demand (K = 1) with a time constant near 1 s, the default
    // Nomoto model's K and T.
    let nomoto = Nomoto::default();
    for (speed, step_deg) in [(2.5, 5.0), (2.5, 10.0), (1.5, 10.0)] {
        let mut otter = Otter::default().cruising(speed);
        let mut s = VesselState {
            u: speed,
            ..VesselState::default()
        };
        let input = ControlInput {
            delta: f64::to_radians(step_deg),
            surge: speed,
        };
        let dt = 0.01;
        let mut history = vec![(0.0, 0.0)];
        for k in 1..=2000 {
            s = otter.advance(&s, &input, Vec2::ZERO, dt);
            history.push((k as f64 * dt, s.r));
        }
        let settled = history.last().unwrap().1;
        let gain = settled / input.delta;
        let time_constant = history
            .iter()
            .find(|(_, r)| *r >= (1.0 - (-1.0f64).exp()) * settled)
            .unwrap()
            .0;
        println!("step {step_deg}°/s at {speed} m/s: K = {gain:.4}, T = {time_constant:.2} s");
        assert!((gain - nomoto.gain).abs() < 0.01, "K = {gain}");
        // Measured: 0.88 s, 0.93 s and 1.08 s (the sway's coupling to the yaw shifts it).
        assert!(
            (time_constant - nomoto.time_constant).abs() < 0.15,
            "T = {time_constant} s"
        );
    }
}

/// The Otter's yaw-rate response to a demand step at `speed`, every `dt` for `seconds`.
fn otter_step(speed: f64, delta: f64, dt: f64, seconds: f64) -> Vec<f64> {
    use asv_sim::vessel::ControlInput;
    let mut otter = Otter::default().cruising(speed);
    let mut s = VesselState {
        u: speed,
        ..VesselState::default()
    };
    let input = ControlInput { delta, surge: speed };
    let mut out = vec![0.0];
    for _ in 0..(seconds / dt).round() as usize {
        s = otter.advance(&s, &input, Vec2::ZERO, dt);
        out.push(s.r);
    }
    out
}

#[test]
fn the_second_order_nomoto_model_follows_the_otter_s_yaw_closer_than_the_first() {
    use asv_sim::vessel::{Bearing, Nomoto, Nomoto2};
    let n2 = Nomoto2::default();
    let (w, zeta) = n2.frequency_and_damping();
    println!(
        "identified at 2.5 m/s: K = {:.4}, T1 T2 = {:.3} s², T1 + T2 = {:.3} s, T3 = {:.3} s \
         (natural frequency {w:.3} rad/s, damping ratio {zeta:.3})",
        n2.gain, n2.t1_t2, n2.t1_plus_t2, n2.t3
    );
    // The yaw-rate loop holds the gain at 1; the sway leaves a well-damped complex pair.
    assert!((n2.gain - 1.0).abs() < 1e-6 && (0.5..1.0).contains(&zeta), "{n2:?}");
    let (dt, delta) = (0.1, 5f64.to_radians());
    let otter = otter_step(2.5, delta, dt, 10.0);
    // Each Nomoto model under the same held demand, stepped as the environment steps it.
    let n1 = Nomoto::default();
    let (mut s1, mut s2, mut m2) = (VesselState::default(), VesselState::default(), n2);
    let (mut b1, mut b2) = (Bearing::of(0.0), Bearing::of(0.0));
    let (mut e1, mut e2) = (0.0, 0.0);
    for r in &otter[1..] {
        (s1, b1) = n1.advance(&s1, b1, delta, Vec2::ZERO, dt, n1.decay(dt));
        (s2, b2) = m2.advance(&s2, b2, delta, Vec2::ZERO, dt);
        e1 += (s1.r - r).powi(2);
        e2 += (s2.r - r).powi(2);
    }
    let n = (otter.len() - 1) as f64;
    let (e1, e2) = ((e1 / n).sqrt() / delta, (e2 / n).sqrt() / delta);
    println!("RMS yaw-rate error over 10 s, in units of the step: first order {e1:.4}, second order {e2:.4}");
    // Measured: 0.121 and 0.069 (the shafts' 0.1 s lag, left out of the identification, is most
    // of what remains).
    assert!(e2 < 0.7 * e1 && e2 < 0.1, "{e2} vs {e1}");
    // Both settle at the demand, as the Otter does.
    assert!((s2.r - delta).abs() < 1e-3 * delta && (s1.r - delta).abs() < 1e-3 * delta);
}
