//! A uniform grid over a box of ℝ^D: the discretization of tabular methods.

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
    /// A grid of `bins` per dimension over the box `lo`–`hi`; `None` if the box is empty,
    /// `bins` is 0, or B^D overflows usize.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>, bins: usize) -> Option<Grid> {
        if lo.len() != hi.len()
            || lo.is_empty()
            || bins == 0
            || lo.iter().zip(&hi).any(|(a, b)| !(a < b))
        {
            return None;
        }
        let cells = bins.checked_pow(u32::try_from(lo.len()).ok()?)?;
        Some(Grid {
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
            Grid::new(vec![0.0; 40], vec![1.0; 40], 100).is_none(),
            "100^40 overflows"
        );
        assert!(Grid::new(vec![1.0], vec![1.0], 5).is_none());
    }
}
