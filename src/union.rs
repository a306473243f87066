//! The boundary and the area of the union of the caps (Problem 2), through the diagram.
//!
//! In cell `i` the union is exactly the part of cap `i` in the cell (the owner has the largest
//! proximity, and `u` is in the union iff that proximity is at least 1), so the union is the
//! disjoint union of the pieces `cap_i ∩ cell_i`, and its boundary is made of the arcs of each
//! circle inside its own cell (`papers/queries.md`, section 3).
//!
//! Circle `i` meets the edge of cell `i` with neighbour `j` only at the crossings of circles
//! `i` and `j` (on the bisector `L_i = L_j`, and on circle `i` `L_i = 1`). A crossing lies in
//! the edge iff it is strictly inside neither cap of the generators at the edge's two end
//! vertices (`crossing_side`). Walking the cell boundary counter-clockwise, the boundary
//! enters cap `i` at a `Branch::Minus` crossing and leaves it at a `Branch::Plus` crossing
//! (within one edge the `Minus` one comes first); the circle arcs inside the cell run
//! counter-clockwise from each `Plus` crossing to the next `Minus` crossing. Tangent circles
//! (one touching point) change nothing and are skipped; two crossings at one vertex of the
//! same kind are one event, of opposite kinds the boundary only touches the circle there.
//! With no crossing at all, the circle lies inside the cell (a full circle), or the cell lies
//! inside the cap, or they are apart: decided by `vertex_in_cap` on the vertices and the
//! side of the cap's centre. All of these decisions are exact; the crossing points and the
//! areas are computed in f64.
//!
//! Accuracy for small caps: every quantity is formed so that it keeps its relative precision
//! when the caps are tiny. The cap's `1 - cos r = (|c|^2 - t^2) / (|c| (|c| + t))` uses an
//! error-free evaluation of `|c|^2 - t^2`; crossing points are built in a frame at the cap's
//! centre from the angle at the centre (spherical law of cosines written in versines); the
//! area of a piece is a fan from the cap's centre `o`: every geodesic part `p -> q` adds the
//! signed triangle `(o, p, q)` (from the differences `p - o`, `q - o`), every arc of angle
//! `phi` adds the sector `phi (1 - cos r)`. Nothing subtracts O(1) quantities, so the
//! relative error is about `u / r` (the rounding of the points, `u = 2^-53`), not `u / r^2`.

use crate::diagram::{bisector_direction, bisector_normal, difference_of_products, Diagram};
use crate::predicates::{
    cap_nonempty, circles_meet, compare_proximity, crossing_order, crossing_sides, crossing_turn,
    dual_point, plane_normal_of_points, vertex_in_cap, Branch, DualPoint, Row, Sign, BRANCHES, U,
};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

type V3 = Vector3<f64>;

/// One arc of the union boundary, counter-clockwise around its own cap (the union on its left).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(untagged))]
#[non_exhaustive]
pub enum Arc {
    /// The part of circle `circle` from `from` to `to`, counter-clockwise around its centre.
    Part {
        /// The cap whose circle this is.
        circle: u32,
        /// Where the arc starts (a crossing with another circle; unit vector, rounded).
        from: [f64; 3],
        /// Where the arc ends (unit vector, rounded).
        to: [f64; 3],
    },
    /// The whole circle `circle` (its cap meets no other cap's cell).
    Full {
        /// The cap whose circle this is.
        circle: u32,
    },
}

impl Arc {
    /// The circle this arc is part of.
    pub fn circle(&self) -> u32 {
        match *self {
            Arc::Part { circle, .. } | Arc::Full { circle } => circle,
        }
    }
}

/// The boundary of the union of the caps and its area.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct UnionBoundary {
    /// Area of the union in steradians.
    pub area: f64,
    /// Closed loops of arcs; each arc ends where the next one (cyclically) starts.
    pub loops: Vec<Vec<Arc>>,
}

/// The identity of a crossing point: the pair `(low, high)` of circles and whether it is the
/// `Plus` crossing of `(low, high)`. The `Plus` crossing of `(i, j)` is the `Minus` one of
/// `(j, i)`, so both cells name it alike.
type CrossingKey = (u32, u32, bool);

fn crossing_key(i: u32, j: u32, branch: Branch) -> CrossingKey {
    if i < j {
        (i, j, branch == Branch::Plus)
    } else {
        (j, i, branch == Branch::Minus)
    }
}

/// The identities of one crossing event: one key, or several where crossings of one kind
/// meet at a vertex (only then is anything allocated).
#[derive(Clone, Debug)]
struct Keys {
    first: CrossingKey,
    more: Vec<CrossingKey>,
}

impl Keys {
    fn one(key: CrossingKey) -> Keys {
        Keys {
            first: key,
            more: Vec::new(),
        }
    }

    fn iter(&self) -> impl Iterator<Item = &CrossingKey> {
        std::iter::once(&self.first).chain(&self.more)
    }

    fn extend(&mut self, other: Keys) {
        self.more.push(other.first);
        self.more.extend(other.more);
    }
}

