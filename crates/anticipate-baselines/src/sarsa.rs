//! SARSA(λ) with tile coding and replacing traces as a controller (issue 12): Sutton &
//! Barto 2018, §12.7 (the box "Sarsa(λ) with binary features and linear function
//! approximation", replacing traces), on the tiles3-style coder of [`TileCoder`], ε-greedy,
//! learning online each step of a continuing task (or of episodes, with
//! [`SarsaLambda::end_episode`]). Traces are kept sparse: those below 10⁻³ are dropped,
//! so a step costs O(tilings × trace length), not O(weights).

use crate::{Error, TileCoder};

/// SARSA(λ) on tile features, one weight vector per action.
#[derive(Clone, Debug, PartialEq)]
pub struct SarsaLambda {
    coder: TileCoder,
    actions: usize,
    w: Vec<f64>,
    /// (weight index, trace), the nonzero traces.
    z: Vec<(usize, f64)>,
    alpha: f64,
    gamma: f64,
    lambda: f64,
    epsilon: f64,
    last: Option<usize>,
    active: Vec<usize>,
    next_active: Vec<usize>,
}

/// Traces below this are dropped.
const TRACE_FLOOR: f64 = 1e-3;

impl SarsaLambda {
    /// A controller of `actions` ≥ 1 actions on `coder`'s features; α ∈ (0, 1] the step
    /// for one whole feature vector (split among the tilings, §9.5.4), γ, λ ∈ [0, 1],
    /// ε ∈ [0, 1].
    pub fn new(
        coder: TileCoder,
        actions: usize,
        alpha: f64,
        gamma: f64,
        lambda: f64,
        epsilon: f64,
    ) -> Result<SarsaLambda, Error> {
        let bad = |name, value, expected| Error::InvalidParameter {
            name,
            value,
            expected,
        };
        if actions == 0 {
            return Err(bad("actions", 0.0, "at least 1"));
        }
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(bad("alpha", alpha, "a step size in (0, 1]"));
        }
        for (name, v) in [("gamma", gamma), ("lambda", lambda), ("epsilon", epsilon)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(name, v, "a number in [0, 1]"));
            }
        }
        let n = coder.tilings();
        Ok(SarsaLambda {
            w: vec![0.0; coder.size() * actions],
            coder,
            actions,
            z: Vec::new(),
            alpha: alpha / n as f64,
            gamma,
            lambda,
            epsilon,
            last: None,
            active: vec![0; n],
            next_active: vec![0; n],
        })
    }

    fn q(&self, tiles: &[usize], a: usize) -> f64 {
        let base = a * self.coder.size();
        tiles.iter().map(|t| self.w[base + t]).sum()
    }

    /// The greedy action at the tiles `tiles` (ties to the lowest index).
    fn greedy(&self, tiles: &[usize]) -> usize {
        (0..self.actions).fold(0, |best, a| {
            if self.q(tiles, a) > self.q(tiles, best) {
                a
            } else {
                best
            }
        })
    }

    /// The greedy action at sensation `x`.
    pub fn greedy_at(&mut self, x: &[f64]) -> usize {
        self.coder.tiles(x, &mut self.next_active);
        let tiles = self.next_active.clone();
        self.greedy(&tiles)
    }

    /// One step: the previous action earned `reward` and led to `x`; learns, then picks the
    /// next action ε-greedily. `uniform` draws uniform numbers in [0, 1).
    pub fn act(&mut self, x: &[f64], reward: f64, uniform: &mut dyn FnMut() -> f64) -> usize {
        self.coder.tiles(x, &mut self.next_active);
        let next_active = core::mem::take(&mut self.next_active);
        let a = if uniform() < self.epsilon {
            ((uniform() * self.actions as f64) as usize).min(self.actions - 1)
        } else {
            self.greedy(&next_active)
        };
        if let Some(prev) = self.last {
            let delta = reward + self.gamma * self.q(&next_active, a) - self.q(&self.active, prev);
            self.learn(delta);
        }
        self.next_active = core::mem::replace(&mut self.active, next_active);
        self.mark(a);
        self.last = Some(a);
        a
    }

    /// Ends an episode: the previous action earned `reward` and reached a terminal state.
    pub fn end_episode(&mut self, reward: f64) {
        if let Some(prev) = self.last.take() {
            let delta = reward - self.q(&self.active, prev);
            self.learn(delta);
        }
        self.z.clear();
    }

    /// w ← w + α·δ·z, then z ← γλ·z (dropping the small ones).
    fn learn(&mut self, delta: f64) {
        for &(i, z) in &self.z {
            self.w[i] += self.alpha * delta * z;
        }
        let decay = self.gamma * self.lambda;
        self.z.retain_mut(|(_, z)| {
            *z *= decay;
            *z >= TRACE_FLOOR
        });
    }

    /// Replacing traces: the features of (current tiles, `a`) get trace 1.
    fn mark(&mut self, a: usize) {
        let base = a * self.coder.size();
        for k in 0..self.active.len() {
            let i = base + self.active[k];
            match self.z.iter_mut().find(|(j, _)| *j == i) {
                Some(entry) => entry.1 = 1.0,
                None => self.z.push((i, 1.0)),
            }
        }
    }

    /// Bytes of learned state: the weights (the traces are transient and short).
    pub fn bytes(&self) -> usize {
        self.w.len() * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Mountain car (Sutton & Barto 2018, Example 10.1; §12.7 runs SARSA(λ) on it): 8
    /// tilings of 8 × 8 tiles, α = 0.5 (0.5/8 a tiling), λ = 0.9, ε = 0, optimistic
    /// initial values (0, rewards −1). A random policy takes thousands of steps per
    /// episode; S&B's Fig. 12.10 shows ~200–300 steps per episode averaged over the first
    /// 50 at these settings. Measured here: the mean over episodes 41–50 of one run.
    #[test]
    fn learns_mountain_car() {
        let coder = TileCoder::new(vec![-1.2, -0.07], vec![0.5, 0.07], 8, 8, 4096).unwrap();
        let mut c = SarsaLambda::new(coder, 3, 0.5, 1.0, 0.9, 0.0).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut lengths = Vec::new();
        let mut uniform = || 0.5;
        for _ in 0..50 {
            let (mut x, mut v) = (-0.6 + 0.2 * rng.random::<f64>(), 0.0f64);
            let mut reward = 0.0;
            let mut steps = 0;
            loop {
                let a = c.act(&[x, v], reward, &mut uniform);
                v = (v + 0.001 * (a as f64 - 1.0) - 0.0025 * (3.0 * x).cos()).clamp(-0.07, 0.07);
                x = (x + v).clamp(-1.2, 0.5);
                if x <= -1.2 {
                    v = 0.0;
                }
                steps += 1;
                reward = -1.0;
                if x >= 0.5 || steps >= 10_000 {
                    c.end_episode(reward);
                    break;
                }
            }
            lengths.push(steps);
        }
        let late = lengths[40..].iter().sum::<usize>() as f64 / 10.0;
        assert!(
            late < 300.0,
            "episodes 41–50: {late} steps on average ({lengths:?})"
        );
        assert!(lengths[0] > 2 * late as usize, "{lengths:?}");
    }
}
