//! One clip of the polytope by a half-space, as named stages.
//!
//! Clipping by plane `e` (the half-space `y . (P_e* - v) <= 1` in the shifted frame) sorts the
//! vertices into three sides: `Out` (strictly cut off), `On` (on plane `e`) and `In` (kept):
//! vertex `V` with consecutive planes `a, b, c` is `Out` iff `orient4(h_a, h_b, h_c, h_e)` is
//! `Negative`. The stages:
//!
//! 1. [`Polytope::find_cut_vertex`]: a greedy ascent of `f(y) = y . (P_e* - v)` over the vertex
//!    graph, from a vertex near the previous clip, stopping at the first `Out` vertex; a vertex
//!    with no strictly increasing edge is the maximum of `f`, so if it is not `Out`, plane `e`
//!    cuts nothing. The ascent starts at a vertex of degree 3 when the previous new face has
//!    one, and scans each vertex's half-edges outward from its first one, which at a vertex of
//!    the previous new face is next to that face: near the previous clip, where the next one
//!    tends to lie, so a vertex of high degree is not scanned through. When the first
//!    [`SCAN_BEFORE_FAN`] half-edges of a vertex do not increase `f`, a bisection over a sample
//!    of the vertex's half-edges ([`super::fan`]) finds an increasing edge or proves there is
//!    none in about `log D + 2 sqrt(D)` tests for degree `D`: an ascent that ends at a vertex
//!    of high degree (the plane's cell is empty) does not scan all its half-edges.
//! 2. [`Polytope::classify_cut`]: a breadth-first search over the `Out` vertices (a connected
//!    set), marking every neighbour's side with a generation stamp instead of clearing marks.
//!    On the way it lists the half-edge pairs the clip frees (the free list is not read again
//!    before stage 5) and finds where the walk of stage 3 starts, so the cut set is scanned
//!    once.
//! 3. [`Polytope::trace_new_face`]: a walk around the boundary of the new face `e`. Its
//!    vertices are the `On` vertices (every one of them lies on that boundary and has an `Out`
//!    neighbour) and one new vertex on every edge from an `Out` to an `In` vertex. The run of
//!    half-edges an `On` vertex keeps is found from its two ends next to the cut side, without
//!    walking the run (it can hold almost all of a high-degree vertex's half-edges).
//! 4. [`Polytope::release_cut`]: the `Out` vertices go back to the free list, and the freed
//!    half-edge pairs are marked as owned by no vertex.
//! 5. [`Polytope::stitch`]: every boundary vertex keeps its run of half-edges towards `In`
//!    neighbours and gains two half-edges on face `e`, linked to its neighbours along the
//!    boundary. At an `On` vertex this drops every face whose angle lies on the cut side
//!    (faces left with no `In` vertex disappear this way: their cells become empty), and an
//!    existing edge lying in plane `e` is kept and relabelled as an edge of face `e`, so no
//!    zero-length edge and no zero angle is ever made.

use super::fan::SCAN_BEFORE_FAN;
use super::polytope::{Polytope, FREE};
use crate::predicates::{orient4, InteriorReference, Row, Sign};

/// Where a vertex lies with respect to the clipping plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    /// Strictly cut off.
    Out = 1,
    /// On the plane: kept, gains the new face.
    On = 2,
    /// Strictly kept.
    In = 3,
}

impl Side {
    /// The side recorded in a stamp of the current generation.
    #[inline]
    fn from_stamp(stamp: u32) -> Side {
        match stamp & 3 {
            1 => Side::Out,
            2 => Side::On,
            _ => Side::In,
        }
    }
}

/// What one clip did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Clip {
    /// No vertex is cut off: the plane's cell is empty and the polytope is unchanged.
    Missed,
    /// The polytope changed; `vertex` lies on the new face, and has degree 3 if the new face
    /// has a new vertex.
    Cut { vertex: u32 },
}

/// How the boundary walk of the new face arrives at its next vertex.
#[derive(Clone, Copy, Debug)]
enum Entry {
    /// A new vertex on the edge of half-edge `h`, which leaves an `Out` vertex towards an `In`
    /// one.
    New { h: u32 },
    /// The `On` vertex `vertex`; its run of half-edges towards `In` neighbours starts at
    /// `kept_first`.
    On { vertex: u32, kept_first: u32 },
}

impl Entry {
    fn kept_first(self) -> u32 {
        match self {
            Entry::New { h } => h,
            Entry::On { kept_first, .. } => kept_first,
        }
    }
}

