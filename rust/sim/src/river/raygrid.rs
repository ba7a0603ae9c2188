//! A uniform grid over both banks' segments, for the rays of the rangefinder and the beam bank
//! sensor. A ray walks the cells it crosses from its origin, nearest first (the traversal of
//! J. Amanatides and A. Woo, "A fast voxel traversal algorithm for ray tracing", Eurographics
//! 1987), tests the segments listed in each, and stops once its nearest hit lies before the
//! current cell's exit: no later cell can hold a nearer one. A bank hit is usually a few cells
//! from the vessel, where the search of a bank's bounding-volume tree descends from its root for
//! every ray and every bank.
//!
//! The result is the one parry's polylines give, bit for bit: each segment is tested with parry's
//! own `Segment` ray cast, every segment a ray can hit is tested (each is listed in every cell its
//! bounding box, grown by [`MARGIN`], overlaps; only those whose two ends lie clearly on one side
//! of the ray's line, or behind its origin, are passed over untested), and the nearest of the hits
//! is kept, as parry's tree search keeps it.

use crate::geom::{Vec2, cross};
use parry2d_f64::query::{Ray, RayCast};
use parry2d_f64::shape::Segment;

/// Side of a cell, m: about a dozen of a bank's 1 m segments in a cell it crosses, and a dozen
/// cells along a ray across 100 m of water. Counted per env-step (9 rays, `instructions.sh`), 4 m
/// cost 18 % more than 12 m, 24 m 2 % more; 10 to 15 m are within 1 %.
const CELL: f64 = 12.0;
/// Most cells in one river's grid (4 bytes each); a larger river gets larger cells.
const MAX_CELLS: f64 = (1u32 << 18) as f64;
/// Most cells a grid lists a segment in, on average, beyond [`ENTRIES_FLOOR`] in all (the
/// generated rivers list about 1.1 per segment; bank lines of long segments more).
const ENTRIES_PER_SEGMENT: usize = 4;
const ENTRIES_FLOOR: usize = 1 << 16;
/// How far each segment's bounding box is grown before it is listed in the cells it overlaps, m:
/// far more than the rounding of the traversal, so that no cell a hit lies in goes unvisited.
const MARGIN: f64 = 1e-3;

#[derive(Debug, Clone)]
pub(super) struct RayGrid {
    min: Vec2,
    max: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell `c`'s segments are `segments[start[c]..start[c + 1]]`, cell `c = iy · nx + ix`.
    start: Vec<u32>,
    segments: Vec<Segment>,
}

impl RayGrid {
    /// The grid of the segments of the polylines `lines`.
    pub(super) fn new(lines: &[&[Vec2]]) -> RayGrid {
        let points = || lines.iter().flat_map(|l| l.iter());
        let (mut min, mut max) = (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY));
        for p in points() {
            (min, max) = (min.min(*p), max.max(*p));
        }
        (min, max) = (min - Vec2::splat(2.0 * MARGIN), max + Vec2::splat(2.0 * MARGIN));
        let size = max - min;
        let all: Vec<Segment> = lines
            .iter()
            .flat_map(|l| l.windows(2).map(|w| Segment::new(w[0], w[1])))
            .collect();
        let spans = |s: &Segment, cell: f64, nx: usize, ny: usize| {
            let of = |v: f64, lo: f64, n: usize| cell_index(v, lo, cell, n);
            let (lo, hi) = (s.a.min(s.b) - Vec2::splat(MARGIN), s.a.max(s.b) + Vec2::splat(MARGIN));
            (
                of(lo.x, min.x, nx)..=of(hi.x, min.x, nx),
                of(lo.y, min.y, ny)..=of(hi.y, min.y, ny),
            )
        };
        // Long segments are listed in every cell of their boxes: where that would list more than
        // ENTRIES_PER_SEGMENT per segment (and ENTRIES_FLOOR in all), the cells grow, so that
        // memory stays bounded whatever the bank lines.
        let mut cell = CELL.max((size.x * size.y / MAX_CELLS).sqrt());
        let budget = ENTRIES_PER_SEGMENT * all.len() + ENTRIES_FLOOR;
        let (nx, ny) = loop {
            let (nx, ny) = (cells_along(size.x, cell), cells_along(size.y, cell));
            let entries: usize = all
                .iter()
                .map(|s| {
                    let (xs, ys) = spans(s, cell, nx, ny);
                    xs.count() * ys.count()
                })
                .sum();
            if entries <= budget || nx * ny == 1 {
                break (nx, ny);
            }
            cell *= 2.0;
        };
        let cells_of = |s: &Segment| {
            let (xs, ys) = spans(s, cell, nx, ny);
            ys.flat_map(move |iy| xs.clone().map(move |ix| iy * nx + ix))
        };
        let mut count = vec![0u32; nx * ny + 1];
        for s in &all {
            for c in cells_of(s) {
                count[c + 1] += 1;
            }
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let start = count.clone();
        let mut segments = vec![Segment::new(Vec2::ZERO, Vec2::ZERO); *start.last().unwrap() as usize];
        for s in &all {
            for c in cells_of(s) {
                segments[count[c] as usize] = *s;
                count[c] += 1;
            }
        }
        RayGrid {
            min,
            max,
            cell,
            nx,
            ny,
            start,
            segments,
        }
    }

