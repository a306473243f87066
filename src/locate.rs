//! Point location in a diagram, and membership in the union of the caps (Problem 1).
//!
//! A [`Locator`] answers "which generator owns direction `u`" exactly. It starts from the
//! owner of the centre of a bucket of a cube-map grid over the sphere (one to two buckets per
//! non-empty cell, each owner found during preprocessing by a walk from the previous bucket's
//! owner along a Hilbert curve), then walks greedily on the Laguerre Delaunay graph: from cell
//! `i` it moves to the first neighbour `j` with `L_j(u) > L_i(u)` (exact, `compare_proximity`). The proximity
//! `L_i(u) = u . P_i*` is a linear function of the dual point and the Delaunay graph is the
//! edge graph of conv(G*), so a cell no neighbour beats is a global maximum
//! (`papers/queries.md`, section 1).
//!
//! Tie rule: when several non-empty cells attain the maximal proximity (`u` on an edge or at a
//! vertex), the answer is the smallest generator index among them. The tied cells are the
//! vertices of the face of conv(G*) extreme in direction `u`, which is connected through hull
//! edges, so a search over tied neighbours finds them all. Duplicates never own a cell and are
//! never returned.
//!
//! The tie is decided without that search in the two common cases, so that a query at a
//! vertex of `k` cells costs `O(1)` rather than `O(k)`. A tied neighbour `j` of the maximal
//! cell `b` is a vertex of the extreme face `F`, and `b`'s tied neighbours are the neighbours
//! of `P_b*` along `F`'s boundary (the Delaunay graph has no diagonals of a face). One tied
//! neighbour: `F` is the edge `{b, j}`. Two, `j1` and `j2`, consecutive around cell `b`: `F`
//! is 2-dimensional and lies in the plane through `P_b*, P_j1*, P_j2*`, which is also the
//! plane of the Voronoi vertex between the edges to `j1` and `j2`; a supporting plane meets
//! the hull in one face (or, for a flat hull, both sides of the plane meet the same polygon),
//! so the tied cells are exactly the cells of that vertex, whose smallest generator is stored.
//! Anything else (never for a diagram from the builder) falls back to the search.
//!
//! A query is the exact direction of the given vector: it is only scaled by a power of two
//! (`cap::scale_to_unit_range`), never normalised. A zero or non-finite query has no
//! direction: `locate` then returns the first non-empty cell and `in_union` returns `false`.
//!
//! Membership (`in_union`): a point cap (see [`Cap`](crate::Cap)) contains exactly its
//! direction, looked up in a table of the point caps; every other cap is exactly the cap of
//! its plane. A point's plane has `|c| <= 1`, so its proximity is at most 1 everywhere: where
//! the maximal proximity is above 1 the owner is not a point, and where it is exactly 1 a
//! non-point cap attaining it owns a non-empty cell tied at the query (a non-point's dual point
//! lies outside the unit ball, where no face spanned by points' dual points reaches), so the
//! tie search finds it.
//!
//! Speed is measured by `cargo bench --bench locate`; the README quotes the figures.

use crate::cap::{normalise, scale_to_unit_range};
use crate::diagram::Diagram;
use crate::hilbert;
use crate::predicates::{compare_proximity, decide, direction_in_cap, same_direction, Row, Sign};
use crate::prefetch::prefetch;
use rustc_hash::{FxHashMap, FxHashSet};

/// A point-location index over one diagram (it copies what it needs; the diagram may be
/// dropped afterwards).
///
/// Layout, chosen so that a walk step reads one short contiguous block: the non-empty cells
/// are in the diagram's storage order, the builder's spatially coherent walk (near on the
/// sphere, near in memory), and cell `k` is a block of entries: a head (the size `|P_k*|_1`
/// of its dual point and its degree), its generator, then one entry per Delaunay neighbour
/// `j` holding the difference `P_j* - P_k*` of the dual points and the offset of `j`'s block
/// (see `difference_sign`). The bucket grid stores block offsets.
#[derive(Clone, Debug)]
pub struct Locator {
    /// The planes, by generator (for the exact stage).
    rows: Vec<Row>,
    /// The cell blocks.
    entries: Vec<Entry>,
    /// Buckets per cube face side (a power of two).
    side: u32,
    /// Block of the owner of each bucket centre (`(face * side + row) * side + column`).
    bucket_owner: Vec<u32>,
    /// The first non-empty cell (the answer for a query without a direction).
    first_cell: u32,
    /// The exact directions of the point caps, by the bits of their normalised direction
    /// (equal directions normalise to equal bits; a hit is confirmed exactly).
    points: FxHashMap<[u64; 3], Vec<[f64; 3]>>,
    /// For a neighbour entry (indexed like `entries`), the Voronoi vertex at the start of the
    /// edge to that neighbour, between it and the previous neighbour around the cell
    /// (`NO_VERTEX` for a cell without vertices and in the head entries). Read only at ties.
    corners: Vec<u32>,
    /// For each Voronoi vertex, the smallest generator among its cells, and the smallest among
    /// its cells that are not point caps (`NO_VERTEX` when all are points).
    vertex_owner: Vec<[u32; 2]>,
}

