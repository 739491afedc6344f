//! Gymnasium's Pendulum-v1 under a seeded swing-up policy.
//!
//! Dynamics, reward and resets are Gymnasium's
//! (<https://gymnasium.farama.org/environments/classic_control/pendulum/>, source
//! `gymnasium/envs/classic_control/pendulum.py`): a rod of mass m and length l, θ = 0
//! upright, torque u clipped to ±`max_torque`,
//!
//! - reward r = −(θ_norm² + 0.1·θ̇² + 0.001·u²), θ_norm = θ wrapped into [−π, π), of the
//!   state *before* the step (Gymnasium computes the cost first);
//! - θ̇' = clip(θ̇ + (3g/(2l)·sin θ + 3/(m·l²)·u)·dt, ±`max_speed`), θ' = θ + θ̇'·dt
//!   (semi-implicit Euler);
//! - observation (cos θ', sin θ', θ̇'); episodes of 200 steps, each starting from θ uniform
//!   in [−π, π) and θ̇ uniform in [−1, 1).
//!
//! Gymnasium rounds its observations to f32; here every number stays f64. A row is what one
//! call of Gymnasium's `step` returns: the observation after the step and the reward of the
//! step.

use crate::error::{bad, ParamError};
use crate::log::{non_negative, positive, time_of, uniform, RewardedState, Row};
use crate::normal::standard_normal;
use core::f64::consts::{PI, TAU};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The pendulum and its behaviour policy. Physical defaults are Pendulum-v1's; the policy,
/// which Gymnasium leaves to the user, pumps energy towards a target drawn per episode and,
/// in some episodes, balances once near upright, with random torque added throughout: it
/// swings at every amplitude, goes over the top, and now and then stays upright.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PendulumParams {
    /// Gravity, m/s². Default 10 (Gymnasium's `g`). Finite, > 0.
    pub g: f64,
    /// Mass, kg. Default 1. Finite, > 0.
    pub m: f64,
    /// Length, m. Default 1. Finite, > 0.
    pub l: f64,
    /// Time step, s. Default 0.05. Finite, > 0.
    pub dt: f64,
    /// Largest angular speed, rad/s. Default 8. Finite, > 0.
    pub max_speed: f64,
    /// Largest torque, N·m. Default 2. Finite, > 0.
    pub max_torque: f64,
    /// Steps of an episode (Gymnasium's time limit). Default 200. At least 1.
    pub episode_steps: u64,
    /// Range of the per-episode target energy E* of the swing-up, with
    /// E = θ̇²/2 − (3g/(2l))·(1 − cos θ) (0 upright at rest, −3g/l = −30 hanging at rest;
    /// in (rad/s)²). Default (−12, 2): from swings that turn back 78° from upright to going
    /// over the top at 2 rad/s. Finite, low ≤ high.
    pub target_energy: (f64, f64),
    /// Gain of the energy pump: u = gain·(E* − E)·θ̇, N·m per (rad/s)³. Default 0.2: the
    /// torque saturates while the energy is far from its target. Finite, ≥ 0.
    pub pump_gain: f64,
    /// Probability that an episode balances once near upright. Default 0.5. In [0, 1].
    pub balance_probability: f64,
    /// Angle from upright, rad, inside which a balancing episode balances. Default 0.4.
    /// Finite, > 0.
    pub catch_angle: f64,
    /// Proportional and derivative gains of the balance: u = −(kp·θ_norm + kd·θ̇).
    /// Default (10, 2). Finite, ≥ 0.
    pub balance_gains: (f64, f64),
    /// Standard deviation of the random torque added to every action, N·m. Default 0.5.
    /// Finite, ≥ 0.
    pub torque_noise: f64,
}

impl Default for PendulumParams {
    fn default() -> Self {
        PendulumParams {
            g: 10.0,
            m: 1.0,
            l: 1.0,
            dt: 0.05,
            max_speed: 8.0,
            max_torque: 2.0,
            episode_steps: 200,
            target_energy: (-12.0, 2.0),
            pump_gain: 0.2,
            balance_probability: 0.5,
            catch_angle: 0.4,
            balance_gains: (10.0, 2.0),
            torque_noise: 0.5,
        }
    }
}

