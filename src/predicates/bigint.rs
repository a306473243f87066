//! The big integers of the exact stage, behind one small interface so that the predicates do
//! not depend on the library providing them: rug (GMP) with the feature `gmp`, num-bigint (pure
//! Rust) without it. Both are exact; they differ only in speed and licence, never in a result.
//!
//! The interface is what the exact stage needs: products, sums and differences of integers,
//! negation, shifts, the sign, the bit length, and a conversion to f64 that rounds towards
//! zero.

use std::cmp::Ordering;
use std::ops::{Add, AddAssign, Mul, Neg, Shl, Shr, Sub, SubAssign};

#[cfg(feature = "gmp")]
type Inner = rug::Integer;
#[cfg(not(feature = "gmp"))]
type Inner = num_bigint::BigInt;

/// An arbitrary-size signed integer.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Integer(Inner);

impl Integer {
    /// Zero.
    pub(crate) fn zero() -> Integer {
        Integer::default()
    }

    /// The value of `x`.
    pub(crate) fn from_u64(x: u64) -> Integer {
        Integer(Inner::from(x))
    }

    /// The sign, as an ordering against zero.
    pub(crate) fn cmp0(&self) -> Ordering {
        #[cfg(feature = "gmp")]
        {
            self.0.cmp0()
        }
        #[cfg(not(feature = "gmp"))]
        {
            match self.0.sign() {
                num_bigint::Sign::Minus => Ordering::Less,
                num_bigint::Sign::NoSign => Ordering::Equal,
                num_bigint::Sign::Plus => Ordering::Greater,
            }
        }
    }

    /// Whether the value is zero.
    pub(crate) fn is_zero(&self) -> bool {
        self.cmp0() == Ordering::Equal
    }

    /// The absolute value.
    pub(crate) fn abs(&self) -> Integer {
        if self.cmp0() == Ordering::Less {
            -self.clone()
        } else {
            self.clone()
        }
    }

    /// The number of bits of the absolute value (0 for zero).
    pub(crate) fn significant_bits(&self) -> u64 {
        #[cfg(feature = "gmp")]
        {
            u64::from(self.0.significant_bits())
        }
        #[cfg(not(feature = "gmp"))]
        {
            self.0.bits()
        }
    }

    /// The low 64 bits of the absolute value.
    fn low_magnitude_bits(&self) -> u64 {
        #[cfg(feature = "gmp")]
        {
            self.0.as_abs().to_u64_wrapping()
        }
        #[cfg(not(feature = "gmp"))]
        {
            self.0.magnitude().iter_u64_digits().next().unwrap_or(0)
        }
    }

    /// `self * 2^exponent` rounded towards zero to an f64 (to infinity when it overflows).
    pub(crate) fn to_f64_scaled(&self, exponent: i64) -> f64 {
        let bits = self.significant_bits() as i64;
        if bits == 0 {
            return 0.0;
        }
        // Keep the top 53 bits, and no bit below 2^-1074 (the smallest subnormal): what is
        // left is representable, so the scaling below is exact.
        let drop = (bits - 53).max(-1074 - exponent).max(0);
        if drop >= bits {
            return if self.cmp0() == Ordering::Less {
                -0.0
            } else {
                0.0
            };
        }
        let kept = (self.abs() >> drop as u32).low_magnitude_bits();
        let magnitude = scale_by_power_of_two(kept as f64, exponent + drop);
        if self.cmp0() == Ordering::Less {
            -magnitude
        } else {
            magnitude
        }
    }
}

/// `x * 2^e` for an `x` with at most 53 significant bits, exact whenever the result is
/// representable (the caller ensures that for small results): each step below scales by at
/// most 2^960, and scaling down passes through normal values no smaller than the result.
fn scale_by_power_of_two(mut x: f64, mut e: i64) -> f64 {
    const STEP: i64 = 960;
    let power_of_two = |k: i64| f64::from_bits(((1023 + k) as u64) << 52);
    while e > STEP && x.is_finite() {
        x *= power_of_two(STEP);
        e -= STEP;
    }
    while e < -STEP {
        x *= power_of_two(-STEP);
        e += STEP;
    }
    x * power_of_two(e)
}

