//! Small planar helpers shared by the modules. The vector type is parry's (glam's `DVec2`), so
//! geometry queries need no conversion.

pub use parry2d_f64::math::Vec2;
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let mut w = (a + PI).rem_euclid(2.0 * PI) - PI;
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
}