impl PendulumParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("g", self.g),
            ("m", self.m),
            ("l", self.l),
            ("dt", self.dt),
            ("max_speed", self.max_speed),
            ("max_torque", self.max_torque),
            ("catch_angle", self.catch_angle),
        ] {
            if !positive(v) {
                return Err(bad(name, v, "a finite number > 0"));
            }
        }
        if self.episode_steps < 1 {
            return Err(bad("episode_steps", self.episode_steps, "at least 1"));
        }
        let (lo, hi) = self.target_energy;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(
                "target_energy",
                self.target_energy,
                "two finite numbers, low ≤ high",
            ));
        }
        if !non_negative(self.pump_gain) {
            return Err(bad("pump_gain", self.pump_gain, "a finite number ≥ 0"));
        }
        if !(0.0..=1.0).contains(&self.balance_probability) {
            return Err(bad(
                "balance_probability",
                self.balance_probability,
                "a probability in [0, 1]",
            ));
        }
        let (kp, kd) = self.balance_gains;
        if !(non_negative(kp) && non_negative(kd)) {
            return Err(bad(
                "balance_gains",
                self.balance_gains,
                "two finite numbers ≥ 0",
            ));
        }
        if !non_negative(self.torque_noise) {
            return Err(bad(
                "torque_noise",
                self.torque_noise,
                "a finite standard deviation ≥ 0",
            ));
        }
        Ok(())
    }

    /// One Gymnasium step from (θ, θ̇) under torque `u` (clipped first): the next (θ, θ̇)
    /// and the reward, that of (θ, θ̇, u clipped).
    pub fn step(&self, theta: f64, theta_dot: f64, u: f64) -> (f64, f64, f64) {
        let u = u.clamp(-self.max_torque, self.max_torque);
        let th = angle_normalize(theta);
        let reward = -(th * th + 0.1 * theta_dot * theta_dot + 0.001 * (u * u));
        let (g, m, l, dt) = (self.g, self.m, self.l, self.dt);
        let accel = 3.0 * g / (2.0 * l) * libm::sin(theta) + 3.0 / (m * l * l) * u;
        let new_theta_dot = (theta_dot + accel * dt).clamp(-self.max_speed, self.max_speed);
        (theta + new_theta_dot * dt, new_theta_dot, reward)
    }

    /// The swing-up's energy of (θ, θ̇), per unit of the rod's inertia: θ̇²/2 −
    /// (3g/(2l))·(1 − cos θ). Conserved without torque; the torque changes it at the rate
    /// 3u·θ̇/(m·l²).
    pub fn energy(&self, theta: f64, theta_dot: f64) -> f64 {
        0.5 * theta_dot * theta_dot - 3.0 * self.g / (2.0 * self.l) * (1.0 - libm::cos(theta))
    }

    /// Where the reward is highest: upright at rest, (cos θ, sin θ, θ̇) = (1, 0, 0), where
    /// it is 0 (with no torque).
    pub fn rewarded_state(&self) -> RewardedState<3> {
        RewardedState::point([1.0, 0.0, 0.0], 0.0)
    }
}

/// θ wrapped into [−π, π), as Gymnasium's `angle_normalize`: ((θ + π) mod 2π) − π, with
/// Python's floored modulo.
pub fn angle_normalize(theta: f64) -> f64 {
    (theta + PI).rem_euclid(TAU) - PI
}

/// The pendulum under its behaviour policy: an endless iterator of [`Row`]s of
/// (cos θ, sin θ, θ̇), reproducible from its seed. Time is in seconds.
#[derive(Clone, Debug)]
pub struct Pendulum {
    params: PendulumParams,
    rng: Pcg64,
    n: u64,
    episode: u64,
    steps_in_episode: u64,
    theta: f64,
    theta_dot: f64,
    target_energy: f64,
    balance: bool,
}

impl Pendulum {
    /// The sensation columns, in the order of [`Row::sensation`].
    pub const COLUMNS: [&'static str; 3] = ["cos_theta", "sin_theta", "theta_dot"];

    /// A pendulum with these parameters and this seed.
    pub fn new(params: PendulumParams, seed: u64) -> Result<Pendulum, ParamError> {
        params.validate()?;
        let mut p = Pendulum {
            params,
            rng: Pcg64::seed_from_u64(seed),
            n: 0,
            episode: 0,
            steps_in_episode: 0,
            theta: 0.0,
            theta_dot: 0.0,
            target_energy: 0.0,
            balance: false,
        };
        p.reset();
        Ok(p)
    }

    /// The parameters.
    pub fn params(&self) -> &PendulumParams {
        &self.params
    }

    /// The state (θ, θ̇) after the last row.
    pub fn state(&self) -> (f64, f64) {
        (self.theta, self.theta_dot)
    }

    /// Gymnasium's reset, then the policy's draws for the episode.
    fn reset(&mut self) {
        self.theta = uniform(&mut self.rng, -PI, PI);
        self.theta_dot = uniform(&mut self.rng, -1.0, 1.0);
        let (lo, hi) = self.params.target_energy;
        self.target_energy = uniform(&mut self.rng, lo, hi);
        self.balance = self.rng.random::<f64>() < self.params.balance_probability;
        self.steps_in_episode = 0;
    }

    /// The behaviour policy's torque (before Gymnasium clips it).
    fn action(&mut self) -> f64 {
        let p = &self.params;
        let th = angle_normalize(self.theta);
        let u = if self.balance && th.abs() < p.catch_angle {
            let (kp, kd) = p.balance_gains;
            -(kp * th + kd * self.theta_dot)
        } else {
            // dE/dt = 3u·θ̇/(m·l²): a torque of the sign of (E* − E)·θ̇ moves E towards E*.
            p.pump_gain
                * (self.target_energy - p.energy(self.theta, self.theta_dot))
                * self.theta_dot
        };
        u + p.torque_noise * standard_normal(&mut self.rng)
    }
}

impl Iterator for Pendulum {
    type Item = Row<3>;

