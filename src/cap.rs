//! The input model: a cap (circle) on the unit sphere, built from a centre and an angular
//! radius, validated once at the boundary.

use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// Mean Earth radius (IUGG), the default sphere radius for radii in kilometres.
pub const EARTH_RADIUS_KM: f64 = 6371.0088;

/// A closed cap `{x on U : angle(x, centre) <= radius}`, `0 <= radius < pi/2`.
///
/// Invariants: `centre` is the input vector normalised once in f64; `cos_radius` is in
/// `(0, 1]`. The homogeneous plane [`Cap::plane`] built from these two is the exact object that
/// every later decision is made on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cap {
    centre: [f64; 3],
    radius: f64,
    cos_radius: f64,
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
        let centre = normalise(centre).ok_or(CapError::ZeroCentre)?;
        let (radius, cos_radius) = radius_and_cosine(radius, unit)?;
        Ok(Cap {
            centre,
            radius,
            cos_radius,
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

    /// `cos(radius)`, in `(0, 1]`.
    pub fn cos_radius(&self) -> f64 {
        self.cos_radius
    }

    /// The homogeneous plane `h = (c, cos r)`: the plane `x . c = cos r` of the circle, and
    /// (up to the factor `cos r`) the dual point `c / cos r`.
    pub fn plane(&self) -> [f64; 4] {
        let [x, y, z] = self.centre;
        [x, y, z, self.cos_radius]
    }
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
    let norm = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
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

/// The radius in radians and its cosine, validated; the cosine is computed in the input unit
/// where that is more accurate (degrees).
fn radius_and_cosine(value: f64, unit: RadiusUnit) -> Result<(f64, f64), CapError> {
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
    Ok((radians, cosine))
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
    }

    #[test]
    fn normalisation_survives_extreme_magnitudes() {
        let tiny = normalise([5e-324, 0.0, 5e-324]).unwrap();
        assert!((tiny[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        let huge = normalise([1e308, 1e308, 0.0]).unwrap();
        assert!((huge[1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
    }
}
