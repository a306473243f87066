//! The dual complex, built whole or in tiles of the sphere in parallel and merged exactly.
//!
//! Local ids are the planes' Hilbert-curve order ([`curve_order`]) however the complex is
//! built. The order of the facets, and the corner each facet's list starts at, depend on the
//! algorithm, the insertion order and the split; the builder numbers vertices and cells in a
//! way that depends on neither (`diagram::builder`), so the diagram is the same for every
//! thread count.
//!
//! The split (`papers/tiles.md`): the distinct planes are cut into slabs of equal size along
//! the `z` coordinate of their centres; tile `i` holds its slab's planes and every plane whose
//! centre lies within a halo of width `delta` (in `z`) around it. Each tile builds the hull of
//! its planes with the chosen algorithm (exact) and keeps the facets whose rounded outward
//! normal lies in its slab. A kept facet must carry a local certificate: every direction
//! `c` with `n . c >= s t_min` (`n` its normal, `s` its offset, `t_min` the smallest `cos r`)
//! lies inside the tile's `z` range, so no plane outside the tile can lie beyond or on the
//! facet's plane; then the facet, with all its corners, is a facet of the whole hull. The kept
//! facets of all tiles are glued along the edges that cross between tiles; when every edge
//! finds its twin, the certified facets form a closed surface, which can only be the whole
//! hull. Any failure (an uncertified facet in a slab, an edge without twin, a flat tile) falls
//! back to the whole construction, so the split changes speed only.

use crate::diagram::{DualComplex, FacetComplex, Method};
use crate::planes::{curve_order, Planes};
use crate::predicates::{add_counts, counted};
use crate::predicates::{plane_normal, Row, U, UNDERFLOW_GUARD};
use crate::vector::{cross, dot, dual_point, sub};
use crate::{clip, hull};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// Fewest distinct planes for which the construction is split: below this the split costs
/// more than it saves.
const MIN_PLANES_TO_SPLIT: usize = 200_000;
/// Number of tiles, built in parallel; the split is used only when rayon has a thread for each
/// (on one thread it would cost more than the whole construction). The diagram does not depend
/// on it; the exact-stage counts do, since the tiles run their own predicates.
const TILES: usize = 2;
/// The halo's width in mean point spacings `sqrt(4 pi / n)`.
const HALO_SPACINGS: f64 = 10.0;
/// Widest halo (in `z`) worth splitting for.
const MAX_HALO: f64 = 0.6;
/// Smallest `cos r` for which the certificate's error bound (`papers/tiles.md`) is proven.
const MIN_COSINE: f64 = 0.5;
/// Slack of the certificate test, larger than the sum of its rounding errors for
/// `cos r >= MIN_COSINE` (`papers/tiles.md`).
const CERTIFICATE_MARGIN: f64 = 1e-6;
/// Facets per parallel task of the certificates.
const FACETS_PER_TASK: usize = 4096;
/// Marks a kept facet's edge whose neighbour another tile keeps.
const BORDER: u32 = u32::MAX;

/// The face structure of conv(G*) of the distinct planes of `planes`, built by `method`, a
/// full-dimensional one in canonical form. Split into [`TILES`] tiles when there are enough
/// planes.
pub(crate) fn dual_complex(planes: &Planes, method: Method) -> DualComplex {
    let distinct = planes.distinct();
    if distinct.len() >= MIN_PLANES_TO_SPLIT && rayon::current_num_threads() >= TILES {
        if let Some(complex) = tiled(planes, &distinct, TILES, method) {
            return DualComplex::Polytope(complex);
        }
    }
    whole(planes, &distinct, method)
}

/// The complex of the planes `distinct` built by `method` in one piece.
fn whole(planes: &Planes, distinct: &[u32], method: Method) -> DualComplex {
    match method {
        Method::Clip => clip::dual_complex_of(planes, distinct),
        Method::Hull => hull::dual_complex_of(planes, distinct),
    }
}

/// The `z` range of one tile: the planes of its slab `[low, high)` (open ends at the first and
/// last tile) and of the halo around it.
#[derive(Clone, Copy, Debug)]
struct Tile {
    low: f64,
    high: f64,
    delta: f64,
}

impl Tile {
    /// Whether the tile holds the plane whose centre has this `z`.
    fn holds(&self, z: f64) -> bool {
        z >= self.low - self.delta && z <= self.high + self.delta
    }

    /// Whether the tile keeps a facet whose rounded normal has this `z`.
    fn owns(&self, z: f64) -> bool {
        z >= self.low && z < self.high
    }

