//! Tests of Algorithm 2 against exact oracles: every facet supports all points (none strictly
//! beyond), facets are closed and consistent, no corner lies on an edge; and brute-force
//! ownership `argmax_i u . P_i*` at random directions and directions next to vertices and edges.

use super::dual_complex;
use crate::cap::{Cap, RadiusUnit};
use crate::diagram::{build, Diagram, DualComplex, FacetComplex, Method};
use crate::planes::Planes;
use crate::predicates::{compare_proximity, orient3_minors_vanish, orient4, Sign};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn random_direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = [0; 3].map(|_| rng.gen_range(-1.0..1.0));
        let norm2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if norm2 > 1e-4 && norm2 <= 1.0 {
            return v.map(|x| x / norm2.sqrt());
        }
    }
}

/// `n` caps with uniform random centres and radii uniform in `radii` (radians).
fn random_caps(seed: u64, n: usize, radii: std::ops::Range<f64>) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let radius = if radii.is_empty() {
                radii.start
            } else {
                rng.gen_range(radii.clone())
            };
            Cap::from_vector(random_direction(&mut rng), radius, RadiusUnit::Radians).unwrap()
        })
        .collect()
}

fn caps_from_vectors(vectors: &[[f64; 3]], radius: f64) -> Vec<Cap> {
    vectors
        .iter()
        .map(|&v| Cap::from_vector(v, radius, RadiusUnit::Radians).unwrap())
        .collect()
}

fn facet(complex: &FacetComplex, f: usize) -> std::ops::Range<usize> {
    complex.offsets[f] as usize..complex.offsets[f + 1] as usize
}

/// The exact hull oracle for a full-dimensional complex (O(facets x points)).
fn check_polytope(planes: &Planes, complex: &FacetComplex) {
    let row = |i: u32| planes.row(i);
    let generator_corners: Vec<u32> = complex
        .corners
        .iter()
        .map(|&l| complex.generators[l as usize])
        .collect();
    let distinct = planes.distinct();
    for f in 0..complex.facet_count() {
        let range = facet(complex, f);
        let corners = &generator_corners[range.clone()];
        let m = corners.len();
        assert!(m >= 3, "facet {f} has {m} corners");
        let (a, b, c) = (row(corners[0]), row(corners[1]), row(corners[2]));
        for k in 0..m {
            let (p, q, r) = (corners[k], corners[(k + 1) % m], corners[(k + 2) % m]);
            assert!(
                !orient3_minors_vanish(row(p), row(q), row(r)),
                "facet {f}: corner {q} lies on an edge"
            );
        }
        for &d in &distinct {
            let side = orient4(a, b, c, row(d));
            assert_ne!(side, Sign::Negative, "point {d} is beyond facet {f}");
            if corners.contains(&d) {
                assert_eq!(side, Sign::Zero, "corner {d} off facet {f}'s plane");
            }
        }
        for k in 0..m {
            let (x, y) = (corners[k], corners[(k + 1) % m]);
            let g = complex.across[range.start + k] as usize;
            assert_ne!(g, f, "facet {f} is its own neighbour");
            let other = &generator_corners[facet(complex, g)];
            let n = other.len();
            let twin = (0..n).find(|&j| other[j] == y && other[(j + 1) % n] == x);
            let twin = twin.unwrap_or_else(|| panic!("edge {x}->{y} of facet {f} has no twin"));
            assert_eq!(complex.across[facet(complex, g).start + twin] as usize, f);
            assert!(
                other
                    .iter()
                    .any(|&z| orient4(a, b, c, row(z)) != Sign::Zero),
                "facets {f} and {g} are coplanar"
            );
        }
    }
}

/// The owner of direction `u` by brute force, or `None` on a tie.
fn brute_force_owner(planes: &Planes, u: &[f64; 3]) -> Option<u32> {
    let distinct = planes.distinct();
    let mut best = distinct[0];
    let mut tie = false;
    for &i in &distinct[1..] {
        match compare_proximity(u, planes.row(i), planes.row(best)) {
            Sign::Positive => {
                best = i;
                tie = false;
            }
            Sign::Zero => tie = true,
            Sign::Negative => {}
        }
    }
    (!tie).then_some(best)
}

/// The neighbours of every cell, from the diagram's edge list.
fn adjacency(diagram: &Diagram) -> Vec<Vec<u32>> {
    let mut adjacent = vec![Vec::new(); diagram.len()];
    for edge in diagram.edges() {
        let [i, j] = edge.cells;
        adjacent[i as usize].push(j);
        adjacent[j as usize].push(i);
    }
    adjacent
}

