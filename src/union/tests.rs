//! The error bounds of [`crossing_point`] and [`Circle::angle`] against an independent oracle:
//! the exact crossing of the same f64 rows, `x = (alpha c_a + beta c_b +- sqrt(Q) c_a x c_b) / D`
//! (another formula than the one under test), in fixed point with 2400 fraction bits on big
//! integers, over adversarial families. Every measured error must be within its bound, and
//! some must exceed a hundredth of it (a bound far too loose would hide nothing, one far too
//! tight fails).

use super::*;
use crate::cap::{Cap, RadiusUnit};
use crate::predicates::{crossing_order, crossing_side};
use num_bigint::BigInt;
use num_traits::{ToPrimitive, Zero};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fraction bits of the fixed-point oracle.
const BITS: u64 = 2400;

/// `value 2^-BITS`.
#[derive(Clone, Debug)]
struct Fixed(BigInt);

impl Fixed {
    fn of(x: f64) -> Fixed {
        if x == 0.0 {
            return Fixed(BigInt::zero());
        }
        let bits = x.abs().to_bits();
        let (exponent, fraction) = ((bits >> 52) as i64, bits & ((1 << 52) - 1));
        let (mantissa, power) = if exponent == 0 {
            (fraction, -1074)
        } else {
            (fraction | (1 << 52), exponent - 1075)
        };
        let value = BigInt::from(mantissa) << ((power + BITS as i64) as u64);
        Fixed(if x < 0.0 { -value } else { value })
    }
    fn add(&self, o: &Fixed) -> Fixed {
        Fixed(&self.0 + &o.0)
    }
    fn sub(&self, o: &Fixed) -> Fixed {
        Fixed(&self.0 - &o.0)
    }
    fn mul(&self, o: &Fixed) -> Fixed {
        Fixed((&self.0 * &o.0) >> BITS)
    }
    fn div(&self, o: &Fixed) -> Fixed {
        Fixed((&self.0 << BITS) / &o.0)
    }
    fn sqrt(&self) -> Fixed {
        assert!(
            self.0 >= BigInt::zero(),
            "oracle: root of a negative number"
        );
        Fixed((&self.0 << BITS).sqrt())
    }
    fn to_f64(&self) -> f64 {
        let bits = self.0.bits();
        let shift = bits.saturating_sub(64);
        let top = (&self.0 >> shift).to_f64().expect("64 bits fit");
        let mut power = shift as i64 - BITS as i64;
        let mut value = top;
        while power != 0 {
            let step = power.clamp(-1000, 1000);
            value *= 2f64.powi(step as i32);
            power -= step;
        }
        value
    }
}

type FV = [Fixed; 3];

fn fv(x: &V3) -> FV {
    [0, 1, 2].map(|k| Fixed::of(x[k]))
}
fn fdot(a: &FV, b: &FV) -> Fixed {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}
fn fcross(a: &FV, b: &FV) -> FV {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}
fn fscale(s: &Fixed, a: &FV) -> FV {
    [0, 1, 2].map(|k| s.mul(&a[k]))
}
fn fsub(a: &FV, b: &FV) -> FV {
    [0, 1, 2].map(|k| a[k].sub(&b[k]))
}

