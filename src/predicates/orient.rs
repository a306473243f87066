//! `orient4`: the sign of a 4x4 determinant of homogeneous rows, the one predicate both
//! construction algorithms are built on, with its cached and reference-point forms.
//!
//! Contract of `orient4(a, b, c, d) = sign det [a; b; c; d]`:
//! 1. antisymmetric: swapping two arguments reverses the sign; an even permutation keeps it;
//! 2. invariant under positive scaling of any row (so `h_i` may stand for `(P_i*, 1)`);
//! 3. `Zero` iff the four rows are linearly dependent (four dual points coplanar, four planes
//!    through one point);
//! 4. for a triangle `a, b, c` of dual points that is counter-clockwise seen from outside the
//!    hull (its normal `(b - a) x (c - a)` points outwards), `Negative` means that `d` lies
//!    strictly beyond the triangle's plane (outside), `Positive` strictly beneath it:
//!    `det [(a,1); (b,1); (c,1); (d,1)] = -det [b - a; c - a; d - a]`.

use super::bigint::Integer;
use super::exact::{det4, dyadic_rows, integer_columns, Dyadic};
use super::expansion::{orient4_expansion, orient4_expansion_plus, two_product, two_sum};
use super::{count_exact, decide, gamma, Counter, Row, Sign, U, UNDERFLOW_GUARD};
use crate::vector::cross;
use std::cell::OnceCell;

// Error bound of `orient4_filter`. Each of the 24 monomials `a_i b_j c_k d_l` is rounded by one
// product and one difference inside each 2x2 minor (2 + 2), the product of the two minors (1),
// and at most 5 additions: at most 10 relative roundings, so the computed determinant is within
// gamma(10) * perm of the exact one, where perm is the same sum of absolute values; the computed
// perm (all terms non-negative) undercuts the exact one by at most the factor (1 - gamma(10)).
const ORIENT4_BOUND: f64 = gamma(10) / (1.0 - gamma(10)) * 1.0001;

