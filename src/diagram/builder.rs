//! The one way to make a [`Diagram`]: from the face structure of conv(G*).
//!
//! The diagram is the normal fan of conv(G*) cut by the sphere (`papers/diagram.md`): a facet is a
//! Voronoi vertex (its outward normal), a hull edge is a Voronoi edge, a hull vertex is a
//! non-empty cell. Both algorithms describe what they found as a [`DualComplex`]; everything
//! combinatorial is already decided there, the builder only orders, numbers and measures.

use super::{bisector_direction, Diagram, Edge, Method};
use crate::cap::scale_to_unit_range;
use crate::planes::Planes;
use crate::predicates::{dual_point, plane_normal, plane_normal_of_points, DualPoint};
use crate::prefetch::prefetch;
use crate::vector::{cross, dot};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::f64::consts::PI;
use std::ops::Range;
use std::sync::atomic::{AtomicU32, Ordering};

/// Marks an unset entry of a per-point or per-facet table.
const UNSET: u32 = u32::MAX;
/// Facets with more corners than this are searched through a map.
const SCAN_LIMIT: usize = 16;
/// Cells per parallel task of the area computation.
const AREAS_PER_TASK: usize = 4096;
/// Local points per parallel task of [`walk_cells`], and generators per task of
/// [`write_edges`]. The split is fixed, and each task writes what one pass over all cells
/// would: the diagram does not depend on the thread count.
const CELLS_PER_TASK: usize = 8192;

/// The face structure of the convex hull of the distinct dual points, as an algorithm found it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DualComplex {
    /// One distinct dual point: its generator owns the whole sphere.
    Point { generator: u32 },
    /// conv(G*) is a segment with these ends: two hemispheres.
    Segment { ends: [u32; 2] },
    /// conv(G*) is a convex polygon (at least three corners, no three on a line), listed
    /// counter-clockwise seen from the side of `+e_axis`: for consecutive corners `a, b, c`,
    /// `orient4(h_a, h_b, h_c, (e_axis, 0))` is `Negative` (the exact certificate of the order;
    /// the builder needs only the order itself). Cells are lunes between the two
    /// antipodal vertices `+-n`, `n` the polygon's normal.
    Polygon { corners: Vec<u32>, axis: usize },
    /// conv(G*) is full-dimensional.
    Polytope(FacetComplex),
}

/// The facets of a full-dimensional hull, over local point ids. Local id `l` is generator
/// `generators[l]`; the builder reads its tables in local order, so ids of points that are near
/// each other on the sphere should be near each other (both algorithms use
/// [`SpatialOrder`](crate::planes::SpatialOrder)). Facet `f` has corners
/// `corners[offsets[f]..offsets[f + 1]]` (local ids; at least three, no three on a line, all
/// coplanar), counter-clockwise seen from outside; `across[k]` is the facet on the other side of
/// the hull edge from `corners[k]` to the next corner of the same facet (cyclically).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FacetComplex {
    pub generators: Vec<u32>,
    pub offsets: Vec<u32>,
    pub corners: Vec<u32>,
    pub across: Vec<u32>,
}

impl FacetComplex {
    /// A complex with no facets yet over the local ids of `generators`, ready for
    /// [`FacetComplex::push_facet`].
    pub fn new(generators: Vec<u32>) -> FacetComplex {
        FacetComplex {
            generators,
            offsets: vec![0],
            corners: Vec::new(),
            across: Vec::new(),
        }
    }

    /// Append a facet; returns its index.
    pub fn push_facet(&mut self, corners: &[u32], across: &[u32]) -> u32 {
        debug_assert_eq!(corners.len(), across.len());
        self.corners.extend_from_slice(corners);
        self.across.extend_from_slice(across);
        self.offsets.push(self.corners.len() as u32);
        (self.offsets.len() - 2) as u32
    }

    pub fn facet_count(&self) -> usize {
        self.offsets.len() - 1
    }
}

#[cfg(test)]
impl FacetComplex {
    /// The same complex with its facets stored in `order` (old indices by new position) and
    /// each facet `f`'s list started at its corner `start(f)` (a position in the list).
    pub(crate) fn relisted(&self, order: &[usize], start: impl Fn(usize) -> usize) -> FacetComplex {
        let mut position = vec![0u32; order.len()];
        for (p, &f) in order.iter().enumerate() {
            position[f] = p as u32;
        }
        let mut out = FacetComplex::new(self.generators.clone());
        for &f in order {
            let slots = self.offsets[f] as usize..self.offsets[f + 1] as usize;
            let (m, first) = (slots.len(), start(f));
            let rotated = (0..m).map(|k| slots.start + (first + k) % m);
            let corners: Vec<u32> = rotated.clone().map(|s| self.corners[s]).collect();
            let across: Vec<u32> = rotated.map(|s| position[self.across[s] as usize]).collect();
            out.push_facet(&corners, &across);
        }
        out
    }
}

