//! A uniform grid over a box of ℝ^D: the discretization of tabular methods.

use crate::{check, Error};

/// B bins per dimension over `[lo_d, hi_d]`: B^D cells. Points outside are clamped to the
/// border cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    lo: Vec<f64>,
    hi: Vec<f64>,
    bins: usize,
    cells: usize,
}

impl Grid {
    /// A grid of `bins` ≥ 1 per dimension over the box `lo`–`hi` (finite bounds, lo < hi in
    /// every dimension). Refused if B^D does not fit a usize.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>, bins: usize) -> Result<Grid, Error> {
        check::bounds(&lo, &hi)?;
        check::nonzero("bins", bins)?;
        let cells = check::entries("cells", bins, lo.len(), usize::MAX)?;
        Ok(Grid {
            lo,
            hi,
            bins,
            cells,
        })
    }

    /// Cells a table over this grid needs: B^D.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Bins per dimension.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Dimensions.
    pub fn dims(&self) -> usize {
        self.lo.len()
    }

    /// The bin of coordinate `x` along dimension `d`.
    pub fn bin(&self, d: usize, x: f64) -> usize {
        let u = (x - self.lo[d]) / (self.hi[d] - self.lo[d]);
        ((u * self.bins as f64).floor().max(0.0) as usize).min(self.bins - 1)
    }

    /// The cell of point `x` (row-major, dimension 0 fastest).
    pub fn index(&self, x: &[f64]) -> usize {
        let mut index = 0;
        for d in (0..self.dims()).rev() {
            index = index * self.bins + self.bin(d, x[d]);
        }
        index
    }

    /// The centre of bin `b` along dimension `d`.
    pub fn center(&self, d: usize, b: usize) -> f64 {
        self.lo[d] + (b as f64 + 0.5) * (self.hi[d] - self.lo[d]) / self.bins as f64
    }

    /// The bin along dimension 0 of cell `index`.
    pub fn bin0(&self, index: usize) -> usize {
        index % self.bins
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_indices() {
        let g = Grid::new(vec![0.0, 0.0], vec![10.0, 1.0], 5).unwrap();
        assert_eq!(g.cells(), 25);
        assert_eq!(g.index(&[0.0, 0.0]), 0);
        assert_eq!(g.index(&[9.99, 0.0]), 4);
        assert_eq!(g.index(&[0.0, 0.99]), 20);
        assert_eq!(g.index(&[-5.0, 7.0]), 20, "clamped");
        assert_eq!(g.bin0(g.index(&[6.0, 0.5])), 3);
        assert_eq!(g.center(0, 0), 1.0);
        assert!(
            Grid::new(vec![0.0; 40], vec![1.0; 40], 100).is_err(),
            "100^40 overflows"
        );
        assert!(Grid::new(vec![1.0], vec![1.0], 5).is_err());
    }

    #[test]
    fn refusals_name_the_bad_value() {
        let e = |lo: Vec<f64>, hi: Vec<f64>, bins| Grid::new(lo, hi, bins).unwrap_err();
        assert_eq!(
            e(vec![0.0, 0.0], vec![1.0], 5),
            Error::InvalidDimensions { lo: 2, hi: 1 }
        );
        assert_eq!(
            e(vec![], vec![], 5),
            Error::InvalidDimensions { lo: 0, hi: 0 }
        );
        assert_eq!(
            e(vec![0.0, 2.0], vec![1.0, 1.0], 5),
            Error::InvalidBounds {
                dim: 1,
                lo: 2.0,
                hi: 1.0
            }
        );
        assert!(matches!(
            e(vec![f64::NAN], vec![1.0], 5),
            Error::InvalidBounds { dim: 0, .. }
        ));
        assert!(matches!(
            e(vec![0.0], vec![f64::INFINITY], 5),
            Error::InvalidBounds { dim: 0, .. }
        ));
        assert!(
            matches!(
                e(vec![-1e308], vec![1e308], 5),
                Error::InvalidBounds { dim: 0, .. }
            ),
            "a width of 2e308 overflows"
        );
        assert_eq!(
            e(vec![0.0], vec![1.0], 0),
            Error::InvalidParameter {
                name: "bins",
                value: 0.0,
                expected: "at least 1"
            }
        );
        match e(vec![0.0; 40], vec![1.0; 40], 100) {
            Error::TooLarge { what, needed, max } => {
                assert_eq!((what, max), ("cells", usize::MAX));
                assert!((needed / 1e80 - 1.0).abs() < 1e-12, "{needed}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            e(vec![0.0], vec![-1.0], 5).to_string(),
            "invalid bounds [0, -1] along dimension 0: expected finite lo < hi"
        );
    }
}
