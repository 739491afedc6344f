//! `anticipate learn`: columns and trace, pipes and --online, checkpoints and resuming,
//! bad input, signals.

use crate::anticipate;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

/// A robot-like log: x sweeps 0–500, y = x/100, reward bumps at x = 75 and 425.
fn log(rows: usize, time: bool) -> String {
    let mut s = String::from(if time {
        "t,x,y,reward\n"
    } else {
        "x,y,reward\n"
    });
    for i in 0..rows {
        let phase = (i * 5 + 250) % 1000;
        let x =
            if phase <= 500 { phase } else { 1000 - phase } as f64 + 0.25 * ((i * 7) % 5) as f64;
        let r = (-((x - 75.0) / 20.0).powi(2))
            .exp()
            .max((-((x - 425.0) / 20.0).powi(2)).exp());
        let y = x / 100.0;
        if time {
            // Irregular sampling: dt of 0.5, 1 or 1.5.
            let t = (i / 3) as f64 * 3.0 + [0.0, 0.5, 1.5][i % 3];
            s.push_str(&format!("{t},{x},{y},{r}\n"));
        } else {
            s.push_str(&format!("{x},{y},{r}\n"));
        }
    }
    s
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn learn(args: &[&str]) -> (bool, String, String) {
    let mut all = vec!["learn"];
    all.extend_from_slice(args);
    let o = anticipate(&all);
    (
        o.status.success(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

/// A state file's content but the names of its input and trace (which differ between runs
/// over copies of the same rows).
fn learning(state: &Path) -> serde_json::Value {
    let mut v = json(&std::fs::read_to_string(state).unwrap());
    if let Some(input) = v.get_mut("input").and_then(|i| i.as_object_mut()) {
        input.remove("name");
    }
    if let Some(trace) = v.get_mut("trace").and_then(|t| t.as_object_mut()) {
        trace.remove("path");
    }
    v
}

#[test]
fn trace_columns_in_order_and_numbers_read_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(600, true));
    let trace = dir.path().join("trace.csv");
    let (ok, out, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--time",
        "t",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let summary = json(&out);
    assert_eq!(summary["rows_read"], 600);
    assert_eq!(summary["rows_skipped"], 0);
    assert_eq!(
        summary["parameters"],
        serde_json::json!({"k": 400.0, "gamma": 0.9, "forgetting": "discount", "l": 0.1})
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,reward,desired_x,desired_y,avoided_x,avoided_y,desired_max_x,desired_max_y,desired_min_x,desired_min_y,avoided_max_x,avoided_max_y,avoided_min_x,avoided_min_y"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 600);
    assert_eq!(rows[1][0], 0.5, "t is the time stamp");
    // The last row holds exactly the summary's numbers.
    let last = rows.last().unwrap();
    for (i, what) in anticipate::OUTPUTS.iter().enumerate() {
        assert_eq!(
            last[4 + 2 * i],
            summary["learned"][what]["x"].as_f64().unwrap(),
            "{what}"
        );
        assert_eq!(
            last[5 + 2 * i],
            summary["learned"][what]["y"].as_f64().unwrap(),
            "{what}"
        );
    }
    // And it learned the boxes.
    assert!(
        (summary["learned"]["desired_min"]["x"].as_f64().unwrap() - 75.0).abs() < 10.0,
        "{summary}"
    );
    assert!(
        (summary["learned"]["desired_max"]["x"].as_f64().unwrap() - 425.0).abs() < 10.0,
        "{summary}"
    );
}

#[test]
fn without_time_t_is_the_row_index_and_jsonl_equals_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = log(300, false);
    let mut jsonl = String::new();
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        jsonl.push_str(&format!(
            "{{\"x\": {}, \"y\": {}, \"reward\": {}}}\n",
            v[0], v[1], v[2]
        ));
    }
    let a = write(dir.path(), "a.csv", &csv);
    let b = write(dir.path(), "b.jsonl", &jsonl);
    let (ta, tb) = (dir.path().join("ta.csv"), dir.path().join("tb.csv"));
    let (ok, out_a, err) = learn(&[
        "--input",
        &a,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--trace",
        ta.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let (ok, out_b, err) = learn(&[
        "--input",
        &b,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--trace",
        tb.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(json(&out_a)["learned"], json(&out_b)["learned"]);
    let trace = std::fs::read_to_string(&ta).unwrap();
    assert_eq!(trace, std::fs::read_to_string(&tb).unwrap());
    let firsts: Vec<&str> = trace
        .lines()
        .skip(1)
        .take(3)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(firsts, ["1", "2", "3"]);
}

/// `anticipate ARGS` with its standard input, output and error piped.
fn spawn_piped(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// JSON Lines from a pipe whose first read holds only a byte order mark, a blank line or a
/// space (the rest after a pause) is read as JSON Lines, as when it arrives at once: a cold
/// test found it read as CSV.
#[test]
fn a_pipes_format_is_that_of_its_first_character_however_it_arrives() {
    for first in [&b"\xef\xbb\xbf"[..], b"\n", b" "] {
        let mut child = spawn_piped(&["learn", "--sensation", "x", "--reward", "r"]);
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(first).unwrap();
        stdin.flush().unwrap();
        std::thread::sleep(Duration::from_millis(200));
        stdin
            .write_all(b"{\"x\":10,\"r\":0}\n{\"x\":20,\"r\":1}\n")
            .unwrap();
        drop(stdin);
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "first {first:?}: {err}");
        let v = json(&String::from_utf8_lossy(&o.stdout));
        assert_eq!(v["rows_read"], 2, "first {first:?}");
        assert_eq!(v["learned"]["desired"]["x"], 20.0, "first {first:?}");
    }
}

#[test]
fn online_lines_arrive_one_per_row_through_a_pipe() {
    let mut child = spawn_piped(&["learn", "--sensation", "x", "--reward", "r", "--online"]);
    let mut stdin = child.stdin.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.unwrap()).is_err() {
                break;
            }
        }
    });
    writeln!(stdin, "x,r").unwrap();
    for (i, (x, r)) in [(10.0, 0.0), (20.0, 1.0), (30.0, 0.0)].iter().enumerate() {
        writeln!(stdin, "{x},{r}").unwrap();
        stdin.flush().unwrap();
        // The answer comes before the next row is sent: the controller can wait for it.
        let line = rx
            .recv_timeout(Duration::from_secs(20))
            .expect("an answer per row, at once");
        let v = json(&line);
        assert_eq!(v["row"], i as u64 + 1);
        assert!(v["desired"]["x"].is_number());
        if i == 1 {
            assert_eq!(
                v["desired"]["x"], 20.0,
                "k = 400: the rewarded row dominates"
            );
        }
    }
    drop(stdin);
    let summary = json(&rx.recv_timeout(Duration::from_secs(20)).unwrap());
    assert!(
        summary.get("row").is_none(),
        "the summary is not a row line"
    );
    assert_eq!(summary["summary"]["rows_read"], 3);
    assert!(child.wait().unwrap().success());
}

/// Learning in two halves (two files, the second with --from-start) gives the same bits as
/// in one go.
#[test]
fn two_halves_equal_one_go_bit_for_bit() {
    for (time, split) in [(false, 400), (true, 400), (true, 1), (false, 1)] {
        let dir = tempfile::tempdir().unwrap();
        let text = log(800, time);
        let mut lines: Vec<&str> = text.lines().collect();
        let header = lines.remove(0);
        let first = format!("{header}\n{}\n", lines[..split].join("\n"));
        let second = format!("{header}\n{}\n", lines[split..].join("\n"));
        let whole = write(dir.path(), "whole.csv", &text);
        let (a, b) = (
            write(dir.path(), "a.csv", &first),
            write(dir.path(), "b.csv", &second),
        );
        let (one, two) = (dir.path().join("one.json"), dir.path().join("two.json"));
        let tr = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
        let mut args = vec![
            "--sensation",
            "x,y",
            "--reward",
            "reward",
            "--forgetting",
            "power",
        ];
        if time {
            args.extend(["--time", "t"]);
        }
        let run = |input: &str, state: &Path, trace: &str, from_start: bool| {
            let mut a = args.clone();
            if from_start {
                // Another file than the state was learning: asked for.
                a.push("--from-start");
            }
            a.extend([
                "--input",
                input,
                "--state",
                state.to_str().unwrap(),
                "--trace",
                trace,
            ]);
            let (ok, out, err) = learn(&a);
            assert!(ok, "{err}");
            json(&out)
        };
        let s1 = run(&whole, &one, &tr("t1.csv"), false);
        run(&a, &two, &tr("t2a.csv"), false);
        let s2 = run(&b, &two, &tr("t2b.csv"), true);
        assert_eq!(s1["learned"], s2["learned"], "time={time} split={split}");
        assert_eq!(s2["rows_total"], 800);
        let (mut l1, mut l2) = (learning(&one), learning(&two));
        for l in [&mut l1, &mut l2] {
            // The marks differ: one input against two; what was learned must not.
            l.as_object_mut().unwrap().remove("input");
            l.as_object_mut().unwrap().remove("trace");
        }
        assert_eq!(l1, l2, "states differ (time={time}, split={split})");
        let body = |p: &str| {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .skip(1)
                .map(String::from)
                .collect::<Vec<_>>()
        };
        let mut halves = body(&tr("t2a.csv"));
        halves.extend(body(&tr("t2b.csv")));
        assert_eq!(
            body(&tr("t1.csv")),
            halves,
            "traces differ (time={time}, split={split})"
        );
    }
}

#[test]
fn resuming_with_other_parameters_or_columns_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(50, false));
    let state = dir.path().join("s.json");
    let s = state.to_str().unwrap();
    assert!(
        learn(&[
            "--input",
            &input,
            "--sensation",
            "x",
            "--reward",
            "reward",
            "--state",
            s
        ])
        .0
    );
    let before = std::fs::read(&state).unwrap();
    let (ok, _, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x",
        "--reward",
        "reward",
        "--state",
        s,
        "--k",
        "40",
    ]);
    assert!(!ok);
    assert!(
        err.contains("saved with different parameters")
            && err.contains("k = 400")
            && err.contains("k = 40,"),
        "{err}"
    );
    let (ok, _, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--state",
        s,
    ]);
    assert!(!ok && err.contains("refusing to resume"), "{err}");
    assert!(
        err.contains("saved for columns (sensation \"x\"; reward \"reward\"; no time column)"),
        "{err}"
    );
    assert!(
        !err.contains("Columns {") && !err.contains("Some("),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&state).unwrap(),
        before,
        "a refused resume leaves the state as it was"
    );
    for (bad, needle) in [
        ("{}", "not a state file"),
        ("[1,2", "not JSON"),
        (
            "{\"format\":\"anticipate-learn-state\",\"version\":99}",
            "state format version 99, this program reads version 2",
        ),
    ] {
        std::fs::write(&state, bad).unwrap();
        let (ok, _, err) = learn(&[
            "--input",
            &input,
            "--sensation",
            "x",
            "--reward",
            "reward",
            "--state",
            s,
        ]);
        assert!(!ok && err.contains(needle), "{bad}: {err}");
    }
}

