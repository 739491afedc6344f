//! What `learn` was asked to do: [`Options`], plain data (the library reads no flags).

use crate::input::{Columns, Format};
use crate::scales::ScaleFreeOptions;
use anticipate::{ManyParams, Params};
use std::path::PathBuf;

/// What `learn` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The input file; standard input if `None` or `-`.
    pub input: Option<PathBuf>,
    /// The format; if `None`, from the file name (`.csv`, `.jsonl`, …), else from the first
    /// character ([`Format::sniff_reader`]: JSON Lines if it is `{`).
    pub format: Option<Format>,
    /// The columns to read.
    pub columns: Columns,
    /// The learner's parameters.
    pub parameters: Params,
    /// Where to write the trace CSV.
    pub trace: Option<PathBuf>,
    /// Where to load and save the learner.
    pub state: Option<PathBuf>,
    /// Save every N rows as well as at the end.
    pub checkpoint_every: Option<u64>,
    /// One JSON line on standard output after each row.
    pub online: bool,
    /// Skip bad rows instead of stopping.
    pub skip_invalid: bool,
    /// Learn the input from its first row even if the state records a position in another
    /// input (or in this one): the learner goes on from the state.
    pub from_start: bool,
    /// Also learn many rewards and punishments ([`anticipate::ManyRewardsDyn`]) at this
    /// capacity, with the core's default [`ManyParams`] but the learner's k (and what
    /// `many_tuning` sets).
    pub many: Option<usize>,
    /// With `many`: its prominence and smoothing, where given.
    pub many_tuning: ManyTuning,
    /// Learn scale-free: k and l in units of the spreads of the reward and of each column
    /// ([`crate::scales`]); `parameters` then gives only the forgetting rule.
    pub scale_free: Option<ScaleFreeOptions>,
    /// The memory the forgetting rule's γ was set from (γ = e^{−1/memory}), for the summary.
    pub memory: Option<f64>,
}

/// What a run sets of the many-rewards learner's parameters (`learn --prominence`,
/// `--smoothing`); the rest are the core's defaults, k the learner's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManyTuning {
    /// [`ManyParams::prominence`], in the reward's units (also when scale-free, where the
    /// default is 0.1 of the reward's spread).
    pub prominence: Option<f64>,
    /// [`ManyParams::smoothing`]: γ_s per unit of time (a row, or a unit of the time column).
    pub smoothing: Option<f64>,
}

impl ManyTuning {
    /// The many-rewards learner's parameters for a learner of scale `k`, scale-free with
    /// the reward's spread `reward_spread` if any.
    pub(super) fn params(self, k: f64, reward_spread: Option<f64>) -> ManyParams {
        let mut p = ManyParams::new().k(k);
        if let Some(spread) = reward_spread {
            // The prominence is a reward difference (0.1 for the paper's rewards of
            // height 1): scale-free, it is in units of the reward's spread too.
            p = p.prominence(p.prominence * spread);
        }
        if let Some(prominence) = self.prominence {
            p = p.prominence(prominence);
        }
        if let Some(smoothing) = self.smoothing {
            p = p.smoothing(smoothing);
        }
        p
    }
}

impl Options {
    /// Learning `columns` from standard input with the paper's parameters (k = 400, γ = 0.9,
    /// `discount`, l = 0.1) and nothing else: no trace, no state, no online output, stop on
    /// the first bad row. The command line's defaults.
    pub fn new(columns: Columns) -> Options {
        Options {
            input: None,
            format: None,
            columns,
            parameters: Params::new(),
            trace: None,
            state: None,
            checkpoint_every: None,
            online: false,
            skip_invalid: false,
            from_start: false,
            many: None,
            many_tuning: ManyTuning::default(),
            scale_free: None,
            memory: None,
        }
    }
}
