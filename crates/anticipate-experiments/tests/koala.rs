//! The robot experiment's measured behaviour (issue 3), on seeds 1–20.
//!
//! Tolerances: the study (`anticipate study`, docs/reproduction.md) measured, at the
//! defaults over seeds 1–20, a `discount` extremes error of at most 2.2 and a `power`
//! first-box error of at most 10.4; the tests use the 15, which those measurements
//! clear with a margin, so they fail on a real change of behaviour, not on noise.

use anticipate::{Forgetting, Params};
use anticipate_experiments::koala::{Experiment, Outcome};
use anticipate_sim::KoalaParams;

/// The paper's rules at its γ = 0.9.
#[derive(Clone, Copy)]
enum Rule {
    Power,
    Discount,
}

fn run(sim: KoalaParams, seed: u64, rules: Vec<Rule>) -> Outcome {
    let steps = 20 * sim.steps_per_sweep;
    let gamma = 0.9;
    let learners = rules
        .into_iter()
        .map(|r| {
            Params::new().forgetting(match r {
                Rule::Power => Forgetting::Power { gamma },
                Rule::Discount => Forgetting::Discount { gamma },
            })
        })
        .collect();
    Experiment {
        sim,
        seed,
        steps,
        learners,
    }
    .run(|_| {})
    .unwrap()
}

#[test]
fn discount_learns_both_boxes_on_every_seed() {
    for seed in 1..=20 {
        let out = run(KoalaParams::default(), seed, vec![Rule::Discount]);
        let c = &out.runs[0].checks;
        assert!(c.desired_extremes_error <= 15.0, "seed {seed}: {c:?}");
    }
}

#[test]
fn discount_desired_visits_both_boxes_in_the_passes_after_the_first() {
    let out = run(KoalaParams::default(), 1, vec![Rule::Discount]);
    let c = &out.runs[0].checks;
    assert_eq!(c.sweeps_near_every_box, c.sweeps_checked, "{c:?}");
    assert_eq!(c.sweeps_checked, 19);
    // Over 20 seeds the study measured 379 of 380 passes; the one miss is below.
    let (mut near, mut checked) = (0, 0);
    for seed in 1..=20 {
        let c = run(KoalaParams::default(), seed, vec![Rule::Discount]).runs[0]
            .checks
            .clone();
        near += c.sweeps_near_every_box;
        checked += c.sweeps_checked;
    }
    assert!(near as f64 >= 0.95 * checked as f64, "{near}/{checked}");
}

/// Regression: seed 19, pass 17 stops 63 short of the box at 425. A reward-noise outlier
/// (r = 1.0275 at S = 77.5) outweighs the best sample at 425, 139 steps later, by
/// 400·0.033 = 13.2 nats, while the past has decayed by only 139·ln(1/0.9) = 14.6: η ≈ 0.8.
/// Without reward noise the same seed visits both boxes in every pass.
#[test]
fn seed_19_misses_a_box_once_because_of_reward_noise() {
    let noisy = run(KoalaParams::default(), 19, vec![Rule::Discount]).runs[0]
        .checks
        .clone();
    assert_eq!(noisy.sweeps_near_every_box, noisy.sweeps_checked - 1);
    assert!((noisy.worst_sweep_distance - 63.0).abs() < 1.0, "{noisy:?}");
    let quiet = run(
        KoalaParams {
            reward_noise: 0.0,
            ..Default::default()
        },
        19,
        vec![Rule::Discount],
    )
    .runs[0]
        .checks
        .clone();
    assert_eq!(
        quiet.sweeps_near_every_box, quiet.sweeps_checked,
        "{quiet:?}"
    );
}

#[test]
fn power_remembers_the_first_box_reached() {
    for seed in 1..=20 {
        let out = run(KoalaParams::default(), seed, vec![Rule::Power]);
        let c = &out.runs[0].checks;
        assert_eq!(
            c.first_box, 75.0,
            "the robot starts at 250 heading forwards"
        );
        assert!(c.first_box_extreme_error <= 15.0, "seed {seed}: {c:?}");
    }
}

/// The claim for `power` at γ = 0.9: the mean settles between the boxes. Measured:
/// it comes within 25 of both boxes in at most 2 of 380 passes over 20 seeds.
#[test]
fn power_settles_instead_of_oscillating() {
    let (mut near, mut checked) = (0, 0);
    for seed in 1..=20 {
        let c = run(KoalaParams::default(), seed, vec![Rule::Power]).runs[0]
            .checks
            .clone();
        near += c.sweeps_near_every_box;
        checked += c.sweeps_checked;
    }
    assert!(
        near * 20 <= checked,
        "power oscillated in {near}/{checked} passes"
    );
}

#[test]
fn every_extreme_stays_within_the_range_of_its_mean() {
    for seed in 1..=5 {
        for sim in [
            KoalaParams::default(),
            KoalaParams {
                reward_noise: 0.2,
                steps_per_sweep: 20,
                ..Default::default()
            },
        ] {
            for r in run(sim, seed, vec![Rule::Power, Rule::Discount]).runs {
                assert!(
                    r.checks.extremes_within_mean_range,
                    "seed {seed} {:?}",
                    r.name()
                );
            }
        }
    }
}

#[test]
fn moving_the_boxes_moves_what_is_learned() {
    for boxes in [vec![150.0, 350.0], vec![40.0, 300.0]] {
        let sim = KoalaParams {
            boxes: boxes.clone(),
            start: (boxes[0] + boxes[1]) / 2.0,
            ..Default::default()
        };
        let out = run(sim, 3, vec![Rule::Discount]);
        let end = out.runs[0].last();
        assert!(
            (end.desired_min - boxes[0]).abs() <= 15.0,
            "{boxes:?}: {end:?}"
        );
        assert!(
            (end.desired_max - boxes[1]).abs() <= 15.0,
            "{boxes:?}: {end:?}"
        );
    }
}

/// The start matters (docs/reproduction.md): from an end of the range, eq. (7) remembers
/// the desired mean's run-in before the first box, so the near extreme is off by ~60.
#[test]
fn starting_at_an_end_spoils_the_near_extreme() {
    let sim = KoalaParams {
        start: 0.0,
        heading: anticipate_sim::Heading::Backwards,
        ..Default::default()
    };
    let c = run(sim, 1, vec![Rule::Discount]).runs[0].checks.clone();
    assert!(c.desired_extremes_error > 40.0, "{c:?}");
}

#[test]
fn same_seed_same_outcome() {
    let a = run(KoalaParams::default(), 5, vec![Rule::Power, Rule::Discount]);
    let b = run(KoalaParams::default(), 5, vec![Rule::Power, Rule::Discount]);
    assert_eq!(a.summary(), b.summary());
}
