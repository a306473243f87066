//! The area fit (`fit_radii`), centroids and `relax`, checked against oracles that do not use
//! the fit: the areas of an independently built diagram of the reported caps, Monte Carlo
//! integration, and hand-decided infeasible inputs.

mod common;
mod runner;

use common::{random_direction, rng};
use rand::Rng;
use runner::slvd_with_input as slvd;
use spherical_laguerre::fit::RelaxOptions;
use spherical_laguerre::{
    diagram, fit_radii, relax, Cap, FitError, FitOptions, Method, RadiusUnit,
};
use std::f64::consts::PI;

fn uniform(seed: u64, n: usize) -> Vec<[f64; 3]> {
    let mut rng = rng(seed);
    (0..n).map(|_| random_direction(&mut rng)).collect()
}

/// Targets spread over `spread` times (log-uniform), seeded.
fn spread_targets(seed: u64, n: usize, spread: f64) -> Vec<f64> {
    let mut rng = rng(seed);
    (0..n)
        .map(|_| spread.powf(rng.gen_range(0.0..1.0)))
        .collect()
}

/// `k` clusters of `n / k` centres each, of angular size about `size`.
fn clustered(seed: u64, n: usize, k: usize, size: f64) -> Vec<[f64; 3]> {
    let mut rng = rng(seed);
    let middles: Vec<[f64; 3]> = (0..k).map(|_| random_direction(&mut rng)).collect();
    (0..n)
        .map(|i| {
            let m = middles[i % k];
            let d = random_direction(&mut rng);
            let v = [0, 1, 2].map(|a| m[a] + size * d[a]);
            let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| x / norm)
        })
        .collect()
}

/// The areas of the diagram of the reported caps, built again through the public API, and the
/// largest relative error against the targets scaled to 4 pi.
fn independent_error(centres: &[[f64; 3]], radii: &[f64], targets: &[f64]) -> f64 {
    let caps: Vec<Cap> = centres
        .iter()
        .zip(radii)
        .map(|(&c, &r)| Cap::from_vector(c, r, RadiusUnit::Radians).unwrap())
        .collect();
    let d = diagram(&caps, Method::Clip).unwrap();
    assert!(d.certify(&caps).is_certified());
    let total: f64 = targets.iter().sum();
    (0..caps.len())
        .map(|i| {
            let area = d.cell(i as u32).map_or(0.0, |c| c.area);
            let target = targets[i] * 4.0 * PI / total;
            (area - target).abs() / target
        })
        .fold(0.0, f64::max)
}

/// Fit, check the reported and the independently recomputed errors, return the Newton steps.
fn converged(centres: &[[f64; 3]], targets: &[f64], options: &FitOptions) -> usize {
    let fit = match fit_radii(centres, targets, options) {
        Ok(fit) => fit,
        Err(e) => panic!("{e}"),
    };
    assert!(fit.max_relative_error <= options.tolerance);
    assert!(fit.radii.iter().all(|&r| (0.0..PI / 2.0).contains(&r)));
    let smallest = fit.radii.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((smallest - options.min_radius).abs() < 1e-12);
    let error = independent_error(centres, &fit.radii, targets);
    assert!(error <= options.tolerance, "independent error {error}");
    assert_eq!(fit.history.len(), fit.iterations + 1);
    fit.iterations
}

#[test]
fn uniform_centres_equal_targets() {
    let n = 5000;
    let steps = converged(&uniform(1, n), &vec![1.0; n], &FitOptions::default());
    assert!(steps <= 10, "{steps} steps");
}

