//! One l per column, parameters in units of the data's spread, and effective sample sizes.

use anticipate::{Anticipator, Forgetting, Output, Params, ScaleFree};
use proptest::prelude::*;

/// A walk over two columns of different units with a reward near one end of each.
fn log(t: usize) -> ([f64; 2], f64) {
    let x = 250.0 + 200.0 * (t as f64 * 0.013).sin();
    let v = 3.0 * (t as f64 * 0.031).cos();
    let r = (-((x - 425.0) / 25.0).powi(2)).exp() + 0.5 * (-((v + 2.5) / 0.4).powi(2)).exp();
    ([x, v], r)
}

#[test]
fn one_l_per_column_of_equal_values_is_the_paper_learner_bit_for_bit() {
    let mut paper = Params::new().build::<f64, _>([0.0; 2]).unwrap();
    let mut columns = Params::new()
        .build_per_column::<f64, _>([0.0; 2], &[0.1, 0.1])
        .unwrap();
    for t in 0..3000 {
        let (s, r) = log(t);
        paper.update(&s, r).unwrap();
        columns.update(&s, r).unwrap();
        assert_eq!(paper.outputs(), columns.outputs(), "t = {t}");
    }
}

#[test]
fn each_column_gets_its_own_l() {
    // Column 1 with the l of column 0 would be nearly a plain mean (l·range = 0.6); with its
    // own (l·range = 50) its maximum is near the top of the mean's trajectory, as column 0's.
    let mut one = Params::new().build::<f64, _>([0.0; 2]).unwrap();
    let mut own = Params::new()
        .build_per_column::<f64, _>([0.0; 2], &[0.1, 50.0 / 6.0])
        .unwrap();
    let mut top = [f64::NEG_INFINITY; 2];
    for t in 0..5000 {
        let (s, r) = log(t);
        one.update(&s, r).unwrap();
        own.update(&s, r).unwrap();
        top[1] = top[1].max(own.desired()[1]);
    }
    assert!(own.desired_max()[1] > one.desired_max()[1]);
    assert!(
        (top[1] - own.desired_max()[1]).abs() < 0.2 * 6.0,
        "max of the mean's v {} vs its extreme {}",
        top[1],
        own.desired_max()[1]
    );
    assert_eq!(own.l_of(1), Some(50.0 / 6.0));
    assert_eq!(own.l_of(2), None);
    assert!(own.is_per_column() && !one.is_per_column());
}

#[test]
fn per_column_l_is_checked() {
    let e = |l: &[f64]| {
        Params::new()
            .build_per_column::<f64, _>([0.0; 2], l)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(e(&[0.1]), "sensation has 1 components, the learner 2");
    assert_eq!(
        e(&[0.1, -1.0]),
        "invalid parameter l = -1: expected a number > 0 (+∞ allowed)"
    );
    assert!(e(&[f64::NAN, 1.0]).starts_with("invalid parameter l = NaN"));
}

#[cfg(feature = "serde")]
#[test]
fn per_column_l_survives_a_snapshot_bit_for_bit() {
    let mut a = Params::new()
        .build_per_column::<f64, _>(vec![0.0; 2], &[0.1, 8.0])
        .unwrap();
    for t in 0..700 {
        let (s, r) = log(t);
        a.update(&s, r).unwrap();
    }
    let text = serde_json::to_string(&a).unwrap();
    let mut b: Anticipator<f64, Vec<f64>> = serde_json::from_str(&text).unwrap();
    assert_eq!(a, b);
    assert_eq!(b.l_of(1), Some(8.0));
    for t in 700..1500 {
        let (s, r) = log(t);
        a.update(&s, r).unwrap();
        b.update(&s, r).unwrap();
    }
    assert_eq!(a, b);
    // A bad l in the file is refused with its field.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["l_columns"][1] = serde_json::json!(-2.0);
    let m = serde_json::from_value::<Anticipator<f64, Vec<f64>>>(v)
        .unwrap_err()
        .to_string();
    assert_eq!(
        m,
        "snapshot field l_columns: invalid parameter l = -2: expected a number > 0 (+∞ allowed)"
    );
    // Of another length than the learner's: refused, not a panic (regression).
    for edited in [
        serde_json::json!([]),
        serde_json::json!([0.1]),
        serde_json::json!([0.1, 1.0, 2.0]),
    ] {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["l_columns"] = edited;
        let m = serde_json::from_value::<Anticipator<f64, Vec<f64>>>(v)
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("snapshot field l_columns has "), "{m}");
    }
}

#[test]
fn one_l_per_column_must_be_finite() {
    // A snapshot stores them as numbers.
    let m = Params::new()
        .build_per_column::<f64, _>([0.0; 2], &[0.1, f64::INFINITY])
        .unwrap_err()
        .to_string();
    assert_eq!(
        m,
        "invalid parameter l = inf: expected a finite number > 0 for one l per column"
    );
}

#[test]
fn scale_free_defaults_are_the_papers_parameters_in_its_units() {
    let p = ScaleFree::new().params(1.0, 500.0).unwrap();
    assert_eq!(p, Params::new());
    let mut paper = Params::new().build::<f64, _>([0.0; 2]).unwrap();
    let mut free = ScaleFree::new()
        .build::<f64, _>(1.0, &[500.0, 500.0], [0.0; 2])
        .unwrap();
    for t in 0..2000 {
        let (s, r) = log(t);
        paper.update(&s, r).unwrap();
        free.update(&s, r).unwrap();
    }
    assert_eq!(paper.outputs(), free.outputs());
}

