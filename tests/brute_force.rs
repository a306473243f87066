//! Brute force: for random inputs (many seeds, n from 1 to a few thousand, every radius law and
//! every benchmark case), the cell containing a direction is `argmax_i u . P_i*`, at random
//! directions and at directions 1e-7 rad inside each cell around vertices and edges.

mod common;

use common::*;
use spherical_laguerre::Method;

fn check(name: &str, caps: &[spherical_laguerre::Cap], seed: u64, directions: usize) {
    // Near-vertex and near-edge samples for about 200 vertices and 200 edges.
    let stride = (2 * caps.len() / 200).max(1);
    for method in [Method::Clip, Method::Hull] {
        let diagram = build(name, caps, method);
        let checked = check_brute_force(name, &diagram, seed, directions, stride);
        assert!(
            checked > directions / 2,
            "{name}: only {checked} directions checked"
        );
    }
}

#[test]
fn tiny_inputs_one_to_six_caps() {
    for n in 1..=6 {
        for seed in 0..20 {
            for radii in ALL_RADII {
                let caps = random_caps(seed, n, radii);
                check(&format!("n {n} seed {seed} {radii:?}"), &caps, seed, 200);
            }
        }
    }
}

#[test]
fn small_inputs_every_radius_law() {
    for n in [10, 30, 100] {
        for seed in 0..10 {
            for radii in ALL_RADII {
                let caps = random_caps(100 + seed, n, radii);
                check(&format!("n {n} seed {seed} {radii:?}"), &caps, seed, 500);
            }
        }
    }
}

#[test]
fn benchmark_cases_thousand_caps() {
    for case in ALL_PEERS {
        for seed in 0..3 {
            let caps = peer_caps(case, seed, 1000);
            check(&format!("{case:?} 1000 seed {seed}"), &caps, seed, 2000);
        }
    }
}

#[test]
fn benchmark_cases_four_thousand_caps() {
    for case in ALL_PEERS {
        let caps = peer_caps(case, 9, 4000);
        check(&format!("{case:?} 4000"), &caps, 9, 2000);
    }
}

#[test]
fn every_degenerate_family() {
    for (name, caps) in families() {
        check(name, &caps, 3, 1000);
    }
}
