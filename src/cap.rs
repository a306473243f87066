//! The input model: a cap (circle) on the unit sphere, built from a centre and an angular
//! radius, validated once at the boundary.

use crate::predicates::{cap_extent, Row, Sign};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// Mean Earth radius (IUGG), the default sphere radius for radii in kilometres.
pub const EARTH_RADIUS_KM: f64 = 6371.0088;

/// A closed cap `{x on U : angle(x, centre) <= radius}`, `0 <= radius < pi/2`.
///
/// The exact object every later decision is made on is [`Cap::plane`], built once here:
/// - a cap whose cosine rounds to 1 in f64 (radius 0, or below about 1.05e-8 rad) is a
///   *point*: exactly the direction of the given centre vector ([`Cap::direction`]);
/// - any other cap is exactly `{x : x . c >= t}` for its plane `(c, t)`: `c` the centre
///   normalised in f64, `t` the cosine times `|c|`, rounded (so the radius does not depend on
///   how far the rounded `|c|` is from 1), and the cap keeps a positive radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cap {
    centre: [f64; 3],
    direction: [f64; 3],
    radius: f64,
    cos_radius: f64,
    plane: Row,
}

/// The unit of an input radius.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum RadiusUnit {
    /// Degrees of arc.
    Degrees,
    /// Radians of arc.
    Radians,
    /// Kilometres on a sphere of the given radius (km).
    Kilometres {
        /// The radius of the sphere, in kilometres (for the Earth: [`EARTH_RADIUS_KM`]).
        sphere_radius_km: f64,
    },
}

/// Why a cap could not be built. Messages name the offending value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CapError {
    /// An input value is NaN or infinite.
    #[error("{what} is not a finite number ({value})")]
    NotFinite {
        /// Which value: `x`, `y`, `z`, `longitude`, `latitude` or `radius`.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The centre vector is zero, so it has no direction.
    #[error("the centre vector is zero")]
    ZeroCentre,
    /// The latitude (degrees) is outside `[-90, 90]`.
    #[error("latitude {0} is outside [-90, 90] degrees")]
    LatitudeOutOfRange(f64),
    /// The longitude (degrees) is outside `[-360, 360]`.
    #[error("longitude {0} is outside [-360, 360] degrees")]
    LongitudeOutOfRange(f64),
    /// The radius is negative.
    #[error("radius {0} is negative")]
    NegativeRadius(f64),
    /// The radius is a quarter circle or more (the cap would not lie in an open hemisphere).
    #[error("radius {value} {unit} is not below a quarter circle (90 degrees, pi/2 rad)")]
    RadiusTooLarge {
        /// The radius, in the input unit.
        value: f64,
        /// The input unit: `deg`, `rad` or `km`.
        unit: &'static str,
    },
    /// The sphere radius of [`RadiusUnit::Kilometres`] is not finite and positive.
    #[error("sphere radius {0} km must be finite and positive")]
    BadSphereRadius(f64),
}

impl RadiusUnit {
    fn name(self) -> &'static str {
        match self {
            RadiusUnit::Degrees => "deg",
            RadiusUnit::Radians => "rad",
            RadiusUnit::Kilometres { .. } => "km",
        }
    }
}

