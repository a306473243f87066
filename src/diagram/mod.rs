//! The diagram type shared by both construction algorithms, and the checks on it.
//!
//! A [`Diagram`] is built by [`crate::diagram()`]; inside the crate, only through `build` from
//! a `DualComplex`, the face structure of the hull of the dual points that either algorithm
//! reports. Its invariants (checked by [`Diagram::validate`]):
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
mod centroid;
mod certify;
mod compare;
mod validate;

pub(crate) use builder::{build, DualComplex, FacetComplex};
pub use certify::{
    Certificate, CertifiedCounts, ClaimedDiagram, Flaw, FlawKind, DEFAULT_TOLERANCE,
};
pub use compare::{compare, Difference};
pub use validate::Violation;

use crate::locate::Locator;
use crate::planes::Planes;
use crate::predicates::Row;
use crate::prefetch::prefetch;

/// Which algorithm builds a diagram. Both give the same diagram; `Hull` is usually faster.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[non_exhaustive]
pub enum Method {
    /// Algorithm 1: clipping a polytope by the half-spaces `H(c_i)`.
    Clip,
    /// Algorithm 2: the convex hull of the dual points.
    Hull,
}

impl Method {
    /// The lowercase name: `"clip"` or `"hull"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Clip => "clip",
            Method::Hull => "hull",
        }
    }
}

/// An edge of the diagram: an arc of the bisector great circle of two cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct Edge {
    /// The two cells, `cells[0] < cells[1]`.
    pub cells: [u32; 2],
    /// Endpoints, counter-clockwise around `cells[0]`; `None` for a full great circle.
    pub vertices: Option<[u32; 2]>,
}

impl Edge {
    /// The edge between `cells` (the smaller id first) with endpoints `vertices`,
    /// counter-clockwise around `cells[0]`, or `None` for a full great circle; for building a
    /// claimed diagram to certify.
    pub fn new(cells: [u32; 2], vertices: Option<[u32; 2]>) -> Edge {
        Edge { cells, vertices }
    }
}

/// A non-empty cell, borrowed from its diagram: a spherical polygon (or, with no vertex, a
/// hemisphere or the whole sphere).
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Cell<'a> {
    /// Vertex indices, counter-clockwise seen from outside.
    pub vertices: &'a [u32],
    /// `neighbors[k]` lies across the edge from `vertices[k]` to `vertices[k + 1]`.
    pub neighbors: &'a [u32],
    /// Area in steradians.
    pub area: f64,
}

/// What region `i` of a diagram is: a non-empty cell, or why it is empty.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Region<'a> {
    /// Cap `i` owns a non-empty cell.
    Cell(Cell<'a>),
    /// Cap `i` owns no direction: at every point some other cap has a strictly larger
    /// proximity, or an equal one with no direction left to it (its dual point lies inside,
    /// or on the boundary without being a vertex of, the hull of the dual points).
    Hidden,
    /// Row `i` repeats the earlier row `of` (the same plane once rounded: the same centre
    /// and radius), the first of its kind, which stands for both; region `of` says whether it
    /// has a cell.
    Duplicate {
        /// The first row with the same plane.
        of: u32,
    },
}

