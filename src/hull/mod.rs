//! Algorithm 2: the convex hull of the dual points `P_i* = c_i / t_i`, whose face structure is
//! the diagram (`papers/diagram.md`).
//!
//! The hull is found from the homogeneous rows `h_i` with exact predicates only:
//!
//! 1. the distinct planes are put in a spatially coherent random order
//!    ([`SpatialOrder`]): points are numbered along a Hilbert curve and inserted in biased
//!    randomised rounds;
//! 2. an initial simplex is searched exactly: two points, a third not on their line, a fourth
//!    not on their plane. When there is no third point the hull is a segment, when there is no
//!    fourth it is a flat polygon ([`flat`]);
//! 3. otherwise the remaining points are inserted one by one into a triangulated hull
//!    ([`triangulation`]): a walk from the last new triangle finds a triangle that sees the
//!    point (or proves that the point is inside the hull), the visible region is replaced by a
//!    cone of new triangles to the point;
//! 4. adjacent coplanar triangles are merged into polygon facets, and points that ended up
//!    inside a facet or on an edge are dropped: their cells are empty.

mod flat;
mod triangulation;

#[cfg(test)]
mod tests;

use crate::diagram::DualComplex;
use crate::planes::{Planes, SpatialOrder};
use crate::predicates::{orient3_minors_vanish, orient4, Sign};

/// Seed of the insertion order. The order changes only the running time, never the result.
const ORDER_SEED: u64 = 0x5eed_4a11_c0de_0002;

/// The face structure of conv(G*) of the distinct planes of `planes` (duplicates are already
/// grouped by [`Planes`]; only owners appear in the result).
#[cfg(test)]
pub fn dual_complex(planes: &Planes) -> DualComplex {
    dual_complex_of(planes, &planes.distinct())
}

/// The face structure of conv(G*) of the planes `distinct` (distinct planes of `planes`, each
/// once, at least one), whatever the other planes are.
pub fn dual_complex_of(planes: &Planes, distinct: &[u32]) -> DualComplex {
    assert!(!distinct.is_empty(), "bug: dual_complex of no planes");
    if distinct.len() == 1 {
        return DualComplex::Point {
            generator: distinct[0],
        };
    }
    let order = SpatialOrder::new(planes, distinct, ORDER_SEED);
    let rows = order.rows(planes);
    let row = |l: u32| &rows[l as usize];
    let insertion = &order.insertion;
    let (a, b) = (insertion[0], insertion[1]);
    let Some(c) = insertion[2..]
        .iter()
        .copied()
        .find(|&c| !orient3_minors_vanish(row(a), row(b), row(c)))
    else {
        return DualComplex::Segment {
            ends: flat::segment_ends(planes, &order.insertion_generators()),
        };
    };
    let Some(d) = insertion[2..]
        .iter()
        .copied()
        .find(|&d| orient4(row(a), row(b), row(c), row(d)) != Sign::Zero)
    else {
        let generator = |l: u32| order.generators[l as usize];
        let triangle = [generator(a), generator(b), generator(c)];
        let (corners, axis) = flat::polygon(planes, &order.insertion_generators(), triangle);
        return DualComplex::Polygon { corners, axis };
    };
    let simplex = [a, b, c, d];
    DualComplex::Polytope(triangulation::hull(
        rows,
        order.generators,
        &order.insertion,
        simplex,
    ))
}
