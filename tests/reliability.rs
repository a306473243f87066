//! Point caps, tiny radii and radii next to 90 degrees, as users mean them: each case has an
//! answer known from the geometry (a closed form or the angle the test itself constructs).
//! Fixed seeds throughout.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::components::components;
use spherical_laguerre::locate::Locator;
use spherical_laguerre::union::{cap_contributions, union_boundary};
use spherical_laguerre::{diagram, Cap, Diagram, Method, RadiusUnit};
use std::f64::consts::{FRAC_PI_2, PI};

const DEG: RadiusUnit = RadiusUnit::Degrees;
const RAD: RadiusUnit = RadiusUnit::Radians;

/// Build and certify exactly (panics with the first violations).
fn build(caps: &[Cap], method: Method) -> Diagram {
    let d = diagram(caps, method).expect("non-empty input");
    let certificate = d.certify(caps);
    assert!(
        certificate.is_certified(),
        "{} caps, {}: not certified: {:?}",
        caps.len(),
        method.name(),
        certificate.violations()
    );
    d
}

fn random_unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let n2: f64 = v.iter().map(|x| x * x).sum();
        if n2 > 1e-4 && n2 <= 1.0 {
            let n = n2.sqrt();
            return v.map(|x| x / n);
        }
    }
}

/// A unit vector orthogonal to the unit vector `c`.
fn orthogonal(c: [f64; 3], rng: &mut ChaCha8Rng) -> [f64; 3] {
    let w = random_unit(rng);
    let d = w[0] * c[0] + w[1] * c[1] + w[2] * c[2];
    let p = [0, 1, 2].map(|k| w[k] - d * c[k]);
    let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    p.map(|x| x / n)
}

/// The direction at angle `theta` from `c` towards the orthogonal unit vector `w`.
fn towards(c: [f64; 3], w: [f64; 3], theta: f64) -> [f64; 3] {
    let (s, co) = theta.sin_cos();
    [0, 1, 2].map(|k| c[k] * co + w[k] * s)
}

/// The angle between two vectors, accurate also when it is tiny.
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let cross = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let sin = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    let cos = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    sin.atan2(cos)
}

/// The issue's loop: a point at `d` degrees from the centre of a 20 degree cap is one component
/// with it, inside the union, and adds no area.
#[test]
fn point_inside_a_cap_joins_it() {
    let cap = Cap::from_lon_lat(0.0, 0.0, 20.0, DEG).unwrap();
    for d in [1.0, 3.0, 5.0, 6.0, 6.5, 7.0, 10.0, 19.999] {
        let point = Cap::from_lon_lat(d, 0.0, 0.0, DEG).unwrap();
        for method in [Method::Clip, Method::Hull] {
            let both = build(&[cap, point], method);
            assert_eq!(components(&both).count, 1, "point at {d} deg");
            assert!(Locator::new(&both).in_union(point.direction()), "{d}");
            let alone = union_boundary(&build(&[cap], method)).area;
            let area = union_boundary(&both).area;
            assert!((area - alone).abs() < 1e-14, "{d}: {area} vs {alone}");
            assert_eq!(cap_contributions(&both)[1], 0.0);
        }
    }
    for d in [20.001, 25.0, 90.0, 180.0] {
        let point = Cap::from_lon_lat(d, 0.0, 0.0, DEG).unwrap();
        let both = build(&[cap, point], Method::Clip);
        assert_eq!(components(&both).count, 2, "point at {d} deg");
        assert!(Locator::new(&both).in_union(point.direction()), "{d}");
    }
}

/// Points at random directions (whose normalised centres are often an ulp shorter or longer
/// than 1) inside and outside caps of many sizes: components and membership follow the
/// angle the test placed them at.
#[test]
fn points_follow_their_direction() {
    let mut rng = ChaCha8Rng::seed_from_u64(90);
    for case in 0..400 {
        let c = random_unit(&mut rng);
        let r = 10f64.powf(rng.gen_range(-6.0..0.15));
        let inside = case % 2 == 0;
        let theta = if inside { r * 0.5 } else { r * 1.5 };
        let p = towards(c, orthogonal(c, &mut rng), theta);
        let caps = [
            Cap::from_vector(c, r, RAD).unwrap(),
            Cap::from_vector(p, 0.0, RAD).unwrap(),
        ];
        let d = build(&caps, Method::Clip);
        let expected = if inside { 1 } else { 2 };
        assert_eq!(components(&d).count, expected, "case {case}, r {r}");
        assert!(Locator::new(&d).in_union(p));
        // Two points: one component iff the same direction.
        let twice = [
            caps[1],
            Cap::from_vector(p.map(|x| x * 4.0), 0.0, RAD).unwrap(),
        ];
        assert_eq!(components(&build(&twice, Method::Hull)).count, 1);
    }
}