/// The filter stage of [`orient4`]: `Some(sign)` when the f64 evaluation is certain.
#[inline]
pub fn orient4_filter(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<Sign> {
    let (det, perm) = orient4_terms(a, b, c, d);
    decide(det, ORIENT4_BOUND * perm + UNDERFLOW_GUARD)
}

/// `det [a; b; c; d]` in f64, and the sum of the absolute values of its monomials in f64: see
/// [`ORIENT4_BOUND`] for what they bound.
#[inline(always)]
fn orient4_terms(a: &Row, b: &Row, c: &Row, d: &Row) -> (f64, f64) {
    let m01 = a[0] * b[1] - a[1] * b[0];
    let m02 = a[0] * b[2] - a[2] * b[0];
    let m03 = a[0] * b[3] - a[3] * b[0];
    let m12 = a[1] * b[2] - a[2] * b[1];
    let m13 = a[1] * b[3] - a[3] * b[1];
    let m23 = a[2] * b[3] - a[3] * b[2];
    let n01 = c[0] * d[1] - c[1] * d[0];
    let n02 = c[0] * d[2] - c[2] * d[0];
    let n03 = c[0] * d[3] - c[3] * d[0];
    let n12 = c[1] * d[2] - c[2] * d[1];
    let n13 = c[1] * d[3] - c[3] * d[1];
    let n23 = c[2] * d[3] - c[3] * d[2];
    let det = m01 * n23 - m02 * n13 + m03 * n12 + m12 * n03 - m13 * n02 + m23 * n01;

    let p = |x: f64, y: f64, z: f64, w: f64| (x * y).abs() + (z * w).abs();
    let pm01 = p(a[0], b[1], a[1], b[0]);
    let pm02 = p(a[0], b[2], a[2], b[0]);
    let pm03 = p(a[0], b[3], a[3], b[0]);
    let pm12 = p(a[1], b[2], a[2], b[1]);
    let pm13 = p(a[1], b[3], a[3], b[1]);
    let pm23 = p(a[2], b[3], a[3], b[2]);
    let pn01 = p(c[0], d[1], c[1], d[0]);
    let pn02 = p(c[0], d[2], c[2], d[0]);
    let pn03 = p(c[0], d[3], c[3], d[0]);
    let pn12 = p(c[1], d[2], c[2], d[1]);
    let pn13 = p(c[1], d[3], c[3], d[1]);
    let pn23 = p(c[2], d[3], c[3], d[2]);
    let perm = pm01 * pn23 + pm02 * pn13 + pm03 * pn12 + pm12 * pn03 + pm13 * pn02 + pm23 * pn01;
    (det, perm)
}

// Error bound of `orient4_translated_terms`. With `N_k = t_a c_k - t_k c_a` (which is
// `t_a t_k (P_k - P_a)` when the rows are caps' planes), the row operations `h_k <- t_a h_k -
// t_k h_a` for k = b, c, d multiply the determinant by t_a^3 and leave
// `[h_a; (N_b, 0); (N_c, 0); (N_d, 0)]`, whose determinant is `-t_a det3 [N_b; N_c; N_d]`. So
// for `t_a != 0`, `det [h_a; h_b; h_c; h_d] = -det3 N / t_a^2`, of the sign of `-det3 N`.
// Two sources of error:
// 1. the rows N~ the filter works on: [`row_numerator`] forms each coordinate within its bound
//    e_kj of N_kj. det3 is multilinear: for one of its six monomials, with A = |N~| + e,
//    |x_1 x_2 x_3 - x~_1 x~_2 x~_3| <= e_1 A_2 A_3 + |x~_1| e_2 A_3 + |x~_1| |x~_2| e_3;
//    summed over the monomials, these are the permanents
//    perm(e_b, A_c, A_d) + perm(|N~_b|, e_c, A_d) + perm(|N~_b|, |N~_c|, e_d);
// 2. evaluating det3 N~ by minors: two roundings in a minor, one product and two additions,
//    so within gamma(5) perm(|N~_b|, |N~_c|, |N~_d|).
// The bound's own evaluation (non-negative terms, a dozen roundings) is covered by the
// factor 1.0001, and products that underflow by `UNDERFLOW_GUARD`. Its error is a fraction of
// the rows' differences, not of their size: rows of nearby caps, whose determinant shrinks
// with the cube of their spacing, are decided here although `orient4_filter` cannot.
const TRANSLATED_BOUND: f64 = gamma(5);

/// The second filter stage of [`orient4`]: `Some(sign)` when the translated evaluation (see
/// [`TRANSLATED_BOUND`]) is certain; `None` also when `a` has `t = 0`.
#[inline(never)]
pub fn orient4_translated(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<Sign> {
    let (det, bound) = orient4_translated_terms(a, b, c, d)?;
    decide(det, bound)
}

/// `-det3 [N_b; N_c; N_d]` in f64 and its error bound (see [`TRANSLATED_BOUND`]), `None`
/// when `t_a = 0`. Compiled a second time with fused multiply-add instructions, which it runs
/// when the processor has them: the exact splits of [`row_numerator`] are then single
/// instructions rather than library calls. Both give the same values (`mul_add` rounds once
/// either way).
pub(super) fn orient4_translated_terms(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<(f64, f64)> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the processor has FMA, the only feature the function is compiled for.
        return unsafe { orient4_translated_terms_fma(a, b, c, d) };
    }
    orient4_translated_terms_portable(a, b, c, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn orient4_translated_terms_fma(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<(f64, f64)> {
    orient4_translated_terms_portable(a, b, c, d)
}

#[inline(always)]
fn orient4_translated_terms_portable(a: &Row, b: &Row, c: &Row, d: &Row) -> Option<(f64, f64)> {
    if a[3] == 0.0 {
        return None;
    }
    Some(translated_terms([
        row_numerator(a, b),
        row_numerator(a, c),
        row_numerator(a, d),
    ]))
}

/// `-det3 [N_b; N_c; N_d]` in f64 and its error bound (see [`TRANSLATED_BOUND`]), from the
/// rows `N~_k` and the bounds on the error of their coordinates.
#[inline(always)]
fn translated_terms([(x, ex), (y, ey), (z, ez)]: [([f64; 3], [f64; 3]); 3]) -> (f64, f64) {
    let det = x[0] * (y[1] * z[2] - y[2] * z[1]) - x[1] * (y[0] * z[2] - y[2] * z[0])
        + x[2] * (y[0] * z[1] - y[1] * z[0]);
    let magnitude = |v: [f64; 3]| v.map(f64::abs);
    let (x, y, z) = (magnitude(x), magnitude(y), magnitude(z));
    let plus = |v: [f64; 3], e: [f64; 3]| [v[0] + e[0], v[1] + e[1], v[2] + e[2]];
    let bound = TRANSLATED_BOUND * permanent(x, y, z)
        + permanent(ex, plus(y, ey), plus(z, ez))
        + permanent(x, ey, plus(z, ez))
        + permanent(x, y, ez);
    (-det, bound * 1.0001 + UNDERFLOW_GUARD)
}

/// The permanent of the 3x3 matrix of rows `u, v, w` (the determinant's six monomials, all
/// added), for non-negative entries.
#[inline(always)]
fn permanent(u: [f64; 3], v: [f64; 3], w: [f64; 3]) -> f64 {
    u[0] * (v[1] * w[2] + v[2] * w[1])
        + u[1] * (v[0] * w[2] + v[2] * w[0])
        + u[2] * (v[0] * w[1] + v[1] * w[0])
}

/// `N = t_a c_b - t_b c_a` (`t_a t_b (P_b - P_a)` for caps' planes) with a bound on the error
/// of every coordinate. Each product is split exactly into its rounded value and its error
/// (`mul_add`), and the difference of the rounded values exactly into its rounded value `s`
/// and error `r` (two-sum), so the only losses are the sum `g` of the three small parts (two
/// roundings, within `gamma(2) (|e_1| + |e_2| + |r|)`) and the final `fl(s + g)` (within
/// `U |N~|`); a product that underflows, or whose error term does (products below about
/// 2^-969), loses at most 2^-1074 more, which [`ROW_NUMERATOR_UNDERFLOW`] covers. For nearby
/// rows this is a rounding error of the difference itself, where the difference of rounded
/// dual points is off by rounding errors of the points.
#[inline(always)]
fn row_numerator(a: &Row, b: &Row) -> ([f64; 3], [f64; 3]) {
    let mut numerator = [0.0; 3];
    let mut error = [0.0; 3];
    for (j, (s, g, small)) in row_numerator_parts(a, b).into_iter().enumerate() {
        numerator[j] = s + g;
        error[j] =
            (U * numerator[j].abs() + gamma(2) * small) * (1.0 + 4.0 * U) + ROW_NUMERATOR_UNDERFLOW;
    }
    (numerator, error)
}

/// The parts of [`row_numerator`] per coordinate: `(s, g, |e_1| + |e_2| + |r|)`, with
/// `N = s + g` but for the roundings of `g`, within `gamma(2) (|e_1| + |e_2| + |r|)`, and the
/// underflow allowance.
#[inline(always)]
fn row_numerator_parts(a: &Row, b: &Row) -> [(f64, f64, f64); 3] {
    std::array::from_fn(|j| {
        let ((p1, e1), (p2, e2)) = (two_product(b[j], a[3]), two_product(a[j], b[3]));
        let (s, r) = two_sum(p1, -p2);
        (s, (e1 - e2) + r, e1.abs() + e2.abs() + r.abs())
    })
}

/// Absolute error allowance of [`row_numerator`] for products that underflow: four times
/// 2^-1074, generously.
const ROW_NUMERATOR_UNDERFLOW: f64 = 1e-300;

/// The exact stage of [`orient4`].
///
/// Floating-point expansions decide it without allocation when every entry is zero or of
/// magnitude in `[2^-120, 2^10]` (always, for caps' rows, unless a centre has a component below
/// 1e-36); big-integer arithmetic otherwise.
pub fn orient4_exact(a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
    orient4_expansion(a, b, c, d).unwrap_or_else(|| orient4_integer(a, b, c, d))
}

/// `orient4` in big integers on the column-scaled dyadic values of the entries.
pub(super) fn orient4_integer(a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
    let rows = integer_columns(&dyadic_rows(&[a, b, c, d]));
    Sign::of(det4(&rows).cmp0() as i32)
}

/// `sign det [a; b; c; d]`, exactly. See the module documentation for its contract.
#[inline]
pub fn orient4(a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
    match orient4_filter(a, b, c, d).or_else(|| orient4_translated(a, b, c, d)) {
        Some(sign) => sign,
        None => {
            count_exact(Counter::Orient4);
            orient4_exact(a, b, c, d)
        }
    }
}

/// The cofactors of three fixed rows `a, b, c`, so that `orient4(a, b, c, d)` for many `d`
/// costs a 4-term dot product in the filter. The exact stage still needs the rows themselves.
///
/// 36 bytes with alignment 4, so that a hull triangle (corners, neighbours, this cache and a
/// few bytes of marks) fits one 64-byte cache line.
#[derive(Clone, Copy, Debug)]
#[repr(C, packed(4))]
pub struct Orient4Cache {
    /// `det [a; b; c; y] = sum_j y_j cofactor[j]`.
    cofactor: [f64; 4],
    /// Error bound of the filter for any `y` with `|y_j| <= 2`, rounded up to f32 (an upper
    /// bound of a valid bound is a valid bound).
    bound: f32,
}

// Error bound of the cached filter. A cofactor is a 3x3 determinant evaluated as a row of c
// against 2x2 minors of a and b: each monomial sees 2 roundings in the minor, 1 product and at
// most 2 additions, so |cofactor~_j - cofactor_j| <= gamma(5) perm_j, with perm_j the sum of the
// absolute values of its 6 monomials a_i b_k c_l (i, k, l the columns other than j, in every
// order). Over j these are the 24 monomials with three distinct columns, all terms of the
// product of the 1-norms, so sum_j perm_j <= |a|_1 |b|_1 |c|_1. That product, evaluated from
// non-negative terms (pairwise sums of 4, then 2 multiplications: 8 roundings on any path),
// undercuts the exact one by at most the factor (1 - gamma(8)). The dot product with y adds
// gamma(4) sum |y_j cofactor~_j|. With |y_j| <= 2 the total is at most
// 2 (gamma(4) sum_j |cofactor~_j| + gamma(5) |a|_1~ |b|_1~ |c|_1~ / (1 - gamma(8))), which the
// constants below cover: their margins of 1.0001 (and the one in `new`) exceed the few
// roundings of the bound's own evaluation and the gap between 1 - gamma(5) and 1 - gamma(8) by
// eleven orders of magnitude. The 1-norms overestimate the perm_j sum by a small factor only,
// and spare the 24 products of the per-cofactor sums.
const COFACTOR_BOUND: f64 = gamma(5) / (1.0 - gamma(5)) * 1.0001;
const DOT4_BOUND: f64 = gamma(4) * 1.0001;

impl Orient4Cache {
    /// A placeholder (all cofactors zero, so its filter never decides).
    pub const EMPTY: Orient4Cache = Orient4Cache {
        cofactor: [0.0; 4],
        bound: 0.0,
    };

    /// The cache of rows `a, b, c`. Inlined: as a call it returns the cache through memory,
    /// which the caller then reloads in pieces that miss store forwarding.
    #[inline(always)]
    pub fn new(a: &Row, b: &Row, c: &Row) -> Orient4Cache {
        let (cofactor, _) = cofactors(a, b, c);
        let norm = |r: &Row| (r[0].abs() + r[1].abs()) + (r[2].abs() + r[3].abs());
        let size = norm(a) * norm(b) * norm(c);
        let k = cofactor.map(f64::abs);
        let bound = DOT4_BOUND * ((k[0] + k[1]) + (k[2] + k[3])) + COFACTOR_BOUND * size;
        Orient4Cache {
            cofactor,
            bound: round_up_f32(2.0 * bound * 1.0001 + UNDERFLOW_GUARD),
        }
    }

    /// The filter stage for `orient4(a, b, c, d)`, where `a, b, c` built this cache.
    #[inline]
    pub fn orient4_filter(&self, d: &Row) -> Option<Sign> {
        decide(self.estimate(d), f64::from(self.bound))
    }

    /// The f64 evaluation of `det [a; b; c; d]` that the filter decides on (a heuristic
    /// measure, not a sign: within the cached bound of the exact value).
    #[inline]
    pub fn estimate(&self, d: &Row) -> f64 {
        debug_assert!(d.iter().all(|x| x.abs() <= 2.0));
        let k = self.cofactor;
        d[0] * k[0] + d[1] * k[1] + d[2] * k[2] + d[3] * k[3]
    }

    /// `orient4(a, b, c, d)`, exactly; `a, b, c` must be the rows that built this cache.
    #[inline]
    pub fn orient4(&self, a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
        match self.orient4_filter(d) {
            Some(sign) => sign,
            None => orient4(a, b, c, d),
        }
    }
}

/// The smallest f32 at least `x`, for `x > 0` (infinity above the f32 range): the conversion
/// rounds to a neighbour of `x`; when it rounded down, adding one to the bits of the positive
/// f32 steps to the next one up (from the largest finite one to infinity). Without a branch:
/// which way the conversion rounds is a coin toss, which a branch mispredicts half the time.
#[inline(always)]
fn round_up_f32(x: f64) -> f32 {
    debug_assert!(x > 0.0);
    let y = x as f32;
    f32::from_bits(y.to_bits() + u32::from(f64::from(y) < x))
}

/// Cofactors `k_j` with `det [a; b; c; y] = sum_j y_j k_j`, and the matching sums of absolute
/// values of their monomials. Always inlined: as a call it returns its eight values through
/// memory, which slows down the hull's insertion loop.
#[inline(always)]
fn cofactors(a: &Row, b: &Row, c: &Row) -> ([f64; 4], [f64; 4]) {
    // 2x2 minors of rows a, b on column pairs (j, k), and their absolute sums.
    let m = |j: usize, k: usize| a[j] * b[k] - a[k] * b[j];
    let pm = |j: usize, k: usize| (a[j] * b[k]).abs() + (a[k] * b[j]).abs();
    // det3 of rows a, b, c on columns (p, q, r), expanded along c.
    let d3 = |p: usize, q: usize, r: usize| c[p] * m(q, r) - c[q] * m(p, r) + c[r] * m(p, q);
    let p3 = |p: usize, q: usize, r: usize| {
        c[p].abs() * pm(q, r) + c[q].abs() * pm(p, r) + c[r].abs() * pm(p, q)
    };
    // Expansion of det [a; b; c; y] along its last row: k_j = (-1)^(3 + j) det3(minor without j).
    (
        [-d3(1, 2, 3), d3(0, 2, 3), -d3(0, 1, 3), d3(0, 1, 2)],
        [p3(1, 2, 3), p3(0, 2, 3), p3(0, 1, 3), p3(0, 1, 2)],
    )
}

/// Whether the rows `a, b, c` are linearly dependent (all four 3x3 minors vanish): three dual
/// points on one line, or three planes through one line. Exact.
pub fn orient3_minors_vanish(a: &Row, b: &Row, c: &Row) -> bool {
    let (cofactor, perm) = cofactors(a, b, c);
    let bound = |j: usize| COFACTOR_BOUND * perm[j] + UNDERFLOW_GUARD;
    if (0..4).any(|j| cofactor[j].abs() > bound(j)) {
        return false;
    }
    count_exact(Counter::Other);
    let rows = integer_columns(&dyadic_rows(&[a, b, c]));
    let column_sets = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    column_sets.iter().all(|cols| {
        let m: [[Integer; 3]; 3] = std::array::from_fn(|i| cols.map(|j| rows[i][j].clone()));
        super::exact::det3(&m).cmp0() == std::cmp::Ordering::Equal
    })
}

/// A point strictly inside the convex hull of dual points, fixed for a whole construction:
/// the centroid `v` of four affinely independent dual points `P_k*`, as the homogeneous row
/// `v_h = sum_k h_k / t_k = (sum_k P_k*, 4)`.
///
/// [`InteriorReference::orient`] is `sign det [a; b; v_h; d]`. For a hull edge `a -> b` of a
/// counter-clockwise (from outside) triangle `a, b, c`, the triangle's own third corner gives
/// `Negative`; `Positive` means `d` lies across the plane through `v`, `a` and `b`, beyond that
/// edge as seen from `v`. In the primal (half-space) picture the same number is the sign of
/// the change of the linear function `y . (P_d* - v)` along the polytope edge on planes `a` and
/// `b` (see `papers/NOTES.md`).
#[derive(Clone, Debug)]
pub struct InteriorReference {
    /// `v_h` rounded to f64.
    pub(super) approx: Row,
    /// Bound on `|approx_j - v_h_j|`.
    error: Row,
    /// `v_h prod_k t_k = sum_k (prod_{l != k} t_l) h_k`, exactly: a dyadic row with the
    /// direction of `v_h` (the positive factor changes no sign), for the exact stage.
    scaled: [Dyadic; 4],
    /// `scaled = lead + second + rest` with `|rest_j| <= tail_j`: its two leading f64 parts
    /// (about 106 bits), for the expansion stage.
    lead: Row,
    second: Row,
    tail: Row,
}

// v_h_j = sum_k h_kj / t_k: each quotient is rounded once and the sum of four adds three
// roundings, so |approx_j - v_h_j| <= gamma(4) sum_k |h_kj / t_k| (computed values, inflated).
const REFERENCE_SUM_BOUND: f64 = gamma(4) / (1.0 - gamma(4)) * 1.0001;

// Each dual point may be as far as 1 / t >= 1 / cos(largest f64 below pi/2) ~ 1.6e16 from the
// origin, so reference entries reach ~7e16: the underflow guard scales accordingly.
const REFERENCE_UNDERFLOW_GUARD: f64 = 1e-280;

impl InteriorReference {
    /// The centroid of the dual points of the planes `rows` (each with `t > 0`). The caller
    /// must have checked `orient4(rows) != Zero`, which makes the centroid strictly interior.
    pub fn new(rows: [Row; 4]) -> InteriorReference {
        let mut approx = [0.0; 4];
        let mut error = [0.0; 4];
        for row in &rows {
            debug_assert!(row[3] > 0.0);
            for j in 0..4 {
                let q = row[j] / row[3];
                approx[j] += q;
                error[j] += q.abs();
            }
        }
        for e in &mut error {
            *e *= REFERENCE_SUM_BOUND;
        }
        let t: Vec<Dyadic> = rows.iter().map(|r| Dyadic::from_f64(r[3])).collect();
        let mut scaled: [Dyadic; 4] = std::array::from_fn(|_| Dyadic::from_f64(0.0));
        for (k, row) in rows.iter().enumerate() {
            let mut weight = Dyadic::from_f64(1.0);
            for (l, tl) in t.iter().enumerate() {
                if l != k {
                    weight = weight.mul(tl);
                }
            }
            for j in 0..4 {
                scaled[j] = scaled[j].add(&weight.mul(&Dyadic::from_f64(row[j])));
            }
        }
        let mut parts = [[0.0; 4]; 3];
        for (j, value) in scaled.iter().enumerate() {
            let lead = value.to_f64();
            let rest = value.sub(&Dyadic::from_f64(lead));
            let second = rest.to_f64();
            let rest = rest.sub(&Dyadic::from_f64(second));
            // to_f64 rounds towards zero, so the next f64 up bounds |rest|.
            let tail = Dyadic {
                mantissa: rest.mantissa.abs(),
                exponent: rest.exponent,
            }
            .to_f64()
            .next_up();
            [parts[0][j], parts[1][j], parts[2][j]] = [lead, second, tail];
        }
        let [lead, second, tail] = parts;
        InteriorReference {
            approx,
            error,
            scaled,
            lead,
            second,
            tail,
        }
    }

    /// The filter stage of [`InteriorReference::orient`].
    pub fn orient_filter(&self, a: &Row, b: &Row, d: &Row) -> Option<Sign> {
        // det [a; b; v; d] = -det [a; b; d; v] = -sum_j v_j k_j with k the cofactors of a, b, d.
        let (k, perm) = cofactors(a, b, d);
        let v = &self.approx;
        let det = -(v[0] * k[0] + v[1] * k[1] + v[2] * k[2] + v[3] * k[3]);
        let mut bound = 0.0;
        for j in 0..4 {
            let cofactor_error = COFACTOR_BOUND * perm[j];
            bound += v[j].abs() * (DOT4_BOUND * k[j].abs() + cofactor_error)
                + self.error[j] * (k[j].abs() + cofactor_error);
        }
        decide(det, bound * 1.0001 + REFERENCE_UNDERFLOW_GUARD)
    }

    /// The second filter stage of [`InteriorReference::orient`]: `det [a; b; v_h; d]` as
    /// [`orient4_translated`] evaluates it, with the reference's row taken as its two leading
    /// parts (`lead + second`, about 106 bits of the exact `scaled`), so that its numerator
    /// `N_v = t_a v_c - v_t c_a` is accurate to a rounding of itself even when the reference
    /// lies as close to `a` as the caps do to each other. `None` when `t_a = 0`.
    #[inline(never)]
    pub fn orient_translated(&self, a: &Row, b: &Row, d: &Row) -> Option<Sign> {
        let (det, bound) = self.orient_translated_terms(a, b, d)?;
        decide(det, bound)
    }

    /// The value [`InteriorReference::orient_translated`] decides on and its error bound,
    /// with fused multiply-add instructions when the processor has them (as for
    /// [`orient4_translated_terms`]).
    pub(super) fn orient_translated_terms(&self, a: &Row, b: &Row, d: &Row) -> Option<(f64, f64)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the processor has FMA, the only feature the function is compiled for.
            return unsafe { self.orient_translated_terms_fma(a, b, d) };
        }
        self.orient_translated_terms_portable(a, b, d)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    unsafe fn orient_translated_terms_fma(&self, a: &Row, b: &Row, d: &Row) -> Option<(f64, f64)> {
        self.orient_translated_terms_portable(a, b, d)
    }

    #[inline(always)]
    fn orient_translated_terms_portable(&self, a: &Row, b: &Row, d: &Row) -> Option<(f64, f64)> {
        if a[3] == 0.0 {
            return None;
        }
        let (det, bound) =
            translated_terms([row_numerator(a, b), self.numerator(a), row_numerator(a, d)]);
        Some((det, bound * 1.0001 + REFERENCE_UNDERFLOW_GUARD))
    }

    /// The numerator `N_v = t_p v_c - v_t c_p` of the row `scaled` against the pivot row `p`
    /// (see [`row_numerator`]), with a bound on the error of every coordinate. `scaled = lead
    /// + second + rest` is a positive multiple of `v_h`, and the numerator is linear in the
    /// row: it is the sum of the numerators of `lead` and of `second` (adding them rounds once
    /// more), and `rest` moves it by at most `|t_p| tail_j + |c_pj| tail_t`.
    #[inline(always)]
    fn numerator(&self, p: &Row) -> ([f64; 3], [f64; 3]) {
        let ((lead, lead_error), (second, second_error)) =
            (row_numerator(p, &self.lead), row_numerator(p, &self.second));
        let mut v = [0.0; 3];
        let mut ev = [0.0; 3];
        for j in 0..3 {
            v[j] = lead[j] + second[j];
            let rest = p[3].abs() * self.tail[j] + p[j].abs() * self.tail[3];
            ev[j] = (lead_error[j] + second_error[j] + U * v[j].abs() + rest) * (1.0 + 4.0 * U);
        }
        (v, ev)
    }

    /// The exact stage of [`InteriorReference::orient`]: floating-point expansions decide it
    /// without allocation unless it is within about 2^-104 of zero relative to its terms (or an
    /// entry is outside the expansions' range); big-integer arithmetic otherwise.
    pub fn orient_exact(&self, a: &Row, b: &Row, d: &Row) -> Sign {
        self.orient_expansion(a, b, d)
            .unwrap_or_else(|| self.orient_integer(a, b, d))
    }

    /// The expansion part of [`InteriorReference::orient_exact`], `None` when it cannot decide.
    ///
    /// `det [a; b; scaled; d] = det [a; b; lead; d] + D + R` with `D = det [a; b; second; d]`
    /// and `R = det [a; b; rest; d]`. The first term is computed exactly. `D` is evaluated as in
    /// [`orient4_filter`], within `ORIENT4_BOUND * perm + UNDERFLOW_GUARD` of its value. `|R|`
    /// is at most the sum of the absolute values of the monomials of `det [a; b; tail; d]`,
    /// whose f64 evaluation (all terms non-negative) undercuts it by at most the factor
    /// `1 - gamma(10)`, plus `UNDERFLOW_GUARD` for products that underflow.
    pub(super) fn orient_expansion(&self, a: &Row, b: &Row, d: &Row) -> Option<Sign> {
        let (second, second_perm) = orient4_terms(a, b, &self.second, d);
        let (_, tail_perm) = orient4_terms(a, b, &self.tail, d);
        let margin =
            (ORIENT4_BOUND * second_perm + tail_perm / (1.0 - gamma(10)) + 2.0 * UNDERFLOW_GUARD)
                * 1.0001;
        orient4_expansion_plus(a, b, &self.lead, d, second, margin)
    }

    /// [`InteriorReference::orient_exact`] in big integers on the dyadic values.
    pub(super) fn orient_integer(&self, a: &Row, b: &Row, d: &Row) -> Sign {
        let mut matrix = dyadic_rows(&[a, b, a, d]);
        matrix[2] = self.scaled.clone();
        let rows = integer_columns(&matrix);
        Sign::of(det4(&rows).cmp0() as i32)
    }

    /// `sign det [a; b; v_h; d]`, exactly (see the type's documentation for its meaning).
    /// Entries of `a, b, d` must be finite with magnitude at most 2.
    pub fn orient(&self, a: &Row, b: &Row, d: &Row) -> Sign {
        match self
            .orient_filter(a, b, d)
            .or_else(|| self.orient_translated(a, b, d))
        {
            Some(sign) => sign,
            None => {
                count_exact(Counter::Reference);
                self.orient_exact(a, b, d)
            }
        }
    }
}

/// [`InteriorReference::orient`] for many edges `a, b` against one fixed row `d` (the point a
/// walk looks for): `det [a; b; v_h; d] = a^T M b` with `M` the antisymmetric matrix of the
/// 2x2 minors of `(v_h, d)`, and one error bound, set up once, for every `a, b` with entries of
/// magnitude at most 2. When this filter abstains, `InteriorReference::orient` decides.
#[derive(Clone, Debug)]
pub struct ReferenceLine<'r> {
    reference: &'r InteriorReference,
    d: Row,
    /// The columns of `M`: `det [a; b; v_h; d] = sum_ij a_i columns[j][i] b_j`.
    columns: [Row; 4],
    /// Error bound of the filter for every admissible `a, b`.
    bound: f64,
    /// The reference's numerator against `d`, `N_v = t_d v_c - v_t d_c`, and the error bounds
    /// of its coordinates, formed when [`ReferenceLine::orient_translated`] first needs it
    /// (most lines never do).
    pivot: OnceCell<([f64; 3], [f64; 3])>,
}

// Error bound of `ReferenceLine`. With m_ij = a_i b_j - a_j b_i and n_kl = v_k d_l - v_l d_k,
// det [a; b; v; d] = m01 n23 - m02 n13 + m03 n12 + m12 n03 - m13 n02 + m23 n01
// = sum_{i != j} a_i M_ij b_j with M_01 = n23, M_02 = -n13, M_03 = n12, M_12 = n03, M_13 = -n02,
// M_23 = n01, M_ji = -M_ij. Two sources of error:
// 1. n~_kl from the rounded reference: |v~_k d_l - v_k d_l| <= e_k |d_l| (e the reference's
//    error bound), and the evaluation rounds two products and one difference, so
//    |n~_kl - n_kl| <= E_kl = e_k |d_l| + e_l |d_k| + gamma(2) (|v~_k d_l| + |v~_l d_k|);
// 2. the evaluation w_i = sum_j M~_ij b_j (4 products, 3 additions; the exact zero diagonal
//    counts as a term), then sum_i a_i w_i (the same): 8 roundings per monomial, so it is within
//    gamma(8) sum_ij |a_i| |M~_ij| |b_j| of a^T M~ b.
// With |a_i|, |b_j| <= 2 and each n_kl appearing twice in M, the total is at most
// B = 8 sum_{k < l} (gamma(8) |n~_kl| + E_kl); its f64 evaluation (non-negative terms) is
// inflated by 1.0001.
const LINE_BOUND: f64 = gamma(8);

impl InteriorReference {
    /// The edge test against the fixed row `d` (entries of magnitude at most 2).
    pub fn line(&self, d: &Row) -> ReferenceLine<'_> {
        let (v, e) = (&self.approx, &self.error);
        let n = |k: usize, l: usize| v[k] * d[l] - v[l] * d[k];
        let error = |k: usize, l: usize| {
            LINE_BOUND * n(k, l).abs()
                + e[k] * d[l].abs()
                + e[l] * d[k].abs()
                + gamma(2) * ((v[k] * d[l]).abs() + (v[l] * d[k]).abs())
        };
        let (n01, n02, n03, n12, n13, n23) = (n(0, 1), n(0, 2), n(0, 3), n(1, 2), n(1, 3), n(2, 3));
        let sum = error(0, 1) + error(0, 2) + error(0, 3) + error(1, 2) + error(1, 3) + error(2, 3);
        ReferenceLine {
            reference: self,
            d: *d,
            columns: [
                [0.0, -n23, n13, -n12],
                [n23, 0.0, -n03, n02],
                [-n13, n03, 0.0, -n01],
                [n12, -n02, n01, 0.0],
            ],
            bound: 8.0 * sum * 1.0001 + REFERENCE_UNDERFLOW_GUARD,
            pivot: OnceCell::new(),
        }
    }
}

impl ReferenceLine<'_> {
    /// The filter stage of [`ReferenceLine::orient`].
    #[inline]
    pub fn orient_filter(&self, a: &Row, b: &Row) -> Option<Sign> {
        debug_assert!(a.iter().chain(b).all(|x| x.abs() <= 2.0));
        let c = &self.columns;
        let w: Row = std::array::from_fn(|i| {
            b[0] * c[0][i] + b[1] * c[1][i] + b[2] * c[2][i] + b[3] * c[3][i]
        });
        decide(
            a[0] * w[0] + a[1] * w[1] + a[2] * w[2] + a[3] * w[3],
            self.bound,
        )
    }

    /// The second filter stage of [`ReferenceLine::orient`]: the translated stage of
    /// [`InteriorReference::orient_translated`] with the line's own `d` as the pivot instead of
    /// `a` (see [`ReferenceLine::orient_translated_terms`]), so that the reference's numerator
    /// is formed once per line rather than once per test. `None` when `t_d = 0`.
    #[inline(never)]
    pub fn orient_translated(&self, a: &Row, b: &Row) -> Option<Sign> {
        let (det, bound) = self.orient_translated_terms(a, b)?;
        decide(det, bound)
    }

    /// The value [`ReferenceLine::orient_translated`] decides on and its error bound, `None`
    /// when `t_d = 0`. With `d` as the pivot, the row operations `h_k <- t_d h_k - t_k h_d` for
    /// `k = a, b, v` multiply the determinant by `t_d^3` and leave
    /// `[(N_a, 0); (N_b, 0); (N_v, 0); h_d]` with `N_k = t_d c_k - t_k c_d`, whose determinant
    /// is `t_d det3 [N_a; N_b; N_v]` (expansion along the last column). So
    /// `det [a; b; v_h; d] = -det3 [N_b; N_a; N_v] / t_d^2`, of the sign of
    /// `-det3 [N_b; N_a; N_v]`: the value of `translated_terms` on these rows, whose bound
    /// ([`TRANSLATED_BOUND`]) holds for any three rows given with their coordinates' error
    /// bounds ([`row_numerator`] for `N_a` and `N_b`, `InteriorReference::numerator` for `N_v`,
    /// as in [`InteriorReference::orient_translated`]). Fused multiply-add instructions are
    /// used when the processor has them (as for [`orient4_translated_terms`]).
    pub(super) fn orient_translated_terms(&self, a: &Row, b: &Row) -> Option<(f64, f64)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the processor has FMA, the only feature the function is compiled for.
            return unsafe { self.orient_translated_terms_fma(a, b) };
        }
        self.orient_translated_terms_portable(a, b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    unsafe fn orient_translated_terms_fma(&self, a: &Row, b: &Row) -> Option<(f64, f64)> {
        self.orient_translated_terms_portable(a, b)
    }

    #[inline(always)]
    fn orient_translated_terms_portable(&self, a: &Row, b: &Row) -> Option<(f64, f64)> {
        let d = &self.d;
        if d[3] == 0.0 {
            return None;
        }
        let reference = *self.pivot.get_or_init(|| self.reference.numerator(d));
        let (det, bound) = translated_terms([row_numerator(d, b), row_numerator(d, a), reference]);
        Some((det, bound * 1.0001 + REFERENCE_UNDERFLOW_GUARD))
    }

    /// `InteriorReference::orient(a, b, d)`, exactly, for the `d` of this line.
    #[inline]
    pub fn orient(&self, a: &Row, b: &Row) -> Sign {
        match self
            .orient_filter(a, b)
            .or_else(|| self.orient_translated(a, b))
        {
            Some(sign) => sign,
            None => self.reference.orient(a, b, &self.d),
        }
    }
}