/// Build the diagram of `planes` from the hull structure `complex` of its distinct dual points.
pub fn build(planes: Planes, complex: DualComplex, method: Method) -> Diagram {
    let n = planes.len();
    let mut diagram = Diagram {
        method,
        planes,
        vertices: Vec::new(),
        cell_position: (0..n as u32).collect(),
        cell_offsets: Vec::new(),
        cell_vertices: Vec::new(),
        neighbor_offsets: Vec::new(),
        cell_neighbors: Vec::new(),
        cell_area: vec![0.0; n],
        nonempty: vec![false; n],
        edges: Vec::new(),
    };
    match complex {
        DualComplex::Point { generator } => {
            let cells = vec![(generator, Vec::new(), Vec::new())];
            diagram.set_cells(cells);
            diagram.cell_area[generator as usize] = 4.0 * PI;
        }
        DualComplex::Segment { ends: [a, b] } => {
            diagram.set_cells(vec![(a, vec![], vec![b]), (b, vec![], vec![a])]);
            diagram.cell_area[a as usize] = 2.0 * PI;
            diagram.cell_area[b as usize] = 2.0 * PI;
            diagram.edges = vec![Edge {
                cells: [a.min(b), a.max(b)],
                vertices: None,
            }];
        }
        DualComplex::Polygon { corners, .. } => build_lunes(&mut diagram, &corners),
        DualComplex::Polytope(facets) => build_polytope(&mut diagram, facets),
    }
    diagram
}

