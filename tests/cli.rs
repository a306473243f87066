//! The `slvd` binary on small inputs: output schema and content, errors, exit codes.

mod runner;

use runner::slvd_with_input as slvd;
use serde_json::Value;
use std::process::{Command, Output};

fn stdout(output: &Output) -> String {
    String::from_utf8(output.stdout.clone()).unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8(output.stderr.clone()).unwrap()
}

fn json(output: &Output) -> Value {
    assert!(output.status.success(), "slvd failed: {}", stderr(output));
    serde_json::from_str(&stdout(output)).expect("valid JSON")
}

/// Four caps around a tetrahedron, a small cap hidden inside cap 0, and a duplicate of cap 1.
const TETRAHEDRON: &str = "# a comment\nname,lon,lat,radius\n\
    north,0,90,30\nA,0,-30,30\n\nB,120,-30,30\nC,240,-30,30\nhidden,0,89,1\nagain,0,-30,30\n";

#[test]
fn diagram_json_schema_and_content() {
    for method in ["clip", "hull"] {
        let value = json(&slvd(&["diagram", "-", "--method", method], TETRAHEDRON));
        assert_eq!(value["n"], 6);
        assert_eq!(value["method"], method);
        assert_eq!(value["vertices"].as_array().unwrap().len(), 4);
        let cells = value["cells"].as_array().unwrap();
        assert_eq!(cells.len(), 6);
        assert!(cells[4].is_null(), "the hidden cap has no cell");
        assert!(cells[5].is_null(), "the duplicate has no cell");
        let mut area = 0.0;
        for cell in &cells[..4] {
            let vertices = cell["vertices"].as_array().unwrap();
            assert_eq!(vertices.len(), 3);
            assert_eq!(cell["neighbors"].as_array().unwrap().len(), 3);
            area += cell["area"].as_f64().unwrap();
        }
        assert!((area - 4.0 * std::f64::consts::PI).abs() < 1e-9);
        let delaunay: Vec<[u64; 2]> = value["delaunay"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_u64().unwrap(), p[1].as_u64().unwrap()])
            .collect();
        assert_eq!(delaunay, [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]);
        let edges = value["edges"].as_array().unwrap();
        assert_eq!(edges.len(), 6);
        for edge in edges {
            assert_eq!(edge["vertices"].as_array().unwrap().len(), 2);
            let normal: Vec<f64> = edge["normal"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let length = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((length - 1.0).abs() < 1e-12);
        }
        assert_eq!(value["duplicates"], serde_json::json!([[5, 1]]));
    }
}

#[test]
fn two_caps_give_one_full_circle_edge() {
    let value = json(&slvd(
        &["diagram", "-"],
        "x,y,z,radius\n0,0,1,10\n0,0,-3,20\n",
    ));
    assert_eq!(value["vertices"], serde_json::json!([]));
    assert_eq!(value["edges"][0]["cells"], serde_json::json!([0, 1]));
    assert_eq!(value["edges"][0]["vertices"], serde_json::json!([]));
    assert_eq!(
        value["edges"][0]["normal"],
        serde_json::json!([0.0, 0.0, 1.0])
    );
}

#[test]
fn summary_counts() {
    let value = json(&slvd(&["diagram", "-", "--format", "summary"], TETRAHEDRON));
    assert_eq!(value["caps"], 6);
    assert_eq!(value["nonempty_cells"], 4);
    assert_eq!(value["vertices"], 4);
    assert_eq!(value["edges"], 6);
    assert_eq!(value["duplicates"], 1);
    assert!(value["exact_fallbacks_total"].as_u64().is_some());
    assert!(value["construction_seconds"].as_f64().unwrap() >= 0.0);
}

#[test]
fn output_file_and_bundled_input() {
    let path = std::env::temp_dir().join(format!("slvd-cli-test-{}.json", std::process::id()));
    let out = path.to_str().unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/cities.csv");
    let output = slvd(&["diagram", data, "--radius-unit", "km", "-o", out], "");
    assert!(output.status.success(), "{}", stderr(&output));
    let value: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(value["n"], 40);
}

