//! Tests of Algorithm 1: the clipping engine alone, the ascent against floating point, and the
//! diagrams of the degenerate families of `papers/degenerate-cases.md` against brute force.

use super::clipping::{Clip, Scratch, WORK};
use super::polytope::Polytope;
use super::*;
use crate::cap::{normalise, Cap, RadiusUnit};
use crate::diagram::{build, compare, Diagram, FacetComplex, Method};
use crate::predicates::{
    compare_proximity, exact_counts, orient3_minors_vanish, orient4, Row, Sign,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// The engine on its own: boxes clipped by planes.

/// The planes of the box `lo <= y <= hi` (with `lo < 0 < hi`), ids 0..6 = +x, -x, +y, -y, +z, -z,
/// and the box as a polytope.
fn box_polytope(lo: f64, hi: f64) -> (Vec<Row>, Polytope) {
    let mut rows = Vec::new();
    for k in 0..3 {
        let mut plus = [0.0; 4];
        plus[k] = 1.0;
        plus[3] = hi;
        let mut minus = [0.0; 4];
        minus[k] = -1.0;
        minus[3] = -lo;
        rows.push(plus);
        rows.push(minus);
    }
    let mut cycles = Vec::new();
    for corner in 0..8u32 {
        // Plane ids at this corner (bit k set: the + plane of axis k).
        let mut cycle: Vec<u32> = (0..3).map(|k| 2 * k + (1 - (corner >> k & 1))).collect();
        // Orient by a plane not through the corner: the opposite plane of axis x.
        let other = cycle[0] ^ 1;
        let r = |i: u32| &rows[i as usize];
        if orient4(r(cycle[0]), r(cycle[1]), r(cycle[2]), r(other)) == Sign::Negative {
            cycle.swap(0, 1);
        }
        cycles.push(cycle);
    }
    let polytope = Polytope::from_cycles(&cycles);
    assert_eq!(polytope.check(), Vec::<String>::new());
    (rows, polytope)
}

/// A reference point for a box polytope: the centroid of the dual points of +x, -x, +y, +z.
fn box_reference(rows: &[Row]) -> InteriorReference {
    // Its four planes' dual points are affinely independent.
    InteriorReference::new([rows[0], rows[1], rows[2], rows[4]])
}

/// The structure is sound, and no face plane cuts off or touches a vertex it does not bound.
fn check_polytope(polytope: &Polytope, rows: &[Row]) {
    assert_eq!(polytope.check(), Vec::<String>::new());
    let faces: BTreeSet<u32> = polytope
        .alive()
        .flat_map(|v| polytope.planes_of(v))
        .collect();
    for v in polytope.alive() {
        let planes: Vec<u32> = polytope.planes_of(v).collect();
        let k = planes.len();
        for j in 0..k {
            let [a, b, c] = [planes[j], planes[(j + 1) % k], planes[(j + 2) % k]];
            let r = |i: u32| &rows[i as usize];
            assert!(
                !orient3_minors_vanish(r(a), r(b), r(c)),
                "zero angle at {v}"
            );
            for &x in &faces {
                let sign = orient4(r(a), r(b), r(c), r(x));
                if planes.contains(&x) {
                    assert_eq!(sign, Sign::Zero, "vertex {v} is off its plane {x}");
                } else {
                    assert_eq!(sign, Sign::Positive, "face {x} cuts or touches vertex {v}");
                }
            }
        }
    }
}

/// Vertex count, sorted degrees, face count; checks Euler's formula.
fn shape(polytope: &Polytope) -> (usize, Vec<usize>, usize) {
    let mut degrees: Vec<usize> = polytope
        .alive()
        .map(|v| polytope.half_edges(v).count())
        .collect();
    degrees.sort_unstable();
    let faces: BTreeSet<u32> = polytope
        .alive()
        .flat_map(|v| polytope.planes_of(v))
        .collect();
    let vertices = degrees.len();
    let edges = degrees.iter().sum::<usize>() / 2;
    assert_eq!(vertices + faces.len(), edges + 2, "Euler");
    (vertices, degrees, faces.len())
}

/// Clip the box `[lo, hi]^3` by the half-space `y . n <= w`.
fn clip_box(lo: f64, hi: f64, n: [f64; 3], w: f64) -> (Clip, Polytope, Vec<Row>) {
    let (mut rows, mut polytope) = box_polytope(lo, hi);
    rows.push([n[0], n[1], n[2], w]);
    let reference = box_reference(&rows);
    let mut scratch = Scratch::default();
    let mut outcome = Clip::Missed;
    // Every start vertex must give the same polytope.
    let mut shapes = Vec::new();
    for start in 0..8 {
        let mut copy = polytope.clone();
        outcome = copy.clip(&mut scratch, &rows, 6, start, &reference);
        check_polytope(&copy, &rows);
        shapes.push(shape(&copy));
        if start == 7 {
            polytope = copy;
        }
    }
    assert!(shapes.windows(2).all(|w| w[0] == w[1]));
    (outcome, polytope, rows)
}

#[test]
fn cube_clipped_through_three_vertices() {
    // x + y + z <= 1 passes through (1,1,-1), (1,-1,1), (-1,1,1) and cuts off (1,1,1).
    let (outcome, polytope, _) = clip_box(-1.0, 1.0, [1.0, 1.0, 1.0], 1.0);
    assert!(matches!(outcome, Clip::Cut { .. }));
    assert_eq!(shape(&polytope), (7, vec![3, 3, 3, 3, 4, 4, 4], 7));
}

#[test]
fn cube_clipped_through_an_edge() {
    // 2x + y <= 1 contains the edge x = 1, y = -1 and cuts off (1,1,+-1): face +x is left with
    // no kept vertex and disappears; the edge becomes an edge of the new face.
    let (_, polytope, _) = clip_box(-1.0, 1.0, [2.0, 1.0, 0.0], 1.0);
    assert_eq!(shape(&polytope), (8, vec![3; 8], 6));
    assert!(polytope
        .alive()
        .all(|v| polytope.planes_of(v).all(|p| p != 0)));
}

#[test]
fn cube_clipped_through_faces() {
    // x + y + z <= 2 cuts off the corner (1,1,1) through the interiors of three edges.
    let (_, polytope, _) = clip_box(-1.0, 1.0, [1.0, 1.0, 1.0], 2.0);
    assert_eq!(shape(&polytope), (10, vec![3; 10], 7));
    // x <= 0 cuts the cube in half through four edges.
    let (_, polytope, _) = clip_box(-1.0, 1.0, [1.0, 0.0, 0.0], 0.5);
    assert_eq!(shape(&polytope), (8, vec![3; 8], 6));
}

#[test]
fn cube_plane_that_misses() {
    let (outcome, polytope, _) = clip_box(-1.0, 1.0, [0.5, 0.0, 0.0], 1.0);
    assert_eq!(outcome, Clip::Missed);
    assert_eq!(shape(&polytope), (8, vec![3; 8], 6));
    // Touching at one vertex or along a face cuts nothing either.
    let (outcome, _, _) = clip_box(-1.0, 1.0, [1.0, 1.0, 1.0], 3.0);
    assert_eq!(outcome, Clip::Missed);
    let (outcome, _, _) = clip_box(-1.0, 1.0, [1.0, 1.0, 0.0], 2.0);
    assert_eq!(outcome, Clip::Missed);
}

#[test]
fn box_plane_that_removes_all_but_one_vertex() {
    // Box [-1/8, 1]^3: x + y + z <= 1/2 keeps only (-1/8, -1/8, -1/8).
    let (_, polytope, _) = clip_box(-0.125, 1.0, [1.0, 1.0, 1.0], 0.5);
    assert_eq!(shape(&polytope), (4, vec![3; 4], 4));
    // Through the three vertices next to the kept one: the tetrahedron on those four.
    let (_, polytope, _) = clip_box(-0.125, 1.0, [1.0, 1.0, 1.0], 0.75);
    assert_eq!(shape(&polytope), (4, vec![3; 4], 4));
}

#[test]
fn planes_through_one_vertex_drop_the_faces_they_flatten() {
    // Three planes through (1,1,1), each cutting off one neighbour of it: together they flatten
    // the faces +x, +y and +z to segments, which disappear; three vertices of degree 4 remain.
    let (mut rows, mut polytope) = box_polytope(-1.0, 1.0);
    rows.push([1.0, 1.0, -1.0, 1.0]);
    rows.push([1.0, -1.0, 1.0, 1.0]);
    rows.push([-1.0, 1.0, 1.0, 1.0]);
    let reference = box_reference(&rows);
    let mut scratch = Scratch::default();
    let mut hint = 0;
    for e in 6..9 {
        match polytope.clip(&mut scratch, &rows, e, hint, &reference) {
            Clip::Cut { vertex } => hint = vertex,
            Clip::Missed => panic!("plane {e} must cut"),
        }
        check_polytope(&polytope, &rows);
    }
    assert_eq!(shape(&polytope), (5, vec![3, 3, 4, 4, 4], 6));
}

// ---------------------------------------------------------------------------------------------
// Random inputs and the ascent.

fn random_unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let norm2: f64 = v.iter().map(|x| x * x).sum();
        if norm2 > 1e-4 && norm2 <= 1.0 {
            return normalise(v).unwrap();
        }
    }
}

