//! The firmware's work, shared by the device and the host so that both run the very same code.
//!
//! [`Robot`] is the corridor robot of the paper's section 3 (the `koala` experiment): it sweeps
//! its distance sensor S over 0–500 and back, 2.5 units a step, starting at 250 towards the
//! landmark, and is rewarded by a Gaussian bump of width 20 at each box (S = 75 and S = 425).
//! Its sensor and reward noise come from [`XorShift32`], a 32-bit integer generator, turned
//! into floats by integer sums and one exact-or-rounded conversion: integer and IEEE-754
//! arithmetic only, so the stream is the same bits on every target. The bump's `exp` is
//! `libm::expf`, the portable maths the learner uses too.
//!
//! [`run`] feeds [`STEPS`] samples of that stream to the paper's system
//! ([`anticipate::Params::new`]: k = 400, l = 0.1, γ = 0.9, in `f32`) and to
//! [`anticipate::ManyRewards`], writes their outputs every [`REPORT_EVERY`] steps and at the
//! end as exact bit patterns (`f32::to_bits`, in hex) and decimals, and, at step
//! [`NAN_STEP`], offers each learner a NaN sensation and a NaN reward, which must be refused
//! with the state unchanged. The state is compared through a [`Fingerprint`] of its serde
//! snapshot (every float as its IEEE bytes).

#![no_std]
#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]

use anticipate::{Anticipator, Error, ManyParams, ManyRewards, Output, Params};
use core::fmt::{self, Write};
use serde::Serialize;

/// The stream's seed (any non-zero `u32`); written in the output's first line.
pub const SEED: u32 = 0x2545_F491;
/// Samples in one run: 10 round trips of the corridor (400 steps each).
pub const STEPS: u32 = 4000;
/// The outputs are written after every this many steps.
pub const REPORT_EVERY: u32 = 1000;
/// Before this step's sample (0-based), a NaN sensation and a NaN reward are offered.
pub const NAN_STEP: u32 = 2000;
/// The capacity of the [`ManyRewards`] learner.
pub const CAPACITY: usize = 8;

/// The paper's system on a one-dimensional sensation, in `f32`.
pub type Paper = Anticipator<f32, [f32; 1]>;
/// Successive detections of rewards and punishments, [`CAPACITY`] entries, in `f32`.
pub type Many = ManyRewards<f32, [f32; 1], CAPACITY>;

/// Marsaglia's xorshift generator on 32 bits, shifts (13, 17, 5): G. Marsaglia, "Xorshift
/// RNGs", Journal of Statistical Software 8(14), 2003, <https://doi.org/10.18637/jss.v008.i14>.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct XorShift32(u32);

impl XorShift32 {
    /// A generator from a seed; 0, the one state xorshift never leaves, is taken as 1.
    pub fn new(seed: u32) -> Self {
        XorShift32(if seed == 0 { 1 } else { seed })
    }

    /// The next number, never 0.
    pub fn next_u32(&mut self) -> u32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        x
    }

    /// Noise of mean 0 and standard deviation `sd`: the sum of four uniform 24-bit integers
    /// (Irwin–Hall, a bell of variance 4/12 in units of 2^24), centred in integers, then one
    /// rounding to `f32` and one product.
    pub fn noise(&mut self, sd: f32) -> f32 {
        let sum: u32 = (0..4).map(|_| self.next_u32() >> 8).sum();
        let centred = sum as i32 - (1 << 25);
        // √3 / 2^24 turns the sum into unit variance: Var = 4 · (1/12) = 1/3 in units of 2^24.
        const UNIT: f32 = 1.732_050_8 / 16_777_216.0;
        centred as f32 * (UNIT * sd)
    }
}

/// One sample of the robot: what its sensor reads and the reward it gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The step, from 0.
    pub step: u32,
    /// The distance S that the sensor reads (true distance plus noise).
    pub sensation: f32,
    /// The reward (the bump of the nearer box at the true distance, plus noise).
    pub reward: f32,
}

/// The corridor robot of `koala`, with its default details: boxes at 75 and 425, bumps of
/// width 20 and peak 1, sensor noise of 2 units, reward noise of 0.01.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Robot {
    rng: XorShift32,
    step: u32,
}