#[test]
fn check_agrees_and_exits_zero() {
    let output = slvd(&["check", "-"], TETRAHEDRON);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let report = stdout(&output);
    assert!(report.contains("agreement: yes"), "{report}");
    assert!(report.contains("clip") && report.contains("hull"));
}

#[test]
fn explain_pairs_the_tetrahedron() {
    let four = "lon,lat,radius\n0,90,30\n0,-30,30\n120,-30,30\n240,-30,30\n";
    let output = slvd(&["explain", "-"], four);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    // Each of the four vertices pairs with the facet of the same three dual points.
    assert_eq!(text.matches("  <->  facet f").count(), 4, "{text}");
    assert!(text.contains("on planes 1 2 3: x = (+0.000000, +0.000000, -1.732051)"));
    assert!(text.contains("facet f") && text.contains("of P1* P2* P3*"));
    assert_eq!(text.matches("<->  hull edge").count(), 6);
    assert_eq!(text.matches("<->  hull vertex").count(), 4);
    assert!(!text.contains("disagree"));
    // All caps in one small region: I(G) is unbounded.
    let clustered = "lon,lat,radius\n0,0,1\n1,0,1\n0,1,1\n0.3,0.3,0.1\n";
    let text = stdout(&slvd(&["explain", "-"], clustered));
    assert!(text.contains("at infinity: I(G) unbounded in this direction"));
    let hidden = "lon,lat,radius\n0,90,30\n0,-30,30\n120,-30,30\n240,-30,30\n0,89,1\n";
    let text = stdout(&slvd(&["explain", "-"], hidden));
    assert!(text.contains("plane of cap 4 cuts nothing from I(G)"));
    assert!(text.contains("P4* lies inside or on C(G*)"));
}

/// Bad input exits with 2 and a message naming the row (and line) and the column.
#[test]
fn bad_inputs_name_row_and_column() {
    let cases = [
        (
            "lon,lat,radius\n0,0,1\n0,abc,1\n",
            "row 1 (line 3), column lat",
        ),
        (
            "lon,lat,radius\n0,0,1\nnan,0,1\n",
            "row 1 (line 3), column lon",
        ),
        ("lon,lat,radius\n0,0,inf\n", "row 0 (line 2), column radius"),
        ("x,y,z,radius\n0,0,0,1\n", "row 0 (line 2), column x,y,z"),
        ("lon,lat,radius\n0,0,-1\n", "column radius"),
        ("lon,lat,radius\n0,0,90\n", "column radius"),
        ("lon,lat,radius\n0,91,1\n", "column lat"),
        ("lon,lat,radius\n# only a comment\n", "no data rows"),
        ("lon,lat\n0,0\n", "no radius column: expected `radius`"),
        ("a,b,radius\n0,0,1\n", "GIS) nor `x,y,z` columns"),
        ("lon,lat,radius\n0,0,1\n0,0\n", "row 1 (line 3): 2 fields"),
    ];
    for (input, expected) in cases {
        for command in ["diagram", "check", "explain"] {
            let output = slvd(&[command, "-"], input);
            assert_eq!(output.status.code(), Some(2), "{command} on {input:?}");
            let message = stderr(&output);
            assert!(
                message.starts_with("slvd: -: ") && message.contains(expected),
                "{command} on {input:?}: {message}"
            );
            assert!(!message.contains("panicked"), "{message}");
        }
    }
    let output = slvd(&["diagram", "/nonexistent/caps.csv"], "");
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("/nonexistent/caps.csv: cannot open"));
    let output = slvd(
        &[
            "diagram",
            "-",
            "--radius-unit",
            "km",
            "--sphere-radius-km",
            "-1",
        ],
        "",
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("--sphere-radius-km"));
}

