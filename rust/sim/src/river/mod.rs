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
//! so queries cost O(log n).

mod generate;
pub mod geodesy;
mod kerian;
mod load;

pub use generate::{GeneratorParams, MAX_LENGTH, MAX_WIDTH};
pub use kerian::kerian_reach;
pub use load::{Crs, split_water_polygon};

use crate::error::{Error, Result};
use crate::geom::{Vec2, cross, heading_of, unit};
use parry2d_f64::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry2d_f64::shape::{Polyline, SegmentPointLocation};
use serde::{Deserialize, Serialize};

/// Along-channel current: zero at the banks, strongest mid-channel.
///
/// The speed at normalised lateral position `η = offset / half_width` (on the side the point
/// lies) is `max_speed · (1 − |η|^exponent)`, directed along the centreline tangent; a negative
/// `max_speed` flows upstream. `exponent = 2` is the parabolic profile of laminar channel flow;
/// larger exponents give a flatter, plug-like profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Current {
    /// Mid-channel speed, m/s, positive downstream.
    pub max_speed: f64,
    /// Shape exponent of the cross-channel profile (≥ 1).
    pub exponent: f64,
}

impl Default for Current {
    fn default() -> Self {
        Current {
            max_speed: 0.0,
            exponent: 2.0,
        }
    }
}

impl Current {
    /// Checks the fields, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let max = crate::error::MAX_SPEED;
        crate::error::within(format_args!("{prefix}max_speed"), self.max_speed, -max, max)?;
        if !(self.exponent.is_finite() && (1.0..=100.0).contains(&self.exponent)) {
            return Err(Error::invalid(
                format!("{prefix}exponent"),
                self.exponent,
                "must be a finite number from 1 to 100",
            ));
        }
        Ok(())
    }
}

/// Where a point lies in the river's arc-length frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Station along the centreline, m (may fall outside `[0, length]` past the ends).
    pub s: f64,
    /// Signed lateral offset from the centreline, m, positive to the left (looking downstream).
    pub offset: f64,
    /// Heading of the centreline tangent at `s`, rad.
    pub tangent_heading: f64,
    /// The unit vector of that heading (downstream along the channel).
    pub tangent: Vec2,
    /// Distance from the centreline to the left bank at `s`, m.
    pub half_left: f64,
    /// Distance from the centreline to the right bank at `s`, m.
    pub half_right: f64,
}

impl Frame {
    /// Local river width at this station, m.
    pub fn width(&self) -> f64 {
        self.half_left + self.half_right
    }

    /// Whether the point lies between the banks (laterally).
    pub fn between_banks(&self) -> bool {
        self.offset < self.half_left && self.offset > -self.half_right
    }
}

/// Where a vessel was on the river at its last query: the nearest centreline and bank segments.
/// Kept per vessel so each physics step's queries are local searches (see [`River::probe`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cursor {
    centre: usize,
    left: usize,
    right: usize,
    valid: bool,
}

/// A point's frame and its nearest points on the left and right banks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// The probed point.
    pub position: Vec2,
    pub frame: Frame,
    pub left: Vec2,
    pub right: Vec2,
}

/// Segments scanned on each side of a local minimum, to step over the second minimum a kink in
/// the polyline (a width knot, a hand-drawn bank) can make next to the true one. A point far from
/// a kinked bank may still settle on a minimum a few millimetres longer than the true distance
/// (under 0.1 %); near the bank, where grounding is decided, the minima merge.
const PROBE_WINDOW: usize = 4;

