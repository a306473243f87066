//! The diagram type shared by both construction algorithms.
//!
//! A [`Diagram`] is built only through [`build`] from a [`DualComplex`], the face structure of
//! the hull of the dual points that either algorithm reports. Its invariants (checked by
//! [`Diagram::validate`]):
//!
//! - cell `i` is `None` (empty) unless `P_i*` is a vertex of conv(G*) and row `i` is no
//!   duplicate; a non-empty cell lists its vertices counter-clockwise seen from outside the
//!   sphere, and `neighbors[k]` is the generator across the edge from `vertices[k]` to
//!   `vertices[k + 1]` (cyclically);
//! - `edges` holds one entry per pair of cells sharing a boundary arc, sorted by `cells`, with
//!   `cells[0] < cells[1]`; its `vertices` `[a, b]` run counter-clockwise around `cells[0]`
//!   (`None` for a full great circle); the bisector normal `normalize(P_i* - P_j*)`, for
//!   `cells = [i, j]`, points into `cells[0]`'s side;
//! - cell areas (steradians) sum to 4 pi.

mod builder;
mod certify;
mod compare;
mod validate;

pub use builder::{build, DualComplex, FacetComplex};
pub use certify::{
    Certificate, CertifiedCounts, ClaimedDiagram, Flaw, FlawKind, DEFAULT_TOLERANCE,
};
pub use compare::{compare, Difference};
pub use validate::Violation;

use crate::planes::Planes;
use crate::predicates::Row;

/// Which algorithm built a diagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Algorithm 1: clipping a polytope by the half-spaces `H(c_i)`.
    Clip,
    /// Algorithm 2: the convex hull of the dual points.
    Hull,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Clip => "clip",
            Method::Hull => "hull",
        }
    }
}

/// An edge of the diagram: an arc of the bisector great circle of two cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// The two cells, `cells[0] < cells[1]`.
    pub cells: [u32; 2],
    /// Endpoints, counter-clockwise around `cells[0]`; `None` for a full great circle.
    pub vertices: Option<[u32; 2]>,
}

/// A borrowed non-empty cell.
#[derive(Clone, Copy, Debug)]
pub struct Cell<'a> {
    /// Vertex indices, counter-clockwise seen from outside.
    pub vertices: &'a [u32],
    /// `neighbors[k]` lies across the edge from `vertices[k]` to `vertices[k + 1]`.
    pub neighbors: &'a [u32],
    /// Area in steradians.
    pub area: f64,
}

/// The spherical Laguerre Voronoi diagram of a set of caps, with its Laguerre Delaunay edges.
#[derive(Clone, Debug)]
pub struct Diagram {
    method: Method,
    planes: Planes,
    vertices: Vec<[f64; 3]>,
    /// Where cell `i` is stored: the tables below are indexed by position `p =
    /// cell_position[i]`, a permutation of the generators. The builder stores cells in the
    /// order it walks them (spatially coherent), so that it writes them sequentially.
    cell_position: Vec<u32>,
    /// The cell at position `p` owns `cell_vertices[cell_offsets[p]..cell_offsets[p + 1]]`.
    cell_offsets: Vec<u32>,
    cell_vertices: Vec<u32>,
    /// The cell at position `p` owns
    /// `cell_neighbors[neighbor_offsets[p]..neighbor_offsets[p + 1]]`: the same ranges as
    /// `cell_offsets`, except for a hemisphere (no vertex, one neighbour).
    neighbor_offsets: Vec<u32>,
    cell_neighbors: Vec<u32>,
    /// Area of the cell at position `p`.
    cell_area: Vec<f64>,
    /// Whether cell `i` (by generator) is non-empty.
    nonempty: Vec<bool>,
    edges: Vec<Edge>,
}

impl Diagram {
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of input rows (generators, duplicates included).
    pub fn len(&self) -> usize {
        self.nonempty.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nonempty.is_empty()
    }

    /// The planes the diagram was built from (with duplicates).
    pub fn planes(&self) -> &Planes {
        &self.planes
    }

    /// The plane `h_i = (c_i, cos r_i)` of generator `i`.
    pub fn plane(&self, i: u32) -> &Row {
        self.planes.row(i)
    }

    /// Voronoi vertices (unit vectors, rounded).
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Cell `i`, or `None` when region `i` is empty.
    pub fn cell(&self, i: u32) -> Option<Cell<'_>> {
        if !self.nonempty[i as usize] {
            return None;
        }
        let p = self.cell_position[i as usize] as usize;
        let range = self.cell_offsets[p] as usize..self.cell_offsets[p + 1] as usize;
        Some(Cell {
            vertices: &self.cell_vertices[range],
            neighbors: self.neighbors(i),
            area: self.cell_area[p],
        })
    }

    /// The generators whose cells share an edge with cell `i` (empty slice for empty cells).
    pub fn neighbors(&self, i: u32) -> &[u32] {
        let p = self.cell_position[i as usize] as usize;
        &self.cell_neighbors
            [self.neighbor_offsets[p] as usize..self.neighbor_offsets[p + 1] as usize]
    }

    /// Number of non-empty cells.
    pub fn nonempty_count(&self) -> usize {
        self.nonempty.iter().filter(|&&b| b).count()
    }

    /// The edges, sorted by their cells.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The unit normal of an edge's great circle, pointing into `cells[0]`'s side:
    /// `normalize(P_i* - P_j*)`, evaluated as `c_i t_j - c_j t_i` (the same direction) with an
    /// error-free product per entry, so it stays accurate when the two dual points are close.
    pub fn edge_normal(&self, edge: &Edge) -> [f64; 3] {
        let d = bisector_normal(self.plane(edge.cells[0]), self.plane(edge.cells[1]));
        crate::cap::normalise(d).unwrap_or([0.0, 0.0, 0.0])
    }

    /// Laguerre Delaunay edges: pairs `i < j` of cells sharing an edge, sorted.
    pub fn delaunay(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.edges.iter().map(|e| e.cells)
    }

    /// `[k, i]` for every row `k` repeating an earlier row `i` that owns the cell.
    pub fn duplicates(&self) -> Vec<[u32; 2]> {
        self.planes.duplicates()
    }

    /// For every vertex, the generators of the cells around it, sorted.
    pub fn vertex_cells(&self) -> Vec<Vec<u32>> {
        let mut around = vec![Vec::new(); self.vertices.len()];
        for i in 0..self.len() as u32 {
            if let Some(cell) = self.cell(i) {
                for &v in cell.vertices {
                    around[v as usize].push(i);
                }
            }
        }
        around
    }
}

/// `c_a t_b - c_b t_a`, a normal of the bisector great circle of two cells pointing into `a`'s
/// side (the direction of `P_a* - P_b*`), each entry to within about 1.5 ulp of its exact value
/// however close the two rows are.
pub(crate) fn bisector_normal(a: &Row, b: &Row) -> [f64; 3] {
    [0, 1, 2].map(|k| difference_of_products(a[k], b[3], b[k], a[3]))
}

/// `a b - c d` to within about 1.5 ulp (Kahan's algorithm with fused multiply-adds).
pub(crate) fn difference_of_products(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let cd = c * d;
    let error = c.mul_add(-d, cd);
    a.mul_add(b, -cd) + error
}
