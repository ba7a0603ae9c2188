//! Balance control, the paper's lane keeping between the banks: the attraction every planner
//! starts from.

use super::types::{ApfParams, OwnShip};

/// Balance-control heading change `Δψ_bal` (PD on `D_L − D_R`, about the lane).
pub fn balance_turn(p: &ApfParams, own: &OwnShip) -> f64 {
    p.k_ott * (own.d_left - own.d_right + 2.0 * own.lane_offset) + p.k_dott * own.d_rate
}
