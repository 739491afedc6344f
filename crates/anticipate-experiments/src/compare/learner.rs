//! The learners under comparison behind one interface: built from a [`Setting`], fed
//! transitions, sized, and read out.

use super::readout::{grid, map_along, peaks, table_peaks};
use super::{Setting, DOYA_MAX_BASES, MAX_ENTRIES};
use crate::error::Result;
use anticipate_baselines::{
    DoyaParams, DoyaTd, Error as BaselineError, Grid, LinearTd, QLearning, TabularTd, TileCoder,
};

/// A learner under comparison.
pub(crate) enum Learner {
    Ours(Box<anticipate::Anticipator<f64, Vec<f64>>>),
    Td(Grid, TabularTd),
    Q(Grid, QLearning),
    Tiles(LinearTd),
    Doya(DoyaTd),
}

/// A setting that cannot run: the entries it would need.
#[derive(Clone, Debug)]
pub struct TooBig {
    /// Why it is not run, with the cap it exceeds.
    pub why: String,
    /// Entries (cells, weights, bases) it would need.
    pub entries: f64,
    /// Bytes that would take.
    pub bytes: f64,
}

/// Builds a learner, or says why it is too big to run; the error is an invalid
/// [`Setting::Anticipate`]. `shift` ∈ [0, 1) moves the origin of its representation
/// (grid, tilings, centres) by that fraction of its spacing: a discretization is chosen
/// without knowing where the rewards are, so no setting may profit from one that happens
/// to sit on them.
pub(crate) fn build(
    setting: &Setting,
    dims: usize,
    range: (f64, f64),
    shift: f64,
) -> Result<Result<Learner, TooBig>> {
    let window = |spacing: f64| {
        (
            vec![range.0 - shift * spacing; dims],
            vec![range.1 - shift * spacing; dims],
        )
    };
    let span = range.1 - range.0;
    let too_big = |per_dim: usize, per_entry: f64, why: String| {
        let entries = (per_dim as f64).powi(dims as i32);
        TooBig {
            why,
            entries,
            bytes: entries * per_entry,
        }
    };
    let memory_cap = || format!("memory: over the cap of {MAX_ENTRIES} entries");
    Ok(Ok(match *setting {
        Setting::Anticipate(p) => Learner::Ours(Box::new(p.build(vec![0.0; dims])?)),
        Setting::TdReward { bins, alpha } | Setting::TdValue { bins, alpha } => {
            let (lo, hi) = window(span / bins as f64);
            let grid = match Grid::new(lo, hi, bins) {
                Ok(g) if g.cells() <= MAX_ENTRIES => g,
                Ok(_) | Err(BaselineError::TooLarge { .. }) => {
                    return Ok(Err(too_big(bins, 8.0, memory_cap())))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            let gamma = if matches!(setting, Setting::TdReward { .. }) {
                0.0
            } else {
                0.9
            };
            let td = TabularTd::new(grid.cells(), alpha, gamma).expect("valid settings");
            Learner::Td(grid, td)
        }
        Setting::QLearning { bins, alpha } => {
            let (lo, hi) = window(span / bins as f64);
            // Two actions: two entries a cell.
            let grid = match Grid::new(lo, hi, bins) {
                Ok(g) if g.cells() <= MAX_ENTRIES / 2 => g,
                Ok(_) | Err(BaselineError::TooLarge { .. }) => {
                    return Ok(Err(too_big(bins, 16.0, memory_cap())))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            let q = QLearning::new(grid.cells(), 2, alpha, 0.9).expect("valid settings");
            Learner::Q(grid, q)
        }
        Setting::Tiles { tilings, tiles } => {
            let (lo, hi) = window(span / tiles as f64);
            // Hashed into at most MAX_ENTRIES weights, as tiles3 does: it always runs.
            let coder =
                TileCoder::new(lo, hi, tilings, tiles, MAX_ENTRIES).expect("valid settings");
            Learner::Tiles(LinearTd::new(coder, 0.1, 0.0).expect("valid settings"))
        }
        Setting::Doya { centers, tau } => {
            let (lo, hi) = window(span / (centers - 1) as f64);
            let p = DoyaParams {
                centers,
                width: 1.0,
                tau,
                kappa: 1.0,
                eta: 0.1,
            };
            // Its cost per update grows like M^D too; capped lower than the tables.
            let net = match DoyaTd::new(lo, hi, p, DOYA_MAX_BASES) {
                Ok(net) => net,
                Err(BaselineError::TooLarge { .. }) => {
                    return Ok(Err(too_big(
                        centers,
                        24.0,
                        format!("compute: over the cap of {DOYA_MAX_BASES} bases"),
                    )))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            Learner::Doya(net)
        }
    }))
}

impl Learner {
    /// Learns from one transition: sensation `x`, action, reward `r`, next sensation.
    pub(crate) fn transition(&mut self, x: &[f64], action: usize, r: f64, next: &[f64]) {
        match self {
            Learner::Ours(a) => a.update(x, r).expect("finite samples"),
            Learner::Td(g, td) => td.update(g.index(x), r, Some(g.index(next))),
            Learner::Q(g, q) => q.update(g.index(x), action, r, Some(g.index(next))),
            Learner::Tiles(td) => td.update(x, r, None),
            Learner::Doya(net) => net.update(next, r, 1.0),
        }
    }

    /// Bytes of learned state.
    pub(crate) fn bytes(&self) -> usize {
        match self {
            // Six means, each a struct plus its Vecs: 2 of D (the two means) + 12 of D (leads,
            // masses and values of the four extremes).
            Learner::Ours(a) => std::mem::size_of_val(a.as_ref()) + 14 * a.dim() * 8,
            Learner::Td(_, td) => td.bytes(),
            Learner::Q(_, q) => q.bytes(),
            Learner::Tiles(td) => td.bytes(),
            Learner::Doya(net) => net.bytes(),
        }
    }

    /// Where this learner anticipates rewards along dimension 0: ours by its desired
    /// extremes, the others by the peaks of their maps.
    pub(crate) fn readout(&self, probes: &[Vec<f64>], range: (f64, f64)) -> Vec<f64> {
        let xs = grid(range);
        match self {
            Learner::Ours(a) => vec![a.desired_min()[0], a.desired_max()[0]],
            Learner::Td(g, td) => table_peaks(g, td.values()),
            Learner::Q(g, q) => {
                let v: Vec<f64> = (0..g.cells()).map(|s| q.value(s)).collect();
                table_peaks(g, &v)
            }
            Learner::Tiles(td) => peaks(&xs, &map_along(&xs, probes, &|x| td.value(x))),
            Learner::Doya(net) => peaks(&xs, &map_along(&xs, probes, &|x| net.value(x))),
        }
    }
}
