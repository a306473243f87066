//! The degenerate and small families of `papers/degenerate-cases.md`, with expectations worked out by
//! hand, for both methods. Every diagram is validated (`common::build`) and checked against
//! brute force. Ordered by size.

mod common;

use approx::assert_relative_eq;
use common::*;
use spherical_laguerre::{compare, Cap, Diagram, Method};
use std::f64::consts::PI;

const METHODS: [Method; 2] = [Method::Clip, Method::Hull];

/// Build with each method, validate, check brute force, and hand the diagram to `expect`.
fn each_method(name: &str, caps: &[Cap], expect: impl Fn(&Diagram)) {
    for method in METHODS {
        let diagram = build(name, caps, method);
        check_brute_force(name, &diagram, 1, 500, 1);
        expect(&diagram);
    }
}

fn degrees(diagram: &Diagram) -> Vec<usize> {
    let mut d: Vec<usize> = diagram.vertex_cells().iter().map(Vec::len).collect();
    d.sort_unstable();
    d
}

fn area(diagram: &Diagram, i: u32) -> f64 {
    diagram.cell(i).map_or(0.0, |c| c.area)
}

#[test]
fn empty_input_is_an_error() {
    for method in METHODS {
        assert!(spherical_laguerre::diagram(&[], method).is_err());
    }
}

#[test]
fn one_cap_owns_the_sphere() {
    each_method("one", &[cap([0.2, -0.4, 0.7], 0.3)], |d| {
        assert_eq!(d.nonempty_count(), 1);
        assert!(d.vertices().is_empty() && d.edges().is_empty());
        assert_relative_eq!(area(d, 0), 4.0 * PI, max_relative = 1e-12);
    });
}

#[test]
fn two_caps_split_the_sphere_in_halves() {
    let caps = [cap([0.0, 0.0, 1.0], 0.2), cap([1.0, 0.0, 0.0], 0.4)];
    each_method("two", &caps, |d| {
        assert_eq!(d.nonempty_count(), 2);
        assert_eq!(d.edges().len(), 1);
        assert_eq!(d.edges()[0].vertices, None);
        assert_relative_eq!(area(d, 0), 2.0 * PI, max_relative = 1e-12);
        assert_relative_eq!(area(d, 1), 2.0 * PI, max_relative = 1e-12);
    });
}

#[test]
fn two_equal_caps_are_two_cells() {
    let caps = [cap([0.0, 0.0, 1.0], 0.2), cap([0.0, 0.0, 1.0], 0.2)];
    each_method("two equal", &caps, |d| {
        assert_eq!(d.nonempty_count(), 1);
        assert_eq!(d.duplicates(), vec![[1, 0]]);
    });
}

#[test]
fn concentric_caps_bigger_owns_the_near_hemisphere() {
    let centre = [0.2, 0.3, 0.9];
    each_method("concentric", &concentric(centre, &[0.1, 0.7]), |d| {
        assert_eq!(d.nonempty_count(), 2);
        assert_eq!(maximisers(&rows(d), centre), vec![1]);
        assert_eq!(maximisers(&rows(d), centre.map(|x| -x)), vec![0]);
        // The bisector is the great circle at pi/2 from the centre.
        let n = d.edge_normal(&d.edges()[0]);
        let c = normalise(centre).unwrap();
        assert!((dot(n, c).abs() - 1.0).abs() < 1e-12);
    });
}

#[test]
fn concentric_middle_caps_are_empty() {
    let caps = concentric([0.2, 0.3, 0.9], &[0.1, 0.7, 0.3, 1.2]);
    each_method("concentric four", &caps, |d| {
        assert_eq!(d.nonempty_count(), 2);
        assert!(d.cell(0).is_some() && d.cell(3).is_some());
    });
}

#[test]
fn antipodal_pair_is_two_hemispheres() {
    each_method("antipodal pair", &antipodal_pairs(6, 1), |d| {
        assert_eq!(d.nonempty_count(), 2);
        assert_eq!(d.edges().len(), 1);
    });
}

#[test]
fn three_caps_are_three_lunes() {
    let caps = [
        cap([0.0, 0.0, 1.0], 0.2),
        cap([1.0, 0.0, 0.0], 0.4),
        cap([0.0, 1.0, 0.3], 0.1),
    ];
    each_method("three", &caps, |d| {
        assert_eq!(d.nonempty_count(), 3);
        assert_eq!(d.vertices().len(), 2);
        assert_eq!(degrees(d), vec![3, 3]);
        let (a, b) = (d.vertices()[0], d.vertices()[1]);
        assert!(
            (dot(a, b) + 1.0).abs() < 1e-12,
            "the two vertices are antipodal"
        );
    });
}