impl Robot {
    /// Where the boxes are, in S units (the paper's Fig. 9).
    pub const BOXES: [f32; 2] = [75.0, 425.0];
    /// The standard deviation of each bump, in S units.
    pub const WIDTH: f32 = 20.0;
    /// The sensor's noise, in S units.
    pub const SENSOR_NOISE: f32 = 2.0;
    /// The reward's noise.
    pub const REWARD_NOISE: f32 = 0.01;

    /// A robot at S = 250, about to move towards the landmark.
    pub fn new(seed: u32) -> Self {
        Robot {
            rng: XorShift32::new(seed),
            step: 0,
        }
    }

    /// The true distance at a step: 2.5 · |200 − ((t + 100) mod 400)|, so 250 at t = 0, then
    /// down to 0, up to 500 and back; exact in `f32`.
    pub fn position(step: u32) -> f32 {
        let phase = (step % 400 + 100) % 400;
        2.5 * phase.abs_diff(200) as f32
    }

    /// The noiseless reward at true distance `s`: the larger of the two boxes' bumps.
    pub fn reward_at(s: f32) -> f32 {
        Self::BOXES
            .iter()
            .map(|&b| {
                let z = (s - b) / Self::WIDTH;
                libm::expf(-0.5 * (z * z))
            })
            .fold(0.0, f32::max)
    }
}

impl Iterator for Robot {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        let s = Self::position(self.step);
        let sensation = s + self.rng.noise(Self::SENSOR_NOISE);
        let reward = Self::reward_at(s) + self.rng.noise(Self::REWARD_NOISE);
        let sample = Sample {
            step: self.step,
            sensation,
            reward,
        };
        self.step = self.step.wrapping_add(1);
        Some(sample)
    }
}

/// The paper's system: k = 400, l = 0.1, γ = 0.9 (section 3), one sensation, `f32`.
pub fn paper() -> Result<Paper, Error> {
    Params::new().build([0.0_f32; 1])
}

/// [`ManyRewards`] with its defaults (k = 400, prominence 0.1, smoothing 0.7).
pub fn many() -> Result<Many, Error> {
    ManyParams::new().build([0.0_f32; 1])
}

/// The length and FNV-1a 64 hash of a value's postcard bytes (floats as their IEEE bytes, in
/// little-endian order): equal fingerprints mean, up to a hash collision, equal bits.
/// FNV: <http://www.isthe.com/chongo/tech/comp/fnv/index.html>.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fingerprint {
    /// Bytes serialised.
    pub len: usize,
    /// Their FNV-1a 64 hash.
    pub hash: u64,
}

impl Fingerprint {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// FNV-1a 64 of `hash`'s bytes (little-endian) appended to the stream hashed so far.
    fn chain(so_far: u64, hash: u64) -> u64 {
        hash.to_le_bytes()
            .iter()
            .fold(so_far, |h, &b| (h ^ u64::from(b)).wrapping_mul(Self::PRIME))
    }

    /// The fingerprint of a value's snapshot, computed as it is serialised: no buffer.
    pub fn of<T: Serialize + ?Sized>(value: &T) -> Result<Self, postcard::Error> {
        postcard::serialize_with_flavor(
            value,
            Fingerprint {
                len: 0,
                hash: Self::OFFSET,
            },
        )
    }
}

impl postcard::ser_flavors::Flavor for Fingerprint {
    type Output = Fingerprint;

    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.len += 1;
        self.hash = (self.hash ^ u64::from(byte)).wrapping_mul(Self::PRIME);
        Ok(())
    }

    fn finalize(self) -> postcard::Result<Fingerprint> {
        Ok(self)
    }
}

impl fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} bytes fnv1a64 0x{:016x}", self.len, self.hash)
    }
}

/// A float as its exact bits and its shortest decimal, e.g. `0x42960000 75`.
#[derive(Clone, Copy, Debug)]
pub struct Bits(pub f32);

impl fmt::Display for Bits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "0x{:08x} {}", self.0.to_bits(), self.0)
    }
}

