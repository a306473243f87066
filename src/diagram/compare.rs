//! Combinatorial comparison of two diagrams of the same input (cross-validation of the two
//! algorithms, `slvd check`).
//!
//! Only the combinatorics is compared, never coordinates: which cells are non-empty, each
//! cell's cyclic sequence of neighbours, the Laguerre Delaunay edges, the vertices as sets of
//! incident cells (a multiset: vertex numbering differs between algorithms), and the
//! duplicates. O(n log n).

use super::Diagram;
use std::cmp::Ordering;
use std::fmt;

/// One combinatorial difference between diagram `a` and diagram `b`.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Difference {
    /// The diagrams have different numbers of generators; nothing else is compared.
    Len {
        /// Generators of `a`.
        a: usize,
        /// Generators of `b`.
        b: usize,
    },
    /// Cell `generator` is non-empty in exactly one of them.
    Emptiness {
        /// The cell.
        generator: u32,
        /// Whether it is the one of `a` that is non-empty.
        nonempty_in_a: bool,
    },
    /// Cell `generator` is non-empty in both, with different cyclic neighbour sequences.
    Neighbors {
        /// The cell.
        generator: u32,
        /// Its neighbours in `a`, rotated to start at the smallest.
        a: Vec<u32>,
        /// Its neighbours in `b`, rotated to start at the smallest.
        b: Vec<u32>,
    },
    /// The Delaunay edge `cells` is in exactly one of them.
    Delaunay {
        /// The two cells, in increasing order.
        cells: [u32; 2],
        /// Whether it is in `a` (and not in `b`).
        in_a: bool,
    },
    /// A vertex with the incident cells `cells` occurs a different number of times.
    Vertex {
        /// The cells around the vertex, sorted.
        cells: Vec<u32>,
        /// How often it occurs in `a`.
        count_a: usize,
        /// How often it occurs in `b`.
        count_b: usize,
    },
    /// The duplicate `[k, i]` is reported by exactly one of them.
    Duplicate {
        /// Row `k` repeating row `i`, as `[k, i]`.
        pair: [u32; 2],
        /// Whether it is reported by `a` (and not by `b`).
        in_a: bool,
    },
    /// More differences of the kind `kind` were found than are listed.
    Omitted {
        /// The kind: `cell`, `neighbour`, `Delaunay edge`, `vertex` or `duplicate`.
        kind: &'static str,
        /// How many more.
        count: usize,
    },
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let side = |in_a: bool| if in_a { "only in a" } else { "only in b" };
        match self {
            Difference::Len { a, b } => write!(f, "{a} generators in a, {b} in b"),
            Difference::Emptiness {
                generator,
                nonempty_in_a,
            } => write!(f, "cell {generator} is non-empty {}", side(*nonempty_in_a)),
            Difference::Neighbors { generator, a, b } => {
                write!(f, "cell {generator}: neighbours {a:?} in a, {b:?} in b")
            }
            Difference::Delaunay { cells, in_a } => {
                write!(f, "Delaunay edge {}-{} {}", cells[0], cells[1], side(*in_a))
            }
            Difference::Vertex {
                cells,
                count_a,
                count_b,
            } => write!(
                f,
                "vertex of cells {cells:?}: {count_a} in a, {count_b} in b"
            ),
            Difference::Duplicate { pair, in_a } => {
                write!(f, "duplicate [{}, {}] {}", pair[0], pair[1], side(*in_a))
            }
            Difference::Omitted { kind, count } => {
                write!(f, "... and {count} more {kind} differences")
            }
        }
    }
}

/// At most this many differences of each kind are listed; the rest are counted.
const LISTED_PER_KIND: usize = 10;

/// Keeps the first few differences of one kind and counts the rest.
struct Kind {
    name: &'static str,
    listed: Vec<Difference>,
    more: usize,
}

impl Kind {
    fn new(name: &'static str) -> Kind {
        Kind {
            name,
            listed: Vec::new(),
            more: 0,
        }
    }

    fn push(&mut self, difference: Difference) {
        if self.listed.len() < LISTED_PER_KIND {
            self.listed.push(difference);
        } else {
            self.more += 1;
        }
    }

    fn into_list(mut self, out: &mut Vec<Difference>) {
        out.append(&mut self.listed);
        if self.more > 0 {
            out.push(Difference::Omitted {
                kind: self.name,
                count: self.more,
            });
        }
    }
}