/// The outward unit normal of the plane through the dual points of the rows `a, b, c`
/// (oriented so that `a, b, c` run counter-clockwise seen from the side it points to): the
/// direction of the Voronoi vertex where the cells of `a, b, c` meet. Not a predicate but a
/// rounded construction, accurate to about [`NORMAL_ACCURACY`] relative:
/// `(P_b - P_a) x (P_c - P_a)` in f64 when its error bound allows that, else (dual points
/// close together) the same product of the rows' numerators `t_a t_k (P_k - P_a)`, formed
/// nearly exactly, when its bound allows, else the exact cofactors, rounded. `None` when the
/// three dual points are collinear.
pub fn plane_normal(a: &Row, b: &Row, c: &Row) -> Option<[f64; 3]> {
    let points = [a, b, c].map(dual_point);
    plane_normal_of_points([&points[0], &points[1], &points[2]], || [*a, *b, *c])
}

/// The relative accuracy [`plane_normal`] guarantees for its floating-point path, `2^-36`:
/// when the error bound of the rounded cross product is larger, the exact path is taken.
const NORMAL_ACCURACY: f64 = f64::from_bits((1023 - 36) << 52);

/// A dual point `P = h / t` (each coordinate one correctly rounded division) and, last, its
/// largest absolute coordinate: what [`plane_normal_of_points`] reads.
pub type DualPoint = [f64; 4];