#[test]
fn radius_units() {
    // 1111.95 km on the Earth is 10 degrees; 10 degrees = 0.174533 rad.
    let deg = json(&slvd(&["diagram", "-"], "lon,lat,radius\n0,0,10\n0,5,3\n"));
    let km = json(&slvd(
        &[
            "diagram",
            "-",
            "--radius-unit",
            "km",
            "--sphere-radius-km",
            "6371",
        ],
        "lon,lat,radius\n0,0,1111.949\n0,5,333.585\n",
    ));
    let rad = json(&slvd(
        &["diagram", "-", "--radius-unit", "rad"],
        "lon,lat,radius\n0,0,0.17453293\n0,5,0.05235988\n",
    ));
    for other in [&km, &rad] {
        let (a, b) = (&deg["edges"][0]["normal"], &other["edges"][0]["normal"]);
        for k in 0..3 {
            assert!((a[k].as_f64().unwrap() - b[k].as_f64().unwrap()).abs() < 1e-5);
        }
    }
}

/// Write `text` to a fresh temporary file named after `name`; the caller removes it.
fn temporary(name: &str, text: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("slvd-cli-{name}-{}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

fn floats(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Area of a cap of angular radius `r`.
fn cap_area(r: f64) -> f64 {
    2.0 * std::f64::consts::PI * (1.0 - r.cos())
}

/// Two caps of radius 15 degrees with centres 20 degrees apart on the equator.
const OVERLAPPING: &str = "lon,lat,radius\n0,0,15\n20,0,15\n";

#[test]
fn union_of_two_overlapping_caps() {
    let (r, d) = (15f64.to_radians(), 20f64.to_radians());
    // The lens cap_0 ∩ cap_1 by Gauss-Bonnet: two corners turning by the angle `g` between
    // the radii there, two arcs spanning `2 b` around their centres.
    let g = ((d.cos() - r.cos() * r.cos()) / (r.sin() * r.sin())).acos();
    let b = ((r.cos() - d.cos() * r.cos()) / (d.sin() * r.sin())).acos();
    let lens = 2.0 * (std::f64::consts::PI - g - 2.0 * b * r.cos());
    let expected = 2.0 * cap_area(r) - lens;
    // The crossings: on the meridian 10 degrees, where cos 15 = cos 10 cos(lat).
    let lat = (r.cos() / 10f64.to_radians().cos()).acos();
    let crossing = |sign: f64| {
        let (lon, lat) = (10f64.to_radians(), sign * lat);
        [lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin()]
    };
    for method in ["clip", "hull"] {
        let value = json(&slvd(
            &[
                "union",
                "-",
                "--method",
                method,
                "--contributions",
                "--sphere-radius-km",
                "2",
            ],
            OVERLAPPING,
        ));
        let area = value["area"].as_f64().unwrap();
        assert!((area - expected).abs() < 1e-12, "{area} vs {expected}");
        assert!((value["area_km2"].as_f64().unwrap() - 4.0 * area).abs() < 1e-12);
        let shares = floats(&value["contributions"]);
        assert_eq!(shares.len(), 2);
        assert!((shares[0] - expected / 2.0).abs() < 1e-12);
        assert!((shares[0] + shares[1] - area).abs() < 1e-12);
        assert_eq!(value["loops"], serde_json::json!([[0, 1]]));
        let arcs = value["arcs"].as_array().unwrap();
        assert_eq!(arcs.len(), 2);
        // Counter-clockwise around cap 0 (seen from outside) the outer arc runs from the
        // northern crossing to the southern one; the arc of cap 1 closes the loop.
        let expected_ends = [(0, 1.0, -1.0), (1, -1.0, 1.0)];
        for (arc, (circle, from, to)) in arcs.iter().zip(expected_ends) {
            assert_eq!(arc["circle"], circle);
            for (got, sign) in [(&arc["from"], from), (&arc["to"], to)] {
                let (got, want) = (floats(got), crossing(sign));
                for k in 0..3 {
                    assert!((got[k] - want[k]).abs() < 1e-12, "{arc}");
                }
            }
        }
    }
    let value = json(&slvd(&["components", "-"], OVERLAPPING));
    assert_eq!(value, serde_json::json!({"count": 1, "component": [0, 0]}));
}

#[test]
fn two_far_caps_two_components_two_full_circles() {
    let input = "lon,lat,radius\n0,0,15\n180,0,10\n";
    let value = json(&slvd(&["union", "-"], input));
    let expected = cap_area(15f64.to_radians()) + cap_area(10f64.to_radians());
    assert!((value["area"].as_f64().unwrap() - expected).abs() < 1e-12);
    let earth = 6371.0088f64;
    let km2 = value["area_km2"].as_f64().unwrap();
    assert!((km2 - expected * earth * earth).abs() < 1e-6 * km2);
    let arcs = value["arcs"].as_array().unwrap();
    for (k, arc) in arcs.iter().enumerate() {
        assert_eq!(
            (arc["circle"].as_u64(), arc["full"].as_bool()),
            (Some(k as u64), Some(true))
        );
        // A whole circle starts and ends at one point of it.
        assert_eq!(arc["from"], arc["to"]);
        let (centre, r) = [([1.0, 0.0, 0.0], 15f64), ([-1.0, 0.0, 0.0], 10f64)][k];
        let p = floats(&arc["from"]);
        let cos: f64 = (0..3).map(|j| p[j] * centre[j]).sum();
        assert!((cos - r.to_radians().cos()).abs() < 1e-12, "{arc}");
    }
    assert_eq!(arcs.len(), 2);
    assert_eq!(value["loops"], serde_json::json!([[0], [1]]));
    assert!(value.get("contributions").is_none());
    let value = json(&slvd(&["components", "-"], input));
    assert_eq!(value, serde_json::json!({"count": 2, "component": [0, 1]}));
}

#[test]
fn components_chain_and_hidden_cap() {
    // 0 and 2 meet, 1 is alone, 3 lies inside 0 (an empty cell), 4 repeats 1.
    let input = "lon,lat,radius\n0,0,10\n90,0,5\n15,0,10\n1,0,1\n90,0,5\n";
    let value = json(&slvd(&["components", "-", "--method", "hull"], input));
    assert_eq!(
        value,
        serde_json::json!({"count": 2, "component": [0, 1, 0, 0, 1]})
    );
}

#[test]
fn locate_points_in_order_ties_and_boundary() {
    // Cap 0 is the single point (1,0,0): radius 0, cos 0 = 1 exactly, so the query (1,0,0)
    // lies exactly on its circle (L_0 = 1) and is inside the union. Cap 2 repeats cap 1 (a
    // duplicate is never the answer). At (-1,0,0) caps 1, 3, 4 tie exactly (L = 0): the
    // answer is the smallest index, 1; at lon 180 caps 1 and 4 tie.
    let caps = temporary(
        "locate-caps",
        "x,y,z,radius\n1,0,0,0\n0,0,1,20\n0,0,1,20\n0,-1,0,30\n0,0,-1,20\n",
    );
    let caps_path = caps.to_str().unwrap();
    let points = "# queries\nlon,lat\n0,0\n0,90\n\n45,89\n-90,10\n10,-5\n180,0\n";
    let output = slvd(&["locate", caps_path, "-"], points);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        stdout(&output),
        "cell,inside\n0,true\n1,true\n1,true\n3,true\n0,false\n1,false\n"
    );
    // The same points as vectors, through a file, into a file, with the other method.
    let points = temporary(
        "locate-points",
        "x,y,z\n2,0,0\n0,0,5\n0,-1,0.2\n-1,0,0\n0,0,-1\n",
    );
    let out = std::env::temp_dir().join(format!("slvd-cli-locate-{}.csv", std::process::id()));
    let output = slvd(
        &[
            "locate",
            caps_path,
            points.to_str().unwrap(),
            "--method",
            "hull",
            "-o",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let written = std::fs::read_to_string(&out).unwrap();
    for path in [&caps, &points, &out] {
        std::fs::remove_file(path).unwrap();
    }
    assert_eq!(
        written,
        "cell,inside\n0,true\n1,true\n3,true\n1,false\n4,true\n"
    );
}

#[test]
fn locate_bad_points_name_row_and_column() {
    let caps = temporary("bad-points-caps", OVERLAPPING);
    let caps_path = caps.to_str().unwrap();
    let cases = [
        ("lon,lat\n0,0\n# c\n0,abc\n", "row 1 (line 4), column lat"),
        ("lon,lat\n0,95\n", "row 0 (line 2), column lat"),
        ("x,y,z\n1,0,0\n0,0,0\n", "row 1 (line 3), column x,y,z"),
        ("x,y,z\n1,nan,0\n", "row 0 (line 2), column y"),
        ("lon,lat\n0,0\n1\n", "row 1 (line 3): 1 fields"),
        ("lon\n0\n", "no column `lat`"),
        ("lon,lat\n", "no data rows"),
    ];
    for (points, expected) in cases {
        let output = slvd(&["locate", caps_path, "-", "--quiet"], points);
        assert_eq!(output.status.code(), Some(2), "{points:?}");
        let message = stderr(&output);
        assert!(
            message.starts_with("slvd: -: ") && message.contains(expected),
            "{points:?}: {message}"
        );
        assert!(!message.contains("panicked"), "{message}");
    }
    let output = slvd(&["locate", "-", "-"], OVERLAPPING);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("both be read from standard input"));
    let output = slvd(&["locate", caps_path, "/nonexistent/points.csv"], "");
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("/nonexistent/points.csv: cannot open"));
    std::fs::remove_file(&caps).unwrap();
    // Bad caps are reported by every query command like by `diagram`.
    for command in [
        &["union", "-"][..],
        &["components", "-"],
        &["locate", "-", "x"],
    ] {
        let output = slvd(command, "lon,lat,radius\n0,0,1\n0,abc,1\n");
        assert_eq!(output.status.code(), Some(2));
        assert!(stderr(&output).starts_with("slvd: -: row 1 (line 3), column lat"));
    }
}

/// Malformed files of every kind exit 2 naming the line (and the row and column where there is
/// one), and leave no output file behind.
#[test]
fn strict_input_errors_write_nothing() {
    let cases: [(&[u8], &str); 11] = [
        (
            b"lon,lat,radius,radius\n0,0,1,2\n",
            "line 1, column radius: the header names this column twice",
        ),
        (
            b"lon,lat,radius\n0,0,1\n0,0,\"1\n",
            "row 1 (line 3), column radius: the quote opened here is never closed",
        ),
        (
            b"lon,lat,radius\n0,0,\"1\n,2\n",
            "row 0 (line 2), column radius: the quote opened here",
        ),
        (
            b"lon,lat,radius\n0,0,\"1\"0\n",
            "row 0 (line 2), column radius: text after the closing quote",
        ),
        (b"", "the input is empty"),
        (
            b"name,lon,lat,radius\nA,0,0,1\nB\xff,0,0,1\n",
            "row 1 (line 3), column name: bytes that are not UTF-8",
        ),
        (
            b"lon,lat,radius\n0,0,1\n360.5,0,1\n",
            "row 1 (line 3), column lon: longitude 360.5 is outside [-360, 360]",
        ),
        (
            b"lon,lat,radius\r\n\r\n0,0,1\r\n0,x,1\r\n",
            "row 1 (line 4), column lat",
        ),
        (
            b"# c\rlon,lat,radius\r0,0,1\r\r0,x,1\r",
            "row 1 (line 5), column lat",
        ),
        (
            b"lon,lat,radius\n0,0,1e400\n",
            "row 0 (line 2), column radius: `1e400` is too large",
        ),
        (b"lon,lat,radius\n0,0,1\n0,0\n", "row 1 (line 3): 2 fields"),
    ];
    let out = std::env::temp_dir().join(format!("slvd-cli-strict-{}.json", std::process::id()));
    for (input, expected) in cases {
        let file = std::env::temp_dir().join(format!("slvd-cli-strict-{}.csv", std::process::id()));
        std::fs::write(&file, input).unwrap();
        for command in ["diagram", "union", "components"] {
            let _ = std::fs::remove_file(&out);
            let output = Command::new(env!("CARGO_BIN_EXE_slvd"))
                .args([command, file.to_str().unwrap(), "-o", out.to_str().unwrap()])
                .output()
                .unwrap();
            let message = stderr(&output);
            assert_eq!(
                output.status.code(),
                Some(2),
                "{command} on {input:?}: {message}"
            );
            assert!(
                message.starts_with(&format!("slvd: {}: ", file.display()))
                    && message.contains(expected),
                "{command} on {input:?}: {message}"
            );
            assert!(!out.exists(), "{command} on {input:?} wrote an output file");
        }
        std::fs::remove_file(&file).unwrap();
    }
    for bad in ["0", "-1", "nan", "1e200"] {
        for command in ["components", "union", "diagram"] {
            let output = slvd(
                &[command, "-", "--sphere-radius-km", bad],
                "lon,lat,radius\n0,0,1\n",
            );
            assert_eq!(
                output.status.code(),
                Some(2),
                "{command} --sphere-radius-km {bad}"
            );
            assert!(stderr(&output).contains("--sphere-radius-km"));
        }
    }
}

/// Run `slvd args...` on the file `name` holding `text` (its extension picks the format).
/// Each call has a file of its own, so that tests running in parallel do not share one.
fn on_file(name: &str, text: &str, args: &[&str]) -> Output {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!("slvd-cli-{}-{call}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let mut all: Vec<&str> = args.to_vec();
    let path_text = path.to_str().unwrap().to_string();
    for a in all.iter_mut() {
        if *a == "FILE" {
            *a = &path_text;
        }
    }
    let output = slvd(&all, "");
    std::fs::remove_file(&path).unwrap();
    output
}

/// The tetrahedron's first four caps as GeoJSON Points with names and other properties.
fn tetrahedron_geojson(radius_key: &str) -> String {
    let features: Vec<String> = [
        ("north", 0, 90),
        ("A", 0, -30),
        ("B", 120, -30),
        ("C", 240, -30),
    ]
    .iter()
    .enumerate()
    .map(|(k, (name, lon, lat))| {
        format!(
            r#"{{"type":"Feature","geometry":{{"type":"Point","coordinates":[{lon},{lat}]}},
                   "properties":{{"name":"{name}","{radius_key}":30,"rank":{k}}}}}"#
        )
    })
    .collect();
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        features.join(",")
    )
}

