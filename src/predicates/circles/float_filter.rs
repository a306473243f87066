//! The plain f64 stage of the circle predicates, ahead of the interval stage: the same
//! generic formulas evaluated once in ordinary f64 arithmetic, with an error bound that is a
//! constant per formula.
//!
//! Precondition, checked on every call: every input entry has magnitude at most 1 (true for
//! the rows of caps, whose centres are normalised so that no component exceeds 1 and whose
//! `t` is in `(0, 1]`, and for normalised query directions). When it fails, the filter
//! answers nothing and the interval stage decides.
//!
//! The bound. For every node of a formula's expression tree, let `m` bound the magnitude of
//! its exact value and `e` the distance between its computed and exact values. Inputs have
//! `m = 1` (the precondition) and `e = 0`; constants have `m = |x|`, `e = 0`. With unit
//! roundoff `u` and `eta = 2^-1074` (the absolute error of an underflowing product; sums of
//! floats never lose anything to underflow):
//! - `x +- y`: `m = m_x + m_y`, `e = e_x + e_y + u (m_x + e_x + m_y + e_y)`, since the computed
//!   sum is `(x' +- y')(1 + d)`, `|d| <= u`, and `|x' +- y'| <= m_x + e_x + m_y + e_y`;
//! - `x y`: `m = m_x m_y`, `e = e_x (m_y + e_y) + m_x e_y + u (m_x + e_x)(m_y + e_y) + eta`,
//!   since `|x' y' - x y| <= |x' - x| |y'| + |x| |y' - y|`.
//!
//! These rules are the arithmetic of [`Bound`], a [`Number`]; evaluating a formula on
//! `Bound`s (with rows of ones) yields its `e` for the root, computed once per formula from
//! the very expression the filter evaluates, so bound and formula cannot drift apart. The
//! computation of `e` itself rounds (a few hundred operations on positive numbers, each
//! relative `u`), which the factor `1 + 2^-20` covers.
//!
//! A polynomial's sign is certain when its computed value exceeds `e` in magnitude. A root
//! form `a + b sqrt(q)` (static bounds `e_a, e_b, e_q`) is decided from the computed
//! `a', b', q'` when `q' > e_q`: then `q > 0`, and with `r' = fl(sqrt(q'))`,
//! `|sqrt(q') - sqrt(q)| = |q' - q| / (sqrt(q') + sqrt(q)) <= e_q / sqrt(q')`, so
//! `|r' - sqrt(q)| <= dr = (1 + 2u) e_q / r' + 1.01 u r'`, and the computed
//! `v' = fl(a' + fl(b' r'))` is within `e_a + e_b r' + (|b'| + e_b) dr + 1.01 u (|b' r'| + |v'|)`
//! of `a + b sqrt(q)`; that sum, evaluated in f64 and enlarged by `1 + 8u` for its own
//! rounding, is the bound `v'` must exceed.

use super::{
    centre_gap, crossing_discriminant, crossing_frame, crossing_side_form, direction_form,
    emptiness, vertex_form, Branch, Number, RootForm, BRANCHES,
};
use crate::predicates::{decide, Row, Sign, U};
use std::ops::{Add, Mul, Neg, Sub};
use std::sync::LazyLock;

/// A plain f64 value.
#[derive(Clone, Copy, Debug)]
pub(super) struct Float(pub(super) f64);

impl Number for Float {
    fn from_f64(x: f64) -> Float {
        Float(x)
    }
}

impl Add for Float {
    type Output = Float;
    fn add(self, o: Float) -> Float {
        Float(self.0 + o.0)
    }
}

impl Sub for Float {
    type Output = Float;
    fn sub(self, o: Float) -> Float {
        Float(self.0 - o.0)
    }
}

impl Neg for Float {
    type Output = Float;
    fn neg(self) -> Float {
        Float(-self.0)
    }
}

impl Mul for Float {
    type Output = Float;
    fn mul(self, o: Float) -> Float {
        Float(self.0 * o.0)
    }
}

/// A magnitude bound `m` of an exact value and an error bound `e` of its f64 evaluation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bound {
    m: f64,
    e: f64,
}

/// The absolute error of a product that underflows: at most half the smallest subnormal;
/// the smallest subnormal itself is used.
const ETA: f64 = f64::from_bits(1);

