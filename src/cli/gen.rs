//! `slvd gen CASE N [--seed S] -o FILE`: seeded benchmark inputs, written as a `.npy` array
//! (`N x 4` float64 rows `x, y, z, radius`) or as CSV with the header `x,y,z,radius`; radii
//! are in radians (read them back with `--radius-unit rad`).
//!
//! The cases are the benchmark families of the project:
//! - `equal`: centres uniform on the sphere, radius 0.05 (an ordinary spherical Voronoi
//!   diagram: every cell is non-empty);
//! - `scaled`: uniform centres, radius uniform in `[0, sqrt(4 pi / N))`, the mean spacing
//!   (most cells non-empty);
//! - `big`: uniform centres, radius uniform in `[0, 1.2)` (most cells empty);
//! - `clustered`: centres uniform in the cap of 30 degrees around the north pole, radius
//!   uniform in `[0, 0.1)` (the polytope `I(G)` is unbounded).
//!
//! The generator is splitmix64, seeded from the seed and `N`, so a file is the same on every
//! machine and in every version of this program (no library's stream is relied on).

use super::{write_output, Failure};
use clap::ValueEnum;
use spherical_laguerre::io::write_npy_header;
use std::f64::consts::{PI, TAU};
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// A benchmark family.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum Case {
    Equal,
    Scaled,
    Big,
    Clustered,
}

/// The default seed (the date the benchmark families were fixed).
pub(crate) const DEFAULT_SEED: u64 = 20_261_213;

/// The splitmix64 generator: tiny, fast, and well mixed for sampling.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, with 53 random bits.
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)` (up to rounding).
    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// One row `(x, y, z, radius)` of a set of `n` caps of `case`, drawn from `rng`.
fn draw(case: Case, n: usize, rng: &mut SplitMix) -> [f64; 4] {
    // A direction uniform on the sphere (or on the polar cap for `clustered`): the height is
    // uniform (Archimedes), the longitude uniform.
    let low = match case {
        Case::Clustered => (30.0f64).to_radians().cos(),
        _ => -1.0,
    };
    let z = rng.between(low, 1.0);
    let phi = rng.between(0.0, TAU);
    let s = ((1.0 - z) * (1.0 + z)).sqrt();
    let radius = match case {
        Case::Equal => 0.05,
        Case::Scaled => rng.between(0.0, (4.0 * PI / n as f64).sqrt()),
        Case::Big => rng.between(0.0, 1.2),
        Case::Clustered => rng.between(0.0, 0.1),
    };
    [s * phi.cos(), s * phi.sin(), z, radius]
}

/// The number of caps from text such as `1000`, `1e6` or `2.5e7`.
fn parse_count(text: &str) -> Result<usize, Failure> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| Failure::Usage(format!("N `{text}` is not a number")))?;
    if !(value >= 1.0 && value.fract() == 0.0 && value < u32::MAX as f64) {
        return Err(Failure::Usage(format!(
            "N `{text}` must be a whole number from 1 to {}",
            u32::MAX - 1
        )));
    }
    Ok(value as usize)
}

/// Write `n` caps of `case` to `output` (`.npy` or `.csv`, by extension).
pub(crate) fn run(case: Case, n: &str, seed: u64, output: &PathBuf) -> Result<ExitCode, Failure> {
    let n = parse_count(n)?;
    let extension = output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let npy = match extension.as_deref() {
        Some("npy") => true,
        Some("csv") => false,
        _ => {
            return Err(Failure::Usage(format!(
                "{}: the output must end in .npy or .csv",
                output.display()
            )))
        }
    };
    // The stream depends on the seed and on N, so the caps of different sizes are
    // independent samples.
    let mut rng = SplitMix(seed ^ (n as u64).wrapping_mul(0x2545_f491_4f6c_dd1d));
    write_output(Some(output), |out| {
        let mut out = BufWriter::with_capacity(1 << 20, out);
        if npy {
            write_npy_header(&mut out, "<f8", &[n, 4])?;
            for _ in 0..n {
                for value in draw(case, n, &mut rng) {
                    out.write_all(&value.to_le_bytes())?;
                }
            }
        } else {
            out.write_all(b"x,y,z,radius\n")?;
            for _ in 0..n {
                let [x, y, z, r] = draw(case, n, &mut rng);
                writeln!(out, "{x},{y},{z},{r}")?;
            }
        }
        out.flush()
    })?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_parse_like_the_benchmark_scripts() {
        assert_eq!(parse_count("1e6").ok(), Some(1_000_000));
        assert_eq!(parse_count("250").ok(), Some(250));
        assert!(parse_count("0").is_err());
        assert!(parse_count("1.5").is_err());
        assert!(parse_count("ten").is_err());
    }

    #[test]
    fn draws_follow_their_case() {
        let n = 20_000;
        for case in [Case::Equal, Case::Scaled, Case::Big, Case::Clustered] {
            let mut rng = SplitMix(DEFAULT_SEED);
            let rows: Vec<[f64; 4]> = (0..n).map(|_| draw(case, n, &mut rng)).collect();
            let mut mean = [0.0; 3];
            for r in &rows {
                let length = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                assert!((length - 1.0).abs() < 1e-15);
                for k in 0..3 {
                    mean[k] += r[k] / n as f64;
                }
            }
            let max_radius = rows.iter().map(|r| r[3]).fold(0.0, f64::max);
            match case {
                Case::Equal => assert!(rows.iter().all(|r| r[3] == 0.05)),
                Case::Scaled => {
                    let top = (4.0 * PI / n as f64).sqrt();
                    assert!(max_radius < top && max_radius > 0.99 * top);
                }
                Case::Big => assert!(max_radius < 1.2 && max_radius > 1.19),
                Case::Clustered => {
                    assert!(rows.iter().all(|r| r[2] >= 30f64.to_radians().cos()));
                    assert!(max_radius < 0.1 && max_radius > 0.099);
                }
            }
            // Uniform on the sphere: the mean centre is near the origin (standard error
            // about 0.004 per coordinate); the polar cap's mean height is (1 + cos 30) / 2.
            let z_mean = match case {
                Case::Clustered => (1.0 + 30f64.to_radians().cos()) / 2.0,
                _ => 0.0,
            };
            assert!(
                mean[0].abs() < 0.02 && mean[1].abs() < 0.02,
                "{case:?}: {mean:?}"
            );
            assert!((mean[2] - z_mean).abs() < 0.02, "{case:?}: {mean:?}");
        }
    }
}
