//! Exact predicates on the circles of caps: do two caps meet, where do two circles cross, on
//! which side of a third cap a crossing lies, whether a direction or a Voronoi vertex lies in
//! a cap.
//!
//! A cap is exactly the set `{x in S^2 : x . c >= t}` for its f64 row `(c, t)`; `|c|` may
//! differ from 1 by a few ulps, so every formula uses `A = |c|^2` exactly instead of 1. The
//! quantities involved are polynomials in the input numbers, sometimes under one square root;
//! each predicate reduces to the sign of `a + b sqrt(q)` with polynomial `a, b, q` (`q >= 0`).
//!
//! Stages: the polynomials are written once, generic over [`Number`], and evaluated first on
//! [`Interval`]s (every operation rounded outwards with `next_down` / `next_up`, so the exact
//! value always lies in the interval); when the interval result straddles zero, they are
//! evaluated again on exact dyadic numbers (every f64 is `m 2^e`, products and sums of those
//! stay dyadic, so nothing is rounded) and the sign of `a + b sqrt(q)` is decided by comparing
//! `a^2` with `b^2 q`. Every exact evaluation counts as `other` in
//! [`exact_counts`](super::exact_counts). Ahead of the intervals, a plain f64 evaluation of
//! the same formulas with a constant error bound per formula decides most inputs
//! ([`float_filter`]).

mod float_filter;

use super::exact::Dyadic;
use super::{count_exact, Counter, Row, Sign};
use std::ops::{Add, Mul, Neg, Sub};

/// The arithmetic the circle formulas need: a ring with the f64 inputs embedded.
trait Number:
    Clone + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn from_f64(x: f64) -> Self;
}

/// A closed interval `[lo, hi]` certain to contain the exact value it stands for.
#[derive(Clone, Copy, Debug)]
struct Interval {
    lo: f64,
    hi: f64,
}

impl Number for Interval {
    fn from_f64(x: f64) -> Interval {
        Interval { lo: x, hi: x }
    }
}

impl Interval {
    /// Widen a rounded-to-nearest result by one ulp on each side: the exact result of an
    /// operation on the endpoints is within half an ulp (or 2^-1075 on underflow) of it.
    fn outward(lo: f64, hi: f64) -> Interval {
        Interval {
            lo: lo.next_down(),
            hi: hi.next_up(),
        }
    }

    /// The sign when the interval excludes zero.
    fn sign(self) -> Option<Sign> {
        if self.lo > 0.0 {
            Some(Sign::Positive)
        } else if self.hi < 0.0 {
            Some(Sign::Negative)
        } else {
            None
        }
    }

    /// An interval containing the square root of every non-negative value in `self`.
    fn sqrt(self) -> Interval {
        Interval {
            lo: self.lo.max(0.0).sqrt().next_down().max(0.0),
            hi: self.hi.max(0.0).sqrt().next_up(),
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        Interval::outward(self.lo + o.lo, self.hi + o.hi)
    }
}

impl Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        Interval::outward(self.lo - o.hi, self.hi - o.lo)
    }
}

impl Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::outward(lo, hi)
    }
}

/// An exact dyadic rational.
#[derive(Clone, Debug)]
struct Exact(Dyadic);

impl Number for Exact {
    fn from_f64(x: f64) -> Exact {
        Exact(Dyadic::from_f64(x))
    }
}

impl Exact {
    fn sign(&self) -> Sign {
        Sign::of(self.0.mantissa.cmp0() as i32)
    }
}

impl Add for Exact {
    type Output = Exact;
    fn add(self, o: Exact) -> Exact {
        Exact(self.0.add(&o.0))
    }
}

impl Sub for Exact {
    type Output = Exact;
    fn sub(self, o: Exact) -> Exact {
        self + (-o)
    }
}

impl Neg for Exact {
    type Output = Exact;
    fn neg(self) -> Exact {
        Exact(Dyadic {
            mantissa: -self.0.mantissa,
            exponent: self.0.exponent,
        })
    }
}

impl Mul for Exact {
    type Output = Exact;
    fn mul(self, o: Exact) -> Exact {
        Exact(self.0.mul(&o.0))
    }
}

type V3<N> = [N; 3];

fn vector<N: Number>(r: &Row) -> V3<N> {
    [0, 1, 2].map(|k| N::from_f64(r[k]))
}

fn dot<N: Number>(a: &V3<N>, b: &V3<N>) -> N {
    a[0].clone() * b[0].clone() + a[1].clone() * b[1].clone() + a[2].clone() * b[2].clone()
}

fn cross<N: Number>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [
        a[1].clone() * b[2].clone() - a[2].clone() * b[1].clone(),
        a[2].clone() * b[0].clone() - a[0].clone() * b[2].clone(),
        a[0].clone() * b[1].clone() - a[1].clone() * b[0].clone(),
    ]
}

fn scale<N: Number>(s: &N, a: &V3<N>) -> V3<N> {
    [0, 1, 2].map(|k| s.clone() * a[k].clone())
}

fn sub<N: Number>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [0, 1, 2].map(|k| a[k].clone() - b[k].clone())
}

/// `a + b sqrt(q)` with `q >= 0`, as three polynomials.
struct RootForm<N> {
    a: N,
    b: N,
    q: N,
}

impl RootForm<Interval> {
    fn sign(&self) -> Option<Sign> {
        (self.a + self.b * self.q.sqrt()).sign()
    }
}

