//! Comparison of Laguerre proximities, and proportionality of two planes.

use super::exact::{dyadic_rows, integer_columns, Dyadic};
use super::{count_exact, decide, gamma, Counter, Row, Sign, UNDERFLOW_GUARD};

// compare_proximity_filter: each monomial u_k c_k t is rounded by the product u_k c_k (1), the
// two additions of the dot product (2), the product with t (1) and the final difference (1):
// at most 5 relative roundings, so the error is at most gamma(5) times the same expression in
// absolute values, whose computed value undercuts the exact one by at most (1 - gamma(5)).
const PROXIMITY_BOUND: f64 = gamma(5) / (1.0 - gamma(5)) * 1.0001;

/// The filter stage of [`compare_proximity`].
#[inline]
pub fn compare_proximity_filter(u: &[f64; 3], a: &Row, b: &Row) -> Option<Sign> {
    let ua = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
    let ub = u[0] * b[0] + u[1] * b[1] + u[2] * b[2];
    let value = ua * b[3] - ub * a[3];
    let abs_dot = |r: &Row| (u[0] * r[0]).abs() + (u[1] * r[1]).abs() + (u[2] * r[2]).abs();
    let bound = PROXIMITY_BOUND * (abs_dot(a) * b[3].abs() + abs_dot(b) * a[3].abs());
    decide(value, bound + UNDERFLOW_GUARD)
}

/// The exact stage of [`compare_proximity`].
pub fn compare_proximity_exact(u: &[f64; 3], a: &Row, b: &Row) -> Sign {
    // sum_k u_k (a_k b_3 - b_k a_3), accumulated exactly in dyadic arithmetic.
    let d = |x: f64| Dyadic::from_f64(x);
    let mut value = d(0.0);
    for k in 0..3 {
        let minor = d(a[k]).mul(&d(b[3])).add(&d(-b[k]).mul(&d(a[3])));
        value = value.add(&d(u[k]).mul(&minor));
    }
    Sign::of(value.mantissa.cmp0() as i32)
}

/// `sign((u . c_a) t_b - (u . c_b) t_a)`, exactly, for planes `a = (c_a, t_a)`, `b = (c_b, t_b)`
/// with `t > 0` and a direction `u` (entries of magnitude at most 2; it need not be unit).
///
/// `Positive` iff the Laguerre proximity of `u` to cap `a` is the larger one
/// (`L_a(u) > L_b(u)`, `u` is nearer to `a`). Antisymmetric in `a, b`; invariant under positive
/// scaling of `u`, `a` or `b`. With `u = e_k` it compares the k-th coordinates of the dual
/// points `P_a*` and `P_b*`.
#[inline]
pub fn compare_proximity(u: &[f64; 3], a: &Row, b: &Row) -> Sign {
    match compare_proximity_filter(u, a, b) {
        Some(sign) => sign,
        None => {
            count_exact(Counter::Proximity);
            compare_proximity_exact(u, a, b)
        }
    }
}

/// Whether rows `a` and `b` are equal up to a positive factor (the same plane, the same dual
/// point). Exact.
pub fn proportional(a: &Row, b: &Row) -> bool {
    // Equal up to a factor iff every 2x2 minor vanishes; the factor is positive iff some
    // matching pair of non-zero entries has the same sign.
    let same_direction = (0..4).any(|j| a[j] != 0.0 && (a[j] > 0.0) == (b[j] > 0.0) && b[j] != 0.0);
    if !same_direction {
        return false;
    }
    for j in 0..4 {
        for k in (j + 1)..4 {
            let value = a[j] * b[k] - a[k] * b[j];
            let bound = gamma(2) * ((a[j] * b[k]).abs() + (a[k] * b[j]).abs()) + UNDERFLOW_GUARD;
            if value.abs() > bound {
                return false;
            }
        }
    }
    count_exact(Counter::Other);
    let rows = integer_columns(&dyadic_rows(&[a, b]));
    (0..4).all(|j| ((j + 1)..4).all(|k| &rows[0][j] * &rows[1][k] == &rows[0][k] * &rows[1][j]))
}
