//! Cost of an update, as ratios to baselines measured in the same run (issue 2):
//! - one learner (D = 1) against one bare `exp` per update: target ≤ 2×;
//! - the stable learner against the direct formula: target ≤ 1.5×;
//! - a spectrum of 64 k against 64 separate learners: target < 1×.
//!
//! Run: `cargo bench -p anticipate-benches --bench update`.

use anticipate::naive::NaiveMean;
use anticipate::{ExtremumMemory, Float, Forgetting, Params, SoftmaxMean, Spectrum};
use anticipate_benches::{compare, keep, Ratio};

const N: usize = 4096;

/// A sweep like the robot's: S over 0–500, r bumps near 75 and 425, bounded by 1 so the
/// direct formula stays finite (e^{400·1} < f64::MAX).
fn data<F: Float>() -> Vec<(F, F)> {
    (0..N)
        .map(|i| {
            let phase = (i * 5) % 1000;
            let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
            let r = (-((s - 75.0) / 20.0).powi(2))
                .exp()
                .max((-((s - 425.0) / 20.0).powi(2)).exp());
            let wobble = ((i * 2654435761) % 1000) as f64 * 1e-5;
            (F::from_f64(s), F::from_f64(r * 0.5 + wobble))
        })
        .collect()
}

fn learner<F: Float>(f: Forgetting, k: f64, name: &str, rounds: usize, ops: usize) -> Ratio {
    let d = data::<F>();
    let mut m = SoftmaxMean::new(k, f, [F::ZERO]).unwrap();
    let mut i = 0;
    let kk = F::from_f64(k);
    let mut acc = F::ZERO;
    let mut j = 0;
    compare(
        name,
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                i += 1;
                keep(m.update(&[s], r).unwrap());
            }
            keep(m.mean()[0]);
        },
        |n| {
            for _ in 0..n {
                let (_, r) = d[j % N];
                j += 1;
                // Arguments in exp's normal range (−10…10): no underflow path in the baseline.
                acc = acc + keep(kk * r * F::from_f64(0.05) - F::from_f64(10.0)).exp();
            }
            keep(acc);
        },
    )
}

fn stable_vs_naive(f: Forgetting, rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let mut stable = SoftmaxMean::new(400.0, f, [0.0]).unwrap();
    let mut naive = NaiveMean::new(400.0, f, [0.0]);
    let (mut i, mut j) = (0, 0);
    compare(
        &format!("stable vs naive, f64, {f:?}"),
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                i += 1;
                keep(stable.update(&[s], r).unwrap());
            }
        },
        |n| {
            for _ in 0..n {
                let (s, r) = d[j % N];
                j += 1;
                keep(naive.update(&[s], r));
            }
        },
    )
}

fn spectrum_vs_separate(f: Forgetting, rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let ks: [f64; 64] = core::array::from_fn(|i| -400.0 + 800.0 * i as f64 / 63.0);
    let mut spectrum = Spectrum::new(ks, f, [0.0]).unwrap();
    let mut singles: Vec<SoftmaxMean<f64, [f64; 1]>> = ks
        .iter()
        .map(|&k| SoftmaxMean::new(k, f, [0.0]).unwrap())
        .collect();
    let (mut i, mut j) = (0, 0);
    compare(
        &format!("spectrum of 64 vs 64 learners, f64, {f:?}"),
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                i += 1;
                spectrum.update(&[s], r).unwrap();
            }
            keep(spectrum.mean(0));
        },
        |n| {
            for _ in 0..n {
                let (s, r) = d[j % N];
                j += 1;
                for m in singles.iter_mut() {
                    keep(m.update(&[s], r).unwrap());
                }
            }
        },
    )
}

fn system(rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let mut a = Params::new().build::<f64, _>([0.0]).unwrap();
    let mut m = SoftmaxMean::new(400.0, Forgetting::Discount { gamma: 0.9 }, [0.0]).unwrap();
    let (mut i, mut j) = (0, 0);
    compare(
        "the paper's system (2 means + 4 extremes) vs one learner, f64",
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                i += 1;
                a.update(&[s], r).unwrap();
            }
            keep(a.desired()[0]);
        },
        |n| {
            for _ in 0..n {
                let (s, r) = d[j % N];
                j += 1;
                keep(m.update(&[s], r).unwrap());
            }
        },
    )
}

