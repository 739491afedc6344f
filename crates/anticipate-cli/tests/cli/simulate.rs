//! `anticipate simulate`: the logs' shape and numbers, determinism per seed, FILE.json and
//! its ground truth, the robot's log against `anticipate koala`, `learn` on the logs, bad
//! flags, and a reader that stops early.

use crate::anticipate;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const SIMULATORS: [(&str, &[&str]); 5] = [
    ("pendulum", &["cos_theta", "sin_theta", "theta_dot"]),
    ("mountain-car", &["position", "velocity"]),
    ("furnace", &["temperature"]),
    (
        "cart-pole",
        &[
            "cart_position",
            "cart_velocity",
            "pole_angle",
            "pole_angular_velocity",
        ],
    ),
    ("koala", &["distance"]),
];

fn stdout_of(args: &[&str]) -> String {
    let o = anticipate(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The rows of a log: every field a number that prints back as written.
fn numbers(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|line| {
            line.split(',')
                .map(|f| {
                    let v: f64 = f.parse().unwrap_or_else(|_| panic!("{f:?} in {line}"));
                    assert!(v.is_finite(), "{line}");
                    v
                })
                .collect()
        })
        .collect()
}

#[test]
fn every_log_has_its_header_and_rows_of_numbers() {
    for (name, columns) in SIMULATORS {
        let csv = stdout_of(&["simulate", name, "--seed", "3", "--rows", "700"]);
        let header = csv.lines().next().unwrap();
        let expected = format!("t,{},reward,episode", columns.join(","));
        assert_eq!(header, expected, "{name}");
        let rows = numbers(&csv);
        assert_eq!(rows.len(), 700, "{name}");
        for w in rows.windows(2) {
            assert!(w[1][0] > w[0][0], "{name}: t increases: {w:?}");
            let (e0, e1) = (w[0][columns.len() + 2], w[1][columns.len() + 2]);
            assert!(e1 == e0 || e1 == e0 + 1.0, "{name}: episodes count up");
            assert_eq!(e1.fract(), 0.0);
        }
        assert_eq!(rows[0][0], 0.0, "{name}: time starts at 0");
        // Shortest round-trip form: the digits of Rust's `{}` (the shortest that read back),
        // whether written plainly or with an exponent; integers without `.0`.
        let digits = |s: &str| {
            let mantissa = s.split('e').next().unwrap().replace(['-', '.'], "");
            mantissa.trim_matches('0').to_string()
        };
        for field in csv.lines().skip(1).flat_map(|l| l.split(',')) {
            let v: f64 = field.parse().unwrap();
            assert_eq!(digits(field), digits(&format!("{v}")), "{name}: {field}");
            assert!(!field.ends_with(".0"), "{name}: {field}");
        }
    }
    // Time stamps as written: 0.15 s, not 0.15000000000000002.
    let pendulum = stdout_of(&["simulate", "pendulum", "--rows", "4"]);
    assert!(
        pendulum.lines().nth(4).unwrap().starts_with("0.15,"),
        "{pendulum}"
    );
}

#[test]
fn same_seed_same_log_other_seed_other_log() {
    for (name, _) in SIMULATORS {
        let a = stdout_of(&["simulate", name, "--seed", "5", "--rows", "300"]);
        let b = stdout_of(&["simulate", name, "--seed", "5", "--rows", "300"]);
        let c = stdout_of(&["simulate", name, "--seed", "6", "--rows", "300"]);
        assert_eq!(a, b, "{name}");
        assert_ne!(a, c, "{name}");
        // A shorter log is the start of a longer one.
        let short = stdout_of(&["simulate", name, "--seed", "5", "--rows", "100"]);
        assert!(a.starts_with(&short), "{name}");
    }
}

#[test]
fn out_writes_the_log_and_its_description_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("car.csv");
    let o = anticipate(&[
        "simulate",
        "mountain-car",
        "--seed",
        "11",
        "--rows",
        "3000",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&csv).unwrap();
    let printed = stdout_of(&["simulate", "mountain-car", "--seed", "11", "--rows", "3000"]);
    assert_eq!(written, printed, "the file holds what standard output gets");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("car.json")).unwrap())
            .unwrap();
    assert_eq!(json["simulator"], "mountain-car");
    assert_eq!(json["seed"], 11);
    assert_eq!(json["rows"], 3000);
    assert_eq!(json["csv"], "car.csv");
    assert_eq!(
        json["columns"]["sensation"],
        serde_json::json!(["position", "velocity"])
    );
    assert_eq!(json["parameters"]["power"], 0.0015);
    assert_eq!(json["parameters"]["goal_position"], 0.45);
    assert_eq!(json["parameters"]["episode_steps"], 999);
    assert_eq!(
        json["learn"],
        "anticipate learn --input car.csv --sensation position,velocity --reward reward --time t"
    );
    // The ground truth is where the log's rewards are: every row that carries the +100
    // lies in the rewarded region, every other row outside it.
    let goal = &json["rewarded_states"][0]["sensation"];
    let bounds = |c: &str| {
        (
            goal[c]["low"].as_f64().unwrap(),
            goal[c]["high"].as_f64().unwrap(),
        )
    };
    let ((x0, x1), (v0, v1)) = (bounds("position"), bounds("velocity"));
    assert_eq!((x0, x1, v0, v1), (0.45, 0.6, 0.0, 0.07));
    let rows = numbers(&written);
    let mut rewarded = 0;
    for r in &rows {
        let inside = (x0..=x1).contains(&r[1]) && (v0..=v1).contains(&r[2]);
        assert_eq!(inside, r[3] > 50.0, "{r:?}");
        rewarded += inside as usize;
    }
    assert!(rewarded >= 5, "{rewarded} goals in 3000 rows");
    // What the log held, as FILE.json reports it.
    let seen = &json["seen"];
    let max_reward = rows.iter().map(|r| r[3]).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(seen["reward"][1].as_f64().unwrap(), max_reward);
    assert_eq!(
        seen["episodes"].as_f64().unwrap(),
        rows.last().unwrap()[4] + 1.0
    );
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("car.json"), "{stdout}");
}

