//! River files as users have them: an OpenStreetMap-style water polygon with its centreline split
//! into the same banks as the two bank lines it was drawn from, whatever vertex the ring starts
//! at, whichever way round it runs, and whether the centreline stops short of the polygon's ends
//! or runs on past them; and the refusals of what cannot be split.

use asv_sim::Error;
use asv_sim::geom::Vec2;
use asv_sim::river::{Crs, River, split_water_polygon};

/// A bending reach 400 m long: banks 30 m either side of a sine centreline, 10 m vertices.
fn banks() -> (Vec<Vec2>, Vec<Vec2>) {
    let at = |i: usize, side: f64| {
        let x = i as f64 * 10.0;
        Vec2::new(x, side + 20.0 * (x / 90.0).sin())
    };
    (
        (0..=40).map(|i| at(i, 30.0)).collect(),
        (0..=40).map(|i| at(i, -30.0)).collect(),
    )
}

fn ring_of(left: &[Vec2], right: &[Vec2], start: usize, reversed: bool) -> Vec<Vec2> {
    let mut ring: Vec<Vec2> = left.iter().chain(right.iter().rev()).copied().collect();
    if reversed {
        ring.reverse();
    }
    let n = ring.len();
    ring.rotate_left(start % n);
    ring
}

/// The centreline of `left` and `right` paired vertex by vertex, from `from` to `to` (fractions of
/// the reach; below 0 or above 1 it runs on straight past the ends).
fn centreline(left: &[Vec2], right: &[Vec2], from: f64, to: f64) -> Vec<Vec2> {
    let mid: Vec<Vec2> = left.iter().zip(right).map(|(a, b)| (*a + *b) * 0.5).collect();
    let n = mid.len() - 1;
    let at = |f: f64| {
        let k = ((f * n as f64).floor().max(0.0) as usize).min(n - 1);
        let t = f * n as f64 - k as f64;
        mid[k] + (mid[k + 1] - mid[k]) * t
    };
    let mut line = vec![at(from)];
    line.extend(mid.iter().enumerate().filter_map(|(i, p)| {
        let f = i as f64 / n as f64;
        (f > from && f < to).then_some(*p)
    }));
    line.push(at(to));
    line
}

#[test]
fn a_water_polygon_and_its_centreline_give_the_banks_it_was_drawn_from() {
    let (left, right) = banks();
    let reference = River::from_banks(left.clone(), right.clone()).unwrap();
    for start in [0, 7, 40, 41, 55, 81] {
        for reversed in [false, true] {
            for (from, to) in [(-0.2, 1.2), (0.0, 1.0), (-0.05, 1.0), (0.0, 1.3)] {
                let ring = ring_of(&left, &right, start, reversed);
                let centre = centreline(&left, &right, from, to);
                let case = format!("start {start}, reversed {reversed}, centreline {from}..{to}");
                let (l, r) = split_water_polygon(&ring, &centre).unwrap_or_else(|e| panic!("{case}: {e}"));
                assert_eq!((&l, &r), (&left, &right), "{case}");
                let river = River::from_banks(l, r).unwrap();
                assert_eq!(river.centreline(), reference.centreline(), "{case}");
            }
        }
    }
}

/// Points as GeoJSON coordinates, `[x,y],[x,y],…`.
fn coords(pts: &[Vec2]) -> String {
    pts.iter()
        .map(|p| format!("[{},{}]", p.x, p.y))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn a_geojson_water_polygon_with_a_waterway_loads_as_its_bank_lines() {
    let (left, right) = banks();
    let mut ring = ring_of(&left, &right, 13, true);
    let first = ring[0];
    ring.push(first);
    let text = format!(
        r#"{{"type":"FeatureCollection","features":[
        {{"type":"Feature","properties":{{"natural":"water"}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}},
        {{"type":"Feature","properties":{{"waterway":"river"}},"geometry":{{"type":"LineString","coordinates":[{}]}}}}]}}"#,
        coords(&ring),
        coords(&centreline(&left, &right, -0.1, 1.1))
    );
    let river = River::from_geojson_str(&text, Some(Crs::Planar)).unwrap();
    let reference = River::from_banks(left, right).unwrap();
    assert_eq!(river.centreline(), reference.centreline());
    // The same document with a `crs` member naming a projected CRS (GeoJSON 2008) is read as metres.
    let declared = text.replacen(
        r#"{"type":"FeatureCollection","#,
        r#"{"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32647"}},"#,
        1,
    );
    assert_eq!(
        River::from_geojson_str(&declared, None).unwrap().centreline(),
        reference.centreline()
    );
    // Without either, RFC 7946 says degrees: 400 is no longitude.
    let e = River::from_geojson_str(&text, None).unwrap_err().to_string();
    assert!(e.contains("longitude and latitude") && e.contains("planar"), "{e}");
}

