//! Exact geometric predicates: the only module that decides signs, and the only one using big
//! integers (through `bigint`, rug or num-bigint by the feature `gmp`).
//!
//! Every predicate is evaluated in two named stages:
//!
//! 1. a floating-point *filter* (`*_filter`, returning `Option<Sign>`) whose error bound is
//!    derived in a comment above its constant; it answers only when the computed value is
//!    farther from zero than the bound, so its answer is the sign of the exact value;
//! 2. an *exact* stage (`*_exact`) on the exact dyadic values of the f64 inputs (for `orient4`
//!    first in floating-point expansions, see `expansion.rs`; every finite
//!    f64 is `m * 2^e` with integer `m`, so scaling each column by a power of two turns the
//!    inputs into integers without changing any sign).
//!
//! Each public predicate runs the filter and falls back to the exact stage; every fallback is
//! counted per thread (see [`exact_counts`]), so tests and benches can read how often it ran.
//!
//! Rows are homogeneous 4-vectors: a cap's plane `h_i = (c_i, cos r_i)` (equal, up to the
//! positive factor `t_i`, to its dual point `(P_i*, 1)`), or a point at infinity `(e_k, 0)`.
//! Unless a predicate says otherwise, entries must be finite with magnitude at most 2.

mod bigint;
mod circles;
mod exact;
mod expansion;
mod orient;
mod proximity;

#[cfg(test)]
pub use circles::crossing_side;
pub use circles::{
    cap_extent, cap_nonempty, caps_meet, circles_meet, crossing_order, crossing_sides,
    crossing_turn, direction_in_cap, same_direction, vertex_in_cap, Branch, BRANCHES,
};
pub use orient::{
    dual_point, orient3_minors_vanish, orient4, plane_normal, plane_normal_of_points, DualPoint,
    InteriorReference, Orient4Cache, ReferenceLine,
};
pub use proximity::{compare_proximity, proportional};

use std::cell::Cell;

/// A homogeneous 4-vector: a plane `(c, t)`, a dual point `(P, 1)` up to a positive factor,
/// or a point at infinity `(e, 0)`.
pub type Row = [f64; 4];

/// The sign of an exact real number. Predicates return this, never a raw float.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    Negative,
    Zero,
    Positive,
}

impl Sign {
    /// The sign of an integer or float that is already exact.
    pub fn of<T: PartialOrd + Default>(value: T) -> Sign {
        let zero = T::default();
        if value > zero {
            Sign::Positive
        } else if value < zero {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The sign of `-x` given the sign of `x`.
    pub fn reversed(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// The sign of a product.
    pub fn times(self, other: Sign) -> Sign {
        match (self, other) {
            (Sign::Zero, _) | (_, Sign::Zero) => Sign::Zero,
            (a, b) if a == b => Sign::Positive,
            _ => Sign::Negative,
        }
    }
}

/// How often the exact stage of each predicate family ran on this thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ExactCounts {
    /// `orient4` and `Orient4Cache::orient4` fallbacks.
    pub orient4: u64,
    /// `InteriorReference::orient` fallbacks.
    pub reference: u64,
    /// `compare_proximity` fallbacks.
    pub proximity: u64,
    /// Every other predicate (minors, proportionality, circle predicates).
    pub other: u64,
}

impl ExactCounts {
    /// All fallbacks together.
    #[cfg(any(test, feature = "cli"))]
    pub fn total(&self) -> u64 {
        self.orient4 + self.reference + self.proximity + self.other
    }

    /// The counts accumulated since `earlier` was read.
    pub fn since(&self, earlier: &ExactCounts) -> ExactCounts {
        ExactCounts {
            orient4: self.orient4 - earlier.orient4,
            reference: self.reference - earlier.reference,
            proximity: self.proximity - earlier.proximity,
            other: self.other - earlier.other,
        }
    }
}

#[derive(Clone, Copy)]
pub(crate) enum Counter {
    Orient4,
    Reference,
    Proximity,
    Other,
}

thread_local! {
    static COUNTS: Cell<ExactCounts> = Cell::new(ExactCounts::default());
}

/// Record one run of an exact stage.
pub(crate) fn count_exact(counter: Counter) {
    COUNTS.with(|counts| {
        let mut c = counts.get();
        match counter {
            Counter::Orient4 => c.orient4 += 1,
            Counter::Reference => c.reference += 1,
            Counter::Proximity => c.proximity += 1,
            Counter::Other => c.other += 1,
        }
        counts.set(c);
    });
}

/// The exact-stage counts of the calling thread since it started.
pub fn exact_counts() -> ExactCounts {
    COUNTS.with(|counts| counts.get())
}

/// Run `f` and return, with its result, the exact-stage runs it caused on this thread, which
/// are taken out of this thread's counts (so that work done on a worker thread can be
/// credited to the thread it was done for, see [`add_counts`]).
pub(crate) fn counted<R>(f: impl FnOnce() -> R) -> (R, ExactCounts) {
    let before = exact_counts();
    let result = f();
    let caused = exact_counts().since(&before);
    COUNTS.with(|counts| counts.set(before));
    (result, caused)
}

/// Add `extra` to this thread's counts.
pub(crate) fn add_counts(extra: ExactCounts) {
    COUNTS.with(|counts| {
        let c = counts.get();
        counts.set(ExactCounts {
            orient4: c.orient4 + extra.orient4,
            reference: c.reference + extra.reference,
            proximity: c.proximity + extra.proximity,
            other: c.other + extra.other,
        });
    });
}

/// Unit roundoff of f64 (round to nearest): every basic operation returns `x (1 + d)`, `|d| <= U`,
/// unless it underflows.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// Absolute guard for underflow: a product that underflows is off by at most 2^-1075, and such
/// an error passes through at most two further products with factors of magnitude <= 8
/// (entries <= 2), so 2^-1000 is far above any accumulated underflow error.
pub(crate) const UNDERFLOW_GUARD: f64 = 9.332636185032189e-302; // 2^-1000

/// The sign of `value` when it is farther from zero than `bound`: the decision of every filter.
#[inline]
pub(crate) fn decide(value: f64, bound: f64) -> Option<Sign> {
    if value > bound {
        Some(Sign::Positive)
    } else if value < -bound {
        Some(Sign::Negative)
    } else {
        None
    }
}

/// `gamma(k) = k U / (1 - k U)`, the classic bound on `k` accumulated relative roundings
/// (Higham, Accuracy and Stability of Numerical Algorithms, Lemma 3.1), rounded up generously.
pub(crate) const fn gamma(k: u32) -> f64 {
    let ku = k as f64 * U;
    // 1.0001 covers the rounding of this expression and of the bound's own evaluation.
    ku / (1.0 - ku) * 1.0001
}

#[cfg(test)]
mod tests;