#[test]
fn bad_rows_stop_with_line_and_column_and_keep_what_was_learned() {
    let dir = tempfile::tempdir().unwrap();
    let good = log(200, false);
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    lines[101] = "12.5,abc,0.3".into(); // data row 101, line 102
    let bad = write(dir.path(), "bad.csv", &(lines.join("\n") + "\n"));
    let prefix = write(dir.path(), "prefix.csv", &(lines[..101].join("\n") + "\n"));
    let (s_bad, s_ref) = (dir.path().join("bad.json"), dir.path().join("ref.json"));
    let (ok, _, err) = learn(&[
        "--input",
        &bad,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--state",
        s_bad.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("bad.csv: line 102, column 2 (\"y\"): \"abc\" is not a number"),
        "{err}"
    );
    assert!(
        err.contains("the 100 rows of this run before it are learned and saved")
            && err.contains("rerunning the same command resumes after line 101")
            && err.contains("(--skip-invalid skips such rows)"),
        "{err}"
    );
    assert!(
        learn(&[
            "--input",
            &prefix,
            "--sensation",
            "x,y",
            "--reward",
            "reward",
            "--state",
            s_ref.to_str().unwrap()
        ])
        .0
    );
    assert_eq!(
        learning(&s_bad),
        learning(&s_ref),
        "the state holds every row before the bad one"
    );
    // --skip-invalid goes on and counts it.
    let (ok, out, err) = learn(&[
        "--input",
        &bad,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--skip-invalid",
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("skipped") && err.contains("line 102"), "{err}");
    let v = json(&out);
    assert_eq!(
        (v["rows_read"].as_u64(), v["rows_skipped"].as_u64()),
        (Some(200), Some(1))
    );
}

#[test]
fn every_kind_of_bad_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &[&str], &str)] = &[
        (
            "a.csv",
            "x,r\n1,NaN\n",
            &[],
            "line 2, column 2 (\"r\"): NaN: expected a finite number",
        ),
        (
            "b.csv",
            "x,r\n1,2\n3\n",
            &[],
            "line 3: 1 field, but the header has 2",
        ),
        (
            "c.csv",
            "x,rew\n1,2\n",
            &[],
            "no column named \"r\" in the header (columns: \"x\", \"rew\")",
        ),
        (
            "d.csv",
            "x,r,t\n1,2,5\n1,2,5\n",
            &["--time", "t"],
            "line 3, column 3 (\"t\"): time 5 does not increase after 5",
        ),
        (
            "e.csv",
            "x,r\n1,1e400\n",
            &[],
            "line 2, column 2 (\"r\"): 1e400: expected a finite number",
        ),
        (
            "f.jsonl",
            "{\"x\":1,\"r\":null}\n",
            &[],
            "line 1, field \"r\": null: expected a number",
        ),
        (
            "g.jsonl",
            "{\"x\":1 \"r\":2}\n",
            &[],
            "line 1, column 8: malformed JSON: expected `,` or `}`",
        ),
        ("h.csv", "", &[], "no header row"),
    ];
    for (name, text, extra, needle) in cases {
        let input = write(dir.path(), name, text);
        let mut args = vec![
            "--input",
            input.as_str(),
            "--sensation",
            "x",
            "--reward",
            "r",
        ];
        args.extend_from_slice(extra);
        let (ok, _, err) = learn(&args);
        assert!(!ok, "{name} succeeded");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (ok, _, err) = learn(&[
        "--input",
        "/nonexistent/x.csv",
        "--sensation",
        "x",
        "--reward",
        "r",
    ]);
    assert!(
        !ok && err.contains("opening the input /nonexistent/x.csv"),
        "{err}"
    );
    let (ok, _, err) = learn(&[
        "--input",
        "-",
        "--sensation",
        "x",
        "--reward",
        "r",
        "--gamma",
        "2",
    ]);
    assert!(!ok && err.contains("invalid --gamma = 2"), "{err}");
    let (ok, _, err) = learn(&[
        "--sensation",
        "x",
        "--reward",
        "r",
        "--checkpoint-every",
        "5",
    ]);
    assert!(
        !ok && err.contains("--checkpoint-every needs --state"),
        "{err}"
    );
}

/// SIGTERM and SIGINT save a consistent state (the rows learned so far) and exit 128 + n.
#[cfg(unix)]
#[test]
fn signals_save_the_state() {
    for (sig, code) in [("TERM", 143), ("INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let state = dir.path().join("s.json");
        let mut child = spawn_piped(&[
            "learn",
            "--sensation",
            "x",
            "--reward",
            "r",
            "--online",
            "--state",
            state.to_str().unwrap(),
        ]);
        let mut stdin = child.stdin.take().unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        writeln!(stdin, "x,r").unwrap();
        for i in 0..25 {
            writeln!(stdin, "{},{}", i, (i % 7) as f64 / 7.0).unwrap();
        }
        stdin.flush().unwrap();
        let mut line = String::new();
        for _ in 0..25 {
            line.clear();
            out.read_line(&mut line).unwrap();
        }
        // The learner now waits on the pipe: the signal must still save.
        let kill = Command::new("kill")
            .args([&format!("-{sig}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{sig}");
        let saved = json(&std::fs::read_to_string(&state).unwrap());
        assert_eq!(saved["rows_total"], 25, "SIG{sig}");
        drop(stdin);
    }
}

/// The bin's command line for `learn` over the robot-like columns.
fn robot_args<'a>(input: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["--input", input, "--sensation", "x,y", "--reward", "reward"];
    a.extend_from_slice(extra);
    a
}

fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .arg("learn")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for the child to exit; a hang guard of 20 s (not a measurement) fails the test.
fn wait_or_fail(child: &mut std::process::Child, what: &str) -> std::process::ExitStatus {
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after 20 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &std::process::Child, sig: &str) {
    let kill = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

fn rows_saved(state: &Path) -> u64 {
    std::fs::read_to_string(state)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["rows_total"].as_u64())
        .unwrap_or(0)
}

/// A crash at any instant leaves a whole state, and rerunning the same command finishes the
/// input with the same bits as one go: kill -9 while it checkpoints every row, four times.
#[cfg(unix)]
#[test]
fn a_crash_never_leaves_a_torn_state_and_rerunning_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "big.csv", &log(20_000, false));
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (state, trace) = (p("s.json"), p("t.csv"));
    let cmd = |every: &'static str| {
        robot_args(
            &input,
            &[
                "--state",
                &state,
                "--trace",
                &trace,
                "--checkpoint-every",
                every,
            ],
        )
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let mut kills = 0;
    for attempt in 0..4u64 {
        let args = cmd("1");
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let mut child = spawn(&args);
        // Kill once this run has saved some rows of its own: mid-run, whatever the speed.
        let before = rows_saved(Path::new(&state));
        let start = std::time::Instant::now();
        while rows_saved(Path::new(&state)) < before + 20 + 30 * attempt
            && child.try_wait().unwrap().is_none()
        {
            assert!(start.elapsed() < Duration::from_secs(20), "hang guard");
            std::thread::sleep(Duration::from_millis(2));
        }
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL: no handler runs
            kills += 1;
        }
        child.wait().unwrap();
        let text = std::fs::read_to_string(&state).unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("torn state after kill: {e}"));
        assert_eq!(v["format"], "anticipate-learn-state");
    }
    assert!(kills > 0, "no run was killed mid-way");
    let args = cmd("1000");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, out, err) = learn(&args);
    assert!(ok, "{err}");
    assert!(json(&out)["resumed_after"].as_u64().unwrap() > 0);
    let (one, one_trace) = (p("one.json"), p("one.csv"));
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--state", &one, "--trace", &one_trace],
    ));
    assert!(ok, "{err}");
    assert_eq!(learning(Path::new(&state)), learning(Path::new(&one)));
    assert_eq!(
        std::fs::read(&trace).unwrap(),
        std::fs::read(&one_trace).unwrap(),
        "the resumed trace equals the trace of one go"
    );
    let temporaries: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(
        temporaries.is_empty(),
        "stale temporaries left: {temporaries:?}"
    );
}

