//! Exact arithmetic on the dyadic values of f64 inputs.
//!
//! A finite f64 is `m * 2^e` with `|m| < 2^53` and `e >= -1074`. A [`Dyadic`] keeps that pair
//! (with an arbitrary-size mantissa so that products stay exact). To evaluate a determinant,
//! each column is shifted to its smallest exponent: a positive power-of-two factor per column
//! changes no sign, and afterwards every entry is an integer.

use super::bigint::Integer;

/// `mantissa * 2^exponent`, exactly.
#[derive(Clone, Debug)]
pub(crate) struct Dyadic {
    pub mantissa: Integer,
    pub exponent: i64,
}

impl Dyadic {
    /// The exact value of a finite f64.
    pub fn from_f64(x: f64) -> Dyadic {
        debug_assert!(
            x.is_finite(),
            "bug: non-finite value reached an exact predicate"
        );
        if x == 0.0 {
            return Dyadic {
                mantissa: Integer::zero(),
                exponent: 0,
            };
        }
        let bits = x.to_bits();
        let negative = bits >> 63 != 0;
        let biased = ((bits >> 52) & 0x7ff) as i64;
        let fraction = bits & ((1u64 << 52) - 1);
        let (m, e) = if biased == 0 {
            (fraction, -1074)
        } else {
            (fraction | (1u64 << 52), biased - 1075)
        };
        let mut mantissa = Integer::from_u64(m);
        if negative {
            mantissa = -mantissa;
        }
        Dyadic {
            mantissa,
            exponent: e,
        }
    }

    pub fn is_zero(&self) -> bool {
        self.mantissa.is_zero()
    }

    pub fn mul(&self, other: &Dyadic) -> Dyadic {
        Dyadic {
            mantissa: &self.mantissa * &other.mantissa,
            exponent: self.exponent + other.exponent,
        }
    }

    pub fn add(&self, other: &Dyadic) -> Dyadic {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        let e = self.exponent.min(other.exponent);
        let a = &self.mantissa << (self.exponent - e) as u32;
        let b = &other.mantissa << (other.exponent - e) as u32;
        Dyadic {
            mantissa: a + b,
            exponent: e,
        }
    }

    pub fn sub(&self, other: &Dyadic) -> Dyadic {
        self.add(&Dyadic {
            mantissa: -other.mantissa.clone(),
            exponent: other.exponent,
        })
    }

    /// An f64 within one unit in the last place of the value (rounded towards zero, or to a
    /// neighbouring subnormal).
    pub fn to_f64(&self) -> f64 {
        self.mantissa.to_f64_scaled(self.exponent)
    }

    /// The integer `self * 2^(-base)`; `base` must not exceed the exponent of a non-zero value.
    pub fn shifted_to(&self, base: i64) -> Integer {
        if self.is_zero() {
            return Integer::zero();
        }
        debug_assert!(self.exponent >= base);
        &self.mantissa << (self.exponent - base) as u32
    }
}

/// Integer matrix with the same determinant sign as the dyadic matrix `rows`
/// (each column scaled by a positive power of two).
pub(crate) fn integer_columns<const C: usize>(rows: &[[Dyadic; C]]) -> Vec<[Integer; C]> {
    let mut base = [i64::MAX; C];
    for row in rows {
        for (j, entry) in row.iter().enumerate() {
            if !entry.is_zero() {
                base[j] = base[j].min(entry.exponent);
            }
        }
    }
    rows.iter()
        .map(|row| std::array::from_fn(|j| row[j].shifted_to(base[j])))
        .collect()
}

/// The dyadic values of f64 rows.
pub(crate) fn dyadic_rows<const C: usize>(rows: &[&[f64; C]]) -> Vec<[Dyadic; C]> {
    rows.iter()
        .map(|row| std::array::from_fn(|j| Dyadic::from_f64(row[j])))
        .collect()
}

/// `a d - b c`.
fn det2(a: &Integer, b: &Integer, c: &Integer, d: &Integer) -> Integer {
    a * d - b * c
}

/// Determinant of a 3x3 integer matrix (expansion along the first row).
pub(crate) fn det3(m: &[[Integer; 3]; 3]) -> Integer {
    let c0 = det2(&m[1][1], &m[1][2], &m[2][1], &m[2][2]);
    let c1 = det2(&m[1][0], &m[1][2], &m[2][0], &m[2][2]);
    let c2 = det2(&m[1][0], &m[1][1], &m[2][0], &m[2][1]);
    &m[0][0] * &c0 - &m[0][1] * &c1 + &m[0][2] * &c2
}

/// Determinant of a 4x4 integer matrix (Laplace expansion on the first two rows).
pub(crate) fn det4(m: &[[Integer; 4]]) -> Integer {
    let (a, b, c, d) = (&m[0], &m[1], &m[2], &m[3]);
    let minor_ab = |j: usize, k: usize| det2(&a[j], &a[k], &b[j], &b[k]);
    let minor_cd = |j: usize, k: usize| det2(&c[j], &c[k], &d[j], &d[k]);
    let mut det = &minor_ab(0, 1) * &minor_cd(2, 3);
    det -= &minor_ab(0, 2) * &minor_cd(1, 3);
    det += &minor_ab(0, 3) * &minor_cd(1, 2);
    det += &minor_ab(1, 2) * &minor_cd(0, 3);
    det -= &minor_ab(1, 3) * &minor_cd(0, 2);
    det += &minor_ab(2, 3) * &minor_cd(0, 1);
    det
}
