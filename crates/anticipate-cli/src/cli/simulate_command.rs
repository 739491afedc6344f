//! `anticipate simulate`: a simulator's log as CSV (time, sensations, reward, episode), and
//! beside it a JSON file with its seed, its parameters and its ground truth.

use super::*;
use anticipate_sim::{
    CartPole, CartPoleParams, Furnace, FurnaceParams, Koala, MountainCar, MountainCarParams,
    Pendulum, PendulumParams, RewardedState, Row,
};
use anticipate_stream::input::short;
use std::io::BufWriter;

/// The simulators `simulate` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SimulatorArg {
    /// Gymnasium's Pendulum-v1 under a swing-up policy: cos θ, sin θ, θ̇; reward −16…0, best
    /// upright at rest; time in seconds.
    Pendulum,
    /// Gymnasium's MountainCarContinuous-v0 under energy pumping: position, velocity;
    /// reward +100 at the goal (x ≥ 0.45); time in steps.
    MountainCar,
    /// A furnace under a random firing schedule: temperature in kelvin (300–1500); reward a
    /// bump of 0.02 at 1100 K; time in seconds.
    Furnace,
    /// Gymnasium's CartPole-v1 under a random policy: reward +1 on every step, nothing to
    /// learn; time in seconds.
    CartPole,
    /// The paper's robot, as `anticipate koala` runs it by default: distance, reward peaks
    /// of 1 at 75 and 425; the episode is the pass; time in steps.
    Koala,
}

/// `anticipate simulate`: every simulator at its default parameters.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The simulator.
    #[arg(value_enum)]
    pub simulator: SimulatorArg,
    /// Seed of the simulator's randomness (written into FILE.json).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rows to write, at least 1 (4000: the 20 passes `anticipate koala` runs).
    #[arg(long, default_value_t = 4000)]
    pub rows: u64,
    /// Write the log to FILE.csv and its seed, parameters and ground truth to FILE.json
    /// beside it (both replaced if they exist). Without it the log goes to standard output,
    /// alone.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

/// Rows beyond 2^53 would have time stamps that no longer increase by whole steps.
const MAX_ROWS: u64 = 1 << 53;

