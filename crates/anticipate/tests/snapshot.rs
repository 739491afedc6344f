//! `serde` feature: a learner restored from a snapshot continues bit-identically; a
//! snapshot that no learner could have written is refused, with a message naming the field
//! (one test per field); the format is pinned; the format before versions is refused.
#![cfg(feature = "serde")]

use anticipate::{Anticipator, ExtremumMemory, Forgetting, Output, Params, SoftmaxMean, Spectrum};
use serde_json::{json, Value};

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

/// An `Anticipator` stores only +k and +l (its −k and −l are rebuilt); a bare mean stores
/// its own scale, which may be −∞.
#[test]
fn infinite_scales_survive_json() {
    let a = Params::new()
        .k(f64::INFINITY)
        .build::<f64, _>(vec![0.0])
        .unwrap();
    let json = serde_json::to_string(&a).unwrap();
    assert!(json.contains("PlusInfinity"), "{json}");
    let b: Anticipator<f64, Vec<f64>> = serde_json::from_str(&json).unwrap();
    assert_eq!(a, b);
    let mut worst = SoftmaxMean::new(f64::NEG_INFINITY, Forgetting::NONE, [0.0]).unwrap();
    worst.update(&[1.0], 2.0).unwrap();
    let json = serde_json::to_string(&worst).unwrap();
    assert!(json.contains("MinusInfinity"), "{json}");
    let back: SoftmaxMean<f64, [f64; 1]> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, worst);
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

#[test]
fn bare_mean_and_extremum_memory_restore_bit_identically() {
    let f = Forgetting::Discount { gamma: 0.8 };
    let mut mean = SoftmaxMean::new(-40.0, f, [0.0f32; 2]).unwrap();
    let mut extreme = ExtremumMemory::new(f64::NEG_INFINITY, vec![0.0; 2]).unwrap();
    let (mut mean_whole, mut extreme_whole) = (mean.clone(), extreme.clone());
    for t in 0..400 {
        let (s, r) = sweep(t);
        let dt = 0.25 + (t % 4) as f64 * 0.5;
        mean_whole
            .update_dt(&[s as f32, 1.0], r as f32, dt as f32)
            .unwrap();
        extreme_whole.update_dt(&[s, -s], dt).unwrap();
        if t == 200 {
            mean = serde_json::from_str(&serde_json::to_string(&mean_whole).unwrap()).unwrap();
            extreme =
                serde_json::from_str(&serde_json::to_string(&extreme_whole).unwrap()).unwrap();
            assert_eq!((&mean, &extreme), (&mean_whole, &extreme_whole));
        } else if t > 200 {
            mean.update_dt(&[s as f32, 1.0], r as f32, dt as f32)
                .unwrap();
            extreme.update_dt(&[s, -s], dt).unwrap();
        }
    }
    assert_eq!(mean, mean_whole);
    assert_eq!(extreme, extreme_whole);
}

/// The format, written out: parameters as given, then the running state of each part.
/// A change here is a change of format, and needs a new `version`.
#[test]
fn the_format_is_pinned() {
    let mut a = Params::new()
        .k(2.0)
        .l(f64::INFINITY)
        .forgetting(Forgetting::Power { gamma: 0.5 })
        .build::<f64, _>([0.0])
        .unwrap();
    a.update(&[1.0], 0.0).unwrap();
    a.update(&[3.0], 0.5).unwrap();
    // Concentration Σ a_i² of a mean of two samples whose second came in at rate η.
    let concentration = |eta: f64| (1.0 - eta) * (1.0 - eta) + eta * eta;
    let state = |lead: f64, mass: f64, mean: f64, eta: f64| {
        json!({"lead": lead, "mass": mass, "mean": [mean], "samples": 2,
               "concentration": concentration(eta)})
    };
    // At l = ±∞ the second point either replaces the extreme (η = 1) or weighs 0: Σ a² = 1.
    let extreme = |v: f64| {
        json!({"leads": [v], "masses": [1.0], "values": [v], "samples": 2,
               "concentrations": [1.0]})
    };
    let e = std::f64::consts::E;
    let desired_eta = (e / (1.0 + e)).sqrt();
    let avoided_eta = (1.0 / (e + 1.0)).sqrt();
    let desired = 1.0 + desired_eta * 2.0;
    let avoided = 1.0 + avoided_eta * 2.0;
    assert_eq!(
        serde_json::to_value(&a).unwrap(),
        json!({
            "version": 2,
            "params": {"k": {"Finite": 2.0}, "l": "PlusInfinity", "forgetting": {"Power": {"gamma": 0.5}}},
            "desired": state(0.5, 1.0 + 1.0 / e, desired, desired_eta),
            "avoided": state(0.0, 1.0 + 1.0 / e, avoided, avoided_eta),
            "desired_max": extreme(desired),
            "desired_min": extreme(1.0),
            "avoided_max": extreme(avoided),
            "avoided_min": extreme(1.0),
        })
    );
}

