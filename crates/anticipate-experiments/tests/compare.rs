//! `anticipate compare`: a small seeded run whose outputs parse and whose read-outs fall in
//! the ranges docs/comparison.md measured.

use anticipate_experiments::compare::{run, run_one, tasks, Options, Setting};

/// On the robot (D = 1), every method at a good setting finds both boxes from one pass over
/// each; the full run (docs/compare/compare.md) measured at most 7.5 of error for the
/// discretized methods' best settings and 0.5 for ours.
#[test]
fn every_method_finds_the_two_boxes_of_the_robot() {
    let robot = &tasks(1)[0];
    for setting in [
        Setting::anticipate(40.0, 0.9),
        Setting::TdReward {
            bins: 50,
            alpha: 0.5,
        },
        Setting::TdValue {
            bins: 50,
            alpha: 0.1,
        },
        Setting::QLearning {
            bins: 50,
            alpha: 0.5,
        },
        Setting::Tiles {
            tilings: 8,
            tiles: 20,
        },
        Setting::Doya {
            centers: 20,
            tau: 2.0,
        },
    ] {
        for seed in 1..=3 {
            let r = run_one(robot, &setting, seed, 2000).unwrap();
            let m = r.result.as_ref().unwrap();
            assert!(
                m.error <= 15.0 && m.spurious == 0,
                "{setting:?} seed {seed}: {m:?}"
            );
            assert!(
                m.samples_to_anticipate.is_some_and(|s| s <= 400),
                "{setting:?}: {m:?}"
            );
        }
    }
}

/// Ours keeps two extremes, so of four rewards in a corridor (heights 1, 0.5, 0.8, 0.35 at
/// 60, 190, 320, 450) it finds two: 60, and 320, which the desired sensation never leaves for
/// the lower 450 (e^{40·0.45} against a decay of e^{5.5} on the way). The error is then the
/// distance from 190 and 450 to their nearest read-out, 130 (measured 131.2–132.0).
#[test]
fn ours_finds_two_of_the_four_rewards_of_a_corridor() {
    let corridor = &tasks(1)[1];
    let r = run_one(corridor, &Setting::anticipate(40.0, 0.9), 1, 4000).unwrap();
    let m = r.result.unwrap();
    assert!(
        (m.readout[0] - 60.0).abs() < 5.0 && (m.readout[1] - 320.0).abs() < 5.0,
        "{:?}",
        m.readout
    );
    assert!((m.error - 131.5).abs() < 2.0, "{}", m.error);
    let td = run_one(
        corridor,
        &Setting::TdReward {
            bins: 100,
            alpha: 0.1,
        },
        1,
        4000,
    )
    .unwrap()
    .result
    .unwrap();
    assert!(td.error <= 15.0 && td.readout.len() == 4, "{td:?}");
}

/// Memory: ours grows linearly in D, a table like B^D; past the cap a setting is reported,
/// not run.
#[test]
fn memory_grows_as_the_representations_say() {
    let t = tasks(6);
    let (d1, d6) = (&t[0], &t[6]);
    assert_eq!(d6.dims(), 6);
    let ours = |task| {
        run_one(task, &Setting::anticipate(400.0, 0.9), 1, 200)
            .unwrap()
            .result
            .unwrap()
            .bytes
    };
    assert!(ours(d6) < 2 * ours(d1), "{} vs {}", ours(d6), ours(d1));
    let table = |task| {
        run_one(
            task,
            &Setting::TdReward {
                bins: 10,
                alpha: 0.1,
            },
            1,
            200,
        )
        .unwrap()
        .result
        .unwrap()
        .bytes
    };
    assert_eq!(table(d1), 10 * 8);
    assert_eq!(table(d6), 1_000_000 * 8);
    let big = run_one(
        d6,
        &Setting::TdReward {
            bins: 50,
            alpha: 0.1,
        },
        1,
        200,
    )
    .unwrap();
    let too_big = big.result.unwrap_err();
    assert_eq!(too_big.entries, 50f64.powi(6));
}

#[test]
fn a_quick_run_is_deterministic() {
    let options = Options::new(2, 500, 2, true).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let csv = |name: &str| {
        let path = dir.path().join(name);
        run(&options, |_, _| {}).unwrap().write_csv(&path).unwrap();
        std::fs::read_to_string(path).unwrap()
    };
    let (a, b) = (csv("a.csv"), csv("b.csv"));
    // Everything but the timings is a function of the seeds.
    let strip = |csv: &str| {
        csv.lines()
            .map(|l| l.rsplitn(3, ',').nth(2).unwrap_or(l).to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(a.lines().count(), 1 + 3 * 6 * 2);
    assert_eq!(strip(&a), strip(&b));
}

/// Regression: runs were grouped by `chunks(seeds)`, relying on each (task, setting)'s seeds
/// being next to each other. Runs ordered by seed instead give the same summaries.
#[test]
fn summaries_group_runs_by_task_and_setting_whatever_their_order() {
    let options = Options::new(2, 200, 1, true).unwrap();
    let c = run(&options, |_, _| {}).unwrap();
    let mut shuffled = c.clone();
    shuffled.runs.sort_by_key(|r| r.seed);
    assert_ne!(shuffled.runs[1].seed, c.runs[1].seed);
    let key = |s: &anticipate_experiments::compare::Summary| {
        (
            s.task.to_string(),
            s.setting.to_string(),
            s.anticipated,
            s.error.0.to_bits(),
            s.error.1.to_bits(),
        )
    };
    let mut a: Vec<_> = c.summaries().iter().map(key).collect();
    let mut b: Vec<_> = shuffled.summaries().iter().map(key).collect();
    assert_eq!(a.len(), 2 * 6, "2 tasks × 6 quick settings");
    a.sort();
    b.sort();
    assert_eq!(a, b);
}
