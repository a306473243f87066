//! The ascent's question at a vertex of high degree, whether any of its edges increases the
//! clip's linear function, answered in about `2 sqrt(D)` edge tests for degree `D` by a
//! bisection over a sample of the vertex's half-edges that is kept up to date as the vertex
//! changes.
//!
//! In the dual, a polytope vertex `V` is a facet of the hull whose corners `f_0, f_1, ...`
//! (its planes, counter-clockwise from outside) form a convex polygon with no three
//! consecutive corners on a line (an invariant of [`Polytope`]); its half-edge from corner `f`
//! is the hull edge from `f` to the next corner. Write `P(a, b, x)` for
//! `InteriorReference::orient(a, b, x)`, the sign of `det [a; b; v; x]` with `v` the interior
//! reference: an alternating form in `a, b, x`, unchanged by cyclic permutations. Edge
//! `a -> b` increases `f(y) = y . (P_e* - v)` iff `P(a, b, e)` is positive: `e` lies beyond the
//! plane through `v` and the edge. So no edge of `V` increases iff `e` lies in the closed cone
//! `C` from `v` over the polygon, the intersection of the half-spaces `P(a, b, .) <= 0` of its
//! edges.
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
//! The search takes piece 0 if `g(s_1) > 0`, piece `m - 1` if `g(s_{m-1}) < 0`, and otherwise
//! bisects while keeping `g(s_lo) <= 0 <= g(s_hi)`, from `lo = 1`, `hi = m - 1`, until
//! `hi = lo + 1`: `e` then satisfies the conditions on the diagonals of piece `lo`. It tests the
//! edges of that piece's chain: one that increases is the answer; if none does, `e` lies in
//! the cone over the piece, inside `C`, and no edge of `V` increases. Every sign is exact, and
//! nothing depends on how `g` varies between the ends of the bracket.
//!
//! The sample stays valid while its half-edges stay half-edges of `V` with the same planes, in
//! the same order. A clip changes a vertex only if it is `Out` (removed) or `On`: an `On`
//! vertex keeps its run of half-edges towards `In` neighbours and gets two new ones in place
//! of the rest. An `In` vertex keeps its half-edges even when the far end of one becomes a new
//! vertex, since that edge stays on the same two planes. So after each cut, the fan of an
//! `Out` vertex is dropped, and an `On` vertex's fan drops the half-edges towards `Out` or `On`
//! neighbours (the chains around them grow by the new half-edges). A chain walked that is
//! longer than twice the sample's spacing is sampled again on the way.

use super::clipping::{work, Side};
use super::polytope::Polytope;
use crate::predicates::{ReferenceLine, Row, Sign};

/// The ascent scans this many half-edges of a vertex one by one before it searches the
/// vertex's fan instead; a vertex of no higher degree gets no fan.
pub(super) const SCAN_BEFORE_FAN: usize = 32;

/// The most fans kept at once (a new one replaces the oldest): enough for the few vertices of
/// high degree of one polytope, so that ascents ending at different ones do not keep
/// rebuilding each other's fans.
const MAX_FANS: usize = 8;

/// A sample of one vertex's half-edges, in counter-clockwise order.
#[derive(Clone, Debug)]
struct Fan {
    vertex: u32,
    /// At least three half-edges of `vertex`.
    sample: Vec<u32>,
    /// The number of half-edges between samples when the fan was built (at least 2).
    spacing: usize,
}

/// The fans of the vertices where the ascent met high degree.
#[derive(Clone, Debug, Default)]
pub(super) struct Fans {
    fans: Vec<Fan>,
    /// The fan the next new one replaces once [`MAX_FANS`] are kept.
    oldest: usize,
}

impl Polytope {
    /// Update the fans after the clip of generation `generation` has classified its vertices
    /// and before it changes any (see the module documentation).
    pub(super) fn update_fans(&mut self, generation: u32) {
        let (vertices, edges) = (&self.vertices, &self.edges);
        let side = |v: u32| {
            let stamp = vertices[v as usize].stamp;
            if stamp >> 2 == generation {
                Side::from_stamp(stamp)
            } else {
                Side::In
            }
        };
        self.fans.fans.retain_mut(|fan| match side(fan.vertex) {
            Side::In => true,
            Side::Out => false,
            Side::On => {
                fan.sample
                    .retain(|&h| side(edges[(h ^ 1) as usize].vertex) == Side::In);
                fan.sample.len() >= 3
            }
        });
    }