impl Number for Bound {
    fn from_f64(x: f64) -> Bound {
        Bound { m: x.abs(), e: 0.0 }
    }
}

impl Add for Bound {
    type Output = Bound;
    fn add(self, o: Bound) -> Bound {
        Bound {
            m: self.m + o.m,
            e: self.e + o.e + U * (self.m + self.e + o.m + o.e),
        }
    }
}

impl Sub for Bound {
    type Output = Bound;
    // The bounds of a difference are those of a sum.
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn sub(self, o: Bound) -> Bound {
        self + o
    }
}

impl Neg for Bound {
    type Output = Bound;
    fn neg(self) -> Bound {
        self
    }
}

impl Mul for Bound {
    type Output = Bound;
    fn mul(self, o: Bound) -> Bound {
        Bound {
            m: self.m * o.m,
            e: self.e * (o.m + o.e) + self.m * o.e + U * (self.m + self.e) * (o.m + o.e) + ETA,
        }
    }
}

/// Covers the rounding of the bound computations themselves.
const SAFETY: f64 = 1.0 + 1.0 / (1u64 << 20) as f64;

/// The row standing for any input row in a bound computation: every entry at its bound, 1.
const ONES: Row = [1.0; 4];

fn polynomial_bound(b: Bound) -> f64 {
    b.e * SAFETY
}

/// Static bounds `e_a, e_b, e_q` of a root form.
#[derive(Clone, Copy, Debug)]
pub(super) struct RootBounds {
    a: f64,
    b: f64,
    q: f64,
}

fn root_bounds(form: RootForm<Bound>) -> RootBounds {
    RootBounds {
        a: form.a.e * SAFETY,
        b: form.b.e * SAFETY,
        q: form.q.e * SAFETY,
    }
}

static EMPTINESS: LazyLock<f64> = LazyLock::new(|| polynomial_bound(emptiness(&ONES)));
static DISCRIMINANT: LazyLock<f64> =
    LazyLock::new(|| polynomial_bound(crossing_discriminant(&ONES, &ONES)));
static CENTRE_GAP: LazyLock<f64> = LazyLock::new(|| polynomial_bound(centre_gap(&ONES, &ONES)));
static CROSSING_SIDE: LazyLock<RootBounds> =
    LazyLock::new(|| root_bounds(crossing_side_form(&ONES, &ONES, Branch::Plus, &ONES)));
static DIRECTION: LazyLock<RootBounds> =
    LazyLock::new(|| root_bounds(direction_form(&[1.0; 3], &ONES)));
static VERTEX: LazyLock<RootBounds> =
    LazyLock::new(|| root_bounds(vertex_form(&ONES, &ONES, &ONES)));

/// Whether every entry of every row has magnitude at most 1 (NaN fails).
#[inline]
fn within_one(rows: &[&[f64]]) -> bool {
    rows.iter().all(|r| r.iter().all(|x| x.abs() <= 1.0))
}

/// The sign of a root form evaluated in f64, when `bounds` certify it.
#[inline]
pub(super) fn root_form_sign(form: RootForm<Float>, bounds: &RootBounds) -> Option<Sign> {
    let (a, b, q) = (form.a.0, form.b.0, form.q.0);
    // Also false for NaN.
    if q.partial_cmp(&bounds.q) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let r = q.sqrt();
    let dr = (1.0 + 2.0 * U) * bounds.q / r + 1.01 * U * r;
    let p = b * r;
    let v = a + p;
    let error =
        bounds.a + bounds.b * r + (b.abs() + bounds.b) * dr + 1.01 * U * (p.abs() + v.abs());
    decide(v, error * (1.0 + 8.0 * U))
}

/// `|c|^2 - t^2` (see `cap_nonempty`).
#[inline]
pub(super) fn emptiness_sign(a: &Row) -> Option<Sign> {
    within_one(&[a]).then(|| decide(emptiness::<Float>(a).0, *EMPTINESS))?
}

/// The crossing discriminant `Q` (see `circles_meet`).
#[inline]
pub(super) fn discriminant_sign(a: &Row, b: &Row) -> Option<Sign> {
    within_one(&[a, b]).then(|| decide(crossing_discriminant::<Float>(a, b).0, *DISCRIMINANT))?
}

