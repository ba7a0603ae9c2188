//! Properties of procedurally generated rivers, over many seeds and parameter sets.

use asv_sim::geom::{Vec2, unit};
use asv_sim::river::{GeneratorParams, River};
use proptest::prelude::*;

fn params() -> impl Strategy<Value = GeneratorParams> {
    (
        any::<u64>(),
        300.0..1500.0f64,
        30.0..90.0f64,
        0.0..80.0f64,
        80.0..400.0f64,
    )
        .prop_map(|(seed, length, width_min, extra, radius)| GeneratorParams {
            seed,
            length,
            width_min,
            width_max: width_min + extra,
            max_curvature: 1.0 / radius,
            ..GeneratorParams::default()
        })
}

fn river(p: &GeneratorParams) -> River {
    p.generate().expect("generation succeeds for valid parameters")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn centreline_has_zero_offset_and_full_width_abeam(p in params(), frac in 0.02..0.98f64) {
        let r = river(&p);
        let s = frac * r.length();
        let c = r.point_at(s, 0.0);
        let f = r.frame(c);
        prop_assert!(f.offset.abs() < 1e-6, "offset {}", f.offset);
        prop_assert!((f.s - s).abs() < 1e-6, "station {} vs {}", f.s, s);
        // Beam measurement with the heading along the tangent: D_L + D_R equals the width within
        // 0.05 % (the bank polylines are chords of the offset curves, whose vertex normals turn
        // with the centreline, while the beam is square to one centreline segment).
        let (dl, dr) = r.beam_distances(c, f.tangent_heading, 1e4);
        let w = r.width_at(s);
        prop_assert!((dl + dr - w).abs() < 5e-4 * w, "{} + {} vs {}", dl, dr, w);
        // The closest bank points are never farther than the points abeam.
        let (nl, nr) = r.bank_distances(c);
        prop_assert!(nl <= dl + 1e-9 && nr <= dr + 1e-9, "nearest {} {} vs beam {} {}", nl, nr, dl, dr);
    }

    #[test]
    fn offsets_change_sign_across_the_centreline(p in params(), frac in 0.02..0.98f64, d in 0.5..20.0f64) {
        let r = river(&p);
        let s = frac * r.length();
        let d = d.min(0.4 * r.width_at(s));
        let left = r.frame(r.point_at(s, d));
        let right = r.frame(r.point_at(s, -d));
        prop_assert!(left.offset > 0.0 && right.offset < 0.0);
        // Within 0.1 %: near a vertex on the inside of a bend the nearest centreline point can lie
        // on the neighbouring segment.
        prop_assert!((left.offset - d).abs() < 1e-3 * d && (right.offset + d).abs() < 1e-3 * d, "{} {} vs {}", left.offset, right.offset, d);
    }

    #[test]
    fn station_increases_along_the_centreline(p in params()) {
        let r = river(&p);
        let c = r.centreline();
        let mut last = -1.0;
        for w in c.windows(2) {
            let mid = (w[0] + w[1]) * 0.5;
            let s = r.frame(mid).s;
            prop_assert!(s > last, "{} <= {}", s, last);
            last = s;
        }
    }

    #[test]
    fn banks_never_cross(p in params()) {
        let r = river(&p);
        // Rebuilding from the bank lines re-runs the crossing checks on them.
        prop_assert!(River::from_banks(r.left_bank().to_vec(), r.right_bank().to_vec()).is_ok());
        for (l, rr) in r.left_bank().iter().zip(r.right_bank()) {
            prop_assert!((*l - *rr).length() > 1.0);
        }
    }

    #[test]
    fn points_outside_the_banks_are_not_water(p in params(), frac in 0.05..0.95f64, beyond in 0.5..30.0f64) {
        let r = river(&p);
        let s = frac * r.length();
        let (hl, hr) = r.half_widths_at(s);
        prop_assert!(r.is_water(r.point_at(s, 0.0)));
        prop_assert!(!r.is_water(r.point_at(s, hl + beyond)));
        prop_assert!(!r.is_water(r.point_at(s, -hr - beyond)));
        prop_assert!(!r.frame(r.point_at(s, hl + beyond)).between_banks());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// A cursor following a vessel finds what the global (BVH) queries find.
    #[test]
    fn tracked_probes_equal_global_queries(p in params(), lateral in -0.8..0.8f64, wobble in 0.0..0.5f64) {
        let r = river(&p);
        let mut cursor = asv_sim::river::Cursor::default();
        let mut s = 1.0;
        while s < r.length() - 1.0 {
            let half = r.width_at(s) / 2.0;
            let pt = r.point_at(s, half * (lateral + wobble * (s * 0.05).sin()).clamp(-0.9, 0.9));
            let tracked = r.probe(pt, &mut cursor);
            let global = r.frame(pt);
            // Within 0.1 mm: a point a hair from a vertex may be put on the edge by one and on
            // the vertex by the other, whose offsets use the segment and the bisector normal.
            prop_assert!((tracked.frame.s - global.s).abs() < 1e-4, "s {} vs {}", tracked.frame.s, global.s);
            prop_assert!((tracked.frame.offset - global.offset).abs() < 1e-4, "offset {} vs {} at s {}", tracked.frame.offset, global.offset, s);
            let (dl, dr) = r.bank_distances(pt);
            // Exact within 10 m of a bank (where grounding is decided), within 0.1 % farther off
            // (a far kinked bank can leave the walk on a neighbouring local minimum).
            for (got, want) in [((tracked.left - pt).length(), dl), ((tracked.right - pt).length(), dr)] {
                let tol = if want < 10.0 { 1e-9 } else { 1e-3 * want };
                prop_assert!(got >= want - 1e-9 && got - want <= tol, "bank {} vs {} at s {}", got, want, s);
            }
            s += 0.25;
        }
    }
}

#[test]
fn same_seed_same_river_bit_for_bit() {
    let p = GeneratorParams {
        seed: 42,
        ..GeneratorParams::default()
    };
    let (a, b) = (river(&p), river(&p));
    assert_eq!(a.centreline(), b.centreline());
    assert_eq!(a.left_bank(), b.left_bank());
    assert_eq!(a.right_bank(), b.right_bank());
    let other = river(&GeneratorParams { seed: 43, ..p });
    assert_ne!(a.centreline(), other.centreline());
}

#[test]
fn beam_and_nearest_differ_at_a_heading_error() {
    // Along the beam the distances grow as 1/cos β; closest-point distances do not.
    let c: Vec<Vec2> = (0..=200).map(|i| Vec2::new(i as f64, 0.0)).collect();
    let r = River::from_centreline(c, vec![20.0; 201], vec![20.0; 201]).unwrap();
    let p = Vec2::new(100.0, 0.0);
    let beta = 0.3f64;
    let (dl, dr) = r.beam_distances(p, beta, 1e4);
    assert!((dl - 20.0 / beta.cos()).abs() < 1e-9 && (dr - 20.0 / beta.cos()).abs() < 1e-9);
    assert_eq!(r.bank_distances(p), (20.0, 20.0));
    assert!(r.ray_to_banks(p, unit(0.0), 50.0) == 50.0);
}
