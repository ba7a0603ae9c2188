//! WGS84 longitude/latitude (RFC 7946 GeoJSON, OpenStreetMap and QGIS exports) to the planar metres
//! the simulator works in: the local tangent plane (east, north) at a reference point.
//!
//! Each point is taken to the ellipsoid's Earth-centred frame exactly and projected orthogonally
//! onto the plane tangent to the ellipsoid at the reference point (the ellipsoidal orthographic
//! projection, EPSG method 9840; the horizontal part of local east-north-up coordinates). For a point
//! at ground distance `d` from the reference, its distance from the reference is shortened by at
//! most `d³ / (6 ρ²)` and lengths near it are scaled by at least `cos(d / ρ) ≥ 1 − d² / (2 ρ²)`, where
//! `ρ ≥ 6 335 439 m` is the smallest radius of curvature of the WGS84 ellipsoid (the meridian's at
//! the equator). Reaches are refused beyond [`MAX_REACH_RADIUS`] from their reference point, where
//! these bounds are 0.52 m and 3.1 × 10⁻⁵ (3 cm a kilometre).
//!
//! Ellipsoid: WGS84, a = 6 378 137 m, 1/f = 298.257 223 563 (National Imagery and Mapping Agency,
//! *Department of Defense World Geodetic System 1984*, Technical Report TR8350.2, 3rd ed., 2000).
//! Conversion to Earth-centred coordinates: B. Hofmann-Wellenhof, H. Lichtenegger and E. Wasle,
//! *GNSS — Global Navigation Satellite Systems*, Springer 2008, §5.6.

use crate::error::{Error, Result};
use crate::geom::Vec2;

/// WGS84 semi-major axis, m.
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;
/// Farthest a vertex may lie from the reach's reference point, m (see the module docs).
pub const MAX_REACH_RADIUS: f64 = 50_000.0;

/// The tangent plane at a reference longitude and latitude.
#[derive(Debug, Clone, Copy)]
pub struct TangentPlane {
    origin: [f64; 3],
    east: [f64; 3],
    north: [f64; 3],
}

/// Earth-centred, Earth-fixed coordinates of a point on the ellipsoid, m.
fn ecef(lon: f64, lat: f64) -> [f64; 3] {
    let e2 = F * (2.0 - F);
    let (sl, cl) = lat.to_radians().sin_cos();
    let (so, co) = lon.to_radians().sin_cos();
    let n = A / (1.0 - e2 * sl * sl).sqrt();
    [n * cl * co, n * cl * so, n * (1.0 - e2) * sl]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl TangentPlane {
    /// The plane tangent to the ellipsoid at `lon`, `lat` (degrees).
    pub fn at(lon: f64, lat: f64) -> TangentPlane {
        let (sl, cl) = lat.to_radians().sin_cos();
        let (so, co) = lon.to_radians().sin_cos();
        TangentPlane {
            origin: ecef(lon, lat),
            east: [-so, co, 0.0],
            north: [-sl * co, -sl * so, cl],
        }
    }

    /// East and north of the reference point, m, of the point at `lon`, `lat` (degrees).
    pub fn project(&self, lon: f64, lat: f64) -> Vec2 {
        let p = ecef(lon, lat);
        let d = [p[0] - self.origin[0], p[1] - self.origin[1], p[2] - self.origin[2]];
        Vec2::new(dot(d, self.east), dot(d, self.north))
    }
}

/// Projects lines of `[longitude, latitude]` vertices (degrees) in place to metres on the tangent
/// plane at the centre of their bounding box. Longitudes are unwrapped about the first vertex, so a
/// reach across the antimeridian stays whole. Fails naming `field` for a vertex that is not a
/// longitude and latitude, or that lies farther than [`MAX_REACH_RADIUS`] from the centre.
pub fn project_lon_lat(field: &str, lines: &mut [&mut Vec<Vec2>]) -> Result<()> {
    let first = lines.iter().find_map(|l| l.first().copied());
    let Some(first) = first else { return Ok(()) };
    let (mut lo, mut hi) = (
        Vec2::new(f64::INFINITY, f64::INFINITY),
        Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for line in lines.iter_mut() {
        for (i, p) in line.iter_mut().enumerate() {
            if !(p.x.abs() <= 180.0 && p.y.abs() <= 90.0) {
                return Err(Error::invalid(
                    format!("{field}[{i}]"),
                    format!("[{}, {}]", p.x, p.y),
                    "is not a longitude and latitude in degrees, as RFC 7946 GeoJSON holds: \
                     for planar metres give `crs = \"planar\"`",
                ));
            }
            p.x = first.x + (p.x - first.x + 180.0).rem_euclid(360.0) - 180.0;
            (lo.x, lo.y, hi.x, hi.y) = (lo.x.min(p.x), lo.y.min(p.y), hi.x.max(p.x), hi.y.max(p.y));
        }
    }
    let centre = (lo + hi) * 0.5;
    let plane = TangentPlane::at(centre.x, centre.y);
    for line in lines.iter_mut() {
        for (i, p) in line.iter_mut().enumerate() {
            let (lon, lat) = (p.x, p.y);
            *p = plane.project(lon, lat);
            if p.length() > MAX_REACH_RADIUS {
                return Err(Error::invalid(
                    format!("{field}[{i}]"),
                    format!("[{lon}, {lat}]"),
                    format!(
                        "lies {:.1} km from the reach's centre [{:.6}, {:.6}]; the tangent-plane projection \
                         is used up to {} km: project the reach to a planar CRS (UTM, say) and give \
                         `crs = \"planar\"`",
                        p.length() / 1e3,
                        centre.x,
                        centre.y,
                        MAX_REACH_RADIUS / 1e3
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_degree_of_latitude_and_of_longitude_at_the_equator() {
        // One arc-minute north of the equator is the meridian arc 1842.9 m (M = 6 335 439 m there);
        // one arc-minute east is a/60 · π/180 = 1855.3 m.
        let plane = TangentPlane::at(0.0, 0.0);
        let n = plane.project(0.0, 1.0 / 60.0);
        let e = plane.project(1.0 / 60.0, 0.0);
        assert!((n.y - 6_335_439.3 * (1.0f64 / 60.0).to_radians()).abs() < 0.01, "{n:?}");
        assert!((e.x - A * (1.0f64 / 60.0).to_radians()).abs() < 0.01, "{e:?}");
        assert!(n.x.abs() < 1e-9 && e.y.abs() < 1e-3);
    }

    #[test]
    fn a_reach_across_the_antimeridian_stays_whole() {
        let mut line = vec![Vec2::new(179.99, 0.0), Vec2::new(-179.99, 0.0)];
        project_lon_lat("bank", &mut [&mut line]).unwrap();
        let d = (line[1] - line[0]).length();
        assert!((d - A * 0.02f64.to_radians()).abs() < 0.01, "{d}");
    }

    #[test]
    fn metres_are_not_degrees_and_far_vertices_are_refused() {
        let mut metres = vec![Vec2::new(0.0, 0.0), Vec2::new(500.0, 20.0)];
        let e = project_lon_lat("bank", &mut [&mut metres]).unwrap_err().to_string();
        assert!(e.contains("bank[1]") && e.contains("planar"), "{e}");
        let mut long = vec![Vec2::new(100.0, 5.0), Vec2::new(101.0, 5.0)];
        let e = project_lon_lat("bank", &mut [&mut long]).unwrap_err().to_string();
        assert!(e.contains("km from the reach's centre"), "{e}");
    }
}