impl RootForm<Exact> {
    fn sign(&self) -> Sign {
        let sa = self.a.sign();
        let sb = if self.q.sign() == Sign::Zero {
            Sign::Zero
        } else {
            self.b.sign()
        };
        if sb == Sign::Zero || sa == sb {
            return sa;
        }
        if sa == Sign::Zero {
            return sb;
        }
        // Opposite signs: the larger magnitude wins.
        let a2 = self.a.clone() * self.a.clone();
        let b2q = self.b.clone() * self.b.clone() * self.q.clone();
        match (a2 - b2q).sign() {
            Sign::Positive => sa,
            Sign::Negative => sb,
            Sign::Zero => Sign::Zero,
        }
    }
}

/// Run a formula on intervals, then exactly if the intervals cannot decide.
fn decide_root_form(
    interval: impl FnOnce() -> RootForm<Interval>,
    exact: impl FnOnce() -> RootForm<Exact>,
) -> Sign {
    if let Some(sign) = interval().sign() {
        return sign;
    }
    count_exact(Counter::Other);
    exact().sign()
}

/// Run a polynomial on intervals, then exactly if the interval cannot decide.
fn decide_polynomial(interval: impl FnOnce() -> Interval, exact: impl FnOnce() -> Exact) -> Sign {
    if let Some(sign) = interval().sign() {
        return sign;
    }
    count_exact(Counter::Other);
    exact().sign()
}

/// `|c|^2 - t^2`: non-negative iff the cap is non-empty (`Zero`: a single point).
fn emptiness<N: Number>(a: &Row) -> N {
    let c = vector::<N>(a);
    let t = N::from_f64(a[3]);
    dot(&c, &c) - t.clone() * t
}

/// `Q = (|a|^2 - t_a^2)(|b|^2 - t_b^2) - (t_a t_b - a . b)^2`: `Q >= 0` iff the two circles
/// meet (for non-empty caps). Also `Q = D - t_a^2 |b|^2 - t_b^2 |a|^2 + 2 t_a t_b a.b` with
/// `D = |a x b|^2`, the form used for the crossing points.
fn crossing_discriminant<N: Number>(a: &Row, b: &Row) -> N {
    let (ca, cb) = (vector::<N>(a), vector::<N>(b));
    let (ta, tb) = (N::from_f64(a[3]), N::from_f64(b[3]));
    let aa = dot(&ca, &ca);
    let bb = dot(&cb, &cb);
    let ab = dot(&ca, &cb);
    let s = ta.clone() * tb.clone() - ab;
    (aa - ta.clone() * ta) * (bb - tb.clone() * tb) - s.clone() * s
}

/// `t_a t_b - a . b`: `<= 0` iff the centres are at most the angle whose cosine is
/// `cos r_a cos r_b` apart (then the caps meet).
fn centre_gap<N: Number>(a: &Row, b: &Row) -> N {
    let (ca, cb) = (vector::<N>(a), vector::<N>(b));
    N::from_f64(a[3]) * N::from_f64(b[3]) - dot(&ca, &cb)
}

/// Whether the cap of row `a` is non-empty (`|c|^2 >= t^2`; a cap of radius 0 whose rounded
/// centre is shorter than 1 is empty). Exact.
pub fn cap_nonempty(a: &Row) -> bool {
    cap_extent(a) != Sign::Negative
}

/// `sign(|c|^2 - t^2)` for the row `a = (c, t)`, exactly: `Positive` = a cap of positive
/// radius, `Zero` = a single point, `Negative` = empty.
///
/// The f64 filter of [`cap_nonempty`] decides every cap whose radius is well above the
/// resolution limit (the value is then about `sin^2 r`). For a point's row, or a radius near
/// the limit, the value is a few ulps at most, often exactly zero, so no plain filter decides
/// it; it is summed exactly in f64 expansions instead, and only rows with entries below
/// `2^-480` (or above `2^480`) in magnitude go to the interval and dyadic stages.
pub fn cap_extent(a: &Row) -> Sign {
    float_filter::emptiness_sign(a)
        .or_else(|| super::expansion::emptiness_expansion(a))
        .unwrap_or_else(|| decide_polynomial(|| emptiness::<Interval>(a), || emptiness::<Exact>(a)))
}

/// `a x b` in one coordinate (`k`), the polynomial tested by [`same_direction`].
fn cross_component<N: Number>(a: &[f64; 3], b: &[f64; 3], k: usize) -> N {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    N::from_f64(a[i]) * N::from_f64(b[j]) - N::from_f64(a[j]) * N::from_f64(b[i])
}

/// `a . b`, the polynomial tested by [`same_direction`].
fn vector_dot<N: Number>(a: &[f64; 3], b: &[f64; 3]) -> N {
    let (a, b) = (
        [0, 1, 2].map(|k| N::from_f64(a[k])),
        [0, 1, 2].map(|k| N::from_f64(b[k])),
    );
    dot(&a, &b)
}

/// Whether the non-zero vectors `a` and `b` point in exactly the same direction
/// (`a x b = 0` and `a . b > 0`), exactly.
pub fn same_direction(a: &[f64; 3], b: &[f64; 3]) -> bool {
    (0..3).all(|k| {
        decide_polynomial(
            || cross_component::<Interval>(a, b, k),
            || cross_component::<Exact>(a, b, k),
        ) == Sign::Zero
    }) && decide_polynomial(
        || vector_dot::<Interval>(a, b),
        || vector_dot::<Exact>(a, b),
    ) == Sign::Positive
}

