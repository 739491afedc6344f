//! Gymnasium's MountainCarContinuous-v0 under a seeded, noisy energy-pumping policy.
//!
//! Dynamics, reward and resets are Gymnasium's
//! (<https://gymnasium.farama.org/environments/classic_control/mountain_car_continuous/>,
//! source `gymnasium/envs/classic_control/continuous_mountain_car.py`), with the force u
//! clipped to [−1, 1]:
//!
//! - v' = clip(v + 0.0015·u − 0.0025·cos(3x), ±0.07), x' = clip(x + v', [−1.2, 0.6]), and
//!   v' = 0 if x' = −1.2 with v' < 0 (an inelastic wall on the left);
//! - the episode ends on reaching x' ≥ 0.45 with v' ≥ 0, or after 999 steps;
//! - reward +100 on the step that reaches the goal, minus 0.1·u² on every step;
//! - each episode starts at x uniform in [−0.6, −0.4), at rest.
//!
//! Gymnasium stores its state as f32 after each step; here it stays f64. A row is what one
//! call of Gymnasium's `step` returns: the observation after the step and the reward of the
//! step, so the row that carries the +100 is the first one at the goal. The model has no
//! clock: time is in steps.

use crate::error::{bad, ParamError};
use crate::log::{non_negative, positive, time_of, uniform, RewardedState, Row};
use crate::normal::standard_normal;
use rand::SeedableRng;
use rand_pcg::Pcg64;

/// The car and its behaviour policy. Physical defaults are MountainCarContinuous-v0's; the
/// policy, which Gymnasium leaves to the user, pushes in the direction of the velocity
/// (which pumps energy into the swing) with a strength drawn per episode, plus noise: it
/// reaches the goal in most episodes, at different speeds, after different numbers of
/// swings.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MountainCarParams {
    /// Velocity gained per step per unit of force. Default 0.0015. Finite, > 0.
    pub power: f64,
    /// The hill's pull: the velocity changes by −gravity·cos(3x) each step. Default 0.0025.
    /// Finite, > 0.
    pub gravity: f64,
    /// Positions, `(min, max)`. Default (−1.2, 0.6). Finite, min < max.
    pub position_range: (f64, f64),
    /// Largest speed. Default 0.07. Finite, > 0.
    pub max_speed: f64,
    /// The goal: the episode ends at x ≥ `goal_position` with v ≥ `goal_velocity`.
    /// Default 0.45, inside `position_range`.
    pub goal_position: f64,
    /// Default 0. Finite, within ±`max_speed`.
    pub goal_velocity: f64,
    /// Reward for reaching the goal. Default 100. Finite.
    pub goal_reward: f64,
    /// Cost of a force u: `action_cost`·u² per step. Default 0.1. Finite, ≥ 0.
    pub action_cost: f64,
    /// Steps before an episode is cut (Gymnasium's time limit). Default 999. At least 1.
    pub episode_steps: u64,
    /// Range of the start position, `(low, high)`. Default (−0.6, −0.4), inside
    /// `position_range`.
    pub start_range: (f64, f64),
    /// Range of the per-episode strength a of the push, u = a·sign(v) + noise. Default
    /// (0.2, 1). In [0, 1], low ≤ high.
    pub push: (f64, f64),
    /// Standard deviation of the noise added to the force (before clipping). Default 0.5.
    /// Finite, ≥ 0.
    pub force_noise: f64,
}

impl Default for MountainCarParams {
    fn default() -> Self {
        MountainCarParams {
            power: 0.0015,
            gravity: 0.0025,
            position_range: (-1.2, 0.6),
            max_speed: 0.07,
            goal_position: 0.45,
            goal_velocity: 0.0,
            goal_reward: 100.0,
            action_cost: 0.1,
            episode_steps: 999,
            start_range: (-0.6, -0.4),
            push: (0.0, 1.0),
            force_noise: 0.5,
        }
    }
}

