//! The invariant checker every test runs on every diagram ([`Diagram::validate`]).
//!
//! Two kinds of checks, kept apart:
//!
//! - **combinatorial** (exact, no tolerance): index ranges, empty cells exactly where they must
//!   be, neighbours symmetric across the same edge with reversed endpoints, the edge list equal
//!   to the edges the cells imply (sorted, unique, `cells[0] < cells[1]`), vertex degrees, and
//!   Euler's relation;
//! - **geometric** (floating checks of the rounded output, with the tolerances stated at their
//!   constants): unit vertices, positive areas summing to 4 pi, every edge on its bisector great
//!   circle with its normal pointing into `cells[0]`, and every cell locally convex and
//!   counter-clockwise.
//!
//! Everything is O(n log n) (one sort of the half-edges), so it runs on million-cap diagrams.

use super::{Diagram, Edge};
use crate::vector::{cross, dot};
use std::cmp::Ordering;
use std::f64::consts::PI;
use std::fmt;

/// One broken invariant, naming the part of the diagram it concerns.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Violation {
    /// The storage itself is inconsistent (lengths, offsets, indices out of range); the other
    /// checks are skipped when one of these is found.
    Storage(String),
    /// Cell (generator) `cell` is wrong.
    Cell {
        /// The cell.
        cell: u32,
        /// What is wrong.
        problem: String,
    },
    /// The edge between `cells` (or the pair of cells said to share one) is wrong.
    Edge {
        /// The two cells.
        cells: [u32; 2],
        /// What is wrong.
        problem: String,
    },
    /// Vertex `vertex` is wrong.
    Vertex {
        /// The vertex id.
        vertex: u32,
        /// What is wrong.
        problem: String,
    },
    /// A property of the whole diagram (Euler's relation, total area) fails.
    Global(String),
    /// More violations of the kind `kind` were found than are listed.
    Omitted {
        /// The kind: `storage`, `cell`, `edge`, `vertex` or `global`.
        kind: &'static str,
        /// How many more.
        count: usize,
    },
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Violation::Storage(problem) => write!(f, "storage: {problem}"),
            Violation::Cell { cell, problem } => write!(f, "cell {cell}: {problem}"),
            Violation::Edge { cells, problem } => {
                write!(f, "edge {}-{}: {problem}", cells[0], cells[1])
            }
            Violation::Vertex { vertex, problem } => write!(f, "vertex {vertex}: {problem}"),
            Violation::Global(problem) => write!(f, "diagram: {problem}"),
            Violation::Omitted { kind, count } => {
                write!(f, "... and {count} more {kind} violations")
            }
        }
    }
}

/// At most this many violations of each kind are listed; the rest are counted.
const LISTED_PER_KIND: usize = 20;

/// `| |v| - 1 |` allowed for a vertex: `normalise` leaves a few ulps.
const UNIT_TOLERANCE: f64 = 1e-12;

/// Allowed `|sum of areas - 4 pi|`: every cell's fan of triangles is rounded independently, a
/// few ulps of 4 pi per vertex and per cell; `n` scales it.
const AREA_SUM_TOLERANCE_PER_CELL: f64 = 1e-13;
const AREA_SUM_TOLERANCE: f64 = 1e-9;

/// Allowed distance (as a sine) of an edge endpoint from the edge's great circle, and of a
/// vertex on the wrong side of a neighbouring edge of its own cell. The vertices are rounded
/// unit vectors and the normals are rounded differences of rounded dual points; on inputs
/// whose dual points are close (tiny regions) their directions carry much larger errors, and
/// this check reports them.
const SIDE_TOLERANCE: f64 = 1e-9;

/// Collects violations, at most [`LISTED_PER_KIND`] of each kind.
#[derive(Default)]
struct Report {
    listed: Vec<Violation>,
    omitted: [usize; 5],
}