/// How the circles of caps `a` and `b` meet, exactly: `Positive` = they cross in two points,
/// `Zero` = they touch in one point (tangent caps, internally or externally), `Negative` =
/// they do not meet (disjoint caps, or one cap strictly inside the other).
///
/// Requires non-empty caps (see [`cap_nonempty`]). Symmetric in `a, b`; invariant under
/// positive scaling of either row. Identical circles (duplicate rows) give `Zero`.
pub fn circles_meet(a: &Row, b: &Row) -> Sign {
    float_filter::discriminant_sign(a, b).unwrap_or_else(|| {
        decide_polynomial(
            || crossing_discriminant::<Interval>(a, b),
            || crossing_discriminant::<Exact>(a, b),
        )
    })
}

/// Whether the closed caps of rows `a` and `b` have a common point, exactly. Tangent caps
/// meet; a cap inside another meets it; an empty cap meets nothing.
///
/// The caps of angular radii `r_a, r_b` and centre angle `theta` meet iff
/// `theta <= r_a + r_b`, i.e. `cos theta >= cos r_a cos r_b - sin r_a sin r_b`; in the row's
/// numbers: `t_a t_b - a.b <= sqrt((|a|^2 - t_a^2)(|b|^2 - t_b^2))`, which holds iff the left
/// side is `<= 0` or [`circles_meet`] is not `Negative`. Symmetric.
pub fn caps_meet(a: &Row, b: &Row) -> bool {
    if !cap_nonempty(a) || !cap_nonempty(b) {
        return false;
    }
    let gap = float_filter::centre_gap_sign(a, b).unwrap_or_else(|| {
        decide_polynomial(
            || centre_gap::<Interval>(a, b),
            || centre_gap::<Exact>(a, b),
        )
    });
    gap != Sign::Positive || circles_meet(a, b) != Sign::Negative
}

/// Which of the two crossing points of two circles.
///
/// For circles `a, b` with `D = |c_a x c_b|^2 > 0` the crossings are
/// `x = alpha c_a + beta c_b + lambda (c_a x c_b)` with `lambda = +- sqrt(Q) / D`
/// (see [`circles_meet`] for `Q`). `Plus` (`lambda >= 0`) is where circle `a`, run
/// counter-clockwise around its centre (seen from outside), enters the half-sphere
/// `{L_a >= L_b}` of the Laguerre bisector, `Minus` where it leaves it. The `Plus` point of
/// `(a, b)` is the `Minus` point of `(b, a)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Branch {
    Plus,
    Minus,
}

/// The terms of [`crossing_side_form`] that depend on circles `a` and `b` alone.
///
/// `D x = (t_a B - t_b d) c_a + (t_b A - t_a d) c_b + s sqrt(Q) (c_a x c_b)` with
/// `A = |c_a|^2`, `B = |c_b|^2`, `d = c_a . c_b`, `D = |c_a x c_b|^2`, `s = +-1`: `alpha` and
/// `beta` are the two coefficients, `n = c_a x c_b`.
struct CrossingFrame<N> {
    ca: V3<N>,
    cb: V3<N>,
    n: V3<N>,
    dd: N,
    alpha: N,
    beta: N,
    q: N,
}

fn crossing_frame<N: Number>(a: &Row, b: &Row) -> CrossingFrame<N> {
    let (ca, cb) = (vector::<N>(a), vector::<N>(b));
    let (ta, tb) = (N::from_f64(a[3]), N::from_f64(b[3]));
    let aa = dot(&ca, &ca);
    let bb = dot(&cb, &cb);
    let ab = dot(&ca, &cb);
    let n = cross(&ca, &cb);
    let dd = dot(&n, &n);
    let alpha = ta.clone() * bb.clone() - tb.clone() * ab.clone();
    let beta = tb.clone() * aa.clone() - ta.clone() * ab.clone();
    let q = dd.clone() - ta.clone() * ta.clone() * bb - tb.clone() * tb.clone() * aa
        + N::from_f64(2.0) * ta * tb * ab;
    CrossingFrame {
        ca,
        cb,
        n,
        dd,
        alpha,
        beta,
        q,
    }
}

impl<N: Number> CrossingFrame<N> {
    /// `D (x . c_k - t_k)` for the crossing `x` on `branch`, as `a + b sqrt(Q)`.
    fn side(&self, branch: Branch, k: &Row) -> RootForm<N> {
        let ck = vector::<N>(k);
        let tk = N::from_f64(k[3]);
        let e = self.alpha.clone() * dot(&self.ca, &ck) + self.beta.clone() * dot(&self.cb, &ck);
        let f = dot(&self.n, &ck);
        RootForm {
            a: e - self.dd.clone() * tk,
            b: match branch {
                Branch::Plus => f,
                Branch::Minus => -f,
            },
            q: self.q.clone(),
        }
    }
}

/// `D (x . c_k - t_k)` for the crossing `x` of circles `a, b` on `branch`, as `a + b sqrt(Q)`
/// (see [`CrossingFrame`]).
fn crossing_side_form<N: Number>(a: &Row, b: &Row, branch: Branch, k: &Row) -> RootForm<N> {
    crossing_frame(a, b).side(branch, k)
}

