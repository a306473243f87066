//! The incremental triangulated hull of full-dimensional dual point sets, and its conversion
//! into polygon facets.
//!
//! Storage is a flat triangle array (corners, neighbour per edge, a cached `orient4` filter)
//! over local point ids in insertion order, with a free list for the slots of deleted
//! triangles. Invariants between insertions:
//!
//! - every live triangle `(a, b, c)` is counter-clockwise seen from outside: every inserted
//!   point `d` gives `orient4(a, b, c, d)` `Positive` or `Zero`;
//! - `neighbor[t][k]` is the live triangle on the other side of the edge from corner `k` to
//!   corner `k + 1`, which runs the other way round in it, as its edge `twin(k)` (stored in
//!   `t`, so that crossing an edge needs no search);
//! - the triangles form a closed surface, the boundary of the hull of the inserted points.
//!   Coplanar neighbours are allowed (flat facets end up triangulated) and are merged at the
//!   end;
//! - a clear bit `k` of `t`'s `flat` means that `t` and `neighbor[t][k]` are proven not
//!   coplanar, so the merge at the end tests only the edges whose bit is set;
//! - every live triangle's mark is `UNTESTED` (an insertion marks only the triangles it
//!   tests: the visible ones die, the others are on the horizon and are reset there).

use crate::diagram::FacetComplex;
use crate::planes::splitmix64;
use crate::predicates::{orient4, InteriorReference, Orient4Cache, Row, Sign};
use crate::prefetch::prefetch;

/// Corner value of a deleted triangle slot.
const DEAD: u32 = u32::MAX;
/// Mark of a triangle not tested against the point being inserted.
const UNTESTED: u8 = 0;
/// Mark of a triangle that sees the point being inserted strictly.
const VISIBLE: u8 = 1;
/// Mark of a tested triangle whose plane has the point being inserted strictly beneath.
const BENEATH: u8 = 2;
/// Mark of a tested triangle whose plane contains the point being inserted.
const ON_PLANE: u8 = 3;
/// Mark of a triangle collected into a merged facet.
const MEMBER: u8 = 4;
/// Marks an unset entry of a per-vertex or per-triangle table.
const UNSET: u32 = u32::MAX;

/// One triangle, in one 64-byte cache line: what a walk step or a visibility test reads,
/// including its mark.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Triangle {
    /// Corners (local point ids), counter-clockwise from outside; `[DEAD; 3]` for a free slot.
    corners: [u32; 3],
    /// `neighbors[k]`: the triangle across the edge from `corners[k]` to `corners[k + 1]`.
    neighbors: [u32; 3],
    /// `orient4` filter of the triangle's plane.
    cache: Orient4Cache,
    /// Where the point being inserted lies with respect to the triangle's plane (`UNTESTED`,
    /// `VISIBLE`, `BENEATH`, `ON_PLANE`); `MEMBER` while merging facets.
    mark: u8,
    /// Bit `k` clear: the triangle and `neighbors[k]` are proven not coplanar.
    flat: u8,
    /// Bits `2k, 2k + 1`: the index of the shared edge in `neighbors[k]`.
    twins: u8,
}

impl Triangle {
    /// The index of edge `k` in the neighbour across it.
    fn twin(&self, k: usize) -> usize {
        usize::from(self.twins >> (2 * k) & 3)
    }

    /// Set the neighbour across edge `k` to `u`, where the edge has index `j`; `flat`: whether
    /// the two may be coplanar.
    fn set_edge(&mut self, k: usize, u: u32, j: usize, flat: bool) {
        self.neighbors[k] = u;
        self.twins = (self.twins & !(3 << (2 * k))) | ((j as u8) << (2 * k));
        self.flat = (self.flat & !(1 << k)) | (u8::from(flat) << k);
    }
}

const _: () = assert!(std::mem::size_of::<Triangle>() == 64);

/// A fresh slot before `allocate` fills it in.
const FREE_SLOT: Triangle = Triangle {
    corners: [DEAD; 3],
    neighbors: [UNSET; 3],
    cache: Orient4Cache::EMPTY,
    mark: UNTESTED,
    flat: 0,
    twins: 0,
};

