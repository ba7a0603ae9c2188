//! Building a river from a centreline and half-widths or from two bank lines, and the checks
//! every river passes (points, length, crossing banks).

use super::River;
use super::probe::segments;
use super::raygrid::RayGrid;
use crate::error::{Error, Result};
use crate::geom::{Vec2, cross, heading_of, unit};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Polyline;

/// Unit left normals at the vertices of a polyline (bisectors at interior vertices).
pub(super) fn vertex_normals(points: &[Vec2]) -> Vec<Vec2> {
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

pub(super) fn check_points(field: &str, points: &[Vec2], min_len: usize) -> Result<()> {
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

pub(super) fn polyline(points: &[Vec2]) -> Polyline {
    Polyline::new(points.to_vec(), None)
}

pub(super) fn cumulative_length(points: &[Vec2]) -> Vec<f64> {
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
pub(super) fn resample(points: &[Vec2], n: usize) -> Vec<Vec2> {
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

pub(super) fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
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
pub(super) fn find_crossing(p: &[Vec2], q: &[Vec2], same: bool) -> Option<(usize, usize)> {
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

    pub(super) fn assemble(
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
            bank_grid: RayGrid::new(&[&left, &right]),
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
}