/// One vertex of the new face's boundary (the boundary is listed in walk order).
#[derive(Clone, Copy, Debug)]
pub(super) struct Element {
    /// The `On` vertex, or `None` for a vertex still to be made.
    vertex: Option<u32>,
    /// The run of kept half-edges `kept_first ..= kept_last` (one half-edge for a new vertex).
    kept_first: u32,
    kept_last: u32,
    /// The plane after the kept run: the face shared with the next boundary vertex.
    exit: u32,
    /// An existing edge in plane `e` towards the next boundary vertex (`On` to `On`), reused.
    exit_link: Option<u32>,
}

#[cfg(test)]
thread_local! {
    /// In tests: the work of the clips run on this thread, in side evaluations and half-edge
    /// visits, so that a test can bound it without timing anything.
    pub(super) static WORK: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// One unit of [`WORK`] (nothing outside tests).
#[inline]
pub(super) fn work() {
    #[cfg(test)]
    WORK.with(|w| w.set(w.get() + 1));
}

/// The largest generation a stamp holds (two bits of it are the side).
const MAX_GENERATION: u32 = u32::MAX >> 2;

/// Reusable buffers of the clip stages.
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    generation: u32,
    cut: Vec<u32>,
    /// Where the half-edge pairs freed by the current clip start in the free list.
    freed_from: usize,
    elements: Vec<Element>,
    links: Vec<[u32; 2]>,
}

impl Polytope {
    /// Clip by plane `e` (row index into `rows`), starting the search at vertex `start`.
    pub(super) fn clip(
        &mut self,
        scratch: &mut Scratch,
        rows: &[Row],
        e: u32,
        start: u32,
        reference: &InteriorReference,
    ) -> Clip {
        scratch.generation += 1;
        if scratch.generation > MAX_GENERATION {
            // Marks of earlier generations could now be mistaken for current ones.
            for vertex in &mut self.vertices {
                vertex.stamp = 0;
            }
            scratch.generation = 1;
        }
        let Some(seed) = self.find_cut_vertex(scratch.generation, rows, e, start, reference) else {
            return Clip::Missed;
        };
        let first_entry = self.classify_cut(scratch, rows, e, seed);
        self.trace_new_face(scratch, rows, e, first_entry);
        self.release_cut(scratch);
        let vertex = self.stitch(scratch, e);
        Clip::Cut { vertex }
    }

    /// The side of vertex `v`, computed once per generation and stamped.
    #[inline]
    pub(super) fn side(&mut self, generation: u32, rows: &[Row], v: u32, e: u32) -> Side {
        let stamp = self.vertices[v as usize].stamp;
        if stamp >> 2 == generation {
            return Side::from_stamp(stamp);
        }
        let side = self.side_uncached(rows, v, e);
        self.vertices[v as usize].stamp = generation << 2 | side as u32;
        side
    }

    /// The side of vertex `v` from three of its consecutive planes.
    pub(super) fn side_uncached(&self, rows: &[Row], v: u32, e: u32) -> Side {
        work();
        let [a, b, c] = self.vertices[v as usize].planes.map(|p| &rows[p as usize]);
        match orient4(a, b, c, &rows[e as usize]) {
            Sign::Negative => Side::Out,
            Sign::Zero => Side::On,
            Sign::Positive => Side::In,
        }
    }

    /// Stage 1: an `Out` vertex, found by ascending `f(y) = y . (P_e* - v)` from `start`, or
    /// `None` when the maximum of `f` is not cut off (then nothing is).
    ///
    /// Along the edge of half-edge `h` (planes `a = start[h]`, `b = end(h)`) `f` increases
    /// strictly iff `reference.orient(h_a, h_b, h_e)` is `Positive`. `f` increases strictly at
    /// every move, so the walk cannot cycle. The edge just walked decreases `f` seen from its
    /// far end (the sign is antisymmetric in `a, b`), so it is not tested again.
    pub(super) fn find_cut_vertex(
        &mut self,
        generation: u32,
        rows: &[Row],
        e: u32,
        start: u32,
        reference: &InteriorReference,
    ) -> Option<u32> {
        // One filter set-up for every edge test against plane e.
        let line = reference.line(&rows[e as usize]);
        let mut v = start;
        // The half-edge of `v` back along the last move, if any.
        let mut back = None;
        loop {
            if self.side(generation, rows, v, e) == Side::Out {
                return Some(v);
            }
            let mut scanned = 0;
            let mut increasing = None;
            for h in self.half_edges_outward(v) {
                work();
                if back == Some(h) {
                    continue;
                }
                let a = &rows[self.start(h) as usize];
                let b = &rows[self.end(h) as usize];
                if line.orient(a, b) == Sign::Positive {
                    increasing = Some(h);
                    break;
                }
                scanned += 1;
                if scanned == SCAN_BEFORE_FAN {
                    increasing = self.increasing_half_edge(v, rows, &line);
                    break;
                }
            }
            let h = increasing?;
            v = self.across(h);
            back = Some(h ^ 1);
        }
    }