fn random_caps(seed: u64, n: usize, max_radius: f64) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let radius = rng.gen_range(0.0..max_radius);
            Cap::from_vector(random_unit(&mut rng), radius, RadiusUnit::Radians).unwrap()
        })
        .collect()
}

fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    [0, 1, 2].map(|k| {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = b[i];
        }
        det(mk) / d
    })
}

#[test]
fn ascent_decisions_match_floating_point() {
    let caps = random_caps(31, 300, 1.2);
    let planes = Planes::new(&caps);
    let order = SpatialOrder::new(&planes, &planes.distinct(), 5);
    let rows = &order.rows(&planes);
    let order = order.insertion;
    let Simplex::Tetrahedron(simplex) = initial_simplex(rows, &order) else {
        panic!("random caps are not flat");
    };
    let polytope = clip_all(rows, &order, simplex);
    let reference = InteriorReference::new(simplex.map(|i| rows[i as usize]));
    let dual = |i: u32| {
        let r = rows[i as usize];
        [r[0] / r[3], r[1] / r[3], r[2] / r[3]]
    };
    let mut v = [0.0; 3];
    for &i in &simplex {
        let p = dual(i);
        for k in 0..3 {
            v[k] += p[k] / 4.0;
        }
    }
    let shifted = |i: u32| {
        let p = dual(i);
        [p[0] - v[0], p[1] - v[1], p[2] - v[2]]
    };
    let position = |w: u32| {
        let planes: Vec<u32> = polytope.planes_of(w).take(3).collect();
        solve3(planes.map_to_array(shifted), [1.0; 3])
    };
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut compared = 0;
    for _ in 0..20 {
        let target = Cap::from_vector(random_unit(&mut rng), 0.3, RadiusUnit::Radians)
            .unwrap()
            .plane();
        let direction = {
            let p = [
                target[0] / target[3],
                target[1] / target[3],
                target[2] / target[3],
            ];
            [p[0] - v[0], p[1] - v[1], p[2] - v[2]]
        };
        let f = |y: [f64; 3]| y[0] * direction[0] + y[1] * direction[1] + y[2] * direction[2];
        for w in polytope.alive() {
            for h in polytope.half_edges(w) {
                let change = f(position(polytope.across(h))) - f(position(w));
                if change.abs() < 1e-9 {
                    continue;
                }
                let a = &rows[polytope.start(h) as usize];
                let b = &rows[polytope.end(h) as usize];
                let expected = if change > 0.0 {
                    Sign::Positive
                } else {
                    Sign::Negative
                };
                assert_eq!(reference.orient(a, b, &target), expected);
                compared += 1;
            }
        }
    }
    assert!(compared > 1000);
}