/// Queries per parallel batch of [`Locator::locate_many`].
const BATCH: usize = 1 << 14;

/// No vertex (in `corners`) or no cell (in `vertex_owner`).
const NO_VERTEX: u32 = u32::MAX;

/// How the cells tied with the maximal cell `best` at a query are found: the neighbours of
/// `best` that tie with it, as positions in its neighbour list (see the module
/// documentation).
#[derive(Clone, Copy, Debug)]
enum Tie {
    /// No neighbour ties: `best` alone has maximal proximity.
    None,
    /// One neighbour, at this entry index, ties: the two cells of an edge.
    Edge(u32),
    /// Two neighbours tie, at these positions: a Voronoi vertex, or something else.
    Two(u32, u32),
    /// Three or more tie: search.
    More,
}

/// The outcome of one step of a walk: the block of a neighbour with larger proximity, or the
/// peak.
#[derive(Clone, Copy, Debug)]
enum Step {
    Climb(u32),
    Peak(Peak),
}

/// A query's state in [`Locator::batch`]: walking from a block, or at its peak, to be
/// answered.
#[derive(Clone, Copy, Debug)]
enum Lane {
    Walking(u32),
    Answering(Peak),
}

/// The maximal cell of a walk and the tie at it.
#[derive(Clone, Copy, Debug)]
struct Peak {
    block: u32,
    tie: Tie,
}

/// Three f32 values and a link (see [`Locator`]): in a block's head the size of the cell's
/// dual point and the degree, in its second entry zeros and the generator, in a neighbour
/// entry the difference of the dual points and the neighbour's block.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
struct Entry {
    point: [f32; 3],
    link: u32,
}

/// The grid cell `(face, column, row)` of a non-zero direction.
#[inline]
fn grid_cell(v: &[f64; 3], side: u32) -> (usize, u32, u32) {
    let (face, x, y) = hilbert::cube_face(v);
    let s = side as f64;
    let index = |c: f64| ((c + 1.0) * 0.5 * s).clamp(0.0, s - 1.0) as u32;
    (face, index(x), index(y))
}

/// The centre of bucket `(face, column, row)` on a grid of `side` buckets per face side.
fn bucket_centre(face: usize, column: u32, row: u32, side: u32) -> [f64; 3] {
    let coordinate = |k: u32| (k as f64 + 0.5) / side as f64 * 2.0 - 1.0;
    let (x, y) = (coordinate(column), coordinate(row));
    normalise(hilbert::cube_point(face, x, y)).expect("bug: bucket centre is zero")
}

impl Locator {
    /// Index `diagram` for point location: O(n), about one bucket per cell, each owner found
    /// by a short walk from the previous bucket's.
    pub fn new(diagram: &Diagram) -> Locator {
        let n = diagram.len();
        let cells = diagram.nonempty_count().max(1);
        let side = ((cells as f64 / 6.0).sqrt().max(1.0) as u32)
            .next_power_of_two()
            .min(1024);
        // The non-empty cells in the diagram's storage order, which is spatially coherent:
        // the blocks of cells near on the sphere are near in memory, and each loop below
        // finds the rows and cells it reads in cache most of the time.
        let generator: Vec<u32> = diagram
            .storage_order()
            .into_iter()
            .filter(|&i| diagram.cell(i).is_some())
            .collect();
        assert!(
            !generator.is_empty(),
            "bug: a diagram without a non-empty cell"
        );
        // Block offsets, then the blocks.
        let mut block = vec![0u32; n];
        let mut total = 0usize;
        for &i in &generator {
            // Every non-empty cell stores its neighbours, also a hemisphere of two caps
            // (the builder lists the other hemisphere), so the walk needs no fallback.
            debug_assert!(
                diagram.nonempty_count() == 1 || !diagram.neighbors(i).is_empty(),
                "bug: a non-empty cell without neighbours"
            );
            block[i as usize] = total as u32;
            total += 2 + diagram.neighbors(i).len();
        }
        assert!(
            total < u32::MAX as usize,
            "bug: locator blocks exceed u32 offsets"
        );
        let dual_point = |i: u32| {
            let r = diagram.plane(i);
            [0, 1, 2].map(|k| r[k] / r[3])
        };
        let mut entries = Vec::with_capacity(total);
        let mut corners = Vec::with_capacity(total);
        let mut vertex_owner = vec![[NO_VERTEX; 2]; diagram.vertices().len()];
        let planes = diagram.planes();
        for &i in &generator {
            let cell = diagram.cell(i).expect("bug: a listed cell is empty");
            let list = cell.neighbors;
            corners.extend([NO_VERTEX; 2]);
            if cell.vertices.len() == list.len() {
                corners.extend_from_slice(cell.vertices);
            } else {
                corners.extend(list.iter().map(|_| NO_VERTEX));
            }
            let here = dual_point(i);
            let size = here[0].abs() + here[1].abs() + here[2].abs();
            entries.push(Entry {
                point: [size as f32, 0.0, 0.0],
                link: list.len() as u32,
            });
            entries.push(Entry {
                point: [0.0; 3],
                link: i,
            });
            entries.extend(list.iter().map(|&j| {
                let there = dual_point(j);
                Entry {
                    point: [0, 1, 2].map(|k| (there[k] - here[k]) as f32),
                    link: block[j as usize],
                }
            }));
            let not_point = if planes.is_point(i) { NO_VERTEX } else { i };
            for &v in cell.vertices {
                let slot = &mut vertex_owner[v as usize];
                slot[0] = slot[0].min(i);
                slot[1] = slot[1].min(not_point);
            }
        }
        let mut locator = Locator {
            rows: diagram.planes().rows().to_vec(),
            entries,
            corners,
            vertex_owner,
            side,
            bucket_owner: Vec::new(),
            first_cell: (0..n as u32)
                .find(|&i| diagram.cell(i).is_some())
                .expect("bug: a diagram without a non-empty cell"),
            points: FxHashMap::default(),
        };
        for &(_, p) in diagram.planes().points() {
            locator.points.entry(direction_key(&p)).or_default().push(p);
        }
        let per_face = (side * side) as usize;
        let mut owners = vec![0u32; 6 * per_face];
        let mut start = 0; // the first block
        for face in 0..6 {
            for key in 0..per_face as u64 {
                let (x, y) = hilbert::cell(key, side.trailing_zeros());
                start = locator.walk(&bucket_centre(face, x, y, side), start);
                owners[face * per_face + (y * side + x) as usize] = start;
            }
        }
        locator.bucket_owner = owners;
        locator
    }

