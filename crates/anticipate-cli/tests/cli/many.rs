//! `anticipate koala --many` and `anticipate arena`: their files parse, the figures are not
//! blank, `learn` reads the arena's trace, and bad flags are named.

use crate::{anticipate, not_blank};

/// The shared check, and these figures' own height (fig12 and the map: at least 600).
fn png_not_blank(path: &Path) {
    not_blank(path);
    let img = image::open(path).unwrap();
    assert!(img.height() >= 600, "{}", path.display());
}
use std::path::Path;

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every entry of `anticipated` has the fields the issue asks for, and its sensation the
/// component names `keys`.
fn check_entries(anticipated: &serde_json::Value, keys: &[&str]) {
    assert!(anticipated["typical_reward"].is_number(), "{anticipated}");
    // The parameters the read-out depends on, with the background share.
    let p = &anticipated["parameters"];
    assert!(
        p["background"].is_number() && p["prominence"].is_number(),
        "{anticipated}"
    );
    for list in ["rewards", "punishments"] {
        for e in anticipated[list].as_array().unwrap() {
            for field in ["reward", "weight", "width"] {
                assert!(e[field].is_number(), "{list}: {e}");
            }
            assert!(e["visits"].as_u64().unwrap() >= 1, "{e}");
            assert!(e["last_seen"].is_u64(), "{e}");
            let names: Vec<&str> = e["sensation"]
                .as_object()
                .unwrap()
                .keys()
                .map(String::as_str)
                .collect();
            assert_eq!(names, keys, "{e}");
        }
    }
}