/// The [`DualPoint`] of row `h`.
pub fn dual_point(h: &Row) -> DualPoint {
    let p = crate::vector::dual_point(h);
    [p[0], p[1], p[2], p[0].abs().max(p[1].abs()).max(p[2].abs())]
}

/// [`plane_normal`] from the dual points of the three rows, computed once per point by a
/// caller that needs many normals; `rows` gives the rows themselves for the exact stage.
pub fn plane_normal_of_points(
    [pa, pb, pc]: [&DualPoint; 3],
    rows: impl FnOnce() -> [Row; 3],
) -> Option<[f64; 3]> {
    let d1 = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
    let d2 = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
    let normal = cross(d1, d2);
    // Each dual point coordinate is off by at most U |P| (one division); a difference adds one
    // rounding, so every d entry is within delta = 3 U M of the exact one (M the largest
    // coordinate). A cross product entry is then within 2 delta (D1 + D2) + 2 delta^2 plus its own
    // three roundings, 3 U 2 D1 D2 (D the largest entry of d). Doubled for safety.
    let largest = |v: &[f64; 3]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let m = pa[3].max(pb[3]).max(pc[3]);
    let (big1, big2) = (largest(&d1), largest(&d2));
    let delta = 3.0 * U * m;
    let error = 2.0 * (2.0 * delta * (big1 + big2) + 2.0 * delta * delta + 6.0 * U * big1 * big2);
    let accurate = |normal: &[f64; 3], error: f64| {
        let size = largest(normal);
        size.is_finite() && size > UNDERFLOW_GUARD && error <= size * NORMAL_ACCURACY
    };
    let normal = if accurate(&normal, error) {
        normal
    } else {
        let [a, b, c] = rows();
        match numerator_normal(&a, &b, &c) {
            Some(normal) => normal,
            None => {
                count_exact(Counter::Other);
                exact_normal(&a, &b, &c)?
            }
        }
    };
    let scale = 1.0 / normal.iter().map(|x| x * x).sum::<f64>().sqrt();
    Some(normal.map(|x| x * scale))
}