/// Why a run could not finish.
#[derive(Debug)]
#[non_exhaustive]
pub enum Failure {
    /// A learner could not be built or refused a valid sample.
    Learner(Error),
    /// A snapshot could not be serialised.
    Snapshot(postcard::Error),
    /// The output could not be written.
    Write(fmt::Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Learner(e)
    }
}

impl From<postcard::Error> for Failure {
    fn from(e: postcard::Error) -> Self {
        Failure::Snapshot(e)
    }
}

impl From<fmt::Error> for Failure {
    fn from(e: fmt::Error) -> Self {
        Failure::Write(e)
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Learner(e) => write!(f, "learner: {e}"),
            Failure::Snapshot(e) => write!(f, "snapshot: {e}"),
            Failure::Write(_) => f.write_str("could not write the output"),
        }
    }
}

/// What a run ends with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// The paper's system's final state.
    pub paper: Fingerprint,
    /// The `ManyRewards` learner's final state.
    pub many: Fingerprint,
    /// Every sample and every state both learners went through: the sample's bits and the
    /// hashes of the learners' fingerprints after each step, hashed in turn, so that a
    /// difference of one bit at any step shows (a difference of one ulp in a sample is often
    /// rounded away by the learners, so the samples are hashed too).
    pub trajectory: u64,
    /// Corrupted samples offered (0 without injection).
    pub corrupted: u32,
    /// Of those, the ones refused with the state's fingerprint unchanged.
    pub refused_unchanged: u32,
}

impl Outcome {
    /// Every corrupted sample was refused and left the state as it was.
    pub fn ok(&self) -> bool {
        self.refused_unchanged == self.corrupted
    }
}

/// Offers one corrupted sample; writes whether it was refused and whether the state's bits
/// stayed the same. Returns whether both hold.
fn offer<W: Write, T: Serialize>(
    out: &mut W,
    name: &str,
    what: &str,
    learner: &mut T,
    update: impl FnOnce(&mut T) -> Result<(), Error>,
) -> Result<bool, Failure> {
    let before = Fingerprint::of(learner)?;
    let result = update(learner);
    let after = Fingerprint::of(learner)?;
    let unchanged = before == after;
    write!(out, "nan {name} step {NAN_STEP} {what}: ")?;
    match result {
        Err(e) => write!(out, "refused ({e})")?,
        Ok(()) => write!(out, "ACCEPTED")?,
    }
    writeln!(
        out,
        "; state {} ({after})",
        if unchanged { "unchanged" } else { "CHANGED" }
    )?;
    Ok(result.is_err() && unchanged)
}

fn write_paper<W: Write>(out: &mut W, label: impl fmt::Display + Copy, p: &Paper) -> fmt::Result {
    for o in Output::ALL {
        writeln!(out, "{label} paper {:<11} {}", o.name(), Bits(p.get(o)[0]))?;
    }
    Ok(())
}

fn write_many<W: Write>(out: &mut W, label: impl fmt::Display + Copy, m: &Many) -> fmt::Result {
    writeln!(
        out,
        "{label} many entries {} typical_reward {}",
        m.len(),
        Bits(m.typical_reward())
    )?;
    for (i, e) in m.entries().enumerate() {
        writeln!(
            out,
            "{label} many {i} {:<10} sensation {} reward {} width {} visits {}",
            e.kind().name(),
            Bits(e.sensation()[0]),
            Bits(e.reward()),
            Bits(e.width()),
            e.visits()
        )?;
    }
    Ok(())
}

/// The paper's system after the robot's stream, without corrupted samples and without
/// writing anything: the state that [`run`] must end in too.
pub fn learn_paper() -> Result<Paper, Error> {
    let mut paper = paper()?;
    for sample in Robot::new(SEED).take(STEPS as usize) {
        paper.update(&[sample.sensation], sample.reward)?;
    }
    Ok(paper)
}

/// The `ManyRewards` learner after the robot's stream, as [`learn_paper`].
pub fn learn_many() -> Result<Many, Error> {
    let mut many = many()?;
    for sample in Robot::new(SEED).take(STEPS as usize) {
        many.update(&[sample.sensation], sample.reward)?;
    }
    Ok(many)
}

