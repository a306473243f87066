//! Exact `orient4` in floating-point expansions (sums of non-overlapping f64 components),
//! the stage between the filter and the big integers: no allocation, a few hundred flops. The same
//! determinant plus an offset, against a margin, is the middle stage of
//! `InteriorReference::orient`.
//!
//! An expansion is a list of f64 components of increasing magnitude, no two overlapping in
//! their bits, whose exact sum is the value; its sign is the sign of its largest component.
//! The error-free transformations below (Knuth's two-sum, the fused multiply-add two-product)
//! keep every result exact as long as nothing underflows or overflows, which the range guard
//! of [`orient4_expansion`] ensures. The offset that [`orient4_expansion_plus`] adds is not
//! guarded: two-sum is error-free for any finite operands (subnormal ones included), so adding
//! it keeps the sum exact, and that decision needs nothing else of the components.

use super::{gamma, Row, Sign};

/// Longest expansion of a 4x4 determinant (six products of two 4-component minors), plus one
/// component for an offset.
const CAPACITY: usize = 6 * 32 + 1;

/// Nonzero entries outside `[2^-120, 2^10]` in magnitude may underflow or overflow below.
/// Inside it every component is a multiple of 2^-688 and below 2^60, so the arithmetic is exact.
const SMALLEST: f64 = 7.52316384526264e-37; // 2^-120
const LARGEST: f64 = 1024.0; // 2^10

/// A fixed-capacity expansion.
struct Expansion<const N: usize> {
    parts: [f64; N],
    len: usize,
}

impl<const N: usize> Expansion<N> {
    fn new() -> Self {
        Expansion {
            parts: [0.0; N],
            len: 0,
        }
    }

    fn parts(&self) -> &[f64] {
        &self.parts[..self.len]
    }

    fn push(&mut self, x: f64) {
        self.parts[self.len] = x;
        self.len += 1;
    }

    /// Add one f64 exactly (Shewchuk's grow-expansion with zero elimination).
    fn grow(&mut self, b: f64) {
        let mut q = b;
        let mut out = 0;
        for i in 0..self.len {
            let (sum, error) = two_sum(q, self.parts[i]);
            q = sum;
            if error != 0.0 {
                self.parts[out] = error;
                out += 1;
            }
        }
        self.len = out;
        if q != 0.0 || self.len == 0 {
            self.push(q);
        }
    }

    /// Add `factor * e` exactly.
    fn add_product<const M: usize>(&mut self, e: &Expansion<M>, factor: f64) {
        // Shewchuk's scale-expansion, each output component grown into self.
        let parts = e.parts();
        let (mut q, low) = two_product(parts[0], factor);
        self.grow(low);
        for &part in &parts[1..] {
            let (high, low) = two_product(part, factor);
            let (sum, error) = two_sum(q, low);
            self.grow(error);
            let (next, error) = fast_two_sum(high, sum);
            self.grow(error);
            q = next;
        }
        self.grow(q);
    }

    fn sign(&self) -> Sign {
        Sign::of(self.parts[self.len - 1])
    }
}

/// `a + b = sum + error` exactly (Knuth).
#[inline(always)]
pub(super) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let sum = a + b;
    let b_virtual = sum - a;
    let a_virtual = sum - b_virtual;
    (sum, (a - a_virtual) + (b - b_virtual))
}

/// `a + b = sum + error` exactly, when `|a| >= |b|` or `a == 0` (Dekker).
#[inline]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let sum = a + b;
    (sum, b - (sum - a))
}

/// `a b = product + error` exactly (fused multiply-add).
#[inline(always)]
pub(super) fn two_product(a: f64, b: f64) -> (f64, f64) {
    let product = a * b;
    (product, a.mul_add(b, -product))
}

/// `a_j b_k - a_k b_j` exactly.
fn minor(a: &Row, b: &Row, j: usize, k: usize) -> Expansion<4> {
    let (p, p_error) = two_product(a[j], b[k]);
    let (q, q_error) = two_product(a[k], b[j]);
    let mut m = Expansion::new();
    for x in [p_error, p, -q_error, -q] {
        m.grow(x);
    }
    m
}

