//! Input reading (group `read`): the same caps as a `.npy` array and as CSV, read through the
//! library's readers from files in the temporary folder (warm in the page cache after the
//! first iteration), so the two formats compare in one run. Also `write/npz`, the diagram
//! written as an `.npz` archive into memory.
//!
//! Environment: `SLVD_IO_SIZES` (default `1e6,1e7`), the sizes of the `.npy` runs; CSV runs
//! at the sizes up to 1e6 only (at 1e7 one read takes seconds).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use spherical_laguerre::internal::{
    read_caps, read_caps_npy, write_diagram_json, write_diagram_npz, write_npy_header,
};
use spherical_laguerre::{diagram, Method, RadiusUnit};
use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::PathBuf;

/// `n` caps `x, y, z, radius` (radians) on a golden-angle spiral, radius 0.01.
fn rows(n: usize) -> impl Iterator<Item = [f64; 4]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n).map(move |k| {
        let z = 1.0 - (2 * k + 1) as f64 / n as f64;
        let s = ((1.0 - z) * (1.0 + z)).sqrt();
        let phi = golden * k as f64;
        [s * phi.cos(), s * phi.sin(), z, 0.01]
    })
}

fn write_inputs(n: usize) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir();
    let npy = dir.join(format!("slvd-bench-{n}.npy"));
    let csv = dir.join(format!("slvd-bench-{n}.csv"));
    let mut out = BufWriter::new(File::create(&npy).unwrap());
    write_npy_header(&mut out, "<f8", &[n, 4]).unwrap();
    for r in rows(n) {
        for v in r {
            out.write_all(&v.to_le_bytes()).unwrap();
        }
    }
    out.flush().unwrap();
    if n <= 1_000_000 {
        let mut out = BufWriter::new(File::create(&csv).unwrap());
        writeln!(out, "x,y,z,radius").unwrap();
        for [x, y, z, r] in rows(n) {
            writeln!(out, "{x},{y},{z},{r}").unwrap();
        }
        out.flush().unwrap();
    }
    (npy, csv)
}

fn sizes() -> Vec<usize> {
    std::env::var("SLVD_IO_SIZES")
        .unwrap_or_else(|_| "1e6,1e7".into())
        .split(',')
        .filter_map(|s| s.trim().parse::<f64>().ok())
        .map(|x| x as usize)
        .collect()
}

fn read(c: &mut Criterion) {
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    let rad = RadiusUnit::Radians;
    for n in sizes() {
        let (npy, csv) = write_inputs(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(BenchmarkId::new("npy", n), |b| {
            b.iter(|| {
                let file = BufReader::new(File::open(&npy).unwrap());
                read_caps_npy(file, rad).unwrap()
            })
        });
        if n <= 1_000_000 {
            group.bench_function(BenchmarkId::new("csv", n), |b| {
                b.iter(|| {
                    let file = BufReader::new(File::open(&csv).unwrap());
                    read_caps(file, rad).unwrap()
                })
            });
            std::fs::remove_file(&csv).ok();
        }
        std::fs::remove_file(&npy).ok();
    }
    group.finish();
}

fn write(c: &mut Criterion) {
    let mut group = c.benchmark_group("write");
    group.sample_size(10);
    let n = 100_000;
    let caps: Vec<_> = rows(n)
        .map(|[x, y, z, r]| {
            spherical_laguerre::Cap::from_vector([x, y, z], r, RadiusUnit::Radians).unwrap()
        })
        .collect();
    let d = diagram(&caps, Method::Hull).unwrap();
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(BenchmarkId::new("npz", n), |b| {
        b.iter(|| {
            let mut out = Vec::new();
            write_diagram_npz(&d, &mut out).unwrap();
            out
        })
    });
    group.bench_function(BenchmarkId::new("json", n), |b| {
        b.iter(|| {
            let mut out = Vec::new();
            write_diagram_json(&d, 1.0, &mut out).unwrap();
            out
        })
    });
    group.finish();
}

criterion_group!(benches, read, write);
criterion_main!(benches);
