//! `anticipate learn`: its flags, their conversion to the session's options, and the run.

use super::*;

/// `anticipate learn`: the paper's whole system (desired and avoided sensations, their
/// extremes) over the chosen columns. Defaults are the paper's k, γ, l and the `discount` rule.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Input file; standard input if absent or `-`.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Input format; default: from the file name (.jsonl, .ndjson and .json are JSON
    /// Lines, .csv is CSV), else from the first line (JSON Lines if it starts with `{`).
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
    /// k of the desired sensation; the avoided one uses −k. Any number, `inf` or `-inf`
    /// is read as a value (and checked).
    #[arg(long, default_value_t = 400.0, allow_hyphen_values = true)]
    pub k: f64,
    /// γ of the forgetting rule, in (0, 1].
    #[arg(long, default_value_t = 0.9, allow_hyphen_values = true)]
    pub gamma: f64,
    /// Forgetting rule.
    #[arg(long, value_enum, default_value_t = RuleArg::Discount)]
    pub forgetting: RuleArg,
    /// l of the maxima; the minima use −l.
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    pub l: f64,
    /// Write a CSV trace: one row per input row, the learned sensations after it. A resumed
    /// run appends to the trace its state was writing.
    #[arg(long, value_name = "PATH")]
    pub trace: Option<PathBuf>,
    /// Load the learner from PATH if it exists and go on after the rows of the input it has
    /// learned; save it there at the end (atomically).
    #[arg(long, value_name = "PATH")]
    pub state: Option<PathBuf>,
    /// Also save the state every N rows (with --state).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub checkpoint_every: Option<u64>,
    /// Learn the input from its first row, on top of the state, even if the state was
    /// learning another input (or this one): for the next log of the same robot.
    #[arg(long)]
    pub from_start: bool,
    /// Also learn many rewards and punishments, each a sensation with its reward level: the
    /// summary gains `anticipated` (`rewards` highest first, `punishments` lowest first),
    /// the trace a column `anticipated` (how many there are).
    #[arg(long)]
    pub many: bool,
    /// Capacity of the many-rewards learner (with --many): 4, 8, 16, 32 or 64 [default: 16].
    #[arg(long, value_name = "N")]
    pub capacity: Option<usize>,
    /// After each row, print the learned sensations as one JSON line, flushed at once; the
    /// summary is then one last line `{"summary": {...}}`.
    #[arg(long)]
    pub online: bool,
    /// Skip bad rows (the first few reported on standard error, all counted) instead of
    /// stopping.
    #[arg(long)]
    pub skip_invalid: bool,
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

impl TryFrom<LearnArgs> for session::Options {
    type Error = anyhow::Error;

    fn try_from(args: LearnArgs) -> Result<session::Options> {
        // Names are trimmed as header names are: `--sensation "x, y"` is x and y.
        let trim = |s: String| s.trim().to_string();
        let columns = Columns {
            sensation: args.sensation.into_iter().map(trim).collect(),
            reward: trim(args.reward),
            time: args.time.map(trim),
        };
        columns
            .check()
            .map_err(|e| anyhow::anyhow!("{}", columns_flag_error(&e, &columns)))?;
        if args.checkpoint_every == Some(0) {
            anyhow::bail!("invalid --checkpoint-every = 0: expected a number of rows ≥ 1");
        }
        if args.checkpoint_every.is_some() && args.state.is_none() {
            anyhow::bail!("--checkpoint-every needs --state PATH");
        }
        if args.from_start && args.state.is_none() {
            anyhow::bail!("--from-start needs --state PATH (without a state, every run starts at the first row)");
        }
        if args.capacity.is_some() && !args.many {
            anyhow::bail!("--capacity needs --many");
        }
        let many = args.many.then(|| args.capacity.unwrap_or(16));
        if let Some(c) = many {
            anyhow::ensure!(
                anticipate::ManyRewardsDyn::<f64, Vec<f64>>::CAPACITIES.contains(&c),
                "invalid --capacity = {c}: expected 4, 8, 16, 32 or 64"
            );
        }
        Ok(session::Options {
            input: args.input,
            format: args.format.map(Format::from),
            columns,
            parameters: params(args.k, args.l, args.forgetting.with_gamma(args.gamma))?,
            trace: args.trace,
            state: args.state,
            checkpoint_every: args.checkpoint_every,
            online: args.online,
            skip_invalid: args.skip_invalid,
            from_start: args.from_start,
            many,
        })
    }
}

/// `anticipate learn`: the session, its notes on standard error, and the summary.
pub(super) fn learn(args: LearnArgs) -> Result<()> {
    let options = session::Options::try_from(args)?;
    let fail = |e: session::Error| anyhow::anyhow!("{}", learn_error(&e, &options));
    let session::Opened { name, reader, len } = session::open_input(&options).map_err(fail)?;
    let from_stdin = options.input.as_ref().is_none_or(|p| p.as_os_str() == "-");
    if from_stdin && std::io::stdin().is_terminal() {
        note(
            "reading rows from standard input (a terminal): type or paste them, a header line first; end with Ctrl-D",
        );
    }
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
    let summary = summary.map_err(fail)?;
    let count = |key: &str| summary[key].as_u64().unwrap_or(0);
    if count("rows_skipped") > 0 {
        let n = count("rows_skipped");
        note(&format!(
            "skipped {n} bad {} of {} read",
            if n == 1 { "row" } else { "rows" },
            count("rows_read")
        ));
    }
    if count("rows_read") == 0 {
        let before = count("resumed_after");
        let what = if before > 0 {
            format!("no rows after the {before} already learned")
        } else {
            "no data rows".to_string()
        };
        let learned = if summary["learned"]["desired"].is_null() {
            "nothing is learned: the learned sensations are null"
        } else {
            "the learned sensations are those of the state"
        };
        note(&format!("{name}: {what}; {learned}"));
    }
    let text = if options.online {
        serde_json::to_string(&serde_json::json!({ "summary": summary }))?
    } else {
        serde_json::to_string_pretty(&summary)?
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")
        .and_then(|()| out.flush())
        .context("writing the summary to standard output")?;
    Ok(())
}