/// Writes `core::mem::size_of` of the learners' state for a few dimensions and capacities,
/// each line starting with `label` (the sizes differ between targets: `usize` does).
pub fn write_sizes<W: Write>(out: &mut W, label: &str) -> fmt::Result {
    use core::mem::size_of;
    let lines: [(&str, usize); 9] = [
        (
            "Anticipator<f32, [f32; 1]>",
            size_of::<Anticipator<f32, [f32; 1]>>(),
        ),
        (
            "Anticipator<f32, [f32; 2]>",
            size_of::<Anticipator<f32, [f32; 2]>>(),
        ),
        (
            "Anticipator<f32, [f32; 8]>",
            size_of::<Anticipator<f32, [f32; 8]>>(),
        ),
        (
            "Anticipator<f64, [f64; 1]>",
            size_of::<Anticipator<f64, [f64; 1]>>(),
        ),
        (
            "ManyRewards<f32, [f32; 1], 4>",
            size_of::<ManyRewards<f32, [f32; 1], 4>>(),
        ),
        (
            "ManyRewards<f32, [f32; 1], 8>",
            size_of::<ManyRewards<f32, [f32; 1], 8>>(),
        ),
        (
            "ManyRewards<f32, [f32; 1], 16>",
            size_of::<ManyRewards<f32, [f32; 1], 16>>(),
        ),
        (
            "ManyRewards<f32, [f32; 2], 8>",
            size_of::<ManyRewards<f32, [f32; 2], 8>>(),
        ),
        (
            "ManyRewards<f32, [f32; 8], 8>",
            size_of::<ManyRewards<f32, [f32; 8], 8>>(),
        ),
    ];
    for (name, bytes) in lines {
        writeln!(out, "{label} size_of {name} = {bytes} bytes")?;
    }
    Ok(())
}

