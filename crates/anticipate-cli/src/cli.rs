//! The command line: flags, their conversion to the libraries' typed options (each
//! `TryFrom`, naming the flag in its errors), and the dispatch.

use crate::terminal::{experiment_error, flag_error, progress, progress_bytes};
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
    /// The paper's robot experiment (section 3): figures 9–11, a trace and a summary;
    /// with --many, the many-rewards learner beside it (Fig. 12).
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
    /// A 2-D walk among rewards and punishments: the many-rewards learner against the
    /// paper's per-component extremes; a map, a trace and a summary.
    #[command(allow_negative_numbers = true)]
    Arena(ArenaArgs),
    /// An agent that acts on what it anticipates, against an oracle and a random policy,
    /// on the corridor or the arena (issue 12): summary.json, per-seed CSV, learning
    /// curves, a map.
    #[command(allow_negative_numbers = true)]
    Act(ActArgs),
}

/// `anticipate arena`: issue 10's layout by default (rewards at (110, 390) and (400, 120),
/// a punishment at (380, 400)).
#[derive(Debug, Args)]
pub struct ArenaArgs {
    /// Output folder (trace.csv, summary.json, map.png, map.svg).
    #[arg(long, default_value = "out/arena")]
    pub out: PathBuf,
    /// Seed of the walk and the noise (written into every output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Steps to run.
    #[arg(long, default_value_t = 20_000)]
    pub steps: usize,
    /// Rewards (height 1) at X:Y, comma-separated; with --punishments, replaces the
    /// default layout (either alone means none of the other).
    #[arg(long, value_delimiter = ',', value_name = "X:Y[,X:Y...]")]
    pub rewards: Option<Vec<String>>,
    /// Punishments (height −1) at X:Y, comma-separated; see --rewards.
    #[arg(long, value_delimiter = ',', value_name = "X:Y[,X:Y...]")]
    pub punishments: Option<Vec<String>>,
    /// Width (standard deviation, position units) of every bump.
    #[arg(long, default_value_t = 20.0)]
    pub width: f64,
    /// Standard deviation of the position sensor's noise.
    #[arg(long, default_value_t = 2.0)]
    pub sensor_noise: f64,
    /// Standard deviation of the reward noise.
    #[arg(long, default_value_t = 0.01)]
    pub reward_noise: f64,
    /// Uninformative sensations added to (x, y), each uniform over [0, 500].
    #[arg(long, default_value_t = 0)]
    pub extra_dims: usize,
    /// Capacity of the many-rewards learner: 4, 8, 16, 32 or 64.
    #[arg(long, default_value_t = 16)]
    pub capacity: usize,
    /// k of the paper's desired sensation and of the many-rewards learner.
    #[arg(long, default_value_t = 400.0)]
    pub k: f64,
    /// γ of the paper's forgetting rule (discount), in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub gamma: f64,
    /// l of the paper's maxima; the minima use −l.
    #[arg(long, default_value_t = 0.1)]
    pub l: f64,
    /// Skip the map.
    #[arg(long)]
    pub no_plots: bool,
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
    /// Height of each box, one per box, in units of --peak; negative for a punishment
    /// [default: 1 for every box].
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "H1,H2,...",
        allow_hyphen_values = true
    )]
    pub heights: Vec<f64>,
    /// Also run the many-rewards learner (Fig. 12): every reward and punishment as a
    /// sensation with its level; summary.json gains `anticipated`, the figures fig12.
    #[arg(long)]
    pub many: bool,
    /// Capacity of the many-rewards learner (with --many): 4, 8, 16, 32 or 64 [default: 16].
    #[arg(long, value_name = "N")]
    pub capacity: Option<usize>,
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
    /// The many-rewards learner, with --many; errors name the flag.
    fn many(&self) -> Result<Option<Many>> {
        if !self.many {
            anyhow::ensure!(self.capacity.is_none(), "--capacity needs --many");
            return Ok(None);
        }
        let many = Many {
            params: ManyParams::new().k(self.k),
            capacity: self.capacity.unwrap_or(16),
        };
        many.validate().map_err(experiment_error)?;
        Ok(Some(many))
    }
}

/// `X:Y` positions of `--{flag}`, each a bump of `height` and `width`.
fn bumps(flag: &str, list: &[String], height: f64, width: f64) -> Result<Vec<Bump>> {
    list.iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            let parsed = s
                .split_once(':')
                .and_then(|(x, y)| Some([x.trim().parse().ok()?, y.trim().parse().ok()?]));
            match parsed {
                Some(center) => Ok(Bump {
                    center,
                    height,
                    width,
                }),
                None => anyhow::bail!("invalid --{flag} {s:?}: expected X:Y, as in 110:390"),
            }
        })
        .collect()
}