/// `[f(x0), f(x1), f(x2)]` for a three-element vector.
trait MapToArray {
    fn map_to_array(&self, f: impl Fn(u32) -> [f64; 3]) -> [[f64; 3]; 3];
}

impl MapToArray for Vec<u32> {
    fn map_to_array(&self, f: impl Fn(u32) -> [f64; 3]) -> [[f64; 3]; 3] {
        [f(self[0]), f(self[1]), f(self[2])]
    }
}

// ---------------------------------------------------------------------------------------------
// Whole constructions: the dual complex certified against every plane, the diagram against
// brute force.

/// Exact certificate that `complex` is the face structure of conv(G*) of the distinct rows.
fn check_complex(planes: &Planes, complex: &DualComplex) {
    let rows = planes.rows();
    let r = |i: u32| &rows[i as usize];
    let distinct = planes.distinct();
    match complex {
        DualComplex::Point { generator } => assert_eq!(distinct, vec![*generator]),
        DualComplex::Segment { ends: [a, b] } => {
            assert_ne!(a, b);
            for &p in &distinct {
                assert!(orient3_minors_vanish(r(*a), r(*b), r(p)), "not collinear");
                for k in 0..3 {
                    let mut u = [0.0; 3];
                    u[k] = 1.0;
                    let above = compare_proximity(&u, r(p), r(*a));
                    let beyond = compare_proximity(&u, r(p), r(*b));
                    assert!(
                        above != beyond || above == Sign::Zero,
                        "{p} outside the segment"
                    );
                }
            }
        }
        DualComplex::Polygon { corners, axis } => {
            let mut infinity = [0.0; 4];
            infinity[*axis] = 1.0;
            let m = corners.len();
            assert!(m >= 3);
            for k in 0..m {
                let [a, b, c] = [corners[k], corners[(k + 1) % m], corners[(k + 2) % m]];
                assert_eq!(
                    orient4(r(a), r(b), r(c), &infinity),
                    Sign::Negative,
                    "not ccw"
                );
                for &p in &distinct {
                    assert_eq!(orient4(r(a), r(b), r(c), r(p)), Sign::Zero, "not flat");
                    let side = orient4(r(a), r(b), &infinity, r(p));
                    assert_ne!(side, Sign::Negative, "{p} beyond the polygon edge {a} {b}");
                }
            }
        }
        DualComplex::Polytope(facets) => check_facets(rows, &distinct, facets),
    }
}