/// Defect 1: `--trace` (or `--state`) naming the input truncated it.
#[cfg(unix)]
#[test]
fn an_output_that_is_the_input_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(300, false);
    let victim = write(dir.path(), "victim.csv", &text);
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let hard = dir.path().join("hard.csv");
    std::fs::hard_link(&victim, &hard).unwrap();
    let (link, hard) = (link.to_str().unwrap(), hard.to_str().unwrap());
    let other = dir.path().join("o.csv");
    let other = other.to_str().unwrap();
    for (extra, needle) in [
        (
            vec!["--trace", victim.as_str()],
            "invalid --trace: the trace",
        ),
        (vec!["--trace", link], "is the same file as the input"),
        (vec!["--trace", hard], "is the same file as the input"),
        (vec!["--state", hard], "invalid --state: the state file"),
        (
            vec!["--trace", other, "--state", other],
            "is the same file as the trace",
        ),
    ] {
        let (ok, _, err) = learn(&robot_args(&victim, &extra));
        assert!(!ok && err.contains(needle), "{extra:?}: {err}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), text, "{extra:?}");
        assert!(!Path::new(other).exists(), "{extra:?}: nothing is created");
    }
    // Standard input redirected from the file is the file.
    let o = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args([
            "learn",
            "--sensation",
            "x",
            "--reward",
            "reward",
            "--trace",
            hard,
        ])
        .stdin(std::fs::File::open(&victim).unwrap())
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("same file as the input"));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), text);
}

/// Defect 2: SIGTERM was ignored while standard output was blocked (the signal thread waited
/// for a lock the blocked writer held).
#[cfg(unix)]
#[test]
fn sigterm_is_honoured_while_stdout_is_blocked() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("s.json");
    let mut child = spawn(&[
        "--sensation",
        "x",
        "--reward",
        "r",
        "--online",
        "--state",
        state.to_str().unwrap(),
        "--checkpoint-every",
        "1",
    ]);
    let stdin = child.stdin.take().unwrap();
    // Rows without end: only standard output, which nobody reads, can stop the learner.
    let feeder = std::thread::spawn(move || {
        let mut w = std::io::BufWriter::new(stdin);
        let _ = writeln!(w, "x,r");
        for i in 0u64.. {
            if writeln!(w, "{},{}", i % 500, (i % 7) as f64 / 7.0).is_err() {
                break;
            }
        }
    });
    let _unread = child.stdout.take().unwrap();
    // Blocked: the saved count stops growing while rows still wait on standard input.
    let start = std::time::Instant::now();
    let (mut last, mut still) = (0, 0);
    while still < 10 {
        assert!(start.elapsed() < Duration::from_secs(60), "hang guard");
        std::thread::sleep(Duration::from_millis(50));
        let n = rows_saved(&state);
        if n > 0 && n == last {
            still += 1;
        } else {
            (last, still) = (n, 0);
        }
    }
    signal(&child, "TERM");
    let status = wait_or_fail(&mut child, "SIGTERM while stdout is blocked");
    assert_eq!(status.code(), Some(143));
    assert!(rows_saved(&state) >= last);
    feeder.join().unwrap();
}

/// Defect 3: a broken pipe or a full disk ended the run without saving the state.
#[cfg(unix)]
#[test]
fn output_errors_save_the_state() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(3000, false));
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let one = p("one.json");
    assert!(learn(&robot_args(&input, &["--state", &one])).0);
    // A reader that stops after three lines (`| head -3`).
    let state = p("pipe.json");
    let mut child = spawn(&robot_args(&input, &["--online", "--state", &state]));
    let mut out = BufReader::new(child.stdout.take().unwrap());
    for _ in 0..3 {
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
    }
    drop(out);
    let status = wait_or_fail(&mut child, "broken pipe");
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert!(!status.success());
    assert!(
        err.contains("writing standard output") && err.contains("learned and saved in"),
        "{err}"
    );
    assert!(rows_saved(Path::new(&state)) >= 3);
    // A full disk under the trace.
    let full = p("full.json");
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--trace", "/dev/full", "--state", &full],
    ));
    assert!(!ok);
    assert!(
        err.contains("writing the trace /dev/full") && err.contains("learned and saved in"),
        "{err}"
    );
    assert!(rows_saved(Path::new(&full)) > 0);
    // Both resume to the bits of one go.
    for s in [&state, &full] {
        let (ok, _, err) = learn(&robot_args(&input, &["--state", s]));
        assert!(ok, "{err}");
        let (mut a, mut b) = (learning(Path::new(s)), learning(Path::new(&one)));
        a.as_object_mut().unwrap().remove("trace");
        b.as_object_mut().unwrap().remove("trace");
        assert_eq!(a, b, "{s}");
    }
}

/// Defect 4: with --skip-invalid, the line after an invalid-UTF-8 JSONL line was lost.
#[test]
fn skip_invalid_on_jsonl_loses_only_the_invalid_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes =
        b"{\"x\":10,\"r\":0}\n{\"x\":\xff\xfe}\n{\"x\":75,\"r\":1}\n{\"x\":20,\"r\":0}\n".to_vec();
    bytes.extend_from_slice(b"{\"x\":\"bad\",\"r\":0}\n");
    let input = dir.path().join("log.jsonl");
    std::fs::write(&input, &bytes).unwrap();
    let (ok, out, err) = learn(&[
        "--input",
        input.to_str().unwrap(),
        "--sensation",
        "x",
        "--reward",
        "r",
        "--skip-invalid",
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("line 2: not valid UTF-8"), "{err}");
    assert!(err.contains("line 5, field \"x\""), "{err}");
    let v = json(&out);
    assert_eq!(
        (v["rows_read"].as_u64(), v["rows_skipped"].as_u64()),
        (Some(5), Some(2))
    );
    let desired = v["learned"]["desired"]["x"].as_f64().unwrap();
    assert!(
        (desired - 75.0).abs() < 1e-3,
        "the reward row was learned: {desired}"
    );
}

/// Defect 5: with CRLF endings and blank lines, messages (and the resume hint) named the
/// wrong line.
#[test]
fn messages_name_the_physical_line_with_crlf_and_blank_lines() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "crlf.csv",
        "x,r\r\n1,0\r\n\r\n2,0\r\n\r\n\r\n3,abc\r\n",
    );
    let state = dir.path().join("s.json");
    let (ok, _, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x",
        "--reward",
        "r",
        "--state",
        state.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("crlf.csv: line 7, column 2 (\"r\")"), "{err}");
    assert!(err.contains("resumes after line 4"), "{err}");
}

/// Defect 6: SIGINT or SIGTERM without --state left a trace ending in a partial row.
#[cfg(unix)]
#[test]
fn an_interrupted_run_without_state_leaves_whole_trace_rows() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.csv");
    let mut child = spawn(&[
        "--sensation",
        "x",
        "--reward",
        "r",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    let mut stdin = child.stdin.take().unwrap();
    writeln!(stdin, "x,r").unwrap();
    for i in 0..5000 {
        writeln!(stdin, "{}.125,{}", i % 500, (i % 7) as f64 / 7.0).unwrap();
    }
    stdin.flush().unwrap();
    // Some of the trace is on disk (whole buffers of it); standard input stays open.
    let start = std::time::Instant::now();
    while std::fs::metadata(&trace).map_or(0, |m| m.len()) == 0 {
        assert!(start.elapsed() < Duration::from_secs(20), "hang guard");
        std::thread::sleep(Duration::from_millis(10));
    }
    signal(&child, "TERM");
    let status = wait_or_fail(&mut child, "SIGTERM");
    assert_eq!(status.code(), Some(143));
    drop(stdin);
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.ends_with('\n'), "the trace ends in a partial row");
    for line in text.lines() {
        assert_eq!(line.split(',').count(), 9, "{line}");
    }
}

/// Defect 7: a gap that overflows was called "not increasing", in 309-digit numbers.
#[test]
fn a_time_gap_that_overflows_is_named_in_short_form() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "t.csv", "x,r,t\n1,0,-1e308\n2,0,1e308\n");
    let (ok, _, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x",
        "--reward",
        "r",
        "--time",
        "t",
    ]);
    assert!(!ok);
    assert!(
        err.contains("line 3, column 3 (\"t\"): the gap from time -1e308 to time 1e308 is not a finite number"),
        "{err}"
    );
    assert!(!err.contains("0000000000"), "{err}");
}

