//! `slvd diagram --format svg|png` and `slvd demo`, through the binary: the SVG parses, the
//! PNG decodes to the requested width with the cells' colours where the sphere is and white
//! outside it, and the demo writes every file it reports.

use std::path::PathBuf;
use std::process::{Command, Output};

fn slvd(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slvd"))
        .args(args)
        .output()
        .expect("slvd runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slvd-pictures-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const CITIES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/cities.csv");

#[test]
fn svg_goes_to_standard_output_and_parses() {
    for view in ["hemispheres", "stereo", "map"] {
        let out = slvd(&[
            "diagram",
            CITIES,
            "--radius-unit",
            "km",
            "--format",
            "svg",
            "--view",
            view,
            "--layers",
            "cells,union,caps,edges,delaunay",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.starts_with("<svg"), "{view}");
        let tree = resvg::usvg::Tree::from_str(&text, &resvg::usvg::Options::default());
        assert!(tree.is_ok(), "{view}: {:?}", tree.err());
    }
}

#[test]
fn png_needs_an_output_file_and_shows_the_sphere() {
    let refused = slvd(&["diagram", CITIES, "--radius-unit", "km", "--format", "png"]);
    assert_eq!(refused.status.code(), Some(2));
    let path = scratch("png").join("cities.png");
    let out = slvd(&[
        "diagram",
        CITIES,
        "--radius-unit",
        "km",
        "--format",
        "png",
        "--size",
        "600",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pixmap = resvg::tiny_skia::Pixmap::load_png(&path).unwrap();
    assert_eq!(pixmap.width(), 600);
    let at = |x: u32, y: u32| pixmap.pixel(x, y).unwrap();
    // The corner is the white page; the centre of the left disc is a filled cell.
    let corner = at(2, pixmap.height() / 2);
    assert_eq!(
        (corner.red(), corner.green(), corner.blue()),
        (255, 255, 255)
    );
    let centre = at(150, pixmap.height() / 2);
    assert!(centre.red() < 250 || centre.green() < 250 || centre.blue() < 250);
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn bad_picture_options_are_usage_errors() {
    for args in [["--centre", "10"], ["--centre", "0,95"], ["--size", "10"]] {
        let out = slvd(&[
            "diagram",
            CITIES,
            "--radius-unit",
            "km",
            "--format",
            "svg",
            args[0],
            args[1],
        ]);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(args[0]));
    }
}

#[test]
fn demo_writes_what_it_reports() {
    let dir = scratch("demo");
    let out = slvd(&["demo", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = String::from_utf8(out.stdout).unwrap();
    assert!(report.contains("the two methods agree: yes"), "{report}");
    let written: Vec<&str> = report
        .lines()
        .filter_map(|l| l.trim_start().split("  ").next())
        .filter(|p| p.starts_with(dir.to_str().unwrap()))
        .collect();
    assert_eq!(written.len(), 5, "{report}");
    for path in written {
        assert!(std::fs::metadata(path).unwrap().len() > 1000, "{path}");
    }
    let cells: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("airports-cells.geojson")).unwrap())
            .unwrap();
    let features = cells["features"].as_array().unwrap();
    let named = features
        .iter()
        .filter(|f| f["properties"]["kind"] == "cell" && f["properties"]["name"].is_string())
        .count();
    assert_eq!(named, 926);
    std::fs::remove_dir_all(&dir).unwrap();
}