/// The precision floor of cell `i` (steradians): `8 eps (sum_j L_ij + nu_i)` with
/// `L_ij = |a - b| (m . P_i) / |P_i - P_j|` the derivative of cell `i`'s area in the weight of
/// its neighbour `j` (`papers/fit.md`), computed here from the public diagram of the caps. A
/// cosine carries its weight only to an ulp, so no f64 radii set a cell better than a few ulps
/// of its weights times these derivatives.
fn floors(caps: &[Cap], d: &spherical_laguerre::Diagram, targets: &[f64]) -> Vec<f64> {
    let dual = |i: u32| {
        let cap = &caps[i as usize];
        cap.centre().map(|x| x / cap.cos_radius())
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut sums = vec![0.0; caps.len()];
    for edge in d.edges() {
        let Some([a, b]) = edge.vertices else {
            continue;
        };
        let (a, b) = (d.vertices()[a as usize], d.vertices()[b as usize]);
        let [i, j] = edge.cells;
        let (p, q) = (dual(i), dual(j));
        let chord = [0, 1, 2].map(|k| a[k] - b[k]);
        let mid = [0, 1, 2].map(|k| a[k] + b[k]);
        let gap = [0, 1, 2].map(|k| p[k] - q[k]);
        let weight =
            dot(chord, chord).sqrt() * dot(mid, p) / (dot(mid, mid).sqrt() * dot(gap, gap).sqrt());
        sums[i as usize] += weight;
        sums[j as usize] += weight;
    }
    let total: f64 = targets.iter().sum();
    sums.iter()
        .zip(targets)
        .map(|(s, t)| 8.0 * f64::EPSILON * (s + t * 4.0 * PI / total))
        .collect()
}

/// Fit at the default tolerance and check every cell of an independently built diagram of the
/// reported caps against 1e-9. With `needs_polish`, also that the input is one where rows
/// rounded one by one are not good enough: some cell's floor (`floors`) is above 1e-9 of its
/// target, and no Newton iterate (each cap's row rounded on its own) met the tolerance, so the
/// polish, which chooses the rows together, had to.
fn converges_past_the_rounding_floor(centres: &[[f64; 3]], targets: &[f64], needs_polish: bool) {
    let options = FitOptions::default();
    let fit = match fit_radii(centres, targets, &options) {
        Ok(fit) => fit,
        Err(FitError::NotConverged { best }) => panic!(
            "not converged: largest relative error {:e}",
            best.max_relative_error
        ),
        Err(e) => panic!("{e}"),
    };
    assert!(fit.iterations <= 15, "{} steps", fit.iterations);
    let caps: Vec<Cap> = centres
        .iter()
        .zip(&fit.radii)
        .map(|(&c, &r)| Cap::from_vector(c, r, RadiusUnit::Radians).unwrap())
        .collect();
    let d = diagram(&caps, Method::Hull).unwrap();
    let floor = floors(&caps, &d, targets);
    let mut beyond_floor = 0;
    for (i, &floor) in floor.iter().enumerate() {
        let area = d.cell(i as u32).map_or(0.0, |c| c.area);
        let (target, error) = (fit.targets[i], (area - fit.targets[i]).abs());
        assert_eq!(
            area, fit.areas[i],
            "cell {i}: the reported area is the diagram's"
        );
        assert!(
            error <= 1e-9 * target,
            "cell {i}: error {:e} of its target",
            error / target
        );
        beyond_floor += usize::from(floor > 1e-9 * target);
    }
    if !needs_polish {
        return;
    }
    assert!(beyond_floor > 0, "no cell's floor is above the tolerance");
    let newton_best = fit
        .history
        .iter()
        .map(|s| s.max_relative_error)
        .fold(f64::INFINITY, f64::min);
    assert!(
        newton_best > 1e-9,
        "Newton alone reached {newton_best:e}: the input does not need the polish"
    );
}

#[test]
fn uniform_centres_targets_spread_100x() {
    let n = 20000;
    converges_past_the_rounding_floor(&uniform(2, n), &spread_targets(3, n, 100.0), false);
}

#[test]
fn close_pairs_of_centres_targets_spread_100x() {
    // Twenty centres get a partner 1e-5 rad away: one ulp of a pair's cosines moves its shared
    // edge by 1e-9 of the cells' areas and more.
    let n = 20000;
    let mut centres = uniform(4, n - 20);
    let mut rng = rng(5);
    for k in 0..20 {
        let c = centres[k];
        let d = random_direction(&mut rng);
        let p = [0, 1, 2].map(|a| c[a] + 1e-5 * d[a]);
        let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        centres.push(p.map(|x| x / norm));
    }
    converges_past_the_rounding_floor(&centres, &spread_targets(6, n, 100.0), true);
}

#[test]
fn sizes_from_4_to_10000() {
    // A regular tetrahedron with unequal targets, then random sets.
    let s = 1.0 / 3f64.sqrt();
    let tetrahedron = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
    converged(&tetrahedron, &[1.0, 2.0, 3.0, 4.0], &FitOptions::default());
    for (seed, n) in [(4, 10), (5, 100), (6, 1000), (7, 10000)] {
        converged(
            &uniform(seed, n),
            &spread_targets(seed, n, 10.0),
            &FitOptions::default(),
        );
    }
}

#[test]
fn clustered_centres_targets_spread_10000x() {
    let n = 2000;
    let options = FitOptions {
        max_iterations: 100,
        ..FitOptions::default()
    };
    converged(
        &clustered(8, n, 20, 0.1),
        &spread_targets(9, n, 1e4),
        &options,
    );
}

#[test]
fn cells_close_to_empty_during_the_iteration() {
    // A few cells must shrink a millionfold from their Voronoi areas.
    let n = 1000;
    let mut targets = vec![1.0; n];
    for t in targets.iter_mut().step_by(97) {
        *t = 1e-6;
    }
    // The millionfold smaller cells settle to about 2e-9 relative (a few 1e-17 sr).
    let options = FitOptions {
        tolerance: 1e-8,
        ..FitOptions::default()
    };
    let steps = converged(&uniform(10, n), &targets, &options);
    assert!(steps > 3);
}

#[test]
fn gauge_and_method_options() {
    let n = 500;
    let (centres, targets) = (uniform(11, n), spread_targets(12, n, 50.0));
    let options = FitOptions {
        min_radius: 0.2,
        method: Method::Clip,
        ..FitOptions::default()
    };
    converged(&centres, &targets, &options);
}

#[test]
fn errors_decided_before_iterating() {
    let good = uniform(13, 20);
    let ones = vec![1.0; 20];
    let fit = |c: &[[f64; 3]], t: &[f64]| fit_radii(c, t, &FitOptions::default());
    assert_eq!(fit(&[], &[]), Err(FitError::NoCentres));
    assert!(matches!(
        fit(&good, &ones[..19]),
        Err(FitError::LengthMismatch {
            centres: 20,
            targets: 19
        })
    ));
    let mut t = ones.clone();
    t[3] = f64::NAN;
    assert!(matches!(
        fit(&good, &t),
        Err(FitError::TargetNotFinite { row: 3, .. })
    ));
    t[3] = 0.0;
    assert!(matches!(
        fit(&good, &t),
        Err(FitError::TargetNotPositive { row: 3, .. })
    ));
    t[3] = -1.0;
    assert!(matches!(
        fit(&good, &t),
        Err(FitError::TargetNotPositive { row: 3, .. })
    ));
    // 19 + 19 of 57: exactly half the sphere is already too much.
    t[3] = 19.0;
    assert!(matches!(
        fit(&good, &t),
        Err(FitError::TargetTooLarge { row: 3, .. })
    ));
    let mut c = good.clone();
    c[5][1] = f64::NAN;
    assert!(matches!(
        fit(&c, &ones),
        Err(FitError::CentreNotFinite {
            row: 5,
            component: 1,
            ..
        })
    ));
    c[5] = [0.0; 3];
    assert_eq!(fit(&c, &ones), Err(FitError::ZeroCentre { row: 5 }));
    // The same direction at another length is the same centre.
    c[5] = good[2].map(|x| 3.0 * x);
    assert_eq!(
        fit(&c, &ones),
        Err(FitError::DuplicateCentres {
            first: 2,
            repeat: 5
        })
    );
    c[5] = good[2];
    assert_eq!(
        fit(&c, &ones),
        Err(FitError::DuplicateCentres {
            first: 2,
            repeat: 5
        })
    );
    // Closed hemispheres: the open upper one, and the upper one with centres on its equator
    // (the origin is then on the boundary of the hull of the centres).
    let upper: Vec<[f64; 3]> = good
        .iter()
        .map(|v| [v[0], v[1], v[2].abs() + 0.01])
        .collect();
    assert_eq!(fit(&upper, &ones), Err(FitError::Hemisphere));
    let mut closed = upper.clone();
    closed[0] = [1.0, 0.0, 0.0];
    closed[1] = [-1.0, 0.0, 0.0];
    closed[2] = [0.0, 1.0, 0.0];
    closed[3] = [0.0, -1.0, 0.0];
    assert_eq!(fit(&closed, &ones), Err(FitError::Hemisphere));
    assert_eq!(fit(&good[..3], &ones[..3]), Err(FitError::Hemisphere));
    // One centre below the equator opens the hemisphere: the same set fits.
    closed[4] = [0.0, 0.0, -1.0];
    assert!(fit(&closed, &ones).is_ok());
    let bad = FitOptions {
        tolerance: 0.0,
        ..FitOptions::default()
    };
    assert!(matches!(
        fit_radii(&good, &ones, &bad),
        Err(FitError::BadOption(_))
    ));
    let bad = FitOptions {
        min_radius: PI / 2.0,
        ..FitOptions::default()
    };
    assert!(matches!(
        fit_radii(&good, &ones, &bad),
        Err(FitError::BadOption(_))
    ));
}

#[test]
fn not_converged_carries_the_best_radii() {
    let n = 2000;
    let (centres, targets) = (uniform(14, n), spread_targets(15, n, 100.0));
    let options = FitOptions {
        max_iterations: 3,
        ..FitOptions::default()
    };
    let Err(FitError::NotConverged { best }) = fit_radii(&centres, &targets, &options) else {
        panic!("three steps cannot reach 1e-9 here");
    };
    assert_eq!(best.iterations, 3);
    assert!(best.max_relative_error > 1e-9);
    // Its error is that of its radii, and better than the start's.
    let error = independent_error(&centres, &best.radii, &targets);
    assert!((error - best.max_relative_error).abs() <= 1e-9 * error.max(1.0));
    assert!(best.max_relative_error < best.history[0].max_relative_error);
    // The best of the iterates is the one carried.
    let least = best
        .history
        .iter()
        .map(|s| s.max_relative_error)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best.max_relative_error, least);
}

