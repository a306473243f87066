//! The ascent's question at a vertex of high degree, whether any of its edges increases the
//! clip's linear function, answered in about `log D + 2 sqrt(D)` edge tests for degree `D`
//! by a bisection over a sample of the vertex's half-edges, kept from clip to clip.
//!
//! In the dual, a polytope vertex `V` is a facet of the hull whose corners `f_0, f_1, ...`
//! (its planes, counter-clockwise from outside) form a convex polygon; no three consecutive
//! corners lie on a line (an invariant of [`Polytope`]), so the polygon is strictly convex.
//! Its half-edge from corner `f` is the hull edge from `f` to the next corner. Write
//! `P(a, b, x)` for `InteriorReference::orient(a, b, x)`, the sign of `det [a; b; v; x]` with `v`
//! the interior reference: an alternating form in `a, b, x`, unchanged by cyclic permutations.
//! Edge `a -> b` increases `f(y) = y . (P_e* - v)` iff `P(a, b, e)` is positive: `e` lies beyond
//! the plane through `v` and the edge. So no edge of `V` increases iff `e` lies in the closed
//! cone `C` from `v` over the polygon, the intersection of the half-spaces `P(a, b, .) <= 0` of
//! its edges.
//!
//! The sample `s_0, ..., s_{m-1}` (`m >= 3`) is a sub-sequence of the corners in cyclic order;
//! between `s_j` and `s_{j+1}` lies the chain `j` of consecutive edges. The polygon is strictly
//! convex and `v` lies strictly beneath it, so `P(s_0, s_j, s_{j+1}) < 0` for
//! `1 <= j <= m - 2`, and the diagonals from `s_0` split the polygon into convex pieces: piece
//! `j` (`1 <= j <= m - 2`) has the corners `s_0`, `s_j`, chain `j`, `s_{j+1}`; piece 0 is the
//! chain 0 closed by the diagonal `s_1 -> s_0`, and piece `m - 1` the chain `m - 1` closed by
//! `s_0 -> s_{m-1}`. With `g(x) = P(s_0, x, e)`, the cone over piece `j` is
//!
//! - for `1 <= j <= m - 2`: `g(s_j) <= 0`, `g(s_{j+1}) >= 0`, and no edge of chain `j`
//!   increasing;
//! - for `j = 0`: `g(s_1) >= 0` and no edge of chain 0 increasing;
//! - for `j = m - 1`: `g(s_{m-1}) <= 0` and no edge of chain `m - 1` increasing.
//!
//! (Piece 0 or `m - 1` is a segment when its chain is one edge; it is only chosen on a strict
//! sign, `g(s_1) > 0` or `g(s_{m-1}) < 0`, which makes that edge increasing.) The search takes
//! piece 0 if `g(s_1) > 0`, piece `m - 1` if `g(s_{m-1}) < 0`, and otherwise bisects while
//! keeping `g(s_lo) <= 0 <= g(s_hi)`, from `lo = 1`, `hi = m - 1`, until `hi = lo + 1`: `e`
//! then satisfies the conditions on the diagonals of piece `lo`. It tests the edges of that
//! piece's chain: one that increases is the answer; if none does, `e` lies in the cone over the
//! piece, inside `C`, and no edge of `V` increases. Every sign is exact, and nothing depends on
//! how `g` varies between the ends of the bracket.
//!
//! The sample is kept as half-edges with the two planes each had when it was taken. A clip
//! changes a vertex only if it is `Out` or `On`. An `Out` vertex is removed, and its fan with
//! it, so a fan always belongs to one vertex (a slot reused later starts without one). An
//! `On` vertex keeps its run of half-edges towards `In` neighbours, with their planes and
//! order, and gets two new half-edges, each with the new plane `e` at one end, in place of
//! the others; the freed half-edges are marked as owned by no vertex, a reused one gets `e`
//! at one end, and so does an edge lying in plane `e` that is kept and relabelled. A
//! half-edge's owner changes only when it is handed to a new vertex. So a sampled half-edge
//! that still belongs to `V` with its recorded planes is the same edge of `V`, in the same
//! place among the others. Every entry the search reads is checked for that; a stale one is
//! dropped and the search starts again (a fan left with fewer than three entries is taken
//! again). New half-edges lengthen the chains: a chain walked that is longer than twice the
//! sample's spacing is sampled again on the way, and a sample that has grown past twice its
//! spacing in length (the vertex has about doubled) is taken again, so that its spacing stays
//! near `sqrt(D)`.

