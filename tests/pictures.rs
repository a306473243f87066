//! `slvd diagram --format svg|png` and `slvd demo`, through the binary: the SVG parses, the
//! PNG decodes to the requested width with the cells' colours where the sphere is and white
//! outside it, and the demo writes every file it reports; `slvd explain --picture` draws its
//! three panels with the labels the text lists, and refuses other extensions.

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

/// Five caps of 60 degrees (an octahedron without its south vertex) and a small cap whose
/// dual point lies inside their hull: cap 5's cell is empty.
const SIX_CAPS: &str = "lon,lat,radius\n0,0,60\n90,0,60\n180,0,60\n270,0,60\n0,90,60\n45,35,5\n";

fn six_caps(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("six.csv");
    std::fs::write(&path, SIX_CAPS).unwrap();
    path
}

/// The `text` of a `<text>` element, as the picture writes it.
fn has_label(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">{text}</text>"))
}

#[test]
fn explain_picture_svg_has_three_panels_and_every_label() {
    let dir = scratch("explain-svg");
    let input = six_caps(&dir);
    let input = input.to_str().unwrap();
    let picture = dir.join("six.svg");
    let plain = slvd(&["-q", "explain", input]);
    assert!(plain.status.success());
    let out = slvd(&[
        "-q",
        "explain",
        input,
        "--picture",
        picture.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The text is the same with and without the picture.
    assert_eq!(out.stdout, plain.stdout);
    let text = String::from_utf8(plain.stdout).unwrap();
    let svg = std::fs::read_to_string(&picture).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default());
    assert!(tree.is_ok(), "{:?}", tree.err());
    for panel in [
        "I(G) = {x",
        "the Laguerre Voronoi diagram",
        "C(G*) = hull of",
    ] {
        assert!(svg.contains(panel), "{panel}");
    }
    // Every cap, vertex and edge the text lists is labelled in the picture.
    for i in 0..6 {
        assert!(has_label(&svg, &i.to_string()), "cap {i}");
    }
    let vertices: Vec<(&str, bool)> = text
        .lines()
        .filter_map(|l| {
            let (v, rest) = l.trim_start().split_once(" on planes")?;
            v.starts_with('v')
                .then_some((v, rest.contains("at infinity")))
        })
        .collect();
    assert!(vertices.len() >= 4, "{text}");
    assert!(vertices.iter().any(|v| v.1), "I(G) is unbounded: {text}");
    for (v, infinite) in &vertices {
        // A hull facet, and a vertex of I(G) unless it is at infinity (the sphere shows only
        // its front hemisphere).
        let count = svg.matches(&format!(">{v}</text>")).count();
        assert!(count >= if *infinite { 1 } else { 2 }, "{v}: {count}");
    }
    let edges: Vec<String> = text
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("edge on planes "))
        .map(|rest| {
            let mut caps = rest.split_whitespace();
            format!("{}|{}", caps.next().unwrap(), caps.next().unwrap())
        })
        .collect();
    assert!(edges.len() >= 6, "{text}");
    for e in &edges {
        assert!(has_label(&svg, e), "edge {e}");
    }
    // Cap 5 has an empty cell: its dual point is drawn as an interior ring, in its own colour.
    assert!(text.contains("plane of cap 5 cuts nothing"), "{text}");
    assert!(svg.contains(r##"fill="#D55E00" stroke="#ffffff""##));
    assert!(svg.contains("caps with empty cells (5)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn explain_picture_png_draws_in_all_three_thirds() {
    let dir = scratch("explain-png");
    let input = six_caps(&dir);
    let picture = dir.join("six.PNG");
    let out = slvd(&[
        "-q",
        "explain",
        input.to_str().unwrap(),
        "--picture",
        picture.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("Faces of I(G)"));
    let pixmap = resvg::tiny_skia::Pixmap::load_png(&picture).unwrap();
    let (w, h) = (pixmap.width(), pixmap.height());
    assert!(w >= 900 && h > w / 3);
    // Below the titles and above the caption, each third has drawing on it.
    for third in 0..3 {
        let mut inked = 0;
        for y in h / 8..h * 3 / 4 {
            for x in third * w / 3 + 4..(third + 1) * w / 3 - 4 {
                let p = pixmap.pixel(x, y).unwrap();
                if p.red() < 235 || p.green() < 235 || p.blue() < 235 {
                    inked += 1;
                }
            }
        }
        assert!(inked > 2000, "third {third}: {inked} pixels");
    }
    // No temporary file is left beside the picture.
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn explain_picture_needs_svg_or_png_and_writes_nothing_else() {
    let dir = scratch("explain-bad");
    let input = six_caps(&dir);
    for name in ["six.pdf", "six", "six.svg.txt"] {
        let picture = dir.join(name);
        let out = slvd(&[
            "explain",
            input.to_str().unwrap(),
            "--picture",
            picture.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        assert!(out.stdout.is_empty(), "{name}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--picture"));
        assert!(!picture.exists(), "{name}");
    }
    // A folder that does not exist: exit 2 and no file.
    let missing = dir.join("no-such-folder").join("six.svg");
    let out = slvd(&[
        "explain",
        input.to_str().unwrap(),
        "--picture",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!missing.parent().unwrap().exists());
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn explain_picture_of_many_caps_has_no_labels_and_says_so() {
    let dir = scratch("explain-many");
    let picture = dir.join("cities.svg");
    let out = slvd(&[
        "-q",
        "explain",
        CITIES,
        "--radius-unit",
        "km",
        "--picture",
        picture.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&picture).unwrap();
    assert!(svg.contains("No labels: 40 caps"), "caption");
    assert!(!has_label(&svg, "v0") && !has_label(&svg, "0"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn explain_picture_takes_its_width_and_viewing_direction() {
    let dir = scratch("explain-options");
    let input = six_caps(&dir);
    let input = input.to_str().unwrap();
    let draw = |name: &str, options: &[&str]| {
        let picture = dir.join(name);
        let mut args = vec![
            "-q",
            "explain",
            input,
            "--picture",
            picture.to_str().unwrap(),
        ];
        args.extend_from_slice(options);
        let out = slvd(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(&picture).unwrap()
    };
    let default = draw("default.svg", &[]);
    assert!(default.contains(r#"width="1800""#));
    let narrow = draw("narrow.svg", &["--size", "900"]);
    assert!(narrow.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="900""#));
    // Seen from the south pole instead of from above the caps, the drawing changes; the same
    // direction given twice draws the same picture.
    let south = draw("south.svg", &["--centre", "0,-90"]);
    assert_ne!(south, default);
    assert_eq!(south, draw("south-again.svg", &["--centre", "0,-90"]));
    // Bad values and options without --picture are usage errors that write nothing.
    let bad = dir.join("bad.svg");
    let bad = bad.to_str().unwrap();
    for options in [
        vec!["--picture", bad, "--size", "300"],
        vec!["--picture", bad, "--centre", "10"],
        vec!["--size", "900"],
        vec!["--centre", "0,-90"],
    ] {
        let mut args = vec!["explain", input];
        args.extend_from_slice(&options);
        let out = slvd(&args);
        assert_eq!(out.status.code(), Some(2), "{options:?}");
        assert!(out.stdout.is_empty(), "{options:?}");
    }
    assert!(!dir.join("bad.svg").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
