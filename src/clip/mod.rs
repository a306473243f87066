//! Algorithm 1: the diagram as the central projection of the polytope `I_v`, built by clipping
//! a bounded polytope with the half-spaces of the caps one by one.
//!
//! `papers/shifted-frame.md`: with `v` strictly inside conv(G*), the polytope
//! `I_v = {y : y . (P_i* - v) <= 1 for all i}` is bounded, contains the origin, and its central
//! projection is the whole diagram, also when `I(G)` itself is unbounded. Its planes are
//! `h_i M` with `det M = 1`, so every `orient4` on them equals `orient4` on the original rows:
//! `v` never has to be formed in floating point except inside [`InteriorReference`].
//!
//! The start is the tetrahedron of four real planes whose dual points are affinely independent
//! (the polar of their dual tetrahedron), and `v` is the centroid of those dual points. No
//! artificial bounding plane exists, so none can survive into the output. The remaining planes
//! are clipped in a biased randomised order along a Hilbert curve ([`SpatialOrder`], whose
//! local ids number the planes here), each search starting at a vertex of the previous new
//! face (of degree 3 when it has one), so the walks stay short.
//!
//! Lower-dimensional dual sets are handled by [`flat`]: a single plane, a segment (a slab), and
//! a polygon (a prism over a polygon, clipped in two dimensions).
//!
//! Output: every polytope vertex is one facet of the dual hull ([`FacetComplex`]), its planes
//! the facet's corners in the same counter-clockwise order; cells with no face are empty.
//! Nothing here uses Algorithm 2.

mod clipping;
mod fan;
mod flat;
mod polytope;
#[cfg(test)]
mod tests;

use crate::diagram::DualComplex;
use crate::planes::{Planes, SpatialOrder};
use crate::predicates::{orient3_minors_vanish, orient4, InteriorReference, Row, Sign};
use crate::vector::{cross, dot, dual_point, sub};
use clipping::{Clip, Scratch};
use polytope::Polytope;

/// Seed of this algorithm's insertion order (speed only: the result does not depend on it).
const ORDER_SEED: u64 = 0x5ca1_ab1e_c11f_0001;

/// The face structure of conv(G*) of the distinct planes of `planes`, found by clipping.
#[cfg(test)]
pub fn dual_complex(planes: &Planes) -> DualComplex {
    dual_complex_of(planes, &planes.distinct())
}

/// The face structure of conv(G*) of the planes `distinct` (distinct planes of `planes`, each
/// once, at least one), found by clipping, whatever the other planes are.
pub fn dual_complex_of(planes: &Planes, distinct: &[u32]) -> DualComplex {
    let order = SpatialOrder::new(planes, distinct, ORDER_SEED);
    // Planes are numbered by local id from here on; the flat cases, rare and small in work,
    // run on generators.
    let rows = order.rows(planes);
    let generator = |l: u32| order.generators[l as usize];
    match initial_simplex(&rows, &order.insertion) {
        Simplex::Point(l) => DualComplex::Point {
            generator: generator(l),
        },
        Simplex::Segment => flat::segment(planes.rows(), &order.insertion_generators()),
        Simplex::Triangle(triangle) => flat::polygon(
            planes.rows(),
            &order.insertion_generators(),
            triangle.map(generator),
        ),
        Simplex::Tetrahedron(tetrahedron) => {
            let polytope = clip_all(&rows, &order.insertion, tetrahedron);
            // The complex is read from the polytope alone: the rows go before it is allocated.
            drop(rows);
            DualComplex::Polytope(polytope.to_facet_complex(order.generators))
        }
    }
}

/// Affinely independent dual points to start from, or the dimension of the dual set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Simplex {
    /// Only one distinct plane.
    Point(u32),
    /// All dual points on one line.
    Segment,
    /// All dual points in one plane; these three are not on a line.
    Triangle([u32; 3]),
    /// Four affinely independent dual points.
    Tetrahedron([u32; 4]),
}

