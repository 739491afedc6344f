//! A furnace under a random firing schedule: sensations of order 10³ (kelvin), rewards of
//! order 10⁻² (issue 11's third scale).
//!
//! The furnace is one lumped heat capacity C behind a heater of power P·u (u ∈ [0, 1]) and a
//! loss h·(T − T_amb) to the room (Newton's law of cooling; e.g. Incropera & DeWitt,
//! *Fundamentals of Heat and Mass Transfer*, ch. 5, the lumped capacitance method):
//! C·dT/dt = P·u − h·(T − T_amb). With u held over a step dt it has the exact solution
//!
//! T' = T_eq + (T − T_eq)·e^{−dt/τ}, T_eq = T_amb + (P/h)·u, τ = C/h,
//!
//! so the parameters are the ambient temperature, the rise P/h at full power and the time
//! constant τ. A thermocouple reads T' with Gaussian noise.
//!
//! The reward is a quality score of the charge being fired: a Gaussian bump of height 0.02
//! and width 25 K around the target 1100 K, plus a little noise. The heater follows a random
//! schedule: a setting drawn uniformly in [0, 1] held for a random time, with jitter, so the
//! furnace heats and cools through the range 300–1500 K and crosses the target in about 9
//! firings in 10. Each episode is a firing of 3 hours from a cold furnace.

use crate::error::{bad, ParamError};
use crate::exp::exp;
use crate::log::{non_negative, positive, time_of, uniform, RewardedState, Row};
use crate::normal::standard_normal;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The furnace, its reward and its firing schedule.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FurnaceParams {
    /// Room temperature T_amb, K. Default 300. Finite, > 0.
    pub ambient: f64,
    /// Rise above ambient at full power in the steady state, P/h, K. Default 1200 (the
    /// furnace tops out at 1500 K). Finite, > 0.
    pub max_rise: f64,
    /// Time constant τ = C/h, s. Default 900 (15 minutes). Finite, > 0.
    pub time_constant: f64,
    /// Time step, s. Default 10. Finite, > 0.
    pub dt: f64,
    /// Temperature where the reward peaks, K. Default 1100. Finite.
    pub target: f64,
    /// Width (standard deviation) of the reward bump, K. Default 25. Finite, > 0.
    pub width: f64,
    /// Height of the reward bump. Default 0.02. Finite.
    pub peak: f64,
    /// Standard deviation of the thermocouple's noise, K. Default 2. Finite, ≥ 0.
    pub sensor_noise: f64,
    /// Standard deviation of the reward's noise. Default 0.0002 (1 % of the peak). Finite,
    /// ≥ 0.
    pub reward_noise: f64,
    /// Steps of a firing. Default 1080 (3 hours at 10 s). At least 1.
    pub episode_steps: u64,
    /// Range of the start temperature's excess over ambient, K, `(low, high)`. Default
    /// (0, 50): a cold furnace. Finite, 0 ≤ low ≤ high.
    pub start_excess: (f64, f64),
    /// Range of the time a setting is held, in steps, `(low, high)`. Default (30, 180)
    /// (5 to 30 minutes). 1 ≤ low ≤ high.
    pub hold: (u64, u64),
    /// Standard deviation of the jitter added to the setting each step (the result is
    /// clipped to [0, 1]). Default 0.05. Finite, ≥ 0.
    pub heater_noise: f64,
}

impl Default for FurnaceParams {
    fn default() -> Self {
        FurnaceParams {
            ambient: 300.0,
            max_rise: 1200.0,
            time_constant: 900.0,
            dt: 10.0,
            target: 1100.0,
            width: 25.0,
            peak: 0.02,
            sensor_noise: 2.0,
            reward_noise: 0.0002,
            episode_steps: 1080,
            start_excess: (0.0, 50.0),
            hold: (30, 180),
            heater_noise: 0.05,
        }
    }
}