/// Written by this crate before snapshots had a version (commit b386b7d): 300 updates of
/// [`sweep`] with dt cycling 0.5, 0.75, 1; each learner's `serde_json::to_string_pretty`.
/// That format stored derived values (each part's scale and rule, ln γ, the decay memo) and
/// trusted them; it is refused, not read.
#[test]
fn the_format_before_versions_is_refused() {
    let fixture = |name: &str| {
        let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(path).unwrap()
    };
    let refused = [
        serde_json::from_str::<Anticipator<f64, Vec<f64>>>(&fixture("anticipator-format0.json"))
            .map(|_| ()),
        serde_json::from_str::<SoftmaxMean<f64, Vec<f64>>>(&fixture("softmax-mean-format0.json"))
            .map(|_| ()),
        serde_json::from_str::<ExtremumMemory<f64, Vec<f64>>>(&fixture(
            "extremum-memory-format0.json",
        ))
        .map(|_| ()),
        serde_json::from_str::<Spectrum<f64, Vec<f64>, 3>>(&fixture("spectrum-format0.json"))
            .map(|_| ()),
    ];
    for result in refused {
        let message = result.unwrap_err().to_string();
        assert!(message.starts_with("missing field `version`"), "{message}");
    }
    // And an explicit other version is refused by number.
    let mut v: Value =
        serde_json::to_value(Params::new().build::<f64, _>(vec![0.0]).unwrap()).unwrap();
    v["version"] = json!(3);
    assert_eq!(
        refused_with(v),
        format!(
            "snapshot format version 3: anticipate {} reads versions 1 to 2",
            env!("CARGO_PKG_VERSION")
        )
    );
}

/// Version 1 had no concentrations: it is read, its effective sample sizes are unknown, and
/// it goes on learning exactly as the learner it was saved from (the means and extremes
/// never depended on the concentration).
#[test]
fn version_1_is_read_with_unknown_effective_samples() {
    let (mut a, mut v) = learned();
    v["version"] = json!(1);
    for part in ["desired", "avoided"] {
        v[part].as_object_mut().unwrap().remove("concentration");
    }
    for part in ["desired_max", "desired_min", "avoided_max", "avoided_min"] {
        v[part].as_object_mut().unwrap().remove("concentrations");
    }
    let mut b: Anticipator<f64, Vec<f64>> = serde_json::from_value(v).unwrap();
    assert!(a.effective_samples(Output::Desired, 0).is_some());
    for o in Output::ALL {
        assert_eq!(b.effective_samples(o, 0), None, "{o:?}");
    }
    for t in 50..120 {
        let (s, r) = sweep(t);
        a.update(&[s, -s], r).unwrap();
        b.update(&[s, -s], r).unwrap();
        assert_eq!(a.outputs(), b.outputs());
    }
    // Written again, it stays without concentrations rather than inventing them.
    let again = serde_json::to_value(&b).unwrap();
    assert!(again["desired"].get("concentration").is_none());
    assert!(again["desired_max"].get("concentrations").is_none());
}

/// A learner of 2 components after 50 samples of the sweep, and its snapshot.
fn learned() -> (Anticipator<f64, Vec<f64>>, Value) {
    let mut a = Params::new().build::<f64, _>(vec![0.0, 0.0]).unwrap();
    for t in 0..50 {
        let (s, r) = sweep(t);
        a.update(&[s, -s], r).unwrap();
    }
    let v = serde_json::to_value(&a).unwrap();
    (a, v)
}

fn refused_with(v: Value) -> String {
    serde_json::from_value::<Anticipator<f64, Vec<f64>>>(v)
        .unwrap_err()
        .to_string()
}

/// The snapshot of [`learned`] with one edit.
fn edited(edit: impl FnOnce(&mut Value)) -> String {
    let (_, mut v) = learned();
    edit(&mut v);
    refused_with(v)
}

#[test]
fn the_unedited_snapshot_is_read() {
    let (a, v) = learned();
    let b: Anticipator<f64, Vec<f64>> = serde_json::from_value(v).unwrap();
    assert_eq!(a, b);
}

