//! Property tests (proptest, with shrinking) on adversarial families of caps: coarse grids,
//! duplicates and near-duplicates, cocircular and great-circle sets, tiny clusters, radius 0
//! and radii next to 90 degrees, raw f64 bit patterns. Each property is checked against an
//! oracle that does not use the code under test: the other construction method, `validate`
//! and the exact certificate (`Diagram::certify`), brute force over all rows (`oracle`), an all-pairs union-find, Monte Carlo area, and
//! exact symmetries of the input.
//!
//! `SLVD_PROPTEST_CASES` sets the number of cases per property (default 24, which keeps the
//! run to seconds) and `SLVD_PROPTEST_SEED` the seed (default fixed, so CI is repeatable);
//! failing cases are shrunk and printed, not stored.

use crate::cap::{Cap, RadiusUnit};
use crate::components::components;
use crate::diagram::{compare, Diagram, Method};
use crate::locate::Locator;
use crate::oracle::{self, partition};
use crate::union::{cap_contributions, union_boundary};
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::f64::consts::{FRAC_PI_2, PI};

/// A cap as generated: a centre vector and a radius in radians.
type Spec = ([f64; 3], f64);

fn config() -> Config {
    let cases = std::env::var("SLVD_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    let seed = std::env::var("SLVD_PROPTEST_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2026);
    Config {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..Config::default()
    }
}

fn from_lon_lat(lon: f64, lat: f64) -> [f64; 3] {
    crate::cap::lon_lat_to_vector(lon, lat).expect("generated angles are valid")
}

/// Radii with the troublesome values over-represented.
fn radius() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1e-9),
        Just(FRAC_PI_2.next_down()),
        Just(89.9999999999f64.to_radians()),
        (1e-7f64..1e-3),
        (0.01f64..1.5),
    ]
}

/// A centre vector from raw bits: any finite, non-zero entries (subnormal, huge, tiny).
fn raw_vector() -> impl Strategy<Value = [f64; 3]> {
    proptest::array::uniform3(any::<u64>().prop_map(f64::from_bits))
        .prop_filter("finite and non-zero", |v| {
            v.iter().all(|x| x.is_finite()) && v.iter().any(|&x| x != 0.0)
        })
}

/// The adversarial families, 1 to 16 caps each.
fn caps() -> impl Strategy<Value = Vec<Spec>> {
    let grid = proptest::collection::vec(
        ((-2i32..=2), (-2i32..=2), (-2i32..=2), radius())
            .prop_filter("non-zero", |(x, y, z, _)| (*x, *y, *z) != (0, 0, 0))
            .prop_map(|(x, y, z, r)| ([x as f64, y as f64, z as f64], r)),
        1..16,
    );
    let lattice = proptest::collection::vec(
        ((0u32..24), (-5i32..=5), radius())
            .prop_map(|(lon, lat, r)| (from_lon_lat(15.0 * lon as f64, 15.0 * lat as f64), r)),
        1..16,
    );
    let duplicates = (
        proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, radius()), 1..4),
        proptest::collection::vec((0usize..4, 0u32..3, any::<bool>()), 1..12),
    )
        .prop_filter("non-zero bases", |(bases, _)| {
            bases.iter().all(|b| b.0 != 0.0 || b.1 != 0.0 || b.2 != 0.0)
        })
        .prop_map(|(bases, picks)| {
            let mut out: Vec<Spec> = bases.iter().map(|b| ([b.0, b.1, b.2], b.3)).collect();
            for (k, ulps, scale) in picks {
                let (mut c, r) = out[k % bases.len()];
                for _ in 0..ulps {
                    c[0] = c[0].next_up();
                }
                if scale {
                    c = c.map(|x| x * 2.0);
                }
                out.push((c, r));
            }
            out
        });
    let cocircular = ((-80i32..=80), (3usize..12), (0.01f64..0.8), any::<bool>()).prop_map(
        |(lat, n, r, great)| {
            let lat = if great { 0.0 } else { lat as f64 };
            (0..n)
                .map(|k| (from_lon_lat(360.0 * k as f64 / n as f64, lat), r))
                .collect()
        },
    );
    let cluster = (
        (-1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0),
        proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0.0f64..3.0), 1..12),
        (-9.0f64..-5.0),
    )
        .prop_map(|((x, y, z), offsets, spread)| {
            let size = 10f64.powf(spread);
            offsets
                .into_iter()
                .map(|(dx, dy, r)| ([x + size * dx, y + size * dy, z], size * r))
                .collect()
        });
    let raw = proptest::collection::vec((raw_vector(), radius()), 1..10);
    prop_oneof![grid, lattice, duplicates, cocircular, cluster, raw]
}