/// Half the signed area of the spherical triangle `a, b, c` (positive when counter-clockwise
/// seen from outside) is the argument of this complex number, `(re, im)`.
fn half_area_phasor(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> (f64, f64) {
    (1.0 + dot(a, b) + dot(b, c) + dot(c, a), dot(a, cross(b, c)))
}

impl Diagram {
    /// Store cells given as `(generator, vertices, neighbors)` in CSR form, in generator
    /// order.
    fn set_cells(&mut self, mut cells: Vec<(u32, Vec<u32>, Vec<u32>)>) {
        cells.sort_by_key(|c| c.0);
        let n = self.nonempty.len();
        self.cell_offsets = Vec::with_capacity(n + 1);
        self.cell_offsets.push(0);
        self.neighbor_offsets = Vec::with_capacity(n + 1);
        self.neighbor_offsets.push(0);
        let mut next = cells.into_iter().peekable();
        for i in 0..n as u32 {
            if let Some((_, vertices, neighbors)) = next.next_if(|c| c.0 == i) {
                self.cell_vertices.extend(vertices);
                self.cell_neighbors.extend(neighbors);
                self.nonempty[i as usize] = true;
            }
            self.cell_offsets.push(self.cell_vertices.len() as u32);
            self.neighbor_offsets.push(self.cell_neighbors.len() as u32);
        }
    }
}

/// Flat conv(G*): two antipodal vertices, one lune per polygon corner.
fn build_lunes(diagram: &mut Diagram, corners: &[u32]) {
    // The polygon's normal from three of its corners: any three corners of a convex polygon,
    // in cyclic order, turn the same way as the polygon, so `plane_normal` already points to
    // the side from which the corners run counter-clockwise (the side of +e_axis). No sign of
    // a single rounded component is trusted.
    let m = corners.len();
    let corner = |k: usize| diagram.plane(corners[k]);
    let normal = plane_normal(corner(0), corner(m / 3), corner((2 * m) / 3))
        .expect("bug: a polygon's corners are collinear");
    diagram.vertices = vec![normal, normal.map(|x| -x)];
    let mut cells = Vec::with_capacity(m);
    for k in 0..m {
        let (p, i, q) = (corners[(k + m - 1) % m], corners[k], corners[(k + 1) % m]);
        cells.push((i, vec![0, 1], vec![p, q]));
        // The lune's angle is the polygon's exterior angle at corner i: the turn from the
        // direction of P_i* - P_p* to that of P_q* - P_i*, both taken from the rows (accurate
        // however close the dual points are). The turn lies in the polygon's plane; only its
        // sense is read from the rounded normal.
        let (row_p, row_i, row_q) = (diagram.plane(p), diagram.plane(i), diagram.plane(q));
        let before = bisector_direction(row_i, row_p);
        let after = bisector_direction(row_q, row_i);
        diagram.cell_area[i as usize] = 2.0 * turn_size(before, after);
        // Around cell i the edge to q runs from vertex 1 to vertex 0.
        diagram.edges.push(if i < q {
            Edge {
                cells: [i, q],
                vertices: Some([1, 0]),
            }
        } else {
            Edge {
                cells: [q, i],
                vertices: Some([0, 1]),
            }
        });
    }
    diagram.edges.sort_unstable_by_key(|e| e.cells);
    diagram.set_cells(cells);
}

/// Full-dimensional conv(G*): facets are vertices, hull edges are Voronoi edges.
///
/// Cells are walked and stored in local order, and vertices are numbered in the order the walk
/// first meets them: at 10^6 caps the builder is bound by memory access, and local ids (unlike
/// generators) put neighbouring cells, their vertices and their rows near each other in
/// memory; only the edge list is written in generator order, reading the cells out of order.
///
/// Stages: [`place_cells`] (storage positions and kept tables), [`count_corners`] (cell sizes),
/// [`walk_cells`] (vertex numbers, cell vertices and neighbours), [`place_vertices`] (vertex
/// positions), [`measure_cells`] (areas),
/// [`write_edges`] (the edge list by generator).
fn build_polytope(diagram: &mut Diagram, facets: FacetComplex) {
    let FacetComplex {
        generators,
        offsets,
        corners,
        across,
    } = facets;
    place_cells(diagram, &generators, offsets.len() - 1);
    let index = FacetIndex::new(&offsets, &corners);
    let (first_slot, owned_per_task) = count_corners(diagram, &generators, &index);
    let (spanning_corners, edges_per_task) = walk_cells(
        diagram,
        &generators,
        &index,
        &across,
        &first_slot,
        &owned_per_task,
    );
    // Each edge is two opposite hull half-edges, and the walk gave each its task.
    debug_assert_eq!(edges_per_task.iter().sum::<usize>(), corners.len() / 2);
    // The walk has read all it needs of the complex.
    drop((first_slot, index));
    drop((corners, across, offsets));
    place_vertices(diagram, &generators, &spanning_corners);
    drop(spanning_corners);
    measure_cells(diagram, &generators);
    write_edges(diagram, &edges_per_task);
}

/// Reserve the kept tables of known size and set every generator's storage position: cells
/// are stored in local order, then the generators that are no local id (duplicates), which are
/// empty.
///
/// The kept tables are allocated before the walk's temporary ones, so that the temporaries,
/// freed together after the walk, leave free blocks that the edge list can take (it matters
/// when the allocator serves large blocks from the heap, see `slvd`).
fn place_cells(diagram: &mut Diagram, generators: &[u32], facet_count: usize) {
    let n = diagram.len();
    diagram.cell_offsets = Vec::with_capacity(n + 1);
    diagram.neighbor_offsets = Vec::with_capacity(n + 1);
    diagram.vertices = Vec::with_capacity(facet_count);
    diagram.cell_position.fill(UNSET);
    for (l, &g) in generators.iter().enumerate() {
        diagram.cell_position[g as usize] = l as u32;
    }
    let unused = diagram.cell_position.iter_mut().filter(|p| **p == UNSET);
    for (position, p) in (generators.len() as u32..).zip(unused) {
        *p = position;
    }
}

/// The cell offsets and non-empty flags: a cell has one vertex per facet it is a corner of.
/// Returns each local point's walk start (`UNSET` for a point that is no corner, whose cell
/// is empty): its slot in the facet of smallest [`facet_key`] around it. The key does not
/// depend on where a facet is stored or at which corner its list starts, so neither do the
/// walks, the vertex numbers and the cell lists: the diagram is the same whichever algorithm,
/// insertion order or split of the construction produced the complex. Also returns, for each
/// task of [`walk_cells`], how many facets have their smallest corner among its points.
fn count_corners(
    diagram: &mut Diagram,
    generators: &[u32],
    index: &FacetIndex,
) -> (Vec<u32>, Vec<u32>) {
    let local_count = generators.len();
    let corners = index.corners;
    let mut degree = vec![0u32; local_count];
    let mut first_slot = vec![UNSET; local_count];
    let mut start_key = vec![u64::MAX; local_count];
    let mut owned_per_task = vec![0u32; local_count.div_ceil(CELLS_PER_TASK)];
    for f in 0..index.offsets.len() as u32 - 1 {
        let slots = index.range(f);
        let key = facet_key(&corners[slots.clone()]);
        owned_per_task[(key >> 32) as usize / CELLS_PER_TASK] += 1;
        for slot in slots {
            let l = corners[slot] as usize;
            degree[l] += 1;
            if key < start_key[l] {
                start_key[l] = key;
                first_slot[l] = slot as u32;
            }
        }
    }
    drop(start_key);
    diagram.cell_offsets.push(0);
    let mut total = 0u32;
    for (&d, &g) in degree.iter().zip(generators) {
        total += d;
        diagram.cell_offsets.push(total);
        diagram.nonempty[g as usize] = d > 0;
    }
    diagram.cell_offsets.resize(diagram.len() + 1, total);
    // The cells have one entry per corner slot, written in order by the walk.
    debug_assert_eq!(corners.len(), total as usize);
    (first_slot, owned_per_task)
}

/// A facet's identity, whatever corner its list starts at: its smallest corner and the corner
/// after it (a directed hull edge belongs to one facet only, so no two facets share it).
#[inline]
fn facet_key(facet: &[u32]) -> u64 {
    let first = smallest_corner(facet);
    let next = facet[(first + 1) % facet.len()];
    (facet[first] as u64) << 32 | next as u64
}

/// The position of a facet's smallest corner in its list.
#[inline]
fn smallest_corner(facet: &[u32]) -> usize {
    (0..facet.len())
        .min_by_key(|&k| facet[k])
        .expect("bug: empty facet")
}

/// Where facets and their corners are in a [`FacetComplex`]'s tables: direct arithmetic when
/// every facet is a triangle, the offsets (and a map for very large facets) otherwise.
struct FacetIndex<'a> {
    offsets: &'a [u32],
    corners: &'a [u32],
    all_triangles: bool,
    /// The facet of every corner slot (empty when every facet is a triangle).
    facet_of_slot: Vec<u32>,
    /// The smallest corner of every facet (empty when every facet is a triangle).
    smallest_of_facet: Vec<u32>,
    /// The slot of `(facet, corner)` for facets with more than [`SCAN_LIMIT`] corners:
    /// degenerate inputs (many caps on one circle) have facets with very many corners, which
    /// every cell around them enters once.
    slot_in_large: FxHashMap<(u32, u32), u32>,
}