/// Caps of radius `r` with centres `1.5 r` apart meet, `2.5 r` apart they do not; a cap far
/// too small to resolve still contains its centre.
#[test]
fn small_caps_keep_their_size() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for r in [1e-7, 1e-5, 1e-3] {
        for _ in 0..50 {
            let c = random_unit(&mut rng);
            let w = orthogonal(c, &mut rng);
            for (gap, count) in [(1.5, 1), (2.5, 2)] {
                let caps = [
                    Cap::from_vector(c, r, RAD).unwrap(),
                    Cap::from_vector(towards(c, w, gap * r), r, RAD).unwrap(),
                ];
                for method in [Method::Clip, Method::Hull] {
                    let d = build(&caps, method);
                    assert_eq!(components(&d).count, count, "r {r}, gap {gap} r");
                }
            }
        }
    }
    for r in [1e-300, 1e-12, 1e-9, 1e-8, 1.1e-8, 2e-8, 5e-8] {
        for _ in 0..50 {
            let c = random_unit(&mut rng);
            let caps = [
                Cap::from_vector(c, r, RAD).unwrap(),
                Cap::from_vector(c, 0.0, RAD).unwrap(),
            ];
            let d = build(&caps, Method::Clip);
            assert!(Locator::new(&d).in_union(c), "r {r}");
            assert_eq!(components(&d).count, 1, "r {r}");
        }
    }
}

/// 100,000 directions inside or outside random caps by at least 1e-9 rad (radii from 1e-6 rad
/// to 86 degrees): `in_union` and `components` (the direction as a point cap) agree with the
/// angle they were placed at, against every cap of the diagram.
#[test]
fn membership_with_margins_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut checked = 0;
    for _ in 0..1000 {
        let caps: Vec<(f64, [f64; 3])> = (0..8)
            .map(|_| (10f64.powf(rng.gen_range(-6.0..0.18)), random_unit(&mut rng)))
            .collect();
        let list: Vec<Cap> = caps
            .iter()
            .map(|&(r, c)| Cap::from_vector(c, r, RAD).unwrap())
            .collect();
        let d = build(&list, Method::Clip);
        let locator = Locator::new(&d);
        for q in 0..100 {
            let (r, c) = caps[q % caps.len()];
            let margin = 1e-9 * (1.0 + rng.gen_range(0.0..4.0));
            let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
            let p = towards(c, orthogonal(c, &mut rng), (r + sign * margin).max(0.0));
            // The truth: the placed angle against cap q, the f64 angle against the others,
            // skipped when another cap's circle is within half the margin.
            let mut inside = sign < 0.0;
            let mut clear = true;
            for (k, &(rk, ck)) in caps.iter().enumerate() {
                if k != q % caps.len() {
                    let gap = angle(p, ck) - rk;
                    inside |= gap <= 0.0;
                    clear &= gap.abs() > 5e-10;
                }
            }
            if !clear {
                continue;
            }
            checked += 1;
            assert_eq!(
                locator.in_union(p),
                inside,
                "r {r}, margin {}",
                sign * margin
            );
            if q % 10 == 0 {
                let mut with_point = list.clone();
                with_point.push(Cap::from_vector(p, 0.0, RAD).unwrap());
                let parts = components(&build(&with_point, Method::Hull));
                let alone = components(&d).count;
                assert_eq!(parts.count == alone, inside, "point at margin {margin}");
            }
        }
    }
    assert!(checked > 99_000, "{checked} cases decided");
}

