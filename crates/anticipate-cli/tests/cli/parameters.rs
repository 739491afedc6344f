//! Issue 11: scale-free parameters, `--memory`, and the summary's report of what it saw,
//! with each warning triggered once and silent on the paper's robot.

use crate::anticipate;
use std::path::Path;

fn run(args: &[&str], stdin: Option<&str>) -> (bool, serde_json::Value, String) {
    let mut all = vec!["learn"];
    all.extend_from_slice(args);
    let o = match stdin {
        None => anticipate(&all),
        Some(text) => {
            use std::io::Write;
            let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_anticipate"))
                .args(&all)
                .stdin(std::process::Stdio::piped())
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            // A run that refuses its flags exits before reading: the pipe may be closed.
            let _ = child.stdin.take().unwrap().write_all(text.as_bytes());
            child.wait_with_output().unwrap()
        }
    };
    let out = String::from_utf8(o.stdout).unwrap();
    let err = String::from_utf8(o.stderr).unwrap();
    let v = serde_json::from_str(&out).unwrap_or(serde_json::Value::Null);
    (o.status.success(), v, err)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// The paper's robot at its defaults, as `anticipate koala` writes it (S, r, t).
fn robot(dir: &Path) -> String {
    let out = dir.join("koala");
    let o = anticipate(&["koala", "--no-plots", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    out.join("trace.csv").to_str().unwrap().to_string()
}

fn codes(summary: &serde_json::Value) -> Vec<String> {
    summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["warning"].as_str().unwrap().to_string())
        .collect()
}

/// Two columns of different units, a reward bump near x = 400, v = −2 and one of other
/// scale near x = 100; `cx`, `cv` and `cr` rescale x, v and the reward.
fn two_scales(cx: f64, cv: f64, cr: f64) -> String {
    let mut s = String::from("x,v,r\n");
    for t in 0..3000 {
        let x = 250.0 + 200.0 * (t as f64 * 0.013).sin();
        let v = 3.0 * (t as f64 * 0.031).cos();
        let r = (-((x - 400.0) / 25.0).powi(2)).exp() * (-((v + 2.0) / 1.0).powi(2)).exp()
            + 0.3 * (-((x - 100.0) / 25.0).powi(2)).exp();
        s.push_str(&format!("{},{},{}\n", x * cx, v * cv, r * cr));
    }
    s
}

#[test]
fn the_papers_robot_gives_no_warning_at_its_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let trace = robot(dir.path());
    for rule in ["discount", "power"] {
        let (ok, v, err) = run(
            &[
                "--input",
                &trace,
                "--sensation",
                "S",
                "--reward",
                "r",
                "--time",
                "t",
                "--forgetting",
                rule,
            ],
            None,
        );
        assert!(ok, "{err}");
        assert_eq!(codes(&v), Vec::<String>::new(), "{rule}: {err}");
        assert!(!err.contains("warning"), "{err}");
        // And what it saw is reported.
        let seen = &v["seen"];
        assert_eq!(seen["rows"], 4000);
        assert!(seen["columns"]["S"]["range"].as_f64().unwrap() > 400.0);
        assert!(seen["reward"]["rows_above_median"].as_u64().unwrap() > 0);
        assert!(v["effective_samples"]["desired"].as_f64().unwrap() >= 1.0);
        assert!(v["effective_samples"]["desired_max"]["S"].as_f64().unwrap() >= 1.0);
    }
}

#[test]
fn scale_free_on_the_robot_finds_both_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let trace = robot(dir.path());
    let (ok, v, err) = run(
        &[
            "--input",
            &trace,
            "--sensation",
            "S",
            "--reward",
            "r",
            "--time",
            "t",
            "--scale-free",
        ],
        None,
    );
    assert!(ok, "{err}");
    assert_eq!(codes(&v), Vec::<String>::new(), "{err}");
    let max = v["learned"]["desired_max"]["S"].as_f64().unwrap();
    let min = v["learned"]["desired_min"]["S"].as_f64().unwrap();
    assert!(
        (max - 425.0).abs() < 10.0 && (min - 75.0).abs() < 10.0,
        "{max} {min}"
    );
    assert_eq!(v["scales"]["columns"]["S"]["source"], "measured");
}