#[test]
fn scale_free_refuses_spreads_that_are_not_spreads() {
    let f = ScaleFree::new();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let m = f.k(bad).unwrap_err().to_string();
        assert!(m.starts_with("invalid parameter reward_range = "), "{m}");
        let m = f
            .build::<f64, _>(1.0, &[1.0, bad], [0.0; 2])
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("invalid parameter range = "), "{m}");
    }
    let m = f.k_range(0.0).k(1.0).unwrap_err().to_string();
    assert!(m.starts_with("invalid parameter k_range = 0"), "{m}");
    let m = f.build::<f64, _>(1.0, &[1.0], [0.0; 2]).unwrap_err();
    assert_eq!(m.to_string(), "sensation has 1 components, the learner 2");
}

/// What two learners of rescaled data agree on: every output of `b` is `c_j` times `a`'s,
/// to within `tol` of the column's range.
fn assert_scaled(a: &Anticipator<f64, [f64; 2]>, b: &Anticipator<f64, [f64; 2]>, c: [f64; 2]) {
    for o in Output::ALL {
        for j in 0..2 {
            let (x, y) = (a.get(o)[j] * c[j], b.get(o)[j]);
            let range = [400.0, 6.0][j] * c[j];
            assert!(
                (x - y).abs() <= 1e-6 * range,
                "{o:?}[{j}]: {x} vs {y} (c = {c:?})"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Issue 11: rescaling a column by any factor in 1e-3…1e3 (or the reward) leaves what
    /// is learned the same up to that factor, when k and l are given in units of the spreads.
    #[test]
    fn rescaled_columns_and_reward_learn_the_same(
        ex in -3.0f64..3.0, ev in -3.0f64..3.0, er in -3.0f64..3.0,
    ) {
        let (cx, cv, cr) = (10f64.powf(ex), 10f64.powf(ev), 10f64.powf(er));
        let free = ScaleFree::new();
        let mut a = free.build::<f64, _>(1.5, &[400.0, 6.0], [0.0; 2]).unwrap();
        let mut b = free
            .build::<f64, _>(1.5 * cr, &[400.0 * cx, 6.0 * cv], [0.0; 2])
            .unwrap();
        for t in 0..4000 {
            let (s, r) = log(t);
            a.update(&s, r).unwrap();
            b.update(&[s[0] * cx, s[1] * cv], r * cr).unwrap();
        }
        assert_scaled(&a, &b, [cx, cv]);
    }
}

#[test]
fn rescaling_by_powers_of_two_is_exact() {
    let free = ScaleFree::new();
    let mut a = free.build::<f64, _>(1.5, &[400.0, 6.0], [0.0; 2]).unwrap();
    let (cx, cv, cr) = (1024.0, 1.0 / 512.0, 0.25);
    let mut b = free
        .build::<f64, _>(1.5 * cr, &[400.0 * cx, 6.0 * cv], [0.0; 2])
        .unwrap();
    for t in 0..4000 {
        let (s, r) = log(t);
        a.update(&s, r).unwrap();
        b.update(&[s[0] * cx, s[1] * cv], r * cr).unwrap();
    }
    for o in Output::ALL {
        assert_eq!(
            [a.get(o)[0] * cx, a.get(o)[1] * cv],
            [b.get(o)[0], b.get(o)[1]]
        );
    }
}

#[test]
fn effective_samples_of_equal_weights() {
    // Equal rewards and no forgetting: the mean of t samples rests on t of them.
    let mut a = Params::new()
        .forgetting(Forgetting::NONE)
        .build::<f64, _>([0.0])
        .unwrap();
    assert_eq!(a.effective_samples(Output::Desired, 0), None);
    for t in 1..=1000 {
        a.update(&[t as f64], 0.0).unwrap();
        let n = a.effective_samples(Output::Desired, 0).unwrap();
        assert!((n - t as f64).abs() < 1e-9 * t as f64, "{n} at {t}");
    }
    // Discount at equal weights: Σa = 1 with a_i ∝ γ^i, so 1/Σa² → (1 + γ)/(1 − γ) = 19.
    let mut d = Params::new().build::<f64, _>([0.0]).unwrap();
    for t in 0..2000 {
        d.update(&[t as f64], 0.0).unwrap();
    }
    let n = d.effective_samples(Output::Avoided, 0).unwrap();
    assert!((n - 19.0).abs() < 1e-9, "{n}");
    // One reward far above the rest: the desired sensation rests on about one row.
    let mut one = Params::new().build::<f64, _>([0.0]).unwrap();
    for t in 0..100 {
        one.update(&[t as f64], if t == 90 { 1.0 } else { 0.0 })
            .unwrap();
    }
    let n = one.effective_samples(Output::Desired, 0).unwrap();
    assert!((1.0..1.01).contains(&n), "{n}");
    // An extreme at l = ∞ is one point of the trajectory.
    let mut inf = Params::new()
        .l(f64::INFINITY)
        .build::<f64, _>([0.0])
        .unwrap();
    for t in 0..100 {
        inf.update(&[t as f64], 0.0).unwrap();
    }
    assert_eq!(inf.effective_samples(Output::DesiredMax, 0), Some(1.0));
    assert_eq!(inf.effective_samples(Output::DesiredMax, 1), None);
}
