//! The command line: flags, their conversion to the libraries' typed options (each
//! `TryFrom`, naming the flag in its errors), and the dispatch.

use crate::terminal::{experiment_error, flag_error, progress, progress_bytes};
use anticipate::{Forgetting, Params};
use anticipate_experiments::koala::{Experiment, Folder};
use anticipate_experiments::{compare, study};
use anticipate_sim::{Heading, KoalaParams};
use anticipate_stream::input::{Columns, Format};
use anticipate_stream::session;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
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
    /// Input format; default: from the file name (.jsonl, .ndjson and .json are JSON
    /// Lines), else csv.
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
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
    #[arg(long, value_enum, default_value_t = RuleArg::Discount)]
    pub forgetting: RuleArg,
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
    /// Output folder (compare.csv, compare.md, figures) [default: out/compare, or
    /// out/compare-quick with --quick].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seeds 1..=N for every task and setting.
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Samples per run on the corridors; the arena's runs take 5 times more.
    #[arg(long, default_value_t = 4000)]
    pub budget: usize,
    /// Largest sensation dimension (robot + D−1 noise dimensions, arena + D−2).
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

/// `--format`: the names of [`Format`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Comma-separated values with a header row.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Csv => Format::Csv,
            FormatArg::Jsonl => Format::Jsonl,
        }
    }
}

/// `--forgetting` of `learn`: a rule's name; γ comes from `--gamma`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RuleArg {
    /// Eq. (6) as printed.
    Power,
    /// The leaky normaliser.
    Discount,
}

impl RuleArg {
    fn with_gamma(self, gamma: f64) -> Forgetting {
        match self {
            RuleArg::Power => Forgetting::Power { gamma },
            RuleArg::Discount => Forgetting::Discount { gamma },
        }
    }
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

/// The learner's parameters from the flags, checked once; errors name the flag.
fn params(k: f64, l: f64, forgetting: Forgetting) -> Result<Params> {
    Params::new()
        .k(k)
        .l(l)
        .forgetting(forgetting)
        .validate()
        .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))
}

impl TryFrom<&KoalaArgs> for Experiment {
    type Error = anyhow::Error;

    fn try_from(args: &KoalaArgs) -> Result<Experiment> {
        anyhow::ensure!(
            args.range.len() == 2,
            "invalid --range {:?}: expected two numbers NEAR,FAR",
            args.range
        );
        anyhow::ensure!(
            !args.boxes.is_empty(),
            "invalid --boxes: expected at least one position"
        );
        let sim = KoalaParams {
            boxes: args.boxes.clone(),
            heights: Vec::new(),
            peak: args.peak,
            width: args.width,
            behind: args.behind,
            range: (args.range[0], args.range[1]),
            steps_per_sweep: args.steps_per_sweep,
            start: args.start,
            heading: match args.heading {
                HeadingArg::Forwards => Heading::Forwards,
                HeadingArg::Backwards => Heading::Backwards,
            },
            sensor_noise: args.sensor_noise,
            reward_noise: args.reward_noise,
        };
        sim.validate().map_err(|e| experiment_error(e.into()))?;
        let gamma = args.gamma;
        let rules = match args.forgetting {
            Which::Power => vec![Forgetting::Power { gamma }],
            Which::Discount => vec![Forgetting::Discount { gamma }],
            Which::Both => vec![Forgetting::Power { gamma }, Forgetting::Discount { gamma }],
        };
        let learners = rules
            .into_iter()
            .map(|rule| params(args.k, args.l, rule))
            .collect::<Result<Vec<_>>>()?;
        let steps = args
            .steps
            .unwrap_or(args.sweeps.saturating_mul(args.steps_per_sweep));
        anyhow::ensure!(
            steps > 0,
            "invalid --steps/--sweeps: the run would have 0 steps"
        );
        Ok(Experiment {
            sim,
            seed: args.seed,
            steps,
            learners,
        })
    }
}

impl CompareArgs {
    /// The output folder: a quick run does not overwrite the full one's.
    fn out(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            PathBuf::from(if self.quick {
                "out/compare-quick"
            } else {
                "out/compare"
            })
        })
    }
}

impl TryFrom<&CompareArgs> for compare::Options {
    type Error = anyhow::Error;

