//! The clipped polytope `I_v` as a half-edge structure over its vertices.
//!
//! A polytope vertex is the point where three or more planes meet. It is stored as the cycle of
//! its planes `f_0, ..., f_{k-1}`, counter-clockwise seen from outside the polytope; in the dual
//! picture this cycle is a facet of conv(G*) with those corners, in the same order. Half-edge
//! `j` of the vertex is the polytope edge that leaves it between faces `f_j` and `f_{j+1}`
//! (in the dual: the hull edge from corner `f_j` to corner `f_{j+1}`).
//!
//! Below, `start[h]`, `next[h]`, `prev[h]` and `vertex[h]` are the fields of half-edge record `edges[h]`,
//! `first[v]` that of vertex record `vertices[v]`.
//!
//! Invariants (checked by [`Polytope::check`] in tests):
//! - the twin of half-edge `h` is `h ^ 1`: the same polytope edge seen from its other end;
//! - `vertex[next[h]] == vertex[h]`, and following `next` from `first[v]` runs once around the
//!   cycle of `v` (at least three half-edges) and back; `prev[next[h]] == h`;
//! - the edge's faces agree at both ends: `start[h ^ 1] == start[next[h]]` (the face after the
//!   edge at one end is the face before it at the other), so `vertex[h ^ 1] != vertex[h]`;
//! - no three consecutive planes of a cycle share a line (no face has a zero angle at a vertex,
//!   no edge has zero length), and every plane through a vertex that bounds the polytope is in
//!   the vertex's cycle;
//! - `planes[v]` of vertex record `vertices[v]` are three consecutive planes of its cycle (the
//!   side tests read them; any three consecutive planes give the same sign);
//! - free vertex slots have `first == FREE` and are listed in `free_vertices`; free half-edge
//!   pairs are listed by their even index in `free_pairs`, are referenced by nothing (but
//!   perhaps a fan's sample, which checks what it reads) and name the vertex [`FREE`] (after
//!   the clip that frees them).

use super::fan::Fans;
use crate::diagram::FacetComplex;
use rustc_hash::FxHashMap;

/// `first[v]` of a vertex slot that is free.
pub(super) const FREE: u32 = u32::MAX;

/// A convex polytope given by its vertices, each the ccw cycle of its planes (plane ids are row
/// indices of the caller's rows), with twin half-edges by `index ^ 1`.
///
/// Half-edges and vertices are arrays of records, so that the few fields a clip reads of one
/// half-edge (or one vertex) share a cache line.
#[derive(Clone, Debug, Default)]
pub(super) struct Polytope {
    pub(super) edges: Vec<HalfEdge>,
    pub(super) vertices: Vec<Vertex>,
    pub(super) free_vertices: Vec<u32>,
    pub(super) free_pairs: Vec<u32>,
    /// Random access to the cycles of high-degree vertices, for the ascent.
    pub(super) fans: Fans,
}

/// One half-edge.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct HalfEdge {
    /// The plane at which the half-edge starts in its vertex's cycle.
    pub(super) start: u32,
    /// The next half-edge counter-clockwise around the same vertex.
    pub(super) next: u32,
    /// The previous half-edge around the same vertex, so that a clip can walk from the cut
    /// side of a vertex to the end of its kept half-edges without walking all of them.
    pub(super) prev: u32,
    /// The vertex that owns the half-edge.
    pub(super) vertex: u32,
}

/// One vertex slot.
#[derive(Clone, Copy, Debug)]
pub(super) struct Vertex {
    /// Three consecutive planes of the cycle, so that a side test reads no half-edge.
    pub(super) planes: [u32; 3],
    /// One half-edge of the vertex, or [`FREE`].
    pub(super) first: u32,
    /// The `generation << 2 | side` mark of the clip in progress (see `clipping.rs`).
    pub(super) stamp: u32,
}