impl<'a> FacetIndex<'a> {
    fn new(offsets: &'a [u32], corners: &'a [u32]) -> FacetIndex<'a> {
        let facet_count = offsets.len() - 1;
        let mut index = FacetIndex {
            offsets,
            corners,
            all_triangles: corners.len() == 3 * facet_count,
            facet_of_slot: Vec::new(),
            smallest_of_facet: Vec::new(),
            slot_in_large: FxHashMap::default(),
        };
        if !index.all_triangles {
            index.facet_of_slot = (0..facet_count as u32)
                .flat_map(|f| index.range(f).map(move |_| f))
                .collect();
            index.smallest_of_facet = (0..facet_count as u32)
                .map(|f| {
                    corners[index.range(f)]
                        .iter()
                        .copied()
                        .min()
                        .unwrap_or(UNSET)
                })
                .collect();
            for f in 0..facet_count as u32 {
                if index.range(f).len() > SCAN_LIMIT {
                    let large = index.range(f).map(|s| ((f, corners[s]), s as u32));
                    index.slot_in_large.extend(large);
                }
            }
        }
        index
    }

    /// The corner slots of facet `f`.
    #[inline]
    fn range(&self, f: u32) -> Range<usize> {
        if self.all_triangles {
            3 * f as usize..3 * f as usize + 3
        } else {
            self.offsets[f as usize] as usize..self.offsets[f as usize + 1] as usize
        }
    }

    /// The facet that corner slot `slot` belongs to.
    #[inline]
    fn facet_of(&self, slot: usize) -> u32 {
        if self.all_triangles {
            (slot / 3) as u32
        } else {
            self.facet_of_slot[slot]
        }
    }

    /// The smallest corner of facet `f`.
    #[inline]
    fn smallest(&self, f: u32) -> u32 {
        if self.all_triangles {
            let s = 3 * f as usize;
            self.corners[s]
                .min(self.corners[s + 1])
                .min(self.corners[s + 2])
        } else {
            self.smallest_of_facet[f as usize]
        }
    }

    /// The slot of corner `l` in facet `f` (which has it).
    #[inline]
    fn slot_of(&self, f: u32, l: u32) -> usize {
        let facet = self.range(f);
        let corners = self.corners;
        if self.all_triangles {
            // Branch-free: which of the three corners is l is unpredictable.
            let s = facet.start;
            s + usize::from(corners[s + 1] == l) + 2 * usize::from(corners[s + 2] == l)
        } else if facet.len() <= SCAN_LIMIT {
            facet
                .clone()
                .find(|&s| corners[s] == l)
                .expect("bug: facet across an edge does not contain the edge's corner")
        } else {
            self.slot_in_large[&(f, l)] as usize
        }
    }
}

