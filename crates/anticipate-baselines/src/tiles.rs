//! Tile coding (Sutton & Barto 2018, §9.5.4) and linear TD(0) on it (§9.3).

use crate::{check, Error};

/// `tilings` overlapping grids over a box of ℝ^D, each of `tiles` tiles per dimension and
/// offset from the others by the asymmetric displacement (1, 3, 5, …)/tilings of a tile width
/// that §9.5.4 recommends. A point activates one tile per tiling. When the tilings hold more
/// tiles than `memory`, indices are hashed into `memory` slots, as Sutton's tiles3 does
/// (<http://incompleteideas.net/tiles/tiles3.html>): collisions then share a weight.
#[derive(Clone, Debug, PartialEq)]
pub struct TileCoder {
    lo: Vec<f64>,
    width: Vec<f64>,
    tilings: usize,
    side: usize,
    per_tiling: Option<usize>,
    size: usize,
}

impl TileCoder {
    /// A coder over the box `lo`–`hi` (finite bounds, lo < hi in every dimension) with
    /// `tilings` ≥ 1 tilings of `tiles` ≥ 1 tiles per dimension, using at most `memory` ≥ 1
    /// weights (hashed into them when the tilings hold more tiles).
    pub fn new(
        lo: Vec<f64>,
        hi: Vec<f64>,
        tilings: usize,
        tiles: usize,
        memory: usize,
    ) -> Result<TileCoder, Error> {
        check::bounds(&lo, &hi)?;
        check::nonzero("tilings", tilings)?;
        check::nonzero("tiles", tiles)?;
        check::nonzero("memory", memory)?;
        check::table("weights", memory, 1)?;
        let width: Vec<f64> = lo
            .iter()
            .zip(&hi)
            .map(|(a, b)| (b - a) / tiles as f64)
            .collect();
        // One more tile per dimension than the range needs: offsets push points past the end.
        let side = tiles + 1;
        let per_tiling = check::entries("tiles", side, lo.len(), usize::MAX).ok();
        let (per_tiling, size) = match per_tiling.and_then(|p| p.checked_mul(tilings)) {
            Some(total) if total <= memory => (per_tiling, total),
            _ => (None, memory),
        };
        Ok(TileCoder {
            lo,
            width,
            tilings,
            side,
            per_tiling,
            size,
        })
    }

    /// Number of tilings (active tiles per point).
    pub fn tilings(&self) -> usize {
        self.tilings
    }

    /// Number of weights a linear learner on this coder needs.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether indices are hashed (the tilings hold more tiles than the memory).
    pub fn hashed(&self) -> bool {
        self.per_tiling.is_none()
    }

    /// The active tile of each tiling for point `x`, into `out` (length `tilings`).
    pub fn tiles(&self, x: &[f64], out: &mut [usize]) {
        let n = self.tilings as f64;
        for (t, slot) in out.iter_mut().enumerate().take(self.tilings) {
            let mut index: usize = 0;
            let mut hash: u64 = 0x9E37_79B9_7F4A_7C15 ^ t as u64;
            for (d, ((&xd, &lo), &width)) in x.iter().zip(&self.lo).zip(&self.width).enumerate() {
                let offset = ((t * (2 * d + 1)) as f64 / n).fract();
                let u = (xd - lo) / width + offset;
                let c = (u.floor().max(0.0) as usize).min(self.side - 1);
                // Wraps only when the coder hashes, which leaves `index` unused.
                index = index.wrapping_mul(self.side).wrapping_add(c);
                hash = splitmix(hash ^ c as u64);
            }
            *slot = match self.per_tiling {
                Some(per) => t * per + index,
                None => (hash % self.size as u64) as usize,
            };
        }
    }
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014), a cheap well-mixed hash.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Linear TD(0) on tile features (semi-gradient TD, Sutton & Barto §9.3): V(x) = Σ w over the
/// active tiles; each active weight moves by (α/tilings)·δ with δ = r + γ·V(x′) − V(x). With
/// γ = 0 it estimates the immediate reward E[r | x].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearTd {
    coder: TileCoder,
    weights: Vec<f64>,
    alpha: f64,
    gamma: f64,
    active: Vec<usize>,
    next: Vec<usize>,
}

impl LinearTd {
    /// Weights all 0; α ∈ (0, 1] is the step for one whole feature vector, split among the
    /// tilings: α = 1 moves V(x) all the way to its target (§9.5.4's one-trial learning, its
    /// α = 1/n), if no two active tiles share a weight. Discount γ ∈ [0, 1].
    pub fn new(coder: TileCoder, alpha: f64, gamma: f64) -> Result<LinearTd, Error> {
        check::step_size(alpha)?;
        check::discount(gamma)?;
        let n = coder.tilings();
        Ok(LinearTd {
            weights: vec![0.0; coder.size()],
            coder,
            alpha,
            gamma,
            active: vec![0; n],
            next: vec![0; n],
        })
    }

    /// V(x).
    pub fn value(&self, x: &[f64]) -> f64 {
        let mut tiles = vec![0; self.coder.tilings()];
        self.coder.tiles(x, &mut tiles);
        tiles.iter().map(|&i| self.weights[i]).sum()
    }

