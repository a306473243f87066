//! Point location of many queries: which cap owns each direction, and whether it is covered.
//!
//! 20 000 caps with centres on a Fibonacci lattice and radii between 0.3° and 1.5°, then a
//! million query directions: the locator answers them in one batch ([`Locator::locate_many`]),
//! and a sample is checked against a brute-force scan of all caps' Laguerre proximities.
//!
//! Run with `cargo run --release --example locate`.
//!
//! [`Locator::locate_many`]: spherical_laguerre::Locator::locate_many

use nalgebra::Vector3;
use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
use std::time::Instant;

/// `count` directions spread evenly over the sphere (a Fibonacci lattice).
fn fibonacci(count: usize) -> Vec<Vector3<f64>> {
    let golden_angle = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden_angle * k as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// A small deterministic generator of directions (xorshift), for the queries.
fn queries(count: usize) -> Vec<[f64; 3]> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let v = Vector3::new(next(), next(), next());
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            out.push((v / n).into());
        }
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n = 20_000;
    let caps = fibonacci(n)
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            let radius = 0.3 + 1.2 * ((k * 7919) % 1000) as f64 / 1000.0;
            Cap::from_vector(c, radius, RadiusUnit::Degrees)
        })
        .collect::<Result<Vec<_>, _>>()?;

    let start = Instant::now();
    let d = diagram(&caps, Method::Hull)?;
    let locator = d.locator();
    println!(
        "{n} caps: diagram and locator in {:.3} s",
        start.elapsed().as_secs_f64()
    );

    let points = queries(1_000_000);
    let start = Instant::now();
    let owners = locator.locate_many(&points);
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{} queries located in {seconds:.3} s ({:.1} M/s)",
        points.len(),
        points.len() as f64 / seconds / 1e6
    );
    let covered = points.iter().filter(|&&u| locator.in_union(u)).count();
    println!(
        "{:.2}% of the queries lie in some cap",
        100.0 * covered as f64 / points.len() as f64
    );

    // Brute force on a sample: the owner has the largest proximity (u . c_i) / cos r_i
    // (compared in f64 here, so near-ties are skipped).
    let mut checked = 0;
    for (u, &owner) in points.iter().zip(&owners).step_by(997) {
        let u = Vector3::from(*u);
        let proximity = |c: &Cap| u.dot(&c.centre_vector()) / c.cos_radius();
        let best = caps.iter().map(proximity).fold(f64::NEG_INFINITY, f64::max);
        let mine = proximity(&caps[owner as usize]);
        assert!(
            best - mine <= 1e-12,
            "query {u:?}: owner {owner} is not the nearest"
        );
        checked += 1;
    }
    println!("{checked} sampled answers agree with a brute-force scan");
    Ok(())
}
