//! Outlines on the unit sphere for drawing and for GeoJSON: cells, the union and its parts as
//! regions bounded by densified rings, and open paths (edges, circles, geodesics).
//!
//! Everything here is rounded f64 geometry for output; no combinatorial decision is made. A
//! ring is a closed sequence of unit vectors (the last point joins the first) with the
//! region on its left seen from outside the sphere. Consecutive points are close enough
//! (at most [`GREAT_STEP`] apart along great circles, [`SMALL_STEP`] of turn around a cap's
//! centre along circles) that the geodesic between them stands for the true boundary: exact
//! for great-circle edges, within a relative area of about `SMALL_STEP^2 / 6` for circle arcs.

use crate::cap::normalise;
use crate::diagram::{bisector_direction, Diagram};
use crate::predicates::Row;
use crate::union::Arc;
use crate::vector::{cross, dot};
use std::f64::consts::TAU;

/// Largest step along a great circle, in radians (a quarter of a degree).
pub(crate) const GREAT_STEP: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// Largest turn around a cap's centre between two points of its circle, in radians
/// (0.05 degrees): the geodesic chords then lose a relative area below 2e-7 of the cap.
pub(crate) const SMALL_STEP: f64 = 0.05 * std::f64::consts::PI / 180.0;

/// A region of the sphere: the rings bounding it, and for regions without any ring (the whole
/// sphere, or nothing) which of the two it is. `contains` answers whether a direction lies
/// in the region; projections use it only when no ring reaches their map's edge.
pub(crate) struct Region<'a> {
    pub rings: Vec<Vec<[f64; 3]>>,
    pub contains: Box<dyn Fn([f64; 3]) -> bool + 'a>,
}

/// `a` scaled by `s`.
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|x| x * s)
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A unit vector perpendicular to unit `w`.
pub(crate) fn perpendicular(w: [f64; 3]) -> [f64; 3] {
    let k = (0..3)
        .min_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    normalise(cross(w, e)).unwrap_or([1.0, 0.0, 0.0])
}

/// Push onto `out` the points after `a` of the great-circle arc from `a` to `b` turning
/// positively about the unit axis `w` (the left side of travel), ending with `b` itself.
/// With `a == b` the arc is the whole great circle.
fn push_great_arc(out: &mut Vec<[f64; 3]>, a: [f64; 3], b: [f64; 3], w: [f64; 3]) {
    let ortho = cross(w, a);
    let mut angle = dot(cross(a, b), w).atan2(dot(a, b));
    if angle <= 0.0 {
        angle += TAU;
    }
    let steps = (angle / GREAT_STEP).ceil().max(1.0) as usize;
    for k in 1..steps {
        let t = angle * k as f64 / steps as f64;
        let p = add(scale(a, t.cos()), scale(ortho, t.sin()));
        out.push(normalise(p).unwrap_or(a));
    }
    out.push(b);
}

/// The unit normal of the bisector of generators `i` and `j`, pointing into `i`'s side.
fn bisector_axis(diagram: &Diagram, i: u32, j: u32) -> [f64; 3] {
    normalise(bisector_direction(diagram.plane(i), diagram.plane(j))).unwrap_or([0.0, 0.0, 1.0])
}

/// The outline of cell `i` (empty when the cell is empty; no ring for the whole sphere).
pub(crate) fn cell_region(diagram: &Diagram, i: u32) -> Region<'_> {
    let Some(cell) = diagram.cell(i) else {
        return Region {
            rings: Vec::new(),
            contains: Box::new(|_| false),
        };
    };
    let axes: Vec<[f64; 3]> = diagram
        .neighbors(i)
        .iter()
        .map(|&j| bisector_axis(diagram, i, j))
        .collect();
    let vertices = diagram.vertices();
    let mut ring = Vec::new();
    match (cell.vertices.len(), axes.first()) {
        (0, Some(&w)) => {
            // A hemisphere: its whole bounding great circle.
            let a = perpendicular(w);
            ring.push(a);
            push_great_arc(&mut ring, a, a, w);
            ring.pop();
        }
        (0, None) => {}
        (k, _) => {
            for (e, &w) in axes.iter().enumerate() {
                let a = vertices[cell.vertices[e] as usize];
                let b = vertices[cell.vertices[(e + 1) % k] as usize];
                push_great_arc(&mut ring, a, b, w);
            }
            // The last arc ended on the first vertex; keep it only once, at the start.
            ring.pop();
            ring.insert(0, vertices[cell.vertices[0] as usize]);
        }
    }
    Region {
        rings: if ring.is_empty() { vec![] } else { vec![ring] },
        // A cell is the intersection of the half-spaces of its edges (convex).
        contains: Box::new(move |u| axes.iter().all(|&w| dot(u, w) >= 0.0)),
    }
}