#[test]
fn koala_scale_free_at_its_defaults_is_the_paper_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let runs = [
        vec!["koala", "--no-plots", "--out", a.to_str().unwrap()],
        vec![
            "koala",
            "--no-plots",
            "--scale-free",
            "--out",
            b.to_str().unwrap(),
        ],
    ];
    for r in &runs {
        assert!(anticipate(r).status.success());
    }
    let read = |p: &Path| std::fs::read(p.join("trace.csv")).unwrap();
    assert_eq!(read(&a), read(&b));
}

#[test]
fn rescaled_columns_and_reward_learn_the_same_up_to_the_factor() {
    let dir = tempfile::tempdir().unwrap();
    let base = write(dir.path(), "base.csv", &two_scales(1.0, 1.0, 1.0));
    let args = |input: &str| {
        run(
            &[
                "--input",
                input,
                "--sensation",
                "x,v",
                "--reward",
                "r",
                "--scale-free",
            ],
            None,
        )
    };
    let (ok, v0, err) = args(&base);
    assert!(ok, "{err}");
    for (cx, cv, cr) in [(1e-3, 1e3, 1e3), (1e3, 1e-3, 1e-3), (7.0, 0.3, 50.0)] {
        let p = write(dir.path(), "scaled.csv", &two_scales(cx, cv, cr));
        let (ok, v, err) = args(&p);
        assert!(ok, "{err}");
        for (name, c, range) in [("x", cx, 400.0), ("v", cv, 6.0)] {
            for out in [
                "desired",
                "avoided",
                "desired_max",
                "desired_min",
                "avoided_max",
                "avoided_min",
            ] {
                let a = v0["learned"][out][name].as_f64().unwrap() * c;
                let b = v["learned"][out][name].as_f64().unwrap();
                assert!(
                    (a - b).abs() <= 1e-6 * range * c,
                    "{out}.{name} at ({cx}, {cv}, {cr}): {a} vs {b}"
                );
            }
        }
    }
    // Without --scale-free the same rescaling changes what is learned.
    let p = write(dir.path(), "small.csv", &two_scales(1e-3, 1.0, 1.0));
    let (_, absolute, _) = run(
        &["--input", &p, "--sensation", "x,v", "--reward", "r"],
        None,
    );
    let (_, absolute0, _) = run(
        &["--input", &base, "--sensation", "x,v", "--reward", "r"],
        None,
    );
    let a = absolute0["learned"]["desired_max"]["x"].as_f64().unwrap() * 1e-3;
    let b = absolute["learned"]["desired_max"]["x"].as_f64().unwrap();
    assert!((a - b).abs() > 1e-3 * 0.4, "{a} {b}");
    assert!(codes(&absolute).contains(&"l_range_small".to_string()));
}

