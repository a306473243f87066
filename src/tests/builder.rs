//! The builder's orientation logic, on hand-made dual complexes: every complex below is written
//! out by hand, its orientation confirmed with `orient4`, fed to `diagram::build`, and the
//! diagram checked by `validate` and against the expected cells, vertices and areas.

use super::common::{self, cap, cube, maximisers};
use spherical_laguerre::diagram::{build, compare, Difference, DualComplex, FacetComplex};
use spherical_laguerre::planes::Planes;
use spherical_laguerre::predicates::{orient4, Row, Sign};
use spherical_laguerre::{Cap, Diagram, Method};
use std::collections::HashMap;
use std::f64::consts::PI;

fn planes(caps: &[Cap]) -> Planes {
    Planes::new(caps)
}

fn built(caps: &[Cap], complex: DualComplex) -> Diagram {
    let diagram = build(planes(caps), complex, Method::Hull);
    if let Err(violations) = diagram.validate() {
        let lines: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
        panic!("invalid diagram:\n  {}", lines.join("\n  "));
    }
    diagram
}

/// A facet complex from faces listed counter-clockwise from outside; `across` is derived by
/// matching each edge with its reverse in another face.
fn facet_complex(faces: &[&[u32]]) -> FacetComplex {
    let mut face_of_edge = HashMap::new();
    for (f, face) in faces.iter().enumerate() {
        for k in 0..face.len() {
            face_of_edge.insert((face[k], face[(k + 1) % face.len()]), f as u32);
        }
    }
    let points = faces
        .iter()
        .flat_map(|f| f.iter())
        .max()
        .map_or(0, |&m| m + 1);
    let mut complex = FacetComplex::new((0..points).collect());
    for face in faces {
        let across: Vec<u32> = (0..face.len())
            .map(|k| face_of_edge[&(face[(k + 1) % face.len()], face[k])])
            .collect();
        complex.push_facet(face, &across);
    }
    complex
}

/// Confirm by `orient4` that every face is counter-clockwise seen from outside: every other
/// dual point is strictly beneath the plane of its first three corners, and the remaining
/// corners are on it.
fn assert_outward(rows: &[Row], faces: &[&[u32]]) {
    for face in faces {
        let (a, b, c) = (face[0] as usize, face[1] as usize, face[2] as usize);
        for d in 0..rows.len() as u32 {
            let expected = if face.contains(&d) {
                Sign::Zero
            } else {
                Sign::Positive
            };
            assert_eq!(
                orient4(&rows[a], &rows[b], &rows[c], &rows[d as usize]),
                expected,
                "face {face:?}, point {d}"
            );
        }
    }
}

fn tetrahedron_caps() -> Vec<Cap> {
    [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ]
    .into_iter()
    .map(|c| cap(c, 0.1))
    .collect()
}

/// The faces of the regular tetrahedron on points 0..4, worked out by hand (see the test).
const TETRAHEDRON: [&[u32]; 4] = [&[0, 1, 2], &[0, 3, 1], &[0, 2, 3], &[1, 3, 2]];

#[test]
fn point_is_the_whole_sphere() {
    let caps = [cap([0.3, 0.1, 0.9], 0.2)];
    let d = built(&caps, DualComplex::Point { generator: 0 });
    let cell = d.cell(0).unwrap();
    assert!(cell.vertices.is_empty() && d.edges().is_empty() && d.vertices().is_empty());
    assert!((cell.area - 4.0 * PI).abs() < 1e-12);
}

#[test]
fn point_with_duplicates_reports_them() {
    let c = cap([0.3, 0.1, 0.9], 0.2);
    let d = built(&[c, c, c], DualComplex::Point { generator: 0 });
    assert_eq!(d.duplicates(), vec![[1, 0], [2, 0]]);
    assert!(d.cell(1).is_none() && d.cell(2).is_none());
}