/// Centre and `(cos r, sin r)` of the circle of a plane row, measured at a point `p` of it so
/// that generated points lie on the same rounded circle as the arc's end points.
fn circle_frame(row: &Row, p: [f64; 3]) -> ([f64; 3], [f64; 3], f64, f64) {
    let c = normalise([row[0], row[1], row[2]]).unwrap_or([0.0, 0.0, 1.0]);
    let h = dot(p, c);
    let radial = add(p, scale(c, -h));
    let rho = (dot(radial, radial)).sqrt();
    let e1 = normalise(radial).unwrap_or_else(|| perpendicular(c));
    (c, e1, h, rho)
}

/// Push the points of the circle of `row` after `from`, counter-clockwise about its centre,
/// up to (not including) `to`, at most `step` radians of turn apart; `to == None` is the
/// whole circle starting at `from`.
fn push_small_arc(
    out: &mut Vec<[f64; 3]>,
    row: &Row,
    from: [f64; 3],
    to: Option<[f64; 3]>,
    step: f64,
) {
    let (c, e1, h, rho) = circle_frame(row, from);
    let e2 = cross(c, e1);
    let angle = match to {
        Some(to) => {
            let a = dot(to, e2).atan2(dot(to, e1));
            if a <= 0.0 {
                a + TAU
            } else {
                a
            }
        }
        None => TAU,
    };
    let steps = (angle / step).ceil().max(1.0) as usize;
    for k in 1..steps {
        let t = angle * k as f64 / steps as f64;
        let radial = add(scale(e1, rho * t.cos()), scale(e2, rho * t.sin()));
        out.push(normalise(add(scale(c, h), radial)).unwrap_or(from));
    }
}

/// The point where [`full_circle`] starts the circle of a cap (its plane row).
pub(crate) fn full_circle_start(row: &Row) -> [f64; 3] {
    let c = normalise([row[0], row[1], row[2]]).unwrap_or([0.0, 0.0, 1.0]);
    let t = row[3] / (dot([row[0], row[1], row[2]], [row[0], row[1], row[2]])).sqrt();
    let e1 = perpendicular(c);
    normalise(add(scale(c, t), scale(e1, (1.0 - t * t).max(0.0).sqrt()))).unwrap_or(c)
}

/// A whole circle of a cap (its plane row) as a closed ring, starting at
/// [`full_circle_start`].
fn full_circle(row: &Row, step: f64) -> Vec<[f64; 3]> {
    let start = full_circle_start(row);
    let mut ring = vec![start];
    push_small_arc(&mut ring, row, start, None, step);
    ring
}

/// The rings of boundary loops of the union: one ring per loop, each arc contributing its
/// start point and its inner points, so that a ring closes on its first arc's start exactly.
/// Loops of a cap of radius 0 (a point) bound nothing and are left out. `step` is the
/// largest turn between points ([`SMALL_STEP`] for measuring, more for pictures).
pub(crate) fn union_rings<'l>(
    diagram: &Diagram,
    loops: impl IntoIterator<Item = &'l Vec<Arc>>,
    step: f64,
) -> Vec<Vec<[f64; 3]>> {
    let mut rings = Vec::new();
    for arcs in loops {
        let mut ring = Vec::new();
        for (k, arc) in arcs.iter().enumerate() {
            let row = diagram.plane(arc.circle());
            match *arc {
                Arc::Full { .. } => ring.extend(full_circle(row, step)),
                Arc::Part { from, .. } => {
                    let next = match arcs[(k + 1) % arcs.len()] {
                        Arc::Part { from: next, .. } => next,
                        Arc::Full { .. } => from,
                    };
                    ring.push(from);
                    push_small_arc(&mut ring, row, from, Some(next), step);
                }
            }
        }
        ring.dedup();
        if ring.len() >= 3 {
            rings.push(ring);
        }
    }
    rings
}

/// The circle of a cap (its plane row) as a closed path (first point repeated at the end),
/// at most `step` radians of turn between points.
#[cfg(feature = "cli")]
pub(crate) fn circle_path(row: &Row, step: f64) -> Vec<[f64; 3]> {
    let mut ring = full_circle(row, step);
    ring.push(ring[0]);
    ring
}