/// The second stage of [`plane_normal_of_points`], `N_b x N_c` for the rows' numerators
/// `N_k = t_a t_k (P_k - P_a)` (see [`row_numerator`]), scaled to largest coordinate 1, when
/// its bound shows [`NORMAL_ACCURACY`]; `None` otherwise, and when some `t` is not positive
/// (then the direction may differ). The dual points' own rounding dominates the first stage's
/// bound when they are close together; here the error is relative to the result itself.
///
/// Each numerator coordinate is kept as the unevaluated sum `s + g` of [`row_numerator`],
/// within `gamma(2) (|e_1| + |e_2| + |r|)` of the exact value (about `u^2 |N|`). A coordinate
/// `u_i v_j - u_j v_i` of the cross product is then the two-sum of the exactly split products
/// of the high parts, plus nine small terms (the split's low parts, the two-sum's error and
/// the products with low parts, each about `u` of a product) summed in f64, within
/// `gamma(10)` of their absolute sum; the final addition rounds once more, `U |x|`. The
/// numerators' own errors `e, f` add `e_i (|v_j| + f_j) + |u_i| f_j + e_j (|v_i| + f_i) +
/// |u_j| f_i`, and `UNDERFLOW_GUARD` covers products that underflow. The result is accurate to
/// a few units in the last place of itself, however small it is against the products: the
/// thin facets of dual points on one plane but for rounding (caps on one latitude circle),
/// whose normal is a small difference of two products, stay out of exact arithmetic.
fn numerator_normal(a: &Row, b: &Row, c: &Row) -> Option<[f64; 3]> {
    let (normal, error) = numerator_normal_terms(a, b, c)?;
    let size = normal.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (size.is_finite() && size > UNDERFLOW_GUARD && error <= size * NORMAL_ACCURACY)
        .then(|| normal.map(|x| x / size))
}