/// What FILE.json says of a simulator's log, besides what the rows held.
struct Log<const N: usize> {
    name: &'static str,
    columns: [&'static str; N],
    time_unit: &'static str,
    parameters: serde_json::Value,
    rewarded: Vec<RewardedState<N>>,
    ground_truth: String,
}

/// `anticipate simulate`: checks the flags, then writes the log.
pub(super) fn simulate(args: &SimulateArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=MAX_ROWS).contains(&args.rows),
        "invalid --rows = {}: expected a number of rows from 1 to 2^53",
        args.rows
    );
    let json = args.out.as_deref().map(sidecar).transpose()?;
    let seed = args.seed;
    match args.simulator {
        SimulatorArg::Pendulum => {
            let p = PendulumParams::default();
            let lowest = -(std::f64::consts::PI.powi(2)
                + 0.1 * p.max_speed.powi(2)
                + 0.001 * p.max_torque.powi(2));
            let truth = format!(
                "upright at rest: (cos θ, sin θ, θ̇) = (1, 0, 0), where the reward is 0, its \
                 highest ({lowest:.2} the lowest); the reward of a row is that of the state one \
                 step ({} s) before its observation, as Gymnasium's step returns them",
                p.dt
            );
            write(
                args,
                json,
                Log {
                    name: "pendulum",
                    columns: Pendulum::COLUMNS,
                    time_unit: "s",
                    parameters: serde_json::to_value(&p)?,
                    rewarded: vec![p.rewarded_state()],
                    ground_truth: truth,
                },
                Pendulum::new(p, seed).map_err(sim_error)?,
            )
        }
        SimulatorArg::MountainCar => {
            let p = MountainCarParams::default();
            let truth = format!(
                "the goal: position ≥ {} (to {}) with velocity ≥ {}; the one row of an episode \
                 that reaches it carries +{} (less {}·u²), every other row −{}·u² ≤ 0; the goal \
                 ends the episode",
                p.goal_position,
                p.position_range.1,
                p.goal_velocity,
                p.goal_reward,
                p.action_cost,
                p.action_cost
            );
            write(
                args,
                json,
                Log {
                    name: "mountain-car",
                    columns: MountainCar::COLUMNS,
                    time_unit: "steps",
                    parameters: serde_json::to_value(&p)?,
                    rewarded: vec![p.rewarded_state()],
                    ground_truth: truth,
                },
                MountainCar::new(p, seed).map_err(sim_error)?,
            )
        }
        SimulatorArg::Furnace => {
            let p = FurnaceParams::default();
            let truth = format!(
                "the target temperature, {} K, where the reward peaks at {} (a Gaussian bump of \
                 width {} K; the thermocouple reads with noise of {} K)",
                p.target, p.peak, p.width, p.sensor_noise
            );
            write(
                args,
                json,
                Log {
                    name: "furnace",
                    columns: Furnace::COLUMNS,
                    time_unit: "s",
                    parameters: serde_json::to_value(&p)?,
                    rewarded: vec![p.rewarded_state()],
                    ground_truth: truth,
                },
                Furnace::new(p, seed).map_err(sim_error)?,
            )
        }
        SimulatorArg::CartPole => {
            let p = CartPoleParams::default();
            let truth = format!(
                "none: every row's reward is {}, so no state is rewarded more than another and \
                 there is nothing to learn (the episode ends when the pole falls, which the \
                 reward does not show)",
                p.reward
            );
            write(
                args,
                json,
                Log {
                    name: "cart-pole",
                    columns: CartPole::COLUMNS,
                    time_unit: "s",
                    parameters: serde_json::to_value(&p)?,
                    rewarded: p.rewarded_state().into_iter().collect(),
                    ground_truth: truth,
                },
                CartPole::new(p, seed).map_err(sim_error)?,
            )
        }
        SimulatorArg::Koala => {
            let p = KoalaParams::default();
            let (lo, hi) = p.outer_rewards();
            let truth = format!(
                "the boxes, at distances {}, where the reward peaks at {}: desired_min should end \
                 near {lo} and desired_max near {hi} (the paper's Fig. 10); the episode is the \
                 pass across the range",
                p.boxes
                    .iter()
                    .map(|b| b.to_string())
                    .collect::<Vec<_>>()
                    .join(" and "),
                p.peak
            );
            write(
                args,
                json,
                Log {
                    name: "koala",
                    columns: ["distance"],
                    time_unit: "steps",
                    parameters: serde_json::to_value(&p)?,
                    rewarded: p.rewarded_states(),
                    ground_truth: truth,
                },
                Koala::new(p, seed).map_err(sim_error)?.map(Row::from),
            )
        }
    }
}

/// A simulator's parameters are the defaults, which are valid; an error here is a bug, said
/// as such.
fn sim_error(e: anticipate_sim::ParamError) -> anyhow::Error {
    anyhow::anyhow!("the simulator's default parameters are invalid (a bug): {e}")
}

/// FILE.json beside `--out FILE.csv`, after checking that `--out` can be written: not a
/// folder, in a folder that exists, and not itself a `.json` name (the two would collide).
fn sidecar(out: &std::path::Path) -> Result<PathBuf> {
    let shown = out.display();
    anyhow::ensure!(
        out.as_os_str() != "-",
        "invalid --out -: the log goes to standard output without --out; expected a file \
         name such as log.csv"
    );
    anyhow::ensure!(
        !out.is_dir(),
        "invalid --out {shown}: it is a folder; expected a file name such as log.csv"
    );
    let json = out.with_extension("json");
    anyhow::ensure!(
        json != out,
        "invalid --out {shown}: FILE.json is written beside the log; give the log a name \
         ending in .csv"
    );
    // Checked before the log is written, so that a failure leaves no half of the output.
    anyhow::ensure!(
        !json.is_dir(),
        "invalid --out {shown}: {} is a folder, and the log's description is written there",
        json.display()
    );
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        anyhow::ensure!(
            dir.is_dir(),
            "invalid --out {shown}: the folder {} does not exist",
            dir.display()
        );
    }
    // A 255-byte log's FILE.json is 256 bytes: refused after the log was written, before.
    for file in [out, json.as_path()] {
        anticipate_stream::outputs::check_name_length(file)
            .with_context(|| format!("invalid --out {shown}: {}", file.display()))?;
    }
    Ok(json)
}