use super::clipping::work;
use super::polytope::Polytope;
use crate::predicates::{ReferenceLine, Row, Sign};

/// The ascent scans this many half-edges of a vertex one by one before it searches the
/// vertex's fan instead; a vertex of no higher degree gets no fan.
pub(super) const SCAN_BEFORE_FAN: usize = 32;

/// The most fans kept at once (a new one replaces the one made longest ago): enough for the
/// few vertices of high degree of one polytope, so that ascents ending at different ones do
/// not keep retaking each other's fans.
const MAX_FANS: usize = 8;

/// A sampled half-edge and its planes when it was sampled.
#[derive(Clone, Copy, Debug)]
struct Entry {
    half_edge: u32,
    start: u32,
    end: u32,
}

/// A sample of one vertex's half-edges, in counter-clockwise order.
#[derive(Clone, Debug)]
struct Fan {
    vertex: u32,
    /// At least three entries.
    sample: Vec<Entry>,
    /// The number of half-edges between samples when the fan was taken (at least 2).
    spacing: usize,
}

/// The fans of the vertices where the ascent met high degree.
#[derive(Clone, Debug, Default)]
pub(super) struct Fans {
    fans: Vec<Fan>,
    /// The fan the next new one replaces once [`MAX_FANS`] are kept.
    next_replaced: usize,
}

impl Polytope {
    /// A half-edge of vertex `v` along which `line`'s linear function increases strictly, or
    /// `None` when there is none, by a search of `v`'s fan (taken first when `v` has none, or
    /// when it is stale or has outgrown its spacing).
    pub(super) fn increasing_half_edge(
        &mut self,
        v: u32,
        rows: &[Row],
        line: &ReferenceLine,
    ) -> Option<u32> {
        let index = match self.fans.fans.iter().position(|fan| fan.vertex == v) {
            Some(index) => index,
            None => self.take_fan(v, None),
        };
        let fan = &self.fans.fans[index];
        if fan.sample.len() > 2 * fan.spacing {
            self.take_fan(v, Some(index));
        }
        loop {
            match self.search_fan(index, rows, line) {
                Ok(answer) => return answer,
                Err(stale) => {
                    let sample = &mut self.fans.fans[index].sample;
                    (0..sample.len()).for_each(|_| work());
                    sample.remove(stale);
                    if sample.len() < 3 {
                        self.take_fan(v, Some(index));
                    }
                }
            }
        }
    }

