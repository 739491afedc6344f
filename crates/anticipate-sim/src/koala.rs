//! The robot of the paper's section 3 (Figs. 1, 9, 10).

use crate::error::{bad, ParamError};
use crate::exp::exp;
use crate::normal::standard_normal;
use rand::SeedableRng;
use rand_pcg::Pcg64;

/// Which way the robot first moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "lowercase")
)]
pub enum Heading {
    /// Towards the landmark: S decreases.
    Forwards,
    /// Away from the landmark: S increases.
    Backwards,
}

/// The details of the robot experiment. The paper gives the boxes (S ≈ 75 and 425, Fig. 9),
/// the range ("about 0–500", Figs. 9–10) and the alternating motion; the rest is open, and
/// `docs/reproduction.md` measures how much each of them matters.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct KoalaParams {
    /// Sensations at which a box stands on the robot's right. Default `[75, 425]` (Fig. 9).
    pub boxes: Vec<f64>,
    /// Relative height of each box's bump, multiplying `peak`; empty (the default): all 1.
    /// Lets a corridor hold rewards of different sizes; a negative height makes its box a
    /// punishment (see [`reward_at`](Self::reward_at) for how bumps combine).
    pub heights: Vec<f64>,
    /// Peak reward when the robot is level with a box. Default 1: the reward is the right
    /// sensor's reading normalised to [0, 1]; with k = 400 the weights span e^{400}. Any
    /// finite number; a negative peak makes every box a punishment.
    pub peak: f64,
    /// Half-width (standard deviation, in S units) of a box's reward bump. Default 20: the
    /// peaks of Fig. 9 are narrow next to the 350 units between the boxes.
    pub width: f64,
    /// Reward level behind the outer boxes (S below the first or above the last box, beyond
    /// one width), added to the bumps. Default 0: as between the boxes, nothing on the right.
    /// A negative value makes "behind the boxes" worse than "between them".
    pub behind: f64,
    /// Sweep range of the true distance, `(near, far)`. Default `(0, 500)` (Fig. 10's axis).
    pub range: (f64, f64),
    /// Steps for one pass from one end of the range to the other. Default 200 (2.5 units a
    /// step): several steps inside each bump, a memory of γ = 0.9 (~10 steps) far shorter
    /// than a pass.
    pub steps_per_sweep: usize,
    /// Where the robot starts. Default 250, between the boxes, as the paper's robot "moving
    /// alternatively forwards and backwards at the front of a box" has no reason to start at
    /// an end.
    pub start: f64,
    /// Which way it first moves. Default forwards (towards the landmark).
    pub heading: Heading,
    /// Standard deviation of the distance sensor's noise, in S units. Default 2.
    pub sensor_noise: f64,
    /// Standard deviation of the reward's noise. Default 0.01 (1 % of the peak).
    pub reward_noise: f64,
}

impl Default for KoalaParams {
    fn default() -> Self {
        KoalaParams {
            boxes: vec![75.0, 425.0],
            heights: Vec::new(),
            peak: 1.0,
            width: 20.0,
            behind: 0.0,
            range: (0.0, 500.0),
            steps_per_sweep: 200,
            start: 250.0,
            heading: Heading::Forwards,
            sensor_noise: 2.0,
            reward_noise: 0.01,
        }
    }
}

