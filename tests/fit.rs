//! The area fit (`fit_radii`), centroids and `relax`, checked against oracles that do not use
//! the fit: the areas of an independently built diagram of the reported caps, Monte Carlo
//! integration, and hand-decided infeasible inputs.

mod common;

use common::{random_direction, rng};
use rand::Rng;
use spherical_laguerre::fit::{RelaxOptions, Step};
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
    let total: f64 = targets.iter().sum();
    (0..caps.len())
        .map(|i| {
            let area = d.cell(i as u32).map_or(0.0, |c| c.area);
            let target = targets[i] * 4.0 * PI / total;
            (area - target).abs() / target
        })
        .fold(0.0, f64::max)
}

fn converged(centres: &[[f64; 3]], targets: &[f64], options: &FitOptions) -> (usize, Vec<Step>) {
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
    (fit.iterations, fit.history)
}

#[test]
fn uniform_centres_equal_targets() {
    let n = 5000;
    let (steps, _) = converged(&uniform(1, n), &vec![1.0; n], &FitOptions::default());
    assert!(steps <= 10, "{steps} steps");
}

#[test]
fn uniform_centres_targets_spread_100x() {
    let n = 20000;
    let (steps, history) = converged(
        &uniform(2, n),
        &spread_targets(3, n, 100.0),
        &FitOptions::default(),
    );
    eprintln!("{history:?}");
    assert!(steps <= 15, "{steps} steps");
}
