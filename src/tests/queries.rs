//! Point location, union membership, components and the union boundary against brute force,
//! all-pairs union-find, numerical integration and closed forms. Fixed seeds throughout.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::components::components;
use spherical_laguerre::locate::Locator;
use spherical_laguerre::planes::Planes;
use spherical_laguerre::predicates::{caps_meet, compare_proximity, direction_in_cap, Row, Sign};
use spherical_laguerre::union::{cap_contributions, union_boundary, Arc};
use spherical_laguerre::{diagram_of_planes, Diagram, Method};
use std::f64::consts::{PI, TAU};

fn unit(v: [f64; 3]) -> [f64; 3] {
    spherical_laguerre::cap::normalise(v).expect("non-zero test vector")
}

fn random_direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let n2: f64 = v.iter().map(|x| x * x).sum();
        if n2 > 1e-4 && n2 <= 1.0 {
            return unit(v);
        }
    }
}

/// `n` caps with uniform centres and radii uniform in `radii` (radians).
fn random_rows(seed: u64, n: usize, radii: std::ops::Range<f64>) -> Vec<Row> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let c = random_direction(&mut rng);
            let r: f64 = rng.gen_range(radii.clone());
            [c[0], c[1], c[2], r.cos()]
        })
        .collect()
}

fn diagram(rows: &[Row]) -> Diagram {
    diagram_of_planes(Planes::from_rows(rows.to_vec()), Method::Hull)
}

/// Brute-force owner: among the non-empty cells with maximal proximity, the smallest index.
fn brute_owner(d: &Diagram, u: &[f64; 3]) -> u32 {
    let n = d.len() as u32;
    let mut best = 0;
    for i in 1..n {
        if compare_proximity(u, d.plane(i), d.plane(best)) == Sign::Positive {
            best = i;
        }
    }
    (0..n)
        .filter(|&i| d.cell(i).is_some())
        .find(|&i| compare_proximity(u, d.plane(i), d.plane(best)) == Sign::Zero)
        .expect("some non-empty cell attains the maximum")
}

fn brute_in_union(rows: &[Row], u: &[f64; 3]) -> bool {
    rows.iter()
        .any(|r| direction_in_cap(u, r) != Sign::Negative)
}

/// Query points: uniform, and next to (and exactly at, as rounded) vertices and edge points.
fn query_points(d: &Diagram, seed: u64, uniform: usize) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut points: Vec<[f64; 3]> = (0..uniform).map(|_| random_direction(&mut rng)).collect();
    for v in d.vertices() {
        points.push(*v);
        for scale in [1e-15, 1e-12, 1e-6] {
            let w = random_direction(&mut rng);
            points.push(unit([0, 1, 2].map(|k| v[k] + scale * w[k])));
        }
    }
    for edge in d.edges() {
        if let Some([a, b]) = edge.vertices {
            let (a, b) = (d.vertices()[a as usize], d.vertices()[b as usize]);
            if let Some(mid) = spherical_laguerre::cap::normalise([0, 1, 2].map(|k| a[k] + b[k])) {
                points.push(mid);
                let w = random_direction(&mut rng);
                points.push(unit([0, 1, 2].map(|k| mid[k] + 1e-14 * w[k])));
            }
        }
    }
    points
}

fn check_locate(rows: &[Row], seed: u64) {
    let d = diagram(rows);
    let locator = Locator::new(&d);
    let points = query_points(&d, seed, 3000);
    check_points(rows, &d, &locator, &points);
}

/// `locate`, `in_union` and the combined calls at `points` against brute force.
fn check_points(rows: &[Row], d: &Diagram, locator: &Locator, points: &[[f64; 3]]) {
    check_points_with(d, locator, points, |q| brute_in_union(rows, q));
}