/// The segments of a polyline, each with the distance within which a walk that stopped at it
/// (no neighbour strictly nearer) is sure to have found the nearest segment of its window
/// (segments `i - PROBE_WINDOW ..= i + PROBE_WINDOW`), so that the window scan would find
/// nothing nearer and can be skipped.
///
/// Along the polyline, with arc length `τ` and unit tangent `t`, the derivative of half the
/// squared distance to `p` is `g = (c(τ) − p)·t`: it grows at rate 1 along each segment and
/// jumps by `(c_k − p)·(t_k − t_{k−1})` at vertex `k`, at most `|c_k − p| · kink` in size
/// (`kink` the largest `|t_k − t_{k−1}|` at the window's inner vertices). When every jump is
/// below half the window's shortest segment, `g` rises over each segment and the vertex after
/// it by more than half a segment, so along the window: first the segments on which `g` stays
/// negative, whose distances strictly fall; then at most two neighbouring segments with a
/// minimum inside; then segments on which `g` is positive, whose distances strictly rise. A
/// walk that compares neighbours stops only at the window's nearest segment, or at one of two
/// neighbours tied at their shared vertex, which the scan (moving only to a strictly nearer
/// segment) would not leave either. With `|c_k − p| ≤ d + span` (`d` the distance to the
/// walk's segment, `span` the window's length), that holds where `d < short / (2 kink) − span`.
///
/// The distances compared are rounded. The nearest segment leads every segment not beside it
/// by at least `short² / 8` in half the squared distance, and a squared distance is computed to
/// within about `2 ε d (d + |coordinates|)`; so the reach is capped at `10⁴ short`, and a window
/// with a coordinate beyond `10⁶ short` skips nothing, which keeps the rounding some 10⁴ times
/// below the lead.
fn segments(points: &[Vec2]) -> Vec<Segment> {
    debug_assert!(points.len() >= 2, "a polyline has at least one segment");
    let lengths: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let tangents: Vec<Vec2> = points.windows(2).map(|w| (w[1] - w[0]).normalize_or_zero()).collect();
    let last = lengths.len() - 1;
    (0..=last)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(PROBE_WINDOW), (i + PROBE_WINDOW).min(last));
            let kink = (lo + 1..=hi)
                .map(|k| (tangents[k] - tangents[k - 1]).length())
                .fold(0.0, f64::max);
            let short = lengths[lo..=hi].iter().copied().fold(f64::INFINITY, f64::min);
            let span: f64 = lengths[lo..=hi].iter().sum();
            let extent = points[lo..=hi + 1]
                .iter()
                .fold(0.0f64, |m, q| m.max(q.x.abs()).max(q.y.abs()));
            let reach = if short > 0.0 && extent <= 1e6 * short {
                (0.5 * short / kink - span).min(1e4 * short)
            } else {
                -1.0
            };
            let ab = points[i + 1] - points[i];
            Segment {
                a: points[i],
                ab,
                length2: ab.length_squared(),
                skip_within2: if reach > 0.0 { reach * reach } else { -1.0 },
            }
        })
        .collect()
}

/// One segment of a polyline, from `a` to `a + ab`, with what [`nearest_segment`] needs of it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    a: Vec2,
    ab: Vec2,
    /// `|ab|²`.
    length2: f64,
    /// Square of the distance within which a walk that stops here may skip its window scan
    /// (see [`segments`]); negative where it may not.
    skip_within2: f64,
}

/// Nearest point of a polyline (its [`segments`]) to `p`, found by walking from segment `hint`
/// while a neighbouring segment is strictly nearer, then scanning [`PROBE_WINDOW`] segments
/// either side for a nearer one (and walking on from it); `hint` is updated. With `skip` (always,
/// but in the test that checks it), the scan is skipped where [`segments`] proves it finds
/// nothing. Returns the segment, the fraction along it (clamped to [0, 1]) and the point.
// Inlined into each probe (always: the compiler kept a call per physics step; counted in
// BENCHMARKS.md, "Inlined where the compiler would not").
#[inline(always)]
fn nearest_segment(segments: &[Segment], skip: bool, p: Vec2, hint: &mut usize) -> (usize, f64, Vec2) {
    let last = segments.len() - 1;
    let project = |i: usize| {
        let s = &segments[i];
        let t = ((p - s.a).dot(s.ab) / s.length2).clamp(0.0, 1.0);
        let q = s.a + s.ab * t;
        ((p - q).length_squared(), t, q)
    };
    let mut i = (*hint).min(last);
    let mut best = project(i);
    loop {
        if i > 0 {
            let down = project(i - 1);
            if down.0 < best.0 {
                i -= 1;
                best = down;
                continue;
            }
        }
        if i < last {
            let up = project(i + 1);
            if up.0 < best.0 {
                i += 1;
                best = up;
                continue;
            }
        }
        if skip && best.0 < segments[i].skip_within2 {
            break;
        }
        let mut jumped = false;
        for j in i.saturating_sub(PROBE_WINDOW)..=(i + PROBE_WINDOW).min(last) {
            let cand = project(j);
            if cand.0 < best.0 {
                (i, best, jumped) = (j, cand, true);
            }
        }
        if !jumped {
            break;
        }
    }
    *hint = i;
    (i, best.1, best.2)
}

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
}

