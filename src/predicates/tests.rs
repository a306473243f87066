//! Adversarial tests of every predicate against an independent exact evaluation.
//!
//! The expected signs are computed here afresh with `num_rational::BigRational` whatever the
//! exact backend (each finite f64 converted
//! exactly): determinants by the Leibniz sum over permutations, linear dependence by Gaussian
//! elimination, proportionality through one explicit factor, the interior reference point by
//! rational division. The module's exact stage (Laplace expansion on dyadic integers) is not
//! reused, so the two cannot share a mistake.
//!
//! Every checked call also asserts the two-stage contract: a filter that answers gives the exact
//! sign, and the per-thread exact counter grows by one exactly when the filter abstains.
//! Random inputs come from fixed seeds.

use super::orient::{
    exact_normal, numerator_normal_terms, orient4_exact, orient4_filter, orient4_translated,
    orient4_translated_terms,
};
use super::proximity::{compare_proximity_exact, compare_proximity_filter};
use super::*;
use num_rational::BigRational as Rational;
use num_traits::{Signed, Zero};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod orient;
mod proximity;

// ------------------------------------------------------------------------------------------
// Independent reference evaluation.

fn rational(x: f64) -> Rational {
    Rational::from_float(x).expect("bug: a test input is not finite")
}

fn sign_of(x: &Rational) -> Sign {
    if x.is_negative() {
        Sign::Negative
    } else if x.is_zero() {
        Sign::Zero
    } else {
        Sign::Positive
    }
}

/// Every permutation of `0..n`, with `true` for the odd ones.
fn permutations(n: usize) -> Vec<(Vec<usize>, bool)> {
    fn extend(n: usize, current: &mut Vec<usize>, out: &mut Vec<(Vec<usize>, bool)>) {
        if current.len() == n {
            let inversions = (0..n)
                .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
                .filter(|&(i, j)| current[i] > current[j])
                .count();
            out.push((current.clone(), inversions % 2 == 1));
            return;
        }
        for k in 0..n {
            if !current.contains(&k) {
                current.push(k);
                extend(n, current, out);
                current.pop();
            }
        }
    }
    let mut out = Vec::new();
    extend(n, &mut Vec::new(), &mut out);
    out
}

/// Determinant by the Leibniz formula: the sum over permutations of signed products.
fn leibniz(matrix: &[Vec<Rational>]) -> Rational {
    let mut sum = Rational::zero();
    for (permutation, odd) in permutations(matrix.len()) {
        let mut term = Rational::from_integer(1.into());
        for (i, &j) in permutation.iter().enumerate() {
            term *= &matrix[i][j];
        }
        if odd {
            sum -= term;
        } else {
            sum += term;
        }
    }
    sum
}

fn rational_rows(rows: &[&Row]) -> Vec<Vec<Rational>> {
    rows.iter()
        .map(|row| row.iter().map(|&x| rational(x)).collect())
        .collect()
}

fn expected_orient4(a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
    sign_of(&leibniz(&rational_rows(&[a, b, c, d])))
}

/// Rank of rational rows by Gaussian elimination.
fn rank(mut rows: Vec<Vec<Rational>>) -> usize {
    let columns = rows.first().map_or(0, Vec::len);
    let mut rank = 0;
    for column in 0..columns {
        let Some(pivot) = (rank..rows.len()).find(|&i| !rows[i][column].is_zero()) else {
            continue;
        };
        rows.swap(rank, pivot);
        let (upper, lower) = rows.split_at_mut(rank + 1);
        let pivot_row = &upper[rank];
        for row in lower {
            let factor = &row[column] / &pivot_row[column];
            for (entry, p) in row.iter_mut().zip(pivot_row).skip(column) {
                *entry -= &factor * p;
            }
        }
        rank += 1;
    }
    rank
}

fn expected_minors_vanish(a: &Row, b: &Row, c: &Row) -> bool {
    rank(rational_rows(&[a, b, c])) < 3
}

