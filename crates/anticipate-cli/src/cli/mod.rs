//! The command line: flags, their conversion to the libraries' typed options (each
//! `TryFrom`, naming the flag in its errors), and the dispatch. One module per command
//! (`koala_command`, `learn_command`, `arena_command`, `compare_command` with `study`,
//! `act_command`, `simulate_command`); this one holds the subcommands and what they share.

use crate::terminal::{
    columns_flag_error, experiment_error, flag_error, learn_error, note, progress, progress_bytes,
};
use anticipate::ManyParams;
use anticipate::{Forgetting, Params};
use anticipate_experiments::anticipated::Many;
use anticipate_experiments::koala::{Experiment, Folder};
use anticipate_experiments::{arena, compare, study};
use anticipate_sim::{ArenaParams, Bump, Heading, KoalaParams};
use anticipate_stream::input::{Columns, Format};
use anticipate_stream::session;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Writes to standard output. A reader that has gone (`anticipate koala | head`) ends
/// nothing: the files are written by then; `print!` panicked there (a cold test). Any other
/// failure to write is an error.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        match write!(std::io::stdout(), $($arg)*) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(anyhow::Error::from(e).context("writing to standard output"))
            }
            _ => Ok::<(), anyhow::Error>(()),
        }
    }};
}
pub(crate) use say;

mod act_command;
mod arena_command;
mod compare_command;
mod koala_command;
mod learn_command;
mod simulate_command;

pub use act_command::*;
pub use arena_command::*;
pub use compare_command::*;
pub use koala_command::*;
pub use learn_command::*;
pub use simulate_command::*;

/// Reward anticipation in continuous time and space, without discretization
/// (Blanchard & Cañamero).
#[derive(Debug, Parser)]
#[command(name = "anticipate", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The paper's robot experiment (section 3): figures 9–11, a trace and a summary;
    /// with --many, the many-rewards learner beside it (Fig. 12).
    // Negative values reach the checks, which name them, instead of reading as flags.
    #[command(allow_negative_numbers = true)]
    Koala(KoalaArgs),
    /// The reproduction study: the robot over many seeds, one open detail varied at a time.
    Study(StudyArgs),
    /// The guide to the parameters (docs/parameters.md): the paper's k and l against the
    /// scale-free ones on the robot, a pendulum, a mountain car and a furnace.
    Parameters(ParametersArgs),
    /// The comparison with discretized TD, Q-learning, tile coding and Doya's continuous TD.
    Compare(CompareArgs),
    /// Learn where the rewards are from a log (CSV or JSON Lines), a file or a pipe.
    #[command(allow_negative_numbers = true)]
    Learn(LearnArgs),
    /// A 2-D walk among rewards and punishments: the many-rewards learner against the
    /// paper's per-component extremes; a map, a trace and a summary.
    #[command(allow_negative_numbers = true)]
    Arena(ArenaArgs),
    /// An agent that acts on what it anticipates, against an oracle and a random policy,
    /// on the corridor or the arena (issue 12): summary.json, per-seed CSV, learning
    /// curves, a map.
    #[command(allow_negative_numbers = true)]
    Act(ActArgs),
    /// Write a simulator's log as CSV (t, sensations, reward, episode) for `learn`: the
    /// pendulum, the mountain car, a furnace, the cart-pole or the paper's robot; with --out
    /// FILE.csv, FILE.json beside it holds the seed, the parameters and the ground truth.
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
}

/// The learner's parameters from the flags, checked once; errors name the flag.
fn params(k: f64, l: f64, forgetting: Forgetting) -> Result<Params> {
    Params::new()
        .k(k)
        .l(l)
        .forgetting(forgetting)
        .validate()
        .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))
}

/// `parameters --seeds` at most: 100 000 seeds take about three hours.
const MAX_PARAMETER_SEEDS: u64 = 100_000;