/// Three caps whose polygon normal has a tiny x component (the exact axis of the flat case):
/// a builder that trusted the sign of that rounded component reversed every lune.
#[test]
fn three_lunes_keep_their_orientation_when_the_normal_is_nearly_perpendicular_to_the_axis() {
    let caps = [
        cap(
            [
                -1.4477680545790386,
                -0.24407058280682292,
                -1.1686425289665343,
            ],
            1.0087707769967431,
        ),
        cap(
            [0.8026477449500365, 0.1809654221105698, 0.7244788483397422],
            0.42226331793724137,
        ),
        cap(
            [
                -2.4426822189313855,
                -0.46463078284771375,
                -2.151023373999912,
            ],
            1.2617431045984053,
        ),
    ];
    each_method(
        "flat, normal nearly perpendicular to its axis",
        &caps,
        |d| {
            assert_eq!(d.nonempty_count(), 3);
            assert_eq!(d.vertices().len(), 2);
            for i in 0..3 {
                assert!(area(d, i) > 0.0, "lune {i} has area {}", area(d, i));
            }
        },
    );
}

#[test]
fn four_caps_are_a_tetrahedron() {
    let caps = [
        cap([1.0, 1.0, 1.0], 0.1),
        cap([1.0, -1.0, -1.0], 0.2),
        cap([-1.0, 1.0, -1.0], 0.3),
        cap([-1.0, -1.0, 1.0], 0.4),
    ];
    each_method("four", &caps, |d| {
        assert_eq!(d.nonempty_count(), 4);
        assert_eq!(degrees(d), vec![3; 4]);
        assert_eq!(d.edges().len(), 6);
    });
}

#[test]
fn octahedron_has_eight_vertices_of_degree_three() {
    each_method("octahedron", &octahedron(0.1), |d| {
        assert_eq!(degrees(d), vec![3; 8]);
        for i in 0..6 {
            assert_relative_eq!(area(d, i), 4.0 * PI / 6.0, max_relative = 1e-9);
        }
    });
}

#[test]
fn cube_has_six_vertices_of_degree_four() {
    each_method("cube", &cube(0.1), |d| {
        assert_eq!(degrees(d), vec![4; 6]);
        assert_eq!(d.edges().len(), 12);
        for i in 0..8 {
            assert_relative_eq!(area(d, i), PI / 2.0, max_relative = 1e-9);
        }
    });
}

#[test]
fn centres_on_a_great_circle_give_lunes() {
    for (name, caps) in [
        ("great circle equal", great_circle(1, 12, true)),
        ("great circle varied", great_circle(2, 12, false)),
        ("latitude ring", latitude_ring(0.05)),
    ] {
        each_method(name, &caps, |d| {
            let k = d.nonempty_count();
            assert!(k >= 3, "{name}: {k} cells");
            assert_eq!(degrees(d), vec![k, k], "{name}");
            assert_eq!(d.edges().len(), k, "{name}");
        });
    }
}

#[test]
fn caps_on_the_equator_and_one_at_the_pole_meet_at_one_vertex() {
    // The equator's dual points lie exactly in the plane z = 0 (sin 0 is exactly 0), the pole's
    // is above it: a pyramid over a k-gon, so the k equator cells meet at the south pole, one
    // vertex of degree k, and the pole cell is a k-gon around the north. Large k also takes the
    // builder's path for facets with many corners.
    let k = 300;
    let mut caps: Vec<Cap> = (0..k)
        .map(|i| cap_lon_lat(360.0 * i as f64 / k as f64, 0.0, 1.0))
        .collect();
    caps.push(cap_lon_lat(0.0, 90.0, 1.0));
    each_method("equator and pole", &caps, |d| {
        assert_eq!(d.nonempty_count(), k + 1);
        let degrees = degrees(d);
        assert_eq!(degrees.len(), k + 1);
        assert_eq!(degrees[k], k);
        assert!(degrees[..k].iter().all(|&g| g == 3), "{degrees:?}");
        let south = d.vertices()[d.vertex_cells().iter().position(|c| c.len() == k).unwrap()];
        assert_relative_eq!(south[2], -1.0, max_relative = 1e-12);
        let total: f64 = (0..=k as u32).map(|i| area(d, i)).sum();
        assert_relative_eq!(total, 4.0 * PI, max_relative = 1e-9);
        for i in 1..k as u32 {
            assert_relative_eq!(area(d, i), area(d, 0), max_relative = 1e-6);
        }
    });
}

