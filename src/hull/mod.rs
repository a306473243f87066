//! Algorithm 2: the convex hull of the dual points `P_i* = c_i / t_i`, whose face structure is
//! the diagram (`papers/diagram.md`).
//!
//! The hull is found from the homogeneous rows `h_i` with exact predicates only:
//!
//! 1. the distinct planes are put in a spatially coherent random order
//!    ([`SpatialOrder`]): points are numbered along a Hilbert curve and inserted in biased
//!    randomised rounds;
//! 2. an initial simplex is searched exactly: two points, a third not on their line, and as
//!    the fourth the point farthest from their plane by a rounded estimate, if it is off that
//!    plane exactly (else the first point that is). When there is no third point the hull is a
//!    segment, when there is no fourth it is a flat polygon ([`flat`]);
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
use crate::predicates::{orient3_minors_vanish, orient4, Orient4Cache, Row, Sign};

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
    let independent = |d: u32| orient4(row(a), row(b), row(c), row(d)) != Sign::Zero;
    let farthest = farthest_from_plane(&rows, [a, b, c]);
    let Some(d) = Some(farthest)
        .filter(|&d| independent(d))
        .or_else(|| insertion[2..].iter().copied().find(|&d| independent(d)))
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

/// The point whose dual point is farthest, by its rounded estimate, from the plane through
/// the dual points of `triangle` (the first on ties): the fourth corner of the initial
/// simplex. Its centroid is the interior reference of every walk, so a point far from the
/// first three keeps the reference tests well away from zero; the first point off the plane
/// could lie off it by a rounding error only (when most dual points are coplanar), making
/// nearly every reference test fall through to exact arithmetic. `det [a; b; c; h_d] / t_d`
/// is proportional to that distance, with the same factor for every `d`.
fn farthest_from_plane(rows: &[Row], [a, b, c]: [u32; 3]) -> u32 {
    let row = |l: u32| &rows[l as usize];
    let cache = Orient4Cache::new(row(a), row(b), row(c));
    let mut best = (a, f64::NEG_INFINITY);
    for (l, h) in rows.iter().enumerate() {
        let distance = (cache.estimate(h) / h[3]).abs();
        if distance > best.1 {
            best = (l as u32, distance);
        }
    }
    best.0
}
