//! Cases for `compare_proximity` and `proportional`, each input checked by the helpers of the
//! parent module.

use super::*;

// compare_proximity.

#[test]
fn proximity_exact_ties() {
    let mut rng = rng(40);
    for _ in 0..50 {
        let (a, u) = (random_cap(&mut rng), unit_vector(&mut rng));
        let quarter = a.map(|x| x / 4.0);
        assert_eq!(
            check_proximity_symmetries("same cap", &u, &a, &a),
            Sign::Zero
        );
        assert_eq!(
            check_proximity_symmetries("cap scaled by 2^-2", &u, &a, &quarter),
            Sign::Zero
        );
        // u = e_0 and a_0 b_3 = b_0 a_3 with dyadic entries.
        let (x, y) = (dyadic(&mut rng), dyadic(&mut rng));
        let a = [0.5, x, y, 0.25];
        let b = [1.0, dyadic(&mut rng), dyadic(&mut rng), 0.5];
        assert_eq!(
            check_proximity_symmetries("dyadic tie", &[1.0, 0.0, 0.0], &a, &b),
            Sign::Zero
        );
        for j in 0..4 {
            for moved in [b[j].next_up(), b[j].next_down()] {
                let mut r = b;
                r[j] = moved;
                check_proximity_symmetries("one ulp from a tie", &[1.0, 0.0, 0.0], &a, &r);
            }
        }
    }
}

#[test]
fn proximity_random_points_on_bisectors() {
    let mut rng = rng(41);
    for _ in 0..20_000 {
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        // u perpendicular to w = c_a t_b - c_b t_a lies on the Laguerre bisector (rounded).
        let w: [f64; 3] = std::array::from_fn(|k| a[k] * b[3] - b[k] * a[3]);
        let e = unit_vector(&mut rng);
        let u = [
            w[1] * e[2] - w[2] * e[1],
            w[2] * e[0] - w[0] * e[2],
            w[0] * e[1] - w[1] * e[0],
        ];
        check_proximity("on the bisector", &u, &a, &b);
        check_proximity("random direction", &e, &a, &b);
    }
}

#[test]
fn proximity_tiny_subnormal_and_near_right_angle() {
    let mut rng = rng(42);
    for _ in 0..300 {
        let (a, b) = (random_cap(&mut rng), random_cap(&mut rng));
        let u = unit_vector(&mut rng);
        for scale in [1e-300, 2f64.powi(-1040), 5e-324] {
            check_proximity_symmetries("tiny u", &u.map(|x| x * scale), &a, &b);
        }
        let near = |rng: &mut ChaCha8Rng| {
            let [x, y, z] = unit_vector(rng);
            [
                x,
                y,
                z,
                (NEAR_RIGHT_ANGLE - f64::from(rng.gen_range(0..4)) * 1e-16).cos(),
            ]
        };
        let (p, q) = (near(&mut rng), near(&mut rng));
        check_proximity_symmetries("caps near pi/2", &u, &p, &q);
        check_proximity_symmetries("one cap near pi/2", &u, &a, &q);
        let w: [f64; 3] = std::array::from_fn(|k| p[k] * q[3] - q[k] * p[3]);
        let on = [
            w[1] * u[2] - w[2] * u[1],
            w[2] * u[0] - w[0] * u[2],
            w[0] * u[1] - w[1] * u[0],
        ];
        check_proximity("bisector of caps near pi/2", &on, &p, &q);
    }
}

#[test]
fn proximity_filter_decides_generic_input() {
    let mut rng = rng(43);
    for _ in 0..10_000 {
        let (a, b, u) = (
            random_cap(&mut rng),
            random_cap(&mut rng),
            unit_vector(&mut rng),
        );
        assert!(
            compare_proximity_filter(&u, &a, &b).is_some(),
            "{u:?} {a:?} {b:?}"
        );
    }
}

#[test]
fn proximity_contract_nearer_cap_is_positive() {
    let a = [0.0, 0.0, 1.0, 0.3f64.cos()];
    let b = [1.0, 0.0, 0.0, 0.1f64.cos()];
    assert_eq!(
        check_proximity("at the centre of a", &[0.0, 0.0, 1.0], &a, &b),
        Sign::Positive
    );
    assert_eq!(
        check_proximity("at the centre of b", &[1.0, 0.0, 0.0], &a, &b),
        Sign::Negative
    );
}

// ------------------------------------------------------------------------------------------
// proportional.

#[test]
fn proportional_cases() {
    let mut rng = rng(50);
    for _ in 0..100 {
        let a = random_cap(&mut rng);
        let p = dyadic_row(&mut rng);
        assert!(check_proportional("same row", &a, &a));
        assert!(check_proportional(
            "scaled by 2^-7",
            &a,
            &a.map(|x| x / 128.0)
        ));
        assert!(check_proportional(
            "scaled by 2^-1000",
            &a,
            &a.map(|x| x * 2f64.powi(-1000))
        ));
        assert!(check_proportional("dyadic scaled by 3", &p, &p.map(|x| x * 3.0)) || p == [0.0; 4]);
        assert!(!check_proportional("negated", &a, &a.map(|x| -x)));
        assert!(!check_proportional("other cap", &a, &random_cap(&mut rng)));
        check_proportional("scaled by 0.3 (rounded)", &a, &a.map(|x| x * 0.3));
        for j in 0..4 {
            for moved in [a[j].next_up(), a[j].next_down()] {
                let mut r = a;
                r[j] = moved;
                assert!(!check_proportional("one ulp off", &a, &r));
            }
        }
    }
}

#[test]
fn proportional_zero_patterns_and_subnormals() {
    let rows: [Row; 8] = [
        [1.0, 0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 1e-300],
        [1.0, 0.0, 0.0, 1e-310],
        [0.5, 0.0, 0.0, 5e-324],
        [0.0, 0.0, 0.0, 1.0],
        [5e-324, 0.0, 0.0, 5e-324],
        [1e-310, 0.0, -1e-310, 1e-310],
        [2e-310, 0.0, -2e-310, 2e-310],
    ];
    for a in &rows {
        for b in &rows {
            check_proportional("zero patterns", a, b);
        }
    }
    assert!(check_proportional("subnormal multiple", &rows[6], &rows[7]));
    assert!(check_proportional(
        "smallest subnormal",
        &rows[5],
        &[1.0, 0.0, 0.0, 1.0]
    ));
}