#[test]
fn koala_many_writes_fig12_and_the_anticipated_object() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let o = anticipate(&[
        "koala",
        "--many",
        "--capacity",
        "32",
        "--boxes",
        "75,250,425",
        "--heights",
        "1,-0.8,1",
        "--seed",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("many rewards (capacity 32)"), "{stdout}");
    assert!(stdout.contains("3/3 boxes found"), "{stdout}");
    png_not_blank(&out.join("fig12.png"));
    let svg = std::fs::read_to_string(out.join("fig12.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["seed"], 2);
    let a = &summary["anticipated"];
    check_entries(a, &["S"]);
    assert_eq!(a["parameters"]["capacity"], 32);
    let p = &a["punishments"][0];
    assert!(
        (p["sensation"]["S"].as_f64().unwrap() - 250.0).abs() < 15.0,
        "{p}"
    );
    assert!(p["reward"].as_f64().unwrap() < -0.4, "{p}");
    // The trace gains the entries' count, last.
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    assert!(header.ends_with(",anticipated"), "{header}");
    let last: Vec<&str> = trace.lines().last().unwrap().split(',').collect();
    let count: usize = last.last().unwrap().parse().unwrap();
    let listed =
        a["rewards"].as_array().unwrap().len() + a["punishments"].as_array().unwrap().len();
    assert_eq!(count, listed);

    // The same folder without --many: fig12 goes, and summary.json has no `anticipated`.
    let o = anticipate(&["koala", "--seed", "2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("fig12.png"));
    assert!(!out.join("fig12.png").exists());
    assert!(json(&out.join("summary.json")).get("anticipated").is_none());
}

#[test]
fn arena_writes_its_files_and_learn_reads_its_trace() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let o = anticipate(&[
        "arena",
        "--steps",
        "6000",
        "--seed",
        "3",
        "--extra-dims",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("paper: desired_max"), "{stdout}");
    png_not_blank(&out.join("map.png"));
    let svg = std::fs::read_to_string(out.join("map.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["seed"], 3);
    assert_eq!(summary["steps"], 6000);
    assert_eq!(summary["bumps"].as_array().unwrap().len(), 3);
    assert_eq!(summary["bumps"][2]["height"], -1.0);
    check_entries(&summary["anticipated"], &["extra_1", "x", "y"]);
    for name in anticipate::OUTPUTS {
        let v = &summary["paper"][name]["sensation"];
        assert!(
            v["x"].is_number() && v["y"].is_number() && v["extra_1"].is_number(),
            "{name}"
        );
    }
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.starts_with("t,x,y,extra_1,reward\n"));
    assert_eq!(trace.lines().count(), 1 + 6000);
    let o = anticipate(&[
        "learn",
        "--input",
        out.join("trace.csv").to_str().unwrap(),
        "--sensation",
        "x,y",
        "--reward",
        "reward",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // --no-plots into the same folder: no map left from the run before.
    let o = anticipate(&[
        "arena",
        "--steps",
        "500",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("map.png").exists() && !out.join("map.svg").exists());
}

#[test]
fn arena_layout_flags_replace_the_default_layout() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let o = anticipate(&[
        "arena",
        "--steps",
        "20000",
        "--rewards",
        "150:150,350:350",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = json(&out.join("summary.json"));
    let bumps = summary["bumps"].as_array().unwrap();
    assert_eq!(bumps.len(), 2);
    assert_eq!(
        bumps[1]["center"],
        serde_json::json!({"x": 350.0, "y": 350.0})
    );
    assert!(bumps.iter().all(|b| b["height"] == 1.0));
}

fn fails_with(args: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut all = args.to_vec();
    all.extend_from_slice(&["--out", dir.path().to_str().unwrap()]);
    let o = anticipate(&all);
    assert!(!o.status.success(), "{args:?} succeeded");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains(needle), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        !dir.path().join("summary.json").exists(),
        "nothing is written on a bad flag"
    );
}

#[test]
fn bad_flags_of_many_and_arena_are_named() {
    fails_with(
        &["koala", "--many", "--capacity", "100"],
        "invalid --capacity = 100: expected 4, 8, 16, 32 or 64",
    );
    fails_with(&["koala", "--capacity", "16"], "--capacity needs --many");
    fails_with(&["koala", "--heights", "1,2,3"], "invalid --heights");
    fails_with(&["koala", "--heights", "1,x"], "--heights");
    fails_with(&["arena", "--capacity", "5"], "invalid --capacity = 5");
    fails_with(&["arena", "--steps", "0"], "invalid --steps = 0");
    fails_with(
        &["arena", "--rewards", "110,390"],
        "invalid --rewards \"110\": expected X:Y",
    );
    fails_with(&["arena", "--punishments", "1:x"], "invalid --punishments");
    fails_with(
        &["arena", "--rewards", "600:100"],
        "invalid --rewards \"600:100\": expected a position X:Y inside the arena, 0 to 500 each",
    );
    fails_with(&["arena", "--width", "0"], "--width");
    fails_with(&["arena", "--sensor-noise", "-1"], "invalid --sensor-noise");
    fails_with(&["arena", "--k", "0"], "invalid --k = 0");
    // From a cold test: k = 0 read "(+∞ allowed)", where +∞ is refused; a place given
    // twice read as two bumps found; a negative position after a space was clap's.
    fails_with(
        &["arena", "--k", "0"],
        "invalid --k = 0: expected a finite number > 0",
    );
    fails_with(
        &["arena", "--rewards", "100:100,100:100"],
        "invalid --rewards: 100:100 is also given in --rewards; expected one bump per place",
    );
    fails_with(
        &["arena", "--rewards", "100:100", "--punishments", "100:100"],
        "invalid --punishments: 100:100 is also given in --rewards",
    );
    fails_with(
        &["arena", "--rewards", "-100:-100"],
        "invalid --rewards \"-100:-100\": expected a position X:Y inside the arena",
    );
}

#[test]
fn learn_many_names_the_k_it_can_take() {
    let o = anticipate(&[
        "learn",
        "--input",
        "-",
        "--sensation",
        "x",
        "--reward",
        "r",
        "--many",
        "--k",
        "0",
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("invalid --k = 0: expected a finite number > 0"),
        "{stderr}"
    );
}

/// `learn --many` on koala's trace finds what `koala --many` found on the same samples,
/// entry for entry: the same learner, fed the same rows with durations of 1.
#[test]
fn learn_many_on_koalas_trace_finds_what_koala_found() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let o = anticipate(&[
        "koala",
        "--many",
        "--boxes",
        "60,190,320,450",
        "--heights",
        "1,0.5,-0.8,0.35",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let koala = json(&out.join("summary.json"))["anticipated"].clone();
    let trace = out.join("trace.csv");
    let learn_trace = dir.path().join("learn-trace.csv");
    let o = anticipate(&[
        "learn",
        "--input",
        trace.to_str().unwrap(),
        "--sensation",
        "S",
        "--reward",
        "r",
        "--many",
        "--trace",
        learn_trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let learned: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let learned = &learned["anticipated"];
    check_entries(learned, &["S"]);
    assert_eq!(learned["typical_reward"], koala["typical_reward"]);
    for list in ["rewards", "punishments"] {
        let (a, b) = (
            koala[list].as_array().unwrap(),
            learned[list].as_array().unwrap(),
        );
        assert_eq!(a.len(), b.len(), "{list}: {koala} against {learned}");
        for (x, y) in a.iter().zip(b) {
            for field in ["reward", "weight", "visits", "width"] {
                assert_eq!(x[field], y[field], "{list} {field}");
            }
            assert_eq!(x["sensation"]["S"], y["sensation"]["S"]);
            // koala counts steps from 0, learn rows from 1.
            assert_eq!(
                x["last_seen"].as_u64().unwrap() + 1,
                y["last_seen"].as_u64().unwrap()
            );
        }
    }
    // Three rewards and the punishment at 320 are read out.
    let strong = |list: &str| {
        learned[list]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["reward"].as_f64().unwrap().abs() >= 0.2)
            .count()
    };
    assert_eq!(
        (strong("rewards"), strong("punishments")),
        (3, 1),
        "{learned}"
    );
    // The trace's last column is the count of entries.
    let text = std::fs::read_to_string(&learn_trace).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",anticipated"));
    let last: usize = text
        .lines()
        .last()
        .unwrap()
        .rsplit(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(
        last,
        learned["rewards"].as_array().unwrap().len()
            + learned["punishments"].as_array().unwrap().len()
    );
}

/// A state saved with --many resumes only with --many at the same capacity; rerunning on the
/// grown log gives the entries of one go.
/// 1200 rows `t,x,r` of the robot's sweep over 0–500 at 2.5 a row, `dt` time units apart:
/// a reward at 100, a punishment at 350, both 20 wide.
fn sweep_log(dt: f64) -> String {
    let mut text = String::from("t,x,r\n");
    for i in 0..1200 {
        let phase = (i * 5) % 2000;
        let x = if phase <= 1000 { phase } else { 2000 - phase } as f64 / 2.0;
        let r = (-0.5 * ((x - 100.0) / 20.0).powi(2)).exp()
            - (-0.5 * ((x - 350.0) / 20.0).powi(2)).exp();
        text.push_str(&format!("{},{x},{r}\n", i as f64 * dt));
    }
    text
}

#[test]
fn learn_many_resumes_and_refuses_a_change_of_learner() {
    let dir = tempfile::tempdir().unwrap();
    // 2.5 a row, as the robot moves, at half a time unit a row.
    let text = sweep_log(0.5);
    let cut = text.match_indices('\n').nth(500).unwrap().0 + 1;
    let log = dir.path().join("log.csv");
    std::fs::write(&log, &text[..cut]).unwrap();
    let state = dir.path().join("s.json");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "learn",
            "--input",
            log.to_str().unwrap(),
            "--sensation",
            "x",
            "--reward",
            "r",
            "--time",
            "t",
            "--state",
            state.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        let refs: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        anticipate(&refs)
    };
    assert!(run(&["--many"]).status.success());
    std::fs::write(&log, &text).unwrap();
    for (extra, needle) in [
        (&[][..], "saved with many rewards at capacity 16"),
        (
            &["--many", "--capacity", "8"][..],
            "given many rewards at capacity 8",
        ),
        (
            &["--many", "--prominence", "0.2"][..],
            "saved with many rewards at prominence 0.1 and smoothing 0.7, given 0.2 and 0.7",
        ),
    ] {
        let o = run(extra);
        assert!(!o.status.success());
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{extra:?}"
        );
    }
    let o = run(&["--many"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let resumed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(resumed["resumed_after"], 500);
    let once = dir.path().join("once.json");
    let o = anticipate(&[
        "learn",
        "--input",
        log.to_str().unwrap(),
        "--sensation",
        "x",
        "--reward",
        "r",
        "--time",
        "t",
        "--many",
        "--state",
        once.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let one: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(resumed["anticipated"], one["anticipated"]);
    // The entries are dated by the log's own time stamps.
    let reward = &one["anticipated"]["rewards"][0];
    assert!((reward["sensation"]["x"].as_f64().unwrap() - 100.0).abs() < 5.0);
    let t = reward["last_seen"].as_f64().unwrap();
    assert!(t > 0.0 && t <= 599.5 && (t * 2.0).fract() == 0.0, "{t}");
}

#[test]
fn learn_many_flags_are_named() {
    for (args, needle) in [
        (&["--capacity", "8"][..], "--capacity needs --many"),
        (&["--many", "--capacity", "5"][..], "invalid --capacity = 5"),
        (&["--prominence", "0.2"][..], "--prominence needs --many"),
        (&["--smoothing", "0.5"][..], "--smoothing needs --many"),
        (
            &["--many", "--prominence", "-1"][..],
            "invalid --prominence = -1",
        ),
        (
            &["--many", "--smoothing", "1.5"][..],
            "invalid --smoothing = 1.5",
        ),
    ] {
        let mut all = vec!["learn", "--sensation", "x", "--reward", "r"];
        all.extend_from_slice(args);
        let o = anticipate(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn learn_many_smoothing_follows_the_time_unit() {
    // The robot's sweep with rows 0.01 time units apart: the default smoothing, 0.7 per unit
    // of time, then averages over ~280 rows and blurs the bumps; --smoothing 0.7^100 smooths
    // per row as the default does at one row per unit.
    let dir = tempfile::tempdir().unwrap();
    let text = sweep_log(0.01);
    let log = dir.path().join("fast.csv");
    std::fs::write(&log, &text).unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec![
            "learn",
            "--input",
            log.to_str().unwrap(),
            "--sensation",
            "x",
            "--reward",
            "r",
            "--time",
            "t",
            "--many",
        ];
        a.extend_from_slice(extra);
        let o = anticipate(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        s["anticipated"].clone()
    };
    let near = |a: &serde_json::Value, list: &str, x: f64| {
        a[list].as_array().unwrap().iter().any(|e| {
            (e["sensation"]["x"].as_f64().unwrap() - x).abs() < 5.0
                && e["reward"].as_f64().unwrap().abs() > 0.5
        })
    };
    let blurred = run(&[]);
    assert!(!near(&blurred, "punishments", 350.0), "{blurred}");
    let per_row = format!("{}", 0.7f64.powi(100));
    let sharp = run(&["--smoothing", &per_row]);
    assert!(near(&sharp, "rewards", 100.0), "{sharp}");
    assert!(near(&sharp, "punishments", 350.0), "{sharp}");
    assert_eq!(
        sharp["parameters"]["smoothing"].as_f64(),
        Some(0.7f64.powi(100))
    );
}

/// With no rewarding box the table had rows of NaN and "within 25 of every box in 19/19
/// passes" (a cold test).
#[test]
fn koala_without_a_reward_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let o = anticipate(&[
        "koala",
        "--heights",
        "0,0",
        "--steps-per-sweep",
        "50",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(!table.contains("NaN"), "{table}");
    assert!(
        table.contains("no box is a reward (every height ≤ 0): no pass check"),
        "{table}"
    );
}
