//! A two-dimensional arena: a point robot on a continuous random-waypoint walk among
//! rewards and punishments (issue 10: the paper's "many more dimensions").

use crate::error::{bad, ParamError};
use crate::exp::exp;
use crate::normal::standard_normal;
use crate::shown::{num, Shown};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A Gaussian bump of reward (height > 0) or punishment (height < 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Where it peaks.
    pub center: [f64; 2],
    /// Its signed height.
    pub height: f64,
    /// Its standard deviation, in position units.
    pub width: f64,
}

/// As an error message shows a bump.
impl Shown for Bump {
    fn shown(&self) -> String {
        format!(
            "a bump at {} of height {} and width {}",
            self.center.shown(),
            num(self.height),
            num(self.width)
        )
    }
}

/// What the robot senses.
#[derive(Clone, Debug, PartialEq)]
pub enum Sensing {
    /// Its position (x, y), with sensor noise.
    Position,
    /// Its distance to each landmark, with sensor noise: nonlinear in the position, as the
    /// Koala's distance sensor is (section 3).
    Landmarks(Vec<[f64; 2]>),
}

/// The arena, the walk and the sensors. The defaults are issue 10's layout: rewards at
/// (110, 390) and (400, 120), a punishment at (380, 400), where the per-component extremes
/// of the paper's system pair coordinates wrongly (its `desired_max` lands on the
/// punishment).
#[derive(Clone, Debug, PartialEq)]
pub struct ArenaParams {
    /// Side of the square arena [0, size]². Default 500, the corridor's range.
    pub size: f64,
    /// The rewards and punishments.
    pub bumps: Vec<Bump>,
    /// Distance moved per step. Default 2.5, the corridor robot's.
    pub speed: f64,
    /// Start position. Default the centre.
    pub start: [f64; 2],
    /// Standard deviation of each sensor's noise. Default 2, as the corridor's.
    pub sensor_noise: f64,
    /// Standard deviation of the reward noise. Default 0.01, as the corridor's.
    pub reward_noise: f64,
    /// What is sensed. Default the position.
    pub sensing: Sensing,
    /// Uninformative sensations added after the informative ones, each uniform over
    /// [0, size] at every step. Default 0.
    pub extra_dims: usize,
}

impl Default for ArenaParams {
    fn default() -> Self {
        let bump = |x, y, height| Bump {
            center: [x, y],
            height,
            width: 20.0,
        };
        ArenaParams {
            size: 500.0,
            bumps: vec![
                bump(110.0, 390.0, 1.0),
                bump(400.0, 120.0, 1.0),
                bump(380.0, 400.0, -1.0),
            ],
            speed: 2.5,
            start: [250.0, 250.0],
            sensor_noise: 2.0,
            reward_noise: 0.01,
            sensing: Sensing::Position,
            extra_dims: 0,
        }
    }
}