#[test]
fn segment_cells_list_each_other_as_neighbours() {
    let caps = [cap([0.0, 0.0, 1.0], 0.2), cap([1.0, 0.0, 0.0], 0.4)];
    let d = built(&caps, DualComplex::Segment { ends: [0, 1] });
    assert_eq!(d.edges().len(), 1);
    assert_eq!(d.edges()[0].vertices, None);
    assert_eq!(d.neighbors(0), &[1]);
    assert_eq!(d.neighbors(1), &[0]);
    assert!((d.cell(0).unwrap().area - 2.0 * PI).abs() < 1e-12);
}

#[test]
fn triangle_gives_three_lunes() {
    // Equal caps on the equator at longitudes 0, 120, 240: counter-clockwise seen from +z.
    let caps: Vec<Cap> = [0.0, 120.0, 240.0]
        .into_iter()
        .map(|lon| common::cap_lon_lat(lon, 0.0, 0.1))
        .collect();
    let p = planes(&caps);
    let up: Row = [0.0, 0.0, 1.0, 0.0];
    assert_eq!(orient4(p.row(0), p.row(1), p.row(2), &up), Sign::Negative);
    let d = built(
        &caps,
        DualComplex::Polygon {
            corners: vec![0, 1, 2],
            axis: 2,
        },
    );
    assert_eq!(d.vertices().len(), 2);
    assert!((d.vertices()[0][2] - 1.0).abs() < 1e-12, "vertex 0 is +z");
    assert_eq!(d.edges().len(), 3);
    for i in 0..3 {
        let cell = d.cell(i).unwrap();
        assert!(
            (cell.area - 4.0 * PI / 3.0).abs() < 1e-12,
            "cell {i}: {}",
            cell.area
        );
    }
    // The lune of generator 0 is around longitude 0.
    assert_eq!(maximisers(&common::rows(&d), [1.0, 0.0, 0.0]), vec![0]);
}

#[test]
fn tetrahedron_faces_are_counter_clockwise() {
    let p = planes(&tetrahedron_caps());
    assert_outward(p.rows(), &TETRAHEDRON);
}

#[test]
fn tetrahedron_gives_four_triangles() {
    let caps = tetrahedron_caps();
    let d = built(&caps, DualComplex::Polytope(facet_complex(&TETRAHEDRON)));
    assert_eq!(d.vertices().len(), 4);
    assert_eq!(d.edges().len(), 6);
    // The builder numbers vertices in its own order; a vertex is named by its cells.
    let vertex_of_facet = |f: usize| {
        let mut corners = TETRAHEDRON[f].to_vec();
        corners.sort_unstable();
        d.vertex_cells()
            .iter()
            .position(|cells| *cells == corners)
            .unwrap() as u32
    };
    // Facet 0 (corners 0, 1, 2) has its outward normal towards (1, 1, -1).
    let expected = 1.0 / 3f64.sqrt();
    let v0 = vertex_of_facet(0) as usize;
    for (got, want) in d.vertices()[v0].iter().zip([expected, expected, -expected]) {
        assert!((got - want).abs() < 1e-12);
    }
    for i in 0..4u32 {
        let cell = d.cell(i).unwrap();
        assert!((cell.area - PI).abs() < 1e-12, "cell {i}: {}", cell.area);
        let mut neighbours = cell.neighbors.to_vec();
        neighbours.sort_unstable();
        let others: Vec<u32> = (0..4).filter(|&j| j != i).collect();
        assert_eq!(neighbours, others);
        // The vertices of cell i are the facets with corner i.
        let mut vertices = cell.vertices.to_vec();
        vertices.sort_unstable();
        let mut facets: Vec<u32> = (0..4)
            .filter(|&f| TETRAHEDRON[f].contains(&i))
            .map(vertex_of_facet)
            .collect();
        facets.sort_unstable();
        assert_eq!(vertices, facets);
    }
    // The edge between cells 0 and 1 joins the facets with corners 0 and 1 (0 and 1),
    // counter-clockwise around cell 0.
    let edge = d.edges()[0];
    assert_eq!(edge.cells, [0, 1]);
    assert_eq!(
        edge.vertices,
        Some([vertex_of_facet(1), vertex_of_facet(0)])
    );
}