fn check_facets(rows: &[Row], distinct: &[u32], facets: &FacetComplex) {
    let r = |i: u32| &rows[i as usize];
    let generator_corners: Vec<u32> = facets
        .corners
        .iter()
        .map(|&l| facets.generators[l as usize])
        .collect();
    let count = facets.facet_count();
    let range = |f: usize| facets.offsets[f] as usize..facets.offsets[f + 1] as usize;
    let mut edges = 0;
    let mut corners_used = BTreeSet::new();
    for f in 0..count {
        let corners = &generator_corners[range(f)];
        let m = corners.len();
        assert!(m >= 3);
        edges += m;
        for k in 0..m {
            let (a, b, c) = (corners[k], corners[(k + 1) % m], corners[(k + 2) % m]);
            corners_used.insert(a);
            assert!(
                !orient3_minors_vanish(r(a), r(b), r(c)),
                "collinear corners"
            );
            // The facet across edge a -> b has the edge b -> a.
            let g = facets.across[range(f).start + k] as usize;
            let other = &generator_corners[range(g)];
            let j = other
                .iter()
                .position(|&x| x == b)
                .expect("across lacks the edge");
            assert_eq!(other[(j + 1) % other.len()], a, "across does not match");
        }
        let (a, b, c) = (corners[0], corners[1], corners[2]);
        for &p in distinct {
            let sign = orient4(r(a), r(b), r(c), r(p));
            if corners.contains(&p) {
                assert_eq!(sign, Sign::Zero);
            } else {
                assert_ne!(sign, Sign::Negative, "{p} beyond facet {f}");
            }
        }
    }
    // Euler on the hull: V - E + F = 2.
    assert_eq!(corners_used.len() + count, edges / 2 + 2, "Euler");
}

/// Brute-force owner of direction `u`: the first row with the largest proximity.
fn owner(planes: &Planes, u: &[f64; 3]) -> u32 {
    let mut best = 0;
    for i in 1..planes.len() as u32 {
        if compare_proximity(u, planes.row(i), planes.row(best)) == Sign::Positive {
            best = i;
        }
    }
    planes.owner(best)
}

/// Whether `u` is inside, outside, or too near the boundary of a convex spherical polygon.
fn contains(vertices: &[[f64; 3]], u: &[f64; 3]) -> Option<bool> {
    let mut inside = true;
    for k in 0..vertices.len() {
        let (a, b) = (vertices[k], vertices[(k + 1) % vertices.len()]);
        let n = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let s = n[0] * u[0] + n[1] * u[1] + n[2] * u[2];
        let scale = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if scale < 1e-7 {
            // A (rounded) edge too short to have a reliable great circle.
            continue;
        }
        if s < -1e-9 * scale.max(1e-300) {
            return Some(false);
        }
        if s <= 1e-9 * scale {
            inside = false;
        }
    }
    inside.then_some(true)
}