/// `t_a t_b - a . b` (see `caps_meet`).
#[inline]
pub(super) fn centre_gap_sign(a: &Row, b: &Row) -> Option<Sign> {
    within_one(&[a, b]).then(|| decide(centre_gap::<Float>(a, b).0, *CENTRE_GAP))?
}

/// The sides of caps `ks` of both crossings of circles `a` and `b` (see `crossing_sides`,
/// whose order the result has), from one evaluation of the terms of `a` and `b`: the same
/// operations as separate evaluations of `crossing_side_form`, so the same values and the
/// same bound (the branch only flips `b`, which leaves the bounds unchanged).
#[inline]
pub(super) fn crossing_sides_sign(a: &Row, b: &Row, ks: [&Row; 2]) -> [[Option<Sign>; 2]; 2] {
    if !within_one(&[a, b, ks[0], ks[1]]) {
        return [[None; 2]; 2];
    }
    let frame = crossing_frame::<Float>(a, b);
    ks.map(|k| BRANCHES.map(|branch| root_form_sign(frame.side(branch, k), &CROSSING_SIDE)))
}

/// `u . c - t |u|` (see `direction_in_cap`).
#[inline]
pub(super) fn direction_sign(u: &[f64; 3], a: &Row) -> Option<Sign> {
    if !within_one(&[u, a]) {
        return None;
    }
    root_form_sign(direction_form(u, a), &DIRECTION)
}

/// A Voronoi vertex against its cap (see `vertex_in_cap`).
#[inline]
pub(super) fn vertex_sign(i: &Row, before: &Row, after: &Row) -> Option<Sign> {
    if !within_one(&[i, before, after]) {
        return None;
    }
    root_form_sign(vertex_form(i, before, after), &VERTEX)
}

#[cfg(test)]
mod tests {
    use super::super::Exact;
    use super::*;