    /// Whether every unit vector `c` with `c . n >= bound` (up to the margin) has its `z` inside
    /// the tile's range, `n` a rounded unit normal.
    fn covers(&self, n: [f64; 3], bound: f64) -> bool {
        let reach = |limit: f64, beyond: bool| {
            // The largest c . n over unit c with c_z beyond `limit` (on the far side of it):
            // 1 when n itself is there, else the cosine of n's angular distance to the circle
            // z = limit.
            if beyond {
                return 1.0;
            }
            let limit = limit.clamp(-1.0, 1.0);
            let across = ((1.0 - limit * limit).max(0.0) * (1.0 - n[2] * n[2]).max(0.0)).sqrt();
            limit * n[2] + across
        };
        let low = self.low - self.delta;
        let high = self.high + self.delta;
        let below = if low <= -1.0 {
            f64::NEG_INFINITY
        } else {
            reach(low, n[2] <= low)
        };
        let above = if high >= 1.0 {
            f64::NEG_INFINITY
        } else {
            reach(high, n[2] >= high)
        };
        below.max(above) + CERTIFICATE_MARGIN < bound
    }
}

/// The facets one tile keeps, over the global local ids, each starting at its smallest
/// corner; `across` indexes this tile's kept facets, or is [`BORDER`].
struct Kept {
    offsets: Vec<u32>,
    corners: Vec<u32>,
    across: Vec<u32>,
}

/// The complex of the planes `distinct` built in `count` tiles, or `None` when the split
/// cannot certify it.
fn tiled(planes: &Planes, distinct: &[u32], count: usize, method: Method) -> Option<FacetComplex> {
    let t_min = distinct
        .iter()
        .map(|&i| planes.row(i)[3])
        .fold(1.0f64, f64::min);
    if t_min < MIN_COSINE {
        return None;
    }
    let delta = HALO_SPACINGS * (4.0 * std::f64::consts::PI / distinct.len() as f64).sqrt();
    if delta > MAX_HALO {
        return None;
    }
    let generators = curve_order(planes, distinct);
    let mut local_of = vec![u32::MAX; planes.len()];
    for (l, &g) in generators.iter().enumerate() {
        local_of[g as usize] = l as u32;
    }
    let mut heights: Vec<f64> = distinct.iter().map(|&i| planes.row(i)[2]).collect();
    let mut cuts = vec![f64::NEG_INFINITY];
    for k in 1..count {
        let rank = k * heights.len() / count;
        cuts.push(*heights.select_nth_unstable_by(rank, f64::total_cmp).1);
    }
    cuts.push(f64::INFINITY);
    drop(heights);
    let tiles: Vec<Tile> = cuts
        .windows(2)
        .map(|w| Tile {
            low: w[0],
            high: w[1],
            delta,
        })
        .collect();
    // Each tile on its own thread; the exact-stage counts of the workers reach the caller.
    let kept: Vec<(Option<Kept>, _)> = tiles
        .par_iter()
        .map(|tile| {
            counted(|| {
                let members: Vec<u32> = distinct
                    .iter()
                    .copied()
                    .filter(|&i| tile.holds(planes.row(i)[2]))
                    .collect();
                keep(planes, &members, tile, t_min, &local_of, method)
            })
        })
        .collect();
    let kept: Vec<Kept> = kept
        .into_iter()
        .map(|(kept, counts)| {
            add_counts(counts);
            kept
        })
        .collect::<Option<_>>()?;
    glue(generators, &kept)
}

/// The certified facets of the tile `tile` holding the planes `members`, or `None` when a
/// facet of its slab is not certified (or its hull is flat).
fn keep(
    planes: &Planes,
    members: &[u32],
    tile: &Tile,
    t_min: f64,
    local_of: &[u32],
    method: Method,
) -> Option<Kept> {
    let DualComplex::Polytope(complex) = whole(planes, members, method) else {
        return None;
    };
    // The tile's local ids are in curve order, and its facets by their smallest corner: rows
    // and global ids gathered once by local id are read with good locality.
    let rows: Vec<Row> = complex.generators.iter().map(|&g| *planes.row(g)).collect();
    let global: Vec<u32> = (complex.generators.iter())
        .map(|&g| local_of[g as usize])
        .collect();
    let facets = complex.facet_count();
    let range = |f: usize| complex.offsets[f] as usize..complex.offsets[f + 1] as usize;
    let corner = |slot: usize| complex.corners[slot] as usize;
    // Where each facet the tile keeps starts (its smallest corner), or `BORDER` for a facet
    // outside the slab, in parallel (a thread whose tile is done helps with the other's);
    // then the index of each kept facet among the kept ones.
    let certified = crate::parallel::map_indices(facets, FACETS_PER_TASK, |f| {
        let slots = range(f);
        let m = slots.len();
        let first = (0..m)
            .min_by_key(|&k| global[corner(slots.start + k)])
            .expect("bug: empty facet");
        let row = |k: usize| &rows[corner(slots.start + (first + k) % m)];
        let n = certificate_normal(row(0), row(m / 3), row(2 * m / 3))?;
        if !tile.owns(n[2]) {
            return Some(BORDER);
        }
        // A plane x beyond or on the facet's has n . c_x >= s t_x, with t_x in [t_min, 1].
        let offset = dot(n, dual_point(row(0)));
        let bound = if offset > 0.0 { offset * t_min } else { offset };
        tile.covers(n, bound).then_some(first as u32)
    });
    let mut index: Vec<u32> = certified.into_iter().collect::<Option<_>>()?;
    let mut rotation = vec![0u32; facets];
    let mut count = 0u32;
    for (f, slot) in index.iter_mut().enumerate() {
        if *slot != BORDER {
            rotation[f] = *slot;
            *slot = count;
            count += 1;
        }
    }
    let mut kept = Kept {
        offsets: Vec::with_capacity(count as usize + 1),
        corners: Vec::with_capacity(3 * count as usize),
        across: Vec::with_capacity(3 * count as usize),
    };
    kept.offsets.push(0);
    for f in (0..facets).filter(|&f| index[f] != BORDER) {
        let slots = range(f);
        let m = slots.len();
        let first = rotation[f] as usize;
        for k in 0..m {
            let slot = slots.start + (first + k) % m;
            kept.corners.push(global[corner(slot)]);
            kept.across.push(index[complex.across[slot] as usize]);
        }
        kept.offsets.push(kept.corners.len() as u32);
    }
    Some(kept)
}