/// `sign det [a; b; v; d]` with `v = sum_k h_k / h_k3` in exact rational arithmetic.
fn expected_reference_orient(reference: &[Row; 4], a: &Row, b: &Row, d: &Row) -> Sign {
    let mut v = vec![Rational::zero(); 4];
    for row in reference {
        let t = rational(row[3]);
        for (j, vj) in v.iter_mut().enumerate() {
            *vj += &rational(row[j]) / &t;
        }
    }
    let mut matrix = rational_rows(&[a, b, a, d]);
    matrix[2] = v;
    sign_of(&leibniz(&matrix))
}

fn expected_proximity(u: &[f64; 3], a: &Row, b: &Row) -> Sign {
    let dot = |r: &Row| {
        (0..3).fold(Rational::zero(), |s, k| {
            s + &rational(u[k]) * &rational(r[k])
        })
    };
    sign_of(&(dot(a) * rational(b[3]) - dot(b) * rational(a[3])))
}

/// `a = lambda b` for some rational `lambda > 0` (false when `b` is zero).
fn expected_proportional(a: &Row, b: &Row) -> bool {
    let Some(j) = (0..4).find(|&j| b[j] != 0.0) else {
        return false;
    };
    let lambda = rational(a[j]) / rational(b[j]);
    lambda.is_positive() && (0..4).all(|k| rational(a[k]) == &lambda * &rational(b[k]))
}

// ------------------------------------------------------------------------------------------
// Checked calls: reference, filter, exact stage, public predicate and counter together.

fn within_two(rows: &[&Row]) -> bool {
    rows.iter().all(|row| row.iter().all(|x| x.abs() <= 2.0))
}

fn counts_of(counter: Counter, fallback: bool) -> ExactCounts {
    let n = u64::from(fallback);
    let mut counts = ExactCounts::default();
    match counter {
        Counter::Orient4 => counts.orient4 = n,
        Counter::Reference => counts.reference = n,
        Counter::Proximity => counts.proximity = n,
        Counter::Other => counts.other = n,
    }
    counts
}

/// Checks `orient4` (and, for rows within the contract, `Orient4Cache`) on one input.
fn check_orient4(case: &str, a: &Row, b: &Row, c: &Row, d: &Row) -> Sign {
    let expected = expected_orient4(a, b, c, d);
    let rows = [a, b, c, d];
    let filter = orient4_filter(a, b, c, d);
    if let Some(sign) = filter {
        assert_eq!(
            sign, expected,
            "{case}: orient4_filter WRONG SIGN on {rows:?}"
        );
    }
    let translated = orient4_translated(a, b, c, d);
    if let Some(sign) = translated {
        assert_eq!(
            sign, expected,
            "{case}: orient4_translated WRONG SIGN on {rows:?}"
        );
    }
    let filter = filter.or(translated);
    assert_eq!(
        orient4_exact(a, b, c, d),
        expected,
        "{case}: orient4_exact on {rows:?}"
    );
    let before = exact_counts();
    let sign = orient4(a, b, c, d);
    let counted = exact_counts().since(&before);
    assert_eq!(sign, expected, "{case}: orient4 on {rows:?}");
    assert_eq!(
        counted,
        counts_of(Counter::Orient4, filter.is_none()),
        "{case}: count {rows:?}"
    );

    if within_two(&rows) {
        let cache = Orient4Cache::new(a, b, c);
        let cache_filter = cache.orient4_filter(d);
        if let Some(sign) = cache_filter {
            assert_eq!(
                sign, expected,
                "{case}: Orient4Cache filter WRONG SIGN on {rows:?}"
            );
        }
        let before = exact_counts();
        let sign = cache.orient4(a, b, c, d);
        let counted = exact_counts().since(&before);
        assert_eq!(sign, expected, "{case}: Orient4Cache::orient4 on {rows:?}");
        let fallback = cache_filter.is_none() && filter.is_none();
        assert_eq!(
            counted,
            counts_of(Counter::Orient4, fallback),
            "{case}: cache count"
        );
    }
    expected
}