impl Polytope {
    /// The polytope whose vertex `v` has the planes `cycles[v]` (ccw seen from outside). The
    /// cycles must describe a closed polytope: every edge `a -> b` of one cycle appears as
    /// `b -> a` in exactly one other.
    pub(super) fn from_cycles(cycles: &[Vec<u32>]) -> Polytope {
        let mut polytope = Polytope::default();
        let mut waiting: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        let mut halves = Vec::new();
        for cycle in cycles {
            assert!(
                cycle.len() >= 3,
                "bug: a polytope vertex on fewer than 3 planes"
            );
            let v = polytope.alloc_vertex([cycle[0], cycle[1], cycle[2]]);
            halves.clear();
            for j in 0..cycle.len() {
                let (a, b) = (cycle[j], cycle[(j + 1) % cycle.len()]);
                let h = match waiting.remove(&(b, a)) {
                    Some(twin) => twin ^ 1,
                    None => {
                        let h = polytope.alloc_pair();
                        waiting.insert((a, b), h);
                        h
                    }
                };
                polytope.edges[h as usize].start = a;
                polytope.edges[h as usize].vertex = v;
                halves.push(h);
            }
            for j in 0..halves.len() {
                let following = halves[(j + 1) % halves.len()];
                polytope.edges[halves[j] as usize].next = following;
                polytope.edges[following as usize].prev = halves[j];
            }
            polytope.vertices[v as usize].first = halves[0];
        }
        assert!(waiting.is_empty(), "bug: polytope cycles do not close up");
        polytope
    }

    /// Room for the clips of `planes` planes without moving the arrays: a polytope with `f`
    /// faces has at most `2f - 4` vertices and `6f - 12` half-edges, and slots are only added
    /// when none is free (pages reserved but never written cost nothing).
    pub(super) fn reserve(&mut self, planes: usize) {
        self.vertices
            .reserve((2 * planes).saturating_sub(self.vertices.len()));
        self.edges
            .reserve((6 * planes).saturating_sub(self.edges.len()));
    }

    /// A free half-edge pair (its even index), recycled when possible.
    pub(super) fn alloc_pair(&mut self) -> u32 {
        if let Some(h) = self.free_pairs.pop() {
            return h;
        }
        let h = self.edges.len() as u32;
        assert!(h < u32::MAX - 2, "bug: more half-edges than u32 indices");
        self.edges.extend([HalfEdge::default(); 2]);
        h
    }

    /// A free vertex slot, recycled when possible, for a vertex with the consecutive planes
    /// `planes`; its mark is cleared.
    pub(super) fn alloc_vertex(&mut self, planes: [u32; 3]) -> u32 {
        let vertex = Vertex {
            planes,
            first: FREE,
            stamp: 0,
        };
        match self.free_vertices.pop() {
            Some(v) => {
                self.vertices[v as usize] = vertex;
                v
            }
            None => {
                assert!(
                    self.vertices.len() < FREE as usize,
                    "bug: more vertices than u32 indices"
                );
                self.vertices.push(vertex);
                (self.vertices.len() - 1) as u32
            }
        }
    }