#[test]
fn newton_converges_quadratically_near_the_solution() {
    // Once full steps are taken, each squares the error (up to a constant) until the f64
    // floor (a few 1e-12 here, papers/fit.md), so steps ending below 1e-10 are not judged.
    let n = 3000;
    let fit = fit_radii(
        &uniform(20, n),
        &spread_targets(21, n, 10.0),
        &FitOptions {
            tolerance: 1e-13,
            ..FitOptions::default()
        },
    );
    let history = match fit {
        Ok(fit) => fit.history,
        Err(FitError::NotConverged { best }) => best.history,
        Err(e) => panic!("{e}"),
    };
    let errors: Vec<f64> = history.iter().map(|s| s.max_relative_error).collect();
    let mut quadratic = 0;
    for k in 1..history.len() {
        let (before, after) = (errors[k - 1], errors[k]);
        if history[k].step == 1.0 && before < 0.1 && after > 1e-10 {
            assert!(
                after <= 10.0 * before * before,
                "step {k}: {before:e} -> {after:e} ({errors:?})"
            );
            quadratic += 1;
        }
    }
    assert!(quadratic >= 2, "{errors:?}");
    assert!(errors.last().unwrap() < &1e-11, "{errors:?}");
}

#[test]
fn infeasible_targets_end_as_not_converged() {
    // Two antipodal pairs of centres close together: each pair together cannot cover much
    // more than a hemisphere plus a thin lune, yet its targets ask for nearly everything.
    let centres = [
        [1.0, 0.0, 0.0],
        [1.0, 0.01, 0.0],
        [-1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.01],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, -1.0, -1.0],
    ];
    let targets = [1.2, 1.2, 0.8, 0.8, 1e-3, 1e-3, 1e-3];
    let options = FitOptions {
        max_iterations: 30,
        ..FitOptions::default()
    };
    match fit_radii(&centres, &targets, &options) {
        Err(FitError::NotConverged { best }) => {
            assert_eq!(best.radii.len(), 7);
            assert!(best.max_relative_error > 1e-3);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

/// The owner of `u` among caps `(centre, cos r)`: the largest `u . c / cos r`.
fn owner(centres: &[[f64; 3]], cosines: &[f64], u: [f64; 3]) -> usize {
    let score = |i: usize| {
        (u[0] * centres[i][0] + u[1] * centres[i][1] + u[2] * centres[i][2]) / cosines[i]
    };
    (0..centres.len())
        .max_by(|&a, &b| score(a).total_cmp(&score(b)))
        .unwrap()
}

#[test]
fn centroids_match_monte_carlo() {
    let n = 20;
    let centres = uniform(16, n);
    let mut r = rng(17);
    let radii: Vec<f64> = (0..n).map(|_| r.gen_range(0.0..0.6)).collect();
    let cosines: Vec<f64> = radii.iter().map(|x| x.cos()).collect();
    let caps: Vec<Cap> = centres
        .iter()
        .zip(&radii)
        .map(|(&c, &x)| Cap::from_vector(c, x, RadiusUnit::Radians).unwrap())
        .collect();
    let d = diagram(&caps, Method::Hull).unwrap();
    assert!(d.certify(&caps).is_certified());
    let samples = 400_000;
    let mut sums = vec![[0.0; 3]; n];
    let mut counts = vec![0usize; n];
    for _ in 0..samples {
        let u = random_direction(&mut r);
        let i = owner(&centres, &cosines, u);
        counts[i] += 1;
        for k in 0..3 {
            sums[i][k] += u[k];
        }
    }
    let mut compared = 0;
    for i in 0..n {
        let Some(centroid) = d.centroid(i as u32) else {
            assert!(
                counts[i] < 50,
                "cell {i} is empty but got {} samples",
                counts[i]
            );
            continue;
        };
        if counts[i] < 20_000 {
            continue;
        }
        // The vector area: 4 pi times the mean of u over the sphere restricted to the cell.
        let estimate = sums[i].map(|x| x * 4.0 * PI / samples as f64);
        let exact = d.vector_area(i as u32).unwrap();
        for k in 0..3 {
            assert!(
                (estimate[k] - exact[k]).abs() < 0.01,
                "cell {i}: {estimate:?} vs {exact:?}"
            );
        }
        let norm = (sums[i].iter().map(|x| x * x).sum::<f64>()).sqrt();
        let angle = (0..3)
            .map(|k| centroid[k] * sums[i][k] / norm)
            .sum::<f64>()
            .min(1.0)
            .acos();
        assert!(angle < 0.02, "cell {i}: centroid off by {angle} rad");
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} cells compared");
}

#[test]
fn centroids_of_lunes_worked_by_hand() {
    // Centres on the equator: every bisector plane holds the polar axis, so the cells are
    // lunes between meridians. Between longitudes `a` and `b` a lune has area `2 (b - a)` and
    // vector area `integral of u dA = (pi / 2) (sin b - sin a, cos a - cos b, 0)`.
    let longitudes = [0.0f64, 100f64.to_radians(), 220f64.to_radians()];
    let radii = [0.3, 0.5, 0.2];
    let caps: Vec<Cap> = longitudes
        .iter()
        .zip(&radii)
        .map(|(&l, &r)| Cap::from_vector([l.cos(), l.sin(), 0.0], r, RadiusUnit::Radians).unwrap())
        .collect();
    let d = diagram(&caps, Method::Hull).unwrap();
    // The meridian between neighbours i and j = i + 1: cos(x - l_i) / cos r_i equals
    // cos(x - l_j) / cos r_j, that is A cos x + B sin x = 0; the root between l_i and l_j.
    let boundary = |i: usize| {
        let j = (i + 1) % 3;
        let (ti, tj) = (radii[i].cos(), radii[j].cos());
        let a = tj * longitudes[i].cos() - ti * longitudes[j].cos();
        let b = tj * longitudes[i].sin() - ti * longitudes[j].sin();
        let x = (-a).atan2(b);
        let gap = (longitudes[j] - longitudes[i]).rem_euclid(2.0 * PI);
        [x, x + PI]
            .into_iter()
            .map(|x| x.rem_euclid(2.0 * PI))
            .find(|x| (x - longitudes[i]).rem_euclid(2.0 * PI) < gap)
            .unwrap()
    };
    for i in 0..3 {
        let (from, to) = (boundary((i + 2) % 3), boundary(i));
        let to = from + (to - from).rem_euclid(2.0 * PI);
        let area = d.cell(i as u32).unwrap().area;
        assert!(
            (area - 2.0 * (to - from)).abs() < 1e-13,
            "cell {i}: area {area}"
        );
        let expected = [
            0.5 * PI * (to.sin() - from.sin()),
            0.5 * PI * (from.cos() - to.cos()),
            0.0,
        ];
        let vector = d.vector_area(i as u32).unwrap();
        let centroid = d.centroid(i as u32).unwrap();
        let length = expected.iter().map(|x| x * x).sum::<f64>().sqrt();
        for k in 0..3 {
            assert!(
                (vector[k] - expected[k]).abs() < 1e-13,
                "cell {i}: {vector:?}"
            );
            assert!((centroid[k] - expected[k] / length).abs() < 1e-13);
        }
    }
}

#[test]
fn relax_moves_centres_to_centroids_with_equal_areas() {
    let n = 300;
    let centres = uniform(18, n);
    let options = RelaxOptions {
        iterations: 30,
        ..RelaxOptions::default()
    };
    let relaxed = relax(&centres, None, &options).unwrap();
    assert_eq!(relaxed.history.len(), 30);
    assert!(relaxed.fit.max_relative_error <= 1e-9);
    let first = relaxed.history[0].max_centroid_distance;
    assert!(
        relaxed.max_centroid_distance < 0.3 * first,
        "{first} -> {}",
        relaxed.max_centroid_distance
    );
    // Independent check of the areas and of the reported distance.
    assert!(independent_error(&relaxed.centres, &relaxed.fit.radii, &vec![1.0; n]) <= 1e-9);
    let caps: Vec<Cap> = relaxed
        .centres
        .iter()
        .zip(&relaxed.fit.radii)
        .map(|(&c, &x)| Cap::from_vector(c, x, RadiusUnit::Radians).unwrap())
        .collect();
    let d = diagram(&caps, Method::Clip).unwrap();
    assert!(d.certify(&caps).is_certified());
    let distance = (0..n)
        .map(|i| {
            let g = d.centroid(i as u32).unwrap();
            let c = relaxed.centres[i];
            (c[0] * g[0] + c[1] * g[1] + c[2] * g[2]).min(1.0).acos()
        })
        .fold(0.0, f64::max);
    assert!((distance - relaxed.max_centroid_distance).abs() < 1e-6);
}

/// A CSV of `n` seeded stations with a population-like column spread over 1000x.
fn stations(n: usize) -> String {
    let mut r = rng(19);
    let mut text = String::from("name,lon,lat,population\n");
    for i in 0..n {
        let v = random_direction(&mut r);
        let lon = v[1].atan2(v[0]).to_degrees();
        let lat = v[2].asin().to_degrees();
        let population = 1000f64.powf(r.gen_range(0.0..1.0));
        text += &format!("\"st {i}\",{lon},{lat},{population}\n");
    }
    text
}

#[test]
fn cli_fit_output_reproduces_the_targets_through_slvd_diagram() {
    let input = stations(3000);
    let fitted = slvd(&["fit", "-", "--target", "population"], &input);
    assert_eq!(
        fitted.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&fitted.stderr)
    );
    let csv = String::from_utf8(fitted.stdout).unwrap();
    assert!(csv.starts_with("name,lon,lat,population,radius,area\n"));
    let json = slvd(&["diagram", "-"], &csv);
    assert!(json.status.success());
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplitn(4, ',').map(str::to_string).collect())
        .collect();
    let populations: Vec<f64> = rows.iter().map(|r| r[2].parse().unwrap()).collect();
    let total: f64 = populations.iter().sum();
    let cells = value["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3000);
    for (i, cell) in cells.iter().enumerate() {
        let area = cell["area"].as_f64().unwrap();
        let target = populations[i] * 4.0 * PI / total;
        assert!(
            (area - target).abs() <= 1e-9 * target,
            "cell {i}: {area} vs {target}"
        );
        // The `area` column is that same area.
        let written: f64 = rows[i][0].parse().unwrap();
        assert!((written - area).abs() <= 1e-15 * area);
    }
}

#[test]
fn cli_fit_exit_codes_and_summary() {
    let input = stations(200);
    let summary = slvd(
        &["fit", "-", "--target", "population", "--format", "summary"],
        &input,
    );
    assert_eq!(summary.status.code(), Some(0));
    let value: serde_json::Value = serde_json::from_slice(&summary.stdout).unwrap();
    assert_eq!(value["converged"], true);
    assert!(value["max_relative_error"].as_f64().unwrap() <= 1e-9);
    assert!(value["iterations"].as_u64().unwrap() >= 1);
    // Not converged: exit 1, the best radii still written.
    let short = slvd(
        &[
            "fit",
            "-",
            "--target",
            "population",
            "--max-iterations",
            "1",
        ],
        &input,
    );
    assert_eq!(short.status.code(), Some(1));
    assert_eq!(
        String::from_utf8(short.stdout).unwrap().lines().count(),
        201
    );
    // Bad input: exit 2, nothing written.
    for (args, text, message) in [
        (
            vec!["fit", "-", "--target", "nope"],
            input.clone(),
            "no column `nope`",
        ),
        (
            vec!["fit", "-", "--target", "population"],
            input.replacen("\"st 3\",", "\"st 3\",x", 1),
            "row",
        ),
        (
            vec!["fit", "-", "--target", "population", "--tolerance", "-1"],
            input.clone(),
            "--tolerance",
        ),
        (
            vec!["fit", "-", "--target", "w"],
            "lon,lat,w\n0,10,1\n90,10,1\n180,10,1\n270,10,1\n".to_string(),
            "hemisphere",
        ),
        (
            vec!["fit", "-", "--target", "w"],
            "lon,lat,w\n0,0,1\n0,0,0\n".to_string(),
            "positive",
        ),
    ] {
        let out = slvd(&args, &text);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

#[test]
fn cli_relax_writes_moved_centres_and_radii() {
    let input = stations(300);
    let out = slvd(&["relax", "-", "--iterations", "5"], &input);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("name,lon,lat,population,radius,area\n"));
    assert_ne!(
        csv.lines().nth(1).unwrap().split(',').nth(1),
        input.lines().nth(1).unwrap().split(',').nth(1)
    );
    let json = slvd(&["diagram", "-"], &csv);
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    for cell in value["cells"].as_array().unwrap() {
        let area = cell["area"].as_f64().unwrap();
        assert!((area - 4.0 * PI / 300.0).abs() <= 1e-9 * 4.0 * PI / 300.0);
    }
    // The distance left between centres and centroids is a note: said, unless --quiet.
    let told = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(told.contains("centre-to-centroid distance"), "{told}");
    let quiet = slvd(&["-q", "relax", "-", "--iterations", "5"], &input);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(
        quiet.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&quiet.stderr)
    );
    assert_eq!(quiet.stdout, csv.as_bytes());
}