struct Triangulation {
    /// Rows of the points, indexed by local id (insertion order).
    rows: Vec<Row>,
    triangles: Vec<Triangle>,
    free: Vec<u32>,
    reference: InteriorReference,
    /// Step cap of a walk; `None` for the default.
    walk_limit: Option<usize>,
    /// Walk state: seeds the random edge order.
    random: u64,
    /// The newest triangle, where the next walk starts.
    last: u32,
    /// Per-vertex scratch: the new triangle whose first corner is that vertex.
    starting_at: Vec<u32>,
    /// Scratch lists reused across insertions.
    visible: Vec<u32>,
    /// The horizon edges of the visible region.
    horizon: Vec<HorizonEdge>,
    /// The new triangles of the latest insertion that changed the hull (all live until the
    /// next one), where the next walk looks first.
    created: Vec<u32>,
}

/// The hull of the points with local ids `0..rows.len()` (distinct planes, `rows[l]` the row of
/// local id `l`, generator `generators[l]`), inserted in the order `insertion`, given four of
/// them, `simplex`, whose dual points are affinely independent. Returns its merged polygon
/// facets over the same local ids.
pub(super) fn hull(
    rows: Vec<Row>,
    generators: Vec<u32>,
    insertion: &[u32],
    simplex: [u32; 4],
) -> FacetComplex {
    hull_with_walk_limit(rows, generators, insertion, simplex, None)
}

/// An edge `from -> to` of the horizon of the region visible from a new point: the boundary
/// between a visible triangle and the kept triangle across it.
#[derive(Clone, Copy, Debug)]
struct HorizonEdge {
    from: u32,
    to: u32,
    /// The kept (not visible) triangle across the edge.
    kept: u32,
    /// The index of the edge in the kept triangle.
    back: usize,
    /// Whether the new point lies in the kept triangle's plane.
    on_plane: bool,
}

/// The default step cap of the visibility walk for `slots` triangle slots:
/// `WALK_STEPS_BASE + WALK_STEPS_PER_ROOT * sqrt(slots)`. A walk across a hull of `t` triangles
/// takes about `sqrt(t)` steps, so the cap lets every ordinary walk finish and stops only the
/// rare one that cycles, which the full scan then replaces.
fn default_walk_limit(slots: usize) -> usize {
    const WALK_STEPS_BASE: usize = 64;
    const WALK_STEPS_PER_ROOT: usize = 4;
    WALK_STEPS_BASE + WALK_STEPS_PER_ROOT * (slots as f64).sqrt() as usize
}

/// [`hull`] with the walk's step cap set to `walk_limit` steps (default: [`default_walk_limit`])
/// before the exact full scan takes over. The result does not depend on it.
pub(super) fn hull_with_walk_limit(
    rows: Vec<Row>,
    generators: Vec<u32>,
    insertion: &[u32],
    simplex: [u32; 4],
    walk_limit: Option<usize>,
) -> FacetComplex {
    let mut triangulation = Triangulation::new(rows, simplex);
    triangulation.walk_limit = walk_limit;
    for (i, &p) in insertion.iter().enumerate() {
        // The rows are in local order, not insertion order: start loading the next one.
        if let Some(&next) = insertion.get(i + 1) {
            prefetch(triangulation.row(next));
        }
        if !simplex.contains(&p) {
            triangulation.insert(p);
        }
    }
    triangulation.facets(generators)
}