impl Report {
    fn push(&mut self, violation: Violation) {
        let kind = kind_index(&violation);
        let listed_of_kind = self.listed.iter().filter(|v| kind_index(v) == kind).count();
        if listed_of_kind < LISTED_PER_KIND {
            self.listed.push(violation);
        } else {
            self.omitted[kind] += 1;
        }
    }

    fn storage(&mut self, problem: String) {
        self.push(Violation::Storage(problem));
    }

    fn cell(&mut self, cell: u32, problem: String) {
        self.push(Violation::Cell { cell, problem });
    }

    fn edge(&mut self, cells: [u32; 2], problem: String) {
        self.push(Violation::Edge { cells, problem });
    }

    fn vertex(&mut self, vertex: u32, problem: String) {
        self.push(Violation::Vertex { vertex, problem });
    }

    fn global(&mut self, problem: String) {
        self.push(Violation::Global(problem));
    }

    fn is_clean(&self) -> bool {
        self.listed.is_empty()
    }

    fn finish(mut self) -> Result<(), Vec<Violation>> {
        for (kind, &count) in KIND_NAMES.iter().zip(&self.omitted) {
            if count > 0 {
                self.listed.push(Violation::Omitted { kind, count });
            }
        }
        if self.listed.is_empty() {
            Ok(())
        } else {
            Err(self.listed)
        }
    }
}

const KIND_NAMES: [&str; 5] = ["storage", "cell", "edge", "vertex", "global"];

fn kind_index(violation: &Violation) -> usize {
    match violation {
        Violation::Storage(_) => 0,
        Violation::Cell { .. } => 1,
        Violation::Edge { .. } => 2,
        Violation::Vertex { .. } => 3,
        Violation::Global(_) | Violation::Omitted { .. } => 4,
    }
}

/// One side of an edge as a cell sees it: the pair `lo < hi`, the endpoints oriented
/// counter-clockwise around `lo` (reversed when seen from `hi`), and which side reported it.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct HalfEdge {
    cells: [u32; 2],
    from_hi: bool,
    vertices: Option<[u32; 2]>,
}

impl Diagram {
    /// Check the invariants of `papers/diagram.md` (section 3) and of the [`Diagram`]
    /// documentation; returns the violations found (at most a few of each kind, then a count),
    /// or `Ok` when there are none. O(n log n). A diagram built by [`crate::diagram()`] always
    /// passes; this is the check the tests run on every diagram.
    pub fn validate(&self) -> Result<(), Vec<Violation>> {
        let mut report = Report::default();
        self.check_storage(&mut report);
        if !report.is_clean() {
            return report.finish();
        }
        self.check_cells(&mut report);
        self.check_edges(&mut report);
        self.check_vertex_degrees(&mut report);
        self.check_euler(&mut report);
        self.check_geometry(&mut report);
        report.finish()
    }

