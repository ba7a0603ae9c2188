//! The source paper's planners: balance control, the static repulsion of eq. 1 (Khatib-style),
//! Ge & Cui's velocity-aware repulsion (eqs. 4–6), the combined heading law (eq. 9) and the
//! COLREGs-compliant law (eq. 10), with the corrections of docs/design.md §2.
//!
//! All planners are stateless functions of the present state, so an expert policy built on them
//! gives the same action whether it runs in one world or a batch.
//!
//! [`plan`] dispatches to the potential fields of [`apf`] and to the two planners that are not
//! potential fields: the COLREGs-constrained velocity obstacles of [`vo`] and the scenario-based
//! MPC of [`sbmpc`]. The layers import downwards only: [`types`] and [`balance`] below
//! everything, [`constraints`] (the bank and COLREGs tests `vo` and `sbmpc` share) below those two,
//! and this module's dispatch on top.
//!
//! The heading law, every control step:
//! 1. balance control, a PD law on the bank distances:
//!    `Δψ_bal = K_ott (D_L − D_R + 2 o) + K_dott d(D_L − D_R)/dt`, with `o` the lane offset
//!    (positive to port), so `D_L > D_R` turns left, back towards the lane;
//! 2. the balance heading `ψ_b = ψ + Δψ_bal` and the resultant force
//!    `F = K_a (cos ψ_b, sin ψ_b) + Σ F_rep` (eq. 3 with balance control as the attraction);
//! 3. the offset `α = angle(F) − ψ_b` in (−π, π] is the paper's `angle(F_rep)` (eq. 9);
//! 4. the heading change is `Δψ_bal + α` (Khatib, Ge & Cui) or `Δψ_bal − |α|` (COLREGs, eq. 10:
//!    every evasion to starboard), never wrapped, then saturated to `max_turn` per step;
//!    `colreg-apf-r2` takes `Δψ_bal + |α|` instead where the obstacle pushing hardest is a static
//!    one whose starboard passage is blocked (COLREGs Rule 2(b): depart from the rules when
//!    following them would cause the danger; [`ObstacleView::starboard_blocked`]), and turns hardest
//!    to port if the collision with it is unavoidable;
//! 5. the commanded heading is `ψ + Δ`.
//!
//! Ties: an obstacle exactly dead ahead with `|F_rep| > K_a` makes `F` point astern and `α = ±π`
//! with its sign left to round-off; here a resultant within 1e-9 rad of astern always resolves to
//! starboard (`α = −π`), the seamanlike choice of Rule 14. When Ge & Cui's stopping distance
//! exceeds the gap (`ρ_s ≤ ρ_m`, collision unavoidable by braking), the planner commands the
//! hardest starboard turn, `Δ = −max_turn`.
//!
//! Sources: Mei Jian Hong and Mohd Rizal Arshad, "A modified artificial potential field method
//! for riverine obstacles avoidance", Jurnal Teknologi (Sciences & Engineering), about 2016 (the
//! source paper: balance control and eqs. 1, 9, 10); O. Khatib, "Real-time obstacle avoidance for
//! manipulators and mobile robots", The International Journal of Robotics Research 5(1): 90–98,
//! 1986 (the static field eq. 1 varies); S. S. Ge and Y. J. Cui, "Dynamic motion planning for
//! mobile robots using potential field method", Autonomous Robots 13(3): 207–222, 2002 (eqs.
//! 4–6). docs/design.md lists them with the attribution's caveats.

pub mod apf;
pub mod balance;
pub mod constraints;
pub mod sbmpc;
pub mod types;
pub mod vo;

pub use apf::{Repulsion, dynamic_repulsion, in_dynamic_influence, repulsion_offset, static_repulsion};
pub use balance::balance_turn;
pub use types::{ApfParams, Decision, Method, ObstacleView, OwnShip};

/// One planning step of `method` for `own` among `obstacles`.
pub fn plan(p: &ApfParams, method: Method, own: &OwnShip, obstacles: &[ObstacleView]) -> Decision {
    match method {
        Method::Vo => vo::plan_vo(p, own, own.channel_heading, obstacles),
        Method::Sbmpc => sbmpc::plan_sbmpc(p, own, own.channel_heading, obstacles),
        _ => apf::plan_apf(p, method, own, obstacles),
    }
}
