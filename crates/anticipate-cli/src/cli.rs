//! Command-line arguments and their dispatch.

use crate::koala::{Experiment, Rule};
use anticipate_sim::{Heading, KoalaParams};
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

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
    /// The paper's robot experiment (section 3): figures 9–11, a trace and a summary.
    // Negative values reach the checks, which name them, instead of reading as flags.
    #[command(allow_negative_numbers = true)]
    Koala(KoalaArgs),
    /// The reproduction study: the robot over many seeds, one open detail varied at a time.
    Study(StudyArgs),
    /// The comparison with discretized TD, Q-learning, tile coding and Doya's continuous TD.
    Compare(CompareArgs),
    /// Learn where the rewards are from a log (CSV or JSON Lines), a file or a pipe.
    #[command(allow_negative_numbers = true)]
    Learn(LearnArgs),
}

/// `anticipate learn`: the paper's whole system (desired and avoided sensations, their
/// extremes) over the chosen columns. Defaults are the paper's k, γ, l and the `discount` rule.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Input file; standard input if absent or `-`.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Input format; default: from the file name (.jsonl, .ndjson → jsonl), else csv.
    #[arg(long, value_enum)]
    pub format: Option<crate::input::Format>,
    /// Sensation column(s), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        value_name = "NAME[,NAME...]"
    )]
    pub sensation: Vec<String>,
    /// Reward column.
    #[arg(long, value_name = "NAME")]
    pub reward: String,
    /// Time-stamp column: each row then lasts the time since the previous one.
    #[arg(long, value_name = "NAME")]
    pub time: Option<String>,
    /// k of the desired sensation; the avoided one uses −k.
    #[arg(long, default_value_t = 400.0)]
    pub k: f64,
    /// γ of the forgetting rule, in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub gamma: f64,
    /// Forgetting rule.
    #[arg(long, value_enum, default_value_t = Rule::Discount)]
    pub forgetting: Rule,
    /// l of the maxima; the minima use −l.
    #[arg(long, default_value_t = 0.1)]
    pub l: f64,
    /// Write a CSV trace: one row per input row, the learned sensations after it.
    #[arg(long, value_name = "PATH")]
    pub trace: Option<PathBuf>,
    /// Load the learner from PATH if it exists; save it there at the end (atomically).
    #[arg(long, value_name = "PATH")]
    pub state: Option<PathBuf>,
    /// Also save the state every N rows (with --state).
    #[arg(long, value_name = "N")]
    pub checkpoint_every: Option<u64>,
    /// After each row, print the learned sensations as one JSON line, flushed at once.
    #[arg(long)]
    pub online: bool,
    /// Skip bad rows (reported on standard error) instead of stopping.
    #[arg(long)]
    pub skip_invalid: bool,
}

/// `anticipate compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Output folder (compare.csv, compare.md, figures).
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Seeds 1..=N for every task and setting.
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Samples per run.
    #[arg(long, default_value_t = 4000)]
    pub budget: usize,
    /// Largest sensation dimension (robot + D−1 noise dimensions).
    #[arg(long, default_value_t = 6)]
    pub max_dims: usize,
    /// One setting per method: a fast smoke run.
    #[arg(long)]
    pub quick: bool,
}

/// `anticipate study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Output folder (study.csv, study.md).
    #[arg(long, default_value = "out/study")]
    pub out: PathBuf,
    /// Seeds 1..=N for every condition.
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Passes per run.
    #[arg(long, default_value_t = 20)]
    pub sweeps: usize,
}

/// Both rules, or one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// Eq. (6) as printed.
    Power,
    /// The leaky normaliser.
    Discount,
    /// Both, on the same samples.
    Both,
}

/// The heading at the start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum HeadingArg {
    /// Towards the landmark (S decreases).
    Forwards,
    /// Away from it (S increases).
    Backwards,
}