impl TryFrom<&ArenaArgs> for arena::Experiment {
    type Error = anyhow::Error;

    fn try_from(args: &ArenaArgs) -> Result<arena::Experiment> {
        let mut sim = ArenaParams {
            sensor_noise: args.sensor_noise,
            reward_noise: args.reward_noise,
            extra_dims: args.extra_dims,
            ..ArenaParams::default()
        };
        if args.rewards.is_some() || args.punishments.is_some() {
            let none = Vec::new();
            let mut layout = bumps(
                "rewards",
                args.rewards.as_ref().unwrap_or(&none),
                1.0,
                args.width,
            )?;
            layout.extend(bumps(
                "punishments",
                args.punishments.as_ref().unwrap_or(&none),
                -1.0,
                args.width,
            )?);
            sim.bumps = layout;
        } else {
            for b in &mut sim.bumps {
                b.width = args.width;
            }
        }
        // The simulator names a bad bump `bumps`; the flags are --rewards, --punishments,
        // --width.
        if let Err(e) = sim.validate() {
            if e.name == "bumps" {
                anyhow::bail!(
                    "invalid --rewards/--punishments/--width: {}: expected {}",
                    e.value,
                    e.expected
                );
            }
            return Err(experiment_error(e.into()));
        }
        let experiment = arena::Experiment {
            sim,
            seed: args.seed,
            steps: args.steps,
            paper: params(args.k, args.l, Forgetting::Discount { gamma: args.gamma })?,
            many: Many {
                params: ManyParams::new().k(args.k),
                capacity: args.capacity,
            },
        };
        anyhow::ensure!(
            args.steps > 0,
            "invalid --steps = 0: expected at least 1 step"
        );
        experiment.many.validate().map_err(experiment_error)?;
        Ok(experiment)
    }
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
            heights: args.heights.clone(),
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
            let many = args.many()?;
            let folder = match many {
                Some(_) => Folder::prepare_many(&args.out, &experiment, !args.no_plots),
                None => Folder::prepare(&args.out, &experiment, !args.no_plots),
            }
            .map_err(experiment_error)?;
            report_files("removed, from an earlier run", &folder.removed);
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
        Command::Arena(args) => {
            let experiment = arena::Experiment::try_from(&args)?;
            let bar = progress(experiment.steps as u64, "walking");
            let outcome = experiment.run_into(&args.out, !args.no_plots, |done| {
                bar.set_position(done as u64)
            });
            bar.finish_and_clear();
            let outcome = outcome
                .map_err(experiment_error)
                .with_context(|| format!("writing into {}", args.out.display()))?;
            print!("{}", outcome.table());
            println!("wrote {}", args.out.display());
            Ok(())
        }
        Command::Act(args) => act(&args),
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

/// `anticipate act`: the corridor of `koala` or the arena of `arena`, acted in.
#[derive(Debug, Args)]
pub struct ActArgs {
    /// Output folder (summary.json, per_seed.csv, curves.csv, learning_curves.png/svg,
    /// map.png/svg for the arena).
    #[arg(long, default_value = "out/act")]
    pub out: PathBuf,
    /// Which task.
    #[arg(long, value_enum, default_value_t = TaskArg::Corridor)]
    pub task: TaskArg,
    /// Rewards that never change, or that the robot consumes and that regrow.
    #[arg(long, value_enum, default_value_t = RegimeArg::Stationary)]
    pub regime: RegimeArg,
    /// What the arena's robot senses: its position, or its distances to 3 landmarks at
    /// (0, 0), (500, 0) and (0, 500). The corridor's robot senses its position.
    #[arg(long, value_enum, default_value_t = SensorsArg::Position)]
    pub sensors: SensorsArg,
    /// Steps per run.
    #[arg(long, default_value_t = 20_000)]
    pub steps: usize,
    /// Number of seeds (each run's seed is written into the outputs).
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Window of the running mean reward, in steps.
    #[arg(long, default_value_t = 200)]
    pub window: usize,
    /// Corridor: positions of the boxes.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "75,425",
        value_name = "A,B"
    )]
    pub boxes: Vec<f64>,
    /// Corridor: height of each box; negative for a punishment [default: 1 for every box].
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "H1,H2,...",
        allow_hyphen_values = true
    )]
    pub heights: Vec<f64>,
    /// Arena: rewards as "x:y:h;..." (h defaults to 1) [default: issue 10's layout].
    #[arg(long, value_name = "X:Y:H;...")]
    pub rewards: Option<String>,
    /// Arena: punishments as "x:y:h;..." (h, its depth, defaults to 1; either sign).
    #[arg(long, value_name = "X:Y:H;...", allow_hyphen_values = true)]
    pub punishments: Option<String>,
    /// Width (standard deviation) of every bump.
    #[arg(long, default_value_t = 20.0)]
    pub width: f64,
    /// Foraging: time at a bump's centre that exhausts its resource.
    #[arg(long, default_value_t = 50.0)]
    pub drain: f64,
    /// Foraging: time an empty resource takes to regrow.
    #[arg(long, default_value_t = 500.0)]
    pub regrow: f64,
}

