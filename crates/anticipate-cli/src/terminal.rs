//! What the command shows on the terminal besides its results: progress bars and flag
//! errors.

use indicatif::{ProgressBar, ProgressStyle};

/// A core parameter error, phrased with the flag's name (`--k`, `--gamma`, `--l`).
pub fn flag_error(e: anticipate::Error) -> String {
    match e {
        anticipate::Error::InvalidParameter {
            name,
            value,
            expected,
        } => format!("invalid --{name} = {value}: expected {expected}"),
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