#[test]
fn scale_free_on_a_pipe_needs_every_spread_and_then_works() {
    let text = two_scales(1.0, 1.0, 1.0);
    let (ok, _, err) = run(
        &["--sensation", "x,v", "--reward", "r", "--scale-free"],
        Some(&text),
    );
    assert!(!ok);
    assert!(err.contains("missing: x, v, r"), "{err}");
    assert!(err.contains("--scale x=RANGE,v=RANGE,r=RANGE"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &text);
    let (ok, from_file, err) = run(
        &[
            "--input",
            &file,
            "--sensation",
            "x,v",
            "--reward",
            "r",
            "--scale-free",
        ],
        None,
    );
    assert!(ok, "{err}");
    // The measured spreads, given on the pipe, learn the same bits.
    let spread = |n: &str| {
        from_file["scales"]["columns"][n]["spread"]
            .as_f64()
            .unwrap()
    };
    let r = from_file["scales"]["reward"]["spread"].as_f64().unwrap();
    let given = format!("x={},v={},r={}", spread("x"), spread("v"), r);
    let (ok, piped, err) = run(
        &[
            "--sensation",
            "x,v",
            "--reward",
            "r",
            "--scale-free",
            "--scale",
            &given,
        ],
        Some(&text),
    );
    assert!(ok, "{err}");
    assert_eq!(piped["learned"], from_file["learned"]);
    assert_eq!(piped["scales"]["columns"]["x"]["source"], "given");
}

#[test]
fn scale_free_flags_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &two_scales(1.0, 1.0, 1.0));
    let base = [
        "--input",
        file.as_str(),
        "--sensation",
        "x,v",
        "--reward",
        "r",
    ];
    let fails = |extra: &[&str], want: &str| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        let (ok, _, err) = run(&a, None);
        assert!(!ok && err.contains(want), "{extra:?}: {err}");
    };
    fails(&["--scale-free", "--k", "3"], "cannot be used with");
    fails(&["--k-range", "3"], "--k-range needs --scale-free");
    fails(&["--scale", "x=2"], "--scale needs --scale-free");
    fails(&["--scale-free", "--k-range", "0"], "invalid --k-range = 0");
    fails(
        &["--scale-free", "--l-range", "-1"],
        "invalid --l-range = -1",
    );
    fails(&["--scale-free", "--scale", "x"], "expected NAME=RANGE");
    fails(
        &["--scale-free", "--scale", "x=big"],
        "\"big\" is not a number",
    );
    fails(
        &["--scale-free", "--scale", "z=2"],
        "\"z\", which is neither",
    );
    fails(
        &["--scale-free", "--scale", "x=0"],
        "the spread of \"x\" is 0",
    );
    fails(&["--scale-free", "--scale", "x=1,x=2"], "given twice");
    fails(&["--memory", "0"], "invalid --memory = 0");
    fails(&["--memory", "5", "--gamma", "0.5"], "cannot be used with");
    fails(
        &["--memory", "5", "--forgetting", "power"],
        "under --forgetting power",
    );
}

#[test]
fn scale_free_resumes_bit_identically_and_refuses_other_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let text = two_scales(1.0, 1.0, 1.0);
    let whole = write(dir.path(), "whole.csv", &text);
    let lines: Vec<&str> = text.lines().collect();
    let half = write(dir.path(), "half.csv", &(lines[..1500].join("\n") + "\n"));
    let state = dir.path().join("s.json");
    let s = state.to_str().unwrap();
    let args = |input: &str| {
        vec![
            "--input",
            input,
            "--sensation",
            "x,v",
            "--reward",
            "r",
            "--scale-free",
            "--state",
            s,
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let call = |a: Vec<String>| {
        let refs: Vec<&str> = a.iter().map(|x| x.as_str()).collect();
        run(&refs, None)
    };
    let (ok, one_go, err) = call(args(&whole));
    assert!(ok, "{err}");
    std::fs::remove_file(&state).unwrap();
    // The first half, then the whole file, which resumes after the first half: its spreads are
    // those measured on the half, kept in the state (not measured again).
    let (ok, _, err) = call(args(&half));
    assert!(ok, "{err}");
    std::fs::copy(&whole, &half).unwrap();
    let (ok, resumed, err) = call(args(&half));
    assert!(ok, "{err}");
    assert_eq!(resumed["resumed_after"], 1499);
    assert_eq!(resumed["scales"]["measured_on"], serde_json::json!(half));
    // The half's x range is smaller than the whole's: k and l differ from one go.
    assert_ne!(resumed["parameters"], one_go["parameters"]);
    let mut other = args(&half);
    other.extend(["--k-range".into(), "300".into()]);
    let (ok, _, err) = call(other);
    assert!(
        !ok && err.contains("saved with k·range = 400, l·range = 50; given 300, 50"),
        "{err}"
    );
    let mut absolute = args(&half);
    absolute.retain(|a| a != "--scale-free");
    let (ok, _, err) = call(absolute);
    assert!(!ok && err.contains("saved scale-free"), "{err}");
}

#[test]
fn scale_free_state_then_resumed_equals_one_go_when_the_ranges_are_given() {
    let dir = tempfile::tempdir().unwrap();
    let text = two_scales(1.0, 1.0, 1.0);
    let lines: Vec<&str> = text.lines().collect();
    let whole = write(dir.path(), "whole.csv", &text);
    let part = write(dir.path(), "part.csv", &(lines[..1000].join("\n") + "\n"));
    let scale = "x=400,v=6,r=1.3";
    let state = dir.path().join("s.json");
    let s = state.to_str().unwrap();
    let base = [
        "--sensation",
        "x,v",
        "--reward",
        "r",
        "--scale-free",
        "--scale",
        scale,
    ];
    let with = |input: &str, state: Option<&str>| {
        let mut a = base.to_vec();
        a.extend(["--input", input]);
        if let Some(s) = state {
            a.extend(["--state", s]);
        }
        run(&a, None)
    };
    let (_, one_go, _) = with(&whole, None);
    assert!(with(&part, Some(s)).0);
    std::fs::copy(&whole, &part).unwrap();
    let (ok, resumed, err) = with(&part, Some(s));
    assert!(ok, "{err}");
    assert_eq!(resumed["learned"], one_go["learned"]);
    assert_eq!(resumed["effective_samples"], one_go["effective_samples"]);
    assert_eq!(resumed["seen"], one_go["seen"]);
}

#[test]
fn memory_sets_gamma() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &two_scales(1.0, 1.0, 1.0));
    let (ok, v, err) = run(
        &[
            "--input",
            &file,
            "--sensation",
            "x,v",
            "--reward",
            "r",
            "--memory",
            "20",
        ],
        None,
    );
    assert!(ok, "{err}");
    assert_eq!(v["parameters"]["gamma"], (-1.0f64 / 20.0).exp());
}

