//! Construction benches: both algorithms on the benchmark cases of `slvd gen`.
//!
//! Benchmark ids are `construct/{hull,clip}/CASE/SIZE` for the cases `equal`, `scaled`, `big`,
//! `clustered` and the sizes `1e3, 1e4, 1e5, 1e6`, and `prepare/CASE/SIZE` for turning the caps
//! into planes (the part of the pipeline both methods share). The timed routine is the
//! construction from prepared caps (`internal::build`, which is `spherical_laguerre::diagram`
//! without its preparation) on a clone made outside the timed section; the diagram is dropped
//! outside it too. The `internal` hooks are not part of the library's API.
//!
//! Inputs are CSVs with the columns `x,y,z,radius` (radius in radians):
//! `benches/prepare-inputs.sh` writes them into `target/bench-inputs/CASE-SIZE.csv` with `slvd
//! gen CASE SIZE`, and its `qhull` subcommand times Qhull on the same files
//! (`benches/qhull.py`); a missing file is reported and its size skipped.
//!
//! Large blocks come from the heap as in `slvd` (`internal::reuse_freed_memory`): after the
//! first iteration the construction reuses memory that is already mapped, so the medians
//! exclude the first-touch page faults that a single `slvd` run pays.
//!
//! Before timing an input, one untimed run prints the peak heap growth of the construction
//! (through a counting allocator, active only during that run) and the exact-stage counts of
//! the predicates.
//!
//! Environment:
//! - `SLVD_BENCH_MAX` (default `1e6`): the largest size to run, e.g. `SLVD_BENCH_MAX=1e5`;
//! - `SLVD_BENCH_CASES` (default all): comma-separated cases, e.g. `equal,clustered`;
//! - `SLVD_BENCH_METHODS` (default `hull,clip`): comma-separated methods;
//! - `SLVD_BENCH_INPUTS` (default `target/bench-inputs` in the package): the CSV folder.
//!
//! Criterion's own filter selects further: `cargo bench --bench construct -- construct/hull/equal`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode, Throughput};
use spherical_laguerre::internal::{
    self, build, exact_fallbacks, one_heap_for_all_threads, reuse_freed_memory,
};
use spherical_laguerre::{Cap, Method, RadiusUnit};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicIsize, Ordering};
use std::time::Duration;

const CASES: [&str; 4] = ["equal", "scaled", "big", "clustered"];
const SIZES: [(&str, usize); 4] = [
    ("1e3", 1_000),
    ("1e4", 10_000),
    ("1e5", 100_000),
    ("1e6", 1_000_000),
];
const METHODS: [Method; 2] = [Method::Hull, Method::Clip];

/// The system allocator, counting live heap bytes while `TRACKING` is set. Outside the untimed
/// probe run the only cost is one relaxed load per call.
struct CountingAllocator;

static TRACKING: AtomicBool = AtomicBool::new(false);
/// Live bytes allocated since tracking started, minus those freed (negative when memory from
/// before is freed).
static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);

fn grow(bytes: usize) {
    if TRACKING.load(Ordering::Relaxed) {
        let live = LIVE.fetch_add(bytes as isize, Ordering::Relaxed) + bytes as isize;
        PEAK.fetch_max(live, Ordering::Relaxed);
    }
}

fn shrink(bytes: usize) {
    if TRACKING.load(Ordering::Relaxed) {
        LIVE.fetch_sub(bytes as isize, Ordering::Relaxed);
    }
}

// SAFETY: every call forwards to `System` with the caller's arguments unchanged; the counters
// have no effect on the memory handed out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = System.alloc(layout);
        if !pointer.is_null() {
            grow(layout.size());
        }
        pointer
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let pointer = System.alloc_zeroed(layout);
        if !pointer.is_null() {
            grow(layout.size());
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        System.dealloc(pointer, layout);
        shrink(layout.size());
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let moved = System.realloc(pointer, layout, new_size);
        if !moved.is_null() {
            grow(new_size);
            shrink(layout.size());
        }
        moved
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// The peak growth of the heap, in bytes, while `work` runs (its result included).
fn peak_heap<T>(work: impl FnOnce() -> T) -> (T, isize) {
    LIVE.store(0, Ordering::Relaxed);
    PEAK.store(0, Ordering::Relaxed);
    TRACKING.store(true, Ordering::Relaxed);
    let result = work();
    TRACKING.store(false, Ordering::Relaxed);
    (result, PEAK.load(Ordering::Relaxed))
}

/// A comma-separated selection from the environment, or `all` when the variable is unset.
fn selected<'a>(variable: &str, all: &[&'a str]) -> Vec<&'a str> {
    match std::env::var(variable) {
        Ok(list) => {
            let wanted: Vec<&str> = list
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect();
            for name in &wanted {
                if !all.contains(name) {
                    eprintln!("{variable}: unknown entry {name:?} (known: {all:?})");
                }
            }
            all.iter().copied().filter(|n| wanted.contains(n)).collect()
        }
        Err(_) => all.to_vec(),
    }
}

