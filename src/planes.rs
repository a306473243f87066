//! Homogeneous planes of the input caps, their duplicates, and their spatial order.
//!
//! This is the prepared input both construction algorithms start from. Nothing here makes a
//! geometric decision except [`Planes::new`]'s duplicate grouping, which uses the exact
//! [`proportional`] predicate.

use crate::cap::Cap;
use crate::hilbert;
use crate::predicates::{proportional, Row};
use rayon::prelude::*;

/// The planes `h_i = (c_i, cos r_i)` of the input caps, in input order, with duplicates
/// grouped.
///
/// Invariant: `owner[i] == i` for the first row of every group of rows that are equal up to a
/// positive factor (the same dual point); every other row of the group has `owner[i]` = that
/// first row, which is smaller than `i`.
#[derive(Clone, Debug)]
pub struct Planes {
    rows: Vec<Row>,
    owner: Vec<u32>,
    /// `(row, direction)` for every point cap (`t = 1`), by row: the exact direction the
    /// input named (see [`Cap::direction`]), which its rounded plane does not keep.
    points: Vec<(u32, [f64; 3])>,
}

impl Planes {
    /// The planes of `caps`. Rows with the same dual point have the same rounded quotient
    /// `c / t` (the exact quotients are equal and division is correctly rounded), so only rows
    /// with equal rounded quotients are compared exactly: they are brought together by a radix
    /// sort on a 32-bit mix of the quotient's bits, O(n). Rows of different planes that share a
    /// key (rare) are only compared, never merged.
    pub fn new(caps: &[Cap]) -> Planes {
        let mut planes = Planes::from_rows(caps.par_iter().map(Cap::plane).collect());
        // The point caps are the rows with t = 1 (`Cap::plane`), already listed; only their
        // directions are taken from the caps.
        debug_assert_eq!(
            planes.points.len(),
            caps.iter().filter(|cap| cap.is_point()).count()
        );
        for (i, direction) in &mut planes.points {
            debug_assert!(caps[*i as usize].is_point());
            *direction = caps[*i as usize].direction();
        }
        planes
    }

    /// Planes from rows that already satisfy the cap invariants (finite, `|c| ~ 1`, `t` in
    /// `(0, 1]`, see [`Cap::plane`]); a row with `t = 1` is a point in the direction of its `c`.
    pub fn from_rows(rows: Vec<Row>) -> Planes {
        assert!(
            rows.len() < u32::MAX as usize,
            "bug: more planes than u32 indices"
        );
        let mut owner: Vec<u32> = (0..rows.len() as u32).collect();
        let mut keyed: Vec<(u32, u32)> = rows
            .par_iter()
            .enumerate()
            .map(|(i, row)| {
                let key = [0, 1, 2].iter().fold(0u64, |h, &k| {
                    let bits = (row[k] / row[3] + 0.0).to_bits();
                    (h.rotate_left(21) ^ bits).wrapping_mul(0x9e37_79b9_7f4a_7c15)
                });
                ((key >> 32) as u32, i as u32)
            })
            .collect();
        // Stable: rows with equal keys stay in input order, so a group's first row comes first.
        radsort::sort_by_key(&mut keyed, |&(key, _)| key);
        // The first row of every distinct plane among rows with one key (usually one plane).
        let mut firsts: Vec<u32> = Vec::new();
        for run in keyed
            .chunk_by(|a, b| a.0 == b.0)
            .filter(|run| run.len() > 1)
        {
            firsts.clear();
            for &(_, i) in run {
                match firsts
                    .iter()
                    .find(|&&j| proportional(&rows[j as usize], &rows[i as usize]))
                {
                    Some(&j) => owner[i as usize] = j,
                    None => firsts.push(i),
                }
            }
        }
        let points = (rows.iter().enumerate())
            .filter(|(_, row)| row[3] == 1.0)
            .map(|(i, row)| (i as u32, [row[0], row[1], row[2]]))
            .collect();
        Planes {
            rows,
            owner,
            points,
        }
    }