/// As [`check_points`], with the membership oracle `inside`.
fn check_points_with(
    d: &Diagram,
    locator: &Locator,
    points: &[[f64; 3]],
    inside: impl Fn(&[f64; 3]) -> bool,
) {
    let located = locator.locate_many(points);
    let both = locator.locate_in_union_many(points);
    for ((p, &cell), &pair) in points.iter().zip(&located).zip(&both) {
        // The query is the exact direction of the given vector (not normalised again).
        let q = *p;
        assert_eq!(cell, brute_owner(d, &q), "locate({p:?})");
        let inside = inside(&q);
        assert_eq!(locator.in_union(*p), inside, "in_union({p:?})");
        assert_eq!(pair, (cell, inside), "locate_in_union_many({p:?})");
        assert_eq!(locator.locate_in_union(*p), pair, "locate_in_union({p:?})");
    }
}

/// Caps on small integer vectors, whose symmetric arrangements put many queries exactly on
/// edges and at vertices of degree 3 to 8, with integer queries: every tie rule of the
/// locator (an edge, a vertex, a flat diagram, point caps among the tied cells) against
/// brute force.
#[test]
fn locate_exact_ties_on_integer_lattices() {
    use crate::cap::{Cap, RadiusUnit};
    use crate::predicates::same_direction;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let lattice: Vec<[f64; 3]> = (0..125)
        .map(|k| [k % 5, k / 5 % 5, k / 25].map(|c| c as f64 - 2.0))
        .filter(|v| *v != [0.0; 3])
        .collect();
    let queries: Vec<[f64; 3]> = (0..343)
        .map(|k| [k % 7, k / 7 % 7, k / 49].map(|c| c as f64 - 3.0))
        .filter(|v| *v != [0.0; 3])
        .collect();
    let radii = [0.0, 0.3, 0.5, 0.9];
    for trial in 0..12 {
        // Equal radii on all lattice directions, on the equator only (a flat diagram), or a
        // random subset with radii from a short list, point caps included.
        let mut caps = Vec::new();
        for v in &lattice {
            let keep = match trial {
                0 => true,
                1 => v[2] == 0.0,
                _ => rng.gen_bool(0.4),
            };
            if keep {
                let r = if trial < 2 {
                    0.4
                } else {
                    radii[rng.gen_range(0..4)]
                };
                caps.push(Cap::from_vector(*v, r, RadiusUnit::Radians).expect("valid cap"));
            }
        }
        let d = diagram_of_planes(Planes::new(&caps), Method::Hull);
        let locator = Locator::new(&d);
        check_points_with(&d, &locator, &queries, |q| {
            caps.iter().any(|c| {
                if c.is_point() {
                    same_direction(&c.direction(), q)
                } else {
                    direction_in_cap(q, &c.plane()) != Sign::Negative
                }
            })
        });
    }
}

#[test]
fn locate_one_cap() {
    check_locate(&[[0.0, 0.0, 1.0, 0.5]], 1);
}

#[test]
fn locate_two_caps() {
    check_locate(&[[0.0, 0.0, 1.0, 0.5], [1.0, 0.0, 0.0, 0.7]], 2);
}

#[test]
fn locate_random_caps() {
    check_locate(&random_rows(3, 300, 0.01..0.5), 3);
}

#[test]
fn locate_with_hidden_caps_and_duplicates() {
    let mut rows = random_rows(4, 60, 0.3..1.2);
    rows.extend(random_rows(5, 200, 0.001..0.05));
    rows.push(rows[3]);
    rows.push(rows[100]);
    check_locate(&rows, 4);
}

#[test]
fn locate_cube_vertices_degree_four() {
    // Equal caps on the 8 cube corners: vertices of degree 4 at the face centres.
    let mut rows = Vec::new();
    for s in 0..8 {
        let c = unit([0, 1, 2].map(|k| if s >> k & 1 == 1 { 1.0 } else { -1.0 }));
        rows.push([c[0], c[1], c[2], 0.9]);
    }
    check_locate(&rows, 5);
    let d = diagram(&rows);
    let locator = Locator::new(&d);
    // Exactly at a face centre four cells tie: the smallest index wins.
    assert_eq!(
        locator.locate([0.0, 0.0, 1.0]),
        brute_owner(&d, &[0.0, 0.0, 1.0])
    );
}

#[test]
fn locate_flat_input_lunes() {
    // Centres on the equator: lunes between the poles.
    let rows: Vec<Row> = (0..7)
        .map(|k| {
            let a = k as f64 * TAU / 7.0 + 0.1 * (k % 3) as f64;
            [a.cos(), a.sin(), 0.0, 0.8]
        })
        .collect();
    check_locate(&rows, 6);
}

