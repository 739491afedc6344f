//! Continuous-time TD with a normalized Gaussian network (Doya 2000).

use crate::{check, Error};

/// Parameters of [`DoyaTd`], checked by [`DoyaTd::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoyaParams {
    /// Basis centres per dimension, on a regular grid from `lo` to `hi`: M^D basis
    /// functions. At least 2 (one at each end).
    pub centers: usize,
    /// Width of each Gaussian, in units of the spacing of the centres. A finite number > 0.
    pub width: f64,
    /// τ, the time constant of the discounting: V(t) = ∫ e^{−(s−t)/τ} r(s) ds. A finite
    /// number > 0, in the units of the updates' Δt.
    pub tau: f64,
    /// κ, the time constant of the eligibility traces. A finite number > 0; the Euler step
    /// of the traces decays them by 1 − Δt/κ, so Δt ≤ κ keeps them from changing sign.
    pub kappa: f64,
    /// η, the learning rate. A finite number > 0.
    pub eta: f64,
}

impl DoyaParams {
    /// The time constants and rates of Doya (2000) are positive and finite; M ≥ 2 puts a
    /// centre at each end of the box.
    fn check(&self) -> Result<(), Error> {
        if self.centers < 2 {
            return Err(Error::InvalidParameter {
                name: "centers",
                value: self.centers as f64,
                expected: "at least 2",
            });
        }
        check::positive("width", self.width)?;
        check::positive("tau", self.tau)?;
        check::positive("kappa", self.kappa)?;
        check::positive("eta", self.eta)
    }
}

/// Doya (2000), *Reinforcement learning in continuous time and space*, Neural Computation
/// 12(1), 219–245: the value V(x) = Σ_k w_k·b_k(x) on a normalized Gaussian network
/// (b_k = a_k / Σ_l a_l, a_k = exp(−Σ_d ((x_d − c_kd)/σ_d)²)), learned from the
/// continuous TD error δ(t) = r(t) − V(t)/τ + dV/dt, taken with the backward Euler
/// difference δ = r + ((1 − Δt/τ)·V(x_t) − V(x_{t−Δt}))/Δt, and eligibility traces
/// de_k/dt = −e_k/κ + ∂V/∂w_k, dw_k/dt = η·δ·e_k, each integrated with Euler steps of Δt.
#[derive(Clone, Debug, PartialEq)]
pub struct DoyaTd {
    lo: Vec<f64>,
    spacing: Vec<f64>,
    p: DoyaParams,
    weights: Vec<f64>,
    traces: Vec<f64>,
    /// V at the previous state, for the backward difference; `None` before the first step.
    previous: Option<f64>,
    basis: Vec<f64>,
    previous_basis: Vec<f64>,
    factors: Vec<f64>,
}

impl DoyaTd {
    /// A network over the box `lo`–`hi` (finite bounds, lo < hi in every dimension), with
    /// parameters `p`, refused if M^D is over `max_bases` (its cost per update grows like
    /// M^D).
    pub fn new(
        lo: Vec<f64>,
        hi: Vec<f64>,
        p: DoyaParams,
        max_bases: usize,
    ) -> Result<DoyaTd, Error> {
        check::bounds(&lo, &hi)?;
        p.check()?;
        let n = check::entries("bases", p.centers, lo.len(), max_bases)?;
        check::table("bases", n, 1)?;
        let spacing = lo
            .iter()
            .zip(&hi)
            .map(|(a, b)| (b - a) / (p.centers - 1) as f64)
            .collect();
        let factors = vec![0.0; p.centers * lo.len()];
        Ok(DoyaTd {
            lo,
            spacing,
            p,
            weights: vec![0.0; n],
            traces: vec![0.0; n],
            previous: None,
            basis: vec![0.0; n],
            previous_basis: vec![0.0; n],
            factors,
        })
    }

    /// Number of basis functions, M^D.
    pub fn bases(&self) -> usize {
        self.weights.len()
    }