impl ArenaParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let size = self.size;
        if !(size > 0.0 && size.is_finite()) {
            return Err(bad("size", size, "a finite number > 0"));
        }
        let inside = |p: [f64; 2]| p.iter().all(|v| *v >= 0.0 && *v <= size);
        for b in &self.bumps {
            if !(inside(b.center) && b.height.is_finite() && b.width > 0.0 && b.width.is_finite()) {
                return Err(bad(
                    "bumps",
                    *b,
                    "centres inside the arena, finite heights, finite widths > 0",
                ));
            }
        }
        // Two bumps at one place are one bump counted twice by every check of what was found.
        if let Some(b) = self
            .bumps
            .iter()
            .enumerate()
            .find(|(i, b)| self.bumps[..*i].iter().any(|a| a.center == b.center))
            .map(|(_, b)| b)
        {
            return Err(bad(
                "bumps",
                *b,
                format!(
                    "one bump per place ({}:{} is given twice)",
                    b.center[0], b.center[1]
                ),
            ));
        }
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return Err(bad("speed", self.speed, "a finite number > 0"));
        }
        if !inside(self.start) {
            return Err(bad("start", self.start, "a position inside the arena"));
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
        if let Sensing::Landmarks(marks) = &self.sensing {
            if marks.is_empty() || marks.iter().any(|m| !m.iter().all(|v| v.is_finite())) {
                return Err(bad(
                    "landmarks",
                    marks.clone(),
                    "at least one, with finite positions",
                ));
            }
        }
        Ok(())
    }

    /// Components of a sensation: the informative ones, then the extra ones.
    pub fn dims(&self) -> usize {
        let informative = match &self.sensing {
            Sensing::Position => 2,
            Sensing::Landmarks(m) => m.len(),
        };
        informative + self.extra_dims
    }

    /// The noiseless reward at `p`: max(0, b_1, …, b_n) + min(0, b_1, …, b_n), the highest
    /// reward plus the deepest punishment, as the corridor combines its bumps.
    pub fn reward_at(&self, p: [f64; 2]) -> f64 {
        let (hi, lo) = self.extremes_at(p);
        hi + lo
    }

    /// The two terms of [`reward_at`](Self::reward_at) at `p`: the highest reward, ≥ 0, and
    /// the deepest punishment, ≤ 0.
    pub fn extremes_at(&self, p: [f64; 2]) -> (f64, f64) {
        self.bumps.iter().fold((0.0f64, 0.0f64), |(hi, lo), b| {
            let (dx, dy) = (
                (p[0] - b.center[0]) / b.width,
                (p[1] - b.center[1]) / b.width,
            );
            let v = b.height * exp(-0.5 * (dx * dx + dy * dy));
            (hi.max(v), lo.min(v))
        })
    }

    /// The noiseless informative sensation at `p` (position, or distances to landmarks).
    pub fn sense(&self, p: [f64; 2], out: &mut Vec<f64>) {
        out.clear();
        match &self.sensing {
            Sensing::Position => out.extend_from_slice(&p),
            Sensing::Landmarks(marks) => out.extend(marks.iter().map(|m| {
                let (dx, dy) = (p[0] - m[0], p[1] - m[1]);
                libm::sqrt(dx * dx + dy * dy)
            })),
        }
    }

    /// `rewards` bumps of height 1 and `punishments` of height −1, width `width`, placed at
    /// random from `seed`: at least `gap` apart and `margin` from the border (issue 10's
    /// comparison layout: 3 widths apart, 75 from the border). `None` if no such layout was
    /// found in 10 000 tries.
    pub fn scattered(
        rewards: usize,
        punishments: usize,
        width: f64,
        gap: f64,
        margin: f64,
        size: f64,
        seed: u64,
    ) -> Option<Vec<Bump>> {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut out: Vec<Bump> = Vec::new();
        let n = rewards + punishments;
        let mut tries = 0;
        while out.len() < n {
            tries += 1;
            if tries > 10_000 {
                return None;
            }
            let c = [
                margin + (size - 2.0 * margin) * rng.random::<f64>(),
                margin + (size - 2.0 * margin) * rng.random::<f64>(),
            ];
            let far = out.iter().all(|b| {
                let (dx, dy) = (b.center[0] - c[0], b.center[1] - c[1]);
                dx * dx + dy * dy >= gap * gap
            });
            if far {
                let height = if out.len() < rewards { 1.0 } else { -1.0 };
                out.push(Bump {
                    center: c,
                    height,
                    width,
                });
            }
        }
        Some(out)
    }
}

/// One step of the arena robot.
#[derive(Clone, Debug, PartialEq)]
pub struct ArenaSample {
    /// Step index, from 0.
    pub t: u64,
    /// True position.
    pub position: [f64; 2],
    /// What it senses: informative components with noise, then the extra ones.
    pub sensation: Vec<f64>,
    /// Reward received, with noise.
    pub reward: f64,
}

/// The walk: towards a waypoint drawn uniformly in the arena, at `speed`; a new waypoint
/// when it is reached. An iterator of samples, seeded.
#[derive(Clone, Debug)]
pub struct Arena {
    params: ArenaParams,
    rng: Pcg64,
    t: u64,
    position: [f64; 2],
    waypoint: [f64; 2],
}