/// O(n^2) components with the exact meet predicate.
fn brute_components(rows: &[Row]) -> Vec<u32> {
    let n = rows.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in (i + 1)..n {
            if caps_meet(&rows[i], &rows[j]) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|i| {
            let r = find(&mut parent, i);
            if label[r] == u32::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect()
}

fn check_components(rows: &[Row]) {
    let d = diagram(rows);
    let got = components(&d);
    let expected = brute_components(rows);
    assert_eq!(got.component, expected);
    assert_eq!(got.count, expected.iter().max().map_or(0, |m| m + 1));
}

#[test]
fn components_random_sparse_and_dense() {
    check_components(&random_rows(10, 200, 0.01..0.12));
    check_components(&random_rows(11, 150, 0.05..0.3));
}

#[test]
fn components_with_many_empty_cells() {
    // Big caps hiding small ones (their cells are empty or lie away from the cap).
    let mut rows = random_rows(12, 30, 0.2..0.9);
    rows.extend(random_rows(13, 300, 0.001..0.08));
    let d = diagram(&rows);
    assert!(
        d.nonempty_count() < rows.len() - 50,
        "the input hides many caps"
    );
    check_components(&rows);
}

#[test]
fn components_of_tangent_caps() {
    // Point caps at e_x, e_y, e_z lie exactly on the circles of caps centred between them
    // (their centre's coordinates are equal, and t is that coordinate): a chain of tangencies.
    let c = unit([1.0, 1.0, 0.0]);
    let d = unit([0.0, 1.0, 1.0]);
    let rows: Vec<Row> = vec![
        [1.0, 0.0, 0.0, 1.0],
        [c[0], c[1], c[2], c[0]],
        [0.0, 1.0, 0.0, 1.0],
        [d[0], d[1], d[2], d[1]],
        [0.0, 0.0, 1.0, 1.0],
        [0.0, 0.0, -1.0, 0.9],
    ];
    check_components(&rows);
    assert_eq!(components(&diagram(&rows)).count, 2);
}

/// Area of the union by integrating, over `bands` equal-area latitude bands, the exact length
/// of the union of the caps' longitude intervals on the band's middle circle.
fn integrated_area(rows: &[Row], bands: usize) -> f64 {
    let mut total = 0.0;
    for b in 0..bands {
        let z = -1.0 + (b as f64 + 0.5) * 2.0 / bands as f64;
        let rho = (1.0 - z * z).sqrt();
        let mut intervals: Vec<(f64, f64)> = Vec::new();
        let mut whole = false;
        for r in rows {
            let norm = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let (cx, cy, cz, t) = (r[0] / norm, r[1] / norm, r[2] / norm, r[3] / norm);
            let rho_c = (cx * cx + cy * cy).sqrt();
            // rho rho_c cos(phi - phi_c) >= t - z cz
            let need = t - z * cz;
            if rho * rho_c <= need.abs() * 1e-300 || rho * rho_c == 0.0 {
                if need <= 0.0 {
                    whole = true;
                }
                continue;
            }
            let ratio = need / (rho * rho_c);
            if ratio <= -1.0 {
                whole = true;
            } else if ratio < 1.0 {
                let half = ratio.acos();
                let mid = cy.atan2(cx);
                let lo = (mid - half).rem_euclid(TAU);
                let hi = lo + 2.0 * half;
                if hi > TAU {
                    intervals.push((lo, TAU));
                    intervals.push((0.0, hi - TAU));
                } else {
                    intervals.push((lo, hi));
                }
            }
        }
        let length = if whole {
            TAU
        } else {
            intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut length = 0.0;
            let mut current: Option<(f64, f64)> = None;
            for (lo, hi) in intervals {
                match current {
                    Some((a, b)) if lo <= b => current = Some((a, b.max(hi))),
                    Some((a, b)) => {
                        length += b - a;
                        current = Some((lo, hi));
                    }
                    None => current = Some((lo, hi)),
                }
            }
            length + current.map_or(0.0, |(a, b)| b - a)
        };
        total += length * 2.0 / bands as f64;
    }
    total
}

fn cap_area(r: &Row) -> f64 {
    let norm = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    TAU * (1.0 - r[3] / norm)
}

#[test]
fn union_area_one_cap() {
    let row: Row = [0.0, 0.6, 0.8, 0.3];
    let u = union_boundary(&diagram(&[row]));
    assert!((u.area - cap_area(&row)).abs() < 1e-12);
    assert_eq!(u.loops, vec![vec![Arc::Full { circle: 0 }]]);
}

#[test]
fn union_area_cap_inside_another() {
    let big: Row = [0.0, 0.0, 1.0, 0.5];
    let c = unit([0.1, 0.0, 1.0]);
    let small: Row = [c[0], c[1], c[2], 0.95];
    let d = diagram(&[small, big]);
    let u = union_boundary(&d);
    assert!((u.area - cap_area(&big)).abs() < 1e-12, "{}", u.area);
    assert_eq!(u.loops, vec![vec![Arc::Full { circle: 1 }]]);
    assert_eq!(cap_contributions(&d)[0], 0.0);
}

#[test]
fn union_area_two_equal_caps() {
    // Two caps of radius r with centres 2 delta apart: each contributes the part of its cap
    // on its side of the bisector, a great circle at distance delta from its centre. In the
    // cap's own polar coordinates that part is 2 pi (1 - cos r) minus the segment beyond the
    // great circle; the segment's area by Gauss-Bonnet: its boundary is an arc of angle 2 phi
    // (cos phi = tan delta / tan r) and a geodesic chord meeting it at angle beta twice.
    let (r, delta) = (0.6f64, 0.35f64);
    let a: Row = [delta.cos(), delta.sin(), 0.0, r.cos()];
    let b: Row = [delta.cos(), -delta.sin(), 0.0, r.cos()];
    let phi = (delta.tan() / r.tan()).acos();
    // Angle between the circle and the great circle at a crossing: the circle's tangent is
    // perpendicular to the radius direction; cos beta = cos(delta) sin(phi) / sin(r) ... use
    // the spherical right triangle (centre, foot, crossing): angle at the crossing gamma with
    // sin(gamma) = sin(delta) / sin(r); the interior angle of the segment is pi/2 - gamma.
    let gamma = (delta.sin() / r.sin()).asin();
    let corner = PI / 2.0 - gamma;
    let segment = TAU - 2.0 * phi * r.cos() - 2.0 * (PI - corner);
    let expected = 2.0 * (TAU * (1.0 - r.cos()) - segment);
    let u = union_boundary(&diagram(&[a, b]));
    assert!(
        (u.area - expected).abs() < 1e-12,
        "{} vs {}",
        u.area,
        expected
    );
    assert!((u.area - integrated_area(&[a, b], 20000)).abs() < 1e-5);
    assert_eq!(u.loops.len(), 1);
    assert_eq!(u.loops[0].len(), 2);
}

/// Checks the union of `rows`; returns the number of partial arcs.
fn check_union(rows: &[Row]) -> usize {
    let d = diagram(rows);
    let u = union_boundary(&d);
    let integral = integrated_area(rows, 40000);
    assert!(
        (u.area - integral).abs() < 2e-5 * (1.0 + integral),
        "area {} vs integral {}",
        u.area,
        integral
    );
    let contributions: f64 = cap_contributions(&d).iter().sum();
    assert!((contributions - u.area).abs() < 1e-9);
    let on = |x: &[f64; 3], r: &Row| {
        let norm = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        (x[0] * r[0] + x[1] * r[1] + x[2] * r[2]) / norm - r[3] / norm
    };
    for lp in &u.loops {
        for (k, arc) in lp.iter().enumerate() {
            let Arc::Part { circle, from, to } = *arc else {
                assert_eq!(lp.len(), 1, "a full circle is a loop of its own");
                continue;
            };
            let own = &rows[circle as usize];
            for end in [from, to] {
                assert!(on(&end, own).abs() < 1e-9, "endpoint on its circle");
                let others = rows
                    .iter()
                    .enumerate()
                    .filter(|&(j, r)| j as u32 != circle && on(&end, r).abs() < 1e-9)
                    .count();
                assert!(
                    others >= 1,
                    "endpoint {end:?} of {arc:?} on a second circle"
                );
            }
            let next = match lp[(k + 1) % lp.len()] {
                Arc::Part { from, .. } => from,
                Arc::Full { .. } => panic!("a full circle inside a loop"),
            };
            let gap: f64 = (0..3)
                .map(|i| (to[i] - next[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(gap < 1e-9, "loop closes: {to:?} -> {next:?}");
            // The midpoint, counter-clockwise around the centre from `from` to `to`.
            let norm = (own[0] * own[0] + own[1] * own[1] + own[2] * own[2]).sqrt();
            let axis = [own[0] / norm, own[1] / norm, own[2] / norm];
            let mid = arc_midpoint(axis, from, to);
            assert!(on(&mid, own).abs() < 1e-9);
            for (j, r) in rows.iter().enumerate() {
                if j as u32 != circle {
                    assert!(on(&mid, r) < 1e-12, "midpoint of {arc:?} inside cap {j}");
                }
            }
        }
    }
    u.loops
        .iter()
        .flatten()
        .filter(|a| matches!(a, Arc::Part { .. }))
        .count()
}

fn arc_midpoint(axis: [f64; 3], from: [f64; 3], to: [f64; 3]) -> [f64; 3] {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let h = dot(axis, from);
    let p = [0, 1, 2].map(|k| from[k] - h * axis[k]);
    let q = [0, 1, 2].map(|k| to[k] - h * axis[k]);
    let mut angle = dot(axis, cross(p, q)).atan2(dot(p, q));
    if angle <= 0.0 {
        angle += TAU;
    }
    let (s, c) = (angle / 2.0).sin_cos();
    let w = cross(axis, p);
    [0, 1, 2].map(|k| h * axis[k] + c * p[k] + s * w[k])
}

#[test]
fn union_boundary_small_random_cases() {
    let mut parts = 0;
    for seed in 20..26 {
        parts += check_union(&random_rows(seed, 12, 0.1..0.7));
    }
    assert!(parts > 20, "the cases exercise partial arcs");
}

#[test]
fn union_boundary_with_hidden_caps() {
    let mut rows = random_rows(30, 8, 0.4..0.9);
    rows.extend(random_rows(31, 30, 0.01..0.2));
    check_union(&rows);
}

#[test]
fn union_boundary_many_caps() {
    assert!(check_union(&random_rows(32, 120, 0.05..0.3)) > 100);
}

#[test]
fn union_boundary_lunes_and_hemispheres() {
    let rows: Vec<Row> = (0..5)
        .map(|k| {
            let a = k as f64 * TAU / 5.0;
            [a.cos(), a.sin(), 0.0, 0.85]
        })
        .collect();
    check_union(&rows);
    check_union(&rows[..2]);
}

/// Equal caps on the 8 cube corners with circles through (`scale = 1`) or near the six face
/// centres, which are Voronoi vertices of degree 4.
fn cube_corner_caps(scale: f64) -> Vec<Row> {
    (0..8)
        .map(|s| {
            let c = unit([0, 1, 2].map(|k| if s >> k & 1 == 1 { 1.0 } else { -1.0 }));
            [c[0], c[1], c[2], c[2].abs() * scale]
        })
        .collect()
}

#[test]
fn union_of_cube_corner_caps_through_degree_four_vertices() {
    // Through the face centres exactly: every cell lies in its cap, the union is the sphere.
    let rows = cube_corner_caps(1.0);
    let u = union_boundary(&diagram(&rows));
    assert!((u.area - 4.0 * PI).abs() < 1e-9, "{}", u.area);
    assert!(u.loops.is_empty());
    // Slightly smaller caps: a hole around every face centre, bounded by four arcs.
    let rows = cube_corner_caps(1.0 + 1e-3);
    assert_eq!(check_union(&rows), 24);
    let u = union_boundary(&diagram(&rows));
    assert_eq!(u.loops.len(), 6);
    assert!(u.loops.iter().all(|l| l.len() == 4));
    // Slightly larger caps: the sphere again.
    let rows = cube_corner_caps(1.0 - 1e-3);
    assert_eq!(check_union(&rows), 0);
}

/// `a b - c d` with fused multiply-adds (Kahan), accurate for nearly equal products.
fn fma_difference(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let cd = c * d;
    a.mul_add(b, -cd) + c.mul_add(-d, cd)
}

/// `|c|^2 - t^2` of a row, nearly exactly: error-free squares summed in double-double.
fn row_emptiness(r: &Row) -> f64 {
    let (mut hi, mut lo) = (0.0f64, 0.0f64);
    for (k, x) in r.iter().enumerate() {
        let sign = if k == 3 { -1.0 } else { 1.0 };
        let p = x * x;
        for term in [sign * p, sign * x.mul_add(*x, -p)] {
            let s = hi + term;
            let v = s - hi;
            lo += (hi - (s - v)) + (term - v);
            hi = s;
        }
    }
    hi + lo
}

/// The exact row's angular radius `atan2(sqrt(|c|^2 - t^2), t)`.
fn row_radius(r: &Row) -> f64 {
    row_emptiness(r).max(0.0).sqrt().atan2(r[3])
}

/// The angle between two rows' centres, `atan2(|a x b|, a . b)` with accurate cross products.
fn centre_angle(a: &Row, b: &Row) -> f64 {
    let n = [
        fma_difference(a[1], b[2], a[2], b[1]),
        fma_difference(a[2], b[0], a[0], b[2]),
        fma_difference(a[0], b[1], a[1], b[0]),
    ];
    let sin = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    sin.atan2(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
}

fn versine(x: f64) -> f64 {
    2.0 * (x / 2.0).sin().powi(2)
}

/// Area of the part of a cap of radius `r` beyond a great circle at distance `delta` from its
/// centre (`0 < delta < r`): in polar coordinates `(rho, theta)` about the centre the great
/// circle is `tan rho cos theta = tan delta`, so the area is the integral over
/// `|theta| <= phi` (`cos phi = tan delta / tan r`) of `cos rho(theta) - cos r`, written as
/// `2 sin((r + rho) / 2) sin((r - rho) / 2)` (no cancellation), by Simpson's rule.
fn segment_area(r: f64, delta: f64) -> f64 {
    assert!(delta > 0.0 && delta < r, "segment: 0 < {delta} < {r}");
    let phi = (delta.tan() / r.tan()).acos();
    let f = |theta: f64| {
        let rho = (delta.tan() / theta.cos()).atan();
        2.0 * ((r + rho) / 2.0).sin() * ((r - rho) / 2.0).sin()
    };
    let steps = 4000;
    let h = phi / steps as f64;
    let mut sum = f(0.0) + f(phi);
    for s in 1..steps {
        sum += f(s as f64 * h) * if s % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * sum * h / 3.0
}

/// Area of the intersection of caps of radii `ra, rb` with centres `d` apart (crossing
/// circles): the two segments beyond the great circle through both crossings, at distance
/// `delta_a` from centre `a` with `tan delta_a = (cos rb - cos ra cos d) / (cos ra sin d)`,
/// the numerator in versines.
fn lens_area(ra: f64, rb: f64, d: f64) -> f64 {
    let numerator = versine(ra) + versine(d) - versine(rb) - versine(ra) * versine(d);
    let delta_a = (numerator / (ra.cos() * d.sin())).atan();
    segment_area(ra, delta_a) + segment_area(rb, d - delta_a)
}

/// Three caps of radius about `r` near the pole, centres `1.5 r` apart in a row; the rows
/// are exact f64 numbers and the oracle uses their exact radii and centre angles.
fn three_small_caps(r: f64) -> Vec<Row> {
    let t1 = r.cos().min(1.0f64.next_down());
    let r1 = (1.0 - t1 * t1).sqrt().atan2(t1);
    let x = (1.5 * r1).tan();
    let side = |x: f64| {
        // The representable t nearest to giving radius r1.
        let mut best: Row = [x, 0.0, 1.0, (1.0 + x * x).sqrt() * t1];
        let mut row = best;
        row[3] = best[3].next_down().next_down();
        for _ in 0..5 {
            if row_emptiness(&row) > 0.0
                && (row_radius(&row) - r1).abs() < (row_radius(&best) - r1).abs()
            {
                best = row;
            }
            row[3] = row[3].next_up();
        }
        best
    };
    vec![side(-x), [0.0, 0.0, 1.0, t1], side(x)]
}

#[test]
fn union_of_three_small_caps_is_accurate() {
    for (r, tolerance) in [(1e-2, 1e-8), (1e-4, 1e-8), (1e-6, 1e-8), (1e-8, 1e-6)] {
        let rows = three_small_caps(r);
        let radii: Vec<f64> = rows.iter().map(row_radius).collect();
        let (d01, d12) = (
            centre_angle(&rows[0], &rows[1]),
            centre_angle(&rows[1], &rows[2]),
        );
        assert!(centre_angle(&rows[0], &rows[2]) > radii[0] + radii[2]);
        assert!(d01 < radii[0] + radii[1] && d12 < radii[1] + radii[2]);
        let expected = radii.iter().map(|&x| TAU * versine(x)).sum::<f64>()
            - lens_area(radii[0], radii[1], d01)
            - lens_area(radii[1], radii[2], d12);
        let d = diagram(&rows);
        let u = union_boundary(&d);
        let error = (u.area - expected).abs() / expected;
        assert!(
            error < tolerance,
            "r = {r:e}: area {} vs {expected}, relative error {error:e}",
            u.area
        );
        let contributions: f64 = cap_contributions(&d).iter().sum();
        assert!((contributions - u.area).abs() <= 1e-12 * u.area);
        // One loop of four arcs; every endpoint lies on its circle and on a neighbour's, to
        // the precision of a rounded unit vector.
        assert_eq!(u.loops.len(), 1);
        assert_eq!(u.loops[0].len(), 4);
        let distance = |x: &[f64; 3], row: &Row| {
            let norm = (row[0] * row[0] + row[1] * row[1] + row[2] * row[2]).sqrt();
            let chord = (0..3)
                .map(|k| (x[k] - row[k] / norm).powi(2))
                .sum::<f64>()
                .sqrt();
            2.0 * (chord / 2.0).asin()
        };
        for arc in &u.loops[0] {
            let Arc::Part { circle, from, to } = *arc else {
                panic!("partial arcs only");
            };
            for end in [from, to] {
                let off = |k: usize| (distance(&end, &rows[k]) - radii[k]).abs() / radii[k];
                let bound = 1e-14 / r + 1e-12;
                assert!(
                    off(circle as usize) < bound,
                    "r = {r:e}: {}",
                    off(circle as usize)
                );
                assert!(
                    (0..3).any(|k| k != circle as usize && off(k) < bound),
                    "r = {r:e}: endpoint on a second circle"
                );
            }
        }
    }
}

/// 1000 caps of radius 10-50 km with centres in a region 500 km across, against Monte Carlo
/// (uniform samples in a cap around the region, tested exactly against nearby caps found by
/// a grid in the region's tangent frame) within four standard errors.
#[test]
fn union_of_station_like_caps_against_monte_carlo() {
    let km = 1.0 / spherical_laguerre::cap::EARTH_RADIUS_KM;
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    // Region centre and a tangent frame there.
    let o = unit([0.6, 0.2, 0.75]);
    let e1 = unit([-o[1], o[0], 0.0]);
    let e2 = [
        o[1] * e1[2] - o[2] * e1[1],
        o[2] * e1[0] - o[0] * e1[2],
        o[0] * e1[1] - o[1] * e1[0],
    ];
    let at = |x: f64, y: f64| unit([0, 1, 2].map(|k| o[k] + x * e1[k] + y * e2[k]));
    let rows: Vec<Row> = (0..1000)
        .map(|_| {
            let c = at(
                rng.gen_range(-250.0..250.0) * km,
                rng.gen_range(-250.0..250.0) * km,
            );
            let r: f64 = rng.gen_range(10.0..50.0) * km;
            [c[0], c[1], c[2], r.cos()]
        })
        .collect();
    let u = union_boundary(&diagram(&rows));
    // Grid of 50 km bins over the tangent-plane coordinates of the centres.
    let bin = 50.0 * km;
    let key = |v: &[f64]| {
        let dot = |a: [f64; 3]| a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
        let z = dot(o);
        (
            (dot(e1) / z / bin).floor() as i64,
            (dot(e2) / z / bin).floor() as i64,
        )
    };
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, r) in rows.iter().enumerate() {
        grid.entry(key(&r[..3])).or_default().push(i);
    }
    // Samples uniform in the cap of radius 420 km around `o` (the caps reach 404 km).
    let big = 420.0 * km;
    let region_area = TAU * (1.0 - big.cos());
    let samples = 400_000;
    let mut inside = 0usize;
    for _ in 0..samples {
        let z = 1.0 - rng.gen_range(0.0..1.0) * (1.0 - big.cos());
        let a: f64 = rng.gen_range(0.0..TAU);
        let s = (1.0 - z * z).sqrt();
        let p = [0, 1, 2].map(|k| z * o[k] + s * (a.cos() * e1[k] + a.sin() * e2[k]));
        let (bx, by) = key(&p);
        let hit = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                grid.get(&(bx + dx, by + dy)).is_some_and(|list| {
                    list.iter()
                        .any(|&i| direction_in_cap(&p, &rows[i]) != Sign::Negative)
                })
            })
        });
        inside += hit as usize;
    }
    let p = inside as f64 / samples as f64;
    let estimate = p * region_area;
    let sigma = region_area * (p * (1.0 - p) / samples as f64).sqrt();
    assert!(
        (u.area - estimate).abs() < 4.0 * sigma,
        "area {} vs Monte Carlo {estimate} +- {sigma}",
        u.area
    );
    let arcs = u.loops.iter().flatten().count();
    assert!(arcs > 30, "a real boundary: {arcs} arcs");
}

#[test]
fn union_crossings_of_caps_an_ulp_apart_lie_on_both_circles() {
    // Two 45-degree caps whose centres differ in the last bits: the crossings are well defined
    // (the exact bisector cuts both circles at a wide angle) but the triangle of the centres is
    // degenerate. Every arc end must lie on its circle and on the bisector, and each cap's
    // share of the union must match a Monte Carlo count with exact predicates.
    let cap = |c: [f64; 3]| {
        spherical_laguerre::Cap::from_vector(c, 45.0, spherical_laguerre::RadiusUnit::Degrees)
            .unwrap()
            .plane()
    };
    let rows = [
        cap([0.8357033256146514, -0.35398989674028514, 0.4198703425611465]),
        cap([0.8357033256146512, -0.35398989674028525, 0.4198703425611465]),
    ];
    let d = diagram(&rows);
    let u = union_boundary(&d);
    let m = d.edge_normal(&d.edges()[0]);
    let mut ends = 0;
    for arc in u.loops.iter().flatten() {
        let Arc::Part { circle, from, to } = *arc else {
            panic!("two crossing caps have no full circle: {arc:?}");
        };
        let h = rows[circle as usize];
        for x in [from, to] {
            let on_circle = x[0] * h[0] + x[1] * h[1] + x[2] * h[2] - h[3];
            let on_bisector = x[0] * m[0] + x[1] * m[1] + x[2] * m[2];
            assert!(
                on_circle.abs() < 1e-12 && on_bisector.abs() < 1e-12,
                "{x:?}"
            );
            ends += 1;
        }
    }
    assert_eq!(ends, 4);
    let shares = cap_contributions(&d);
    assert!((shares[0] + shares[1] - u.area).abs() < 1e-12);
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let samples = 1_000_000;
    let mut hits = [0usize; 2];
    for _ in 0..samples {
        let x = random_direction(&mut rng);
        let owner = brute_owner(&d, &x);
        if direction_in_cap(&x, &rows[owner as usize]) != Sign::Negative {
            hits[owner as usize] += 1;
        }
    }
    for i in 0..2 {
        let estimate = 4.0 * PI * hits[i] as f64 / samples as f64;
        assert!(
            (shares[i] - estimate).abs() < 0.02,
            "cap {i}: {shares:?} vs {estimate}"
        );
    }
}