    /// The search of the module documentation on fan `index`; `Err` with the position of the
    /// first stale entry it reads.
    fn search_fan(
        &mut self,
        index: usize,
        rows: &[Row],
        line: &ReferenceLine,
    ) -> Result<Option<u32>, usize> {
        let fan = &self.fans.fans[index];
        let (v, sample, spacing) = (fan.vertex, &fan.sample, fan.spacing);
        let current = |k: usize| {
            let entry = &sample[k];
            if self.is_current(v, entry) {
                Ok(&rows[entry.start as usize])
            } else {
                Err(k)
            }
        };
        let m = sample.len();
        let base = current(0)?;
        let g = |k: usize| -> Result<Sign, usize> {
            work();
            Ok(line.orient(base, current(k)?))
        };
        let piece = if g(1)? == Sign::Positive {
            0
        } else if g(m - 1)? == Sign::Negative {
            m - 1
        } else {
            let (mut lo, mut hi) = (1, m - 1);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if g(mid)? == Sign::Positive {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        };
        // The chain of the piece, sampled again on the way when it is long. Both its ends were
        // read, and found current, by `g` (or are entry 0).
        let (first, last) = (&sample[piece], &sample[(piece + 1) % m]);
        let end = last.half_edge;
        let mut resampled = Vec::new();
        let mut h = first.half_edge;
        let mut walked = 0;
        let increasing = loop {
            work();
            let (start, end_plane) = (self.start(h), self.end(h));
            let (a, b) = (&rows[start as usize], &rows[end_plane as usize]);
            if line.orient(a, b) == Sign::Positive {
                break Some(h);
            }
            h = self.next(h);
            if h == end {
                break None;
            }
            walked += 1;
            assert!(walked < self.edges.len(), "bug: a fan's chain does not end");
            if walked % spacing == 0 {
                resampled.push(Entry {
                    half_edge: h,
                    start: self.start(h),
                    end: self.end(h),
                });
            }
        };
        if walked >= 2 * spacing {
            let at = piece + 1;
            let sample = &mut self.fans.fans[index].sample;
            (0..sample.len()).for_each(|_| work());
            sample.splice(at..at, resampled);
        }
        Ok(increasing)
    }

    /// Whether `entry` still names a half-edge of vertex `v` with its recorded planes (then it
    /// is the same edge of `v`, see the module documentation).
    fn is_current(&self, v: u32, entry: &Entry) -> bool {
        let h = entry.half_edge;
        self.edges[h as usize].vertex == v
            && self.start(h) == entry.start
            && self.end(h) == entry.end
    }

    /// Take the fan of vertex `v` (walking its cycle once) into slot `index`, or into a new or
    /// replaced slot; returns the slot.
    fn take_fan(&mut self, v: u32, index: Option<usize>) -> usize {
        let first = self.first(v);
        let mut half_edges = vec![first];
        let mut h = self.next(first);
        while h != first {
            work();
            half_edges.push(h);
            h = self.next(h);
        }
        let spacing = half_edges.len().isqrt().max(2);
        let sample = half_edges
            .into_iter()
            .step_by(spacing)
            .map(|h| Entry {
                half_edge: h,
                start: self.start(h),
                end: self.end(h),
            })
            .collect();
        let fan = Fan {
            vertex: v,
            sample,
            spacing,
        };
        debug_assert!(fan.sample.len() >= 3);
        let fans = &mut self.fans;
        match index {
            Some(index) => {
                fans.fans[index] = fan;
                index
            }
            None if fans.fans.len() < MAX_FANS => {
                fans.fans.push(fan);
                fans.fans.len() - 1
            }
            None => {
                let index = fans.next_replaced;
                fans.next_replaced = (index + 1) % MAX_FANS;
                fans.fans[index] = fan;
                index
            }
        }
    }
}

impl Polytope {
    /// Drop the fan of vertex `v`, if it has one (`v` is being removed).
    pub(super) fn forget_fan(&mut self, v: u32) {
        self.fans.fans.retain(|fan| fan.vertex != v);
    }
}

#[cfg(test)]
impl Polytope {
    /// The vertices that have a fan.
    pub(super) fn fan_vertices(&self) -> Vec<u32> {
        self.fans.fans.iter().map(|fan| fan.vertex).collect()
    }

    /// Every fan whose current entries (those still naming a half-edge of the vertex with
    /// the recorded planes) are not in the vertex's cyclic order, as messages.
    pub(super) fn check_fans(&self) -> Vec<String> {
        let mut problems = Vec::new();
        for fan in &self.fans.fans {
            let v = fan.vertex;
            if !self.is_alive(v) {
                problems.push(format!("fan of {v}: the vertex is gone"));
                continue;
            }
            let current: Vec<u32> = fan
                .sample
                .iter()
                .filter(|entry| self.is_current(v, entry))
                .map(|entry| entry.half_edge)
                .collect();
            let Some(&head) = current.first() else {
                continue;
            };
            let cycle: Vec<u32> = self.half_edges(v).collect();
            let Some(offset) = cycle.iter().position(|&h| h == head) else {
                problems.push(format!("fan of {v}: {head} is not its half-edge"));
                continue;
            };
            let mut rest = current.iter().peekable();
            for k in 0..cycle.len() {
                if rest.peek() == Some(&&cycle[(offset + k) % cycle.len()]) {
                    rest.next();
                }
            }
            if rest.next().is_some() {
                problems.push(format!("fan of {v}: current entries out of order"));
            }
        }
        problems
    }
}