impl Cap {
    /// A cap from a centre vector (any non-zero length: it is normalised once, in f64) and a
    /// radius in `unit` (`0 <= radius <` a quarter circle; radius 0 is a point). The centre is
    /// an `[f64; 3]` or a nalgebra `Vector3<f64>`.
    ///
    /// # Errors
    ///
    /// A [`CapError`] naming the value: a non-finite entry, a zero vector, a negative radius
    /// or one of 90° or more, a bad sphere radius.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use spherical_laguerre::{Cap, CapError, RadiusUnit};
    ///
    /// let a = Cap::from_vector([0.0, 0.0, 2.0], 10.0, RadiusUnit::Degrees)?;
    /// let b = Cap::from_vector(Vector3::new(0.0, 0.0, 1.0), 10.0, RadiusUnit::Degrees)?;
    /// assert_eq!(a, b);
    /// assert_eq!(a.centre(), [0.0, 0.0, 1.0]);
    /// assert_eq!(
    ///     Cap::from_vector([0.0; 3], 1.0, RadiusUnit::Radians),
    ///     Err(CapError::ZeroCentre)
    /// );
    /// # Ok::<(), CapError>(())
    /// ```
    pub fn from_vector(
        centre: impl Into<[f64; 3]>,
        radius: f64,
        unit: RadiusUnit,
    ) -> Result<Cap, CapError> {
        let centre: [f64; 3] = centre.into();
        for (value, what) in centre.iter().zip(["x", "y", "z"]) {
            finite(*value, what)?;
        }
        let direction = scale_to_unit_range(centre).ok_or(CapError::ZeroCentre)?;
        let centre = normalise(centre).ok_or(CapError::ZeroCentre)?;
        let (radius, cos_radius, cosine) = radius_and_cosine(radius, unit)?;
        Ok(Cap {
            centre,
            direction,
            radius,
            cos_radius,
            plane: plane_of(centre, cos_radius, cosine),
        })
    }

    /// A cap from longitude and latitude in degrees (exact at multiples of 90°) and a radius
    /// in `unit`.
    ///
    /// # Errors
    ///
    /// As [`Cap::from_vector`], and [`CapError::LatitudeOutOfRange`].
    ///
    /// ```
    /// use spherical_laguerre::{Cap, RadiusUnit, EARTH_RADIUS_KM};
    ///
    /// let km = RadiusUnit::Kilometres { sphere_radius_km: EARTH_RADIUS_KM };
    /// let tokyo = Cap::from_lon_lat(139.69, 35.69, 900.0, km)?;
    /// assert!((tokyo.radius() - 900.0 / EARTH_RADIUS_KM).abs() < 1e-15);
    /// # Ok::<(), spherical_laguerre::CapError>(())
    /// ```
    pub fn from_lon_lat(
        lon: f64,
        lat: f64,
        radius: f64,
        unit: RadiusUnit,
    ) -> Result<Cap, CapError> {
        Cap::from_vector(lon_lat_to_vector(lon, lat)?, radius, unit)
    }

    /// The unit centre vector.
    pub fn centre(&self) -> [f64; 3] {
        self.centre
    }

    /// The unit centre vector, as a nalgebra vector.
    pub fn centre_vector(&self) -> Vector3<f64> {
        Vector3::from(self.centre)
    }

    /// The angular radius in radians.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// `cos(radius)` rounded to f64, in `(0, 1]`.
    pub fn cos_radius(&self) -> f64 {
        self.cos_radius
    }

    /// The given centre vector scaled by a power of two (its largest entry in `[0.5, 1)`):
    /// the exact direction the row names (scaling by a power of two changes no mantissa bit,
    /// unless an entry is more than `2^1021` times smaller than the largest).
    pub fn direction(&self) -> [f64; 3] {
        self.direction
    }

    /// Whether the cap is a point: its cosine rounds to 1 (see [`Cap`]).
    pub fn is_point(&self) -> bool {
        self.cos_radius == 1.0
    }

    /// The homogeneous plane `h = (c, t)`: the plane `x . c = t` of the circle, and (up to the
    /// factor `t`) the dual point `c / t`. For a point, `t = 1` and `|c| <= 1` exactly (the
    /// plane touches the sphere at most in one direction, so in the diagram the point covers
    /// nothing); otherwise `t < 1` and `|c| > t` exactly.
    pub fn plane(&self) -> [f64; 4] {
        self.plane
    }
}

/// The cosine of a radius as an unevaluated sum `hi + lo` (more accurate than `hi` alone when
/// the radius is small).
#[derive(Clone, Copy, Debug)]
struct Cosine {
    hi: f64,
    lo: f64,
}