/// The exact sign of `det [a; b; c; d]`, or `None` when an entry is outside the range in
/// which the expansion arithmetic is exact (the caller then uses big integers).
pub(super) fn orient4_expansion(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<Sign> {
    let mut det = Expansion::new();
    det4(a, b, c, d, &mut det)?;
    Some(det.sign())
}

/// The sign of `det [a; b; c; d] + x + y`, the same for every `|y| <= margin`: `None` when the
/// exact `det [a; b; c; d] + x` is not certainly farther from zero than `margin`, or when an
/// entry is outside the range of [`orient4_expansion`].
pub(super) fn orient4_expansion_plus(
    a: &Row,
    b: &Row,
    c: &Row,
    d: &Row,
    x: f64,
    margin: f64,
) -> Option<Sign> {
    let mut det = Expansion::new();
    det4(a, b, c, d, &mut det)?;
    det.grow(x);
    let (top, rest) = det.parts().split_last().expect("bug: an empty expansion");
    // The components are non-overlapping, so |det - top| <= sum |rest|, and the computed sum of
    // these non-negative terms is within gamma(len) of the exact one; 1.0001 covers the
    // rounding of the comparison's right-hand side.
    let rest: f64 = rest.iter().map(|part| part.abs()).sum();
    let certain = (margin + rest * (1.0 + gamma(det.len as u32))) * 1.0001;
    (top.abs() > certain).then(|| Sign::of(*top))
}

/// Nonzero entries of [`emptiness_expansion`] must lie in `[2^-480, 2^480]`: their squares
/// are then at least `2^-960`, so the error term of each two-product is representable (it is
/// at least `2^-1066`), and no sum overflows.
const SQUARE_SMALLEST: f64 = f64::from_bits((1023 - 480) << 52); // 2^-480
const SQUARE_LARGEST: f64 = f64::from_bits((1023 + 480) << 52); // 2^480

/// The exact sign of `a_0^2 + a_1^2 + a_2^2 - a_3^2` (the emptiness `|c|^2 - t^2` of a cap's
/// row): eight error-free products summed exactly into an expansion, whose sign is that of its
/// largest component. `None` when a nonzero entry is outside the range where this is exact
/// (`papers/exact-predicates.md`, "Emptiness by expansions").
pub(super) fn emptiness_expansion(a: &Row) -> Option<Sign> {
    let mut sum = Expansion::<16>::new();
    for (k, &x) in a.iter().enumerate() {
        if x != 0.0 && !(SQUARE_SMALLEST..=SQUARE_LARGEST).contains(&x.abs()) {
            return None;
        }
        let (square, error) = two_product(x, x);
        let sign = if k == 3 { -1.0 } else { 1.0 };
        sum.grow(sign * error);
        sum.grow(sign * square);
    }
    Some(sum.sign())
}

/// `det = det [a; b; c; d]` (`det` must be empty), or `None` when an entry is out of range.
/// Written in place: returned by value, the expansion was copied on every call.
fn det4(a: &Row, b: &Row, c: &Row, d: &Row, det: &mut Expansion<CAPACITY>) -> Option<()> {
    let in_range = |x: f64| x == 0.0 || (SMALLEST..=LARGEST).contains(&x.abs());
    if ![a, b, c, d]
        .iter()
        .all(|row| row.iter().all(|&x| in_range(x)))
    {
        return None;
    }
    // Laplace expansion on rows (a, b): sum over column pairs of sign * minor_ab * minor_cd.
    const PAIRS: [(usize, usize, usize, usize, f64); 6] = [
        (0, 1, 2, 3, 1.0),
        (0, 2, 1, 3, -1.0),
        (0, 3, 1, 2, 1.0),
        (1, 2, 0, 3, 1.0),
        (1, 3, 0, 2, -1.0),
        (2, 3, 0, 1, 1.0),
    ];
    for (j, k, l, m, sign) in PAIRS {
        let ab = minor(a, b, j, k);
        let cd = minor(c, d, l, m);
        for &part in cd.parts() {
            det.add_product(&ab, sign * part);
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planes::splitmix64;
    use crate::predicates::orient::orient4_integer;

    fn uniform(state: &mut u64) -> f64 {
        (splitmix64(state) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// Rows that are exactly or nearly dependent, perturbed by ulps, at several scales: the
    /// expansion stage must agree with the integer stage on every one.
    #[test]
    fn agrees_with_integer_arithmetic_on_near_degenerate_rows() {
        let mut state = 7;
        let mut zeros = 0;
        let mut decided = 0;
        for trial in 0..20_000 {
            let a: Row = std::array::from_fn(|_| uniform(&mut state));
            let b: Row = std::array::from_fn(|_| uniform(&mut state));
            let c: Row = std::array::from_fn(|_| uniform(&mut state));
            // d = a + b - c in exactly representable steps when the entries are small
            // integers times a power of two; otherwise a near combination.
            let mut d: Row = std::array::from_fn(|k| a[k] + b[k] - c[k]);
            let scale = [1.0, 2f64.powi(-60), 2f64.powi(-100), 256.0][trial % 4];
            let mut rows = [a, b, c, d].map(|r| r.map(|x| x * scale));
            if trial % 3 == 0 {
                let k = (splitmix64(&mut state) % 4) as usize;
                d[k] = d[k].next_up();
                rows[3] = d.map(|x| x * scale);
            }
            if trial % 5 == 0 {
                // Integer rows: exact dependence.
                rows = [0, 1, 2, 3].map(|r| {
                    std::array::from_fn(|k| {
                        ((r * 7 + k * 3) % 5) as f64 - 2.0 + (r == 3) as u8 as f64 * (k as f64)
                    })
                });
                rows[3] = std::array::from_fn(|k| rows[0][k] + rows[1][k] - rows[2][k]);
            }
            let [a, b, c, d] = rows;
            let expected = orient4_integer(&a, &b, &c, &d);
            if expected == Sign::Zero {
                zeros += 1;
            }
            match orient4_expansion(&a, &b, &c, &d) {
                Some(sign) => {
                    decided += 1;
                    assert_eq!(sign, expected, "trial {trial}: {rows:?}");
                }
                None => assert!(
                    rows.iter()
                        .flatten()
                        .any(|&x| x != 0.0 && x.abs() < SMALLEST),
                    "trial {trial}: declined rows in range {rows:?}"
                ),
            }
        }
        assert!(decided > 19_000, "most trials are in range ({decided})");
        assert!(
            zeros > 1000,
            "the trials must include exact zeros ({zeros})"
        );
    }

    #[test]
    fn declines_entries_outside_its_range() {
        let tiny = [1e-40, 0.0, 0.0, 1.0];
        let unit = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(orient4_expansion(&tiny, &unit, &unit, &unit), None);
        let huge = [1e6, 0.0, 0.0, 1.0];
        assert_eq!(orient4_expansion(&huge, &unit, &unit, &unit), None);
    }
}
