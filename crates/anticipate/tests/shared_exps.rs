//! The paper's system in f64 shares exps between its pairs of opposite scales (k and −k, l
//! and −l; `normalizer::push_pair`, issue 14) and computes them with the crate's own exp
//! (`fast_exp`, within 1 ulp of libm's). Here it is compared with the computation it
//! replaced, two `SoftmaxMean`s and four `ExtremumMemory`s each computing its own libm exps
//! (what `Anticipator::update` did before, bit for bit), over long varied inputs.
//!
//! The bound is 1e-12 relative to the size of the sensations averaged (the largest |S| of
//! the component so far): every output is a convex combination of them, so that is the
//! size its rounding errors scale with. In f32 nothing changed, and the learner must be the
//! reference bit for bit. `cargo test -p anticipate --test shared_exps -- --nocapture`
//! prints the largest difference measured.

mod common;

use anticipate::{Anticipator, ExtremumMemory, Float, Forgetting, Output, Params, SoftmaxMean};
use common::{sample, Mix};

/// The paper's system as separate parts, one exp per part and update.
struct Reference<F> {
    desired: SoftmaxMean<F, Vec<F>>,
    avoided: SoftmaxMean<F, Vec<F>>,
    /// `[desired_max, desired_min, avoided_max, avoided_min]`, one memory per component (each
    /// component of eq. (7) is independent, which gives each its own l).
    extremes: [Vec<ExtremumMemory<F, [F; 1]>>; 4],
}

impl<F: Float> Reference<F> {
    fn new(k: f64, l: &[f64], f: Forgetting) -> Self {
        let d = l.len();
        let memories = |sign: f64| -> Vec<_> {
            l.iter()
                .map(|&l| ExtremumMemory::new(sign * l, [F::ZERO]).unwrap())
                .collect()
        };
        Reference {
            desired: SoftmaxMean::new(k, f, vec![F::ZERO; d]).unwrap(),
            avoided: SoftmaxMean::new(-k, f, vec![F::ZERO; d]).unwrap(),
            extremes: [memories(1.0), memories(-1.0), memories(1.0), memories(-1.0)],
        }
    }

    fn update_dt(&mut self, s: &[F], r: F, dt: F) {
        self.desired.update_dt(s, r, dt).unwrap();
        self.avoided.update_dt(s, r, dt).unwrap();
        for (i, memories) in self.extremes.iter_mut().enumerate() {
            let mean = if i < 2 {
                self.desired.mean()
            } else {
                self.avoided.mean()
            };
            for (j, m) in memories.iter_mut().enumerate() {
                m.update_dt(&[mean[j]], dt).unwrap();
            }
        }
    }

    fn get(&self, o: Output) -> Vec<F> {
        let extremes = |i: usize| self.extremes[i].iter().map(|m| m.value()[0]).collect();
        match o {
            Output::Desired => self.desired.mean().to_vec(),
            Output::Avoided => self.avoided.mean().to_vec(),
            Output::DesiredMax => extremes(0),
            Output::DesiredMin => extremes(1),
            Output::AvoidedMax => extremes(2),
            Output::AvoidedMin => extremes(3),
        }
    }
}