/// The plane of a cap with normalised centre `c`, rounded cosine `cos_radius` and accurate
/// cosine `cosine` (see [`Cap::plane`]).
///
/// A point keeps `t = 1` and shortens `c` by an ulp at a time until `|c|^2 <= 1` (exact test).
/// Otherwise `t = fl(cos r |c|)` with `|c| = sqrt(1 + e)`, `e = |c|^2 - 1` formed without
/// cancellation, `|c| ~ 1 + e / 2` (the neglected `e^2 / 8` is below `1e-31`); `t` is then
/// kept below 1 and lowered an ulp at a time until `|c|^2 > t^2` exactly, which only happens
/// for radii near the resolution limit.
fn plane_of(centre: [f64; 3], cos_radius: f64, cosine: Cosine) -> Row {
    let [x, y, z] = centre;
    if cos_radius == 1.0 {
        let mut c = centre;
        while cap_extent(&[c[0], c[1], c[2], 1.0]) == Sign::Positive {
            c = c.map(|v| v * (1.0 - f64::EPSILON));
        }
        return [c[0], c[1], c[2], 1.0];
    }
    let half_excess = 0.5 * length_excess(centre);
    let mut t = cosine.hi + (cosine.lo + cosine.hi * half_excess);
    t = t.min(1.0f64.next_down());
    while cap_extent(&[x, y, z, t]) != Sign::Positive {
        t = t.next_down();
    }
    [x, y, z, t]
}

/// `|c|^2 - 1` with error-free products and a compensated sum (accurate to about `u^2`).
fn length_excess(mut c: [f64; 3]) -> f64 {
    // In a fixed order of magnitudes, so that the result does not depend on the axes' order.
    c.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let mut terms = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 0..3 {
        let p = c[k] * c[k];
        terms[1 + 2 * k] = p;
        terms[2 + 2 * k] = c[k].mul_add(c[k], -p);
    }
    let (mut sum, mut compensation) = (0.0f64, 0.0f64);
    for x in terms {
        let t = sum + x;
        compensation += if sum.abs() >= x.abs() {
            (sum - t) + x
        } else {
            (x - t) + sum
        };
        sum = t;
    }
    sum + compensation
}

/// `v` scaled by a power of two so that its largest entry has magnitude in `[0.5, 1)`; `None`
/// for the zero vector or a non-finite entry. Scaling by a power of two changes no bit of
/// the mantissas, so the direction is exactly that of `v`, unless an entry ends up below
/// `2^-1022` (it is then rounded): only for entries more than `2^1021` times smaller than the
/// largest.
pub(crate) fn scale_to_unit_range(v: [f64; 3]) -> Option<[f64; 3]> {
    let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if largest == 0.0 || !largest.is_finite() || !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    // frexp: largest = m 2^e with m in [0.5, 1); subnormals are first brought into range.
    let (pre, largest) = if largest < f64::MIN_POSITIVE {
        (600, largest * 2f64.powi(600))
    } else {
        (0, largest)
    };
    let e = ((largest.to_bits() >> 52) & 0x7ff) as i32 - 1022 - pre;
    // Multiply by 2^-e in two steps, each a representable power of two.
    let first = -e / 2;
    let second = -e - first;
    Some(v.map(|x| x * 2f64.powi(first) * 2f64.powi(second) + 0.0))
}

fn finite(value: f64, what: &'static str) -> Result<f64, CapError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CapError::NotFinite { what, value })
    }
}

/// `v / |v|` in f64, scaled first so that neither huge nor subnormal entries lose the direction;
/// `None` for the zero vector.
pub(crate) fn normalise(v: [f64; 3]) -> Option<[f64; 3]> {
    let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return None;
    }
    let s = v.map(|x| x / largest);
    // The squares summed smallest first: the same bits whatever the order of the axes, so
    // permuting the coordinates of the input permutes those of the result exactly.
    let mut squares = s.map(|x| x * x);
    squares.sort_by(f64::total_cmp);
    let norm = (squares[0] + squares[1] + squares[2]).sqrt();
    // `+ 0.0` turns a negative zero into a positive one, so equal directions have equal bits.
    Some(s.map(|x| x / norm + 0.0))
}

/// The unit vector at longitude `lon` and latitude `lat` (degrees); exact at multiples of 90.
pub(crate) fn lon_lat_to_vector(lon: f64, lat: f64) -> Result<[f64; 3], CapError> {
    finite(lon, "longitude")?;
    finite(lat, "latitude")?;
    if lat.abs() > 90.0 {
        return Err(CapError::LatitudeOutOfRange(lat));
    }
    if lon.abs() > 360.0 {
        return Err(CapError::LongitudeOutOfRange(lon));
    }
    let (sin_lon, cos_lon) = sin_cos_degrees(lon);
    let (sin_lat, cos_lat) = sin_cos_degrees(lat);
    Ok([cos_lat * cos_lon, cos_lat * sin_lon, sin_lat])
}

