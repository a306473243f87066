//! Plain f64 arithmetic on 3-vectors, for rounded constructions and heuristic choices only:
//! no decision rests on it (the predicates evaluate with their own error bounds); and the
//! coordinate axes, as vectors and as points at infinity.

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The dual point `c / t` of a row `(c, t)`, each coordinate one correctly rounded division.
pub(crate) fn dual_point(r: &[f64; 4]) -> [f64; 3] {
    [r[0] / r[3], r[1] / r[3], r[2] / r[3]]
}

/// The unit vector `e_k` along coordinate axis `k` (0, 1 or 2).
pub(crate) fn axis(k: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[k] = 1.0;
    e
}

/// The point at infinity `(e_k, 0)` along coordinate axis `k`, as a homogeneous row.
pub(crate) fn axis_at_infinity(k: usize) -> [f64; 4] {
    let mut e = [0.0; 4];
    e[k] = 1.0;
    e
}
