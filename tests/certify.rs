//! The exact certificate (`Diagram::certify`, `ClaimedDiagram::certify`): every correct diagram
//! of the test families is accepted, and every corruption of a correct diagram is rejected with
//! a violation naming what is wrong.

mod common;

use common::{families, random_caps, Radii};
use spherical_laguerre::diagram::{ClaimedDiagram, Edge, FlawKind, DEFAULT_TOLERANCE};
use spherical_laguerre::{Cap, Diagram, Method, RadiusUnit};

/// The claim of `diagram` as lists, so that a test can corrupt it.
#[derive(Clone)]
struct Lists {
    vertices: Vec<[f64; 3]>,
    cells: Vec<Option<(Vec<u32>, Vec<u32>)>>,
    edges: Vec<Edge>,
    duplicates: Vec<[u32; 2]>,
}

impl Lists {
    fn of(diagram: &Diagram) -> Lists {
        Lists {
            vertices: diagram.vertices().to_vec(),
            cells: (0..diagram.len() as u32)
                .map(|i| {
                    diagram
                        .cell(i)
                        .map(|c| (c.vertices.to_vec(), c.neighbors.to_vec()))
                })
                .collect(),
            edges: diagram.edges().to_vec(),
            duplicates: diagram.duplicates(),
        }
    }

    fn claim(&self) -> ClaimedDiagram {
        let mut claim = ClaimedDiagram::new(self.vertices.clone());
        for cell in &self.cells {
            claim.push_cell(cell.as_ref().map(|(v, n)| (v.as_slice(), n.as_slice())));
        }
        claim.set_edges(self.edges.clone());
        claim.set_duplicates(self.duplicates.clone());
        claim
    }

    /// The violations of the certificate, as text.
    fn flaws(&self, caps: &[Cap]) -> Vec<(FlawKind, String)> {
        let certificate = self.claim().certify(caps, DEFAULT_TOLERANCE);
        assert_eq!(
            certificate.is_certified(),
            certificate.violations().is_empty()
        );
        certificate
            .violations()
            .iter()
            .map(|f| (f.kind, f.to_string()))
            .collect()
    }
}

/// `lists` is rejected with a violation of `kind` whose text contains `needle`.
fn rejected(lists: &Lists, caps: &[Cap], kind: FlawKind, needle: &str) {
    let flaws = lists.flaws(caps);
    assert!(
        flaws
            .iter()
            .any(|(k, text)| *k == kind && text.contains(needle)),
        "expected a {kind:?} violation containing {needle:?}, got {flaws:?}"
    );
}

#[test]
fn every_family_is_certified_for_both_methods() {
    let mut cases = families();
    cases.push(("random 2000", random_caps(21, 2000, Radii::Mixed)));
    for (name, caps) in cases {
        for method in [Method::Clip, Method::Hull] {
            let diagram = spherical_laguerre::diagram(&caps, method).unwrap();
            let certificate = diagram.certify(&caps);
            let flaws: Vec<String> = certificate
                .violations()
                .iter()
                .map(|f| f.to_string())
                .collect();
            assert!(
                certificate.is_certified(),
                "{name} ({}): {flaws:?}",
                method.name()
            );
            let counts = &certificate.counts;
            assert_eq!(counts.caps, caps.len());
            assert_eq!(counts.cells, diagram.nonempty_count());
            assert_eq!(
                counts.cells + counts.hidden + counts.duplicates,
                caps.len(),
                "{name}: every cap is a cell, hidden or a duplicate"
            );
            assert_eq!(counts.coordinates, diagram.vertices().len());
        }
    }
}

/// The edges the cells of `lists` imply, recomputed (so that a corruption of the cells keeps
/// a consistent edge list and is caught by geometry, not by the list comparison).
fn rebuild_edges(lists: &mut Lists) {
    let mut edges = Vec::new();
    for (i, cell) in lists.cells.iter().enumerate() {
        let Some((vertices, neighbors)) = cell else {
            continue;
        };
        let m = vertices.len();
        for (k, &j) in neighbors.iter().enumerate() {
            if j > i as u32 {
                edges.push(Edge::new(
                    [i as u32, j],
                    (m > 0).then(|| [vertices[k], vertices[(k + 1) % m]]),
                ));
            }
        }
    }
    edges.sort_by_key(|e| e.cells);
    lists.edges = edges;
}