impl KoalaParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let (near, far) = self.range;
        if !(near.is_finite() && far.is_finite() && near < far) {
            return Err(bad("range", self.range, "two finite numbers, near < far"));
        }
        if self.boxes.is_empty() {
            return Err(bad(
                "boxes",
                self.boxes.clone(),
                "at least one box position",
            ));
        }
        for &b in &self.boxes {
            if !(b >= near && b <= far) {
                return Err(bad(
                    "boxes",
                    self.boxes.clone(),
                    format!("positions inside the sweep range [{near}, {far}]"),
                ));
            }
        }
        // Two boxes at one place are one bump whose checks count it twice ("2/2 boxes"):
        // the arena refuses a place given twice, and so does the corridor.
        if let Some((i, b)) = self
            .boxes
            .iter()
            .enumerate()
            .find(|(i, b)| self.boxes[..*i].contains(b))
        {
            return Err(bad(
                "boxes",
                self.boxes.clone(),
                format!(
                    "one box per place ({b} is given twice, the second time as box {})",
                    i + 1
                ),
            ));
        }
        if !self.heights.is_empty()
            && (self.heights.len() != self.boxes.len()
                || self.heights.iter().any(|h| !h.is_finite()))
        {
            return Err(bad(
                "heights",
                self.heights.clone(),
                match self.boxes.len() {
                    1 => "one finite height per box (1 box), or none".to_string(),
                    n => format!("one finite height per box ({n} boxes), or none"),
                },
            ));
        }
        let finite = |name, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(name, v, "a finite number"))
            }
        };
        finite("peak", self.peak)?;
        finite("behind", self.behind)?;
        if !(self.width > 0.0 && self.width.is_finite()) {
            return Err(bad("width", self.width, "a finite number > 0"));
        }
        if self.steps_per_sweep < 2 {
            return Err(bad("steps_per_sweep", self.steps_per_sweep, "at least 2"));
        }
        if !(self.start >= near && self.start <= far) {
            return Err(bad(
                "start",
                self.start,
                format!("a position inside the sweep range [{near}, {far}]"),
            ));
        }
        for (name, v) in [
            ("sensor_noise", self.sensor_noise),
            ("reward_noise", self.reward_noise),
        ] {
            // A normal draw reaches ~40 deviations at most: 1e300 of them leaves every
            // sensation finite, where 1e308 gave ±∞ after the outputs had been begun.
            if !(0.0..=1e300).contains(&v) {
                return Err(bad(name, v, "a standard deviation from 0 to 1e300"));
            }
        }
        Ok(())
    }

    /// The lowest and highest box positions, punishments included: where the two desired
    /// extremes should end when every box is a reward.
    pub fn outer_boxes(&self) -> (f64, f64) {
        let lo = self.boxes.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = self.boxes.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// The positions of the boxes whose bump is a reward (signed height > 0), in order.
    pub fn reward_boxes(&self) -> Vec<f64> {
        self.boxes
            .iter()
            .enumerate()
            .filter(|&(i, _)| self.height(i) > 0.0)
            .map(|(_, &b)| b)
            .collect()
    }

    /// The lowest and highest reward boxes: where the paper's two desired extremes should
    /// end. NaN for both when no box is a reward.
    pub fn outer_rewards(&self) -> (f64, f64) {
        let r = self.reward_boxes();
        if r.is_empty() {
            return (f64::NAN, f64::NAN);
        }
        let lo = r.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = r.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// The ground truth: each reward box (signed height > 0) as the point of sensation
    /// space where its bump peaks, with that height (the noiseless reward there, where the
    /// boxes are far apart). Empty when no box is a reward.
    pub fn rewarded_states(&self) -> Vec<crate::RewardedState<1>> {
        self.boxes
            .iter()
            .enumerate()
            .filter(|&(i, _)| self.height(i) > 0.0)
            .map(|(i, &b)| crate::RewardedState::point([b], self.height(i)))
            .collect()
    }

    /// The signed height of box `i`'s bump: `peak`·`heights[i]` (1 where no heights are
    /// given).
    pub fn height(&self, i: usize) -> f64 {
        self.peak * self.heights.get(i).copied().unwrap_or(1.0)
    }

    /// The noiseless reward at true distance `s` (the curve of Fig. 9): a Gaussian bump of
    /// signed height h_i = `peak`·`heights[i]` and deviation `width` per box, plus `behind`
    /// beyond the outer boxes.
    ///
    /// Bumps combine as max(0, b_1, …, b_n) + min(0, b_1, …, b_n): the highest reward plus
    /// the deepest punishment. With every h_i ≥ 0 it is the largest bump alone (the nearest
    /// box's when heights are equal: the right-hand sensor reads the box it faces), the rule
    /// from before punishments existed, to the bit. Punishments combine among themselves as
    /// rewards do, and a reward and a punishment at one place cancel in part or in full. A sum
    /// would let the tails of neighbouring bumps add up between the boxes, changing today's
    /// rewards; the bump of largest |h_i| would jump where a reward's bump and a punishment's
    /// cross in size.
    pub fn reward_at(&self, s: f64) -> f64 {
        let (reward, punishment) = self
            .boxes
            .iter()
            .enumerate()
            .map(|(i, &b)| {
                let z = (s - b) / self.width;
                self.peak * self.heights.get(i).copied().unwrap_or(1.0) * exp(-0.5 * (z * z))
            })
            .fold((0.0, 0.0), |(hi, lo), bump| {
                (f64::max(hi, bump), f64::min(lo, bump))
            });
        let (lo, hi) = self.outer_boxes();
        let behind = s < lo - self.width || s > hi + self.width;
        reward + punishment + if behind { self.behind } else { 0.0 }
    }
}

/// One time step of the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Step index, from 0.
    pub t: u64,
    /// Pass index: 0 until the robot first turns round, then +1 at each turn.
    pub sweep: u64,
    /// True distance to the landmark.
    pub position: f64,
    /// The distance sensor's reading S (position plus noise).
    pub sensation: f64,
    /// The reward r from the right-hand sensor (plus noise).
    pub reward: f64,
}

