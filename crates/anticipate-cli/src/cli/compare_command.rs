//! `anticipate compare` and `anticipate study`: their flags and options.

use super::*;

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
    /// Samples per run on the corridors (100 to 1000000); the arena's runs take 5 times more.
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

impl CompareArgs {
    /// The output folder: a quick run does not overwrite the full one's.
    pub(super) fn out(&self) -> PathBuf {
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

/// `anticipate parameters`: the measurements and figures of docs/parameters.md.
#[derive(Debug, Args)]
pub struct ParametersArgs {
    /// Output folder (parameters.md, trace-*.png/svg, choice-*.png/svg).
    #[arg(long, default_value = "out/parameters")]
    pub out: PathBuf,
    /// Seeds 1..=N of every simulator, N from 1 to 100 000 (written into parameters.md).
    #[arg(long, default_value_t = 5)]
    pub seeds: u64,
}