impl Arena {
    /// A walk with these parameters and this seed.
    pub fn new(params: ArenaParams, seed: u64) -> Result<Arena, ParamError> {
        params.validate()?;
        let mut rng = Pcg64::seed_from_u64(seed);
        let waypoint = [
            params.size * rng.random::<f64>(),
            params.size * rng.random::<f64>(),
        ];
        Ok(Arena {
            position: params.start,
            params,
            rng,
            t: 0,
            waypoint,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ArenaParams {
        &self.params
    }
}

impl Iterator for Arena {
    type Item = ArenaSample;

    fn next(&mut self) -> Option<ArenaSample> {
        let p = &self.params;
        let mut sensation = Vec::with_capacity(p.dims());
        p.sense(self.position, &mut sensation);
        for v in sensation.iter_mut() {
            *v += p.sensor_noise * standard_normal(&mut self.rng);
        }
        for _ in 0..p.extra_dims {
            sensation.push(p.size * self.rng.random::<f64>());
        }
        let reward = p.reward_at(self.position) + p.reward_noise * standard_normal(&mut self.rng);
        let sample = ArenaSample {
            t: self.t,
            position: self.position,
            sensation,
            reward,
        };
        let (dx, dy) = (
            self.waypoint[0] - self.position[0],
            self.waypoint[1] - self.position[1],
        );
        let d = libm::sqrt(dx * dx + dy * dy);
        if d <= p.speed {
            self.position = self.waypoint;
            self.waypoint = [
                p.size * self.rng.random::<f64>(),
                p.size * self.rng.random::<f64>(),
            ];
        } else {
            self.position = [
                self.position[0] + p.speed * dx / d,
                self.position[1] + p.speed * dy / d,
            ];
        }
        self.t += 1;
        Some(sample)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_stays_inside_and_moves_at_its_speed() {
        let walk = Arena::new(ArenaParams::default(), 3).unwrap();
        let samples: Vec<_> = walk.take(20_000).collect();
        for w in samples.windows(2) {
            let (a, b) = (w[0].position, w[1].position);
            assert!(b.iter().all(|v| (0.0..=500.0).contains(v)));
            let step = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!(step <= 2.5 + 1e-9, "{step}");
        }
        // It covers the arena: every 100 × 100 cell is visited.
        let mut seen = [[false; 5]; 5];
        for s in &samples {
            let (i, j) = (
                (s.position[0] / 100.0) as usize,
                (s.position[1] / 100.0) as usize,
            );
            seen[i.min(4)][j.min(4)] = true;
        }
        assert!(seen.iter().flatten().all(|&v| v), "{seen:?}");
    }

    #[test]
    fn rewards_and_punishments_combine_as_in_the_corridor() {
        let p = ArenaParams::default();
        assert!((p.reward_at([110.0, 390.0]) - 1.0).abs() < 1e-12);
        assert!((p.reward_at([380.0, 400.0]) + 1.0).abs() < 1e-12);
        assert!(p.reward_at([250.0, 250.0]).abs() < 1e-6);
    }

    #[test]
    fn landmarks_give_distances_and_extra_dims_are_uniform() {
        let p = ArenaParams {
            sensing: Sensing::Landmarks(vec![[0.0, 0.0], [500.0, 0.0], [0.0, 500.0]]),
            extra_dims: 2,
            sensor_noise: 0.0,
            ..ArenaParams::default()
        };
        assert_eq!(p.dims(), 5);
        let s = Arena::new(p, 1).unwrap().next().unwrap();
        let expect = (250.0f64 * 250.0 * 2.0).sqrt();
        assert!(s.sensation[..3].iter().all(|d| (d - expect).abs() < 1e-9));
        assert!(s.sensation[3..].iter().all(|v| (0.0..=500.0).contains(v)));
    }

    #[test]
    fn a_seed_gives_the_same_walk() {
        let a: Vec<_> = Arena::new(ArenaParams::default(), 9)
            .unwrap()
            .take(500)
            .collect();
        let b: Vec<_> = Arena::new(ArenaParams::default(), 9)
            .unwrap()
            .take(500)
            .collect();
        assert_eq!(a, b);
    }

    #[test]
    fn scattered_layouts_keep_their_distances() {
        for seed in 1..=20 {
            let bumps = ArenaParams::scattered(3, 2, 20.0, 60.0, 75.0, 500.0, seed).unwrap();
            assert_eq!(bumps.iter().filter(|b| b.height > 0.0).count(), 3);
            for (i, a) in bumps.iter().enumerate() {
                assert!(a.center.iter().all(|v| (75.0..=425.0).contains(v)));
                for b in &bumps[i + 1..] {
                    let d = ((a.center[0] - b.center[0]).powi(2)
                        + (a.center[1] - b.center[1]).powi(2))
                    .sqrt();
                    assert!(d >= 60.0);
                }
            }
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let cases: [(ArenaParams, &str); 4] = [
            (
                ArenaParams {
                    size: 0.0,
                    ..ArenaParams::default()
                },
                "size",
            ),
            (
                ArenaParams {
                    speed: f64::NAN,
                    ..ArenaParams::default()
                },
                "speed",
            ),
            (
                ArenaParams {
                    start: [600.0, 0.0],
                    ..ArenaParams::default()
                },
                "start",
            ),
            (
                ArenaParams {
                    sensing: Sensing::Landmarks(vec![]),
                    ..ArenaParams::default()
                },
                "landmarks",
            ),
        ];
        for (p, name) in cases {
            assert_eq!(p.validate().unwrap_err().name, name);
        }
    }
}
