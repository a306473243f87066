//! Cases for `orient4`, `Orient4Cache`, `orient3_minors_vanish` and `InteriorReference`,
//! each input checked by the helpers of the parent module.

use super::*;

// orient4 and Orient4Cache.

#[test]
fn orient4_exact_zeros() {
    let mut rng = rng(1);
    for _ in 0..20 {
        for (case, rows) in exact_zero_cases(&mut rng) {
            assert_eq!(check_orient4_permutations(case, rows), Sign::Zero, "{case}");
            assert_eq!(orient4_filter(&rows[0], &rows[1], &rows[2], &rows[3]), None);
        }
    }
}

#[test]
fn orient4_one_ulp_from_zero() {
    let mut rng = rng(2);
    for _ in 0..5 {
        for (case, rows) in exact_zero_cases(&mut rng) {
            check_orient4_ulp_neighbours(case, rows);
        }
    }
}

#[test]
fn orient4_positive_power_of_two_scaling() {
    let mut rng = rng(3);
    for _ in 0..30 {
        let rows = std::array::from_fn(|_| random_cap(&mut rng));
        check_orient4_scaling("random caps", rows);
        for (case, zero) in exact_zero_cases(&mut rng) {
            assert_eq!(check_orient4_scaling(case, zero), Sign::Zero);
        }
    }
}

#[test]
fn orient4_all_permutations_of_random_caps() {
    let mut rng = rng(4);
    for _ in 0..50 {
        let rows = std::array::from_fn(|_| random_cap(&mut rng));
        check_orient4_permutations("random caps", rows);
    }
}