#[test]
fn cube_gives_six_vertices_of_degree_four() {
    // common::cube numbers corner (x, y, z) as 4 [x > 0] + 2 [y > 0] + [z > 0].
    let faces: [&[u32]; 6] = [
        &[4, 6, 7, 5],
        &[0, 1, 3, 2],
        &[2, 3, 7, 6],
        &[0, 4, 5, 1],
        &[1, 5, 7, 3],
        &[0, 2, 6, 4],
    ];
    let caps = cube(0.2);
    assert_outward(planes(&caps).rows(), &faces);
    let d = built(&caps, DualComplex::Polytope(facet_complex(&faces)));
    assert_eq!(d.vertices().len(), 6);
    assert_eq!(d.edges().len(), 12);
    for around in d.vertex_cells() {
        assert_eq!(around.len(), 4);
    }
    for i in 0..8 {
        assert!((d.cell(i).unwrap().area - PI / 2.0).abs() < 1e-12);
    }
    // Face +x (corners 4, 5, 6, 7) is vertex +x.
    let plus_x = d
        .vertex_cells()
        .iter()
        .position(|cells| *cells == [4, 5, 6, 7])
        .unwrap();
    assert!(
        (d.vertices()[plus_x][0] - 1.0).abs() < 1e-12,
        "face +x is vertex +x"
    );
}

#[test]
fn interior_dual_point_is_an_empty_cell() {
    // Concentric caps: dual points on one line; the middle one is inside the segment.
    let caps: Vec<Cap> = [0.1, 0.5, 1.0]
        .into_iter()
        .map(|r| cap([0.0, 0.6, 0.8], r))
        .collect();
    let d = built(&caps, DualComplex::Segment { ends: [2, 0] });
    assert!(d.cell(1).is_none());
    assert_eq!(d.edges()[0].cells, [0, 2]);
    // The biggest cap (row 2) owns the near hemisphere.
    assert_eq!(maximisers(&common::rows(&d), [0.0, 0.6, 0.8]), vec![2]);
}

#[test]
fn compare_reports_each_kind_of_difference() {
    let caps = [cap([0.0, 0.0, 1.0], 0.2), cap([1.0, 0.0, 0.0], 0.4)];
    let segment = built(&caps, DualComplex::Segment { ends: [0, 1] });
    let point = built(&caps, DualComplex::Point { generator: 0 });
    assert!(compare(&segment, &segment).is_empty());
    let differences = compare(&segment, &point);
    assert!(differences.contains(&Difference::Emptiness {
        generator: 1,
        nonempty_in_a: true
    }));
    assert!(differences.contains(&Difference::Delaunay {
        cells: [0, 1],
        in_a: true
    }));

    let tetrahedron = built(
        &tetrahedron_caps(),
        DualComplex::Polytope(facet_complex(&TETRAHEDRON)),
    );
    assert_eq!(
        compare(&tetrahedron, &segment),
        vec![Difference::Len { a: 4, b: 2 }]
    );
    // The same tetrahedron with its facets numbered differently agrees.
    let renumbered: [&[u32]; 4] = [&[1, 3, 2], &[2, 3, 0], &[3, 1, 0], &[1, 2, 0]];
    let other = built(
        &tetrahedron_caps(),
        DualComplex::Polytope(facet_complex(&renumbered)),
    );
    assert!(compare(&tetrahedron, &other).is_empty());
}

/// The hull of dual points in general position (no four coplanar), by testing every triple:
/// O(n^4), an oracle independent of both algorithms for small inputs.
fn naive_hull(planes: &Planes) -> Option<FacetComplex> {
    let rows = planes.rows();
    let n = rows.len() as u32;
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                let signs: Vec<Sign> = (0..n)
                    .filter(|d| ![a, b, c].contains(d))
                    .map(|d| {
                        orient4(
                            &rows[a as usize],
                            &rows[b as usize],
                            &rows[c as usize],
                            &rows[d as usize],
                        )
                    })
                    .collect();
                if signs.contains(&Sign::Zero) {
                    return None;
                }
                if signs.iter().all(|&s| s == Sign::Positive) {
                    faces.push(vec![a, b, c]);
                } else if signs.iter().all(|&s| s == Sign::Negative) {
                    faces.push(vec![a, c, b]);
                }
            }
        }
    }
    let faces: Vec<&[u32]> = faces.iter().map(Vec::as_slice).collect();
    Some(facet_complex(&faces))
}