/// Rerunning the same command goes on after the rows learned: nothing twice, new rows once,
/// the trace appended, the bits of one go.
#[test]
fn rerunning_the_same_command_resumes_after_the_learned_rows() {
    for time in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let text = log(600, time);
        let cut = text.match_indices('\n').nth(250).unwrap().0 + 1;
        let grow = write(dir.path(), "grow.csv", &text[..cut]);
        let whole = write(dir.path(), "whole.csv", &text);
        let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
        let (state, trace) = (p("s.json"), p("t.csv"));
        let mut extra = vec!["--state", state.as_str(), "--trace", trace.as_str()];
        if time {
            extra.extend(["--time", "t"]);
        }
        let (ok, out, err) = learn(&robot_args(&grow, &extra));
        assert!(ok, "{err}");
        assert_eq!(json(&out)["rows_total"], 250);
        // Again, nothing new: nothing learned twice, and it says so.
        let (ok, out, err) = learn(&robot_args(&grow, &extra));
        assert!(ok, "{err}");
        let v = json(&out);
        assert_eq!(
            (v["rows_read"].as_u64(), v["rows_total"].as_u64()),
            (Some(0), Some(250))
        );
        assert!(
            err.contains("no rows after the 250 already learned"),
            "{err}"
        );
        // The log grows; rerunning learns the new rows only.
        std::fs::write(&grow, &text).unwrap();
        let (ok, out, err) = learn(&robot_args(&grow, &extra));
        assert!(ok, "{err}");
        let v = json(&out);
        assert_eq!(v["resumed_after"], 250);
        assert_eq!(
            (v["rows_read"].as_u64(), v["rows_total"].as_u64()),
            (Some(350), Some(600))
        );
        let (one, one_trace) = (p("one.json"), p("one.csv"));
        let mut extra = vec!["--state", one.as_str(), "--trace", one_trace.as_str()];
        if time {
            extra.extend(["--time", "t"]);
        }
        assert!(learn(&robot_args(&whole, &extra)).0);
        assert_eq!(
            learning(Path::new(&state)),
            learning(Path::new(&one)),
            "time={time}"
        );
        assert_eq!(
            std::fs::read(&trace).unwrap(),
            std::fs::read(&one_trace).unwrap(),
            "time={time}: the trace is appended, not overwritten"
        );
    }
}

/// Another input, or one whose learned rows changed, is refused (the state untouched);
/// --from-start learns it from its first row on top of the state.
#[test]
fn another_input_is_refused_unless_from_start() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(100, false);
    let a = write(dir.path(), "a.csv", &text);
    let state = dir.path().join("s.json");
    let s = state.to_str().unwrap();
    assert!(learn(&robot_args(&a, &["--state", s])).0);
    let before = std::fs::read(&state).unwrap();
    let changed = write(dir.path(), "b.csv", &text.replacen("\n250,", "\n251,", 1));
    let shorter = write(dir.path(), "c.csv", &log(60, false));
    let other_header = write(
        dir.path(),
        "d.csv",
        &text.replacen("x,y,reward", "x,reward,y", 1),
    );
    for (input, needle) in [
        (
            &changed,
            "its first 100 rows (to line 101) differ from the 100 rows learned",
        ),
        (
            &shorter,
            "it has 60 rows, but the state has learned 100 rows",
        ),
        (&other_header, "its header differs"),
    ] {
        let (ok, _, err) = learn(&robot_args(input, &["--state", s]));
        assert!(!ok, "{input}");
        assert!(
            err.contains("not the input") && err.contains(needle) && err.contains("--from-start"),
            "{input}: {err}"
        );
        assert_eq!(std::fs::read(&state).unwrap(), before, "{input}");
    }
    let (ok, out, err) = learn(&robot_args(&shorter, &["--state", s, "--from-start"]));
    assert!(ok, "{err}");
    assert_eq!(json(&out)["rows_total"], 160);
    // A trace that is not the one the state was writing is not overwritten.
    let foreign = write(dir.path(), "foreign.csv", "keep me\n");
    let (ok, _, err) = learn(&robot_args(&shorter, &["--state", s, "--trace", &foreign]));
    assert!(
        !ok && err.contains("not the trace this state was writing"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&foreign).unwrap(), "keep me\n");
}

#[test]
fn outputs_in_a_missing_folder_are_refused_before_learning() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(50, false));
    for flag in ["--state", "--trace"] {
        let (ok, _, err) = learn(&robot_args(&input, &[flag, "/nonexistent/dir/out"]));
        assert!(!ok);
        assert!(
            err.contains(&format!("invalid {flag}"))
                && err.contains("/nonexistent/dir/out")
                && err.contains("does not exist"),
            "{err}"
        );
    }
}

#[test]
fn header_only_input_learns_nothing_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "h.csv", "x,y,reward\n");
    let (ok, out, err) = learn(&robot_args(&input, &[]));
    assert!(ok, "{err}");
    let v = json(&out);
    for what in anticipate::OUTPUTS {
        assert!(v["learned"][what].is_null(), "{what}: {v}");
    }
    assert!(err.contains("no data rows; nothing is learned"), "{err}");
}

#[test]
fn negative_and_infinite_numbers_are_values() {
    for (flag, value, needle) in [
        ("--k", "-inf", "invalid --k = -inf: expected"),
        ("--k", "-5", "invalid --k = -5"),
        ("--gamma", "-0.5", "invalid --gamma = -0.5"),
        ("--l", "-1e308", "invalid --l = -1e308"),
    ] {
        let (ok, _, err) = learn(&["--sensation", "x", "--reward", "r", flag, value]);
        assert!(!ok && err.contains(needle), "{flag} {value}: {err}");
    }
    // And +inf is a valid k: the hard maximum.
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(20, false));
    let (ok, _, err) = learn(&robot_args(&input, &["--k", "inf"]));
    assert!(ok, "{err}");
}

#[test]
fn ambiguous_columns_are_refused_and_names_trimmed() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(20, true));
    let dup = write(dir.path(), "dup.csv", "x,y,reward,x\n1,2,3,4\n");
    let jsonl = write(
        dir.path(),
        "dup.jsonl",
        "{\"x\":1,\"y\":2,\"reward\":0,\"y\":5}\n",
    );
    let cases: &[(&str, &[&str], &str)] = &[
        (
            &dup,
            &["--sensation", "x"],
            "the header names column \"x\" twice (columns 1 and 4)",
        ),
        (
            &input,
            &["--sensation", "x,x"],
            "invalid --sensation \"x,x\": sensation column \"x\" is named twice",
        ),
        (
            &input,
            &["--sensation", "x,reward"],
            "invalid --sensation \"x,reward\" with --reward \"reward\": column \"reward\" is both a sensation and the reward column",
        ),
        (
            &input,
            &["--sensation", "x", "--time", "x"],
            "invalid --sensation \"x\" with --time \"x\": column \"x\" is both a sensation and the time column",
        ),
        (
            &input,
            &["--sensation", "x", "--time", "reward"],
            "invalid --time \"reward\"",
        ),
        (
            &jsonl,
            &["--sensation", "x,y"],
            "line 1, column 27: malformed JSON: key \"y\" given twice: ambiguous",
        ),
    ];
    for (file, flags, needle) in cases {
        let mut args = vec!["--input", file, "--reward", "reward"];
        args.extend_from_slice(flags);
        let (ok, _, err) = learn(&args);
        assert!(!ok && err.contains(needle), "{flags:?}: {err}");
    }
    let (ok, out, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        " x , y",
        "--reward",
        " reward",
    ]);
    assert!(ok, "{err}");
    assert!(json(&out)["learned"]["desired"]["y"].is_number());
}

#[test]
fn jsonl_bom_detection_and_positions() {
    let dir = tempfile::tempdir().unwrap();
    let rows = "{\"x\":1,\"r\":0}\n{\"x\":75,\"r\":1}\n";
    let bom = write(dir.path(), "bom.jsonl", &format!("\u{feff}{rows}"));
    let (ok, out, err) = learn(&["--input", &bom, "--sensation", "x", "--reward", "r"]);
    assert!(ok, "{err}");
    assert_eq!(json(&out)["rows_read"], 2);
    // No format and no telling name: the first line decides.
    let plain = write(dir.path(), "log.txt", rows);
    let (ok, _, err) = learn(&["--input", &plain, "--sensation", "x", "--reward", "r"]);
    assert!(ok, "{err}");
    let o = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(["learn", "--sensation", "x", "--reward", "r"])
        .stdin(std::fs::File::open(&plain).unwrap())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A .csv name with JSON inside: the error says what to do.
    let wrong = write(dir.path(), "log.csv", rows);
    let (ok, _, err) = learn(&["--input", &wrong, "--sensation", "x", "--reward", "r"]);
    assert!(!ok && err.contains("--format jsonl"), "{err}");
}

#[test]
fn a_garbage_header_is_echoed_escaped_and_short() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = b"\x1b]0;owned\x07\x1b[2J,\xff\xfe".to_vec();
    bytes.extend(std::iter::repeat_n(b'z', 5000));
    bytes.extend_from_slice(b"\n1,2\n");
    let input = dir.path().join("g.csv");
    std::fs::write(&input, &bytes).unwrap();
    let o = anticipate(&[
        "learn",
        "--input",
        input.to_str().unwrap(),
        "--sensation",
        "x",
        "--reward",
        "r",
    ]);
    assert!(!o.status.success());
    assert!(
        !o.stderr.contains(&0x1b) && !o.stderr.contains(&0x07),
        "raw control bytes"
    );
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("no column named \"x\""), "{err}");
    assert!(err.len() < 400, "{} bytes: {err}", err.len());
}

