//! How the agent's actions change its sensations, learnt from its own experience:
//! recursive least squares of ds/dt ≈ J·a with *directional* forgetting (Kulhavý &
//! Kárný, "Tracking of slowly varying parameters by directional forgetting", IFAC World
//! Congress 1984; Bittanti, Bolzern & Campi, IEEE TAC 35(11), 1990): the information
//! gathered along the direction of the current action is discounted by λ^dt, that along
//! other directions is kept. With forgetting, J is the *local* Jacobian: where the
//! sensation is a nonlinear function of the position (distances to landmarks), it follows
//! the robot. Directional rather than exponential forgetting, because an exploring robot
//! holds one direction for long stretches: exponential forgetting would forget the other
//! directions and let noise take their estimate anywhere (the covariance wind-up of
//! Åström & Wittenmark, *Adaptive Control*, 2nd ed., §11.2).

use crate::array::Array;
use serde::{Deserialize, Serialize};

/// The model: J (D rows of A), and the information matrix R (A × A, the inverse of the
/// RLS covariance).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Model<const D: usize, const A: usize> {
    /// Row i: how fast sensation i changes per unit of each action component.
    pub(crate) jacobian: Array<Array<f64, A>, D>,
    info: Array<Array<f64, A>, A>,
    /// Time over which it has been fed.
    pub(crate) time: f64,
}

impl<const D: usize, const A: usize> Model<D, A> {
    /// An empty model; `scale[j]` is the size of action component j (its half-range): the
    /// prior weighs as one action of that size (towards J = 0).
    pub(crate) fn new(scale: &[f64; A]) -> Self {
        let mut info = Array([Array([0.0; A]); A]);
        for j in 0..A {
            info[j][j] = scale[j] * scale[j];
        }
        Model {
            jacobian: Array([Array([0.0; A]); D]),
            info,
            time: 0.0,
        }
    }