    /// Stage 2: `scratch.cut` = every `Out` vertex (breadth-first from `seed`); every
    /// neighbour of an `Out` vertex gets its side stamped. Every half-edge pair with no kept
    /// use goes to the free list: pairs inside the cut set (once, from the even half-edge) and
    /// pairs from the cut set to `On` vertices (pairs towards `In` vertices become the kept
    /// half-edges of new vertices). Returns the first boundary entry of the new face: the
    /// first cut edge (in scan order) that leads to an `In` vertex, else the last `On`
    /// neighbour met, from its half-edge back to the cut set (see [`Polytope::on_entry`]).
    fn classify_cut(&mut self, scratch: &mut Scratch, rows: &[Row], e: u32, seed: u32) -> Entry {
        let generation = scratch.generation;
        scratch.freed_from = self.free_pairs.len();
        scratch.cut.clear();
        scratch.cut.push(seed);
        let (mut first_in, mut last_on) = (None, None);
        let mut i = 0;
        while i < scratch.cut.len() {
            let v = scratch.cut[i];
            i += 1;
            let first = self.first(v);
            let mut h = first;
            loop {
                work();
                let w = self.across(h);
                let known = self.vertices[w as usize].stamp >> 2 == generation;
                match self.side(generation, rows, w, e) {
                    Side::Out => {
                        if !known {
                            scratch.cut.push(w);
                        }
                        if h & 1 == 0 {
                            self.free_pairs.push(h);
                        }
                    }
                    Side::On => {
                        self.free_pairs.push(h & !1);
                        last_on = Some(h ^ 1);
                    }
                    Side::In => {
                        first_in.get_or_insert(h);
                    }
                }
                h = self.next(h);
                if h == first {
                    break;
                }
            }
        }
        match first_in {
            Some(h) => Entry::New { h },
            None => self.on_entry(
                generation,
                rows,
                e,
                last_on.expect("bug: a cut set with no kept neighbour"),
            ),
        }
    }

    /// Stage 3: `scratch.elements` = the vertices of the new face's boundary, in order from
    /// `first_entry`.
    fn trace_new_face(&mut self, scratch: &mut Scratch, rows: &[Row], e: u32, first_entry: Entry) {
        let generation = scratch.generation;
        scratch.elements.clear();
        let mut entry = first_entry;
        loop {
            let (element, following) = self.boundary_element(generation, rows, e, entry);
            scratch.elements.push(element);
            if following.kept_first() == first_entry.kept_first() {
                break;
            }
            assert!(
                scratch.elements.len() <= self.vertices.len(),
                "bug: the boundary walk of a new face does not close"
            );
            entry = following;
        }
    }

    /// The `On` vertex of half-edge `cut_side` (towards an `Out` neighbour), entered at the
    /// start of its run of half-edges towards `In` neighbours.
    ///
    /// Around an `On` vertex the half-edges towards `In` neighbours are consecutive, and so are
    /// the others (the cut side: towards `Out` neighbours and along plane `e`), since plane `e`
    /// meets the vertex's convex cone of edges in a line. So the run starts right after the cut
    /// side, found by walking the cut side only: the run can be as long as the vertex's degree.
    fn on_entry(&mut self, generation: u32, rows: &[Row], e: u32, cut_side: u32) -> Entry {
        let mut h = cut_side;
        loop {
            work();
            h = self.next(h);
            assert_ne!(h, cut_side, "bug: an On vertex with no In neighbour");
            if self.side(generation, rows, self.across(h), e) == Side::In {
                return Entry::On {
                    vertex: self.edges[h as usize].vertex,
                    kept_first: h,
                };
            }
        }
    }