    /// The generator of the cell at `block`.
    #[inline]
    fn generator_of(&self, block: u32) -> u32 {
        self.entries[block as usize + 1].link
    }

    /// The neighbour entries of the cell at `block`.
    #[inline]
    fn neighbors_of(&self, block: u32) -> &[Entry] {
        let b = block as usize;
        &self.entries[b + 2..b + 2 + self.entries[b].link as usize]
    }

    /// `sign(L_j(u) - L_k(u))` for the cell at block `k` and its neighbour entry `j`, at a
    /// query `u` with entries of magnitude at most `1 + 4 U`, exactly: the float filter
    /// [`difference_sign`] on the entry's difference of dual points and the size `size_k`
    /// stored in `k`'s head, then [`compare_proximity`] on the f64 planes (the same sign, as
    /// `t > 0`).
    #[inline]
    fn compare(&self, u: &[f64; 3], k: u32, size_k: f64, j: &Entry) -> Sign {
        difference_sign(u, &j.point, size_k).unwrap_or_else(|| {
            let gj = self.generator_of(j.link);
            let gk = self.generator_of(k);
            compare_proximity(u, &self.rows[gj as usize], &self.rows[gk as usize])
        })
    }

    /// The size `|P_k*|_1` stored in the head of the cell at `block` (see [`difference_sign`]).
    #[inline]
    fn size_of(&self, block: u32) -> f64 {
        f64::from(self.entries[block as usize].point[0])
    }

    /// Greedy walk from block `start` to a cell with maximal proximity at unit direction
    /// `u`, with the neighbours of that cell that tie with it.
    #[inline]
    fn walk_to_maximum(&self, u: &[f64; 3], start: u32) -> Peak {
        let mut current = start;
        loop {
            match self.step(u, current) {
                Step::Climb(next) => current = next,
                Step::Peak(peak) => return peak,
            }
        }
    }

    /// One step of the greedy walk at unit direction `u` from the cell at block `current`:
    /// to the first neighbour with larger proximity, or, when there is none, the peak.
    #[inline]
    fn step(&self, u: &[f64; 3], current: u32) -> Step {
        let size = self.size_of(current);
        let mut tie = Tie::None;
        let first = current + 2;
        for (j, e) in (first..).zip(self.neighbors_of(current)) {
            match self.compare(u, current, size, e) {
                Sign::Positive => return Step::Climb(e.link),
                Sign::Zero => {
                    tie = match tie {
                        Tie::None => Tie::Edge(j),
                        Tie::Edge(a) => Tie::Two(a - first, j - first),
                        _ => Tie::More,
                    }
                }
                Sign::Negative => {}
            }
        }
        Step::Peak(Peak {
            block: current,
            tie,
        })
    }

    #[inline]
    fn walk(&self, u: &[f64; 3], start: u32) -> u32 {
        self.walk_to_maximum(u, start).block
    }

    /// The Voronoi vertex whose cells are exactly the cells tied at `peak`, when the tie is
    /// the one of two consecutive neighbours (see the module documentation).
    #[inline]
    fn tied_vertex(&self, peak: &Peak) -> Option<u32> {
        let Tie::Two(a, b) = peak.tie else {
            return None;
        };
        let degree = self.entries[peak.block as usize].link;
        // Edge `k` starts at corner `k`, between neighbours `k - 1` and `k` (`a < b`).
        let at = if b == a + 1 {
            b
        } else if a == 0 && b + 1 == degree {
            0
        } else {
            return None;
        };
        let v = self.corners[(peak.block + 2 + at) as usize];
        (v != NO_VERTEX).then_some(v)
    }