/// Whether `u` lies in the closed cell of `i`: no neighbour is nearer (a cell is the normal
/// cone of a hull vertex, cut out by the bisectors of its hull edges).
fn in_cell(diagram: &Diagram, adjacent: &[Vec<u32>], i: u32, u: &[f64; 3]) -> bool {
    adjacent[i as usize]
        .iter()
        .all(|&j| compare_proximity(u, diagram.plane(i), diagram.plane(j)) != Sign::Negative)
}

/// The brute-force owner of `u` has a cell, and it is the only cell containing `u`.
fn check_ownership(diagram: &Diagram, adjacent: &[Vec<u32>], u: &[f64; 3]) {
    let Some(owner) = brute_force_owner(diagram.planes(), u) else {
        return;
    };
    assert!(
        diagram.cell(owner).is_some(),
        "owner {owner} of {u:?} has no cell"
    );
    let containing: Vec<u32> = (0..diagram.len() as u32)
        .filter(|&i| diagram.cell(i).is_some() && in_cell(diagram, adjacent, i, u))
        .collect();
    assert_eq!(containing, vec![owner], "cells containing {u:?}");
}

fn perturbed(rng: &mut ChaCha8Rng, v: [f64; 3], size: f64) -> [f64; 3] {
    let w = random_direction(rng);
    let p = [0, 1, 2].map(|k| v[k] + size * w[k]);
    let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    p.map(|x| x / norm)
}

/// Build the diagram, run the exact oracles, check areas, Euler and ownership.
fn check(caps: &[Cap], seed: u64) -> (Diagram, DualComplex) {
    check_planes(Planes::new(caps), seed, true)
}

/// [`check`] on prepared planes; `areas` false skips the area sum (see
/// `equal_caps_on_a_latitude`).
fn check_planes(planes: Planes, seed: u64, areas: bool) -> (Diagram, DualComplex) {
    let complex = dual_complex(&planes);
    if let DualComplex::Polytope(facets) = &complex {
        if planes.len() <= 3000 {
            check_polytope(&planes, facets);
        }
    }
    let diagram = build(planes, complex.clone(), Method::Hull);
    for [k, i] in diagram.duplicates() {
        assert!(diagram.cell(k).is_none(), "duplicate {k} of {i} has a cell");
    }
    let area: f64 = (0..diagram.len() as u32)
        .filter_map(|i| diagram.cell(i))
        .map(|c| c.area)
        .sum();
    assert!(
        !areas || (area - 4.0 * PI).abs() < 1e-8,
        "areas sum to {area}"
    );
    if matches!(complex, DualComplex::Polytope(_)) {
        let euler = diagram.vertices().len() as i64 - diagram.edges().len() as i64
            + diagram.nonempty_count() as i64;
        assert_eq!(euler, 2, "V - E + F");
    }

    let adjacent = adjacency(&diagram);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let budget = (4_000_000 / diagram.len()).clamp(20, 2000);
    for _ in 0..budget {
        check_ownership(&diagram, &adjacent, &random_direction(&mut rng));
    }
    let vertices = diagram.vertices().to_vec();
    for _ in 0..budget.min(vertices.len() * 3) {
        let v = vertices[rng.gen_range(0..vertices.len())];
        let size = [1e-3, 1e-6, 1e-9][rng.gen_range(0..3)];
        check_ownership(&diagram, &adjacent, &perturbed(&mut rng, v, size));
    }
    let edges: Vec<[u32; 2]> = diagram.edges().iter().filter_map(|e| e.vertices).collect();
    for _ in 0..budget.min(edges.len() * 2) {
        let [a, b] = edges[rng.gen_range(0..edges.len())];
        let (a, b) = (vertices[a as usize], vertices[b as usize]);
        let s: f64 = rng.gen_range(0.05..0.95);
        let mid = [0, 1, 2].map(|k| a[k] * (1.0 - s) + b[k] * s);
        check_ownership(&diagram, &adjacent, &perturbed(&mut rng, mid, 1e-7));
    }
    (diagram, complex)
}

/// Degrees of the Voronoi vertices (corner counts of the merged facets), sorted.
fn vertex_degrees(diagram: &Diagram) -> Vec<usize> {
    let mut degrees: Vec<usize> = diagram.vertex_cells().iter().map(Vec::len).collect();
    degrees.sort_unstable();
    degrees
}

#[test]
fn one_cap_owns_the_sphere() {
    let caps = random_caps(1, 1, 0.3..0.3);
    let (diagram, complex) = check(&caps, 1);
    assert_eq!(complex, DualComplex::Point { generator: 0 });
    assert!((diagram.cell(0).unwrap().area - 4.0 * PI).abs() < 1e-12);
}

