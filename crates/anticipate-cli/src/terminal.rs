//! What the command shows on the terminal besides its results: progress bars, and errors
//! phrased with the flags that caused them or fix them (the libraries name no flag).

use anticipate_stream::error::{Error, Role, StateProblem};
use anticipate_stream::input::{short, Columns, ColumnsError};
use anticipate_stream::session::Options;
use indicatif::{ProgressBar, ProgressStyle};

/// A core parameter error, phrased with the flag's name (`--k`, `--gamma`, `--l`).
pub fn flag_error(e: anticipate::Error) -> String {
    match e {
        anticipate::Error::InvalidParameter {
            name,
            value,
            expected,
        } => format!(
            "invalid --{} = {}: expected {expected}",
            name.replace('_', "-"),
            short(value)
        ),
        other => other.to_string(),
    }
}

/// An experiment's error, its parameter named by the flag that sets it (`--max-dims` for
/// `max_dims`: the libraries' parameter names are the flags' with `_` for `-`).
pub fn experiment_error(e: anticipate_experiments::Error) -> anyhow::Error {
    use anticipate_experiments::Error;
    let flag = |name: &str| name.replace('_', "-");
    anyhow::anyhow!(
        "{}",
        match e {
            Error::InvalidOption {
                name,
                value,
                expected,
            } => format!("invalid --{} = {value}: expected {expected}", flag(name)),
            Error::Simulator(e) => {
                format!(
                    "invalid --{} = {}: expected {}",
                    flag(e.name),
                    e.value,
                    e.expected
                )
            }
            Error::Learner(e) => flag_error(e),
            other => other.to_string(),
        }
    )
}

/// A column error of `learn`, phrased with the flag that names the column.
pub fn columns_flag_error(e: &ColumnsError, columns: &Columns) -> String {
    use anticipate_stream::input::quote;
    if let ColumnsError::Both { name, other } = e {
        // Two flags name the column: either may be the one to change.
        return format!(
            "invalid --sensation {} with --{other} {}: {e}",
            quote(&columns.sensation.join(",")),
            quote(name)
        );
    }
    let flag = match e {
        ColumnsError::EmptyName { role: "reward" } => "--reward",
        ColumnsError::EmptyName { role: "time" } | ColumnsError::RewardIsTime { .. } => "--time",
        _ => "--sensation",
    };
    let value = match flag {
        "--reward" => columns.reward.clone(),
        "--time" => columns.time.clone().unwrap_or_default(),
        _ => columns.sensation.join(","),
    };
    format!("invalid {flag} {}: {e}", quote(&value))
}

/// A session error of `learn`, with the flags that bear on it.
pub fn learn_error(e: &Error, options: &Options) -> String {
    let mut m = learn_error_alone(e, options);
    if let Error::Input { saved, .. } | Error::Output { saved, .. } = e {
        if let anticipate_stream::session::Saved::Saved {
            from_start: true, ..
        } = **saved
        {
            m.push_str(
                "\n(rerun without --from-start: with it, the rows saved would be learned again)",
            );
        }
    }
    m
}

/// [`learn_error`] but for what a failed `--from-start` run must not repeat.
fn learn_error_alone(e: &Error, options: &Options) -> String {
    use anticipate_stream::scales::SpreadError;
    let flag = |role: Role| match role {
        Role::Input => "--input",
        Role::Trace => "--trace",
        Role::State => "--state",
    };
    match e {
        Error::Columns(c) => columns_flag_error(c, &options.columns),
        Error::Parameter(p) => flag_error(*p),
        Error::CheckpointEveryZero => {
            "invalid --checkpoint-every = 0: expected a number of rows ≥ 1".into()
        }
        Error::SameFile { second, .. } => format!("invalid {}: {e}", flag(*second)),
        Error::NoFolder { role, .. } => format!("invalid {}: {e}", flag(*role)),
        Error::OtherInput { .. } => format!(
            "{e}\n(--from-start learns it from its first row on top of the state; another --state PATH starts afresh)"
        ),
        Error::OtherTrace { .. } => format!("{e}\n(give another --trace PATH)"),
        Error::State {
            problem: StateProblem::Parameters | StateProblem::Columns,
            ..
        } => format!("{e}\n(give the flags it was saved with, or another --state PATH)"),
        Error::Spreads(SpreadError::Stdin(missing) | SpreadError::NoRows(missing)) => format!(
            "{e}\n(give them with --scale, e.g. --scale {})",
            missing
                .iter()
                .map(|n| format!("{n}=RANGE"))
                .collect::<Vec<_>>()
                .join(",")
        ),
        Error::Spreads(
            SpreadError::UnknownName(_) | SpreadError::Twice(_) | SpreadError::Bad(..),
        ) => format!("invalid --scale: {e}"),
        Error::Spreads(SpreadError::Overflow(name)) => {
            format!("{e}\n(give --scale {name}=SPREAD)")
        }
        Error::Input { error, .. } => {
            let mut m = e.to_string();
            if error.message.contains("looks like JSON") {
                m.push_str("\n(--format jsonl reads JSON Lines)");
            }
            if !error.row_error {
                m.push_str("\n(the input cannot be read on; --skip-invalid skips only bad rows)");
            } else if !options.skip_invalid && !error.message.contains("left unread") {
                m.push_str("\n(--skip-invalid skips such rows)");
            }
            m
        }
        other => other.to_string(),
    }
}

/// A line on standard error; lost if standard error cannot be written (never a panic).
pub fn note(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// A progress bar of `len` steps on standard error, drawn only when it is a terminal.
pub fn progress(len: u64, what: &str) -> ProgressBar {
    styled(len, what, "{msg} [{bar:40}] {pos}/{len} ({eta})")
}

/// A progress bar of `len` bytes read.
pub fn progress_bytes(len: u64, what: &str) -> ProgressBar {
    styled(len, what, "{msg} [{bar:40}] {bytes}/{total_bytes} ({eta})")
}

fn styled(len: u64, what: &str, template: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}