impl Triangulation {
    /// The tetrahedron on the local points `simplex`, oriented counter-clockwise from outside.
    fn new(rows: Vec<Row>, simplex: [u32; 4]) -> Triangulation {
        let n = rows.len();
        assert!(
            n < (1 << 30),
            "bug: too many points for 32-bit triangle ids"
        );
        let reference = InteriorReference::new(simplex.map(|l| rows[l as usize]));
        let mut t = Triangulation {
            rows,
            triangles: Vec::with_capacity(2 * n),
            free: Vec::new(),
            reference,
            walk_limit: None,
            random: 0x243f_6a88_85a3_08d3,
            last: 0,
            starting_at: vec![UNSET; n],
            visible: Vec::new(),
            horizon: Vec::new(),
            created: Vec::new(),
        };
        // With orient4(a, b, c, d) Positive, d is beneath (a, b, c) and the faces below are
        // counter-clockwise from outside (each is an even permutation away from a, b, c, d
        // with its opposite corner last).
        let [s0, s1, s2, s3] = simplex;
        let (a, b, c, d) = match orient4(t.row(s0), t.row(s1), t.row(s2), t.row(s3)) {
            Sign::Positive => (s0, s1, s2, s3),
            Sign::Negative => (s0, s2, s1, s3),
            Sign::Zero => panic!("bug: initial simplex is flat"),
        };
        // No two faces of a tetrahedron are coplanar: their `flat` bits stay clear.
        let faces = [[a, b, c], [a, c, d], [a, d, b], [b, d, c]];
        for face in faces {
            t.allocate(face);
        }
        // Each directed edge x -> y of one face is y -> x in exactly one other face.
        for f in 0..4 {
            for k in 0..3 {
                let (x, y) = (faces[f][k], faces[f][(k + 1) % 3]);
                let (g, j) = (0..4)
                    .flat_map(|g| (0..3).map(move |j| (g, j)))
                    .find(|&(g, j)| faces[g][j] == y && faces[g][(j + 1) % 3] == x)
                    .expect("bug: tetrahedron edge without a twin");
                t.triangles[f].set_edge(k, g as u32, j, false);
            }
        }
        t
    }

    fn row(&self, p: u32) -> &Row {
        &self.rows[p as usize]
    }

    /// A new triangle slot with these corners (neighbours to be set by the caller). Written
    /// field by field into the slot: a whole `Triangle` built on the stack and copied is
    /// reloaded across the boundaries of its pieces' stores, which stalls store forwarding.
    fn allocate(&mut self, corners: [u32; 3]) -> u32 {
        let cache = Orient4Cache::new(
            self.row(corners[0]),
            self.row(corners[1]),
            self.row(corners[2]),
        );
        let t = self.free.pop().unwrap_or_else(|| {
            self.triangles.push(FREE_SLOT);
            (self.triangles.len() - 1) as u32
        });
        let triangle = &mut self.triangles[t as usize];
        triangle.corners = corners;
        triangle.cache = cache;
        triangle.mark = UNTESTED;
        triangle.flat = 0;
        triangle.twins = 0;
        t
    }

    /// Start loading the triangles next to `t`, which the search of the visible region tests
    /// next.
    fn prefetch_neighbors(&self, t: u32) {
        for u in self.triangles[t as usize].neighbors {
            prefetch(&self.triangles[u as usize]);
        }
    }

    /// `orient4` of triangle `t` with point `p` (exact; `Negative` = `p` strictly beyond).
    #[inline]
    fn side(&self, t: u32, p: u32) -> Sign {
        let triangle = &self.triangles[t as usize];
        let [a, b, c] = triangle.corners;
        triangle
            .cache
            .orient4(self.row(a), self.row(b), self.row(c), self.row(p))
    }

