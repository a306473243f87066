//! Algorithm 1: the diagram as the central projection of the polytope `I_v`, built by clipping
//! a bounded polytope with the half-spaces of the caps one by one.
//!
//! MATH.md section 4: with `v` strictly inside conv(G*), the polytope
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
mod flat;
mod polytope;
#[cfg(test)]
mod tests;

use crate::diagram::DualComplex;
use crate::planes::{Planes, SpatialOrder};
use crate::predicates::{orient3_minors_vanish, orient4, InteriorReference, Row, Sign};
use clipping::{Clip, Scratch};
use polytope::Polytope;

/// Seed of this algorithm's insertion order (speed only: the result does not depend on it).
const ORDER_SEED: u64 = 0x5ca1_ab1e_c11f_0001;

/// The face structure of conv(G*) of the distinct planes of `planes`, found by clipping.
pub fn dual_complex(planes: &Planes) -> DualComplex {
    let order = SpatialOrder::new(planes, &planes.distinct(), ORDER_SEED);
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
        Simplex::Tetrahedron(tetrahedron) => DualComplex::Polytope(
            clip_all(&rows, &order.insertion, tetrahedron).to_facet_complex(order.generators),
        ),
    }
}

/// The first affinely independent dual points met in `order`.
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

fn initial_simplex(rows: &[Row], order: &[u32]) -> Simplex {
    let row = |i: u32| &rows[i as usize];
    let (a, b) = match order {
        [] => panic!("bug: no planes to build from"),
        [a] => return Simplex::Point(*a),
        [a, b, ..] => (*a, *b),
    };
    let Some(k) = (2..order.len()).find(|&k| !orient3_minors_vanish(row(a), row(b), row(order[k])))
    else {
        return Simplex::Segment;
    };
    let c = order[k];
    match order[k + 1..]
        .iter()
        .find(|&&d| orient4(row(a), row(b), row(c), row(d)) != Sign::Zero)
    {
        Some(&d) => Simplex::Tetrahedron([a, b, c, d]),
        None => Simplex::Triangle([a, b, c]),
    }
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
