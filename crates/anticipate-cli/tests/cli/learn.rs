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

#[test]
fn online_lines_arrive_one_per_row_through_a_pipe() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(["learn", "--sensation", "x", "--reward", "r", "--online"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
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
    assert_eq!(summary["rows_read"], 3);
    assert!(child.wait().unwrap().success());
}

/// Learning in two halves with a restart between gives the same bits as in one go.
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
        let run = |input: &str, state: &Path, trace: &str| {
            let mut a = args.clone();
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
        let s1 = run(&whole, &one, &tr("t1.csv"));
        run(&a, &two, &tr("t2a.csv"));
        let s2 = run(&b, &two, &tr("t2b.csv"));
        assert_eq!(s1["learned"], s2["learned"], "time={time} split={split}");
        assert_eq!(s2["rows_total"], 800);
        assert_eq!(
            std::fs::read(&one).unwrap(),
            std::fs::read(&two).unwrap(),
            "state files differ (time={time}, split={split})"
        );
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
            "version Some(99)",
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
        err.contains("the 100 rows learned before it are saved"),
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
        std::fs::read(&s_bad).unwrap(),
        std::fs::read(&s_ref).unwrap(),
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
            "line 3: 1 fields, but the header has 2",
        ),
        (
            "c.csv",
            "x,rew\n1,2\n",
            &[],
            "no column named \"r\" in the header (columns: x, rew)",
        ),
        (
            "d.csv",
            "x,r,t\n1,2,5\n1,2,5\n",
            &["--time", "t"],
            "line 3, field \"t\": time 5 does not increase after 5",
        ),
        (
            "e.csv",
            "x,r\n1,1e400\n",
            &[],
            "line 2, column 2 (\"r\"): inf: expected a finite number",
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
            "line 1: malformed JSON at column 8",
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
        let mut child = Command::new(env!("CARGO_BIN_EXE_anticipate"))
            .args([
                "learn",
                "--sensation",
                "x",
                "--reward",
                "r",
                "--online",
                "--state",
                state.to_str().unwrap(),
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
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

/// A crash at any instant leaves a whole state: kill -9 while it checkpoints every row.
#[cfg(unix)]
#[test]
fn a_crash_never_leaves_a_torn_state() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "big.csv", &log(200_000, false));
    let state = dir.path().join("s.json");
    for attempt in 0..5 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_anticipate"))
            .args([
                "learn",
                "--input",
                &input,
                "--sensation",
                "x,y",
                "--reward",
                "reward",
                "--state",
                state.to_str().unwrap(),
                "--checkpoint-every",
                "1",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(150 + 40 * attempt));
        child.kill().unwrap(); // SIGKILL: no handler runs
        child.wait().unwrap();
        if state.exists() {
            let text = std::fs::read_to_string(&state).unwrap();
            let v: serde_json::Value = serde_json::from_str(&text)
                .unwrap_or_else(|e| panic!("torn state after kill: {e}"));
            assert_eq!(v["format"], "anticipate-learn-state");
            // And it resumes.
            let (ok, _, err) = learn(&[
                "--input",
                &write(dir.path(), "one.csv", "x,y,reward\n1,2,3\n"),
                "--sensation",
                "x,y",
                "--reward",
                "reward",
                "--state",
                state.to_str().unwrap(),
            ]);
            assert!(ok, "{err}");
        }
    }
    assert!(state.exists(), "some checkpoint was written in 150 ms");
}