/// The paper's system with durations as `learn` reads them from a time column (stamps of
/// 0.01 s written with two decimals: their differences alternate between two values, which
/// the two-entry memo of γ^dt holds) against the same rows at dt = 1: what a time column
/// costs the update.
fn system_timed(rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let dts: Vec<f64> = (0..N)
        .map(|i| {
            let stamp = |i: usize| format!("{:.2}", i as f64 * 0.01).parse::<f64>().unwrap();
            stamp(i + 1) - stamp(i)
        })
        .collect();
    let mut timed = Params::new().build::<f64, _>([0.0]).unwrap();
    let mut untimed = Params::new().build::<f64, _>([0.0]).unwrap();
    let (mut i, mut j) = (0, 0);
    compare(
        "the paper's system, durations from a time column vs dt = 1, f64",
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                timed.update_dt(&[s], r, dts[i % N]).unwrap();
                i += 1;
            }
            keep(timed.desired()[0]);
        },
        |n| {
            for _ in 0..n {
                let (s, r) = d[j % N];
                j += 1;
                untimed.update(&[s], r).unwrap();
            }
            keep(untimed.desired()[0]);
        },
    )
}

/// The paper's system on the sweep with its rewards up to 1 (as `learn`'s bench file has
/// them) against the sweep of the rows above (rewards up to 0.5). With rewards of 1 next to
/// 0 the desired mean's rate between the bumps is ~e^{−400}: its square underflowed, a
/// microcode assist per update on x86, until `concentrate` skipped it (BENCHMARKS.md).
fn system_full_rewards(rounds: usize, ops: usize) -> Ratio {
    let half = data::<f64>();
    let full: Vec<(f64, f64)> = half.iter().map(|&(s, r)| (s, 2.0 * r)).collect();
    let mut a = Params::new().build::<f64, _>([0.0]).unwrap();
    let mut b = Params::new().build::<f64, _>([0.0]).unwrap();
    let (mut i, mut j) = (0, 0);
    compare(
        "the paper's system, rewards up to 1 vs up to 0.5, f64",
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = full[i % N];
                i += 1;
                a.update(&[s], r).unwrap();
            }
            keep(a.desired()[0]);
        },
        |n| {
            for _ in 0..n {
                let (s, r) = half[j % N];
                j += 1;
                b.update(&[s], r).unwrap();
            }
            keep(b.desired()[0]);
        },
    )
}

/// The paper's system against the same six parts updated one by one, each with its own exp:
/// what `Anticipator::update` computed before its pairs (k and −k, l and −l) shared their
/// exps (issue 14).
fn system_vs_parts(rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let f = Forgetting::Discount { gamma: 0.9 };
    let mut a = Params::new().build::<f64, _>([0.0]).unwrap();
    let mut desired = SoftmaxMean::new(400.0, f, [0.0]).unwrap();
    let mut avoided = SoftmaxMean::new(-400.0, f, [0.0]).unwrap();
    let mut extremes = [0.1, -0.1, 0.1, -0.1].map(|l| ExtremumMemory::new(l, [0.0]).unwrap());
    let (mut i, mut j) = (0, 0);
    compare(
        "the paper's system vs its six parts, each its own exp (before issue 14), f64",
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (s, r) = d[i % N];
                i += 1;
                a.update(&[s], r).unwrap();
            }
            keep(a.desired()[0]);
        },
        |n| {
            for _ in 0..n {
                let (s, r) = d[j % N];
                j += 1;
                desired.update(&[s], r).unwrap();
                avoided.update(&[s], r).unwrap();
                let (hi, lo) = extremes.split_at_mut(2);
                for e in hi {
                    e.update(desired.mean()).unwrap();
                }
                for e in lo {
                    e.update(avoided.mean()).unwrap();
                }
            }
            keep(extremes[3].value()[0]);
        },
    )
}

