//! The Rust baseline of the Python package's benchmark (`python/bench/bench_scipy.py`): the
//! caps of points with radius 0 (the ordinary Voronoi diagram) and their diagram with areas,
//! timed from the points to the finished diagram, as a library user would call it.
//!
//! ```sh
//! cargo run --release --example construct_points               # 100000 random points
//! cargo run --release --example construct_points -- FILE clip  # N x 3 little-endian f64
//! ```
//!
//! Prints the seconds of one construction (caps and diagram), then the number of caps.

use rand::{Rng, SeedableRng};
use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points = match args.first() {
        Some(path) => read_points(path)?,
        None => random_points(100_000),
    };
    let method = match args.get(1).map(String::as_str) {
        None | Some("clip") => Method::Clip,
        Some("hull") => Method::Hull,
        Some(other) => return Err(format!("method must be clip or hull, not {other}").into()),
    };
    let start = Instant::now();
    let caps = points
        .iter()
        .map(|&p| Cap::from_vector(p, 0.0, RadiusUnit::Radians))
        .collect::<Result<Vec<_>, _>>()?;
    let d = diagram(&caps, method)?;
    let seconds = start.elapsed().as_secs_f64();
    println!("{seconds} {}", d.len());
    Ok(())
}

/// Rows of three little-endian f64 values.
fn read_points(path: &str) -> Result<Vec<[f64; 3]>, Box<dyn std::error::Error>> {
    let bytes = std::fs::read(path)?;
    if bytes.len() % 24 != 0 {
        return Err(format!("{path}: not a whole number of rows of three f64").into());
    }
    Ok(bytes
        .chunks_exact(24)
        .map(|row| {
            let value = |k: usize| f64::from_le_bytes(std::array::from_fn(|b| row[8 * k + b]));
            [value(0), value(1), value(2)]
        })
        .collect())
}

/// `n` directions uniform on the sphere (rejection from the cube), from a fixed seed.
fn random_points(n: usize) -> Vec<[f64; 3]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut points = Vec::with_capacity(n);
    while points.len() < n {
        let p: [f64; 3] = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
        let r2 = p.iter().map(|x| x * x).sum::<f64>();
        if r2 > 1e-6 && r2 <= 1.0 {
            points.push(p);
        }
    }
    points
}