/// What one step of the car gives: the new state, the reward and whether it reached the
/// goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarStep {
    /// Position after the step.
    pub position: f64,
    /// Velocity after the step.
    pub velocity: f64,
    /// The step's reward.
    pub reward: f64,
    /// Whether the goal was reached (the episode ends).
    pub terminated: bool,
}

impl MountainCarParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("power", self.power),
            ("gravity", self.gravity),
            ("max_speed", self.max_speed),
        ] {
            if !positive(v) {
                return Err(bad(name, v, "a finite number > 0"));
            }
        }
        let (lo, hi) = self.position_range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(bad(
                "position_range",
                self.position_range,
                "two finite numbers, min < max",
            ));
        }
        if !(lo <= self.goal_position && self.goal_position <= hi) {
            return Err(bad(
                "goal_position",
                self.goal_position,
                format!("a position in [{lo}, {hi}]"),
            ));
        }
        if !(-self.max_speed..=self.max_speed).contains(&self.goal_velocity) {
            return Err(bad(
                "goal_velocity",
                self.goal_velocity,
                format!("a velocity in [−{0}, {0}]", self.max_speed),
            ));
        }
        if !self.goal_reward.is_finite() {
            return Err(bad("goal_reward", self.goal_reward, "a finite number"));
        }
        if !non_negative(self.action_cost) {
            return Err(bad("action_cost", self.action_cost, "a finite number ≥ 0"));
        }
        if self.episode_steps < 1 {
            return Err(bad("episode_steps", self.episode_steps, "at least 1"));
        }
        let (s0, s1) = self.start_range;
        if !(lo <= s0 && s0 <= s1 && s1 <= hi) {
            return Err(bad(
                "start_range",
                self.start_range,
                format!("low ≤ high, both in [{lo}, {hi}]"),
            ));
        }
        let (a0, a1) = self.push;
        if !(0.0 <= a0 && a0 <= a1 && a1 <= 1.0) {
            return Err(bad("push", self.push, "low ≤ high, both in [0, 1]"));
        }
        if !non_negative(self.force_noise) {
            return Err(bad(
                "force_noise",
                self.force_noise,
                "a finite standard deviation ≥ 0",
            ));
        }
        Ok(())
    }

    /// One Gymnasium step from (x, v) under action `u`: the force is `u` clipped to
    /// [−1, 1], the cost is of `u` as given (as Gymnasium's; the policy here acts inside
    /// [−1, 1]).
    pub fn step(&self, position: f64, velocity: f64, u: f64) -> CarStep {
        let force = u.clamp(-1.0, 1.0);
        let (lo, hi) = self.position_range;
        let mut v = velocity + force * self.power - self.gravity * libm::cos(3.0 * position);
        v = v.clamp(-self.max_speed, self.max_speed);
        let x = (position + v).clamp(lo, hi);
        if x == lo && v < 0.0 {
            v = 0.0;
        }
        let terminated = x >= self.goal_position && v >= self.goal_velocity;
        let reward = if terminated { self.goal_reward } else { 0.0 } - self.action_cost * (u * u);
        CarStep {
            position: x,
            velocity: v,
            reward,
            terminated,
        }
    }

    /// Where the reward is: the goal, x in [`goal_position`, max position] with v in
    /// [`goal_velocity`, `max_speed`], where the step pays `goal_reward` (less the force's
    /// cost).
    ///
    /// [`goal_position`]: Self::goal_position
    /// [`goal_velocity`]: Self::goal_velocity
    /// [`max_speed`]: Self::max_speed
    pub fn rewarded_state(&self) -> RewardedState<2> {
        RewardedState {
            low: [self.goal_position, self.goal_velocity],
            high: [self.position_range.1, self.max_speed],
            reward: self.goal_reward,
        }
    }
}

/// The car under its behaviour policy: an endless iterator of [`Row`]s of (position,
/// velocity), reproducible from its seed. Time is in steps.
#[derive(Clone, Debug)]
pub struct MountainCar {
    params: MountainCarParams,
    rng: Pcg64,
    n: u64,
    episode: u64,
    steps_in_episode: u64,
    done: bool,
    position: f64,
    velocity: f64,
    push: f64,
}