/// What the format before versions stored and trusted (each part's scale and rule, ln γ)
/// is not read at all: added to a snapshot, it changes nothing.
#[test]
fn derived_values_are_not_read() {
    let (a, mut v) = learned();
    v["desired"]["scale"] = json!({"Finite": 5.0});
    v["desired"]["rule"] = json!({"Discount": {"gamma": 0.5, "ln_gamma": 3.0}});
    v["desired_max"]["scale"] = json!({"Finite": -1.0});
    v["decay_memo"] = json!([0.5, 0.1]);
    let b: Anticipator<f64, Vec<f64>> = serde_json::from_value(v).unwrap();
    assert_eq!(a, b);
}

#[test]
fn refuses_params_k_out_of_range() {
    let m = edited(|v| v["params"]["k"] = json!({"Finite": -400.0}));
    assert_eq!(
        m,
        "snapshot field params: invalid parameter k = -400: expected a number > 0 (+∞ allowed)"
    );
}

#[test]
fn refuses_params_l_out_of_range() {
    let m = edited(|v| v["params"]["l"] = json!({"Finite": 0.0}));
    assert_eq!(
        m,
        "snapshot field params: invalid parameter l = 0: expected a number > 0 (+∞ allowed)"
    );
}

#[test]
fn refuses_params_gamma_out_of_range() {
    let m = edited(|v| v["params"]["forgetting"] = json!({"Discount": {"gamma": 1.5}}));
    assert_eq!(
        m,
        "snapshot field params: invalid parameter gamma = 1.5: expected a number in (0, 1]"
    );
}

#[test]
fn refuses_a_negative_mass() {
    let m = edited(|v| v["desired"]["mass"] = json!(-0.5));
    assert_eq!(
        m,
        "snapshot field desired.mass = -0.5: expected a finite number > 0"
    );
}

#[test]
fn refuses_a_zero_mass_at_a_finite_scale() {
    let m = edited(|v| v["avoided"]["mass"] = json!(0.0));
    assert_eq!(
        m,
        "snapshot field avoided.mass = 0: expected a finite number > 0"
    );
}

#[test]
fn refuses_a_negative_extremum_mass() {
    let m = edited(|v| v["desired_max"]["masses"][1] = json!(-2.0));
    assert_eq!(
        m,
        "snapshot field desired_max.masses[1] = -2: expected a finite number > 0"
    );
}

#[test]
fn refuses_a_mean_of_another_dimension() {
    let m = edited(|v| v["avoided"]["mean"] = json!([1.0]));
    assert_eq!(
        m,
        "snapshot field avoided.mean has 1 components, desired.mean 2: every part of a \
         learner has one dimension and learns every sample"
    );
}

#[test]
fn refuses_extremes_of_another_dimension() {
    let m = edited(|v| {
        for field in ["leads", "masses", "values", "concentrations"] {
            v["avoided_min"][field]
                .as_array_mut()
                .unwrap()
                .push(json!(1.0));
        }
    });
    assert!(
        m.starts_with("snapshot field avoided_min.values has 3 components, desired.mean 2"),
        "{m}"
    );
}

#[test]
fn refuses_extremum_leads_of_another_length() {
    let m = edited(|v| v["desired_min"]["leads"] = json!([1.0, 2.0, 3.0]));
    assert!(
        m.starts_with("snapshot field desired_min.leads has 3 components, desired_min.values 2"),
        "{m}"
    );
}

#[test]
fn refuses_extremum_samples_out_of_step() {
    let m = edited(|v| v["desired_max"]["samples"] = json!(7));
    assert!(
        m.starts_with("snapshot field desired_max.samples has 7 samples, desired.samples 50"),
        "{m}"
    );
}

#[test]
fn refuses_mean_samples_out_of_step() {
    let m = edited(|v| v["avoided"]["samples"] = json!(51));
    assert!(
        m.starts_with("snapshot field avoided.samples has 51 samples, desired.samples 50"),
        "{m}"
    );
}
/// A learner before any sample, and its snapshot (which is read back).
fn fresh() -> Value {
    let fresh = Params::new().build::<f64, _>(vec![0.0, 0.0]).unwrap();
    let v = serde_json::to_value(&fresh).unwrap();
    assert_eq!(
        serde_json::from_value::<Anticipator<f64, Vec<f64>>>(v.clone()).unwrap(),
        fresh
    );
    v
}