/// Build with Algorithm 1, certify the complex, and check the diagram by brute force.
fn check_caps(caps: &[Cap], seed: u64) -> Diagram {
    let planes = Planes::new(caps);
    let complex = dual_complex(&planes);
    check_complex(&planes, &complex);
    let diagram = build(planes, complex, Method::Clip);
    let area: f64 = (0..diagram.len() as u32)
        .filter_map(|i| diagram.cell(i))
        .map(|c| c.area)
        .sum();
    assert!((area - 4.0 * PI).abs() < 1e-8, "areas sum to {area}");
    let full = diagram.vertices().len() > 2
        || (diagram.vertices().len() == 2
            && diagram.vertices()[0] != diagram.vertices()[1].map(|x| -x));
    if full {
        let cells = diagram.nonempty_count();
        assert_eq!(
            diagram.vertices().len() + cells,
            diagram.edges().len() + 2,
            "Euler"
        );
    }
    // Random directions, and directions near every vertex inside each incident cell.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut directions: Vec<[f64; 3]> = (0..2000).map(|_| random_unit(&mut rng)).collect();
    for i in 0..diagram.len() as u32 {
        if let Some(cell) = diagram.cell(i) {
            for &v in cell.vertices {
                let w = diagram.vertices()[v as usize];
                let centre = caps[i as usize].centre();
                let towards = [0, 1, 2].map(|k| w[k] + 1e-4 * (centre[k] - w[k]));
                directions.push(normalise(towards).unwrap());
            }
        }
    }
    for u in &directions {
        let o = owner(diagram.planes(), u);
        let cell = diagram.cell(o).expect("the owner's cell is empty");
        if full {
            let vertices: Vec<[f64; 3]> = cell
                .vertices
                .iter()
                .map(|&v| diagram.vertices()[v as usize])
                .collect();
            assert_ne!(
                contains(&vertices, u),
                Some(false),
                "{u:?} outside its owner {o}"
            );
        }
    }
    diagram
}

fn caps_from(centres: &[[f64; 3]], radius: f64) -> Vec<Cap> {
    centres
        .iter()
        .map(|&c| Cap::from_vector(c, radius, RadiusUnit::Radians).unwrap())
        .collect()
}

fn degrees(diagram: &Diagram) -> Vec<usize> {
    let mut d: Vec<usize> = diagram.vertex_cells().iter().map(Vec::len).collect();
    d.sort_unstable();
    d
}

#[test]
fn one_to_four_caps() {
    let one = caps_from(&[[0.0, 0.0, 1.0]], 0.3);
    assert_eq!(check_caps(&one, 1).nonempty_count(), 1);
    let two = caps_from(&[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]], 0.3);
    assert_eq!(check_caps(&two, 2).edges().len(), 1);
    let three = caps_from(&[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], 0.3);
    assert_eq!(check_caps(&three, 3).nonempty_count(), 3);
    let four = caps_from(
        &[
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ],
        0.2,
    );
    let diagram = check_caps(&four, 4);
    assert_eq!(degrees(&diagram), vec![3; 4]);
}

#[test]
fn duplicates_and_concentric_caps() {
    let mut caps = random_caps(11, 40, 0.6);
    caps.push(caps[3]);
    caps.push(caps[17]);
    caps.push(caps[3]);
    let diagram = check_caps(&caps, 11);
    assert_eq!(diagram.duplicates().len(), 3);
    let concentric = caps_from(&[[0.0, 0.0, 1.0]], 0.5)
        .into_iter()
        .chain(caps_from(&[[0.0, 0.0, 1.0]], 0.2))
        .collect::<Vec<_>>();
    let diagram = check_caps(&concentric, 12);
    assert_eq!(diagram.nonempty_count(), 2);
}