impl MountainCar {
    /// The sensation columns, in the order of [`Row::sensation`].
    pub const COLUMNS: [&'static str; 2] = ["position", "velocity"];

    /// A car with these parameters and this seed.
    pub fn new(params: MountainCarParams, seed: u64) -> Result<MountainCar, ParamError> {
        params.validate()?;
        let mut car = MountainCar {
            params,
            rng: Pcg64::seed_from_u64(seed),
            n: 0,
            episode: 0,
            steps_in_episode: 0,
            done: false,
            position: 0.0,
            velocity: 0.0,
            push: 0.0,
        };
        car.reset();
        Ok(car)
    }

    /// The parameters.
    pub fn params(&self) -> &MountainCarParams {
        &self.params
    }

    /// The state (x, v) after the last row.
    pub fn state(&self) -> (f64, f64) {
        (self.position, self.velocity)
    }

    /// Gymnasium's reset, then the policy's draw for the episode.
    fn reset(&mut self) {
        let (lo, hi) = self.params.start_range;
        self.position = uniform(&mut self.rng, lo, hi);
        self.velocity = 0.0;
        let (a0, a1) = self.params.push;
        self.push = uniform(&mut self.rng, a0, a1);
        self.steps_in_episode = 0;
        self.done = false;
    }
}

impl Iterator for MountainCar {
    type Item = Row<2>;

    fn next(&mut self) -> Option<Row<2>> {
        if self.done || self.steps_in_episode == self.params.episode_steps {
            self.reset();
            self.episode += 1;
        }
        // Pushing along the velocity does work on the car: its energy grows each swing. The
        // action is kept inside Gymnasium's action space, [−1, 1].
        let u = (self.push * self.velocity.signum()
            + self.params.force_noise * standard_normal(&mut self.rng))
        .clamp(-1.0, 1.0);
        let s = self.params.step(self.position, self.velocity, u);
        (self.position, self.velocity, self.done) = (s.position, s.velocity, s.terminated);
        let row = Row {
            t: time_of(self.n, 1.0),
            sensation: [s.position, s.velocity],
            reward: s.reward,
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
        (a - b).abs() <= 1e-15 * (1.0 + b.abs())
    }

    /// Gymnasium's formulas by hand.
    #[test]
    fn a_step_is_gymnasiums() {
        let p = MountainCarParams::default();
        // At the valley's floor of the force field (cos(3x) = 0 at x = −π/6) full force:
        // v' = 0.0015, x' = −π/6 + 0.0015, reward −0.1.
        let x0 = -core::f64::consts::PI / 6.0;
        let s = p.step(x0, 0.0, 1.0);
        assert!(close(s.velocity, 0.0015 - 0.0025 * libm::cos(3.0 * x0)));
        assert!((s.velocity - 0.0015).abs() < 1e-18);
        assert!(close(s.position, x0 + s.velocity));
        assert!(close(s.reward, -0.1));
        assert!(!s.terminated);
        // At x = 0, v = 0.01, u = −0.5: v' = 0.01 − 0.00075 − 0.0025 = 0.00675; reward
        // −0.1·0.25.
        let s = p.step(0.0, 0.01, -0.5);
        assert!(close(s.velocity, 0.00675), "{}", s.velocity);
        assert!(close(s.position, 0.00675));
        assert!(close(s.reward, -0.025));
        // The force is clipped to [−1, 1]; the cost is of the action as given.
        let (big, one) = (p.step(0.0, 0.01, 3.0), p.step(0.0, 0.01, 1.0));
        assert_eq!((big.position, big.velocity), (one.position, one.velocity));
        assert!(close(big.reward, -0.9) && close(one.reward, -0.1));
        // The speed is clipped to 0.07.
        assert_eq!(p.step(-0.5, 0.069, 1.0).velocity, 0.07);
        // The left wall is inelastic: x clipped to −1.2, v set to 0.
        let s = p.step(-1.19, -0.05, 0.0);
        assert_eq!((s.position, s.velocity), (-1.2, 0.0));
        // Reaching 0.45 with v ≥ 0: +100, minus the force's cost.
        let s = p.step(0.44, 0.03, 0.5);
        assert!(s.terminated && s.position >= 0.45);
        assert!(close(s.reward, 100.0 - 0.025));
        // Past the goal but moving back: no reward.
        assert!(!p.step(0.5, -0.06, -1.0).terminated);
        // The right end is clipped to 0.6.
        assert_eq!(p.step(0.58, 0.07, 1.0).position, 0.6);
    }

    #[test]
    fn the_rewarded_rows_are_at_the_goal_and_end_their_episode() {
        let p = MountainCarParams::default();
        let goal = p.rewarded_state();
        let rows: Vec<Row<2>> = MountainCar::new(p, 2).unwrap().take(50_000).collect();
        let rewarded: Vec<&Row<2>> = rows.iter().filter(|r| r.reward > 50.0).collect();
        assert!(!rewarded.is_empty());
        for w in rows.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            assert_eq!(goal.contains(&a.sensation), a.reward > 50.0, "{a:?}");
            if a.reward > 50.0 {
                assert_eq!(b.episode, a.episode + 1, "the goal ends the episode");
            }
            assert!(b.t > a.t);
        }
        assert!(rows.iter().all(|r| r.reward <= 100.0 && r.reward >= -0.1));
    }