    /// A small seeded generator of floats in `[-1, 1)`.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn row(c: [f64; 3], r: f64) -> Row {
        let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let c = c.map(|x| (x / n).clamp(-1.0, 1.0));
        [c[0], c[1], c[2], r.cos()]
    }

    /// Row `b` at angle `theta` from row `a`'s centre, radius `r`.
    fn at_angle(a: &Row, theta: f64, r: f64, turn: f64) -> Row {
        let c = [a[0], a[1], a[2]];
        let w = [-c[1] + turn * c[2], c[0], -turn * c[0]];
        let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        row(
            [0, 1, 2].map(|k| c[k] * theta.cos() + w[k] / wn * theta.sin()),
            r,
        )
    }

    /// Near-degenerate triples: circles 0 and 1 nearly tangent, and the centre of a third
    /// cap (nearly) on circle 0; radii up to 1.4 rad, or of sizes from 1e-4 to 1 rad when
    /// `small`.
    fn near_degenerate(count: usize, small: bool) -> Vec<[Row; 3]> {
        let mut g = Lcg(99);
        (0..count)
            .map(|_| {
                let scale = if small {
                    10f64.powf(-4.0 * g.next().abs())
                } else {
                    2.0
                };
                let a = row(
                    [g.next(), g.next(), g.next() + 0.01],
                    scale * (0.2 + 0.5 * g.next().abs()),
                );
                let (ra, rb) = (a[3].acos(), scale * (0.2 + 0.5 * g.next().abs()));
                let b = at_angle(&a, ra + rb + scale * 1e-15 * g.next(), rb, g.next());
                let k = at_angle(&a, ra * (1.0 + 1e-16 * g.next()), 0.5 * scale, g.next());
                [a, b, k]
            })
            .collect()
    }

    /// A cap centred at `k`'s centre whose circle passes (up to rounding) through the `Plus`
    /// crossing of circles `a` and `b`.
    fn through_crossing(a: &Row, b: &Row, k: &Row) -> Row {
        let f = |r: &Row| [r[0], r[1], r[2]];
        let (ca, cb, ck) = (f(a), f(b), f(k));
        let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        let n = [
            ca[1] * cb[2] - ca[2] * cb[1],
            ca[2] * cb[0] - ca[0] * cb[2],
            ca[0] * cb[1] - ca[1] * cb[0],
        ];
        let (ab, dd) = (dot(ca, cb), dot(n, n));
        let alpha = a[3] - b[3] * ab;
        let beta = b[3] - a[3] * ab;
        let q = crossing_discriminant::<Float>(a, b).0.max(0.0).sqrt();
        let x = [0, 1, 2].map(|i| (alpha * ca[i] + beta * cb[i] + q * n[i]) / dd);
        [ck[0], ck[1], ck[2], dot(x, ck)]
    }

    /// Every answer of the f64 stage is the exact sign, on random and near-degenerate
    /// inputs, and the stage decides most generic inputs.
    #[test]
    fn float_stage_agrees_with_exact_stage() {
        let mut g = Lcg(7);
        let mut decided = 0;
        let mut cases = near_degenerate(3000, true);
        cases.extend(near_degenerate(3000, false));
        for _ in 0..3000 {
            cases.push(
                [0, 1, 2].map(|_| row([g.next(), g.next(), g.next() + 0.01], 0.7 * g.next().abs())),
            );
        }
        for [a, b, k] in &cases {
            if let Some(s) = discriminant_sign(a, b) {
                assert_eq!(s, crossing_discriminant::<Exact>(a, b).sign());
                decided += 1;
            }
            if let Some(s) = centre_gap_sign(a, b) {
                assert_eq!(s, centre_gap::<Exact>(a, b).sign());
            }
            if let Some(s) = emptiness_sign(a) {
                assert_eq!(s, emptiness::<Exact>(a).sign());
            }
            if crossing_discriminant::<Exact>(a, b).sign() == Sign::Positive {
                let sides = crossing_sides_sign(a, b, [k, b]);
                for (ks, k) in sides.iter().zip([k, b]) {
                    for (s, branch) in ks.iter().zip(BRANCHES) {
                        if let Some(s) = *s {
                            assert_eq!(s, crossing_side_form::<Exact>(a, b, branch, k).sign());
                        }
                    }
                }
            }
            let u = [k[0], k[1], k[2]];
            if let Some(s) = direction_sign(&u, a) {
                assert_eq!(s, direction_form::<Exact>(&u, a).sign());
            }
            if let Some(s) = vertex_sign(a, b, k) {
                assert_eq!(s, vertex_form::<Exact>(a, b, k).sign());
            }
        }
        assert!(
            decided >= 2900,
            "the f64 stage decides the generic cases ({decided})"
        );
    }

    /// The bounds are not slack beyond use: a hundred times smaller (the crossing side's a
    /// thousand times: it is a sum of more terms, whose worst cases rarely meet), the f64
    /// stage gives a wrong sign on some near-degenerate input.
    #[test]
    fn bounds_a_hundred_times_smaller_fail() {
        let cases = near_degenerate(20_000, false);
        let shrink = |b: &RootBounds, by: f64| RootBounds {
            a: b.a / by,
            b: b.b / by,
            q: b.q / by,
        };
        let mut wrong = [0; 3];
        for [a, b, k] in &cases {
            let exact = crossing_discriminant::<Exact>(a, b).sign();
            let q = crossing_discriminant::<Float>(a, b).0;
            if decide(q, *DISCRIMINANT / 100.0).is_some_and(|s| s != exact) {
                wrong[0] += 1;
            }
            if exact == Sign::Positive {
                let k = &through_crossing(a, b, k);
                let form = crossing_side_form::<Float>(a, b, Branch::Plus, k);
                let s = root_form_sign(form, &shrink(&CROSSING_SIDE, 1000.0));
                if s.is_some_and(|s| s != crossing_side_form::<Exact>(a, b, Branch::Plus, k).sign())
                {
                    wrong[1] += 1;
                }
            }
            // The crossing point of a, b is (nearly) on circle k: k's cap at the crossing.
            let u = [k[0], k[1], k[2]];
            let s = root_form_sign(direction_form(&u, a), &shrink(&DIRECTION, 100.0));
            if s.is_some_and(|s| s != direction_form::<Exact>(&u, a).sign()) {
                wrong[2] += 1;
            }
        }
        assert!(
            wrong.iter().all(|&w| w > 0),
            "wrong signs with shrunk bounds: {wrong:?}"
        );
    }
}