impl std::fmt::Debug for River {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("River")
            .field("length", &self.length())
            .field("vertices", &self.centre.len())
            .finish()
    }
}

/// Unit left normals at the vertices of a polyline (bisectors at interior vertices).
fn vertex_normals(points: &[Vec2]) -> Vec<Vec2> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let a = points[i.saturating_sub(1)];
            let b = points[(i + 1).min(n - 1)];
            let t = (b - a).normalize_or_zero();
            Vec2::new(-t.y, t.x)
        })
        .collect()
}

/// Most vertices of a bank line or centreline.
pub const MAX_POINTS: usize = 1_000_000;

fn check_points(field: &str, points: &[Vec2], min_len: usize) -> Result<()> {
    if points.len() < min_len {
        return Err(Error::invalid(
            field,
            format!("{} points", points.len()),
            format!("needs at least {min_len} points"),
        ));
    }
    if points.len() > MAX_POINTS {
        return Err(Error::invalid(
            field,
            format!("{} points", points.len()),
            format!("has more than {MAX_POINTS} points"),
        ));
    }
    let max = crate::error::MAX_COORDINATE;
    for (i, p) in points.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.x.abs() <= max && p.y.abs() <= max) {
            return Err(Error::invalid(
                format!("{field}[{i}]"),
                format!("[{}, {}]", p.x, p.y),
                format!("coordinates must be finite and within ±{max} m"),
            ));
        }
    }
    for (i, w) in points.windows(2).enumerate() {
        if (w[1] - w[0]).length() < 1e-9 {
            return Err(Error::invalid(
                format!("{field}[{}]", i + 1),
                format!("[{}, {}]", w[1].x, w[1].y),
                "repeats the previous point",
            ));
        }
    }
    Ok(())
}

/// Shortest reach built from bank lines, m: shorter ones are mistakes (degrees read as metres).
pub const MIN_REACH_LENGTH: f64 = 10.0;

fn polyline(points: &[Vec2]) -> Polyline {
    Polyline::new(points.to_vec(), None)
}

fn cumulative_length(points: &[Vec2]) -> Vec<f64> {
    let mut s = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    s.push(0.0);
    for w in points.windows(2) {
        acc += (w[1] - w[0]).length();
        s.push(acc);
    }
    s
}

/// Resamples a polyline at `n` points evenly spaced in arc length.
fn resample(points: &[Vec2], n: usize) -> Vec<Vec2> {
    let s = cumulative_length(points);
    let total = *s.last().unwrap_or(&0.0);
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let target = total * k as f64 / (n - 1) as f64;
        while j + 2 < points.len() && s[j + 1] < target {
            j += 1;
        }
        let seg = (s[j + 1] - s[j]).max(1e-12);
        let t = ((target - s[j]) / seg).clamp(0.0, 1.0);
        out.push(points[j].lerp(points[j + 1], t));
    }
    out
}

fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let d1 = cross(b - a, c - a);
    let d2 = cross(b - a, d - a);
    let d3 = cross(d - c, a - c);
    let d4 = cross(d - c, b - c);
    (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0) && d1 != 0.0 && d2 != 0.0
}