    /// The policy reaches the goal in most episodes, not all, and in different times.
    #[test]
    fn the_policy_reaches_the_goal_in_most_episodes() {
        let rows: Vec<Row<2>> = MountainCar::new(MountainCarParams::default(), 1)
            .unwrap()
            .take(100_000)
            .collect();
        let episodes = rows.last().unwrap().episode; // complete ones
        let reached = rows.iter().filter(|r| r.reward > 50.0).count() as u64;
        assert!(
            reached * 10 >= episodes * 7 && reached < episodes,
            "{reached} of {episodes} episodes reach the goal"
        );
        let lengths: Vec<usize> = (0..episodes)
            .map(|e| rows.iter().filter(|r| r.episode == e).count())
            .collect();
        let (short, long) = (lengths.iter().min().unwrap(), lengths.iter().max().unwrap());
        assert!(*short < 200 && *long == 999, "{short}…{long}");
    }

    #[test]
    fn same_seed_same_log_other_seed_other_log() {
        let run = |seed| {
            MountainCar::new(MountainCarParams::default(), seed)
                .unwrap()
                .take(500)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn value_stability() {
        let rows = MountainCar::new(MountainCarParams::default(), 42)
            .unwrap()
            .take(2000);
        let fingerprint = crate::log::fingerprint(rows);
        assert_eq!(fingerprint, PINNED);
    }
    /// 2000 rows of seed 42, as first recorded: a change of any bit of any row changes it.
    const PINNED: u64 = 0xdc59_5913_d603_96f3;

    #[test]
    fn invalid_parameters_are_named() {
        let e = |p: MountainCarParams| p.validate().unwrap_err();
        let d = MountainCarParams::default;
        assert_eq!(e(MountainCarParams { power: 0.0, ..d() }).name, "power");
        assert_eq!(
            e(MountainCarParams {
                goal_position: 0.7,
                ..d()
            })
            .to_string(),
            "invalid goal_position = 0.7: expected a position in [-1.2, 0.6]"
        );
        assert_eq!(
            e(MountainCarParams {
                push: (0.5, 1.5),
                ..d()
            })
            .to_string(),
            "invalid push = 0.5,1.5: expected low ≤ high, both in [0, 1]"
        );
        assert_eq!(
            e(MountainCarParams {
                episode_steps: 0,
                ..d()
            })
            .name,
            "episode_steps"
        );
        assert_eq!(
            e(MountainCarParams {
                start_range: (-1.5, -0.4),
                ..d()
            })
            .name,
            "start_range"
        );
    }
}