#[test]
fn naive_hulls_of_random_caps_pass_validation_and_brute_force() {
    let mut built_count = 0;
    for seed in 0..60 {
        for radii in common::ALL_RADII {
            let n = 5 + seed as usize % 10;
            let caps = common::random_caps(seed, n, radii);
            let Some(facets) = naive_hull(&planes(&caps)) else {
                continue;
            };
            let d = built(&caps, DualComplex::Polytope(facets));
            let name = format!("naive hull n {n} seed {seed} {radii:?}");
            let checked = common::check_brute_force(&name, &d, seed, 300, 1);
            assert!(checked > 300, "{name}: {checked} directions checked");
            built_count += 1;
        }
    }
    assert!(
        built_count > 200,
        "{built_count} inputs in general position"
    );
}

/// Everything a diagram tells, bit for bit: vertices, each generator's cell (vertices,
/// neighbours, area) and the edges.
type Contents = (
    Vec<[u64; 3]>,
    Vec<Option<(Vec<u32>, Vec<u32>, u64)>>,
    Vec<[u32; 2]>,
);

fn contents(d: &Diagram) -> Contents {
    let vertices = d.vertices().iter().map(|v| v.map(f64::to_bits)).collect();
    let cells = (0..d.len() as u32)
        .map(|i| {
            d.cell(i).map(|cell| {
                let neighbors = d.neighbors(i).to_vec();
                (cell.vertices.to_vec(), neighbors, cell.area.to_bits())
            })
        })
        .collect();
    let edges = d.edges().iter().map(|e| e.cells).collect();
    (vertices, cells, edges)
}

/// The same facets stored in a random order, each facet's list started at a random corner.
fn reshuffled(complex: &FacetComplex, seed: u64) -> FacetComplex {
    use rand::seq::SliceRandom;
    use rand::Rng;
    let mut rng = common::rng(seed);
    let mut order: Vec<usize> = (0..complex.facet_count()).collect();
    order.shuffle(&mut rng);
    let starts: Vec<usize> = (0..order.len())
        .map(|f| rng.gen_range(0..(complex.offsets[f + 1] - complex.offsets[f]) as usize))
        .collect();
    complex.relisted(&order, |f| starts[f])
}

#[test]
fn the_diagram_does_not_depend_on_how_the_complex_lists_its_facets() {
    // Different algorithms, insertion orders and splits list the same hull differently; the
    // numbering of vertices, the cell lists and the rounded vertices must not see it. The
    // grid has facets of four corners (cocircular caps), whose normal is taken from three of
    // them.
    let inputs = [
        ("equal", common::peer_caps(common::Peer::Equal, 7, 3000)),
        (
            "clustered",
            common::peer_caps(common::Peer::Clustered, 8, 3000),
        ),
        ("grid", common::symmetric_grid(0.05)),
        ("lat-lon grid", common::grid(24, 10.0, 0.5)),
    ];
    for (name, caps) in inputs {
        let DualComplex::Polytope(complex) =
            spherical_laguerre::tiles::dual_complex(&planes(&caps), Method::Hull)
        else {
            panic!("{name}: a full-dimensional hull");
        };
        let expected = contents(&built(&caps, DualComplex::Polytope(complex.clone())));
        for seed in 0..3 {
            let shuffled = reshuffled(&complex, seed);
            assert!(shuffled != complex, "{name}: the shuffle changed nothing");
            let got = contents(&built(&caps, DualComplex::Polytope(shuffled)));
            assert!(got == expected, "{name}, shuffle {seed}: another diagram");
        }
    }
}