    /// Insert local point `p`: nothing happens when it is inside the hull or on its boundary.
    fn insert(&mut self, p: u32) {
        let Some(seen) = self.find_visible(p) else {
            return;
        };
        // The visible region is connected: a search from `seen` over visible triangles.
        self.visible.clear();
        self.horizon.clear();
        self.visible.push(seen);
        self.triangles[seen as usize].mark = VISIBLE;
        self.prefetch_neighbors(seen);
        let mut next = 0;
        while next < self.visible.len() {
            let t = self.visible[next];
            next += 1;
            for k in 0..3 {
                let u = self.triangles[t as usize].neighbors[k];
                let mut mark = self.triangles[u as usize].mark;
                if mark == VISIBLE {
                    continue;
                }
                if mark == UNTESTED {
                    // Whether u is visible is known only after its test: start loading its
                    // neighbours, which the search reads next if it is, before that.
                    self.prefetch_neighbors(u);
                    mark = match self.side(u, p) {
                        Sign::Negative => VISIBLE,
                        Sign::Zero => ON_PLANE,
                        Sign::Positive => BENEATH,
                    };
                    self.triangles[u as usize].mark = mark;
                    if mark == VISIBLE {
                        self.visible.push(u);
                        continue;
                    }
                }
                let corners = self.triangles[t as usize].corners;
                // The new triangle on this edge needs the rows of its ends.
                prefetch(self.row(corners[k]));
                let back = self.triangles[t as usize].twin(k);
                self.horizon.push(HorizonEdge {
                    from: corners[k],
                    to: corners[(k + 1) % 3],
                    kept: u,
                    back,
                    on_plane: mark == ON_PLANE,
                });
            }
        }

        for &t in &self.visible {
            self.triangles[t as usize].corners = [DEAD; 3];
            self.free.push(t);
        }

        // One triangle (a, b, p) per horizon edge a -> b, glued to the kept triangle across
        // the edge (coplanar exactly when p is in the kept triangle's plane) and to its two new
        // neighbours: across its edge 1 (b -> p) the next one, (b, c, p), at its edge 2, so that
        // the edge indices in the neighbours (`twins`) are known from the start.
        self.created.clear();
        for h in 0..self.horizon.len() {
            let HorizonEdge {
                from: a,
                to: b,
                kept,
                back,
                on_plane,
            } = self.horizon[h];
            let t = self.allocate([a, b, p]);
            let triangle = &mut self.triangles[t as usize];
            triangle.neighbors[0] = kept;
            triangle.twins = back as u8 | 2 << 2 | 1 << 4;
            triangle.flat = u8::from(on_plane);
            let kept = &mut self.triangles[kept as usize];
            kept.set_edge(back, t, 0, on_plane);
            kept.mark = UNTESTED;
            debug_assert_eq!(self.starting_at[a as usize], UNSET, "bug: pinched horizon");
            self.starting_at[a as usize] = t;
            self.created.push(t);
        }
        // (a, b, p) and the next (b, c, p) are coplanar iff orient4(a, b, p, c) is zero; the
        // filter alone proves most of them not.
        for h in 0..self.created.len() {
            let t = self.created[h];
            let after = self.starting_at[self.horizon[h].to as usize];
            debug_assert_ne!(after, UNSET, "bug: horizon is not a cycle");
            let c = self.triangles[after as usize].corners[1];
            let flat = u8::from(
                self.triangles[t as usize]
                    .cache
                    .orient4_filter(self.row(c))
                    .is_none(),
            );
            let triangle = &mut self.triangles[t as usize];
            triangle.neighbors[1] = after;
            triangle.flat |= flat << 1;
            let triangle = &mut self.triangles[after as usize];
            triangle.neighbors[2] = t;
            triangle.flat |= flat << 2;
        }
        for edge in &self.horizon {
            self.starting_at[edge.from as usize] = UNSET;
        }
        self.last = *self.created.last().expect("bug: empty horizon");
    }

    /// A triangle that sees `p` strictly, or `None` when `p` is inside the hull or on it.
    ///
    /// First the newest triangles, by the filter alone; then the walk, from the one of them
    /// that `p` is least far beneath by the filter's estimate (the newest triangle at first).
    ///
    /// Walk towards `p` as seen from the interior reference point `v`: leave a triangle across an
    /// edge whose plane through `v` separates the triangle from `p`. When no edge does, `p` is in
    /// the closed cone from `v` over this triangle; if `p` is outside, the ray from `v` to `p`
    /// leaves the hull through this triangle, so the triangle sees `p`: one exact test decides. On
    /// the way, a triangle that the floating-point filter alone proves visible ends the walk early
    /// (coplanar triangles, whose test is exactly zero, cost no exact evaluation). Random edge
    /// order breaks the cycles a visibility walk can run into; a step cap falls back to a full
    /// scan.
    fn find_visible(&mut self, p: u32) -> Option<u32> {
        let cap = self
            .walk_limit
            .unwrap_or_else(|| default_walk_limit(self.triangles.len()));
        // The previous insertion's new triangles are in cache and around the previous point,
        // which the insertion order puts near `p`: one that the filter alone proves to see `p`
        // spares the walk.
        let d = self.row(p);
        let mut t = self.last;
        let mut nearest = f64::INFINITY;
        for &u in &self.created {
            let cache = &self.triangles[u as usize].cache;
            if cache.orient4_filter(d) == Some(Sign::Negative) {
                return Some(u);
            }
            // Otherwise the walk starts where p is least far beneath (a heuristic).
            let estimate = cache.estimate(d);
            if estimate < nearest {
                (t, nearest) = (u, estimate);
            }
        }
        let line = self.reference.line(d);
        let mut entered_by = 3;
        for _ in 0..cap {
            let filter = self.triangles[t as usize].cache.orient4_filter(self.row(p));
            if filter == Some(Sign::Negative) {
                return Some(t);
            }
            self.prefetch_neighbors(t);
            let corners = self.triangles[t as usize].corners;
            let start = (splitmix64(&mut self.random) % 3) as usize;
            let mut moved = false;
            for e in 0..3 {
                let k = (start + e) % 3;
                if k == entered_by {
                    continue;
                }
                let (a, b) = (corners[k], corners[(k + 1) % 3]);
                if line.orient(self.row(a), self.row(b)) == Sign::Positive {
                    entered_by = self.triangles[t as usize].twin(k);
                    t = self.triangles[t as usize].neighbors[k];
                    moved = true;
                    break;
                }
            }
            if !moved {
                return (self.side(t, p) == Sign::Negative).then_some(t);
            }
        }
        (0..self.triangles.len() as u32)
            .filter(|&t| self.triangles[t as usize].corners[0] != DEAD)
            .find(|&t| self.side(t, p) == Sign::Negative)
    }