/// A crossing of circle `i` with the boundary of cell `i`.
#[derive(Clone, Debug)]
struct Event {
    /// `Minus`: the cell boundary enters the cap here; `Plus`: it leaves it.
    branch: Branch,
    /// The neighbour whose circle makes this crossing (the first one at a merged vertex).
    other: u32,
    /// The cell edge (index into the cell's neighbours) it is on.
    edge: usize,
    /// At the edge's start vertex (`0`), inside it (`1`, `2`) or at its end vertex (`3`).
    position: u8,
    point: V3,
    /// A bound on the error of the point's angle around the cell's centre
    /// ([`crossing_point`]).
    error: f64,
    keys: Keys,
}

/// An arc of one cell's circle with the identities of its start and end points (`None` for a
/// full circle).
struct CellArc {
    arc: Arc,
    ends: Option<[Keys; 2]>,
}

impl CellArc {
    fn starts_at(&self, key: &CrossingKey) -> bool {
        self.ends
            .as_ref()
            .is_some_and(|[start, _]| start.iter().any(|k| k == key))
    }
}

/// Buffers that one task reuses from cell to cell.
#[derive(Default)]
struct Scratch {
    neighbors: Vec<u32>,
    corners: Vec<V3>,
    dual_points: Vec<DualPoint>,
    events: Vec<Event>,
    resolved: Vec<Event>,
}

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

fn centre(row: &Row) -> V3 {
    V3::new(row[0], row[1], row[2])
}

/// `a x b` with every entry to within about 1.5 ulp, also for nearly parallel vectors.
fn accurate_cross(a: &V3, b: &V3) -> V3 {
    V3::new(
        difference_of_products(a[1], b[2], a[2], b[1]),
        difference_of_products(a[2], b[0], a[0], b[2]),
        difference_of_products(a[0], b[1], a[1], b[0]),
    )
}

/// `|c|^2 - t^2` for a row, with error-free products and a compensated sum: its relative
/// error stays near `u` when the cap is tiny (`|c| ~ t ~ 1`, the difference `~ r^2`).
fn emptiness(row: &Row) -> f64 {
    let mut terms = [0.0; 8];
    for k in 0..4 {
        let x = row[k];
        let p = x * x;
        let e = x.mul_add(x, -p);
        let sign = if k == 3 { -1.0 } else { 1.0 };
        terms[2 * k] = sign * p;
        terms[2 * k + 1] = sign * e;
    }
    // Neumaier's compensated summation: error about u |sum| + u^2 sum |terms|.
    let (mut sum, mut compensation) = (0.0f64, 0.0f64);
    for x in terms {
        let t = sum + x;
        compensation += if sum.abs() >= x.abs() {
            (sum - t) + x
        } else {
            (x - t) + sum
        };
        sum = t;
    }
    sum + compensation
}

/// The circle of a cap row `(c, t)` with its trigonometry in well-conditioned form.
#[derive(Clone, Copy, Debug)]
struct Circle {
    /// `c / |c|`, the cap's centre.
    axis: V3,
    cos_r: f64,
    sin_r: f64,
    /// `1 - cos r`, accurate also for tiny radii.
    versine: f64,
    /// A bound on the relative error of the computed `|c|^2 - t^2` (infinite when it is
    /// too small for one), `papers/queries.md`, section 3.1.
    gap_error: f64,
}

impl Circle {
    fn of(row: &Row) -> Circle {
        let c = centre(row);
        let norm = c.norm();
        // Rounding guards of a construction: the cap is non-empty (decided exactly).
        let gap = emptiness(row).max(0.0);
        Circle {
            axis: c / norm,
            cos_r: (row[3] / norm).min(1.0),
            sin_r: gap.sqrt() / norm,
            versine: gap / (norm * (norm + row[3])),
            gap_error: if gap > 2.0 * GAP_SUM_ROUNDING * U * U {
                U + GAP_SUM_ROUNDING * U * U / (gap - GAP_SUM_ROUNDING * U * U)
            } else {
                f64::INFINITY
            },
        }
    }

    /// A bound on how far [`Circle::angle`] can move an end point, beyond the error of its
    /// angle in [`crossing_point`]: the rounding of the point and of its offset from the
    /// centre, as an angle around the centre, and half the rounding of the angle itself
    /// (`papers/queries.md`, section 3.1).
    fn point_slack(&self) -> f64 {
        let point = FRAC_PI_2 * (POINT_ROUNDING * U / self.sin_r + self.gap_error + 10.0 * U);
        (point + 0.5 * ANGLE_ROUNDING * U) * BOUND_MARGIN
    }

    /// The cap's area `2 pi (1 - cos r)`.
    fn area(&self) -> f64 {
        TAU * self.versine
    }

    /// The angle, counter-clockwise around the axis, from `from` to `to` (points of the
    /// circle), in `[0, 2 pi)`; from the offsets to the centre, which do not cancel.
    fn angle(&self, from: &V3, to: &V3) -> f64 {
        let p = self.radial(from);
        let q = self.radial(to);
        let angle = self.axis.dot(&p.cross(&q)).atan2(p.dot(&q));
        if angle < 0.0 {
            angle + TAU
        } else {
            angle
        }
    }

    /// The component of `x` perpendicular to the axis, from `x - axis` (no cancellation).
    fn radial(&self, x: &V3) -> V3 {
        let offset = x - self.axis;
        offset - self.axis * self.axis.dot(&offset)
    }
}

