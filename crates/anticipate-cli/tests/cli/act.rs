//! `anticipate act` writes its files with the seeds and every method; its bad flags are
//! refused by name.

use crate::anticipate;

#[test]
fn act_writes_its_files_with_every_method_and_seed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("act");
    let o = anticipate(&[
        "act",
        "--task",
        "arena",
        "--sensors",
        "landmarks",
        "--regime",
        "foraging",
        "--steps",
        "400",
        "--seeds",
        "2",
        "--first-seed",
        "5",
        "--window",
        "50",
        "--rewards",
        "110:390:1;400:120:0.5",
        "--punishments",
        "380:400:1",
        "--start",
        "100:120.5",
        "--spiral",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "per_seed.csv",
        "curves.csv",
        "learning_curves.png",
        "map.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seeds"], serde_json::json!([5, 6]));
    assert_eq!(summary["sensors"], "landmarks");
    assert_eq!(
        summary["layout"]["start"],
        serde_json::json!([100.0, 120.5])
    );
    assert_eq!(summary["agent_params"]["spiral"], 20.0);
    // Each run's agent takes its run's seed: the shared parameters have none.
    assert_eq!(summary["agent_params"]["seed"], serde_json::Value::Null);
    for m in [
        "anticipate",
        "oracle",
        "random",
        "q-learning",
        "sarsa-tiles",
    ] {
        assert!(summary["methods"][m]["bytes"].is_number(), "{m}");
    }
    let csv = std::fs::read_to_string(out.join("per_seed.csv")).unwrap();
    // A header and 2 seeds for each of the 5 methods.
    assert_eq!(csv.lines().count(), 1 + 2 * 5);
}

