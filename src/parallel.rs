//! The data-parallel stages' one helper: work split into chunks of consecutive indices, run
//! on rayon's current thread pool (all cores unless the caller installs a smaller pool, as
//! `slvd --threads N` does), results concatenated in index order.
//!
//! Results never depend on the number of threads: each chunk computes the same values it
//! would compute alone, and they are put together in index order. The exact-stage counts
//! that the chunks cause on worker threads are added to the calling thread's counts
//! ([`exact_counts`](crate::predicates::exact_counts) stays per thread and complete).

use crate::predicates::{add_counts, counted, ExactCounts};
use rayon::prelude::*;
use std::ops::Range;

/// `f(range, out)` for consecutive ranges of at most `chunk` indices covering `0..len`, each
/// appending its results to `out`; returns all results in index order.
pub(crate) fn map_chunks<T: Send>(
    len: usize,
    chunk: usize,
    f: impl Fn(Range<usize>, &mut Vec<T>) + Sync,
) -> Vec<T> {
    let chunk = chunk.max(1);
    let parts: Vec<(Vec<T>, ExactCounts)> = (0..len.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            counted(|| {
                let range = c * chunk..((c + 1) * chunk).min(len);
                let mut out = Vec::with_capacity(range.len());
                f(range, &mut out);
                out
            })
        })
        .collect();
    let mut out = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
    for (part, counts) in parts {
        out.extend(part);
        add_counts(counts);
    }
    out
}

/// `f(range)` for consecutive ranges of at most `chunk` indices covering `0..len`: one result
/// per range, in order.
pub(crate) fn per_chunk<T: Send>(
    len: usize,
    chunk: usize,
    f: impl Fn(Range<usize>) -> T + Sync,
) -> Vec<T> {
    let chunk = chunk.max(1);
    map_chunks(len.div_ceil(chunk), 1, |c, out| {
        out.extend(c.map(|c| f(c * chunk..((c + 1) * chunk).min(len))))
    })
}

/// `f(i)` for every `i` in `0..len`, in order, computed in chunks of `chunk` indices.
pub(crate) fn map_indices<T: Send>(
    len: usize,
    chunk: usize,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    map_chunks(len, chunk, |range, out| out.extend(range.map(&f)))
}

/// `f(i, &mut out[i])` for every index of `out`, in place, in chunks of `chunk` consecutive
/// indices run in parallel; the exact-stage counts reach the caller as in [`map_chunks`].
pub(crate) fn fill<T: Send>(out: &mut [T], chunk: usize, f: impl Fn(usize, &mut T) + Sync) {
    let chunk = chunk.max(1);
    let counts: Vec<ExactCounts> = out
        .par_chunks_mut(chunk)
        .enumerate()
        .map(|(c, part)| {
            counted(|| {
                for (k, x) in part.iter_mut().enumerate() {
                    f(c * chunk + k, x);
                }
            })
            .1
        })
        .collect();
    for c in counts {
        add_counts(c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::{exact_counts, orient4, Sign};

    #[test]
    fn results_are_in_order_for_every_pool_size() {
        let expected: Vec<usize> = (0..10_007).map(|i| i * i % 1013).collect();
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| map_indices(10_007, 64, |i| i * i % 1013));
            assert_eq!(got, expected);
        }
        assert!(map_indices(0, 8, |i| i).is_empty());
    }

    #[test]
    fn exact_counts_of_workers_reach_the_caller() {
        // A repeated row makes the determinant exactly zero, which no filter can certify:
        // every call runs the exact stage.
        let (a, b, c) = (
            [0.1, 0.2, 0.3, 0.4],
            [0.5, -0.2, 0.1, 0.9],
            [0.3, 0.3, -0.6, 0.2],
        );
        let before = exact_counts();
        let single = orient4(&a, &a, &b, &c);
        let per_call = exact_counts().since(&before);
        assert!(
            single == Sign::Zero && per_call.total() > 0,
            "the test needs a fallback"
        );
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        // `install` runs the caller on a pool thread too: the counts reach that thread.
        let (all, counts) = pool.install(|| {
            let before = exact_counts();
            let all = map_indices(100, 3, |_| orient4(&a, &a, &b, &c));
            (all, exact_counts().since(&before))
        });
        assert!(all.iter().all(|&s| s == Sign::Zero));
        assert_eq!(counts.total(), 100 * per_call.total());
    }
}