    /// One transition x → x′ (`None`: terminal) with reward r.
    pub fn update(&mut self, x: &[f64], r: f64, next: Option<&[f64]>) {
        self.coder.tiles(x, &mut self.active);
        let v: f64 = self.active.iter().map(|&i| self.weights[i]).sum();
        let v_next = match next {
            Some(n) if self.gamma != 0.0 => {
                self.coder.tiles(n, &mut self.next);
                self.next.iter().map(|&i| self.weights[i]).sum()
            }
            _ => 0.0,
        };
        let step = self.alpha / self.coder.tilings() as f64 * (r + self.gamma * v_next - v);
        for &i in &self.active {
            self.weights[i] += step;
        }
    }

    /// Bytes of learned state: one f64 per weight.
    pub fn bytes(&self) -> usize {
        self.weights.len() * std::mem::size_of::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn one_tile_per_tiling_shared_by_neighbours() {
        let c = TileCoder::new(vec![0.0, 0.0], vec![1.0, 1.0], 8, 10, 1 << 20).unwrap();
        assert!(!c.hashed());
        let (mut a, mut b, mut far) = ([0; 8], [0; 8], [0; 8]);
        c.tiles(&[0.50, 0.50], &mut a);
        c.tiles(&[0.51, 0.50], &mut b);
        c.tiles(&[0.90, 0.10], &mut far);
        let mut sorted = a.to_vec();
        sorted.dedup();
        assert_eq!(sorted.len(), 8, "one distinct tile per tiling");
        assert!(
            a.iter().zip(&b).filter(|(x, y)| x == y).count() >= 6,
            "{a:?} {b:?}"
        );
        assert_eq!(a.iter().zip(&far).filter(|(x, y)| x == y).count(), 0);
        let h = TileCoder::new(vec![0.0; 6], vec![1.0; 6], 8, 10, 4096).unwrap();
        assert!(h.hashed() && h.size() == 4096);
    }

    /// Supervised (γ = 0) LMS on sin over [0, 2π]: tile coding's textbook use (§9.5.4).
    #[test]
    fn learns_a_smooth_function() {
        let coder = TileCoder::new(vec![0.0], vec![std::f64::consts::TAU], 8, 10, 1 << 16).unwrap();
        let mut td = LinearTd::new(coder, 0.1, 0.0).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(954);
        for _ in 0..50_000 {
            let x = rng.random::<f64>() * std::f64::consts::TAU;
            td.update(&[x], x.sin(), None);
        }
        let worst = (0..=100)
            .map(|i| i as f64 * std::f64::consts::TAU / 100.0)
            .map(|x| (td.value(&[x]) - x.sin()).abs())
            .fold(0.0, f64::max);
        // Resolution: 80 tile pieces over 2π; measured 0.043 at the worst point.
        assert!(worst < 0.1, "max error {worst}");
    }

    #[test]
    fn refuses_bad_parameters() {
        let coder = |lo: Vec<f64>, tilings, tiles, memory| {
            TileCoder::new(lo, vec![1.0; 2], tilings, tiles, memory)
        };
        let name = |r: Result<TileCoder, Error>| match r {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(coder(vec![0.0; 2], 0, 10, 100)), "tilings");
        assert_eq!(name(coder(vec![0.0; 2], 8, 0, 100)), "tiles");
        assert_eq!(name(coder(vec![0.0; 2], 8, 10, 0)), "memory");
        assert_eq!(
            coder(vec![0.0; 3], 8, 10, 100).unwrap_err(),
            Error::InvalidDimensions { lo: 3, hi: 2 }
        );
        assert_eq!(
            coder(vec![0.0, 1.0], 8, 10, 100).unwrap_err(),
            Error::InvalidBounds {
                dim: 1,
                lo: 1.0,
                hi: 1.0
            }
        );
        assert!(matches!(
            coder(vec![0.0; 2], 8, 10, usize::MAX),
            Err(Error::TooLarge {
                what: "weights",
                ..
            })
        ));
        let td =
            |alpha, gamma| LinearTd::new(coder(vec![0.0; 2], 8, 10, 100).unwrap(), alpha, gamma);
        let learner = |r: Result<LinearTd, Error>| match r {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(learner(td(0.0, 0.0)), "alpha");
        assert_eq!(learner(td(1.5, 0.0)), "alpha");
        assert_eq!(learner(td(0.1, 2.0)), "gamma");
        assert!(td(1.0, 1.0).is_ok());
    }

    /// More tiles per tiling than a usize counts: hashed, as any coder over its memory.
    /// Regression: `tiles` computed the unhashed index anyway and overflowed (a panic in
    /// debug builds).
    #[test]
    fn tilings_too_many_to_count_are_hashed() {
        let c = TileCoder::new(vec![0.0; 40], vec![1.0; 40], 4, 99, 1024).unwrap();
        assert!(c.hashed() && c.size() == 1024);
        let mut out = [0; 4];
        c.tiles(&[0.5; 40], &mut out);
        assert!(out.iter().all(|&i| i < 1024));
    }
}
