//! The Hilbert curve on a square grid: the spatial order behind the insertion order of the
//! construction algorithms and the bucket layout of point location. Speed only; nothing here
//! decides a result.

/// Position of cell `(x, y)` along the Hilbert curve over a `2^bits x 2^bits` grid.
pub(crate) fn index(mut x: u32, mut y: u32, bits: u32) -> u64 {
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

    #[test]
    fn consecutive_cells_are_neighbours() {
        for key in 0..(1u64 << 10) - 1 {
            let (a, b) = (cell(key, 5), cell(key + 1, 5));
            assert_eq!(a.0.abs_diff(b.0) + a.1.abs_diff(b.1), 1, "key {key}");
        }
    }
}
