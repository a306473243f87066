//! Wrong answers the fuzz harness (`scripts/fuzz`) found, each reduced to a few caps, with
//! the answer known from the geometry.

use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
use std::f64::consts::PI;

const RAD: RadiusUnit = RadiusUnit::Radians;

fn caps(specs: &[([f64; 3], f64)]) -> Vec<Cap> {
    specs
        .iter()
        .map(|&(c, r)| Cap::from_vector(c, r, RAD).expect("valid cap"))
        .collect()
}

/// Two tiny caps at the north pole whose centres differ by 1e-300 split the northern
/// hemisphere along a meridian; the southern one belongs to the larger of two caps at the
/// south pole. The bisector normal of the two northern caps has entries near 1e-300, and the
/// turning angles of the cells' areas squared it to zero: each half came out as 2 pi.
#[test]
fn cells_split_by_a_bisector_of_caps_1e_300_apart_have_their_area() {
    let caps = caps(&[
        ([1e-300, 0.0, 1.0], 1.08e-8),
        ([1e-300, -1e-300, 1.0], 1.14e-8),
        ([0.0, 0.0, -1.0], 0.0),
        ([1e-300, 1e-300, -1.0], 0.33),
    ]);
    for method in [Method::Clip, Method::Hull] {
        let d = diagram(&caps, method).unwrap();
        assert!(d.certify(&caps).is_certified(), "{}", method.name());
        assert_eq!(d.validate(), Ok(()), "{}", method.name());
        let area = |i| d.cell(i).map_or(0.0, |c| c.area);
        assert!(
            (area(0) - PI).abs() < 1e-9,
            "{}: {}",
            method.name(),
            area(0)
        );
        assert!(
            (area(1) - PI).abs() < 1e-9,
            "{}: {}",
            method.name(),
            area(1)
        );
        assert!(area(2) < 1e-9, "{}: {}", method.name(), area(2));
        assert!(
            (area(3) - 2.0 * PI).abs() < 1e-9,
            "{}: {}",
            method.name(),
            area(3)
        );
    }
}

/// Two point caps at +x (their directions a subnormal apart), a larger cap around them and a
/// point at `d`: the cells of the two points fill the lune `x < 0`, `u . x > u . d`. One of
/// them is a triangle with two nearly antipodal corners, each at about 90 degrees from the
/// first: the fan of triangles from that corner cancelled to nothing and gave pi / 2.
#[test]
fn a_triangle_with_nearly_antipodal_corners_has_its_area() {
    let d = [0.1, 0.577_350_269_189_625_8, 6.7e-309];
    let caps = caps(&[
        ([1e-160, -0.0, -0.0], 0.0),
        ([1e160, 6.7e-309, 0.1], 0.496_460_113_525_390_6),
        (d, 0.0),
        ([1.0, 5e-324, 5e-324], 9.483_040_914_951_158e-9),
    ]);
    // The lune between the great circles x = 0 and (x - d) . u = 0, d normalised.
    let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let (dx, dy) = (d[0] / length, d[1] / length);
    let inward = [1.0 - dx, -dy];
    let cos = -inward[0] / (inward[0] * inward[0] + inward[1] * inward[1]).sqrt();
    let lune = 2.0 * (PI - cos.acos());
    for method in [Method::Clip, Method::Hull] {
        let d = diagram(&caps, method).unwrap();
        assert!(d.certify(&caps).is_certified(), "{}", method.name());
        assert_eq!(d.validate(), Ok(()), "{}", method.name());
        let area = |i| d.cell(i).map_or(0.0, |c| c.area);
        let points = area(0) + area(3);
        assert!(
            (points - lune).abs() < 1e-9,
            "{}: {points} vs {lune}",
            method.name()
        );
    }
}

/// A cap of nearly 90 degrees at the north pole, whose circle runs along the equator between
/// two nearly tangent caps centred on it: the arc of the big circle between them is about
/// 1e-13 rad, and its two ends, each the crossing of the big circle with a far smaller one,
/// are only accurate to about 5e-14 rad. They came out in the wrong order, the arc counted
/// as a full turn, and the union's area as 13.0 sr (more than 4 pi).
#[test]
fn an_arc_between_nearly_tangent_caps_is_not_a_full_turn() {
    let caps = caps(&[
        (
            [-0.831_593_875_630_707_9, -0.555_384_214_768_027_8, 0.0],
            0.002_194_444_738_225_292_3,
        ),
        (
            [-0.431_278_211_783_226_56, -0.902_218_988_960_586_2, 0.0],
            0.533_867_924_761_644_4,
        ),
        ([0.0, 0.0, 1.0], 1.570_796_326_794_895_7),
    ]);
    // Caps 0 and 1 are centred on the equator, so half of each lies below it; the circle of
    // cap 2 is 1e-15 above the equator, and caps 0 and 1 overlap by far less than 1e-6 sr.
    let cap_area = |r: f64| 2.0 * PI * (1.0 - r.cos());
    let expected = 2.0 * PI
        + 0.5 * (cap_area(0.002_194_444_738_225_292_3) + cap_area(0.533_867_924_761_644_4));
    for method in [Method::Clip, Method::Hull] {
        let d = diagram(&caps, method).unwrap();
        let area: f64 = spherical_laguerre::cap_contributions(&d).iter().sum();
        assert!(
            (area - expected).abs() < 1e-6,
            "{}: union area {area} against {expected}",
            method.name()
        );
    }
}
