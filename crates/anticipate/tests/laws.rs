//! The laws the paper states, as property tests, and the agreement with the direct formulas.

use anticipate::naive::{NaiveExtremum, NaiveMean};
use anticipate::{ExtremumMemory, Forgetting, Params, SoftmaxMean};
use proptest::prelude::*;

const DISCOUNT: Forgetting = Forgetting::Discount { gamma: 0.9 };

fn run(scale: f64, f: Forgetting, xs: &[f64], keys: &[f64]) -> SoftmaxMean<f64, [f64; 1]> {
    let mut m = SoftmaxMean::new(scale, f, [0.0]).unwrap();
    for (&x, &key) in xs.iter().zip(keys) {
        m.update(&[x], key).unwrap();
    }
    m
}

/// Eq. (4) in batch form, computed stably (shift by the max score) in the test itself.
fn batch_eq4(k: f64, xs: &[f64], rs: &[f64]) -> f64 {
    let top = rs.iter().map(|r| k * r).fold(f64::NEG_INFINITY, f64::max);
    let (mut num, mut den) = (0.0, 0.0);
    for (&x, &r) in xs.iter().zip(rs) {
        let w = (k * r - top).exp();
        num += w * x;
        den += w;
    }
    num / den
}

/// Eq. (7) in batch form, `Σ dt_i·e^{l·m_i}·m_i / Σ dt_i·e^{l·m_i}`, computed stably (shift
/// by the max score) in the test itself.
fn batch_eq7(l: f64, ms: &[f64], dts: &[f64]) -> f64 {
    let top = ms.iter().map(|m| l * m).fold(f64::NEG_INFINITY, f64::max);
    let (mut num, mut den) = (0.0, 0.0);
    for (&m, &dt) in ms.iter().zip(dts) {
        let w = dt * (l * m - top).exp();
        num += w * m;
        den += w;
    }
    num / den
}

fn close(a: f64, b: f64, tol: f64, scale: f64) -> bool {
    (a - b).abs() <= tol * scale.max(a.abs()).max(b.abs()).max(1.0)
}

fn samples() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-500.0..500.0f64, -3.0..3.0f64), 1..80)
}