/// Caps within an ulp or so of a hemisphere: the union area against the closed form of
/// hemispheres on the coordinate axes (the part left uncovered is an orthant-like region).
#[test]
fn union_of_near_hemispheres() {
    let near = [
        (89.9999999999999, DEG),
        (89.99999999999, DEG),
        (FRAC_PI_2.next_down(), RAD),
        (FRAC_PI_2.next_down().next_down().next_down(), RAD),
    ];
    let x = [1.0, 0.0, 0.0];
    let y = [0.0, 1.0, 0.0];
    let z = [0.0, 0.0, 1.0];
    let neg = |v: [f64; 3]| v.map(|a: f64| -a);
    // Uncovered by hemispheres at the given axes: none (opposite axes), a quarter sphere
    // (two orthogonal), an eighth (three orthogonal).
    let sets: [(Vec<[f64; 3]>, f64); 5] = [
        (vec![x, y], 3.0 * PI),
        (vec![x, y, z], 3.5 * PI),
        (vec![x, neg(x), y, neg(y)], 4.0 * PI),
        (vec![x, neg(x), y], 4.0 * PI),
        (vec![x, y, neg(z), neg(x)], 4.0 * PI),
    ];
    for (radius, unit) in near {
        for (axes, expected) in &sets {
            let caps: Vec<Cap> = axes
                .iter()
                .map(|&a| Cap::from_vector(a, radius, unit).unwrap())
                .collect();
            for method in [Method::Clip, Method::Hull] {
                let d = build(&caps, method);
                let area = union_boundary(&d).area;
                let sum: f64 = cap_contributions(&d).iter().sum();
                assert!(
                    (area - expected).abs() < 1e-9 && (sum - expected).abs() < 1e-9,
                    "{} axes, radius {radius}: area {area}, contributions {sum}, not {expected}",
                    axes.len()
                );
            }
        }
    }
}

/// The union's arcs are bit-for-bit the same whichever method built the diagram, and its
/// area and contributions agree to the last digits (random caps, some with vertices of degree 4 from caps on a grid).
#[test]
fn union_does_not_depend_on_the_method() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for case in 0..60 {
        let n = rng.gen_range(5..60);
        let caps: Vec<Cap> = (0..n)
            .map(|_| {
                let r = rng.gen_range(0.05..0.6);
                if case % 3 == 0 {
                    let lon = 30.0 * rng.gen_range(0..12) as f64;
                    let lat = 30.0 * rng.gen_range(-2..3) as f64;
                    Cap::from_lon_lat(lon, lat, 20.0, DEG).unwrap()
                } else {
                    Cap::from_vector(random_unit(&mut rng), r, RAD).unwrap()
                }
            })
            .collect();
        let clip = build(&caps, Method::Clip);
        let hull = build(&caps, Method::Hull);
        let (u, v) = (union_boundary(&clip), union_boundary(&hull));
        assert_eq!(u.loops, v.loops, "case {case}");
        // Areas agree to the last digits (a cell wholly inside its cap contributes the
        // diagram's own rounded cell area).
        assert!((u.area - v.area).abs() <= 1e-13 * u.area, "case {case}");
        let (a, b) = (cap_contributions(&clip), cap_contributions(&hull));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-13 * x.abs().max(1e-300), "case {case}");
        }
    }
}

/// The area of the union of `caps` (centre, radius in rad) by seeded Monte Carlo with plain
/// f64 dot products: an oracle independent of the diagram and of the union's geometry.
fn sampled_union_area(caps: &[([f64; 3], f64)], samples: usize, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit: Vec<([f64; 3], f64)> = caps
        .iter()
        .map(|&(c, r)| {
            let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            (c.map(|x| x / n), r.cos())
        })
        .collect();
    let mut hits = 0usize;
    for _ in 0..samples {
        // Archimedes: z uniform in [-1, 1] and a uniform longitude give a uniform direction.
        let z: f64 = rng.gen_range(-1.0..1.0);
        let phi: f64 = rng.gen_range(0.0..2.0 * PI);
        let s = (1.0 - z * z).sqrt();
        let u = [s * phi.cos(), s * phi.sin(), z];
        hits += usize::from(
            unit.iter()
                .any(|(c, t)| u[0] * c[0] + u[1] * c[1] + u[2] * c[2] >= *t),
        );
    }
    4.0 * PI * hits as f64 / samples as f64
}

