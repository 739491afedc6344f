//! A tiny harness for ratio benchmarks: a subject and its baseline are timed in alternating
//! rounds, so both see the same machine load, and the median of the per-round ratios is
//! reported. On a shared, noisy machine a ratio measured this way is stable where absolute
//! times are not.

#![deny(missing_docs)]

use std::hint::black_box;
use std::time::Instant;

/// The result of one comparison.
#[derive(Clone, Debug)]
pub struct Ratio {
    /// What was measured.
    pub name: String,
    /// Median nanoseconds per operation of the subject.
    pub subject_ns: f64,
    /// Median nanoseconds per operation of the baseline.
    pub baseline_ns: f64,
    /// Median of the per-round ratios subject / baseline.
    pub median: f64,
    /// 10th and 90th percentiles of the per-round ratios.
    pub spread: (f64, f64),
}

fn time(ops: usize, f: &mut dyn FnMut(usize)) -> f64 {
    let start = Instant::now();
    f(ops);
    start.elapsed().as_nanos() as f64 / ops as f64
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Times `subject` against `baseline`, `rounds` times each, `ops` operations a round. Each
/// closure runs its argument's number of operations.
pub fn compare(
    name: &str,
    rounds: usize,
    ops: usize,
    mut subject: impl FnMut(usize),
    mut baseline: impl FnMut(usize),
) -> Ratio {
    // Warm-up: caches, branch predictors, CPU frequency.
    time(ops, &mut subject);
    time(ops, &mut baseline);
    let (mut s, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        // Alternate the order so neither always runs first.
        let (ts, tb) = if round % 2 == 0 {
            (time(ops, &mut subject), time(ops, &mut baseline))
        } else {
            let tb = time(ops, &mut baseline);
            (time(ops, &mut subject), tb)
        };
        s.push(ts);
        b.push(tb);
        r.push(ts / tb);
    }
    Ratio {
        name: name.to_string(),
        subject_ns: percentile(&mut s, 0.5),
        baseline_ns: percentile(&mut b, 0.5),
        median: percentile(&mut r, 0.5),
        spread: (percentile(&mut r, 0.1), percentile(&mut r, 0.9)),
    }
}

/// Keeps a value alive for the optimiser.
pub fn keep<T>(v: T) -> T {
    black_box(v)
}