/// `anticipate koala`: the defaults are the paper's parameters.
#[derive(Debug, Args)]
pub struct KoalaArgs {
    /// Output folder.
    #[arg(long, default_value = "out/koala")]
    pub out: PathBuf,
    /// Box positions, in S units (Fig. 9: 75 and 425).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "75,425",
        value_name = "A,B"
    )]
    pub boxes: Vec<f64>,
    /// Steps to run (overrides --sweeps).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Passes from one end of the range to the other.
    #[arg(long, default_value_t = 20)]
    pub sweeps: usize,
    /// Seed of the robot's noise (written into every output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// k of the desired sensation; the avoided one uses −k.
    #[arg(long, default_value_t = 400.0)]
    pub k: f64,
    /// γ of the forgetting rule, in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub gamma: f64,
    /// l of the maxima; the minima use −l.
    #[arg(long, default_value_t = 0.1)]
    pub l: f64,
    /// Forgetting rule(s) to run.
    #[arg(long, value_enum, default_value_t = Which::Both)]
    pub forgetting: Which,
    /// Standard deviation of the reward noise.
    #[arg(long, default_value_t = 0.01)]
    pub reward_noise: f64,
    /// Standard deviation of the distance sensor's noise.
    #[arg(long, default_value_t = 2.0)]
    pub sensor_noise: f64,
    /// Peak reward at a box.
    #[arg(long, default_value_t = 1.0)]
    pub peak: f64,
    /// Width (standard deviation, S units) of a box's reward bump.
    #[arg(long, default_value_t = 20.0)]
    pub width: f64,
    /// Reward added behind the outer boxes.
    #[arg(long, default_value_t = 0.0)]
    pub behind: f64,
    /// Steps for one pass across the range.
    #[arg(long, default_value_t = 200)]
    pub steps_per_sweep: usize,
    /// Sweep range of the true distance.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,500",
        value_name = "NEAR,FAR",
        allow_hyphen_values = true
    )]
    pub range: Vec<f64>,
    /// Start position.
    #[arg(long, default_value_t = 250.0)]
    pub start: f64,
    /// Heading at the start.
    #[arg(long, value_enum, default_value_t = HeadingArg::Forwards)]
    pub heading: HeadingArg,
    /// Skip the figures (faster, for scripted studies).
    #[arg(long)]
    pub no_plots: bool,
}

impl KoalaArgs {
    /// The experiment these arguments describe; errors name the flag and its value.
    pub fn experiment(&self) -> Result<Experiment> {
        anyhow::ensure!(
            self.range.len() == 2,
            "invalid --range {:?}: expected two numbers NEAR,FAR",
            self.range
        );
        anyhow::ensure!(
            !self.boxes.is_empty(),
            "invalid --boxes: expected at least one position"
        );
        let sim = KoalaParams {
            boxes: self.boxes.clone(),
            heights: Vec::new(),
            peak: self.peak,
            width: self.width,
            behind: self.behind,
            range: (self.range[0], self.range[1]),
            steps_per_sweep: self.steps_per_sweep,
            start: self.start,
            heading: match self.heading {
                HeadingArg::Forwards => Heading::Forwards,
                HeadingArg::Backwards => Heading::Backwards,
            },
            sensor_noise: self.sensor_noise,
            reward_noise: self.reward_noise,
        };
        // The simulator's parameter names are the flags' names with '-' for '_'.
        sim.validate().map_err(|e| {
            anyhow::anyhow!(
                "invalid --{} = {}: expected {}",
                e.name.replace('_', "-"),
                e.value,
                e.expected
            )
        })?;
        let rules = match self.forgetting {
            Which::Power => vec![Rule::Power],
            Which::Discount => vec![Rule::Discount],
            Which::Both => vec![Rule::Power, Rule::Discount],
        };
        for rule in &rules {
            anticipate::Params::new()
                .k(self.k)
                .l(self.l)
                .forgetting(rule.forgetting(self.gamma))
                .build::<f64, _>([0.0])
                .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))?;
        }
        let steps = self
            .steps
            .unwrap_or(self.sweeps.saturating_mul(self.steps_per_sweep));
        anyhow::ensure!(
            steps > 0,
            "invalid --steps/--sweeps: the run would have 0 steps"
        );
        Ok(Experiment {
            sim,
            seed: self.seed,
            steps,
            k: self.k,
            gamma: self.gamma,
            l: self.l,
            rules,
        })
    }
}