#[test]
fn geojson_points_in_for_every_command() {
    let csv = "name,lon,lat,radius\nnorth,0,90,30\nA,0,-30,30\nB,120,-30,30\nC,240,-30,30\n";
    let geojson = tetrahedron_geojson("radius");
    let from_csv = json(&slvd(&["diagram", "-"], csv));
    for (name, args) in [
        ("t.geojson", vec!["diagram", "FILE"]),
        ("t.json", vec!["diagram", "FILE"]),
        (
            "t.txt",
            vec!["diagram", "FILE", "--input-format", "geojson"],
        ),
    ] {
        assert_eq!(json(&on_file(name, &geojson, &args)), from_csv, "{name}");
    }
    let cells = json(&on_file(
        "t.geojson",
        &geojson,
        &["diagram", "FILE", "--format", "geojson"],
    ));
    let first = &cells["features"][0]["properties"];
    assert_eq!(
        (first["name"].as_str(), first["rank"].as_u64()),
        (Some("north"), Some(0))
    );
    assert!(first.get("radius").is_none());
    for command in ["union", "components"] {
        let a = json(&on_file("t.geojson", &geojson, &[command, "FILE"]));
        assert_eq!(a, json(&slvd(&[command, "-"], csv)), "{command}");
    }
    let check = on_file("t.geojson", &geojson, &["check", "FILE"]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    // A diagram from the CSV caps verifies against the GeoJSON caps.
    let diagram_file = temporary("verify", &stdout(&slvd(&["diagram", "-"], csv)));
    let verified = on_file(
        "t.geojson",
        &geojson,
        &["verify", "FILE", diagram_file.to_str().unwrap()],
    );
    std::fs::remove_file(&diagram_file).unwrap();
    assert_eq!(verified.status.code(), Some(0), "{}", stderr(&verified));
    // Query points as GeoJSON keep their properties; the owner is named.
    let points = r#"{"type":"FeatureCollection","features":[
        {"type":"Feature","geometry":{"type":"Point","coordinates":[10,85]},"properties":{"label":"near the pole"}},
        {"type":"Feature","geometry":{"type":"Point","coordinates":[120,-40]},"properties":{"label":"B, \"south\""}}]}"#;
    let caps_file = temporary("caps-for-points", csv);
    let located = on_file(
        "q.geojson",
        points,
        &["locate", caps_file.to_str().unwrap(), "FILE"],
    );
    std::fs::remove_file(&caps_file).unwrap();
    assert_eq!(
        stdout(&located),
        "cell,inside,label,owner_name\n0,true,near the pole,north\n2,true,\"B, \"\"south\"\"\",B\n"
    );
    // fit reads sites from GeoJSON too.
    let fit = on_file(
        "t.geojson",
        &geojson.replace("\"radius\"", "\"target\""),
        &["fit", "FILE", "--target", "target"],
    );
    assert_eq!(fit.status.code(), Some(0), "{}", stderr(&fit));
    assert!(stdout(&fit).starts_with("lon,lat,name,target,rank,radius,area\n0,90,north,30,0,"));
}

