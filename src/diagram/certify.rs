//! An exact certificate that a claimed diagram is the spherical Laguerre Voronoi diagram of a
//! set of caps, or the first places where it is not.
//!
//! The claim may come from anywhere ([`Diagram::certify`] for this crate's own diagrams, a
//! [`ClaimedDiagram`] filled from another program's output). Nothing here uses the builders,
//! the construction algorithms or the locator: only the caps' planes and the exact predicates.
//!
//! The claim is read as a convex polytope in the dual: a non-empty cell is a dual point
//! `P_i* = c_i / cos r_i`, a vertex is a facet (the cells around it, in counter-clockwise
//! order, are its corners), an edge is a hull edge. The checks, each decided exactly:
//!
//! 1. structure: indices in range, every edge seen from its two cells with reversed endpoints,
//!    the edge list equal to the edges the cells imply, the cells around every vertex one
//!    cycle, Euler's relation `V - E + F = 2`, duplicates exactly the rows with equal planes;
//! 2. every facet planar and strictly convex, counter-clockwise seen from outside, with a
//!    fixed interior point `v` strictly beneath it; every edge strictly convex (a corner of
//!    one facet strictly beneath the other: a zero-length edge fails here); the neighbours of
//!    every cell wind exactly once around it;
//! 3. every cap without a cell is hidden: a walk over the certified facets finds the facet
//!    whose cone from `v` contains its dual point, which must lie beneath or on it;
//! 4. every given vertex coordinate lies within the tolerance of the exact vertex.
//!
//! `papers/CERTIFICATE.md` proves that these checks imply that the claim is the diagram.
//! Flat inputs (all dual points in one plane: lunes between two antipodal vertices), a
//! segment (two hemispheres) and a single distinct cap have their own, simpler checks. Every
//! check is linear (a sort, only of an unsorted edge list, is O(n log n)); the walks of step 3 start
//! from a nearby facet (caps in a spatial order), so they are short.

use super::{Diagram, Edge};
use crate::cap::Cap;
use crate::parallel::{map_chunks, map_indices, per_chunk};
use crate::planes::{hilbert_order, Planes};
use crate::predicates::{
    compare_proximity, orient3_minors_vanish, orient4, plane_normal, InteriorReference, Row, Sign,
};
use std::borrow::Cow;
use std::fmt;
use std::ops::Range;

/// The default distance allowed between a given vertex coordinate and the exact vertex
/// (Euclidean, on unit vectors): this crate's own coordinates are far closer.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// At most this many violations are listed; the rest are counted.
const LISTED: usize = 20;

/// Items (vertices, edges, cells, caps) per piece of work of the checks that run in parallel.
/// Fixed, so that the violations and their order never depend on the number of threads.
const CHUNK: usize = 2048;

/// Claims with at least this many cells are checked in a spatial order first (speed only).
const SPATIAL_ORDER_FROM: usize = 20_000;

/// A diagram as another program (or this one) claims it: the JSON format of `slvd diagram`
/// without areas and normals. Cell `i` is empty or lists its vertices counter-clockwise seen
/// from outside the sphere, with `neighbors[k]` the generator across the edge from
/// `vertices[k]` to `vertices[k + 1]`; a hemisphere has no vertex and one neighbour.
#[derive(Clone, Debug, Default)]
pub struct ClaimedDiagram {
    vertices: Vec<[f64; 3]>,
    vertex_offsets: Vec<u32>,
    cell_vertices: Vec<u32>,
    neighbor_offsets: Vec<u32>,
    cell_neighbors: Vec<u32>,
    nonempty: Vec<bool>,
    edges: Vec<Edge>,
    duplicates: Vec<[u32; 2]>,
}

impl ClaimedDiagram {
    /// A claim with these vertex coordinates and no cells yet.
    pub fn new(vertices: Vec<[f64; 3]>) -> ClaimedDiagram {
        ClaimedDiagram {
            vertices,
            vertex_offsets: vec![0],
            neighbor_offsets: vec![0],
            ..ClaimedDiagram::default()
        }
    }

    /// Append the next cell: `None` for an empty one.
    pub fn push_cell(&mut self, cell: Option<(&[u32], &[u32])>) {
        if let Some((vertices, neighbors)) = cell {
            self.cell_vertices.extend_from_slice(vertices);
            self.cell_neighbors.extend_from_slice(neighbors);
        }
        self.nonempty.push(cell.is_some());
        self.vertex_offsets.push(self.cell_vertices.len() as u32);
        self.neighbor_offsets.push(self.cell_neighbors.len() as u32);
    }

    /// The claimed edges (`cells[0] < cells[1]`, endpoints counter-clockwise around
    /// `cells[0]`, `None` for a full great circle).
    pub fn set_edges(&mut self, edges: Vec<Edge>) {
        self.edges = edges;
    }

    /// The claimed duplicates: `[k, i]` when row `k` repeats the earlier row `i`.
    pub fn set_duplicates(&mut self, duplicates: Vec<[u32; 2]>) {
        self.duplicates = duplicates;
    }

    /// Number of cells (input rows).
    pub fn len(&self) -> usize {
        self.nonempty.len()
    }

    /// Whether the claim has no cell.
    pub fn is_empty(&self) -> bool {
        self.nonempty.is_empty()
    }

    fn vertices_of(&self, i: u32) -> &[u32] {
        let i = i as usize;
        &self.cell_vertices[self.vertex_offsets[i] as usize..self.vertex_offsets[i + 1] as usize]
    }

    fn neighbors_of(&self, i: u32) -> &[u32] {
        let i = i as usize;
        &self.cell_neighbors
            [self.neighbor_offsets[i] as usize..self.neighbor_offsets[i + 1] as usize]
    }

    /// Certify the claim against `caps` (one per cell, in order), accepting vertex
    /// coordinates within `tolerance` of the exact vertices.
    pub fn certify(&self, caps: &[Cap], tolerance: f64) -> Certificate {
        self.certify_with(caps, tolerance, SPATIAL_ORDER_FROM)
    }

    /// [`ClaimedDiagram::certify`]; claims of at least `spatial_from` cells are first checked
    /// renumbered in a spatial order (see [`ClaimedDiagram::in_spatial_order`]), and only when
    /// that fails again as given, for the messages to name the given numbers.
    fn certify_with(&self, caps: &[Cap], tolerance: f64, spatial_from: usize) -> Certificate {
        let planes = Planes::new(caps);
        let owner = owner_table(&planes);
        if self.len() >= spatial_from {
            if let Some((claim, rows, owner)) = self.in_spatial_order(&planes, &owner) {
                let certificate = Checker::new(&claim, rows, owner, tolerance, true).run();
                if certificate.is_certified() {
                    return certificate;
                }
            }
        }
        Checker::new(self, planes.into_rows(), owner, tolerance, false).run()
    }