    /// Distance along the unit direction `dir` from `p` to the nearest segment, or `max_range`
    /// when none is hit nearer (as parry's `cast_local_ray` on each line, `solid`, gives it).
    pub(super) fn cast(&self, p: Vec2, dir: Vec2, max_range: f64) -> f64 {
        let ray = Ray::new(p, dir);
        // The part of the ray inside the grid's box: [t, end].
        let (mut t, mut end) = (0.0f64, max_range);
        for (o, d, lo, hi) in [
            (p.x, dir.x, self.min.x, self.max.x),
            (p.y, dir.y, self.min.y, self.max.y),
        ] {
            if d == 0.0 {
                if o < lo || o > hi {
                    return max_range;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                t = t.max(a.min(b));
                end = end.min(a.max(b));
            }
        }
        if t > end || t.is_nan() || end.is_nan() {
            return max_range;
        }
        let entry = p + dir * t;
        let (mut ix, mut iy) = (
            cell_index(entry.x, self.min.x, self.cell, self.nx),
            cell_index(entry.y, self.min.y, self.cell, self.ny),
        );
        // The ray's distance to the next cell boundary on each axis, and between boundaries.
        let next = |o: f64, d: f64, lo: f64, i: usize| {
            if d > 0.0 {
                (lo + (i + 1) as f64 * self.cell - o) / d
            } else if d < 0.0 {
                (lo + i as f64 * self.cell - o) / d
            } else {
                f64::INFINITY
            }
        };
        let (mut tx, mut ty) = (next(p.x, dir.x, self.min.x, ix), next(p.y, dir.y, self.min.y, iy));
        let (dx, dy) = (self.cell / dir.x.abs(), self.cell / dir.y.abs());
        let mut best = max_range;
        loop {
            let c = iy * self.nx + ix;
            for s in &self.segments[self.start[c] as usize..self.start[c + 1] as usize] {
                let (a, b) = (s.a - p, s.b - p);
                // A segment whose ends both lie off the ray's line on one side, or behind its
                // origin, by more than the rounding of these products, cannot be hit.
                let (ca, cb) = (cross(dir, a), cross(dir, b));
                if (ca > MARGIN && cb > MARGIN)
                    || (ca < -MARGIN && cb < -MARGIN)
                    || (a.dot(dir) < -MARGIN && b.dot(dir) < -MARGIN)
                {
                    continue;
                }
                if let Some(hit) = s.cast_local_ray(&ray, best, true) {
                    best = best.min(hit);
                }
            }
            let exit = tx.min(ty);
            if best < exit - MARGIN || exit >= end {
                return best;
            }
            let inside = if tx < ty {
                tx += dx;
                step(&mut ix, self.nx, dir.x > 0.0)
            } else {
                ty += dy;
                step(&mut iy, self.ny, dir.y > 0.0)
            };
            if !inside {
                return best;
            }
        }
    }
}

/// The cell, of `n` of side `cell` from `lo`, that coordinate `v` lies in (clamped to the grid).
fn cell_index(v: f64, lo: f64, cell: f64, n: usize) -> usize {
    (((v - lo) / cell).floor().max(0.0) as usize).min(n - 1)
}

/// Moves cell index `i` one cell up (`up`) or down an axis of `n` cells; false past either end.
fn step(i: &mut usize, n: usize, up: bool) -> bool {
    match (up, *i) {
        (true, k) if k + 1 < n => *i += 1,
        (false, k) if k > 0 => *i -= 1,
        _ => return false,
    }
    true
}

/// Cells of side `cell` that cover `length` (at least one).
fn cells_along(length: f64, cell: f64) -> usize {
    ((length / cell).ceil() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Lines of long segments spanning the whole box (a bank line may be so) are listed in a
    /// bounded number of cells, and the walk still finds what testing every segment finds.
    #[test]
    fn long_segments_stay_bounded_and_exact() {
        let zigzag: Vec<Vec2> = (0..3000)
            .map(|i| {
                Vec2::new(
                    if i % 2 == 0 { 0.0 } else { 2000.0 },
                    1000.0 * (i % 2) as f64 + 0.3 * i as f64,
                )
            })
            .collect();
        let short: Vec<Vec2> = (0..500).map(|i| Vec2::new(i as f64, -5.0)).collect();
        let grid = RayGrid::new(&[&zigzag, &short]);
        let n = zigzag.len() + short.len() - 2;
        assert!(
            grid.segments.len() <= ENTRIES_PER_SEGMENT * n + ENTRIES_FLOOR,
            "{}",
            grid.segments.len()
        );
        let all: Vec<Segment> = [&zigzag, &short]
            .iter()
            .flat_map(|l| l.windows(2).map(|w| Segment::new(w[0], w[1])))
            .collect();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for _ in 0..3000 {
            let p = Vec2::new(rng.random_range(-100.0..2100.0), rng.random_range(-100.0..2100.0));
            let dir = crate::geom::unit(rng.random_range(-4.0..4.0));
            let range = rng.random_range(0.5..3000.0);
            let ray = Ray::new(p, dir);
            let want = all
                .iter()
                .filter_map(|s| s.cast_local_ray(&ray, range, true))
                .fold(range, f64::min);
            assert_eq!(grid.cast(p, dir, range).to_bits(), want.to_bits(), "{p} {dir} {range}");
        }
    }
}
