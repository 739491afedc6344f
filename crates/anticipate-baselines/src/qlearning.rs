//! Tabular Q-learning (Watkins 1989; Sutton & Barto 2018, §6.5).

use crate::{check, Error};

/// Q(s, a) ← Q(s, a) + α·[r + γ·max_a′ Q(s′, a′) − Q(s, a)] (eq. 6.8), off-policy: it learns
/// the optimal values from any behaviour that visits every pair.
#[derive(Clone, Debug, PartialEq)]
pub struct QLearning {
    q: Vec<f64>,
    actions: usize,
    alpha: f64,
    gamma: f64,
}

impl QLearning {
    /// `states × actions` values (both ≥ 1), all 0; step size α ∈ (0, 1], discount
    /// γ ∈ [0, 1]. Refused with the bad parameter named.
    pub fn new(states: usize, actions: usize, alpha: f64, gamma: f64) -> Result<QLearning, Error> {
        check::nonzero("states", states)?;
        check::nonzero("actions", actions)?;
        let values = check::table("values", states, actions)?;
        check::step_size(alpha)?;
        check::discount(gamma)?;
        Ok(QLearning {
            q: vec![0.0; values],
            actions,
            alpha,
            gamma,
        })
    }

    /// One transition: action `a` in `s` gave reward r and led to `next` (`None`: terminal).
    pub fn update(&mut self, s: usize, a: usize, r: f64, next: Option<usize>) {
        let best = next.map_or(0.0, |n| self.value(n));
        let q = &mut self.q[s * self.actions + a];
        *q += self.alpha * (r + self.gamma * best - *q);
    }

    /// Q(s, a).
    pub fn q(&self, s: usize, a: usize) -> f64 {
        self.q[s * self.actions + a]
    }

    /// max_a Q(s, a): the state's value under the greedy policy.
    pub fn value(&self, s: usize) -> f64 {
        self.q[s * self.actions..(s + 1) * self.actions]
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Bytes of learned state: one f64 per state and action.
    pub fn bytes(&self) -> usize {
        self.q.len() * std::mem::size_of::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A deterministic chain 0–4, actions left (0) and right (1), reward 1 for stepping right
    /// from 3 into the terminal 4; left from 0 stays in 0. Under a uniformly random behaviour,
    /// Q-learning reaches the optimal values Q*(s, right) = γ^{3−s}, Q*(s, left) = γ·V*(s−1).
    #[test]
    fn chain_reaches_the_optimal_values() {
        let gamma: f64 = 0.9;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(65);
        let mut q = QLearning::new(5, 2, 0.1, gamma).unwrap();
        for _ in 0..3000 {
            let mut s: usize = 0;
            while s != 4 {
                let a = usize::from(rng.random::<bool>());
                let next = if a == 1 { s + 1 } else { s.saturating_sub(1) };
                let r = if next == 4 { 1.0 } else { 0.0 };
                q.update(s, a, r, (next != 4).then_some(next));
                s = next;
            }
        }
        let v = |s: i32| gamma.powi(3 - s);
        for s in 0..4 {
            assert!(
                (q.q(s, 1) - v(s as i32)).abs() < 1e-6,
                "Q({s}, right) = {}",
                q.q(s, 1)
            );
            let left = gamma * v((s as i32 - 1).max(0));
            assert!(
                (q.q(s, 0) - left).abs() < 1e-6,
                "Q({s}, left) = {} vs {left}",
                q.q(s, 0)
            );
        }
    }

    #[test]
    fn refuses_bad_parameters() {
        let e = |states, actions, alpha, gamma| QLearning::new(states, actions, alpha, gamma);
        let name = |r: Result<QLearning, Error>| match r {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(e(0, 2, 0.1, 0.9)), "states");
        assert_eq!(name(e(5, 0, 0.1, 0.9)), "actions");
        assert_eq!(name(e(5, 2, 0.0, 0.9)), "alpha");
        assert_eq!(name(e(5, 2, 1.01, 0.9)), "alpha");
        assert_eq!(name(e(5, 2, 0.1, -0.5)), "gamma");
        assert_eq!(name(e(5, 2, 0.1, f64::NAN)), "gamma");
        match e(usize::MAX, 2, 0.1, 0.9) {
            Err(Error::TooLarge { what, needed, max }) => {
                assert_eq!((what, max), ("values", isize::MAX as usize / 8));
                assert_eq!(needed, usize::MAX as f64 * 2.0);
            }
            other => panic!("{other:?}"),
        }
    }
}