/// `check_orient4` on all 24 argument orders: odd permutations reverse the sign.
fn check_orient4_permutations(case: &str, rows: [Row; 4]) -> Sign {
    let expected = check_orient4(case, &rows[0], &rows[1], &rows[2], &rows[3]);
    for (p, odd) in permutations(4) {
        let sign = check_orient4(case, &rows[p[0]], &rows[p[1]], &rows[p[2]], &rows[p[3]]);
        let parity = if odd { expected.reversed() } else { expected };
        assert_eq!(sign, parity, "{case}: antisymmetry under {p:?} on {rows:?}");
    }
    expected
}

/// `row * factor` when that product is exact (multiplying back restores every entry).
fn scaled_exactly(row: &Row, factor: f64) -> Option<Row> {
    let scaled = row.map(|x| x * factor);
    (scaled
        .iter()
        .zip(row)
        .all(|(s, x)| s / factor == *x && s.is_finite()))
    .then_some(scaled)
}

/// Positive powers of two: `2^-1, 2^-3, 2^-20, 2^-60`.
const POWER_SCALES: [f64; 4] = [0.5, 0.125, 1.0 / 1048576.0, 1.0 / 1152921504606846976.0];

/// `check_orient4` with each row scaled in turn by positive powers of two: the sign must not
/// change.
fn check_orient4_scaling(case: &str, rows: [Row; 4]) -> Sign {
    let expected = check_orient4(case, &rows[0], &rows[1], &rows[2], &rows[3]);
    for i in 0..4 {
        for factor in POWER_SCALES {
            if let Some(scaled) = scaled_exactly(&rows[i], factor) {
                let mut r = rows;
                r[i] = scaled;
                let sign = check_orient4(case, &r[0], &r[1], &r[2], &r[3]);
                assert_eq!(
                    sign, expected,
                    "{case}: row {i} scaled by {factor} on {rows:?}"
                );
            }
        }
    }
    expected
}

/// `check_orient4` on every one-ulp perturbation (up and down) of every entry.
fn check_orient4_ulp_neighbours(case: &str, rows: [Row; 4]) {
    for i in 0..4 {
        for j in 0..4 {
            for moved in [rows[i][j].next_up(), rows[i][j].next_down()] {
                let mut r = rows;
                r[i][j] = moved;
                check_orient4(case, &r[0], &r[1], &r[2], &r[3]);
            }
        }
    }
}

fn check_minors(case: &str, a: &Row, b: &Row, c: &Row) -> bool {
    let expected = expected_minors_vanish(a, b, c);
    let before = exact_counts();
    let got = orient3_minors_vanish(a, b, c);
    let counted = exact_counts().since(&before);
    assert_eq!(
        got,
        expected,
        "{case}: orient3_minors_vanish on {:?}",
        [a, b, c]
    );
    // `true` can only come from the exact stage; the filter may rule out `true` alone.
    assert!(
        counted == counts_of(Counter::Other, true)
            || (!expected && counted == ExactCounts::default()),
        "{case}: orient3_minors_vanish counted {counted:?} on {:?}",
        [a, b, c]
    );
    for (p, _) in permutations(3) {
        let rows = [a, b, c];
        let permuted = orient3_minors_vanish(rows[p[0]], rows[p[1]], rows[p[2]]);
        assert_eq!(permuted, expected, "{case}: minors under {p:?} on {rows:?}");
    }
    expected
}

fn check_reference(case: &str, reference: &[Row; 4], a: &Row, b: &Row, d: &Row) -> Sign {
    let interior = InteriorReference::new(*reference);
    let expected = expected_reference_orient(reference, a, b, d);
    let rows = [a, b, d];
    let filter = interior.orient_filter(a, b, d);
    if let Some(sign) = filter {
        assert_eq!(
            sign, expected,
            "{case}: reference filter WRONG SIGN on {rows:?}"
        );
    }
    let translated = interior.orient_translated(a, b, d);
    if let Some(sign) = translated {
        assert_eq!(
            sign, expected,
            "{case}: reference translated stage WRONG SIGN on {rows:?}"
        );
    }
    let filter = filter.or(translated);
    assert_eq!(
        interior.orient_exact(a, b, d),
        expected,
        "{case}: reference exact {rows:?}"
    );
    let before = exact_counts();
    let sign = interior.orient(a, b, d);
    let counted = exact_counts().since(&before);
    assert_eq!(
        sign, expected,
        "{case}: InteriorReference::orient on {rows:?}"
    );
    assert_eq!(
        counted,
        counts_of(Counter::Reference, filter.is_none()),
        "{case}: count"
    );
    if within_two(&[a, b, d]) {
        check_reference_line(case, &interior, a, b, d, expected);
    }
    expected
}

