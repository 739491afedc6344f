//! `anticipate act`: its flags, their conversion to the experiment, and the run.

use super::*;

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
    /// Window of the running mean reward, in steps. Default 200
    /// (`act::DEFAULT_WINDOW`), or the steps if fewer.
    #[arg(long)]
    pub window: Option<usize>,
    /// The agent's search in the arena: each spell of exploring begins as a spiral whose
    /// turns are this many steps of travel apart, until a wall ends it; 0 for the
    /// persistent random walk alone. Default 32 (`AgentParams::spiral`). Not on the
    /// corridor, where the agent explores by the random walk.
    #[arg(long)]
    pub spiral: Option<f64>,
    /// How far a peak of reward must stand above the background for the agent to take it
    /// for a reward, and a trough below it for a punishment, in reward units (the
    /// many-rewards learner's prominence, `ManyParams::prominence`). Default 0.1, which
    /// suits rewards of order 1: rewards of 0.1 need a smaller one.
    #[arg(long)]
    pub prominence: Option<f64>,
    /// Corridor: positions of the boxes.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "75,425",
        value_name = "S[,S...]",
        allow_hyphen_values = true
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
    /// Arena: rewards as "x:y:h;..." (h defaults to 1) [default: issue 10's layout]. Either
    /// this or --punishments replaces the whole default layout, rewards and punishments.
    #[arg(long, value_name = "X:Y:H;...", allow_hyphen_values = true)]
    pub rewards: Option<String>,
    /// Arena: punishments as "x:y:h;..." (h > 0, its depth, defaults to 1). Given
    /// alone, the arena has no reward (the default layout's are replaced too).
    #[arg(long, value_name = "X:Y:H;...", allow_hyphen_values = true)]
    pub punishments: Option<String>,
    /// Where the robot starts: "X" on the corridor (default 250), "X:Y" in the arena
    /// (default 250:250).
    #[arg(long, value_name = "X[:Y]", allow_hyphen_values = true)]
    pub start: Option<String>,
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

/// The largest |height| a bump may have: far beyond any reward scale, and small enough that
/// sums and plot ranges of many steps stay finite.
const MAX_HEIGHT: f64 = 1e9;

/// `--start`: `n` coordinates separated by ':', each within `range`.
fn start_at(value: &str, n: usize, (low, high): (f64, f64)) -> Result<Vec<f64>> {
    let quoted = anticipate_stream::input::quote;
    let at: Vec<f64> = value
        .split(':')
        .map(|v| v.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == n)
        .ok_or_else(|| {
            let form = if n == 1 { "X" } else { "X:Y" };
            anyhow::anyhow!("invalid --start {}: expected {form}", quoted(value))
        })?;
    anyhow::ensure!(
        at.iter().all(|v| (low..=high).contains(v)),
        "invalid --start {}: expected a position from {low} to {high}{}",
        quoted(value),
        if n == 1 {
            " (the corridor)"
        } else {
            " in each coordinate (the arena)"
        }
    );
    Ok(at)
}