/// Walk every non-empty cell counter-clockwise around its point, facet to facet across the hull
/// edges, writing its vertices and neighbours. Returns the [`spanning_corners`] of each
/// vertex's facet, taken while the walk has the facet at hand (its position is computed
/// afterwards, by [`place_vertices`], which then reads them in order), and how many edges
/// each task of [`write_edges`] writes (a cell's neighbours of larger generator).
///
/// A facet becomes a vertex when the walk of its smallest corner meets it, and vertices are
/// numbered in the order of those meetings, cell by cell in local order. That is the order in
/// which one walk of every cell after the other first meets the facets: a facet's first cell
/// in local order is its smallest corner, whose walk meets it once. So the cells are walked in
/// tasks of [`CELLS_PER_TASK`] consecutive points, in parallel; each numbers its vertices on
/// from the facets owned by the tasks before it ([`count_corners`] counted them) and writes
/// its own ranges of the tables. The walks first record facets, which a second pass replaces
/// by their vertex numbers, once every facet has one.
fn walk_cells(
    diagram: &mut Diagram,
    generators: &[u32],
    index: &FacetIndex,
    across: &[u32],
    first_slot: &[u32],
    owned_per_task: &[u32],
) -> (Vec<[u32; 3]>, Vec<usize>) {
    let corners = index.corners;
    let facet_count = index.offsets.len() - 1;
    // The kept tables first, then the temporaries (see `place_cells`).
    diagram.cell_vertices = vec![0; corners.len()];
    diagram.cell_neighbors = vec![0; corners.len()];
    let vertex_of: Vec<AtomicU32> = (0..facet_count).map(|_| AtomicU32::new(UNSET)).collect();
    let mut spanning = vec![[0u32; 3]; facet_count];
    let later: Vec<AtomicU32> = (0..diagram.len()).map(|_| AtomicU32::new(0)).collect();
    let offsets = &diagram.cell_offsets;
    let mut tasks = Vec::with_capacity(owned_per_task.len());
    let mut rest = (
        &mut diagram.cell_vertices[..],
        &mut diagram.cell_neighbors[..],
        &mut spanning[..],
    );
    let mut first_vertex = 0u32;
    for (t, &owned) in owned_per_task.iter().enumerate() {
        let points = t * CELLS_PER_TASK..((t + 1) * CELLS_PER_TASK).min(first_slot.len());
        let slots = (offsets[points.end] - offsets[points.start]) as usize;
        let (vertices, more_vertices) = std::mem::take(&mut rest.0).split_at_mut(slots);
        let (neighbors, more_neighbors) = std::mem::take(&mut rest.1).split_at_mut(slots);
        let (spans, more_spans) = std::mem::take(&mut rest.2).split_at_mut(owned as usize);
        rest = (more_vertices, more_neighbors, more_spans);
        tasks.push(WalkTask {
            points,
            first_vertex,
            vertices,
            neighbors,
            spanning: spans,
        });
        first_vertex += owned;
    }
    debug_assert!(rest.0.is_empty() && rest.2.is_empty());
    let walk = CellWalk {
        generators,
        index,
        across,
        first_slot,
        offsets,
        vertex_of: &vertex_of,
        later: &later,
    };
    tasks.into_par_iter().for_each(|task| walk.run(task));
    diagram
        .cell_vertices
        .par_chunks_mut(SLOTS_PER_TASK)
        .for_each(|slots| {
            for v in slots {
                *v = vertex_of[*v as usize].load(Ordering::Relaxed);
            }
        });
    diagram.neighbor_offsets.clone_from(&diagram.cell_offsets);
    let edges_per_task = (later.chunks(CELLS_PER_TASK))
        .map(|task| {
            (task.iter())
                .map(|count| count.load(Ordering::Relaxed) as usize)
                .sum()
        })
        .collect();
    (spanning, edges_per_task)
}

/// Corner slots per parallel task of the pass of [`walk_cells`] that numbers the vertices.
const SLOTS_PER_TASK: usize = 1 << 16;

/// What every task of [`walk_cells`] reads.
struct CellWalk<'a> {
    generators: &'a [u32],
    index: &'a FacetIndex<'a>,
    across: &'a [u32],
    first_slot: &'a [u32],
    offsets: &'a [u32],
    /// Each facet's vertex number, set by the task of its smallest corner.
    vertex_of: &'a [AtomicU32],
    /// Each generator's number of neighbours of larger id, set by the task of its cell.
    later: &'a [AtomicU32],
}

/// One task of [`walk_cells`]: its points, the number of its first vertex, and its ranges of
/// the cells' vertices (facets until the second pass) and neighbours and of the vertices'
/// spanning corners.
struct WalkTask<'a> {
    points: Range<usize>,
    first_vertex: u32,
    vertices: &'a mut [u32],
    neighbors: &'a mut [u32],
    spanning: &'a mut [[u32; 3]],
}

