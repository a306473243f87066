//! The queries against the construction they start from, in one run (groups `queries/CASE`):
//! `construct` is `spherical_laguerre::diagram` (caps to complete diagram, the default method
//! `clip`), `union` is `union_boundary` (loops and area) and `components` is `components`
//! (its own locator included) on that diagram. Each runs on one thread (`.../1t`) and on all
//! (`.../all`), so the ratios `union / construct` and `components / construct` are read from
//! the same run. Target: both ratios at most 1.5 at 1e6 `scaled` caps.
//!
//! Inputs are CSVs with the columns `x,y,z,radius` (radius in radians), as for
//! `benches/construct.rs`: `SLVD_BENCH_INPUTS/CASE-SIZE.csv` (default folder
//! `target/bench-inputs`, written by `benches/prepare-inputs.sh`); a missing file is reported
//! and skipped. `SLVD_BENCH_CASES` (default `scaled,equal`) and `SLVD_QUERY_SIZES` (default
//! `1e6`) select the inputs.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use spherical_laguerre::{components, diagram, union_boundary, Cap, Method, RadiusUnit};
use std::path::PathBuf;
use std::time::Duration;

fn list(variable: &str, default: &str) -> Vec<String> {
    std::env::var(variable)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

fn input_folder() -> PathBuf {
    match std::env::var_os("SLVD_BENCH_INPUTS") {
        Some(folder) => PathBuf::from(folder),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-inputs"),
    }
}

/// The caps of one benchmark CSV (header `x,y,z,radius`, radius in radians).
fn read_caps(path: &PathBuf) -> Result<Vec<Cap>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let mut caps = Vec::new();
    for (row, line) in text.lines().skip(1).enumerate() {
        let fields: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("data row {row}: {e}"))?;
        let [x, y, z, radius] = fields[..] else {
            return Err(format!("data row {row}: {} fields, not 4", fields.len()));
        };
        caps.push(
            Cap::from_vector([x, y, z], radius, RadiusUnit::Radians)
                .map_err(|e| format!("data row {row}: {e}"))?,
        );
    }
    Ok(caps)
}

fn queries(c: &mut Criterion) {
    let folder = input_folder();
    let threads = rayon::current_num_threads();
    for case in list("SLVD_BENCH_CASES", "scaled,equal") {
        for size in list("SLVD_QUERY_SIZES", "1e6") {
            let path = folder.join(format!("{case}-{size}.csv"));
            let caps = match read_caps(&path) {
                Ok(caps) => caps,
                Err(why) => {
                    eprintln!("skipping {case}/{size}: {}: {why}", path.display());
                    continue;
                }
            };
            let d = diagram(&caps, Method::Clip).expect("non-empty input");
            let mut group = c.benchmark_group(format!("queries/{case}"));
            group.sampling_mode(SamplingMode::Flat);
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(1));
            group.measurement_time(Duration::from_secs(5));
            for (name, count) in [("1t", 1), ("all", threads)] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(count)
                    .build()
                    .expect("a thread pool");
                group.bench_function(format!("construct/{name}/{size}"), |b| {
                    b.iter(|| pool.install(|| diagram(&caps, Method::Clip)))
                });
                group.bench_function(format!("union/{name}/{size}"), |b| {
                    b.iter(|| pool.install(|| union_boundary(&d)))
                });
                group.bench_function(format!("components/{name}/{size}"), |b| {
                    b.iter(|| pool.install(|| components(&d)))
                });
            }
            group.finish();
        }
    }
}

criterion_group!(benches, queries);
criterion_main!(benches);