/// What eq. (6)'s power adds to an update, `η = e^{γ·ln(w/r̃)}`: a ln and an exp, against
/// one exp, on ratios like the learner's (from e^{−200} to 1).
fn power_rate(rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    // `Float::` names libm's functions, the learner's (f64's own methods are std's).
    let ratios: Vec<f64> = d.iter().map(|&(_, r)| Float::exp(-400.0 * r)).collect();
    let (mut acc, mut acc2) = (0.0, 0.0);
    let (mut i, mut j) = (0, 0);
    compare(
        "ln then exp (eq. (6)'s rate) vs one exp, f64",
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let ratio = ratios[i % N];
                i += 1;
                acc += Float::exp(0.9 * Float::ln(keep(ratio)));
            }
            keep(acc);
        },
        |n| {
            for _ in 0..n {
                let (_, r) = d[j % N];
                j += 1;
                acc2 += Float::exp(keep(r * 20.0 - 10.0));
            }
            keep(acc2);
        },
    )
}

/// Per component, an update at D = 64 against one at D = 1 (issue 14, item 3: target ≤ 0.5):
/// the one learner, or the paper's system. The 64 components are the sweep shifted.
fn wide_vs_narrow(system: bool, rounds: usize, ops: usize) -> Ratio {
    let d = data::<f64>();
    let f = Forgetting::Discount { gamma: 0.9 };
    let mut wide_mean = SoftmaxMean::new(400.0, f, [0.0; 64]).unwrap();
    let mut narrow_mean = SoftmaxMean::new(400.0, f, [0.0; 1]).unwrap();
    let mut wide = Params::new().build::<f64, _>([0.0; 64]).unwrap();
    let mut narrow = Params::new().build::<f64, _>([0.0; 1]).unwrap();
    let (mut i, mut j) = (0, 0);
    let name = if system {
        "the paper's system per component, D = 64 vs D = 1, f64"
    } else {
        "one learner per component, D = 64 vs D = 1, f64"
    };
    compare(
        name,
        rounds,
        ops,
        |n| {
            for _ in 0..n / 64 {
                let (s, r) = d[i % N];
                i += 1;
                let x: [f64; 64] = core::array::from_fn(|c| s + c as f64);
                if system {
                    wide.update(&x, r).unwrap();
                } else {
                    wide_mean.update(&x, r).unwrap();
                }
            }
            keep((wide.desired()[63], wide_mean.mean()[63]));
        },
        |n| {
            for _ in 0..n / 64 * 64 {
                let (s, r) = d[j % N];
                j += 1;
                if system {
                    narrow.update(&[s], r).unwrap();
                } else {
                    narrow_mean.update(&[s], r).unwrap();
                }
            }
            keep((narrow.desired()[0], narrow_mean.mean()[0]));
        },
    )
}

fn main() {
    // `cargo bench -- --quick` for a smoke run; `cargo test --benches` runs nothing timed.
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    let (rounds, ops) = if quick { (3, 2_000) } else { (41, 200_000) };
    let discount = Forgetting::Discount { gamma: 0.9 };
    let power = Forgetting::Power { gamma: 0.9 };
    let results = [
        learner::<f64>(
            discount,
            400.0,
            "one learner vs one exp, f64, discount",
            rounds,
            ops,
        ),
        learner::<f32>(
            discount,
            400.0,
            "one learner vs one exp, f32, discount",
            rounds,
            ops,
        ),
        learner::<f64>(
            power,
            400.0,
            "one learner vs one exp, f64, power (γ = 0.9)",
            rounds,
            ops,
        ),
        learner::<f32>(
            power,
            400.0,
            "one learner vs one exp, f32, power (γ = 0.9)",
            rounds,
            ops,
        ),
        learner::<f64>(
            Forgetting::NONE,
            400.0,
            "one learner vs one exp, f64, no forgetting",
            rounds,
            ops,
        ),
        stable_vs_naive(discount, rounds, ops),
        stable_vs_naive(power, rounds, ops),
        spectrum_vs_separate(discount, rounds, ops / 64),
        spectrum_vs_separate(power, rounds, ops / 64),
        system(rounds, ops / 4),
        system_vs_parts(rounds, ops / 4),
        system_timed(rounds, ops / 4),
        system_full_rewards(rounds, ops / 4),
        power_rate(rounds, ops),
        wide_vs_narrow(false, rounds, ops),
        wide_vs_narrow(true, rounds, ops / 4),
    ];
    println!("| comparison | subject ns/op | baseline ns/op | ratio (median) | ratio p10–p90 |");
    println!("|---|---|---|---|---|");
    for r in results {
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2}–{:.2} |",
            r.name, r.subject_ns, r.baseline_ns, r.median, r.spread.0, r.spread.1
        );
    }
}
