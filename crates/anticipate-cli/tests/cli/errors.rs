//! Bad flags: a clear error naming the flag and its value, and a non-zero exit.

use crate::anticipate;

fn fails_with(args: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut all = vec!["koala", "--out", dir.path().to_str().unwrap()];
    all.extend_from_slice(args);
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
fn bad_flags_are_named() {
    fails_with(
        &["--gamma", "0"],
        "invalid --gamma = 0: expected a number in (0, 1]",
    );
    fails_with(&["--gamma", "1.5"], "--gamma = 1.5");
    fails_with(&["--k", "abc"], "invalid value 'abc' for '--k <K>'");
    fails_with(&["--k", "-5"], "invalid --k = -5");
    fails_with(&["--l", "0"], "invalid --l = 0");
    fails_with(
        &["--boxes", "75,600"],
        "invalid --boxes = 75,600: expected positions inside the sweep range [0, 500]",
    );
    fails_with(&["--boxes", "75,x"], "--boxes");
    fails_with(
        &["--width", "0"],
        "invalid --width = 0: expected a finite number > 0",
    );
    fails_with(&["--steps", "0"], "--steps");
    fails_with(&["--forgetting", "sometimes"], "--forgetting");
    fails_with(&["--range", "500,0"], "--range");
    fails_with(&["--reward-noise", "-1"], "--reward-noise");
}

/// `learn`'s flags: each error names the flag and its value, before any input is read.
#[test]
fn learn_flags_are_named() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["--checkpoint-every", "0", "--state", "s.json"],
            "invalid --checkpoint-every = 0",
        ),
        (
            &["--checkpoint-every", "-5"],
            "invalid value '-5' for '--checkpoint-every <N>'",
        ),
        (&["--from-start"], "--from-start needs --state PATH"),
        (
            &["--format", "xml"],
            "invalid value 'xml' for '--format <FORMAT>'",
        ),
        (
            &["--k", "-inf"],
            "invalid --k = -inf: expected a number > 0",
        ),
        (&["--gamma", "-1e-300"], "invalid --gamma = -1e-300"),
        (
            &["--sensation", "x,,y"],
            "invalid --sensation \"x,,y\": an empty sensation column name",
        ),
        (
            &["--reward", " "],
            "invalid --reward \"\": an empty reward column name",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["learn", "--input", "/nonexistent.csv"];
        for (flag, value) in [("--sensation", "x"), ("--reward", "r")] {
            if !extra.contains(&flag) {
                args.extend([flag, value]);
            }
        }
        args.extend_from_slice(extra);
        let o = anticipate(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(
            !stderr.contains("opening the input"),
            "{extra:?}: checked first: {stderr}"
        );
    }
}

/// Regression (cold test): `--out` naming a file failed at the end with the file system's
/// "File exists"; now every command that writes a folder refuses it first, naming the flag.
#[test]
fn an_out_that_is_a_file_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("taken.csv");
    std::fs::write(&file, "keep me").unwrap();
    let out = file.to_str().unwrap();
    for command in [
        vec!["koala", "--out", out],
        vec!["arena", "--out", out],
        vec!["study", "--seeds", "1", "--out", out],
        vec!["compare", "--quick", "--seeds", "1", "--out", out],
        vec!["act", "--seeds", "1", "--out", out],
    ] {
        let o = anticipate(&command);
        assert!(!o.status.success(), "{command:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("invalid --out"), "{command:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

/// Regression (second cold test): `act --first-seed 2^64−1` panicked (the seed range
/// wrapped), huge heights hung the figures, huge `--steps` aborted out of memory, and flags
/// of the other task or regime were ignored in silence.
#[test]
fn act_refuses_what_it_cannot_run_or_would_ignore() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("act");
    for (args, needle) in [
        (
            // Its last seed would be 2^64 (seed 2^64 − 1 alone is valid).
            &["--first-seed", "18446744073709551615", "--seeds", "2"][..],
            "invalid --first-seed",
        ),
        (
            &["--boxes", "100", "--heights", "1e308"][..],
            "invalid --heights",
        ),
        (
            &["--task", "arena", "--rewards", "100:100:1e308"][..],
            "invalid --rewards",
        ),
        (
            &["--task", "arena", "--rewards", "100:100:-1"][..],
            "a punishment goes in --punishments",
        ),
        (
            &["--task", "arena", "--rewards", "9999:9999"][..],
            "inside the arena, 0 to 500",
        ),
        (
            &["--task", "arena", "--rewards", ""][..],
            "invalid --rewards",
        ),
        (&["--steps", "99999999999999"][..], "invalid --steps"),
        (
            &["--task", "arena", "--boxes", "1,2"][..],
            "--boxes and --heights are for --task corridor",
        ),
        (
            &["--drain", "5"][..],
            "--drain and --regrow are for --regime foraging",
        ),
        (
            &["--task", "arena", "--start", "250"][..],
            "invalid --start \"250\": expected X:Y",
        ),
        (
            &["--task", "arena", "--start", "250:501"][..],
            "expected a position from 0 to 500",
        ),
        (
            &["--start", "250:250"][..],
            "invalid --start \"250:250\": expected X",
        ),
        (&["--start", "-1"][..], "invalid --start"),
    ] {
        let mut all = vec!["act", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = anticipate(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.join("summary.json").exists(), "{args:?} wrote files");
    }
}

/// A reader that has gone before the report is printed (`anticipate koala | head -1`, or
/// none at all) ends the run quietly, its files written: `print!` had panicked (a cold
/// test, `koala`, `study` and `act`).
#[test]
fn a_closed_stdout_ends_the_report_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [&[&str]; 3] = [
        &["koala", "--steps-per-sweep", "50"],
        &["study", "--seeds", "1", "--sweeps", "2"],
        &[
            "act", "--task", "corridor", "--steps", "300", "--seeds", "1",
        ],
    ];
    for (i, args) in runs.iter().enumerate() {
        let out = dir.path().join(format!("run{i}"));
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_anticipate"))
            .args(*args)
            .args(["--out", out.to_str().unwrap()])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reading end, closed before anything is printed
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            std::fs::read_dir(&out).unwrap().count() > 0,
            "{args:?}: files written"
        );
    }
}
