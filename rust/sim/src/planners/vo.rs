//! `vo`: a COLREGs-constrained velocity-obstacle heading planner, in the manner of Y. Kuwata,
//! M. T. Wolf, D. Zarzhitsky and T. L. Huntsberger, "Safe maritime autonomous navigation with
//! COLREGS, using velocity obstacles", IEEE Journal of Oceanic Engineering 39(1): 110–119, 2014.
//!
//! Every control step, for candidate headings `θ` at [`HEADING_STEP`] about the balance heading
//! `ψ_b` (within ±[`HEADING_SPAN`]), at the vessel's present speed:
//! - **velocity obstacles**: `θ` is inadmissible if, at constant velocities, the hulls of the
//!   vessel and some contact come within `d_0` of each other within [`HORIZON`];
//! - **COLREGs**: against a contact the two are closing on with risk of collision (closest
//!   approach within [`HORIZON`] and nearer than `d_0 +` [`RISK_MARGIN`]), `θ` is inadmissible if
//!   it passes a head-on contact (opposite directions along the channel) on the wrong side — the
//!   contact not on the vessel's port side at the closest approach (Rule 14) — or crosses ahead of
//!   a crossing contact on the vessel's starboard side (Rule 15);
//! - **banks**: `θ` is inadmissible if sailing it for [`BANK_HORIZON`] would take the hull within
//!   `d_0` of a bank, the lateral displacement `u sin(θ − channel heading)` against the present
//!   bank distances (the river frame's reading of the banks).
//!
//! The planner takes the admissible heading nearest `ψ_b` (ties to starboard). With none
//! admissible it drops the COLREGs constraints; with none still, it takes a heading clear of the
//! banks whose first contact is latest, and reports `unavoidable`. A heading that opens the range
//! to a contact already within `d_0` is admissible against it. The heading change is saturated to `max_turn` per step.
//! Contacts are classified against the channel heading, not by open-water bow sectors.
//!
//! The constants below are all of this planner's parameters; the constraints' form is Kuwata et
//! al.'s, the horizons and margins this project's, sized for a river reach.

use super::balance::balance_turn;
pub use super::constraints::{HORIZON, RISK_MARGIN};
use super::constraints::{approach, breaks_colregs, clear_of_banks};
use super::types::{ApfParams, Decision, ObstacleView, OwnShip};
use crate::geom::{unit, wrap_angle};

/// Look-ahead for the banks, s.
pub const BANK_HORIZON: f64 = 15.0;
/// Spacing of the candidate headings, rad (5°).
pub const HEADING_STEP: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Candidate headings reach this far either side of the balance heading, rad (60°).
pub const HEADING_SPAN: f64 = 60.0 * std::f64::consts::PI / 180.0;
/// Number of candidate headings: `ψ_b` and [`HEADING_SPAN`] / [`HEADING_STEP`] either side.
const CANDIDATES: usize = 2 * 12 + 1;

/// One planning step of `vo` for `own`, whose channel heading (in its own direction of travel) is
/// `channel`, among `obstacles`.
pub fn plan_vo(p: &ApfParams, own: &OwnShip, channel: f64, obstacles: &[ObstacleView]) -> Decision {
    let bal = balance_turn(p, own);
    let psi_b = own.heading + bal;
    let speed = own.velocity.length();
    let along = unit(channel);
    // Candidates nearest first, starboard before port at equal distance.
    let candidates = (0..CANDIDATES).map(|k| {
        let d = k.div_ceil(2) as f64 * HEADING_STEP;
        if k % 2 == 1 { psi_b - d } else { psi_b + d }
    });
    // (admissible, clear of the banks, time of the first contact) of heading `theta`.
    let judge = |theta: f64, colregs: bool| -> (bool, bool, f64) {
        let v = unit(theta) * speed;
        let banks = clear_of_banks(p, own, channel, theta, BANK_HORIZON);
        let mut ok = banks;
        let mut first = f64::INFINITY;
        for ob in obstacles {
            let rel = ob.position - own.position;
            let (_, _, hit) = approach(rel, ob.velocity - v, own.radius + ob.radius, p.d_0, HORIZON);
            if let Some(t) = hit {
                ok = false;
                first = first.min(t);
            }
            if colregs && breaks_colregs(p, own, along, theta, ob) {
                ok = false;
            }
        }
        (ok, banks, first)
    };
    let chosen = candidates
        .clone()
        .find(|t| judge(*t, true).0)
        .or_else(|| candidates.clone().find(|t| judge(*t, false).0));
    let (theta, unavoidable) = match chosen {
        Some(t) => (t, false),
        None => {
            // Clear of the banks before anything, then the latest first contact.
            let key = |t: f64| {
                let (_, banks, first) = judge(t, false);
                (banks, first)
            };
            let (latest, _) = candidates.fold((psi_b, key(psi_b)), |best, t| {
                let kt = key(t);
                if kt > best.1 { (t, kt) } else { best }
            });
            (latest, true)
        }
    };
    let turn = wrap_angle(theta - own.heading).clamp(-p.max_turn, p.max_turn);
    Decision {
        heading_command: own.heading + turn,
        turn,
        balance_turn: bal,
        offset: theta - psi_b,
        unavoidable,
    }
}