/// Rename generator `a` to `b` and `b` to `a` everywhere (cells, neighbours, edges): a
/// consistent structure that only geometry can reject.
fn relabel(lists: &mut Lists, a: u32, b: u32) {
    let swap = |x: u32| {
        if x == a {
            b
        } else if x == b {
            a
        } else {
            x
        }
    };
    lists.cells.swap(a as usize, b as usize);
    for (_, neighbors) in lists.cells.iter_mut().flatten() {
        for j in neighbors.iter_mut() {
            *j = swap(*j);
        }
    }
    rebuild_edges(lists);
}

fn cube_case() -> (Vec<Cap>, Lists) {
    let caps = common::cube(0.1);
    let diagram = spherical_laguerre::diagram(&caps, Method::Hull).unwrap();
    (caps, Lists::of(&diagram))
}

fn random_case() -> (Vec<Cap>, Lists) {
    let caps = random_caps(31, 300, Radii::Large);
    let diagram = spherical_laguerre::diagram(&caps, Method::Clip).unwrap();
    (caps, Lists::of(&diagram))
}

#[test]
fn the_uncorrupted_lists_are_certified() {
    for (caps, lists) in [cube_case(), random_case()] {
        assert_eq!(lists.flaws(&caps), vec![]);
    }
}

#[test]
fn a_flipped_cell_is_rejected() {
    let (caps, mut lists) = random_case();
    let i = lists.cells.iter().position(Option::is_some).unwrap();
    let (vertices, neighbors) = lists.cells[i].as_mut().unwrap();
    let m = vertices.len();
    // Reversed: the edge from vertices'[k] to vertices'[k + 1] is the old edge m - 2 - k.
    vertices.reverse();
    let old = neighbors.clone();
    for (k, j) in neighbors.iter_mut().enumerate() {
        *j = old[(2 * m - 2 - k) % m];
    }
    rejected(&lists, &caps, FlawKind::Edge, "oriented clockwise");
}

/// A vertex of degree 4 of the cube and its four cells counter-clockwise around it.
fn degree_four_vertex(lists: &Lists) -> (u32, [u32; 4]) {
    let w = 0u32;
    let around: Vec<u32> = (0..lists.cells.len() as u32)
        .filter(|&i| {
            lists.cells[i as usize]
                .as_ref()
                .is_some_and(|(v, _)| v.contains(&w))
        })
        .collect();
    assert_eq!(around.len(), 4, "the cube's vertices have degree 4");
    // Counter-clockwise around w, the cell after i is the neighbour across the edge that
    // reaches w in cell i.
    let next = |i: u32| {
        let (v, n) = lists.cells[i as usize].as_ref().unwrap();
        let k = v.iter().position(|&x| x == w).unwrap();
        n[(k + v.len() - 1) % v.len()]
    };
    let a = around[0];
    let (b, c, d) = (next(a), next(next(a)), next(next(next(a))));
    (w, [a, b, c, d])
}

#[test]
fn a_vertex_missing_from_a_degree_four_vertex_is_rejected() {
    let (caps, mut lists) = cube_case();
    let (w, [a, ..]) = degree_four_vertex(&lists);
    let (vertices, neighbors) = lists.cells[a as usize].as_mut().unwrap();
    let k = vertices.iter().position(|&x| x == w).unwrap();
    vertices.remove(k);
    neighbors.remove(k);
    rebuild_edges(&mut lists);
    rejected(
        &lists,
        &caps,
        FlawKind::Cell,
        "must have at least three vertices",
    );
}

#[test]
fn a_degree_four_vertex_split_by_a_zero_length_edge_is_rejected() {
    let (caps, mut lists) = cube_case();
    let (w, [a, b, c, d]) = degree_four_vertex(&lists);
    let w2 = lists.vertices.len() as u32;
    lists.vertices.push(lists.vertices[w as usize]);
    // w keeps a, b, c; the new w2 takes c, d, a; a new edge between a and c joins them.
    let split = |lists: &mut Lists, cell: u32, first: u32, second: u32, between: u32| {
        let (v, n) = lists.cells[cell as usize].as_mut().unwrap();
        let k = v.iter().position(|&x| x == w).unwrap();
        v[k] = first;
        v.insert(k + 1, second);
        n.insert(k, between);
    };
    split(&mut lists, a, w, w2, c);
    split(&mut lists, c, w2, w, a);
    for (v, _) in lists.cells[d as usize].iter_mut() {
        for x in v.iter_mut().filter(|x| **x == w) {
            *x = w2;
        }
    }
    let _ = b;
    rebuild_edges(&mut lists);
    rejected(&lists, &caps, FlawKind::Edge, "length zero");
}