    /// Whether row `i` is a point cap (`t = 1`, see [`Cap::plane`]).
    #[inline]
    pub fn is_point(&self, i: u32) -> bool {
        self.rows[i as usize][3] == 1.0
    }

    /// The point caps as `(row, exact direction)`, by row.
    pub fn points(&self) -> &[(u32, [f64; 3])] {
        &self.points
    }

    /// Number of input rows (duplicates included).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// The plane of row `i`.
    #[inline]
    pub fn row(&self, i: u32) -> &Row {
        &self.rows[i as usize]
    }

    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The planes' rows, by row, without the rest.
    pub fn into_rows(self) -> Vec<Row> {
        self.rows
    }

    /// The first row with the same plane as row `i` (`i` itself unless `i` is a duplicate).
    pub fn owner(&self, i: u32) -> u32 {
        self.owner[i as usize]
    }

    /// The rows that are not duplicates, in input order.
    pub fn distinct(&self) -> Vec<u32> {
        (0..self.rows.len() as u32)
            .filter(|&i| self.owner[i as usize] == i)
            .collect()
    }

    /// `[k, i]` for every row `k` that repeats an earlier row `i` (its owner), sorted by `k`.
    pub fn duplicates(&self) -> Vec<[u32; 2]> {
        (0..self.rows.len() as u32)
            .filter(|&k| self.owner[k as usize] != k)
            .map(|k| [k, self.owner[k as usize]])
            .collect()
    }
}

/// The planes `indices` (each once) sorted along a Hilbert curve on the cube map of their
/// centres, equal keys in the order of `indices`: the local ids of [`SpatialOrder`].
pub fn curve_order(planes: &Planes, indices: &[u32]) -> Vec<u32> {
    hilbert_order(indices, |i| {
        let row = planes.row(i);
        [row[0], row[1], row[2]]
    })
}

/// The distinct planes in a spatial order, with an insertion order over it.
///
/// Both construction algorithms number their points by position in `generators` (local ids):
/// planes whose centres are near each other get near local ids, so the rows, the algorithms'
/// structures and the diagram builder's tables are read with good locality. The order affects
/// speed only, never the result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpatialOrder {
    /// The planes sorted along a Hilbert curve on the cube map of their centres: local id `l`
    /// is plane `generators[l]`.
    pub generators: Vec<u32>,
    /// A biased randomised insertion order of the local ids `0..generators.len()`: seeded
    /// random rounds of doubling size, each in curve order. Early rounds spread over the whole
    /// sphere; inside a round consecutive planes are near each other, so a walk from the
    /// previous insertion is short.
    pub insertion: Vec<u32>,
}

impl SpatialOrder {
    /// The spatial order of the planes `indices` (each once), with an insertion order seeded by
    /// `seed`.
    pub fn new(planes: &Planes, indices: &[u32], seed: u64) -> SpatialOrder {
        let generators = curve_order(planes, indices);
        let insertion = biased_rounds(generators.len(), seed);
        SpatialOrder {
            generators,
            insertion,
        }
    }

    /// The rows of the local ids, in local order.
    pub fn rows(&self, planes: &Planes) -> Vec<Row> {
        self.generators.iter().map(|&g| *planes.row(g)).collect()
    }

    /// The insertion order as generators.
    pub fn insertion_generators(&self) -> Vec<u32> {
        self.insertion
            .iter()
            .map(|&l| self.generators[l as usize])
            .collect()
    }
}

