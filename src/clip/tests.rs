//! Tests of Algorithm 1: the clipping engine alone, the ascent against floating point, and the
//! diagrams of the degenerate families of MATH.md section 5 against brute force.

use super::clipping::{Clip, Scratch};
use super::polytope::Polytope;
use super::*;
use crate::cap::{normalise, Cap, RadiusUnit};
use crate::diagram::{build, Diagram, FacetComplex, Method};
use crate::predicates::{compare_proximity, orient3_minors_vanish, orient4, Row, Sign};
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
    let order = insertion_order(&planes, &planes.distinct(), 5);
    let rows = planes.rows();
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
                let a = &rows[polytope.start[h as usize] as usize];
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
