//! Extreme parameters and inputs, errors that leave the state untouched, snapshots.

use anticipate::{Anticipator, Error, ExtremumMemory, Forgetting, Output, Params, SoftmaxMean};

fn sweep(t: usize) -> (f64, f64) {
    let phase = (t * 5 + 250) % 1000;
    let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
    let r = if (s - 75.0).abs() < 10.0 || (s - 425.0).abs() < 10.0 {
        1.0
    } else {
        0.0
    };
    (s, r)
}

fn all_outputs<F: anticipate::Float>(a: &Anticipator<F, [F; 1]>) -> [F; 6] {
    [
        a.desired()[0],
        a.avoided()[0],
        a.desired_max()[0],
        a.desired_min()[0],
        a.avoided_max()[0],
        a.avoided_min()[0],
    ]
}

#[test]
fn get_and_outputs_agree_with_the_named_accessors() {
    let mut a = Params::new().build::<f64, _>([0.0f64]).unwrap();
    for t in 0..1000 {
        let (s, r) = sweep(t);
        a.update(&[s], r).unwrap();
    }
    let named = all_outputs(&a);
    // Six different values, so a swapped pair would show.
    for i in 0..6 {
        for j in i + 1..6 {
            assert_ne!(named[i], named[j], "{named:?}");
        }
    }
    for (i, o) in Output::ALL.into_iter().enumerate() {
        assert_eq!(a.get(o), [named[i]], "{o}");
        assert_eq!(a.outputs()[i], [named[i]], "{o}");
    }
}

#[test]
fn finite_for_huge_k_times_r_in_both_precisions() {
    for f in [
        Forgetting::Power { gamma: 0.9 },
        Forgetting::Discount { gamma: 0.9 },
    ] {
        for (k, reward_scale) in [(400.0, 1e6), (1e6, 1.0), (1e6, 1e6), (400.0, 1.0)] {
            let mut a64 = Params::new()
                .k(k)
                .forgetting(f)
                .build::<f64, _>([0.0f64])
                .unwrap();
            let mut a32 = Params::new()
                .k(k)
                .forgetting(f)
                .build::<f32, _>([0.0f32])
                .unwrap();
            for t in 0..2000 {
                let (s, r) = sweep(t);
                a64.update(&[s], r * reward_scale).unwrap();
                a32.update(&[s as f32], (r * reward_scale) as f32).unwrap();
            }
            for v in all_outputs(&a64) {
                assert!(
                    v.is_finite() && (0.0..=500.0).contains(&v),
                    "{f:?} k={k}: {v}"
                );
            }
            for v in all_outputs(&a32) {
                assert!(
                    v.is_finite() && (0.0..=500.0).contains(&v),
                    "{f:?} k={k} f32: {v}"
                );
            }
            // Both boxes remembered, whatever the magnitude of k·r.
            if let Forgetting::Discount { .. } = f {
                assert!(
                    (a64.desired_min()[0] - 75.0).abs() < 10.0,
                    "k={k}: {:?}",
                    all_outputs(&a64)
                );
                assert!(
                    (a64.desired_max()[0] - 425.0).abs() < 10.0,
                    "k={k}: {:?}",
                    all_outputs(&a64)
                );
                assert!((a32.desired_min()[0] - 75.0).abs() < 10.0);
                assert!((a32.desired_max()[0] - 425.0).abs() < 10.0);
            }
        }
    }
}

#[test]
fn f32_and_f64_agree_where_f32_suffices() {
    let f = Forgetting::Discount { gamma: 0.9 };
    let mut a64 = Params::new()
        .forgetting(f)
        .build::<f64, _>([0.0f64])
        .unwrap();
    let mut a32 = Params::new()
        .forgetting(f)
        .build::<f32, _>([0.0f32])
        .unwrap();
    for t in 0..5000 {
        let (s, r) = sweep(t);
        a64.update(&[s], r).unwrap();
        a32.update(&[s as f32], r as f32).unwrap();
    }
    for (x, y) in all_outputs(&a64).iter().zip(all_outputs(&a32)) {
        assert!((x - y as f64).abs() < 1e-2, "{x} vs {y}");
    }
}

