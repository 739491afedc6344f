//! Gymnasium's CartPole-v1 under a random policy: a reward of +1 on every step, the same
//! everywhere, so that there is nothing to learn from it.
//!
//! Dynamics, reward and resets are Gymnasium's
//! (<https://gymnasium.farama.org/environments/classic_control/cart_pole/>, source
//! `gymnasium/envs/classic_control/cartpole.py`, after Barto, Sutton & Anderson 1983 and
//! Florian 2005, <https://coneural.org/florian/papers/05_cart_pole.pdf>): a force of
//! ±`force_mag` on the cart, with `temp` = (F + m_p·l·θ̇²·sin θ)/(m_c + m_p),
//!
//! - θ̈ = (g·sin θ − cos θ·temp) / (l·(4/3 − m_p·cos²θ/(m_c + m_p))),
//! - ẍ = temp − m_p·l·θ̈·cos θ/(m_c + m_p),
//! - explicit Euler over τ = 0.02 s: x += τ·ẋ, ẋ += τ·ẍ, θ += τ·θ̇, θ̇ += τ·θ̈;
//! - the episode ends when |x| > 2.4 or |θ| > 12°, or after 500 steps; reward +1 on every
//!   step, the last included; each episode starts with the four state variables uniform in
//!   [−0.05, 0.05).
//!
//! Gymnasium's observations are f32; here they stay f64. A row is what one call of
//! Gymnasium's `step` returns: the state after the step and its reward, 1.

use crate::error::{bad, ParamError};
use crate::log::{positive, time_of, uniform, RewardedState, Row};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The cart, the pole and the random policy. Defaults are CartPole-v1's.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CartPoleParams {
    /// Gravity, m/s². Default 9.8. Finite, > 0.
    pub gravity: f64,
    /// Mass of the cart, kg. Default 1. Finite, > 0.
    pub mass_cart: f64,
    /// Mass of the pole, kg. Default 0.1. Finite, > 0.
    pub mass_pole: f64,
    /// Half the pole's length, m. Default 0.5. Finite, > 0.
    pub half_length: f64,
    /// Magnitude of the push, N. Default 10. Finite, > 0.
    pub force_mag: f64,
    /// Time step τ, s. Default 0.02. Finite, > 0.
    pub tau: f64,
    /// The episode fails past this angle, rad. Default 12° = 12·2π/360. Finite, > 0.
    pub theta_threshold: f64,
    /// The episode fails past this position, m. Default 2.4. Finite, > 0.
    pub x_threshold: f64,
    /// Steps before an episode is cut (CartPole-v1's time limit). Default 500. At least 1.
    pub episode_steps: u64,
    /// Reward of every step. Default 1. Finite.
    pub reward: f64,
    /// Probability that the random policy pushes right. Default 0.5. In [0, 1].
    pub push_right_probability: f64,
}

impl Default for CartPoleParams {
    fn default() -> Self {
        CartPoleParams {
            gravity: 9.8,
            mass_cart: 1.0,
            mass_pole: 0.1,
            half_length: 0.5,
            force_mag: 10.0,
            tau: 0.02,
            theta_threshold: 12.0 * 2.0 * core::f64::consts::PI / 360.0,
            x_threshold: 2.4,
            episode_steps: 500,
            reward: 1.0,
            push_right_probability: 0.5,
        }
    }
}