// Each warning, triggered.

#[test]
fn a_constant_reward_is_reported() {
    let mut text = String::from("x,r\n");
    for t in 0..500 {
        text.push_str(&format!("{},-1\n", t % 50));
    }
    let (ok, v, err) = run(&["--sensation", "x", "--reward", "r"], Some(&text));
    assert!(ok, "{err}");
    assert_eq!(codes(&v), ["reward_constant"]);
    assert!(
        err.contains("warning: the reward r was -1 on every one of the 500 rows"),
        "{err}"
    );
}

#[test]
fn a_nearly_constant_reward_is_reported() {
    let mut text = String::from("x,r\n");
    for t in 0..500 {
        text.push_str(&format!(
            "{},{}\n",
            t % 500,
            if t == 300 { 0.001 } else { 0.0 }
        ));
    }
    let (ok, v, err) = run(&["--sensation", "x", "--reward", "r"], Some(&text));
    assert!(ok, "{err}");
    assert!(
        codes(&v).contains(&"reward_nearly_constant".to_string()),
        "{err}"
    );
    assert!(
        err.contains("k·(reward range) = 400 · 0.001 = 0.4 < 1"),
        "{err}"
    );
}

#[test]
fn l_too_small_and_too_large_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let trace = robot(dir.path());
    let base = [
        "--input",
        trace.as_str(),
        "--sensation",
        "S",
        "--reward",
        "r",
    ];
    let mut small = base.to_vec();
    small.extend(["--l", "0.001"]);
    let (_, v, err) = run(&small, None);
    assert_eq!(codes(&v), ["l_range_small"], "{err}");
    assert_eq!(v["warnings"][0]["column"], "S");
    let mut large = base.to_vec();
    large.extend(["--l", "100"]);
    let (_, v, err) = run(&large, None);
    assert_eq!(codes(&v), ["l_range_large"], "{err}");
    assert!(err.contains("as l = ∞"), "{err}");
}

