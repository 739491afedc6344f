//! A `Spectrum` updates all its normalisers in one vectorised loop, in f64 with the crate's
//! own exp (`fast_exp::exp_neg`, within 1 ulp of libm's; issue 14). Here it is compared with
//! what it stands for, one `SoftmaxMean` per k, each with libm's exp, over long varied
//! inputs: four streams (one with durations over six decades), four rules, positive,
//! negative, zero and infinite k.
//!
//! The bound is 1e-12 relative to the size of the sensations averaged (the largest |S| of
//! the component so far), as for the paper's system (`shared_exps.rs`): every mean is a
//! convex combination of them. k = 0, k = ±∞ and the first sample compute no exp that
//! could differ and must be exact, and f32 (libm's exp) the same bits throughout.
//! `cargo test -p anticipate --test spectrum -- --nocapture` prints the largest difference.

mod common;

use anticipate::{Float, Forgetting, SoftmaxMean, Spectrum};
use common::{sample, Mix};

const KS: [f64; 15] = [
    f64::NEG_INFINITY,
    -1e4,
    -400.0,
    -40.0,
    -4.0,
    -0.5,
    -1e-3,
    0.0,
    1e-3,
    0.5,
    4.0,
    40.0,
    400.0,
    1e4,
    f64::INFINITY,
];

/// The largest difference between the spectrum and separate means, relative to the
/// largest |S| of the component so far (0 where it is the same bits), after checking what
/// must be exact.
fn compare<F: Float>(f: Forgetting, kind: usize, steps: usize) -> f64 {
    let mut spectrum = Spectrum::new(KS, f, [F::ZERO; 2]).unwrap();
    let mut separate = KS.map(|k| SoftmaxMean::new(k, f, [F::ZERO; 2]).unwrap());
    let mut rng = Mix(kind as u64 * 11 + 5);
    let exact_f32 = core::mem::size_of::<F>() == 4;
    let mut size = [0.0_f64; 2];
    let mut worst = 0.0_f64;
    for t in 0..steps {
        let (s, r, dt) = sample(kind, t, &mut rng);
        for (m, x) in size.iter_mut().zip(s) {
            *m = m.max(x.abs());
        }
        let s = s.map(F::from_f64);
        let (r, dt) = (F::from_f64(r), F::from_f64(dt));
        spectrum.update_dt(&s, r, dt).unwrap();
        for (i, m) in separate.iter_mut().enumerate() {
            m.update_dt(&s, r, dt).unwrap();
            let (got, want) = (spectrum.mean(i).unwrap(), m.mean());
            let k = KS[i];
            if exact_f32 || t == 0 || k == 0.0 || k.is_infinite() {
                assert_eq!(got, want, "k = {k} at t = {t}, {f:?}, stream {kind}");
                continue;
            }
            for ((&a, &b), size) in got.iter().zip(want).zip(size) {
                let (a, b) = (a.to_f64(), b.to_f64());
                assert!(a.is_finite(), "k = {k}: {a} at t = {t}");
                worst = worst.max((a - b).abs() / size);
            }
        }
    }
    assert_eq!(spectrum.samples(), steps as u64);
    worst
}

fn every_setting<F: Float>() -> f64 {
    let mut worst = 0.0_f64;
    for kind in 0..4 {
        for f in [
            Forgetting::Discount { gamma: 0.9 },
            Forgetting::Power { gamma: 0.9 },
            Forgetting::NONE,
            Forgetting::Discount { gamma: 0.999 },
        ] {
            worst = worst.max(compare::<F>(f, kind, 4000));
        }
    }
    // Long runs, where rounding has time to add up.
    for (kind, f) in [
        (0, Forgetting::Discount { gamma: 0.9 }),
        (3, Forgetting::Discount { gamma: 0.999 }),
        (2, Forgetting::Power { gamma: 0.9 }),
    ] {
        worst = worst.max(compare::<F>(f, kind, 200_000));
    }
    worst
}

