//! `serde` feature: a learner restored from a snapshot continues bit-identically.
#![cfg(feature = "serde")]

use anticipate::{Anticipator, Forgetting, Params};

fn sweep(t: usize) -> (f64, f64) {
    let phase = (t * 7 + 100) % 1000;
    let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
    (
        s,
        if (s - 75.0).abs() < 10.0 || (s - 425.0).abs() < 10.0 {
            1.0
        } else {
            0.1
        },
    )
}

fn check<F: anticipate::Float + serde::Serialize + serde::de::DeserializeOwned>(
    k: f64,
    f: Forgetting,
    cast: fn(f64) -> F,
) {
    let mut whole = Params::new()
        .k(k)
        .l(f64::INFINITY)
        .forgetting(f)
        .build::<F, _>(vec![cast(0.0); 3])
        .unwrap();
    let mut first = whole.clone();
    for t in 0..1500 {
        let (s, r) = sweep(t);
        let x = [cast(s), cast(-s), cast(0.5 * s)];
        whole.update_dt(&x, cast(r), cast(0.5)).unwrap();
        if t < 700 {
            first.update_dt(&x, cast(r), cast(0.5)).unwrap();
        }
    }
    let json = serde_json::to_string(&first).unwrap();
    let mut resumed: Anticipator<F, Vec<F>> = serde_json::from_str(&json).unwrap();
    assert_eq!(resumed, first);
    for t in 700..1500 {
        let (s, r) = sweep(t);
        resumed
            .update_dt(&[cast(s), cast(-s), cast(0.5 * s)], cast(r), cast(0.5))
            .unwrap();
    }
    assert_eq!(resumed, whole, "k = {k}, {f:?}");
}

#[test]
fn restored_learner_continues_bit_identically() {
    for f in [
        Forgetting::Power { gamma: 0.9 },
        Forgetting::Discount { gamma: 0.9 },
    ] {
        for k in [400.0, f64::INFINITY] {
            check::<f64>(k, f, |v| v);
            check::<f32>(k, f, |v| v as f32);
        }
    }
}

#[test]
fn infinite_scales_survive_json() {
    let a = Params::new()
        .k(f64::INFINITY)
        .build::<f64, _>(vec![0.0])
        .unwrap();
    let json = serde_json::to_string(&a).unwrap();
    assert!(
        json.contains("PlusInfinity") && json.contains("MinusInfinity"),
        "{json}"
    );
    let b: Anticipator<f64, Vec<f64>> = serde_json::from_str(&json).unwrap();
    assert_eq!(a, b);
}

#[test]
fn tampered_snapshots_are_detected() {
    let mut a = Params::new().build::<f64, _>(vec![0.0, 0.0]).unwrap();
    for t in 0..50 {
        let (s, r) = sweep(t);
        a.update(&[s, -s], r).unwrap();
    }
    assert!(a.is_consistent());
    let json = serde_json::to_string(&a).unwrap();
    // A negative mass, a mean of the wrong dimension, a sample count out of step.
    let mass = json.find("\"mass\":").unwrap() + "\"mass\":".len();
    let negative = format!("{}-{}", &json[..mass], &json[mass..]);
    let b: Anticipator<f64, Vec<f64>> = serde_json::from_str(&negative).unwrap();
    assert!(!b.is_consistent());
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["avoided"]["mean"] = serde_json::json!([1.0]);
    let c: Anticipator<f64, Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    assert!(!c.is_consistent());
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["desired_max"]["samples"] = serde_json::json!(7);
    let d: Anticipator<f64, Vec<f64>> = serde_json::from_value(v).unwrap();
    assert!(!d.is_consistent());
}

/// A spectrum of 64 k (more than serde's arrays of 32), with infinite k among them.
#[test]
fn spectrum_of_64_restores_bit_identically() {
    use anticipate::Spectrum;
    let mut ks = [0.0; 64];
    for (i, k) in ks.iter_mut().enumerate() {
        *k = -400.0 + 800.0 * i as f64 / 63.0;
    }
    ks[0] = f64::NEG_INFINITY;
    ks[63] = f64::INFINITY;
    let mut whole = Spectrum::new(ks, Forgetting::Discount { gamma: 0.9 }, [0.0f32; 2]).unwrap();
    let mut first = whole.clone();
    for t in 0..600 {
        let (s, r) = sweep(t);
        whole.update(&[s as f32, 1.0], r as f32).unwrap();
        if t < 300 {
            first.update(&[s as f32, 1.0], r as f32).unwrap();
        }
    }
    let json = serde_json::to_string(&first).unwrap();
    let mut resumed: Spectrum<f32, [f32; 2], 64> = serde_json::from_str(&json).unwrap();
    assert_eq!(resumed, first);
    for t in 300..600 {
        let (s, r) = sweep(t);
        resumed.update(&[s as f32, 1.0], r as f32).unwrap();
    }
    assert_eq!(resumed, whole);
    // A wrong length is an error, not a panic.
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let mut short = v.clone();
    short["means"].as_array_mut().unwrap().pop();
    assert!(serde_json::from_value::<Spectrum<f32, [f32; 2], 64>>(short).is_err());
    let mut long = v;
    let extra = long["means"][0].clone();
    long["means"].as_array_mut().unwrap().push(extra);
    assert!(serde_json::from_value::<Spectrum<f32, [f32; 2], 64>>(long).is_err());
}