/// `--task`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TaskArg {
    /// The paper's robot on its line, choosing its velocity.
    Corridor,
    /// The 2-D point robot, velocity control.
    Arena,
}

/// `--regime`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum RegimeArg {
    /// Rewards never change.
    Stationary,
    /// Rewards are consumed and regrow.
    Foraging,
}

/// `--sensors`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SensorsArg {
    /// The position.
    Position,
    /// Distances to 3 landmarks.
    Landmarks,
}

/// `x:y[:h];...` as bumps of sign `sign`, width `width`.
fn act_bumps(flag: &str, list: &str, sign: f64, width: f64) -> Result<Vec<Bump>> {
    list.split(';')
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            let parts: Vec<&str> = s.split(':').map(str::trim).collect();
            let num = |i: usize| parts.get(i).and_then(|v| v.parse::<f64>().ok());
            let h = if parts.len() == 3 { num(2) } else { Some(1.0) };
            match (parts.len(), num(0), num(1), h) {
                (2 | 3, Some(x), Some(y), Some(h)) => Ok(Bump {
                    center: [x, y],
                    height: sign * h.abs(),
                    width,
                }),
                _ => {
                    anyhow::bail!("invalid --{flag} {s:?}: expected X:Y or X:Y:H, as in 110:390:1")
                }
            }
        })
        .collect()
}

impl TryFrom<&ActArgs> for anticipate_experiments::act::Options {
    type Error = anyhow::Error;

    fn try_from(args: &ActArgs) -> Result<Self> {
        use anticipate_sim::control::{Layout, Regime};
        let layout = match args.task {
            TaskArg::Corridor => {
                anyhow::ensure!(
                    matches!(args.sensors, SensorsArg::Position),
                    "--sensors landmarks is for --task arena; the corridor senses its position"
                );
                anyhow::ensure!(
                    args.rewards.is_none() && args.punishments.is_none(),
                    "--rewards and --punishments are for --task arena; the corridor takes --boxes and --heights"
                );
                let koala = KoalaParams {
                    boxes: args.boxes.clone(),
                    heights: args.heights.clone(),
                    width: args.width,
                    ..KoalaParams::default()
                };
                Layout::Corridor { koala, v_max: 2.5 }
            }
            TaskArg::Arena => {
                let mut sim = ArenaParams::default();
                if args.rewards.is_some() || args.punishments.is_some() {
                    let mut bumps = Vec::new();
                    if let Some(r) = &args.rewards {
                        bumps.extend(act_bumps("rewards", r, 1.0, args.width)?);
                    }
                    if let Some(p) = &args.punishments {
                        bumps.extend(act_bumps("punishments", p, -1.0, args.width)?);
                    }
                    sim.bumps = bumps;
                } else {
                    sim.bumps.iter_mut().for_each(|b| b.width = args.width);
                }
                if let SensorsArg::Landmarks = args.sensors {
                    sim.sensing = Layout::landmarks(sim.size);
                }
                Layout::Arena(sim)
            }
        };
        let regime = match args.regime {
            RegimeArg::Stationary => Regime::Stationary,
            RegimeArg::Foraging => Regime::Foraging {
                drain: args.drain,
                regrow: args.regrow,
            },
        };
        let options = anticipate_experiments::act::Options {
            layout,
            regime,
            steps: args.steps,
            seeds: args.seeds,
            first_seed: args.first_seed,
            window: args.window,
            agent: anticipate_agent::AgentParams::default(),
        };
        options.validate().map_err(experiment_error)?;
        Ok(options)
    }
}

fn act(args: &ActArgs) -> Result<()> {
    let options = anticipate_experiments::act::Options::try_from(args)?;
    let bar = progress(options.total(), "runs");
    let report = anticipate_experiments::act::run(&options, |done, _| bar.set_position(done));
    bar.finish_and_clear();
    let report = report.map_err(experiment_error)?;
    report
        .write(&args.out)
        .map_err(experiment_error)
        .with_context(|| format!("writing into {}", args.out.display()))?;
    print!("{}", report.table());
    println!("wrote {}", args.out.display());
    Ok(())
}