    /// Lengths, offsets and index ranges: after this, every index can be followed.
    fn check_storage(&self, report: &mut Report) {
        let n = self.nonempty.len();
        let vertex_count = self.vertices.len();
        if n == 0 {
            report.storage("no generators".into());
        }
        if self.planes.len() != n || self.cell_area.len() != n {
            report.storage(format!(
                "{n} cells but {} planes and {} areas",
                self.planes.len(),
                self.cell_area.len()
            ));
        }
        let offsets_fit = |offsets: &[u32], len: usize| {
            offsets.len() == n + 1
                && offsets.first() == Some(&0)
                && offsets.last().map(|&o| o as usize) == Some(len)
                && offsets.windows(2).all(|w| w[0] <= w[1])
        };
        let mut positions = self.cell_position.clone();
        positions.sort_unstable();
        if positions.len() != n || positions.iter().enumerate().any(|(k, &p)| p as usize != k) {
            report.storage(format!(
                "cell positions are not a permutation of the {n} generators"
            ));
            return;
        }
        if !offsets_fit(&self.cell_offsets, self.cell_vertices.len())
            || !offsets_fit(&self.neighbor_offsets, self.cell_neighbors.len())
        {
            report.storage(format!(
                "cell or neighbour offsets are not {} non-decreasing values from 0 to the \
                 number of entries ({} vertex entries, {} neighbour entries)",
                n + 1,
                self.cell_vertices.len(),
                self.cell_neighbors.len()
            ));
            return;
        }
        for i in 0..n {
            let p = self.cell_position[i] as usize;
            let range = self.cell_offsets[p] as usize..self.cell_offsets[p + 1] as usize;
            if !self.nonempty[i] && !range.is_empty() {
                report.cell(i as u32, "empty but has vertices".into());
            }
            for &v in &self.cell_vertices[range.clone()] {
                if v as usize >= vertex_count {
                    report.cell(
                        i as u32,
                        format!("vertex {v} out of range ({vertex_count})"),
                    );
                }
            }
            let neighbor_range =
                self.neighbor_offsets[p] as usize..self.neighbor_offsets[p + 1] as usize;
            if !self.nonempty[i] && !neighbor_range.is_empty() {
                report.cell(i as u32, "empty but has neighbours".into());
            }
            for &j in &self.cell_neighbors[neighbor_range] {
                if j as usize >= n {
                    report.cell(i as u32, format!("neighbour {j} out of range ({n})"));
                }
            }
        }
        for edge in &self.edges {
            if edge.cells.iter().any(|&c| c as usize >= n) {
                report.edge(edge.cells, format!("cell out of range ({n})"));
            }
            if let Some(ends) = edge.vertices {
                if ends.iter().any(|&v| v as usize >= vertex_count) {
                    report.edge(edge.cells, format!("vertex out of range ({vertex_count})"));
                }
            }
        }
        if !matches!(vertex_count, 0 | 2) && vertex_count < 4 {
            report.storage(format!(
                "{vertex_count} vertices: a diagram has none (one or two dual points), two \
                 (flat hull) or at least four (full-dimensional hull)"
            ));
        }
    }

    /// Per non-empty cell: no duplicate owns a cell; vertex and neighbour lists distinct, of
    /// the length the hull's dimension implies, naming non-empty cells other than itself.
    fn check_cells(&self, report: &mut Report) {
        let vertex_count = self.vertices.len();
        let mut nonempty = 0usize;
        let mut seen_vertex = vec![u32::MAX; vertex_count];
        let mut seen_neighbor = vec![u32::MAX; self.len()];
        for i in 0..self.len() as u32 {
            let Some(cell) = self.cell(i) else { continue };
            nonempty += 1;
            let owner = self.planes.owner(i);
            if owner != i {
                report.cell(i, format!("duplicate of row {owner} but not empty"));
            }
            let m = cell.vertices.len();
            let expected = match vertex_count {
                0 => m == 0,
                2 => m == 2,
                _ => m >= 3,
            };
            if !expected {
                report.cell(
                    i,
                    format!("{m} vertices in a diagram with {vertex_count} vertices"),
                );
            }
            for &v in cell.vertices {
                if seen_vertex[v as usize] == i {
                    report.cell(i, format!("vertex {v} listed twice"));
                }
                seen_vertex[v as usize] = i;
            }
            for &j in self.neighbors(i) {
                if j == i {
                    report.cell(i, "is its own neighbour".into());
                } else if self.cell(j).is_none() {
                    report.cell(i, format!("neighbour {j} is an empty cell"));
                }
                if seen_neighbor[j as usize] == i {
                    report.cell(i, format!("neighbour {j} listed twice"));
                }
                seen_neighbor[j as usize] = i;
            }
        }
        if nonempty == 0 {
            report.global("no non-empty cell".into());
        }
    }