impl Neg for Integer {
    type Output = Integer;
    fn neg(self) -> Integer {
        Integer(-self.0)
    }
}

impl Add for Integer {
    type Output = Integer;
    fn add(self, other: Integer) -> Integer {
        Integer(self.0 + other.0)
    }
}

impl Sub for Integer {
    type Output = Integer;
    fn sub(self, other: Integer) -> Integer {
        Integer(self.0 - other.0)
    }
}

impl AddAssign for Integer {
    fn add_assign(&mut self, other: Integer) {
        self.0 += other.0;
    }
}

impl SubAssign for Integer {
    fn sub_assign(&mut self, other: Integer) {
        self.0 -= other.0;
    }
}

impl Mul for &Integer {
    type Output = Integer;
    fn mul(self, other: &Integer) -> Integer {
        #[cfg(feature = "gmp")]
        {
            Integer(Inner::from(&self.0 * &other.0))
        }
        #[cfg(not(feature = "gmp"))]
        {
            Integer(&self.0 * &other.0)
        }
    }
}

impl Shl<u32> for &Integer {
    type Output = Integer;
    fn shl(self, bits: u32) -> Integer {
        #[cfg(feature = "gmp")]
        {
            Integer(Inner::from(&self.0 << bits))
        }
        #[cfg(not(feature = "gmp"))]
        {
            Integer(&self.0 << bits)
        }
    }
}

/// Division by `2^bits` rounded towards minus infinity (both libraries' convention).
impl Shr<u32> for Integer {
    type Output = Integer;
    fn shr(self, bits: u32) -> Integer {
        Integer(self.0 >> bits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn int(x: i128) -> Integer {
        let m = x.unsigned_abs();
        let magnitude = (&Integer::from_u64((m >> 64) as u64) << 64) + Integer::from_u64(m as u64);
        if x < 0 {
            -magnitude
        } else {
            magnitude
        }
    }

    #[test]
    fn arithmetic_matches_machine_integers() {
        let values = [0i128, 1, -1, 7, -12345, 1 << 40, -(1 << 40) + 3, 1 << 62];
        for &a in &values {
            for &b in &values {
                assert_eq!(&int(a) * &int(b), int(a * b), "{a} * {b}");
                assert_eq!(int(a) + int(b), int(a + b));
                assert_eq!(int(a) - int(b), int(a - b));
                assert_eq!(int(a).cmp0(), a.cmp(&0));
            }
            assert_eq!(&int(a) << 3, int(a * 8));
            assert_eq!(int(a) >> 2, int(a.div_euclid(4)));
            assert_eq!(int(a).abs(), int(a.abs()));
            let bits = 128 - a.unsigned_abs().leading_zeros();
            assert_eq!(int(a).significant_bits(), u64::from(bits));
        }
    }

    #[test]
    fn conversion_rounds_towards_zero() {
        // 2^60 + 1 needs 61 bits: towards zero it is 2^60.
        let x = &Integer::from_u64(1) << 60;
        let x_plus = x.clone() + int(1);
        assert_eq!(x_plus.to_f64_scaled(0), 2f64.powi(60));
        assert_eq!((-x_plus.clone()).to_f64_scaled(0), -(2f64.powi(60)));
        // 2^53 - 1 is exact, at any representable scale.
        let odd = Integer::from_u64((1 << 53) - 1);
        assert_eq!(odd.to_f64_scaled(-10), ((1u64 << 53) - 1) as f64 / 1024.0);
        assert_eq!(
            odd.to_f64_scaled(900),
            ((1u64 << 53) - 1) as f64 * 2f64.powi(900)
        );
        // Subnormal results keep the bits at or above 2^-1074 and drop the rest.
        assert_eq!(int(3).to_f64_scaled(-1075), f64::from_bits(1));
        assert_eq!(int(1).to_f64_scaled(-1075), 0.0);
        assert_eq!(int(5).to_f64_scaled(-1074), f64::from_bits(5));
        assert_eq!(int(1).to_f64_scaled(1024), f64::INFINITY);
        assert_eq!(Integer::zero().to_f64_scaled(5), 0.0);
    }
}