    /// Merge coplanar neighbours into polygon facets and drop corners that are not hull
    /// vertices; local id `l` is generator `generators[l]`.
    fn facets(mut self, generators: Vec<u32>) -> FacetComplex {
        let slots = self.triangles.len();
        let live = |t: usize| self.triangles[t].corners[0] != DEAD;
        // Union-find over triangles joined by coplanar neighbours, set up at the first join
        // (empty: every triangle is its own root); every edge not proven non-coplanar is tested
        // once, from its triangle with the smaller slot.
        let mut parent: Vec<u32> = Vec::new();
        let root = |parent: &mut Vec<u32>, mut t: u32| {
            if parent.is_empty() {
                return t;
            }
            while parent[t as usize] != t {
                let up = parent[parent[t as usize] as usize];
                parent[t as usize] = up;
                t = up;
            }
            t
        };
        for t in (0..slots).filter(|&t| live(t)) {
            let triangle = &self.triangles[t];
            for k in 0..3 {
                let u = triangle.neighbors[k];
                if triangle.flat & (1 << k) == 0 || (u as usize) < t {
                    continue;
                }
                let (a, b) = (triangle.corners[k], triangle.corners[(k + 1) % 3]);
                let far = self.triangles[u as usize]
                    .corners
                    .into_iter()
                    .find(|&x| x != a && x != b)
                    .expect("bug: neighbour shares all corners");
                if self.side(t as u32, far) == Sign::Zero {
                    if parent.is_empty() {
                        parent = (0..slots as u32).collect();
                    }
                    let (rt, ru) = (root(&mut parent, t as u32), root(&mut parent, u));
                    parent[rt.max(ru) as usize] = rt.min(ru);
                }
            }
        }
        // The side tests are done: the rows and the insertion scratch go before the complex
        // is allocated.
        let point_count = self.rows.len();
        self.rows = Vec::new();
        self.starting_at = Vec::new();
        let mut complex = FacetComplex::new(generators);
        if parent.is_empty() {
            // No coplanar neighbours: every live triangle is a facet. Facets are numbered by
            // their smallest corner (a counting sort), so that the builder, walking the cells
            // in local order, meets them nearly in order too.
            let smallest = |t: &Triangle| t.corners.into_iter().min().unwrap_or(DEAD) as usize;
            let mut start = vec![0u32; point_count + 1];
            for triangle in self.triangles.iter().filter(|t| t.corners[0] != DEAD) {
                start[smallest(triangle) + 1] += 1;
            }
            for l in 1..start.len() {
                start[l] += start[l - 1];
            }
            let facets = start[point_count] as usize;
            let mut facet_of = vec![UNSET; slots];
            for (t, triangle) in self.triangles.iter().enumerate() {
                if triangle.corners[0] != DEAD {
                    let first = &mut start[smallest(triangle)];
                    facet_of[t] = *first;
                    *first += 1;
                }
            }
            complex.offsets = (0..=facets as u32).map(|f| 3 * f).collect();
            complex.corners = vec![0; 3 * facets];
            complex.across = vec![0; 3 * facets];
            for (t, triangle) in self.triangles.iter().enumerate() {
                if triangle.corners[0] != DEAD {
                    let f = 3 * facet_of[t] as usize;
                    complex.corners[f..f + 3].copy_from_slice(&triangle.corners);
                    let across = triangle.neighbors.map(|u| facet_of[u as usize]);
                    complex.across[f..f + 3].copy_from_slice(&across);
                }
            }
            return complex;
        }
        // Facets numbered in slot order of their first triangle (the union-find root).
        let mut facet_of = vec![UNSET; slots];
        let mut first_triangle: Vec<u32> = Vec::with_capacity(slots);
        for t in (0..slots).filter(|&t| live(t)) {
            let r = root(&mut parent, t as u32) as usize;
            if facet_of[r] == UNSET {
                facet_of[r] = first_triangle.len() as u32;
                first_triangle.push(r as u32);
            }
            facet_of[t] = facet_of[r];
        }
        drop(parent);

        complex.offsets.reserve(first_triangle.len());
        complex.corners.reserve(3 * first_triangle.len());
        complex.across.reserve(3 * first_triangle.len());
        let mut members: Vec<u32> = Vec::new();
        let mut boundary: Vec<(u32, u32)> = Vec::new();
        for (facet, &first) in first_triangle.iter().enumerate() {
            let facet = facet as u32;
            let triangle = &self.triangles[first as usize];
            let across = triangle.neighbors.map(|u| facet_of[u as usize]);
            if !across.contains(&facet) {
                complex.push_facet(&triangle.corners, &across);
                continue;
            }
            // Every live triangle is UNTESTED now: MEMBER marks triangles already collected.
            members.clear();
            members.push(first);
            self.triangles[first as usize].mark = MEMBER;
            let mut next = 0;
            while next < members.len() {
                let t = members[next];
                next += 1;
                for u in self.triangles[t as usize].neighbors {
                    if facet_of[u as usize] == facet && self.triangles[u as usize].mark != MEMBER {
                        self.triangles[u as usize].mark = MEMBER;
                        members.push(u);
                    }
                }
            }
            self.boundary_cycle(&members, facet, &facet_of, &mut boundary);
            // A boundary point whose two boundary edges border the same facet lies inside that
            // hull edge (two facets of a convex polytope share at most one segment): drop it.
            let m = boundary.len();
            let start = complex.corners.len();
            for k in 0..m {
                let before = boundary[(k + m - 1) % m].1;
                let (corner, across) = boundary[k];
                if before != across {
                    complex.corners.push(corner);
                    complex.across.push(across);
                }
            }
            assert!(
                complex.corners.len() - start >= 3,
                "bug: merged facet with fewer than three corners"
            );
            complex.offsets.push(complex.corners.len() as u32);
        }
        complex
    }