/// The largest relative difference between the learner and the reference over every output,
/// component and step (0 where it is the reference bit for bit), after checking that the
/// outputs that must be exact are.
fn compare<F: Float + Shares>(
    k: f64,
    l: &[f64],
    f: Forgetting,
    kind: usize,
    steps: usize,
) -> (f64, f64) {
    let d = l.len();
    let per_column = l.iter().any(|&x| x != l[0]);
    let mut learner: Anticipator<F, Vec<F>> = if per_column {
        Params::new()
            .k(k)
            .forgetting(f)
            .build_per_column(vec![F::ZERO; d], l)
    } else {
        Params::new()
            .k(k)
            .l(l[0])
            .forgetting(f)
            .build(vec![F::ZERO; d])
    }
    .unwrap();
    let mut reference = Reference::<F>::new(k, l, f);
    let mut rng = Mix(kind as u64 * 7 + 1);
    let (mut worst, mut worst_own) = (0.0_f64, 0.0_f64);
    // Per component, the largest |S| so far: every output is a convex combination of S's,
    // so its rounding error is relative to that, not to its own size (a mean of +3 and −3
    // may be 1e-17).
    let mut size = vec![0.0_f64; d];
    for t in 0..steps {
        let (s, r, dt) = sample(kind, t, &mut rng);
        // Wide learners (D ≥ 8 takes the vectorised extremes): the two columns, rescaled.
        let s: Vec<f64> = (0..d).map(|c| s[c % 2] * (1.0 + c as f64 / 8.0)).collect();
        for (m, x) in size.iter_mut().zip(&s) {
            *m = m.max(x.abs());
        }
        let s: Vec<F> = s.into_iter().map(F::from_f64).collect();
        let (r, dt) = (F::from_f64(r), F::from_f64(dt));
        learner.update_dt(&s, r, dt).unwrap();
        reference.update_dt(&s, r, dt);
        for o in Output::ALL {
            let want = reference.get(o);
            let got = learner.get(o);
            if F::SHARES_NOTHING {
                assert_eq!(
                    got,
                    &want[..],
                    "{o} at t = {t}, k = {k}, l = {l:?}, {f:?}, stream {kind}"
                );
                continue;
            }
            for ((&a, &b), &size) in got.iter().zip(&want).zip(&size) {
                let (a, b) = (a.to_f64(), b.to_f64());
                assert!(a.is_finite(), "{o} = {a} at t = {t}");
                if a != b {
                    worst = worst.max((a - b).abs() / size);
                    worst_own = worst_own.max((a - b).abs() / a.abs().max(b.abs()));
                }
            }
        }
    }
    (worst, worst_own)
}

/// Whether `F` computes every exp (f32, see `SHARED_EXP_RANGE`): then the learner is the
/// reference bit for bit.
trait Shares {
    const SHARES_NOTHING: bool;
}
impl Shares for f32 {
    const SHARES_NOTHING: bool = true;
}
impl Shares for f64 {
    const SHARES_NOTHING: bool = false;
}

fn every_setting<F: Float + Shares>() -> (f64, f64) {
    let worse = |worst: &mut (f64, f64), (a, b): (f64, f64)| {
        *worst = (worst.0.max(a), worst.1.max(b));
    };
    let mut worst = (0.0_f64, 0.0_f64);
    for kind in 0..4 {
        for f in [
            Forgetting::Discount { gamma: 0.9 },
            Forgetting::Power { gamma: 0.9 },
            Forgetting::NONE,
            Forgetting::Discount { gamma: 0.999 },
        ] {
            for k in [0.5, 4.0, 400.0, 1e4, f64::INFINITY] {
                for l in [[0.1, 0.1], [0.01, 5.0], [2.0, 2.0], [f64::INFINITY; 2]] {
                    worse(&mut worst, compare::<F>(k, &l, f, kind, 4000));
                }
            }
        }
    }
    // Wide, per column or not, where the extremes are vectorised (and share exps in f64).
    let mut wide = (0.0_f64, 0.0_f64);
    for kind in 0..4 {
        for f in [
            Forgetting::Discount { gamma: 0.9 },
            Forgetting::Power { gamma: 0.9 },
        ] {
            for l in [
                vec![0.1; 16],
                (0..9).map(|c| 0.01 * (c + 1) as f64).collect(),
                vec![1e4; 23],
            ] {
                worse(&mut wide, compare::<F>(400.0, &l, f, kind, 3000));
            }
            worse(
                &mut wide,
                compare::<F>(4.0, &[f64::INFINITY; 8], f, kind, 1000),
            );
        }
    }
    let discount = Forgetting::Discount { gamma: 0.9 };
    worse(
        &mut wide,
        compare::<F>(400.0, &[0.1; 64], discount, 3, 50_000),
    );
    println!(
        "{}, at D ≥ 8: largest difference {:.3e} of the largest |S| of its component, \
         {:.3e} of its own size",
        core::any::type_name::<F>(),
        wide.0,
        wide.1
    );
    worse(&mut worst, wide);
    // Two long runs, where rounding has time to add up.
    for kind in [0, 2] {
        worse(
            &mut worst,
            compare::<F>(400.0, &[0.1, 0.1], discount, kind, 200_000),
        );
    }
    worst
}

#[test]
fn shared_exps_change_results_by_less_than_1e_12_relative_f64() {
    let (worst, own) = every_setting::<f64>();
    println!(
        "f64, largest difference to the separate computation: {worst:.3e} of the largest |S| \
         of its component; {own:.3e} of its own size"
    );
    assert!(worst <= 1e-12, "{worst:e}");
    // The exps are shared somewhere: this test would see a change of that path.
    assert!(worst > 0.0);
}