    /// For a state read back: every number finite, the information matrix with a
    /// positive diagonal (it starts at the half-ranges' squares and only grows), the time
    /// ≥ 0. The field at fault, named.
    pub(crate) fn check(&self) -> Result<(), &'static str> {
        if !self
            .jacobian
            .0
            .iter()
            .flat_map(|r| r.0.iter())
            .all(|v| v.is_finite())
        {
            return Err("model.jacobian: expected finite numbers");
        }
        let info_ok = self
            .info
            .0
            .iter()
            .flat_map(|r| r.0.iter())
            .all(|v| v.is_finite())
            && (0..A).all(|j| self.info[j][j] > 0.0);
        if !info_ok {
            return Err("model.info: expected finite numbers and a diagonal > 0");
        }
        if !(self.time >= 0.0 && self.time.is_finite()) {
            return Err("model.time: expected a finite time ≥ 0");
        }
        Ok(())
    }

    /// J·a: the rate of change of the sensations that action `a` is expected to give.
    pub(crate) fn predict(&self, a: &[f64; A]) -> [f64; D] {
        core::array::from_fn(|i| (0..A).map(|j| self.jacobian[i][j] * a[j]).sum())
    }

    /// Learns that action `a` made the sensations change at rate `rate`, over `dt` with a
    /// forgetting factor `lambda` per unit of time.
    pub(crate) fn update(&mut self, a: &[f64; A], rate: &[f64; D], lambda: f64, dt: f64) {
        let mu = 1.0 - libm::pow(lambda, dt);
        let mut ra = [0.0; A];
        for (i, row) in self.info.0.iter().enumerate() {
            ra[i] = (0..A).map(|j| row[j] * a[j]).sum();
        }
        let ara: f64 = (0..A).map(|j| a[j] * ra[j]).sum();
        for i in 0..A {
            for j in 0..A {
                if ara > 0.0 {
                    // Forget a share μ of the information along a only.
                    self.info[i][j] -= mu * ra[i] * ra[j] / ara;
                }
                self.info[i][j] += a[i] * a[j];
            }
        }
        let mut m = self.info.0.map(|row| row.0);
        let mut gain = *a;
        let trace: f64 = (0..A).map(|j| m[j][j]).sum();
        if solve(&mut m, &mut gain, 1e-12 * trace).is_some() {
            let predicted = self.predict(a);
            let mut jacobian = self.jacobian;
            for (i, row) in jacobian.0.iter_mut().enumerate() {
                let error = rate[i] - predicted[i];
                for j in 0..A {
                    row[j] += gain[j] * error;
                }
            }
            // A change of sensation near f64::MAX (a sensor's fault, not a motion) would
            // leave ∞ or NaN in the model: such a sample teaches nothing.
            if jacobian
                .0
                .iter()
                .all(|row| row.0.iter().all(|v| v.is_finite()))
            {
                self.jacobian = jacobian;
            }
        }
        self.time = (self.time + dt).min(f64::MAX);
    }

    /// The action a, least squares, that makes the sensations change by `delta` in one
    /// unit of time: (JᵀJ + εI) a = Jᵀ·delta, ε a millionth of JᵀJ's trace (a ridge so
    /// that a direction the model has not learnt gets no action). `None` while JᵀJ is
    /// singular.
    #[cfg(test)]
    pub(crate) fn inverse(&self, delta: &[f64; D]) -> Option<[f64; A]> {
        Some(self.inverter()?.apply(delta))
    }

    /// `Model::inverse` for many `delta`s of one model: JᵀJ + εI is eliminated once, and
    /// each `delta` then costs its right-hand side and the same steps [`solve`] takes on it
    /// (the same bits as solving afresh: the elimination does not depend on the right-hand
    /// side). `None` while JᵀJ is singular.
    pub(crate) fn inverter(&self) -> Option<Inverter<D, A>> {
        let mut m = [[0.0; A]; A];
        let mut trace = 0.0;
        for i in 0..A {
            for j in 0..A {
                m[i][j] = (0..D)
                    .map(|k| self.jacobian[k][i] * self.jacobian[k][j])
                    .sum();
            }
            trace += m[i][i];
        }
        if !(trace > 0.0) {
            return None;
        }
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += 1e-6 * trace;
        }
        let (pivots, factors) = eliminate(&mut m, 1e-9 * trace)?;
        Some(Inverter {
            jacobian: self.jacobian,
            upper: m,
            pivots,
            factors,
        })
    }

    /// The smallest singular value of J squared, relative to the largest diagonal of
    /// JᵀJ: how well every action direction is known (1 for J = I).
    pub(crate) fn conditioning(&self) -> f64 {
        // For A ≤ 2, the eigenvalues of JᵀJ exactly; beyond, the smallest pivot of its
        // Cholesky factorisation (a lower bound of the smallest eigenvalue up to a factor).
        let mut m = [[0.0; A]; A];
        for i in 0..A {
            for j in 0..A {
                m[i][j] = (0..D)
                    .map(|k| self.jacobian[k][i] * self.jacobian[k][j])
                    .sum();
            }
        }
        let largest = (0..A).map(|i| m[i][i]).fold(0.0, f64::max);
        if !(largest > 0.0) {
            return 0.0;
        }
        if A == 1 {
            return 1.0;
        }
        if A == 2 {
            let (a, b, c) = (m[0][0], m[0][1], m[1][1]);
            let mean = 0.5 * (a + c);
            let gap = libm::sqrt(0.25 * (a - c) * (a - c) + b * b);
            return (mean - gap) / (mean + gap);
        }
        let mut smallest = f64::INFINITY;
        for k in 0..A {
            let pivot = m[k][k];
            if !(pivot > 0.0) {
                return 0.0;
            }
            smallest = smallest.min(pivot);
            for i in k + 1..A {
                let f = m[i][k] / pivot;
                for j in k..A {
                    m[i][j] -= f * m[k][j];
                }
            }
        }
        smallest / largest
    }
}

/// Solves m·x = rhs in place (x into `rhs`), Gaussian elimination with partial pivoting;
/// `None` if a pivot is below `tiny`.
pub(crate) fn solve<const A: usize>(
    m: &mut [[f64; A]; A],
    rhs: &mut [f64; A],
    tiny: f64,
) -> Option<()> {
    let (pivots, factors) = eliminate(m, tiny)?;
    substitute(m, &pivots, &factors, rhs);
    Some(())
}

/// The elimination of [`solve`], on `m` alone: `m` becomes upper triangular; returns the
/// row swapped in at each step and the factor of each row at each step, for
/// [`substitute`] to apply to a right-hand side.
#[allow(clippy::type_complexity)]
fn eliminate<const A: usize>(
    m: &mut [[f64; A]; A],
    tiny: f64,
) -> Option<([usize; A], [[f64; A]; A])> {
    let mut pivots = [0; A];
    let mut factors = [[0.0; A]; A];
    for k in 0..A {
        let pivot = (k..A).max_by(|&i, &j| m[i][k].abs().total_cmp(&m[j][k].abs()))?;
        if !(m[pivot][k].abs() > tiny) {
            return None;
        }
        m.swap(k, pivot);
        pivots[k] = pivot;
        for i in k + 1..A {
            let f = m[i][k] / m[k][k];
            for j in k..A {
                m[i][j] -= f * m[k][j];
            }
            factors[k][i] = f;
        }
    }
    Some((pivots, factors))
}

