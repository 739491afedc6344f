//! Tabular TD(0) (Sutton & Barto 2018, §6.1).

use crate::{check, Error};

/// TD(0) over a finite set of states: V(s) ← V(s) + α·[r + γ·V(s′) − V(s)] (eq. 6.2), with
/// V = 0 past a terminal transition. With γ = 0 it is the running estimate of the immediate
/// reward of each state, E[r | s], an exponential average of step α.
#[derive(Clone, Debug, PartialEq)]
pub struct TabularTd {
    values: Vec<f64>,
    alpha: f64,
    gamma: f64,
}

impl TabularTd {
    /// `states` ≥ 1 values, all 0; step size α ∈ (0, 1], discount γ ∈ [0, 1] (γ = 1 for
    /// episodic tasks only). Refused with the bad parameter named.
    pub fn new(states: usize, alpha: f64, gamma: f64) -> Result<TabularTd, Error> {
        check::nonzero("states", states)?;
        check::table("values", states, 1)?;
        check::step_size(alpha)?;
        check::discount(gamma)?;
        Ok(TabularTd {
            values: vec![0.0; states],
            alpha,
            gamma,
        })
    }

    /// One transition s → s′ (`None`: terminal) with reward r.
    pub fn update(&mut self, s: usize, r: f64, next: Option<usize>) {
        let target = r + self.gamma * next.map_or(0.0, |n| self.values[n]);
        self.values[s] += self.alpha * (target - self.values[s]);
    }

    /// V(s).
    pub fn value(&self, s: usize) -> f64 {
        self.values[s]
    }

    /// All values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Bytes of learned state: one f64 per state.
    pub fn bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Sutton & Barto, Example 6.2: the 5-state random walk. States A–E (1–5) between two
    /// terminals, start in C, reward 1 on the right exit; the true values are 1/6 … 5/6.
    #[test]
    fn random_walk_reaches_the_true_values() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(62);
        let mut td = TabularTd::new(7, 0.01, 1.0).unwrap();
        for s in 1..=5 {
            td.values[s] = 0.5; // the book's initial values
        }
        let mut rms_last_100 = 0.0;
        for episode in 0..20_000 {
            let mut s = 3;
            loop {
                let next = if rng.random::<bool>() { s + 1 } else { s - 1 };
                match next {
                    0 => break td.update(s, 0.0, None),
                    6 => break td.update(s, 1.0, None),
                    n => td.update(s, 0.0, Some(n)),
                }
                s = next;
            }
            if episode >= 19_900 {
                let rms = ((1..=5)
                    .map(|i| (td.value(i) - i as f64 / 6.0).powi(2))
                    .sum::<f64>()
                    / 5.0)
                    .sqrt();
                rms_last_100 += rms / 100.0;
            }
        }
        // The book's Fig. 6.2: RMS error ≈ 0.05 at α = 0.05 and below at smaller α; α = 0.01
        // after 20 000 episodes measures 0.007 here.
        assert!(rms_last_100 < 0.03, "RMS error {rms_last_100}");
    }

    #[test]
    fn zero_gamma_estimates_the_immediate_reward() {
        let mut td = TabularTd::new(2, 0.1, 0.0).unwrap();
        for _ in 0..200 {
            td.update(0, 3.0, Some(1));
            td.update(1, -1.0, Some(0));
        }
        assert!((td.value(0) - 3.0).abs() < 1e-6 && (td.value(1) + 1.0).abs() < 1e-6);
        assert_eq!(td.bytes(), 16);
    }

    #[test]
    fn refuses_bad_parameters() {
        let name = |states, alpha, gamma| match TabularTd::new(states, alpha, gamma) {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(0, 0.1, 0.9), "states");
        for alpha in [0.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
            assert_eq!(name(5, alpha, 0.9), "alpha", "α = {alpha}");
        }
        for gamma in [-0.1, 1.1, f64::NAN] {
            assert_eq!(name(5, 0.1, gamma), "gamma", "γ = {gamma}");
        }
        assert!(TabularTd::new(1, 1.0, 1.0).is_ok(), "both ends included");
        assert!(matches!(
            TabularTd::new(usize::MAX, 0.1, 0.9),
            Err(Error::TooLarge { what: "values", .. })
        ));
        assert_eq!(
            TabularTd::new(5, 2.0, 0.9).unwrap_err().to_string(),
            "invalid parameter alpha = 2: expected a step size in (0, 1]"
        );
    }
}