/// The exact crossing of circles `a, b` on `branch` and `a`'s exact unit centre.
fn oracle_crossing(a: &Row, b: &Row, branch: Branch) -> (FV, FV) {
    let (ca, cb) = (fv(&centre(a)), fv(&centre(b)));
    let (ta, tb) = (Fixed::of(a[3]), Fixed::of(b[3]));
    let (aa, bb, ab) = (fdot(&ca, &ca), fdot(&cb, &cb), fdot(&ca, &cb));
    let n = fcross(&ca, &cb);
    let dd = fdot(&n, &n);
    let alpha = ta.mul(&bb).sub(&tb.mul(&ab));
    let beta = tb.mul(&aa).sub(&ta.mul(&ab));
    let two = Fixed::of(2.0);
    let q = dd
        .sub(&ta.mul(&ta).mul(&bb))
        .sub(&tb.mul(&tb).mul(&aa))
        .add(&two.mul(&ta).mul(&tb).mul(&ab));
    let root = q.sqrt();
    let root = if branch == Branch::Plus {
        root
    } else {
        Fixed(-root.0)
    };
    let x = [0, 1, 2].map(|k| {
        alpha
            .mul(&ca[k])
            .add(&beta.mul(&cb[k]))
            .add(&root.mul(&n[k]))
            .div(&dd)
    });
    let norm = aa.sqrt();
    let o = [0, 1, 2].map(|k| ca[k].div(&norm));
    (x, o)
}

/// The angle, counter-clockwise around the unit `o`, from `p` to `q`, in `(-pi, pi]`.
fn oracle_turn(o: &FV, p: &FV, q: &FV) -> f64 {
    let radial = |x: &FV| fsub(x, &fscale(&fdot(x, o), o));
    let (p, q) = (radial(p), radial(q));
    let sine = fdot(o, &fcross(&p, &q)).to_f64();
    let cosine = fdot(&p, &q).to_f64();
    sine.atan2(cosine)
}

/// Measured errors against bounds: the largest ratio, and how many cases.
#[derive(Default)]
struct Tally {
    worst: f64,
    worst_case: String,
    cases: usize,
    /// Arcs inside the window whose exact decision was checked.
    decided: usize,
    /// Of those, the nearly full ones.
    full: usize,
}

impl Tally {
    /// Some case came within a factor 100 of its bound: the bound is not far looser than the
    /// errors it covers (and the cases reach the hard region).
    fn assert_bound_is_nearly_reached(&self) {
        assert!(
            self.worst > 0.01,
            "no case within a factor 100 of the bound ({}): {}",
            self.worst,
            self.worst_case
        );
    }

    fn add(&mut self, measured: f64, bound: f64, case: impl FnOnce() -> String) {
        assert!(
            measured <= bound,
            "measured error {measured:e} beyond the bound {bound:e}: {}",
            case()
        );
        self.cases += 1;
        if measured / bound > self.worst {
            self.worst = measured / bound;
            self.worst_case = case();
        }
    }
}

/// Check one crossing's point against the oracle (both ways round).
fn check_crossing(a: &Row, b: &Row, tally: &mut Tally) {
    if circles_meet(a, b) != Sign::Positive {
        return;
    }
    for (a, b) in [(a, b), (b, a)] {
        let circle = Circle::of(a);
        for branch in [Branch::Plus, Branch::Minus] {
            let (x, error) = crossing_point(&circle, a, b, branch);
            let (exact, o) = oracle_crossing(a, b, branch);
            let measured = oracle_turn(&o, &fv(&x), &exact).abs();
            let bound = error + circle.point_slack();
            tally.add(measured, bound, || format!("{a:?} {b:?} {branch:?}"));
        }
    }
}

/// Check the computed angle from the `Plus` crossing of `a, j` to the `Minus` crossing of
/// `a, k` against the oracle, modulo `2 pi`.
fn check_arc(a: &Row, j: &Row, k: &Row, tally: &mut Tally) {
    if circles_meet(a, j) != Sign::Positive || circles_meet(a, k) != Sign::Positive {
        return;
    }
    let circle = Circle::of(a);
    let (x, ex) = crossing_point(&circle, a, j, Branch::Plus);
    let (e, ee) = crossing_point(&circle, a, k, Branch::Minus);
    let computed = circle.angle(&x, &e);
    let (exact_x, o) = oracle_crossing(a, j, Branch::Plus);
    let (exact_e, _) = oracle_crossing(a, k, Branch::Minus);
    let exact = oracle_turn(&o, &exact_x, &exact_e);
    let mut difference = (computed - exact).rem_euclid(TAU);
    if difference > PI {
        difference = TAU - difference;
    }
    let bound = ex + ee + 2.0 * circle.point_slack();
    tally.add(difference, bound, || format!("{a:?} {j:?} {k:?}"));
    // Inside the window, the exact decision of `arc_angle` (for an exit outside cap `k`, as
    // in a cell) says the side the oracle says.
    check_order(a, j, k, exact);
    let ambiguous = computed <= bound || computed >= TAU - bound;
    if ambiguous && crossing_side(a, j, Branch::Plus, k) != Sign::Positive {
        assert_eq!(
            nearly_full(a, j, k),
            exact < 0.0,
            "exact angle {exact:e}, computed {computed:e}: {a:?} {j:?} {k:?}"
        );
        tally.decided += 1;
        tally.full += usize::from(exact < 0.0);
    }
}

