//! A streaming quantile in constant memory: the P² algorithm of Jain & Chlamtac (1985),
//! "The P² algorithm for dynamic calculation of quantiles and histograms without storing
//! observations", CACM 28(10), 1076–1085. Five markers (the minimum, the p/2, p and
//! (1+p)/2 quantiles, the maximum) whose heights are adjusted by piecewise-parabolic
//! interpolation as their positions drift from where they should be. Exact for up to five
//! values; deterministic; no allocation.
//!
//! Positions are counts of values, kept in f64 whatever the learner's float, so that they
//! stay exact integers up to 2^53 values; the heights are f64 too, and the estimate is
//! rounded to the caller's float once, when it is read.

/// The running estimate of one quantile of the values pushed (P², see the module docs:
/// Jain & Chlamtac 1985). Deterministic, five markers, no allocation.
///
/// ```
/// let mut q = anticipate::Quantile::new(0.1);
/// for i in 0..1000 {
///     q.push(f64::from(i % 100));
/// }
/// assert!((q.value() - 9.5).abs() < 2.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Quantile {
    /// Which quantile, in (0, 1).
    p: f64,
    /// Marker heights q_1..q_5; the first `count` of them, sorted, until there are five.
    heights: [f64; 5],
    /// Marker positions n_1..n_5 (1-based).
    positions: [f64; 5],
    /// Desired positions n'_1..n'_5 (step B2 advances them by (0, p/2, p, (1+p)/2, 1)).
    desired: [f64; 5],
    /// Values pushed.
    count: u64,
}

impl Quantile {
    /// An estimate of the `p`-quantile, `p` in (0, 1) (not checked here: the learners'
    /// parameters are).
    pub fn new(p: f64) -> Quantile {
        Quantile {
            p,
            heights: [0.0; 5],
            positions: [1.0, 2.0, 3.0, 4.0, 5.0],
            desired: [1.0, 1.0 + 2.0 * p, 1.0 + 4.0 * p, 3.0 + 2.0 * p, 5.0],
            count: 0,
        }
    }

    /// Which quantile it estimates.
    pub fn p(&self) -> f64 {
        self.p
    }

    /// How many values it has seen.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Takes one value (finite: the learners check their inputs).
    pub fn push(&mut self, x: f64) {
        let seen = self.count.min(5) as usize;
        self.count = self.count.saturating_add(1);
        if seen < 5 {
            // Insertion into the sorted first values (step A).
            let q = &mut self.heights;
            let mut at = seen;
            while at > 0 && q[at - 1] > x {
                q[at] = q[at - 1];
                at -= 1;
            }
            q[at] = x;
            return;
        }
        let q = &mut self.heights;
        let n = &mut self.positions;
        // The cell k with q_k ≤ x < q_{k+1}, extending the end markers (step B1).
        let k = if x < q[0] {
            q[0] = x;
            0
        } else if x >= q[4] {
            q[4] = x;
            3
        } else {
            (0..4).find(|&i| x < q[i + 1]).unwrap_or(3)
        };
        for position in n.iter_mut().skip(k + 1) {
            *position += 1.0;
        }
        let p = self.p;
        for (d, step) in self
            .desired
            .iter_mut()
            .zip([0.0, p / 2.0, p, (1.0 + p) / 2.0, 1.0])
        {
            *d += step;
        }
        let desired = self.desired;
        // Adjust the three middle markers (step B3).
        for i in 1..4 {
            let d = desired[i] - n[i];
            if (d >= 1.0 && n[i + 1] - n[i] > 1.0) || (d <= -1.0 && n[i - 1] - n[i] < -1.0) {
                let s = if d > 0.0 { 1.0 } else { -1.0 };
                let parabolic = q[i]
                    + s / (n[i + 1] - n[i - 1])
                        * ((n[i] - n[i - 1] + s) * (q[i + 1] - q[i]) / (n[i + 1] - n[i])
                            + (n[i + 1] - n[i] - s) * (q[i] - q[i - 1]) / (n[i] - n[i - 1]));
                // An overflow (values near ±f64::MAX) makes `parabolic` infinite or NaN,
                // which fails this test; the linear step then stays between two markers.
                q[i] = if q[i - 1] < parabolic && parabolic < q[i + 1] {
                    parabolic
                } else {
                    let j = if s > 0.0 { i + 1 } else { i - 1 };
                    q[i] + s * gap(q[j], q[i]) / (n[j] - n[i])
                };
                n[i] += s;
            }
        }
    }