/// [`solve`]'s steps on the right-hand side, after [`eliminate`] made `upper` of its
/// matrix: the same swaps and subtractions in the same order, then back substitution.
fn substitute<const A: usize>(
    upper: &[[f64; A]; A],
    pivots: &[usize; A],
    factors: &[[f64; A]; A],
    rhs: &mut [f64; A],
) {
    for k in 0..A {
        rhs.swap(k, pivots[k]);
        for i in k + 1..A {
            rhs[i] -= factors[k][i] * rhs[k];
        }
    }
    for k in (0..A).rev() {
        let s: f64 = (k + 1..A).map(|j| upper[k][j] * rhs[j]).sum();
        rhs[k] = (rhs[k] - s) / upper[k][k];
    }
}

/// A model's JᵀJ + εI, eliminated once ([`Model::inverter`]).
pub(crate) struct Inverter<const D: usize, const A: usize> {
    jacobian: Array<Array<f64, A>, D>,
    upper: [[f64; A]; A],
    pivots: [usize; A],
    factors: [[f64; A]; A],
}

impl<const D: usize, const A: usize> Inverter<D, A> {
    /// The action a, least squares, that makes the sensations change by `delta` in one
    /// unit of time: (JᵀJ + εI) a = Jᵀ·delta, as `Model::inverse` solves it.
    pub(crate) fn apply(&self, delta: &[f64; D]) -> [f64; A] {
        let mut rhs: [f64; A] =
            core::array::from_fn(|i| (0..D).map(|k| self.jacobian[k][i] * delta[k]).sum());
        substitute(&self.upper, &self.pivots, &self.factors, &mut rhs);
        rhs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_fixed_jacobian_from_varied_actions() {
        let truth = [[1.0, 0.5], [-0.3, 2.0], [0.0, 1.0]];
        let mut m = Model::<3, 2>::new(&[2.5, 2.5]);
        for t in 0..200 {
            let a = [
                2.5 * libm::sin(t as f64 * 0.7),
                2.5 * libm::cos(t as f64 * 1.3),
            ];
            let rate = truth.map(|r| r[0] * a[0] + r[1] * a[1]);
            m.update(&a, &rate, 0.98, 1.0);
        }
        // Noise-free data: what is left is the prior P₀'s pull, which decays as λ^t
        // (0.98^200 ≈ 2 %) against the data's weight.
        for (row, want) in m.jacobian.0.iter().zip(truth) {
            for j in 0..2 {
                assert!((row[j] - want[j]).abs() < 1e-2, "{row:?} vs {want:?}");
            }
        }
        // J·(1, 0.5): the inverse finds the action back.
        let a = m.inverse(&[1.25, 0.7, 0.5]).unwrap();
        assert!(
            (a[0] - 1.0).abs() < 1e-2 && (a[1] - 0.5).abs() < 1e-2,
            "{a:?}"
        );
        assert!(m.conditioning() > 0.1);
    }

    #[test]
    fn tracks_a_jacobian_that_changes() {
        let mut m = Model::<1, 1>::new(&[1.0]);
        for t in 0..400 {
            let a = [if t % 2 == 0 { 1.0 } else { -0.5 }];
            let gain = if t < 200 { 1.0 } else { -2.0 };
            m.update(&a, &[gain * a[0]], 0.95, 1.0);
        }
        // The first 200 steps weigh 0.95^200 ≈ 4·10⁻⁵ of the estimate by the end.
        assert!((m.jacobian[0][0] + 2.0).abs() < 1e-3, "{:?}", m.jacobian);
    }

    #[test]
    fn holding_one_direction_does_not_unlearn_the_other() {
        // Learn J = I from varied actions, then push along x only for 2000 steps with
        // noisy changes: directional forgetting keeps what was learnt about y (exponential
        // forgetting would let the noise take it anywhere).
        let mut m = Model::<2, 2>::new(&[2.5, 2.5]);
        for t in 0..200 {
            let a = [
                2.5 * libm::sin(t as f64 * 0.7),
                2.5 * libm::cos(t as f64 * 1.3),
            ];
            m.update(&a, &a, 0.98, 1.0);
        }
        let mut noise = crate::rng::SplitMix64::new(9);
        for _ in 0..2000 {
            let a = [2.5, 0.01 * noise.symmetric()];
            let rate = [
                a[0] + 2.0 * noise.symmetric(),
                a[1] + 2.0 * noise.symmetric(),
            ];
            m.update(&a, &rate, 0.98, 1.0);
        }
        let j = m.jacobian;
        assert!((j[1][1] - 1.0).abs() < 0.1 && j[0][1].abs() < 0.1, "{j:?}");
        assert!((j[0][0] - 1.0).abs() < 0.2, "{j:?}");
    }

    /// Solving (JᵀJ + εI) a = Jᵀ·delta afresh, as the model did before it kept an
    /// [`Inverter`]: the reference the inverter must match bit for bit.
    fn inverse_afresh<const D: usize, const A: usize>(
        m: &Model<D, A>,
        delta: &[f64; D],
    ) -> Option<[f64; A]> {
        let mut jtj = [[0.0; A]; A];
        let mut rhs = [0.0; A];
        let mut trace = 0.0;
        for i in 0..A {
            for j in 0..A {
                jtj[i][j] = (0..D).map(|k| m.jacobian[k][i] * m.jacobian[k][j]).sum();
            }
            rhs[i] = (0..D).map(|k| m.jacobian[k][i] * delta[k]).sum();
            trace += jtj[i][i];
        }
        if !(trace > 0.0) {
            return None;
        }
        for (i, row) in jtj.iter_mut().enumerate() {
            row[i] += 1e-6 * trace;
        }
        // Gaussian elimination with partial pivoting on the matrix and the right-hand side
        // together, as `solve` was written before it was split: independent of
        // `eliminate` and `substitute`, which it checks.
        let tiny = 1e-9 * trace;
        for k in 0..A {
            let pivot = (k..A).max_by(|&i, &j| jtj[i][k].abs().total_cmp(&jtj[j][k].abs()))?;
            if !(jtj[pivot][k].abs() > tiny) {
                return None;
            }
            jtj.swap(k, pivot);
            rhs.swap(k, pivot);
            for i in k + 1..A {
                let f = jtj[i][k] / jtj[k][k];
                for j in k..A {
                    jtj[i][j] -= f * jtj[k][j];
                }
                rhs[i] -= f * rhs[k];
            }
        }
        for k in (0..A).rev() {
            let s: f64 = (k + 1..A).map(|j| jtj[k][j] * rhs[j]).sum();
            rhs[k] = (rhs[k] - s) / jtj[k][k];
        }
        Some(rhs)
    }

    fn inverter_matches<const D: usize, const A: usize>(seed: u64) {
        let mut rng = crate::rng::SplitMix64::new(seed);
        for _ in 0..2000 {
            let mut m = Model::<D, A>::new(&[1.0; A]);
            // Entries over many scales, some rows or columns zero (singular, or nearly).
            for i in 0..D {
                for j in 0..A {
                    let scale = libm::exp(rng.symmetric() * 20.0);
                    m.jacobian[i][j] = if rng.uniform() < 0.1 {
                        0.0
                    } else {
                        rng.symmetric() * scale
                    };
                }
            }
            let inverter = m.inverter();
            for _ in 0..4 {
                let delta: [f64; D] = core::array::from_fn(|_| rng.symmetric() * 1e3);
                let got = inverter.as_ref().map(|f| f.apply(&delta));
                let want = inverse_afresh(&m, &delta);
                assert_eq!(
                    got.map(|a| a.map(f64::to_bits)),
                    want.map(|a| a.map(f64::to_bits)),
                    "J {:?}, delta {delta:?}",
                    m.jacobian
                );
            }
        }
    }

    /// One elimination for many right-hand sides gives the bits of solving each afresh
    /// (pivots, swaps and subtractions in the same order), at the agent's shapes and a
    /// larger one, singular models included.
    #[test]
    fn an_inverter_gives_the_bits_of_solving_afresh() {
        inverter_matches::<2, 2>(1);
        inverter_matches::<3, 2>(2);
        inverter_matches::<1, 1>(3);
        inverter_matches::<5, 4>(4);
    }

    #[test]
    fn an_unlearnt_model_has_no_inverse() {
        let m = Model::<2, 2>::new(&[1.0, 1.0]);
        assert_eq!(m.inverse(&[1.0, 1.0]), None);
        assert_eq!(m.conditioning(), 0.0);
    }
}