impl CellWalk<'_> {
    fn run(&self, task: WalkTask) {
        let (index, corners) = (self.index, self.index.corners);
        let start = self.offsets[task.points.start] as usize;
        let mut owned = 0;
        for l in task.points {
            let start_slot = self.first_slot[l];
            if start_slot == UNSET {
                continue;
            }
            let (l, start_slot) = (l as u32, start_slot as usize);
            let cell = self.offsets[l as usize] as usize - start
                ..self.offsets[l as usize + 1] as usize - start;
            let start_facet = index.facet_of(start_slot);
            let (mut f, mut slot) = (start_facet, start_slot);
            let generator = self.generators[l as usize];
            let mut later = 0;
            for k in cell {
                let facet = index.range(f);
                if index.smallest(f) == l {
                    self.vertex_of[f as usize]
                        .store(task.first_vertex + owned as u32, Ordering::Relaxed);
                    task.spanning[owned] = spanning_corners(&corners[facet.clone()]);
                    owned += 1;
                }
                // The corner before l in facet f: the hull edge (previous -> l) leads to the
                // next facet counter-clockwise around l, across the Voronoi edge between the
                // cells of l and of that corner.
                let before = if slot == facet.start {
                    facet.end - 1
                } else {
                    slot - 1
                };
                task.vertices[k] = f;
                let neighbor = self.generators[corners[before] as usize];
                task.neighbors[k] = neighbor;
                later += u32::from(neighbor > generator);
                f = self.across[before];
                slot = index.slot_of(f, l);
                debug_assert_eq!(
                    corners[slot], l,
                    "bug: next facet does not contain the corner"
                );
            }
            debug_assert_eq!(
                (f, slot),
                (start_facet, start_slot),
                "bug: cell walk did not close"
            );
            self.later[generator as usize].store(later, Ordering::Relaxed);
        }
        debug_assert_eq!(owned, task.spanning.len(), "bug: a facet owned twice");
    }
}

/// Facets (and, for the dual points, local points) per parallel task of [`place_vertices`].
const VERTICES_PER_TASK: usize = 4096;
/// How many local points ahead [`place_vertices`] prefetches a row.
const ROW_PREFETCH_AHEAD: usize = 16;

/// The position of every vertex, the outward unit normal of its facet, vertex by vertex in
/// parallel (the walk fixed their numbers), into the table [`place_cells`] reserved.
fn place_vertices(diagram: &mut Diagram, generators: &[u32], spanning: &[[u32; 3]]) {
    // The rows are stored by generator, read here in local order: scattered reads, which a
    // prefetch a few points ahead overlaps. (No exact stage here, so rayon's own collect,
    // which writes straight into the result.)
    let points: Vec<DualPoint> = (0..generators.len())
        .into_par_iter()
        .with_min_len(VERTICES_PER_TASK)
        .map(|l| {
            if let Some(&ahead) = generators.get(l + ROW_PREFETCH_AHEAD) {
                prefetch(diagram.plane(ahead));
            }
            dual_point(diagram.plane(generators[l]))
        })
        .collect();
    let mut vertices = std::mem::take(&mut diagram.vertices);
    vertices.resize(spanning.len(), [0.0; 3]);
    crate::parallel::fill(&mut vertices, VERTICES_PER_TASK, |v, vertex| {
        let [a, b, c] = spanning[v].map(|l| l as usize);
        let rows = || [a, b, c].map(|l| *diagram.plane(generators[l]));
        *vertex = plane_normal_of_points([&points[a], &points[b], &points[c]], rows)
            .expect("bug: a facet's corners are collinear");
    });
    diagram.vertices = vertices;
}

/// Three corners spread around a facet (local ids, counter-clockwise), counted from its
/// smallest corner, whose plane through their dual points gives the facet's normal, the
/// Voronoi vertex. Counting from the smallest corner makes the rounded normal independent of
/// where the facet's list starts.
fn spanning_corners(facet: &[u32]) -> [u32; 3] {
    let m = facet.len();
    let first = smallest_corner(facet);
    [0, 1, 2].map(|k| facet[(first + k * m / 3) % m])
}

/// The cell areas, cell by cell in parallel (the walk fixed everything they read).
fn measure_cells(diagram: &mut Diagram, generators: &[u32]) {
    let mut areas = std::mem::take(&mut diagram.cell_area);
    areas[..generators.len()]
        .par_chunks_mut(AREAS_PER_TASK)
        .enumerate()
        .for_each(|(chunk, areas)| {
            for (k, area) in areas.iter_mut().enumerate() {
                let l = chunk * AREAS_PER_TASK + k;
                let cell = diagram.cell_offsets[l] as usize..diagram.cell_offsets[l + 1] as usize;
                if !cell.is_empty() {
                    // Rounding can push the area of a sliver below zero; the true area is
                    // positive.
                    *area = polygon_area(diagram, generators[l], cell).max(0.0);
                }
            }
        });
    diagram.cell_area = areas;
}

/// How many generators ahead [`write_edges`] prefetches a cell's range (and half as many ahead,
/// its entries).
const EDGE_PREFETCH_AHEAD: usize = 16;