    /// The half-edges of vertex `v`, counter-clockwise from `first[v]`.
    #[cfg(test)]
    pub(super) fn half_edges(&self, v: u32) -> HalfEdges<'_> {
        let first = self.vertices[v as usize].first;
        debug_assert_ne!(first, FREE, "bug: walking a free vertex");
        HalfEdges {
            edges: &self.edges,
            first,
            current: Some(first),
        }
    }

    /// The half-edges of vertex `v` outward from `first[v]`, alternately after and before it:
    /// a scan for one half-edge with some property that lies near `first[v]` on either side
    /// stops after a few steps, even at a vertex of high degree.
    pub(super) fn half_edges_outward(&self, v: u32) -> Outward<'_> {
        let first = self.vertices[v as usize].first;
        debug_assert_ne!(first, FREE, "bug: walking a free vertex");
        Outward {
            edges: &self.edges,
            forward: first,
            backward: self.prev(first),
            turn_back: false,
            done: false,
        }
    }

    /// The plane at which half-edge `h` starts.
    #[inline]
    pub(super) fn start(&self, h: u32) -> u32 {
        self.edges[h as usize].start
    }

    /// The half-edge after `h` around its vertex.
    #[inline]
    pub(super) fn next(&self, h: u32) -> u32 {
        self.edges[h as usize].next
    }

    /// The half-edge before `h` around its vertex.
    #[inline]
    pub(super) fn prev(&self, h: u32) -> u32 {
        self.edges[h as usize].prev
    }

    /// One half-edge of vertex `v`.
    #[inline]
    pub(super) fn first(&self, v: u32) -> u32 {
        self.vertices[v as usize].first
    }

    /// The plane at the end of half-edge `h` (the face after the edge at its vertex).
    #[inline]
    pub(super) fn end(&self, h: u32) -> u32 {
        self.edges[(h ^ 1) as usize].start
    }

    /// The vertex at the other end of half-edge `h`.
    #[inline]
    pub(super) fn across(&self, h: u32) -> u32 {
        self.edges[(h ^ 1) as usize].vertex
    }

    /// Whether vertex slot `v` holds a vertex.
    pub(super) fn is_alive(&self, v: u32) -> bool {
        self.first(v) != FREE
    }

    /// The vertex slots in use.
    pub(super) fn alive(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.vertices.len() as u32).filter(|&v| self.is_alive(v))
    }

    /// The planes of vertex `v`, counter-clockwise seen from outside.
    #[cfg(test)]
    pub(super) fn planes_of(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.half_edges(v).map(|h| self.start(h))
    }

    /// The vertices as facets of the dual hull, renumbered compactly in slot order: facet
    /// corners are the vertex's planes (same ccw order, from `first[v]`), `across[j]` the vertex
    /// at the other end of the edge on planes `j` and `j + 1`. Plane `p` is generator
    /// `generators[p]`.
    ///
    /// The degrees come from one sequential pass over the half-edge pairs, so every facet's
    /// place in the output is known before its cycle is walked; [`LANES`] cycles are then
    /// walked side by side, so that their cache misses overlap instead of queueing.
    pub(super) fn to_facet_complex(&self, generators: Vec<u32>) -> FacetComplex {
        // Compact ids of the vertex slots: the identity when no slot is free.
        let index = (!self.free_vertices.is_empty()).then(|| {
            let mut index = vec![FREE; self.vertices.len()];
            for (f, v) in self.alive().enumerate() {
                index[v as usize] = f as u32;
            }
            index
        });
        let compact = |v: u32| index.as_ref().map_or(v, |index| index[v as usize]);
        let mut free_pair = vec![false; self.edges.len() / 2];
        for &h in &self.free_pairs {
            free_pair[h as usize / 2] = true;
        }
        let mut degree = vec![0u32; self.vertices.len()];
        for (pair, halves) in self.edges.chunks_exact(2).enumerate() {
            if !free_pair[pair] {
                degree[halves[0].vertex as usize] += 1;
                degree[halves[1].vertex as usize] += 1;
            }
        }
        let mut complex = FacetComplex::new(generators);
        let mut total = 0;
        for v in self.alive() {
            total += degree[v as usize];
            complex.offsets.push(total);
        }
        complex.corners = vec![0; total as usize];
        complex.across = vec![0; total as usize];
        let mut facets = self.alive().zip(complex.offsets.iter().copied());
        let mut lanes = [Lane::IDLE; LANES];
        for lane in &mut lanes {
            *lane = facets
                .next()
                .map_or(Lane::IDLE, |(v, at)| Lane::at(self.first(v), at));
        }
        while lanes.iter().any(|lane| lane.h != FREE) {
            for lane in &mut lanes {
                if lane.h == FREE {
                    continue;
                }
                let edge = self.edges[lane.h as usize];
                complex.corners[lane.at as usize] = edge.start;
                complex.across[lane.at as usize] = compact(self.across(lane.h));
                lane.at += 1;
                lane.h = edge.next;
                if lane.h == lane.first {
                    *lane = facets
                        .next()
                        .map_or(Lane::IDLE, |(v, at)| Lane::at(self.first(v), at));
                }
            }
        }
        complex
    }

    /// Every broken structural invariant (see the module documentation), as messages.
    #[cfg(test)]
    pub(super) fn check(&self) -> Vec<String> {
        let mut problems = Vec::new();
        let mut used = vec![false; self.edges.len()];
        for v in self.alive() {
            let mut degree = 0;
            for h in self.half_edges(v) {
                degree += 1;
                if degree > self.edges.len() {
                    problems.push(format!("vertex {v}: its cycle does not close"));
                    return problems;
                }
                used[h as usize] = true;
                if self.edges[h as usize].vertex != v {
                    problems.push(format!("half-edge {h} in the cycle of {v} names another"));
                }
                if self.prev(self.next(h)) != h {
                    problems.push(format!("half-edge {h}: prev of its next is not itself"));
                }
                let twin = h ^ 1;
                if self.start(twin) != self.start(self.next(h))
                    || self.start(self.next(twin)) != self.start(h)
                {
                    problems.push(format!("half-edge {h}: faces disagree with its twin"));
                }
                if self.across(h) == v {
                    problems.push(format!("half-edge {h}: a loop at vertex {v}"));
                }
            }
            if degree < 3 {
                problems.push(format!("vertex {v} has degree {degree}"));
            }
            let cycle: Vec<u32> = self.planes_of(v).collect();
            let planes = self.vertices[v as usize].planes;
            if !(0..cycle.len()).any(|j| (0..3).all(|k| cycle[(j + k) % cycle.len()] == planes[k]))
            {
                problems.push(format!("vertex {v}: planes {planes:?} not consecutive"));
            }
        }
        for h in 0..self.edges.len() {
            let free = self.free_pairs.contains(&((h as u32) & !1));
            if free && self.edges[h].vertex != FREE {
                problems.push(format!("half-edge {h}: free but names a vertex"));
            }
            if used[h] == free {
                problems.push(format!("half-edge {h}: used {} but free {free}", used[h]));
            }
            if used[h] && !used[h ^ 1] {
                problems.push(format!("half-edge {h}: its twin is in no cycle"));
            }
        }
        problems.extend(self.check_fans());
        problems
    }
}