/// The crossing point of circles `a` and `b` on `branch` (see [`Branch`]), in f64, with a
/// bound on how far its angle around `a`'s centre can be from the exact crossing's (in rad,
/// not counting the rounding of the point itself, [`Circle::point_slack`]).
///
/// In the frame at `a`'s centre `o` with `e2 = normalize(c_a x c_b)` and `e1 = e2 x o` (the
/// direction towards `b`), the crossing is `o cos r_a + sin r_a (cos psi e1 +- sin psi e2)`
/// (`+` for `Plus`, the side of `c_a x c_b`). Two ways to find `psi`, whichever is better
/// conditioned (a rounded construction; which crossing it is was decided exactly):
/// - from the triangle of the centres and the crossing, `cos r_b = cos r_a cos d + sin r_a
///   sin d cos psi` (`d` the angle between the centres), with the numerator formed from
///   versines, `vers r_a + vers d - vers r_b - vers r_a vers d`, so nothing cancels for small
///   caps; its error grows like `u sin r_a / sin d`;
/// - from the bisector plane `x . m = 0`, `m = c_a t_b - c_b t_a` (taken from the rows to
///   about an ulp, see [`bisector_normal`]): its part along `o` is `m . o = |c_a| |c_b|
///   (cos r_b - cos r_a cos d)`, the numerator above without cancellation, and with
///   `|c_a x c_b| = |c_a| |c_b| sin d`, `cos psi = (m . o) / (sin r_a |c_a x c_b|)`, with an
///   error like `u / sin r_a`. This one is used when the centres are much closer than the
///   radius, `sin d < sin^2 r_a`, where the first loses everything (nearly coincident
///   circles). The part of `m` across `o`, `t_a |c_a x c_b| / |c_a|`, is never formed as
///   `m - (m . o) o`: that difference cancels when `t_a` is tiny (radii next to 90 degrees),
///   where the bisector nearly coincides with circle `a`'s plane.
///
/// The bound is the one proven in `papers/queries.md` (section 3.1): an error `eta` of the
/// computed `cos psi`, bounded from the magnitudes of the terms it was formed from, moves
/// `psi` by at most `min(eta / sqrt(1 - (|cos psi| + eta)^2), (pi / 2) sqrt(2 eta))`; the
/// second form covers nearly tangent circles, where `sin psi` is the square root of a
/// difference near 0.
fn crossing_point(ca: &Circle, a: &Row, b: &Row, branch: Branch) -> (V3, f64) {
    let (va, vb) = (centre(a), centre(b));
    // `c_a x c_b` and `m` are formed from row `a` scaled by 2^600 (exactly), so that neither
    // underflows for centres less than 1e-292 rad apart; `n` is that multiple of `c_a x c_b`.
    let a_up = a.map(|x| x * UP);
    let n = accurate_cross(&centre(&a_up), &vb);
    // Its norm after scaling by its largest entry (its squares would overflow).
    let largest = n.amax();
    let n_norm = largest * (n / largest).norm();
    let scale = va.norm() * vb.norm();
    let sin_d = n_norm / UP / scale;
    let (cos_psi, eta) = if sin_d < ca.sin_r * ca.sin_r {
        let m = v3(bisector_normal(&a_up, b));
        let along = m.dot(&ca.axis);
        let magnitude = m.abs().dot(&ca.axis.abs());
        let denominator = ca.sin_r * n_norm;
        let eta = (BISECTOR_TERMS * U * magnitude
            + (0.5 * ca.gap_error + BISECTOR_QUOTIENT * U) * along.abs())
            / denominator;
        (along / denominator, eta)
    } else {
        let cos_d = va.dot(&vb) / scale;
        let vers_d = if cos_d > 0.0 {
            sin_d * sin_d / (1.0 + cos_d)
        } else {
            1.0 - cos_d
        };
        let cb = Circle::of(b);
        let numerator = ca.versine + vers_d - cb.versine - ca.versine * vers_d;
        let terms = ca.versine + vers_d + cb.versine + ca.versine * vers_d;
        let denominator = ca.sin_r * sin_d;
        let eta = ((ca.gap_error.max(cb.gap_error) + TRIANGLE_TERMS * U) * terms
            + (0.5 * ca.gap_error + TRIANGLE_QUOTIENT * U) * numerator.abs())
            / denominator;
        (numerator / denominator, eta)
    };
    // A rounded construction: that the crossing exists was decided exactly, and for nearly
    // tangent circles the computed cosine may be ulps beyond 1; no decision depends on it
    // (the exact cosine is in [-1, 1], so clamping never moves the value away from it).
    let cos_psi = cos_psi.clamp(-1.0, 1.0);
    let sin_psi = ((1.0 - cos_psi) * (1.0 + cos_psi)).sqrt();
    let e2 = n / n_norm;
    let e1 = e2.cross(&ca.axis);
    let sign = if branch == Branch::Plus { 1.0 } else { -1.0 };
    let x = ca.axis * ca.cos_r + (e1 * cos_psi + e2 * (sign * sin_psi)) * ca.sin_r;
    (x.normalize(), psi_error(cos_psi, eta))
}