#[test]
fn a_hidden_cap_given_a_real_cell_is_rejected() {
    let (caps, mut lists) = random_case();
    let hidden = lists.cells.iter().position(Option::is_none).unwrap() as u32;
    let real = lists.cells.iter().position(Option::is_some).unwrap() as u32;
    relabel(&mut lists, hidden, real);
    let flaws = lists.flaws(&caps);
    assert!(!flaws.is_empty());
    assert!(
        flaws
            .iter()
            .any(|(_, text)| text.contains(&format!("{hidden}"))),
        "{flaws:?}"
    );
}

#[test]
fn a_dropped_cell_is_rejected() {
    let (caps, mut lists) = random_case();
    let real = lists.cells.iter().position(Option::is_some).unwrap();
    lists.cells[real] = None;
    rejected(
        &lists,
        &caps,
        FlawKind::Cell,
        &format!("neighbour {real}, whose cell is empty"),
    );
}

#[test]
fn swapped_cells_are_rejected() {
    let (caps, lists) = random_case();
    let real: Vec<usize> = (0..lists.cells.len())
        .filter(|&i| lists.cells[i].is_some())
        .collect();
    // The lists of two cells exchanged, and the two generators renamed consistently.
    let mut swapped = lists.clone();
    swapped.cells.swap(real[0], real[1]);
    assert!(!swapped.flaws(&caps).is_empty());
    let mut renamed = lists.clone();
    relabel(&mut renamed, real[0] as u32, real[1] as u32);
    rejected(&renamed, &caps, FlawKind::Vertex, "vertex");
}

#[test]
fn a_vertex_moved_far_is_rejected() {
    let (caps, mut lists) = random_case();
    lists.vertices[5] = lists.vertices[5].map(|x| -x);
    rejected(&lists, &caps, FlawKind::Coordinates, "vertex 5 is given at");
    let (caps, mut lists) = cube_case();
    lists.vertices[0][0] += 1e-6;
    rejected(&lists, &caps, FlawKind::Coordinates, "vertex 0 is given at");
}

#[test]
fn mislabelled_neighbours_are_rejected() {
    let (caps, mut lists) = random_case();
    let i = lists.cells.iter().position(Option::is_some).unwrap();
    let (_, neighbors) = lists.cells[i].as_mut().unwrap();
    neighbors.swap(0, 1);
    rejected(&lists, &caps, FlawKind::Edge, "");
}

#[test]
fn a_missing_duplicate_is_rejected() {
    let caps = common::with_duplicates(11, 30);
    let diagram = spherical_laguerre::diagram(&caps, Method::Hull).unwrap();
    let mut lists = Lists::of(&diagram);
    assert!(!lists.duplicates.is_empty());
    lists.duplicates.pop();
    rejected(
        &lists,
        &caps,
        FlawKind::Duplicate,
        "does not list it as a duplicate",
    );
}

#[test]
fn lunes_with_swapped_poles_are_rejected() {
    let caps = common::great_circle(1, 12, true);
    let diagram = spherical_laguerre::diagram(&caps, Method::Clip).unwrap();
    let mut lists = Lists::of(&diagram);
    assert_eq!(lists.vertices.len(), 2);
    lists.vertices.swap(0, 1);
    rejected(&lists, &caps, FlawKind::Coordinates, "vertex 0 is given at");
}

#[test]
fn a_claim_for_other_caps_is_rejected() {
    let (caps, lists) = random_case();
    let real = lists.cells.iter().position(Option::is_some).unwrap();
    let hidden = lists.cells.iter().position(Option::is_none).unwrap();
    // A cap with a cell shrunk to a point, and a hidden cap grown: the true diagrams differ.
    let mut other = caps.clone();
    other[real] = Cap::from_vector(caps[real].centre(), 0.0, RadiusUnit::Radians).unwrap();
    other[hidden] = Cap::from_vector(caps[hidden].centre(), 1.55, RadiusUnit::Radians).unwrap();
    let truth = spherical_laguerre::diagram(&other, Method::Hull).unwrap();
    assert!(truth.cell(real as u32).is_none() || truth.cell(hidden as u32).is_some());
    assert!(!lists.flaws(&other).is_empty());
    assert!(!lists.flaws(&caps[1..]).is_empty());
}

