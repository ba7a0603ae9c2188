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
//!   (docs/design.md §2).
//!
//! "Left" and "right" are the vessel's own: for a ship sailing upstream its left bank is the
//! river's right bank.

use crate::geom::{Vec2, unit};
use crate::river::{Probe, River};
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

/// Measures the banks from a vessel at `probe.position` (probed by [`River::probe`] or
/// [`River::probe_global`]), with heading `psi` and ground velocity `velocity`.
pub fn measure_banks(
    river: &River,
    probe: &Probe,
    psi: f64,
    velocity: Vec2,
    downstream: bool,
    sensor: BankSensor,
) -> BankMeasurement {
    measure(river, probe, velocity, downstream, psi + FRAC_PI_2, sensor)
}

/// [`measure_banks`] for a ferry crossing towards the river's left bank when `to_left` (else its
/// right): `left` is the bank ahead, its landing's, and `right` the bank astern, the one it
/// left; the beam sensor points ahead and astern.
pub fn measure_banks_across(
    river: &River,
    probe: &Probe,
    psi: f64,
    velocity: Vec2,
    to_left: bool,
    sensor: BankSensor,
) -> BankMeasurement {
    measure(river, probe, velocity, to_left, psi, sensor)
}

/// The two banks as `left` and `right`, the river's left bank first when `left_first`; the beam
/// sensor points along heading `beam` (rad) to the first and against it to the second.
#[inline]
fn measure(
    river: &River,
    probe: &Probe,
    velocity: Vec2,
    left_first: bool,
    beam: f64,
    sensor: BankSensor,
) -> BankMeasurement {
    let (position, ql, qr) = (probe.position, probe.left, probe.right);
    let (ul, ur) = ((position - ql).normalize_or_zero(), (position - qr).normalize_or_zero());
    let (dl, dr) = ((position - ql).length(), (position - qr).length());
    let rate_river = velocity.dot(ul - ur);
    let (left, right, rate) = if left_first {
        (dl, dr, rate_river)
    } else {
        (dr, dl, -rate_river)
    };
    match sensor {
        BankSensor::Nearest => BankMeasurement { left, right, rate },
        BankSensor::Beam => {
            let f = probe.frame;
            let (mut first, mut second) = (f.half_left - f.offset, f.half_right + f.offset);
            if !left_first {
                std::mem::swap(&mut first, &mut second);
            }
            let gate = |reading: f64, straight: f64| {
                if reading > 1.5 * straight.max(0.0) {
                    straight
                } else {
                    reading
                }
            };
            let beam = unit(beam);
            BankMeasurement {
                left: gate(river.ray_to_banks(position, beam, BEAM_RANGE), first),
                right: gate(river.ray_to_banks(position, -beam, BEAM_RANGE), second),
                rate,
            }
        }
    }
}

/// Distance along the unit direction `dir` from `p` to the circle of centre `c` and radius `r`,
/// if the ray meets it; zero when `p` is inside the circle.
pub fn ray_circle(p: Vec2, dir: Vec2, c: Vec2, r: f64) -> Option<f64> {
    let m = p - c;
    let b = m.dot(dir);
    let q = m.dot(m) - r * r;
    if q <= 0.0 {
        return Some(0.0);
    }
    if b > 0.0 {
        return None;
    }
    let disc = b * b - q;
    (disc >= 0.0).then(|| -b - disc.sqrt())
}

/// A fan of rangefinder rays: `count` rays spread evenly over `fov` radians centred on the bow
/// (one ray points straight ahead), each reaching `range` metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rangefinder {
    pub count: usize,
    pub fov: f64,
    pub range: f64,
}

impl Rangefinder {
    /// Bearing of ray `i` from the bow, rad (positive to port).
    pub fn bearing(&self, i: usize) -> f64 {
        if self.count <= 1 {
            0.0
        } else {
            -self.fov / 2.0 + self.fov * i as f64 / (self.count - 1) as f64
        }
    }

    /// Writes the distance of each ray to the nearest bank or circle into `out`, m.
    pub fn scan(&self, river: &River, p: Vec2, psi: f64, circles: &[(Vec2, f64)], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(self.count) {
            let dir = unit(psi + self.bearing(i));
            let mut d = river.ray_to_banks(p, dir, self.range);
            for (c, r) in circles {
                if let Some(t) = ray_circle(p, dir, *c, *r) {
                    d = d.min(t);
                }
            }
            *o = d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_circle_distances() {
        let dir = Vec2::new(1.0, 0.0);
        assert_eq!(ray_circle(Vec2::ZERO, dir, Vec2::new(10.0, 0.0), 2.0), Some(8.0));
        assert_eq!(ray_circle(Vec2::ZERO, dir, Vec2::new(-10.0, 0.0), 2.0), None);
        assert_eq!(ray_circle(Vec2::ZERO, dir, Vec2::new(10.0, 3.0), 2.0), None);
        assert_eq!(
            ray_circle(Vec2::new(10.0, 0.5), dir, Vec2::new(10.0, 0.0), 2.0),
            Some(0.0)
        );
        let t = ray_circle(Vec2::ZERO, dir, Vec2::new(10.0, 1.0), 2.0).unwrap();
        assert!((t - (10.0 - 3f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn fan_bearings_are_symmetric() {
        let f = Rangefinder {
            count: 5,
            fov: std::f64::consts::PI,
            range: 100.0,
        };
        let b: Vec<f64> = (0..5).map(|i| f.bearing(i)).collect();
        assert_eq!(b[2], 0.0);
        assert!((b[0] + b[4]).abs() < 1e-15 && (b[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(Rangefinder { count: 1, ..f }.bearing(0), 0.0);
    }
}