#[test]
fn f32_shares_no_exp_and_is_bit_identical() {
    assert_eq!(every_setting::<f32>(), (0.0, 0.0));
}

/// The cache of each pair (`e^{−Δ}` of its leads) is not in a snapshot: a learner restored
/// mid-stream recomputes it from the leads and continues with the same bits as the one that
/// kept it, with l finite, so that the extremes share exps too.
#[cfg(feature = "serde")]
#[test]
fn a_restored_learner_continues_bit_identically_without_the_cache() {
    // D = 2 shares through `push_pair`, the others through the vectorised loop (chunks of
    // 16, of 8, and padded ones).
    for dim in [2, 9, 16, 23] {
        restored_continues_bit_identically(dim);
    }
}

#[cfg(feature = "serde")]
fn restored_continues_bit_identically(dim: usize) {
    let mut whole = Params::new()
        .l(0.1)
        .build::<f64, _>(vec![0.0; dim])
        .unwrap();
    let mut rng = Mix(3);
    let mut samples = Vec::new();
    for t in 0..6000 {
        let (s, r, dt) = sample(0, t, &mut rng);
        let s: Vec<f64> = (0..dim)
            .map(|c| s[c % 2] * (1.0 + c as f64 / 8.0))
            .collect();
        samples.push((s, r, dt));
    }
    for (s, r, dt) in &samples[..3000] {
        whole.update_dt(s, *r, *dt).unwrap();
    }
    let json = serde_json::to_string(&whole).unwrap();
    let mut resumed: Anticipator<f64, Vec<f64>> = serde_json::from_str(&json).unwrap();
    for (s, r, dt) in &samples[3000..] {
        whole.update_dt(s, *r, *dt).unwrap();
        resumed.update_dt(s, *r, *dt).unwrap();
        let bits = |a: &Anticipator<f64, Vec<f64>>| {
            a.outputs()
                .map(|o| o.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        assert_eq!(bits(&resumed), bits(&whole));
    }
    assert_eq!(
        serde_json::to_string(&resumed).unwrap(),
        serde_json::to_string(&whole).unwrap()
    );
}

/// Wide learners (the vectorised, shared extremes) on awkward inputs: sensations and rewards
/// up to ±1e300 and down to 1e-300, durations from 1e-300 to 1e300, k and l up to 1e4 and
/// ∞. Every output stays finite, and within the bound of the separate computation.
#[test]
fn wide_learners_stay_finite_and_within_the_bound_on_awkward_inputs() {
    let (mut worst, discount) = (0.0_f64, Forgetting::Discount { gamma: 0.9 });
    for dim in [9, 16, 23] {
        for (k, l) in [(400.0, 0.1), (1e4, 1e4), (1e4, f64::INFINITY), (0.5, 1e-3)] {
            let mut learner = Params::new()
                .k(k)
                .l(l)
                .build::<f64, _>(vec![0.0; dim])
                .unwrap();
            let mut reference = Reference::<f64>::new(k, &vec![l; dim], discount);
            let mut rng = Mix(11);
            let mut size = vec![0.0_f64; dim];
            for t in 0..3000 {
                let magnitude = [1.0, 1e300, 1e-300, 1e6][(t / 250) % 4];
                let s: Vec<f64> = (0..dim)
                    .map(|c| magnitude * (rng.unit() - 0.5) * (1.0 + c as f64))
                    .collect();
                let r = [1.0, 1e300, -1e300, 1e-300][(t / 100) % 4] * (rng.unit() - 0.5);
                let dt = [1.0, 1e-300, 1e300, 10f64.powf(12.0 * rng.unit() - 6.0)][t % 4];
                for (m, x) in size.iter_mut().zip(&s) {
                    *m = m.max(x.abs());
                }
                learner.update_dt(&s, r, dt).unwrap();
                reference.update_dt(&s, r, dt);
                for o in Output::ALL {
                    let want = reference.get(o);
                    for ((&a, &b), &size) in learner.get(o).iter().zip(&want).zip(&size) {
                        assert!(a.is_finite(), "{o} = {a} at t = {t}, k = {k}, l = {l}");
                        worst = worst.max((a - b).abs() / size);
                    }
                }
            }
        }
    }
    println!("awkward inputs at D ≥ 8: largest difference {worst:.3e} of the largest |S|");
    assert!(worst <= 1e-12, "{worst:e}");
}