#[test]
fn refuses_a_lead_before_any_sample() {
    let mut v = fresh();
    v["desired"]["lead"] = json!(3.0);
    assert_eq!(
        refused_with(v),
        "snapshot field desired.lead = 3: expected 0 before any sample"
    );
}

#[test]
fn refuses_an_extremum_mass_before_any_sample() {
    let mut v = fresh();
    v["avoided_max"]["masses"][0] = json!(1.0);
    assert_eq!(
        refused_with(v),
        "snapshot field avoided_max.masses[0] = 1: expected 0 before any sample"
    );
}
#[test]
fn refuses_a_bare_mean_with_gamma_out_of_range() {
    let m = SoftmaxMean::new(4.0, Forgetting::NONE, [0.0]).unwrap();
    let mut v = serde_json::to_value(&m).unwrap();
    v["forgetting"] = json!({"Power": {"gamma": 0.0}});
    let e = serde_json::from_value::<SoftmaxMean<f64, [f64; 1]>>(v).unwrap_err();
    assert_eq!(
        e.to_string(),
        "snapshot field forgetting: invalid parameter gamma = 0: expected a number in (0, 1]"
    );
}

#[test]
fn refuses_a_bare_extremum_memory_of_zero_l() {
    let m = ExtremumMemory::new(1.0, [0.0]).unwrap();
    let mut v = serde_json::to_value(&m).unwrap();
    v["scale"] = json!({"Finite": 0.0});
    let e = serde_json::from_value::<ExtremumMemory<f64, [f64; 1]>>(v).unwrap_err();
    assert_eq!(
        e.to_string(),
        "snapshot field scale: invalid parameter l = 0: expected a number ≠ 0 (> 0 for maxima, < 0 for minima)"
    );
}

/// A spectrum of three k after 20 samples, and its snapshot.
fn spectrum() -> Value {
    let mut s = Spectrum::new([-4.0, 0.0, 4.0], Forgetting::NONE, vec![0.0]).unwrap();
    for t in 0..20 {
        let (x, r) = sweep(t);
        s.update(&[x], r).unwrap();
    }
    serde_json::to_value(&s).unwrap()
}

fn spectrum_refused_with(v: Value) -> String {
    serde_json::from_value::<Spectrum<f64, Vec<f64>, 3>>(v)
        .unwrap_err()
        .to_string()
}

/// The spectrum's means are named by index, and all must agree with the first.
#[test]
fn refuses_a_spectrum_mean_out_of_step() {
    let mut v = spectrum();
    v["means"][2]["samples"] = json!(3);
    let m = spectrum_refused_with(v);
    assert!(
        m.starts_with("snapshot field means[2].samples has 3 samples, means[0].samples 20"),
        "{m}"
    );
}

#[test]
fn refuses_a_negative_mass_in_a_spectrum() {
    let mut v = spectrum();
    v["means"][1]["mass"] = json!(-1.0);
    assert_eq!(
        spectrum_refused_with(v),
        "snapshot field means[1].mass = -1: expected a finite number > 0"
    );
}
/// At k = +∞ every sample worse than the best weighs exactly 0, so under `Discount` the
/// normaliser's mass decays to 0: a state updates produce, and one a snapshot restores.
#[test]
fn a_mass_decayed_to_zero_at_infinite_k_is_restored() {
    let f = Forgetting::Discount { gamma: 0.5 };
    let mut m = SoftmaxMean::new(f64::INFINITY, f, [0.0]).unwrap();
    m.update(&[7.0], 1.0).unwrap();
    for _ in 0..1200 {
        m.update(&[1.0], 0.0).unwrap();
    }
    let v = serde_json::to_value(&m).unwrap();
    assert_eq!(v["state"]["mass"], json!(0.0), "{v}");
    let back: SoftmaxMean<f64, [f64; 1]> = serde_json::from_value(v).unwrap();
    assert_eq!(back, m);
}

/// The count is kept saturating, so a snapshot at the largest count still updates.
#[test]
fn the_largest_sample_count_is_restored_and_updates() {
    let (_, mut v) = learned();
    for part in [
        "desired",
        "avoided",
        "desired_max",
        "desired_min",
        "avoided_max",
        "avoided_min",
    ] {
        v[part]["samples"] = json!(u64::MAX);
    }
    let mut a: Anticipator<f64, Vec<f64>> = serde_json::from_value(v).unwrap();
    a.update(&[1.0, 2.0], 0.0).unwrap();
    assert_eq!(a.samples(), u64::MAX);
}