fn build(specs: &[Spec]) -> Vec<Cap> {
    specs
        .iter()
        .map(|&(c, r)| {
            Cap::from_vector(c, r, RadiusUnit::Radians).expect("generated caps are valid")
        })
        .collect()
}

fn diagram(caps: &[Cap], method: Method) -> Diagram {
    crate::diagram(caps, method).expect("at least one cap")
}

/// Directions to test: a seeded sample, the vertices, points next to the vertices, the caps'
/// exact directions.
fn probes(d: &Diagram, caps: &[Cap], seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed;
    let mut next = || (crate::planes::splitmix64(&mut state) >> 11) as f64 / 2f64.powi(52) - 1.0;
    let mut out: Vec<[f64; 3]> = (0..200).map(|_| [next(), next(), next()]).collect();
    for v in d.vertices().iter().take(60) {
        out.push(*v);
        out.push([
            v[0] + 1e-12 * next(),
            v[1] + 1e-12 * next(),
            v[2] + 1e-12 * next(),
        ]);
    }
    out.extend(caps.iter().map(Cap::direction));
    out.retain(|u| u.iter().any(|&x| x != 0.0));
    out
}

proptest! {
    #![proptest_config(config())]

    /// Clip and hull agree combinatorially, both diagrams validate, and the exact certificate
    /// (which shares nothing with the construction) proves each of them the diagram of the
    /// caps.
    #[test]
    fn methods_agree_validate_and_are_certified(specs in caps()) {
        let caps = build(&specs);
        let clip = diagram(&caps, Method::Clip);
        let hull = diagram(&caps, Method::Hull);
        prop_assert!(compare(&clip, &hull).is_empty(), "{:?}", compare(&clip, &hull));
        prop_assert!(clip.validate().is_ok(), "{:?}", clip.validate());
        prop_assert!(hull.validate().is_ok(), "{:?}", hull.validate());
        for d in [&clip, &hull] {
            let certificate = d.certify(&caps);
            prop_assert!(certificate.is_certified(), "{:?}", certificate.violations());
        }
    }

    /// The located owner has the largest proximity of all rows; membership and components
    /// agree with brute force over all rows and pairs.
    #[test]
    fn queries_match_brute_force(specs in caps(), seed in any::<u64>()) {
        let caps = build(&specs);
        let d = diagram(&caps, Method::Clip);
        let locator = Locator::new(&d);
        for u in probes(&d, &caps, seed) {
            prop_assert!(oracle::owns(&d, &u, locator.locate(u)), "{:?}", u);
            prop_assert_eq!(locator.in_union(u), oracle::in_union(&caps, &u), "{:?}", u);
        }
        prop_assert_eq!(partition(&components(&d).component), oracle::component_partition(&caps));
    }

    /// The union's area against a seeded Monte Carlo estimate (20,000 samples: a standard
    /// deviation of at most 0.045 sr, the bound is five of them, so this catches gross
    /// errors only), the contributions sum to it, and it does not depend on the method.
    #[test]
    fn union_area_matches_sampling(specs in caps(), seed in any::<u64>()) {
        let caps = build(&specs);
        let d = diagram(&caps, Method::Hull);
        let area = union_boundary(&d).area;
        let sum: f64 = cap_contributions(&d).iter().sum();
        prop_assert!((area - sum).abs() < 1e-9, "area {} vs contributions {}", area, sum);
        // The arcs are the same bits for both methods; the area may differ in the last digits
        // (a cell lying wholly in its cap contributes the diagram's own rounded cell area).
        let (a, b) = (union_boundary(&d), union_boundary(&diagram(&caps, Method::Clip)));
        prop_assert_eq!(&a.loops, &b.loops);
        prop_assert!((a.area - b.area).abs() <= 1e-12 * a.area.max(1.0));
        let mut state = seed;
        let samples = 20_000;
        let mut hits = 0;
        for _ in 0..samples {
            // A uniform direction (Archimedes: z uniform, longitude uniform).
            let z = (crate::planes::splitmix64(&mut state) >> 11) as f64 / 2f64.powi(52) - 1.0;
            let phi = (crate::planes::splitmix64(&mut state) >> 11) as f64 / 2f64.powi(53) * 2.0 * PI;
            let s = (1.0 - z * z).max(0.0).sqrt();
            hits += usize::from(oracle::in_union(&caps, &[s * phi.cos(), s * phi.sin(), z]));
        }
        let estimate = 4.0 * PI * hits as f64 / samples as f64;
        prop_assert!((estimate - area).abs() < 0.23, "area {} vs sampled {}", area, estimate);
    }

    /// Permuting the rows permutes the output; flipping or permuting the axes of `x,y,z`
    /// input (exact in f64) maps the diagram onto itself, same indices.
    #[test]
    fn symmetries(specs in caps(), shift in 0usize..16, axes in 0usize..6, signs in 0u8..8) {
        let caps = build(&specs);
        let d = diagram(&caps, Method::Clip);
        let n = caps.len();
        // A rotation of the rows: row k of the new input is row (k + shift) % n.
        let rotated: Vec<Spec> = (0..n).map(|k| specs[(k + shift) % n]).collect();
        let rotated = build(&rotated);
        let r = diagram(&rotated, Method::Hull);
        prop_assert!(r.certify(&rotated).is_certified(), "{:?}", r.certify(&rotated).violations());
        let old = |k: u32| ((k as usize + shift) % n) as u32;
        let mut mapped: Vec<[u32; 2]> = r
            .delaunay()
            .map(|[a, b]| { let (a, b) = (old(a), old(b)); [a.min(b), a.max(b)] })
            .collect();
        mapped.sort_unstable();
        // Duplicates may change which row of a group owns the cell; compare without them.
        if d.duplicates().is_empty() {
            prop_assert_eq!(mapped, d.delaunay().collect::<Vec<_>>());
            for k in 0..n as u32 {
                prop_assert_eq!(r.cell(k).is_some(), d.cell(old(k)).is_some());
            }
        }
        let labels = components(&d).component;
        let expected: Vec<u32> = (0..n as u32).map(|k| labels[old(k) as usize]).collect();
        prop_assert_eq!(partition(&components(&r).component), partition(&expected));
        const PERMUTATIONS: [[usize; 3]; 6] =
            [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
        let p = PERMUTATIONS[axes];
        let flip = |k: usize| if signs >> k & 1 == 1 { -1.0 } else { 1.0 };
        let image: Vec<Spec> = specs
            .iter()
            .map(|&(c, r)| ([0, 1, 2].map(|k| flip(k) * c[p[k]]), r))
            .collect();
        let image = build(&image);
        let s = diagram(&image, Method::Clip);
        prop_assert!(s.certify(&image).is_certified(), "{:?}", s.certify(&image).violations());
        // An odd permutation or an odd number of flips is a reflection: it reverses every
        // cell's cycle, so only the cycle-free parts are compared then.
        let odd_permutation = matches!(axes, 1 | 2 | 5);
        let reflection = odd_permutation ^ (signs.count_ones() % 2 == 1);
        if reflection {
            prop_assert_eq!(s.delaunay().collect::<Vec<_>>(), d.delaunay().collect::<Vec<_>>());
            for k in 0..n as u32 {
                prop_assert_eq!(s.cell(k).is_some(), d.cell(k).is_some());
            }
        } else {
            prop_assert!(compare(&d, &s).is_empty(), "{:?}", compare(&d, &s));
        }
        prop_assert_eq!(components(&s), components(&d));
    }
}