/// A cap one ulp below 90 degrees with two caps crossing it (found by the property tests):
/// the crossing points of the near-hemisphere's circle were built from a cancelling
/// difference, its piece came out as 4 pi, and the area as 13.33 sr instead of about 7.05.
/// Also random sets with one or two such caps, against Monte Carlo (standard deviation at
/// most 0.02 sr; the bound is five of them).
#[test]
fn union_with_a_near_hemisphere_matches_sampling() {
    let found = [
        ([2.0, 1.0, -1.0], 0.7701505370019974),
        ([2.0, -2.0, 1.0], 1.0469752262984238),
        ([2.0, -2.0, -2.0], FRAC_PI_2.next_down()),
    ];
    let mut sets = vec![found.to_vec()];
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for case in 0..30 {
        let n = rng.gen_range(2..6);
        let set: Vec<([f64; 3], f64)> = (0..n)
            .map(|k| {
                let r = if k == 0 || (case % 3 == 0 && k == 1) {
                    FRAC_PI_2.next_down()
                } else {
                    rng.gen_range(0.05..1.5)
                };
                (random_unit(&mut rng), r)
            })
            .collect();
        sets.push(set);
    }
    for (case, set) in sets.iter().enumerate() {
        let caps: Vec<Cap> = set
            .iter()
            .map(|&(c, r)| Cap::from_vector(c, r, RAD).unwrap())
            .collect();
        let expected = sampled_union_area(set, 100_000, case as u64);
        for method in [Method::Clip, Method::Hull] {
            let d = build(&caps, method);
            let area = union_boundary(&d).area;
            let sum: f64 = cap_contributions(&d).iter().sum();
            assert!(
                (area - expected).abs() < 0.1 && (sum - area).abs() < 1e-12,
                "case {case} ({method:?}): area {area}, contributions {sum}, sampled {expected}"
            );
        }
    }
}

/// Two caps one ulp below 90 degrees whose centres are less than 1e-300 rad apart (found by the
/// property tests): their circles cross, and the cross product of the centres underflowed, so
/// the crossing points and the area were NaN. The union is one such cap, `2 pi (1 - cos r)`.
#[test]
fn union_of_caps_with_centres_a_subnormal_apart() {
    let r = FRAC_PI_2.next_down();
    let pairs = [
        (
            [0.0, -1.609503545427571e258, 0.0],
            [0.0, -1.2068501218334638e162, 2.9813159243861873e-162],
        ),
        (
            [-0.0, -4.619791713038435e-132, 0.0],
            [0.0, -4.064304818733497e50, -1.0040166925816281e-273],
        ),
    ];
    let expected = 2.0 * PI * (1.0 - r.cos());
    for (a, b) in pairs {
        let caps = [
            Cap::from_vector(a, r, RAD).unwrap(),
            Cap::from_vector(b, r, RAD).unwrap(),
        ];
        for method in [Method::Clip, Method::Hull] {
            let area = union_boundary(&build(&caps, method)).area;
            assert!(
                (area - expected).abs() < 1e-12,
                "{method:?}: {area}, not {expected}"
            );
        }
    }
}

