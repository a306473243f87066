//! Algorithm 1 (clip) against Algorithm 2 (hull) through `compare`, on thousands of random
//! inputs and on every degenerate family. Each diagram is validated first.

mod common;

use common::*;
use spherical_laguerre::diagram::compare;
use spherical_laguerre::{Cap, Method};

fn agree(name: &str, caps: &[Cap]) {
    let clip = build(name, caps, Method::Clip);
    let hull = build(name, caps, Method::Hull);
    let differences = compare(&clip, &hull);
    if !differences.is_empty() {
        let lines: Vec<String> = differences.iter().map(|d| d.to_string()).collect();
        panic!(
            "{name} ({} caps): clip (a) and hull (b) differ:\n  {}",
            caps.len(),
            lines.join("\n  ")
        );
    }
}

#[test]
fn thousands_of_small_random_inputs() {
    for seed in 0..500 {
        for radii in ALL_RADII {
            let n = 1 + (seed as usize * 7) % 40;
            agree(
                &format!("n {n} seed {seed} {radii:?}"),
                &random_caps(seed, n, radii),
            );
        }
    }
}

#[test]
fn hundreds_of_medium_random_inputs() {
    for seed in 0..50 {
        for radii in ALL_RADII {
            let n = 100 + (seed as usize * 37) % 400;
            agree(
                &format!("n {n} seed {seed} {radii:?}"),
                &random_caps(1000 + seed, n, radii),
            );
        }
    }
}

#[test]
fn benchmark_cases_up_to_twenty_thousand() {
    for case in ALL_PEERS {
        for n in [100, 2000, 20000] {
            agree(&format!("{case:?} {n}"), &peer_caps(case, 5, n));
        }
    }
}

#[test]
fn every_degenerate_family() {
    for (name, caps) in families() {
        agree(name, &caps);
    }
}

#[test]
fn many_tiny_regions() {
    for seed in 0..20 {
        for size in [1e-3, 1e-6, 1e-9, 1e-12] {
            agree(
                &format!("tiny region {size:e} seed {seed}"),
                &tiny_region(seed, 40, size),
            );
        }
    }
}

#[test]
fn many_antipodal_and_duplicate_sets() {
    for seed in 0..30 {
        agree(
            &format!("antipodal seed {seed}"),
            &antipodal_pairs(seed, 1 + seed as usize % 10),
        );
        agree(
            &format!("duplicates seed {seed}"),
            &with_duplicates(seed, 5 + seed as usize),
        );
    }
}
