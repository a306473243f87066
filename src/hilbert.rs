//! The Hilbert curve on a square grid, and the cube map that puts the sphere on six such
//! grids: the spatial order behind the insertion order of the construction algorithms and the
//! bucket layout of point location. Speed only; nothing here decides a result.

/// The face of the cube map holding the non-zero direction `v`, and its coordinates on that
/// face, in `[-1, 1]^2`. The face is `2 k` (`v_k > 0`) or `2 k + 1` (`v_k < 0`) for the axis
/// `k` of the largest `|v_k|` (the first on ties); the coordinates are the two other entries,
/// in increasing axis order, divided by `|v_k|`. [`cube_point`] is its inverse up to scale.
#[inline]
pub(crate) fn cube_face(v: &[f64; 3]) -> (usize, f64, f64) {
    let a = [v[0].abs(), v[1].abs(), v[2].abs()];
    let (axis, x, y, m) = if a[0] >= a[1] && a[0] >= a[2] {
        (0, v[1], v[2], a[0])
    } else if a[1] >= a[2] {
        (1, v[0], v[2], a[1])
    } else {
        (2, v[0], v[1], a[2])
    };
    (axis * 2 + usize::from(v[axis] < 0.0), x / m, y / m)
}

/// The point of face `face` of the cube `[-1, 1]^3` at coordinates `(x, y)` on it (the
/// convention of [`cube_face`]).
pub(crate) fn cube_point(face: usize, x: f64, y: f64) -> [f64; 3] {
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    match face / 2 {
        0 => [sign, x, y],
        1 => [x, sign, y],
        _ => [x, y, sign],
    }
}

/// Position of cell `(x, y)` along the Hilbert curve over a `2^bits x 2^bits` grid.
///
/// Table lookups, three levels at a time: the state is how the sub-square being entered is
/// turned relative to the grid (bit 0: axes swapped, bit 1: both axes mirrored).
pub(crate) fn index(x: u32, y: u32, bits: u32) -> u64 {
    let mut key = 0u64;
    let mut state = 0usize;
    let mut level = bits;
    while level % 3 != 0 {
        level -= 1;
        let quadrant = (((x >> level) & 1) << 1 | ((y >> level) & 1)) as usize;
        let step = STEPS[state << 2 | quadrant];
        key = key << 2 | u64::from(step >> 2);
        state = usize::from(step & 3);
    }
    while level > 0 {
        level -= 3;
        let (bx, by) = ((x >> level) & 7, (y >> level) & 7);
        let step = STEPS_BY_THREE[state << 6 | (bx << 3 | by) as usize];
        key = key << 6 | u64::from(step >> 2);
        state = usize::from(step & 3);
    }
    key
}

/// `STEPS[state << 2 | (x bit) << 1 | (y bit)]` holds `digit << 2 | next state`: the position
/// of that quadrant along the curve inside a sub-square turned as `state` says, and how the
/// quadrant itself is turned.
const STEPS: [u8; 16] = steps();

/// [`STEPS`] for three levels: `STEPS_BY_THREE[state << 6 | (3 x bits) << 3 | (3 y bits)]`
/// holds the three digits (6 bits) `<< 2 | next state`.
const STEPS_BY_THREE: [u8; 256] = steps_by_three();

const fn steps() -> [u8; 16] {
    let mut table = [0u8; 16];
    let mut entry = 0;
    while entry < 16 {
        let (swapped, mirrored) = (entry >> 2 & 1, entry >> 3 & 1);
        let (mut rx, mut ry) = (entry >> 1 & 1, entry & 1);
        if swapped == 1 {
            (rx, ry) = (ry, rx);
        }
        if mirrored == 1 {
            (rx, ry) = (1 - rx, 1 - ry);
        }
        let digit = (3 * rx) ^ ry;
        let (mut next_swapped, mut next_mirrored) = (swapped, mirrored);
        if ry == 0 {
            if rx == 1 {
                next_mirrored ^= 1;
            }
            next_swapped ^= 1;
        }
        table[entry] = (digit << 2 | next_mirrored << 1 | next_swapped) as u8;
        entry += 1;
    }
    table
}

const fn steps_by_three() -> [u8; 256] {
    let mut table = [0u8; 256];
    let mut entry = 0;
    while entry < 256 {
        let (mut state, bx, by) = (entry >> 6, entry >> 3 & 7, entry & 7);
        let mut digits = 0;
        let mut level = 3;
        while level > 0 {
            level -= 1;
            let step = STEPS[state << 2 | (bx >> level & 1) << 1 | (by >> level & 1)];
            digits = digits << 2 | (step >> 2) as usize;
            state = (step & 3) as usize;
        }
        table[entry] = (digits << 2 | state) as u8;
        entry += 1;
    }
    table
}

/// The cell at position `key` along the curve of [`index`] (its inverse).
pub(crate) fn cell(key: u64, bits: u32) -> (u32, u32) {
    let side = 1u32 << bits;
    let (mut x, mut y) = (0u32, 0u32);
    let mut t = key;
    let mut s = 1u32;
    while s < side {
        let rx = (1 & (t / 2)) as u32;
        let ry = (1 & (t ^ u64::from(rx))) as u32;
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
        s *= 2;
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_is_a_bijection_and_cell_its_inverse() {
        let mut seen: Vec<u64> = (0..16)
            .flat_map(|x| (0..16).map(move |y| index(x, y, 4)))
            .collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..256).collect::<Vec<u64>>());
        for x in 0..16 {
            for y in 0..16 {
                assert_eq!(cell(index(x, y, 4), 4), (x, y));
            }
        }
    }

    /// The curve by its textbook recursion, turning the coordinates level by level.
    fn index_by_turning(mut x: u32, mut y: u32, bits: u32) -> u64 {
        let side = 1u32 << bits;
        let mut key = 0u64;
        let mut s = side / 2;
        while s > 0 {
            let rx = u32::from(x & s != 0);
            let ry = u32::from(y & s != 0);
            key += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
            if ry == 0 {
                if rx == 1 {
                    x = side - 1 - x;
                    y = side - 1 - y;
                }
                std::mem::swap(&mut x, &mut y);
            }
            s /= 2;
        }
        key
    }

    #[test]
    fn table_index_matches_the_recursion() {
        for bits in 1..8 {
            for x in 0..1 << bits {
                for y in 0..1 << bits {
                    assert_eq!(
                        index(x, y, bits),
                        index_by_turning(x, y, bits),
                        "({x}, {y})"
                    );
                }
            }
        }
        let mut state = 1u64;
        for _ in 0..10_000 {
            let v = crate::planes::splitmix64(&mut state);
            let (x, y) = ((v as u32) >> 14, ((v >> 32) as u32) >> 14);
            assert_eq!(index(x, y, 18), index_by_turning(x, y, 18));
        }
    }

    #[test]
    fn consecutive_cells_are_neighbours() {
        for key in 0..(1u64 << 10) - 1 {
            let (a, b) = (cell(key, 5), cell(key + 1, 5));
            assert_eq!(a.0.abs_diff(b.0) + a.1.abs_diff(b.1), 1, "key {key}");
        }
    }
}
