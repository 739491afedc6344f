//! Cost of an update of `ManyRewards` holding 4 and 16 entries, as a ratio to the paper's
//! system (`Anticipator`: two means, four extremes) at the same dimension, both fed the same
//! samples in alternating rounds (issue 10: target ≤ 3× at 16 entries).
//!
//! Run: `cargo bench -p anticipate-benches --bench many`.

use anticipate::{Kind, ManyParams, Params};
use anticipate_benches::{compare, keep, Ratio};

const N: usize = 8192;

/// A sweep over 0–500 at 2.5 a step past `bumps` evenly spaced rewards (narrow enough to be
/// told apart), the first component informative, the others uniform noise over 0–500.
fn data(bumps: usize, dims: usize) -> Vec<(Vec<f64>, f64)> {
    let spacing = 500.0 / bumps as f64;
    let width = spacing / 6.0;
    (0..N)
        .map(|i| {
            let phase = (i * 5) % 2000;
            let s = if phase <= 1000 { phase } else { 2000 - phase } as f64 / 2.0;
            let r = (0..bumps)
                .map(|b| {
                    let c = spacing * (b as f64 + 0.5);
                    (-0.5 * ((s - c) / width).powi(2)).exp()
                })
                .fold(0.0, f64::max);
            let mut x = vec![s];
            // A fixed hash of (i, d): the same noise in every run.
            x.extend((1..dims).map(|d| {
                let h = ((i * 31 + d) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                500.0 * (h >> 11) as f64 / (1u64 << 53) as f64
            }));
            (x, r)
        })
        .collect()
}

fn entries(bumps: usize, dims: usize, rounds: usize, ops: usize) -> Ratio {
    let d = data(bumps, dims);
    let mut many = ManyParams::new()
        .build::<f64, _, 16>(vec![0.0; dims])
        .unwrap();
    let mut paper = Params::new().build::<f64, _>(vec![0.0; dims]).unwrap();
    // Warm up on the stream until the entries are there.
    for (x, r) in &d {
        many.update(x, *r).unwrap();
        paper.update(x, *r).unwrap();
    }
    let held = many.ranked(Kind::Reward).count();
    let (mut i, mut j) = (0, 0);
    let name = format!("many ({held} rewards held) vs the paper's system, D = {dims}");
    compare(
        &name,
        rounds,
        ops,
        |n| {
            for _ in 0..n {
                let (x, r) = &d[i % N];
                i += 1;
                many.update(x, *r).unwrap();
            }
            keep(many.len());
        },
        |n| {
            for _ in 0..n {
                let (x, r) = &d[j % N];
                j += 1;
                paper.update(x, *r).unwrap();
            }
            keep(paper.desired()[0]);
        },
    )
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    let (rounds, ops) = if quick { (3, 2_000) } else { (41, 100_000) };
    println!("| comparison | ns/update | baseline ns/update | ratio (median) | p10–p90 |");
    println!("|---|---|---|---|---|");
    for dims in [1, 2, 6] {
        for bumps in [4, 16] {
            let r = entries(bumps, dims, rounds, ops);
            println!(
                "| {} | {:.1} | {:.1} | {:.2} | {:.2}–{:.2} |",
                r.name, r.subject_ns, r.baseline_ns, r.median, r.spread.0, r.spread.1
            );
        }
    }
}