/// Runs both learners over the robot's stream and writes what they learn (see the crate's
/// docs). With `inject_nan`, step [`NAN_STEP`] is preceded by four corrupted samples (a NaN
/// sensation, a NaN reward, to each learner).
pub fn run<W: Write>(out: &mut W, inject_nan: bool) -> Result<Outcome, Failure> {
    writeln!(
        out,
        "anticipate on the koala robot: seed 0x{SEED:08x}, {STEPS} steps, f32; \
         paper k=400 l=0.1 gamma=0.9; many capacity {CAPACITY}"
    )?;
    let mut paper = paper()?;
    let mut many = many()?;
    let (mut corrupted, mut refused_unchanged) = (0, 0);
    let mut trajectory = Fingerprint::OFFSET;
    for sample in Robot::new(SEED).take(STEPS as usize) {
        if inject_nan && sample.step == NAN_STEP {
            let (s, r) = (sample.sensation, sample.reward);
            let checks = [
                offer(out, "paper", "sensation", &mut paper, |l| {
                    l.update(&[f32::NAN], r)
                })?,
                offer(out, "paper", "reward", &mut paper, |l| {
                    l.update(&[s], f32::NAN)
                })?,
                offer(out, "many", "sensation", &mut many, |l| {
                    l.update(&[f32::NAN], r)
                })?,
                offer(out, "many", "reward", &mut many, |l| {
                    l.update(&[s], f32::NAN)
                })?,
            ];
            corrupted += checks.len() as u32;
            refused_unchanged += checks.iter().filter(|&&ok| ok).count() as u32;
        }
        paper.update(&[sample.sensation], sample.reward)?;
        many.update(&[sample.sensation], sample.reward)?;
        let bits = u64::from(sample.sensation.to_bits()) << 32 | u64::from(sample.reward.to_bits());
        trajectory = Fingerprint::chain(trajectory, bits);
        trajectory = Fingerprint::chain(trajectory, Fingerprint::of(&paper)?.hash);
        trajectory = Fingerprint::chain(trajectory, Fingerprint::of(&many)?.hash);
        let done = sample.step + 1;
        if done % REPORT_EVERY == 0 && done != STEPS {
            write_paper(out, format_args!("step {done}"), &paper)?;
        }
    }
    let outcome = Outcome {
        paper: Fingerprint::of(&paper)?,
        many: Fingerprint::of(&many)?,
        trajectory,
        corrupted,
        refused_unchanged,
    };
    write_paper(out, "final", &paper)?;
    write_many(out, "final", &many)?;
    writeln!(out, "final paper state {}", outcome.paper)?;
    writeln!(out, "final many state {}", outcome.many)?;
    writeln!(
        out,
        "trajectory (every sample, both states after every step) fnv1a64 0x{trajectory:016x}"
    )?;
    writeln!(
        out,
        "nan refused with the state unchanged: {} of {}",
        outcome.refused_unchanged, outcome.corrupted
    )?;
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::String;

    /// The example of Marsaglia (2003), section 3: `y = 2463534242` then one step of the
    /// (13, 17, 5) generator gives 723471715.
    #[test]
    fn xorshift32_matches_marsaglia() {
        assert_eq!(XorShift32::new(2_463_534_242).next_u32(), 723_471_715);
    }

    #[test]
    fn noise_has_the_requested_mean_and_deviation() {
        let mut rng = XorShift32::new(SEED);
        let n = 100_000;
        let xs: [f64; 2] = (0..n).fold([0.0; 2], |[s, s2], _| {
            let x = f64::from(rng.noise(2.0));
            [s + x, s2 + x * x]
        });
        let mean = xs[0] / n as f64;
        let sd = (xs[1] / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((sd - 2.0).abs() < 0.03, "{sd}");
    }

    #[test]
    fn the_robot_sweeps_from_250_towards_0_then_to_500() {
        let s: [f32; 6] = [0, 1, 100, 300, 400, 500].map(Robot::position);
        assert_eq!(s, [250.0, 247.5, 0.0, 500.0, 250.0, 0.0]);
        assert_eq!(Robot::reward_at(75.0), 1.0);
        assert_eq!(Robot::reward_at(425.0), 1.0);
        assert!(Robot::reward_at(250.0) < 1e-16);
    }

    /// The firmware's claim about corrupted input: refused, and no trace left at the end.
    #[test]
    fn nan_is_refused_and_leaves_no_trace() {
        let mut out = String::new();
        let injected = run(&mut out, true).unwrap();
        assert_eq!((injected.corrupted, injected.refused_unchanged), (4, 4));
        assert_eq!(out.matches("refused (").count(), 4, "{out}");
        let clean = run(&mut String::new(), false).unwrap();
        assert_eq!(clean.corrupted, 0);
        assert_eq!((injected.paper, injected.many), (clean.paper, clean.many));
        assert_eq!(injected.trajectory, clean.trajectory);
        assert_eq!(
            injected.paper,
            Fingerprint::of(&learn_paper().unwrap()).unwrap()
        );
        assert_eq!(
            injected.many,
            Fingerprint::of(&learn_many().unwrap()).unwrap()
        );
    }

    /// A fingerprint that did not see one more sample would make "state unchanged" vacuous.
    #[test]
    fn one_more_sample_changes_the_fingerprint() {
        let mut paper = learn_paper().unwrap();
        let before = Fingerprint::of(&paper).unwrap();
        paper.update(&[250.0], 0.0).unwrap();
        assert_ne!(before, Fingerprint::of(&paper).unwrap());
        let mut many = learn_many().unwrap();
        let before = Fingerprint::of(&many).unwrap();
        many.update(&[250.0], 0.0).unwrap();
        assert_ne!(before, Fingerprint::of(&many).unwrap());
    }

    /// What the paper's Fig. 10 shows: the desired extremes at the two boxes.
    #[test]
    fn the_learners_find_both_boxes() {
        let paper = learn_paper().unwrap();
        assert!((paper.desired_min()[0] - 75.0).abs() < 5.0);
        assert!((paper.desired_max()[0] - 425.0).abs() < 5.0);
        let many = learn_many().unwrap();
        let mut rewards = many
            .ranked(anticipate::Kind::Reward)
            .map(|e| e.sensation()[0]);
        let (a, b) = (rewards.next().unwrap(), rewards.next().unwrap());
        let (lo, hi) = (a.min(b), a.max(b));
        assert!(
            (lo - 75.0).abs() < 5.0 && (hi - 425.0).abs() < 5.0,
            "{lo} {hi}"
        );
    }
}