#[test]
fn geojson_errors_name_the_feature_and_write_nothing() {
    let good = tetrahedron_geojson("radius");
    let out = std::env::temp_dir().join(format!("slvd-cli-geojson-out-{}", std::process::id()));
    for (text, expected) in [
        (
            good.replace("[120,-30]", "[120,-95]"),
            "feature 2: coordinates: latitude -95",
        ),
        (
            good.replacen("\"Point\"", "\"MultiPoint\"", 2),
            "feature 0: the geometry is a MultiPoint",
        ),
        (
            good.replace("\"radius\":30,\"rank\":3", "\"radius\":null,\"rank\":3"),
            "feature 3: property `radius` is null",
        ),
        (
            good.replace("\"radius\":30,\"rank\":1", "\"radius\":95,\"rank\":1"),
            "feature 1: property `radius`:",
        ),
        (
            good.replace("FeatureCollection", "Feature"),
            "expected a GeoJSON FeatureCollection",
        ),
        (good[..40].to_string(), "not valid JSON"),
    ] {
        let output = on_file(
            "bad.geojson",
            &text,
            &["diagram", "FILE", "-o", out.to_str().unwrap()],
        );
        assert_eq!(output.status.code(), Some(2), "{expected}");
        assert!(
            stderr(&output).contains(expected),
            "{} / {expected}",
            stderr(&output)
        );
        assert!(!out.exists(), "no output file after an input error");
    }
    let output = on_file(
        "t.geojson",
        &good,
        &["diagram", "FILE", "--radius-property", "r"],
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("no feature has the property `r`"));
}

