//! No input makes `learn` panic: arbitrary bytes give a summary or an error.

use anticipate_stream::input::{Columns, Format};
use anticipate_stream::scales::ScaleFreeOptions;
use anticipate_stream::session::{run_on, Options};
use proptest::prelude::*;

fn options(format: Format, time: bool, skip_invalid: bool, free: Option<[f64; 3]>) -> Options {
    let columns = Columns {
        sensation: vec!["x".into(), "y".into()],
        reward: "r".into(),
        time: time.then(|| "t".into()),
    };
    // Scale-free with every range given (a reader cannot be measured), however extreme.
    let scale_free = free.map(|[x, y, r]| ScaleFreeOptions {
        spec: anticipate::ScaleFree::new(),
        given: vec![("x".into(), x), ("y".into(), y), ("r".into(), r)],
    });
    Options {
        format: Some(format),
        online: true,
        skip_invalid,
        many: free.map(|_| 4),
        scale_free,
        ..Options::new(columns)
    }
}

fn check(
    bytes: Vec<u8>,
    format: Format,
    time: bool,
    skip: bool,
    free: Option<[f64; 3]>,
) -> Result<(), TestCaseError> {
    let result = std::panic::catch_unwind(|| {
        run_on(
            &options(format, time, skip, free),
            "fuzz",
            Box::new(std::io::Cursor::new(bytes)),
            Box::new(std::io::sink()),
        )
    });
    prop_assert!(result.is_ok(), "panicked");
    match result {
        Ok(Ok(summary)) => {
            // A summary's learned values are finite numbers, or null when no row was learned.
            let learned = summary["rows_read"].as_u64() != summary["rows_skipped"].as_u64();
            for what in anticipate::OUTPUTS {
                if !learned {
                    prop_assert!(summary["learned"][what].is_null(), "{what}: {summary}");
                    continue;
                }
                for c in ["x", "y"] {
                    let v = &summary["learned"][what][c];
                    prop_assert!(v.as_f64().is_some_and(f64::is_finite), "{what}.{c} = {v}");
                }
            }
        }
        Ok(Err(e)) => {
            // Library messages name no flag, and show no Rust debug formatting.
            let m = e.to_string();
            for flag in [
                "--skip",
                "--format",
                "--state",
                "--trace",
                "--from",
                "--sensation",
                "--time",
            ] {
                prop_assert!(!m.contains(flag), "{m}");
            }
            prop_assert!(!m.contains("Some(") && !m.contains(" { "), "{m}");
        }
        Err(_) => {}
    }
    Ok(())
}

/// Text that looks like a log: header words, numbers, separators, bad tokens.
fn loglike() -> impl Strategy<Value = Vec<u8>> {
    let token = prop_oneof![
        Just("x".to_string()),
        Just("y".to_string()),
        Just("r".to_string()),
        Just("t".to_string()),
        Just(",".to_string()),
        Just("\n".to_string()),
        Just("\"".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just(":".to_string()),
        Just("\"x\"".to_string()),
        Just("\"r\"".to_string()),
        Just("1e308".to_string()),
        (-1e6..1e6f64).prop_map(|v| v.to_string()),
        (0u32..1000).prop_map(|v| v.to_string()),
    ];
    prop::collection::vec(token, 0..120).prop_map(|t| {
        let mut s = String::from("x,y,r,t\n");
        s.push_str(&t.concat());
        s.into_bytes()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400), jsonl in any::<bool>(), time in any::<bool>(), skip in any::<bool>()) {
        check(bytes, if jsonl { Format::Jsonl } else { Format::Csv }, time, skip, None)?;
    }

    #[test]
    fn loglike_text_never_panics(bytes in loglike(), time in any::<bool>(), skip in any::<bool>()) {
        check(bytes, Format::Csv, time, skip, None)?;
    }

    /// Scale-free, with many rewards, spreads from 1e-300 to 1e300 (issue 11).
    #[test]
    fn loglike_text_never_panics_scale_free(
        bytes in loglike(),
        time in any::<bool>(),
        skip in any::<bool>(),
        spreads in prop::array::uniform3(-300.0f64..300.0),
    ) {
        check(bytes, Format::Csv, time, skip, Some(spreads.map(|e| 10f64.powf(e))))?;
    }
}