    /// A half-edge of vertex `v` along which `line`'s linear function increases strictly, or
    /// `None` when there is none, by a search of `v`'s fan (built first if `v` has none).
    pub(super) fn increasing_half_edge(
        &mut self,
        v: u32,
        rows: &[Row],
        line: &ReferenceLine,
    ) -> Option<u32> {
        let index = match self.fans.fans.iter().position(|fan| fan.vertex == v) {
            Some(index) => index,
            None => self.add_fan(v),
        };
        let fan = &self.fans.fans[index];
        let sample = &fan.sample;
        let m = sample.len();
        let corner = |h: u32| &rows[self.start(h) as usize];
        let g = |h: u32| {
            work();
            line.orient(corner(sample[0]), corner(h))
        };
        let piece = if g(sample[1]) == Sign::Positive {
            0
        } else if g(sample[m - 1]) == Sign::Negative {
            m - 1
        } else {
            let (mut lo, mut hi) = (1, m - 1);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if g(sample[mid]) == Sign::Positive {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        };
        // The chain of the piece, sampled again on the way.
        let end = sample[(piece + 1) % m];
        let spacing = fan.spacing;
        let mut resampled = Vec::new();
        let mut h = sample[piece];
        let mut walked = 0;
        let increasing = loop {
            work();
            if line.orient(corner(h), &rows[self.end(h) as usize]) == Sign::Positive {
                break Some(h);
            }
            h = self.next(h);
            if h == end {
                break None;
            }
            walked += 1;
            assert!(walked < self.edges.len(), "bug: a fan's chain does not end");
            if walked % spacing == 0 {
                resampled.push(h);
            }
        };
        if walked >= 2 * spacing {
            let at = piece + 1;
            self.fans.fans[index].sample.splice(at..at, resampled);
        }
        increasing
    }

    /// Record the fan of vertex `v` (walking its cycle once); returns its index.
    fn add_fan(&mut self, v: u32) -> usize {
        let first = self.first(v);
        let mut half_edges = vec![first];
        let mut h = self.next(first);
        while h != first {
            work();
            half_edges.push(h);
            h = self.next(h);
        }
        let spacing = half_edges.len().isqrt().max(2);
        let fan = Fan {
            vertex: v,
            sample: half_edges.into_iter().step_by(spacing).collect(),
            spacing,
        };
        debug_assert!(fan.sample.len() >= 3);
        let fans = &mut self.fans;
        if fans.fans.len() < MAX_FANS {
            fans.fans.push(fan);
            fans.fans.len() - 1
        } else {
            let index = fans.oldest;
            fans.fans[index] = fan;
            fans.oldest = (index + 1) % MAX_FANS;
            index
        }
    }
}

#[cfg(test)]
impl Polytope {
    /// The vertices that have a fan.
    pub(super) fn fan_vertices(&self) -> Vec<u32> {
        self.fans.fans.iter().map(|fan| fan.vertex).collect()
    }

    /// Every fan whose sample is not a sub-sequence of its vertex's cycle, in order, as
    /// messages.
    pub(super) fn check_fans(&self) -> Vec<String> {
        let mut problems = Vec::new();
        for fan in &self.fans.fans {
            let v = fan.vertex;
            if !self.is_alive(v) || fan.sample.len() < 3 {
                problems.push(format!("fan of {v}: dead vertex or short sample"));
                continue;
            }
            let cycle: Vec<u32> = self.half_edges(v).collect();
            let Some(offset) = cycle.iter().position(|&h| h == fan.sample[0]) else {
                problems.push(format!(
                    "fan of {v}: {} is not its half-edge",
                    fan.sample[0]
                ));
                continue;
            };
            let mut rest = fan.sample.iter().peekable();
            for k in 0..cycle.len() {
                if rest.peek() == Some(&&cycle[(offset + k) % cycle.len()]) {
                    rest.next();
                }
            }
            if rest.next().is_some() {
                problems.push(format!("fan of {v}: sample out of order or stale"));
            }
        }
        problems
    }
}