#[test]
fn the_run_in_before_the_first_reward_is_reported() {
    // The robot first drives out to 900 and back with no reward at all, then sweeps
    // 100–500 where a reward waits at 300: desired_max still holds the run-in's far end.
    let mut text = String::from("x,r\n");
    for t in 0..900 {
        text.push_str(&format!("{},0\n", t));
    }
    for t in 0..3000 {
        let x = 300.0 + 200.0 * (t as f64 * 0.02).sin();
        text.push_str(&format!(
            "{x},{}\n",
            (-((x - 300.0) / 20.0f64).powi(2)).exp()
        ));
    }
    let (ok, v, err) = run(&["--sensation", "x", "--reward", "r"], Some(&text));
    assert!(ok, "{err}");
    assert_eq!(codes(&v), ["run_in"], "{err}");
    assert!(err.contains("desired_max = "), "{err}");
    assert!(err.contains("before the first reward (row 9"), "{err}");
}

#[test]
fn best_rewards_not_seen_again_are_reported() {
    // A reward at x = 50 during the first sweep only, then 4000 rows without one.
    let mut text = String::from("x,r\n");
    for t in 0..5000 {
        let x = (t % 200) as f64;
        let r = if t < 200 {
            (-((x - 50.0) / 10.0f64).powi(2)).exp()
        } else {
            0.0
        };
        text.push_str(&format!("{x},{r}\n"));
    }
    let (ok, v, err) = run(&["--sensation", "x", "--reward", "r"], Some(&text));
    assert!(ok, "{err}");
    assert!(codes(&v).contains(&"not_confirmed".to_string()), "{err}");
    assert!(err.contains("were last seen at row"), "{err}");
    // Under the paper's other rule nothing is forgotten: the desired sensation still rests
    // on the early reward, and nothing is reported.
    let (_, v, _) = run(
        &["--sensation", "x", "--reward", "r", "--forgetting", "power"],
        Some(&text),
    );
    assert!(!codes(&v).contains(&"not_confirmed".to_string()), "{v}");
    let desired = v["learned"]["desired"]["x"].as_f64().unwrap();
    assert!((desired - 50.0).abs() < 5.0, "{desired}");
    // Best rewards at the very start are confirmations too (regression: the running median
    // of the first rows was their own reward, so they never counted).
    let mut early = String::from("x,r\n");
    for t in 0..20_000 {
        let r = if t < 5 {
            1.0
        } else {
            0.01 * ((t * 7919 % 200) as f64 / 100.0 - 1.0)
        };
        early.push_str(&format!("{t},{r}\n"));
    }
    let (_, v, err) = run(&["--sensation", "x", "--reward", "r"], Some(&early));
    assert!(codes(&v).contains(&"not_confirmed".to_string()), "{err}");
}

#[test]
fn the_run_in_is_reported_under_reward_noise() {
    // The README's known case: the robot starts at 0 heading backwards, so desired_min keeps
    // the start; its reward noise (0.01, k·noise = 4) must not pass for the first reward.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("start0");
    let o = anticipate(&[
        "koala",
        "--no-plots",
        "--start",
        "0",
        "--heading",
        "backwards",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let trace = out.join("trace.csv");
    let (ok, v, err) = run(
        &[
            "--input",
            trace.to_str().unwrap(),
            "--sensation",
            "S",
            "--reward",
            "r",
            "--time",
            "t",
        ],
        None,
    );
    assert!(ok, "{err}");
    assert_eq!(codes(&v), ["run_in"], "{err}");
    assert!(
        err.contains("desired_min = 15.91 (since then 73.17)"),
        "{err}"
    );
}

// Regressions from the cold test of issue 11.

#[test]
fn an_infinite_k_is_saved_and_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let text = two_scales(1.0, 1.0, 1.0);
    let lines: Vec<&str> = text.lines().collect();
    let part = write(dir.path(), "part.csv", &(lines[..1000].join("\n") + "\n"));
    let state = dir.path().join("s.json");
    let s = state.to_str().unwrap();
    let args = |input: &str| {
        run(
            &[
                "--input",
                input,
                "--sensation",
                "x,v",
                "--reward",
                "r",
                "--k",
                "inf",
                "--state",
                s,
            ],
            None,
        )
    };
    let (ok, v, err) = args(&part);
    assert!(ok, "{err}");
    assert_eq!(v["parameters"]["k"], "inf");
    std::fs::write(&part, &text).unwrap();
    let (ok, v, err) = args(&part);
    assert!(ok, "{err}");
    assert_eq!(v["resumed_after"], 999);
}

#[test]
fn a_pipe_given_as_a_path_is_not_measured() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &two_scales(1.0, 1.0, 1.0));
    let o = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "cat {file} | {} learn --input /dev/stdin --sensation x,v --reward r --scale-free",
            env!("CARGO_BIN_EXE_anticipate")
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("missing: x, v, r"), "{err}");
}

