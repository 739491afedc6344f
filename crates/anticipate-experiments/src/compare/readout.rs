//! The read-out: where a learned representation puts the rewards along the informative
//! dimension (its peaks), and how far that is from the true bumps (the score).

use super::{PEAK_SHARE, TOLERANCE};
use anticipate_baselines::Grid;

/// The points along dimension 0 at which maps are read: a 2.5-unit grid over the range,
/// finer than any representation's own resolution here.
pub(crate) fn grid(range: (f64, f64)) -> Vec<f64> {
    (0..=200)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / 200.0)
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

/// The map along dimension 0 of a table, averaged over the other dimensions, and its peaks.
pub(crate) fn table_peaks(g: &Grid, values: &[f64]) -> Vec<f64> {
    let b = g.bins();
    let mut sums = vec![0.0; b];
    for (i, v) in values.iter().enumerate() {
        sums[g.bin0(i)] += v;
    }
    let xs: Vec<f64> = (0..b).map(|i| g.center(0, i)).collect();
    peaks(&xs, &sums)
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
            let floor = match (base(i, -1), base(i, 1)) {
                (Some(l), Some(r)) => l.max(r),
                (Some(b), None) | (None, Some(b)) => b,
                (None, None) => 0.0,
            };
            m[i] - floor >= PEAK_SHARE * top
        })
        .map(|i| xs[i])
        .collect()
}

/// (worst distance from a bump to its nearest read-out, read-outs far from every bump).
pub fn score(readout: &[f64], bumps: &[f64], span: f64) -> (f64, usize) {
    let error = bumps
        .iter()
        .map(|b| readout.iter().map(|r| (r - b).abs()).fold(span, f64::min))
        .fold(0.0, f64::max);
    let spurious = readout
        .iter()
        .filter(|r| bumps.iter().all(|b| (*r - b).abs() > TOLERANCE))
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
        assert_eq!(score(&[50.0, 400.0], &[60.0, 410.0], 500.0), (10.0, 0));
        assert_eq!(score(&[50.0, 250.0], &[60.0, 410.0], 500.0), (160.0, 1));
        assert_eq!(score(&[], &[60.0], 500.0), (500.0, 0));
    }
}
