//! The boundary and the area of the union of the caps (Problem 2), through the diagram.
//!
//! In cell `i` the union is exactly the part of cap `i` in the cell (the owner has the largest
//! proximity, and `u` is in the union iff that proximity is at least 1), so the union is the
//! disjoint union of the pieces `cap_i ∩ cell_i`, and its boundary is made of the arcs of each
//! circle inside its own cell (MATH.md section 6).
//!
//! Circle `i` meets the edge of cell `i` with neighbour `j` only at the crossings of circles
//! `i` and `j` (on the bisector `L_i = L_j`, and on circle `i` `L_i = 1`). A crossing lies in
//! the edge iff it is strictly inside neither cap of the generators at the edge's two end
//! vertices ([`crossing_side`]). Walking the cell boundary counter-clockwise, the boundary
//! enters cap `i` at a [`Branch::Minus`] crossing and leaves it at a [`Branch::Plus`] crossing
//! (within one edge the `Minus` one comes first); the circle arcs inside the cell run
//! counter-clockwise from each `Plus` crossing to the next `Minus` crossing. Tangent circles
//! (one touching point) change nothing and are skipped; two crossings at one vertex of the
//! same kind are one event, of opposite kinds the boundary only touches the circle there.
//! With no crossing at all, the circle lies inside the cell (a full circle), or the cell lies
//! inside the cap, or they are apart: decided by [`vertex_in_cap`] on the vertices and the
//! side of the cap's centre. All of these decisions are exact; the crossing points and the
//! areas are computed in f64.
//!
//! Areas come from Gauss-Bonnet on each piece: `area = 2 pi - sum of turning angles - sum of
//! the geodesic curvature integrals`; geodesic edges contribute nothing, an arc of a circle
//! of angular radius `r` spanning the angle `phi` around its centre contributes
//! `phi cos r`.

use crate::diagram::Diagram;
use crate::predicates::{
    cap_nonempty, circles_meet, compare_proximity, crossing_side, vertex_in_cap, Branch, Row, Sign,
};
use nalgebra::Vector3;
use rustc_hash::FxHashMap;
use std::f64::consts::{PI, TAU};

type V3 = Vector3<f64>;

/// One arc of the union boundary, counter-clockwise around its own cap (the union on its left).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Arc {
    /// The part of circle `circle` from `from` to `to`, counter-clockwise around its centre.
    Part {
        circle: u32,
        from: [f64; 3],
        to: [f64; 3],
    },
    /// The whole circle `circle` (its cap meets no other cap's cell).
    Full { circle: u32 },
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

/// A crossing of circle `i` with the boundary of cell `i`.
#[derive(Clone, Debug)]
struct Event {
    /// `Minus`: the cell boundary enters the cap here; `Plus`: it leaves it.
    branch: Branch,
    /// The cell edge (index into the cell's neighbours) it is on.
    edge: usize,
    /// At the edge's start vertex (`0`), inside it (`1`, `2`) or at its end vertex (`3`).
    position: u8,
    point: V3,
    keys: Vec<CrossingKey>,
}

/// An arc of one cell's circle with the identities of its end points.
struct CellArc {
    arc: Arc,
    start: Vec<CrossingKey>,
    end: Vec<CrossingKey>,
}

/// The part of cap `i` inside cell `i`.
struct Piece {
    area: f64,
    arcs: Vec<CellArc>,
}

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

fn centre(row: &Row) -> V3 {
    V3::new(row[0], row[1], row[2])
}

/// The crossing point of circles `a` and `b` on `branch` (see [`Branch`]), in f64.
fn crossing_point(a: &Row, b: &Row, branch: Branch) -> V3 {
    let (ca, cb) = (centre(a), centre(b));
    let (aa, bb, ab) = (ca.dot(&ca), cb.dot(&cb), ca.dot(&cb));
    let n = ca.cross(&cb);
    let d = n.dot(&n);
    let q = d - a[3] * a[3] * bb - b[3] * b[3] * aa + 2.0 * a[3] * b[3] * ab;
    let sign = if branch == Branch::Plus { 1.0 } else { -1.0 };
    let x = ca * (a[3] * bb - b[3] * ab)
        + cb * (b[3] * aa - a[3] * ab)
        + n * (sign * q.max(0.0).sqrt());
    x.normalize()
}

/// The inward unit normal of the bisector of cell `i` against `j` (`P_i* - P_j*`).
fn inward_normal(i: &Row, j: &Row) -> V3 {
    (centre(i) / i[3] - centre(j) / j[3]).normalize()
}

/// Signed turning angle from direction `t1` to `t2` at point `x` (left turns positive).
fn turning(x: &V3, t1: &V3, t2: &V3) -> f64 {
    x.dot(&t1.cross(t2)).atan2(t1.dot(t2))
}

/// A smooth piece of a piece's boundary, for Gauss-Bonnet.
struct Stretch {
    start_tangent: V3,
    end_tangent: V3,
    end: V3,
    /// Integral of the geodesic curvature.
    curvature: f64,
}