/// A bound on `|arccos c - arccos c_exact|` when `|c - c_exact| <= eta` (both in `[-1, 1]`),
/// with a margin for the rounding of this evaluation (`papers/queries.md`, section 3.1).
fn psi_error(c: f64, eta: f64) -> f64 {
    // Not a number (a zero denominator) or no information: any angle.
    if eta.is_nan() || eta >= 2.0 {
        return PI;
    }
    let root = FRAC_PI_2 * (2.0 * eta).sqrt();
    let reach = c.abs() + eta;
    let slope = if reach < 1.0 {
        eta / ((1.0 - reach) * (1.0 + reach)).sqrt()
    } else {
        f64::INFINITY
    };
    root.min(slope) * BOUND_MARGIN + SINE_ROUNDING * U
}

/// The error of the compensated sum of [`emptiness`], in units of `u^2`: at most
/// `u |sum| + gamma_7^2 sum |terms|`, and the terms add up to at most `2.1` for a row with
/// `|c| <= 1 + 2^-40` (`papers/queries.md`, section 3.1).
const GAP_SUM_ROUNDING: f64 = 110.0;

/// Multiples of `u` in the bounds of [`crossing_point`], from the operation counts of
/// `papers/queries.md`, section 3.1: the relative error of every term of the triangle
/// formula's numerator beyond that of the caps' `|c|^2 - t^2`, ...
const TRIANGLE_TERMS: f64 = 60.0;
/// ... of its denominator `sin r_a sin d` and the quotient, ...
const TRIANGLE_QUOTIENT: f64 = 22.0;
/// ... of `m . o` against `sum |m_k| |o_k|` in the bisector formula, ...
const BISECTOR_TERMS: f64 = 10.0;
/// ... of its denominator `sin r_a |n|` and the quotient, ...
const BISECTOR_QUOTIENT: f64 = 14.0;
/// ... of the computed `sin psi` against `sin` of the computed `psi`, ...
const SINE_ROUNDING: f64 = 2.0;
/// ... the rounding of a point built from its angle, as a distance on the sphere, and of its
/// offset from the centre in [`Circle::angle`] (together), ...
const POINT_ROUNDING: f64 = 106.0;
/// ... and of the angle between two offsets (products, `atan2`, the wrap by `2 pi`).
const ANGLE_ROUNDING: f64 = 60.0;
/// A relative margin on each bound for the rounding of its own evaluation.
const BOUND_MARGIN: f64 = 1.01;

/// The power of two (2^600) by which [`crossing_point`] scales a row before its products.
const UP: f64 = f64::from_bits((1023 + 600) << 52);

/// Signed area of the spherical triangle `o, p, q` (positive when counter-clockwise seen
/// from outside), from the offsets `p - o`, `q - o` so that tiny triangles keep their
/// relative precision: `tan(E / 2) = det[o, p, q] / (1 + o.p + p.q + q.o)`.
fn fan_triangle(o: &V3, p: &V3, q: &V3) -> f64 {
    let (dp, dq) = (p - o, q - o);
    let det = o.dot(&dp.cross(&dq));
    let denominator = 1.0 + o.dot(p) + p.dot(q) + q.dot(o);
    2.0 * det.atan2(denominator)
}
/// Signed area of the fan from `o` over the part from `p` to `q` of the great circle with
/// unit normal `n` (the motion runs counter-clockwise around `n`: `n` is on its left).
///
/// The single triangle of [`fan_triangle`] needs the short geodesic, which is ill-defined for
/// nearly opposite `p, q` (numerator and denominator both vanish, so their rounding decides
/// the angle). The part is then split at its midpoint `normalize((q - p) x n)` (for `p, q` on
/// the circle at angle `phi` along it, `q - p = 2 sin(phi / 2) (n x mid)`), which is well
/// conditioned exactly there, and each half is at most a quarter turn or so.
fn fan_along(o: &V3, p: &V3, q: &V3, n: Option<V3>) -> f64 {
    // Without a normal (an edge between rows whose normal rounds to zero, which are then
    // nearly equal and the edge short) the single triangle is well conditioned.
    match n {
        Some(n) if p.dot(q) < 0.0 => {
            let mid = (q - p).cross(&n).normalize();
            fan_triangle(o, p, &mid) + fan_triangle(o, &mid, q)
        }
        _ => fan_triangle(o, p, q),
    }
}