#[test]
fn centres_on_a_great_circle() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let centres: Vec<[f64; 3]> = (0..200)
        .map(|_| {
            let a: f64 = rng.gen_range(0.0..2.0 * PI);
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    let diagram = check_caps(&caps_from(&centres, 0.1), 21);
    assert_eq!(diagram.vertices().len(), 2);
    // Equal radii on one latitude (exactly coplanar after rounding), and varied radii on a
    // great circle.
    let latitude = [
        [0.8, 0.0, 0.6],
        [0.0, 0.8, 0.6],
        [-0.8, 0.0, 0.6],
        [0.0, -0.8, 0.6],
    ];
    let planes = Planes::new(&caps_from(&latitude, 0.2));
    assert!(matches!(dual_complex(&planes), DualComplex::Polygon { .. }));
    assert_eq!(
        check_caps(&caps_from(&latitude, 0.2), 22).nonempty_count(),
        4
    );
    let varied: Vec<Cap> = centres
        .iter()
        .map(|&c| Cap::from_vector(c, rng.gen_range(0.0..1.4), RadiusUnit::Radians).unwrap())
        .collect();
    check_caps(&varied, 23);
    // Collinear dual points: two centres, several radii.
    let segment: Vec<Cap> = (0..6)
        .map(|k| {
            let c = if k % 2 == 0 {
                [1.0, 0.0, 0.0]
            } else {
                [-1.0, 0.0, 0.0]
            };
            Cap::from_vector(c, 0.1 * k as f64, RadiusUnit::Radians).unwrap()
        })
        .collect();
    check_caps(&segment, 24);
}

#[test]
fn regular_polyhedra_give_high_degree_vertices() {
    let mut cube = Vec::new();
    for k in 0..8 {
        cube.push([0, 1, 2].map(|b| if k >> b & 1 == 1 { 1.0 } else { -1.0 }));
    }
    let diagram = check_caps(&caps_from(&cube, 0.3), 31);
    assert_eq!(degrees(&diagram), vec![4; 6]);
    let octahedron: Vec<[f64; 3]> = (0..6)
        .map(|k| {
            let mut c = [0.0; 3];
            c[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
            c
        })
        .collect();
    let diagram = check_caps(&caps_from(&octahedron, 0.3), 32);
    assert_eq!(degrees(&diagram), vec![3; 8]);
}

#[test]
fn latitude_longitude_grid() {
    let mut caps = Vec::new();
    for i in 0..12 {
        for j in 1..8 {
            let lon = i as f64 * 30.0;
            let lat = j as f64 * 22.5 - 90.0;
            caps.push(Cap::from_lon_lat(lon, lat, 2.0, RadiusUnit::Degrees).unwrap());
        }
    }
    let diagram = check_caps(&caps, 41);
    assert!(degrees(&diagram).iter().any(|&d| d >= 4));
}

#[test]
fn caps_in_a_tiny_region() {
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    let caps: Vec<Cap> = (0..300)
        .map(|_| {
            let lon = 10.0 + rng.gen_range(0.0..0.01);
            let lat = 45.0 + rng.gen_range(0.0..0.01);
            Cap::from_lon_lat(lon, lat, rng.gen_range(0.0..0.001), RadiusUnit::Degrees).unwrap()
        })
        .collect();
    check_caps(&caps, 51);
}

#[test]
fn random_caps_of_all_sizes() {
    for (seed, n, max_radius) in [
        (61, 50, 0.1),
        (62, 300, 0.5),
        (63, 500, 1.5),
        (64, 1000, 1.57),
    ] {
        let caps = random_caps(seed, n, max_radius);
        let diagram = check_caps(&caps, seed);
        if max_radius > 1.5 {
            assert!(diagram.nonempty_count() < n / 2, "most cells are empty");
        }
    }
    for seed in 0..200 {
        let n = 5 + (seed as usize * 7) % 40;
        check_caps(&random_caps(1000 + seed, n, 1.0), seed);
    }
}

#[test]
fn equal_caps_make_an_ordinary_voronoi_diagram() {
    let caps: Vec<Cap> = random_caps(71, 2000, 0.01)
        .iter()
        .map(|c| Cap::from_vector(c.centre(), 0.05, RadiusUnit::Radians).unwrap())
        .collect();
    assert_eq!(check_caps(&caps, 71).nonempty_count(), 2000);
}

#[test]
fn nearly_flat_rounded_latitude_is_an_exact_thin_polytope() {
    // Normalising in f64 moves these dual points off their common plane by rounding: the exact
    // object is a thin polytope. Only the exact part is checked here: the builder's facet
    // normals of such slivers are rounded values.
    let latitude: Vec<[f64; 3]> = (0..24)
        .map(|k| {
            let a = k as f64 * PI / 12.0;
            [a.cos(), a.sin(), 0.7]
        })
        .collect();
    let planes = Planes::new(&caps_from(&latitude, 0.2));
    let complex = dual_complex(&planes);
    check_complex(&planes, &complex);
}

#[test]
fn a_vertex_of_high_degree_costs_no_work_per_clip() {
    // k equal caps centred exactly on the equator and one at the north pole: the k equator
    // cells all meet at the south pole, a polytope vertex on nearly every equator plane. Work
    // proportional to its degree per clip would add up to about k^2 / 2.
    let k = 3000;
    let mut caps: Vec<Cap> = (0..k)
        .map(|i| {
            let lon = 360.0 * i as f64 / k as f64;
            Cap::from_lon_lat(lon, 0.0, 1.0, RadiusUnit::Degrees).unwrap()
        })
        .collect();
    caps.push(Cap::from_lon_lat(0.0, 90.0, 1.0, RadiusUnit::Degrees).unwrap());
    let planes = Planes::new(&caps);
    WORK.with(|w| w.set(0));
    let complex = dual_complex(&planes);
    let work = WORK.with(|w| w.get());
    assert!(work < 40 * k as u64, "{work} units of work for {k} caps");
    check_complex(&planes, &complex);
    let clip = build(planes.clone(), complex, Method::Clip);
    assert_eq!(degrees(&clip).last(), Some(&k));
    assert!(clip.validate().is_ok());
    let hull = crate::diagram_of_planes(planes, Method::Hull);
    assert!(compare(&clip, &hull).is_empty());
}

#[test]
fn empty_cells_beside_a_vertex_of_high_degree_cost_little_work() {
    // As above, plus a smaller cap at every equator centre: its dual point lies on the flat
    // facet of the equator's dual points, inside it once its neighbours are clipped, so its
    // clip cuts nothing, and the ascent that proves it ends at the polytope vertex of that
    // facet, whose degree grows to k. A scan of that vertex's half-edges per empty cell would
    // add up to about k^2 / 2 units of work.
    let k = 3000;
    let lon = |i: usize| 360.0 * i as f64 / k as f64;
    let cap = |lon: f64, lat: f64, r: f64| Cap::from_lon_lat(lon, lat, r, RadiusUnit::Degrees);
    let mut caps: Vec<Cap> = (0..k).map(|i| cap(lon(i), 0.0, 1.0).unwrap()).collect();
    caps.extend((0..k).map(|i| cap(lon(i), 0.0, 0.5).unwrap()));
    caps.push(cap(0.0, 90.0, 1.0).unwrap());
    let planes = Planes::new(&caps);
    WORK.with(|w| w.set(0));
    let complex = dual_complex(&planes);
    let work = WORK.with(|w| w.get());
    let n = caps.len() as u64;
    assert!(work < 80 * n, "{work} units of work for {n} caps");
    check_complex(&planes, &complex);
    let clip = build(planes.clone(), complex, Method::Clip);
    assert_eq!(clip.nonempty_count(), k + 1);
    assert!(clip.validate().is_ok());
    let hull = crate::diagram_of_planes(planes, Method::Hull);
    assert!(compare(&clip, &hull).is_empty());
}

/// Caps on the equator and on latitude 60, a cap of random radius at every one of their
/// centres (cut or not by its neighbours), random caps between, and `below` caps south of the
/// equator: the hull has a facet of high degree in the equator's plane, until a cap below it
/// is clipped.
fn two_rings(seed: u64, below: usize) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = 150;
    let cap =
        |lon: f64, lat: f64, r: f64| Cap::from_lon_lat(lon, lat, r, RadiusUnit::Degrees).unwrap();
    let mut caps = Vec::new();
    for lat in [0.0, 60.0] {
        for i in 0..k {
            let lon = 360.0 * i as f64 / k as f64;
            caps.push(cap(lon, lat, 1.0));
            caps.push(cap(lon, lat, rng.gen_range(0.2..1.2)));
        }
    }
    for _ in 0..60 {
        let (lon, lat) = (rng.gen_range(0.0..360.0), rng.gen_range(5.0..50.0));
        caps.push(cap(lon, lat, rng.gen_range(0.5..3.0)));
    }
    for _ in 0..below {
        caps.push(cap(
            rng.gen_range(0.0..360.0),
            rng.gen_range(-80.0..-60.0),
            1.0,
        ));
    }
    caps
}

#[test]
fn fan_searches_agree_with_a_scan_of_every_half_edge() {
    // After every clip, every fan is a valid sample of its vertex's cycle, and its search
    // answers as a scan of all the vertex's half-edges does, for rows of every kind. With no
    // cap below the equator the equator's facet vertex keeps its fan through many clips that
    // restitch it; with two, it is cut off while it has one.
    for (seed, below) in [(91, 0), (92, 2)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let planes = Planes::new(&two_rings(seed, below));
        let order = SpatialOrder::new(&planes, &planes.distinct(), seed);
        let rows = order.rows(&planes);
        let Simplex::Tetrahedron(simplex) = initial_simplex(&rows, &order.insertion) else {
            panic!("a flat family");
        };
        let reference = InteriorReference::new(simplex.map(|i| rows[i as usize]));
        let mut polytope = Polytope::from_cycles(&tetrahedron_cycles(&rows, simplex));
        let mut scratch = Scratch::default();
        let (mut hint, mut searched, mut none) = (0, 0, 0);
        for &e in &order.insertion {
            if simplex.contains(&e) {
                continue;
            }
            if let Clip::Cut { vertex } = polytope.clip(&mut scratch, &rows, e, hint, &reference) {
                hint = vertex;
            }
            // Every vertex of high degree gets a fan, so that fans live through many clips.
            let high: Vec<u32> = polytope
                .alive()
                .filter(|&v| polytope.half_edges(v).count() > 32)
                .collect();
            for v in high {
                polytope.increasing_half_edge(v, &rows, &reference.line(&rows[e as usize]));
            }
            assert_eq!(polytope.check(), Vec::<String>::new(), "seed {seed}");
            for v in polytope.fan_vertices() {
                for _ in 0..50 {
                    let probe = &rows[rng.gen_range(0..rows.len())];
                    let line = reference.line(probe);
                    let increases = |polytope: &Polytope, h: u32| {
                        let [a, b] = [polytope.start(h), polytope.end(h)];
                        line.orient(&rows[a as usize], &rows[b as usize]) == Sign::Positive
                    };
                    let any = polytope.half_edges(v).any(|h| increases(&polytope, h));
                    let found = polytope.increasing_half_edge(v, &rows, &line);
                    assert_eq!(
                        found.is_some(),
                        any,
                        "seed {seed}, vertex {v}, probe {probe:?}"
                    );
                    if let Some(h) = found {
                        assert!(increases(&polytope, h));
                        assert_eq!(polytope.edges[h as usize].vertex, v);
                    }
                    searched += 1;
                    none += usize::from(found.is_none());
                }
            }
        }
        assert!(
            searched > 1000 && none > 100,
            "seed {seed}: {searched} searches, {none} with no answer"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Equal caps on a latitude circle: dual points coplanar exactly or up to rounding, and facets
// with many corners, on which the clips once went quadratic.

/// `n` caps on latitude `lat` (degrees), equally spaced in longitude, of radius 1 degree (or
/// 0.5 to 1.5 degrees when `varied`), and one more at the north pole when `pole`.
fn latitude_circle(n: usize, lat: f64, pole: bool, varied: bool) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(81);
    let mut caps: Vec<Cap> = (0..n)
        .map(|k| {
            let radius = if varied { rng.gen_range(0.5..1.5) } else { 1.0 };
            let lon = 360.0 * k as f64 / n as f64;
            Cap::from_lon_lat(lon, lat, radius, RadiusUnit::Degrees).unwrap()
        })
        .collect();
    if pole {
        caps.push(Cap::from_lon_lat(0.0, 90.0, 1.0, RadiusUnit::Degrees).unwrap());
    }
    caps
}

#[test]
fn latitude_circles_clip_in_bounded_work_and_agree_with_the_hull() {
    let n = 2000;
    for (lat, pole, varied) in [
        (30.0, true, false),
        (60.0, true, false),
        (89.9, true, false),
        (10.0, true, true),
        (0.001, false, false),
        (30.0, false, false),
    ] {
        let name = format!("latitude {lat}, pole {pole}, varied radii {varied}");
        let caps = latitude_circle(n, lat, pole, varied);
        let planes = Planes::new(&caps);
        let work_before = WORK.with(|w| w.get());
        let exact_before = exact_counts();
        let complex = dual_complex(&planes);
        let work = WORK.with(|w| w.get()) - work_before;
        let exact = exact_counts().since(&exact_before);
        // Bounded work and exact fallbacks per cap: now 22 to 41 units of work (side
        // evaluations and half-edge visits, growing slowly with n), up to 19 fallbacks; the
        // clips once went quadratic here (about n / 2 units per cap).
        assert!(
            work < 80 * n as u64,
            "{name}: {work} side evaluations and visits"
        );
        assert!(
            exact.orient4 + exact.reference < 40 * n as u64,
            "{name}: {exact:?}"
        );
        let clip = build(planes, complex, Method::Clip);
        let hull_planes = Planes::new(&caps);
        let hull_complex = crate::hull::dual_complex(&hull_planes);
        let hull = build(hull_planes, hull_complex, Method::Hull);
        for diagram in [&clip, &hull] {
            assert_eq!(diagram.validate(), Ok(()), "{name}");
        }
        assert_eq!(compare(&clip, &hull), Vec::new(), "{name}");
        assert_eq!(clip.nonempty_count(), caps.len(), "{name}");
    }
}
