//! `--threads N`: every output of `slvd` is the same byte for byte for every thread count,
//! and so are the exact-fallback counts of the summary (counted on worker threads too) below
//! the size where the construction is split into tiles.

use std::process::Command;

fn slvd(threads: usize, args: &[&str]) -> Vec<u8> {
    let output = Command::new(env!("CARGO_BIN_EXE_slvd"))
        .arg("--threads")
        .arg(threads.to_string())
        .args(args)
        .output()
        .expect("the slvd binary runs");
    assert!(
        output.status.success(),
        "slvd {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output.stdout
}

/// The summary without its timing.
fn fallbacks(summary: &[u8]) -> serde_json::Value {
    let mut value: serde_json::Value = serde_json::from_slice(summary).unwrap();
    value
        .as_object_mut()
        .unwrap()
        .remove("construction_seconds");
    value
}

#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let dir = std::env::temp_dir().join(format!("slvd-threads-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // Query points: the centres of other caps (locate ignores the radius column of a CSV).
    let points_csv = file("points.csv");
    slvd(
        1,
        &["gen", "equal", "30000", "--seed", "3", "-o", &points_csv],
    );
    for case in ["scaled", "big", "clustered"] {
        let caps = file(&format!("{case}.npy"));
        slvd(1, &["gen", case, "40000", "-o", &caps]);
        let unit = ["--radius-unit", "rad"];
        let runs: Vec<Vec<&str>> = vec![
            vec!["diagram", &caps, "--method", "clip"],
            vec!["diagram", &caps, "--method", "hull", "--format", "npz"],
            vec!["union", &caps, "--contributions"],
            vec!["components", &caps],
            vec!["locate", &caps, &points_csv],
        ];
        for args in runs {
            let args: Vec<&str> = args.iter().chain(&unit).copied().collect();
            let one = slvd(1, &args);
            assert!(one.len() > 1000, "{case} {args:?}: a real output");
            for threads in [2, 3] {
                assert!(
                    one == slvd(threads, &args),
                    "{case} {args:?} with {threads} threads"
                );
            }
        }
        for method in ["clip", "hull"] {
            let args = [
                "diagram",
                &caps,
                "--method",
                method,
                "--format",
                "summary",
                "--radius-unit",
                "rad",
            ];
            let one = fallbacks(&slvd(1, &args));
            assert_eq!(one, fallbacks(&slvd(2, &args)), "{case} {method}");
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

/// Above the size where the construction is split into tiles (with two threads or more), the
/// diagram is still the same for every thread count, and both methods give the same arrays.
/// (The summary's exact-stage counts differ there: the tiles run predicates of their own.)
#[test]
fn split_construction_does_not_depend_on_the_thread_count() {
    let dir = std::env::temp_dir().join(format!("slvd-threads-split-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let caps = dir.join("equal.npy").to_str().unwrap().to_string();
    slvd(1, &["gen", "equal", "250000", "-o", &caps]);
    let run = |threads: usize, method: &str, format: &str| {
        slvd(
            threads,
            &[
                "diagram",
                &caps,
                "--method",
                method,
                "--format",
                format,
                "--radius-unit",
                "rad",
            ],
        )
    };
    let arrays = run(1, "hull", "npz");
    assert!(arrays.len() > 1000);
    assert!(arrays == run(2, "hull", "npz"), "hull npz with 2 threads");
    assert!(arrays == run(2, "clip", "npz"), "clip npz with 2 threads");
    assert!(arrays == run(3, "clip", "npz"), "clip npz with 3 threads");
    std::fs::remove_dir_all(dir).ok();
}