#[test]
fn a_centreline_that_stops_short_in_the_water_is_refused() {
    // Straight extension past an end that stops short would leave through a bank in a bend
    // (a reach 80 m wide turning 90° left: the ray from the end heads into the outer bank).
    let (left, right) = banks();
    let ring = ring_of(&left, &right, 0, false);
    for (from, to, end) in [(0.1, 1.1, "first"), (-0.1, 0.9, "last"), (-0.05, 0.6, "last")] {
        let e = split_water_polygon(&ring, &centreline(&left, &right, from, to))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("{end} vertex lies inside the water polygon")),
            "{e}"
        );
    }
    let bend_left: Vec<Vec2> = (0..=12)
        .map(|i| Vec2::new(i as f64 * 100.0, 40.0))
        .chain((1..=6).map(|k| {
            let a = k as f64 * (std::f64::consts::PI / 12.0);
            Vec2::new(1200.0 + 260.0 * a.sin(), 40.0 + 260.0 * (1.0 - a.cos()))
        }))
        .collect();
    let bend_right: Vec<Vec2> = (0..=12)
        .map(|i| Vec2::new(i as f64 * 100.0, -40.0))
        .chain((1..=6).map(|k| {
            let a = k as f64 * (std::f64::consts::PI / 12.0);
            Vec2::new(1200.0 + 340.0 * a.sin(), -40.0 + 340.0 * (1.0 - a.cos()))
        }))
        .collect();
    let ring = ring_of(&bend_left, &bend_right, 3, false);
    let short: Vec<Vec2> = (-1..=11).map(|i| Vec2::new(i as f64 * 100.0 + 18.6, 0.0)).collect();
    let e = split_water_polygon(&ring, &short).unwrap_err().to_string();
    assert!(e.contains("last vertex lies inside the water polygon"), "{e}");
}