/// `(sin x, cos x)` for `x` in degrees, reduced exactly to `[-45, 45]` first, so that multiples
/// of 90 degrees give exact zeros and ones.
pub(crate) fn sin_cos_degrees(x: f64) -> (f64, f64) {
    let reduced = x % 360.0; // exact
    let quadrant = (reduced / 90.0).round();
    let r = (reduced - 90.0 * quadrant).to_radians(); // the difference is exact
    let (s, c) = (r.sin(), r.cos());
    match (quadrant as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The radius in radians, its cosine rounded, and its cosine as `hi + lo`, validated; the
/// cosine is computed in the input unit where that is more accurate (degrees), and for small
/// radii from the versine `2 sin^2(r / 2)` so that `1 - cos r` keeps its relative precision.
fn radius_and_cosine(value: f64, unit: RadiusUnit) -> Result<(f64, f64, Cosine), CapError> {
    finite(value, "radius")?;
    if value < 0.0 {
        return Err(CapError::NegativeRadius(value));
    }
    let too_large = CapError::RadiusTooLarge {
        value,
        unit: unit.name(),
    };
    let (radians, cosine) = match unit {
        RadiusUnit::Degrees => {
            if value >= 90.0 {
                return Err(too_large);
            }
            (value.to_radians(), sin_cos_degrees(value).1)
        }
        RadiusUnit::Radians => (value, value.cos()),
        RadiusUnit::Kilometres { sphere_radius_km } => {
            if !(sphere_radius_km.is_finite() && sphere_radius_km > 0.0) {
                return Err(CapError::BadSphereRadius(sphere_radius_km));
            }
            let radians = value / sphere_radius_km;
            (radians, radians.cos())
        }
    };
    if radians >= FRAC_PI_2 || cosine <= 0.0 {
        return Err(too_large);
    }
    // Below 0.25 rad the versine is below 0.032, so its few ulps of relative error are far
    // below an ulp of the cosine.
    let accurate = if radians < 0.25 {
        let half = (0.5 * radians).sin();
        let versine = 2.0 * half * half;
        let hi = 1.0 - versine;
        // Exact: 1 - versine is computed with one rounding whose error Fast2Sum recovers.
        let lo = (1.0 - hi) - versine;
        Cosine { hi, lo }
    } else {
        Cosine {
            hi: cosine,
            lo: 0.0,
        }
    };
    let rounded = if radians < 0.25 { accurate.hi } else { cosine };
    Ok((radians, rounded, accurate))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_are_exact() {
        assert_eq!(lon_lat_to_vector(0.0, 90.0).unwrap(), [0.0, 0.0, 1.0]);
        assert_eq!(lon_lat_to_vector(90.0, 0.0).unwrap(), [0.0, 1.0, 0.0]);
        assert_eq!(lon_lat_to_vector(-180.0, 0.0).unwrap(), [-1.0, 0.0, 0.0]);
        assert!((sin_cos_degrees(60.0).1 - 0.5).abs() <= 1.2e-16);
        assert_eq!(sin_cos_degrees(450.0), (1.0, 0.0));
    }

    #[test]
    fn bad_values_are_typed_errors() {
        let deg = RadiusUnit::Degrees;
        assert_eq!(
            Cap::from_vector([0.0; 3], 1.0, deg),
            Err(CapError::ZeroCentre)
        );
        assert!(matches!(
            Cap::from_vector([f64::NAN, 0.0, 1.0], 1.0, deg),
            Err(CapError::NotFinite { what: "x", .. })
        ));
        assert!(matches!(
            Cap::from_vector([0.0, 0.0, 1.0], 90.0, deg),
            Err(CapError::RadiusTooLarge { .. })
        ));
        assert!(matches!(
            Cap::from_vector([0.0, 0.0, 1.0], FRAC_PI_2, RadiusUnit::Radians),
            Err(CapError::RadiusTooLarge { .. })
        ));
        assert_eq!(
            Cap::from_vector([0.0, 0.0, 1.0], -1.0, deg),
            Err(CapError::NegativeRadius(-1.0))
        );
        assert!(Cap::from_vector([0.0, 0.0, 1.0], 0.0, deg).is_ok());
        assert!(matches!(
            Cap::from_lon_lat(0.0, 91.0, 1.0, deg),
            Err(CapError::LatitudeOutOfRange(_))
        ));
        assert!(matches!(
            Cap::from_lon_lat(360.5, 0.0, 1.0, deg),
            Err(CapError::LongitudeOutOfRange(_))
        ));
        assert!(Cap::from_lon_lat(-360.0, 0.0, 1.0, deg).is_ok());
    }

    #[test]
    fn normalisation_survives_extreme_magnitudes() {
        let tiny = normalise([5e-324, 0.0, 5e-324]).unwrap();
        assert!((tiny[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        let huge = normalise([1e308, 1e308, 0.0]).unwrap();
        assert!((huge[1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
    }
}

#[cfg(test)]
mod resolution {
    use super::*;

    /// The radius of a plane `(c, t)`: `atan2(sqrt(|c|^2 - t^2), t)`, with `|c|^2 - t^2`
    /// formed without cancellation (exact products, compensated sum).
    fn plane_radius(row: &Row) -> f64 {
        let c = [row[0], row[1], row[2]];
        let t = row[3];
        let gap = length_excess(c) + (1.0 - t) * (1.0 + t);
        gap.max(0.0).sqrt().atan2(t)
    }

    /// The cosine of the plane's radius is the given one to within `2.3e-16` from 1.1e-8 rad
    /// up, whatever the rounding of the normalised centre (the README's figure); below that
    /// the cap is a point at its exact direction.
    #[test]
    fn plane_radius_error_is_bounded() {
        let mut state = 99u64;
        let mut worst = 0.0f64;
        for step in 0..4000 {
            let r = 1.1e-8 * (1.5e8f64).powf(step as f64 / 4000.0);
            if r >= FRAC_PI_2 {
                break;
            }
            let v = [0, 1, 2].map(|_| {
                (crate::planes::splitmix64(&mut state) >> 11) as f64 / 2f64.powi(52) - 1.0
            });
            let cap = Cap::from_vector(v, r, RadiusUnit::Radians).unwrap();
            assert!(!cap.is_point());
            let rp = plane_radius(&cap.plane());
            // cos r - cos r', without cancellation.
            let error = (2.0 * (0.5 * (rp + r)).sin() * (0.5 * (rp - r)).sin()).abs();
            let bound = 2.3e-16;
            worst = worst.max(error / bound);
            assert!(error <= bound, "r {r}: error {error} > {bound}");
            let d = cap.direction();
            assert!(d.iter().all(|x| x.abs() < 1.0) && d.iter().any(|x| x.abs() >= 0.5));
        }
        assert!(worst > 0.1, "the bound is not loose beyond use: {worst}");
        for r in [0.0, 1e-300, 1e-9, 1.05e-8] {
            let cap = Cap::from_vector([0.3, -0.2, 0.7], r, RadiusUnit::Radians).unwrap();
            assert!(cap.is_point(), "{r}");
            let p = cap.plane();
            assert_eq!(p[3], 1.0);
            assert!(length_excess([p[0], p[1], p[2]]) <= 0.0);
        }
    }

    #[test]
    fn scaling_keeps_the_direction() {
        assert_eq!(
            scale_to_unit_range([3.0, 0.0, -1.0]),
            Some([0.75, 0.0, -0.25])
        );
        assert_eq!(
            scale_to_unit_range([5e-324, 0.0, 0.0]),
            Some([0.5, 0.0, 0.0])
        );
        let largest = scale_to_unit_range([f64::MAX, 0.0, 0.0]).unwrap()[0];
        assert_eq!(largest, 1.0f64.next_down());
        assert_eq!(scale_to_unit_range([0.0; 3]), None);
        assert_eq!(scale_to_unit_range([f64::NAN, 1.0, 0.0]), None);
    }
}
