//! The one way to make a [`Diagram`]: from the face structure of conv(G*).
//!
//! The diagram is the normal fan of conv(G*) cut by the sphere (`papers/diagram.md`): a facet is a
//! Voronoi vertex (its outward normal), a hull edge is a Voronoi edge, a hull vertex is a
//! non-empty cell. Both algorithms describe what they found as a [`DualComplex`]; everything
//! combinatorial is already decided there, the builder only orders, numbers and measures.

use super::{bisector_normal, Diagram, Edge, Method};
use crate::planes::Planes;
use crate::predicates::{dual_point, plane_normal, plane_normal_of_points, DualPoint};
use crate::prefetch::prefetch;
use crate::vector::{cross, dot};
use rustc_hash::FxHashMap;
use std::f64::consts::PI;

/// Marks an unset entry of a per-point or per-facet table.
const UNSET: u32 = u32::MAX;
/// Facets with more corners than this are searched through a map.
const SCAN_LIMIT: usize = 16;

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
        let before = bisector_normal(row_i, row_p);
        let after = bisector_normal(row_q, row_i);
        let turn = cross(before, after);
        let sine = dot(turn, turn).sqrt().copysign(dot(turn, normal));
        diagram.cell_area[i as usize] = 2.0 * sine.atan2(dot(before, after));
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
fn build_polytope(diagram: &mut Diagram, facets: FacetComplex) {
    let generators = &facets.generators;
    let n = diagram.len();
    let local_count = generators.len();
    let facet_count = facets.facet_count();

    // The kept tables of known size are allocated before the temporary ones, so that the
    // temporaries, freed together after the walk, leave free blocks that the edge list can
    // take (it matters when the allocator serves large blocks from the heap, see `slvd`).
    diagram.cell_offsets = Vec::with_capacity(n + 1);
    diagram.neighbor_offsets = Vec::with_capacity(n + 1);
    diagram.vertices = Vec::with_capacity(facet_count);

    // Cells are stored in local order, then the generators that are no local id (duplicates),
    // which are empty.
    diagram.cell_position.fill(UNSET);
    for (l, &g) in generators.iter().enumerate() {
        diagram.cell_position[g as usize] = l as u32;
    }
    let unused = diagram.cell_position.iter_mut().filter(|p| **p == UNSET);
    for (position, p) in (local_count as u32..).zip(unused) {
        *p = position;
    }

    let points: Vec<DualPoint> = generators
        .iter()
        .map(|&g| dual_point(diagram.plane(g)))
        .collect();

    // A cell has one vertex per facet it is a corner of; its walk starts at its first slot.
    let mut degree = vec![0u32; local_count];
    let mut first_slot = vec![UNSET; local_count];
    for (slot, &l) in facets.corners.iter().enumerate() {
        degree[l as usize] += 1;
        if first_slot[l as usize] == UNSET {
            first_slot[l as usize] = slot as u32;
        }
    }
    diagram.cell_offsets.push(0);
    let mut total = 0u32;
    for (&d, &g) in degree.iter().zip(generators) {
        total += d;
        diagram.cell_offsets.push(total);
        diagram.nonempty[g as usize] = d > 0;
    }
    diagram.cell_offsets.resize(n + 1, total);
    drop(degree);

    let all_triangles = facets.corners.len() == 3 * facet_count;
    let FacetComplex {
        generators,
        offsets,
        corners,
        across,
    } = facets;
    let range = |f: u32| {
        if all_triangles {
            3 * f as usize..3 * f as usize + 3
        } else {
            offsets[f as usize] as usize..offsets[f as usize + 1] as usize
        }
    };
    // The cells have one entry per corner slot, written in order by the walk.
    debug_assert_eq!(corners.len(), total as usize);
    diagram.cell_vertices = Vec::with_capacity(corners.len());
    diagram.cell_neighbors = Vec::with_capacity(corners.len());
    let facet_of_slot: Vec<u32> = if all_triangles {
        Vec::new()
    } else {
        (0..facet_count as u32)
            .flat_map(|f| range(f).map(move |_| f))
            .collect()
    };
    let facet_of = |slot: usize| {
        if all_triangles {
            (slot / 3) as u32
        } else {
            facet_of_slot[slot]
        }
    };
    // The slot of a corner in a facet: a scan of a small facet, a map lookup in a large one
    // (degenerate inputs, such as many caps on one circle, have facets with very many corners,
    // which every cell around them enters once).
    let mut slot_in_large: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    if !all_triangles {
        for f in 0..facet_count as u32 {
            if range(f).len() > SCAN_LIMIT {
                slot_in_large.extend(range(f).map(|s| ((f, corners[s]), s as u32)));
            }
        }
    }
    let slot_of = |f: u32, l: u32| {
        let facet = range(f);
        if all_triangles {
            // Branch-free: which of the three corners is l is unpredictable.
            let s = facet.start;
            s + usize::from(corners[s + 1] == l) + 2 * usize::from(corners[s + 2] == l)
        } else if facet.len() <= SCAN_LIMIT {
            facet
                .clone()
                .find(|&s| corners[s] == l)
                .expect("bug: facet across an edge does not contain the edge's corner")
        } else {
            slot_in_large[&(f, l)] as usize
        }
    };

    // Vertex number of every facet, given when the walk first meets it.
    let mut vertex_of = vec![UNSET; facet_count];
    for (l, &start_slot) in first_slot.iter().enumerate() {
        if start_slot == UNSET {
            continue;
        }
        let (l, start_slot) = (l as u32, start_slot as usize);
        let i = generators[l as usize];
        let cell = diagram.cell_offsets[l as usize] as usize
            ..diagram.cell_offsets[l as usize + 1] as usize;
        let start_facet = facet_of(start_slot);
        let (mut f, mut slot) = (start_facet, start_slot);
        for _ in cell.clone() {
            let facet = range(f);
            if vertex_of[f as usize] == UNSET {
                vertex_of[f as usize] = diagram.vertices.len() as u32;
                let m = facet.len();
                let corner = |k: usize| corners[facet.start + k * m / 3] as usize;
                let (a, b, c) = (corner(0), corner(1), corner(2));
                let rows = || [a, b, c].map(|l| *diagram.plane(generators[l]));
                diagram.vertices.push(
                    plane_normal_of_points([&points[a], &points[b], &points[c]], rows)
                        .expect("bug: a facet's corners are collinear"),
                );
            }
            // The corner before l in facet f: the hull edge (previous -> l) leads to the next
            // facet counter-clockwise around l, across the Voronoi edge between the cells of l
            // and of that corner.
            let before = if slot == facet.start {
                facet.end - 1
            } else {
                slot - 1
            };
            diagram.cell_vertices.push(vertex_of[f as usize]);
            diagram
                .cell_neighbors
                .push(generators[corners[before] as usize]);
            f = across[before];
            slot = slot_of(f, l);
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
        // Rounding can push the area of a sliver below zero; the true area is positive.
        diagram.cell_area[l as usize] = polygon_area(diagram, i, cell).max(0.0);
    }
    diagram.neighbor_offsets.clone_from(&diagram.cell_offsets);
    let edge_count = corners.len() / 2;
    drop((corners, across, vertex_of, points, first_slot));
    drop((facet_of_slot, slot_in_large));

    // Edges sorted by generators. Edge [i, j] (i < j) comes from cell i: the cells are read in
    // generator order, each emitting its own edges sorted by j. The reads jump around but do
    // not depend on each other, and a prefetch runs ahead of them (the cells of the generator
    // `AHEAD` places on, its range `AHEAD / 2` places on, once the range is in cache).
    const AHEAD: usize = 16;
    diagram.edges.reserve(edge_count);
    let position = |i: usize| diagram.cell_position[i] as usize;
    let mut edges_of_cell: Vec<(u32, u32, u32)> = Vec::new();
    for i in 0..n {
        if let Some(&p) = diagram.cell_position.get(i + AHEAD) {
            prefetch(&diagram.cell_offsets[p as usize]);
        }
        if i + AHEAD / 2 < n {
            let start = diagram.cell_offsets[position(i + AHEAD / 2)] as usize;
            if let (Some(v), Some(g)) = (
                diagram.cell_vertices.get(start),
                diagram.cell_neighbors.get(start),
            ) {
                prefetch(v);
                prefetch(g);
            }
        }
        let p = position(i);
        let cell = diagram.cell_offsets[p] as usize..diagram.cell_offsets[p + 1] as usize;
        let vertices = &diagram.cell_vertices[cell.clone()];
        let neighbors = &diagram.cell_neighbors[cell];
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
        diagram.edges.extend(later.iter().map(|&(j, a, b)| Edge {
            cells: [i, j],
            vertices: Some([a, b]),
        }));
    }
}

/// Area of the convex cell `i` stored at `cell`. A cell within 90 degrees of its first vertex is
/// a fan of triangles (accurate for tiny cells); a larger one uses Gauss-Bonnet, 2 pi minus the
/// turning angles between consecutive edge normals, which stays accurate for long thin cells
/// whose vertices crowd near two antipodal points (nearly flat hulls), where the fan does not.
fn polygon_area(diagram: &Diagram, i: u32, cell: std::ops::Range<usize>) -> f64 {
    let vertices = &diagram.cell_vertices[cell.clone()];
    let neighbors = &diagram.cell_neighbors[cell];
    let m = vertices.len();
    let at = |k: usize| diagram.vertices[vertices[k % m] as usize];
    // A normal of edge k (from vertex k to k + 1) pointing into the cell, of any length (the
    // turning angle below is scale-free): the bisector's, from the two generators' rows, which
    // stays accurate when the generators (or the edge's endpoints) are very close together.
    let edge_normal = |k: usize| bisector_normal(diagram.plane(i), diagram.plane(neighbors[k]));
    let v0 = at(0);
    if (1..m).all(|k| dot(v0, at(k)) > 0.0) {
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
        turning += dot(cross(before, after), at(k)).atan2(dot(before, after));
        before = after;
    }
    2.0 * PI - turning
}