/// Finds a crossing between two polylines' segments (or within one, when `same`), by a sweep
/// over segments sorted along the axis on which the lines spread furthest (x for a river flowing
/// east or west, y for one flowing north or south), so that few segments overlap on it and the
/// sweep stays near O(n log n). Returns the segment indices of the first crossing.
fn find_crossing(p: &[Vec2], q: &[Vec2], same: bool) -> Option<(usize, usize)> {
    let spread = |axis: fn(&Vec2) -> f64| {
        let (lo, hi) = p
            .iter()
            .chain(q)
            .map(axis)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        hi - lo
    };
    let along: fn(&Vec2) -> f64 = if spread(|v| v.y) > spread(|v| v.x) {
        |v| v.y
    } else {
        |v| v.x
    };
    #[derive(Clone, Copy)]
    struct Seg {
        lo: f64,
        hi: f64,
        idx: usize,
        first: bool,
    }
    let mut segs: Vec<Seg> = Vec::with_capacity(p.len() + q.len());
    let mut push = |pts: &[Vec2], first: bool| {
        for (i, w) in pts.windows(2).enumerate() {
            let (a, b) = (along(&w[0]), along(&w[1]));
            segs.push(Seg {
                lo: a.min(b),
                hi: a.max(b),
                idx: i,
                first,
            });
        }
    };
    push(p, true);
    if !same {
        push(q, false);
    }
    segs.sort_by(|a, b| a.lo.total_cmp(&b.lo));
    let ends = |s: &Seg| {
        let pts = if s.first { p } else { q };
        (pts[s.idx], pts[s.idx + 1])
    };
    for (k, a) in segs.iter().enumerate() {
        let (a0, a1) = ends(a);
        for b in &segs[k + 1..] {
            if b.lo > a.hi {
                break;
            }
            if same && a.idx.abs_diff(b.idx) <= 1 {
                continue;
            }
            if !same && a.first == b.first {
                continue;
            }
            let (b0, b1) = ends(b);
            if segments_intersect(a0, a1, b0, b1) {
                let (i, j) = if a.first { (a.idx, b.idx) } else { (b.idx, a.idx) };
                return Some((i, j));
            }
        }
    }
    None
}

impl River {
    /// Builds a river from its centreline and the distances from it to each bank at every
    /// vertex. The banks are the centreline offset along its vertex normals.
    pub fn from_centreline(centre: Vec<Vec2>, half_left: Vec<f64>, half_right: Vec<f64>) -> Result<River> {
        check_points("centreline", &centre, 2)?;
        for (name, hw) in [("half_left", &half_left), ("half_right", &half_right)] {
            if hw.len() != centre.len() {
                return Err(Error::invalid(
                    name,
                    format!("{} values", hw.len()),
                    format!("needs one value per centreline point ({})", centre.len()),
                ));
            }
            if let Some((i, w)) = hw.iter().enumerate().find(|(_, w)| !(w.is_finite() && **w > 0.0)) {
                return Err(Error::invalid(
                    format!("{name}[{i}]"),
                    w,
                    "half-widths must be finite and greater than 0",
                ));
            }
        }
        let normal = vertex_normals(&centre);
        let left: Vec<Vec2> = centre
            .iter()
            .zip(&normal)
            .zip(&half_left)
            .map(|((c, n), w)| *c + *n * *w)
            .collect();
        let right: Vec<Vec2> = centre
            .iter()
            .zip(&normal)
            .zip(&half_right)
            .map(|((c, n), w)| *c - *n * *w)
            .collect();
        Self::assemble(centre, normal, half_left, half_right, left, right)
    }

