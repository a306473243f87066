//! Brute-force oracles for the property tests and the fuzz targets: answers computed from
//! the caps alone, one exact predicate per row or pair, without the diagram, so that a query
//! built on the diagram can be checked against them.

use crate::cap::{scale_to_unit_range, Cap};
use crate::predicates::{caps_meet, compare_proximity, direction_in_cap, same_direction, Sign};
use crate::Diagram;

/// Whether the direction `u` (non-zero) lies in some closed cap (see [`Cap`] for the model:
/// a point cap holds exactly its own direction).
pub fn in_union(caps: &[Cap], u: &[f64; 3]) -> bool {
    let Some(u) = scale_to_unit_range(*u) else {
        return false;
    };
    caps.iter().any(|c| {
        if c.is_point() {
            same_direction(&c.direction(), &u)
        } else {
            direction_in_cap(&u, &c.plane()) != Sign::Negative
        }
    })
}

/// Whether two closed caps meet (tangent caps do).
pub fn caps_touch(a: &Cap, b: &Cap) -> bool {
    match (a.is_point(), b.is_point()) {
        (true, true) => same_direction(&a.direction(), &b.direction()),
        (true, false) => direction_in_cap(&a.direction(), &b.plane()) != Sign::Negative,
        (false, true) => direction_in_cap(&b.direction(), &a.plane()) != Sign::Negative,
        (false, false) => caps_meet(&a.plane(), &b.plane()),
    }
}

/// The components of the union by an all-pairs union-find, as [`partition`] gives them.
pub fn component_partition(caps: &[Cap]) -> Vec<usize> {
    let n = caps.len();
    let mut label: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in 0..i {
            if caps_touch(&caps[i], &caps[j]) {
                let (from, to) = (label[i], label[j]);
                label
                    .iter_mut()
                    .filter(|l| **l == from)
                    .for_each(|l| *l = to);
            }
        }
    }
    partition(&label)
}

/// Component labels as a partition: for each row, the smallest row with the same label (so
/// two labellings of the same partition compare equal).
pub fn partition<T: PartialEq>(labels: &[T]) -> Vec<usize> {
    labels
        .iter()
        .map(|l| labels.iter().position(|m| m == l).expect("own label"))
        .collect()
}

/// Whether row `owner` has the largest Laguerre proximity at the non-zero direction `u` among
/// all rows of `d`, decided exactly.
pub fn owns(d: &Diagram, u: &[f64; 3], owner: u32) -> bool {
    let Some(q) = scale_to_unit_range(*u) else {
        return false;
    };
    let best = d.plane(owner);
    (0..d.len() as u32).all(|k| compare_proximity(&q, d.plane(k), best) != Sign::Positive)
}