/// Relative accuracy the certificate asks of a facet's rounded normal, `2^-30`
/// (`papers/tiles.md`, section 3).
const CERTIFICATE_NORMAL_ACCURACY: f64 = f64::from_bits((1023 - 30) << 52);

/// The outward unit normal of the plane through the dual points of `a, b, c` (counter-clockwise
/// from outside), accurate to [`CERTIFICATE_NORMAL_ACCURACY`]: the rounded cross product of the
/// dual points' differences when its error bound allows, else [`plane_normal`]. A function of
/// the three rows alone, so every tile finds the same normal for the same facet.
fn certificate_normal(a: &Row, b: &Row, c: &Row) -> Option<[f64; 3]> {
    let [pa, pb, pc] = [a, b, c].map(dual_point);
    let (d1, d2) = (sub(pb, pa), sub(pc, pa));
    let normal = cross(d1, d2);
    // The error bound of `plane_normal_of_points` (predicates::orient), for the same formula.
    let largest = |v: [f64; 3]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let m = largest(pa).max(largest(pb)).max(largest(pc));
    let (big1, big2) = (largest(d1), largest(d2));
    let delta = 3.0 * U * m;
    let error = 2.0 * (2.0 * delta * (big1 + big2) + 2.0 * delta * delta + 6.0 * U * big1 * big2);
    let size = largest(normal);
    if !(size.is_finite() && size > UNDERFLOW_GUARD && error <= size * CERTIFICATE_NORMAL_ACCURACY)
    {
        return plane_normal(a, b, c);
    }
    let scale = 1.0 / dot(normal, normal).sqrt();
    Some(normal.map(|x| x * scale))
}