    /// The boundary of one merged facet (its triangles `members`) as `(start point, facet
    /// across)` per boundary edge, in counter-clockwise order from outside.
    fn boundary_cycle(
        &self,
        members: &[u32],
        facet: u32,
        facet_of: &[u32],
        boundary: &mut Vec<(u32, u32)>,
    ) {
        boundary.clear();
        let (t0, k0) = members
            .iter()
            .find_map(|&t| {
                (0..3)
                    .find(|&k| facet_of[self.triangles[t as usize].neighbors[k] as usize] != facet)
                    .map(|k| (t, k))
            })
            .expect("bug: merged facet without boundary");
        let (mut t, mut k) = (t0, k0);
        loop {
            let u = self.triangles[t as usize].neighbors[k];
            boundary.push((self.triangles[t as usize].corners[k], facet_of[u as usize]));
            // Turn around the edge's end point inside the facet to the next boundary edge.
            let end = self.triangles[t as usize].corners[(k + 1) % 3];
            k = (k + 1) % 3;
            loop {
                let u = self.triangles[t as usize].neighbors[k];
                if facet_of[u as usize] != facet {
                    break;
                }
                t = u;
                k = (0..3)
                    .find(|&j| self.triangles[t as usize].corners[j] == end)
                    .expect("bug: neighbour does not contain the shared corner");
            }
            if (t, k) == (t0, k0) {
                break;
            }
            assert!(
                boundary.len() <= 3 * members.len(),
                "bug: facet boundary does not close"
            );
        }
    }
}