    fn normalized_basis(&self, x: &[f64], factors: &mut [f64], out: &mut [f64]) {
        let m = self.p.centers;
        // a_k is separable: per-dimension factors, then products over the grid.
        for d in 0..x.len() {
            for i in 0..m {
                let c = self.lo[d] + i as f64 * self.spacing[d];
                let z = (x[d] - c) / (self.p.width * self.spacing[d]);
                factors[d * m + i] = (-z * z).exp();
            }
        }
        let mut total = 0.0;
        for (k, slot) in out.iter_mut().enumerate() {
            let (mut rest, mut a) = (k, 1.0);
            for d in 0..x.len() {
                a *= factors[d * m + rest % m];
                rest /= m;
            }
            *slot = a;
            total += a;
        }
        // Far outside every centre (some 27 σ from the nearest in one dimension, fewer in
        // several) every a_k underflows to 0 and the normalization would be 0/0: all b_k are
        // set to 0, so V = 0 there and the next step adds nothing to the traces. (The
        // network's limit out there is the nearest centre's weight; this does not extend it.)
        if total > 0.0 {
            out.iter_mut().for_each(|b| *b /= total);
        } else {
            out.iter_mut().for_each(|b| *b = 0.0);
        }
    }

    /// V(x).
    pub fn value(&self, x: &[f64]) -> f64 {
        let mut factors = vec![0.0; self.factors.len()];
        let mut b = vec![0.0; self.weights.len()];
        self.normalized_basis(x, &mut factors, &mut b);
        b.iter().zip(&self.weights).map(|(b, w)| b * w).sum()
    }

    /// The state x reached after a step of Δt during which the reward was r.
    pub fn update(&mut self, x: &[f64], r: f64, dt: f64) {
        let mut factors = std::mem::take(&mut self.factors);
        let mut basis = std::mem::take(&mut self.basis);
        self.normalized_basis(x, &mut factors, &mut basis);
        self.factors = factors;
        let v: f64 = basis.iter().zip(&self.weights).map(|(b, w)| b * w).sum();
        if let Some(v_prev) = self.previous {
            let delta = r + ((1.0 - dt / self.p.tau) * v - v_prev) / dt;
            let decay = 1.0 - dt / self.p.kappa;
            for k in 0..self.weights.len() {
                self.traces[k] = decay * self.traces[k] + dt * self.previous_basis[k];
                self.weights[k] += dt * self.p.eta * delta * self.traces[k];
            }
        }
        // V at x with the updated weights, for the next step's difference.
        let v_now: f64 = basis.iter().zip(&self.weights).map(|(b, w)| b * w).sum();
        self.previous = Some(v_now);
        self.previous_basis.copy_from_slice(&basis);
        self.basis = basis;
    }