    /// The answer at a walk's peak (maximal proximity at `u`): its generator, or with tied
    /// neighbours the smallest generator among the tied cells.
    #[inline]
    fn answer(&self, u: &[f64; 3], peak: Peak) -> u32 {
        let here = self.generator_of(peak.block);
        match peak.tie {
            Tie::None => here,
            Tie::Edge(j) => here.min(self.generator_of(self.entries[j as usize].link)),
            _ => match self.tied_vertex(&peak) {
                Some(v) => self.vertex_owner[v as usize][0],
                None => self.search_owner(u, peak.block),
            },
        }
    }

    /// The smallest generator among the cells tied with `best`, by search.
    #[cold]
    fn search_owner(&self, u: &[f64; 3], best: u32) -> u32 {
        self.tied_blocks(u, best)
            .into_iter()
            .map(|k| self.generator_of(k))
            .min()
            .expect("bug: empty tie set")
    }

    /// Whether the query `u` (not a point cap's direction) at `peak` lies in the union: in
    /// the cap of any tied cell that is not a point, if there is one. All tied cells have the
    /// same proximity `L`, and `u` is in a non-point cap iff `L >= |u|`, so one such cell
    /// decides (see the module documentation for why only points may own `u` otherwise).
    #[inline]
    fn peak_in_union(&self, u: &[f64; 3], peak: Peak) -> bool {
        let inside = |g: u32| direction_in_cap(u, &self.rows[g as usize]) != Sign::Negative;
        let here = self.generator_of(peak.block);
        if self.rows[here as usize][3] < 1.0 {
            return inside(here);
        }
        match peak.tie {
            Tie::None => false,
            Tie::Edge(j) => {
                let other = self.generator_of(self.entries[j as usize].link);
                self.rows[other as usize][3] < 1.0 && inside(other)
            }
            _ => match self.tied_vertex(&peak) {
                Some(v) => {
                    let solid = self.vertex_owner[v as usize][1];
                    solid != NO_VERTEX && inside(solid)
                }
                None => self.tied_blocks(u, peak.block).into_iter().any(|k| {
                    let g = self.generator_of(k);
                    self.rows[g as usize][3] < 1.0 && inside(g)
                }),
            },
        }
    }

    /// The blocks of all cells tied with `best` (which has maximal proximity at `u`), `best`
    /// included: a search over tied neighbours (each tied cell has the proximity of `best`,
    /// so a neighbour ties with `best` iff it ties with the tied cell it neighbours), with a
    /// hash set of the cells seen, so a vertex of degree `k` costs `O(k)`.
    fn tied_blocks(&self, u: &[f64; 3], best: u32) -> Vec<u32> {
        let mut tied = vec![best];
        let mut seen: FxHashSet<u32> = FxHashSet::default();
        seen.insert(best);
        let mut next = 0;
        while next < tied.len() {
            let k = tied[next];
            next += 1;
            let size = self.size_of(k);
            for j in self.neighbors_of(k) {
                if !seen.contains(&j.link) && self.compare(u, k, size, j) == Sign::Zero {
                    seen.insert(j.link);
                    tied.push(j.link);
                }
            }
        }
        tied
    }

    /// The generators of all non-empty cells with maximal proximity at direction `u` taken as
    /// it is (entries of magnitude below 1, not all zero), in no particular order.
    pub(crate) fn tied_generators(&self, u: &[f64; 3]) -> Vec<u32> {
        let peak = self.walk_to_maximum(u, self.start_for(u));
        if let Tie::None = peak.tie {
            return vec![self.generator_of(peak.block)];
        }
        let blocks = self.tied_blocks(u, peak.block);
        blocks.into_iter().map(|k| self.generator_of(k)).collect()
    }

    /// The bucket-centre owner near unit direction `u`.
    #[inline]
    fn start_for(&self, u: &[f64; 3]) -> u32 {
        self.bucket_owner[self.bucket_of(u) as usize]
    }

    /// The bucket of unit direction `u` (its index in `bucket_owner`).
    #[inline]
    fn bucket_of(&self, u: &[f64; 3]) -> u32 {
        let (face, x, y) = grid_cell(u, self.side);
        (face as u32 * self.side + y) * self.side + x
    }

    /// Prefetch the first entries of the cell block at `block`.
    #[inline]
    fn prefetch_block(&self, block: u32) {
        let block = block as usize;
        prefetch(&self.entries[block]);
        if let Some(e) = self.entries.get(block + 4) {
            prefetch(e);
        }
    }

    /// The generator owning direction `u` (any non-zero length; an `[f64; 3]` or a nalgebra
    /// `Vector3<f64>`), exactly, with the tie rule of the module documentation.
    #[inline]
    pub fn locate(&self, u: impl Into<[f64; 3]>) -> u32 {
        match query_point(u.into()) {
            Some(u) => self.answer(&u, self.walk_to_maximum(&u, self.start_for(&u))),
            None => self.first_cell,
        }
    }