/// The shorter great-circle arc from `a` to `b` as a path (both ends included).
pub(crate) fn geodesic_path(a: [f64; 3], b: [f64; 3]) -> Vec<[f64; 3]> {
    let Some(w) = normalise(cross(a, b)) else {
        return vec![a, b];
    };
    let mut path = vec![a];
    push_great_arc(&mut path, a, b, w);
    path
}

/// The Voronoi edges of the diagram as paths along their great circles.
#[cfg(feature = "cli")]
pub(crate) fn edge_paths(diagram: &Diagram) -> Vec<Vec<[f64; 3]>> {
    let vertices = diagram.vertices();
    diagram
        .edges()
        .iter()
        .map(|edge| {
            let w = bisector_axis(diagram, edge.cells[0], edge.cells[1]);
            let (a, b) = match edge.vertices {
                Some([a, b]) => (vertices[a as usize], vertices[b as usize]),
                None => {
                    let a = perpendicular(w);
                    (a, a)
                }
            };
            let mut path = vec![a];
            push_great_arc(&mut path, a, b, w);
            path
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::{Cap, RadiusUnit};

    fn caps(rows: &[(f64, f64, f64)]) -> Vec<Cap> {
        rows.iter()
            .map(|&(lon, lat, r)| Cap::from_lon_lat(lon, lat, r, RadiusUnit::Degrees).unwrap())
            .collect()
    }

    /// Area (modulo 4 pi) of a spherical polygon given by a ring of unit vectors with
    /// geodesic sides: the sum of the signed triangles from `o` (a point off the ring) to
    /// each side, by the tangent formula.
    fn ring_area(ring: &[[f64; 3]], o: [f64; 3]) -> f64 {
        let mut area = 0.0;
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            let numerator = dot(o, cross(a, b));
            let denominator = 1.0 + dot(o, a) + dot(a, b) + dot(b, o);
            area += 2.0 * numerator.atan2(denominator);
        }
        area
    }

    #[test]
    fn cell_rings_bound_the_cell_areas_and_steps_are_short() {
        let caps = caps(&[
            (0.0, 0.0, 20.0),
            (40.0, 10.0, 25.0),
            (-30.0, 50.0, 15.0),
            (170.0, -60.0, 30.0),
            (100.0, 80.0, 10.0),
        ]);
        let diagram = crate::diagram(&caps, crate::Method::Clip).unwrap();
        for i in 0..caps.len() as u32 {
            let region = cell_region(&diagram, i);
            let cell = diagram.cell(i).unwrap();
            assert_eq!(region.rings.len(), 1);
            let ring = &region.rings[0];
            let area =
                ring_area(ring, caps[i as usize].centre()).rem_euclid(4.0 * std::f64::consts::PI);
            assert!(
                (area - cell.area).abs() < 1e-12,
                "{i}: {area} vs {}",
                cell.area
            );
            for k in 0..ring.len() {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                assert!(dot(a, b) >= (GREAT_STEP * 1.0001).cos());
            }
            assert!((region.contains)(caps[i as usize].centre()));
        }
    }

    #[test]
    fn hemisphere_and_whole_sphere_cells() {
        let two = caps(&[(0.0, 0.0, 10.0), (180.0, 0.0, 10.0)]);
        let diagram = crate::diagram(&two, crate::Method::Hull).unwrap();
        let region = cell_region(&diagram, 0);
        let area =
            ring_area(&region.rings[0], [1.0, 0.0, 0.0]).rem_euclid(4.0 * std::f64::consts::PI);
        assert!((area - TAU).abs() < 1e-12);
        let one = caps(&[(10.0, 10.0, 10.0)]);
        let diagram = crate::diagram(&one, crate::Method::Clip).unwrap();
        let region = cell_region(&diagram, 0);
        assert!(region.rings.is_empty() && (region.contains)([0.0, 0.0, -1.0]));
    }

    #[test]
    fn union_rings_close_and_approach_the_union_area() {
        let caps = caps(&[(0.0, 0.0, 15.0), (20.0, 0.0, 15.0), (90.0, 45.0, 5.0)]);
        let diagram = crate::diagram(&caps, crate::Method::Clip).unwrap();
        let boundary = crate::union::union_boundary(&diagram);
        let rings = union_rings(&diagram, &boundary.loops, SMALL_STEP);
        assert_eq!(rings.len(), 2);
        let total: f64 = rings.iter().map(|r| ring_area(r, [0.0, 0.0, -1.0])).sum();
        assert!(((total - boundary.area) / boundary.area).abs() < 3e-7);
    }
}