/// The edge list, sorted by generators. Edge `[i, j]` (`i < j`) comes from cell `i`: the cells
/// are read in generator order, each emitting its own edges sorted by `j`, in tasks of
/// [`CELLS_PER_TASK`] generators run in parallel, each writing its own range of the list
/// (`edges_per_task` counts the edges of each task). The reads jump around but do not
/// depend on each other, and a prefetch runs ahead of them (the range of the generator
/// [`EDGE_PREFETCH_AHEAD`] places on, its entries half as far on, once the range is in cache).
fn write_edges(diagram: &mut Diagram, edges_per_task: &[usize]) {
    let n = diagram.len();
    let cells = CellsByGenerator { diagram };
    let total = edges_per_task.iter().sum::<usize>();
    let mut edges = Vec::with_capacity(total);
    let mut tasks = Vec::with_capacity(edges_per_task.len());
    let mut rest = &mut edges.spare_capacity_mut()[..total];
    for (t, &count) in edges_per_task.iter().enumerate() {
        let (part, more) = std::mem::take(&mut rest).split_at_mut(count);
        tasks.push((t * CELLS_PER_TASK..((t + 1) * CELLS_PER_TASK).min(n), part));
        rest = more;
    }
    tasks.into_par_iter().for_each(|(generators, part)| {
        let mut edges_of_cell: Vec<(u32, u32, u32)> = Vec::new();
        let mut written = 0;
        for i in generators {
            cells.prefetch_ahead(i);
            let (vertices, neighbors) = cells.cell(i);
            let m = vertices.len();
            let i = i as u32;
            // Every edge is written, and only those to later cells are kept (no branch to
            // mispredict on the comparison, which is a coin toss).
            edges_of_cell.resize(m, (0, 0, 0));
            let mut later = 0;
            for k in 0..m {
                edges_of_cell[later] = (neighbors[k], vertices[k], vertices[(k + 1) % m]);
                later += usize::from(neighbors[k] > i);
            }
            let later = &mut edges_of_cell[..later];
            later.sort_unstable();
            for (edge, &(j, a, b)) in part[written..].iter_mut().zip(later.iter()) {
                edge.write(Edge {
                    cells: [i, j],
                    vertices: Some([a, b]),
                });
            }
            written += later.len();
        }
        assert_eq!(written, part.len(), "bug: edge count of a task");
    });
    // SAFETY: the parts cover the first `total` entries, and each task wrote all of its part
    // (asserted above; a failed assertion panics before this point).
    unsafe { edges.set_len(total) };
    diagram.edges = edges;
}

/// The cells of a diagram whose walk is done, read by generator (out of storage order).
struct CellsByGenerator<'a> {
    diagram: &'a Diagram,
}

impl CellsByGenerator<'_> {
    /// The vertices and neighbours of cell `i`.
    #[inline]
    fn cell(&self, i: usize) -> (&[u32], &[u32]) {
        let d = self.diagram;
        let p = d.cell_position[i] as usize;
        let slots = d.cell_offsets[p] as usize..d.cell_offsets[p + 1] as usize;
        (&d.cell_vertices[slots.clone()], &d.cell_neighbors[slots])
    }

    /// Prefetch the range of cell `i + EDGE_PREFETCH_AHEAD` and the entries of cell
    /// `i + EDGE_PREFETCH_AHEAD / 2`.
    #[inline]
    fn prefetch_ahead(&self, i: usize) {
        const AHEAD: usize = EDGE_PREFETCH_AHEAD;
        let d = self.diagram;
        if let Some(&p) = d.cell_position.get(i + AHEAD) {
            prefetch(&d.cell_offsets[p as usize]);
        }
        if let Some(&p) = d.cell_position.get(i + AHEAD / 2) {
            let start = d.cell_offsets[p as usize] as usize;
            if let (Some(v), Some(g)) = (d.cell_vertices.get(start), d.cell_neighbors.get(start)) {
                prefetch(v);
                prefetch(g);
            }
        }
    }
}

/// Area of the convex cell `i` stored at `cell`. A cell within about 75 degrees of its first
/// vertex is a fan of triangles (accurate for tiny cells); a larger one uses Gauss-Bonnet, 2 pi
/// minus the turning angles between consecutive edge normals, which stays accurate for long
/// thin cells whose vertices crowd near two antipodal points (nearly flat hulls), and for
/// near-hemispheres, where the fan does not.
///
/// The fan needs the cell inside the open hemisphere around `v0`, and a fan triangle whose
/// vertices are next to 90 degrees from `v0` has a phasor next to zero (a near-hemisphere
/// with its vertices near one great circle gave the area 0). Requiring `v0 . v_k > 1/4`, far
/// from the rounding of the vertices, keeps every phasor's real part above 1/2.
fn polygon_area(diagram: &Diagram, i: u32, cell: std::ops::Range<usize>) -> f64 {
    let vertices = &diagram.cell_vertices[cell.clone()];
    let neighbors = &diagram.cell_neighbors[cell];
    let m = vertices.len();
    let at = |k: usize| diagram.vertices[vertices[k % m] as usize];
    // A normal of edge k (from vertex k to k + 1) pointing into the cell, of any length (the
    // turning angle below is scale-free): the bisector's, from the two generators' rows, which
    // stays accurate when the generators (or the edge's endpoints) are very close together.
    let edge_normal = |k: usize| bisector_direction(diagram.plane(i), diagram.plane(neighbors[k]));
    let v0 = at(0);
    if (1..m).all(|k| dot(v0, at(k)) > 0.25) {
        // The fan's half areas add up to less than pi (the cell lies in the hemisphere around
        // v0), so their sum is the argument of the product of their phasors: one atan2 per
        // cell. A phasor's size is at most 4.2, so the product is rescaled every 64 factors,
        // long before it could overflow (4.2^64 < 10^40).
        let (mut re, mut im) = (1.0, 0.0);
        for k in 1..m - 1 {
            let (x, y) = half_area_phasor(v0, at(k), at(k + 1));
            (re, im) = (re * x - im * y, re * y + im * x);
            if k % 64 == 0 {
                let size = re.abs() + im.abs();
                (re, im) = (re / size, im / size);
            }
        }
        return 2.0 * im.atan2(re);
    }
    let mut turning = 0.0;
    let mut before = edge_normal(m - 1);
    for k in 0..m {
        let after = edge_normal(k);
        turning += turn_size(before, after);
        before = after;
    }
    2.0 * PI - turning
}

