//! Caps from fuzz bytes: the first byte picks an adversarial family, the rest its parameters.
//! Every byte string decodes to some input (missing bytes read as zero), so mutating any byte
//! moves to a nearby input of the same or another family.

use crate::cap::{Cap, RadiusUnit, EARTH_RADIUS_KM};
use crate::vector::cross;
use std::f64::consts::FRAC_PI_2;

/// The bytes of one case, read from the front.
pub(super) struct Bytes<'a> {
    data: &'a [u8],
    position: usize,
}

impl<'a> Bytes<'a> {
    pub(super) fn new(data: &'a [u8]) -> Bytes<'a> {
        Bytes { data, position: 0 }
    }

    fn byte(&mut self) -> u8 {
        let b = self.data.get(self.position).copied().unwrap_or(0);
        self.position += 1;
        b
    }

    fn word(&mut self) -> u64 {
        (0..8).fold(0, |w, _| w << 8 | u64::from(self.byte()))
    }

    /// A number in `0..n` (`n >= 1`).
    fn below(&mut self, n: usize) -> usize {
        self.byte() as usize % n
    }

    /// A number in `[0, 1)` with 16 bits.
    fn unit(&mut self) -> f64 {
        f64::from(u16::from(self.byte()) << 8 | u16::from(self.byte())) / 65536.0
    }

    /// A number in `[lo, hi)`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Values that are hard on f64 arithmetic: signed zeros, subnormals, extremes, ulps next to 1.
const SPECIAL: [f64; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    3.0,
    1.0 + f64::EPSILON,
    1.0 - f64::EPSILON / 2.0,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e-300,
    1e300,
    f64::MAX,
    -f64::MAX,
    0.1,
    1.0 / 3.0,
    1e-160,
    1e160,
    std::f64::consts::FRAC_1_SQRT_2,
    0.577_350_269_189_625_8,
    6.7e-309,
];

/// A radius in radians, the troublesome sizes over-represented: zero, just above and below the
/// resolution limit (about 1.05e-8 rad, where the cosine rounds to 1), tiny, next to 90°.
fn radius(b: &mut Bytes) -> f64 {
    match b.below(12) {
        0 => 0.0,
        1 => {
            let x = f64::from_bits(b.word()).abs();
            if x < FRAC_PI_2 {
                x
            } else {
                0.0
            }
        }
        2 => 1e-9 * b.range(0.5, 2.0),
        3 => 1.053_671_212_772_350_9e-8 * b.range(0.9, 1.1),
        4 => 10f64.powf(b.range(-7.0, -3.0)),
        5 => {
            let mut r = FRAC_PI_2;
            for _ in 0..1 + b.below(16) {
                r = r.next_down();
            }
            r
        }
        6 => (90.0 - 10f64.powf(b.range(-13.0, -5.0))).to_radians(),
        7 => FRAC_PI_2 * b.unit(),
        _ => b.range(0.01, 0.6),
    }
}

/// A unit vector from two angles (degrees), not exact.
fn lon_lat(lon: f64, lat: f64) -> [f64; 3] {
    crate::cap::lon_lat_to_vector(lon, lat).unwrap_or([1.0, 0.0, 0.0])
}

/// The caps of one case, each with what it was built from (invalid decoded caps are
/// dropped, as a reader would reject them).
pub(super) fn decode(data: &[u8]) -> Vec<(Spec, Cap)> {
    let mut b = Bytes::new(data);
    let mut specs = Vec::new();
    family(&mut b, &mut specs, true);
    specs
        .into_iter()
        .filter_map(|(c, r, unit)| Some(((c, r, unit), Cap::from_vector(c, r, unit).ok()?)))
        .collect()
}

/// A cap as decoded: the arguments of [`Cap::from_vector`].
pub(super) type Spec = ([f64; 3], f64, RadiusUnit);

const RAD: RadiusUnit = RadiusUnit::Radians;

fn family(b: &mut Bytes, out: &mut Vec<Spec>, may_nest: bool) {
    match b.below(13) {
        // Raw bit patterns: any f64 (the invalid ones are dropped).
        0 => {
            for _ in 0..1 + b.below(10) {
                let c = [0, 1, 2].map(|_| f64::from_bits(b.word()));
                out.push((c, radius(b), RAD));
            }
        }
        // Coordinates from the special values.
        1 => {
            for _ in 0..1 + b.below(12) {
                let c = [0, 1, 2].map(|_| SPECIAL[b.below(SPECIAL.len())]);
                out.push((c, radius(b), RAD));
            }
        }
        // A coarse integer grid, scaled by a power of two per cap (the same direction).
        2 => {
            for _ in 0..1 + b.below(16) {
                let scale = 2f64.powi(b.below(41) as i32 * 50 - 1000);
                let c = [0, 1, 2].map(|_| (b.below(7) as f64 - 3.0) * scale);
                out.push((c, radius(b), RAD));
            }
        }
        // A longitude/latitude lattice in degrees.
        3 => {
            let step = [15.0, 30.0, 45.0, 60.0, 90.0, 36.0, 360.0 / 7.0][b.below(7)];
            for _ in 0..1 + b.below(16) {
                let lon = step * b.below(25) as f64 - 180.0;
                let lat = (step * b.below(13) as f64 - 90.0).clamp(-90.0, 90.0);
                let r = 10f64.powf(b.range(-8.0, 1.9));
                out.push((lon_lat(lon, lat), r, RadiusUnit::Degrees));
            }
        }
        // Cocircular: a ring of equal caps (a great circle at latitude 0), maybe with the poles.
        4 => {
            let lat = if b.below(3) == 0 {
                0.0
            } else {
                b.range(-89.0, 89.0)
            };
            let n = 3 + b.below(14);
            let offset = b.range(0.0, 360.0);
            let equal = b.below(2) == 0;
            let common = radius(b);
            for k in 0..n {
                let r = if equal { common } else { radius(b) };
                out.push((lon_lat(offset + 360.0 * k as f64 / n as f64, lat), r, RAD));
            }
            if b.below(2) == 0 {
                out.push(([0.0, 0.0, 1.0], radius(b), RAD));
                out.push(([0.0, 0.0, -1.0], radius(b), RAD));
            }
        }
        // Exactly on one tilted great circle: integer vectors orthogonal to an integer normal.
        5 => {
            let n = [0, 1, 2].map(|_| b.below(5) as f64 - 2.0);
            let n = if n == [0.0; 3] { [1.0, 1.0, 1.0] } else { n };
            let e = if n[0] != 0.0 || n[1] != 0.0 {
                [0.0, 0.0, 1.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            let a = cross(n, e);
            let c = cross(n, a);
            let common = radius(b);
            for _ in 0..2 + b.below(12) {
                let (p, q) = (b.below(9) as f64 - 4.0, b.below(9) as f64 - 4.0);
                let v = [0, 1, 2].map(|k| p * a[k] + q * c[k]);
                let r = if b.below(2) == 0 { common } else { radius(b) };
                out.push((v, r, RAD));
            }
        }
        // A tiny cluster: offsets of 1e-4 down to 1e-16 around one direction.
        6 => {
            let base = lon_lat(b.range(-180.0, 180.0), b.range(-90.0, 90.0));
            let size = 10f64.powf(-b.range(4.0, 16.0));
            for _ in 0..1 + b.below(14) {
                let c = [0, 1, 2].map(|k| base[k] + size * b.range(-1.0, 1.0));
                let r = if b.below(3) == 0 {
                    0.0
                } else {
                    size * b.range(0.0, 3.0)
                };
                out.push((c, r, RAD));
            }
        }
        // Duplicates and near-duplicates: copies scaled by powers of two or moved by ulps.
        7 => {
            let bases: Vec<Spec> = (0..1 + b.below(3))
                .map(|_| {
                    let c = [0, 1, 2].map(|_| b.range(-1.0, 1.0));
                    (c, radius(b), RAD)
                })
                .collect();
            out.extend(bases.iter().copied());
            for _ in 0..1 + b.below(12) {
                let (mut c, mut r, unit) = bases[b.below(bases.len())];
                match b.below(4) {
                    0 => c = c.map(|x| x * 2f64.powi(b.below(9) as i32 - 4)),
                    1 => c[b.below(3)] = c[b.below(3)].next_up(),
                    2 => r = r.next_up(),
                    _ => {}
                }
                out.push((c, r, unit));
            }
        }
        // Tangent in real arithmetic: a chain along the equator, each cap touching the next.
        8 => {
            let mut lon = b.range(-180.0, 180.0);
            let mut previous = b.range(0.0, 40.0);
            out.push((lon_lat(lon, 0.0), previous, RadiusUnit::Degrees));
            for _ in 0..1 + b.below(8) {
                let r = if b.below(4) == 0 {
                    0.0
                } else {
                    b.range(0.0, 40.0)
                };
                lon += previous + r;
                out.push((lon_lat(lon, 0.0), r, RadiusUnit::Degrees));
                previous = r;
            }
        }
        // Radii next to 90°, on the axes or anywhere.
        9 => {
            for _ in 0..2 + b.below(5) {
                let c = if b.below(2) == 0 {
                    let mut c = [0.0; 3];
                    c[b.below(3)] = if b.below(2) == 0 { 1.0 } else { -1.0 };
                    c
                } else {
                    [0, 1, 2].map(|_| b.range(-1.0, 1.0))
                };
                let mut r = FRAC_PI_2;
                for _ in 0..1 + b.below(4) {
                    r = r.next_down();
                }
                if b.below(3) == 0 {
                    r = radius(b);
                }
                out.push((c, r, RAD));
            }
        }
        // Antipodal pairs.
        10 => {
            for _ in 0..1 + b.below(6) {
                let c = [0, 1, 2].map(|_| b.range(-1.0, 1.0));
                out.push((c, radius(b), RAD));
                out.push((c.map(|x| -x), radius(b), RAD));
            }
        }
        // Radii in km on the Earth.
        11 => {
            let km = RadiusUnit::Kilometres {
                sphere_radius_km: EARTH_RADIUS_KM,
            };
            for _ in 0..1 + b.below(16) {
                let c = lon_lat(b.range(-180.0, 180.0), b.range(-90.0, 90.0));
                out.push((c, 10f64.powf(b.range(-6.0, 4.0)), km));
            }
        }
        // Two families at once.
        _ if may_nest => {
            family(b, out, false);
            family(b, out, false);
        }
        _ => {
            for _ in 0..1 + b.below(20) {
                let c = lon_lat(b.range(-180.0, 180.0), b.range(-90.0, 90.0));
                out.push((c, radius(b), RAD));
            }
        }
    }
}
