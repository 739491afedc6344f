//! The read-out: where a learned representation puts the rewards and punishments over the
//! informative dimensions (its peaks and troughs), and how far that is from the true bumps
//! (the score).

use super::task::Target;
use super::PEAK_SHARE;
use anticipate::Kind;
use anticipate_baselines::Grid;

/// Entries weaker than this in |reward| are not read out, and the methods without reward
/// levels (maps, the paper's extremes) read out punishments only once they have received a
/// reward at most −this (issue 10: "entries weaker than 0.2 in |reward| are not read out").
pub const LEVEL_FLOOR: f64 = 0.2;

/// One read-out: a place where a learner anticipates a reward or a punishment.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    /// Where, over the informative dimensions.
    pub at: Vec<f64>,
    /// A reward or a punishment.
    pub kind: Kind,
    /// Its reward level, for the learners that have one (`many`).
    pub level: Option<f64>,
}

impl Found {
    /// A read-out without a level.
    pub fn at(at: Vec<f64>, kind: Kind) -> Found {
        Found {
            at,
            kind,
            level: None,
        }
    }
}

/// The kind of a true bump: a reward if its height is positive.
fn kind_of(t: &Target) -> Kind {
    if t.height > 0.0 {
        Kind::Reward
    } else {
        Kind::Punishment
    }
}

/// The points along dimension 0 at which maps are read: a 2.5-unit grid over the range,
/// finer than any representation's own resolution here.
pub(crate) fn grid(range: (f64, f64)) -> Vec<f64> {
    (0..=200)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / 200.0)
        .collect()
}

/// The coarse axis of the plane on which 2-D maps are read: 10 units (51 points over
/// 0–500); each peak found on it is then refined by [`refine`] on a 2.5-unit patch.
pub(crate) fn plane_axis(range: (f64, f64)) -> Vec<f64> {
    (0..=50)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / 50.0)
        .collect()
}

/// A map along dimension 0 at the points `xs`: `value` averaged over the `probes` (fixed
/// points of the other dimensions; their component 0 is replaced).
pub(crate) fn map_along(
    xs: &[f64],
    probes: &[Vec<f64>],
    value: &dyn Fn(&[f64]) -> f64,
) -> Vec<f64> {
    xs.iter()
        .map(|&x0| {
            probes
                .iter()
                .map(|p| {
                    let mut x = p.clone();
                    x[0] = x0;
                    value(&x)
                })
                .sum::<f64>()
                / probes.len() as f64
        })
        .collect()
}

/// `value` at the point (x0, x1) of the plane, averaged over the `probes` (fixed points of
/// the other dimensions; their components 0 and 1 are replaced).
fn at_plane(x0: f64, x1: f64, probes: &[Vec<f64>], value: &dyn Fn(&[f64]) -> f64) -> f64 {
    probes
        .iter()
        .map(|p| {
            let mut x = p.clone();
            x[0] = x0;
            x[1] = x1;
            value(&x)
        })
        .sum::<f64>()
        / probes.len() as f64
}

/// A map over the plane of dimensions 0 and 1 at the points `axis × axis` (dimension 0
/// fastest), averaged over the `probes`.
pub(crate) fn map_plane(
    axis: &[f64],
    probes: &[Vec<f64>],
    value: &dyn Fn(&[f64]) -> f64,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(axis.len() * axis.len());
    for &x1 in axis {
        for &x0 in axis {
            out.push(at_plane(x0, x1, probes, value));
        }
    }
    out
}

/// The highest point of `sign · value` on a 2.5-unit patch of ±10 around `at` (the coarse
/// axis's spacing), clamped to the range.
pub(crate) fn refine(
    at: [f64; 2],
    sign: f64,
    range: (f64, f64),
    probes: &[Vec<f64>],
    value: &dyn Fn(&[f64]) -> f64,
) -> Vec<f64> {
    let mut best = (f64::NEG_INFINITY, at);
    for i in -4..=4 {
        for j in -4..=4 {
            let p = [
                (at[0] + 2.5 * i as f64).clamp(range.0, range.1),
                (at[1] + 2.5 * j as f64).clamp(range.0, range.1),
            ];
            let v = sign * at_plane(p[0], p[1], probes, value);
            if v > best.0 {
                best = (v, p);
            }
        }
    }
    best.1.to_vec()
}