    /// The boundary vertex reached by `entry`, and the entry of the one after it.
    fn boundary_element(
        &mut self,
        generation: u32,
        rows: &[Row],
        e: u32,
        entry: Entry,
    ) -> (Element, Entry) {
        match entry {
            Entry::New { h } => {
                let element = Element {
                    vertex: None,
                    kept_first: h,
                    kept_last: h,
                    exit: self.end(h),
                    exit_link: None,
                };
                let following = self.walk_cut_face(generation, self.next(h));
                (element, following)
            }
            Entry::On { vertex, kept_first } => {
                debug_assert_eq!(
                    self.side(generation, rows, self.across(kept_first), e),
                    Side::In
                );
                // The cut side of `vertex` precedes `kept_first` (see `on_entry`): walking it
                // backwards finds the end of the kept run without walking the run.
                let mut out = self.prev(kept_first);
                debug_assert_ne!(self.side(generation, rows, self.across(out), e), Side::In);
                let kept_last = loop {
                    work();
                    let before = self.prev(out);
                    if self.side(generation, rows, self.across(before), e) == Side::In {
                        break before;
                    }
                    out = before;
                };
                let neighbour = self.across(out);
                let on_link = self.side(generation, rows, neighbour, e) == Side::On;
                let element = Element {
                    vertex: Some(vertex),
                    kept_first,
                    kept_last,
                    exit: self.start(out),
                    exit_link: on_link.then_some(out),
                };
                let following = if on_link {
                    Entry::On {
                        vertex: neighbour,
                        kept_first: self.next(out ^ 1),
                    }
                } else {
                    self.walk_cut_face(generation, self.next(out ^ 1))
                };
                (element, following)
            }
        }
    }

    /// From half-edge `h` of an `Out` vertex, starting at plane `g`, walk along face `g`
    /// through `Out` vertices to the next boundary vertex of the new face (the other end of
    /// the new edge on `g` and `e`).
    ///
    /// Every vertex met is a neighbour of an `Out` vertex, so its side is already stamped.
    fn walk_cut_face(&self, generation: u32, mut h: u32) -> Entry {
        loop {
            work();
            let w = self.across(h);
            let stamp = self.vertices[w as usize].stamp;
            debug_assert_eq!(stamp >> 2, generation, "bug: unclassified cut neighbour");
            match Side::from_stamp(stamp) {
                Side::Out => h = self.next(h ^ 1),
                Side::In => return Entry::New { h },
                Side::On => {
                    return Entry::On {
                        vertex: w,
                        kept_first: self.next(h ^ 1),
                    }
                }
            }
        }
    }

    /// Stage 4: free the `Out` vertices (and their fans), and mark the half-edge pairs stage 2
    /// freed as owned by no vertex (a fan's sample may still name them, see [`super::fan`]).
    fn release_cut(&mut self, scratch: &Scratch) {
        for &v in &scratch.cut {
            self.vertices[v as usize].first = FREE;
            self.free_vertices.push(v);
            self.forget_fan(v);
        }
        for &h in &self.free_pairs[scratch.freed_from..] {
            self.edges[h as usize].vertex = FREE;
            self.edges[(h ^ 1) as usize].vertex = FREE;
        }
    }

    /// Stage 5: link the boundary vertices into the new face `e`; returns one of them, a new
    /// vertex (of degree 3) when there is one: the next ascent scans the half-edges of the
    /// vertex it starts from, and an `On` vertex can have any degree.
    fn stitch(&mut self, scratch: &mut Scratch, e: u32) -> u32 {
        let count = scratch.elements.len();
        debug_assert!(count >= 3, "bug: a new face with fewer than 3 vertices");
        // links[i] = [half-edge of element i towards element i + 1, its twin in element i + 1].
        scratch.links.clear();
        for element in &scratch.elements {
            let out = match element.exit_link {
                Some(h) => h,
                None => self.alloc_pair(),
            };
            self.edges[out as usize].start = element.exit;
            self.edges[(out ^ 1) as usize].start = e;
            scratch.links.push([out, out ^ 1]);
        }
        let mut hint = FREE;
        for i in 0..count {
            let element = scratch.elements[i];
            let out = scratch.links[i][0];
            let into = scratch.links[(i + count - 1) % count][1];
            let v = match element.vertex {
                Some(v) => v,
                None => {
                    // Its cycle will be kept_first, out, into: planes start, exit and e.
                    let v = self.alloc_vertex([self.start(element.kept_first), element.exit, e]);
                    self.edges[element.kept_first as usize].vertex = v;
                    v
                }
            };
            self.edges[out as usize].vertex = v;
            self.edges[into as usize].vertex = v;
            self.edges[element.kept_last as usize].next = out;
            self.edges[out as usize].prev = element.kept_last;
            self.edges[out as usize].next = into;
            self.edges[into as usize].prev = out;
            self.edges[into as usize].next = element.kept_first;
            self.edges[element.kept_first as usize].prev = into;
            self.vertices[v as usize].first = element.kept_first;
            if element.vertex.is_some() {
                // The cycle of an On vertex changed: kept_last, out, into are consecutive.
                self.vertices[v as usize].planes = [self.start(element.kept_last), element.exit, e];
            }
            if hint == FREE || element.vertex.is_none() {
                hint = v;
            }
        }
        hint
    }
}