#[test]
fn online_skip_invalid_answers_every_row_and_the_summary_is_apart() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", "x,r\n10,0\n20,oops\n75,1\n");
    let (ok, out, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x",
        "--reward",
        "r",
        "--online",
        "--skip-invalid",
    ]);
    assert!(ok, "{err}");
    let lines: Vec<serde_json::Value> = out.lines().map(json).collect();
    assert_eq!(lines.len(), 4, "{out}");
    assert_eq!(lines[1]["row"], 2);
    assert_eq!(lines[1]["skipped"], true);
    assert!(
        lines[1]["reason"]
            .as_str()
            .unwrap()
            .starts_with("line 3, column 2"),
        "{out}"
    );
    assert!(lines[0].get("skipped").is_none() && lines[2]["desired"]["x"] == 75.0);
    assert_eq!(lines[3]["summary"]["rows_skipped"], 1);
    assert!(lines[3].get("row").is_none());
}

#[test]
fn skipped_rows_are_shown_a_few_then_counted() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("x,r\n1,0\n");
    for _ in 0..40 {
        text.push_str("1,bad\n");
    }
    let input = write(dir.path(), "log.csv", &text);
    let (ok, _, err) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x",
        "--reward",
        "r",
        "--skip-invalid",
    ]);
    assert!(ok, "{err}");
    let shown = err
        .lines()
        .filter(|l| l.starts_with("skipped ") && l.contains("line "))
        .count();
    assert_eq!(shown, 5, "{err}");
    assert!(
        err.contains("further bad rows are skipped and counted, not shown"),
        "{err}"
    );
    assert!(err.contains("skipped 40 bad rows of 41 read"), "{err}");
}

/// `learn … | head -c0`: the summary cannot be written; an error, not a panic.
#[cfg(unix)]
#[test]
fn a_closed_stdout_is_an_error_not_a_panic() {
    let mut child = spawn(&["--sensation", "x,y", "--reward", "reward"]);
    // The reader is gone before the rows end, so before the summary is written.
    drop(child.stdout.take());
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(log(50, false).as_bytes()).unwrap();
    drop(stdin);
    let status = wait_or_fail(&mut child, "closed stdout");
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert!(!status.success());
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("writing the summary to standard output"),
        "{err}"
    );
}

/// With a terminal on standard input, `learn` says it waits for rows (run under `script`,
/// which gives it a pseudo-terminal; util-linux has it on every Linux).
#[cfg(target_os = "linux")]
#[test]
fn a_terminal_on_stdin_is_told_that_learn_waits_for_rows() {
    let command = format!(
        "{} learn --sensation x --reward r",
        env!("CARGO_BIN_EXE_anticipate")
    );
    let Ok(mut child) = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
    else {
        panic!("`script` (util-linux) is needed to give learn a terminal");
    };
    // The rows, then Ctrl-D at the start of a line: the end of the terminal's input.
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"x,r\n1,0\n\x04")
        .unwrap();
    let status = wait_or_fail(&mut child, "learn on a terminal");
    let mut out = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut out).unwrap();
    assert!(status.success(), "{out}");
    assert!(
        out.contains("reading rows from standard input (a terminal)"),
        "{out}"
    );
    assert!(out.contains("\"rows_read\": 1"), "{out}");
}

/// `kill -9` during a save leaves `.S.tmp-<pid>`: the next save removes those of processes
/// no longer running, and no other file.
#[test]
fn stale_temporaries_are_removed_on_the_next_save() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(20, false));
    let state = dir.path().join("s.json");
    // Pids above the kernel's limit (2^22 on Linux) cannot be running.
    let stale = write(dir.path(), ".s.json.tmp-999999998", "{");
    let unrelated = write(dir.path(), ".t.json.tmp-999999998", "{");
    let (ok, _, err) = learn(&robot_args(&input, &["--state", state.to_str().unwrap()]));
    assert!(ok, "{err}");
    assert!(!Path::new(&stale).exists(), "the stale temporary is left");
    assert!(Path::new(&unrelated).exists());
}

/// Regression (cold test): a `--from-start` run that stopped at its first row replaced the
/// state's record of the input it had learned, so the next plain run learned it twice.
#[test]
fn a_from_start_run_stopped_at_its_first_row_leaves_the_state_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(300, false);
    let full = write(dir.path(), "full.csv", &text);
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(1, "oops,1,0.5");
    let bad = write(dir.path(), "bad.csv", &(lines.join("\n") + "\n"));
    let state = dir.path().join("s.json");
    let st = state.to_str().unwrap();
    assert!(learn(&robot_args(&full, &["--state", st])).0);
    let before = std::fs::read(&state).unwrap();
    let (ok, _, err) = learn(&robot_args(&bad, &["--state", st, "--from-start"]));
    assert!(!ok && err.contains("line 2"), "{err}");
    assert_eq!(
        std::fs::read(&state).unwrap(),
        before,
        "the state file changed"
    );
    // The plain command still knows the 300 rows of full.csv.
    let (ok, out, err) = learn(&robot_args(&full, &["--state", st]));
    assert!(ok, "{err}");
    assert_eq!(json(&out)["rows_total"], 300);
}

/// Regression (cold test): a state whose trace mark was edited to fall inside the header (or
/// inside a row) cut the trace there and appended to it: refused now, the trace untouched.
#[test]
fn an_edited_trace_mark_is_refused_and_the_trace_kept() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(600, false);
    let cut = text.match_indices('\n').nth(300).unwrap().0 + 1;
    let grow = write(dir.path(), "grow.csv", &text[..cut]);
    let state = dir.path().join("s.json");
    let trace = dir.path().join("t.csv");
    let args = [
        "--state",
        state.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ];
    assert!(learn(&robot_args(&grow, &args)).0);
    std::fs::write(&grow, &text).unwrap();
    let kept = std::fs::read(&trace).unwrap();
    for bytes in [0u64, 5, 1000] {
        let mut v = json(&std::fs::read_to_string(&state).unwrap());
        let saved = v.clone();
        v["trace"]["bytes"] = bytes.into();
        std::fs::write(&state, v.to_string()).unwrap();
        let (ok, _, err) = learn(&robot_args(&grow, &args));
        assert!(!ok, "bytes = {bytes}");
        assert!(
            err.contains("not the end of a row"),
            "bytes = {bytes}: {err}"
        );
        assert_eq!(std::fs::read(&trace).unwrap(), kept, "bytes = {bytes}");
        std::fs::write(&state, saved.to_string()).unwrap();
    }
}

/// Regression (cold test): a sensation named like a column the trace adds (`t`, `reward`,
/// `desired_x`, `anticipated`) gave a trace whose header named a column twice.
#[test]
fn a_trace_that_would_repeat_a_column_name_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.csv");
    for (header, sensation, extra) in [
        ("t,reward,r", "t,reward", &[][..]),
        ("x,desired_x,r", "x,desired_x", &[][..]),
        ("anticipated,r", "anticipated", &["--many"][..]),
    ] {
        let input = write(dir.path(), "in.csv", &format!("{header}\n1,2,0.5\n"));
        let mut args = vec![
            "--input",
            input.as_str(),
            "--sensation",
            sensation,
            "--reward",
            "r",
            "--trace",
            trace.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (ok, _, err) = learn(&args);
        assert!(!ok, "{header}");
        assert!(err.contains("two columns named"), "{header}: {err}");
        assert!(!trace.exists(), "{header}: a trace was written");
    }
}

/// A signal while a file is learned batch by batch (read on one thread, learned on another)
/// saves a state of whole rows that matches its trace, and rerunning finishes with the bits
/// of one go: the rows read ahead but not learned are read again, none is lost or doubled.
#[cfg(unix)]
#[test]
fn a_signal_mid_batch_saves_whole_rows_and_resuming_equals_one_go() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "big.csv", &log(200_000, true));
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (state, trace) = (p("s.json"), p("t.csv"));
    let args = robot_args(
        &input,
        &["--time", "t", "--state", &state, "--trace", &trace],
    );
    let mut child = spawn(&args);
    // Learning has begun: whole buffers of the trace are on disk.
    let start = std::time::Instant::now();
    while std::fs::metadata(&trace).map_or(0, |m| m.len()) == 0
        && child.try_wait().unwrap().is_none()
    {
        assert!(start.elapsed() < Duration::from_secs(20), "hang guard");
        std::thread::sleep(Duration::from_millis(1));
    }
    let interrupted = child.try_wait().unwrap().is_none();
    if interrupted {
        signal(&child, "TERM");
    }
    let status = wait_or_fail(&mut child, "SIGTERM mid-batch");
    if interrupted && status.code() == Some(143) {
        let saved = rows_saved(Path::new(&state));
        assert!(saved > 0, "nothing saved");
        let text = std::fs::read_to_string(&trace).unwrap();
        assert_eq!(
            text.lines().count() as u64,
            saved + 1,
            "the trace holds the header and the rows the state holds"
        );
        let (ok, out, err) = learn(&args);
        assert!(ok, "{err}");
        assert_eq!(json(&out)["resumed_after"], saved);
    }
    let (one, one_trace) = (p("one.json"), p("one.csv"));
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--time", "t", "--state", &one, "--trace", &one_trace],
    ));
    assert!(ok, "{err}");
    assert_eq!(learning(Path::new(&state)), learning(Path::new(&one)));
    assert_eq!(
        std::fs::read(&trace).unwrap(),
        std::fs::read(&one_trace).unwrap(),
        "the resumed trace equals the trace of one go"
    );
}

