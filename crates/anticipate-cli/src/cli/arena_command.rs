//! `anticipate arena`: its flags and their conversion to the experiment.

use super::*;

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
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "X:Y[,X:Y...]",
        allow_hyphen_values = true
    )]
    pub rewards: Option<Vec<String>>,
    /// Punishments (height −1) at X:Y, comma-separated; see --rewards.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "X:Y[,X:Y...]",
        allow_hyphen_values = true
    )]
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

/// `X:Y` positions of `--{flag}`, each a bump of `height` and `width`.
/// The bumps of `--rewards` or `--punishments` (`X:Y,...`), each inside the arena
/// [0, size]²; errors name the flag and the entry.
fn bumps(flag: &str, list: &[String], height: f64, width: f64, size: f64) -> Result<Vec<Bump>> {
    list.iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            let parsed = s
                .split_once(':')
                .and_then(|(x, y)| Some([x.trim().parse().ok()?, y.trim().parse().ok()?]));
            match parsed {
                Some(center) if center.iter().all(|v: &f64| (0.0..=size).contains(v)) => {
                    Ok(Bump {
                        center,
                        height,
                        width,
                    })
                }
                Some(_) => anyhow::bail!(
                    "invalid --{flag} {}: expected a position X:Y inside the arena, 0 to {size} each",
                    anticipate_stream::input::quote(s)
                ),
                None if s.contains(';') => anyhow::bail!(
                    "invalid --{flag} {}: expected X:Y, as in 110:390; here places are separated by commas (110:390,400:120), where `act --rewards` takes X:Y:H;X:Y:H",
                    anticipate_stream::input::quote(s)
                ),
                None => anyhow::bail!(
                    "invalid --{flag} {}: expected X:Y, as in 110:390",
                    anticipate_stream::input::quote(s)
                ),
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
                sim.size,
            )?;
            layout.extend(bumps(
                "punishments",
                args.punishments.as_ref().unwrap_or(&none),
                -1.0,
                args.width,
                sim.size,
            )?);
            anyhow::ensure!(
                !layout.is_empty(),
                "invalid --rewards/--punishments: no bump given (X:Y,... for either)"
            );
            one_bump_per_place(&layout)?;
            sim.bumps = layout;
        } else {
            for b in &mut sim.bumps {
                b.width = args.width;
            }
        }
        // Positions were checked with their flags: a bad bump left is a bad --width.
        if let Err(e) = sim.validate() {
            if e.name == "bumps" {
                anyhow::bail!(
                    "invalid --width = {}: expected a finite number > 0",
                    args.width
                );
            }
            return Err(experiment_error(e.into()));
        }
        // The many-rewards learner's checks first: its k must be finite, where the paper's
        // learner takes +∞ (else k = 0 read "(+∞ allowed)", and k = ∞ was then refused).
        let many = Many {
            params: ManyParams::new().k(args.k),
            capacity: args.capacity,
        };
        many.validate().map_err(experiment_error)?;
        let experiment = arena::Experiment {
            sim,
            seed: args.seed,
            steps: args.steps,
            paper: params(args.k, args.l, Forgetting::Discount { gamma: args.gamma })?,
            many,
        };
        anyhow::ensure!(
            args.steps > 0,
            "invalid --steps = 0: expected at least 1 step"
        );
        // Each step is a row of the trace: 2^64 − 1 had been taken, and run without end
        // (a cold test). As `act --steps`.
        const MAX_STEPS: usize = 100_000_000;
        anyhow::ensure!(
            args.steps <= MAX_STEPS,
            "invalid --steps = {}: expected at most {MAX_STEPS} (each step is a row of the trace)",
            args.steps
        );
        // Each extra sensation is a column of the trace and a component of both learners:
        // a cold test's 1 000 000 wrote 1.9 GB in 100 steps.
        anyhow::ensure!(
            args.extra_dims <= MAX_EXTRA_DIMS,
            "invalid --extra-dims = {}: expected at most {MAX_EXTRA_DIMS} (each is a column of the trace and a component of both learners)",
            args.extra_dims
        );
        Ok(experiment)
    }
}

/// The most uninformative sensations `--extra-dims` adds.
const MAX_EXTRA_DIMS: usize = 1000;

/// Two bumps at one place are one of twice the height (or none), which the read-out would
/// count as two found (a cold test); the error names the flags they came from.
pub(super) fn one_bump_per_place(layout: &[Bump]) -> anyhow::Result<()> {
    for (i, b) in layout.iter().enumerate() {
        if let Some(other) = layout[..i].iter().find(|o| o.center == b.center) {
            let flag = |h: f64| if h > 0.0 { "rewards" } else { "punishments" };
            anyhow::bail!(
                "invalid --{}: {}:{} is also given in --{}; expected one bump per place",
                flag(b.height),
                b.center[0],
                b.center[1],
                flag(other.height)
            );
        }
    }
    Ok(())
}