/// `x:y[:h];...` as bumps of sign `sign`, width `width`, inside the arena [0, size]²; the
/// height h > 0 (the depth, for a punishment) defaults to 1.
fn act_bumps(flag: &str, list: &str, sign: f64, width: f64, size: f64) -> Result<Vec<Bump>> {
    let quoted = anticipate_stream::input::quote;
    let bumps = list
        .split(';')
        .map(|s| {
            let parts: Vec<&str> = s.split(':').map(str::trim).collect();
            let num = |i: usize| parts.get(i).and_then(|v| v.parse::<f64>().ok());
            let h = if parts.len() == 3 { num(2) } else { Some(1.0) };
            match (parts.len(), num(0), num(1), h) {
                (2 | 3, Some(x), Some(y), Some(h)) => {
                    anyhow::ensure!(
                        [x, y].iter().all(|v| (0.0..=size).contains(v)),
                        "invalid --{flag} {}: expected a position inside the arena, 0 to {size} each",
                        quoted(s)
                    );
                    anyhow::ensure!(
                        h > 0.0 && h <= MAX_HEIGHT,
                        "invalid --{flag} {}: expected a height H > 0 (up to {MAX_HEIGHT}){}",
                        quoted(s),
                        if sign > 0.0 { "; a punishment goes in --punishments" } else { ", the punishment's depth" }
                    );
                    Ok(Bump {
                        center: [x, y],
                        height: sign * h,
                        width,
                    })
                }
                _ if s.trim().is_empty() => anyhow::bail!(
                    "invalid --{flag} {}: an empty bump between ';'s; expected X:Y or X:Y:H, separated by ';', as in 110:390:1;400:120",
                    quoted(list)
                ),
                _ => anyhow::bail!(
                    "invalid --{flag} {}: expected X:Y or X:Y:H, separated by ';', as in 110:390:1;400:120",
                    quoted(s)
                ),
            }
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(bumps)
}

impl TryFrom<&ActArgs> for anticipate_experiments::act::Options {
    type Error = anyhow::Error;

    fn try_from(args: &ActArgs) -> Result<Self> {
        use anticipate_sim::control::{Layout, Regime};
        // Checked here, by its flag's name: the simulator would name the first bump it made.
        anyhow::ensure!(
            args.width > 0.0 && args.width.is_finite(),
            "invalid --width = {}: expected a finite width > 0",
            args.width
        );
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
                anyhow::ensure!(
                    args.spiral.is_none(),
                    "--spiral is for --task arena; on the corridor (one action component) the agent explores by a persistent random walk"
                );
                if let Some(h) = args
                    .heights
                    .iter()
                    .find(|h| h.is_nan() || h.abs() > MAX_HEIGHT)
                {
                    anyhow::bail!(
                        "invalid --heights: {} is not a height from -{MAX_HEIGHT} to {MAX_HEIGHT}",
                        anticipate_stream::input::short(*h)
                    );
                }
                let mut koala = KoalaParams {
                    boxes: args.boxes.clone(),
                    heights: args.heights.clone(),
                    width: args.width,
                    ..KoalaParams::default()
                };
                if let Some(start) = &args.start {
                    let (near, far) = koala.range;
                    koala.start = start_at(start, 1, (near, far))?[0];
                }
                Layout::Corridor { koala, v_max: 2.5 }
            }
            TaskArg::Arena => {
                anyhow::ensure!(
                    args.boxes == [75.0, 425.0] && args.heights.is_empty(),
                    "--boxes and --heights are for --task corridor; the arena takes --rewards and --punishments"
                );
                let mut sim = ArenaParams::default();
                if args.rewards.is_some() || args.punishments.is_some() {
                    let mut bumps = Vec::new();
                    if let Some(r) = &args.rewards {
                        bumps.extend(act_bumps("rewards", r, 1.0, args.width, sim.size)?);
                    }
                    if let Some(p) = &args.punishments {
                        bumps.extend(act_bumps("punishments", p, -1.0, args.width, sim.size)?);
                    }
                    super::arena_command::one_bump_per_place(&bumps)?;
                    sim.bumps = bumps;
                } else {
                    sim.bumps.iter_mut().for_each(|b| b.width = args.width);
                }
                if let SensorsArg::Landmarks = args.sensors {
                    sim.sensing = Layout::landmarks(sim.size);
                }
                if let Some(start) = &args.start {
                    let at = start_at(start, 2, (0.0, sim.size))?;
                    sim.start = [at[0], at[1]];
                }
                Layout::Arena(sim)
            }
        };
        anyhow::ensure!(
            args.first_seed
                .checked_add(args.seeds.saturating_sub(1))
                .is_some(),
            "invalid --first-seed = {}: its last seed ({} more) would pass 2^64 − 1",
            args.first_seed,
            args.seeds.saturating_sub(1)
        );
        // A run keeps its rewards and curves: bounded so that memory is.
        const MAX_STEPS: usize = 100_000_000;
        anyhow::ensure!(
            args.steps <= MAX_STEPS,
            "invalid --steps = {}: expected at most {MAX_STEPS}",
            args.steps
        );
        if matches!(args.regime, RegimeArg::Stationary) {
            anyhow::ensure!(
                args.drain == 50.0 && args.regrow == 500.0,
                "--drain and --regrow are for --regime foraging"
            );
        }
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
            // A short run measures over all its steps rather than fail on a window the user
            // never typed (`--steps 8`, a cold test).
            window: args
                .window
                .unwrap_or(anticipate_experiments::act::DEFAULT_WINDOW.min(args.steps)),
            agent: {
                let mut agent = anticipate_agent::AgentParams::default();
                if let Some(spiral) = args.spiral {
                    agent = agent.spiral(spiral);
                }
                if let Some(prominence) = args.prominence {
                    agent.many = agent.many.prominence(prominence);
                }
                agent
            },
        };
        options.validate().map_err(experiment_error)?;
        Ok(options)
    }
}

pub(super) fn act(args: &ActArgs) -> Result<()> {
    let options = anticipate_experiments::act::Options::try_from(args)?;
    let _lock = out_folder(&args.out)?;
    anticipate_experiments::check_outputs(&args.out, &options.output_names())
        .map_err(experiment_error)
        .with_context(|| format!("invalid --out {}", args.out.display()))?;
    // The prominence is in reward units (a cold test: rewards of 0.1 were found and never
    // collected, 0.0011 a step against the oracle's 0.1; rewards of 10^8 earned 0.36 of the
    // oracle's, 1.00 with --prominence 1e7).
    let prominence = options.agent.many.prominence;
    let short = anticipate_stream::input::short;
    // Punishments too: one shallower than the prominence is never anticipated, and nothing
    // keeps the agent out of it (`--heights=-1,-1 --prominence 1`: −0.23 a step).
    if let Some(deepest) = options
        .deepest_punishment()
        .filter(|&d| d < 2.0 * prominence)
    {
        let _ = writeln!(
            std::io::stderr(),
            "warning: the deepest punishment, {}, is less deep than twice the agent's prominence, {}: it may never stand out as a punishment; give a smaller --prominence (such as {}, a tenth of it)",
            short(-deepest),
            short(prominence),
            short(deepest / 10.0)
        );
    }
    if let Some(best) = options.best_height() {
        let why = if best < 2.0 * prominence {
            Some("less than twice the agent's prominence: it may never stand out as a reward; give a smaller --prominence")
        } else if best > 1e5 * prominence {
            Some("more than 10^5 times the agent's prominence: the agent may take small swings of reward for rewards; give a larger --prominence")
        } else {
            None
        };
        if let Some(why) = why {
            let _ = writeln!(
                std::io::stderr(),
                "warning: the highest reward, {}, is {why} (such as {}, a tenth of it; the prominence is {})",
                short(best),
                short(best / 10.0),
                short(prominence)
            );
        }
    }
    let bar = progress(options.total(), "runs");
    let report = anticipate_experiments::act::run(&options, |done, _| bar.set_position(done));
    bar.finish_and_clear();
    let report = report.map_err(experiment_error)?;
    report
        .write(&args.out)
        .map_err(experiment_error)
        .with_context(|| format!("writing into {}", args.out.display()))?;
    super::say!("{}", report.table())?;
    super::say!("wrote {}\n", args.out.display())?;
    Ok(())
}