/// The crossings of circle `i` with the boundary of its non-empty cell, in boundary order,
/// with coincidences at vertices resolved (see the module documentation), into `out`
/// (`list` is a buffer).
///
/// `has_vertices` tells a cell with vertices from a hemisphere; `lune_corners` are the two
/// corners of a lune (two edges) and are read only there.
fn events(
    diagram: &Diagram,
    (i, circle): (u32, &Circle),
    (neighbors, has_vertices, lune_corners): (&[u32], bool, &[V3]),
    list: &mut Vec<Event>,
    out: &mut Vec<Event>,
) {
    let row = diagram.plane(i);
    let m = neighbors.len();
    list.clear();
    for (k, &j) in neighbors.iter().enumerate() {
        let other = diagram.plane(j);
        if circles_meet(row, other) != Sign::Positive {
            continue;
        }
        let sides = has_vertices.then(|| {
            let before = diagram.plane(neighbors[(k + m - 1) % m]);
            let after = diagram.plane(neighbors[(k + 1) % m]);
            crossing_sides(row, other, [before, after])
        });
        for (y, branch) in BRANCHES.into_iter().enumerate() {
            let mut position = if branch == Branch::Minus { 1 } else { 2 };
            // Built only for the crossings on the cell's boundary.
            let mut point = None;
            if let Some(sides) = sides {
                // (In a lune, the edges before and after are the same one.)
                let (side_before, side_after) = (sides[0][y], sides[1][y]);
                if side_before == Sign::Positive || side_after == Sign::Positive {
                    continue;
                }
                if m == 2 && side_before == Sign::Zero {
                    // A lune: the crossing is one of its two antipodal vertices.
                    let (start, end) = (lune_corners[k], lune_corners[(k + 1) % m]);
                    let (x, _) = *point.insert(crossing_point(circle, row, other, branch));
                    position = if x.dot(&start) > x.dot(&end) { 0 } else { 3 };
                } else if side_before == Sign::Zero {
                    position = 0;
                } else if side_after == Sign::Zero {
                    position = 3;
                }
            }
            let (point, error) =
                point.unwrap_or_else(|| crossing_point(circle, row, other, branch));
            let mut event = Event {
                branch,
                other: j,
                edge: k,
                position,
                point,
                error,
                keys: Keys::one(crossing_key(i, j, branch)),
            };
            // An entry at an edge's end is the entry at the next edge's start, an exit at an
            // edge's start the exit at the previous edge's end: the geodesic parts then never
            // have length zero.
            if branch == Branch::Minus && position == 3 {
                event.edge = (k + 1) % m;
                event.position = 0;
            } else if branch == Branch::Plus && position == 0 {
                event.edge = (k + m - 1) % m;
                event.position = 3;
            }
            list.push(event);
        }
    }
    list.sort_by_key(|e| (e.edge, e.position));
    resolve_vertices(list, out, m)
}

/// Merge the two events of one kind at one vertex; drop an exit followed at the same vertex
/// by an entry (the boundary touches the circle there without crossing it). Moves the events
/// of `list` into `out`.
fn resolve_vertices(list: &mut Vec<Event>, out: &mut Vec<Event>, m: usize) {
    let same_vertex = |a: &Event, b: &Event| {
        (a.edge == b.edge && a.position == b.position && (a.position == 0 || a.position == 3))
            || (a.position == 3 && b.position == 0 && b.edge == (a.edge + 1) % m)
    };
    out.clear();
    for event in list.drain(..) {
        match out.last_mut() {
            Some(last) if same_vertex(last, &event) => {
                if last.branch == event.branch {
                    last.keys.extend(event.keys);
                } else {
                    out.pop();
                }
            }
            _ => out.push(event),
        }
    }
    if out.len() >= 2 && same_vertex(&out[out.len() - 1], &out[0]) {
        let last = out.pop().expect("bug: checked length");
        if last.branch == out[0].branch {
            out[0].keys.extend(last.keys);
        } else {
            out.remove(0);
        }
    }
}

/// `cap_i ∩ cell_i`: returns its area and appends the arcs of circle `i` bounding it to
/// `arcs`.
fn piece(diagram: &Diagram, i: u32, scratch: &mut Scratch, arcs: &mut Vec<CellArc>) -> f64 {
    let row = *diagram.plane(i);
    let Some(cell) = diagram.cell(i) else {
        return 0.0;
    };
    // A point adds no area and no boundary (its plane touches the sphere in at most one
    // direction); an empty plane (possible only for rows not built from a `Cap`) adds nothing.
    if diagram.planes().is_point(i) || !cap_nonempty(&row) {
        return 0.0;
    }
    let circle = Circle::of(&row);
    let mut full = || {
        arcs.push(CellArc {
            arc: Arc::Full { circle: i },
            ends: None,
        });
        circle.area()
    };
    let Scratch {
        neighbors,
        corners,
        dual_points,
        events: list,
        resolved,
    } = scratch;
    let start = canonical_cycle(diagram, i, neighbors);
    if neighbors.is_empty() {
        return full();
    }
    // The corners cost a plane normal each: computed only for cells the circle crosses (and
    // for lunes, whose events read them).
    let has_vertices = !cell.vertices.is_empty();
    let lune = has_vertices && neighbors.len() == 2;
    corners.clear();
    let mut corners_of = |corners: &mut Vec<V3>| {
        let cycle = (&neighbors[..], start, &mut *dual_points);
        canonical_corners(diagram, i, cell.vertices, cycle, corners)
    };
    if lune {
        corners_of(corners);
    }
    let cycle = (&neighbors[..], has_vertices, &corners[..]);
    events(diagram, (i, &circle), cycle, list, resolved);
    if resolved.is_empty() {
        let centre_row = [row[0], row[1], row[2]];
        let centre_in_cell = || {
            neighbors
                .iter()
                .all(|&j| compare_proximity(&centre_row, &row, diagram.plane(j)) != Sign::Negative)
        };
        let m = neighbors.len();
        let mut vertex_side = Sign::Zero;
        for k in 0..cell.vertices.len() {
            let before = diagram.plane(neighbors[(k + m - 1) % m]);
            let side = vertex_in_cap(&row, before, diagram.plane(neighbors[k]));
            if side != Sign::Zero {
                vertex_side = side;
                break;
            }
        }
        return if has_vertices && vertex_side != Sign::Negative {
            // The whole cell: the diagram's cell area (a fan from the cap's centre is not
            // safe here: for a cap of nearly 90 degrees the centre can lie on the cell's edge).
            cell.area
        } else if centre_in_cell() {
            full()
        } else {
            0.0
        };
    }
    if !lune {
        corners_of(corners);
    }
    boundary_piece(
        diagram,
        (i, &row, &circle),
        (neighbors, corners),
        resolved,
        arcs,
    )
}

