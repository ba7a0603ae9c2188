//! River geometry: bank polylines, the centreline and its arc-length frame; the current field.
//!
//! A [`River`] is immutable once built and is shared between worlds (`Arc<River>`). It is built
//! either from a centreline with half-widths on each side ([`River::from_centreline`], used by the
//! procedural generator and the Kerian reach) or from two bank lines ([`River::from_banks`], used
//! by the GeoJSON and CSV loaders). Either way it is validated: banks that cross each other or
//! themselves are rejected.
//!
//! The frame: every point `p` near the river has a station `s` (arc length along the centreline
//! from its first vertex, in metres) and a signed lateral `offset` (metres, positive to the left of
//! the downstream direction). Projections onto the polylines use parry's bounding-volume trees,
//! so queries cost O(log n); rays to the banks walk a grid of their segments from the ray's origin
//! (`raygrid`).

mod build;
mod current;
mod frame;
mod generate;
pub mod geodesy;
mod kerian;
mod load;
mod probe;
mod raygrid;
#[cfg(test)]
mod tests;

pub use build::{MAX_POINTS, MIN_REACH_LENGTH};
pub use current::Current;
pub use frame::{Cursor, Frame, Probe};
pub use generate::{GeneratorParams, MAX_LENGTH, MAX_WIDTH};
pub use kerian::kerian_reach;
pub use load::{Crs, split_water_polygon};
use probe::Segment;

use crate::geom::{Vec2, cross};
use parry2d_f64::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry2d_f64::shape::{Polyline, SegmentPointLocation};

/// A river reach: two banks, a centreline and its frame. Pure geometry, shared between worlds;
/// the current is a property of each episode ([`Current`]).
#[derive(Clone)]
pub struct River {
    centre: Vec<Vec2>,
    station: Vec<f64>,
    /// Unit left normal at each centreline vertex (bisector of the adjacent segments).
    normal: Vec<Vec2>,
    /// Heading of each centreline segment, and of each vertex's bisector tangent, rad.
    segment_heading: Vec<f64>,
    vertex_heading: Vec<f64>,
    /// Unit vectors of those headings, computed once (the frames carry them).
    segment_tangent: Vec<Vec2>,
    /// Unit vector along each centreline segment, as the frame's offset is measured.
    segment_direction: Vec<Vec2>,
    vertex_tangent: Vec<Vec2>,
    half_left: Vec<f64>,
    half_right: Vec<f64>,
    left: Vec<Vec2>,
    right: Vec<Vec2>,
    /// Station of each bank vertex (of its projection on the centreline), made non-decreasing,
    /// so that a stretch of river selects its bank vertices by binary search on either kind of
    /// river: banks offset from the centreline share its indices, loaded banks do not.
    left_station: Vec<f64>,
    right_station: Vec<f64>,
    centre_shape: Polyline,
    left_shape: Polyline,
    right_shape: Polyline,
    /// [`segments`] of the centreline and the two banks.
    centre_segments: Vec<Segment>,
    left_segments: Vec<Segment>,
    right_segments: Vec<Segment>,
    /// Both banks' segments in a grid, for rays.
    bank_grid: raygrid::RayGrid,
}

impl std::fmt::Debug for River {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("River")
            .field("length", &self.length())
            .field("vertices", &self.centre.len())
            .finish()
    }
}