    /// The same claim with its cells renumbered along a Hilbert curve of the caps' centres and
    /// its vertices in the order the renumbered cells first meet them, with the rows and the
    /// owner table renumbered alike: checked in this order, neighbouring cells, their rows and
    /// their vertices lie near each other in memory, which decides the speed at 10^6 cells.
    /// The certificate does not depend on the numbering. `None` when an index is out of range,
    /// an edge's cells are not increasing (renumbering would hide that) or the claim does not
    /// have one cell per cap.
    fn in_spatial_order(
        &self,
        planes: &Planes,
        owner: &[u32],
    ) -> Option<(ClaimedDiagram, Vec<Row>, Vec<u32>)> {
        let n = self.len();
        let v = self.vertices.len();
        let in_range = n == planes.len()
            && renumberable(
                (n, v),
                &self.cell_vertices,
                &self.cell_neighbors,
                &self.edges,
                &self.duplicates,
            );
        if !in_range {
            return None;
        }
        let all: Vec<u32> = (0..n as u32).collect();
        let order = hilbert_order(&all, |g| {
            let row = planes.row(g);
            [row[0], row[1], row[2]]
        });
        let inverse = |order: &[u32]| {
            let mut new = vec![0u32; order.len()];
            for (l, &g) in order.iter().enumerate() {
                new[g as usize] = l as u32;
            }
            new
        };
        let new_cell = inverse(&order);
        // Vertices along the same curve, by their given coordinates (any coordinates will do:
        // the order is for speed only).
        let all_vertices: Vec<u32> = (0..v as u32).collect();
        let old_vertex = hilbert_order(&all_vertices, |w| self.vertices[w as usize]);
        let new_vertex = inverse(&old_vertex);
        let lengths = |offsets: &[u32]| -> Vec<u32> {
            let mut out = Vec::with_capacity(n + 1);
            out.push(0u32);
            let mut total = 0;
            for &g in &order {
                total += offsets[g as usize + 1] - offsets[g as usize];
                out.push(total);
            }
            out
        };
        let claim = ClaimedDiagram {
            vertices: map_indices(v, CHUNK, |w| self.vertices[old_vertex[w] as usize]),
            vertex_offsets: lengths(&self.vertex_offsets),
            cell_vertices: map_chunks(n, CHUNK, |range, out| {
                for &g in &order[range] {
                    out.extend(self.vertices_of(g).iter().map(|&w| new_vertex[w as usize]));
                }
            }),
            neighbor_offsets: lengths(&self.neighbor_offsets),
            cell_neighbors: map_chunks(n, CHUNK, |range, out| {
                for &g in &order[range] {
                    out.extend(self.neighbors_of(g).iter().map(|&j| new_cell[j as usize]));
                }
            }),
            nonempty: order.iter().map(|&g| self.nonempty[g as usize]).collect(),
            edges: renumbered_edges(&self.edges, &new_cell, Some(&new_vertex)),
            duplicates: renumbered_pairs(&self.duplicates, &new_cell),
        };
        let (rows, owner) = renumbered_rows(planes, owner, &order, &new_cell);
        Some((claim, rows, owner))
    }
}

/// Whether a claim with `n` cells and `v` vertices can be renumbered: every index in range
/// and every edge's cells increasing (renumbering would hide a violation of either).
fn renumberable(
    (n, v): (usize, usize),
    cell_vertices: &[u32],
    cell_neighbors: &[u32],
    edges: &[Edge],
    duplicates: &[[u32; 2]],
) -> bool {
    cell_vertices.iter().all(|&w| (w as usize) < v)
        && cell_neighbors.iter().all(|&j| (j as usize) < n)
        && edges.iter().all(|e| {
            e.cells[0] < e.cells[1]
                && e.cells.iter().all(|&c| (c as usize) < n)
                && e.vertices
                    .is_none_or(|ends| ends.iter().all(|&w| (w as usize) < v))
        })
        && duplicates.iter().flatten().all(|&k| (k as usize) < n)
}

/// The rows of `planes` and the owner table `owner` under a claim's new cell numbers: entry
/// `l` for the generator `order[l]`, owners renumbered by `new_cell` (its inverse).
fn renumbered_rows(
    planes: &Planes,
    owner: &[u32],
    order: &[u32],
    new_cell: &[u32],
) -> (Vec<Row>, Vec<u32>) {
    let n = order.len();
    let rows = map_indices(n, CHUNK, |l| *planes.row(order[l]));
    let owner = map_indices(n, CHUNK, |l| new_cell[owner[order[l] as usize] as usize]);
    (rows, owner)
}

/// Pairs of cells under new cell numbers.
fn renumbered_pairs(pairs: &[[u32; 2]], new_cell: &[u32]) -> Vec<[u32; 2]> {
    pairs
        .iter()
        .map(|pair| pair.map(|k| new_cell[k as usize]))
        .collect()
}

/// The generator that owns each plane's cell (itself, or the first of its duplicates).
fn owner_table(planes: &Planes) -> Vec<u32> {
    (0..planes.len() as u32).map(|k| planes.owner(k)).collect()
}

/// Whether `offsets` are the offsets of `n` consecutive ranges covering a table of `len`.
fn ranges_of(offsets: &[u32], n: usize, len: usize) -> bool {
    offsets.len() == n + 1
        && offsets[0] == 0
        && offsets.windows(2).all(|w| w[0] <= w[1])
        && offsets[n] as usize == len
}

/// The edges under new cell numbers and new vertex numbers (`None`: the same), sorted by
/// cells (a counting sort on the first cell, then the few edges of each cell), endpoints
/// counter-clockwise around the new smaller cell. Indices must be in range and every edge's
/// cells distinct.
fn renumbered_edges(edges: &[Edge], new_cell: &[u32], new_vertex: Option<&[u32]>) -> Vec<Edge> {
    let renumber = |e: &Edge| {
        let [a, b] = e.cells.map(|c| new_cell[c as usize]);
        let ends = e.vertices.map(|ends| match new_vertex {
            Some(new_vertex) => ends.map(|w| new_vertex[w as usize]),
            None => ends,
        });
        // Endpoints run counter-clockwise around the smaller cell, which may now be the other.
        if a < b {
            Edge {
                cells: [a, b],
                vertices: ends,
            }
        } else {
            Edge {
                cells: [b, a],
                vertices: ends.map(|[x, y]| [y, x]),
            }
        }
    };
    let mut start = vec![0u32; new_cell.len() + 1];
    for e in edges {
        let first = new_cell[e.cells[0] as usize].min(new_cell[e.cells[1] as usize]);
        start[first as usize + 1] += 1;
    }
    for c in 0..new_cell.len() {
        start[c + 1] += start[c];
    }
    let mut sorted = vec![
        Edge {
            cells: [0, 0],
            vertices: None,
        };
        edges.len()
    ];
    let mut fill = start.clone();
    for e in edges {
        let e = renumber(e);
        let slot = &mut fill[e.cells[0] as usize];
        sorted[*slot as usize] = e;
        *slot += 1;
    }
    for c in 0..new_cell.len() {
        sorted[start[c] as usize..start[c + 1] as usize].sort_unstable_by_key(|e| e.cells);
    }
    sorted
}

impl From<&Diagram> for ClaimedDiagram {
    fn from(diagram: &Diagram) -> ClaimedDiagram {
        let mut claim = ClaimedDiagram::new(diagram.vertices().to_vec());
        for i in 0..diagram.len() as u32 {
            claim.push_cell(diagram.cell(i).map(|c| (c.vertices, c.neighbors)));
        }
        claim.set_edges(diagram.edges().to_vec());
        claim.set_duplicates(diagram.duplicates());
        claim
    }
}

impl Diagram {
    /// An exact certificate that this is the diagram of `caps` (see the module
    /// documentation), with the default coordinate tolerance.
    pub fn certify(&self, caps: &[Cap]) -> Certificate {
        self.certify_with(caps, SPATIAL_ORDER_FROM)
    }

    /// [`Diagram::certify`]; diagrams of at least `spatial_from` cells are first checked as
    /// stored (see [`Diagram::claim_as_stored`]), and only when that fails again as
    /// [`ClaimedDiagram::certify`] checks any claim, for the messages to name the generators.
    fn certify_with(&self, caps: &[Cap], spatial_from: usize) -> Certificate {
        if self.len() >= spatial_from {
            let planes = Planes::new(caps);
            let owner = owner_table(&planes);
            if let Some((claim, rows, owner)) = self.claim_as_stored(&planes, &owner) {
                let certificate = Checker::new(&claim, rows, owner, DEFAULT_TOLERANCE, true).run();
                if certificate.is_certified() {
                    return certificate;
                }
            }
        }
        ClaimedDiagram::from(self).certify_with(caps, DEFAULT_TOLERANCE, usize::MAX)
    }

