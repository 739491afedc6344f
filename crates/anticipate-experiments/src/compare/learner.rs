//! The learners under comparison behind one interface: built from a [`Setting`], fed
//! transitions, sized, and read out.

use super::readout::{
    grid, map_along, map_plane, peaks, peaks2, plane_axis, refine, table_peaks, table_plane,
    table_troughs, troughs, troughs2, Found, LEVEL_FLOOR,
};
use super::setting::CAPACITY;
use super::{Setting, DOYA_MAX_BASES, MAX_ENTRIES};
use crate::error::Result;
use anticipate::{Kind, ManyRewards};
use anticipate_baselines::{
    DoyaParams, DoyaTd, Error as BaselineError, Grid, LinearTd, QLearning, TabularTd, TileCoder,
};

/// A learner under comparison, and the lowest reward it has received (the methods without
/// reward levels read out punishments only once it is at most −[`LEVEL_FLOOR`]).
pub(crate) struct Learner {
    kind: Kinds,
    lowest: f64,
}

enum Kinds {
    Ours(Box<anticipate::Anticipator<f64, Vec<f64>>>),
    Many(Box<ManyRewards<f64, Vec<f64>, CAPACITY>>),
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
/// to sit on them. The Q-learner has `actions` actions.
/// `spreads` (the range of the rewards, then of each dimension) is what a
/// [`Setting::ScaleFree`] learner is built with.
pub(crate) fn build(
    setting: &Setting,
    dims: usize,
    range: (f64, f64),
    shift: f64,
    actions: usize,
    spreads: &(f64, Vec<f64>),
) -> Result<Result<Learner, TooBig>> {
    Ok(
        build_kind(setting, dims, range, shift, actions, spreads)?.map(|kind| Learner {
            kind,
            lowest: f64::INFINITY,
        }),
    )
}

fn build_kind(
    setting: &Setting,
    dims: usize,
    range: (f64, f64),
    shift: f64,
    actions: usize,
    spreads: &(f64, Vec<f64>),
) -> Result<Result<Kinds, TooBig>> {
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
        Setting::Anticipate(p) => Kinds::Ours(Box::new(p.build(vec![0.0; dims])?)),
        Setting::ScaleFree(p) => {
            Kinds::Ours(Box::new(p.build(spreads.0, &spreads.1, vec![0.0; dims])?))
        }
        Setting::Many(p) => Kinds::Many(Box::new(p.build(vec![0.0; dims])?)),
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
            Kinds::Td(grid, td)
        }
        Setting::QLearning { bins, alpha } => {
            let (lo, hi) = window(span / bins as f64);
            // An entry per action and cell.
            let grid = match Grid::new(lo, hi, bins) {
                Ok(g) if g.cells() <= MAX_ENTRIES / actions => g,
                Ok(_) | Err(BaselineError::TooLarge { .. }) => {
                    return Ok(Err(too_big(bins, 8.0 * actions as f64, memory_cap())))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            let q = QLearning::new(grid.cells(), actions, alpha, 0.9).expect("valid settings");
            Kinds::Q(grid, q)
        }
        Setting::Tiles { tilings, tiles } => {
            let (lo, hi) = window(span / tiles as f64);
            // Hashed into at most MAX_ENTRIES weights, as tiles3 does: it always runs.
            let coder =
                TileCoder::new(lo, hi, tilings, tiles, MAX_ENTRIES).expect("valid settings");
            Kinds::Tiles(LinearTd::new(coder, 0.1, 0.0).expect("valid settings"))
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
            Kinds::Doya(net)
        }
    }))
}

/// What a read-out needs to know of the task: the fixed points of the other dimensions at
/// which maps are averaged, the range, and the informative dimensions (1 or 2).
pub(crate) struct View<'a> {
    pub probes: &'a [Vec<f64>],
    pub range: (f64, f64),
    pub informative: usize,
}

impl Learner {
    /// Learns from one transition: sensation `x`, action, reward `r`, next sensation.
    pub(crate) fn transition(&mut self, x: &[f64], action: usize, r: f64, next: &[f64]) {
        self.lowest = self.lowest.min(r);
        match &mut self.kind {
            Kinds::Ours(a) => a.update(x, r).expect("finite samples"),
            Kinds::Many(m) => m.update(x, r).expect("finite samples"),
            Kinds::Td(g, td) => td.update(g.index(x), r, Some(g.index(next))),
            Kinds::Q(g, q) => q.update(g.index(x), action, r, Some(g.index(next))),
            Kinds::Tiles(td) => td.update(x, r, None),
            Kinds::Doya(net) => net.update(next, r, 1.0),
        }
    }