/// `N_b x N_c` in f64 and a bound on the error of every coordinate (see
/// [`numerator_normal`]), `None` when some `t` is not positive. Compiled a second time with
/// fused multiply-add instructions, run when the processor has them; the values are the same
/// either way.
pub(super) fn numerator_normal_terms(a: &Row, b: &Row, c: &Row) -> Option<([f64; 3], f64)> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the processor has FMA, the only feature the function is compiled for.
        return unsafe { numerator_normal_terms_fma(a, b, c) };
    }
    numerator_normal_terms_portable(a, b, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn numerator_normal_terms_fma(a: &Row, b: &Row, c: &Row) -> Option<([f64; 3], f64)> {
    numerator_normal_terms_portable(a, b, c)
}

#[inline(always)]
fn numerator_normal_terms_portable(a: &Row, b: &Row, c: &Row) -> Option<([f64; 3], f64)> {
    if !(a[3] > 0.0 && b[3] > 0.0 && c[3] > 0.0) {
        return None;
    }
    // Each numerator coordinate as the unevaluated sum `high + low`, off by at most `error`.
    let parts = |p: &Row, q: &Row| {
        row_numerator_parts(p, q).map(|(s, g, small)| {
            let error = gamma(2) * small * (1.0 + 4.0 * U) + ROW_NUMERATOR_UNDERFLOW;
            (s, g, error)
        })
    };
    let (u, v) = (parts(a, b), parts(a, c));
    let size = |x: (f64, f64, f64)| x.0.abs() + x.1.abs();
    let mut normal = [0.0; 3];
    let mut error = 0.0f64;
    for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        let ((ui, ui_low, ei), (uj, uj_low, ej)) = (u[i], u[j]);
        let ((vi, vi_low, fi), (vj, vj_low, fj)) = (v[i], v[j]);
        // The high parts' products split exactly, and their difference by two-sum.
        let ((p, p_low), (q, q_low)) = (two_product(ui, vj), two_product(uj, vi));
        let (high, rest) = two_sum(p, -q);
        let terms = [
            rest,
            p_low,
            -q_low,
            ui * vj_low,
            ui_low * vj,
            -(uj * vi_low),
            -(uj_low * vi),
            ui_low * vj_low,
            -(uj_low * vi_low),
        ];
        normal[k] = high + terms.iter().sum::<f64>();
        let magnitude: f64 = terms.iter().map(|x| x.abs()).sum();
        let propagated =
            ei * (size(v[j]) + fj) + size(u[i]) * fj + ej * (size(v[i]) + fi) + size(u[j]) * fi;
        error =
            error.max(U * (1.0 + 4.0 * U) * normal[k].abs() + gamma(10) * magnitude + propagated);
    }
    // Doubled for safety, as the first stage's bound; its own evaluation inflated.
    Some((normal, 2.0 * error * 1.0001 + UNDERFLOW_GUARD))
}

