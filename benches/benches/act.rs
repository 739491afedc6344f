//! Cost of one step of the acting agent (`anticipate_agent::Agent::act`: the many-rewards
//! learner, the action model, the choice of a goal) as a ratio to the many-rewards
//! learner's update alone (`ManyRewards::update_dt`) at the same dimension and capacity
//! 16, both fed the same recorded samples in alternating rounds (issue 12); and the
//! default agent's step against one that explores by a random walk instead of a spiral.
//!
//! Run: `cargo bench -p anticipate-benches --bench act`.

use anticipate::ManyParams;
use anticipate_agent::{Agent, AgentParams, Array};
use anticipate_benches::{compare, keep, Ratio};

const N: usize = 8192;

/// A recorded walk in the arena: sensations (position, or distances to landmarks at three
/// corners) and rewards of two Gaussian bumps, on a fixed zig-zag path.
fn data<const D: usize>() -> Vec<([f64; D], f64)> {
    (0..N)
        .map(|i| {
            let t = i as f64;
            let p = [
                250.0 + 200.0 * (t * 0.013).sin(),
                250.0 + 200.0 * (t * 0.007).cos(),
            ];
            let r = [(110.0, 390.0), (400.0, 120.0)]
                .iter()
                .map(|c| (-0.5 * ((p[0] - c.0).powi(2) + (p[1] - c.1).powi(2)) / 400.0).exp())
                .fold(0.0, f64::max);
            let marks = [[0.0, 0.0], [500.0, 0.0], [0.0, 500.0]];
            let s = core::array::from_fn(|k| {
                if D == 2 {
                    p[k]
                } else {
                    ((p[0] - marks[k][0]).powi(2) + (p[1] - marks[k][1]).powi(2)).sqrt()
                }
            });
            (s, r)
        })
        .collect()
}

/// `n` steps of `agent` over the recorded samples `d`, from sample `*i` on.
fn act_on<const D: usize>(
    agent: &mut Agent<D, 2, 16>,
    d: &[([f64; D], f64)],
    i: &mut usize,
    n: usize,
) {
    for _ in 0..n {
        let (s, r) = &d[*i % N];
        *i += 1;
        keep(agent.act(s, *r, 1.0).unwrap());
    }
}

fn step<const D: usize>(name: &str, rounds: usize, ops: usize) -> Ratio {
    let d = data::<D>();
    let mut agent: Agent<D, 2, 16> = AgentParams::new().build([-2.5; 2], [2.5; 2]).unwrap();
    let mut many = ManyParams::new()
        .build::<f64, _, 16>(Array([0.0; D]))
        .unwrap();
    // Warm up until both hold their anticipations.
    for (s, r) in &d {
        agent.act(s, *r, 1.0).unwrap();
        many.update_dt(s, *r, 1.0).unwrap();
    }
    let (mut i, mut j) = (0, 0);
    compare(
        name,
        rounds,
        ops,
        |n| act_on(&mut agent, &d, &mut i, n),
        |n| {
            for _ in 0..n {
                let (s, r) = &d[j % N];
                j += 1;
                many.update_dt(s, *r, 1.0).unwrap();
            }
            keep(many.len());
        },
    )
}

/// The spiral search's cost: the default agent against one that walks at random when it
/// explores (`spiral(0.0)`), on the same samples. On a recorded walk its actions do not
/// move it, so both explore and approach at the same steps.
fn search<const D: usize>(name: &str, rounds: usize, ops: usize) -> Ratio {
    let d = data::<D>();
    let mut spiral: Agent<D, 2, 16> = AgentParams::new().build([-2.5; 2], [2.5; 2]).unwrap();
    let mut walk: Agent<D, 2, 16> = AgentParams::new()
        .spiral(0.0)
        .build([-2.5; 2], [2.5; 2])
        .unwrap();
    let (mut i, mut j) = (0, 0);
    act_on(&mut spiral, &d, &mut i, N);
    act_on(&mut walk, &d, &mut j, N);
    compare(
        name,
        rounds,
        ops,
        |n| act_on(&mut spiral, &d, &mut i, n),
        |n| act_on(&mut walk, &d, &mut j, n),
    )
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    let (rounds, ops) = if quick { (3, 2_000) } else { (41, 50_000) };
    println!("| comparison | ns/step | baseline ns/update | ratio (median) | p10–p90 |");
    println!("|---|---|---|---|---|");
    for r in [
        step::<2>(
            "agent step vs ManyRewards update, D = 2 (position)",
            rounds,
            ops,
        ),
        step::<3>(
            "agent step vs ManyRewards update, D = 3 (landmarks)",
            rounds,
            ops,
        ),
        search::<2>(
            "agent step, spiral search vs random walk, D = 2",
            rounds,
            ops,
        ),
    ] {
        println!(
            "| {} | {:.1} | {:.1} | {:.2} | {:.2}–{:.2} |",
            r.name, r.subject_ns, r.baseline_ns, r.median, r.spread.0, r.spread.1
        );
    }
}