    /// Bytes of learned state.
    pub(crate) fn bytes(&self) -> usize {
        match &self.kind {
            // Six means, each a struct plus its Vecs: 2 of D (the two means) + 16 of D (leads,
            // masses, values and concentrations of the four extremes) + 2 of D (the cache of
            // the extremes' shared exps, issue 14), and D more for one l per column
            // (scale-free).
            Kinds::Ours(a) => {
                let per_column = if a.is_per_column() { a.dim() } else { 0 };
                std::mem::size_of_val(a.as_ref()) + (20 * a.dim() + per_column) * 8
            }
            // The struct (its CAPACITY entries inline) plus the Vecs of D it keeps.
            Kinds::Many(m) => std::mem::size_of_val(m.as_ref()) + m.vectors_stored() * m.dim() * 8,
            Kinds::Td(_, td) => td.bytes(),
            Kinds::Q(_, q) => q.bytes(),
            Kinds::Tiles(td) => td.bytes(),
            Kinds::Doya(net) => net.bytes(),
        }
    }

    /// Where this learner anticipates rewards and punishments over the informative
    /// dimensions: `many` by its entries of at least [`LEVEL_FLOOR`] in |reward|; the
    /// paper's system by the points its desired extremes name (rewards) and its avoided
    /// extremes (punishments); the others by the peaks and troughs of their maps. The
    /// methods without levels read punishments only once they have received a reward at
    /// most −[`LEVEL_FLOOR`].
    pub(crate) fn readout(&self, view: &View) -> Vec<Found> {
        let n = view.informative;
        let punish = self.lowest <= -LEVEL_FLOOR;
        let mut out = Vec::new();
        match &self.kind {
            Kinds::Ours(a) => {
                for x in [a.desired_min(), a.desired_max()] {
                    out.push(Found::at(x[..n].to_vec(), Kind::Reward));
                }
                if punish {
                    for x in [a.avoided_min(), a.avoided_max()] {
                        out.push(Found::at(x[..n].to_vec(), Kind::Punishment));
                    }
                }
            }
            Kinds::Many(m) => {
                for e in m.ranked(Kind::Reward).filter(|e| e.reward() >= LEVEL_FLOOR) {
                    out.push(Found {
                        at: e.sensation()[..n].to_vec(),
                        kind: Kind::Reward,
                        level: Some(e.reward()),
                    });
                }
                for e in m
                    .ranked(Kind::Punishment)
                    .filter(|e| e.reward() <= -LEVEL_FLOOR)
                {
                    out.push(Found {
                        at: e.sensation()[..n].to_vec(),
                        kind: Kind::Punishment,
                        level: Some(e.reward()),
                    });
                }
            }
            Kinds::Td(g, td) => table_read(g, td.values(), n, punish, &mut out),
            Kinds::Q(g, q) => {
                let v: Vec<f64> = (0..g.cells()).map(|s| q.value(s)).collect();
                table_read(g, &v, n, punish, &mut out)
            }
            Kinds::Tiles(td) => map_read(view, &|x| td.value(x), punish, &mut out),
            Kinds::Doya(net) => map_read(view, &|x| net.value(x), punish, &mut out),
        }
        out
    }
}

/// A table's read-out: the peaks (and troughs) of its map along dimension 0, or over the
/// plane of dimensions 0 and 1, summed over the others, at its cells' centres.
fn table_read(g: &Grid, values: &[f64], n: usize, punish: bool, out: &mut Vec<Found>) {
    if n == 1 {
        out.extend(
            table_peaks(g, values)
                .into_iter()
                .map(|x| Found::at(vec![x], Kind::Reward)),
        );
        if punish {
            out.extend(
                table_troughs(g, values)
                    .into_iter()
                    .map(|x| Found::at(vec![x], Kind::Punishment)),
            );
        }
        return;
    }
    let (xs, ys, m) = table_plane(g, values);
    let b = xs.len();
    let place = |i: usize| vec![xs[i % b], ys[i / b]];
    out.extend(
        peaks2(b, &m)
            .into_iter()
            .map(|i| Found::at(place(i), Kind::Reward)),
    );
    if punish {
        out.extend(
            troughs2(b, &m)
                .into_iter()
                .map(|i| Found::at(place(i), Kind::Punishment)),
        );
    }
}

/// A function's read-out: the peaks (and troughs) of its map along dimension 0 on a
/// 2.5-unit grid, or over the plane on a 10-unit grid refined to 2.5 units around each,
/// averaged over the probes.
fn map_read(view: &View, value: &dyn Fn(&[f64]) -> f64, punish: bool, out: &mut Vec<Found>) {
    if view.informative == 1 {
        let xs = grid(view.range);
        let m = map_along(&xs, view.probes, value);
        out.extend(
            peaks(&xs, &m)
                .into_iter()
                .map(|x| Found::at(vec![x], Kind::Reward)),
        );
        if punish {
            out.extend(
                troughs(&xs, &m)
                    .into_iter()
                    .map(|x| Found::at(vec![x], Kind::Punishment)),
            );
        }
        return;
    }
    let axis = plane_axis(view.range);
    let m = map_plane(&axis, view.probes, value);
    let b = axis.len();
    let coarse = |i: usize| [axis[i % b], axis[i / b]];
    for i in peaks2(b, &m) {
        let at = refine(coarse(i), 1.0, view.range, view.probes, value);
        out.push(Found::at(at, Kind::Reward));
    }
    if punish {
        for i in troughs2(b, &m) {
            let at = refine(coarse(i), -1.0, view.range, view.probes, value);
            out.push(Found::at(at, Kind::Punishment));
        }
    }
}
