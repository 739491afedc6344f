//! Baselines for the comparison the paper argues (issue 5): methods that learn values over a
//! representation of the state space, each a textbook implementation tested on its textbook
//! case before it is compared with anything.
//!
//! - [`Grid`]: a uniform discretization of a box of ℝ^D into B^D cells.
//! - [`TabularTd`]: TD(0) on cells (Sutton & Barto 2018, §6.1, eq. 6.2); γ = 0 makes it a
//!   running estimate of the immediate reward of each cell.
//! - [`QLearning`]: tabular Q-learning (Watkins 1989; Sutton & Barto §6.5, eq. 6.8).
//! - [`TileCoder`] and [`LinearTd`]: tile coding (Sutton & Barto §9.5.4; Sutton's tiles3,
//!   <http://incompleteideas.net/tiles/tiles3.html>) with linear TD(0) (§9.3, semi-gradient).
//! - [`DoyaTd`]: continuous-time TD with a normalized Gaussian network (Doya 2000,
//!   *Reinforcement learning in continuous time and space*, Neural Computation 12(1)).
//!
//! Every method exposes its memory in bytes and a value read-out at any point, from which
//! the comparison finds where it anticipates the rewards. Every constructor checks its
//! parameters once, before allocating, and refuses a bad one with an [`Error`] that names it
//! and its value, or, for a representation over its cap, the entries it would need.
//!
//! ```
//! use anticipate_baselines::{Error, Grid, TabularTd};
//! // The robot's sensation range in 50 cells, each with a running mean of its reward.
//! let grid = Grid::new(vec![0.0], vec![500.0], 50)?;
//! let mut td = TabularTd::new(grid.cells(), 0.1, 0.0)?;
//! for _ in 0..100 {
//!     td.update(grid.index(&[75.0]), 1.0, None);
//! }
//! assert!((td.value(grid.index(&[76.0])) - 1.0).abs() < 1e-4);
//! // Three dimensions at the same resolution need 50³ cells; γ above 1 is refused.
//! assert_eq!(Grid::new(vec![0.0; 3], vec![500.0; 3], 50)?.cells(), 125_000);
//! assert!(matches!(
//!     TabularTd::new(10, 0.1, 1.5),
//!     Err(Error::InvalidParameter { name: "gamma", .. })
//! ));
//! # Ok::<(), Error>(())
//! ```

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]
// `!(a < b)` is how a NaN bound is refused along with an empty box.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod check;
mod control;
mod doya;
mod error;
mod grid;
mod qlearning;
mod sarsa;
mod td;
mod tiles;

pub use control::QControl;
pub use doya::{DoyaParams, DoyaTd};
pub use error::Error;
pub use grid::Grid;
pub use qlearning::QLearning;
pub use sarsa::SarsaLambda;
pub use td::TabularTd;
pub use tiles::{LinearTd, TileCoder};