/// The neighbours of non-empty cell `i`, into `neighbors`, with the rotation it applied to the
/// diagram's order (returned) and, by [`canonical_corners`], its corners, in a form that
/// depends on the cell alone, not on the method that built the diagram: the cycle starts at
/// the smallest neighbour (a cell meets each neighbour along one edge, so it is unique), and
/// the corner between the edges with `before` and `after` is the normal of the plane through
/// the dual points of `i, before, after` taken in increasing index order
/// ([`plane_normal_of_points`]), turned towards the diagram's vertex. (The diagram's own vertex
/// may come from another triple of a vertex of higher degree, or the same triple in another
/// order, depending on the method.)
fn canonical_cycle(diagram: &Diagram, i: u32, neighbors: &mut Vec<u32>) -> usize {
    neighbors.clear();
    neighbors.extend_from_slice(diagram.neighbors(i));
    let m = neighbors.len();
    // A lune (two edges) keeps the diagram's order: its events at the two antipodal vertices
    // are resolved relative to the first vertex.
    let start = (0..m)
        .min_by_key(|&k| neighbors[k])
        .map_or(0, |k| if m == 2 { 0 } else { k });
    neighbors.rotate_left(start);
    start
}

/// The corners of the cycle [`canonical_cycle`] returned (`neighbors` rotated by `start`), as
/// its documentation describes, appended to `corners`; none for a cell without vertices.
/// `dual_points` is a buffer.
fn canonical_corners(
    diagram: &Diagram,
    i: u32,
    vertices: &[u32],
    (neighbors, start, dual_points): (&[u32], usize, &mut Vec<DualPoint>),
    corners: &mut Vec<V3>,
) {
    let m = neighbors.len();
    if vertices.is_empty() {
        return;
    }
    debug_assert_eq!(
        vertices.len(),
        m,
        "bug: a cell with unequal vertex and neighbour counts"
    );
    // The dual points of the neighbours (by position in the cycle), then of `i`.
    dual_points.clear();
    dual_points.extend(neighbors.iter().map(|&j| dual_point(diagram.plane(j))));
    dual_points.push(dual_point(diagram.plane(i)));
    corners.extend((0..m).map(|k| {
        let vertex = v3(diagram.vertices()[vertices[(k + start) % m] as usize]);
        // (generator, its dual point's slot), in increasing generator order.
        let mut triple = [
            (i, m),
            (neighbors[(k + m - 1) % m], (k + m - 1) % m),
            (neighbors[k], k),
        ];
        triple.sort_unstable();
        let points = triple.map(|(_, slot)| &dual_points[slot]);
        let rows = || triple.map(|(g, _)| *diagram.plane(g));
        match plane_normal_of_points(points, rows) {
            Some(n) if v3(n).dot(&vertex) < 0.0 => -v3(n),
            Some(n) => v3(n),
            // Collinear dual points span no plane; the diagram's vertex is then the only one.
            None => vertex,
        }
    }));
}

/// The piece when circle `i` crosses the cell boundary: walk it, add up the fan from the
/// cap's centre (module documentation). Returns its area and appends its arcs to `arcs`.
fn boundary_piece(
    diagram: &Diagram,
    (i, row, circle): (u32, &Row, &Circle),
    (neighbors, corners): (&[u32], &[V3]),
    list: &mut [Event],
    arcs: &mut Vec<CellArc>,
) -> f64 {
    let m = corners.len();
    let o = circle.axis;
    // The inward unit normal of the great circle of edge `k`.
    // (Scaled before normalising: for nearly equal rows its entries can be subnormal.)
    let edge_normal = |k: usize| {
        let n = bisector_direction(row, diagram.plane(neighbors[k]));
        crate::cap::normalise(n).map(v3)
    };
    if let Some(first_entry) = list.iter().position(|e| e.branch == Branch::Minus) {
        list.rotate_left(first_entry);
    }
    // Entries and exits alternate, so nothing is dropped or repaired here. Walking the closed
    // cell boundary, the part inside the closed cap changes only at points of circle `i` on
    // the boundary; every such point is a crossing with a neighbour's circle decided exactly
    // (`circles_meet`, `crossing_side`), and each event's kind is exactly the direction in
    // which the boundary's edge line passes the circle there. Tangent circles (one touching
    // point) change nothing and give no event; at a vertex, the events of one kind are one
    // transition (merged) and an exit followed by an entry is a touch (both dropped), so what
    // remains are the transitions of the inside/outside state, which alternate around a
    // closed curve and start with an entry after the rotation.
    debug_assert!(
        list.len() % 2 == 0
            && list
                .iter()
                .enumerate()
                .all(|(k, e)| (e.branch == Branch::Minus) == (k % 2 == 0)),
        "bug: entries and exits of cell {i} do not alternate"
    );
    let mut area = 0.0;
    for pair in 0..list.len() / 2 {
        let (entry, exit) = (&list[2 * pair], &list[2 * pair + 1]);
        let next = &list[(2 * pair + 2) % list.len()];
        // Along the cell boundary from the entry to the exit.
        if corners.is_empty() || entry.edge == exit.edge && entry.position <= exit.position {
            area += fan_along(&o, &entry.point, &exit.point, edge_normal(entry.edge));
        } else {
            let mut edge = entry.edge;
            let mut from = entry.point;
            while edge != exit.edge {
                let to = corners[(edge + 1) % m];
                area += fan_along(&o, &from, &to, edge_normal(edge));
                from = to;
                edge = (edge + 1) % m;
            }
            area += fan_along(&o, &from, &exit.point, edge_normal(edge));
        }
        // Along the circle from the exit to the next entry: a sector of the cap.
        area += arc_angle(circle, row, diagram, exit, next) * circle.versine;
        arcs.push(CellArc {
            arc: Arc::Part {
                circle: i,
                from: exit.point.into(),
                to: next.point.into(),
            },
            ends: Some([exit.keys.clone(), next.keys.clone()]),
        });
    }
    // Not clamped: the fan's rounding can leave the area a few ulps outside [0, cap area],
    // and a larger excursion would be a bug to see, not to hide.
    area
}