    /// This diagram as a claim numbered as it is stored: cell `p` is the generator stored at
    /// position `p` (a Hilbert-curve order of the distinct caps, then the duplicates), its
    /// vertices keep their numbers (the order in which the cells in that order first meet
    /// them), with the rows of `planes` and the owner table renumbered alike. This is what
    /// [`ClaimedDiagram::in_spatial_order`] makes of any claim, without its two sorts: the
    /// numbering decides only the speed, and the claim is checked in full whatever it is.
    /// `None` when the storage is not a permutation of consistent ranges, an index is out of
    /// range, an edge's cells are not increasing or `planes` has another length.
    fn claim_as_stored(
        &self,
        planes: &Planes,
        owner: &[u32],
    ) -> Option<(ClaimedDiagram, Vec<Row>, Vec<u32>)> {
        let n = self.len();
        if planes.len() != n || self.cell_position.len() != n {
            return None;
        }
        let mut order = vec![u32::MAX; n];
        for (g, &p) in self.cell_position.iter().enumerate() {
            let slot = order.get_mut(p as usize)?;
            if *slot != u32::MAX {
                return None;
            }
            *slot = g as u32;
        }
        let new_cell = &self.cell_position;
        let consistent = ranges_of(&self.cell_offsets, n, self.cell_vertices.len())
            && ranges_of(&self.neighbor_offsets, n, self.cell_neighbors.len())
            && renumberable(
                (n, self.vertices.len()),
                &self.cell_vertices,
                &self.cell_neighbors,
                &self.edges,
                &[],
            );
        let duplicates = self.duplicates();
        if !consistent || duplicates.iter().flatten().any(|&k| k as usize >= n) {
            return None;
        }
        let neighbors = &self.cell_neighbors;
        let claim = ClaimedDiagram {
            vertices: self.vertices.clone(),
            vertex_offsets: self.cell_offsets.clone(),
            cell_vertices: self.cell_vertices.clone(),
            neighbor_offsets: self.neighbor_offsets.clone(),
            cell_neighbors: map_indices(neighbors.len(), CHUNK, |s| {
                new_cell[neighbors[s] as usize]
            }),
            nonempty: order.iter().map(|&g| self.nonempty[g as usize]).collect(),
            edges: renumbered_edges(&self.edges, new_cell, None),
            duplicates: renumbered_pairs(&duplicates, new_cell),
        };
        let (rows, owner) = renumbered_rows(planes, owner, &order, new_cell);
        Some((claim, rows, owner))
    }
}

/// What a certificate checked.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct CertifiedCounts {
    /// Input rows.
    pub caps: usize,
    /// Non-empty cells.
    pub cells: usize,
    /// Vertices of the claim.
    pub vertices: usize,
    /// Edges of the claim.
    pub edges: usize,
    /// Caps without a cell proven hidden by another cap's region (not duplicates).
    pub hidden: usize,
    /// Rows proven to repeat an earlier row.
    pub duplicates: usize,
    /// Vertex coordinates checked against the exact vertices.
    pub coordinates: usize,
    /// The coordinate tolerance used.
    pub tolerance: f64,
}

/// What part of the claim a violation concerns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub enum FlawKind {
    /// Index ranges, list lengths, the number of cells.
    Structure,
    /// The duplicate rows.
    Duplicate,
    /// A cell's own lists, orientation or convexity.
    Cell,
    /// An edge, or the agreement of two neighbouring cells.
    Edge,
    /// A vertex: its cells, their meeting point, a cap beating them there.
    Vertex,
    /// A cap given no cell that should have one.
    Hidden,
    /// The cells do not cover the sphere once.
    Covering,
    /// A given coordinate too far from the exact vertex.
    Coordinates,
}

/// One way in which the claim is wrong, in words.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Flaw {
    /// The part of the claim concerned.
    pub kind: FlawKind,
    /// What is wrong, naming cells, vertices or rows.
    pub message: String,
}

impl fmt::Display for Flaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            FlawKind::Structure => "structure",
            FlawKind::Duplicate => "duplicate",
            FlawKind::Cell => "cell",
            FlawKind::Edge => "edge",
            FlawKind::Vertex => "vertex",
            FlawKind::Hidden => "hidden cap",
            FlawKind::Covering => "covering",
            FlawKind::Coordinates => "coordinates",
        };
        write!(f, "{kind}: {}", self.message)
    }
}

/// The outcome of certifying a claim: the counts checked and the first violations.
#[derive(Clone, Debug)]
pub struct Certificate {
    /// What was checked.
    pub counts: CertifiedCounts,
    violations: Vec<Flaw>,
    violation_count: usize,
}

impl Certificate {
    /// Whether the claim is proven to be the diagram.
    pub fn is_certified(&self) -> bool {
        self.violation_count == 0
    }

    /// The first violations found (at most 20).
    pub fn violations(&self) -> &[Flaw] {
        &self.violations
    }

    /// How many violations were found in all.
    pub fn violation_count(&self) -> usize {
        self.violation_count
    }
}

/// The shape of the claimed diagram, from its vertex count.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// No vertex, one cell: one distinct cap.
    Sphere,
    /// No vertex, two hemispheres.
    Hemispheres,
    /// Two antipodal vertices, lunes: the dual points are coplanar.
    Lunes,
    /// Full-dimensional hull.
    Polytope,
}

/// Violations in the order found: the first [`LISTED`] in full, the others counted.
#[derive(Default)]
struct Flaws {
    listed: Vec<Flaw>,
    count: usize,
}

impl Flaws {
    fn report(&mut self, kind: FlawKind, message: String) {
        self.count += 1;
        if self.listed.len() < LISTED {
            self.listed.push(Flaw { kind, message });
        }
    }

    /// Append the violations found after these.
    fn extend(&mut self, later: Flaws) {
        self.count += later.count;
        let room = LISTED - self.listed.len();
        self.listed.extend(later.listed.into_iter().take(room));
    }
}

struct Checker<'a> {
    claim: &'a ClaimedDiagram,
    /// The caps' planes, numbered as the claim's cells.
    rows: Vec<Row>,
    /// The row each row repeats (itself unless a duplicate), numbered as the claim's cells.
    owner: Vec<u32>,
    /// Whether the cells are numbered in a spatial order already (speed only).
    spatial: bool,
    tolerance: f64,
    counts: CertifiedCounts,
    flaws: Flaws,
    /// Corners of every vertex (facet), counter-clockwise: `(cell, index of the vertex in the
    /// cell's list)`, vertex `w` owning `corners[corner_offsets[w]..corner_offsets[w + 1]]`.
    corner_offsets: Vec<u32>,
    corners: Vec<(u32, u32)>,
    /// The edges the cells imply, sorted, endpoints counter-clockwise around `cells[0]`.
    implied: Vec<Edge>,
}