#[test]
fn spectrum_is_separate_means_within_1e_12_relative_f64() {
    let worst = every_setting::<f64>();
    println!("f64, largest difference to separate means: {worst:.3e} of the largest |S|");
    assert!(worst <= 1e-12, "{worst:e}");
    // The exps differ somewhere: this test would see a change of that path.
    assert!(worst > 0.0);
}

#[test]
fn spectrum_is_separate_means_bit_for_bit_f32() {
    assert_eq!(every_setting::<f32>(), 0.0);
}

/// The exact cases on inputs where, in f64, no weight needs an exp that could differ: at
/// k = ±1e6 and ±∞ every weight is the lead's (1) or underflows (e^{−1e6} = 0, skipped), at
/// k = 0 every weight is dt. So the spectrum is the separate means bit for bit (the test this
/// file replaces asserted that for every k, which held in f64 only because its rewards were
/// 0 or 1), and at k = ∞ the tie of the best reward is averaged.
#[test]
fn exact_cases_of_a_spectrum() {
    let ks = [f64::NEG_INFINITY, -1e6, 0.0, 1e6, f64::INFINITY];
    let f = Forgetting::Discount { gamma: 0.8 };
    let samples = [(1.0, 0.0), (3.0, 1.0), (5.0, 1.0), (7.0, 0.0), (9.0, 0.5)];
    let mut spectrum = Spectrum::new(ks, f, [0.0; 1]).unwrap();
    let mut separate = ks.map(|k| SoftmaxMean::new(k, f, [0.0]).unwrap());
    for (t, &(s, r)) in samples.iter().enumerate() {
        let dt = 0.5 + t as f64;
        spectrum.update_dt(&[s], r, dt).unwrap();
        for m in &mut separate {
            m.update_dt(&[s], r, dt).unwrap();
        }
    }
    for (i, m) in separate.iter().enumerate() {
        assert_eq!(spectrum.mean(i).unwrap(), m.mean(), "k = {}", ks[i]);
    }
    let best = spectrum.mean(4).unwrap()[0];
    assert!(best > 3.0 && best < 5.0, "{best}");
    assert_eq!(spectrum.mean(ks.len()), None);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

    /// Random streams, k and rules (a cold check of the vectorised loop): every mean stays
    /// finite and within the bound of separate means.
    #[test]
    fn random_streams_stay_within_the_bound(
        samples in proptest::collection::vec(
            (-1e6..1e6f64, -50.0..50.0f64, proptest::prop_oneof![1e-9..1e-3f64, 0.1..10.0f64, 1e3..1e9f64]),
            1..300,
        ),
        ks in proptest::collection::vec(-1e4..1e4f64, 8),
        gamma in 0.01..1.0f64,
        power in proptest::bool::ANY,
    ) {
        let f = if power { Forgetting::Power { gamma } } else { Forgetting::Discount { gamma } };
        let ks: [f64; 8] = ks.try_into().unwrap();
        let mut spectrum = Spectrum::new(ks, f, [0.0f64; 1]).unwrap();
        let mut separate = ks.map(|k| SoftmaxMean::new(k, f, [0.0f64; 1]).unwrap());
        let mut size = 0.0f64;
        for &(s, r, dt) in &samples {
            size = size.max(s.abs());
            spectrum.update_dt(&[s], r, dt).unwrap();
            for (i, m) in separate.iter_mut().enumerate() {
                m.update_dt(&[s], r, dt).unwrap();
                let (got, want) = (spectrum.mean(i).unwrap()[0], m.mean()[0]);
                proptest::prop_assert!(got.is_finite());
                proptest::prop_assert!(
                    (got - want).abs() <= 1e-12 * size.max(f64::MIN_POSITIVE),
                    "k = {}: {got} against {want}", ks[i]
                );
            }
        }
    }
}