    fn try_from(args: &CompareArgs) -> Result<compare::Options> {
        compare::Options::new(args.seeds, args.budget, args.max_dims, args.quick)
            .map_err(experiment_error)
    }
}

impl TryFrom<&StudyArgs> for study::Options {
    type Error = anyhow::Error;

    fn try_from(args: &StudyArgs) -> Result<study::Options> {
        study::Options::new(args.seeds, args.sweeps).map_err(experiment_error)
    }
}

impl TryFrom<LearnArgs> for session::Options {
    type Error = anyhow::Error;

    fn try_from(args: LearnArgs) -> Result<session::Options> {
        anyhow::ensure!(
            !args.sensation.is_empty(),
            "invalid --sensation: name at least one column"
        );
        if args.checkpoint_every == Some(0) {
            anyhow::bail!("invalid --checkpoint-every = 0: expected a number of rows ≥ 1");
        }
        if args.checkpoint_every.is_some() && args.state.is_none() {
            anyhow::bail!("--checkpoint-every needs --state PATH");
        }
        Ok(session::Options {
            input: args.input,
            format: args.format.map(Format::from),
            columns: Columns {
                sensation: args.sensation,
                reward: args.reward,
                time: args.time,
            },
            parameters: params(args.k, args.l, args.forgetting.with_gamma(args.gamma))?,
            trace: args.trace,
            state: args.state,
            checkpoint_every: args.checkpoint_every,
            online: args.online,
            skip_invalid: args.skip_invalid,
        })
    }
}

/// Runs the command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Koala(args) => {
            let experiment = Experiment::try_from(&args)?;
            let folder = Folder::prepare(&args.out, &experiment, !args.no_plots)
                .map_err(experiment_error)?;
            report_files("removed, from an earlier run", &folder.removed);
            report_files("overwriting", &folder.overwritten);
            let bar = progress(
                (experiment.steps * experiment.learners.len()) as u64,
                "learning",
            );
            let outcome = experiment.run_into(&folder, |done| bar.set_position(done as u64));
            bar.finish_and_clear();
            let outcome = outcome
                .map_err(experiment_error)
                .with_context(|| format!("writing into {}", args.out.display()))?;
            print!("{}", outcome.table());
            println!("wrote {}", args.out.display());
            Ok(())
        }
        Command::Learn(args) => {
            let options = session::Options::try_from(args)?;
            let (name, reader, len) = session::open_input(&options)?;
            // Progress by bytes read, on a file; drawn only when standard error is a terminal.
            let bar = len.map(|len| progress_bytes(len, "learning"));
            let reader = match &bar {
                Some(b) => Box::new(b.wrap_read(reader)),
                None => reader,
            };
            let summary = session::run_on(&options, &name, reader, Box::new(std::io::stdout()));
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            let summary = summary?;
            let text = if options.online {
                serde_json::to_string(&summary)?
            } else {
                serde_json::to_string_pretty(&summary)?
            };
            println!("{text}");
            Ok(())
        }
        Command::Compare(args) => {
            let options = compare::Options::try_from(&args)?;
            let out = args.out();
            let bar = progress(0, "runs");
            let c = compare::run(&options, |done, total| {
                bar.set_length(total);
                bar.set_position(done);
            });
            bar.finish_and_clear();
            let c = c.map_err(experiment_error)?;
            c.write(&out).map_err(experiment_error)?;
            print!("{}", c.markdown());
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Study(args) => {
            let options = study::Options::try_from(&args)?;
            let bar = progress(options.total(), "experiments");
            let study = study::run(&options, |n| bar.set_position(n));
            bar.finish_and_clear();
            let study = study.map_err(experiment_error)?;
            study.write(&args.out).map_err(experiment_error)?;
            print!("{}", study.markdown);
            println!("wrote {}", args.out.display());
            Ok(())
        }
    }
}

/// Says on standard error which files of an earlier run in the output folder changed.
fn report_files(what: &str, paths: &[PathBuf]) {
    if let Some(dir) = paths.first().and_then(|p| p.parent()) {
        let names: Vec<String> = paths
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .collect();
        eprintln!("{what} in {}: {}", dir.display(), names.join(", "));
    }
}