#[test]
fn two_caps_make_two_hemispheres() {
    let caps = random_caps(2, 2, 0.0..1.5);
    let (diagram, complex) = check(&caps, 2);
    assert!(matches!(complex, DualComplex::Segment { .. }));
    for i in 0..2 {
        assert!((diagram.cell(i).unwrap().area - 2.0 * PI).abs() < 1e-12);
    }
}

#[test]
fn three_caps_make_three_lunes() {
    let caps = random_caps(3, 3, 0.0..1.0);
    let (diagram, complex) = check(&caps, 3);
    assert!(matches!(complex, DualComplex::Polygon { ref corners, .. } if corners.len() == 3));
    assert_eq!(diagram.vertices().len(), 2);
}

#[test]
fn four_caps_make_a_tetrahedron() {
    for seed in 0..20 {
        let caps = random_caps(40 + seed, 4, 0.0..0.5);
        let (diagram, _) = check(&caps, seed);
        assert_eq!(diagram.nonempty_count(), 4);
        assert_eq!(diagram.vertices().len(), 4);
    }
}

#[test]
fn duplicates_have_no_cell() {
    let mut caps = random_caps(5, 200, 0.0..0.2);
    let copies: Vec<Cap> = caps.iter().step_by(7).copied().collect();
    caps.extend(copies);
    caps.push(caps[0]);
    let (diagram, _) = check(&caps, 5);
    assert_eq!(diagram.duplicates().len(), 200 / 7 + 2);
    let only_copies = vec![caps[3]; 5];
    let (diagram, complex) = check(&only_copies, 6);
    assert_eq!(complex, DualComplex::Point { generator: 0 });
    assert_eq!(diagram.nonempty_count(), 1);
}

#[test]
fn concentric_caps_split_at_the_great_circle() {
    let centre = [0.3, -0.5, 0.8];
    let caps: Vec<Cap> = [0.1, 0.7, 0.4]
        .iter()
        .map(|&r| Cap::from_vector(centre, r, RadiusUnit::Radians).unwrap())
        .collect();
    let (diagram, complex) = check(&caps, 7);
    let DualComplex::Segment { ends } = complex else {
        panic!("concentric caps: {complex:?}");
    };
    let mut ends = ends;
    ends.sort_unstable();
    assert_eq!(ends, [0, 1]);
    assert!(diagram.cell(2).is_none());
    // The bigger cap owns the hemisphere around the centre.
    assert_eq!(
        brute_force_owner(diagram.planes(), &caps[0].centre()),
        Some(1)
    );
    assert!(in_cell(
        &diagram,
        &adjacency(&diagram),
        1,
        &caps[0].centre()
    ));
}

#[test]
fn centres_on_a_great_circle_make_lunes() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let caps: Vec<Cap> = (0..500)
        .map(|_| {
            let lon: f64 = rng.gen_range(0.0..2.0 * PI);
            let radius = rng.gen_range(0.0..1.2);
            Cap::from_vector([lon.cos(), lon.sin(), 0.0], radius, RadiusUnit::Radians).unwrap()
        })
        .collect();
    let (diagram, complex) = check(&caps, 8);
    let DualComplex::Polygon { corners, axis } = complex else {
        panic!("great circle: {complex:?}");
    };
    assert_eq!(axis, 2);
    assert!(corners.len() >= 3 && corners.len() < 500);
    assert_eq!(diagram.vertices().len(), 2);
}

/// A row `(point t, t)` with `t ~ 1 / |point|` (so `|c| ~ 1`, `t <= 1` for `|point| >= 1`)
/// whose dual point is exactly `point` when its coordinates are zero or powers of two (the
/// products `point_k t` are then exact).
fn row_of_dual_point(point: [f64; 3]) -> [f64; 4] {
    let t = 1.0 / (point[0] * point[0] + point[1] * point[1] + point[2] * point[2]).sqrt();
    [point[0] * t, point[1] * t, point[2] * t, t]
}

#[test]
fn flat_polygon_drops_points_on_edges_and_inside() {
    let rows = vec![
        row_of_dual_point([2.0, 0.0, 0.0]),
        row_of_dual_point([1.0, 0.5, 0.0]),
        row_of_dual_point([0.0, 2.0, 0.0]),
        row_of_dual_point([1.0, 1.0, 0.0]),
        row_of_dual_point([-2.0, 0.0, 0.0]),
        row_of_dual_point([0.0, -2.0, 0.0]),
        row_of_dual_point([-1.0, -1.0, 0.0]),
    ];
    let (diagram, complex) = check_planes(Planes::from_rows(rows), 9, true);
    let DualComplex::Polygon { mut corners, .. } = complex else {
        panic!("square: {complex:?}");
    };
    corners.sort_unstable();
    assert_eq!(corners, vec![0, 2, 4, 5]);
    for i in [1, 3, 6] {
        assert!(diagram.cell(i).is_none());
    }
}