/// The claim of the diagram of `caps` without row `r`, with an empty cell inserted at `r`: a
/// consistent diagram in which a cap that owns a region has none.
fn without(caps: &[Cap], r: usize, method: Method) -> Lists {
    let mut rest = caps.to_vec();
    rest.remove(r);
    let mut lists = Lists::of(&spherical_laguerre::diagram(&rest, method).unwrap());
    let shift = |j: &mut u32| {
        if *j as usize >= r {
            *j += 1;
        }
    };
    for (_, neighbors) in lists.cells.iter_mut().flatten() {
        neighbors.iter_mut().for_each(shift);
    }
    lists.cells.insert(r, None);
    for pair in &mut lists.duplicates {
        pair.iter_mut().for_each(shift);
    }
    rebuild_edges(&mut lists);
    lists
}

#[test]
fn a_consistently_dropped_cell_is_found_by_its_hidden_cap() {
    for (seed, radii) in [(41, Radii::Large), (42, Radii::Zero), (43, Radii::Mixed)] {
        let caps = random_caps(seed, 400, radii);
        let diagram = spherical_laguerre::diagram(&caps, Method::Hull).unwrap();
        let mut checked = 0;
        for r in (0..caps.len()).step_by(5) {
            let lists = without(&caps, r, Method::Hull);
            if diagram.cell(r as u32).is_some() {
                rejected(
                    &lists,
                    &caps,
                    FlawKind::Hidden,
                    &format!("cap {r} has no cell"),
                );
                checked += 1;
            } else {
                // Hidden anyway: the diagram without it is the diagram.
                assert_eq!(lists.flaws(&caps), vec![], "seed {seed}, row {r}");
            }
        }
        assert!(
            checked >= 3,
            "seed {seed}: only {checked} real cells dropped"
        );
    }
}

mod cli {
    //! `slvd verify` on files: a diagram written by `slvd diagram`, then corrupted as JSON.

    use serde_json::Value;
    use std::path::{Path, PathBuf};
    use std::process::{Command, Output};

    fn slvd(args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_slvd"))
            .args(args)
            .output()
            .expect("the slvd binary runs")
    }

