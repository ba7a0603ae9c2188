//! On-board measurements: the bank distances `D_L`, `D_R` used by balance control.
//!
//! Two ways to measure them:
//! - [`BankSensor::Nearest`] (default): closest-point distance to each bank. It does not depend on
//!   the heading, so the balance term stays honest at large heading errors, and its rate follows
//!   exactly from the velocity: `d(D_L − D_R)/dt = ṗ · (û_L − û_R)`, `û` the unit vectors from
//!   the nearest bank points to the vessel.
//! - [`BankSensor::Beam`]: a rangefinder pointed abeam on each side, as the paper's vessel would
//!   measure. Readings that overshoot the straight-channel distance by more than 50 % (the ray has
//!   missed the inner bank of a bend and runs down the river) are replaced by that distance
//!   (DESIGN §2).
//!
//! "Left" and "right" are the vessel's own: for a ship sailing upstream its left bank is the
//! river's right bank.

use crate::geom::{Vec2, unit};
use crate::river::River;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// How the bank distances are measured.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BankSensor {
    #[default]
    Nearest,
    Beam,
}

/// Bank distances seen from a vessel, in its own left/right sense.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BankMeasurement {
    /// Distance to the bank on the vessel's port side, m.
    pub left: f64,
    /// Distance to the bank on the vessel's starboard side, m.
    pub right: f64,
    /// Rate of change of `left − right`, m/s.
    pub rate: f64,
}

/// Largest range of the beam rangefinder, m.
pub const BEAM_RANGE: f64 = 1000.0;

/// Measures the banks from `position` with heading `psi` and ground velocity `velocity`.
pub fn measure_banks(
    river: &River,
    position: Vec2,
    psi: f64,
    velocity: Vec2,
    downstream: bool,
    sensor: BankSensor,
) -> BankMeasurement {
    let (ql, qr) = river.nearest_bank_points(position);
    let (ul, ur) = ((position - ql).normalize_or_zero(), (position - qr).normalize_or_zero());
    let (dl, dr) = ((position - ql).length(), (position - qr).length());
    let rate_river = velocity.dot(ul - ur);
    let (left, right, rate) = if downstream {
        (dl, dr, rate_river)
    } else {
        (dr, dl, -rate_river)
    };
    match sensor {
        BankSensor::Nearest => BankMeasurement { left, right, rate },
        BankSensor::Beam => {
            let f = river.frame(position);
            let (mut to_port, mut to_stbd) = (f.half_left - f.offset, f.half_right + f.offset);
            if !downstream {
                std::mem::swap(&mut to_port, &mut to_stbd);
            }
            let port = unit(psi + FRAC_PI_2);
            let gate = |reading: f64, straight: f64| {
                if reading > 1.5 * straight.max(0.0) {
                    straight
                } else {
                    reading
                }
            };
            BankMeasurement {
                left: gate(river.ray_to_banks(position, port, BEAM_RANGE), to_port),
                right: gate(river.ray_to_banks(position, -port, BEAM_RANGE), to_stbd),
                rate,
            }
        }
    }
}
