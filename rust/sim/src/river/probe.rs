//! Finding the nearest centreline and bank segments: from a cursor, a short walk with a window
//! scan that a bound proves can be skipped; globally, parry's bounding-volume trees.

use super::{Cursor, Frame, Probe, River};
use crate::geom::Vec2;
use parry2d_f64::query::PointQueryWithLocation;

/// Segments scanned on each side of a local minimum, to step over the second minimum a kink in
/// the polyline (a width knot, a hand-drawn bank) can make next to the true one. A point far from
/// a kinked bank may still settle on a minimum a few millimetres longer than the true distance
/// (under 0.1 %); near the bank, where grounding is decided, the minima merge.
pub(super) const PROBE_WINDOW: usize = 4;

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
pub(super) fn segments(points: &[Vec2]) -> Vec<Segment> {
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
pub(super) struct Segment {
    pub(super) a: Vec2,
    pub(super) ab: Vec2,
    /// `|ab|²`.
    pub(super) length2: f64,
    /// Square of the distance within which a walk that stops here may skip its window scan
    /// (see [`segments`]); negative where it may not.
    pub(super) skip_within2: f64,
}

/// Nearest point of a polyline (its [`segments`]) to `p`, found by walking from segment `hint`
/// while a neighbouring segment is strictly nearer, then scanning [`PROBE_WINDOW`] segments
/// either side for a nearer one (and walking on from it); `hint` is updated. With `skip` (always,
/// but in the test that checks it), the scan is skipped where [`segments`] proves it finds
/// nothing. Returns the segment, the fraction along it (clamped to [0, 1]) and the point.
// Inlined into each probe (always: the compiler kept a call per physics step; counted in
// BENCHMARKS.md, "Inlined where the compiler would not").
#[inline(always)]
pub(super) fn nearest_segment(segments: &[Segment], skip: bool, p: Vec2, hint: &mut usize) -> (usize, f64, Vec2) {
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

impl River {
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
}