/// The spherical Laguerre Voronoi diagram of a set of caps, with its Laguerre Delaunay edges.
///
/// Built by [`crate::diagram()`]. Ids: cells (generators) are numbered by the input row,
/// `0..len()`, duplicates and caps with empty cells included; vertices by their position in
/// [`Diagram::vertices`]; edges by their position in [`Diagram::edges`]. Every method taking an
/// id accepts any `u32`: an id out of range reads as an empty cell (or `None`).
///
/// The combinatorics (which cells are empty, neighbours, vertices as sets of cells, Delaunay
/// edges, duplicates) is exact for the f64 input; vertex coordinates, edge normals and areas
/// are rounded.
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
    /// The algorithm that built the diagram.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of input rows (generators, duplicates included).
    pub fn len(&self) -> usize {
        self.nonempty.len()
    }

    /// Whether the diagram has no generator (never, for a diagram built by
    /// [`crate::diagram()`]).
    pub fn is_empty(&self) -> bool {
        self.nonempty.is_empty()
    }

    /// The planes the diagram was built from (with duplicates).
    pub(crate) fn planes(&self) -> &Planes {
        &self.planes
    }

    /// The plane `h_i = (c_i, cos r_i)` of generator `i` (in range).
    pub(crate) fn plane(&self, i: u32) -> &Row {
        self.planes.row(i)
    }

    /// The homogeneous plane `(c_i, cos r_i)` of cap `i` as the diagram was built from it (see
    /// [`crate::Cap::plane`]), or `None` when `i` is out of range.
    pub fn cap_plane(&self, i: u32) -> Option<[f64; 4]> {
        self.planes.rows().get(i as usize).copied()
    }

    /// Voronoi vertices (unit vectors, rounded), indexed by vertex id.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Whether cell `i` is non-empty (false for an id out of range).
    fn is_nonempty(&self, i: u32) -> bool {
        self.nonempty.get(i as usize).copied().unwrap_or(false)
    }

    /// Cell `i`, or `None` when region `i` is empty (see [`Diagram::region`] for why) or `i`
    /// is out of range.
    pub fn cell(&self, i: u32) -> Option<Cell<'_>> {
        if !self.is_nonempty(i) {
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

    /// The non-empty cells with their ids, in increasing order of id.
    ///
    /// ```
    /// use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
    ///
    /// let caps: Vec<Cap> = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -1.0, -1.0]]
    ///     .into_iter()
    ///     .map(|c| Cap::from_vector(c, 20.0, RadiusUnit::Degrees))
    ///     .collect::<Result<_, _>>()?;
    /// let d = diagram(&caps, Method::Clip)?;
    /// let total: f64 = d.cells().map(|(_, cell)| cell.area).sum();
    /// assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cells(&self) -> impl Iterator<Item = (u32, Cell<'_>)> + '_ {
        (0..self.len() as u32).filter_map(|i| self.cell(i).map(|cell| (i, cell)))
    }

    /// Region `i`: its cell, or why it is empty (a hidden cap or a duplicate row); `None`
    /// when `i` is out of range.
    pub fn region(&self, i: u32) -> Option<Region<'_>> {
        if i as usize >= self.len() {
            return None;
        }
        let owner = self.planes.owner(i);
        Some(match self.cell(i) {
            Some(cell) => Region::Cell(cell),
            None if owner != i => Region::Duplicate { of: owner },
            None => Region::Hidden,
        })
    }

    /// The generators whose cells share an edge with cell `i` (empty slice for empty cells
    /// and ids out of range).
    pub fn neighbors(&self, i: u32) -> &[u32] {
        if !self.is_nonempty(i) {
            return &[];
        }
        let p = self.cell_position[i as usize] as usize;
        &self.cell_neighbors
            [self.neighbor_offsets[p] as usize..self.neighbor_offsets[p + 1] as usize]
    }

    /// Every generator, in the order the cells are stored: the non-empty cells first, in the
    /// builder's spatially coherent walk order, then the empty ones. A loop over the cells that
    /// reads their neighbours' rows finds them in cache far more often in this order than in
    /// generator order (for inputs not sorted in space).
    pub(crate) fn storage_order(&self) -> Vec<u32> {
        let mut order = vec![0; self.len()];
        for (g, &p) in self.cell_position.iter().enumerate() {
            order[p as usize] = g as u32;
        }
        order
    }

    /// Ask the processor to fetch what [`Diagram::cell`] and [`Diagram::plane`] read first for
    /// generator `i` (a hint for loops over [`Diagram::storage_order`], where these reads are
    /// scattered; no effect on results).
    pub(crate) fn prefetch_cell(&self, i: u32) {
        if let (Some(p), Some(flag)) = (
            self.cell_position.get(i as usize),
            self.nonempty.get(i as usize),
        ) {
            prefetch(p);
            prefetch(flag);
            prefetch(self.plane(i));
        }
    }

    /// Number of non-empty cells.
    pub fn nonempty_count(&self) -> usize {
        self.nonempty.iter().filter(|&&b| b).count()
    }

    /// The edges, sorted by their cells, indexed by edge id.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The unit normal of an edge's great circle, pointing into `cells[0]`'s side: see
    /// [`Diagram::bisector_normal`]. `[0, 0, 0]` for an edge of another diagram whose cells are
    /// not both in range.
    pub fn edge_normal(&self, edge: &Edge) -> [f64; 3] {
        self.bisector_normal(edge.cells[0], edge.cells[1])
            .unwrap_or([0.0; 3])
    }

    /// The unit normal of the bisector great circle `L_i = L_j` of caps `i` and `j` (whether
    /// or not their cells meet), pointing into `i`'s side: `normalize(P_i* - P_j*)`, evaluated
    /// as `c_i t_j - c_j t_i` (the same direction) with an error-free product per entry, so it
    /// stays accurate when the two dual points are close. `None` when `i` or `j` is out of
    /// range; `[0, 0, 0]` when the two caps are the same.
    pub fn bisector_normal(&self, i: u32, j: u32) -> Option<[f64; 3]> {
        let rows = self.planes.rows();
        let (a, b) = (rows.get(i as usize)?, rows.get(j as usize)?);
        Some(crate::cap::normalise(bisector_direction(a, b)).unwrap_or([0.0; 3]))
    }

    /// Laguerre Delaunay edges: pairs `i < j` of cells sharing an edge, sorted.
    pub fn delaunay(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.edges.iter().map(|e| e.cells)
    }

    /// `[k, i]` for every row `k` repeating an earlier row `i` that owns the cell.
    pub fn duplicates(&self) -> Vec<[u32; 2]> {
        self.planes.duplicates()
    }

    /// A point-location index over this diagram: the owner of any direction, and whether it
    /// lies in the union of the caps. It copies what it needs.
    ///
    /// ```
    /// use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
    ///
    /// let caps = [
    ///     Cap::from_lon_lat(0.0, 0.0, 10.0, RadiusUnit::Degrees)?,
    ///     Cap::from_lon_lat(90.0, 0.0, 10.0, RadiusUnit::Degrees)?,
    /// ];
    /// let locator = diagram(&caps, Method::Hull)?.locator();
    /// assert_eq!(locator.locate([1.0, 0.1, 0.0]), 0);
    /// assert_eq!(locator.locate_many(&[[0.1, 1.0, 0.0], [1.0, 0.0, 0.0]]), [1, 0]);
    /// assert!(!locator.in_union([0.0, 0.0, 1.0]));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn locator(&self) -> Locator {
        Locator::new(self)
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

