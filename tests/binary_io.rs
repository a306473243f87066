//! `slvd gen`, `.npy` input and `--format npz` output through the binary: the same caps
//! read from `.npy` and from CSV give the same diagram, generated files are seeded, bad
//! arrays are rejected with the row and column and exit code 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn slvd(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slvd"))
        .args(args)
        .output()
        .expect("the slvd binary runs")
}

fn ok(output: Output) -> Output {
    assert!(
        output.status.success(),
        "slvd failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// A fresh folder for one test's files.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slvd-binary-io-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn path(dir: &Path, file: &str) -> String {
    dir.join(file).to_str().unwrap().to_string()
}

#[test]
fn npy_and_csv_of_the_same_caps_give_the_same_diagram() {
    let dir = folder("same");
    for case in ["equal", "scaled", "big", "clustered"] {
        let (npy, csv) = (path(&dir, "caps.npy"), path(&dir, "caps.csv"));
        ok(slvd(&["gen", case, "3e3", "--seed", "7", "-o", &npy]));
        ok(slvd(&["gen", case, "3e3", "--seed", "7", "-o", &csv]));
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text.lines().count(), 3001);
        for method in ["clip", "hull"] {
            let args = |input: &str| {
                let args = ["diagram", input, "--radius-unit", "rad", "--method", method];
                ok(slvd(&args)).stdout
            };
            let from_npy = args(&npy);
            assert!(from_npy.len() > 20_000, "{case}: a diagram of 3000 caps");
            assert_eq!(from_npy, args(&csv), "{case} {method}");
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn generated_files_are_seeded() {
    let dir = folder("seeded");
    let read = |seed: &str, file: &str| {
        let out = path(&dir, file);
        ok(slvd(&["gen", "scaled", "500", "--seed", seed, "-o", &out]));
        std::fs::read(out).unwrap()
    };
    let a = read("1", "a.npy");
    assert_eq!(a.len(), 128 + 500 * 32);
    assert_eq!(a, read("1", "b.npy"));
    assert_ne!(a, read("2", "c.npy"));
    let bad = slvd(&["gen", "equal", "10", "-o", &path(&dir, "caps.txt")]);
    assert_eq!(bad.status.code(), Some(2));
    let bad = slvd(&["gen", "equal", "0.5", "-o", &path(&dir, "caps.npy")]);
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(dir).ok();
}

/// A `.npy` file of float64 `values` with `shape`, written by hand (not by slvd).
fn npy_file(file: &str, shape: &str, values: &[f64]) {
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(file, bytes).unwrap();
}

#[test]
fn bad_arrays_exit_2_naming_row_and_column_without_output() {
    let dir = folder("bad");
    let input = path(&dir, "caps.npy");
    let output = path(&dir, "out.json");
    let cases: [(&str, Vec<f64>, &str); 4] = [
        (
            "(3, 3)",
            vec![0.0, 0.0, 1.0, 10.0, 0.0, 1.0, 0.0, f64::NAN, 1.0],
            "row 2, column lat: latitude is not a finite number (NaN)",
        ),
        (
            "(2, 4)",
            vec![0.0, 0.0, 1.0, 0.1, 1.0, 0.0, 0.0, -0.1],
            "row 1, column radius: radius -0.1 is negative",
        ),
        (
            "(2, 2)",
            vec![0.0; 4],
            "shape (2, 2) is not (N, 3) or (N, 4)",
        ),
        ("(2, 4)", vec![0.0; 7], "ends after 56 of the 64 bytes"),
    ];
    for (shape, values, message) in cases {
        npy_file(&input, shape, &values);
        let result = slvd(&["diagram", &input, "--radius-unit", "rad", "-o", &output]);
        assert_eq!(result.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains(message), "`{stderr}` lacks `{message}`");
        assert!(stderr.starts_with(&format!("slvd: {input}: ")), "{stderr}");
        assert!(!Path::new(&output).exists(), "no output file on bad input");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn npy_query_points_locate_like_csv_points() {
    let dir = folder("points");
    let caps = path(&dir, "caps.npy");
    ok(slvd(&["gen", "equal", "2000", "-o", &caps]));
    // Query points: the generated centres of another seed, as x,y,z (the radius dropped).
    let csv = path(&dir, "other.csv");
    ok(slvd(&["gen", "equal", "300", "--seed", "9", "-o", &csv]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut values = Vec::new();
    let mut points_csv = String::from("x,y,z\n");
    for line in text.lines().skip(1) {
        let row: Vec<&str> = line.split(',').collect();
        points_csv.push_str(&row[..3].join(","));
        points_csv.push('\n');
        values.extend(row[..3].iter().map(|x| x.parse::<f64>().unwrap()));
    }
    let (points_npy, points_text) = (path(&dir, "points.npy"), path(&dir, "points.csv"));
    npy_file(&points_npy, "(300, 3)", &values);
    std::fs::write(&points_text, points_csv).unwrap();
    let locate = |points: &str| ok(slvd(&["locate", &caps, points, "--radius-unit", "rad"])).stdout;
    let answer = locate(&points_npy);
    assert_eq!(String::from_utf8_lossy(&answer).lines().count(), 301);
    assert_eq!(answer, locate(&points_text));
    std::fs::remove_dir_all(dir).ok();
}