#[test]
fn radius_unit_from_the_column_name_and_the_summary_says_it() {
    let km = "lon,lat,radius_km\n0,0,1111.949\n0,5,333.585\n";
    let summary = json(&slvd(&["diagram", "-", "--format", "summary"], km));
    assert_eq!(summary["radius_column"], "radius_km");
    assert_eq!(summary["radius_unit"], "km");
    assert_eq!(summary["radius_unit_from"], "column name");
    let by_name = json(&slvd(&["diagram", "-", "--sphere-radius-km", "6371"], km));
    let by_flag = json(&slvd(
        &[
            "diagram",
            "-",
            "--radius-unit",
            "km",
            "--sphere-radius-km",
            "6371",
        ],
        &km.replace("radius_km", "radius"),
    ));
    assert_eq!(by_name, by_flag);
    let metres = km
        .replace("radius_km", "radius_m")
        .replace("1111.949", "1111949")
        .replace("333.585", "333585");
    let by_metres = json(&slvd(
        &["diagram", "-", "--sphere-radius-km", "6371"],
        &metres,
    ));
    assert_eq!(by_metres["edges"], by_flag["edges"]);
    // A flag that contradicts the column's name is refused.
    let conflict = slvd(&["diagram", "-", "--radius-unit", "deg"], km);
    assert_eq!(conflict.status.code(), Some(2));
    assert!(stderr(&conflict).contains("`radius_km` says km but --radius-unit deg"));
    // The default (degrees) is said on standard error, unless --quiet.
    let plain = slvd(
        &["diagram", "-", "--format", "summary"],
        "lon,lat,radius\n0,0,10\n",
    );
    assert!(stderr(&plain).contains("in deg (the default"));
    assert_eq!(json(&plain)["radius_unit_from"], "default");
    let quiet = slvd(&["diagram", "-", "--quiet"], "lon,lat,radius\n0,0,10\n");
    assert!(quiet.status.success() && quiet.stderr.is_empty());
    let check = slvd(&["check", "-"], km);
    assert!(stdout(&check).contains("radius: column `radius_km` in km (from the column name)"));
}