/// A state that records no rows of an input (the Python package writes none) learns the
/// input from its first row on top of what it holds: said on standard error, since the
/// state may hold those rows already (a cold test: nothing was said).
#[test]
fn a_state_without_an_input_says_it_learns_from_the_start() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(50, false));
    let state = dir.path().join("state.json");
    let state_arg = state.to_str().unwrap();
    let args = [
        "--input",
        &input,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--state",
        state_arg,
    ];
    let (ok, _, stderr) = learn(&args);
    assert!(ok, "{stderr}");
    assert!(!stderr.contains("records no rows"), "{stderr}");
    let mut v = json(&std::fs::read_to_string(&state).unwrap());
    assert!(v.as_object_mut().unwrap().remove("input").is_some());
    std::fs::write(&state, serde_json::to_string(&v).unwrap()).unwrap();
    let (ok, stdout, stderr) = learn(&args);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("holds 50 samples but records no rows of an input")
            && stderr.contains("from its first row, on top of them, as --from-start does"),
        "{stderr}"
    );
    let summary = json(&stdout);
    assert_eq!(summary["resumed_after"], 0);
    assert_eq!(summary["rows_total"], 100);
}

/// A cold test: `--state` through a symbolic link loaded the target and then renamed the
/// new state over the link, so the link became a file and its target kept the old state.
#[cfg(unix)]
#[test]
fn a_state_through_a_link_is_saved_to_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(400, false);
    let first: String = text.lines().take(201).map(|l| format!("{l}\n")).collect();
    let input = write(dir.path(), "log.csv", &first);
    std::fs::create_dir(dir.path().join("real")).unwrap();
    let target = dir.path().join("real/s.json");
    let (ok, _, err) = learn(&robot_args(&input, &["--state", target.to_str().unwrap()]));
    assert!(ok, "{err}");
    let link = dir.path().join("s.json");
    std::os::unix::fs::symlink("real/s.json", &link).unwrap();
    std::fs::write(&input, &text).unwrap();
    let (ok, out, err) = learn(&robot_args(&input, &["--state", link.to_str().unwrap()]));
    assert!(ok, "{err}");
    assert_eq!(json(&out)["resumed_after"], 200);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(
        json(&std::fs::read_to_string(&target).unwrap())["rows_total"],
        400
    );
}

/// A cold test: two runs on one state file both saved it, and the first to finish lost
/// its learning. A run holds the state's lock (`.<name>.lock`, released when it ends,
/// however it ends); a second run is refused before it reads anything.
#[cfg(unix)]
#[test]
fn a_state_in_use_by_another_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(300, false));
    let state = dir.path().join("s.json");
    let lock = std::fs::File::create(dir.path().join(".s.json.lock")).unwrap();
    lock.lock().unwrap();
    let (ok, _, err) = learn(&robot_args(&input, &["--state", state.to_str().unwrap()]));
    assert!(!ok);
    assert!(err.contains("is in use by another run"), "{err}");
    assert!(!state.exists());
    lock.unlock().unwrap();
    let (ok, _, err) = learn(&robot_args(&input, &["--state", state.to_str().unwrap()]));
    assert!(ok, "{err}");
}

/// A cold test: `--state /proc/s.json` learnt the whole input, then could not save it.
#[cfg(target_os = "linux")]
#[test]
fn a_state_its_folder_cannot_take_is_refused_before_learning() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(300, false));
    let (ok, out, err) = learn(&robot_args(&input, &["--state", "/proc/anticipate-s.json"]));
    assert!(!ok && out.is_empty());
    assert!(err.contains("could not be saved in its folder"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// A state file whose name is too long to save under is refused before a row is read (it
/// had been refused only when saved, after the whole input: a pipe's rows were lost).
#[test]
fn a_state_name_too_long_is_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(200, false));
    let state = dir.path().join(format!("{}.json", "s".repeat(251)));
    let (ok, _, stderr) = learn(&[
        "--input",
        &input,
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--state",
        state.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("256 bytes, over the 255-byte limit"),
        "{stderr}"
    );
    assert!(
        stderr.contains("refusing before anything is read"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the log"
    );
}

/// Regression (cold test): a `--from-start` run stopped by a bad row said "rerunning the
/// same command resumes after line N", and the same command learned the saved rows again.
#[test]
fn a_failed_from_start_run_says_to_rerun_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(300, false);
    let full = write(dir.path(), "full.csv", &text);
    let mut lines: Vec<&str> = text.lines().collect();
    lines[51] = "oops,1,0.5";
    let bad = write(dir.path(), "bad.csv", &(lines.join("\n") + "\n"));
    let state = dir.path().join("s.json");
    let st = state.to_str().unwrap();
    assert!(learn(&robot_args(&full, &["--state", st])).0);
    let (ok, _, err) = learn(&robot_args(&bad, &["--state", st, "--from-start"]));
    assert!(!ok && err.contains("line 52"), "{err}");
    assert!(
        err.contains("without asking to start at the first row resumes after line 51")
            && err.contains("rerun without --from-start"),
        "{err}"
    );
    assert!(!err.contains("rerunning the same command"), "{err}");
    // Done as it says, every row is learned once: 300, then 50 and the 249 after the bad one.
    let (ok, out, err) = learn(&robot_args(&bad, &["--state", st, "--skip-invalid"]));
    assert!(ok, "{err}");
    let summary = json(&out);
    assert_eq!(
        (&summary["rows_total"], &summary["skipped_total"]),
        (&600.into(), &1.into())
    );
}

/// Regression (cold test): `--state s.json/` was taken as `s.json` until the save, after
/// the whole input, failed on it.
#[test]
fn a_state_named_like_a_folder_is_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(50, false));
    let state = format!("{}/s.json/", dir.path().display());
    let (ok, out, err) = learn(&robot_args(&input, &["--state", &state]));
    assert!(!ok && out.is_empty());
    assert!(
        err.contains("ends in a slash") && err.contains("refusing before anything is read"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the log"
    );
}

/// Regression (cold test): a trace deleted since the state was saved was started afresh
/// without a word, losing the rows of before, where an emptied one was refused.
#[test]
fn a_deleted_trace_is_refused_as_an_emptied_one_is() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(400, false);
    let cut = text.match_indices('\n').nth(200).unwrap().0 + 1;
    let grow = write(dir.path(), "grow.csv", &text[..cut]);
    let state = dir.path().join("s.json");
    let trace = dir.path().join("t.csv");
    let args = [
        "--state",
        state.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ];
    assert!(learn(&robot_args(&grow, &args)).0);
    std::fs::write(&grow, &text).unwrap();
    let saved = std::fs::read(&state).unwrap();
    std::fs::remove_file(&trace).unwrap();
    let (ok, _, err) = learn(&robot_args(&grow, &args));
    assert!(!ok, "{err}");
    assert!(
        err.contains("it is gone") && err.contains("give another --trace PATH"),
        "{err}"
    );
    assert!(!trace.exists());
    assert_eq!(std::fs::read(&state).unwrap(), saved, "the state changed");
    // Another trace holds this run's rows.
    let other = dir.path().join("t2.csv");
    let (ok, _, err) = learn(&robot_args(
        &grow,
        &[
            "--state",
            state.to_str().unwrap(),
            "--trace",
            other.to_str().unwrap(),
        ],
    ));
    assert!(ok, "{err}");
    assert_eq!(
        std::fs::read_to_string(&other).unwrap().lines().count(),
        1 + 200
    );
}

