//! Construction on degenerate families against generic inputs of the same size, both methods.
//!
//! Benchmark ids are `degenerate/{hull,clip}/FAMILY`. The families (built here, seeded, no
//! input files):
//! - `tiny-1e5`: 1e5 caps of radius 1 degree with centres inside a square of 1e-7 degrees at
//!   longitude 37, latitude 23 (dual points closer together than the rows' rounding);
//! - `cone-1e5`: 1e5 caps of radius 0.01 degrees evenly on latitude 30 and one at the pole
//!   (all but one dual point in one plane);
//! - `equator-1e5`: 5e4 caps of radius 0.05 degrees evenly on the equator, a cap of radius
//!   0.01 degrees at each of their centres (empty cells) and one at the pole;
//! - `grid-1e6`: the centres of a quarter-degree latitude-longitude grid (1,036,800 caps) with
//!   radius 0.2 degrees (vertices where four cells meet, but for rounding);
//! - `generic-1e5`, `generic-1e6`: uniform centres, radius 0.05 rad, of the sizes above.
//!
//! Before timing a family, one untimed run prints its exact-stage counts. Environment:
//! `SLVD_BENCH_FAMILIES` (comma-separated, default all) and `SLVD_BENCH_METHODS` (default
//! `hull,clip`). `equator-1e5` with `clip` takes several seconds a run.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::internal::{self, build, exact_fallbacks};
use spherical_laguerre::{Cap, Method, RadiusUnit};
use std::time::Duration;

const DEG: RadiusUnit = RadiusUnit::Degrees;

fn cap(lon: f64, lat: f64, radius: f64) -> Cap {
    Cap::from_lon_lat(lon, lat, radius, DEG).expect("a valid cap")
}

fn tiny(n: usize) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    (0..n)
        .map(|_| {
            let (dx, dy): (f64, f64) = (rng.gen_range(0.0..1e-7), rng.gen_range(0.0..1e-7));
            cap(37.0 + dx, 23.0 + dy, 1.0)
        })
        .collect()
}

fn cone(n: usize) -> Vec<Cap> {
    let ring = (0..n).map(|k| cap(360.0 * k as f64 / n as f64 - 180.0, 30.0, 0.01));
    ring.chain([cap(0.0, 90.0, 0.01)]).collect()
}

fn equator(n: usize) -> Vec<Cap> {
    let lon = |k: usize| 360.0 * k as f64 / n as f64 - 180.0;
    let outer = (0..n).map(|k| cap(lon(k), 0.0, 0.05));
    let inner = (0..n).map(|k| cap(lon(k), 0.0, 0.01));
    outer.chain(inner).chain([cap(0.0, 90.0, 0.05)]).collect()
}

fn grid() -> Vec<Cap> {
    (0..1440)
        .flat_map(|i| (0..720).map(move |j| (i, j)))
        .map(|(i, j)| cap(-179.875 + 0.25 * i as f64, -89.875 + 0.25 * j as f64, 0.2))
        .collect()
}

fn generic(n: usize) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    (0..n)
        .map(|_| {
            let lon: f64 = rng.gen_range(-180.0..180.0);
            let z: f64 = rng.gen_range(-1.0..1.0);
            cap(lon, z.asin().to_degrees(), 0.05f64.to_degrees())
        })
        .collect()
}

type Family = (&'static str, fn() -> Vec<Cap>);

const FAMILIES: [Family; 6] = [
    ("tiny-1e5", || tiny(100_000)),
    ("cone-1e5", || cone(100_000)),
    ("equator-1e5", || equator(50_000)),
    ("generic-1e5", || generic(100_001)),
    ("grid-1e6", grid),
    ("generic-1e6", || generic(1_036_800)),
];

/// A comma-separated selection from the environment, or every name when the variable is unset.
fn selected(variable: &str, name: &str) -> bool {
    std::env::var(variable).map_or(true, |list| list.split(',').any(|s| s.trim() == name))
}

fn degenerate(c: &mut Criterion) {
    for (name, caps) in FAMILIES {
        if !selected("SLVD_BENCH_FAMILIES", name) {
            continue;
        }
        let planes = internal::prepare(&caps()).expect("caps");
        for method in [Method::Hull, Method::Clip] {
            if !selected("SLVD_BENCH_METHODS", method.name()) {
                continue;
            }
            let before = exact_fallbacks();
            let diagram = build(planes.clone(), method);
            let after = exact_fallbacks();
            let counts: [u64; 4] = std::array::from_fn(|k| after[k] - before[k]);
            eprintln!(
                "degenerate/{}/{name}: {} non-empty cells of {}; exact-stage runs (orient4, \
                 reference, proximity, other) {counts:?}",
                method.name(),
                diagram.nonempty_count(),
                diagram.len()
            );
            drop(diagram);
            let mut group = c.benchmark_group(format!("degenerate/{}", method.name()));
            group.sampling_mode(SamplingMode::Flat);
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(1));
            group.measurement_time(Duration::from_secs(5));
            group.bench_function(name, |b| {
                b.iter_batched(
                    || planes.clone(),
                    |input| build(input, method),
                    BatchSize::LargeInput,
                )
            });
            group.finish();
        }
    }
}

criterion_group!(benches, degenerate);
criterion_main!(benches);
