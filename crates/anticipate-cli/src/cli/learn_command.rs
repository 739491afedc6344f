//! `anticipate learn`: its flags, their conversion to the session's options, and the run.

use super::*;
use anticipate_stream::input::{quote, short};
use anticipate_stream::scales::ScaleFreeOptions;

/// `anticipate learn`: the paper's whole system (desired and avoided sensations, their
/// extremes) over the chosen columns. Defaults are the paper's k, γ, l and the `discount` rule.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Input file; standard input if absent or `-`. A line longer than 1 MiB is a bad row.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Input format; default: from the file name (.jsonl, .ndjson and .json are JSON
    /// Lines, .csv is CSV), else from the first character after a byte order mark and white
    /// space (JSON Lines if it is `{`; CSV if none comes in the first 64 KiB).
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
    /// is read as a value (and checked) [default: 400].
    #[arg(long, allow_hyphen_values = true)]
    pub k: Option<f64>,
    /// γ of the forgetting rule, in (0, 1], per row or per unit of --time [default: 0.9].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "memory")]
    pub gamma: Option<f64>,
    /// The discount rule's memory instead of γ: N rows, or N units of --time. A row's weight
    /// falls by e after N of them: γ = e^(−1/N) (γ = 0.9 is N = 9.49).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub memory: Option<f64>,
    /// Forgetting rule.
    #[arg(long, value_enum, default_value_t = RuleArg::Discount)]
    pub forgetting: RuleArg,
    /// l of the maxima; the minima use −l [default: 0.1].
    #[arg(long, allow_hyphen_values = true)]
    pub l: Option<f64>,
    /// Scale-free parameters: k = K_RANGE / (spread of the reward: max − median), and each
    /// column's l = L_RANGE / (range of that column), so that one command means the same on
    /// data of any units. Spreads not given by --scale are measured over the whole input
    /// first (a file; standard input needs --scale for every column and the reward).
    /// See docs/parameters.md.
    #[arg(long, conflicts_with_all = ["k", "l"])]
    pub scale_free: bool,
    /// k·(range of the reward), with --scale-free [default: 400, the paper's k on its
    /// rewards of height 1].
    #[arg(long, value_name = "K_RANGE", allow_hyphen_values = true)]
    pub k_range: Option<f64>,
    /// l·(range of each column), with --scale-free [default: 50, the paper's l = 0.1 on its
    /// sensor of 0–500].
    #[arg(long, value_name = "L_RANGE", allow_hyphen_values = true)]
    pub l_range: Option<f64>,
    /// The spreads of columns (their range) or of the reward column (how far its best rows
    /// stand above the median), with --scale-free, instead of measuring them:
    /// NAME=SPREAD, comma-separated, e.g. `--scale x=500,v=2,reward=1`.
    #[arg(long, value_delimiter = ',', value_name = "NAME=SPREAD")]
    pub scale: Vec<String>,
    /// Write a CSV trace: one row per input row, the learned sensations after it. A resumed
    /// run appends to the trace its state was writing.
    #[arg(long, value_name = "PATH")]
    pub trace: Option<PathBuf>,
    /// Load the learner from PATH if it exists and go on after the rows of the input it has
    /// learned; save it there at the end (atomically).
    #[arg(long, value_name = "PATH")]
    pub state: Option<PathBuf>,
    /// Also save the state every N rows (with --state). Each save is a synced write of a
    /// temporary file renamed over the state (milliseconds on a disk): N of thousands keeps
    /// the cost small.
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
    /// The many-rewards learner's prominence (with --many): how far, in the reward's units,
    /// the reward must fall from a peak (rise from a trough) for it to count, and stand out
    /// from the typical reward to be kept [default: 0.1; with --scale-free, 0.1 × the
    /// reward's spread].
    #[arg(long, value_name = "P")]
    pub prominence: Option<f64>,
    /// The many-rewards learner's smoothing of the sensation and the reward (with --many):
    /// γ_s in (0, 1) per row, or per unit of --time: with a time column in seconds and rows
    /// 10 ms apart, the default smooths over seconds; set it so that a reward bump spans
    /// several smoothing times [default: 0.7].
    #[arg(long, value_name = "GAMMA")]
    pub smoothing: Option<f64>,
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
        let scale_free = scale_free_options(&args)?;
        let forgetting = forgetting(&args)?;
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
        // `-` is standard input to --input; as a state it made a file named `-` (a cold test).
        for (flag, path) in [("--state", &args.state), ("--trace", &args.trace)] {
            if path.as_ref().is_some_and(|p| p.as_os_str() == "-") {
                anyhow::bail!(
                    "invalid {flag} -: it names a file, and `-` is no file's name here (write ./- for a file of that name)"
                );
            }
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
        for (flag, given) in [
            ("--prominence", args.prominence.is_some()),
            ("--smoothing", args.smoothing.is_some()),
        ] {
            if given && !args.many {
                anyhow::bail!("{flag} needs --many");
            }
        }
        if let Some(p) = args.prominence {
            anyhow::ensure!(
                p > 0.0 && p.is_finite(),
                "invalid --prominence = {p:?}: expected a finite reward difference > 0"
            );
        }
        if let Some(g) = args.smoothing {
            anyhow::ensure!(
                g > 0.0 && g < 1.0,
                "invalid --smoothing = {g:?}: expected γ_s in (0, 1), per row or per unit of --time"
            );
        }
        let many = args.many.then(|| args.capacity.unwrap_or(16));
        if let Some(c) = many {
            anyhow::ensure!(
                anticipate::ManyRewardsDyn::<f64, Vec<f64>>::CAPACITIES.contains(&c),
                "invalid --capacity = {c}: expected 4, 8, 16, 32 or 64"
            );
            // The many-rewards learner's k must be finite, where the paper's learner takes
            // +∞: checked first, so that k = 0 is not refused as "(+∞ allowed)".
            if let (Some(k), None) = (args.k, &scale_free) {
                anticipate::ManyParams::new()
                    .k(k)
                    .validate()
                    .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))?;
            }
        }
        Ok(session::Options {
            input: args.input,
            format: args.format.map(Format::from),
            columns,
            parameters: match scale_free {
                Some(_) => params(400.0, 0.1, forgetting)?,
                None => params(args.k.unwrap_or(400.0), args.l.unwrap_or(0.1), forgetting)?,
            },
            trace: args.trace,
            state: args.state,
            checkpoint_every: args.checkpoint_every,
            online: args.online,
            skip_invalid: args.skip_invalid,
            from_start: args.from_start,
            many,
            many_tuning: session::ManyTuning {
                prominence: args.prominence,
                smoothing: args.smoothing,
            },
            scale_free,
            memory: args.memory,
        })
    }
}