/// `learn` with `args`, `text` through a pipe on standard input.
fn learn_piped(args: &[&str], text: &str) -> (bool, String, String) {
    let mut all = vec!["learn", "--input", "-"];
    all.extend_from_slice(args);
    let mut child = spawn_piped(&all);
    let mut stdin = child.stdin.take().unwrap();
    let text = text.to_string();
    // Written from a thread, so that a child that stops reading does not block the test.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(text.as_bytes());
    });
    let o = child.wait_with_output().unwrap();
    writer.join().unwrap();
    (
        o.status.success(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

/// Regression (cold test): a CRLF log learned while its last row's LF was not yet written
/// could not be resumed once it was: the CR had been hashed with the row. (Through a pipe,
/// whose end is the end: the last line of a file without its line ending is left unread.)
#[test]
fn a_log_cut_between_cr_and_lf_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(300, false).replace('\n', "\r\n");
    let cut = text.match_indices('\n').nth(150).unwrap().0;
    let grow = write(dir.path(), "grow.csv", &text);
    let state = dir.path().join("s.json");
    let st = state.to_str().unwrap();
    let args = ["--sensation", "x,y", "--reward", "reward", "--state", st];
    let (ok, out, err) = learn_piped(&args, &text[..cut]);
    assert!(ok && json(&out)["rows_total"] == 150, "{err}");
    let (ok, out, err) = learn(&robot_args(&grow, &["--state", st]));
    assert!(ok, "{err}");
    let summary = json(&out);
    assert_eq!(
        (&summary["resumed_after"], &summary["rows_total"]),
        (&150.into(), &300.into())
    );
}

/// Regression (cold test): with --skip-invalid, a last row the log's writer had not finished
/// was skipped and counted as read, so the grown log could not be resumed. It is left unread
/// now (said on standard error), and read once it is whole; a bad row that has its line
/// ending is skipped and counted as before.
#[test]
fn an_unfinished_last_row_is_left_for_the_rerun() {
    let dir = tempfile::tempdir().unwrap();
    for jsonl in [false, true] {
        let text = if jsonl {
            log(300, true)
                .lines()
                .skip(1)
                .map(|l| {
                    let v: Vec<&str> = l.split(',').collect();
                    format!(
                        "{{\"t\":{},\"x\":{},\"y\":{},\"reward\":{}}}\n",
                        v[0], v[1], v[2], v[3]
                    )
                })
                .collect::<String>()
        } else {
            log(300, true)
        };
        let rows_before = 200;
        let cut = text
            .match_indices('\n')
            .nth(rows_before - usize::from(jsonl))
            .unwrap()
            .0
            + 1;
        let half = cut + 7;
        let name = if jsonl { "grow.jsonl" } else { "grow.csv" };
        let grow = write(dir.path(), name, &text[..half]);
        let state = dir.path().join(format!("s{jsonl}.json"));
        let st = state.to_str().unwrap();
        let args = ["--state", st, "--time", "t", "--skip-invalid"];
        let (ok, out, err) = learn(&robot_args(&grow, &args));
        assert!(ok, "{err}");
        assert!(
            err.contains("not read") && err.contains("left unread"),
            "{err}"
        );
        let summary = json(&out);
        assert_eq!(
            (&summary["rows_total"], &summary["skipped_total"]),
            (&(rows_before as u64).into(), &0.into()),
            "{jsonl}"
        );
        std::fs::write(&grow, &text).unwrap();
        let (ok, out, err) = learn(&robot_args(&grow, &args));
        assert!(ok, "{err}");
        let summary = json(&out);
        assert_eq!(
            (&summary["resumed_after"], &summary["rows_total"]),
            (&(rows_before as u64).into(), &300.into()),
            "{jsonl}"
        );
    }
    // With its line ending, a bad last row is a bad row: skipped and counted.
    let text = log(100, false) + "oops\n";
    let bad = write(dir.path(), "bad.csv", &text);
    let (ok, out, err) = learn(&robot_args(&bad, &["--skip-invalid"]));
    assert!(ok && !err.contains("not read"), "{err}");
    assert_eq!(json(&out)["rows_skipped"], 1);
}

/// Regression (cold test): `--state -` wrote a file named `-`; `-` is standard input to
/// --input, and names no file of --state or --trace.
#[test]
fn a_dash_is_no_state_or_trace() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(20, false));
    for flag in ["--state", "--trace"] {
        let (ok, out, err) = learn(&robot_args(&input, &[flag, "-"]));
        assert!(!ok && out.is_empty());
        assert!(err.contains(&format!("invalid {flag} -")), "{err}");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the log"
    );
}

/// A run on a pipe that waits for rows after `rows` lines of `text` were sent, with each of
/// its --online answers read: standard input still open.
fn waiting_run(
    args: &[&str],
    text: &str,
    rows: usize,
) -> (std::process::Child, std::process::ChildStdin) {
    let mut all = vec!["learn", "--online"];
    all.extend_from_slice(args);
    let mut child = spawn_piped(&all);
    let mut stdin = child.stdin.take().unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    for l in text.lines().take(rows + 1) {
        writeln!(stdin, "{l}").unwrap();
    }
    stdin.flush().unwrap();
    let mut line = String::new();
    for _ in 0..rows {
        line.clear();
        out.read_line(&mut line).unwrap();
    }
    (child, stdin)
}

/// Regression (second cold test): interrupted, a `--from-start` run said only "state saved",
/// and rerun as it was it learned its rows again; and two runs writing one trace mixed their
/// rows, even into one line.
#[test]
fn an_interrupted_from_start_run_says_to_rerun_without_it_and_a_trace_has_one_writer() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(100, false);
    let full = write(dir.path(), "full.csv", &text);
    let state = dir.path().join("s.json");
    let trace = dir.path().join("t.csv");
    let (st, tr) = (state.to_str().unwrap(), trace.to_str().unwrap());
    assert!(learn(&robot_args(&full, &["--state", st])).0);
    let args = [
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--state",
        st,
        "--from-start",
        "--trace",
        tr,
    ];
    let (child, stdin) = waiting_run(&args, &text, 30);
    // A second run on the same trace, with a state of its own, is refused while it runs.
    let other = dir.path().join("other.json");
    let (ok, out, err) = learn(&robot_args(
        &full,
        &["--state", other.to_str().unwrap(), "--trace", tr],
    ));
    assert!(!ok && out.is_empty());
    assert!(err.contains("another run is writing it"), "{err}");
    assert!(!other.exists());
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let output = child.wait_with_output().unwrap();
    drop(stdin);
    let err = String::from_utf8(output.stderr).unwrap();
    assert!(
        err.contains("state saved after 130 rows")
            && err.contains("they include 30 rows of this input: rerunning without asking to start at the first row goes on after them"),
        "{err}"
    );
}

/// Regression (second cold test): `s.json/.` got past the checks and failed at the save;
/// the state's own lock was taken as a trace; a run without --trace ended the state's trace
/// without a word; a half-written last line too long to be a row, or whose time stamp was
/// cut short, was skipped and counted.
#[test]
fn more_ways_in_are_refused_or_said() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(200, true);
    let input = write(dir.path(), "log.csv", &text);
    let state = dir.path().join("s.json");
    let st = state.to_str().unwrap();
    for bad in [
        format!("{st}/."),
        format!("{st}/.."),
        format!("{}/x/.", dir.path().display()),
    ] {
        let (ok, out, err) = learn(&robot_args(&input, &["--state", &bad]));
        // Refused before reading, by this check or the folder's.
        assert!(!ok && out.is_empty(), "{bad}: {err}");
        assert!(
            err.contains("ends in .") || err.contains("does not exist"),
            "{bad}: {err}"
        );
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the log"
    );
    assert!(learn(&robot_args(&input, &["--state", st, "--time", "t"])).0);
    let lock = dir.path().join(".s.json.lock");
    assert!(lock.exists());
    let (ok, _, err) = learn(&robot_args(
        &input,
        &[
            "--state",
            st,
            "--time",
            "t",
            "--trace",
            lock.to_str().unwrap(),
        ],
    ));
    assert!(
        !ok && err.contains("it is the lock of the state file"),
        "{err}"
    );
    // With a trace, then without one: said.
    let traced = dir.path().join("traced.json");
    let trace = dir.path().join("t.csv");
    let cut = text.match_indices('\n').nth(100).unwrap().0 + 1;
    let grow = write(dir.path(), "grow.csv", &text[..cut]);
    let targs = ["--state", traced.to_str().unwrap(), "--time", "t"];
    let with_trace = [&targs[..], &["--trace", trace.to_str().unwrap()]].concat();
    assert!(learn(&robot_args(&grow, &with_trace)).0);
    let more = text.match_indices('\n').nth(150).unwrap().0 + 1;
    std::fs::write(&grow, &text[..more]).unwrap();
    let (ok, _, err) = learn(&robot_args(&grow, &targs));
    assert!(ok && err.contains("no longer continues its trace"), "{err}");
    // A last line over 1 MiB without its newline, then a time stamp cut short (the time
    // column last): left unread, then read once whole.
    let long = format!("{}0,{},1,0.5", &text[..cut], "1".repeat(2 << 20));
    let reordered: String = text
        .lines()
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            format!("{},{},{},{}\n", v[1], v[2], v[3], v[0])
        })
        .collect();
    let rcut = reordered.match_indices('\n').nth(100).unwrap().0 + 1;
    let whole_row = &reordered[rcut..reordered[rcut..].find('\n').unwrap() + rcut + 1];
    let cut_time = format!(
        "{}{}",
        &reordered[..rcut],
        &whole_row[..whole_row.len() - 3]
    );
    for (i, (partial, whole)) in [
        (long.clone(), format!("{long}\n{}", &text[cut..])),
        (cut_time, reordered.clone()),
    ]
    .into_iter()
    .enumerate()
    {
        let f = write(dir.path(), &format!("cut{i}.csv"), &partial);
        let s = dir.path().join(format!("cut{i}.json"));
        let args = [
            "--state",
            s.to_str().unwrap(),
            "--time",
            "t",
            "--skip-invalid",
        ];
        let (ok, out, err) = learn(&robot_args(&f, &args));
        assert!(
            ok && err.contains("not read") && err.contains("left unread"),
            "{i}: {err}"
        );
        assert_eq!(json(&out)["rows_total"], 100, "{i}");
        std::fs::write(&f, &whole).unwrap();
        let (ok, out, err) = learn(&robot_args(&f, &args));
        assert!(ok, "{i}: {err}");
        assert_eq!(json(&out)["resumed_after"], 100, "{i}");
    }
}

