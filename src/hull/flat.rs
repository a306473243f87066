//! Hulls of lower dimension: all dual points on one line (a segment) or in one plane (a convex
//! polygon). Every comparison is exact.

use crate::planes::Planes;
use crate::predicates::{compare_proximity, orient4, Row, Sign};
use crate::vector::{axis, axis_at_infinity};
use std::cmp::Ordering;

/// `Ordering` of the `k`-th coordinates of the dual points of `a` and `b` (exact).
fn compare_coordinate(k: usize, a: &Row, b: &Row) -> Ordering {
    match compare_proximity(&axis(k), a, b) {
        Sign::Negative => Ordering::Less,
        Sign::Zero => Ordering::Equal,
        Sign::Positive => Ordering::Greater,
    }
}

/// The two ends of the segment conv(G*) when all dual points of `points` (at least two,
/// distinct) lie on one line: the least and the greatest point along an axis on which the
/// first two differ (the order along the line is the order of that coordinate).
pub(super) fn segment_ends(planes: &Planes, points: &[u32]) -> [u32; 2] {
    let (a, b) = (planes.row(points[0]), planes.row(points[1]));
    let k = (0..3)
        .find(|&k| compare_coordinate(k, a, b) != Ordering::Equal)
        .expect("bug: two distinct dual points with equal coordinates");
    let by_coordinate = |&i: &u32, &j: &u32| compare_coordinate(k, planes.row(i), planes.row(j));
    let low = points.iter().copied().min_by(by_coordinate);
    let high = points.iter().copied().max_by(by_coordinate);
    match (low, high) {
        (Some(low), Some(high)) => [low, high],
        _ => panic!("bug: segment of no points"),
    }
}

/// The corners of the convex polygon conv(G*) when all dual points of `points` lie in the plane
/// of the non-collinear `triangle`, counter-clockwise seen from `+e_axis`, and that axis.
///
/// Andrew's monotone chain on the projection along `e_axis` (a bijection on the plane, since
/// the plane is not parallel to `e_axis`): points sorted lexicographically by their two other
/// coordinates, turns decided by `orient4(p, q, r, (e_axis, 0))` (`Negative` = counter-clockwise
/// from `+e_axis`). Only strict turns are kept, so points on an edge are no corners.
pub(super) fn polygon(planes: &Planes, points: &[u32], triangle: [u32; 3]) -> (Vec<u32>, usize) {
    let [a, b, c] = triangle.map(|i| planes.row(i));
    let axis = (0..3)
        .find(|&k| orient4(a, b, c, &axis_at_infinity(k)) != Sign::Zero)
        .expect("bug: a non-collinear triangle is parallel to every axis");
    let at_infinity = axis_at_infinity(axis);
    let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut sorted = points.to_vec();
    sorted.sort_unstable_by(|&i, &j| {
        let (p, q) = (planes.row(i), planes.row(j));
        compare_coordinate(u, p, q).then_with(|| compare_coordinate(w, p, q))
    });
    let turns_left = |p: u32, q: u32, r: u32| {
        orient4(planes.row(p), planes.row(q), planes.row(r), &at_infinity) == Sign::Negative
    };
    let mut hull: Vec<u32> = Vec::with_capacity(sorted.len().min(1024));
    // Lower chain left to right, then upper chain right to left; each closes on the other's
    // first point.
    for pass in 0..2 {
        let floor = hull.len();
        let run: Box<dyn Iterator<Item = &u32>> = if pass == 0 {
            Box::new(sorted.iter())
        } else {
            Box::new(sorted.iter().rev())
        };
        for &p in run {
            while hull.len() >= floor + 2
                && !turns_left(hull[hull.len() - 2], hull[hull.len() - 1], p)
            {
                hull.pop();
            }
            hull.push(p);
        }
        // The last point of the chain is the first of the next one.
        hull.pop();
    }
    assert!(
        hull.len() >= 3,
        "bug: flat hull of a non-collinear set has fewer than 3 corners"
    );
    (hull, axis)
}