#[test]
fn act_refuses_flags_of_the_other_task() {
    let o = anticipate(&["act", "--task", "corridor", "--sensors", "landmarks"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sensors landmarks"));
    let o = anticipate(&["act", "--task", "arena", "--rewards", "1:2:3:4"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--rewards"));
    // A cold test: this was `invalid --rewards ""`, quoting the empty piece.
    let o = anticipate(&["act", "--task", "arena", "--rewards", "1:1;;2:2"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("invalid --rewards \"1:1;;2:2\": an empty bump"),
        "{err}"
    );
    let o = anticipate(&["act", "--steps", "199", "--window", "300"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains(
            "between 1 and the steps (199); the window's default is 200, or the steps if fewer"
        ),
        "{err}"
    );
    // A cold test: --spiral on the corridor was silently ignored.
    let o = anticipate(&["act", "--task", "corridor", "--spiral", "10"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--spiral is for --task arena"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A cold test: `--width 0` was blamed on "--bumps", a flag `act` does not have.
#[test]
fn act_names_a_bad_width_by_its_flag() {
    for width in ["0", "-5", "nan", "inf"] {
        for task in ["arena", "corridor"] {
            let o = anticipate(&["act", "--task", task, "--width", width, "--steps", "300"]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{task} {width}");
            assert!(err.contains("invalid --width = "), "{task} {width}: {err}");
            assert!(!err.contains("--bumps"), "{err}");
        }
    }
}

/// A cold test: `act --boxes 75,75`, `act --rewards "100:100;100:100"` and `koala --boxes
/// 75,75` ran, counting one bump as two, where `arena` refused a place given twice.
#[test]
fn a_place_given_twice_is_refused_by_every_command() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["act", "--boxes", "75,75"],
            "invalid --boxes = 75,75: expected one box per place",
        ),
        (
            &["act", "--task", "arena", "--rewards", "100:100;100:100"],
            "invalid --rewards: 100:100 is also given in --rewards",
        ),
        (
            &[
                "act",
                "--task",
                "arena",
                "--rewards",
                "100:100",
                "--punishments",
                "100:100",
            ],
            "invalid --punishments: 100:100 is also given in --rewards",
        ),
        (&["koala", "--boxes", "75,75"], "expected one box per place"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (args, message) in cases {
        let out = dir.path().join("out");
        let mut all = args.to_vec();
        all.extend(["--out", out.to_str().unwrap()]);
        let o = anticipate(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!out.join("summary.json").exists(), "{args:?}");
    }
}

/// The foraging summary carries the ceiling no policy can beat, and the agent's share of
/// it; the stationary one, `null` for both.
#[test]
fn act_reports_the_foraging_ceiling() {
    let dir = tempfile::tempdir().unwrap();
    for (regime, expected) in [("foraging", true), ("stationary", false)] {
        let out = dir.path().join(regime);
        let o = anticipate(&[
            "act",
            "--task",
            "corridor",
            "--regime",
            regime,
            "--steps",
            "2000",
            "--seeds",
            "1",
            "--window",
            "50",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let ceiling = &summary["ceiling_last_quarter"];
        assert_eq!(ceiling.is_number(), expected, "{regime}: {ceiling}");
        assert_eq!(summary["ratio_to_ceiling"].is_number(), expected);
        if expected {
            // Two boxes of height 1, drain 50, regrow 500, over the last 500 steps (below
            // the cap, the highest box's 1).
            let c = ceiling.as_f64().unwrap();
            assert!(
                (c - 2.0 * 50.0 * (1.0 + 500.0 / 500.0) / 500.0).abs() < 1e-12,
                "{c}"
            );
            for m in summary["methods"].as_object().unwrap().values() {
                assert!(m["mean_reward_last_quarter"].as_f64().unwrap() <= c + 0.01);
            }
        }
    }
}

/// From a cold test: the shortest run allowed ran only with a window typed by hand, and
/// with punishments alone `ratio_to_oracle` divided by the oracle's rate ≤ 0 (−81, or 2.07
/// for an agent that did worse). The window now defaults to the steps when fewer than 200,
/// and the ratio is null where the oracle earns nothing.
#[test]
fn a_short_run_takes_its_steps_as_the_window_and_a_ratio_needs_an_oracle_that_earns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("short");
    let o = anticipate(&[
        "act",
        "--task",
        "arena",
        "--punishments",
        "250:250",
        "--steps",
        "8",
        "--seeds",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["window"], 8);
    let oracle = summary["methods"]["oracle"]["mean_reward_last_quarter"]
        .as_f64()
        .unwrap();
    assert!(oracle <= 0.0, "{oracle}");
    assert!(
        summary["ratio_to_oracle"].is_null(),
        "{}",
        summary["ratio_to_oracle"]
    );
}

/// From a cold test: a negative number after a space was read as a flag by clap
/// ("unexpected argument '-1' found"), which names neither the flag nor the value.
#[test]
fn negative_positions_after_a_space_get_the_tasks_own_error() {
    for (args, expected) in [
        (
            &["--task", "arena", "--rewards", "-100:-100"][..],
            "invalid --rewards \"-100:-100\"",
        ),
        (
            &["--task", "arena", "--start", "-10:-10"][..],
            "invalid --start \"-10:-10\"",
        ),
        (
            &["--task", "corridor", "--boxes", "-5,100"][..],
            "invalid --boxes = -5,100",
        ),
    ] {
        let o = anticipate(&[&["act", "--steps", "100"][..], args].concat());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

/// A cold test: rewards of 0.1 were found and never collected (the agent's prominence is
/// 0.1 in reward units), and rewards of 10^8 earned a third of the oracle's. `act` says so,
/// and `--prominence` sets it: 0.01 collects rewards of 0.1.
#[test]
fn act_warns_of_rewards_out_of_scale_with_the_prominence() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("act");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "act",
            "--task",
            "arena",
            "--rewards",
            "110:390:0.1;400:120:0.1",
            "--steps",
            "3000",
            "--seeds",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = anticipate(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        (String::from_utf8_lossy(&o.stderr).into_owned(), summary)
    };
    let (stderr, _) = run(&[]);
    assert!(
        stderr.contains("less than twice the agent's prominence"),
        "{stderr}"
    );
    let (stderr, summary) = run(&["--prominence", "0.01"]);
    assert!(!stderr.contains("warning"), "{stderr}");
    assert_eq!(summary["agent_params"]["many"]["prominence"], 0.01);
    let ratio = summary["ratio_to_oracle"].as_f64().unwrap();
    assert!(ratio > 0.9, "{ratio}");
    let o = anticipate(&[
        "act",
        "--heights=-1,-1",
        "--steps",
        "100",
        "--prominence",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("the deepest punishment, -1, is less deep than twice"),
        "{stderr}"
    );
    let o = anticipate(&[
        "act",
        "--heights",
        "1e8,1e8",
        "--steps",
        "100",
        "--prominence",
        "-1",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("invalid --prominence = -1"));
}