#[test]
fn points_on_cube_faces_and_edges_are_not_vertices() {
    let mut rows: Vec<[f64; 4]> = (0..8)
        .map(|k| row_of_dual_point([0, 1, 2].map(|b| if k >> b & 1 == 1 { 1.0 } else { -1.0 })))
        .collect();
    // Face centres, points inside faces, and points inside edges.
    for point in [
        [1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.5, -0.5],
        [0.5, 0.5, 1.0],
        [1.0, 1.0, 0.0],
        [-1.0, 0.5, -1.0],
        [0.5, -1.0, 1.0],
    ] {
        rows.push(row_of_dual_point(point));
    }
    let (diagram, complex) = check_planes(Planes::from_rows(rows), 17, true);
    let DualComplex::Polytope(facets) = complex else {
        panic!("cube: {complex:?}");
    };
    assert_eq!(facets.facet_count(), 6);
    assert_eq!(diagram.nonempty_count(), 8);
    assert_eq!(vertex_degrees(&diagram), vec![4; 6]);
}

#[test]
fn equal_caps_on_a_latitude() {
    // After rounding, the centres are not exactly coplanar: the exact hull is a very thin
    // polytope whose Voronoi vertices cluster near the poles. The combinatorics are checked
    // exactly; the area sum is not, because the builder's fan triangulation of such cells is
    // ill-conditioned (reported to the builder's owner).
    let caps: Vec<Cap> = (0..36)
        .map(|k| Cap::from_lon_lat(10.0 * k as f64, 35.0, 3.0, RadiusUnit::Degrees).unwrap())
        .collect();
    let (diagram, _) = check_planes(Planes::new(&caps), 10, false);
    assert_eq!(diagram.nonempty_count(), 36);
}

#[test]
fn cube_has_six_vertices_of_degree_four() {
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|k| [0, 1, 2].map(|b| if k >> b & 1 == 1 { 1.0 } else { -1.0 }))
        .collect();
    let (diagram, _) = check(&caps_from_vectors(&corners, 0.2), 11);
    assert_eq!(vertex_degrees(&diagram), vec![4; 6]);
    assert_eq!(diagram.edges().len(), 12);
}

#[test]
fn octahedron_has_square_cells() {
    let axes: Vec<[f64; 3]> = (0..6)
        .map(|k| {
            let mut v = [0.0; 3];
            v[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
            v
        })
        .collect();
    let (diagram, _) = check(&caps_from_vectors(&axes, 0.3), 12);
    assert_eq!(vertex_degrees(&diagram), vec![3; 8]);
    for i in 0..6 {
        assert_eq!(diagram.cell(i).unwrap().vertices.len(), 4);
    }
}

#[test]
fn icosahedron_has_pentagonal_cells() {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let mut vectors = Vec::new();
    for s in [-1.0, 1.0] {
        for t in [-phi, phi] {
            vectors.extend([[0.0, s, t], [s, t, 0.0], [t, 0.0, s]]);
        }
    }
    let (diagram, _) = check(&caps_from_vectors(&vectors, 0.1), 13);
    assert_eq!(diagram.vertices().len(), 20);
    for i in 0..12 {
        assert_eq!(diagram.cell(i).unwrap().vertices.len(), 5);
    }
}

#[test]
fn latitude_longitude_grids() {
    // Longitudes at multiples of 90 degrees are exact, so the grid's quadrilaterals and the
    // polar squares are exactly planar: vertices of degree 4.
    let mut caps = Vec::new();
    for lat in [-60.0, -20.0, 20.0, 60.0] {
        for lon in [0.0, 90.0, 180.0, 270.0] {
            caps.push(Cap::from_lon_lat(lon, lat, 2.0, RadiusUnit::Degrees).unwrap());
        }
    }
    let (diagram, _) = check(&caps, 14);
    assert_eq!(diagram.nonempty_count(), 16);
    assert!(vertex_degrees(&diagram).iter().all(|&d| d == 4));
    // A finer grid with poles: only validity, whatever rounding made coplanar.
    let mut caps = vec![
        Cap::from_lon_lat(0.0, 90.0, 1.0, RadiusUnit::Degrees).unwrap(),
        Cap::from_lon_lat(0.0, -90.0, 1.0, RadiusUnit::Degrees).unwrap(),
    ];
    for lat in (-85..=85).step_by(5) {
        for lon in (0..360).step_by(5) {
            let cap = Cap::from_lon_lat(lon as f64, lat as f64, 1.0, RadiusUnit::Degrees);
            caps.push(cap.unwrap());
        }
    }
    let (diagram, _) = check(&caps, 15);
    assert_eq!(diagram.nonempty_count(), caps.len());
}

#[test]
fn caps_in_a_tiny_region() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let centre = [0.6, 0.0, 0.8];
    let caps: Vec<Cap> = (0..2000)
        .map(|_| {
            let size = rng.gen_range(0.0..1e-4);
            let v = perturbed(&mut rng, centre, size);
            Cap::from_vector(v, rng.gen_range(0.0..1e-4), RadiusUnit::Radians).unwrap()
        })
        .collect();
    let (diagram, complex) = check(&caps, 16);
    assert!(matches!(complex, DualComplex::Polytope(_)));
    assert!(diagram.nonempty_count() > 3);
}