impl From<Sample> for crate::Row<1> {
    /// The sample as a row of a log: `t` the step, the sensation the distance reading, the
    /// episode the pass (the robot has no episodes; a pass is its nearest kin).
    fn from(s: Sample) -> Self {
        crate::Row {
            t: s.t as f64,
            sensation: [s.sensation],
            reward: s.reward,
            episode: s.sweep,
        }
    }
}

/// The robot: an endless iterator of [`Sample`]s, reproducible from its seed.
#[derive(Clone, Debug)]
pub struct Koala {
    params: KoalaParams,
    rng: Pcg64,
    t: u64,
    sweep: u64,
    position: f64,
    direction: f64,
}

impl Koala {
    /// A robot with these parameters and this seed.
    pub fn new(params: KoalaParams, seed: u64) -> Result<Koala, ParamError> {
        params.validate()?;
        let direction = match params.heading {
            Heading::Forwards => -1.0,
            Heading::Backwards => 1.0,
        };
        Ok(Koala {
            position: params.start,
            rng: Pcg64::seed_from_u64(seed),
            t: 0,
            sweep: 0,
            direction,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &KoalaParams {
        &self.params
    }
}

impl Iterator for Koala {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        let p = &self.params;
        // σ·z + 0 as rand_distr's Normal computed it (mean + σ·z), signed zeros included.
        let sensor_noise = 0.0 + p.sensor_noise * standard_normal(&mut self.rng);
        let reward_noise = 0.0 + p.reward_noise * standard_normal(&mut self.rng);
        let sample = Sample {
            t: self.t,
            sweep: self.sweep,
            position: self.position,
            sensation: self.position + sensor_noise,
            reward: p.reward_at(self.position) + reward_noise,
        };
        // Move, turning round at either end of the range (a triangle wave).
        let (near, far) = p.range;
        let speed = (far - near) / p.steps_per_sweep as f64;
        let mut next = self.position + self.direction * speed;
        if next < near || next > far {
            let edge = if next < near { near } else { far };
            next = 2.0 * edge - next;
            self.direction = -self.direction;
            self.sweep += 1;
        }
        self.position = next.clamp(near, far);
        self.t += 1;
        Some(sample)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_the_range_back_and_forth() {
        let robot = Koala::new(KoalaParams::default(), 1).unwrap();
        let samples: Vec<Sample> = robot.take(1000).collect();
        let min = samples
            .iter()
            .map(|s| s.position)
            .fold(f64::INFINITY, f64::min);
        let max = samples
            .iter()
            .map(|s| s.position)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(min < 2.6 && max > 497.4, "{min} {max}");
        // From 250 forwards: 100 steps to 0, then 200 per pass.
        assert_eq!(samples[99].sweep, 0);
        assert_eq!(samples[101].sweep, 1);
        assert_eq!(samples[301].sweep, 2);
    }

    #[test]
    fn reward_peaks_at_the_boxes() {
        let p = KoalaParams::default();
        assert_eq!(p.reward_at(75.0), 1.0);
        assert_eq!(p.reward_at(425.0), 1.0);
        assert!(p.reward_at(250.0) < 1e-16, "8.75 widths from either box");
        let behind = KoalaParams {
            behind: -0.5,
            ..p.clone()
        };
        // 65 units (3.25 widths) from the nearest box: the bump adds e^{-3.25²/2} ≈ 0.005.
        assert!((behind.reward_at(10.0) + 0.5).abs() < 0.006);
        assert!((behind.reward_at(490.0) + 0.5).abs() < 0.006);
        assert!(
            behind.reward_at(60.0) > 0.7,
            "inside a box's width, not behind it"
        );
        assert!(behind.reward_at(250.0).abs() < 1e-16);
    }

    #[test]
    fn same_seed_same_run_other_seed_other_run() {
        let run = |seed| {
            Koala::new(KoalaParams::default(), seed)
                .unwrap()
                .take(50)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn value_stability() {
        let s: Vec<Sample> = Koala::new(KoalaParams::default(), 42)
            .unwrap()
            .take(3)
            .collect();
        let got: Vec<(u64, u64)> = s
            .iter()
            .map(|s| (s.sensation.to_bits(), s.reward.to_bits()))
            .collect();
        assert_eq!(got, PINNED, "{s:?}");
    }
    // S = 246.789…, 249.819…, 248.883…; r = −0.01398…, 0.000382…, −0.00338….
    const PINNED: [(u64, u64); 3] = [
        (4642887165977908248, 13802588365420173320),
        (4642993769124732570, 4555699701899353835),
        (4642960837319012610, 13793334759062681823),
    ];

    /// Regression (issue 8, item 7): negative heights were accepted, then clipped to 0 by
    /// `fold(0.0, f64::max)`, so a punishment was no reward at all.
    #[test]
    fn negative_heights_are_punishments() {
        let p = KoalaParams {
            heights: vec![1.0, -0.5],
            ..Default::default()
        };
        assert!(p.validate().is_ok());
        assert_eq!(p.reward_at(75.0), 1.0);
        assert_eq!(p.reward_at(425.0), -0.5);
        assert!(p.reward_at(250.0).abs() < 1e-16);
        let all = KoalaParams {
            peak: -2.0,
            ..Default::default()
        };
        assert_eq!(all.reward_at(75.0), -2.0);
        assert_eq!(all.reward_at(425.0), -2.0);
        let robot = Koala::new(p, 1).unwrap();
        let worst = robot.take(4000).map(|s| s.reward).fold(0.0, f64::min);
        assert!(worst < -0.45, "the robot meets the punishment: {worst}");
    }

    /// max(0, b…) + min(0, b…): overlapping rewards do not add up, nor do overlapping
    /// punishments; a reward and a punishment at one place cancel.
    #[test]
    fn bumps_combine_highest_reward_plus_deepest_punishment() {
        let two = |heights: Vec<f64>| KoalaParams {
            boxes: vec![100.0, 120.0],
            heights,
            ..Default::default()
        };
        let half_way = (-0.5_f64 * 0.5 * 0.5).exp(); // each bump 10 units = 0.5 widths away
        let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(close(two(vec![1.0, 1.0]).reward_at(110.0), half_way));
        assert!(close(two(vec![-1.0, -1.0]).reward_at(110.0), -half_way));
        assert!(close(two(vec![1.0, -0.5]).reward_at(110.0), half_way / 2.0));
        assert_eq!(two(vec![1.0, -1.0]).reward_at(110.0), 0.0);
        assert_eq!(two(vec![-1.0, 1.0]).reward_at(110.0), 0.0);
        // On the reward (the punishment one width away), and two widths past it.
        let mixed = two(vec![1.0, -0.5]);
        assert!(close(mixed.reward_at(100.0), 1.0 - 0.5 * (-0.5_f64).exp()));
        assert!(close(
            mixed.reward_at(140.0),
            (-2.0_f64).exp() - 0.5 * (-0.5_f64).exp()
        ));
    }

    /// Heights ≥ 0: the rule before punishments existed, `fold(0.0, f64::max)`, to the bit.
    #[test]
    fn non_negative_heights_keep_the_old_rule_to_the_bit() {
        let old = |p: &KoalaParams, s: f64| {
            let bumps = p
                .boxes
                .iter()
                .enumerate()
                .map(|(i, &b)| {
                    let z = (s - b) / p.width;
                    p.peak * p.heights.get(i).copied().unwrap_or(1.0) * exp(-0.5 * (z * z))
                })
                .fold(0.0, f64::max);
            let (lo, hi) = p.outer_boxes();
            bumps
                + if s < lo - p.width || s > hi + p.width {
                    p.behind
                } else {
                    0.0
                }
        };
        for p in [
            KoalaParams::default(),
            KoalaParams {
                boxes: vec![60.0, 190.0, 320.0, 450.0],
                heights: vec![1.0, 0.5, 0.8, 0.0],
                behind: -0.5,
                width: 60.0,
                ..Default::default()
            },
        ] {
            for i in 0..=10_000 {
                let s = -50.0 + 0.06 * i as f64;
                assert_eq!(p.reward_at(s).to_bits(), old(&p, s).to_bits(), "S = {s}");
            }
        }
    }

    /// 20 passes of two robots, as the `std_math` build of rand_distr 0.5.1 and glibc 2.36's
    /// `exp` drew them (the maths of the recorded runs): the portable maths changed no bit.
    #[test]
    fn value_stability_over_twenty_passes() {
        let fingerprint = |p: KoalaParams, seed| {
            Koala::new(p, seed).unwrap().take(4001).fold(0_u64, |h, s| {
                (h.rotate_left(5) ^ s.sensation.to_bits()).rotate_left(5) ^ s.reward.to_bits()
            })
        };
        assert_eq!(
            fingerprint(KoalaParams::default(), 42),
            0xa477_129b_7e67_6b63
        );
        let corridor = KoalaParams {
            boxes: vec![60.0, 190.0, 320.0, 450.0],
            heights: vec![1.0, 0.5, 0.8, 0.35],
            ..Default::default()
        };
        assert_eq!(fingerprint(corridor, 1), 0xa589_68cf_2f28_7a8e);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let e = |p: KoalaParams| p.validate().unwrap_err();
        assert_eq!(
            e(KoalaParams {
                boxes: vec![75.0, 600.0],
                ..Default::default()
            })
            .name,
            "boxes"
        );
        assert_eq!(
            e(KoalaParams {
                width: 0.0,
                ..Default::default()
            })
            .name,
            "width"
        );
        assert_eq!(
            e(KoalaParams {
                range: (500.0, 0.0),
                ..Default::default()
            })
            .name,
            "range"
        );
        assert_eq!(
            e(KoalaParams {
                start: -1.0,
                ..Default::default()
            })
            .name,
            "start"
        );
        assert_eq!(
            e(KoalaParams {
                sensor_noise: f64::NAN,
                ..Default::default()
            })
            .name,
            "sensor_noise"
        );
        assert_eq!(
            e(KoalaParams {
                steps_per_sweep: 1,
                ..Default::default()
            })
            .name,
            "steps_per_sweep"
        );
        let msg = e(KoalaParams {
            boxes: vec![600.0],
            ..Default::default()
        })
        .to_string();
        assert_eq!(
            msg,
            "invalid boxes = 600: expected positions inside the sweep range [0, 500]"
        );
    }
}