impl<'a> Checker<'a> {
    fn new(
        claim: &'a ClaimedDiagram,
        rows: Vec<Row>,
        owner: Vec<u32>,
        tolerance: f64,
        spatial: bool,
    ) -> Checker<'a> {
        Checker {
            claim,
            counts: CertifiedCounts {
                caps: rows.len(),
                vertices: claim.vertices.len(),
                edges: claim.edges.len(),
                tolerance,
                ..CertifiedCounts::default()
            },
            rows,
            owner,
            spatial,
            tolerance,
            flaws: Flaws::default(),
            corner_offsets: Vec::new(),
            corners: Vec::new(),
            implied: Vec::new(),
        }
    }

    fn report(&mut self, kind: FlawKind, message: String) {
        self.flaws.report(kind, message);
    }

    fn clean(&self) -> bool {
        self.flaws.count == 0
    }

    /// `check(range, flaws)` for chunks of `0..len` in parallel, each returning a count; the
    /// violations are added in index order and the sum of the counts is returned.
    fn in_parallel(
        &mut self,
        len: usize,
        check: impl Fn(&Self, Range<usize>, &mut Flaws) -> usize + Sync,
    ) -> usize {
        let this = &*self;
        let parts = per_chunk(len, CHUNK, |range| {
            let mut flaws = Flaws::default();
            let counted = check(this, range, &mut flaws);
            (flaws, counted)
        });
        let mut total = 0;
        for (flaws, counted) in parts {
            self.flaws.extend(flaws);
            total += counted;
        }
        total
    }

    fn row(&self, i: u32) -> &Row {
        &self.rows[i as usize]
    }

    /// Whether row `k` repeats no other row.
    fn distinct(&self, k: u32) -> bool {
        self.owner[k as usize] == k
    }

    fn run(mut self) -> Certificate {
        self.run_checks();
        Certificate {
            counts: self.counts,
            violations: self.flaws.listed,
            violation_count: self.flaws.count,
        }
    }

    fn run_checks(&mut self) {
        let Some(shape) = self.check_structure() else {
            return;
        };
        self.check_duplicates();
        self.check_cell_lists(shape);
        if !self.clean() {
            return;
        }
        match shape {
            Shape::Sphere => self.check_sphere(),
            Shape::Hemispheres => self.check_hemispheres(),
            Shape::Lunes | Shape::Polytope => {
                self.check_half_edges();
                self.check_edge_list();
                if !self.clean() {
                    return;
                }
                self.build_corners(shape);
                self.check_euler();
                if !self.clean() {
                    return;
                }
                if shape == Shape::Lunes {
                    self.check_lunes();
                } else {
                    self.check_polytope();
                }
            }
        }
    }

    /// Index ranges and list lengths; the shape the vertex count implies.
    fn check_structure(&mut self) -> Option<Shape> {
        let claim = self.claim;
        let n = claim.len();
        if n != self.rows.len() {
            self.report(
                FlawKind::Structure,
                format!(
                    "the diagram has {n} cells but the input has {} caps",
                    self.rows.len()
                ),
            );
            return None;
        }
        let v = claim.vertices.len() as u32;
        for i in 0..n as u32 {
            for &w in claim.vertices_of(i) {
                if w >= v {
                    self.report(
                        FlawKind::Structure,
                        format!("cell {i} lists vertex {w}, but there are {v} vertices"),
                    );
                }
            }
            for &j in claim.neighbors_of(i) {
                if j as usize >= n {
                    self.report(
                        FlawKind::Structure,
                        format!("cell {i} lists neighbour {j}, but there are {n} cells"),
                    );
                }
            }
        }
        for edge in &claim.edges {
            let bad_cell = edge.cells.iter().any(|&c| c as usize >= n);
            let bad_vertex = edge.vertices.is_some_and(|e| e.iter().any(|&w| w >= v));
            if bad_cell || bad_vertex {
                self.report(
                    FlawKind::Structure,
                    format!(
                        "edge {}-{} names a cell or vertex out of range",
                        edge.cells[0], edge.cells[1]
                    ),
                );
            }
        }
        for &[k, i] in &claim.duplicates {
            if k as usize >= n || i as usize >= n {
                self.report(
                    FlawKind::Structure,
                    format!("duplicate [{k}, {i}] names a row out of range"),
                );
            }
        }
        let nonempty = claim.nonempty.iter().filter(|&&b| b).count();
        self.counts.cells = nonempty;
        if nonempty == 0 {
            self.report(FlawKind::Covering, "no cell is non-empty".into());
        }
        if !self.clean() {
            return None;
        }
        Some(match (v, nonempty) {
            (0, 1) => Shape::Sphere,
            (0, _) => Shape::Hemispheres,
            (2, _) => Shape::Lunes,
            _ => Shape::Polytope,
        })
    }

    /// The claimed duplicates are exactly the rows whose plane repeats an earlier row's, and
    /// none of them has a cell.
    fn check_duplicates(&mut self) {
        let expected: Vec<[u32; 2]> = (0..self.owner.len() as u32)
            .filter(|&k| !self.distinct(k))
            .map(|k| [k, self.owner[k as usize]])
            .collect();
        let mut claimed = self.claim.duplicates.clone();
        claimed.sort_unstable();
        let (mut a, mut b) = (0, 0);
        while a < expected.len() || b < claimed.len() {
            let (e, c) = (expected.get(a), claimed.get(b));
            match (e, c) {
                (Some(e), Some(c)) if e == c => {
                    a += 1;
                    b += 1;
                }
                (Some(e), None) | (Some(e), Some(_)) if c.is_none_or(|c| e < c) => {
                    self.report(
                        FlawKind::Duplicate,
                        format!(
                            "row {} repeats row {} (the same cap), but the diagram does not \
                             list it as a duplicate",
                            e[0], e[1]
                        ),
                    );
                    a += 1;
                }
                (_, Some(c)) => {
                    let problem = match self.owner[c[0] as usize] {
                        owner if owner == c[0] => "it is no duplicate".to_string(),
                        owner => format!("it repeats row {owner}"),
                    };
                    self.report(
                        FlawKind::Duplicate,
                        format!(
                            "the diagram lists row {} as a duplicate of row {}, but {problem}",
                            c[0], c[1]
                        ),
                    );
                    b += 1;
                }
                (Some(_), None) | (None, None) => break,
            }
        }
        self.counts.duplicates = expected.len();
        for [k, i] in expected {
            if self.claim.nonempty[k as usize] {
                self.report(
                    FlawKind::Duplicate,
                    format!("row {k} repeats row {i} but has a cell of its own; make it empty"),
                );
            }
        }
    }

    /// Per non-empty cell: list lengths for the shape, distinct vertices, neighbours that are
    /// other non-empty cells, listed once.
    fn check_cell_lists(&mut self, shape: Shape) {
        let claim = self.claim;
        let mut seen_vertex = vec![u32::MAX; claim.vertices.len()];
        let mut seen_neighbor = vec![u32::MAX; claim.len()];
        for i in 0..claim.len() as u32 {
            if !claim.nonempty[i as usize] {
                continue;
            }
            let (vertices, neighbors) = (claim.vertices_of(i), claim.neighbors_of(i));
            let (m, k) = (vertices.len(), neighbors.len());
            let fits = match shape {
                Shape::Sphere => m == 0 && k == 0,
                Shape::Hemispheres => m == 0 && k == 1,
                Shape::Lunes => m == 2 && k == 2,
                Shape::Polytope => m >= 3 && k == m,
            };
            if !fits {
                let expected = match shape {
                    Shape::Sphere => "no vertex and no neighbour (the whole sphere)",
                    Shape::Hemispheres => "no vertex and one neighbour (a hemisphere)",
                    Shape::Lunes => "two vertices and two neighbours (a lune)",
                    Shape::Polytope => "at least three vertices and as many neighbours",
                };
                self.report(
                    FlawKind::Cell,
                    format!(
                        "cell {i} has {m} vertices and {k} neighbours; in a diagram with {} \
                         vertices it must have {expected}",
                        claim.vertices.len()
                    ),
                );
            }
            for &w in vertices {
                if seen_vertex[w as usize] == i {
                    self.report(FlawKind::Cell, format!("cell {i} lists vertex {w} twice"));
                }
                seen_vertex[w as usize] = i;
            }
            for &j in neighbors {
                if j == i {
                    self.report(
                        FlawKind::Cell,
                        format!("cell {i} lists itself as a neighbour"),
                    );
                } else if !claim.nonempty[j as usize] {
                    self.report(
                        FlawKind::Cell,
                        format!(
                            "cell {i} lists neighbour {j}, whose cell is empty (a missing \
                             cell {j}, or a wrong neighbour)"
                        ),
                    );
                }
                if seen_neighbor[j as usize] == i && shape != Shape::Hemispheres {
                    self.report(
                        FlawKind::Cell,
                        format!("cell {i} lists neighbour {j} twice"),
                    );
                }
                seen_neighbor[j as usize] = i;
            }
        }
    }

    /// Every edge seen by its two cells, with reversed endpoints; the implied edge list. The
    /// twin of an edge is found in the neighbour's own short list (neighbours are distinct per
    /// cell, checked before), so this is linear and reads neighbouring cells only.
    fn check_half_edges(&mut self) {
        let claim = self.claim;
        let ends = |i: u32, k: usize| {
            let vertices = claim.vertices_of(i);
            [vertices[k], vertices[(k + 1) % vertices.len()]]
        };
        let parts = per_chunk(claim.len(), CHUNK, |range| {
            let mut flaws = Flaws::default();
            let mut implied = Vec::with_capacity(range.len() * 3);
            for i in range.start as u32..range.end as u32 {
                let first = implied.len();
                for (k, &j) in claim.neighbors_of(i).iter().enumerate() {
                    let Some(twin) = claim.neighbors_of(j).iter().position(|&x| x == i) else {
                        flaws.report(
                            FlawKind::Edge,
                            format!(
                                "cell {i} lists cell {j} as a neighbour, but cell {j} does not \
                                 list cell {i}"
                            ),
                        );
                        continue;
                    };
                    if j < i {
                        continue;
                    }
                    let (seen_low, seen_high) = (ends(i, k), ends(j, twin));
                    if seen_low == seen_high {
                        flaws.report(
                            FlawKind::Edge,
                            format!(
                                "cells {i} and {j} both run their common edge from vertex {} to \
                                 vertex {}: one of them is oriented clockwise (its vertex list \
                                 is reversed)",
                                seen_low[0], seen_low[1]
                            ),
                        );
                    } else if seen_low != [seen_high[1], seen_high[0]] {
                        flaws.report(
                            FlawKind::Edge,
                            format!(
                                "cells {i} and {j} disagree on their common edge: cell {i} runs \
                                 it from vertex {} to {}, cell {j} from {} to {}",
                                seen_low[0], seen_low[1], seen_high[0], seen_high[1]
                            ),
                        );
                    }
                    implied.push(Edge {
                        cells: [i, j],
                        vertices: Some(seen_low),
                    });
                }
                implied[first..].sort_unstable_by_key(|e| e.cells);
            }
            (implied, flaws)
        });
        let mut implied = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
        for (edges, flaws) in parts {
            implied.extend_from_slice(&edges);
            self.flaws.extend(flaws);
        }
        self.implied = implied;
    }

    /// The claimed edge list equals the implied one.
    fn check_edge_list(&mut self) {
        let mut claimed = Cow::Borrowed(self.claim.edges.as_slice());
        if !claimed.is_sorted_by_key(|e| e.cells) {
            claimed.to_mut().sort_unstable_by_key(|e| e.cells);
        }
        let implied = std::mem::take(&mut self.implied);
        let (mut a, mut b) = (0, 0);
        while a < claimed.len() || b < implied.len() {
            match (claimed.get(a), implied.get(b)) {
                (Some(c), Some(e)) if c.cells == e.cells => {
                    if c.vertices != e.vertices {
                        self.report(
                            FlawKind::Edge,
                            format!(
                                "edge {}-{}: the edge list gives endpoints {}, the cells \
                                 give {}",
                                c.cells[0],
                                c.cells[1],
                                endpoints(c.vertices),
                                endpoints(e.vertices)
                            ),
                        );
                    }
                    a += 1;
                    b += 1;
                }
                (Some(c), None) | (Some(c), Some(_))
                    if implied.get(b).is_none_or(|e| c.cells < e.cells) =>
                {
                    self.report(
                        FlawKind::Edge,
                        format!(
                            "the edge list has an edge {}-{} that the cells do not share \
                             (cells[0] < cells[1] required)",
                            c.cells[0], c.cells[1]
                        ),
                    );
                    a += 1;
                }
                (_, Some(e)) => {
                    self.report(
                        FlawKind::Edge,
                        format!(
                            "cells {} and {} share an edge that the edge list lacks",
                            e.cells[0], e.cells[1]
                        ),
                    );
                    b += 1;
                }
                (Some(_), None) | (None, None) => break,
            }
        }
        self.implied = implied;
    }

    /// The corners of every vertex in counter-clockwise order, as one cycle each.
    fn build_corners(&mut self, shape: Shape) {
        let claim = self.claim;
        let v = claim.vertices.len();
        let mut start = vec![0u32; v + 1];
        for &w in &claim.cell_vertices {
            start[w as usize + 1] += 1;
        }
        for w in 0..v {
            start[w + 1] += start[w];
        }
        let mut fill = start.clone();
        let mut incidences = vec![(0u32, 0u32); claim.cell_vertices.len()];
        for i in 0..claim.len() as u32 {
            for (k, &w) in claim.vertices_of(i).iter().enumerate() {
                incidences[fill[w as usize] as usize] = (i, k as u32);
                fill[w as usize] += 1;
            }
        }
        let mut corners = Vec::with_capacity(incidences.len());
        let mut offsets = Vec::with_capacity(v + 1);
        offsets.push(0u32);
        let mut visited: Vec<bool> = Vec::new();
        for w in 0..v {
            let group = &mut incidences[start[w] as usize..start[w + 1] as usize];
            group.sort_unstable();
            let d = group.len();
            if d < 3 {
                let problem = if d == 0 {
                    "belongs to no cell".to_string()
                } else {
                    format!("belongs to only {d} cells (a vertex joins at least three)")
                };
                self.report(FlawKind::Vertex, format!("vertex {w} {problem}"));
            }
            visited.clear();
            visited.resize(d, false);
            let mut at = 0usize;
            let mut cycle = 0usize;
            while d > 0 && !visited[at] {
                visited[at] = true;
                cycle += 1;
                let (i, k) = group[at];
                corners.push((i, k));
                let vertices = claim.vertices_of(i);
                let previous = (k as usize + vertices.len() - 1) % vertices.len();
                let next = claim.neighbors_of(i)[previous];
                match group.binary_search_by_key(&next, |g| g.0) {
                    Ok(p) => at = p,
                    Err(_) => {
                        self.report(
                            FlawKind::Vertex,
                            format!(
                                "vertex {w}: cell {i} reaches it along its edge to cell \
                                 {next}, which does not have vertex {w}"
                            ),
                        );
                        break;
                    }
                }
            }
            if cycle != d {
                self.report(
                    FlawKind::Vertex,
                    format!(
                        "vertex {w}: its {d} cells do not form one cycle around it (it \
                         stands for several points; give each its own vertex)"
                    ),
                );
            }
            offsets.push(corners.len() as u32);
        }
        if shape == Shape::Lunes && self.clean() && offsets[1] as usize != self.counts.cells {
            self.report(
                FlawKind::Vertex,
                "vertex 0 of a diagram of lunes must belong to every cell".into(),
            );
        }
        self.corner_offsets = offsets;
        self.corners = corners;
    }

    /// `V - E + F = 2` for the cells, edges and vertices: a connected surface of genus 0.
    fn check_euler(&mut self) {
        let (v, e, f) = (
            self.claim.vertices.len(),
            self.implied.len(),
            self.counts.cells,
        );
        if v + f != e + 2 {
            self.report(
                FlawKind::Covering,
                format!(
                    "Euler's relation fails: {v} vertices - {e} edges + {f} cells != 2 (the \
                     cells do not tile one sphere)"
                ),
            );
        }
    }

    fn corner_cells(&self, w: u32) -> impl ExactSizeIterator<Item = u32> + Clone + '_ {
        let range =
            self.corner_offsets[w as usize] as usize..self.corner_offsets[w as usize + 1] as usize;
        self.corners[range].iter().map(|c| c.0)
    }

    /// The rows of the first three corners of vertex `w` (which span its plane, counter-
    /// clockwise seen from outside once the vertex is checked).
    fn plane_rows(&self, w: u32) -> [Row; 3] {
        let first = self.corner_offsets[w as usize] as usize;
        [0, 1, 2].map(|k| *self.row(self.corners[first + k].0))
    }

    fn corner_list(&self, w: u32) -> String {
        let cells: Vec<String> = self.corner_cells(w).map(|c| c.to_string()).collect();
        cells.join(", ")
    }

    /// Compare a given vertex coordinate with the exact one.
    fn check_coordinates(&self, w: u32, exact: [f64; 3], flaws: &mut Flaws) {
        let given = self.claim.vertices[w as usize];
        let distance = (0..3)
            .map(|k| (given[k] - exact[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        // A NaN coordinate fails too.
        let within = distance <= self.tolerance;
        if !within {
            let cells = self.corner_list(w);
            flaws.report(
                FlawKind::Coordinates,
                format!(
                    "vertex {w} is given at {given:?}, but its cells ({cells}) meet at \
                     {exact:?}, {distance:e} away (tolerance {:e})",
                    self.tolerance
                ),
            );
        }
    }

    /// One distinct cap: every other row repeats it.
    fn check_sphere(&mut self) {
        let owner = (0..self.claim.len() as u32)
            .find(|&i| self.claim.nonempty[i as usize])
            .expect("a non-empty cell was counted");
        if !self.claim.edges.is_empty() {
            self.report(FlawKind::Edge, "a diagram of one cell has no edge".into());
        }
        for k in 0..self.claim.len() as u32 {
            if k != owner && self.distinct(k) {
                self.report(
                    FlawKind::Hidden,
                    format!(
                        "cap {k} has no cell while cell {owner} is the whole sphere, but the \
                         two caps differ: cap {k} owns a region"
                    ),
                );
            }
        }
    }

    /// Two hemispheres: every other distinct dual point lies on the segment between theirs.
    fn check_hemispheres(&mut self) {
        let owners: Vec<u32> = (0..self.claim.len() as u32)
            .filter(|&i| self.claim.nonempty[i as usize])
            .collect();
        let &[a, b] = owners.as_slice() else {
            self.report(
                FlawKind::Covering,
                format!(
                    "a diagram without vertices has one or two cells, not {}",
                    owners.len()
                ),
            );
            return;
        };
        if self.claim.neighbors_of(a) != [b] || self.claim.neighbors_of(b) != [a] {
            self.report(
                FlawKind::Cell,
                format!("the hemispheres {a} and {b} must list each other as neighbour"),
            );
        }
        let edge = Edge {
            cells: [a.min(b), a.max(b)],
            vertices: None,
        };
        if self.claim.edges != [edge] {
            self.report(
                FlawKind::Edge,
                format!(
                    "two hemispheres have one edge, [{}, {}] without vertices",
                    a, b
                ),
            );
        }
        let (ra, rb) = (*self.row(a), *self.row(b));
        let axis = (0..3).find(|&e| {
            let mut u = [0.0; 3];
            u[e] = 1.0;
            compare_proximity(&u, &ra, &rb) != Sign::Zero
        });
        for k in 0..self.claim.len() as u32 {
            if k == a || k == b || !self.distinct(k) {
                continue;
            }
            let rk = *self.row(k);
            let on_segment = orient3_minors_vanish(&ra, &rb, &rk)
                && axis.is_some_and(|e| {
                    let mut u = [0.0; 3];
                    u[e] = 1.0;
                    compare_proximity(&u, &rk, &ra).times(compare_proximity(&u, &rk, &rb))
                        != Sign::Positive
                });
            if on_segment {
                self.counts.hidden += 1;
            } else {
                self.report(
                    FlawKind::Hidden,
                    format!(
                        "cap {k} has no cell, but it is not hidden by the hemispheres of caps \
                         {a} and {b}: it owns a region"
                    ),
                );
            }
        }
    }

    /// Lunes: all dual points in one plane, the cells' dual points a strictly convex polygon
    /// counter-clockwise seen from vertex 0, every other dual point inside it.
    fn check_lunes(&mut self) {
        let polygon: Vec<u32> = self.corner_cells(0).collect();
        let m = polygon.len();
        if m < 3 {
            self.report(
                FlawKind::Covering,
                format!("a diagram of lunes has at least three cells, not {m}"),
            );
            return;
        }
        let rows: Vec<Row> = polygon.iter().map(|&i| *self.row(i)).collect();
        let Some(normal) = plane_normal(&rows[0], &rows[1], &rows[2]) else {
            self.report(
                FlawKind::Vertex,
                format!(
                    "vertex 0: the caps of cells {}, {} and {} have collinear dual points \
                     and meet at no single pair of directions",
                    polygon[0], polygon[1], polygon[2]
                ),
            );
            return;
        };
        let axis = (0..3)
            .max_by(|&x, &y| normal[x].abs().total_cmp(&normal[y].abs()))
            .unwrap_or(0);
        let mut point = [0.0; 4];
        point[axis] = 1.0;
        let base = orient4(&rows[0], &rows[1], &rows[2], &point);
        if base == Sign::Zero {
            self.report(
                FlawKind::Vertex,
                "vertex 0: its first three cells' dual points are collinear".into(),
            );
            return;
        }
        // Positive: counter-clockwise seen from vertex 0.
        let turn = |a: &Row, b: &Row, c: &Row| {
            let s = orient4(a, b, c, &point);
            if base == Sign::Positive {
                s
            } else {
                s.reversed()
            }
        };
        for k in 0..self.claim.len() as u32 {
            if self.distinct(k) && orient4(&rows[0], &rows[1], &rows[2], self.row(k)) != Sign::Zero
            {
                self.report(
                    FlawKind::Covering,
                    format!(
                        "cap {k}'s dual point is off the plane of the others: the cells are \
                         not lunes, the diagram has more than two vertices"
                    ),
                );
                return;
            }
        }
        let convex = (0..m)
            .all(|k| turn(&rows[(k + m - 1) % m], &rows[k], &rows[(k + 1) % m]) == Sign::Positive)
            && (2..m).all(|k| turn(&rows[0], &rows[1], &rows[k]) == Sign::Positive)
            && (1..m - 1).all(|k| turn(&rows[0], &rows[k], &rows[k + 1]) == Sign::Positive);
        if !convex {
            self.report(
                FlawKind::Vertex,
                format!(
                    "vertex 0: its cells ({}) are not in counter-clockwise order around it",
                    self.corner_list(0)
                ),
            );
            return;
        }
        let mut flaws = Flaws::default();
        self.check_coordinates(0, normal, &mut flaws);
        self.check_coordinates(1, normal.map(|x| -x), &mut flaws);
        self.flaws.extend(flaws);
        self.counts.coordinates += 2;
        for k in 0..self.claim.len() as u32 {
            if self.claim.nonempty[k as usize] || !self.distinct(k) {
                continue;
            }
            let q = *self.row(k);
            // The wedge of the fan from corner 0 that holds q, by bisection.
            let inside = if turn(&rows[0], &rows[1], &q) == Sign::Negative
                || turn(&rows[0], &rows[m - 1], &q) == Sign::Positive
            {
                false
            } else {
                let (mut lo, mut hi) = (1, m - 1);
                while hi - lo > 1 {
                    let mid = (lo + hi) / 2;
                    if turn(&rows[0], &rows[mid], &q) == Sign::Negative {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                turn(&rows[lo], &rows[lo + 1], &q) != Sign::Negative
            };
            if inside {
                self.counts.hidden += 1;
            } else {
                self.report(
                    FlawKind::Hidden,
                    format!(
                        "cap {k} has no cell, but its dual point lies outside the polygon of \
                         the cells' dual points: it owns a lune"
                    ),
                );
            }
        }
    }

    /// The full-dimensional checks: facets, edges, links, then the hidden caps.
    fn check_polytope(&mut self) {
        let Some(reference) = self.interior_reference() else {
            self.report(
                FlawKind::Covering,
                "the dual points of the non-empty cells are coplanar: the cells must be lunes \
                 between two vertices"
                    .into(),
            );
            return;
        };
        let reference = &reference;
        let v = self.claim.vertices.len();
        self.counts.coordinates += self.in_parallel(v, |this, range, flaws| {
            let mut rows = Vec::new();
            range
                .filter(|&w| this.check_facet(w as u32, reference, &mut rows, flaws))
                .count()
        });
        let edges = self.implied.len();
        self.in_parallel(edges, |this, range, flaws| {
            for edge in &this.implied[range] {
                this.check_edge_convex(edge, flaws);
            }
            0
        });
        self.in_parallel(self.claim.len(), |this, range, flaws| {
            for i in range.start as u32..range.end as u32 {
                if this.claim.nonempty[i as usize] {
                    this.check_link(i, reference, flaws);
                }
            }
            0
        });
        if self.clean() {
            self.check_hidden(reference);
        }
    }

    /// A point strictly inside the hull of four affinely independent cells' dual points.
    fn interior_reference(&self) -> Option<InteriorReference> {
        let first: Vec<u32> = self.corner_cells(0).take(3).collect();
        let [a, b, c] = [first[0], first[1], first[2]].map(|i| *self.row(i));
        let d = (0..self.claim.len() as u32)
            .filter(|&i| self.claim.nonempty[i as usize])
            .map(|i| *self.row(i))
            .find(|d| orient4(&a, &b, &c, d) != Sign::Zero)?;
        Some(InteriorReference::new([a, b, c, d]))
    }

    /// Vertex `w`: its corners coplanar, a strictly convex polygon counter-clockwise seen from
    /// outside with the reference strictly beneath; its coordinates.
    /// Returns whether the coordinates were checked.
    fn check_facet(
        &self,
        w: u32,
        reference: &InteriorReference,
        rows: &mut Vec<Row>,
        flaws: &mut Flaws,
    ) -> bool {
        let range =
            self.corner_offsets[w as usize] as usize..self.corner_offsets[w as usize + 1] as usize;
        let corners = &self.corners[range];
        rows.clear();
        rows.extend(corners.iter().map(|&(i, _)| *self.row(i)));
        let cells = |k: usize| corners[k].0;
        let m = rows.len();
        // Negative: counter-clockwise seen from outside, with the reference beneath.
        let ccw = |a: usize, b: usize, c: usize| reference.orient(&rows[a], &rows[b], &rows[c]);
        if ccw(0, 1, 2) != Sign::Negative {
            flaws.report(
                FlawKind::Vertex,
                format!(
                    "vertex {w}: its cells {}, {}, {} do not run counter-clockwise around it \
                     (seen from outside); the cells or the vertex lists are wrong",
                    cells(0),
                    cells(1),
                    cells(2)
                ),
            );
            return false;
        }
        for k in 3..m {
            match orient4(&rows[0], &rows[1], &rows[2], &rows[k]) {
                Sign::Zero => {}
                side => {
                    let how = if side == Sign::Negative {
                        "beats the other caps there"
                    } else {
                        "is farther than the other caps there"
                    };
                    flaws.report(
                        FlawKind::Vertex,
                        format!(
                            "vertex {w}: cells {}, {}, {} meet at one direction but cap {} {how}: \
                             the cells around vertex {w} do not meet at one point",
                            cells(0),
                            cells(1),
                            cells(2),
                            cells(k)
                        ),
                    );
                    return false;
                }
            }
        }
        if m > 3 {
            let convex = (0..m).all(|k| ccw((k + m - 1) % m, k, (k + 1) % m) == Sign::Negative)
                && (3..m).all(|k| ccw(0, 1, k) == Sign::Negative)
                && (2..m - 1).all(|k| ccw(0, k, k + 1) == Sign::Negative);
            if !convex {
                flaws.report(
                    FlawKind::Vertex,
                    format!(
                        "vertex {w}: its cells ({}) are not in counter-clockwise order around it",
                        self.corner_list(w)
                    ),
                );
                return false;
            }
        }
        match plane_normal(&rows[0], &rows[1], &rows[2]) {
            Some(exact) => {
                self.check_coordinates(w, exact, flaws);
                true
            }
            None => unreachable!("bug: a strictly oriented triple has collinear dual points"),
        }
    }

    /// The edge between two vertices is strictly convex: a corner of each vertex off the edge
    /// is strictly beneath the other's plane. Coplanar means a zero-length edge.
    fn check_edge_convex(&self, edge: &Edge, flaws: &mut Flaws) {
        let Some([a, b]) = edge.vertices else { return };
        for (from, to) in [(a, b), (b, a)] {
            let [p, q, r] = self.plane_rows(from);
            let Some(x) = self
                .corner_cells(to)
                .find(|&c| c != edge.cells[0] && c != edge.cells[1])
            else {
                return;
            };
            match orient4(&p, &q, &r, self.row(x)) {
                Sign::Positive => {}
                Sign::Zero => {
                    flaws.report(
                        FlawKind::Edge,
                        format!(
                            "edge {}-{} from vertex {a} to vertex {b} has length zero: the cells \
                             of both vertices meet at one direction, so they are one vertex \
                             (merge vertices {a} and {b})",
                            edge.cells[0], edge.cells[1]
                        ),
                    );
                    return;
                }
                Sign::Negative => {
                    flaws.report(
                        FlawKind::Vertex,
                        format!(
                            "vertex {from}: cap {x} (a cell of the neighbouring vertex {to}) \
                             beats its cells ({}) there; the diagram is not convex at the edge \
                             {}-{}",
                            self.corner_list(from),
                            edge.cells[0],
                            edge.cells[1]
                        ),
                    );
                    return;
                }
            }
        }
    }

    /// The neighbours of cell `i` wind exactly once around it, counter-clockwise.
    fn check_link(&self, i: u32, reference: &InteriorReference, flaws: &mut Flaws) {
        let neighbors = self.claim.neighbors_of(i);
        let m = neighbors.len();
        let centre = *self.row(i);
        let row = |k: usize| self.row(neighbors[k % m]);
        // Positive: the step from a to b turns counter-clockwise around the cell (seen from
        // outside), by less than a half turn.
        // det [centre; a; v; b] = det [a; b; v; centre]: one edge test against the fixed centre.
        let line = reference.line(&centre);
        let step = |a: &Row, b: &Row| line.orient(a, b).reversed();
        // The angle class of neighbour k from neighbour 0: 0 (the same direction), 1 (less
        // than a half turn), 2 (a half turn), 3 (more).
        let class = |k: usize| -> Option<u8> {
            if k % m == 0 {
                return Some(0);
            }
            match step(row(0), row(k)) {
                Sign::Positive => Some(1),
                Sign::Negative => Some(3),
                Sign::Zero => match step(row(1), row(k)) {
                    Sign::Positive => Some(2),
                    Sign::Negative => Some(0),
                    Sign::Zero => None,
                },
            }
        };
        let mut wraps = 0;
        let mut previous = 0u8;
        for k in 0..m {
            if step(row(k), row(k + 1)) != Sign::Positive {
                flaws.report(
                    FlawKind::Cell,
                    format!(
                        "cell {i}: its neighbours {} and {} are not in counter-clockwise order \
                         around it",
                        neighbors[k],
                        neighbors[(k + 1) % m]
                    ),
                );
                return;
            }
            let Some(next) = class(k + 1) else {
                flaws.report(
                    FlawKind::Cell,
                    format!(
                        "cell {i}: its neighbours {} and {} lie in one direction from it",
                        neighbors[1],
                        neighbors[(k + 1) % m]
                    ),
                );
                return;
            };
            if next < previous || next == 0 {
                wraps += 1;
            }
            previous = next;
        }
        if wraps != 1 {
            flaws.report(
                FlawKind::Cell,
                format!(
                    "cell {i}: its neighbours wind {wraps} times around it, not once (the \
                     cell overlaps itself)"
                ),
            );
        }
    }

    /// Every cap with an empty cell that is no duplicate has its dual point inside or on the
    /// certified polytope: beneath or on the facet whose cone from the reference holds it.
    fn check_hidden(&mut self, reference: &InteriorReference) {
        let distinct: Vec<u32> = (0..self.owner.len() as u32)
            .filter(|&k| self.distinct(k))
            .collect();
        // Walks start at a vertex of the nearest non-empty cell before them in a spatial order.
        let order = if self.spatial {
            distinct
        } else {
            hilbert_order(&distinct, |k| {
                let row = self.row(k);
                [row[0], row[1], row[2]]
            })
        };
        let order = &order;
        self.counts.hidden += self.in_parallel(order.len(), |this, range, flaws| {
            let before = order[..range.start].iter().rev();
            let mut last = before
                .map(|&k| this.claim.vertices_of(k))
                .find(|vertices| !vertices.is_empty())
                .map_or(0, |vertices| vertices[0]);
            let mut hidden = 0;
            for &k in &order[range] {
                if this.claim.nonempty[k as usize] {
                    last = this.claim.vertices_of(k)[0];
                    continue;
                }
                let Some(facet) = this.facet_above(k, last, reference) else {
                    flaws.report(
                        FlawKind::Covering,
                        format!("the search for the vertex above cap {k} did not end"),
                    );
                    return hidden;
                };
                last = facet;
                let [p0, p1, p2] = this.plane_rows(facet);
                if orient4(&p0, &p1, &p2, this.row(k)) == Sign::Negative {
                    flaws.report(
                        FlawKind::Hidden,
                        format!(
                            "cap {k} has no cell, but at vertex {facet} it beats that vertex's \
                             cells ({}): it owns a region there",
                            this.corner_list(facet)
                        ),
                    );
                } else {
                    hidden += 1;
                }
            }
            hidden
        });
    }

    /// The certified facet whose cone from the reference holds the dual point of row `k`, by a
    /// walk from facet `start`; `None` when the walk visits more steps than there are facets.
    fn facet_above(&self, k: u32, start: u32, reference: &InteriorReference) -> Option<u32> {
        let line = reference.line(self.row(k));
        let mut facet = start;
        'walk: for _ in 0..=self.claim.vertices.len() {
            let range = self.corner_offsets[facet as usize] as usize
                ..self.corner_offsets[facet as usize + 1] as usize;
            let corners = &self.corners[range];
            let m = corners.len();
            for e in 0..m {
                let (a, b) = (corners[e].0, corners[(e + 1) % m].0);
                if line.orient(self.row(a), self.row(b)) == Sign::Positive {
                    let (cell, index) = corners[e];
                    let vertices = self.claim.vertices_of(cell);
                    facet = vertices[(index as usize + vertices.len() - 1) % vertices.len()];
                    continue 'walk;
                }
            }
            return Some(facet);
        }
        None
    }
}

/// Endpoints of an edge in words.
fn endpoints(vertices: Option<[u32; 2]>) -> String {
    match vertices {
        Some([a, b]) => format!("{a} to {b}"),
        None => "none (a full circle)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::RadiusUnit;
    use crate::Method;

    /// Seeded caps: centres from a simple generator, radii up to `largest` radians.
    fn caps(seed: u64, n: usize, largest: f64) -> Vec<Cap> {
        let mut state = seed;
        let mut next =
            || (crate::planes::splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
        (0..n)
            .map(|_| {
                let centre = [next() - 0.5, next() - 0.5, next() - 0.5];
                Cap::from_vector(centre, next() * largest, RadiusUnit::Radians).unwrap()
            })
            .collect()
    }

    /// Both numberings give the same verdict and counts, on correct claims and on corrupted
    /// ones (a moved vertex, a dropped cell, swapped neighbours, a flipped edge list entry).
    #[test]
    fn the_spatial_order_changes_no_verdict() {
        for (seed, largest) in [(1, 0.0), (2, 0.3), (3, 1.4)] {
            let caps = caps(seed, 500, largest);
            let diagram = crate::diagram(&caps, Method::Hull).unwrap();
            let claim = ClaimedDiagram::from(&diagram);
            let mut corrupted = vec![claim.clone()];
            let mut moved = claim.clone();
            moved.vertices[3][1] += 1e-3;
            corrupted.push(moved);
            let mut dropped = claim.clone();
            let first = dropped.nonempty.iter().position(|&b| b).unwrap();
            dropped.nonempty[first] = false;
            corrupted.push(dropped);
            let mut swapped = claim.clone();
            swapped.cell_neighbors.swap(0, 1);
            corrupted.push(swapped);
            let mut reversed = claim.clone();
            reversed.edges[0].cells.reverse();
            corrupted.push(reversed);
            for (k, c) in corrupted.iter().enumerate() {
                let direct = c.certify_with(&caps, DEFAULT_TOLERANCE, usize::MAX);
                let spatial = c.certify_with(&caps, DEFAULT_TOLERANCE, 0);
                assert_same_verdict(
                    &direct,
                    &spatial,
                    k == 0,
                    &format!("seed {seed}, claim {k}"),
                );
                // The spatial run itself (before any fallback) agrees on the verdict.
                let planes = Planes::new(&caps);
                let owner = owner_table(&planes);
                if let Some((claim, rows, owner)) = c.in_spatial_order(&planes, &owner) {
                    let alone = Checker::new(&claim, rows, owner, DEFAULT_TOLERANCE, true).run();
                    assert_eq!(alone.is_certified(), k == 0, "seed {seed}, claim {k}");
                    assert_eq!(alone.counts.hidden, direct.counts.hidden);
                } else {
                    assert_eq!(k, 4, "only the reversed edge is refused");
                }
            }
        }
    }

    /// Both certificates have the verdict `certified`, and the same counts and messages.
    fn assert_same_verdict(first: &Certificate, second: &Certificate, certified: bool, case: &str) {
        assert_eq!(first.is_certified(), certified, "{case}");
        assert_eq!(second.is_certified(), certified, "{case}");
        assert_eq!(first.counts, second.counts, "{case}");
        assert_eq!(first.violations(), second.violations(), "{case}");
    }

    /// A diagram checked as stored gives the verdict, counts and messages of the same diagram
    /// checked as given, on correct diagrams and on corrupted ones (a moved vertex, a dropped
    /// cell, swapped neighbours, an edge with its cells reversed, other caps).
    #[test]
    fn the_stored_order_changes_no_verdict() {
        for (seed, largest) in [(1, 0.0), (2, 0.3), (3, 1.4)] {
            let caps = caps(seed, 500, largest);
            let diagram = crate::diagram(&caps, Method::Hull).unwrap();
            let mut other_caps = caps.clone();
            // Cap 7 grown to nearly a hemisphere: its cell is then far larger.
            other_caps[7] =
                Cap::from_vector(caps[7].direction(), 1.55, RadiusUnit::Radians).unwrap();
            let mut cases = vec![(diagram.clone(), &caps)];
            let mut moved = diagram.clone();
            moved.vertices[3][1] += 1e-3;
            cases.push((moved, &caps));
            let mut dropped = diagram.clone();
            let first = dropped.nonempty.iter().position(|&b| b).unwrap();
            dropped.nonempty[first] = false;
            cases.push((dropped, &caps));
            let mut swapped = diagram.clone();
            swapped.cell_neighbors.swap(0, 1);
            cases.push((swapped, &caps));
            let mut reversed = diagram.clone();
            reversed.edges[0].cells.reverse();
            cases.push((reversed, &caps));
            cases.push((diagram.clone(), &other_caps));
            for (k, (d, caps)) in cases.iter().enumerate() {
                let given =
                    ClaimedDiagram::from(d).certify_with(caps, DEFAULT_TOLERANCE, usize::MAX);
                let stored = d.certify_with(caps, 0);
                assert_same_verdict(&given, &stored, k == 0, &format!("seed {seed}, case {k}"));
                // The stored run itself (before any fallback) agrees on the verdict.
                let planes = Planes::new(caps);
                let owner = owner_table(&planes);
                if let Some((claim, rows, owner)) = d.claim_as_stored(&planes, &owner) {
                    let alone = Checker::new(&claim, rows, owner, DEFAULT_TOLERANCE, true).run();
                    assert_eq!(alone.is_certified(), k == 0, "seed {seed}, case {k}");
                    assert_eq!(alone.counts.hidden, given.counts.hidden);
                } else {
                    assert_eq!(k, 4, "only the reversed edge is refused");
                }
            }
        }
    }
}