    /// Bytes of learned state: weights, traces and the previous basis vector.
    pub fn bytes(&self) -> usize {
        3 * self.weights.len() * std::mem::size_of::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> DoyaParams {
        DoyaParams {
            centers: 11,
            width: 1.0,
            tau: 5.0,
            kappa: 0.5,
            eta: 0.5,
        }
    }

    /// A constant reward r gives V = ∫ e^{−s/τ} r ds = τ·r everywhere the state goes
    /// (measured 9.97–10.04 for τ·r = 10).
    #[test]
    fn constant_reward_gives_tau_times_r() {
        let mut net = DoyaTd::new(vec![0.0], vec![10.0], params(), 1000).unwrap();
        for t in 0..40_000 {
            let x = 5.0 + 4.0 * (t as f64 * 0.01).sin();
            net.update(&[x], 2.0, 0.1);
        }
        for x in [2.0, 5.0, 8.0] {
            let v = net.value(&[x]);
            assert!((v - 10.0).abs() < 0.5, "V({x}) = {v}, expected τ·r = 10");
        }
    }

    /// A reward at one end of a sweep: V peaks there and decays away from it with τ·speed.
    #[test]
    fn value_peaks_where_the_reward_is() {
        let mut net = DoyaTd::new(
            vec![0.0],
            vec![10.0],
            DoyaParams {
                tau: 1.0,
                ..params()
            },
            1000,
        )
        .unwrap();
        for t in 0..60_000 {
            let x = 5.0 + 4.5 * (t as f64 * 0.01).sin();
            let r = (-((x - 8.0) / 0.5).powi(2)).exp();
            net.update(&[x], r, 0.1);
        }
        let best = (0..=100)
            .map(|i| i as f64 / 10.0)
            .max_by(|a, b| net.value(&[*a]).total_cmp(&net.value(&[*b])))
            .unwrap();
        assert!((best - 8.0).abs() < 1.0, "V peaks at {best}");
        assert!(net.value(&[8.0]) > 3.0 * net.value(&[2.0]).abs());
        assert!(
            DoyaTd::new(vec![0.0; 6], vec![1.0; 6], params(), 100_000).is_err(),
            "11^6 bases over the cap"
        );
    }

    #[test]
    fn refuses_bad_parameters() {
        let e = |p: DoyaParams| DoyaTd::new(vec![0.0], vec![10.0], p, 1000).unwrap_err();
        let name = |p| match e(p) {
            Error::InvalidParameter { name, .. } => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            name(DoyaParams {
                centers: 1,
                ..params()
            }),
            "centers"
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                name(DoyaParams {
                    width: bad,
                    ..params()
                }),
                "width"
            );
            assert_eq!(
                name(DoyaParams {
                    tau: bad,
                    ..params()
                }),
                "tau"
            );
            assert_eq!(
                name(DoyaParams {
                    kappa: bad,
                    ..params()
                }),
                "kappa"
            );
            assert_eq!(
                name(DoyaParams {
                    eta: bad,
                    ..params()
                }),
                "eta"
            );
        }
        assert_eq!(
            DoyaTd::new(vec![0.0, 1.0], vec![1.0], params(), 1000).unwrap_err(),
            Error::InvalidDimensions { lo: 2, hi: 1 }
        );
        assert!(matches!(
            DoyaTd::new(vec![0.0], vec![f64::NAN], params(), 1000),
            Err(Error::InvalidBounds { dim: 0, .. })
        ));
    }

    /// Regression (issue 8, item 7): the compare harness labelled every refusal "over the
    /// cap"; only this one is, and it carries its numbers.
    #[test]
    fn over_the_cap_says_by_how_much() {
        let e = DoyaTd::new(vec![0.0; 6], vec![1.0; 6], params(), 100_000).unwrap_err();
        assert_eq!(
            e,
            Error::TooLarge {
                what: "bases",
                needed: 1_771_561.0,
                max: 100_000
            }
        );
        assert_eq!(
            e.to_string(),
            "1771561 bases needed: over the cap of 100000"
        );
        assert!(DoyaTd::new(vec![0.0; 6], vec![1.0; 6], params(), 1_771_561).is_ok());
    }

    /// The comment in `normalized_basis` says what happens where every a_k underflows.
    #[test]
    fn far_outside_every_centre_the_value_is_zero() {
        let mut net = DoyaTd::new(vec![0.0], vec![10.0], params(), 1000).unwrap();
        for t in 0..2000 {
            net.update(&[5.0 + 4.0 * (t as f64 * 0.01).sin()], 2.0, 0.1);
        }
        assert!(net.value(&[10.0]) > 1.0, "learned inside");
        assert!(
            net.value(&[30.0]) > 1.0,
            "20 widths out: still the nearest weight"
        );
        assert_eq!(net.value(&[1e4]), 0.0, "all a_k underflow");
        net.update(&[1e4], 2.0, 0.1);
        assert_eq!(net.previous, Some(0.0));
        assert!(
            net.previous_basis.iter().all(|&b| b == 0.0),
            "the next step adds Δt·b = 0 to the traces"
        );
    }
}