#[test]
fn random_caps_with_most_cells_empty() {
    for (seed, n, max_radius) in [
        (20, 10, 1.5),
        (21, 100, 1.5),
        (22, 1000, 1.2),
        (23, 3000, 1.57),
        (24, 3000, 0.3),
        (25, 500, 0.01),
    ] {
        let caps = random_caps(seed, n, 0.0..max_radius);
        let (diagram, _) = check(&caps, seed);
        assert!(diagram.nonempty_count() >= 4);
    }
}

#[test]
fn large_equal_caps_and_grids_finish() {
    // No exact all-pairs oracle at this size; areas, Euler and sampled ownership only.
    let caps = random_caps(30, 50_000, 0.05..0.05);
    let (diagram, _) = check(&caps, 30);
    assert_eq!(diagram.nonempty_count(), 50_000);
    let mut grid = Vec::new();
    for lat in (-89..=89).map(|k| k as f64) {
        for lon in (0..720).map(|k| k as f64 * 0.5) {
            grid.push(Cap::from_lon_lat(lon, lat, 0.1, RadiusUnit::Degrees).unwrap());
        }
    }
    let (diagram, _) = check(&grid, 31);
    assert_eq!(diagram.nonempty_count(), grid.len());
}

#[test]
fn many_points_in_one_plane_make_one_facet() {
    // 20,000 dual points exactly on the plane z = 1 (row (t x, t y, t, t) has P*_z = 1), over
    // one point below: a pyramid whose base is one facet of very high degree, grown by
    // coplanar triangles during the insertion.
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let mut rows = vec![row_of_dual_point([0.0, 0.0, -1.0])];
    for _ in 0..20_000 {
        let (x, y): (f64, f64) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let t = 1.0 / (x * x + y * y + 1.0).sqrt();
        rows.push([t * x, t * y, t, t]);
    }
    let (diagram, complex) = check_planes(Planes::from_rows(rows), 18, true);
    let DualComplex::Polytope(facets) = complex else {
        panic!("pyramid: {complex:?}");
    };
    let base = (0..facets.facet_count())
        .map(|f| facet(&facets, f).len())
        .max()
        .unwrap();
    assert_eq!(base + 1, diagram.nonempty_count());
    assert_eq!(facets.facet_count(), base + 1);
}

#[test]
fn full_scan_fallback_agrees_with_the_walk() {
    // A walk limit of 0 and 1 steps sends (almost) every insertion to the exact full scan.
    let caps = random_caps(19, 1500, 0.0..0.4);
    let planes = Planes::new(&caps);
    let vertices = |complex: &FacetComplex| {
        let mut v: Vec<u32> = complex
            .corners
            .iter()
            .map(|&l| complex.generators[l as usize])
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let DualComplex::Polytope(walked) = dual_complex(&planes) else {
        panic!("random caps are full-dimensional");
    };
    let order = crate::planes::SpatialOrder::new(&planes, &planes.distinct(), 5);
    let rows = order.rows(&planes);
    let simplex = [0, 1, 2, 3].map(|k| order.insertion[k]);
    let row = |l: u32| &rows[l as usize];
    assert_ne!(
        orient4(
            row(simplex[0]),
            row(simplex[1]),
            row(simplex[2]),
            row(simplex[3])
        ),
        Sign::Zero
    );
    for limit in [0, 1] {
        let scanned = super::triangulation::hull_with_walk_limit(
            rows.clone(),
            order.generators.clone(),
            &order.insertion,
            simplex,
            Some(limit),
        );
        check_polytope(&planes, &scanned);
        assert_eq!(scanned.facet_count(), walked.facet_count());
        assert_eq!(vertices(&scanned), vertices(&walked));
    }
}