/// The forgetting rule of `--forgetting` with `--gamma`, or with the γ of `--memory`.
fn forgetting(args: &LearnArgs) -> Result<Forgetting> {
    match args.memory {
        None => Ok(args.forgetting.with_gamma(args.gamma.unwrap_or(0.9))),
        Some(_) if args.forgetting == RuleArg::Power => anyhow::bail!(
            "--memory sets the discount rule's γ; under --forgetting power γ is the exponent of the learning rate, not a memory: give --gamma"
        ),
        Some(n) => match Forgetting::discount_time_constant(n) {
            Ok(f) if f.gamma() > 0.0 => Ok(f),
            _ => anyhow::bail!(
                "invalid --memory = {}: expected a number of rows (or units of --time) > 0 and long enough that γ = e^(−1/N) > 0 (N ≥ 0.0014)",
                short(n)
            ),
        },
    }
}

/// `--scale-free` and the flags that go with it, checked.
fn scale_free_options(args: &LearnArgs) -> Result<Option<ScaleFreeOptions>> {
    let wanted = args.scale_free
        || args.k_range.is_some()
        || args.l_range.is_some()
        || !args.scale.is_empty();
    if !wanted {
        return Ok(None);
    }
    if !args.scale_free {
        let flag = if args.k_range.is_some() {
            "--k-range"
        } else if args.l_range.is_some() {
            "--l-range"
        } else {
            "--scale"
        };
        anyhow::bail!("{flag} needs --scale-free (it gives k or l in units of the data's ranges)");
    }
    let mut spec = anticipate::ScaleFree::new();
    if let Some(k) = args.k_range {
        spec = spec.k_range(k);
    }
    if let Some(l) = args.l_range {
        spec = spec.l_range(l);
    }
    // Checked here so that a bad one is named by its flag before anything is read.
    spec.k(1.0)
        .and_then(|_| spec.l(1.0))
        .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))?;
    let mut given = Vec::new();
    for entry in &args.scale {
        // At the last `=`: a column's name may hold one, a number never does.
        let Some((name, value)) = entry.rsplit_once('=') else {
            anyhow::bail!(
                "invalid --scale entry {}: expected NAME=RANGE, e.g. x=500",
                quote(entry)
            );
        };
        let value: f64 = value.trim().parse().map_err(|_| {
            anyhow::anyhow!(
                "invalid --scale entry {}: {} is not a number",
                quote(entry),
                quote(value.trim())
            )
        })?;
        given.push((name.trim().to_string(), value));
    }
    Ok(Some(ScaleFreeOptions { spec, given }))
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
    if let Some(warnings) = summary["warnings"].as_array() {
        for w in warnings {
            if let Some(m) = w["message"].as_str() {
                note(&format!("warning: {m}"));
            }
        }
    }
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
