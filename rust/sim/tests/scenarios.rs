//! Scenario parsing and validation: bad input is an error naming the field and the value.

use asv_sim::Error;
use asv_sim::river::Crs;
use asv_sim::scenario::Scenario;

fn err(text: &str) -> String {
    match Scenario::from_toml_str(text).and_then(|s| s.build().map(|_| ())) {
        Ok(()) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn toml_round_trip_of_builtin_scenarios() {
    for name in Scenario::BUILTIN {
        let s = Scenario::builtin(name).unwrap();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml_str(&text).unwrap(), s, "{text}");
    }
}

#[test]
fn bad_scenarios_name_the_field() {
    let cases = [
        ("colour = 3", "colour"),
        ("[asv]\nspeeed = 2.0", "speeed"),
        ("[asv]\nspeed = nan", "asv.speed"),
        ("[asv]\nspeed = -1.0", "asv.speed"),
        ("[river]\nkind = \"generated\"\nwidth_min = -5.0", "river.width_min"),
        (
            "[river]\nkind = \"generated\"\nwidth_min = 80.0\nwidth_max = 50.0",
            "river.width_max",
        ),
        ("[river]\nkind = \"lake\"", "lake"),
        ("[sim]\ndt = 0.3\ncontrol_dt = 1.0", "sim.control_dt"),
        ("[asv]\nposition = [0.0, 500.0]", "asv.position"),
        (
            "[[obstacles]]\nposition = [0.0, 1e9]\nradius = 5.0",
            "obstacles[0].position",
        ),
        ("[[obstacles]]\nstation = 100.0\nradius = 0.0", "obstacles[0].radius"),
        ("[[targets]]\nstation = 5000.0\nspeed = 1.0", "targets[0].station"),
        ("[[targets]]\nstation = 500.0\nspeed = inf", "targets[0].speed"),
        (
            "[[targets]]\nstation = 500.0\nspeed = 1.0\nlanding_offset = 20.0\navoidance = \"gecui-apf\"",
            "targets[0].avoidance",
        ),
        (
            "[[targets]]\nstation = 500.0\nspeed = 1.0\nconduct = \"keeps-rules\"\navoidance = \"colreg-apf\"",
            "targets[0].avoidance",
        ),
        (
            "[[targets]]\nstation = 500.0\nspeed = 1.0\nlanding_offset = 5000.0",
            "targets[0].landing_offset",
        ),
        (
            "[[targets]]\nstation = 500.0\nspeed = 1.0\nconduct = \"polite\"",
            "polite",
        ),
        (
            "[river]\nkind = \"csv\"\npath = \"/nonexistent/banks.csv\"",
            "/nonexistent/banks.csv",
        ),
        ("[asv\nspeed = 1", "line 1"),
    ];
    for (text, needle) in cases {
        let msg = err(text);
        assert!(msg.contains(needle), "{text:?} -> {msg:?} lacks {needle:?}");
    }
}

#[test]
fn malformed_bank_files_name_the_problem() {
    use asv_sim::river::River;
    let bad_geojson = [
        ("{not json", "GeoJSON"),
        (r#"{"type": "Point", "coordinates": [1, 2]}"#, "geometry.type"),
        (r#"{"type": "LineString", "coordinates": [[0, 0], [1, 0]]}"#, "features"),
        (
            r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[0,0],[10,0],[10,5],[0,5],[0,0]]]}}"#,
            "left_count",
        ),
    ];
    for (text, needle) in bad_geojson {
        let e = River::from_geojson_str(text, Some(Crs::Planar))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{text} -> {e}");
    }
    let bad_csv = [
        ("side,x,y\nleft,0,0\n", "bank"),
        ("bank,x,y\nleft,0,zero\n", "row 2 y"),
        ("bank,x,y\nmiddle,0,0\n", "row 2 bank"),
        ("bank,x,y\nleft,0,10\nleft,100,10\nright,0,-10\n", "right_bank"),
        (
            "bank,x,y\nleft,0,10\nleft,50,10\nleft,100,-10\nright,0,-10\nright,50,-10\nright,100,10\n",
            "cross",
        ),
    ];
    for (text, needle) in bad_csv {
        let e = River::from_csv_str(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?} -> {e}");
    }
}

#[test]
fn loaders_agree_with_each_other() {
    use asv_sim::river::River;
    let left: Vec<String> = (0..=20)
        .map(|i| format!("left,{},{}", i * 10, 30.0 + (i as f64 * 0.3).sin() * 5.0))
        .collect();
    let right: Vec<String> = (0..=20)
        .map(|i| format!("right,{},{}", i * 10, -30.0 + (i as f64 * 0.3).sin() * 5.0))
        .collect();
    let csv = format!("bank,x,y\n{}\n{}\n", left.join("\n"), right.join("\n"));
    let from_csv = River::from_csv_str(&csv).unwrap();
    let coords = |rows: &[String]| {
        rows.iter()
            .map(|r| {
                let f: Vec<&str> = r.split(',').collect();
                format!("[{},{}]", f[1], f[2])
            })
            .collect::<Vec<_>>()
            .join(",")
    };
    let gj = format!(
        r#"{{"type":"FeatureCollection","features":[
        {{"type":"Feature","properties":{{"bank":"right"}},"geometry":{{"type":"LineString","coordinates":[{}]}}}},
        {{"type":"Feature","properties":{{"bank":"left"}},"geometry":{{"type":"LineString","coordinates":[{}]}}}}]}}"#,
        coords(&right),
        coords(&left)
    );
    let from_gj = River::from_geojson_str(&gj, Some(Crs::Planar)).unwrap();
    assert_eq!(from_csv.centreline(), from_gj.centreline());
    // The centreline is equidistant from both banks; with both banks of the same shape it runs
    // (within the kinks of their 10 m polylines) through their midpoints.
    let f = from_csv.frame(asv_sim::Vec2::new(100.0, 5.0 * 3.0f64.sin()));
    assert!((f.half_left - f.half_right).abs() < 1e-6, "{f:?}");
    assert!(f.offset.abs() < 0.05 && (f.width() - 60.0).abs() < 1.0, "{f:?}");
    // A Polygon listing the left bank then the right bank backwards gives the same river.
    let mut ring: Vec<String> = left.clone();
    ring.extend(right.iter().rev().cloned());
    let poly = format!(
        r#"{{"type":"Feature","properties":{{"left_count":21}},"geometry":{{"type":"Polygon","coordinates":[[{}]]}}}}"#,
        coords(&ring)
    );
    assert_eq!(
        River::from_geojson_str(&poly, Some(Crs::Planar)).unwrap().centreline(),
        from_csv.centreline()
    );
}

#[test]
fn errors_are_values_not_panics() {
    // Error is a plain value the bindings turn into ValueError.
    let e = Scenario::builtin("nope").unwrap_err();
    assert!(matches!(e, Error::Invalid { .. }));
}