/// The angle in `[0, pi]` between two nonzero vectors of any length, for a convex turn (a
/// convex cell's turn between consecutive edge normals, a convex polygon's exterior angle).
///
/// Such a turn lies in `[0, pi)`, so its sine is the length of the cross product: no rounded
/// sign is read, which matters when the turn is close to pi and the cross product is tiny.
/// Normals formed from rows can be very short (close generators, radii near 90 degrees), and
/// the squared length of their cross product can underflow to zero; such vectors are first
/// scaled by powers of two (exact, and the angle is scale-free).
fn turn_size(before: [f64; 3], after: [f64; 3]) -> f64 {
    /// 2^-800: below this squared sine the square root may have lost digits to underflow.
    const UNDERFLOW_RISK: f64 = f64::from_bits((1023 - 800) << 52);
    let turn = cross(before, after);
    let sine_squared = dot(turn, turn);
    if sine_squared < UNDERFLOW_RISK {
        if let (Some(b), Some(a)) = (scale_to_unit_range(before), scale_to_unit_range(after)) {
            let turn = cross(b, a);
            return dot(turn, turn).sqrt().atan2(dot(b, a));
        }
    }
    sine_squared.sqrt().atan2(dot(before, after))
}

#[cfg(test)]
mod tests {
    use super::CELLS_PER_TASK;
    use crate::tests::common::{peer_caps, rng, Peer};
    use crate::{diagram, Cap, Method, RadiusUnit};
    use rand::Rng;

    /// Caps on the equator (centres with `z = 0` exactly, so their dual points are coplanar)
    /// and one at the north pole: the hull's bottom facet has a corner per equator cap.
    fn equator_and_pole(n: usize) -> Vec<Cap> {
        let mut rng = rng(11);
        let mut caps: Vec<Cap> = (0..n)
            .map(|_| {
                let lon: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                Cap::from_vector([lon.cos(), lon.sin(), 0.0], 0.05, RadiusUnit::Radians).unwrap()
            })
            .collect();
        caps.push(Cap::from_vector([0.0, 0.0, 1.0], 0.05, RadiusUnit::Radians).unwrap());
        caps
    }

    /// Read in storage order, the cells meet the vertex numbers in order, each new one the next
    /// (`0, 1, 2, ...`, none skipped): the numbers of one walk of every cell after the other,
    /// however the walk was split into tasks. The inputs span several tasks, with empty cells
    /// (a smaller cap at every centre) and a facet of thousands of corners (the equator).
    #[test]
    fn vertices_are_numbered_as_one_walk_of_the_cells_after_the_other_meets_them() {
        let n = 5 * CELLS_PER_TASK / 2;
        let equal = peer_caps(Peer::Equal, 4, n);
        let beside_empty: Vec<Cap> = (equal.iter())
            .flat_map(|cap| {
                let inner = Cap::from_vector(cap.centre(), 0.025, RadiusUnit::Radians).unwrap();
                [*cap, inner]
            })
            .collect();
        let inputs = [
            ("scaled", peer_caps(Peer::Scaled, 3, n)),
            ("every other cap empty", beside_empty),
            ("equator", equator_and_pole(n)),
        ];
        for (name, caps) in inputs {
            let d = diagram(&caps, Method::Clip).unwrap();
            assert!(
                d.cells().count() > 2 * CELLS_PER_TASK,
                "{name}: several tasks"
            );
            let mut next = 0;
            for cell in d.cell_offsets.windows(2) {
                for &v in &d.cell_vertices[cell[0] as usize..cell[1] as usize] {
                    assert!(v <= next, "{name}: vertex {v} met before vertex {next}");
                    next += u32::from(v == next);
                }
            }
            assert_eq!(next as usize, d.vertices.len(), "{name}: every vertex met");
        }
    }
}