/// The combinatorial differences between `a` and `b`: empty exactly when they have the same
/// generators, the same non-empty cells with the same cyclic neighbour order, the same
/// Delaunay edges, the same multiset of vertex cell sets and the same duplicates. The first
/// few differences of each kind are listed, the rest counted.
///
/// ```
/// use spherical_laguerre::{compare, diagram, Cap, Method, RadiusUnit};
///
/// let cap = |k: u32| {
///     let (lon, lat) = (30.0 * f64::from(k), 10.0 * f64::from(k % 3));
///     Cap::from_lon_lat(lon, lat, 8.0, RadiusUnit::Degrees)
/// };
/// let caps = (0..12).map(cap).collect::<Result<Vec<_>, _>>()?;
/// let clip = diagram(&caps, Method::Clip)?;
/// let hull = diagram(&caps, Method::Hull)?;
/// assert!(compare(&clip, &hull).is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare(a: &Diagram, b: &Diagram) -> Vec<Difference> {
    if a.len() != b.len() {
        return vec![Difference::Len {
            a: a.len(),
            b: b.len(),
        }];
    }
    let mut cells = Kind::new("cell");
    let mut neighbors = Kind::new("neighbour");
    for i in 0..a.len() as u32 {
        match (a.cell(i).is_some(), b.cell(i).is_some()) {
            (true, true) => {
                let (na, nb) = (rotated(a.neighbors(i)), rotated(b.neighbors(i)));
                if na != nb {
                    neighbors.push(Difference::Neighbors {
                        generator: i,
                        a: na,
                        b: nb,
                    });
                }
            }
            (false, false) => {}
            (nonempty_in_a, _) => cells.push(Difference::Emptiness {
                generator: i,
                nonempty_in_a,
            }),
        }
    }

    let mut delaunay = Kind::new("Delaunay edge");
    let (mut ea, mut eb): (Vec<[u32; 2]>, Vec<[u32; 2]>) =
        (a.delaunay().collect(), b.delaunay().collect());
    ea.sort_unstable();
    eb.sort_unstable();
    for (cells, in_a) in symmetric_difference(&ea, &eb) {
        delaunay.push(Difference::Delaunay { cells, in_a });
    }

    let mut vertices = Kind::new("vertex");
    let (mut va, mut vb) = (a.vertex_cells(), b.vertex_cells());
    va.sort_unstable();
    vb.sort_unstable();
    for (cells, count_a, count_b) in multiset_difference(&va, &vb) {
        vertices.push(Difference::Vertex {
            cells,
            count_a,
            count_b,
        });
    }

    let mut duplicates = Kind::new("duplicate");
    for (pair, in_a) in symmetric_difference(&a.duplicates(), &b.duplicates()) {
        duplicates.push(Difference::Duplicate { pair, in_a });
    }

    let mut out = Vec::new();
    for kind in [cells, neighbors, delaunay, vertices, duplicates] {
        kind.into_list(&mut out);
    }
    out
}

/// A cyclic sequence rotated to start at its smallest element.
fn rotated(cycle: &[u32]) -> Vec<u32> {
    let start = (0..cycle.len()).min_by_key(|&k| cycle[k]).unwrap_or(0);
    cycle[start..]
        .iter()
        .chain(&cycle[..start])
        .copied()
        .collect()
}

/// Elements of exactly one of two sorted lists, with `true` when it is the first.
fn symmetric_difference<T: Ord + Copy>(a: &[T], b: &[T]) -> Vec<(T, bool)> {
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::new();
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            Ordering::Less => {
                out.push((a[i], true));
                i += 1;
            }
            Ordering::Greater => {
                out.push((b[j], false));
                j += 1;
            }
            Ordering::Equal => {
                i += 1;
                j += 1;
            }
        }
    }
    out.extend(a[i..].iter().map(|&x| (x, true)));
    out.extend(b[j..].iter().map(|&y| (y, false)));
    out
}

/// `(element, count in a, count in b)` for every element whose counts differ, from two sorted
/// lists.
fn multiset_difference<T: Ord + Clone>(a: &[T], b: &[T]) -> Vec<(T, usize, usize)> {
    let run = |list: &[T], start: usize| {
        list[start..]
            .iter()
            .take_while(|x| **x == list[start])
            .count()
    };
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::new();
    while i < a.len() || j < b.len() {
        let take_a = j == b.len() || (i < a.len() && a[i] <= b[j]);
        let take_b = i == a.len() || (j < b.len() && b[j] <= a[i]);
        let value = if take_a { a[i].clone() } else { b[j].clone() };
        let count_a = if take_a { run(a, i) } else { 0 };
        let count_b = if take_b { run(b, j) } else { 0 };
        if count_a != count_b {
            out.push((value, count_a, count_b));
        }
        i += count_a;
        j += count_b;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multiset_difference_counts_repeats() {
        let a = [1, 1, 2, 4];
        let b = [1, 2, 2, 3];
        assert_eq!(
            multiset_difference(&a, &b),
            vec![(1, 2, 1), (2, 1, 2), (3, 0, 1), (4, 1, 0)]
        );
        assert!(multiset_difference(&a, &a).is_empty());
    }

    #[test]
    fn symmetric_difference_marks_the_side() {
        assert_eq!(
            symmetric_difference(&[1, 3, 5], &[2, 3]),
            vec![(1, true), (2, false), (5, true)]
        );
    }

    #[test]
    fn rotation_starts_at_the_smallest() {
        assert_eq!(rotated(&[5, 2, 9, 4]), vec![2, 9, 4, 5]);
        assert!(rotated(&[]).is_empty());
    }
}
