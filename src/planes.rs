//! Homogeneous planes of the input caps, their duplicates, and insertion orders.
//!
//! This is the prepared input both construction algorithms start from. Nothing here makes a
//! geometric decision except [`Planes::new`]'s duplicate grouping, which uses the exact
//! [`proportional`] predicate.

use crate::cap::Cap;
use crate::predicates::{proportional, Row};
use rustc_hash::FxHashMap;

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
}

impl Planes {
    /// The planes of `caps`. Expected O(n): rows with the same dual point have the same
    /// rounded quotient `c / t` (the exact quotients are equal and division is correctly
    /// rounded), so only rows with equal rounded quotients are compared exactly.
    pub fn new(caps: &[Cap]) -> Planes {
        Planes::from_rows(caps.iter().map(Cap::plane).collect())
    }

    /// Planes from rows that already satisfy the cap invariants (finite, `|c| ~ 1`, `t` in
    /// `(0, 1]`).
    pub fn from_rows(rows: Vec<Row>) -> Planes {
        assert!(
            rows.len() < u32::MAX as usize,
            "bug: more planes than u32 indices"
        );
        let mut owner: Vec<u32> = (0..rows.len() as u32).collect();
        // The first row of every rounded quotient; further distinct planes with the same
        // rounded quotient (rare) in `more`.
        let mut first: FxHashMap<[u64; 3], u32> = FxHashMap::default();
        first.reserve(rows.len());
        let mut more: FxHashMap<[u64; 3], Vec<u32>> = FxHashMap::default();
        for (i, row) in rows.iter().enumerate() {
            let key = [0, 1, 2].map(|k| (row[k] / row[3] + 0.0).to_bits());
            let j = *first.entry(key).or_insert(i as u32);
            if j == i as u32 {
                continue;
            }
            if proportional(&rows[j as usize], row) {
                owner[i] = j;
                continue;
            }
            let group = more.entry(key).or_default();
            match group
                .iter()
                .find(|&&k| proportional(&rows[k as usize], row))
            {
                Some(&k) => owner[i] = k,
                None => group.push(i as u32),
            }
        }
        Planes { rows, owner }
    }

    /// Number of input rows (duplicates included).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The plane of row `i`.
    #[inline]
    pub fn row(&self, i: u32) -> &Row {
        &self.rows[i as usize]
    }

    pub fn rows(&self) -> &[Row] {
        &self.rows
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

/// A biased randomised insertion order of `indices`: a seeded shuffle cut into rounds of
/// doubling size, each round sorted along a Hilbert curve on the cube map of the centres.
/// Early rounds spread over the whole sphere; inside a round, consecutive planes are near each
/// other, so a walk from the previous insertion is short. The order affects speed only, never
/// the result.
pub fn insertion_order(planes: &Planes, indices: &[u32], seed: u64) -> Vec<u32> {
    let mut order = indices.to_vec();
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    for i in (1..order.len()).rev() {
        let j = (splitmix64(&mut state) % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut keyed: Vec<u64> = Vec::with_capacity(order.len());
    let mut end = order.len();
    while end > 0 {
        let start = if end <= 64 { 0 } else { end / 2 };
        keyed.clear();
        keyed.extend(order[start..end].iter().map(|&i| {
            let row = planes.row(i);
            (cube_hilbert_key([row[0], row[1], row[2]]) << 24) | u64::from(i) & 0xff_ffff
        }));
        // Indices above 2^24 do not fit beside the key; sort pairs then.
        if order.len() <= 1 << 24 {
            keyed.sort_unstable();
            for (slot, key) in order[start..end].iter_mut().zip(&keyed) {
                *slot = (*key & 0xff_ffff) as u32;
            }
        } else {
            order[start..end].sort_by_cached_key(|&i| {
                let row = planes.row(i);
                cube_hilbert_key([row[0], row[1], row[2]])
            });
        }
        end = start;
    }
    order
}

/// Position of a direction along a Hilbert curve on one face of the cube map (40 bits: 3 for
/// the face, 2 x 18 for the curve, rest unused).
fn cube_hilbert_key(v: [f64; 3]) -> u64 {
    let a = v.map(f64::abs);
    let (axis, u, w) = if a[0] >= a[1] && a[0] >= a[2] {
        (0, v[1] / a[0], v[2] / a[0])
    } else if a[1] >= a[2] {
        (1, v[0] / a[1], v[2] / a[1])
    } else {
        (2, v[0] / a[2], v[1] / a[2])
    };
    let face = axis * 2 + usize::from(v[axis] < 0.0);
    const SIDE: f64 = (1u32 << 18) as f64;
    let grid = |x: f64| (((x + 1.0) * 0.5 * SIDE) as u32).min((1 << 18) - 1);
    ((face as u64) << 36) | hilbert_index(grid(u), grid(w), 18)
}

/// Index of cell `(x, y)` along the Hilbert curve over a `2^bits x 2^bits` grid.
fn hilbert_index(mut x: u32, mut y: u32, bits: u32) -> u64 {
    let last = (1u32 << bits) - 1;
    let mut index = 0u64;
    let mut s = 1u32 << (bits - 1);
    while s > 0 {
        let rx = u32::from(x & s != 0);
        let ry = u32::from(y & s != 0);
        index += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                x = last - x;
                y = last - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s >>= 1;
    }
    index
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
    fn insertion_order_is_a_seeded_permutation() {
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
        let order = insertion_order(&planes, &all, 7);
        assert_eq!(order, insertion_order(&planes, &all, 7));
        assert_ne!(order, insertion_order(&planes, &all, 8));
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, all);
    }

    #[test]
    fn hilbert_index_is_a_bijection_on_a_small_grid() {
        let mut seen: Vec<u64> = (0..16)
            .flat_map(|x| (0..16).map(move |y| hilbert_index(x, y, 4)))
            .collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..256).collect::<Vec<u64>>());
    }
}