fn largest_size() -> usize {
    let Ok(text) = std::env::var("SLVD_BENCH_MAX") else {
        return usize::MAX;
    };
    match text.trim().parse::<f64>() {
        Ok(value) if value >= 1.0 => value as usize,
        _ => {
            eprintln!("SLVD_BENCH_MAX={text:?} is not a size such as 1e5; running every size");
            usize::MAX
        }
    }
}

fn input_folder() -> PathBuf {
    match std::env::var_os("SLVD_BENCH_INPUTS") {
        Some(folder) => PathBuf::from(folder),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-inputs"),
    }
}

/// The caps of one benchmark CSV, or why they could not be read.
fn read_caps(path: &PathBuf) -> Result<Vec<Cap>, String> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| e.to_string())?;
    let mut caps = Vec::new();
    for (line, record) in reader.deserialize::<(f64, f64, f64, f64)>().enumerate() {
        let (x, y, z, radius) = record.map_err(|e| format!("data row {line}: {e}"))?;
        let cap = Cap::from_vector([x, y, z], radius, RadiusUnit::Radians)
            .map_err(|e| format!("data row {line}: {e}"))?;
        caps.push(cap);
    }
    Ok(caps)
}

/// Sample count and measurement time per size: many samples where a run is short, ten flat
/// samples (one run each) at 1e5 and above.
fn configure(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    n: usize,
) {
    if n >= 100_000 {
        group.sampling_mode(SamplingMode::Flat);
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(if n >= 1_000_000 { 1 } else { 500 }));
        group.measurement_time(Duration::from_secs(if n >= 1_000_000 { 5 } else { 10 }));
    } else {
        group.sampling_mode(SamplingMode::Auto);
        group.sample_size(if n >= 10_000 { 20 } else { 50 });
        group.warm_up_time(Duration::from_secs(1));
        group.measurement_time(Duration::from_secs(5));
    }
}

fn construct(c: &mut Criterion) {
    // The allocator settings `slvd` uses: each stage reuses the memory the previous one freed,
    // whichever thread freed it.
    one_heap_for_all_threads();
    reuse_freed_memory();
    let cases = selected("SLVD_BENCH_CASES", &CASES);
    let method_names: Vec<&str> = METHODS.iter().map(|m| m.name()).collect();
    let chosen = selected("SLVD_BENCH_METHODS", &method_names);
    let methods: Vec<Method> = METHODS
        .into_iter()
        .filter(|m| chosen.contains(&m.name()))
        .collect();
    let largest = largest_size();
    let folder = input_folder();

    for case in cases {
        for (label, n) in SIZES.into_iter().filter(|&(_, n)| n <= largest) {
            let path = folder.join(format!("{case}-{label}.csv"));
            if !path.exists() {
                eprintln!(
                    "skipping {case}/{label}: {} is missing; make it with \
                     `benches/prepare-inputs.sh` (or `slvd gen {case} {label} -o {}`)",
                    path.display(),
                    path.display()
                );
                continue;
            }
            let caps = match read_caps(&path) {
                Ok(caps) => caps,
                Err(why) => {
                    eprintln!(
                        "skipping {case}/{label}: cannot read {}: {why}",
                        path.display()
                    );
                    continue;
                }
            };

            let mut prepare = c.benchmark_group(format!("prepare/{case}"));
            configure(&mut prepare, n);
            prepare.throughput(Throughput::Elements(n as u64));
            prepare.bench_function(label, |b| b.iter(|| internal::prepare(&caps)));
            prepare.finish();

            let Some(planes) = internal::prepare(&caps) else {
                eprintln!("skipping {case}/{label}: no caps");
                continue;
            };
            for &method in &methods {
                let id = format!("construct/{}/{case}/{label}", method.name());
                let before = exact_fallbacks();
                let input = planes.clone();
                let (diagram, peak) = peak_heap(|| build(input, method));
                let after = exact_fallbacks();
                let counts: [u64; 4] = std::array::from_fn(|k| after[k] - before[k]);
                eprintln!(
                    "{id}: {} non-empty cells of {}; peak heap growth {:.1} MB; \
                     exact-stage runs (orient4, reference, proximity, other) {counts:?}",
                    diagram.nonempty_count(),
                    diagram.len(),
                    peak as f64 / 1e6
                );
                drop(diagram);

                let mut group = c.benchmark_group(format!("construct/{}/{case}", method.name()));
                configure(&mut group, n);
                group.throughput(Throughput::Elements(n as u64));
                group.bench_function(label, |b| {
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
}

criterion_group!(benches, construct);
criterion_main!(benches);