/// `crossing_order` against the sign of the oracle's angle `exact` (in `(-pi, pi]`) from the
/// `Plus` crossing of `a, j` to the `Minus` crossing of `a, k`, where that sign is clear of
/// the oracle's own error.
fn check_order(a: &Row, j: &Row, k: &Row, exact: f64) -> bool {
    let clear = exact.abs() > 1e-300 && PI - exact.abs() > 1e-300;
    if clear {
        let expected = if exact > 0.0 {
            Sign::Positive
        } else {
            Sign::Negative
        };
        assert_eq!(
            crossing_order(a, j, k),
            expected,
            "exact angle {exact:e}: {a:?} {j:?} {k:?}"
        );
    }
    clear
}

fn unit(rng: &mut ChaCha8Rng) -> V3 {
    loop {
        let v = V3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    }
}

/// The direction at angle `theta` from unit `c` in the direction of the unit angle `phi`
/// of a random frame `(e1, e2)` orthogonal to `c`.
fn around(c: &V3, e1: &V3, phi: f64, theta: f64) -> V3 {
    let e2 = c.cross(e1);
    let w = e1 * phi.cos() + e2 * phi.sin();
    c * theta.cos() + w * theta.sin()
}

fn frame(c: &V3, rng: &mut ChaCha8Rng) -> V3 {
    let w = unit(rng);
    (w - c * c.dot(&w)).normalize()
}

fn row(c: &V3, r: f64) -> Row {
    Cap::from_vector([c[0], c[1], c[2]], r, RadiusUnit::Radians)
        .expect("valid cap")
        .plane()
}

const RADII: [f64; 8] = [1.2e-8, 1e-7, 1e-5, 1e-3, 0.1, 1.0, 1.5, FRAC_PI_2 - 8e-10];

#[test]
fn crossings_of_nearly_tangent_circles_are_within_their_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(94);
    let mut tally = Tally::default();
    for &ra in &RADII {
        for &rb in &RADII {
            for exponent in 3..=15 {
                let delta = 10f64.powi(-exponent) * ra.min(rb);
                let c = unit(&mut rng);
                let e1 = frame(&c, &mut rng);
                // Externally and internally nearly tangent, and a generic crossing.
                for d in [ra + rb - delta, (ra - rb).abs() + delta, 0.5 * (ra + rb)] {
                    if !(d > 0.0 && d < PI) {
                        continue;
                    }
                    let other = around(&c, &e1, 0.0, d);
                    check_crossing(&row(&c, ra), &row(&other, rb), &mut tally);
                }
            }
        }
    }
    assert!(tally.cases > 1000, "{} cases", tally.cases);
    tally.assert_bound_is_nearly_reached();
}

