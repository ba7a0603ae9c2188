//! Small planar helpers shared by the modules. The vector type is parry's (glam's `DVec2`), so
//! geometry queries need no conversion.

pub use parry2d_f64::math::Vec2;
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let shifted = a + PI;
    // `rem_euclid` returns a value already in [0, 2π) unchanged, bit for bit (`fmod` is exact), so
    // the usual case skips it: it is a software `fmod`, dearer than the rest of an autopilot step.
    let turns = if (0.0..2.0 * PI).contains(&shifted) {
        shifted
    } else {
        shifted.rem_euclid(2.0 * PI)
    };
    let mut w = turns - PI;
    if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// Unit vector pointing along heading `psi`.
#[inline]
pub fn unit(psi: f64) -> Vec2 {
    let (s, c) = psi.sin_cos();
    Vec2::new(c, s)
}

/// z-component of the cross product `a × b` (positive when `b` lies to the left of `a`).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Heading (angle from east, counter-clockwise) of vector `v`.
#[inline]
pub fn heading_of(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// Degrees to radians.
#[inline]
pub fn deg(d: f64) -> f64 {
    d.to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_in_half_open_interval() {
        for k in -20..=20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / (2.0 * PI)).fract().abs() < 1e-9 || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9);
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
    }

    #[test]
    fn skipping_the_remainder_changes_no_bit() {
        let reference = |a: f64| {
            let mut w = (a + PI).rem_euclid(2.0 * PI) - PI;
            if w <= -PI {
                w += 2.0 * PI;
            }
            w
        };
        let edges = [
            0.0,
            -0.0,
            PI,
            -PI,
            2.0 * PI,
            -2.0 * PI,
            1e-300,
            -1e-300,
            1e300,
            f64::NAN,
        ];
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let spread = (0..100_000).map(|_| {
            // xorshift: angles from −40 to 40 rad, a third of them inside (−π, π).
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 80.0 - 40.0
        });
        for a in edges.into_iter().chain(spread) {
            let (a_next, a_prev) = (f64::from_bits(a.to_bits() + 1), f64::from_bits(a.to_bits().max(1) - 1));
            for v in [a, a_next, a_prev, a - PI, PI - a] {
                assert_eq!(wrap_angle(v).to_bits(), reference(v).to_bits(), "{v:e}");
            }
        }
    }
}
