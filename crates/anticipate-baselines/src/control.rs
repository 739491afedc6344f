//! Tabular Q-learning as a controller (issue 12): the sensation discretized by a [`Grid`]
//! (shifted by a per-run offset, as in the comparison), a finite set of actions, ε-greedy
//! behaviour (Sutton & Barto 2018, §2.2 and §6.5), learning online each step of a
//! continuing task.

use crate::{Error, Grid, QLearning};

/// Q-learning over a grid of sensations, acting ε-greedily.
#[derive(Clone, Debug, PartialEq)]
pub struct QControl {
    q: QLearning,
    grid: Grid,
    shift: Vec<f64>,
    epsilon: f64,
    actions: usize,
    last: Option<(usize, usize)>,
    scratch: Vec<f64>,
}

impl QControl {
    /// A controller of `actions` ≥ 1 actions over `grid`, its sensations shifted by
    /// `shift` (one per dimension) before they are binned; step size α ∈ (0, 1], discount
    /// γ ∈ [0, 1], exploration ε ∈ [0, 1].
    pub fn new(
        grid: Grid,
        shift: Vec<f64>,
        actions: usize,
        alpha: f64,
        gamma: f64,
        epsilon: f64,
    ) -> Result<QControl, Error> {
        if shift.len() != grid.dims() {
            return Err(Error::InvalidParameter {
                name: "shift",
                value: shift.len() as f64,
                expected: "one offset per grid dimension",
            });
        }
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(Error::InvalidParameter {
                name: "epsilon",
                value: epsilon,
                expected: "a probability in [0, 1]",
            });
        }
        let q = QLearning::new(grid.cells(), actions, alpha, gamma)?;
        let dims = grid.dims();
        Ok(QControl {
            q,
            grid,
            shift,
            epsilon,
            actions,
            last: None,
            scratch: vec![0.0; dims],
        })
    }

    fn cell(&mut self, sensation: &[f64]) -> usize {
        for (d, x) in sensation.iter().enumerate().take(self.scratch.len()) {
            self.scratch[d] = x + self.shift[d];
        }
        self.grid.index(&self.scratch)
    }

    /// One step: learns from the previous action, which earned `reward` and led to
    /// `sensation`, then picks the next action ε-greedily (ties to the lowest index).
    /// `uniform` draws uniform numbers in [0, 1).
    pub fn act(
        &mut self,
        sensation: &[f64],
        reward: f64,
        uniform: &mut dyn FnMut() -> f64,
    ) -> usize {
        let s = self.cell(sensation);
        if let Some((ps, pa)) = self.last {
            self.q.update(ps, pa, reward, Some(s));
        }
        let a = if uniform() < self.epsilon {
            ((uniform() * self.actions as f64) as usize).min(self.actions - 1)
        } else {
            self.greedy(s)
        };
        self.last = Some((s, a));
        a
    }

    /// Ends an episode: the previous action earned `reward` and ended it.
    pub fn end_episode(&mut self, reward: f64) {
        if let Some((ps, pa)) = self.last.take() {
            self.q.update(ps, pa, reward, None);
        }
    }

    /// The greedy action in cell `s`.
    pub fn greedy(&self, s: usize) -> usize {
        (0..self.actions).fold(0, |best, a| {
            if self.q.q(s, a) > self.q.q(s, best) {
                a
            } else {
                best
            }
        })
    }

    /// The grid cell of a sensation (shifted).
    pub fn cell_of(&mut self, sensation: &[f64]) -> usize {
        self.cell(sensation)
    }

    /// Bytes of its state: the table, the grid's bounds, the shift.
    pub fn bytes(&self) -> usize {
        self.q.bytes() + (3 * self.grid.dims() + self.scratch.len()) * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Sutton & Barto 2018, Example 6.6 (cliff walking): a 4 × 12 grid, start at the
    /// bottom left, goal at the bottom right, −1 a step, −100 and back to the start on
    /// the cliff between them. Q-learning with ε = 0.1, α = 0.5 learns the optimal path
    /// along the cliff's edge: 13 steps.
    #[test]
    fn learns_the_optimal_path_of_cliff_walking() {
        let grid = Grid::new(vec![0.0, 0.0], vec![12.0, 4.0], 12).unwrap();
        // 12 bins in each of x and y; y uses 4 of them (rows 0–3 at 0.5 … 3.5 × 4/12).
        let cell_y = |row: i32| (row as f64 + 0.5) / 3.0;
        let mut c = QControl::new(grid, vec![0.0, 0.0], 4, 0.5, 1.0, 0.1).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        let mut uniform = move || rng.random::<f64>();
        let moves = [(0, 1), (0, -1), (1, 0), (-1, 0)];
        for _ in 0..500 {
            let (mut x, mut y) = (0i32, 0i32);
            let mut reward = 0.0;
            loop {
                let a = c.act(&[x as f64 + 0.5, cell_y(y)], reward, &mut uniform);
                x = (x + moves[a].0).clamp(0, 11);
                y = (y + moves[a].1).clamp(0, 3);
                reward = -1.0;
                if y == 0 && (1..11).contains(&x) {
                    reward = -100.0;
                    x = 0;
                }
                if y == 0 && x == 11 {
                    c.end_episode(reward);
                    break;
                }
            }
        }
        // The greedy path from the start.
        let (mut x, mut y, mut steps) = (0i32, 0i32, 0);
        while !(y == 0 && x == 11) && steps < 100 {
            let s = c.cell_of(&[x as f64 + 0.5, cell_y(y)]);
            let a = c.greedy(s);
            x = (x + moves[a].0).clamp(0, 11);
            y = (y + moves[a].1).clamp(0, 3);
            assert!(!(y == 0 && (1..11).contains(&x)), "fell off the cliff");
            steps += 1;
        }
        assert_eq!(steps, 13);
    }
}