impl CartPoleParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("gravity", self.gravity),
            ("mass_cart", self.mass_cart),
            ("mass_pole", self.mass_pole),
            ("half_length", self.half_length),
            ("force_mag", self.force_mag),
            ("tau", self.tau),
            ("theta_threshold", self.theta_threshold),
            ("x_threshold", self.x_threshold),
        ] {
            if !positive(v) {
                return Err(bad(name, v, "a finite number > 0"));
            }
        }
        if self.episode_steps < 1 {
            return Err(bad("episode_steps", self.episode_steps, "at least 1"));
        }
        if !self.reward.is_finite() {
            return Err(bad("reward", self.reward, "a finite number"));
        }
        if !(0.0..=1.0).contains(&self.push_right_probability) {
            return Err(bad(
                "push_right_probability",
                self.push_right_probability,
                "a probability in [0, 1]",
            ));
        }
        Ok(())
    }

    /// One Gymnasium step of the state (x, ẋ, θ, θ̇), pushing right or left: the next state
    /// and whether the episode failed.
    pub fn step(&self, state: [f64; 4], push_right: bool) -> ([f64; 4], bool) {
        let [x, x_dot, theta, theta_dot] = state;
        let force = if push_right {
            self.force_mag
        } else {
            -self.force_mag
        };
        let (cos, sin) = (libm::cos(theta), libm::sin(theta));
        let total_mass = self.mass_pole + self.mass_cart;
        let polemass_length = self.mass_pole * self.half_length;
        let temp = (force + polemass_length * theta_dot * theta_dot * sin) / total_mass;
        let theta_acc = (self.gravity * sin - cos * temp)
            / (self.half_length * (4.0 / 3.0 - self.mass_pole * cos * cos / total_mass));
        let x_acc = temp - polemass_length * theta_acc * cos / total_mass;
        let next = [
            x + self.tau * x_dot,
            x_dot + self.tau * x_acc,
            theta + self.tau * theta_dot,
            theta_dot + self.tau * theta_acc,
        ];
        let failed = next[0] < -self.x_threshold
            || next[0] > self.x_threshold
            || next[2] < -self.theta_threshold
            || next[2] > self.theta_threshold;
        (next, failed)
    }

    /// `None`: every step pays the same `reward`, so no state is rewarded more than
    /// another, and a learner of where the rewards are has nothing to find.
    pub fn rewarded_state(&self) -> Option<RewardedState<4>> {
        None
    }
}

/// The cart-pole under the random policy: an endless iterator of [`Row`]s of (x, ẋ, θ, θ̇),
/// reproducible from its seed. Time is in seconds.
#[derive(Clone, Debug)]
pub struct CartPole {
    params: CartPoleParams,
    rng: Pcg64,
    n: u64,
    episode: u64,
    steps_in_episode: u64,
    done: bool,
    state: [f64; 4],
}

impl CartPole {
    /// The sensation columns, in the order of [`Row::sensation`].
    pub const COLUMNS: [&'static str; 4] = [
        "cart_position",
        "cart_velocity",
        "pole_angle",
        "pole_angular_velocity",
    ];

    /// A cart-pole with these parameters and this seed.
    pub fn new(params: CartPoleParams, seed: u64) -> Result<CartPole, ParamError> {
        params.validate()?;
        let mut c = CartPole {
            params,
            rng: Pcg64::seed_from_u64(seed),
            n: 0,
            episode: 0,
            steps_in_episode: 0,
            done: false,
            state: [0.0; 4],
        };
        c.reset();
        Ok(c)
    }

    /// The parameters.
    pub fn params(&self) -> &CartPoleParams {
        &self.params
    }

    /// The state (x, ẋ, θ, θ̇) after the last row.
    pub fn state(&self) -> [f64; 4] {
        self.state
    }

    /// Gymnasium's reset.
    fn reset(&mut self) {
        for v in self.state.iter_mut() {
            *v = uniform(&mut self.rng, -0.05, 0.05);
        }
        self.steps_in_episode = 0;
        self.done = false;
    }
}

impl Iterator for CartPole {
    type Item = Row<4>;