/// On which side of cap `k` the crossing point of circles `a` and `b` on `branch` lies:
/// `sign(x . c_k - t_k)`, `Positive` = strictly inside cap `k` (strictly nearer to `k` than
/// to `a` and `b`: `L_k(x) > 1 = L_a(x) = L_b(x)`), `Zero` = on circle `k`, `Negative` =
/// strictly outside. The crossing point is exact (a point of the unit sphere whose
/// coordinates involve `sqrt(Q)`). Returns `[k][branch]` for both caps of `ks` and both
/// crossings, `Branch::Minus` first, for about the cost of one: the terms of `a` and `b` are
/// shared.
///
/// Requires circles that meet ([`circles_meet`] not `Negative`) with non-parallel centres.
/// Swapping `a, b` together with the branch gives the same point and the same sign.
pub fn crossing_sides(a: &Row, b: &Row, ks: [&Row; 2]) -> [[Sign; 2]; 2] {
    let filtered = float_filter::crossing_sides_sign(a, b, ks);
    std::array::from_fn(|x| {
        std::array::from_fn(|y| {
            filtered[x][y].unwrap_or_else(|| {
                let (branch, k) = (BRANCHES[y], ks[x]);
                decide_root_form(
                    || crossing_side_form::<Interval>(a, b, branch, k),
                    || crossing_side_form::<Exact>(a, b, branch, k),
                )
            })
        })
    })
}

/// The order of the branches in the results of [`crossing_sides`].
pub const BRANCHES: [Branch; 2] = [Branch::Minus, Branch::Plus];

/// [`crossing_sides`] of one crossing against one cap.
#[cfg(test)]
pub fn crossing_side(a: &Row, b: &Row, branch: Branch, k: &Row) -> Sign {
    let y = usize::from(branch == BRANCHES[1]);
    crossing_sides(a, b, [k, k])[0][y]
}

/// `D ((c_a x c_k) . x)` for the crossing `x` of circles `a, b` on `branch`, as `a + b sqrt(Q)`.
///
/// With `D x = alpha c_a + beta c_b + s sqrt(Q) (c_a x c_b)` (see [`crossing_side_form`]), the
/// term along `c_a` vanishes, `(c_a x c_k) . c_b = det[c_a, c_k, c_b]`, and
/// `(c_a x c_k) . (c_a x c_b) = |c_a|^2 (c_k . c_b) - (c_a . c_k)(c_a . c_b)`.
fn crossing_turn_form<N: Number>(a: &Row, b: &Row, branch: Branch, k: &Row) -> RootForm<N> {
    let (ca, cb, ck) = (vector::<N>(a), vector::<N>(b), vector::<N>(k));
    let (ta, tb) = (N::from_f64(a[3]), N::from_f64(b[3]));
    let aa = dot(&ca, &ca);
    let bb = dot(&cb, &cb);
    let ab = dot(&ca, &cb);
    let ak = dot(&ca, &ck);
    let beta = tb.clone() * aa.clone() - ta.clone() * ab.clone();
    let w = cross(&ca, &ck);
    let along = aa.clone() * dot(&ck, &cb) - ak * ab.clone();
    let q = dot(&cross(&ca, &cb), &cross(&ca, &cb))
        - ta.clone() * ta.clone() * bb
        - tb.clone() * tb.clone() * aa
        + N::from_f64(2.0) * ta * tb * ab;
    RootForm {
        a: beta * dot(&w, &cb),
        b: match branch {
            Branch::Plus => along,
            Branch::Minus => -along,
        },
        q,
    }
}

/// On which side of the great circle through the centres of caps `a` and `k` the crossing
/// point `x` of circles `a` and `b` on `branch` lies: `sign((c_a x c_k) . x)`, exact.
/// `Positive` = the side of `c_a x c_k`, where the `Plus` crossing of `a, k` lies: going
/// counter-clockwise around `c_a`, circle `a` passes from the `Negative` side to the `Positive`
/// one at its point nearest to `c_k`.
///
/// Requires circles `a, b` that meet with non-parallel centres; `c_k` need not meet anything.
pub fn crossing_turn(a: &Row, b: &Row, branch: Branch, k: &Row) -> Sign {
    decide_root_form(
        || crossing_turn_form::<Interval>(a, b, branch, k),
        || crossing_turn_form::<Exact>(a, b, branch, k),
    )
}

/// `p + s sqrt(r)` with `p` and `s` in one square root `sqrt(q)` (`q, r >= 0`).
struct TwoRootForm<N> {
    p: RootForm<N>,
    s: RootForm<N>,
    r: N,
}

impl TwoRootForm<Interval> {
    fn sign(&self) -> Option<Sign> {
        let value = |f: &RootForm<Interval>| f.a + f.b * f.q.sqrt();
        (value(&self.p) + value(&self.s) * self.r.sqrt()).sign()
    }
}