    /// The estimate: for up to five values, the value at rank ⌈p·n⌉ among them (the
    /// smallest at which at least a share p of the values lie at or below); the middle
    /// marker after. 0 before any value.
    pub fn value(&self) -> f64 {
        match self.count {
            0 => 0.0,
            n @ 1..=5 => {
                let rank = libm::ceil(self.p * n as f64) as usize;
                self.heights[rank.clamp(1, n as usize) - 1]
            }
            _ => self.heights[2],
        }
    }

    /// The estimates of the p/2 and (1 + p)/2 quantiles (the second and fourth markers; the
    /// quartiles of a median's estimate), once there are more than five values; before,
    /// the estimate itself, twice.
    pub fn flanks(&self) -> (f64, f64) {
        if self.count > 5 {
            (self.heights[1], self.heights[3])
        } else {
            (self.value(), self.value())
        }
    }

    /// The marker heights: the values seen, sorted, while there are at most five.
    pub fn heights(&self) -> &[f64] {
        &self.heights[..self.count.min(5) as usize]
    }

    /// The marker positions (1-based counts).
    pub fn positions(&self) -> [f64; 5] {
        self.positions
    }

    /// The desired marker positions.
    pub fn desired(&self) -> [f64; 5] {
        self.desired
    }

    /// The estimate of the `p`-quantile in the state these parts give (as [`heights`],
    /// [`positions`], [`desired`] and [`count`] return them), if pushes of finite values
    /// could have made it: for keeping it in a format of one's own.
    ///
    /// [`heights`]: Quantile::heights
    /// [`positions`]: Quantile::positions
    /// [`desired`]: Quantile::desired
    /// [`count`]: Quantile::count
    pub fn from_parts(
        p: f64,
        heights: &[f64],
        positions: [f64; 5],
        desired: [f64; 5],
        count: u64,
    ) -> Option<Quantile> {
        if heights.len() as u64 != count.min(5) {
            return None;
        }
        let mut q = Quantile::new(p);
        q.heights[..heights.len()].copy_from_slice(heights);
        q.positions = positions;
        q.desired = desired;
        q.count = count;
        q.is_consistent().then_some(q)
    }

    /// Whether this state is one that pushes of finite values could have made.
    pub(crate) fn is_consistent(&self) -> bool {
        let seen = self.count.min(5) as usize;
        let q = &self.heights[..seen];
        let n = &self.positions;
        self.p > 0.0
            && self.p < 1.0
            && q.iter().all(|h| h.is_finite())
            && q.windows(2).all(|w| w[0] <= w[1])
            && n.windows(2).all(|w| w[0] < w[1])
            && n[0] == 1.0
            && (self.count <= 5 || n[4] == self.count as f64)
            && self.desired.iter().all(|d| d.is_finite())
    }
}

/// `a − b`, or, where that overflows, the same difference computed from halves and
/// saturated at the largest finite value (the same bits whenever `a − b` is finite).
fn gap(a: f64, b: f64) -> f64 {
    let d = a - b;
    if d.is_finite() {
        d
    } else {
        ((a / 2.0 - b / 2.0) * 2.0).clamp(-f64::MAX, f64::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::Quantile;

    /// A deterministic stream with a known distribution: the golden-ratio sequence is
    /// equidistributed on [0, 1), so its p-quantile tends to p.
    fn uniform(i: u64) -> f64 {
        (i as f64 * 0.618_033_988_749_895) % 1.0
    }

    #[test]
    fn estimates_quantiles_of_a_uniform_stream() {
        for p in [0.1, 0.25, 0.5, 0.9] {
            let mut q = Quantile::new(p);
            for i in 0..20_000 {
                q.push(uniform(i));
            }
            assert!((q.value() - p).abs() < 0.01, "p = {p}: {}", q.value());
            assert!(q.is_consistent());
        }
    }

    #[test]
    fn is_exact_for_the_first_five_values() {
        let mut q = Quantile::new(0.1);
        assert_eq!(q.value(), 0.0);
        for (x, want) in [(3.0, 3.0), (1.0, 1.0), (2.0, 1.0), (0.5, 0.5), (5.0, 0.5)] {
            q.push(x);
            assert_eq!(q.value(), want);
        }
        let mut m = Quantile::new(0.5);
        for x in [3.0, 1.0, 2.0] {
            m.push(x);
        }
        assert_eq!(m.value(), 2.0);
    }

    #[test]
    fn leaves_a_bad_start_quickly() {
        // A first value far above the rest (a run that starts on a bump) is forgotten once
        // a few markers have moved: within 50 values the estimate is that of the rest.
        let mut q = Quantile::new(0.1);
        q.push(100.0);
        for i in 0..50 {
            q.push(uniform(i));
        }
        assert!(q.value() < 0.3, "{}", q.value());
    }
}