/// The simplex of `order[0]` and the dual points farthest from its earlier corners in
/// floating point: the farthest point and the largest triangle among the first [`SAMPLE`]
/// points of `order`, then the largest tetrahedron over all of `rows`, each checked exactly;
/// when a check fails, the first point of `order` that passes it, and when none does, the
/// lower-dimensional case.
///
/// A fat simplex matters: its centroid is the [`InteriorReference`] of every ascent, whose
/// edge tests are decided by the filter only as far as the centroid is from the planes of the
/// dual points. The first independent points met in `order` can be nearly coplanar: with
/// equal caps on a latitude circle and one cap at the pole, the first four on the circle are
/// coplanar up to rounding, and almost every edge test fell back to exact arithmetic.
/// Floating point only chooses here; the decisions are the exact checks.
fn initial_simplex(rows: &[Row], order: &[u32]) -> Simplex {
    let row = |i: u32| &rows[i as usize];
    let a = match order {
        [] => panic!("bug: no planes to build from"),
        [a] => return Simplex::Point(*a),
        [a, ..] => *a,
    };
    let sample = &order[..order.len().min(SAMPLE)];
    let pa = dual_point(row(a));
    let b = farthest(rows, sample, |p| dot(sub(p, pa), sub(p, pa)));
    // Distinct dual points whose rounded values all coincide with a's leave b = a.
    let b = if b == a { order[1] } else { b };
    let pb = dual_point(row(b));
    let c = farthest(rows, sample, |p| {
        let n = cross(sub(pb, pa), sub(p, pa));
        dot(n, n)
    });
    let independent = |c: u32| !orient3_minors_vanish(row(a), row(b), row(c));
    let c = if independent(c) {
        c
    } else {
        match order.iter().copied().find(|&c| independent(c)) {
            Some(c) => c,
            None => return Simplex::Segment,
        }
    };
    let d = farthest_from_plane(rows, pa, cross(sub(pb, pa), sub(dual_point(row(c)), pa)));
    let independent = |d: u32| orient4(row(a), row(b), row(c), row(d)) != Sign::Zero;
    if independent(d) {
        return Simplex::Tetrahedron([a, b, c, d]);
    }
    match order.iter().copied().find(|&d| independent(d)) {
        Some(d) => Simplex::Tetrahedron([a, b, c, d]),
        None => Simplex::Triangle([a, b, c]),
    }
}

/// How many points of the insertion order [`initial_simplex`] considers for its second and
/// third corners: its first round is a random sample spread over all points.
const SAMPLE: usize = 1024;

/// The candidate whose rounded dual point has the largest `score`, the first one on ties.
fn farthest(rows: &[Row], candidates: &[u32], score: impl Fn([f64; 3]) -> f64) -> u32 {
    let mut best = (candidates[0], f64::NEG_INFINITY);
    for &i in candidates {
        let value = score(dual_point(&rows[i as usize]));
        if value > best.1 {
            best = (i, value);
        }
    }
    best.0
}

/// The row (local id) whose dual point is farthest, in floating point, from the plane through
/// `p` with normal `normal`. A row's distance is `|normal . (c - t p)| / t`; the quotients are
/// compared by cross-multiplying (`t > 0`), so the pass over all rows divides nothing.
fn farthest_from_plane(rows: &[Row], p: [f64; 3], normal: [f64; 3]) -> u32 {
    let (mut best, mut best_offset, mut best_t) = (0, -1.0, 1.0);
    for (i, r) in rows.iter().enumerate() {
        let offset = dot(
            normal,
            [r[0] - r[3] * p[0], r[1] - r[3] * p[1], r[2] - r[3] * p[2]],
        )
        .abs();
        if offset * best_t > best_offset * r[3] {
            (best, best_offset, best_t) = (i as u32, offset, r[3]);
        }
    }
    best
}

/// The tetrahedron of planes `[a, b, c, d]` clipped by every other plane of `order`.
fn clip_all(rows: &[Row], order: &[u32], simplex: [u32; 4]) -> Polytope {
    let row = |i: u32| rows[i as usize];
    let reference = InteriorReference::new(simplex.map(row));
    let mut polytope = Polytope::from_cycles(&tetrahedron_cycles(rows, simplex));
    polytope.reserve(order.len());
    let mut scratch = Scratch::default();
    let mut hint = 0;
    for &e in order {
        if simplex.contains(&e) {
            continue;
        }
        if let Clip::Cut { vertex } = polytope.clip(&mut scratch, rows, e, hint, &reference) {
            hint = vertex;
        }
    }
    polytope
}

/// The vertices of the tetrahedron of four planes with affinely independent dual points: the
/// vertex on three of them lists them so that the fourth does not cut it off
/// (`orient4(x, y, z, w)` is `Positive`), which is counter-clockwise seen from outside.
fn tetrahedron_cycles(rows: &[Row], planes: [u32; 4]) -> Vec<Vec<u32>> {
    let row = |i: u32| &rows[i as usize];
    (0..4)
        .map(|skip| {
            let w = planes[skip];
            let mut cycle: Vec<u32> = planes.iter().copied().filter(|&p| p != w).collect();
            match orient4(row(cycle[0]), row(cycle[1]), row(cycle[2]), row(w)) {
                Sign::Positive => {}
                Sign::Negative => cycle.swap(0, 1),
                Sign::Zero => panic!("bug: the initial tetrahedron is flat"),
            }
            cycle
        })
        .collect()
}
