//! Cost of one update of every method of the comparison (issue 5), as a ratio to the
//! paper's learner (the whole system: two means, four extremes) timed in the same run.
//!
//! Run: `cargo bench -p anticipate-benches --bench methods`.

use anticipate::{Forgetting, Params};
use anticipate_baselines::{DoyaParams, DoyaTd, Grid, LinearTd, QLearning, TabularTd, TileCoder};
use anticipate_benches::{compare, keep};

const N: usize = 4096;

/// One transition (x, r, action, x′) into a learner.
type Update = Box<dyn FnMut(&[f64], f64, usize, &[f64])>;

/// A robot-like stream in D dimensions: the sweep in dimension 0, noise in the others.
fn stream(dims: usize) -> Vec<(Vec<f64>, f64, usize)> {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    (0..N)
        .map(|i| {
            let phase = (i * 5) % 1000;
            let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
            let mut x = vec![s];
            for _ in 1..dims {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                x.push((state >> 11) as f64 / (1u64 << 53) as f64 * 500.0);
            }
            let r = (-((s - 75.0) / 20.0).powi(2))
                .exp()
                .max((-((s - 425.0) / 20.0).powi(2)).exp());
            (x, r, usize::from(phase < 500))
        })
        .collect()
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    let (rounds, ops) = if quick { (3, 2_000) } else { (21, 100_000) };
    println!("| D | method | its setting | ns/update | ours ns/update | ratio to ours (median) | p10–p90 |");
    println!("|---|---|---|---|---|---|---|");
    for dims in [1usize, 3] {
        let data = stream(dims);
        let (lo, hi) = (vec![0.0; dims], vec![500.0; dims]);
        let ours = || {
            Params::new()
                .forgetting(Forgetting::Discount { gamma: 0.9 })
                .build::<f64, _>(vec![0.0; dims])
                .unwrap()
        };
        let mut methods: Vec<(&str, String, Update)> = Vec::new();
        let grid = Grid::new(lo.clone(), hi.clone(), 50).unwrap();
        let mut td = TabularTd::new(grid.cells(), 0.1, 0.0).unwrap();
        let g1 = grid.clone();
        methods.push((
            "td0-reward",
            "B=50".into(),
            Box::new(move |x, r, _, n| td.update(g1.index(x), r, Some(g1.index(n)))),
        ));
        let mut q = QLearning::new(grid.cells(), 2, 0.1, 0.9).unwrap();
        let g2 = grid.clone();
        methods.push((
            "q-learning",
            "B=50".into(),
            Box::new(move |x, r, a, n| q.update(g2.index(x), a, r, Some(g2.index(n)))),
        ));
        let mut tiles = LinearTd::new(
            TileCoder::new(lo.clone(), hi.clone(), 8, 10, 1 << 22).unwrap(),
            0.1,
            0.0,
        )
        .unwrap();
        methods.push((
            "tile-coding",
            "8×10 tiles".into(),
            Box::new(move |x, r, _, _| tiles.update(x, r, None)),
        ));
        let centers = if dims == 1 { 20 } else { 10 };
        let mut doya = DoyaTd::new(
            lo.clone(),
            hi.clone(),
            DoyaParams {
                centers,
                width: 1.0,
                tau: 2.0,
                kappa: 1.0,
                eta: 0.1,
            },
            1 << 20,
        )
        .unwrap();
        methods.push((
            "doya",
            format!("M={centers} ({} bases)", doya.bases()),
            Box::new(move |_, r, _, n| doya.update(n, r, 1.0)),
        ));
        for (name, setting, mut update) in methods {
            let mut a = ours();
            let (mut i, mut j) = (0, 0);
            let ops = if name == "doya" && dims > 1 {
                ops / 100
            } else {
                ops
            };
            let r = compare(
                name,
                rounds,
                ops,
                |n| {
                    for _ in 0..n {
                        let (x, r, act) = &data[i % N];
                        update(x, *r, *act, &data[(i + 1) % N].0);
                        i += 1;
                    }
                },
                |n| {
                    for _ in 0..n {
                        let (x, r, _) = &data[j % N];
                        a.update(x, *r).unwrap();
                        j += 1;
                    }
                    keep(a.desired()[0]);
                },
            );
            println!(
                "| {dims} | {name} | {setting} | {:.1} | {:.1} | {:.2} | {:.2}–{:.2} |",
                r.subject_ns, r.baseline_ns, r.median, r.spread.0, r.spread.1
            );
        }
    }
}