/// Cell areas of a lune diagram with a far dual point beside two nearly equal ones (found by
/// the property tests): the near-hemisphere's lune has an angle next to pi, and reading the
/// sign of a tiny cross product gave it the area -2 pi. Areas against brute-force ownership
/// of 100,000 sampled directions (standard deviation at most 0.02 sr; the bound is five).
#[test]
fn lune_next_to_a_hemisphere_has_its_area() {
    let rows = [
        ([0.23453956980694574, 0.0, -0.5997942328707332], 1e-7),
        ([0.2345395698069458, 0.0, -0.5997942328707332], 1e-7),
        (
            [0.525071378024393, -0.7972923122503419, -0.5794556371387439],
            1.5707963267948963,
        ),
    ];
    let caps: Vec<Cap> = rows
        .iter()
        .map(|&(c, r)| Cap::from_vector(c, r, RAD).expect("valid cap"))
        .collect();
    let unit: Vec<([f64; 3], f64)> = rows
        .iter()
        .map(|&(c, r)| {
            let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            (c.map(|x| x / n), r.cos())
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let samples = 100_000;
    let mut owned = [0usize; 3];
    for _ in 0..samples {
        let u = random_unit(&mut rng);
        let proximity = |(c, t): &([f64; 3], f64)| (u[0] * c[0] + u[1] * c[1] + u[2] * c[2]) / t;
        let owner = (0..3)
            .max_by(|&a, &b| proximity(&unit[a]).total_cmp(&proximity(&unit[b])))
            .expect("three caps");
        owned[owner] += 1;
    }
    for method in [Method::Clip, Method::Hull] {
        let d = build(&caps, method);
        let areas: Vec<f64> = (0..3)
            .map(|i| d.cell(i).map_or(0.0, |cell| cell.area))
            .collect();
        let total: f64 = areas.iter().sum();
        assert!((total - 4.0 * PI).abs() < 1e-12, "{method:?}: {areas:?}");
        assert!(areas.iter().all(|&a| a >= 0.0), "{method:?}: {areas:?}");
        // The two tiny caps are one ulp apart, so the line between their cells depends on the
        // rounding of their normalised centres, which the sampling does not reproduce: only
        // the near-hemisphere's cell and the two together are compared.
        let sampled = |count: usize| 4.0 * PI * count as f64 / samples as f64;
        let pairs = [
            (areas[2], sampled(owned[2])),
            (areas[0] + areas[1], sampled(owned[0] + owned[1])),
        ];
        for (area, sampled) in pairs {
            assert!(
                (area - sampled).abs() < 0.1,
                "{method:?}: area {area}, sampled {sampled}"
            );
        }
    }
}

/// Cell areas of a lune diagram whose bisector normals are tiny (found by the property tests):
/// a point at the north pole and two near-hemispheres centred 1e-154 rad apart at the south
/// pole. The point owns the northern hemisphere (its bisector with either near-hemisphere is
/// the equator) and the near-hemispheres, of equal radius, split the southern one along a
/// meridian: areas pi, 2 pi and pi. The squared sine of a lune's angle underflowed, and both
/// near-hemispheres got the area 0.
#[test]
fn lunes_with_tiny_bisector_normals_have_their_areas() {
    let rows = [
        ([0.0, 0.0, -5e-324], 1.5707963267948963),
        ([0.0, 0.0, 5e-324], 0.0),
        (
            [0.0, 1.7561635020677028e-41, -1.880586141814403e113],
            1.5707963267948963,
        ),
    ];
    let caps: Vec<Cap> = rows
        .iter()
        .map(|&(c, r)| Cap::from_vector(c, r, RAD).expect("valid cap"))
        .collect();
    for method in [Method::Clip, Method::Hull] {
        let d = build(&caps, method);
        let areas: Vec<f64> = (0..3)
            .map(|i| d.cell(i).map_or(0.0, |cell| cell.area))
            .collect();
        for (area, expected) in areas.iter().zip([PI, 2.0 * PI, PI]) {
            assert!((area - expected).abs() < 1e-12, "{method:?}: {areas:?}");
        }
    }
}

/// The area of a near-hemisphere whose three vertices lie next to one great circle (found by
/// the property tests): points at +x and at +z, a second point 3e-92 rad from +x, and a cap of
/// radius next to 90 degrees centred at +x. The near-hemisphere owns about the half `x > 0`
/// (area 2 pi), the point at +z owns the part of `x < 0` above the plane `z = x` (a lune of
/// angle 3 pi / 4, area 3 pi / 2), and the two points near +x share the rest (pi / 2). The
/// triangle fan gave the near-hemisphere the area 0.
#[test]
fn near_hemisphere_with_vertices_on_a_great_circle_has_its_area() {
    let rows = [
        ([4.3434633212424724e225, 0.0, -0.0], 0.0),
        ([0.0, 2.6650987471110637e-162, 1.7328546627312757e-144], 0.0),
        (
            [1.0559690125738139e-159, -6.327942601541751e-254, -0.0],
            1.5707963267948963,
        ),
        (
            [
                5.734316142926578e155,
                -1.7593933690745082e64,
                1.526030490405739e46,
            ],
            0.0,
        ),
    ];
    let caps: Vec<Cap> = rows
        .iter()
        .map(|&(c, r)| Cap::from_vector(c, r, RAD).expect("valid cap"))
        .collect();
    for method in [Method::Clip, Method::Hull] {
        let d = build(&caps, method);
        let area = |i: u32| d.cell(i).map_or(0.0, |cell| cell.area);
        let parts = [area(2), area(1), area(0) + area(3)];
        for (got, expected) in parts.iter().zip([2.0 * PI, 1.5 * PI, 0.5 * PI]) {
            assert!((got - expected).abs() < 1e-12, "{method:?}: {parts:?}");
        }
    }
}

/// Two overlapping caps far smaller than a big cap, centred on its circle: the big circle is
/// covered only on an arc of a few times their radius, so the arc of the big circle inside its
/// cell is nearly a full turn, from the exit on one small cap's edge round to the entry on the
/// other's. That exit lies just after the entry along the circle; the union had taken the arc
/// as nothing (union area about 1e-7 sr instead of the big cap's), because the arc's exact
/// placement assumed that an exit outside the entry's cap comes just before the entry, which
/// is false when the circle's part inside that cap is tiny.
#[test]
fn an_arc_that_is_nearly_a_full_turn_between_two_small_caps_is_kept() {
    let cap_area = |r: f64| 2.0 * PI * (1.0 - r.cos());
    let mut rng = ChaCha8Rng::seed_from_u64(9_4);
    for big in [0.3, 1.0, 1.5] {
        for small in [1.2e-8, 1e-7, 1e-6, 1e-4] {
            for apart in [0.3, 1.0, 1.9] {
                let c = random_unit(&mut rng);
                let e1 = orthogonal(c, &mut rng);
                let e2 = [
                    c[1] * e1[2] - c[2] * e1[1],
                    c[2] * e1[0] - c[0] * e1[2],
                    c[0] * e1[1] - c[1] * e1[0],
                ];
                let on_circle = |phi: f64| {
                    let w = [0, 1, 2].map(|k| e1[k] * phi.cos() + e2[k] * phi.sin());
                    towards(c, w, big)
                };
                let phi = rng.gen_range(0.0..2.0 * PI);
                let step = apart * small / big.sin();
                let caps = [
                    Cap::from_vector(c, big, RAD).unwrap(),
                    Cap::from_vector(on_circle(phi), small, RAD).unwrap(),
                    Cap::from_vector(on_circle(phi + step), small, RAD).unwrap(),
                ];
                for method in [Method::Clip, Method::Hull] {
                    let d = build(&caps, method);
                    let area = union_boundary(&d).area;
                    let sum: f64 = cap_contributions(&d).iter().sum();
                    // At least the big cap, at most all three.
                    let (low, high) = (cap_area(big), cap_area(big) + 2.0 * cap_area(small));
                    let slack = 1e-12 * low;
                    assert!(
                        area > low - slack && area < high + slack,
                        "{}: big {big}, small {small}, apart {apart}: area {area} not in \
                         [{low}, {high}]",
                        method.name()
                    );
                    assert!((sum - area).abs() <= slack, "{sum} vs {area}");
                }
            }
        }
    }
}

/// Two caps next to 90 degrees whose centres differ only by subnormal entries, over a third
/// cap at the opposite pole (found by the fuzz harness): the third cap owns the far hemisphere
/// and the two near-hemispheres split the near one along the great circle between them, by
/// symmetry into quarters of the sphere: areas pi, pi and 2 pi. The bisector normal of the two
/// near-hemispheres, `c_a t_b - c_b t_a`, is about `1e-310 * 1e-15` and underflowed to zero, so
/// the turning angle at its vertices was lost and each near-hemisphere got the area 2 pi.
#[test]
fn near_hemispheres_a_subnormal_apart_split_their_hemisphere() {
    let mut tried = 0;
    for offset in [5e-324, 1e-315, 1e-310, 1e-300, 1e-290, 1e-200] {
        for r in [FRAC_PI_2.next_down(), 1.5707963267948952, FRAC_PI_2 - 1e-12] {
            for (axis, side) in [(2, 1.0), (0, -1.0), (1, 1.0)] {
                for opposite in [0.0, 0.3] {
                    // Coordinates (across, along the pair, axis) in a rotated frame: exact.
                    let frame = |v: [f64; 3]| {
                        let mut out = [0.0; 3];
                        out[axis] = side * v[2];
                        out[(axis + 1) % 3] = v[0];
                        out[(axis + 2) % 3] = v[1];
                        out
                    };
                    let caps = [
                        Cap::from_vector(frame([offset, 0.0, 1.0]), r, RAD).unwrap(),
                        Cap::from_vector(frame([-offset, 0.0, 1.0]), r, RAD).unwrap(),
                        Cap::from_vector(frame([0.0, 0.0, -1.0]), opposite, RAD).unwrap(),
                    ];
                    for method in [Method::Clip, Method::Hull] {
                        let d = build(&caps, method);
                        let areas: Vec<f64> = (0..3)
                            .map(|i| d.cell(i).map_or(0.0, |cell| cell.area))
                            .collect();
                        for (area, expected) in areas.iter().zip([PI, PI, 2.0 * PI]) {
                            assert!(
                                (area - expected).abs() < 1e-12,
                                "{method:?}, offset {offset:e}, radius {r}, axis {axis}: \
                                 {areas:?}"
                            );
                        }
                        tried += 1;
                    }
                }
            }
        }
    }
    assert_eq!(tried, 216);
}