impl FurnaceParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("ambient", self.ambient),
            ("max_rise", self.max_rise),
            ("time_constant", self.time_constant),
            ("dt", self.dt),
            ("width", self.width),
        ] {
            if !positive(v) {
                return Err(bad(name, v, "a finite number > 0"));
            }
        }
        for (name, v) in [("target", self.target), ("peak", self.peak)] {
            if !v.is_finite() {
                return Err(bad(name, v, "a finite number"));
            }
        }
        for (name, v) in [
            ("sensor_noise", self.sensor_noise),
            ("reward_noise", self.reward_noise),
            ("heater_noise", self.heater_noise),
        ] {
            if !non_negative(v) {
                return Err(bad(name, v, "a finite standard deviation ≥ 0"));
            }
        }
        if self.episode_steps < 1 {
            return Err(bad("episode_steps", self.episode_steps, "at least 1"));
        }
        let (lo, hi) = self.start_excess;
        if !(non_negative(lo) && hi.is_finite() && lo <= hi) {
            return Err(bad(
                "start_excess",
                self.start_excess,
                "two finite numbers, 0 ≤ low ≤ high",
            ));
        }
        let (h0, h1) = self.hold;
        if !(1 <= h0 && h0 <= h1) {
            return Err(bad(
                "hold",
                (h0 as f64, h1 as f64),
                "two numbers of steps, 1 ≤ low ≤ high",
            ));
        }
        Ok(())
    }

    /// One step from temperature `temperature` (K) with the heater at `u` (clipped to
    /// [0, 1]): the temperature after `dt`, the exact solution of the lumped model.
    pub fn step(&self, temperature: f64, u: f64) -> f64 {
        let equilibrium = self.ambient + self.max_rise * u.clamp(0.0, 1.0);
        equilibrium + (temperature - equilibrium) * exp(-self.dt / self.time_constant)
    }

    /// The noiseless reward at temperature `temperature`: `peak`·e^{−z²/2},
    /// z = (T − `target`)/`width`.
    pub fn reward_at(&self, temperature: f64) -> f64 {
        let z = (temperature - self.target) / self.width;
        self.peak * exp(-0.5 * (z * z))
    }

    /// Where the reward is highest: the target temperature, where it is `peak` (for a
    /// positive peak; for a negative one the target is the worst place and nowhere is best).
    pub fn rewarded_state(&self) -> RewardedState<1> {
        RewardedState::point([self.target], self.peak)
    }
}

/// The furnace under its firing schedule: an endless iterator of [`Row`]s of the
/// thermocouple's reading, reproducible from its seed. Time is in seconds.
#[derive(Clone, Debug)]
pub struct Furnace {
    params: FurnaceParams,
    rng: Pcg64,
    n: u64,
    episode: u64,
    steps_in_episode: u64,
    temperature: f64,
    setting: f64,
    hold_left: u64,
}

impl Furnace {
    /// The sensation columns, in the order of [`Row::sensation`].
    pub const COLUMNS: [&'static str; 1] = ["temperature"];

    /// A furnace with these parameters and this seed.
    pub fn new(params: FurnaceParams, seed: u64) -> Result<Furnace, ParamError> {
        params.validate()?;
        let mut f = Furnace {
            params,
            rng: Pcg64::seed_from_u64(seed),
            n: 0,
            episode: 0,
            steps_in_episode: 0,
            temperature: 0.0,
            setting: 0.0,
            hold_left: 0,
        };
        f.reset();
        Ok(f)
    }

    /// The parameters.
    pub fn params(&self) -> &FurnaceParams {
        &self.params
    }

    /// The true temperature after the last row, K.
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// A cold furnace; the schedule draws its first setting at the first step.
    fn reset(&mut self) {
        let (lo, hi) = self.params.start_excess;
        self.temperature = self.params.ambient + uniform(&mut self.rng, lo, hi);
        self.hold_left = 0;
        self.steps_in_episode = 0;
    }
}

impl Iterator for Furnace {
    type Item = Row<1>;