    fn next(&mut self) -> Option<Row<3>> {
        if self.steps_in_episode == self.params.episode_steps {
            self.reset();
            self.episode += 1;
        }
        let u = self.action();
        let (theta, theta_dot, reward) = self.params.step(self.theta, self.theta_dot, u);
        (self.theta, self.theta_dot) = (theta, theta_dot);
        let row = Row {
            t: time_of(self.n, self.params.dt),
            sensation: [libm::cos(theta), libm::sin(theta), theta_dot],
            reward,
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

    /// Gymnasium's formulas by hand, g = 10, m = l = 1, dt = 0.05.
    #[test]
    fn a_step_is_gymnasiums() {
        let p = PendulumParams::default();
        // Horizontal at rest, u = 1: θ̈ = 15·1 + 3·1 = 18, θ̇' = 0.9, θ' = π/2 + 0.045;
        // r = −((π/2)² + 0 + 0.001).
        let (th, thd, r) = p.step(PI / 2.0, 0.0, 1.0);
        assert!(close(thd, 0.9), "{thd}");
        assert!(close(th, PI / 2.0 + 0.045), "{th}");
        assert!(close(r, -(PI * PI / 4.0 + 0.001)), "{r}");
        // Upright at rest, no torque: nothing moves, the best reward.
        assert_eq!(p.step(0.0, 0.0, 0.0), (0.0, 0.0, -0.0));
        // A torque of 5 is clipped to 2, in the dynamics and in the cost: from hanging
        // (θ = π, sin θ ≈ 1.2e-16) θ̈ ≈ 6, θ̇' ≈ 0.3; r = −(π² + 0.1·0.25 + 0.001·4) (θ = π
        // wraps to −π).
        let (th, thd, r) = p.step(PI, 0.5, 5.0);
        assert!(
            close(thd, 0.5 + 0.05 * (15.0 * libm::sin(PI) + 6.0)),
            "{thd}"
        );
        assert!(close(th, PI + thd * 0.05));
        assert!(close(r, -(PI * PI + 0.025 + 0.004)), "{r}");
        // The speed is clipped to 8 before θ moves: 7.9 + (15 + 6)·0.05 = 8.95 → 8.
        let (th, thd, _) = p.step(PI / 2.0, 7.9, 2.0);
        assert_eq!(thd, 8.0);
        assert!(close(th, PI / 2.0 + 0.4));
        let (_, thd, _) = p.step(-PI / 2.0, -7.9, -2.0);
        assert_eq!(thd, -8.0);
        // The cost takes θ wrapped: 3π/2 is −π/2 from upright.
        let (_, _, r) = p.step(3.0 * PI / 2.0, 1.0, 0.0);
        assert!(close(r, -(PI * PI / 4.0 + 0.1)), "{r}");
        // The worst reward Gymnasium documents: −(π² + 0.1·8² + 0.001·2²) = −16.2736044.
        let (_, _, r) = p.step(-PI, 8.0, 2.0);
        assert!((r + 16.2736044).abs() < 1e-7, "{r}");
    }

    #[test]
    fn angles_wrap_as_python() {
        assert_eq!(angle_normalize(0.0), 0.0);
        assert!(close(angle_normalize(3.0 * PI / 2.0), -PI / 2.0));
        assert!(close(angle_normalize(-3.0 * PI / 2.0), PI / 2.0));
        assert!(close(angle_normalize(PI), -PI), "π wraps to −π");
        assert!(close(angle_normalize(7.0), 7.0 - TAU));
    }

    #[test]
    fn energy_is_conserved_without_torque_and_pumped_with_it() {
        let p = PendulumParams::default();
        assert_eq!(p.energy(0.0, 0.0), 0.0);
        assert!(close(p.energy(PI, 0.0), -30.0));
        // A small-step free swing keeps its energy (to the integrator's error).
        let fine = PendulumParams {
            dt: 1e-4,
            ..p.clone()
        };
        let (mut th, mut thd) = (2.0, 0.0);
        let e0 = fine.energy(th, thd);
        for _ in 0..20_000 {
            (th, thd, _) = fine.step(th, thd, 0.0);
        }
        assert!(
            (fine.energy(th, thd) - e0).abs() < 0.01,
            "{}",
            fine.energy(th, thd)
        );
    }

    #[test]
    fn episodes_last_200_steps_and_time_is_in_seconds() {
        let rows: Vec<Row<3>> = Pendulum::new(PendulumParams::default(), 1)
            .unwrap()
            .take(401)
            .collect();
        assert_eq!(rows[0].t, 0.0);
        assert_eq!(rows[3].t, 0.15);
        assert_eq!(rows[199].episode, 0);
        assert_eq!(rows[200].episode, 1);
        assert_eq!(rows[400].episode, 2);
        for r in &rows {
            let [c, s, thd] = r.sensation;
            assert!((c * c + s * s - 1.0).abs() < 1e-12);
            assert!(thd.abs() <= 8.0);
            assert!((-16.2736044..=0.0).contains(&r.reward), "{}", r.reward);
        }
    }

    /// The policy does what its docs say: it swings, goes over the top, and now and then
    /// stays near upright (|θ| < 0.2, |θ̇| < 1) for a while.
    #[test]
    fn the_policy_reaches_upright_now_and_then() {
        let p = PendulumParams::default();
        let rows: Vec<Row<3>> = Pendulum::new(p.clone(), 3).unwrap().take(20_000).collect();
        let near = |r: &Row<3>| {
            let th = libm::atan2(r.sensation[1], r.sensation[0]);
            th.abs() < 0.2 && r.sensation[2].abs() < 1.0
        };
        let upright = rows.iter().filter(|r| near(r)).count();
        let episodes_upright = (0..100)
            .filter(|&e| rows.iter().any(|r| r.episode == e && near(r)))
            .count();
        assert!(
            (1000..8000).contains(&upright),
            "rows near upright: {upright} of 20000"
        );
        assert!(
            (10..60).contains(&episodes_upright),
            "episodes that reach upright: {episodes_upright} of 100"
        );
        let hanging = rows.iter().filter(|r| r.sensation[0] < -0.9).count();
        assert!(hanging > 1000, "rows near hanging: {hanging}");
    }

    #[test]
    fn same_seed_same_log_other_seed_other_log() {
        let run = |seed| {
            Pendulum::new(PendulumParams::default(), seed)
                .unwrap()
                .take(500)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn value_stability() {
        let rows = Pendulum::new(PendulumParams::default(), 42)
            .unwrap()
            .take(2000);
        let fingerprint = crate::log::fingerprint(rows);
        assert_eq!(fingerprint, PINNED);
    }
    /// 2000 rows of seed 42, as first recorded: a change of any bit of any row changes it.
    const PINNED: u64 = 0x75b2_555a_ffb1_4efc;

    #[test]
    fn invalid_parameters_are_named() {
        let e = |p: PendulumParams| p.validate().unwrap_err();
        let d = PendulumParams::default;
        assert_eq!(e(PendulumParams { g: 0.0, ..d() }).name, "g");
        assert_eq!(
            e(PendulumParams {
                dt: f64::NAN,
                ..d()
            })
            .name,
            "dt"
        );
        assert_eq!(
            e(PendulumParams {
                episode_steps: 0,
                ..d()
            })
            .name,
            "episode_steps"
        );
        assert_eq!(
            e(PendulumParams {
                balance_probability: 1.5,
                ..d()
            })
            .to_string(),
            "invalid balance_probability = 1.5: expected a probability in [0, 1]"
        );
        assert_eq!(
            e(PendulumParams {
                target_energy: (2.0, -12.0),
                ..d()
            })
            .to_string(),
            "invalid target_energy = 2,-12: expected two finite numbers, low ≤ high"
        );
        assert_eq!(
            e(PendulumParams {
                torque_noise: -1.0,
                ..d()
            })
            .name,
            "torque_noise"
        );
        assert!(Pendulum::new(PendulumParams { m: -1.0, ..d() }, 1).is_err());
    }
}