#[test]
fn gis_exports_x_y_and_semicolons() {
    let plain = json(&slvd(
        &["diagram", "-"],
        "lon,lat,radius\n10,20,5\n-30,40,7.5\n",
    ));
    let xy = json(&slvd(
        &["diagram", "-"],
        "X,Y,radius\n10,20,5\n-30,40,7.5\n",
    ));
    let semicolons = json(&slvd(
        &["diagram", "-"],
        "X;Y;radius\n10;20;5\n-30;40;7,5\n",
    ));
    assert_eq!(plain, xy);
    assert_eq!(plain, semicolons);
    let projected = slvd(&["diagram", "-"], "X,Y,radius\n500000,4500000,1\n");
    assert_eq!(projected.status.code(), Some(2));
    assert!(stderr(&projected).contains("X,Y are read as longitude,latitude"));
}

#[test]
fn cells_carry_km2_and_union_its_fraction_and_shared_corners() {
    let value = json(&slvd(
        &["diagram", "-", "--sphere-radius-km", "2"],
        TETRAHEDRON,
    ));
    for cell in value["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| !c.is_null())
    {
        let area = cell["area"].as_f64().unwrap();
        assert_eq!(cell["area_km2"].as_f64().unwrap(), area * 4.0);
    }
    // Ten caps on a ring that overlap their neighbours: one loop of arcs on each side.
    let mut ring = String::from("lon,lat,radius\n");
    for k in 0..10 {
        ring += &format!("{},{},20\n", k * 36, (k % 3) as f64 * 3.0);
    }
    let union = json(&slvd(&["union", "-"], &ring));
    let fraction = union["covered_fraction"].as_f64().unwrap();
    assert_eq!(
        fraction,
        union["area"].as_f64().unwrap() / (4.0 * std::f64::consts::PI)
    );
    let arcs = union["arcs"].as_array().unwrap();
    let mut joins = 0;
    for lp in union["loops"].as_array().unwrap() {
        let lp: Vec<usize> = lp
            .as_array()
            .unwrap()
            .iter()
            .map(|k| k.as_u64().unwrap() as usize)
            .collect();
        for (k, &a) in lp.iter().enumerate() {
            let b = lp[(k + 1) % lp.len()];
            // The same text, so the same f64: the ring closes exactly.
            assert_eq!(arcs[a]["to"].to_string(), arcs[b]["from"].to_string());
            joins += 1;
        }
    }
    assert!(joins >= 20, "{joins}");
}