#[test]
fn bank_labels_and_left_counts_that_cannot_be_meant_are_refused() {
    let (left, right) = banks();
    let feature = |pts: &[Vec2], bank: &str| {
        format!(
            r#"{{"type":"Feature","properties":{{"bank":"{bank}"}},"geometry":{{"type":"LineString","coordinates":[{}]}}}}"#,
            coords(pts)
        )
    };
    for bank in ["left", "right"] {
        let text = format!(
            r#"{{"type":"FeatureCollection","features":[{},{}]}}"#,
            feature(&right, bank),
            feature(&left, bank)
        );
        let e = River::from_geojson_str(&text, Some(Crs::Planar))
            .unwrap_err()
            .to_string();
        assert!(e.contains("properties.bank") && e.contains("twice"), "{e}");
    }
    let mut ring = ring_of(&left, &right, 0, false);
    ring.push(ring[0]);
    let polygon = format!(
        r#"{{"type":"Feature","properties":{{"left_count":"41"}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}}"#,
        coords(&ring)
    );
    let e = River::from_geojson_str(&polygon, Some(Crs::Planar))
        .unwrap_err()
        .to_string();
    assert!(e.contains("properties.left_count") && e.contains("whole number"), "{e}");
    // `"crs": null` declares nothing: RFC 7946's degrees, which 400 is not.
    let null = polygon
        .replacen(r#""left_count":"41""#, r#""left_count":41"#, 1)
        .replacen(r#"{"type":"Feature","#, r#"{"type":"Feature","crs":null,"#, 1);
    let e = River::from_geojson_str(&null, None).unwrap_err().to_string();
    assert!(e.contains("longitude and latitude"), "{e}");
}

#[test]
fn what_cannot_be_split_is_refused_saying_why() {
    let (left, right) = banks();
    let ring = ring_of(&left, &right, 0, false);
    let far: Vec<Vec2> = vec![Vec2::new(0.0, 500.0), Vec2::new(400.0, 500.0)];
    let across: Vec<Vec2> = vec![Vec2::new(200.0, -100.0), Vec2::new(200.0, -90.0)];
    let short: Vec<Vec2> = vec![Vec2::new(-50.0, 0.0), Vec2::new(-40.0, 0.0), Vec2::new(-30.0, 0.0)];
    for (centre, needle) in [(far, "no vertex"), (across, "no vertex"), (short, "no vertex")] {
        let e = split_water_polygon(&ring, &centre).unwrap_err().to_string();
        assert!(e.contains("LineString") && e.contains(needle), "{e}");
    }
    let e = split_water_polygon(&ring[..3], &left).unwrap_err();
    assert!(matches!(e, Error::Invalid { .. }), "{e}");
    let hole =
        r#"{"type":"Polygon","coordinates":[[[0,0],[100,0],[100,50],[0,50],[0,0]],[[40,20],[60,20],[60,30],[40,20]]]}"#;
    let e = River::from_geojson_str(hole, Some(Crs::Planar))
        .unwrap_err()
        .to_string();
    assert!(e.contains("islands"), "{e}");
}

mod props {
    use super::*;
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = (f64, f64)> {
        prop_oneof![
            6 => (-500.0f64..500.0, -500.0f64..500.0),
            1 => (prop_oneof![Just(0.0), Just(1e300), Just(-1e300), Just(f64::NAN)], -1.0f64..1.0),
        ]
    }

    fn line(max: usize) -> impl Strategy<Value = Vec<(f64, f64)>> {
        proptest::collection::vec(point(), 0..max)
    }

    fn tuple_coords(pts: &[(f64, f64)]) -> String {
        pts.iter()
            .map(|(x, y)| format!("[{},{}]", finite(*x), finite(*y)))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// JSON has no NaN: write it as a huge number, which the loader must refuse too.
    fn finite(v: f64) -> f64 {
        if v.is_finite() { v } else { 1e308 }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

        #[test]
        fn any_water_polygon_and_centreline_split_or_name_the_geometry(ring in line(40), centre in line(12)) {
            let pts = |v: &[(f64, f64)]| v.iter().map(|(x, y)| Vec2::new(*x, *y)).collect::<Vec<_>>();
            match split_water_polygon(&pts(&ring), &pts(&centre)) {
                Ok((l, r)) => prop_assert!(l.len() >= 2 && r.len() >= 2),
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.contains("LineString") || msg.contains("Polygon"), "{msg}");
                }
            }
        }

        #[test]
        fn any_geojson_in_degrees_or_metres_loads_or_names_the_field(
            ring in line(30),
            centre in line(10),
            scale in prop_oneof![Just(1e-4), Just(0.01), Just(1.0)],
            planar in any::<bool>(),
        ) {
            // Near the paper's river in degrees (or anywhere in metres), a polygon with a centreline.
            let shift = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
                v.iter().map(|(x, y)| (100.5 + x * scale, 5.1 + y * scale)).collect()
            };
            let (ring, centre) = if planar { (ring, centre) } else { (shift(&ring), shift(&centre)) };
            let text = format!(
                r#"{{"type":"FeatureCollection","features":[
                {{"type":"Feature","properties":{{}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}},
                {{"type":"Feature","properties":{{}},"geometry":{{"type":"LineString","coordinates":[{}]}}}}]}}"#,
                tuple_coords(&ring),
                tuple_coords(&centre)
            );
            let crs = if planar { Some(Crs::Planar) } else { None };
            if let Err(e) = River::from_geojson_str(&text, crs) {
                let msg = e.to_string();
                prop_assert!(msg.contains('`') || msg.contains("could not"), "{msg}");
            }
        }
    }
}