/// The map along dimension 0 of a table, averaged over the other dimensions, and its peaks.
pub(crate) fn table_peaks(g: &Grid, values: &[f64]) -> Vec<f64> {
    let (xs, sums) = table_along(g, values);
    peaks(&xs, &sums)
}

/// The map along dimension 0 of a table, averaged over the other dimensions, and its
/// troughs.
pub(crate) fn table_troughs(g: &Grid, values: &[f64]) -> Vec<f64> {
    let (xs, sums) = table_along(g, values);
    troughs(&xs, &sums)
}

fn table_along(g: &Grid, values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let b = g.bins();
    let mut sums = vec![0.0; b];
    for (i, v) in values.iter().enumerate() {
        sums[g.bin0(i)] += v;
    }
    let xs: Vec<f64> = (0..b).map(|i| g.center(0, i)).collect();
    (xs, sums)
}

/// The map over dimensions 0 and 1 of a table, summed over the other dimensions (dimension
/// 0 fastest), with the centres of its bins along each.
pub(crate) fn table_plane(g: &Grid, values: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let b = g.bins();
    let mut sums = vec![0.0; b * b];
    for (i, v) in values.iter().enumerate() {
        sums[g.bin0(i) + b * ((i / b) % b)] += v;
    }
    let xs: Vec<f64> = (0..b).map(|i| g.center(0, i)).collect();
    let ys: Vec<f64> = (0..b).map(|i| g.center(1, i)).collect();
    (xs, ys, sums)
}

/// Local maxima of a map whose topographic prominence is at least [`PEAK_SHARE`] of the
/// map's maximum: how far a peak rises above the higher of the lowest points between it and
/// a higher point on either side (the map's edge, if none). This is the definition of
/// `scipy.signal.peak_prominences`; it keeps the ripples on a bump's shoulders from counting
/// as rewards of their own.
pub fn peaks(xs: &[f64], m: &[f64]) -> Vec<f64> {
    let top = m.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return Vec::new();
    }
    peaks_above(xs, m, PEAK_SHARE * top)
}

/// The punishments of a map: the peaks of its negative part max(−m, 0) whose prominence is
/// at least [`PEAK_SHARE`] of the map's largest |value| (a dip that stays above 0, between
/// two rewards, is not a punishment).
pub fn troughs(xs: &[f64], m: &[f64]) -> Vec<f64> {
    let (neg, scale) = negative_part(m);
    if scale.is_nan() || !neg.iter().any(|v| *v > 0.0) {
        return Vec::new();
    }
    peaks_above(xs, &neg, PEAK_SHARE * scale)
}

/// max(−m, 0) and the largest |m|.
fn negative_part(m: &[f64]) -> (Vec<f64>, f64) {
    let scale = m.iter().map(|v| v.abs()).fold(0.0, f64::max);
    (m.iter().map(|v| (-v).max(0.0)).collect(), scale)
}

/// The local maxima of `m` whose prominence is at least `floor`.
fn peaks_above(xs: &[f64], m: &[f64], floor: f64) -> Vec<f64> {
    // The lowest point between peak i and the first higher point in direction `step`, or the
    // map's edge; `None` when the peak is at that edge (that side then does not count).
    let base = |i: usize, step: isize| {
        let mut lowest = None::<f64>;
        let mut j = i as isize + step;
        while j >= 0 && (j as usize) < m.len() {
            let v = m[j as usize];
            if v > m[i] {
                break;
            }
            lowest = Some(lowest.map_or(v, |l| l.min(v)));
            j += step;
        }
        lowest
    };
    (0..m.len())
        .filter(|&i| (i == 0 || m[i] > m[i - 1]) && (i + 1 == m.len() || m[i] >= m[i + 1]))
        .filter(|&i| {
            let floor_i = match (base(i, -1), base(i, 1)) {
                (Some(l), Some(r)) => l.max(r),
                (Some(b), None) | (None, Some(b)) => b,
                (None, None) => 0.0,
            };
            m[i] - floor_i >= floor
        })
        .map(|i| xs[i])
        .collect()
}

