//! The `slvd` binary on small inputs: output schema and content, errors, exit codes.

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Output, Stdio};

/// Run `slvd args...` with `stdin` as standard input.
fn slvd(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_slvd"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the slvd binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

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
        ("lon,lat\n0,0\n", "no column `radius`"),
        ("a,b,radius\n0,0,1\n", "neither `lon,lat` nor `x,y,z`"),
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
