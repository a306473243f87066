//! Point-location throughput (group `locate`): `n` equal caps (radius 0.05 rad, uniform
//! centres) and uniform random query directions, on one thread (`.../1t`) and on all
//! (`.../all`). `owner`: the owners only; `owner+union/two-walks`: the owners, then the
//! membership by a second walk per query (how `slvd locate` answered before the combined
//! call); `owner+union`: both from one walk (`locate_in_union_many`). Target: >= 5e6
//! queries/s per core at n = 1e6.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};

fn directions(seed: u64, count: usize) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let v: [f64; 3] = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if n2 > 1e-4 && n2 <= 1.0 {
            let n = n2.sqrt();
            out.push(v.map(|x| x / n));
        }
    }
    out
}

fn locate(c: &mut Criterion) {
    let mut group = c.benchmark_group("locate");
    group.sample_size(10);
    let sizes: Vec<usize> = match std::env::var("LOCATE_SIZES") {
        Ok(list) => list
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect(),
        Err(_) => vec![10_000, 1_000_000],
    };
    for n in sizes {
        let caps: Vec<Cap> = directions(1, n)
            .into_iter()
            .map(|u| Cap::from_vector(u, 0.05, RadiusUnit::Radians).expect("valid cap"))
            .collect();
        let locator = diagram(&caps, Method::Hull)
            .expect("non-empty input")
            .locator();
        let queries = directions(2, 200_000);
        group.throughput(Throughput::Elements(queries.len() as u64));
        let threads = rayon::current_num_threads();
        for (name, pool) in [("1t", 1), ("all", threads)] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(pool)
                .build()
                .expect("a thread pool");
            let id = |what: &str| BenchmarkId::new(format!("equal/{what}/{name}"), n);
            group.bench_with_input(id("owner"), &queries, |b, q| {
                b.iter(|| pool.install(|| locator.locate_many(q)))
            });
            group.bench_with_input(id("owner+union/two-walks"), &queries, |b, q| {
                b.iter(|| {
                    pool.install(|| {
                        let cells = locator.locate_many(q);
                        let inside: Vec<bool> =
                            q.par_iter().map(|&u| locator.in_union(u)).collect();
                        (cells, inside)
                    })
                })
            });
            group.bench_with_input(id("owner+union"), &queries, |b, q| {
                b.iter(|| pool.install(|| locator.locate_in_union_many(q)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, locate);
criterion_main!(benches);
