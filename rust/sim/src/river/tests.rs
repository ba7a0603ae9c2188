use super::probe::{nearest_segment, segments};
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

/// The banks' ray grid gives what parry's two polylines give, bit for bit: rays from points in
/// the water, on and beyond the banks and outside the river's box, in any direction (the axes
/// too), of ranges from 0.5 m to past the river's size; on generated rivers, narrow and bendy
/// ones, the Kerian reach and banks of long, uneven segments.
#[test]
fn ray_grid_equals_the_polylines() {
    use rand::{RngExt, SeedableRng};
    let mut rivers: Vec<River> = (0..4)
        .map(|k| {
            GeneratorParams {
                seed: 7 + k,
                width_min: 40.0 + 20.0 * k as f64,
                max_curvature: 1.0 / (90.0 + 40.0 * k as f64),
                ..GeneratorParams::default()
            }
            .generate()
            .unwrap()
        })
        .collect();
    rivers.push(kerian_reach().unwrap());
    let zigzag = |y: f64, sign: f64| -> Vec<Vec2> {
        (0..=24)
            .map(|i| Vec2::new(i as f64 * 37.0, y + sign * 9.0 * (i % 3) as f64))
            .collect()
    };
    rivers.push(River::from_banks(zigzag(60.0, 1.0), zigzag(0.0, -1.0)).unwrap());
    // Rays along a straight bank, on it and a hair off it.
    let r = straight(300.0, 20.0);
    for y in [20.0, 20.0 - 1e-7, 20.0 + 1e-7, -20.0, 19.0, 0.0] {
        for dir in [
            Vec2::X,
            -Vec2::X,
            Vec2::new(1.0, 1e-9).normalize(),
            Vec2::new(1.0, -1e-9).normalize(),
        ] {
            let p = Vec2::new(150.0, y);
            let want = r.ray_to_bank(p, dir, 1e3, true).min(r.ray_to_bank(p, dir, 1e3, false));
            assert_eq!(r.ray_to_banks(p, dir, 1e3).to_bits(), want.to_bits(), "{p} along {dir}");
        }
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    for river in &rivers {
        let l = river.length();
        for i in 0..4000 {
            let s = rng.random_range(-50.0..l + 50.0);
            let (hl, hr) = river.half_widths_at(s.clamp(0.0, l));
            let offset = match i % 4 {
                0 => rng.random_range(-hr..hl),
                1 => hl * (1.0 + 1e-9 * rng.random_range(-1.0..1.0)),
                2 => rng.random_range(-3.0 * hr..3.0 * hl),
                _ => rng.random_range(-hr..hl) * 0.5,
            };
            let p = if i % 97 == 0 {
                Vec2::new(rng.random_range(-5e3..5e3), rng.random_range(-5e3..5e3))
            } else {
                river.point_at(s.clamp(0.0, l), offset)
            };
            let psi = if i % 7 == 0 {
                std::f64::consts::FRAC_PI_2 * (i % 4) as f64
            } else {
                rng.random_range(-4.0..4.0)
            };
            let dir = crate::geom::unit(psi);
            let dir = if i % 7 == 0 { dir.round() } else { dir };
            let range = [0.5, 100.0, 1000.0, 1e5][i % 4];
            let want = river
                .ray_to_bank(p, dir, range, true)
                .min(river.ray_to_bank(p, dir, range, false));
            let got = river.ray_to_banks(p, dir, range);
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "ray from {p} along {dir}, range {range}: {got} != {want}"
            );
        }
    }
}
