//! Lower-dimensional dual sets, clipped by Algorithm 1's own means.
//!
//! - Collinear dual points: `I_v` is a slab between the two planes whose dual points are
//!   extreme along the line; the other planes do not touch it.
//! - Coplanar dual points (all centres on one great circle, equal radii on one latitude, ...):
//!   `I_v` is a prism over a convex polygon, so the clipping happens in two dimensions. A
//!   polygon vertex is a pair of lines (planes) `a, b`; seen from the dual side it is the edge
//!   `a -> b` of the dual polygon, and the conflict test of the three-dimensional case applies
//!   with the point at infinity `E = (e_axis, 0)` as the third row: line `e` cuts off vertex
//!   `(a, b)` iff `orient4(h_a, h_b, E, h_e)` is `Negative`.

use crate::diagram::DualComplex;
use crate::predicates::{compare_proximity, orient4, InteriorReference, Row, Sign};
use crate::vector::{axis, axis_at_infinity};

/// The slab of collinear dual points: the two planes extreme along the line.
pub(super) fn segment(rows: &[Row], order: &[u32]) -> DualComplex {
    let row = |i: u32| &rows[i as usize];
    let (a, b) = (order[0], order[1]);
    // A coordinate axis along which the two first dual points differ; the line is not
    // orthogonal to it, so the extremes along the line are the extremes of that coordinate.
    let direction = (0..3)
        .map(axis)
        .find(|u| compare_proximity(u, row(a), row(b)) != Sign::Zero)
        .expect("bug: two distinct dual points with equal coordinates");
    let (mut low, mut high) = (a, a);
    for &p in order {
        if compare_proximity(&direction, row(p), row(high)) == Sign::Positive {
            high = p;
        }
        if compare_proximity(&direction, row(p), row(low)) == Sign::Negative {
            low = p;
        }
    }
    DualComplex::Segment { ends: [low, high] }
}

/// The polygon of coplanar dual points, starting from the triangle `triangle` (not collinear).
pub(super) fn polygon(rows: &[Row], order: &[u32], triangle: [u32; 3]) -> DualComplex {
    let row = |i: u32| &rows[i as usize];
    let [mut a, mut b, c] = triangle;
    let (axis, infinity) = (0..3)
        .map(|k| (k, axis_at_infinity(k)))
        .find(|(_, infinity)| orient4(row(a), row(b), row(c), infinity) != Sign::Zero)
        .expect("bug: a triangle of dual points parallel to every axis");
    if orient4(row(a), row(b), row(c), &infinity) == Sign::Positive {
        std::mem::swap(&mut a, &mut b);
    }
    let mut ring = Ring::new(rows, [a, b, c], infinity);
    for &e in order {
        if e != a && e != b && e != c {
            ring.clip(e);
        }
    }
    DualComplex::Polygon {
        corners: ring.corners(),
        axis,
    }
}

/// The dual polygon as a doubly linked ring of corners (plane ids), counter-clockwise seen
/// from `+e_axis`: for consecutive corners `a, b, c`, `orient4(h_a, h_b, h_c, E)` is `Negative`.
/// Edge `x` means the dual edge from `x` to `next[x]` (the polygon vertex on lines `x`, `next[x]`).
struct Ring<'a> {
    rows: &'a [Row],
    infinity: Row,
    next: Vec<u32>,
    prev: Vec<u32>,
    /// A point strictly inside the first triangle (so inside the polygon, always), and the
    /// sign `reference.orient(h_p, E, h_q)` takes when `q` is counter-clockwise after `p` seen
    /// from it (less than half a turn).
    reference: InteriorReference,
    ccw: Sign,
    /// A corner of the ring, where the next search starts.
    hint: u32,
}

impl<'a> Ring<'a> {
    fn new(rows: &'a [Row], [a, b, c]: [u32; 3], infinity: Row) -> Ring<'a> {
        let row = |i: u32| rows[i as usize];
        let mut next = vec![u32::MAX; rows.len()];
        let mut prev = vec![u32::MAX; rows.len()];
        for (p, q) in [(a, b), (b, c), (c, a)] {
            next[p as usize] = q;
            prev[q as usize] = p;
        }
        // Weights 1/4, 1/4, 1/2: strictly inside the triangle.
        let reference = InteriorReference::new([row(a), row(b), row(c), row(c)]);
        let ccw = reference.orient(&row(a), &infinity, &row(b));
        assert_ne!(
            ccw,
            Sign::Zero,
            "bug: the reference point is on a corner ray"
        );
        Ring {
            rows,
            infinity,
            next,
            prev,
            reference,
            ccw,
            hint: a,
        }
    }

    fn row(&self, i: u32) -> &Row {
        &self.rows[i as usize]
    }

    /// `Negative` iff line `e` cuts off the polygon vertex on lines `x, y` (dual point `e`
    /// strictly beyond the dual edge `x -> y`); `Zero` iff `e` is on that edge's line.
    fn conflict(&self, x: u32, y: u32, e: u32) -> Sign {
        orient4(self.row(x), self.row(y), &self.infinity, self.row(e))
    }

    /// The side of `e` with respect to the ray from the reference point through corner `p`:
    /// `ccw` when `e` is strictly counter-clockwise after it (less than half a turn).
    fn turn(&self, p: u32, e: u32) -> Sign {
        self.reference
            .orient(self.row(p), &self.infinity, self.row(e))
    }

    /// The edge `x -> next[x]` whose angular sector, seen from the reference point, holds `e`:
    /// a walk along the ring in the direction of the shorter turn.
    fn locate(&self, e: u32) -> u32 {
        let mut x = self.hint;
        let cw = self.ccw.reversed();
        if self.turn(self.next[x as usize], e) == self.ccw {
            // Counter-clockwise: the angle to e shrinks at every step.
            x = self.next[x as usize];
            while self.turn(self.next[x as usize], e) == self.ccw {
                x = self.next[x as usize];
            }
        } else {
            while self.turn(x, e) == cw {
                x = self.prev[x as usize];
            }
        }
        x
    }

    /// Clip by line `e`: insert dual point `e` as a corner if it lies outside the polygon.
    fn clip(&mut self, e: u32) {
        let x = self.locate(e);
        if self.conflict(x, self.next[x as usize], e) != Sign::Negative {
            // Inside the sector and not beyond its edge: inside the polygon or on its boundary
            // without being a corner; the cell of e is empty.
            return;
        }
        // The cut-off vertices form one run of edges s -> ... -> t.
        let (mut s, mut t) = (x, self.next[x as usize]);
        while self.conflict(self.prev[s as usize], s, e) == Sign::Negative {
            s = self.prev[s as usize];
        }
        while self.conflict(t, self.next[t as usize], e) == Sign::Negative {
            t = self.next[t as usize];
        }
        // A vertex on line e (Zero) stays, but the corner between it and e lies on the segment
        // between them: that line's edge has length zero and is dropped.
        if self.conflict(self.prev[s as usize], s, e) == Sign::Zero {
            s = self.prev[s as usize];
        }
        if self.conflict(t, self.next[t as usize], e) == Sign::Zero {
            t = self.next[t as usize];
        }
        self.next[s as usize] = e;
        self.prev[e as usize] = s;
        self.next[e as usize] = t;
        self.prev[t as usize] = e;
        self.hint = e;
    }

    /// The corners, counter-clockwise, starting anywhere.
    fn corners(&self) -> Vec<u32> {
        let mut corners = vec![self.hint];
        let mut p = self.next[self.hint as usize];
        while p != self.hint {
            corners.push(p);
            p = self.next[p as usize];
        }
        corners
    }
}