    /// The half-edges the cells imply, sorted by pair.
    fn half_edges(&self) -> Vec<HalfEdge> {
        let mut halves = Vec::with_capacity(self.cell_neighbors.len());
        for i in 0..self.len() as u32 {
            let Some(cell) = self.cell(i) else { continue };
            let neighbors = self.neighbors(i);
            let m = cell.vertices.len();
            for (k, &j) in neighbors.iter().enumerate() {
                let ends = (m > 0).then(|| [cell.vertices[k], cell.vertices[(k + 1) % m]]);
                halves.push(if i < j {
                    HalfEdge {
                        cells: [i, j],
                        from_hi: false,
                        vertices: ends,
                    }
                } else {
                    HalfEdge {
                        cells: [j, i],
                        from_hi: true,
                        vertices: ends.map(|[a, b]| [b, a]),
                    }
                });
            }
        }
        halves.sort_unstable();
        halves
    }

    /// Neighbours symmetric across the same edge with reversed endpoints, and `edges` exactly
    /// the edges so implied: sorted, unique, `cells[0] < cells[1]`.
    fn check_edges(&self, report: &mut Report) {
        let halves = self.half_edges();
        let mut implied: Vec<Edge> = Vec::with_capacity(halves.len() / 2);
        let mut k = 0;
        while k < halves.len() {
            let pair = halves[k].cells;
            let end = halves[k..]
                .iter()
                .position(|h| h.cells != pair)
                .map_or(halves.len(), |p| k + p);
            let group = &halves[k..end];
            match group {
                [low, high] if !low.from_hi && high.from_hi => {
                    if low.vertices != high.vertices {
                        report.edge(
                            pair,
                            format!(
                                "cell {} sees endpoints {:?}, cell {} sees {:?} (reversed)",
                                pair[0], low.vertices, pair[1], high.vertices
                            ),
                        );
                    }
                    implied.push(Edge {
                        cells: pair,
                        vertices: low.vertices,
                    });
                }
                [one] => report.edge(
                    pair,
                    format!(
                        "cell {} lists cell {} as a neighbour, not the other way round",
                        pair[usize::from(one.from_hi)],
                        pair[usize::from(!one.from_hi)]
                    ),
                ),
                _ => report.edge(
                    pair,
                    format!("the two cells share {} half-edges", group.len()),
                ),
            }
            k = end;
        }

        for w in self.edges.windows(2) {
            if w[0].cells >= w[1].cells {
                report.edge(
                    w[1].cells,
                    format!("edges not sorted and unique (after {:?})", w[0].cells),
                );
            }
        }
        let (mut a, mut b) = (0, 0);
        while a < self.edges.len() && b < implied.len() {
            let (stored, wanted) = (&self.edges[a], &implied[b]);
            match stored.cells.cmp(&wanted.cells) {
                Ordering::Equal => {
                    if stored.vertices != wanted.vertices {
                        report.edge(
                            stored.cells,
                            format!(
                                "stored endpoints {:?}, the cells imply {:?}",
                                stored.vertices, wanted.vertices
                            ),
                        );
                    }
                    a += 1;
                    b += 1;
                }
                Ordering::Less => {
                    report_unexpected_edge(stored, report);
                    a += 1;
                }
                Ordering::Greater => {
                    report.edge(
                        wanted.cells,
                        "the cells share it but it is not stored".into(),
                    );
                    b += 1;
                }
            }
        }
        for stored in &self.edges[a..] {
            report_unexpected_edge(stored, report);
        }
        for wanted in &implied[b..] {
            report.edge(
                wanted.cells,
                "the cells share it but it is not stored".into(),
            );
        }
    }

    /// Every vertex is a corner of at least three cells (a hull facet has at least three
    /// corners; in the flat case each of the two vertices is a corner of every lune).
    fn check_vertex_degrees(&self, report: &mut Report) {
        let mut degree = vec![0u32; self.vertices.len()];
        for &v in &self.cell_vertices {
            degree[v as usize] += 1;
        }
        for (v, &d) in degree.iter().enumerate() {
            if d < 3 {
                report.vertex(v as u32, format!("degree {d} (at least 3 required)"));
            }
        }
    }