    /// A generator with maximal proximity at direction `u` taken as it is (no normalisation,
    /// no tie rule): for callers holding an exact direction such as a cap's centre row.
    /// Requires finite entries of magnitude at most `1 + 2^-51`, not all zero (the filter
    /// [`difference_sign`] assumes `|u_k| <= 1 + 4 U`, `U = 2^-53`).
    pub(crate) fn owner_of_direction(&self, u: &[f64; 3]) -> u32 {
        self.generator_of(self.walk(u, self.start_for(u)))
    }

    /// [`Locator::locate`] for every point, in order; batches of points run in parallel
    /// (see `parallel`).
    pub fn locate_many(&self, points: &[[f64; 3]]) -> Vec<u32> {
        crate::parallel::map_chunks(points.len(), BATCH, |range, out| {
            self.batch(&points[range], out, self.first_cell, false, |q, peak| {
                self.answer(q, peak)
            })
        })
    }

    /// [`Locator::locate_in_union`] for every point, in order, in parallel batches as
    /// [`Locator::locate_many`].
    pub fn locate_in_union_many(&self, points: &[[f64; 3]]) -> Vec<(u32, bool)> {
        crate::parallel::map_chunks(points.len(), BATCH, |range, out| {
            let none = (self.first_cell, false);
            self.batch(&points[range], out, none, true, |q, peak| {
                self.owner_and_membership(q, peak)
            })
        })
    }

    /// `answer(q, peak)` for every point of `points` with a direction `q` (`none` for the
    /// others), appended to `out` in order.
    ///
    /// The walks of up to `LANES` queries are interleaved, one step of each in turn: when a
    /// walk moves to a cell, that cell's block is prefetched and read only after the other
    /// lanes' steps, so the memory latencies of the walks overlap; each query's bucket is
    /// prefetched `LANES` queries before its walk starts. With `reads_plane` (an `answer`
    /// that reads the plane of the peak's generator) a walk that has reached its peak
    /// prefetches that plane and answers one round later. Each walk is the one
    /// [`Locator::walk_to_maximum`] takes, so the answers do not depend on the interleaving.
    #[inline]
    fn batch<T: Copy>(
        &self,
        points: &[[f64; 3]],
        out: &mut Vec<T>,
        none: T,
        reads_plane: bool,
        answer: impl Fn(&[f64; 3], Peak) -> T,
    ) {
        const LANES: usize = 16;
        let base = out.len();
        out.resize(base + points.len(), none);
        let queries: Vec<Option<([f64; 3], u32)>> = points
            .iter()
            .map(|&u| query_point(u).map(|q| (q, self.bucket_of(&q))))
            .collect();
        // The walks under way: query index, direction, state.
        let mut lanes: Vec<(usize, [f64; 3], Lane)> = Vec::with_capacity(LANES);
        let mut next = 0;
        loop {
            while lanes.len() < LANES && next < queries.len() {
                if let Some(Some((_, bucket))) = queries.get(next + LANES) {
                    prefetch(&self.bucket_owner[*bucket as usize]);
                }
                if let Some((u, bucket)) = queries[next] {
                    let block = self.bucket_owner[bucket as usize];
                    self.prefetch_block(block);
                    lanes.push((next, u, Lane::Walking(block)));
                }
                next += 1;
            }
            if lanes.is_empty() {
                return;
            }
            // One step of every lane; a finished lane is replaced by the last one, which has
            // not yet stepped in this round.
            let mut k = 0;
            while k < lanes.len() {
                let (index, u, state) = lanes[k];
                let peak = match state {
                    Lane::Walking(block) => match self.step(&u, block) {
                        Step::Climb(next_block) => {
                            self.prefetch_block(next_block);
                            lanes[k].2 = Lane::Walking(next_block);
                            k += 1;
                            continue;
                        }
                        Step::Peak(peak) if reads_plane => {
                            prefetch(&self.rows[self.generator_of(peak.block) as usize]);
                            lanes[k].2 = Lane::Answering(peak);
                            k += 1;
                            continue;
                        }
                        Step::Peak(peak) => peak,
                    },
                    Lane::Answering(peak) => peak,
                };
                out[base + index] = answer(&u, peak);
                lanes.swap_remove(k);
            }
        }
    }

    /// Whether direction `u` lies in the union of the closed caps, exactly (see the module
    /// documentation): in a point cap's direction, or in the cap of the owner when that is not
    /// a point, or, when a point owns `u`, in the cap of a tied non-point cell. `u` is an
    /// `[f64; 3]` or a nalgebra `Vector3<f64>`.
    pub fn in_union(&self, u: impl Into<[f64; 3]>) -> bool {
        self.locate_in_union(u).1
    }

    /// [`Locator::locate`] and [`Locator::in_union`] together, from one walk: the owner of
    /// direction `u` and whether `u` lies in the union of the caps.
    #[inline]
    pub fn locate_in_union(&self, u: impl Into<[f64; 3]>) -> (u32, bool) {
        match query_point(u.into()) {
            Some(q) => self.owner_and_membership(&q, self.walk_to_maximum(&q, self.start_for(&q))),
            None => (self.first_cell, false),
        }
    }

