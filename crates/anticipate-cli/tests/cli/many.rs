//! `anticipate koala --many` and `anticipate arena`: their files parse, the figures are not
//! blank, `learn` reads the arena's trace, and bad flags are named.

use crate::anticipate;
use std::path::Path;

fn png_not_blank(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert!(img.width() >= 800 && img.height() >= 600);
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    let total = (img.width() * img.height()) as usize;
    assert!(
        white < total * 98 / 100,
        "{} is nearly blank",
        path.display()
    );
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 20,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every entry of `anticipated` has the fields the issue asks for, and its sensation the
/// component names `keys`.
fn check_entries(anticipated: &serde_json::Value, keys: &[&str]) {
    assert!(anticipated["typical_reward"].is_number(), "{anticipated}");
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
        "invalid --capacity = 100: expected one of [4, 8, 16, 32, 64]",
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
        "invalid --rewards/--punishments/--width",
    );
    fails_with(&["arena", "--width", "0"], "--width");
    fails_with(&["arena", "--sensor-noise", "-1"], "invalid --sensor-noise");
    fails_with(&["arena", "--k", "0"], "invalid --k = 0");
}