#[test]
fn equal_caps_on_the_equator_all_own_lunes() {
    each_method("great circle equal", &great_circle(1, 12, true), |d| {
        assert_eq!(d.nonempty_count(), 12);
    });
}

#[test]
fn icosahedron_has_twenty_vertices_of_degree_three() {
    each_method("icosahedron", &icosahedron(0.1), |d| {
        assert_eq!(d.nonempty_count(), 12);
        assert_eq!(degrees(d), vec![3; 20]);
    });
}

#[test]
fn dodecahedron_has_twenty_cells() {
    // Rounding may tilt a pentagon's five dual points off one plane; then its degree-5 vertex
    // splits into vertices of lower degree (exactly, for the rounded input). Either way there
    // are at least the 12 pentagon vertices, and the degrees sum to twice the edges.
    each_method("dodecahedron", &dodecahedron(0.1), |d| {
        assert_eq!(d.nonempty_count(), 20);
        let degrees = degrees(d);
        assert!(degrees.len() >= 12, "{degrees:?}");
        assert_eq!(degrees.iter().sum::<usize>(), 2 * d.edges().len());
    });
}

#[test]
fn symmetric_grid_has_ten_vertices_of_degree_four() {
    each_method("symmetric grid", &symmetric_grid(0.05), |d| {
        assert_eq!(d.nonempty_count(), 12);
        assert_eq!(degrees(d), vec![4; 10]);
    });
}

#[test]
fn latitude_longitude_grid_has_every_cell() {
    let caps = grid(12, 15.0, 0.02);
    each_method("grid", &caps, |d| {
        assert_eq!(d.nonempty_count(), caps.len());
    });
}

#[test]
fn tiny_regions_keep_every_small_cap_accounted_for() {
    for (name, size) in [("tiny region 1e-6", 1e-6), ("tiny region 1e-12", 1e-12)] {
        let caps = tiny_region(3, 50, size);
        let clip = build(name, &caps, Method::Clip);
        let hull = build(name, &caps, Method::Hull);
        let differences = compare(&clip, &hull);
        assert!(differences.is_empty(), "{name}: {differences:?}");
        assert!(clip.nonempty_count() >= 3, "{name}");
        check_brute_force(name, &hull, 2, 500, 1);
    }
}

#[test]
fn duplicates_are_reported_and_empty() {
    let caps = with_duplicates(11, 30);
    each_method("duplicates", &caps, |d| {
        let expected: Vec<[u32; 2]> = (0..10).map(|k| [30 + k, 3 * k]).collect();
        assert_eq!(d.duplicates(), expected);
        for [k, _] in expected {
            assert!(d.cell(k).is_none());
        }
    });
}

#[test]
fn equal_radii_give_the_voronoi_diagram_of_the_centres() {
    let zero = random_caps(21, 300, Radii::Zero);
    let equal: Vec<Cap> = zero.iter().map(|c| cap(c.centre(), 0.07)).collect();
    for method in METHODS {
        let a = build("radius zero", &zero, method);
        let b = build("radius 0.07", &equal, method);
        let differences = compare(&a, &b);
        assert!(differences.is_empty(), "{differences:?}");
        assert_eq!(a.nonempty_count(), 300);
    }
}

#[test]
fn caps_of_radius_zero_are_the_ordinary_voronoi_diagram() {
    each_method("radius zero", &random_caps(7, 200, Radii::Zero), |d| {
        assert_eq!(d.nonempty_count(), 200);
    });
}

/// The exterior angle of the dual-point triangle at corner `i` (neighbours `p`, `q`), from the
/// exact rational dual points: the cosine of the interior angle is rounded once from its exact
/// square, so the angle is accurate to a few ulps however close the points are.
fn exact_exterior_angle(diagram: &Diagram, p: u32, i: u32, q: u32) -> f64 {
    use num_rational::BigRational as Rational;
    use num_traits::{ToPrimitive, Zero};
    let point = |g: u32| {
        let h = diagram.cap_plane(g).expect("row in range");
        let t = Rational::from_float(h[3]).unwrap();
        [0, 1, 2].map(|k| Rational::from_float(h[k]).unwrap() / &t)
    };
    let (pp, pi, pq) = (point(p), point(i), point(q));
    let to_p: Vec<Rational> = (0..3).map(|k| &pp[k] - &pi[k]).collect();
    let to_q: Vec<Rational> = (0..3).map(|k| &pq[k] - &pi[k]).collect();
    let dot =
        |a: &[Rational], b: &[Rational]| (0..3).fold(Rational::zero(), |s, k| s + &a[k] * &b[k]);
    let inner = dot(&to_p, &to_q);
    let square = &inner * &inner / (dot(&to_p, &to_p) * dot(&to_q, &to_q));
    let f = |x: &Rational| x.to_f64().expect("finite");
    let cosine = f(&square).sqrt().copysign(f(&inner));
    PI - cosine.acos()
}

