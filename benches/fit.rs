//! The area fit (group `fit`): `n` uniform random centres, targets log-uniform over 100x,
//! from equal radii to a relative area error of 1e-9 on every cell; and `relax` (group
//! `relax`): equal areas, `RELAX_STEPS` Lloyd steps. One core. Targets: 1e5 caps within 2 s
//! and 15 Newton steps, 1e6 within 30 s, Newton steps not growing from 1e4 to 1e6; relax at
//! 1e5 with 50 Lloyd steps within 60 s.
//!
//! `FIT_SIZES` (default `10000,100000`), `RELAX_SIZES` (default `10000`) and `RELAX_STEPS`
//! (default 50) choose the runs. Every run first prints the Newton steps and the error reached.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::fit::RelaxOptions;
use spherical_laguerre::{fit_radii, relax, FitOptions};

fn uniform(seed: u64, n: usize) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let z: f64 = rng.gen_range(-1.0..=1.0);
            let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let s = (1.0 - z * z).sqrt();
            [s * phi.cos(), s * phi.sin(), z]
        })
        .collect()
}

fn sizes(variable: &str, default: &[usize]) -> Vec<usize> {
    match std::env::var(variable) {
        Ok(list) => list
            .split(',')
            .filter_map(|s| s.trim().parse::<f64>().ok())
            .map(|x| x as usize)
            .collect(),
        Err(_) => default.to_vec(),
    }
}

fn fit(c: &mut Criterion) {
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    for n in sizes("FIT_SIZES", &[10_000, 100_000]) {
        let centres = uniform(1, n);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let targets: Vec<f64> = (0..n)
            .map(|_| 100f64.powf(rng.gen_range(0.0..1.0)))
            .collect();
        let options = FitOptions::default();
        let report =
            |result: Result<spherical_laguerre::Fit, spherical_laguerre::FitError>| match result {
                Ok(fit) => (fit.iterations, fit.max_relative_error, true),
                Err(spherical_laguerre::FitError::NotConverged { best }) => {
                    (best.iterations, best.max_relative_error, false)
                }
                Err(e) => panic!("{e}"),
            };
        let (steps, error, converged) = report(fit_radii(&centres, &targets, &options));
        eprintln!("fit n={n}: {steps} Newton steps, largest relative error {error:e}, converged {converged}");
        group.bench_with_input(BenchmarkId::new("spread100", n), &n, |b, _| {
            b.iter(|| report(fit_radii(&centres, &targets, &options)))
        });
    }
    group.finish();
}

fn relaxation(c: &mut Criterion) {
    let mut group = c.benchmark_group("relax");
    group.sample_size(10);
    let steps = sizes("RELAX_STEPS", &[50])[0];
    for n in sizes("RELAX_SIZES", &[10_000]) {
        let centres = uniform(3, n);
        let options = RelaxOptions {
            iterations: steps,
            ..RelaxOptions::default()
        };
        let relaxed = relax(&centres, None, &options).expect("relax converges");
        eprintln!(
            "relax n={n}: {steps} Lloyd steps, centre-to-centroid {:e} rad, area error {:e}",
            relaxed.max_centroid_distance, relaxed.fit.max_relative_error
        );
        group.bench_with_input(BenchmarkId::new("equal", n), &n, |b, _| {
            b.iter(|| relax(&centres, None, &options).map(|r| r.max_centroid_distance))
        });
    }
    group.finish();
}

criterion_group!(benches, fit, relaxation);
criterion_main!(benches);