impl TwoRootForm<Exact> {
    /// As [`RootForm::sign`], one level up: equal signs decide, else the sign of
    /// `p^2 - s^2 r`, again a root form in `sqrt(q)`, says which term is larger.
    fn sign(&self) -> Sign {
        let sp = self.p.sign();
        let ss = if self.r.sign() == Sign::Zero {
            Sign::Zero
        } else {
            self.s.sign()
        };
        if ss == Sign::Zero || sp == ss {
            return sp;
        }
        if sp == Sign::Zero {
            return ss;
        }
        let (p, s, q, r) = (&self.p, &self.s, &self.p.q, &self.r);
        let square =
            |f: &RootForm<Exact>| f.a.clone() * f.a.clone() + f.b.clone() * f.b.clone() * q.clone();
        let difference = RootForm {
            a: square(p) - square(s) * r.clone(),
            b: Exact::from_f64(2.0)
                * (p.a.clone() * p.b.clone() - s.a.clone() * s.b.clone() * r.clone()),
            q: q.clone(),
        };
        match difference.sign() {
            Sign::Positive => sp,
            Sign::Negative => ss,
            Sign::Zero => Sign::Zero,
        }
    }
}

/// `D_j D_k det[c_a, x, y]` for the `Plus` crossing `x` of circles `a, j` and the `Minus`
/// crossing `y` of circles `a, k`, as `p + s sqrt(Q_k)` with `p, s` in `sqrt(Q_j)`.
///
/// With `D_j x = alpha_j c_a + beta_j c_j + sqrt(Q_j) (c_a x c_j)` and `D_k y = alpha_k c_a +
/// beta_k c_k - sqrt(Q_k) (c_a x c_k)` (see [`crossing_side_form`]), the terms along `c_a`
/// vanish, and with `G = det[c_a, c_j, c_k]`, `H = |c_a|^2 (c_j . c_k) - (c_a . c_j)(c_a . c_k)`:
/// `det[c_a, c_j, c_a x c_k] = H`, `det[c_a, c_a x c_j, c_k] = -H` and
/// `det[c_a, c_a x c_j, c_a x c_k] = |c_a|^2 G`, so the value is
/// `beta_j beta_k G - beta_k H sqrt(Q_j) - (beta_j H + |c_a|^2 G sqrt(Q_j)) sqrt(Q_k)`.
fn crossing_order_form<N: Number>(a: &Row, j: &Row, k: &Row) -> TwoRootForm<N> {
    let (ca, cj, ck) = (vector::<N>(a), vector::<N>(j), vector::<N>(k));
    let (ta, tj, tk) = (N::from_f64(a[3]), N::from_f64(j[3]), N::from_f64(k[3]));
    let aa = dot(&ca, &ca);
    let aj = dot(&ca, &cj);
    let ak = dot(&ca, &ck);
    let beta_j = tj * aa.clone() - ta.clone() * aj.clone();
    let beta_k = tk * aa.clone() - ta * ak.clone();
    let g = dot(&ca, &cross(&cj, &ck));
    let h = aa.clone() * dot(&cj, &ck) - aj * ak;
    let (qj, qk) = (
        crossing_discriminant::<N>(a, j),
        crossing_discriminant::<N>(a, k),
    );
    TwoRootForm {
        p: RootForm {
            a: beta_j.clone() * beta_k.clone() * g.clone(),
            b: -(beta_k * h.clone()),
            q: qj.clone(),
        },
        s: RootForm {
            a: -(beta_j * h),
            b: -(aa * g),
            q: qj,
        },
        r: qk,
    }
}

/// The order along circle `a` of the `Plus` crossing `x` of circles `a, j` and the `Minus`
/// crossing `y` of circles `a, k`: `sign(det[c_a, x, y])`, exact. `Positive` = `y` comes less
/// than half a turn after `x`, counter-clockwise around `c_a` (seen from outside); `Negative` =
/// more than half a turn after it; `Zero` = the same point or antipodal on circle `a`.
///
/// Requires circles `a, j` and `a, k` that meet, with centres not parallel to `c_a`.
pub fn crossing_order(a: &Row, j: &Row, k: &Row) -> Sign {
    if let Some(sign) = crossing_order_form::<Interval>(a, j, k).sign() {
        return sign;
    }
    count_exact(Counter::Other);
    crossing_order_form::<Exact>(a, j, k).sign()
}

/// `u . c - t |u|` as a root form.
fn direction_form<N: Number>(u: &[f64; 3], a: &Row) -> RootForm<N> {
    let u = [0, 1, 2].map(|k| N::from_f64(u[k]));
    let c = vector::<N>(a);
    RootForm {
        a: dot(&u, &c),
        b: -N::from_f64(a[3]),
        q: dot(&u, &u),
    }
}

/// Whether direction `u` (any non-zero length; the point is `u / |u|` exactly) lies in the
/// closed cap of row `a`: `sign(u . c - t |u|)`, `Positive` = strictly inside, `Zero` = on the
/// circle, `Negative` = outside.
pub fn direction_in_cap(u: &[f64; 3], a: &Row) -> Sign {
    float_filter::direction_sign(u, a).unwrap_or_else(|| {
        decide_root_form(
            || direction_form::<Interval>(u, a),
            || direction_form::<Exact>(u, a),
        )
    })
}

/// The inward bisector normal of cell `i` against `j`: `t_j c_i - t_i c_j`, a positive
/// multiple of `P_i* - P_j*`.
fn inward_normal<N: Number>(i: &Row, j: &Row) -> V3<N> {
    let (ci, cj) = (vector::<N>(i), vector::<N>(j));
    sub(
        &scale(&N::from_f64(j[3]), &ci),
        &scale(&N::from_f64(i[3]), &cj),
    )
}