#[test]
fn arcs_between_nearly_concurrent_crossings_are_within_their_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(49);
    let mut tally = Tally::default();
    for &ra in &RADII {
        for &rj in &RADII {
            for exponent in 0..=16 {
                let c = unit(&mut rng);
                let e1 = frame(&c, &mut rng);
                // Circle j passes through the point at angle 0 of circle a, circle k
                // through a point `gap` further along it (or before it), both at a random slant.
                let gap = 10f64.powi(-exponent) * if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                let rk = RADII[rng.gen_range(0..RADII.len())];
                let through = |phi: f64, r: f64, rng: &mut ChaCha8Rng| {
                    let p = around(&c, &e1, phi, ra);
                    let f = frame(&p, rng);
                    row(&around(&p, &f, 0.0, r), r)
                };
                let (j, k) = (through(0.0, rj, &mut rng), through(gap, rk, &mut rng));
                check_arc(&row(&c, ra), &j, &k, &mut tally);
                check_arc(&row(&c, ra), &k, &j, &mut tally);
            }
        }
    }
    assert!(tally.cases > 500, "{} cases", tally.cases);
    // Both kinds of arcs inside the window, nearly nothing and nearly a full turn, were decided.
    assert!(
        tally.full > 0 && tally.full < tally.decided,
        "{} of {} decided arcs nearly full",
        tally.full,
        tally.decided
    );
    tally.assert_bound_is_nearly_reached();
}

/// A circle far below the resolution limit, `|c|^2 - t^2 = 2^-94` exactly (radius about 7e-15
/// rad), crossed by circles through points of it: the computed crossings carry errors of the
/// order of the circle itself, so `arc_angle` cannot use the window argument and decides the
/// side of pi by `crossing_order` alone. Its sign must be the oracle's on every arc, in every
/// axis-aligned frame (permutations and reflections keep the rows exact).
#[test]
fn crossings_on_a_circle_below_the_resolution_limit_are_ordered_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(407);
    let t = 1.0f64.next_down();
    let base: Row = [t, f64::from_bits((1023 - 47) << 52), 0.0, t];
    let (mut checked, mut large_slack, mut negative, mut exact_stage) = (0, 0, 0, 0);
    for permutation in [[0, 1, 2], [1, 2, 0], [2, 0, 1]] {
        for flip in [1.0, -1.0] {
            let mut a = [0.0; 4];
            for (k, &p) in permutation.iter().enumerate() {
                a[p] = base[k];
            }
            a[permutation[0]] *= flip;
            a[3] = t;
            let circle = Circle::of(&a);
            large_slack += usize::from(2.0 * circle.point_slack() >= FRAC_PI_4);
            let o = circle.axis;
            let e1 = frame(&o, &mut rng);
            let through = |phi: f64, rng: &mut ChaCha8Rng| {
                let p = around(&o, &e1, phi, circle.sin_r.asin());
                let r = RADII[rng.gen_range(1..RADII.len())];
                row(&around(&p, &frame(&p, rng), 0.0, r), r)
            };
            for _ in 0..40 {
                let j = through(rng.gen_range(0.0..TAU), &mut rng);
                let k = through(rng.gen_range(0.0..TAU), &mut rng);
                if circles_meet(&a, &j) != Sign::Positive || circles_meet(&a, &k) != Sign::Positive
                {
                    continue;
                }
                let (exact_x, o) = oracle_crossing(&a, &j, Branch::Plus);
                let (exact_e, _) = oracle_crossing(&a, &k, Branch::Minus);
                let exact = oracle_turn(&o, &exact_x, &exact_e);
                let (clear, counts) = crate::predicates::counted(|| check_order(&a, &j, &k, exact));
                if clear {
                    checked += 1;
                    negative += usize::from(exact < 0.0);
                    exact_stage += usize::from(counts.other > 0);
                }
            }
        }
    }
    assert_eq!(
        large_slack, 6,
        "the circle is below the window argument's reach"
    );
    assert!(
        checked > 100 && negative > 10 && negative < checked - 10,
        "{checked} arcs checked, {negative} of them more than half a turn"
    );
    // The interval stage cannot decide them all: the exact stage was checked too.
    assert!(exact_stage > 0, "no arc reached the exact stage");
}
