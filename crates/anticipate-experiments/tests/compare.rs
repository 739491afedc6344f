//! `anticipate compare`: a small seeded run whose outputs parse and whose read-outs fall in
//! the ranges docs/comparison.md measured.

use anticipate_experiments::compare::{run, run_one, tasks, Options, Setting, Task};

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
        (m.readout[0].at[0] - 60.0).abs() < 5.0 && (m.readout[1].at[0] - 320.0).abs() < 5.0,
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
    let (d1, d6) = (&t[0], &Task::Robot { noise: 5 });
    assert!(t.contains(d6));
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
    // Everything but the timings (column ns_per_update) is a function of the seeds.
    let strip = |csv: &str| {
        csv.lines()
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(10);
                f.join(",")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(
        a.lines().next().unwrap().split(',').nth(10),
        Some("ns_per_update")
    );
    // robot, corridor-4, corridor-7, arena, robot+1; 8 quick settings; 2 seeds.
    assert_eq!(a.lines().count(), 1 + 5 * 8 * 2);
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
    assert_eq!(a.len(), 3 * 8, "3 tasks × 8 quick settings");
    a.sort();
    b.sort();
    assert_eq!(a, b);
}

/// Issue 10's target on the corridor of four: `many` (the defaults, capacity 16) finds all
/// four bumps, each within 15 with a level of at least half its height, and reads out
/// nothing else, in 10/10 seeds, from 2000 samples (five passes over the corridor).
#[test]
fn many_finds_all_four_rewards_of_the_corridor_in_every_seed() {
    let many = Setting::Many(anticipate::ManyParams::new());
    for seed in 1..=10 {
        let m = run_one(&Task::Corridor, &many, seed, 2000)
            .unwrap()
            .result
            .unwrap();
        assert!(m.error <= 15.0 && m.spurious == 0, "seed {seed}: {m:?}");
        assert_eq!(m.readout.len(), 4, "seed {seed}: {:?}", m.readout);
    }
}

/// In the arena, the paper's system is read out by the points its per-component extremes
/// name. Its desired extremes pair the coordinates of the desired sensation's extremes,
/// which no reward needs to share: on seed 1 at least one named point is farther than 20
/// from both rewards, while `many` finds both rewards and both punishments within 20.
#[test]
fn per_component_extremes_name_points_that_are_no_reward_in_the_arena() {
    let arena = Task::Arena { noise: 0 };
    let ours = run_one(&arena, &Setting::anticipate(400.0, 0.9), 1, 4000)
        .unwrap()
        .result
        .unwrap();
    assert!(ours.spurious >= 1, "{:?}", ours.readout);
    let many = run_one(
        &arena,
        &Setting::Many(anticipate::ManyParams::new()),
        1,
        4000,
    )
    .unwrap()
    .result
    .unwrap();
    assert!(many.error <= 20.0 && many.spurious == 0, "{many:?}");
    assert!(many.closest_pass <= 20.0, "{}", many.closest_pass);
}