/// What the log held, for FILE.json: the range of each column and the episodes.
struct Seen<const N: usize> {
    sensation: [(f64, f64); N],
    reward: (f64, f64),
    episodes: u64,
}

impl<const N: usize> Seen<N> {
    fn new() -> Self {
        let empty = (f64::INFINITY, f64::NEG_INFINITY);
        Seen {
            sensation: [empty; N],
            reward: empty,
            episodes: 0,
        }
    }

    fn add(&mut self, row: &Row<N>) {
        let widen = |r: &mut (f64, f64), v: f64| *r = (r.0.min(v), r.1.max(v));
        for (r, &v) in self.sensation.iter_mut().zip(&row.sensation) {
            widen(r, v);
        }
        widen(&mut self.reward, row.reward);
        self.episodes = row.episode + 1;
    }
}

/// Writes the log: CSV to `--out` (then FILE.json) or to standard output.
fn write<const N: usize>(
    args: &SimulateArgs,
    json: Option<PathBuf>,
    log: Log<N>,
    rows: impl Iterator<Item = Row<N>>,
) -> Result<()> {
    let to_file = args.out.is_some();
    // Held until the log and its description are written.
    let mut held: Vec<std::fs::File> = Vec::new();
    // The log and FILE.json are written whole under temporaries (`.<name>.partial-<pid>`,
    // beside where their links lead) and named together at the end: a run stopped or
    // refused half-way leaves the pair of before (a kill between two renames had left a
    // new log beside the old description).
    let mut staged = anticipate_stream::outputs::Staged::new();
    let partial = match &args.out {
        Some(path) => {
            let target = anticipate_stream::session::output_target(path)
                .with_context(|| format!("invalid --out {}", path.display()))?;
            // One run at a time into a log and its FILE.json: two had paired one's rows with
            // the other's description (a cold test). Both are locked: `--out b` and `--out
            // b.csv` share b.json. The locks stay, as a state's.
            let json_target = match &json {
                Some(json) => Some(
                    anticipate_stream::session::output_target(json).with_context(|| {
                        format!("invalid --out {}: {}", path.display(), json.display())
                    })?,
                ),
                None => None,
            };
            for file in std::iter::once(&target).chain(json_target.as_ref()) {
                let name = file
                    .file_name()
                    .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
                let lock = file.with_file_name(anticipate_stream::session::lock_name(&name));
                match anticipate_stream::session::try_lock_file(&lock) {
                    Ok(Some(file)) => held.push(file),
                    Ok(None) => anyhow::bail!(
                        "--out {} is in use by another run (it holds {}): two runs writing one log would mix it with the other's description; refusing",
                        path.display(),
                        lock.display()
                    ),
                    Err(e) => {
                        return Err(e).with_context(|| {
                            format!(
                                "invalid --out {}: its lock {} cannot be taken",
                                path.display(),
                                lock.display()
                            )
                        })
                    }
                }
            }
            // What runs killed before left beside FILE.json, as temporaries of the name they
            // had before its description was staged (`Staged` removes the partials of both).
            if let Some(json) = &json {
                anticipate_stream::session::remove_stale_temporaries(json);
            }
            let (_, partial, file) = staged
                .create(&target, "")
                .with_context(|| format!("invalid --out {}", path.display()))?;
            Some((partial, file))
        }
        None => None,
    };
    // Written through the descriptor its creation opened, never reopened by its name.
    let (partial, file) = partial.unzip();
    let mut out: Box<dyn Write> = match file {
        Some(file) => Box::new(BufWriter::with_capacity(1 << 16, file)),
        None => Box::new(BufWriter::with_capacity(1 << 16, std::io::stdout().lock())),
    };
    // A bar on standard error when it is a terminal that the log is not printed on.
    let shown = std::io::stderr().is_terminal() && (to_file || !std::io::stdout().is_terminal());
    let bar = if shown {
        progress(args.rows, "simulating")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let seen = write_rows(&mut out, &log, rows, args.rows, |n| bar.set_position(n));
    bar.finish_and_clear();
    let seen = seen.and_then(|seen| out.flush().map(|()| seen));
    drop(out);
    // On the disk before it has the name.
    let seen = match &partial {
        Some(partial) => seen.and_then(|seen| staged.sync(partial).map(|()| seen)),
        None => seen,
    };
    let seen = match seen {
        Ok(seen) => seen,
        // `simulate … | head`: the reader has what it wanted.
        Err(e) if !to_file && e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => {
            // The temporary goes with `staged`.
            return Err(e).with_context(|| match &args.out {
                Some(path) => format!("writing {}", path.display()),
                None => "writing the log to standard output".to_string(),
            });
        }
    };
    let (Some(csv), Some(json)) = (&args.out, json) else {
        return Ok(());
    };
    let description = describe(args, csv, &log, &seen);
    let text = serde_json::to_string_pretty(&description)? + "\n";
    staged
        .text(&json, text.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    staged
        .commit()
        .with_context(|| format!("naming {} and {}", csv.display(), json.display()))?;
    super::say!("wrote {} and {}\n", csv.display(), json.display())?;
    Ok(())
}

/// The header, then one line per row: numbers in their shortest round-trip form.
fn write_rows<const N: usize>(
    out: &mut dyn Write,
    log: &Log<N>,
    rows: impl Iterator<Item = Row<N>>,
    count: u64,
    mut progress: impl FnMut(u64),
) -> std::io::Result<Seen<N>> {
    let mut header = String::from("t");
    for c in log.columns {
        header.push(',');
        header.push_str(c);
    }
    writeln!(out, "{header},reward,episode")?;
    let mut seen = Seen::new();
    let mut line = String::new();
    for (n, row) in rows
        .take(usize::try_from(count).unwrap_or(usize::MAX))
        .enumerate()
    {
        line.clear();
        line.push_str(&short(row.t));
        for &v in &row.sensation {
            line.push(',');
            line.push_str(&short(v));
        }
        line.push(',');
        line.push_str(&short(row.reward));
        line.push(',');
        line.push_str(&row.episode.to_string());
        line.push('\n');
        out.write_all(line.as_bytes())?;
        seen.add(&row);
        if n % 4096 == 0 {
            progress(n as u64);
        }
    }
    Ok(seen)
}

/// FILE.json: what was simulated, from which seed, what the log holds, and the ground truth.
fn describe<const N: usize>(
    args: &SimulateArgs,
    csv: &std::path::Path,
    log: &Log<N>,
    seen: &Seen<N>,
) -> serde_json::Value {
    let by_column = |f: &dyn Fn(usize) -> serde_json::Value| -> serde_json::Map<_, _> {
        log.columns
            .iter()
            .enumerate()
            .map(|(i, c)| (c.to_string(), f(i)))
            .collect()
    };
    let rewarded: Vec<serde_json::Value> = log
        .rewarded
        .iter()
        .map(|r| {
            serde_json::json!({
                "sensation": by_column(&|i| serde_json::json!({"low": r.low[i], "high": r.high[i]})),
                "reward": r.reward,
            })
        })
        .collect();
    // The log's name in the folder of the JSON file beside it, quoted for a POSIX shell when
    // it holds anything but letters, digits and `._-/` (run the command from that folder).
    let name = csv
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let plain = |c: char| c.is_ascii_alphanumeric() || "._-/".contains(c);
    let file = if !name.is_empty() && name.chars().all(plain) {
        name.clone()
    } else {
        format!("'{}'", name.replace('\'', "'\\''"))
    };
    serde_json::json!({
        "simulator": log.name,
        "seed": args.seed,
        "rows": args.rows,
        // The file's name as it is (a program opens it); quoted only in `learn`, a command.
        "csv": name,
        "columns": {
            "time": "t",
            "sensation": log.columns.as_slice(),
            "reward": "reward",
            "episode": "episode",
        },
        "time_unit": log.time_unit,
        "parameters": log.parameters,
        "rewarded_states": rewarded,
        "ground_truth": log.ground_truth,
        "seen": {
            "episodes": seen.episodes,
            "sensation": by_column(&|i| serde_json::json!(seen.sensation[i])),
            "reward": seen.reward,
        },
        "learn": format!(
            "anticipate learn --input {file} --sensation {} --reward reward --time t",
            log.columns.join(",")
        ),
    })
}