    /// The owner and the membership of query `u` at its walk's peak.
    #[inline]
    fn owner_and_membership(&self, u: &[f64; 3], peak: Peak) -> (u32, bool) {
        let inside = self.is_point_direction(u) || self.peak_in_union(u, peak);
        (self.answer(u, peak), inside)
    }

    /// Whether `u` is exactly the direction of a point cap.
    fn is_point_direction(&self, u: &[f64; 3]) -> bool {
        !self.points.is_empty()
            && self
                .points
                .get(&direction_key(u))
                .is_some_and(|list| list.iter().any(|p| same_direction(p, u)))
    }
}

/// The hash key of a direction: the bits of `u` normalised in f64. Vectors with exactly the
/// same direction give the same key: [`normalise`] first divides by the largest magnitude,
/// whose correctly rounded quotients depend only on the exact ratios.
fn direction_key(u: &[f64; 3]) -> [u64; 3] {
    normalise(*u)
        .expect("bug: the key of a zero direction")
        .map(f64::to_bits)
}

/// Relative error factor of the filter of [`difference_sign`] on `|D~|_1` (twice the bound).
const DIFFERENCE_FILTER: f64 = 1.2e-7;

/// Error factor of the filter of [`difference_sign`] on `|P~_k|_1` (over twice the bound).
const DUAL_POINT_FILTER: f64 = 1e-15;

/// Absolute guard of the filter of [`difference_sign`] against underflow.
const DIFFERENCE_UNDERFLOW: f64 = 1e-36;

/// `sign(u . (P_j* - P_k*))` for the dual points `P* = c / t` of two planes, when a float
/// filter decides it: `difference` is `D~ = f32(P~_j - P~_k)` (the f64 dual points
/// `P~ = fl(c / t)` subtracted in f64, then rounded to f32) and `size_k` is `|P~_k|_1`
/// rounded to f32. The query `u` has entries of magnitude at most `1 + 4 U`.
///
/// Bound, per coordinate `x`, with `U = 2^-53`: `P~_x` is within `U |P_x|` of `P_x`, the f64
/// difference within `U` of the difference of the `P~` and `D~_x` within `2^-24` of that, so
/// `D~_x` is within `(2^-24 + 2 U)(1 + 2^-22) |D~_x| + U (|P_jx| + |P_kx|)` of
/// `P_jx - P_kx`; with `|P_jx| <= |P_kx| + |P_jx - P_kx|` the second term is at most
/// `2 U (1 + 3 U) |P~_kx|` plus a multiple of `U |D~_x|`. The f64 dot product adds
/// `gamma(3) sum |u_x D~_x|`. In all, the computed `u . D~` is within
/// `6.0e-8 |D~|_1 + 2.3e-16 |P~_k|_1` of `u . (P_j - P_k)`, plus underflow: `2^-150` per
/// coordinate rounded to zero or subnormal in f32, and far less in f64. The constants double
/// those factors (which also covers the f32 rounding of `size_k`), and
/// [`DIFFERENCE_UNDERFLOW`] covers the underflow. A non-finite value (a dual point beyond
/// the f32 range) fails both tests. Because `D~` is the small difference of nearby dual
/// points rather than the dual points themselves, the filter's error shrinks with the
/// spacing of the cells, and it decides queries much closer to the bisector than a filter
/// on the f32 dual points, whose error is about `6e-8 |P|`.
#[inline]
fn difference_sign(u: &[f64; 3], difference: &[f32; 3], size_k: f64) -> Option<Sign> {
    let (value, bound) = difference_and_bound(u, difference, size_k);
    decide(value, bound)
}

/// The computed `u . D~` of [`difference_sign`] and its error bound.
#[inline]
fn difference_and_bound(u: &[f64; 3], difference: &[f32; 3], size_k: f64) -> (f64, f64) {
    let d = difference.map(f64::from);
    let value = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
    let size = d[0].abs() + d[1].abs() + d[2].abs();
    let bound = DIFFERENCE_FILTER * size + DUAL_POINT_FILTER * size_k + DIFFERENCE_UNDERFLOW;
    (value, bound)
}