/// Regression (third cold test): the cleaning of a state's stale temporaries removed the
/// run's own input or trace named like them; a hard link to a trace being written had a
/// lock of its own; a link to the state's lock, not made yet, was taken as the trace; a
/// `--from-start` run that left its last line unread did not say to rerun
/// without it; `--scale-free` on a header alone blamed a spread too large; a refused time
/// stamp at the end of the input, without `--skip-invalid`, suggested it.
#[test]
fn a_third_round_of_ways_in() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let text = log(100, true);
    let input = write(dir.path(), "log.csv", &text);
    let st = d("s.json");
    let s = st.to_str().unwrap();
    // Named as the state's temporaries (of a process that is gone): refused.
    let named = write(dir.path(), ".s.json.tmp-4000000001", &text);
    let (ok, _, err) = learn(&robot_args(&named, &["--state", s, "--format", "csv"]));
    assert!(
        !ok && err.contains("that of the state file's temporaries"),
        "{err}"
    );
    let trace = d(".s.json.tmp-4000000002");
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--state", s, "--trace", trace.to_str().unwrap()],
    ));
    assert!(
        !ok && err.contains("that of the state file's temporaries"),
        "{err}"
    );
    assert!(Path::new(&named).exists() && !trace.exists() && !st.exists());
    // A link to the state's lock, which the run makes: refused, and the lock left empty.
    std::os::unix::fs::symlink(".s.json.lock", d("tl.csv")).unwrap();
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--state", s, "--trace", d("tl.csv").to_str().unwrap()],
    ));
    assert!(
        !ok && err.contains("it is the lock of the state file"),
        "{err}"
    );
    assert_eq!(std::fs::metadata(d(".s.json.lock")).unwrap().len(), 0);
    // A hard link to a trace another run writes is the same trace.
    let real = d("real.csv");
    let args = [
        "--sensation",
        "x,y",
        "--reward",
        "reward",
        "--trace",
        real.to_str().unwrap(),
    ];
    let (child, stdin) = waiting_run(&args, &log(100, false), 10);
    std::fs::hard_link(&real, d("hard.csv")).unwrap();
    let (ok, _, err) = learn(&robot_args(
        &input,
        &["--trace", d("hard.csv").to_str().unwrap()],
    ));
    assert!(!ok && err.contains("another run is writing it"), "{err}");
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let done = child.wait_with_output().unwrap();
    drop(stdin);
    assert_eq!(done.status.code(), Some(143));
    // The trace holds the first run's rows only, each whole.
    let kept = std::fs::read_to_string(&real).unwrap();
    assert_eq!(kept.lines().count(), 1 + 10, "{kept}");
    assert!(kept.ends_with('\n'));
    // --from-start leaving its last line unread says how to go on.
    assert!(learn(&robot_args(&input, &["--state", s, "--time", "t"])).0);
    let cut = text.match_indices('\n').nth(50).unwrap().0 + 4;
    let half = write(dir.path(), "half.csv", &text[..cut]);
    let (ok, _, err) = learn(&robot_args(
        &half,
        &[
            "--state",
            s,
            "--time",
            "t",
            "--from-start",
            "--skip-invalid",
        ],
    ));
    assert!(
        ok && err.contains("left unread")
            && err.contains("rerunning without asking to start at the first row"),
        "{err}"
    );
    // --scale-free on a header alone, or on bad rows only.
    for body in ["", "0,abc,1,1\n"] {
        let f = write(dir.path(), "h.csv", &format!("t,x,y,reward\n{body}"));
        let (ok, _, err) = learn(&robot_args(
            &f,
            &["--time", "t", "--scale-free", "--skip-invalid"],
        ));
        assert!(
            !ok && err.contains("no row that can be learned") && err.contains("--scale"),
            "{err}"
        );
    }
    // A time stamp at the end of the input that does not increase: left unread, no hint.
    let f = write(
        dir.path(),
        "t.csv",
        "x,y,reward,t\n0,0,0,0\n1,0,0,19\n3,0,1,2",
    );
    // From a file: not learned at all, its writer may be half-way through it.
    let (ok, _, err) = learn(&robot_args(
        &f,
        &["--time", "t", "--state", d("t.json").to_str().unwrap()],
    ));
    assert!(ok && err.contains("may still be being written"), "{err}");
    // From a pipe, whose end is the end: refused by the learner, and left unread all the same.
    let (ok, _, err) = learn_piped(
        &["--sensation", "x,y", "--reward", "reward", "--time", "t"],
        &std::fs::read_to_string(&f).unwrap(),
    );
    assert!(
        !ok && err.contains("left unread") && !err.contains("--skip-invalid skips"),
        "{err}"
    );
}

/// Regression (fourth cold test): the last line of a file, cut in a number by its writer
/// (`0.` of `0.5`), was learned as it was, and the grown log refused for good; and a file
/// named as the trace that is a state file was written over, a running run's included.
#[test]
fn a_files_unfinished_last_line_waits_and_no_state_becomes_a_trace() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(dir.path(), "g.csv", "t,x,r\n0,1,0\n1,2,0.");
    let st = dir.path().join("s.json");
    let args = [
        "--sensation",
        "x",
        "--reward",
        "r",
        "--time",
        "t",
        "--state",
        st.to_str().unwrap(),
    ];
    let with = |input: &str| {
        let mut a = vec!["--input", input];
        a.extend_from_slice(&args);
        learn(&a)
    };
    let (ok, out, err) = with(&g);
    assert!(ok && err.contains("line 3 has no line ending"), "{err}");
    assert_eq!(json(&out)["rows_total"], 1);
    std::fs::write(&g, "t,x,r\n0,1,0\n1,2,0.5\n2,3,0\n").unwrap();
    let (ok, out, err) = with(&g);
    assert!(ok, "{err}");
    let summary = json(&out);
    assert_eq!(
        (&summary["resumed_after"], &summary["rows_total"]),
        (&1.into(), &3.into())
    );
    // The same rows in one go give the same learner.
    let one = dir.path().join("one.json");
    let mut a = vec![
        "--input",
        g.as_str(),
        "--sensation",
        "x",
        "--reward",
        "r",
        "--time",
        "t",
    ];
    a.extend(["--state", one.to_str().unwrap()]);
    assert!(learn(&a).0);
    assert_eq!(learning(&st)["learner"], learning(&one)["learner"]);
    // A state file as a trace: refused, and left as it was.
    let kept = std::fs::read(&one).unwrap();
    let (ok, _, err) = learn(&[
        "--input",
        &g,
        "--sensation",
        "x",
        "--reward",
        "r",
        "--trace",
        one.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("it is a state file"), "{err}");
    assert_eq!(std::fs::read(&one).unwrap(), kept);
}

/// Regression (fourth cold test): resuming with a hard link to the state's trace was refused
/// as another trace, though links of other kinds were taken.
#[test]
fn a_hard_link_to_the_trace_is_the_trace() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(200, false);
    let cut = text.match_indices('\n').nth(100).unwrap().0 + 1;
    let grow = write(dir.path(), "grow.csv", &text[..cut]);
    let state = dir.path().join("s.json");
    let (t, h) = (dir.path().join("t.csv"), dir.path().join("h.csv"));
    let st = state.to_str().unwrap();
    assert!(
        learn(&robot_args(
            &grow,
            &["--state", st, "--trace", t.to_str().unwrap()]
        ))
        .0
    );
    std::fs::hard_link(&t, &h).unwrap();
    std::fs::write(&grow, &text).unwrap();
    let (ok, _, err) = learn(&robot_args(
        &grow,
        &["--state", st, "--trace", h.to_str().unwrap()],
    ));
    assert!(ok, "{err}");
    assert_eq!(
        std::fs::read_to_string(&t).unwrap().lines().count(),
        1 + 200
    );
}

/// Regression (fifth cold test): the last line of a file, half-written so that it is not a
/// row (`9,22`), stopped the run with an error and no summary, where one that parsed was
/// left unread: both are left unread now, and the run ends as usual.
#[test]
fn a_files_half_written_last_line_ends_the_run_as_usual() {
    let dir = tempfile::tempdir().unwrap();
    let text = log(10, true);
    let g = write(dir.path(), "g.csv", &(text.clone() + "9,22"));
    let st = dir.path().join("s.json");
    let args = ["--time", "t", "--state", st.to_str().unwrap(), "--online"];
    let (ok, out, err) = learn(&robot_args(&g, &args));
    assert!(
        ok && err.contains("not read") && err.contains("left unread"),
        "{err}"
    );
    let last = out.lines().last().unwrap();
    assert_eq!(json(last)["summary"]["rows_total"], 10, "{out}");
    assert_eq!(out.lines().count(), 10 + 1);
}

/// The lock of a state reached through a link is beside the file it leads to, under that
/// file's name: given as the trace, refused (the check had named the lock after the link).
#[test]
fn the_lock_of_a_linked_state_is_no_trace() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "log.csv", &log(20, false));
    std::fs::create_dir(dir.path().join("d")).unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink("d/real.json", &link).unwrap();
    let lock = dir.path().join("d/.real.json.lock");
    let (ok, _, err) = learn(&robot_args(
        &input,
        &[
            "--state",
            link.to_str().unwrap(),
            "--trace",
            lock.to_str().unwrap(),
        ],
    ));
    assert!(
        !ok && err.contains("it is the lock of the state file"),
        "{err}"
    );
    assert_eq!(std::fs::metadata(&lock).unwrap().len(), 0);
}