/// Checks `ReferenceLine` against the expected sign of `InteriorReference::orient(a, b, d)`;
/// returns whether its own filter answered.
fn check_reference_line(
    case: &str,
    interior: &InteriorReference,
    a: &Row,
    b: &Row,
    d: &Row,
    expected: Sign,
) -> bool {
    let rows = [a, b, d];
    let line = interior.line(d);
    let filter = line.orient_filter(a, b);
    if let Some(sign) = filter {
        assert_eq!(sign, expected, "{case}: line filter WRONG SIGN on {rows:?}");
    }
    let translated = line.orient_translated(a, b);
    if let Some(sign) = translated {
        assert_eq!(
            sign, expected,
            "{case}: line translated stage WRONG SIGN on {rows:?}"
        );
    }
    let fallback = filter.is_none()
        && translated.is_none()
        && interior.orient_filter(a, b, d).is_none()
        && interior.orient_translated(a, b, d).is_none();
    let before = exact_counts();
    let sign = line.orient(a, b);
    let counted = exact_counts().since(&before);
    assert_eq!(sign, expected, "{case}: ReferenceLine::orient on {rows:?}");
    assert_eq!(
        counted,
        counts_of(Counter::Reference, fallback),
        "{case}: line count"
    );
    filter.is_some()
}

fn check_reference_permutations(case: &str, reference: &[Row; 4], rows: [Row; 3]) -> Sign {
    let expected = check_reference(case, reference, &rows[0], &rows[1], &rows[2]);
    for (p, odd) in permutations(3) {
        let sign = check_reference(case, reference, &rows[p[0]], &rows[p[1]], &rows[p[2]]);
        let parity = if odd { expected.reversed() } else { expected };
        assert_eq!(
            sign, parity,
            "{case}: reference antisymmetry under {p:?} on {rows:?}"
        );
    }
    expected
}

fn check_proximity(case: &str, u: &[f64; 3], a: &Row, b: &Row) -> Sign {
    let expected = expected_proximity(u, a, b);
    let filter = compare_proximity_filter(u, a, b);
    if let Some(sign) = filter {
        assert_eq!(
            sign, expected,
            "{case}: proximity filter WRONG SIGN on {u:?} {a:?} {b:?}"
        );
    }
    assert_eq!(
        compare_proximity_exact(u, a, b),
        expected,
        "{case}: proximity exact"
    );
    let before = exact_counts();
    let sign = compare_proximity(u, a, b);
    let counted = exact_counts().since(&before);
    assert_eq!(
        sign, expected,
        "{case}: compare_proximity on {u:?} {a:?} {b:?}"
    );
    assert_eq!(
        counted,
        counts_of(Counter::Proximity, filter.is_none()),
        "{case}: count"
    );
    expected
}

/// `check_proximity` with `a, b` swapped and with `u`, `a`, `b` scaled by powers of two.
fn check_proximity_symmetries(case: &str, u: &[f64; 3], a: &Row, b: &Row) -> Sign {
    let expected = check_proximity(case, u, a, b);
    let swapped = check_proximity(case, u, b, a);
    assert_eq!(
        swapped,
        expected.reversed(),
        "{case}: antisymmetry on {u:?} {a:?} {b:?}"
    );
    for factor in POWER_SCALES {
        let u4 = [u[0], u[1], u[2], 0.0];
        if let Some(s) = scaled_exactly(&u4, factor) {
            let sign = check_proximity(case, &[s[0], s[1], s[2]], a, b);
            assert_eq!(sign, expected, "{case}: u scaled by {factor}");
        }
        if let Some(s) = scaled_exactly(a, factor) {
            assert_eq!(
                check_proximity(case, u, &s, b),
                expected,
                "{case}: a scaled"
            );
        }
        if let Some(s) = scaled_exactly(b, factor) {
            assert_eq!(
                check_proximity(case, u, a, &s),
                expected,
                "{case}: b scaled"
            );
        }
    }
    expected
}

