//! `anticipate koala`: its flags and their conversion to the experiment.

use super::*;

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
        value_name = "S[,S...]",
        allow_hyphen_values = true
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
    #[arg(long, default_value_t = 0.9, conflicts_with = "memory")]
    pub gamma: f64,
    /// The memory instead of γ, in steps: γ = e^(−1/N) (γ = 0.9 is N = 9.49); with
    /// --forgetting discount (under power γ is an exponent, not a memory).
    #[arg(long, value_name = "N")]
    pub memory: Option<f64>,
    /// l of the maxima; the minima use −l.
    #[arg(long, default_value_t = 0.1)]
    pub l: f64,
    /// Scale-free parameters: k = K_RANGE / (range of the reward: the bumps' heights,
    /// punishments included) and l = L_RANGE / (the sensor's range, --range). At the
    /// defaults they are the paper's k = 400 and l = 0.1. See docs/parameters.md.
    #[arg(long, conflicts_with_all = ["k", "l"])]
    pub scale_free: bool,
    /// k·(range of the reward), with --scale-free [default: 400].
    #[arg(long, value_name = "K_RANGE", requires = "scale_free")]
    pub k_range: Option<f64>,
    /// l·(range of the sensor), with --scale-free [default: 50].
    #[arg(long, value_name = "L_RANGE", requires = "scale_free")]
    pub l_range: Option<f64>,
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
    pub(super) fn many(&self) -> Result<Option<Many>> {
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

impl TryFrom<&KoalaArgs> for Experiment {
    type Error = anyhow::Error;

    fn try_from(args: &KoalaArgs) -> Result<Experiment> {
        anyhow::ensure!(
            args.range.len() == 2,
            "invalid --range {}: expected two numbers NEAR,FAR",
            args.range
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(",")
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
        let gamma = match args.memory {
            None => args.gamma,
            Some(_) if args.forgetting != Which::Discount => anyhow::bail!(
                "--memory sets the discount rule's γ; under power γ is the exponent of the learning rate, not a memory: give --forgetting discount, or --gamma"
            ),
            Some(n) => match Forgetting::discount_time_constant(n) {
                Ok(f) if f.gamma() > 0.0 => f.gamma(),
                _ => anyhow::bail!(
                    "invalid --memory = {}: expected a number of steps > 0 and long enough that γ = e^(−1/N) > 0 (N ≥ 0.0014)",
                    anticipate_stream::input::short(n)
                ),
            },
        };
        let (k, l) = if args.scale_free {
            let mut spec = anticipate::ScaleFree::new();
            if let Some(k) = args.k_range {
                spec = spec.k_range(k);
            }
            if let Some(l) = args.l_range {
                spec = spec.l_range(l);
            }
            // The reward's spread as learn measures it, max − median: the bumps are sparse, so
            // the median is 0; median − min when there is no reward, only punishments.
            let heights = (0..sim.boxes.len()).map(|i| sim.height(i));
            let (lo, hi) = heights.fold((0.0f64, 0.0f64), |(lo, hi), h| (lo.min(h), hi.max(h)));
            let spread = if hi > 0.0 { hi } else { -lo };
            anyhow::ensure!(
                spread > 0.0,
                "--scale-free needs a reward that varies: every bump's height (--peak × --heights) is 0"
            );
            let sensor = (sim.range.1 - sim.range.0).abs();
            let p = spec
                .params(spread, sensor)
                .map_err(|e| anyhow::anyhow!("{}", flag_error(e)))?;
            (p.k, p.l)
        } else {
            (args.k, args.l)
        };
        let rules = match args.forgetting {
            Which::Power => vec![Forgetting::Power { gamma }],
            Which::Discount => vec![Forgetting::Discount { gamma }],
            Which::Both => vec![Forgetting::Power { gamma }, Forgetting::Discount { gamma }],
        };
        let learners = rules
            .into_iter()
            .map(|rule| params(k, l, rule))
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