#[test]
fn orient4_tiny_and_huge_exponents() {
    let mut rng = rng(5);
    for _ in 0..20 {
        let generic: [Row; 4] = std::array::from_fn(|_| random_cap(&mut rng));
        let zero = exact_zero_cases(&mut rng)[3].1;
        for rows in [generic, zero] {
            // Power-of-two scales keep every row exact; the sign must not change.
            let expected = expected_orient4(&rows[0], &rows[1], &rows[2], &rows[3]);
            for exponent in [-1074 / 4, -250, -260, -300, -500, -700, 250, 500] {
                let s = 2f64.powi(exponent);
                for scales in [[s, 1.0, 1.0, 1.0], [s, s, 1.0, 1.0], [s, s, s, s]] {
                    let r: [Row; 4] = std::array::from_fn(|i| rows[i].map(|x| x * scales[i]));
                    let exact = (0..4).all(|i| scaled_exactly(&rows[i], scales[i]).is_some());
                    let sign = check_orient4("scaled by 2^k", &r[0], &r[1], &r[2], &r[3]);
                    if exact {
                        assert_eq!(sign, expected, "scaled by 2^{exponent}: {r:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn orient4_entries_near_1e_minus_300() {
    let mut rng = rng(6);
    for _ in 0..200 {
        let rows: [Row; 4] = std::array::from_fn(|_| {
            std::array::from_fn(|_| match rng.gen_range(0..3) {
                0 => rng.gen_range(-1.0..1.0) * 1e-300,
                1 => rng.gen_range(-1.0..1.0),
                _ => 0.0,
            })
        });
        check_orient4_permutations("entries near 1e-300", rows);
    }
}

#[test]
fn orient4_subnormal_entries() {
    let subnormals = [5e-324, -5e-324, 1e-310, -2.2e-308, f64::MIN_POSITIVE / 3.0];
    let mut rng = rng(7);
    for _ in 0..200 {
        let rows: [Row; 4] = std::array::from_fn(|_| {
            std::array::from_fn(|_| match rng.gen_range(0..3) {
                0 => subnormals[rng.gen_range(0..subnormals.len())],
                1 => dyadic(&mut rng),
                _ => rng.gen_range(-1e-160..1e-160),
            })
        });
        check_orient4("subnormal entries", &rows[0], &rows[1], &rows[2], &rows[3]);
    }
}

#[test]
fn orient4_mixed_signs_and_magnitudes() {
    let mut rng = rng(8);
    for _ in 0..300 {
        let rows: [Row; 4] = std::array::from_fn(|_| {
            std::array::from_fn(|_| {
                let magnitude = 2f64.powi(rng.gen_range(-60..=1));
                if rng.gen() {
                    magnitude
                } else {
                    -magnitude
                }
            })
        });
        check_orient4("mixed signs", &rows[0], &rows[1], &rows[2], &rows[3]);
    }
}

#[test]
fn orient4_caps_near_right_angle() {
    let mut rng = rng(9);
    for _ in 0..200 {
        let rows: [Row; 4] = std::array::from_fn(|_| {
            let [x, y, z] = unit_vector(&mut rng);
            let r = NEAR_RIGHT_ANGLE - f64::from(rng.gen_range(0..4)) * 1e-16;
            [x, y, z, r.cos()]
        });
        assert!(rows.iter().all(|row| row[3] > 0.0 && row[3] < 1e-15));
        check_orient4("caps near pi/2", &rows[0], &rows[1], &rows[2], &rows[3]);
        // Planes through a point very near the centre have t ~ 1e-17 as well.
        let p = unit_vector(&mut rng).map(|x| x * 1e-16);
        let through: [Row; 4] = std::array::from_fn(|_| cap_through(&mut rng, p));
        check_orient4(
            "caps near pi/2 through one point",
            &through[0],
            &through[1],
            &through[2],
            &through[3],
        );
    }
}

#[test]
fn orient4_random_planes_through_one_point() {
    // Four planes through one point: a Voronoi vertex of degree 4, rounded.
    let mut rng = rng(10);
    let mut abstained = 0;
    for _ in 0..20_000 {
        let p = unit_vector(&mut rng).map(|x| x * rng.gen_range(0.0..0.99));
        let rows: [Row; 4] = std::array::from_fn(|_| cap_through(&mut rng, p));
        check_orient4(
            "planes through one point",
            &rows[0],
            &rows[1],
            &rows[2],
            &rows[3],
        );
        abstained += usize::from(orient4_filter(&rows[0], &rows[1], &rows[2], &rows[3]).is_none());
    }
    // The construction is degenerate up to rounding: the exact stage must have been exercised.
    assert!(
        abstained > 100,
        "only {abstained} abstentions: the inputs are not hard"
    );
}

#[test]
fn orient4_random_near_coplanar_dual_points() {
    let mut rng = rng(11);
    for _ in 0..20_000 {
        let (a, b, c) = (
            random_cap(&mut rng),
            random_cap(&mut rng),
            random_cap(&mut rng),
        );
        let (x, y) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let z = rng.gen_range(-1.0..1.0) * 2f64.powi(rng.gen_range(-60..=0));
        // d = x a + y b + z c, rounded, then scaled into the contract's range.
        let d: Row = std::array::from_fn(|j| (x * a[j] + y * b[j] + z * c[j]) * 0.5);
        check_orient4("near-coplanar", &a, &b, &c, &d);
    }
}

#[test]
fn orient4_filter_decides_generic_input() {
    // A filter that always abstained would pass every test above; it must answer for generic
    // input.
    let mut rng = rng(12);
    let before = exact_counts();
    for _ in 0..10_000 {
        let rows: [Row; 4] = std::array::from_fn(|_| random_cap(&mut rng));
        assert!(orient4_filter(&rows[0], &rows[1], &rows[2], &rows[3]).is_some());
        let cache = Orient4Cache::new(&rows[0], &rows[1], &rows[2]);
        assert!(cache.orient4_filter(&rows[3]).is_some());
        orient4(&rows[0], &rows[1], &rows[2], &rows[3]);
    }
    assert_eq!(exact_counts().since(&before), ExactCounts::default());
}

#[test]
fn orient4_contract_beyond_a_counter_clockwise_facet_is_negative() {
    let tetrahedron: [[f64; 3]; 4] = [[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]];
    let row = |p: [f64; 3], w: f64| [p[0] / 8.0, p[1] / 8.0, p[2] / 8.0, w / 8.0];
    for (skip, &opposite) in tetrahedron.iter().enumerate() {
        let mut facet: Vec<[f64; 3]> = (0..4)
            .filter(|&k| k != skip)
            .map(|k| tetrahedron[k])
            .collect();
        let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
        let cross = |u: [f64; 3], v: [f64; 3]| {
            [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ]
        };
        let mut normal = cross(sub(facet[1], facet[0]), sub(facet[2], facet[0]));
        let towards = sub(opposite, facet[0]);
        if normal[0] * towards[0] + normal[1] * towards[1] + normal[2] * towards[2] > 0.0 {
            facet.swap(1, 2);
            normal = normal.map(|x| -x);
        }
        let (a, b, c) = (row(facet[0], 1.0), row(facet[1], 1.0), row(facet[2], 1.0));
        // The facet's centroid pushed outwards: (p0 + p1 + p2 + 3 n, 3).
        let beyond =
            std::array::from_fn(|k| facet[0][k] + facet[1][k] + facet[2][k] + 3.0 * normal[k]);
        assert_eq!(
            check_orient4("beyond", &a, &b, &c, &row(beyond, 3.0)),
            Sign::Negative
        );
        assert_eq!(
            check_orient4("beneath", &a, &b, &c, &row(opposite, 1.0)),
            Sign::Positive
        );
        let reference = tetrahedron.map(|p| row(p, 1.0));
        assert_eq!(
            check_reference("own corner", &reference, &a, &b, &c),
            Sign::Negative
        );
    }
}

/// Four caps with centres within about `spread` of one direction whose planes pass through
/// one point up to rounding: rows of nearby caps, degenerate but for the rounding of `t`.
fn close_caps_through_one_point(rng: &mut ChaCha8Rng, spread: f64) -> [Row; 4] {
    let axis = unit_vector(rng);
    let p = axis.map(|x| x * rng.gen_range(0.3..0.99));
    std::array::from_fn(|_| {
        let offset = unit_vector(rng);
        let c: [f64; 3] = std::array::from_fn(|j| axis[j] + spread * offset[j]);
        let norm = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let c = c.map(|x| x / norm);
        [c[0], c[1], c[2], c[0] * p[0] + c[1] * p[1] + c[2] * p[2]]
    })
}

/// Four caps with centres within about `spread` of one direction and random radii.
fn close_caps(rng: &mut ChaCha8Rng, spread: f64) -> [Row; 4] {
    let axis = unit_vector(rng);
    let t = rng.gen_range(0.05..0.999);
    std::array::from_fn(|_| {
        let offset = unit_vector(rng);
        let c: [f64; 3] = std::array::from_fn(|j| axis[j] + spread * offset[j]);
        let norm = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let c = c.map(|x| x / norm);
        [c[0], c[1], c[2], t * rng.gen_range(1.0 - spread..1.0)]
    })
}

#[test]
fn orient4_translated_decides_close_caps() {
    // Where the rows' spacing is small, orient4_filter's bound (a fraction of the rows' size)
    // exceeds the determinant; the translated stage's (a fraction of the spacing) must not.
    let mut rng = rng(13);
    for spread in [1e-3, 1e-6, 1e-9] {
        let (mut plain, mut translated) = (0, 0);
        for _ in 0..2_000 {
            let rows = close_caps(&mut rng, spread);
            check_orient4("close caps", &rows[0], &rows[1], &rows[2], &rows[3]);
            plain += usize::from(orient4_filter(&rows[0], &rows[1], &rows[2], &rows[3]).is_some());
            translated +=
                usize::from(orient4_translated(&rows[0], &rows[1], &rows[2], &rows[3]).is_some());
        }
        assert!(
            translated >= 1_990,
            "spread {spread}: only {translated} of 2000 decided"
        );
        if spread <= 1e-6 {
            assert!(
                plain < 100,
                "spread {spread}: orient4_filter decided {plain}: not hard"
            );
        }
    }
}

#[test]
fn orient4_translated_is_sound_and_tight() {
    // Nearby caps through one point: each check_orient4 compares the stage with the exact
    // sign, and a bound a hundred times smaller must give some wrong sign, so the bound is not
    // loose beyond use.
    let mut rng = rng(14);
    let mut wrong_with_smaller_bound = 0;
    for spread in [1e-2, 1e-4, 1e-7] {
        for _ in 0..5_000 {
            let rows = close_caps_through_one_point(&mut rng, spread);
            let expected = check_orient4(
                "close, through one point",
                &rows[0],
                &rows[1],
                &rows[2],
                &rows[3],
            );
            let (det, bound) =
                orient4_translated_terms(&rows[0], &rows[1], &rows[2], &rows[3]).unwrap();
            if decide(det, bound / 100.0).is_some_and(|sign| sign != expected) {
                wrong_with_smaller_bound += 1;
            }
        }
    }
    assert!(
        wrong_with_smaller_bound > 0,
        "a hundred times smaller bound was never wrong: the bound is loose"
    );
}

#[test]
fn reference_translated_decides_close_rows_and_is_tight() {
    // The reference is the centroid of four caps whose dual points are nearly coplanar (as
    // when most caps lie on one circle), and the rows a, b, d are nearby caps near that plane:
    // the translated stage must decide nearly all, and a bound a hundred times smaller must
    // give some wrong sign; the same for the line's translated stage (pivot d).
    let mut rng = rng(15);
    let (mut decided, mut total, mut wrong_with_smaller_bound) = (0, 0, 0);
    let (mut line_decided, mut line_wrong_with_smaller_bound) = (0, 0);
    for spread in [1e-2, 1e-4, 1e-6] {
        for _ in 0..2_000 {
            let reference = close_caps_through_one_point(&mut rng, 0.5);
            let rows = close_caps(&mut rng, spread);
            let (a, b) = (&rows[0], &rows[1]);
            // d = a + x (b - a) + y t_a (v - P_a), rounded: on the plane of P_a, P_b and v
            // but for rounding, and near a.
            let v = InteriorReference::new(reference).approx;
            let (x, y) = (rng.gen_range(-1.0..1.0), spread * rng.gen_range(-1.0..1.0));
            let toward_v = |j: usize| v[j] * (a[3] / v[3]) - a[j];
            let d: Row = std::array::from_fn(|j| a[j] + x * (b[j] - a[j]) + y * toward_v(j));
            let d = &d;
            let expected = check_reference("close rows", &reference, a, b, d);
            let interior = InteriorReference::new(reference);
            total += 1;
            decided += usize::from(interior.orient_translated(a, b, d).is_some());
            let (det, bound) = interior.orient_translated_terms(a, b, d).unwrap();
            if decide(det, bound / 100.0).is_some_and(|sign| sign != expected) {
                wrong_with_smaller_bound += 1;
            }
            let line = interior.line(d);
            line_decided += usize::from(line.orient_translated(a, b).is_some());
            let (det, bound) = line.orient_translated_terms(a, b).unwrap();
            if decide(det, bound / 100.0).is_some_and(|sign| sign != expected) {
                line_wrong_with_smaller_bound += 1;
            }
        }
    }
    assert!(
        decided * 10 >= total * 9,
        "decided only {decided} of {total}"
    );
    assert!(
        line_decided * 10 >= total * 9,
        "line decided only {line_decided} of {total}"
    );
    assert!(
        wrong_with_smaller_bound > 0 && line_wrong_with_smaller_bound > 0,
        "a hundred times smaller bound was never wrong: the bound is loose"
    );
}

// ------------------------------------------------------------------------------------------
// orient3_minors_vanish.

#[test]
fn minors_vanish_exact_cases() {
    let mut rng = rng(20);
    for _ in 0..30 {
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        let (p, q) = (dyadic_row(&mut rng), dyadic_row(&mut rng));
        let s = dyadic(&mut rng);
        // Dual points A + s (B - A) on one line, as rows (P, 1) / 4.
        let point = |s: f64| -> Row {
            std::array::from_fn(|j| {
                if j == 3 {
                    0.25
                } else {
                    (p[j] + s * (q[j] - p[j])) / 4.0
                }
            })
        };
        let sum: Row = std::array::from_fn(|j| p[j] + q[j]);
        assert!(check_minors("repeated row", &a, &b, &a));
        assert!(check_minors(
            "row scaled by 2^-5",
            &a,
            &b,
            &b.map(|x| x / 32.0)
        ));
        assert!(check_minors("row = p + q", &p, &q, &sum));
        assert!(check_minors(
            "collinear dyadic points",
            &point(0.0),
            &point(1.0),
            &point(s)
        ));
        assert!(check_minors("zero row", &a, &[0.0; 4], &b));
        assert!(!check_minors("random caps", &a, &b, &random_cap(&mut rng)));
    }
}

#[test]
fn minors_vanish_one_ulp_and_near_degenerate() {
    let mut rng = rng(21);
    for _ in 0..100 {
        let (p, q) = (dyadic_row(&mut rng), dyadic_row(&mut rng));
        let sum: Row = std::array::from_fn(|j| p[j] + q[j]);
        for j in 0..4 {
            for moved in [sum[j].next_up(), sum[j].next_down()] {
                let mut r = sum;
                r[j] = moved;
                check_minors("one ulp off p + q", &p, &q, &r);
            }
        }
    }
    for _ in 0..10_000 {
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        let (x, y) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let c: Row = std::array::from_fn(|j| (x * a[j] + y * b[j]) * 0.5);
        check_minors("planes through one line", &a, &b, &c);
        let tiny = c.map(|x| x * 1e-300);
        check_minors("planes through one line, 1e-300", &a, &b, &tiny);
        let sub = c.map(|x| x * 2f64.powi(-1060));
        check_minors("planes through one line, subnormal", &a, &b, &sub);
    }
}

// ------------------------------------------------------------------------------------------
// InteriorReference::orient.

/// Four cap rows whose dual points are affinely independent (the constructor's requirement).
fn reference_rows(rng: &mut ChaCha8Rng, cap: impl Fn(&mut ChaCha8Rng) -> Row) -> [Row; 4] {
    loop {
        let rows: [Row; 4] = std::array::from_fn(|_| cap(rng));
        if expected_orient4(&rows[0], &rows[1], &rows[2], &rows[3]) != Sign::Zero {
            return rows;
        }
    }
}

#[test]
fn reference_exact_zeros_and_one_ulp() {
    let mut rng = rng(30);
    for _ in 0..40 {
        // Dual points P_k with t = 1 and dyadic entries: v_h = (sum P_k, 4) is exact, and
        // d = (a + v_h / 4) / 2 lies exactly in the span of a and v_h.
        let reference = reference_rows(&mut rng, |rng| {
            let p = dyadic_row(rng);
            [p[0], p[1], p[2], 1.0]
        });
        let (a, b) = (dyadic_row(&mut rng), random_cap(&mut rng));
        let centroid: Row =
            std::array::from_fn(|j| reference.iter().map(|r| r[j]).sum::<f64>() / 4.0);
        let d: Row = std::array::from_fn(|j| (a[j] + centroid[j]) / 2.0);
        for rows in [[a, b, d], [a, b, a], [a, b, b.map(|x| x / 8.0)]] {
            assert_eq!(
                check_reference_permutations("exact zero", &reference, rows),
                Sign::Zero
            );
        }
        for j in 0..4 {
            for moved in [d[j].next_up(), d[j].next_down()] {
                let mut r = d;
                r[j] = moved;
                check_reference_permutations("one ulp from zero", &reference, [a, b, r]);
            }
        }
    }
}

#[test]
fn reference_random_and_near_degenerate() {
    let mut rng = rng(31);
    for _ in 0..300 {
        let reference = reference_rows(&mut rng, random_cap);
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        check_reference_permutations("random", &reference, [a, b, random_cap(&mut rng)]);
        // d = x a + y b + z v, rounded: nearly in the span of a, b and v.
        let v: Row = std::array::from_fn(|j| reference.iter().map(|r| r[j] / r[3]).sum());
        let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (x, y) = (rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
        let z = rng.gen_range(-0.5..0.5) / scale;
        let d: Row = std::array::from_fn(|j| x * a[j] + y * b[j] + z * v[j]);
        check_reference_permutations("near-degenerate", &reference, [a, b, d]);
    }
}

#[test]
fn reference_expansion_stage_decides_near_degenerate_rows() {
    // Nearly flat references and rows nearly in the plane of a, b and the reference point,
    // as with equal caps on a latitude circle: the filter abstains, the expansion stage must
    // decide nearly all of them, correctly, and defer the exact zeros.
    let mut rng = rng(34);
    let (mut abstained, mut decided) = (0, 0);
    for trial in 0..400 {
        let flat = trial % 2 == 0;
        // Flat: dual points at heights 0.5 / 0.9 up to a few ulps (only the cap rows differ).
        let reference = reference_rows(&mut rng, |rng| {
            let c = random_cap(rng);
            if flat {
                let ulps = f64::from(rng.gen_range(-4i32..=4)) * f64::EPSILON;
                [c[0], c[1], 0.5 * (1.0 + ulps), 0.9]
            } else {
                c
            }
        });
        let interior = InteriorReference::new(reference);
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        let v: Row = std::array::from_fn(|j| reference.iter().map(|r| r[j] / r[3]).sum());
        let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (x, y) = (rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
        let z = rng.gen_range(-0.5..0.5) / scale;
        let d: Row = std::array::from_fn(|j| x * a[j] + y * b[j] + z * v[j]);
        let expected = expected_reference_orient(&reference, &a, &b, &d);
        if interior.orient_filter(&a, &b, &d).is_some() {
            continue;
        }
        abstained += 1;
        if let Some(sign) = interior.orient_expansion(&a, &b, &d) {
            decided += 1;
            assert_eq!(sign, expected, "expansion stage on {:?}", [a, b, d]);
        }
        assert_eq!(interior.orient_integer(&a, &b, &d), expected);
        // An exact zero: the rows a, b, a.
        assert_eq!(interior.orient_expansion(&a, &b, &a), None);
    }
    assert!(
        abstained > 100,
        "the filter must abstain often ({abstained})"
    );
    assert!(
        decided * 10 > abstained * 9,
        "{decided} of {abstained} decided"
    );
}

#[test]
fn reference_caps_near_right_angle() {
    let mut rng = rng(32);
    let near_right_angle = |rng: &mut ChaCha8Rng| {
        let [x, y, z] = unit_vector(rng);
        let r = NEAR_RIGHT_ANGLE - f64::from(rng.gen_range(0..1000)) * 1e-16;
        [x, y, z, r.cos()]
    };
    for _ in 0..200 {
        let reference = reference_rows(&mut rng, near_right_angle);
        let (a, b) = (near_right_angle(&mut rng), near_right_angle(&mut rng));
        check_reference_permutations("near pi/2", &reference, [a, b, near_right_angle(&mut rng)]);
        let p = unit_vector(&mut rng).map(|x| x * 1e-16);
        let d = cap_through(&mut rng, p);
        check_reference("near pi/2, planes near one point", &reference, &a, &b, &d);
        let tiny = d.map(|x| x * 1e-300);
        check_reference("near pi/2, tiny row", &reference, &a, &b, &tiny);
    }
}

#[test]
fn reference_line_close_points_and_extreme_exponents() {
    let mut rng = rng(33);
    let mut answered = 0;
    for _ in 0..300 {
        let reference = reference_rows(&mut rng, random_cap);
        let interior = InteriorReference::new(reference);
        // Caps close together, as in a walk near the point being inserted: the filter should
        // answer at moderate spacing and stay correct at tiny spacing.
        let centre = unit_vector(&mut rng);
        for spacing in [1e-3, 1e-8, 1e-14] {
            let near = |rng: &mut ChaCha8Rng| {
                let u = unit_vector(rng);
                let c: [f64; 3] = std::array::from_fn(|j| centre[j] + spacing * u[j]);
                let norm = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                [c[0] / norm, c[1] / norm, c[2] / norm, 0.05f64.cos()]
            };
            let (a, b, d) = (near(&mut rng), near(&mut rng), near(&mut rng));
            let expected = expected_reference_orient(&reference, &a, &b, &d);
            if check_reference_line("close caps", &interior, &a, &b, &d, expected)
                && spacing == 1e-3
            {
                answered += 1;
            }
        }
        // Tiny, subnormal and mixed exponents in a, b and d.
        let (a, b, d) = (
            random_cap(&mut rng),
            random_cap(&mut rng),
            random_cap(&mut rng),
        );
        let mixed = |r: Row| [r[0] * 1e-200, r[1], r[2] * 2f64.powi(-1070), r[3] * 0.5];
        for scale in [1.0, 2f64.powi(-600), 2f64.powi(-1060)] {
            let (a, d) = (a.map(|x| x * scale), d.map(|x| x * scale));
            for (a, b, d) in [(a, b, d), (mixed(a), b, d), (a, mixed(b), mixed(d))] {
                let expected = expected_reference_orient(&reference, &a, &b, &d);
                check_reference_line("extreme exponents", &interior, &a, &b, &d, expected);
            }
        }
    }
    assert!(
        answered >= 270,
        "line filter answered only {answered} of 300"
    );
}

#[test]
fn plane_normal_of_close_and_subnormal_rows_is_accurate() {
    // Every stage of plane_normal (differences of dual points, the rows' numerators, the
    // exact cofactors) must give a unit normal within its accuracy of the exact direction,
    // also when the numerators are far below 1e-154 (their squares underflow).
    let mut rng = rng(16);
    let mut cases: Vec<[Row; 3]> = vec![
        [
            [0.0, 0.0, -1.0, 2.83276944882399e-16],
            [0.0, 9.338383725264207e-155, -1.0, 2.83276944882399e-16],
            [0.0, 0.0, 1.0, 1.0],
        ],
        [
            [0.0, 0.0, 1.0, 1.0],
            [0.0, 0.0, -1.0, 2.83276944882399e-16],
            [0.0, 1e-300, -1.0, 2.83276944882399e-16],
        ],
    ];
    for spread in [1e-2, 1e-5, 1e-8, 1e-11] {
        for _ in 0..500 {
            let rows = close_caps(&mut rng, spread);
            cases.push([rows[0], rows[1], rows[2]]);
        }
    }
    for [a, b, c] in cases {
        for [p, q, r] in [
            [a, b, c],
            [b, c, a],
            [c, a, b],
            [a, c, b],
            [c, b, a],
            [b, a, c],
        ] {
            let normal = plane_normal(&p, &q, &r).expect("not collinear");
            let exact = exact_normal(&p, &q, &r).unwrap();
            let length = exact.iter().map(|x| x * x).sum::<f64>().sqrt();
            let exact = exact.map(|x| x / length);
            let gap = (0..3)
                .map(|j| (normal[j] - exact[j]).abs())
                .fold(0.0, f64::max);
            assert!(
                gap < 1e-10,
                "{normal:?} against {exact:?} for {:?}",
                [p, q, r]
            );
        }
    }
}

/// Three caps on latitude `lat` (degrees), `spacing` degrees apart in longitude, of random
/// radii: dual points on one plane but for rounding, a thin facet of the hull.
fn latitude_triple(rng: &mut ChaCha8Rng, lat: f64, spacing: f64) -> [Row; 3] {
    use crate::cap::{Cap, RadiusUnit};
    let lon = rng.gen_range(-180.0..170.0);
    let radius = rng.gen_range(0.001..5.0);
    let caps: Vec<Cap> = (0..3)
        .map(|k| {
            let lon = lon + k as f64 * spacing;
            Cap::from_lon_lat(lon, lat, radius, RadiusUnit::Degrees).unwrap()
        })
        .collect();
    let planes = crate::planes::Planes::new(&caps);
    let rows = planes.rows();
    [rows[0], rows[1], rows[2]]
}

#[test]
fn numerator_normal_is_sound_and_tight_and_decides_thin_facets() {
    // Every coordinate of the second stage's N_b x N_c is within its bound of the exact value
    // (in rationals), a bound a hundred times smaller is exceeded somewhere, and the thin
    // facets of caps on one latitude circle, which the first stage cannot resolve, are
    // decided here rather than by the exact cofactors.
    use num_traits::ToPrimitive;
    let mut rng = rng(17);
    let exact = |x: f64| Rational::from_float(x).unwrap();
    let (mut thin, mut thin_decided, mut exceeded_by_smaller) = (0, 0, 0);
    let mut cases: Vec<([Row; 3], bool)> = Vec::new();
    for spacing in [1e-2, 1e-3, 3.6e-3, 1e-4, 1e-5] {
        for _ in 0..300 {
            let lat = rng.gen_range(-80.0..80.0);
            cases.push((latitude_triple(&mut rng, lat, spacing), true));
        }
    }
    for spread in [1e-2, 1e-5, 1e-8] {
        for _ in 0..300 {
            let rows = close_caps(&mut rng, spread);
            cases.push(([rows[0], rows[1], rows[2]], false));
        }
    }
    for ([a, b, c], is_thin) in cases {
        let (normal, bound) = numerator_normal_terms(&a, &b, &c).expect("t > 0");
        let numerator = |p: &Row, q: &Row| -> [Rational; 3] {
            std::array::from_fn(|j| exact(p[3]) * exact(q[j]) - exact(q[3]) * exact(p[j]))
        };
        let (u, v) = (numerator(&a, &b), numerator(&a, &c));
        let mut worst = 0.0f64;
        for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let value = &u[i] * &v[j] - &u[j] * &v[i];
            let gap = (exact(normal[k]) - value).abs();
            assert!(
                gap <= exact(bound),
                "coordinate {k} off by more than {bound:e} for {:?}",
                [a, b, c]
            );
            worst = worst.max(gap.to_f64().unwrap());
        }
        exceeded_by_smaller += usize::from(worst > bound / 100.0);
        if is_thin {
            thin += 1;
            let before = exact_counts();
            plane_normal(&a, &b, &c).expect("not collinear");
            thin_decided += usize::from(exact_counts().since(&before).other == 0);
        }
    }
    assert!(
        exceeded_by_smaller > 0,
        "a hundred times smaller bound was never exceeded: the bound is loose"
    );
    assert!(
        thin_decided * 10 >= thin * 9,
        "{thin_decided} of {thin} thin facets decided"
    );
}