/// Runs the command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Koala(args) => {
            let experiment = Experiment::try_from(&args)?;
            let _lock = out_folder(&args.out)?;
            let many = args.many()?;
            let folder = match many {
                Some(_) => Folder::prepare_many(&args.out, &experiment, !args.no_plots),
                None => Folder::prepare(&args.out, &experiment, !args.no_plots),
            }
            .map_err(experiment_error)?;
            report_files("overwriting", &folder.overwritten);
            let bar = progress(
                (experiment.steps * experiment.learners.len()) as u64,
                "learning",
            );
            let set = |done: usize| bar.set_position(done as u64);
            let outcome = match &many {
                Some(m) => experiment.run_many_into(&folder, m, set),
                None => experiment.run_into(&folder, set),
            };
            bar.finish_and_clear();
            let outcome = outcome
                .map_err(experiment_error)
                .with_context(|| format!("writing into {}", args.out.display()))?;
            report_files("removed, from an earlier run", &folder.removed);
            say!("{}", outcome.table())?;
            say!("wrote {}\n", args.out.display())?;
            Ok(())
        }
        Command::Learn(args) => learn(args),
        Command::Compare(args) => {
            let options = compare::Options::try_from(&args)?;
            let out = args.out();
            let _lock = out_folder(&out)?;
            // The figures of each task are named by the run; these four always are.
            let names = [
                "compare.csv",
                "compare.md",
                "memory-vs-dims.png",
                "memory-vs-dims.svg",
            ];
            check_outputs(&out, &names)?;
            let bar = progress(0, "runs");
            let c = compare::run(&options, |done, total| {
                bar.set_length(total);
                bar.set_position(done);
            });
            bar.finish_and_clear();
            let c = c.map_err(experiment_error)?;
            c.write(&out)
                .map_err(experiment_error)
                .with_context(|| format!("writing into --out {}", out.display()))?;
            say!("{}", c.markdown())?;
            say!("wrote {}\n", out.display())?;
            Ok(())
        }
        Command::Arena(args) => {
            let experiment = arena::Experiment::try_from(&args)?;
            let _lock = out_folder(&args.out)?;
            let bar = progress(experiment.steps as u64, "walking");
            let outcome = experiment.run_into(&args.out, !args.no_plots, |done| {
                bar.set_position(done as u64)
            });
            bar.finish_and_clear();
            let outcome = outcome
                .map_err(experiment_error)
                .with_context(|| format!("writing into {}", args.out.display()))?;
            say!("{}", outcome.table())?;
            say!("wrote {}\n", args.out.display())?;
            Ok(())
        }
        Command::Act(args) => act(&args),
        Command::Simulate(args) => simulate(&args),
        Command::Parameters(args) => {
            anyhow::ensure!(
                (1..=MAX_PARAMETER_SEEDS).contains(&args.seeds),
                "invalid --seeds = {}: expected a number of seeds from 1 to {MAX_PARAMETER_SEEDS} \
                 (each takes about 0.1 s)",
                args.seeds
            );
            let _lock = out_folder(&args.out)?;
            // The figures are named by the logs; the table always is.
            check_outputs(&args.out, &["parameters.md"])?;
            use anticipate_experiments::parameters;
            let bar = progress(parameters::runs(args.seeds), "runs");
            let table =
                parameters::run_with_progress(&args.out, args.seeds, |n| bar.set_position(n));
            bar.finish_and_clear();
            let table = table
                .map_err(experiment_error)
                .with_context(|| format!("writing into --out {}", args.out.display()))?;
            say!("{table}")?;
            say!("wrote {}\n", args.out.display())?;
            Ok(())
        }
        Command::Study(args) => {
            let options = study::Options::try_from(&args)?;
            let _lock = out_folder(&args.out)?;
            check_outputs(&args.out, &["study.csv", "study.md"])?;
            let bar = progress(options.total(), "experiments");
            let study = study::run(&options, |n| bar.set_position(n));
            bar.finish_and_clear();
            let study = study.map_err(experiment_error)?;
            study
                .write(&args.out)
                .map_err(experiment_error)
                .with_context(|| format!("writing into --out {}", args.out.display()))?;
            say!("{}", study.markdown)?;
            say!("wrote {}\n", args.out.display())?;
            Ok(())
        }
    }
}

/// `--out` must be a folder (or not exist yet): checked before any work, so that the error
/// names the flag instead of the file system's "File exists" at the end. The folder is made
/// and locked for the run (`.anticipate.lock` in it, an advisory lock that ends with the
/// process, as `learn --state`'s): a folder that cannot be written is refused before the
/// run, not after it (a cold test waited a whole run for "Permission denied"), and a second
/// run into the same folder is refused rather than mixing its files with the first's.
fn out_folder(out: &std::path::Path) -> Result<OutLock> {
    if out.exists() && !out.is_dir() {
        let what = if out.is_file() {
            "a file"
        } else {
            "not a folder (a pipe, a device or a socket)"
        };
        anyhow::bail!(
            "invalid --out {}: it is {what}; expected a folder (made if it does not exist)",
            out.display()
        );
    }
    if out.symlink_metadata().is_ok() && !out.exists() {
        // A link that leads nowhere (or round in a loop): "File exists" said nothing.
        anyhow::bail!(
            "invalid --out {}: it is a link that leads to no folder (dangling, or a loop of links)",
            out.display()
        );
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("invalid --out {}: the folder cannot be made", out.display()))?;
    let lock = out.join(".anticipate.lock");
    match anticipate_stream::session::try_lock_file(&lock) {
        Ok(Some(file)) => Ok(OutLock { _file: file }),
        Ok(None) => anyhow::bail!(
            "--out {} is in use by another run (it holds {}): two runs writing one folder would mix their files; refusing before the run",
            out.display(),
            lock.display()
        ),
        Err(e) => Err(e).with_context(|| {
            format!(
                "invalid --out {}: nothing can be written in it (its lock {})",
                out.display(),
                lock.display()
            )
        }),
    }
}

/// Refuses, before the run, outputs that could not be written in `out` (a link loop, a
/// folder under the name, a read-only target: [`anticipate_experiments::check_outputs`]),
/// which a cold test found refused only after the run.
fn check_outputs(out: &std::path::Path, names: &[&str]) -> Result<()> {
    let names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    anticipate_experiments::check_outputs(out, &names)
        .map_err(experiment_error)
        .with_context(|| format!("invalid --out {}", out.display()))
}

/// The lock of an output folder, held while a command writes into it ([`out_folder`]).
#[must_use = "the folder is locked only while this is held"]
struct OutLock {
    _file: std::fs::File,
}

/// Says on standard error which files of an earlier run in the output folder changed.
fn report_files(what: &str, paths: &[PathBuf]) {
    if let Some(dir) = paths.first().and_then(|p| p.parent()) {
        let names: Vec<String> = paths
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .collect();
        let _ = writeln!(
            std::io::stderr(),
            "{what} in {}: {}",
            dir.display(),
            names.join(", ")
        );
    }
}