    /// Builds a river from its left and right bank lines, both listed from upstream to downstream
    /// (the left bank is on the left when looking downstream). The centreline is the line
    /// equidistant from both banks, about one point per metre.
    pub fn from_banks(left: Vec<Vec2>, right: Vec<Vec2>) -> Result<River> {
        check_points("left_bank", &left, 2)?;
        check_points("right_bank", &right, 2)?;
        let lens = [cumulative_length(&left), cumulative_length(&right)];
        let longest = lens.iter().map(|s| *s.last().unwrap()).fold(0.0, f64::max);
        let n = (longest.ceil() as usize + 1).clamp(2, 200_000);
        let (l, r) = (resample(&left, n), resample(&right, n));
        let mut centre: Vec<Vec2> = l.iter().zip(&r).map(|(a, b)| (*a + *b) * 0.5).collect();
        // Pairing equal fractions of two banks of different length (the outer bank of a bend is
        // longer) skews the midline; a few sweeps of "midpoint of the nearest bank points" pull
        // each interior point onto the line equidistant from both banks.
        let (ls, rs) = (polyline(&left), polyline(&right));
        for _ in 0..4 {
            for c in centre.iter_mut().skip(1).take(n - 2) {
                let a = ls.project_local_point(*c, false).point;
                let b = rs.project_local_point(*c, false).point;
                *c = (a + b) * 0.5;
            }
        }
        let centre = resample(&centre, n);
        check_points("centreline (midline of the banks)", &centre, 2)?;
        let length = cumulative_length(&centre).last().copied().unwrap_or(0.0);
        if length.is_nan() || length < MIN_REACH_LENGTH {
            return Err(Error::invalid(
                "centreline (midline of the banks)",
                format!("{length:.3} m long"),
                format!(
                    "a reach needs at least {MIN_REACH_LENGTH} m (are these degrees of longitude and \
                     latitude read as planar metres?)"
                ),
            ));
        }
        // Each bank must lie on its own side of the midline.
        let normal = vertex_normals(&centre);
        let mid = n / 2;
        if (l[mid] - centre[mid]).dot(normal[mid]) <= 0.0 {
            return Err(Error::invalid(
                "left_bank",
                format!("[{}, {}]", left[0].x, left[0].y),
                "lies to the right of the right bank: list both banks upstream to downstream, left bank first",
            ));
        }
        let half_left = centre.iter().map(|c| ls.distance_to_local_point(*c, false)).collect();
        let half_right = centre.iter().map(|c| rs.distance_to_local_point(*c, false)).collect();
        Self::assemble(centre, normal, half_left, half_right, left, right)
    }

    fn assemble(
        centre: Vec<Vec2>,
        normal: Vec<Vec2>,
        half_left: Vec<f64>,
        half_right: Vec<f64>,
        left: Vec<Vec2>,
        right: Vec<Vec2>,
    ) -> Result<River> {
        if let Some((i, j)) = find_crossing(&left, &right, false) {
            return Err(Error::invalid(
                format!("left_bank[{i}]"),
                format!("[{:.3}, {:.3}]", left[i].x, left[i].y),
                format!("the banks cross (left segment {i} meets right segment {j})"),
            ));
        }
        for (name, bank) in [("left_bank", &left), ("right_bank", &right)] {
            if let Some((i, j)) = find_crossing(bank, bank, true) {
                return Err(Error::invalid(
                    format!("{name}[{i}]"),
                    format!("[{:.3}, {:.3}]", bank[i].x, bank[i].y),
                    format!("the bank crosses itself (segments {i} and {j})"),
                ));
            }
        }
        let station = cumulative_length(&centre);
        let segment_heading: Vec<f64> = centre.windows(2).map(|w| heading_of(w[1] - w[0])).collect();
        let vertex_heading: Vec<f64> = normal.iter().map(|n| heading_of(Vec2::new(n.y, -n.x))).collect();
        let mut river = River {
            segment_tangent: segment_heading.iter().map(|h| unit(*h)).collect(),
            segment_direction: centre.windows(2).map(|w| (w[1] - w[0]).normalize_or_zero()).collect(),
            vertex_tangent: vertex_heading.iter().map(|h| unit(*h)).collect(),
            segment_heading,
            vertex_heading,
            centre_shape: polyline(&centre),
            left_shape: polyline(&left),
            right_shape: polyline(&right),
            centre_segments: segments(&centre),
            left_segments: segments(&left),
            right_segments: segments(&right),
            centre,
            station,
            normal,
            half_left,
            half_right,
            left,
            right,
            left_station: Vec::new(),
            right_station: Vec::new(),
        };
        let stations = |river: &River, bank: &[Vec2]| {
            let mut last = f64::NEG_INFINITY;
            bank.iter()
                .map(|p| {
                    last = last.max(river.frame(*p).s);
                    last
                })
                .collect::<Vec<f64>>()
        };
        river.left_station = stations(&river, &river.left);
        river.right_station = stations(&river, &river.right);
        Ok(river)
    }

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