/// `v . c_i - t_i |v|` with `v = w_before x w_after`.
fn vertex_form<N: Number>(i: &Row, before: &Row, after: &Row) -> RootForm<N> {
    let v = cross(
        &inward_normal::<N>(i, before),
        &inward_normal::<N>(i, after),
    );
    let ci = vector::<N>(i);
    RootForm {
        a: dot(&v, &ci),
        b: -N::from_f64(i[3]),
        q: dot(&v, &v),
    }
}

/// Whether the Voronoi vertex of cell `i` between its edge with `before` and its next edge
/// (counter-clockwise) with `after` lies in cap `i`: `Positive` = strictly inside, `Zero` = on
/// circle `i`, `Negative` = outside.
///
/// The vertex is the direction `v = w_before x w_after`, `w_j = t_j c_i - t_i c_j` the inward
/// normal of the bisector (for a convex corner, the cross product of consecutive inward
/// normals points to the corner, not to its antipode). Requires `before` and `after` to be
/// consecutive neighbours of a non-empty cell `i`.
pub fn vertex_in_cap(i: &Row, before: &Row, after: &Row) -> Sign {
    float_filter::vertex_sign(i, before, after).unwrap_or_else(|| {
        decide_root_form(
            || vertex_form::<Interval>(i, before, after),
            || vertex_form::<Exact>(i, before, after),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(c: [f64; 3], r: f64) -> Row {
        let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        [c[0] / n, c[1] / n, c[2] / n, r.cos()]
    }

    #[test]
    fn meeting_caps() {
        let a: Row = [1.0, 0.0, 0.0, 0.5f64.cos()];
        let b: Row = [0.0, 1.0, 0.0, 1.1f64.cos()];
        assert!(caps_meet(&a, &b));
        assert_eq!(circles_meet(&a, &b), Sign::Positive);
        let small: Row = [0.0, 1.0, 0.0, 0.9];
        assert!(!caps_meet(&a, &small));
        // Concentric: inside, circles apart.
        let inner: Row = [1.0, 0.0, 0.0, 0.9];
        assert!(caps_meet(&a, &inner));
        assert_eq!(circles_meet(&a, &inner), Sign::Negative);
    }

    #[test]
    fn tangent_caps_meet_exactly() {
        // A point cap at (1, 0, 0) (|c| = 1 and t = 1 exactly) on the circle of cap b:
        // (1, 0, 0) . c_b = 0.6 = t_b exactly, whatever |c_b| is.
        let point: Row = [1.0, 0.0, 0.0, 1.0];
        let b: Row = [0.6, 0.8, 0.0, 0.6];
        assert!(cap_nonempty(&point));
        assert_eq!(circles_meet(&point, &b), Sign::Zero);
        assert!(caps_meet(&point, &b));
        assert_eq!(direction_in_cap(&[1.0, 0.0, 0.0], &b), Sign::Zero);
        // Moving the point cap off the circle by one ulp of t_b separates them.
        let b_off: Row = [0.6, 0.8, 0.0, 0.6f64.next_up()];
        assert!(!caps_meet(&point, &b_off));
        // A radius-0 cap whose centre is one ulp short of unit length is empty.
        let empty: Row = [1.0f64.next_down(), 0.0, 0.0, 1.0];
        assert!(!cap_nonempty(&empty));
        assert!(!caps_meet(&empty, &b));
    }

    #[test]
    fn crossing_points_enter_and_leave() {
        let a = row([1.0, 0.0, 0.0], 0.4);
        let b = row([1.0, 0.5, 0.0], 0.4);
        assert_eq!(circles_meet(&a, &b), Sign::Positive);
        // The crossings lie on both circles: on circle a, exactly; cap a itself is `Zero` side.
        for branch in [Branch::Plus, Branch::Minus] {
            assert_eq!(crossing_side(&a, &b, branch, &a), Sign::Zero);
            assert_eq!(crossing_side(&a, &b, branch, &b), Sign::Zero);
        }
        // A big cap around the midpoint contains both crossings.
        let big = row([1.0, 0.25, 0.0], 1.0);
        assert_eq!(crossing_side(&a, &b, Branch::Plus, &big), Sign::Positive);
        // Swapping the circles swaps the branches.
        let k = row([1.0, 0.2, 0.3], 0.33);
        assert_eq!(
            crossing_side(&a, &b, Branch::Plus, &k),
            crossing_side(&b, &a, Branch::Minus, &k)
        );
    }

    #[test]
    fn directions() {
        let a: Row = [0.0, 0.0, 1.0, 0.5];
        assert_eq!(direction_in_cap(&[0.0, 0.0, 2.0], &a), Sign::Positive);
        assert_eq!(direction_in_cap(&[1.0, 0.0, 0.0], &a), Sign::Negative);
        // 60 degrees from the pole: cos = 1/2 exactly in the exact stage (|u|^2 = 4).
        assert_eq!(
            direction_in_cap(&[3f64.sqrt(), 0.0, 1.0], &a),
            direction_form::<Exact>(&[3f64.sqrt(), 0.0, 1.0], &a).sign()
        );
    }

    /// Every sign the interval stage gives agrees with the exact stage, on random and on
    /// nearly tangent inputs (where the interval stage must often give up).
    #[test]
    fn interval_stage_agrees_with_exact_stage() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut undecided = 0;
        for case in 0..2000 {
            let mut rows: Vec<Row> = (0..3)
                .map(|_| row([next(), next(), next() + 0.01], 0.2 + 0.5 * next().abs()))
                .collect();
            if case % 2 == 1 {
                // Make circles 0 and 1 nearly tangent: cos(theta) = cos(r0 + r1) up to noise.
                let (r0, r1) = (rows[0][3].acos(), rows[1][3].acos());
                let theta = r0 + r1 + 1e-15 * next();
                let c = [rows[0][0], rows[0][1], rows[0][2]];
                let w = [-c[1], c[0], 0.0];
                let wn = (w[0] * w[0] + w[1] * w[1]).sqrt().max(1e-300);
                let b = [0, 1, 2].map(|k| c[k] * theta.cos() + w[k] / wn * theta.sin());
                rows[1] = row(b, r1);
            }
            let (a, b, k) = (&rows[0], &rows[1], &rows[2]);
            let q = crossing_discriminant::<Interval>(a, b).sign();
            let exact_q = crossing_discriminant::<Exact>(a, b).sign();
            match q {
                Some(sign) => assert_eq!(sign, exact_q),
                None => undecided += 1,
            }
            if exact_q == Sign::Positive {
                for branch in [Branch::Plus, Branch::Minus] {
                    if let Some(sign) = crossing_side_form::<Interval>(a, b, branch, k).sign() {
                        assert_eq!(sign, crossing_side_form::<Exact>(a, b, branch, k).sign());
                    }
                }
            }
            let u = [next(), next(), next()];
            if let Some(sign) = direction_form::<Interval>(&u, a).sign() {
                assert_eq!(sign, direction_form::<Exact>(&u, a).sign());
            }
        }
        assert!(undecided > 0, "near-tangent cases reach the exact stage");
    }

    /// The expansion stage of `cap_extent` agrees with the dyadic stage on the rows where no
    /// filter can decide: normalised centres with `t = 1` (often an ulp off unit length, or
    /// exactly unit), the same shortened by an ulp, and rows with tiny or huge entries.
    #[test]
    fn emptiness_expansion_agrees_with_exact_stage() {
        let mut state = 4242u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut seen = [0usize; 3];
        for case in 0..20_000 {
            let v = [next(), next(), next()];
            let c = crate::cap::normalise(v).expect("non-zero");
            let row: Row = match case % 5 {
                0 => [c[0], c[1], c[2], 1.0],
                1 => [c[0] * (1.0 - f64::EPSILON), c[1], c[2], 1.0],
                2 => [c[0], 0.0, 0.0, c[0].abs()],
                3 => [c[0] * 1e-150, c[1] * 1e-150, c[2] * 1e-150, 1e-150],
                _ => [c[0], c[1], c[2], next().abs()],
            };
            let exact = emptiness::<Exact>(&row).sign();
            seen[exact as usize] += 1;
            assert_eq!(cap_extent(&row), exact, "{row:?}");
            if let Some(sign) = super::super::expansion::emptiness_expansion(&row) {
                assert_eq!(sign, exact, "{row:?}");
            }
        }
        assert!(
            seen.iter().all(|&k| k > 1000),
            "every sign occurs: {seen:?}"
        );
        assert_eq!(
            super::super::expansion::emptiness_expansion(&[1e-200, 0.0, 0.0, 1e-200]),
            None
        );
    }

    /// Exact rational arithmetic on a second formulation of the circle predicates, derived
    /// without the polynomials above: the line where the planes of circles `a` and `b` meet,
    /// its point `p` nearest the origin (from the 2x2 Gram system) and the half-chord
    /// `lambda^2 = (1 - |p|^2) / |a x b|^2` along `a x b` (the crossings are `p +- lambda
    /// (a x b)`, on the sphere since `|p|^2 + lambda^2 |a x b|^2 = 1`); a cap contains a
    /// direction by the squared form of `u . c >= t |u|`.
    mod oracle {
        use super::super::Row;
        use crate::predicates::Sign;
        use num_rational::BigRational as Rational;
        use num_traits::{One, Signed, Zero};

        type Q3 = [Rational; 3];

        fn q(x: f64) -> Rational {
            Rational::from_float(x).expect("finite")
        }
        fn v(r: &Row) -> Q3 {
            [q(r[0]), q(r[1]), q(r[2])]
        }
        fn dot(a: &Q3, b: &Q3) -> Rational {
            (0..3).map(|k| &a[k] * &b[k]).sum()
        }
        fn cross(a: &Q3, b: &Q3) -> Q3 {
            [(1, 2), (2, 0), (0, 1)].map(|(i, j)| (&a[i] * &b[j]) - (&a[j] * &b[i]))
        }
        fn sign(x: &Rational) -> Sign {
            if x.is_negative() {
                Sign::Negative
            } else if x.is_zero() {
                Sign::Zero
            } else {
                Sign::Positive
            }
        }

        /// The nearest point `p` of the planes' common line and `lambda^2`, for non-parallel
        /// centres.
        fn chord(a: &Row, b: &Row) -> (Q3, Rational) {
            let (ca, cb) = (v(a), v(b));
            let (aa, bb, ab) = (dot(&ca, &ca), dot(&cb, &cb), dot(&ca, &cb));
            let det = (&aa * &bb) - (&ab * &ab);
            let (ta, tb) = (q(a[3]), q(b[3]));
            let alpha = ((&ta * &bb) - (&tb * &ab)) / &det;
            let beta = ((&tb * &aa) - (&ta * &ab)) / &det;
            let p = [0, 1, 2].map(|k| (&alpha * &ca[k]) + (&beta * &cb[k]));
            let n = cross(&ca, &cb);
            let lambda2 = (Rational::one() - dot(&p, &p)) / dot(&n, &n);
            (p, lambda2)
        }

        /// Whether the circles meet: `Positive` two points, `Zero` tangent, `Negative` none.
        pub fn circles_meet(a: &Row, b: &Row) -> Sign {
            sign(&chord(a, b).1)
        }

        /// `sign(x . c_k - t_k)` at the crossing on `branch` (`Plus`: along `+ a x b`).
        pub fn crossing_side(a: &Row, b: &Row, plus: bool, k: &Row) -> Sign {
            let (p, lambda2) = chord(a, b);
            let ck = v(k);
            let e = dot(&p, &ck) - q(k[3]);
            let f = dot(&cross(&v(a), &v(b)), &ck);
            let f = if plus { f } else { -f };
            // sign(e + sqrt(lambda2) f)
            let (se, sf) = (
                sign(&e),
                if lambda2.is_zero() {
                    Sign::Zero
                } else {
                    sign(&f)
                },
            );
            if sf == Sign::Zero || se == sf {
                return se;
            }
            if se == Sign::Zero {
                return sf;
            }
            match sign(&((&e * &e) - lambda2 * (&f * &f))) {
                Sign::Positive => se,
                Sign::Negative => sf,
                Sign::Zero => Sign::Zero,
            }
        }

        /// Whether direction `u` is in the cap of `a`.
        pub fn contains(u: &Q3, a: &Row) -> bool {
            let d = dot(u, &v(a));
            let t = q(a[3]);
            !d.is_negative() && (&d * &d) >= t.clone() * t * dot(u, u)
        }

        /// Whether the caps meet: their circles meet, or one contains the other's centre.
        pub fn caps_meet(a: &Row, b: &Row) -> bool {
            circles_meet(a, b) != Sign::Negative || contains(&v(a), b) || contains(&v(b), a)
        }

        /// Whether the vertex `w_before x w_after` of cell `i` is in cap `i`.
        pub fn vertex_in_cap(i: &Row, before: &Row, after: &Row) -> bool {
            let w = |j: &Row| {
                let (ci, cj) = (v(i), v(j));
                [0, 1, 2].map(|k| (&ci[k] * q(j[3])) - (&cj[k] * q(i[3])))
            };
            contains(&cross(&w(before), &w(after)), i)
        }
    }

    /// The predicates agree with the rational oracle on random caps, on nearly tangent pairs
    /// and on exactly tangent ones (a point cap on a circle).
    #[test]
    fn predicates_agree_with_the_chord_oracle() {
        let mut state = 777u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut signs = [0usize; 3];
        for case in 0..3000 {
            let mut rows: Vec<Row> = (0..4)
                .map(|_| row([next(), next(), next() + 0.01], 0.05 + 0.6 * next().abs()))
                .collect();
            if case % 2 == 1 {
                let (r0, r1) = (rows[0][3].acos(), rows[1][3].acos());
                let theta = r0 + r1 + 1e-15 * next();
                let c = [rows[0][0], rows[0][1], rows[0][2]];
                let w = [-c[1], c[0], 0.0];
                let wn = (w[0] * w[0] + w[1] * w[1]).sqrt().max(1e-300);
                let b = [0, 1, 2].map(|k| c[k] * theta.cos() + w[k] / wn * theta.sin());
                rows[1] = row(b, r1);
            }
            let (a, b, k) = (&rows[0], &rows[1], &rows[2]);
            let meet = oracle::circles_meet(a, b);
            signs[meet as usize] += 1;
            assert_eq!(circles_meet(a, b), meet, "case {case}");
            assert_eq!(caps_meet(a, b), oracle::caps_meet(a, b), "case {case}");
            if meet != Sign::Negative {
                for (branch, plus) in [(Branch::Plus, true), (Branch::Minus, false)] {
                    assert_eq!(
                        crossing_side(a, b, branch, k),
                        oracle::crossing_side(a, b, plus, k),
                        "case {case}"
                    );
                    // The crossing lies on both circles.
                    assert_eq!(oracle::crossing_side(a, b, plus, a), Sign::Zero);
                }
            }
            let vertex = vertex_in_cap(a, b, &rows[3]) != Sign::Negative;
            assert_eq!(vertex, oracle::vertex_in_cap(a, b, &rows[3]), "case {case}");
        }
        assert!(
            signs[0] > 100 && signs[2] > 100,
            "both outcomes are exercised: {signs:?}"
        );
        // Exact tangency: a point cap on a circle (0.6^2 + 0.8^2 = 1 exactly in rationals is
        // false in f64, so the circle's own row decides).
        let point: Row = [1.0, 0.0, 0.0, 1.0];
        let b: Row = [0.6, 0.8, 0.0, 0.6];
        assert_eq!(oracle::circles_meet(&point, &b), Sign::Zero);
        assert_eq!(circles_meet(&point, &b), Sign::Zero);
        assert!(caps_meet(&point, &b) && oracle::caps_meet(&point, &b));
    }
}