/// The direction of [`bisector_normal`]`(a, b)`, as a vector of unspecified length (a power of
/// two times it), accurate to a few ulps of its largest entry also when the rows are so nearly
/// proportional that the plain products underflow (centres that differ in subnormal entries,
/// with `t` next to 0 for radii next to 90 degrees: the plain normal then loses every digit or
/// vanishes).
///
/// When the plain normal's largest entry is below [`TINY_NORMAL`], both rows are scaled by
/// `2^500` (exact) and the normal is formed again. Rows of caps have entries of size at most
/// about 1 and `t >= 2^-60` (radius below 90 degrees), so the scaled products stay below
/// `2^1001`, and every nonzero product `c_k t`, a multiple of `2^-1074` times the ulp of `t`
/// (`2^-112` at least), becomes a normal number: only the relative rounding of the products and
/// of the difference remains.
pub(crate) fn bisector_direction(a: &Row, b: &Row) -> [f64; 3] {
    let plain = bisector_normal(a, b);
    if plain.iter().any(|x| x.abs() >= TINY_NORMAL) {
        return plain;
    }
    let up = |row: &Row| row.map(|x| x * ROW_SCALE);
    bisector_normal(&up(a), &up(b))
}

/// Below this (`2^-900`) the largest entry of a bisector normal may carry an absolute error
/// from underflow that is not small against it.
const TINY_NORMAL: f64 = f64::from_bits((1023 - 900) << 52);
/// `2^500`, the scale of both rows in [`bisector_direction`]'s second try.
const ROW_SCALE: f64 = f64::from_bits((1023 + 500) << 52);

/// `a b - c d` to within about 1.5 ulp (Kahan's algorithm with fused multiply-adds).
pub(crate) fn difference_of_products(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let cd = c * d;
    let error = c.mul_add(-d, cd);
    a.mul_add(b, -cd) + error
}