/// The peaks of a map over an `nx × ny` grid (dimension 0 fastest) whose topographic
/// prominence is at least [`PEAK_SHARE`] of the map's maximum: the 2-D form of [`peaks`].
/// A peak's prominence is its height above the highest saddle on the way to a higher peak
/// (the lowest point that must be crossed, 8-neighbour paths); the highest peak's is its
/// height above the map's lowest point. Computed by adding the points from the highest
/// down and joining regions (union–find): when two regions meet, the one with the lower
/// peak ends there, and the meeting point is its saddle. Returns the peaks' indices.
pub fn peaks2(nx: usize, m: &[f64]) -> Vec<usize> {
    let top = m.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return Vec::new();
    }
    peaks2_above(nx, m, PEAK_SHARE * top)
}

/// The punishments of a 2-D map: [`peaks2`] of its negative part, with the floor a share
/// of the largest |value| (as [`troughs`]).
pub fn troughs2(nx: usize, m: &[f64]) -> Vec<usize> {
    let (neg, scale) = negative_part(m);
    if scale.is_nan() || !neg.iter().any(|v| *v > 0.0) {
        return Vec::new();
    }
    peaks2_above(nx, &neg, PEAK_SHARE * scale)
}

fn peaks2_above(nx: usize, m: &[f64], floor: f64) -> Vec<usize> {
    let n = m.len();
    let ny = n / nx;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| m[b].total_cmp(&m[a]).then(a.cmp(&b)));
    let mut rank = vec![0; n];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r;
    }
    const OUT: usize = usize::MAX;
    let mut parent = vec![OUT; n];
    // For a region's root: its highest point.
    let mut peak = vec![0; n];
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut out = Vec::new();
    for &i in &order {
        parent[i] = i;
        peak[i] = i;
        let (x, y) = (i % nx, i / nx);
        for dy in -1isize..=1 {
            for dx in -1isize..=1 {
                let (u, v) = (x as isize + dx, y as isize + dy);
                if (dx, dy) == (0, 0) || u < 0 || v < 0 || u >= nx as isize || v >= ny as isize {
                    continue;
                }
                let j = v as usize * nx + u as usize;
                if parent[j] == OUT {
                    continue;
                }
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                if ri == rj {
                    continue;
                }
                let (high, low) = if rank[peak[ri]] < rank[peak[rj]] {
                    (ri, rj)
                } else {
                    (rj, ri)
                };
                if m[peak[low]] - m[i] >= floor {
                    out.push(peak[low]);
                }
                parent[low] = high;
            }
        }
    }
    if let Some(&highest) = order.first() {
        let lowest = m.iter().cloned().fold(f64::INFINITY, f64::min);
        if m[highest] - lowest >= floor {
            out.push(highest);
        }
    }
    out.sort_unstable();
    out
}

