//! `sbmpc`: scenario-based model predictive control, in the manner of T. A. Johansen, T. Perez
//! and A. Cristofaro, "Ship collision avoidance and COLREGS compliance using simulation-based
//! control behavior selection with predictive hazard assessment", IEEE Transactions on
//! Intelligent Transportation Systems 17(12): 3407–3422, 2016.
//!
//! Every control step, each of a fixed set of course offsets `χ` (the paper's −90° … 90° in 15°
//! steps) about the balance heading `ψ_b` is simulated ahead over [`HORIZON`], sampled every
//! [`SAMPLE`], against constant-velocity predictions of every contact, at the vessel's present
//! speed (its speed is not a control here). Each scenario costs
//!
//! `H(χ) = max_i max_t [ C_i R_i(t) + κ μ_i ] + f(χ)`,
//!
//! - `R_i(t) = (d_safe / d_i(t))^q / t^p` while the gap `d_i(t)` between the hulls is within
//!   `d_safe = d_0 +` [`SAFE_MARGIN`] (p = [`P`], q = [`Q`]), and `C_i = K_COLL |v − v_i|²`;
//! - `μ_i = 1` where the scenario breaks Rule 14 or 15 towards contact `i` (the test `vo` uses,
//!   [`super::vo`]), weighted `κ =` [`KAPPA`];
//! - `f(χ) = k χ²`, with `k =` [`K_STARBOARD`] for a starboard offset and [`K_PORT`] for a port
//!   one, so that a starboard alteration is preferred, as Rules 14–17 ask;
//!
//! and a scenario that would take the hull within `d_0` of a bank within [`BANK_HORIZON`] is not
//! taken while any other is clear of the banks (the bank test `vo` uses): grounding ranks before
//! every other cost. The cheapest is applied, saturated to `max_turn` per step; `unavoidable`
//! says the chosen scenario meets a contact or runs within `d_0` of a bank (where the channel is
//! narrower than the hull plus `d_0` each side, every scenario does, and the contacts and the
//! deviation alone decide).
//!
//! The cost's form is the paper's; its horizons and weights (the constants below, all of this
//! planner's parameters) are this project's, sized for a river reach a few tens of metres wide
//! sailed at 2–3 m/s, where the paper's are for open water.

use super::balance::balance_turn;
use super::constraints::{breaks_colregs, clear_of_banks};
use super::types::{ApfParams, Decision, ObstacleView, OwnShip};
use crate::geom::unit;

/// Look-ahead of each scenario, s.
pub const HORIZON: f64 = 60.0;
/// Sampling of each scenario, s.
pub const SAMPLE: f64 = 2.0;
/// Look-ahead for the banks, s.
pub const BANK_HORIZON: f64 = 15.0;
/// The safety distance `d_safe` is `d_0` plus this, m.
pub const SAFE_MARGIN: f64 = 15.0;
/// Exponents of the collision risk's time and distance factors (Johansen et al.'s p and q).
pub const P: f64 = 1.0;
pub const Q: f64 = 4.0;
/// Collision cost per (m/s)² of relative speed.
pub const K_COLL: f64 = 0.5;
/// Cost of breaking Rule 14 or 15 towards one contact.
pub const KAPPA: f64 = 3.0;
/// Deviation cost per rad² of a starboard offset and of a port one.
pub const K_STARBOARD: f64 = 1.0;
pub const K_PORT: f64 = 2.0;
/// The course offsets, degrees.
pub const OFFSETS_DEG: [f64; 13] = [
    -90.0, -75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0,
];

/// One planning step of `sbmpc` for `own`, whose channel heading (in its own direction of
/// travel) is `channel`, among `obstacles`.
pub fn plan_sbmpc(p: &ApfParams, own: &OwnShip, channel: f64, obstacles: &[ObstacleView]) -> Decision {
    let bal = balance_turn(p, own);
    let psi_b = own.heading + bal;
    let speed = own.velocity.length();
    let along = unit(channel);
    let d_safe = p.d_0 + SAFE_MARGIN;
    let steps = (HORIZON / SAMPLE).round() as usize;
    // (into a bank, cost, whether it meets a contact, offset), cheapest so far: a scenario clear
    // of the banks before any that is not, then by cost.
    let mut best: Option<(bool, f64, bool, f64)> = None;
    for chi in OFFSETS_DEG.map(f64::to_radians) {
        let theta = psi_b + chi;
        let grounds = !clear_of_banks(p, own, channel, theta, BANK_HORIZON);
        if best.is_some_and(|(g, ..)| grounds && !g) {
            continue;
        }
        let v = unit(theta) * speed;
        let mut hazard: f64 = 0.0;
        let mut meets = false;
        for ob in obstacles {
            let rel = ob.position - own.position;
            let v_rel = ob.velocity - v;
            let radii = own.radius + ob.radius;
            let cost = K_COLL * v_rel.length_squared();
            let mut risk: f64 = 0.0;
            for k in 1..=steps {
                let t = k as f64 * SAMPLE;
                let gap = (rel + v_rel * t).length() - radii;
                meets |= gap <= 0.0;
                if gap <= d_safe {
                    risk = risk.max((d_safe / gap.max(0.1)).powf(Q) / t.powf(P));
                }
            }
            let colregs = if breaks_colregs(p, own, along, theta, ob) {
                KAPPA
            } else {
                0.0
            };
            hazard = hazard.max(cost * risk + colregs);
        }
        let k = if chi < 0.0 { K_STARBOARD } else { K_PORT };
        let total = hazard + k * chi * chi;
        if best.is_none_or(|(g, c, ..)| (g && !grounds) || total < c) {
            best = Some((grounds, total, meets, chi));
        }
    }
    let (grounds, _, meets, chi) = best.expect("OFFSETS_DEG is not empty");
    let unavoidable = grounds || meets;
    let turn = crate::geom::wrap_angle(psi_b + chi - own.heading).clamp(-p.max_turn, p.max_turn);
    Decision {
        heading_command: own.heading + turn,
        turn,
        balance_turn: bal,
        offset: chi,
        unavoidable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    #[test]
    fn in_a_channel_too_narrow_for_every_scenario_the_contacts_still_decide() {
        let p = ApfParams::default();
        // 12.5 m of water: hull plus d_0 each side does not fit, so every scenario is "into a
        // bank"; the port bank is a little farther.
        let own = OwnShip {
            position: Vec2::ZERO,
            velocity: Vec2::new(2.5, 0.0),
            heading: 0.0,
            radius: 2.0,
            d_left: 6.5,
            d_right: 6.0,
            d_rate: 0.0,
            lane_offset: 0.0,
            channel_heading: 0.0,
            d_astern: f64::INFINITY,
        };
        assert!(
            OFFSETS_DEG
                .iter()
                .all(|c| !clear_of_banks(&p, &own, 0.0, c.to_radians(), BANK_HORIZON))
        );
        let alone = plan_sbmpc(&p, &own, 0.0, &[]);
        assert!(alone.unavoidable && alone.offset == 0.0, "{alone:?}");
        // An oncoming ship a little to port: pass it port to port, not into it.
        let ship = ObstacleView {
            position: Vec2::new(80.0, 2.0),
            velocity: Vec2::new(-1.5, 0.0),
            radius: 2.0,
            starboard_blocked: false,
        };
        let d = plan_sbmpc(&p, &own, 0.0, &[ship]);
        assert!(d.offset < 0.0, "{d:?}");
        assert!(!breaks_colregs(&p, &own, Vec2::new(1.0, 0.0), d.offset, &ship));
    }
}
