//! State files: the version, fields out of range or contradicting each other, and errors
//! that name no flag (the binary adds its own hints).

use anticipate_stream::error::{Error, StateProblem};
use anticipate_stream::input::Columns;
use anticipate_stream::session::{run_on, Options, STATE_VERSION};
use std::path::Path;

fn columns() -> Columns {
    Columns {
        sensation: vec!["x".into()],
        reward: "r".into(),
        time: None,
    }
}

fn run(options: &Options, text: &str) -> Result<serde_json::Value, Error> {
    run_on(
        options,
        "log.csv",
        Box::new(std::io::Cursor::new(text.as_bytes().to_vec())),
        Box::new(std::io::sink()),
    )
}

fn with_state(state: &Path) -> Options {
    Options {
        state: Some(state.to_path_buf()),
        ..Options::new(columns())
    }
}

/// A saved state, edited by `edit`, then loaded: the error it gives.
fn load_edited(edit: impl Fn(&mut serde_json::Value)) -> Error {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("s.json");
    let options = with_state(&state);
    run(&options, "x,r\n1,0\n2,1\n3,0\n").unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&state).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&state, v.to_string()).unwrap();
    run(&options, "x,r\n1,0\n2,1\n3,0\n4,0\n").unwrap_err()
}

#[test]
fn version_1_state_files_are_refused_with_a_reason() {
    assert_eq!(STATE_VERSION, 2);
    let e = load_edited(|v| v["version"] = 1.into());
    assert!(
        matches!(
            e,
            Error::State {
                problem: StateProblem::Version,
                ..
            }
        ),
        "{e}"
    );
    let m = e.to_string();
    assert!(
        m.contains("state format version 1") && m.contains("did not record how far into its input"),
        "{m}"
    );
}

#[test]
fn out_of_range_or_inconsistent_fields_are_refused_by_name() {
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["rows_total"] = u64::MAX.into()),
            "field \"rows_total\" = 18446744073709551615 is out of range",
        ),
        (
            Box::new(|v| v["skipped_total"] = 4.into()),
            "field \"skipped_total\" = 4 exceeds \"rows_total\" = 3",
        ),
        (
            Box::new(|v| v["rows_total"] = 5.into()),
            "field \"learner\" holds 3 samples, but \"rows_total\" − \"skipped_total\" = 5 rows were learned",
        ),
        (
            Box::new(|v| v["input"]["rows"] = 9.into()),
            "field \"input.rows\" = 9 exceeds \"rows_total\" = 3",
        ),
        (
            Box::new(|v| v["input"]["fingerprint"] = "fnv1a64:xyz".into()),
            "malformed state file",
        ),
        (
            Box::new(|v| v["last_time"] = 5.0.into()),
            "field \"last_time\" does not match the time column",
        ),
    ];
    for (edit, needle) in cases {
        let m = load_edited(edit).to_string();
        assert!(m.contains(needle), "{needle}: {m}");
    }
}

#[test]
fn library_errors_name_no_flag() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("s.json");
    let e = run(&with_state(&state), "x,r\n1,0\n2,abc\n").unwrap_err();
    let m = e.to_string();
    assert!(!m.contains("--"), "{m}");
    assert!(
        matches!(&e, Error::Input { error, .. } if error.row_error),
        "{m}"
    );
    let e = run(&with_state(&state), "x,r\n5,0\n").unwrap_err();
    assert!(matches!(e, Error::OtherInput { .. }), "{e}");
    assert!(!e.to_string().contains("--"), "{e}");
}

#[test]
fn resuming_through_the_library_skips_the_learned_rows() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("s.json");
    let options = with_state(&state);
    run(&options, "x,r\n1,0\n2,1\n").unwrap();
    let v = run(&options, "x,r\n1,0\n2,1\n3,0\n").unwrap();
    assert_eq!(
        (
            v["rows_read"].as_u64(),
            v["rows_total"].as_u64(),
            v["resumed_after"].as_u64()
        ),
        (Some(1), Some(3), Some(2))
    );
    let from_start = Options {
        from_start: true,
        ..with_state(&state)
    };
    let v = run(&from_start, "x,r\n1,0\n").unwrap();
    assert_eq!(v["rows_total"], 4);
}

mod resume_law {
    use super::*;
    use proptest::prelude::*;

    /// A log of `rows` rows, some bad, with LF or CRLF endings and blank lines here and there.
    fn log_text(rows: &[(u16, u8, bool, bool)], crlf: bool, time: bool) -> String {
        let nl = if crlf { "\r\n" } else { "\n" };
        let mut s = format!("{}x,r{nl}", if time { "t," } else { "" });
        for (i, &(x, r, bad, blank)) in rows.iter().enumerate() {
            if blank {
                s.push_str(nl);
            }
            if time {
                s.push_str(&format!("{},", i as f64 * 0.5));
            }
            if bad {
                s.push_str(&format!("{x},oops{nl}"));
            } else {
                s.push_str(&format!("{x},{}{nl}", f64::from(r) / 255.0));
            }
        }
        s
    }

    fn learn_into(state: &Path, text: &str, time: bool) -> serde_json::Value {
        let options = Options {
            state: Some(state.to_path_buf()),
            skip_invalid: true,
            columns: Columns {
                time: time.then(|| "t".into()),
                ..columns()
            },
            ..Options::new(columns())
        };
        run(&options, text).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Learning the first lines of a log, then rerunning on the whole log, leaves the
        /// same state file, byte for byte, as learning the whole log in one go.
        #[test]
        fn a_prefix_then_a_rerun_equals_one_go(
            rows in prop::collection::vec((0u16..500, any::<u8>(), prop::bool::weighted(0.1), prop::bool::weighted(0.1)), 0..60),
            cut in 1usize..80,
            crlf in any::<bool>(),
            time in any::<bool>(),
        ) {
            let text = log_text(&rows, crlf, time);
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            let prefix: String = lines[..cut.min(lines.len())].concat();
            let dir = tempfile::tempdir().unwrap();
            let (one, two) = (dir.path().join("one.json"), dir.path().join("two.json"));
            learn_into(&one, &text, time);
            learn_into(&two, &prefix, time);
            let v = learn_into(&two, &text, time);
            prop_assert_eq!(v["rows_total"].as_u64(), Some(rows.len() as u64));
            prop_assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
        }
    }
}

/// Regression (cold test): a file that grew between the scale-free measuring pass and the
/// learning pass had its new rows learned with spreads measured without them. The learning
/// pass stops where the measuring one did: here the file on disk holds 3 rows when
/// measured, and the reader given to the run (as the file later) 6.
#[test]
fn scale_free_learning_stops_where_the_spreads_were_measured() {
    let dir = tempfile::tempdir().unwrap();
    let early = "x,r\n1,0\n2,1\n3,0\n";
    let later = format!("{early}300,0\n400,5\n500,0\n");
    let path = dir.path().join("log.csv");
    std::fs::write(&path, early).unwrap();
    let options = Options {
        input: Some(path.clone()),
        scale_free: Some(anticipate_stream::scales::ScaleFreeOptions {
            spec: anticipate::ScaleFree::new(),
            given: Vec::new(),
        }),
        ..Options::new(Columns {
            sensation: vec!["x".into()],
            reward: "r".into(),
            time: None,
        })
    };
    let summary = run(&options, &later).unwrap();
    assert_eq!(summary["rows_read"], 3, "{summary}");
    assert_eq!(
        summary["scales"]["columns"]["x"]["spread"], 2.0,
        "{summary}"
    );
}