/// The query direction exactly, scaled into `[0.5, 1)` by a power of two, or `None` for a
/// zero or non-finite vector.
#[inline]
fn query_point(u: [f64; 3]) -> Option<[f64; 3]> {
    scale_to_unit_range(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::{Cap, RadiusUnit};
    use crate::{diagram, Method};
    use num_rational::BigRational as Rational;
    use num_traits::Signed;

    fn exact(x: f64) -> Rational {
        Rational::from_float(x).expect("finite")
    }

    /// `u` is in the cap of row `(c, t)` iff `u . c >= t |u|`: with `u . c >= 0`, iff
    /// `(u . c)^2 >= t^2 |u|^2`, in exact rationals (a formulation without square roots).
    fn in_cap_exactly(u: [f64; 3], row: &Row) -> bool {
        let dot: Rational = (0..3).map(|k| exact(u[k]) * exact(row[k])).sum();
        let uu: Rational = (0..3).map(|k| exact(u[k]) * exact(u[k])).sum();
        let t = exact(row[3]);
        !dot.is_negative() && (&dot * &dot) >= t.clone() * t * uu
    }

    /// The red team's query: (1, 9, 7) against a cap at the pole is decided on the exact
    /// direction of (1, 9, 7), not on its normalisation rounded twice.
    #[test]
    fn queries_are_not_normalised() {
        let cap =
            Cap::from_vector([0.0, 0.0, 1.0], 0.912724034441894, RadiusUnit::Radians).unwrap();
        let d = diagram(&[cap], Method::Clip).unwrap();
        let locator = Locator::new(&d);
        assert!(in_cap_exactly([1.0, 9.0, 7.0], &cap.plane()));
        assert!(locator.in_union([1.0, 9.0, 7.0]));
        // Integer queries near the circles of random caps, against the exact test.
        let mut state = 5u64;
        let mut next = || crate::planes::splitmix64(&mut state);
        let caps: Vec<Cap> = (0..40)
            .map(|_| {
                let v = [0, 1, 2].map(|_| (next() % 41) as f64 - 20.0);
                let v = if v == [0.0; 3] { [1.0, 0.0, 0.0] } else { v };
                Cap::from_vector(
                    v,
                    0.1 + (next() % 1000) as f64 / 1500.0,
                    RadiusUnit::Radians,
                )
                .unwrap()
            })
            .collect();
        let d = diagram(&caps, Method::Hull).unwrap();
        let locator = Locator::new(&d);
        for _ in 0..20_000 {
            let u = [0, 1, 2].map(|_| (next() % 201) as f64 - 100.0);
            if u == [0.0; 3] {
                continue;
            }
            let inside = caps.iter().any(|c| in_cap_exactly(u, &c.plane()));
            assert_eq!(locator.in_union(u), inside, "{u:?}");
            // The owner has the largest proximity at the exact direction u.
            let owner = locator.locate(u);
            let best = &caps[owner as usize].plane();
            for c in &caps {
                assert_ne!(
                    compare_proximity(&u, &c.plane(), best),
                    Sign::Positive,
                    "{u:?}"
                );
            }
        }
    }

    /// The filter of [`difference_sign`] never contradicts the exact comparison on queries
    /// near the bisectors of Delaunay neighbours spaced normally, 1e-9 and 1e-12 rad apart,
    /// and with either of its two error factors taken 100 times smaller it does: so neither
    /// is much larger than it needs to be, and the test fails if either were too small.
    #[test]
    fn difference_filter_is_sound_and_tight() {
        let mut state = 17u64;
        let mut next = || crate::planes::splitmix64(&mut state);
        let mut uniform = move || (next() >> 11) as f64 / (1u64 << 53) as f64;
        let mut caps = Vec::new();
        for i in 0..3_000 {
            let v = [0, 1, 2].map(|_| 2.0 * uniform() - 1.0);
            if v == [0.0; 3] {
                continue;
            }
            caps.push(Cap::from_vector(v, 0.02 + 0.03 * uniform(), RadiusUnit::Radians).unwrap());
            if i % 3 == 0 {
                // A twin 1e-9 or 1e-12 rad away, of the same radius: dual points as close.
                let gap = if i % 2 == 0 { 1e-9 } else { 1e-12 };
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let w = [
                    v[0] / n + gap * v[1] / n,
                    v[1] / n - gap * v[0] / n,
                    v[2] / n,
                ];
                caps.push(
                    Cap::from_vector(w, caps.last().unwrap().radius(), RadiusUnit::Radians)
                        .unwrap(),
                );
            }
        }
        let d = diagram(&caps, Method::Hull).unwrap();
        let locator = Locator::new(&d);
        let (mut decided, mut wrong, mut wrong_difference, mut wrong_dual) = (0, 0, 0, 0);
        let mut block = 0u32;
        let mut queries = 0;
        while (block as usize) < locator.entries.len() {
            let size_k = locator.size_of(block);
            let k = locator.generator_of(block);
            for e in locator.neighbors_of(block).to_vec() {
                let j = locator.generator_of(e.link);
                let (rj, rk) = (&locator.rows[j as usize], &locator.rows[k as usize]);
                let dual = |r: &Row| [r[0] / r[3], r[1] / r[3], r[2] / r[3]];
                let (pj, pk) = (dual(rj), dual(rk));
                let diff = [0, 1, 2].map(|x| pj[x] - pk[x]);
                let norm2: f64 = diff.iter().map(|x| x * x).sum();
                for _ in 0..4 {
                    // A point of the bisector plane `u . D = 0`, moved off it by a relative
                    // distance between 1e-15 and 1e-5.
                    let w = [0, 1, 2].map(|_| 2.0 * uniform() - 1.0);
                    let along = (w[0] * diff[0] + w[1] * diff[1] + w[2] * diff[2]) / norm2;
                    let off = 10f64.powf(-5.0 - 10.0 * uniform())
                        * if uniform() < 0.5 { -1.0 } else { 1.0 };
                    let raw =
                        [0, 1, 2].map(|x| w[x] - along * diff[x] + off * diff[x] / norm2.sqrt());
                    let Some(u) = query_point(raw) else { continue };
                    queries += 1;
                    let exact = compare_proximity(&u, rj, rk);
                    let (value, bound) = difference_and_bound(&u, &e.point, size_k);
                    let size: f64 = e.point.iter().map(|&x| f64::from(x).abs()).sum();
                    let claims = |bound: f64| {
                        (value > bound && exact != Sign::Positive)
                            || (value < -bound && exact != Sign::Negative)
                    };
                    if let Some(sign) = difference_sign(&u, &e.point, size_k) {
                        decided += 1;
                        wrong += usize::from(sign != exact);
                    }
                    let small_difference = bound - 0.99 * DIFFERENCE_FILTER * size;
                    wrong_difference += usize::from(claims(small_difference));
                    let small_dual = bound - 0.99 * DUAL_POINT_FILTER * size_k;
                    wrong_dual += usize::from(claims(small_dual));
                }
            }
            block += 2 + locator.entries[block as usize].link;
        }
        assert_eq!(wrong, 0, "the filter contradicted the exact sign");
        assert!(decided > queries / 10, "{decided} of {queries} decided");
        assert!(
            wrong_difference > 0,
            "DIFFERENCE_FILTER / 100 is never caught"
        );
        assert!(wrong_dual > 0, "DUAL_POINT_FILTER / 100 is never caught");
    }

    /// At a vertex shared by every cell (caps on the equator, queries at the poles) the tie
    /// search finds all of them and answers the smallest generator.
    #[test]
    fn high_degree_ties() {
        let k = 997;
        let caps: Vec<Cap> = (0..k)
            .map(|i| {
                let lon = 360.0 * ((i * 389) % k) as f64 / k as f64;
                Cap::from_lon_lat(lon, 0.0, 0.1, RadiusUnit::Degrees).unwrap()
            })
            .collect();
        for method in [Method::Clip, Method::Hull] {
            let d = diagram(&caps, method).unwrap();
            let locator = Locator::new(&d);
            for pole in [[0.0, 0.0, 1.0], [0.0, 0.0, -3.0]] {
                let mut tied = locator.tied_generators(&scale_to_unit_range(pole).unwrap());
                tied.sort_unstable();
                assert_eq!(tied, (0..k as u32).collect::<Vec<_>>());
                assert_eq!(locator.locate(pole), 0);
                assert!(!locator.in_union(pole));
            }
        }
    }

    /// A query at a vertex of `k` cells does a bounded number of exact comparisons, not one
    /// per tied cell: 9,999 equator caps (a flat diagram, every cell tied at the poles) and
    /// the same with a cap at the south pole (the north pole a facet of degree 9,999), with
    /// answers against brute force.
    #[test]
    fn ties_at_high_degree_vertices_cost_no_search() {
        use crate::predicates::exact_counts;
        let k = 9_999;
        let mut caps: Vec<Cap> = (0..k)
            .map(|i| {
                let lon = 360.0 * ((i * 3_889) % k) as f64 / k as f64;
                Cap::from_lon_lat(lon, 0.0, 0.1, RadiusUnit::Degrees).unwrap()
            })
            .collect();
        for south in [false, true] {
            if south {
                caps.push(Cap::from_lon_lat(0.0, -90.0, 30.0, RadiusUnit::Degrees).unwrap());
            }
            let d = diagram(&caps, Method::Hull).unwrap();
            let locator = Locator::new(&d);
            let poles: Vec<[f64; 3]> = (0..400)
                .map(|q| [0.0, 0.0, if q % 2 == 0 || south { 1.0 } else { -2.0 }])
                .collect();
            let before = exact_counts();
            let answers = locator.locate_in_union_many(&poles);
            let exact = exact_counts().since(&before);
            assert!(
                exact.total() <= 8 * poles.len() as u64,
                "{exact:?} exact runs for {} queries",
                poles.len()
            );
            let brute = |u: &[f64; 3]| {
                let rows: Vec<Row> = caps.iter().map(|c| c.plane()).collect();
                let mut best = 0;
                for i in 1..rows.len() {
                    if compare_proximity(u, &rows[i], &rows[best]) == Sign::Positive {
                        best = i;
                    }
                }
                (0..rows.len() as u32)
                    .find(|&i| {
                        d.cell(i).is_some()
                            && compare_proximity(u, &rows[i as usize], &rows[best]) == Sign::Zero
                    })
                    .unwrap()
            };
            let expected = [[0.0, 0.0, 1.0], [0.0, 0.0, -2.0]].map(|u| brute(&u));
            for (u, &(cell, inside)) in poles.iter().zip(&answers) {
                assert_eq!(cell, expected[usize::from(u[2] < 0.0)], "{u:?}");
                assert!(!inside);
            }
        }
    }
}