    fn next(&mut self) -> Option<Row<4>> {
        if self.done || self.steps_in_episode == self.params.episode_steps {
            self.reset();
            self.episode += 1;
        }
        let push_right = self.rng.random::<f64>() < self.params.push_right_probability;
        (self.state, self.done) = self.params.step(self.state, push_right);
        let row = Row {
            t: time_of(self.n, self.params.tau),
            sensation: self.state,
            reward: self.params.reward,
            episode: self.episode,
        };
        self.n += 1;
        self.steps_in_episode += 1;
        Some(row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    /// Gymnasium's formulas by hand, from rest upright.
    #[test]
    fn a_step_is_gymnasiums() {
        let p = CartPoleParams::default();
        // temp = 10/1.1; θ̈ = −temp/(0.5·(4/3 − 0.1/1.1)); ẍ = temp − 0.05·θ̈/1.1.
        let temp: f64 = 10.0 / 1.1;
        let theta_acc = -temp / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        let x_acc = temp - 0.05 * theta_acc / 1.1;
        assert!((theta_acc + 14.634146).abs() < 1e-6 && (x_acc - 9.756098).abs() < 1e-6);
        let (s, failed) = p.step([0.0; 4], true);
        assert!(!failed);
        // Euler: positions move by the old velocities (0), velocities by τ·acceleration.
        assert_eq!((s[0], s[2]), (0.0, 0.0));
        assert!(
            close(s[1], 0.02 * x_acc) && close(s[3], 0.02 * theta_acc),
            "{s:?}"
        );
        // Pushing left mirrors it.
        let (m, _) = p.step([0.0; 4], false);
        assert_eq!(m, [-0.0, -s[1], -0.0, -s[3]]);
        // Tilted 0.1 rad, moving: by hand with sin/cos of 0.1.
        let (th, thd, xd) = (0.1_f64, 0.5_f64, -0.2_f64);
        let temp = (-10.0 + 0.05 * thd * thd * th.sin()) / 1.1;
        let theta_acc =
            (9.8 * th.sin() - th.cos() * temp) / (0.5 * (4.0 / 3.0 - 0.1 * th.cos().powi(2) / 1.1));
        let x_acc = temp - 0.05 * theta_acc * th.cos() / 1.1;
        let (s, _) = p.step([1.0, xd, th, thd], false);
        assert!(close(s[0], 1.0 + 0.02 * xd));
        assert!(close(s[1], xd + 0.02 * x_acc));
        assert!(close(s[2], th + 0.02 * thd));
        assert!(close(s[3], thd + 0.02 * theta_acc));
    }

    #[test]
    fn it_fails_past_the_thresholds() {
        let p = CartPoleParams::default();
        assert!(p.step([2.39, 1.0, 0.0, 0.0], true).1, "x 2.39 + 0.02 > 2.4");
        assert!(!p.step([2.3, 1.0, 0.0, 0.0], true).1);
        assert!(
            p.step([0.0, 0.0, 0.2, 1.0], true).1,
            "θ 0.22 > 12° = 0.2094"
        );
        assert!(p.step([0.0, 0.0, -0.2, -1.0], true).1);
    }

    /// The reward is the same on every row; the random policy fails in tens of steps;
    /// each failure starts a new episode.
    #[test]
    fn every_row_pays_one_and_failures_reset() {
        let p = CartPoleParams::default();
        let rows: Vec<Row<4>> = CartPole::new(p.clone(), 1).unwrap().take(10_000).collect();
        assert!(rows.iter().all(|r| r.reward == 1.0));
        let episodes = rows.last().unwrap().episode;
        let mean = 10_000.0 / episodes as f64;
        assert!((12.0..40.0).contains(&mean), "mean episode {mean} steps");
        for w in rows.windows(2) {
            let failed =
                w[0].sensation[0].abs() > 2.4 || w[0].sensation[2].abs() > p.theta_threshold;
            assert_eq!(w[1].episode == w[0].episode + 1, failed, "{:?}", w[0]);
        }
        assert_eq!(rows[50].t, 1.0);
        assert!(p.rewarded_state().is_none());
    }

    #[test]
    fn same_seed_same_log_other_seed_other_log() {
        let run = |seed| {
            CartPole::new(CartPoleParams::default(), seed)
                .unwrap()
                .take(500)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn value_stability() {
        let rows = CartPole::new(CartPoleParams::default(), 42)
            .unwrap()
            .take(2000);
        let fingerprint = crate::log::fingerprint(rows);
        assert_eq!(fingerprint, PINNED);
    }
    /// 2000 rows of seed 42, as first recorded: a change of any bit of any row changes it.
    const PINNED: u64 = 0x8b2e_9415_bf72_ee95;

    #[test]
    fn invalid_parameters_are_named() {
        let e = |p: CartPoleParams| p.validate().unwrap_err();
        let d = CartPoleParams::default;
        assert_eq!(e(CartPoleParams { tau: 0.0, ..d() }).name, "tau");
        assert_eq!(
            e(CartPoleParams {
                reward: f64::NAN,
                ..d()
            })
            .name,
            "reward"
        );
        assert_eq!(
            e(CartPoleParams {
                push_right_probability: -0.1,
                ..d()
            })
            .to_string(),
            "invalid push_right_probability = -0.1: expected a probability in [0, 1]"
        );
        assert_eq!(
            e(CartPoleParams {
                episode_steps: 0,
                ..d()
            })
            .name,
            "episode_steps"
        );
    }
}