    /// Heading of the centreline tangent at station `s`, rad.
    pub fn tangent_heading_at(&self, s: f64) -> f64 {
        let (i, _) = self.locate(s);
        heading_of(self.centre[i + 1] - self.centre[i])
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

    /// Frame and nearest bank points of `p`, found by short local searches from where `cursor`
    /// last was (a vessel moves a fraction of a segment per physics step), which then follows
    /// `p`. A fresh cursor starts from global (BVH) queries.
    pub fn probe(&self, p: Vec2, cursor: &mut Cursor) -> Probe {
        if !cursor.valid {
            let (_, (c, _)) = self.centre_shape.project_local_point_and_get_location(p, false);
            let (_, (l, _)) = self.left_shape.project_local_point_and_get_location(p, false);
            let (_, (r, _)) = self.right_shape.project_local_point_and_get_location(p, false);
            *cursor = Cursor {
                centre: c as usize,
                left: l as usize,
                right: r as usize,
                valid: true,
            };
        }
        let (seg, t, q) = nearest_segment(&self.centre_segments, true, p, &mut cursor.centre);
        let (_, _, left) = nearest_segment(&self.left_segments, true, p, &mut cursor.left);
        let (_, _, right) = nearest_segment(&self.right_segments, true, p, &mut cursor.right);
        Probe {
            position: p,
            frame: self.frame_from_projection(p, seg, t, q),
            left,
            right,
        }
    }

    /// The frame of `p` alone (no bank points), by the same local search as [`River::probe`]
    /// from `cursor`, which must be valid (set by a [`River::probe`] nearby).
    pub fn probe_frame(&self, p: Vec2, cursor: &mut Cursor) -> Frame {
        debug_assert!(cursor.valid, "probe_frame needs a cursor set by probe");
        let (seg, t, q) = nearest_segment(&self.centre_segments, true, p, &mut cursor.centre);
        self.frame_from_projection(p, seg, t, q)
    }

    /// [`River::probe`] without a cursor: global queries, for one-off use.
    pub fn probe_global(&self, p: Vec2) -> Probe {
        self.probe(p, &mut Cursor::default())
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

    /// Distance along `dir` from `p` to the nearer bank, or `max_range`.
    pub fn ray_to_banks(&self, p: Vec2, dir: Vec2, max_range: f64) -> f64 {
        self.ray_to_bank(p, dir, max_range, true)
            .min(self.ray_to_bank(p, dir, max_range, false))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(len: f64, half: f64) -> River {
        let c: Vec<Vec2> = (0..=(len as usize)).map(|i| Vec2::new(i as f64, 0.0)).collect();
        let n = c.len();
        River::from_centreline(c, vec![half; n], vec![half; n]).unwrap()
    }

    #[test]
    fn straight_channel_frame() {
        let r = straight(100.0, 10.0);
        let f = r.frame(Vec2::new(30.5, 4.0));
        assert!((f.s - 30.5).abs() < 1e-12);
        assert!((f.offset - 4.0).abs() < 1e-12);
        assert!((f.width() - 20.0).abs() < 1e-12);
        let (dl, dr) = r.bank_distances(Vec2::new(30.5, 4.0));
        assert!((dl - 6.0).abs() < 1e-12 && (dr - 14.0).abs() < 1e-12);
        assert!(r.is_water(Vec2::new(50.0, 9.9)));
        assert!(!r.is_water(Vec2::new(50.0, 10.1)));
        assert!(!r.is_water(Vec2::new(-0.5, 0.0)));
        let beyond = r.frame(Vec2::new(105.0, 1.0));
        assert!((beyond.s - 105.0).abs() < 1e-12);
    }

    /// The walk that skips its window scan within its reach (see [`segments`]) ends where the
    /// walk and scan end, bit for bit: on random polylines of 1 to 120 segments (gentle arcs of
    /// even segments, where the reach is long; uneven segments; sharp zigzags, whose points near
    /// the centre of curvature have many minima), for points wandering on either side, points on
    /// the vertices, and points just inside each segment's reach on either side.
    #[test]
    fn skipped_window_scans_change_nothing() {
        use proptest::prelude::*;
        let config = ProptestConfig::with_cases(512);
        proptest!(config, |(turns in proptest::collection::vec((-0.6f64..0.6, 0.0f64..1.0), 1..120),
                            smooth in 0.0f64..1.0, even in any::<bool>(), start in 0.5f64..80.0,
                            pace in 0.05f64..3.0, wobble in 0.0f64..0.3)| {
            // Turns scaled down by `smooth` (1: gentle arcs); lengths in [1, 1.9] m when `even`,
            // else in [0.01, 3] m (a river rejects shorter segments).
            let mut points = vec![Vec2::ZERO];
            let mut heading = 0.0f64;
            for &(turn, u) in &turns {
                heading += turn * (1.0 - smooth).powi(3);
                let len = if even { 1.0 + 0.9 * u } else { 0.01 + 2.99 * u };
                let last = *points.last().unwrap();
                points.push(last + crate::geom::unit(heading) * len);
            }
            let segs = segments(&points);
            let (mut hint_skip, mut hint_scan) = (0usize, 0usize);
            let mut skipped = 0usize;
            let mut check = |p: Vec2, hint_skip: &mut usize, hint_scan: &mut usize| {
                let a = nearest_segment(&segs, true, p, hint_skip);
                let b = nearest_segment(&segs, false, p, hint_scan);
                skipped += usize::from((a.2 - p).length_squared() < segs[a.0].skip_within2);
                (a, b)
            };
            let mut p = points[0] + Vec2::new(0.0, start);
            let mut dir = 0.0f64;
            for k in 0..600 {
                dir += wobble * (k as f64 * 0.7).sin();
                p += crate::geom::unit(dir) * pace;
                let (a, b) = check(p, &mut hint_skip, &mut hint_scan);
                prop_assert_eq!(a, b);
            }
            for (k, s) in segs.iter().enumerate() {
                // The segment's first vertex, then a point just inside its reach on either
                // side, each searched from the segment two back.
                let normal = Vec2::new(-s.ab.y, s.ab.x).normalize_or_zero();
                let inside = s.skip_within2.max(0.0).sqrt() * 0.999;
                for q in [s.a, s.a + s.ab * 0.5 + normal * inside, s.a + s.ab * 0.5 - normal * inside] {
                    let (mut h1, mut h2) = (k.saturating_sub(2), k.saturating_sub(2));
                    let (a, b) = check(q, &mut h1, &mut h2);
                    prop_assert_eq!(a, b);
                }
            }
            // Even gentle arcs leave long reaches, which the walks must have used.
            prop_assert!(!(even && smooth > 0.5 && turns.len() > 10) || skipped > 0);
        });
    }

    /// A straight line seen from very far: the rounded squared distances of its segments tie,
    /// and the walk may stop short of the nearest; the reach is capped, so the scan runs.
    #[test]
    fn far_points_still_scan() {
        let points: Vec<Vec2> = (0..=20).map(|k| Vec2::new(k as f64, 0.0)).collect();
        let segs = segments(&points);
        for y in [1e3, 1e5, 1e9] {
            let p = Vec2::new(20.5, y);
            let (mut h1, mut h2) = (0usize, 0usize);
            assert_eq!(
                nearest_segment(&segs, true, p, &mut h1),
                nearest_segment(&segs, false, p, &mut h2)
            );
        }
    }

    #[test]
    fn crossing_banks_are_rejected() {
        let left = vec![Vec2::new(0.0, 10.0), Vec2::new(50.0, 10.0), Vec2::new(100.0, -10.0)];
        let right = vec![Vec2::new(0.0, -10.0), Vec2::new(50.0, -10.0), Vec2::new(100.0, 10.0)];
        let e = River::from_banks(left, right).unwrap_err();
        assert!(e.to_string().contains("banks cross"), "{e}");
    }

    #[test]
    fn parabolic_current_profile() {
        let r = straight(100.0, 10.0);
        let c = Current {
            max_speed: 1.0,
            exponent: 2.0,
        };
        assert!((r.current_at(&c, Vec2::new(50.0, 0.0)).x - 1.0).abs() < 1e-12);
        assert!((r.current_at(&c, Vec2::new(50.0, 5.0)).x - 0.75).abs() < 1e-12);
        assert_eq!(r.current_at(&c, Vec2::new(50.0, 12.0)), Vec2::ZERO);
    }
}