#[test]
fn every_description_names_its_ground_truth() {
    let dir = tempfile::tempdir().unwrap();
    let describe = |name: &str| -> serde_json::Value {
        let csv = dir.path().join(format!("{name}.csv"));
        let o = anticipate(&[
            "simulate",
            name,
            "--rows",
            "50",
            "--out",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json = std::fs::read_to_string(csv.with_extension("json")).unwrap();
        serde_json::from_str(&json).unwrap()
    };
    let point = |j: &serde_json::Value, i: usize, c: &str| {
        let s = &j["rewarded_states"][i]["sensation"][c];
        assert_eq!(s["low"], s["high"], "a point");
        s["low"].as_f64().unwrap()
    };
    let p = describe("pendulum");
    assert_eq!(
        (
            point(&p, 0, "cos_theta"),
            point(&p, 0, "sin_theta"),
            point(&p, 0, "theta_dot")
        ),
        (1.0, 0.0, 0.0)
    );
    assert_eq!(p["time_unit"], "s");
    assert_eq!(p["parameters"]["g"], 10.0);
    let f = describe("furnace");
    assert_eq!(point(&f, 0, "temperature"), 1100.0);
    assert_eq!(f["rewarded_states"][0]["reward"], 0.02);
    let k = describe("koala");
    assert_eq!(point(&k, 0, "distance"), 75.0);
    assert_eq!(point(&k, 1, "distance"), 425.0);
    assert_eq!(k["parameters"]["heading"], "forwards");
    let c = describe("cart-pole");
    assert_eq!(c["rewarded_states"], serde_json::json!([]));
    assert!(c["ground_truth"]
        .as_str()
        .unwrap()
        .contains("nothing to learn"));
    assert_eq!(c["seen"]["reward"], serde_json::json!([1.0, 1.0]));
}

/// `simulate koala` is the run `anticipate koala` makes, to the bit.
#[test]
fn the_robots_log_is_anticipate_koalas_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let o = anticipate(&[
        "koala",
        "--steps",
        "600",
        "--seed",
        "9",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = trace.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name| header.iter().position(|h| *h == name).unwrap();
    let (t, sweep, s, r) = (col("t"), col("sweep"), col("S"), col("r"));
    let log = stdout_of(&["simulate", "koala", "--seed", "9", "--rows", "600"]);
    let rows = numbers(&log);
    let mut n = 0;
    for (line, row) in lines.zip(&rows) {
        let f: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(f[t], row[0]);
        assert_eq!(f[s].to_bits(), row[1].to_bits(), "S at t = {}", row[0]);
        assert_eq!(f[r].to_bits(), row[2].to_bits(), "r at t = {}", row[0]);
        assert_eq!(f[sweep], row[3]);
        n += 1;
    }
    assert_eq!(n, 600);
}

/// The logs are `learn`'s input as they are: through a pipe, with the columns FILE.json
/// names. On the robot's log the defaults find both boxes.
#[test]
fn learn_reads_the_logs() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("robot.csv");
    let o = anticipate(&["simulate", "koala", "--out", csv.to_str().unwrap()]);
    assert!(o.status.success());
    let learned = stdout_of(&[
        "learn",
        "--input",
        csv.to_str().unwrap(),
        "--sensation",
        "distance",
        "--reward",
        "reward",
        "--time",
        "t",
    ]);
    let summary: serde_json::Value = serde_json::from_str(&learned).unwrap();
    assert_eq!(summary["rows_read"], 4000);
    let at = |f: &str| summary["learned"][f]["distance"].as_f64().unwrap();
    assert!(
        (at("desired_max") - 425.0).abs() < 10.0,
        "{}",
        at("desired_max")
    );
    assert!(
        (at("desired_min") - 75.0).abs() < 10.0,
        "{}",
        at("desired_min")
    );

    // Through a pipe: simulate | learn.
    let mut sim = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(["simulate", "pendulum", "--rows", "2000"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let learn = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args([
            "learn",
            "--sensation",
            "cos_theta,sin_theta,theta_dot",
            "--reward",
            "reward",
            "--time",
            "t",
        ])
        .stdin(sim.stdout.take().unwrap())
        .output()
        .unwrap();
    assert!(sim.wait().unwrap().success());
    assert!(
        learn.status.success(),
        "{}",
        String::from_utf8_lossy(&learn.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&learn.stdout).unwrap();
    assert_eq!(summary["rows_read"], 2000);
    assert!(summary["learned"]["desired"]["cos_theta"].is_f64());
}

/// A reader that stops early (`simulate … | head`) ends the run quietly.
#[test]
fn a_reader_that_stops_early_ends_the_run_quietly() {
    let mut sim = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(["simulate", "furnace", "--rows", "100000000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(sim.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert_eq!(first, "t,temperature,reward,episode\n");
    // The pipe's reading end is closed here.
    let o = sim.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_flags_are_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().to_str().unwrap().to_string();
    let json = dir.path().join("log.json").to_str().unwrap().to_string();
    let missing = dir
        .path()
        .join("no/such/log.csv")
        .to_str()
        .unwrap()
        .to_string();
    let cases: &[(&[&str], &str)] = &[
        (
            &["pendulum", "--rows", "0"],
            "invalid --rows = 0: expected a number of rows from 1 to 2^53",
        ),
        (
            &["pendulum", "--rows", "9007199254740993"],
            "invalid --rows = 9007199254740993",
        ),
        (
            &["pendulum", "--rows", "-5"],
            "invalid value '-5' for '--rows <ROWS>'",
        ),
        (
            &["pendulum", "--seed", "x"],
            "invalid value 'x' for '--seed <SEED>'",
        ),
        (&["robot"], "invalid value 'robot'"),
        (
            &["robot"],
            "pendulum, mountain-car, furnace, cart-pole, koala",
        ),
        (
            &["pendulum", "--out", &folder],
            "it is a folder; expected a file name such as log.csv",
        ),
        (
            &["pendulum", "--out", &json],
            "give the log a name ending in .csv",
        ),
        (&["pendulum", "--out", &missing], "does not exist"),
        (
            &["pendulum", "--out", "-"],
            "invalid --out -: the log goes to standard output without --out",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["simulate"];
        all.extend_from_slice(args);
        let o = anticipate(&all);
        assert!(!o.status.success(), "{args:?} succeeded");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(o.stdout.is_empty(), "{args:?}: nothing on standard output");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing was written"
    );
    // A folder where FILE.json would go is found before the log is written (a cold test:
    // the log was written, then the run failed).
    let clash = tempfile::tempdir().unwrap();
    std::fs::create_dir(clash.path().join("q.json")).unwrap();
    let q = clash.path().join("q.csv");
    let o = anticipate(&[
        "simulate",
        "pendulum",
        "--rows",
        "5",
        "--out",
        q.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("q.json is a folder"), "{stderr}");
    assert!(!q.exists(), "no half of the output");
}

#[test]
fn the_description_names_the_log_as_it_is_and_quotes_it_in_the_command() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("it's a log.csv");
    let o = anticipate(&[
        "simulate",
        "koala",
        "--rows",
        "3",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("it's a log.json")).unwrap())
            .unwrap();
    assert_eq!(json["csv"], "it's a log.csv");
    assert!(dir.path().join(json["csv"].as_str().unwrap()).exists());
    assert_eq!(
        json["learn"],
        "anticipate learn --input 'it'\\''s a log.csv' --sensation distance --reward reward --time t"
    );
}

/// A cold test: two `simulate` runs into one file paired one's rows with the other's
/// FILE.json. A run holds `.<name>.lock` beside the log; a second is refused.
#[test]
fn a_log_in_use_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("log.csv");
    let lock = std::fs::File::create(dir.path().join(".log.csv.lock")).unwrap();
    lock.try_lock().unwrap();
    let o = anticipate(&[
        "simulate",
        "pendulum",
        "--rows",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("is in use by another run"), "{stderr}");
    assert!(!out.exists());
    lock.unlock().unwrap();
    let o = anticipate(&[
        "simulate",
        "pendulum",
        "--rows",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The log and FILE.json are named together, once both are whole: a description that
/// cannot be written (here FILE.json is a pipe, which a rename would replace) leaves the
/// log of before under its name, not a new log beside the old description.
#[cfg(unix)]
#[test]
fn a_description_that_cannot_be_written_leaves_the_log_of_before() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    std::fs::write(&log, "before\n").unwrap();
    let fifo = dir.path().join("log.json");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo here: nothing to test with
    }
    let o = anticipate(&[
        "simulate",
        "furnace",
        "--rows",
        "50",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("log.json") && stderr.contains("not a regular file"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "before\n");
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // Refused before the run, before its locks are taken.
    assert_eq!(names, ["log.csv", "log.json"], "no temporary is left");
}

/// A log whose name is near the 255-byte limit is written: its temporaries and lock are
/// cut to fit (a cold test's 240-byte name was refused, "File name too long").
#[test]
fn a_log_with_a_long_name_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join(format!("{}.csv", "l".repeat(246)));
    let o = anticipate(&[
        "simulate",
        "furnace",
        "--rows",
        "20",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&log).unwrap().lines().count(), 21);
    assert!(log.with_extension("json").is_file());
}

/// A log of 255 bytes, whose FILE.json would be 256, is refused before anything is
/// written (it had been written, and its description then refused).
#[test]
fn a_log_whose_description_name_is_too_long_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join(format!("{}.csv", "a".repeat(251)));
    let o = anticipate(&[
        "simulate",
        "koala",
        "--rows",
        "100",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("invalid --out") && stderr.contains("256 bytes"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

/// `--out b` and `--out b.csv` share b.json: a run holding the description's lock keeps
/// another out of it (two such runs had left b.json describing the other's log).
#[test]
fn the_description_is_locked_too() {
    let dir = tempfile::tempdir().unwrap();
    let lock = std::fs::File::create(dir.path().join(".b.json.lock")).unwrap();
    lock.try_lock().unwrap();
    let log = dir.path().join("b.csv");
    let o = anticipate(&[
        "simulate",
        "koala",
        "--rows",
        "10",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("is in use by another run") && stderr.contains(".b.json.lock"),
        "{stderr}"
    );
    assert!(!log.exists());
    lock.unlock().unwrap();
    let o = anticipate(&[
        "simulate",
        "koala",
        "--rows",
        "10",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