/// One complex from the tiles' kept facets over the local ids of `generators`, or `None` when
/// an edge between two tiles finds no twin (the kept facets are not the whole hull).
fn glue(generators: Vec<u32>, kept: &[Kept]) -> Option<FacetComplex> {
    let mut base = Vec::with_capacity(kept.len());
    let mut total = 0u32;
    for tile in kept {
        base.push(total);
        total += (tile.offsets.len() - 1) as u32;
    }
    // Every border edge `from -> to` by its facet; its twin is `to -> from` in another tile.
    let mut border: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    let next = |tile: &Kept, f: usize, slot: usize| {
        let end = tile.offsets[f + 1] as usize;
        if slot + 1 == end {
            tile.offsets[f] as usize
        } else {
            slot + 1
        }
    };
    for (t, tile) in kept.iter().enumerate() {
        for f in 0..tile.offsets.len() - 1 {
            for slot in tile.offsets[f] as usize..tile.offsets[f + 1] as usize {
                if tile.across[slot] == BORDER {
                    let edge = (tile.corners[slot], tile.corners[next(tile, f, slot)]);
                    if border.insert(edge, base[t] + f as u32).is_some() {
                        return None;
                    }
                }
            }
        }
    }
    let mut complex = FacetComplex::new(generators);
    complex.offsets.reserve(total as usize);
    for (t, tile) in kept.iter().enumerate() {
        for f in 0..tile.offsets.len() - 1 {
            for slot in tile.offsets[f] as usize..tile.offsets[f + 1] as usize {
                let across = match tile.across[slot] {
                    BORDER => {
                        let twin = (tile.corners[next(tile, f, slot)], tile.corners[slot]);
                        *border.get(&twin)?
                    }
                    g => base[t] + g,
                };
                complex.corners.push(tile.corners[slot]);
                complex.across.push(across);
            }
            complex.offsets.push(complex.corners.len() as u32);
        }
    }
    Some(complex)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::common::{self, Peer};

    /// `complex` in a form that depends on the hull alone: the same local ids, every facet
    /// rotated to start at its smallest corner, facets sorted by their first two corners (a
    /// directed hull edge belongs to one facet only, so the order is total).
    fn canonical(complex: FacetComplex) -> FacetComplex {
        let smallest = |f: usize| {
            let corners = &complex.corners[complex.offsets[f] as usize..];
            let m = (complex.offsets[f + 1] - complex.offsets[f]) as usize;
            (0..m)
                .min_by_key(|&k| corners[k])
                .expect("a facet has corners")
        };
        let first_two = |f: usize| {
            let slots = complex.offsets[f] as usize..complex.offsets[f + 1] as usize;
            let (m, k) = (slots.len(), smallest(f));
            let corner = |d: usize| complex.corners[slots.start + (k + d) % m];
            (corner(0), corner(1))
        };
        let mut order: Vec<usize> = (0..complex.facet_count()).collect();
        order.sort_by_key(|&f| first_two(f));
        complex.relisted(&order, smallest)
    }

    fn planes_of(caps: &[crate::Cap]) -> Planes {
        Planes::new(caps)
    }

    fn canonical_whole(planes: &Planes, method: Method) -> FacetComplex {
        match whole(planes, &planes.distinct(), method) {
            DualComplex::Polytope(complex) => canonical(complex),
            other => panic!("a full-dimensional input, got {other:?}"),
        }
    }

    #[test]
    fn canonical_form_is_the_same_for_both_algorithms() {
        let planes = planes_of(&common::peer_caps(Peer::Scaled, 11, 3000));
        assert_eq!(
            canonical_whole(&planes, Method::Hull),
            canonical_whole(&planes, Method::Clip)
        );
    }

    #[test]
    fn tiles_merge_into_the_whole_complex() {
        for (case, seed) in [(Peer::Equal, 1), (Peer::Scaled, 2), (Peer::Clustered, 3)] {
            let planes = planes_of(&common::peer_caps(case, seed, 20_000));
            let expected = canonical_whole(&planes, Method::Hull);
            for tiles in [2, 3, 5] {
                for method in [Method::Hull, Method::Clip] {
                    let split = tiled(&planes, &planes.distinct(), tiles, method);
                    let split = split.unwrap_or_else(|| panic!("{case:?}: {tiles} tiles certify"));
                    assert!(
                        canonical(split) == expected,
                        "{case:?} {method:?} {tiles} tiles"
                    );
                }
            }
        }
    }

    #[test]
    fn a_tile_without_halo_cannot_certify_its_border_facets() {
        // Facets of the slab whose neighbourhood reaches past it need the halo: without one,
        // some facet of the slab fails its certificate; with a wide one, all pass.
        let planes = planes_of(&common::peer_caps(Peer::Equal, 4, 20_000));
        let distinct = planes.distinct();
        let local_of: Vec<u32> = {
            let mut local_of = vec![u32::MAX; planes.len()];
            for (l, &g) in curve_order(&planes, &distinct).iter().enumerate() {
                local_of[g as usize] = l as u32;
            }
            local_of
        };
        let t_min = distinct
            .iter()
            .map(|&i| planes.row(i)[3])
            .fold(1.0, f64::min);
        for (delta, certified) in [(0.0, false), (0.3, true)] {
            let tile = Tile {
                low: -0.1,
                high: 0.1,
                delta,
            };
            let members: Vec<u32> = (distinct.iter().copied())
                .filter(|&i| tile.holds(planes.row(i)[2]))
                .collect();
            let kept = keep(&planes, &members, &tile, t_min, &local_of, Method::Hull);
            assert_eq!(kept.is_some(), certified, "halo {delta}");
        }
    }

    #[test]
    fn the_certificate_rejects_a_cap_reaching_past_the_tile() {
        let tile = Tile {
            low: -0.1,
            high: 0.1,
            delta: 0.05,
        };
        // The cap around the equator point e_x of angular radius rho reaches z = sin rho.
        let n = [1.0, 0.0, 0.0];
        let inside = 0.14f64;
        let outside = 0.16f64;
        assert!(tile.covers(n, inside.asin().cos()));
        assert!(!tile.covers(n, outside.asin().cos()));
        // Open ends: the first and last tiles reach the poles.
        let first = Tile {
            low: f64::NEG_INFINITY,
            high: 0.0,
            delta: 0.05,
        };
        assert!(first.covers([0.0, 0.0, -1.0], 0.5));
        assert!(!first.covers([0.0, 0.0, 1.0], 0.5));
    }
}