/// A core parameter error, phrased with the flag's name.
pub(crate) fn flag_error(e: anticipate::Error) -> String {
    match e {
        anticipate::Error::InvalidParameter {
            name,
            value,
            expected,
        } => format!("invalid --{name} = {value}: expected {expected}"),
        other => other.to_string(),
    }
}

/// A progress bar on standard error, drawn only when it is a terminal.
pub fn progress(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Runs the command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Koala(args) => {
            let experiment = args.experiment()?;
            let bar = progress(
                (experiment.steps * experiment.rules.len()) as u64,
                "learning",
            );
            let outcome = experiment.run(|done| bar.set_position(done as u64))?;
            bar.finish_and_clear();
            outcome
                .write(&args.out, !args.no_plots)
                .with_context(|| format!("writing into {}", args.out.display()))?;
            print!("{}", outcome.table());
            println!("wrote {}", args.out.display());
            Ok(())
        }
        Command::Learn(args) => {
            let options = crate::learn::Options {
                input: args.input,
                format: args.format,
                columns: crate::input::Columns {
                    sensation: args.sensation,
                    reward: args.reward,
                    time: args.time,
                },
                parameters: crate::learn::Parameters {
                    k: args.k,
                    gamma: args.gamma,
                    forgetting: args.forgetting,
                    l: args.l,
                },
                trace: args.trace,
                state: args.state,
                checkpoint_every: args.checkpoint_every,
                online: args.online,
                skip_invalid: args.skip_invalid,
            };
            if options.checkpoint_every.is_some() && options.state.is_none() {
                anyhow::bail!("--checkpoint-every needs --state PATH");
            }
            let summary = crate::learn::run(&options, Box::new(std::io::stdout()))?;
            let text = if options.online {
                serde_json::to_string(&summary)?
            } else {
                serde_json::to_string_pretty(&summary)?
            };
            println!("{text}");
            Ok(())
        }
        Command::Compare(args) => {
            anyhow::ensure!(args.seeds > 0, "invalid --seeds = 0: expected at least 1");
            anyhow::ensure!(
                args.budget >= crate::compare::EVERY,
                "invalid --budget = {}: expected at least {}",
                args.budget,
                crate::compare::EVERY
            );
            anyhow::ensure!(
                (1..=8).contains(&args.max_dims),
                "invalid --max-dims = {}: expected 1 to 8",
                args.max_dims
            );
            let bar = progress(0, "runs");
            let c = crate::compare::run(
                args.seeds,
                args.budget,
                args.max_dims,
                args.quick,
                |done, total| {
                    bar.set_length(total);
                    bar.set_position(done);
                },
            )?;
            bar.finish_and_clear();
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("creating {}", args.out.display()))?;
            std::fs::write(args.out.join("compare.csv"), c.csv()).context("writing compare.csv")?;
            let md = c.markdown();
            std::fs::write(args.out.join("compare.md"), &md).context("writing compare.md")?;
            for (stem, chart) in crate::compare::charts(&c) {
                chart.save(&args.out, &stem)?;
            }
            print!("{md}");
            println!("wrote {}", args.out.display());
            Ok(())
        }
        Command::Study(args) => {
            anyhow::ensure!(args.seeds > 0, "invalid --seeds = 0: expected at least 1");
            anyhow::ensure!(
                args.sweeps > 1,
                "invalid --sweeps = {}: expected at least 2 passes",
                args.sweeps
            );
            let bar = progress(crate::study::total(args.seeds), "experiments");
            let table =
                crate::study::run(args.seeds, args.sweeps, &args.out, |n| bar.set_position(n))?;
            bar.finish_and_clear();
            print!("{table}");
            println!("wrote {}", args.out.display());
            Ok(())
        }
    }
}