/// The angle, counter-clockwise around the centre, of the arc of circle `row` inside its
/// cell from the exit `exit` to the following entry `entry`, in `[0, 2 pi]`.
///
/// The computed points place the angle correctly except when it is within their error of 0
/// or of 2 pi (the points nearly coincide). That error is bounded per arc, from the bounds of
/// the two crossings and of the circle's rounding (`papers/queries.md`, section 3.1); within
/// it of either end, an exact decision says which of the two it is, and the computed angle is
/// kept when it is on that side (it is then the better value), else replaced by 0 or 2 pi:
/// - both crossings with one neighbour `j` (exit `Plus`, entry `Minus`): the arc is the part
///   of the circle on the cap's side of the bisector with `j`, the longer one iff the cap's
///   centre is strictly nearer to the cap than to `j` ([`compare_proximity`]);
/// - with different neighbours `j` (exit) and `k` (entry): the arc is nearly a full turn iff
///   the part of the circle inside cap `k` is shorter than half of it ([`compare_proximity`])
///   and the exit lies on the side of `c_i x c_k` of the great circle through the two centres
///   ([`crossing_turn`]); the proof is in `papers/queries.md`, section 3.2. (The exit is never
///   strictly inside cap `k`: it is in cell `i` on circle `i`.)
fn arc_angle(circle: &Circle, row: &Row, diagram: &Diagram, exit: &Event, entry: &Event) -> f64 {
    let angle = circle.angle(&exit.point, &entry.point);
    let c = [row[0], row[1], row[2]];
    if exit.other == entry.other {
        let long = compare_proximity(&c, row, diagram.plane(exit.other));
        return match long {
            Sign::Positive if angle < PI => {
                if angle < PI / 2.0 {
                    TAU
                } else {
                    PI
                }
            }
            Sign::Negative if angle > PI => {
                if angle > 1.5 * PI {
                    0.0
                } else {
                    PI
                }
            }
            Sign::Zero => PI,
            _ => angle,
        };
    }
    let slack = exit.error + entry.error + 2.0 * circle.point_slack();
    if angle > slack && angle < TAU - slack {
        return angle;
    }
    let (j, k) = (diagram.plane(exit.other), diagram.plane(entry.other));
    // `nearly_full` needs the true arc within pi / 2 of 0 or 2 pi, which holds when the slack
    // is below pi / 4 (section 3.2). Larger slacks come only from circles near the resolution
    // limit; there the exact order of the two crossings says on which side of pi the arc is.
    let full = if slack < FRAC_PI_4 {
        nearly_full(row, j, k)
    } else {
        match crossing_order(row, j, k) {
            Sign::Positive => false,
            Sign::Negative => true,
            // Antipodal crossings (equal ones would be a vertex of the cell, section 3.2).
            Sign::Zero => return PI,
        }
    };
    match full {
        true if angle < PI => TAU,
        false if angle > PI => 0.0,
        _ => angle,
    }
}

/// Whether the arc of circle `i` from the `Plus` crossing with `j` (an exit not strictly
/// inside cap `k`) to the `Minus` crossing with `k`, known to be within `pi / 2` of nothing or
/// of a full turn, is the nearly full one, exactly (`papers/queries.md`, section 3.2).
fn nearly_full(i: &Row, j: &Row, k: &Row) -> bool {
    compare_proximity(&[i[0], i[1], i[2]], i, k) == Sign::Positive
        && crossing_turn(i, j, Branch::Plus, k) == Sign::Positive
}

/// Every cell's piece: the area by generator, and the arcs with their order by circle.
struct Pieces {
    /// `area[i]`: the area of `cap_i ∩ cell_i` (0 for empty cells and duplicates).
    area: Vec<f64>,
    /// All arcs, in the order the cells were visited.
    arcs: Vec<CellArc>,
    /// Indices into `arcs`: those of circle `i` at `by_circle[first[i]..first[i + 1]]`, in the
    /// order the cell produced them.
    by_circle: Vec<u32>,
    first: Vec<u32>,
}