    fn next(&mut self) -> Option<Row<1>> {
        let p = &self.params;
        if self.steps_in_episode == p.episode_steps {
            self.reset();
            self.episode += 1;
        }
        let p = &self.params;
        if self.hold_left == 0 {
            self.setting = self.rng.random::<f64>();
            let (h0, h1) = p.hold;
            self.hold_left = self.rng.random_range(h0..=h1);
        }
        self.hold_left -= 1;
        let u = self.setting + p.heater_noise * standard_normal(&mut self.rng);
        self.temperature = p.step(self.temperature, u);
        let reading = self.temperature + p.sensor_noise * standard_normal(&mut self.rng);
        let reward =
            p.reward_at(self.temperature) + p.reward_noise * standard_normal(&mut self.rng);
        let row = Row {
            t: time_of(self.n, p.dt),
            sensation: [reading],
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

    /// The lumped model by hand: T_eq = 300 + 1200·u, decay e^{−10/900} per step.
    #[test]
    fn a_step_is_the_lumped_model() {
        let p = FurnaceParams::default();
        let decay = (-1.0_f64 / 90.0).exp();
        // Full power from 300 K: 1500 − 1200·e^{−1/90} ≈ 313.26 K.
        assert!(close(p.step(300.0, 1.0), 1500.0 - 1200.0 * decay));
        assert!((p.step(300.0, 1.0) - 313.2595).abs() < 1e-4);
        // Off from 1500 K: 300 + 1200·e^{−1/90}.
        assert!(close(p.step(1500.0, 0.0), 300.0 + 1200.0 * decay));
        // At its equilibrium it stays: u = 2/3 holds 1100 K.
        assert!(close(p.step(1100.0, 2.0 / 3.0), 1100.0));
        // The setting is clipped to [0, 1].
        assert_eq!(p.step(800.0, 1.7), p.step(800.0, 1.0));
        assert_eq!(p.step(800.0, -0.2), p.step(800.0, 0.0));
        // 99 steps of full power from 300 K reach ~1100 K (1500 − 1200·e^{−990/900}).
        let mut t = 300.0;
        for _ in 0..99 {
            t = p.step(t, 1.0);
        }
        assert!(
            (t - (1500.0 - 1200.0 * (-1.1_f64).exp())).abs() < 1e-9,
            "{t}"
        );
        assert!((t - 1100.56).abs() < 0.01, "{t}");
    }

    #[test]
    fn the_reward_is_a_small_bump_at_the_target() {
        let p = FurnaceParams::default();
        assert_eq!(p.reward_at(1100.0), 0.02);
        assert!(close(p.reward_at(1125.0), 0.02 * (-0.5_f64).exp()));
        assert!(close(p.reward_at(1050.0), 0.02 * (-2.0_f64).exp()));
        assert!(p.reward_at(500.0) < 1e-100);
    }

    /// The schedule covers the range and crosses the target in most firings.
    #[test]
    fn the_schedule_spans_the_range_and_crosses_the_target() {
        let p = FurnaceParams::default();
        let rows: Vec<Row<1>> = Furnace::new(p.clone(), 1)
            .unwrap()
            .take(1080 * 20)
            .collect();
        let t = |r: &Row<1>| r.sensation[0];
        let lo = rows.iter().map(t).fold(f64::INFINITY, f64::min);
        let hi = rows.iter().map(t).fold(f64::NEG_INFINITY, f64::max);
        assert!(lo < 330.0 && hi > 1300.0, "{lo}…{hi}");
        let crossing = (0..20)
            .filter(|&e| {
                rows.iter()
                    .any(|r| r.episode == e && (t(r) - 1100.0).abs() < 25.0)
            })
            .count();
        assert!((15..20).contains(&crossing), "{crossing} of 20 firings");
        assert_eq!(rows[1079].episode, 0);
        assert_eq!(rows[1080].episode, 1);
        assert_eq!(rows[3].t, 30.0);
        let best = rows
            .iter()
            .map(|r| r.reward)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((0.019..0.0211).contains(&best), "{best}");
    }

    #[test]
    fn same_seed_same_log_other_seed_other_log() {
        let run = |seed| {
            Furnace::new(FurnaceParams::default(), seed)
                .unwrap()
                .take(500)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn value_stability() {
        let rows = Furnace::new(FurnaceParams::default(), 42)
            .unwrap()
            .take(2000);
        let fingerprint = crate::log::fingerprint(rows);
        assert_eq!(fingerprint, PINNED);
    }
    /// 2000 rows of seed 42, as first recorded: a change of any bit of any row changes it.
    const PINNED: u64 = 0x804d_fd3d_8c81_ae4f;

    #[test]
    fn invalid_parameters_are_named() {
        let e = |p: FurnaceParams| p.validate().unwrap_err();
        let d = FurnaceParams::default;
        assert_eq!(
            e(FurnaceParams {
                time_constant: 0.0,
                ..d()
            })
            .name,
            "time_constant"
        );
        assert_eq!(
            e(FurnaceParams {
                target: f64::INFINITY,
                ..d()
            })
            .name,
            "target"
        );
        assert_eq!(
            e(FurnaceParams {
                hold: (0, 10),
                ..d()
            })
            .to_string(),
            "invalid hold = 0,10: expected two numbers of steps, 1 ≤ low ≤ high"
        );
        assert_eq!(
            e(FurnaceParams {
                start_excess: (-5.0, 10.0),
                ..d()
            })
            .name,
            "start_excess"
        );
        assert_eq!(
            e(FurnaceParams {
                reward_noise: -1.0,
                ..d()
            })
            .name,
            "reward_noise"
        );
    }
}