impl River {
    /// Index ranges of the left and right bank vertices whose stations lie in `[lo, hi]`,
    /// widened by one vertex each way so that the polylines reach past the stretch.
    pub fn bank_window(&self, lo: f64, hi: f64) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let window = |st: &[f64]| {
            let a = st.partition_point(|&x| x < lo).saturating_sub(1);
            let b = (st.partition_point(|&x| x <= hi) + 1).min(st.len());
            a..b.max(a)
        };
        (window(&self.left_station), window(&self.right_station))
    }

    /// A frame `f`, probed from `cursor`, carried to a point `delta` (m) from its own: the
    /// station and offset moved along its tangent and normal ([`Frame::shifted`]), and the
    /// tangent that of the centreline segment at the new station (found by walking the
    /// stations from the cursor's segment), so that in a bend the channel's direction turns
    /// with the distance sailed. What the world reads between two probes of a vessel.
    pub fn carried(&self, f: &Frame, delta: Vec2, cursor: &Cursor) -> Frame {
        let mut out = f.shifted(delta);
        let last = self.centre.len() - 2;
        let mut i = cursor.centre.min(last);
        while i < last && self.station[i + 1] <= out.s {
            i += 1;
        }
        while i > 0 && self.station[i] > out.s {
            i -= 1;
        }
        out.tangent_heading = self.segment_heading[i];
        out.tangent = self.segment_tangent[i];
        out
    }

    /// Centreline length, m.
    pub fn length(&self) -> f64 {
        *self.station.last().unwrap()
    }

    /// Centreline vertices, upstream to downstream.
    pub fn centreline(&self) -> &[Vec2] {
        &self.centre
    }

    /// Left bank vertices, upstream to downstream.
    pub fn left_bank(&self) -> &[Vec2] {
        &self.left
    }

    /// Right bank vertices, upstream to downstream.
    pub fn right_bank(&self) -> &[Vec2] {
        &self.right
    }

    /// Station of each centreline vertex, m.
    pub fn stations(&self) -> &[f64] {
        &self.station
    }

    /// Index of the centreline segment holding station `s` (clamped), and the fraction along it.
    fn locate(&self, s: f64) -> (usize, f64) {
        let n = self.station.len();
        let s = s.clamp(0.0, self.length());
        let i = self.station.partition_point(|&x| x <= s).clamp(1, n - 1) - 1;
        let seg = self.station[i + 1] - self.station[i];
        (i, ((s - self.station[i]) / seg).clamp(0.0, 1.0))
    }

    /// Half-widths (left, right) at station `s`, m, interpolated between vertices.
    pub fn half_widths_at(&self, s: f64) -> (f64, f64) {
        let (i, t) = self.locate(s);
        let lerp = |v: &[f64]| v[i] + (v[i + 1] - v[i]) * t;
        (lerp(&self.half_left), lerp(&self.half_right))
    }

    /// River width at station `s`, m.
    pub fn width_at(&self, s: f64) -> f64 {
        let (l, r) = self.half_widths_at(s);
        l + r
    }

    /// The point at station `s` and lateral `offset` (left positive): offset along the normal
    /// of the centreline segment holding `s`, the inverse of [`River::frame`].
    pub fn point_at(&self, s: f64, offset: f64) -> Vec2 {
        let (i, t) = self.locate(s);
        let (a, b) = (self.centre[i], self.centre[i + 1]);
        let d = (b - a).normalize_or_zero();
        a.lerp(b, t) + Vec2::new(-d.y, d.x) * offset
    }

    /// Projects `p` into the arc-length frame.
    pub fn frame(&self, p: Vec2) -> Frame {
        let (proj, (seg, loc)) = self.centre_shape.project_local_point_and_get_location(p, false);
        let t = match loc {
            SegmentPointLocation::OnEdge(bary) => bary[1],
            SegmentPointLocation::OnVertex(v) => v as f64,
        };
        self.frame_from_projection(p, seg as usize, t, proj.point)
    }

    /// The frame of `p` given its nearest centreline point `q`, at fraction `t` of segment `seg`
    /// (`t` = 0 or 1 when the nearest point is a vertex).
    // Inlined, as `nearest_segment` is.
    #[inline(always)]
    fn frame_from_projection(&self, p: Vec2, seg: usize, t: f64, q: Vec2) -> Frame {
        let d = p - q;
        let lerp = |v: &[f64], i: usize, f: f64| v[i] + (v[i + 1] - v[i]) * f;
        if t > 0.0 && t < 1.0 {
            let dir = self.segment_direction[seg];
            return Frame {
                s: lerp(&self.station, seg, t),
                offset: cross(dir, d),
                tangent_heading: self.segment_heading[seg],
                tangent: self.segment_tangent[seg],
                half_left: lerp(&self.half_left, seg, t),
                half_right: lerp(&self.half_right, seg, t),
            };
        }
        let i = seg + t as usize;
        let nrm = self.normal[i];
        let dir = Vec2::new(nrm.y, -nrm.x);
        // Past either end the along-track component extends the station beyond [0, L].
        let along = if i == 0 || i + 1 == self.centre.len() {
            d.dot(dir)
        } else {
            0.0
        };
        Frame {
            s: self.station[i] + along,
            offset: d.dot(nrm),
            tangent_heading: self.vertex_heading[i],
            tangent: self.vertex_tangent[i],
            half_left: self.half_left[i],
            half_right: self.half_right[i],
        }
    }

    /// Whether `p` is water: between the banks and within the reach's two ends.
    pub fn is_water(&self, p: Vec2) -> bool {
        let f = self.frame(p);
        f.s >= 0.0 && f.s <= self.length() && self.inside_polygon(p)
    }

    /// Even–odd test against the polygon formed by the left bank and the reversed right bank.
    fn inside_polygon(&self, p: Vec2) -> bool {
        let ring = || self.left.iter().chain(self.right.iter().rev());
        let last = *self.right.first().expect("banks have points");
        let mut inside = false;
        for (a, b) in ring().zip(std::iter::once(&last).chain(ring())) {
            if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
                inside = !inside;
            }
        }
        inside
    }

    /// Closest-point distances (left, right) from `p` to each bank line, m: `D_L`, `D_R`
    /// measured along the bank normals.
    pub fn bank_distances(&self, p: Vec2) -> (f64, f64) {
        (
            self.left_shape.distance_to_local_point(p, false),
            self.right_shape.distance_to_local_point(p, false),
        )
    }

    /// Distances (left, right) from `p` to the banks along the beam of a vessel heading `psi`,
    /// as an on-board rangefinder pointed abeam would read them; `max_range` when nothing is hit.
    pub fn beam_distances(&self, p: Vec2, psi: f64, max_range: f64) -> (f64, f64) {
        let port = crate::geom::unit(psi + std::f64::consts::FRAC_PI_2);
        (
            self.ray_to_bank(p, port, max_range, true),
            self.ray_to_bank(p, -port, max_range, false),
        )
    }

    /// Distance along the unit direction `dir` from `p` to the left (`left = true`) or right
    /// bank, or `max_range` when the ray misses within that range.
    pub fn ray_to_bank(&self, p: Vec2, dir: Vec2, max_range: f64, left: bool) -> f64 {
        let shape = if left { &self.left_shape } else { &self.right_shape };
        shape
            .cast_local_ray(&Ray::new(p, dir), max_range, true)
            .unwrap_or(max_range)
    }

    /// Distance along the unit direction `dir` from `p` to the nearer bank, or `max_range`: the
    /// smaller of [`River::ray_to_bank`]'s two, bit for bit, found by walking a grid of the
    /// banks' segments from `p`.
    pub fn ray_to_banks(&self, p: Vec2, dir: Vec2, max_range: f64) -> f64 {
        self.bank_grid.cast(p, dir, max_range)
    }

    /// Velocity of the water moving with `current` at a point with frame `f`, m/s.
    pub fn current_in_frame(&self, current: &Current, f: &Frame) -> Vec2 {
        if current.max_speed == 0.0 || !f.between_banks() {
            return Vec2::ZERO;
        }
        let half = if f.offset >= 0.0 { f.half_left } else { f.half_right };
        let eta = (f.offset.abs() / half).min(1.0);
        let shape = if current.exponent == 2.0 {
            eta * eta
        } else {
            eta.powf(current.exponent)
        };
        let speed = current.max_speed * (1.0 - shape);
        f.tangent * speed
    }

    /// Velocity of the water moving with `current` at `p`, m/s.
    pub fn current_at(&self, current: &Current, p: Vec2) -> Vec2 {
        self.current_in_frame(current, &self.frame(p))
    }
}