#[test]
fn lunes_of_caps_a_trillionth_of_a_degree_apart_have_accurate_areas() {
    // Three caps whose centres differ by 1e-12 degrees: the lune angles must come from the
    // rows, not from differences of rounded dual points (which were off by 5e-4 sr here).
    let radius = 5f64.to_radians();
    let caps = [
        cap_lon_lat(10.0, 20.0, radius),
        cap_lon_lat(10.000000000001, 20.0, radius),
        cap_lon_lat(10.0, 20.000000000001, radius),
    ];
    each_method("three caps 1e-12 deg apart", &caps, |d| {
        for (p, i, q) in [(2, 0, 1), (0, 1, 2), (1, 2, 0)] {
            let expected = 2.0 * exact_exterior_angle(d, p, i, q);
            assert!(
                (area(d, i) - expected).abs() < 1e-9,
                "cell {i}: {} against {expected}",
                area(d, i)
            );
        }
    });
}

#[test]
fn big_cells_of_nearly_coincident_caps_sum_to_the_sphere() {
    // Four 1-radian caps whose centres agree to about 1e-13: every cell is large and its edges
    // are bisectors of nearly equal rows. Areas from rounded dual-point differences missed 4 pi
    // by 9e-7 (and `validate` failed); from the rows they add up.
    let caps: Vec<Cap> = [
        [0.42426406871190886, 0.5656854249494222, 0.7071067811866459],
        [0.42426406871187183, 0.5656854249491089, 0.7071067811864382],
        [0.42426406871187344, 0.565685424949217, 0.7071067811865557],
        [0.42426406871197364, 0.5656854249492604, 0.7071067811864488],
    ]
    .into_iter()
    .map(|c| cap(c, 1.0))
    .collect();
    each_method("four nearly coincident caps", &caps, |d| {
        let total: f64 = (0..4).map(|i| area(d, i)).sum();
        assert!((total - 4.0 * PI).abs() < 1e-12, "areas sum to {total}");
    });
}

/// Caps whose dual points lie closer together than the rows' rounding (a square of 1e-7
/// degrees), and caps on one circle with one more at the pole (all but one dual point in one
/// plane): nearly every determinant is tiny against the rows' size, and the filters on the
/// rows' differences must decide nearly all of them, so that these families cost about what
/// generic inputs do. The exact stages of `orient4` and of the reference test run at most once
/// per fifty caps (before those filters: tens of times per cap); what remains is mostly the
/// circle's quadruples of dual points that are coplanar exactly.
#[test]
fn near_degenerate_families_are_decided_by_the_difference_filters() {
    use spherical_laguerre::internal::exact_fallbacks;
    let deg = spherical_laguerre::RadiusUnit::Degrees;
    let n = 10_000;
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(31);
    let tiny: Vec<Cap> = (0..n)
        .map(|_| {
            let (dx, dy): (f64, f64) = (
                rand::Rng::gen_range(&mut rng, 0.0..1e-7),
                rand::Rng::gen_range(&mut rng, 0.0..1e-7),
            );
            Cap::from_lon_lat(37.0 + dx, 23.0 + dy, 1.0, deg).unwrap()
        })
        .collect();
    let cone: Vec<Cap> = (0..n)
        .map(|k| Cap::from_lon_lat(360.0 * k as f64 / n as f64 - 180.0, 30.0, 0.01, deg).unwrap())
        .chain([Cap::from_lon_lat(0.0, 90.0, 0.01, deg).unwrap()])
        .collect();
    for (name, caps) in [
        ("caps inside 1e-7 degrees", tiny),
        ("a circle and a pole", cone),
    ] {
        for method in METHODS {
            let before = exact_fallbacks();
            // Validated and certified exactly (`common::build`).
            build(name, &caps, method);
            let after = exact_fallbacks();
            let (orient4, reference) = (after[0] - before[0], after[1] - before[1]);
            assert!(
                orient4 + reference <= n as u64 / 50,
                "{name}, {}: {orient4} orient4 and {reference} reference exact stages",
                method.name()
            );
        }
    }
}