impl Pieces {
    /// The pieces of all cells, computed in the diagram's storage order (neighbouring cells
    /// one after the other, so that their rows are read from cache) and in parallel; the
    /// results depend neither on that order nor on the number of threads.
    fn of(diagram: &Diagram) -> Pieces {
        let n = diagram.len();
        let order = diagram.storage_order();
        let parts = crate::parallel::per_chunk(n, CELLS_PER_TASK, |range| {
            let mut scratch = Scratch::default();
            let mut arcs = Vec::new();
            let areas: Vec<f64> = range
                .map(|k| {
                    if let Some(&ahead) = order.get(k + PREFETCH_AHEAD) {
                        diagram.prefetch_cell(ahead);
                    }
                    piece(diagram, order[k], &mut scratch, &mut arcs)
                })
                .collect();
            (areas, arcs)
        });
        let mut area = vec![0.0; n];
        let mut first = vec![0u32; n + 1];
        let mut generators = order.iter();
        for (areas, arcs) in &parts {
            for (&a, &i) in areas.iter().zip(generators.by_ref()) {
                area[i as usize] = a;
            }
            for arc in arcs {
                first[arc.arc.circle() as usize + 1] += 1;
            }
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let mut arcs = Vec::with_capacity(first[n] as usize);
        for (_, part) in parts {
            arcs.extend(part);
        }
        let mut next = first.clone();
        let mut by_circle = vec![0u32; arcs.len()];
        for (a, arc) in arcs.iter().enumerate() {
            let slot = &mut next[arc.arc.circle() as usize];
            by_circle[*slot as usize] = a as u32;
            *slot += 1;
        }
        Pieces {
            area,
            arcs,
            by_circle,
            first,
        }
    }

    /// The arcs of circle `i`, as indices into `arcs`.
    fn of_circle(&self, i: u32) -> &[u32] {
        &self.by_circle[self.first[i as usize] as usize..self.first[i as usize + 1] as usize]
    }

    /// Order the arcs into loops, starting from the arcs in circle order: an arc ending at a
    /// crossing continues with the first unused arc (in circle order) starting there, which is
    /// an arc of the crossing's other circle.
    fn into_loops(self) -> Vec<Vec<Arc>> {
        let mut used = vec![false; self.arcs.len()];
        let mut loops = Vec::new();
        for &first in &self.by_circle {
            if used[first as usize] {
                continue;
            }
            used[first as usize] = true;
            let mut current = first as usize;
            let mut chain = vec![self.arcs[current].arc];
            while let Some([_, end]) = &self.arcs[current].ends {
                // The arc's own circle has no arc starting at its end: that is an entry into
                // its cap, a crossing of the other kind.
                let own = self.arcs[current].arc.circle();
                let continuation = end.iter().find_map(|key| {
                    [key.0, key.1]
                        .into_iter()
                        .filter(|&c| c != own)
                        .flat_map(|c| self.of_circle(c))
                        .map(|&a| a as usize)
                        .find(|&a| !used[a] && self.arcs[a].starts_at(key))
                });
                let Some(next) = continuation else {
                    break;
                };
                used[next] = true;
                chain.push(self.arcs[next].arc);
                current = next;
            }
            loops.push(chain);
        }
        loops
    }
}

/// The area of `cap_i ∩ cell_i` for every generator `i` (0 for empty cells and duplicates):
/// how much each cap contributes to the union, whose area is their sum.
pub fn cap_contributions(diagram: &Diagram) -> Vec<f64> {
    Pieces::of(diagram).area
}

/// Cells per parallel task of [`cap_contributions`] and [`union_boundary`].
const CELLS_PER_TASK: usize = 4096;

/// How many cells ahead [`Pieces::of`] prefetches a cell's first reads.
const PREFETCH_AHEAD: usize = 8;

/// The boundary of the union of the closed caps, as closed loops of circle arcs, and its area.
///
/// ```
/// use spherical_laguerre::{diagram, union_boundary, Arc, Cap, Method, RadiusUnit};
///
/// // Two overlapping caps of 15 degrees on the equator: one loop of two arcs.
/// let caps = [
///     Cap::from_lon_lat(0.0, 0.0, 15.0, RadiusUnit::Degrees)?,
///     Cap::from_lon_lat(20.0, 0.0, 15.0, RadiusUnit::Degrees)?,
/// ];
/// let union = union_boundary(&diagram(&caps, Method::Hull)?);
/// assert_eq!(union.loops.len(), 1);
/// assert_eq!(union.loops[0].len(), 2);
/// assert!(matches!(union.loops[0][0], Arc::Part { .. }));
/// let one_cap = 2.0 * std::f64::consts::PI * (1.0 - 15f64.to_radians().cos());
/// assert!(union.area > one_cap && union.area < 2.0 * one_cap);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn union_boundary(diagram: &Diagram) -> UnionBoundary {
    let pieces = Pieces::of(diagram);
    // Summed in generator order, whatever the order of the cells and the number of threads:
    // the sum of the pieces in row order, rounded as it is (it may exceed 4 pi by ulps).
    let area = pieces.area.iter().fold(0.0, |sum, a| sum + a);
    UnionBoundary {
        area,
        loops: pieces.into_loops(),
    }
}

#[cfg(test)]
mod tests;