    /// V - E + F = 2 over the non-empty cells when there are vertices; without vertices the
    /// diagram is one cell (no edge) or two hemispheres (one full great circle).
    fn check_euler(&self, report: &mut Report) {
        let (v, e, f) = (self.vertices.len(), self.edges.len(), self.nonempty_count());
        let holds = if v == 0 {
            (e, f) == (0, 1) || (e, f) == (1, 2)
        } else {
            v + f == e + 2
        };
        if !holds {
            report.global(format!("Euler's relation fails: V = {v}, E = {e}, F = {f}"));
        }
        let full_circles = self.edges.iter().filter(|e| e.vertices.is_none()).count();
        if full_circles != 0 && v != 0 {
            report.global(format!(
                "{full_circles} full-circle edges in a diagram with {v} vertices"
            ));
        }
    }

    /// Floating checks of the rounded geometry (see the tolerances' comments).
    fn check_geometry(&self, report: &mut Report) {
        for (v, p) in self.vertices.iter().enumerate() {
            let length = dot(*p, *p).sqrt();
            if !at_most((length - 1.0).abs(), UNIT_TOLERANCE) {
                report.vertex(v as u32, format!("length {length}, not 1"));
            }
        }

        let mut total = 0.0;
        for i in 0..self.len() as u32 {
            let Some(cell) = self.cell(i) else { continue };
            // A cell's area comes from rounded vertices: a sliver may round to zero, never below.
            if !(cell.area >= 0.0 && cell.area.is_finite()) {
                report.cell(i, format!("area {} is negative or not finite", cell.area));
            }
            total += cell.area;
            self.check_cell_convex(i, report);
        }
        let tolerance =
            AREA_SUM_TOLERANCE + AREA_SUM_TOLERANCE_PER_CELL * self.nonempty_count() as f64;
        if !at_most((total - 4.0 * PI).abs(), tolerance) {
            report.global(format!("cell areas sum to {total}, not 4 pi"));
        }

        for edge in &self.edges {
            let normal = self.edge_normal(edge);
            if normal == [0.0; 3] {
                report.edge(edge.cells, "the two dual points coincide".into());
                continue;
            }
            let Some([a, b]) = edge.vertices else {
                continue;
            };
            let (pa, pb) = (self.vertices[a as usize], self.vertices[b as usize]);
            for (v, p) in [(a, pa), (b, pb)] {
                let off = dot(normal, p);
                if !at_most(off.abs(), SIDE_TOLERANCE) {
                    report.edge(
                        edge.cells,
                        format!("endpoint {v} is {off:e} off the bisector great circle"),
                    );
                }
            }
            // Walking from a to b with cells[0] on the left, the left normal is a x b.
            let left = cross(pa, pb);
            let length = dot(left, left).sqrt();
            if length > SIDE_TOLERANCE && dot(left, normal) <= 0.0 {
                report.edge(
                    edge.cells,
                    format!("runs clockwise around cell {}", edge.cells[0]),
                );
            }
        }
    }

    /// For each edge of a cell with at least three vertices, the vertex after the edge's end
    /// lies on the cell's side of the edge's great circle: locally convex, counter-clockwise.
    fn check_cell_convex(&self, i: u32, report: &mut Report) {
        let Some(cell) = self.cell(i) else { return };
        let m = cell.vertices.len();
        if m < 3 {
            return;
        }
        for k in 0..m {
            let j = cell.neighbors[k];
            let inward = self.edge_normal(&Edge {
                cells: [i, j],
                vertices: None,
            });
            let next = self.vertices[cell.vertices[(k + 2) % m] as usize];
            let side = dot(inward, next);
            if !at_most(-side, SIDE_TOLERANCE) {
                report.cell(
                    i,
                    format!(
                        "vertex {} lies {side:e} outside the edge to cell {j}",
                        cell.vertices[(k + 2) % m]
                    ),
                );
            }
        }
    }
}