/// `indices` sorted along a Hilbert curve on the cube map of `direction(i)` (any vector: a
/// zero or non-finite one gets some place), equal keys in the given order. Speed only: callers
/// use it to bring near directions to near positions.
pub(crate) fn hilbert_order(
    indices: &[u32],
    direction: impl Fn(u32) -> [f64; 3] + Sync,
) -> Vec<u32> {
    // Keys are computed in the given order (sequential reads, in parallel chunks); the radix
    // sort is stable.
    let mut keyed: Vec<(u32, u32)> = indices
        .par_iter()
        .map(|&i| (cube_hilbert_key(direction(i)), i))
        .collect();
    radsort::sort_by_key(&mut keyed, |&(key, _)| key);
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// The ids `0..len` in biased randomised rounds: each id joins round `k` from the end with
/// probability `2^-(k+1)` (the last round holds about half of them) and the first round takes
/// the rest (64 to 128 ids on average); rounds run first to last, each in increasing id. A
/// counting sort, O(len).
fn biased_rounds(len: usize, seed: u64) -> Vec<u32> {
    let mut rounds = 1;
    while (len >> rounds) > 64 {
        rounds += 1;
    }
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    // Round of each id, counted from the first (0) to the last (rounds - 1).
    let round: Vec<u8> = (0..len)
        .map(|_| {
            let from_end = splitmix64(&mut state).trailing_zeros().min(rounds - 1);
            (rounds - 1 - from_end) as u8
        })
        .collect();
    let mut start = vec![0u32; rounds as usize + 1];
    for &r in &round {
        start[r as usize + 1] += 1;
    }
    for r in 0..rounds as usize {
        start[r + 1] += start[r];
    }
    let mut order = vec![0u32; len];
    for (id, &r) in round.iter().enumerate() {
        order[start[r as usize] as usize] = id as u32;
        start[r as usize] += 1;
    }
    order
}

/// Position of a direction along a Hilbert curve on one face of the cube map (31 bits: 3 for
/// the face, 2 x 14 for the curve).
fn cube_hilbert_key(v: [f64; 3]) -> u32 {
    let (face, u, w) = hilbert::cube_face(&v);
    const BITS: u32 = 14;
    const SIDE: f64 = (1u32 << BITS) as f64;
    let grid = |x: f64| (((x + 1.0) * 0.5 * SIDE) as u32).min((1 << BITS) - 1);
    ((face as u32) << (2 * BITS)) | hilbert::index(grid(u), grid(w), BITS) as u32
}

/// One step of the splitmix64 generator: a small, seeded, well-mixed pseudo-random source.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::RadiusUnit;

    #[test]
    fn duplicates_point_to_the_first_row() {
        let deg = RadiusUnit::Degrees;
        let caps = [
            Cap::from_lon_lat(10.0, 20.0, 5.0, deg).unwrap(),
            Cap::from_lon_lat(30.0, 20.0, 5.0, deg).unwrap(),
            Cap::from_lon_lat(10.0, 20.0, 5.0, deg).unwrap(),
            Cap::from_vector([2.0, 0.0, 0.0], 1.0, deg).unwrap(),
            Cap::from_vector([1.0, 0.0, 0.0], 1.0, deg).unwrap(),
            Cap::from_lon_lat(10.0, 20.0, 5.0, deg).unwrap(),
            Cap::from_lon_lat(10.0, 20.0, 6.0, deg).unwrap(),
        ];
        let planes = Planes::new(&caps);
        assert_eq!(planes.duplicates(), vec![[2, 0], [4, 3], [5, 0]]);
        assert_eq!(planes.distinct(), vec![0, 1, 3, 6]);
    }

    #[test]
    fn spatial_order_is_a_seeded_permutation() {
        let caps: Vec<Cap> = (0..1000)
            .map(|i| {
                let x = i as f64;
                Cap::from_lon_lat(
                    x * 7.3 % 360.0,
                    x * 3.1 % 180.0 - 90.0,
                    1.0,
                    RadiusUnit::Degrees,
                )
                .unwrap()
            })
            .collect();
        let planes = Planes::new(&caps);
        let all: Vec<u32> = (0..1000).collect();
        let order = SpatialOrder::new(&planes, &all, 7);
        assert_eq!(order, SpatialOrder::new(&planes, &all, 7));
        assert_ne!(order, SpatialOrder::new(&planes, &all, 8));
        let mut sorted = order.generators.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, all);
        let mut inserted = order.insertion.clone();
        inserted.sort_unstable();
        assert_eq!(inserted, all);
    }
}