fn forgetting() -> impl Strategy<Value = Forgetting> {
    (0.05..=1.0f64, any::<bool>()).prop_map(|(gamma, p)| {
        if p {
            Forgetting::Power { gamma }
        } else {
            Forgetting::Discount { gamma }
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eq. (5): adding a constant to every reward changes nothing, for both rules.
    #[test]
    fn shift_invariance_in_reward(s in samples(), c in -50.0..50.0f64, k in -400.0..400.0f64, f in forgetting()) {
        let (xs, rs): (Vec<f64>, Vec<f64>) = s.into_iter().unzip();
        let shifted: Vec<f64> = rs.iter().map(|r| r + c).collect();
        let a = run(k, f, &xs, &rs).mean()[0];
        let b = run(k, f, &xs, &shifted).mean()[0];
        // Rounding of r + c before multiplying by k: relative error ~ k·|c|·ε in the weights.
        prop_assert!(close(a, b, 1e-9, 500.0), "{a} vs {b}");
    }

    /// Eqs. (2)–(3): k = 0 is the arithmetic mean.
    #[test]
    fn zero_k_is_arithmetic_mean(s in samples()) {
        let (xs, rs): (Vec<f64>, Vec<f64>) = s.into_iter().unzip();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        prop_assert!(close(run(0.0, Forgetting::NONE, &xs, &rs).mean()[0], mean, 1e-12, 500.0));
    }

    /// Eq. (1): k = ±∞ (and very large k) gives S at the argmax/argmin of r.
    #[test]
    fn infinite_k_is_argmax(xs in prop::collection::vec(-500.0..500.0f64, 1..60), f in forgetting()) {
        // Distinct rewards (ties average, see the crate docs).
        let rs: Vec<f64> = (0..xs.len()).map(|i| ((i * 7919) % 61) as f64 * 0.5).collect();
        let imax = (0..rs.len()).max_by(|&a, &b| rs[a].total_cmp(&rs[b])).unwrap();
        let imin = (0..rs.len()).min_by(|&a, &b| rs[a].total_cmp(&rs[b])).unwrap();
        prop_assert_eq!(run(f64::INFINITY, f, &xs, &rs).mean()[0], xs[imax]);
        prop_assert_eq!(run(f64::NEG_INFINITY, f, &xs, &rs).mean()[0], xs[imin]);
        // Weights e^{1e6·0.5} apart: the others weigh below e^{−5e5}, i.e. exactly nothing.
        prop_assert!(close(run(1e6, f, &xs, &rs).mean()[0], xs[imax], 1e-12, 500.0));
        prop_assert!(close(run(-1e6, f, &xs, &rs).mean()[0], xs[imin], 1e-12, 500.0));
    }

    /// γ = 1: the batch closed form of eq. (4), whatever the order of the samples.
    #[test]
    fn no_forgetting_is_batch_eq4(s in samples(), k in -400.0..400.0f64, seed in any::<u64>()) {
        let (xs, rs): (Vec<f64>, Vec<f64>) = s.iter().cloned().unzip();
        let expected = batch_eq4(k, &xs, &rs);
        for f in [Forgetting::Power { gamma: 1.0 }, Forgetting::Discount { gamma: 1.0 }] {
            prop_assert!(close(run(k, f, &xs, &rs).mean()[0], expected, 1e-10, 500.0));
        }
        // A permutation (Fisher–Yates from the seed).
        let mut p = s.clone();
        let mut state = seed | 1;
        for i in (1..p.len()).rev() {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            p.swap(i, (state % (i as u64 + 1)) as usize);
        }
        let (px, pr): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
        prop_assert!(close(run(k, Forgetting::NONE, &px, &pr).mean()[0], expected, 1e-10, 500.0));
    }

    /// Every mean stays within the observed [min, max] of each component, and every extreme
    /// within the range of the mean it tracks; S → S + c shifts every result by c.
    #[test]
    fn bounds_and_translation(
        s in prop::collection::vec((-500.0..500.0f64, -500.0..500.0f64, -3.0..3.0f64), 1..80),
        c in -1000.0..1000.0f64,
        k in 0.0..1000.0f64,
        l in 0.001..10.0f64,
        f in forgetting(),
    ) {
        let build = || Params::new().k(k.max(1e-9)).l(l).forgetting(f).build::<f64, _>([0.0; 2]).unwrap();
        let (mut a, mut b) = (build(), build());
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut mlo = [[f64::INFINITY; 2]; 2];
        let mut mhi = [[f64::NEG_INFINITY; 2]; 2];
        for &(x0, x1, r) in &s {
            a.update(&[x0, x1], r).unwrap();
            b.update(&[x0 + c, x1 + c], r).unwrap();
            for j in 0..2 {
                lo[j] = lo[j].min([x0, x1][j]);
                hi[j] = hi[j].max([x0, x1][j]);
                for (m, mean) in [a.desired(), a.avoided()].into_iter().enumerate() {
                    prop_assert!(mean[j] >= lo[j] && mean[j] <= hi[j]);
                    mlo[m][j] = mlo[m][j].min(mean[j]);
                    mhi[m][j] = mhi[m][j].max(mean[j]);
                }
                for (m, ext) in [a.desired_max(), a.desired_min(), a.avoided_max(), a.avoided_min()].into_iter().enumerate() {
                    prop_assert!(ext[j] >= mlo[m / 2][j] && ext[j] <= mhi[m / 2][j]);
                }
            }
        }
        let pairs = [
            (a.desired(), b.desired()), (a.avoided(), b.avoided()),
            (a.desired_max(), b.desired_max()), (a.desired_min(), b.desired_min()),
            (a.avoided_max(), b.avoided_max()), (a.avoided_min(), b.avoided_min()),
        ];
        for (x, y) in pairs {
            for j in 0..2 {
                prop_assert!(close(x[j] + c, y[j], 1e-9, 1500.0), "{} + {c} vs {}", x[j], y[j]);
            }
        }
    }

    /// l → ±∞: the extremum memory is the trajectory's max/min.
    #[test]
    fn infinite_l_is_max_min(xs in prop::collection::vec(-1e6..1e6f64, 1..100)) {
        let mut hi = ExtremumMemory::new(f64::INFINITY, [0.0]).unwrap();
        let mut lo = ExtremumMemory::new(f64::NEG_INFINITY, [0.0]).unwrap();
        for &x in &xs {
            hi.update(&[x]).unwrap();
            lo.update(&[x]).unwrap();
        }
        prop_assert_eq!(hi.value()[0], xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
        prop_assert_eq!(lo.value()[0], xs.iter().cloned().fold(f64::INFINITY, f64::min));
    }

    /// Eq. (7) at finite l: each extreme of an `Anticipator` is the batch weighted mean of
    /// the trajectory of the mean it tracks, that mean being its own key, at the same step
    /// (the trajectory is recorded after each update). l·S reaches ±5000 here, far past
    /// where `e^{l·S}` overflows.
    #[test]
    fn finite_l_is_batch_eq7(
        s in prop::collection::vec((-500.0..500.0f64, -3.0..3.0f64, 0.1..2.0f64), 1..80),
        k in 0.1..400.0f64,
        l in 0.001..10.0f64,
        f in forgetting(),
    ) {
        let mut a = Params::new().k(k).l(l).forgetting(f).build::<f64, _>([0.0]).unwrap();
        let (mut desired, mut avoided, mut dts) = (Vec::new(), Vec::new(), Vec::new());
        for &(x, r, dt) in &s {
            a.update_dt(&[x], r, dt).unwrap();
            desired.push(a.desired()[0]);
            avoided.push(a.avoided()[0]);
            dts.push(dt);
        }
        let expected = [
            batch_eq7(l, &desired, &dts),
            batch_eq7(-l, &desired, &dts),
            batch_eq7(l, &avoided, &dts),
            batch_eq7(-l, &avoided, &dts),
        ];
        let found = [a.desired_max()[0], a.desired_min()[0], a.avoided_max()[0], a.avoided_min()[0]];
        for (e, x) in expected.into_iter().zip(found) {
            prop_assert!(close(x, e, 1e-9, 500.0), "{x} vs {e}");
        }
    }

    /// The stable learner equals the direct formula wherever the latter is finite.
    #[test]
    fn stable_equals_naive(s in prop::collection::vec((-500.0..500.0f64, -1.7..1.7f64), 1..200), k in -400.0..400.0f64, f in forgetting()) {
        let mut stable = SoftmaxMean::new(k, f, [0.0]).unwrap();
        let mut naive = NaiveMean::new(k, f, [0.0]);
        for &(x, r) in &s {
            stable.update(&[x], r).unwrap();
            naive.update(&[x], r);
            prop_assert!(close(stable.mean()[0], naive.mean()[0], 1e-12, 500.0),
                "{} vs {}", stable.mean()[0], naive.mean()[0]);
        }
    }

    /// The same for eq. (7), per component, with durations: |l·m| < 500 keeps the naive
    /// sums below f64's overflow for 200 points.
    #[test]
    fn stable_extremum_equals_naive(
        s in prop::collection::vec((-500.0..500.0f64, -500.0..500.0f64, 0.1..2.0f64), 1..200),
        l in prop_oneof![-1.0..-0.001f64, 0.001..1.0f64],
    ) {
        let mut stable = ExtremumMemory::new(l, [0.0; 2]).unwrap();
        let mut naive = NaiveExtremum::<f64, 2>::new(l);
        for &(x0, x1, dt) in &s {
            stable.update_dt(&[x0, x1], dt).unwrap();
            naive.update_dt(&[x0, x1], dt);
            for j in 0..2 {
                prop_assert!(close(stable.value()[j], naive.value()[j], 1e-12, 500.0),
                    "component {j}: {} vs {}", stable.value()[j], naive.value()[j]);
            }
        }
    }
}

/// A continuous signal S(t) = 250 + 200·sin(t), r(t) = sin(3t), sampled at three rates and
/// irregularly, with dt = the time since the previous sample: the `Discount` learner ends at
/// the same desired sensation as at dt = 0.001. A sampled learner computes a left Riemann sum,
/// so the gap is O(dt): measured 0.59 at dt = 0.01, 0.27 at dt = 0.005, 0.89 irregular
/// (dt from 0.002 to 0.02), on a range of 400. The test pins first-order convergence and a
/// gap below 1.5 (0.4 % of the range).
#[test]
fn sampling_rate_does_not_matter_for_discount() {
    let signal = |t: f64| (250.0 + 200.0 * t.sin(), (3.0 * t).sin());
    let tau = 2.0;
    let learn = |times: &[f64]| {
        let f = Forgetting::discount_time_constant(tau).unwrap();
        let mut m = Params::new()
            .k(4.0)
            .forgetting(f)
            .build::<f64, _>([0.0])
            .unwrap();
        let mut prev = 0.0;
        for &t in times {
            let (s, r) = signal(t);
            m.update_dt(&[s], r, t - prev).unwrap();
            prev = t;
        }
        m.desired()[0]
    };
    let horizon = 30.0;
    let regular = |dt: f64| {
        (1..=(horizon / dt).round() as usize)
            .map(|i| i as f64 * dt)
            .collect::<Vec<_>>()
    };
    let mut state = 12345u64;
    let mut irregular = Vec::new();
    let mut t = 0.0;
    while t < horizon {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        t += 0.002 + 0.018 * ((state >> 11) as f64 / (1u64 << 53) as f64);
        irregular.push(t.min(horizon));
    }
    let fine = learn(&regular(0.001));
    let gap = |times: &[f64]| (learn(times) - fine).abs();
    let (coarse, medium, irreg) = (gap(&regular(0.01)), gap(&regular(0.005)), gap(&irregular));
    for (name, g) in [
        ("dt=0.01", coarse),
        ("dt=0.005", medium),
        ("irregular", irreg),
    ] {
        assert!(g < 1.5, "{name}: gap {g} to dt=0.001");
    }
    assert!(
        medium < 0.6 * coarse,
        "not first order: {medium} vs {coarse}"
    );
    // And the rule without dt differs by far more: the rate is not ignored silently.
    let per_step = {
        let mut m = Params::new()
            .k(4.0)
            .forgetting(DISCOUNT)
            .build::<f64, _>([0.0])
            .unwrap();
        for &t in &regular(0.01) {
            let (s, r) = signal(t);
            m.update(&[s], r).unwrap();
        }
        m.desired()[0]
    };
    assert!((per_step - fine).abs() > 10.0, "{per_step} vs {fine}");
}