/// A stored edge that no pair of cells implies.
fn report_unexpected_edge(stored: &Edge, report: &mut Report) {
    let problem = if stored.cells[0] >= stored.cells[1] {
        "stored with cells not increasing"
    } else {
        "stored but the cells do not list each other"
    };
    report.edge(stored.cells, problem.into());
}

/// `value <= bound`, false for NaN (so a NaN is always reported).
fn at_most(value: f64, bound: f64) -> bool {
    value <= bound
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::{Cap, RadiusUnit};
    use crate::diagram::{build, DualComplex, FacetComplex, Method};
    use crate::planes::Planes;

    /// The regular tetrahedron's diagram (faces worked out in `tests/builder.rs`).
    fn tetrahedron() -> Diagram {
        let caps: Vec<Cap> = [
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ]
        .into_iter()
        .map(|c| Cap::from_vector(c, 0.1, RadiusUnit::Radians).unwrap())
        .collect();
        let mut facets = FacetComplex::new((0..4).collect());
        facets.push_facet(&[0, 1, 2], &[1, 3, 2]);
        facets.push_facet(&[0, 3, 1], &[2, 3, 0]);
        facets.push_facet(&[0, 2, 3], &[0, 3, 1]);
        facets.push_facet(&[1, 3, 2], &[1, 2, 0]);
        build(
            Planes::new(&caps),
            DualComplex::Polytope(facets),
            Method::Hull,
        )
    }

    fn violations(diagram: &Diagram) -> Vec<String> {
        match diagram.validate() {
            Ok(()) => Vec::new(),
            Err(list) => list.iter().map(|v| v.to_string()).collect(),
        }
    }

    fn reports(diagram: &Diagram, needle: &str) {
        let found = violations(diagram);
        assert!(
            found.iter().any(|v| v.contains(needle)),
            "expected a violation containing {needle:?}, got {found:?}"
        );
    }

    #[test]
    fn the_tetrahedron_is_valid() {
        assert_eq!(violations(&tetrahedron()), Vec::<String>::new());
    }

    #[test]
    fn swapped_neighbours_break_symmetry() {
        let mut d = tetrahedron();
        d.cell_neighbors.swap(0, 1);
        reports(&d, "cell 0 sees endpoints");
    }

    #[test]
    fn a_missing_edge_is_reported() {
        let mut d = tetrahedron();
        d.edges.remove(2);
        reports(&d, "not stored");
    }

    #[test]
    fn unsorted_edges_are_reported() {
        let mut d = tetrahedron();
        d.edges.swap(0, 1);
        reports(&d, "not sorted");
    }

    #[test]
    fn a_reversed_cell_is_reported() {
        let mut d = tetrahedron();
        let range = d.cell_offsets[0] as usize..d.cell_offsets[1] as usize;
        d.cell_vertices[range].reverse();
        reports(&d, "cell 0");
    }

    #[test]
    fn bad_areas_are_reported() {
        let mut d = tetrahedron();
        d.cell_area[1] = -d.cell_area[1];
        reports(&d, "cell 1: area");
        reports(&d, "sum to");
        d.cell_area[1] = f64::NAN;
        reports(&d, "cell 1: area NaN");
    }

    #[test]
    fn a_moved_vertex_is_reported() {
        let mut d = tetrahedron();
        d.vertices[2] = d.vertices[2].map(|x| x * 1.01);
        reports(&d, "vertex 2: length");
        d.vertices[2] = d.vertices[3];
        reports(&d, "off the bisector");
    }

    #[test]
    fn an_empty_neighbour_is_reported() {
        let mut d = tetrahedron();
        d.nonempty[3] = false;
        reports(&d, "empty but has vertices");
    }

    #[test]
    fn an_out_of_range_index_stops_the_checks() {
        let mut d = tetrahedron();
        d.cell_vertices[0] = 99;
        assert_eq!(
            violations(&d),
            vec!["cell 0: vertex 99 out of range (4)".to_string()]
        );
    }
}