/// (worst distance from a true bump to its nearest read-out of its kind, read-outs farther
/// than `tolerance` from every bump of their kind). A read-out with a level finds a bump
/// only if its level is at least half the bump's height (issue 10); distances are Euclidean
/// over the informative dimensions; a bump with no read-out of its kind counts `span`.
pub fn score(readout: &[Found], targets: &[Target], tolerance: f64, span: f64) -> (f64, usize) {
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    let error = targets
        .iter()
        .map(|t| {
            readout
                .iter()
                .filter(|r| r.kind == kind_of(t))
                .filter(|r| r.level.is_none_or(|l| l.abs() >= 0.5 * t.height.abs()))
                .map(|r| dist(&r.at, &t.at))
                .fold(span, f64::min)
        })
        .fold(0.0, f64::max);
    let spurious = readout
        .iter()
        .filter(|r| {
            targets
                .iter()
                .filter(|t| kind_of(t) == r.kind)
                .all(|t| dist(&r.at, &t.at) > tolerance)
        })
        .count();
    (error, spurious)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_and_scores() {
        let xs: Vec<f64> = (0..11).map(|i| i as f64 * 50.0).collect();
        let m = [0.0, 0.9, 0.1, 0.0, 0.05, 0.0, 0.0, 0.3, 1.0, 0.2, 0.0];
        assert_eq!(
            peaks(&xs, &m),
            vec![50.0, 400.0],
            "0.05 rises only 0.05 above its bases"
        );
        // A ripple on the shoulder of a bump is not a peak of its own.
        let shoulder = [0.0, 0.5, 0.45, 0.9, 1.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(peaks(&xs, &shoulder), vec![200.0]);
        // Regression: a reward in the last cell of a shifted grid is a peak (its right side,
        // which has no points, does not count).
        assert_eq!(
            peaks(
                &xs,
                &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.8]
            ),
            vec![50.0, 500.0]
        );
        assert_eq!(peaks(&xs, &[0.0; 11]), Vec::<f64>::new());
        let r = |xs: &[f64]| -> Vec<Found> {
            xs.iter()
                .map(|&x| Found::at(vec![x], Kind::Reward))
                .collect()
        };
        let t = |xs: &[f64]| -> Vec<Target> {
            xs.iter()
                .map(|&x| Target {
                    at: vec![x],
                    height: 1.0,
                })
                .collect()
        };
        let sc = |a: &[f64], b: &[f64]| score(&r(a), &t(b), 15.0, 500.0);
        assert_eq!(sc(&[50.0, 400.0], &[60.0, 410.0]), (10.0, 0));
        assert_eq!(sc(&[50.0, 250.0], &[60.0, 410.0]), (160.0, 1));
        assert_eq!(sc(&[], &[60.0]), (500.0, 0));
    }

    /// Punishments are matched only by punishments, and a level finds a bump only at half
    /// its height; distances are over the plane.
    #[test]
    fn scores_match_kinds_and_levels() {
        let targets = [
            Target {
                at: vec![100.0, 100.0],
                height: 1.0,
            },
            Target {
                at: vec![300.0, 300.0],
                height: -0.8,
            },
        ];
        let found = |x: f64, y: f64, kind, level| Found {
            at: vec![x, y],
            kind,
            level,
        };
        let good = [
            found(103.0, 104.0, Kind::Reward, Some(0.9)),
            found(300.0, 300.0, Kind::Punishment, Some(-0.5)),
        ];
        assert_eq!(score(&good, &targets, 20.0, 500.0), (5.0, 0));
        // A punishment read as a reward finds nothing and is spurious.
        let swapped = [
            found(100.0, 100.0, Kind::Reward, None),
            found(300.0, 300.0, Kind::Reward, None),
        ];
        let (e, s) = score(&swapped, &targets, 20.0, 500.0);
        assert_eq!((e, s), (500.0, 1));
        // A level below half the bump's height does not find it, but is near it: not spurious.
        let weak = [
            found(100.0, 100.0, Kind::Reward, Some(0.45)),
            found(300.0, 300.0, Kind::Punishment, Some(-0.5)),
        ];
        assert_eq!(score(&weak, &targets, 20.0, 500.0), (500.0, 0));
    }

    /// 2-D peaks: two bumps and a ripple on a shoulder; troughs only below 0.
    #[test]
    fn peaks_in_the_plane() {
        let n = 41;
        let bump = |x: f64, y: f64, cx: f64, cy: f64, h: f64, w: f64| {
            h * (-0.5 * ((x - cx).powi(2) + (y - cy).powi(2)) / (w * w)).exp()
        };
        let m: Vec<f64> = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f64, (i / n) as f64);
                bump(x, y, 10.0, 10.0, 1.0, 3.0)
                    + bump(x, y, 30.0, 25.0, 0.5, 3.0)
                    + bump(x, y, 14.0, 10.0, 0.05, 1.0)
                    + bump(x, y, 10.0, 30.0, -0.7, 3.0)
            })
            .collect();
        let at = |i: usize| (i % n, i / n);
        let p: Vec<_> = peaks2(n, &m).into_iter().map(at).collect();
        assert_eq!(p, vec![(10, 10), (30, 25)]);
        let q: Vec<_> = troughs2(n, &m).into_iter().map(at).collect();
        assert_eq!(q, vec![(10, 30)]);
        assert!(troughs2(n, &m.iter().map(|v| v.abs()).collect::<Vec<_>>()).is_empty());
        assert!(peaks2(n, &vec![0.0; n * n]).is_empty());
    }
}