/// The crossings of circle `i` with the boundary of its non-empty cell, in boundary order,
/// with coincidences at vertices resolved (see the module documentation).
fn events(diagram: &Diagram, i: u32, neighbors: &[u32], corners: &[V3]) -> Vec<Event> {
    let row = diagram.plane(i);
    let m = neighbors.len();
    let mut list = Vec::new();
    for (k, &j) in neighbors.iter().enumerate() {
        let other = diagram.plane(j);
        if circles_meet(row, other) != Sign::Positive {
            continue;
        }
        for branch in [Branch::Minus, Branch::Plus] {
            let point = crossing_point(row, other, branch);
            let mut position = if branch == Branch::Minus { 1 } else { 2 };
            if !corners.is_empty() {
                let before = diagram.plane(neighbors[(k + m - 1) % m]);
                let after = diagram.plane(neighbors[(k + 1) % m]);
                let side_before = crossing_side(row, other, branch, before);
                let side_after = if m == 2 {
                    side_before
                } else {
                    crossing_side(row, other, branch, after)
                };
                if side_before == Sign::Positive || side_after == Sign::Positive {
                    continue;
                }
                if m == 2 && side_before == Sign::Zero {
                    // A lune: the crossing is one of its two antipodal vertices.
                    let (start, end) = (corners[k], corners[(k + 1) % m]);
                    position = if point.dot(&start) > point.dot(&end) {
                        0
                    } else {
                        3
                    };
                } else if side_before == Sign::Zero {
                    position = 0;
                } else if side_after == Sign::Zero {
                    position = 3;
                }
            }
            let mut event = Event {
                branch,
                edge: k,
                position,
                point,
                keys: vec![crossing_key(i, j, branch)],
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
    resolve_vertices(list, m)
}

/// Merge the two events of one kind at one vertex; drop an exit followed at the same vertex
/// by an entry (the boundary touches the circle there without crossing it).
fn resolve_vertices(list: Vec<Event>, m: usize) -> Vec<Event> {
    let same_vertex = |a: &Event, b: &Event| {
        (a.edge == b.edge && a.position == b.position && (a.position == 0 || a.position == 3))
            || (a.position == 3 && b.position == 0 && b.edge == (a.edge + 1) % m)
    };
    let mut out: Vec<Event> = Vec::with_capacity(list.len());
    for event in list {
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
    out
}

/// `cap_i ∩ cell_i`: its area and the arcs of circle `i` bounding it.
fn piece(diagram: &Diagram, i: u32) -> Piece {
    let none = Piece {
        area: 0.0,
        arcs: Vec::new(),
    };
    let row = *diagram.plane(i);
    let Some(cell) = diagram.cell(i) else {
        return none;
    };
    if !cap_nonempty(&row) {
        return none;
    }
    let c = centre(&row);
    let cos_r = (row[3] / c.norm()).min(1.0);
    let full = Piece {
        area: TAU * (1.0 - cos_r),
        arcs: vec![CellArc {
            arc: Arc::Full { circle: i },
            start: Vec::new(),
            end: Vec::new(),
        }],
    };
    let neighbors = &crate::locate::cell_neighbors(diagram, i)[..];
    if neighbors.is_empty() {
        return full;
    }
    let corners: Vec<V3> = cell
        .vertices
        .iter()
        .map(|&v| v3(diagram.vertices()[v as usize]))
        .collect();
    let list = events(diagram, i, neighbors, &corners);
    if list.is_empty() {
        let centre_row = [row[0], row[1], row[2]];
        let centre_in_cell = || {
            neighbors
                .iter()
                .all(|&j| compare_proximity(&centre_row, &row, diagram.plane(j)) != Sign::Negative)
        };
        let m = neighbors.len();
        let mut vertex_side = Sign::Zero;
        for k in 0..corners.len() {
            let before = diagram.plane(neighbors[(k + m - 1) % m]);
            let side = vertex_in_cap(&row, before, diagram.plane(neighbors[k]));
            if side != Sign::Zero {
                vertex_side = side;
                break;
            }
        }
        return if !corners.is_empty() && vertex_side != Sign::Negative {
            Piece {
                area: cell.area,
                arcs: Vec::new(),
            }
        } else if centre_in_cell() {
            full
        } else {
            none
        };
    }
    boundary_piece(diagram, i, &row, neighbors, &corners, list)
}

/// The piece when circle `i` crosses the cell boundary: walk it, add up Gauss-Bonnet.
fn boundary_piece(
    diagram: &Diagram,
    i: u32,
    row: &Row,
    neighbors: &[u32],
    corners: &[V3],
    mut list: Vec<Event>,
) -> Piece {
    let m = neighbors.len();
    let c = centre(row);
    let axis = c.normalize();
    let cos_r = (row[3] / c.norm()).min(1.0);
    let normals: Vec<V3> = neighbors
        .iter()
        .map(|&j| inward_normal(row, diagram.plane(j)))
        .collect();
    if let Some(first_entry) = list.iter().position(|e| e.branch == Branch::Minus) {
        list.rotate_left(first_entry);
    }
    // Exact decisions make entries and exits alternate; a degenerate touching left unresolved
    // could repeat a kind, and then only the first of a run is kept.
    list.dedup_by(|later, earlier| later.branch == earlier.branch);
    if list.len() % 2 == 1 {
        list.pop();
    }
    let mut stretches: Vec<Stretch> = Vec::new();
    let mut arcs = Vec::new();
    let geodesic = |from: V3, to: V3, normal: &V3| Stretch {
        start_tangent: normal.cross(&from).normalize(),
        end_tangent: normal.cross(&to).normalize(),
        end: to,
        curvature: 0.0,
    };
    for pair in 0..list.len() / 2 {
        let (entry, exit) = (&list[2 * pair], &list[2 * pair + 1]);
        let next = &list[(2 * pair + 2) % list.len()];
        // Along the cell boundary from the entry to the exit.
        if corners.is_empty() || entry.edge == exit.edge && entry.position <= exit.position {
            stretches.push(geodesic(entry.point, exit.point, &normals[entry.edge]));
        } else {
            let mut edge = entry.edge;
            let mut from = entry.point;
            while edge != exit.edge {
                let to = corners[(edge + 1) % m];
                stretches.push(geodesic(from, to, &normals[edge]));
                from = to;
                edge = (edge + 1) % m;
            }
            stretches.push(geodesic(from, exit.point, &normals[edge]));
        }
        // Along the circle from the exit to the next entry.
        let angle = arc_angle(&axis, cos_r, &exit.point, &next.point, &normals);
        stretches.push(Stretch {
            start_tangent: axis.cross(&exit.point).normalize(),
            end_tangent: axis.cross(&next.point).normalize(),
            end: next.point,
            curvature: angle * cos_r,
        });
        arcs.push(CellArc {
            arc: Arc::Part {
                circle: i,
                from: exit.point.into(),
                to: next.point.into(),
            },
            start: exit.keys.clone(),
            end: next.keys.clone(),
        });
    }
    if stretches.is_empty() {
        return Piece { area: 0.0, arcs };
    }
    let mut area = TAU;
    for (s, stretch) in stretches.iter().enumerate() {
        let following = &stretches[(s + 1) % stretches.len()];
        area -= stretch.curvature;
        area -= turning(&stretch.end, &stretch.end_tangent, &following.start_tangent);
    }
    Piece {
        area: area.max(0.0),
        arcs,
    }
}

/// The angle, counter-clockwise around `axis`, from `from` to `to` on a circle, in `[0, 2 pi]`.
/// Near 0 and near 2 pi the rounded points cannot tell the two apart; then the arc is long iff
/// the point of the circle opposite `from` lies in the cell (on the inner side of every edge).
fn arc_angle(axis: &V3, cos_r: f64, from: &V3, to: &V3, normals: &[V3]) -> f64 {
    let p = from - axis * axis.dot(from);
    let q = to - axis * axis.dot(to);
    let mut angle = axis.dot(&p.cross(&q)).atan2(p.dot(&q));
    if angle < 0.0 {
        angle += TAU;
    }
    if angle.min(TAU - angle) < 1e-7 {
        let opposite = axis * (2.0 * cos_r) - from;
        let long = normals.iter().all(|n| n.dot(&opposite) >= 0.0);
        angle = if long {
            TAU - angle.min(TAU - angle)
        } else {
            angle.min(TAU - angle)
        };
    }
    angle.clamp(0.0, TAU)
}

/// The area of `cap_i ∩ cell_i` for every generator `i` (0 for empty cells and duplicates):
/// how much each cap contributes to the union, whose area is their sum.
pub fn cap_contributions(diagram: &Diagram) -> Vec<f64> {
    (0..diagram.len() as u32)
        .map(|i| piece(diagram, i).area)
        .collect()
}

/// The boundary of the union of the closed caps, as closed loops of circle arcs, and its area.
pub fn union_boundary(diagram: &Diagram) -> UnionBoundary {
    let mut area = 0.0;
    let mut arcs: Vec<CellArc> = Vec::new();
    for i in 0..diagram.len() as u32 {
        let p = piece(diagram, i);
        area += p.area;
        arcs.extend(p.arcs);
    }
    UnionBoundary {
        area: area.min(4.0 * PI),
        loops: link_loops(arcs),
    }
}

/// Order arcs into loops: an arc ending at a crossing continues with the arc starting there.
fn link_loops(arcs: Vec<CellArc>) -> Vec<Vec<Arc>> {
    let mut starting: FxHashMap<CrossingKey, Vec<usize>> = FxHashMap::default();
    for (a, arc) in arcs.iter().enumerate() {
        for key in &arc.start {
            starting.entry(*key).or_default().push(a);
        }
    }
    let mut used = vec![false; arcs.len()];
    let mut loops = Vec::new();
    for first in 0..arcs.len() {
        if used[first] {
            continue;
        }
        used[first] = true;
        let mut current = first;
        let mut chain = vec![arcs[first].arc];
        while let Some(next) = arcs[current]
            .end
            .iter()
            .filter_map(|key| starting.get(key))
            .flatten()
            .copied()
            .find(|&a| !used[a])
        {
            used[next] = true;
            chain.push(arcs[next].arc);
            current = next;
        }
        loops.push(chain);
    }
    loops
}