/// Number of vertex cycles [`Polytope::to_facet_complex`] walks side by side.
const LANES: usize = 16;

/// One cycle walk of [`Polytope::to_facet_complex`]: at half-edge `h` of the cycle that starts
/// at `first`, writing output entry `at`; `h == FREE` when idle.
#[derive(Clone, Copy)]
struct Lane {
    first: u32,
    h: u32,
    at: u32,
}

impl Lane {
    const IDLE: Lane = Lane {
        first: FREE,
        h: FREE,
        at: 0,
    };

    /// The walk of the cycle from `first`, written from entry `at` on.
    fn at(first: u32, at: u32) -> Lane {
        Lane {
            first,
            h: first,
            at,
        }
    }
}

/// Iterator over the half-edges of one vertex.
#[cfg(test)]
pub(super) struct HalfEdges<'a> {
    edges: &'a [HalfEdge],
    first: u32,
    current: Option<u32>,
}

#[cfg(test)]
impl Iterator for HalfEdges<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        let h = self.current?;
        let following = self.edges[h as usize].next;
        self.current = (following != self.first).then_some(following);
        Some(h)
    }
}

/// Iterator over the half-edges of one vertex, outward from its first one both ways.
pub(super) struct Outward<'a> {
    edges: &'a [HalfEdge],
    /// The half-edges not yet met are `forward ..= backward` (following `next`).
    forward: u32,
    backward: u32,
    /// Whether `backward` is the next one to give.
    turn_back: bool,
    done: bool,
}

impl Iterator for Outward<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        if self.done {
            return None;
        }
        let h = if self.turn_back {
            self.backward
        } else {
            self.forward
        };
        if self.forward == self.backward {
            self.done = true;
        } else if self.turn_back {
            self.backward = self.edges[h as usize].prev;
        } else {
            self.forward = self.edges[h as usize].next;
        }
        self.turn_back = !self.turn_back;
        Some(h)
    }
}