fn check_proportional(case: &str, a: &Row, b: &Row) -> bool {
    let expected = expected_proportional(a, b);
    let before = exact_counts();
    let got = proportional(a, b);
    let counted = exact_counts().since(&before);
    assert_eq!(got, expected, "{case}: proportional on {a:?} {b:?}");
    assert_eq!(
        proportional(b, a),
        expected,
        "{case}: proportional symmetry on {a:?} {b:?}"
    );
    assert!(
        counted == counts_of(Counter::Other, true)
            || (!expected && counted == ExactCounts::default()),
        "{case}: proportional counted {counted:?} on {a:?} {b:?}"
    );
    expected
}

// ------------------------------------------------------------------------------------------
// Input generators (fixed seeds in every test).

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn unit_vector(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if norm > 1e-3 && norm <= 1.0 {
            return v.map(|x| x / norm);
        }
    }
}

/// The plane `(c, cos r)` of a random cap with radius in `[0, pi/2)`.
fn random_cap(rng: &mut ChaCha8Rng) -> Row {
    let [x, y, z] = unit_vector(rng);
    [
        x,
        y,
        z,
        rng.gen_range(0.0..std::f64::consts::FRAC_PI_2).cos(),
    ]
}

/// A random cap plane through the point `p` (`t = c . p` rounded, so `(p, -1)` is almost in
/// its kernel); `c` is flipped so that `t > 0`.
fn cap_through(rng: &mut ChaCha8Rng, p: [f64; 3]) -> Row {
    let mut c = unit_vector(rng);
    let mut t = c[0] * p[0] + c[1] * p[1] + c[2] * p[2];
    if t < 0.0 {
        c = c.map(|x| -x);
        t = -t;
    }
    [c[0], c[1], c[2], t]
}

/// A random dyadic number `k / 1024` with `|k| <= 512`: sums of a few stay exact.
fn dyadic(rng: &mut ChaCha8Rng) -> f64 {
    f64::from(rng.gen_range(-512i32..=512)) / 1024.0
}

fn dyadic_row(rng: &mut ChaCha8Rng) -> Row {
    std::array::from_fn(|_| dyadic(rng))
}

/// Four homogeneous dual points `(P, 1) / 32` with integer `P` on the plane `x + 2y - z = 3`.
fn coplanar_integer_points(rng: &mut ChaCha8Rng) -> [Row; 4] {
    std::array::from_fn(|_| {
        let x = f64::from(rng.gen_range(-8i32..=8));
        let y = f64::from(rng.gen_range(-8i32..=8));
        [x / 32.0, y / 32.0, (x + 2.0 * y - 3.0) / 32.0, 1.0 / 32.0]
    })
}

/// The f64 nearest pi/2 lies below it: the largest radius a cap can have, with `t` about 6.1e-17.
const NEAR_RIGHT_ANGLE: f64 = std::f64::consts::FRAC_PI_2;

/// Exactly degenerate rows: four rows whose determinant is exactly zero, by construction.
fn exact_zero_cases(rng: &mut ChaCha8Rng) -> Vec<(&'static str, [Row; 4])> {
    let (a, b, c) = (random_cap(rng), random_cap(rng), random_cap(rng));
    let (p, q, r) = (dyadic_row(rng), dyadic_row(rng), dyadic_row(rng));
    let combination = std::array::from_fn(|j| p[j] - q[j] + r[j]);
    vec![
        ("repeated row", [a, b, c, a]),
        (
            "repeated row scaled by 2^-3",
            [a, b, c, b.map(|x| x * 0.125)],
        ),
        ("coplanar integer points", coplanar_integer_points(rng)),
        ("row = p - q + r", [p, q, r, combination]),
        ("zero row", [a, b, c, [0.0; 4]]),
    ]
}