#[test]
fn long_discounted_runs_stay_exact_after_rebalancing() {
    // 2·10^5 steps of a reward that never returns: the past decays by 0.5^200000, far below
    // any float, so the mass is re-anchored many times; the mean must still be the weighted
    // mean of the recent samples.
    let mut m = SoftmaxMean::new(400.0, Forgetting::Discount { gamma: 0.5 }, [0.0f64]).unwrap();
    m.update(&[1000.0], 5.0).unwrap();
    for _ in 0..200_000 {
        m.update(&[10.0], 0.0).unwrap();
    }
    assert_eq!(m.mean()[0], 10.0);
    // Then a reward: it weighs e^{400} against a normaliser of about 2 (Σ 0.5^i).
    let eta = m.update(&[20.0], 1.0).unwrap();
    assert!((eta - 1.0).abs() < 1e-12, "{eta}");
    assert!(m.log_normalizer().unwrap().is_finite());
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    let mut a = Params::new().build::<f64, _>([0.0f64; 2]).unwrap();
    for t in 0..100 {
        let (s, r) = sweep(t);
        a.update(&[s, -s], r).unwrap();
    }
    let before = a.clone();
    assert!(
        matches!(a.update(&[1.0, f64::NAN], 0.0), Err(Error::NonFiniteSensation { component: 1, value }) if value.is_nan())
    );
    assert!(matches!(
        a.update(&[f64::INFINITY, 0.0], 0.0),
        Err(Error::NonFiniteSensation { component: 0, .. })
    ));
    assert_eq!(
        a.update(&[1.0, 2.0], f64::INFINITY),
        Err(Error::NonFiniteReward {
            value: f64::INFINITY
        })
    );
    assert!(matches!(
        a.update(&[1.0, 2.0], f64::NAN),
        Err(Error::NonFiniteReward { .. })
    ));
    assert_eq!(
        a.update(&[1.0], 0.0),
        Err(Error::DimensionMismatch {
            expected: 2,
            found: 1
        })
    );
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            a.update_dt(&[1.0, 2.0], 0.0, dt),
            Err(Error::InvalidDuration { .. })
        ));
    }
    assert_eq!(a, before);
    let msg = a.update(&[1.0, f64::NAN], 0.0).unwrap_err().to_string();
    assert_eq!(
        msg,
        "sensation component 1 is NaN: expected a finite number"
    );
}

#[test]
fn invalid_parameters_are_refused_with_their_value() {
    let err = |p: Params| p.build::<f64, _>([0.0f64]).unwrap_err();
    for gamma in [0.0, -0.5, 1.5, f64::NAN] {
        for f in [Forgetting::Power { gamma }, Forgetting::Discount { gamma }] {
            let e = err(Params::new().forgetting(f));
            assert!(
                matches!(e, Error::InvalidParameter { name: "gamma", .. }),
                "{e}"
            );
        }
    }
    assert_eq!(
        err(Params::new().forgetting(Forgetting::Discount { gamma: 0.0 })).to_string(),
        "invalid parameter gamma = 0: expected a number in (0, 1]"
    );
    for k in [0.0, -400.0, f64::NAN, f64::NEG_INFINITY] {
        assert!(matches!(
            err(Params::new().k(k)),
            Error::InvalidParameter { name: "k", .. }
        ));
    }
    for l in [0.0, -0.1, f64::NAN] {
        assert!(matches!(
            err(Params::new().l(l)),
            Error::InvalidParameter { name: "l", .. }
        ));
    }
    assert!(matches!(
        ExtremumMemory::<f64, _>::new(0.0, [0.0]),
        Err(Error::InvalidParameter { name: "l", .. })
    ));
    assert!(matches!(
        SoftmaxMean::<f64, _>::new(f64::NAN, Forgetting::NONE, [0.0]),
        Err(Error::InvalidParameter { name: "k", .. })
    ));
    assert!(matches!(
        Forgetting::discount_time_constant(0.0),
        Err(Error::InvalidParameter { name: "tau", .. })
    ));
    // Infinite k and l are valid: eq. (1) and the exact running extremes.
    assert!(Params::new()
        .k(f64::INFINITY)
        .l(f64::INFINITY)
        .build::<f32, _>([0.0f32])
        .is_ok());
}

/// Value stability: exact outputs for a fixed input, so an unintended change of the
/// arithmetic shows. libm is used on every target, so these hold everywhere.
#[test]
fn value_stability() {
    let mut outputs = Vec::new();
    for f in [
        Forgetting::Power { gamma: 0.9 },
        Forgetting::Discount { gamma: 0.9 },
    ] {
        let mut a = Params::new()
            .forgetting(f)
            .build::<f64, _>([0.0f64])
            .unwrap();
        for t in 0..1000 {
            let (s, r) = sweep(t);
            a.update(&[s], r).unwrap();
        }
        outputs.push(all_outputs(&a).map(f64::to_bits));
    }
    let pinned: [[u64; 6]; 2] = PINNED;
    assert_eq!(
        outputs,
        pinned,
        "{:?}",
        outputs
            .iter()
            .map(|o| o.map(f64::from_bits))
            .collect::<Vec<_>>()
    );
}

// Power: [239.652…, 238.372…, 425.139…, 228.794…, 410.589…, 218.960…];
// Discount: [75.331…, 201.617…, 424.870…, 75.129…, 463.320…, 36.817…].
const PINNED: [[u64; 6]; 2] = [
    [
        4642636036054630055,
        4642591001309926958,
        4646186741714827106,
        4642254019733983206,
        4645930786530113468,
        4641907993865576346,
    ],
    [
        4635001387362111074,
        4641297813859427640,
        4646182025014238931,
        4634987182253505728,
        4646858437426708938,
        4630378416970102319,
    ],
];