#[test]
fn measuring_skips_the_rows_learning_skips() {
    // A row whose time does not increase, with huge values: skipped by learning, and so by
    // measuring (regression: it set the ranges).
    let mut text = String::from("t,x,r\n");
    for t in 0..400 {
        text.push_str(&format!(
            "{t},{},{}\n",
            t % 100,
            if t % 100 == 40 { 1 } else { 0 }
        ));
    }
    text.push_str("5,1000000,1000\n");
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &text);
    let (ok, v, err) = run(
        &[
            "--input",
            &file,
            "--sensation",
            "x",
            "--reward",
            "r",
            "--time",
            "t",
            "--scale-free",
            "--skip-invalid",
        ],
        None,
    );
    assert!(ok, "{err}");
    assert_eq!(v["rows_skipped"], 1);
    assert_eq!(v["scales"]["columns"]["x"]["spread"], 99.0);
    assert!(v["scales"]["reward"]["spread"].as_f64().unwrap() > 0.9);
}

#[test]
fn a_range_beyond_a_double_is_refused() {
    let text = "x,r\n1e308,1\n-1e308,0\n0,0\n";
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", text);
    let (ok, _, err) = run(
        &[
            "--input",
            &file,
            "--sensation",
            "x",
            "--reward",
            "r",
            "--scale-free",
        ],
        None,
    );
    assert!(!ok);
    assert!(
        err.contains("the spread of \"x\" is too large for a double"),
        "{err}"
    );
    assert!(err.contains("give --scale x=SPREAD"), "{err}");
}

#[test]
fn many_rewards_scale_free_find_the_furnace() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("furnace.csv");
    let o = anticipate(&[
        "simulate",
        "furnace",
        "--seed",
        "1",
        "--rows",
        "20000",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let (ok, v, err) = run(
        &[
            "--input",
            csv.to_str().unwrap(),
            "--sensation",
            "temperature",
            "--reward",
            "reward",
            "--many",
            "--scale-free",
        ],
        None,
    );
    assert!(ok, "{err}");
    let best = &v["anticipated"]["rewards"][0]["sensation"]["temperature"];
    assert!((best.as_f64().unwrap() - 1100.0).abs() < 10.0, "{v}");
}

#[test]
fn flags_named_in_errors_are_the_ones_given() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "log.csv", &two_scales(1.0, 1.0, 1.0));
    let base = [
        "--input",
        file.as_str(),
        "--sensation",
        "x,v",
        "--reward",
        "r",
    ];
    let fails = |extra: &[&str], want: &str| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        let (ok, _, err) = run(&a, None);
        assert!(!ok && err.contains(want), "{extra:?}: {err}");
    };
    fails(&["--memory", "1e-300"], "invalid --memory = 1e-300");
    fails(
        &["--scale-free", "--l-range", "5e-324"],
        "invalid --l-range",
    );
    fails(
        &["--scale-free", "--l-range", "inf"],
        "invalid --l-range = inf",
    );
    let (ok, _, err) = run(
        &[
            "--input",
            "/nonexistent.csv",
            "--sensation",
            "x",
            "--reward",
            "r",
            "--scale-free",
        ],
        None,
    );
    assert!(!ok && !err.contains("--scale"), "{err}");
    let o = anticipate(&[
        "koala",
        "--no-plots",
        "--memory",
        "9.49",
        "--out",
        dir.path().join("k").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--forgetting discount"),
        "{err}"
    );
    let o = anticipate(&[
        "koala",
        "--no-plots",
        "--scale-free",
        "--peak",
        "0",
        "--out",
        dir.path().join("k").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("needs a reward that varies"),
        "{err}"
    );
}