    /// A directory of its own for each test.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("slvd-certify-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Caps (x, y, z, radius in radians) from a seeded sequence, a diagram of them, and its
    /// JSON.
    fn setup(name: &str) -> (PathBuf, String, Value) {
        let dir = scratch(name);
        let caps = dir.join("caps.csv");
        let mut text = String::from("x,y,z,radius\n");
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let (x, y, z) = (next() - 0.5, next() - 0.5, next() - 0.5);
            text.push_str(&format!("{x},{y},{z},{}\n", next() * 0.6));
        }
        std::fs::write(&caps, text).unwrap();
        let diagram = dir.join("diagram.json");
        let out = slvd(&[
            "diagram",
            caps.to_str().unwrap(),
            "--radius-unit",
            "rad",
            "-o",
            diagram.to_str().unwrap(),
        ]);
        assert!(out.status.success());
        let json: Value = serde_json::from_slice(&std::fs::read(&diagram).unwrap()).unwrap();
        (dir, caps.to_str().unwrap().to_string(), json)
    }

    /// Write `json` and verify it; the exit code and standard output.
    fn verify(dir: &Path, caps: &str, json: &Value, extra: &[&str]) -> (i32, String) {
        let file = dir.join("claim.json");
        std::fs::write(&file, json.to_string()).unwrap();
        let mut args = vec![
            "verify",
            caps,
            file.to_str().unwrap(),
            "--radius-unit",
            "rad",
        ];
        args.extend_from_slice(extra);
        let out = slvd(&args);
        (
            out.status.code().unwrap(),
            String::from_utf8(out.stdout).unwrap() + &String::from_utf8(out.stderr).unwrap(),
        )
    }

    fn first_cell(json: &Value) -> usize {
        json["cells"]
            .as_array()
            .unwrap()
            .iter()
            .position(|c| !c.is_null())
            .unwrap()
    }

    #[test]
    fn its_own_diagram_is_certified_and_counted() {
        let (dir, caps, json) = setup("own");
        let (code, text) = verify(&dir, &caps, &json, &[]);
        assert_eq!(code, 0, "{text}");
        assert!(text.starts_with("certified:"), "{text}");
        let (code, text) = verify(&dir, &caps, &json, &["--format", "summary"]);
        assert_eq!(code, 0, "{text}");
        let summary: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(summary["certified"], true);
        let counts = &summary["counts"];
        assert_eq!(counts["caps"], 200);
        let cells = json["cells"].as_array().unwrap();
        assert_eq!(
            counts["cells"].as_u64().unwrap() as usize,
            cells.iter().filter(|c| !c.is_null()).count()
        );
        assert_eq!(
            counts["vertices"],
            json["vertices"].as_array().unwrap().len()
        );
        assert_eq!(summary["violations"], 0);
    }

    #[test]
    fn corruptions_exit_1_naming_the_problem() {
        let (dir, caps, json) = setup("corrupt");
        let i = first_cell(&json);
        let mut corruptions: Vec<(&str, Value)> = Vec::new();

        let mut moved = json.clone();
        moved["vertices"][3][0] = Value::from(moved["vertices"][3][0].as_f64().unwrap() + 0.1);
        corruptions.push(("coordinates: vertex 3", moved));

        let mut dropped = json.clone();
        dropped["cells"][i] = Value::Null;
        corruptions.push(("whose cell is empty", dropped));

        let mut flipped = json.clone();
        let cell = &mut flipped["cells"][i];
        let vertices: Vec<Value> = cell["vertices"].as_array().unwrap().clone();
        let neighbors: Vec<Value> = cell["neighbors"].as_array().unwrap().clone();
        let m = vertices.len();
        cell["vertices"] = Value::from(vertices.into_iter().rev().collect::<Vec<_>>());
        cell["neighbors"] = Value::from(
            (0..m)
                .map(|k| neighbors[(2 * m - 2 - k) % m].clone())
                .collect::<Vec<_>>(),
        );
        corruptions.push(("oriented clockwise", flipped));

        let mut mislabelled = json.clone();
        let other = json["cells"][i]["neighbors"][0].clone();
        mislabelled["cells"][i]["neighbors"][1] = other;
        corruptions.push(("neighbour", mislabelled));

        let mut swapped = json.clone();
        let j = i
            + 1
            + json["cells"].as_array().unwrap()[i + 1..]
                .iter()
                .position(|c| !c.is_null())
                .unwrap();
        let (a, b) = (json["cells"][i].clone(), json["cells"][j].clone());
        swapped["cells"][i] = b;
        swapped["cells"][j] = a;
        corruptions.push(("cell", swapped));

        let mut no_edge = json.clone();
        no_edge["edges"].as_array_mut().unwrap().remove(0);
        corruptions.push(("lacks", no_edge));

        for (needle, corrupted) in corruptions {
            let (code, text) = verify(&dir, &caps, &corrupted, &[]);
            assert_eq!(code, 1, "{needle}: {text}");
            assert!(text.starts_with("NOT certified"), "{text}");
            assert!(text.contains(needle), "expected {needle:?} in {text}");
        }
    }

    #[test]
    fn malformed_files_exit_2() {
        let (dir, caps, json) = setup("malformed");
        let mut short = json.clone();
        short["cells"].as_array_mut().unwrap().pop();
        let mut one_end = json.clone();
        one_end["edges"][0]["vertices"] = Value::from(vec![1]);
        let mut negative = json.clone();
        negative["cells"][first_cell(&json)]["vertices"][0] = Value::from(-1);
        for (needle, bad) in [
            ("\"n\" is 200", short),
            ("edge 0 has 1 vertices", one_end),
            ("not a diagram", negative),
            ("missing field", serde_json::json!({"vertices": []})),
        ] {
            let (code, text) = verify(&dir, &caps, &bad, &[]);
            assert_eq!(code, 2, "{text}");
            assert!(text.contains(needle), "expected {needle:?} in {text}");
        }
        let file = dir.join("syntax.json");
        std::fs::write(&file, "{\"n\": 3,").unwrap();
        let out = slvd(&["verify", &caps, file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
    }
}