/// `-k_xyz` evaluated exactly (one common power-of-two scale for all columns keeps the
/// direction) and rounded, scaled to magnitude about 2^60.
pub(super) fn exact_normal(a: &Row, b: &Row, c: &Row) -> Option<[f64; 3]> {
    let rows = dyadic_rows(&[a, b, c]);
    let base = rows
        .iter()
        .flatten()
        .filter(|d| !d.is_zero())
        .map(|d| d.exponent)
        .min()?;
    let m: Vec<[Integer; 4]> = rows
        .iter()
        .map(|row| std::array::from_fn(|j| row[j].shifted_to(base)))
        .collect();
    let minor = |cols: [usize; 3]| {
        let sub: [[Integer; 3]; 3] = std::array::from_fn(|i| cols.map(|j| m[i][j].clone()));
        super::exact::det3(&sub)
    };
    // -k = (det3(1,2,3), -det3(0,2,3), det3(0,1,3)).
    let values = [minor([1, 2, 3]), -minor([0, 2, 3]), minor([0, 1, 3])];
    let bits = values.iter().map(|v| v.significant_bits()).max()?;
    if bits == 0 {
        return None;
    }
    let shift = bits.saturating_sub(60);
    Some(values.map(|v| (v >> shift as u32).to_f64_scaled(0)))
}
