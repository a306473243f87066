//! The certificate against the construction it checks, in one run (group `certify/CASE`):
//! `construct/N` times `spherical_laguerre::diagram(&caps, Method::Hull)` and `certify/N`
//! times `Diagram::certify(&caps)` on that diagram. The target is a certificate that costs at
//! most the construction; both use all cores of rayon's pool.
//!
//! Cases, with seeded uniform centres: `equal` (every radius 0.05 rad, no hidden cap) and
//! `mixed` (radii uniform in [0, 2 s) with `s = sqrt(4 pi / N)` about the spacing of the
//! centres, so that some caps are hidden).
//!
//! Environment: `CERTIFY_SIZES` (default `100000,1000000`), comma-separated cap counts.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
use std::time::Duration;

/// `count` caps with seeded uniform centres and radii drawn by `radius`.
fn caps(seed: u64, count: usize, mut radius: impl FnMut(&mut ChaCha8Rng) -> f64) -> Vec<Cap> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let v: [f64; 3] = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if n2 > 1e-4 && n2 <= 1.0 {
            let r = radius(&mut rng);
            out.push(Cap::from_vector(v, r, RadiusUnit::Radians).expect("valid cap"));
        }
    }
    out
}

fn certify(c: &mut Criterion) {
    let sizes: Vec<usize> = match std::env::var("CERTIFY_SIZES") {
        Ok(list) => list
            .split(',')
            .filter_map(|s| s.trim().parse::<f64>().ok())
            .map(|x| x as usize)
            .collect(),
        Err(_) => vec![100_000, 1_000_000],
    };
    for n in sizes {
        let spacing = (4.0 * std::f64::consts::PI / n as f64).sqrt();
        let cases: [(&str, Vec<Cap>); 2] = [
            ("equal", caps(1, n, |_| 0.05)),
            ("mixed", caps(2, n, |rng| rng.gen_range(0.0..2.0 * spacing))),
        ];
        for (case, caps) in cases {
            let mut group = c.benchmark_group(format!("certify/{case}"));
            group.sampling_mode(SamplingMode::Flat);
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(1));
            group.measurement_time(Duration::from_secs(if n >= 1_000_000 { 5 } else { 2 }));
            let built = diagram(&caps, Method::Hull).expect("non-empty input");
            let certificate = built.certify(&caps);
            assert!(certificate.is_certified(), "{:?}", certificate.violations());
            eprintln!(
                "certify/{case}/{n}: {} cells, {} hidden caps certified",
                certificate.counts.cells, certificate.counts.hidden
            );
            group.bench_with_input(BenchmarkId::new("construct", n), &caps, |b, caps| {
                b.iter(|| diagram(caps, Method::Hull).expect("non-empty input"))
            });
            group.bench_with_input(BenchmarkId::new("certify", n), &caps, |b, caps| {
                b.iter(|| built.certify(caps).is_certified())
            });
            group.finish();
        }
    }
}

criterion_group!(benches, certify);
criterion_main!(benches);
