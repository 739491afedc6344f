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
//! the comparison finds where it anticipates the rewards.

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]
// `!(a < b)` is how a NaN bound is refused along with an empty box.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod doya;
mod grid;
mod qlearning;
mod td;
mod tiles;

pub use doya::{DoyaParams, DoyaTd};
pub use grid::Grid;
pub use qlearning::QLearning;
pub use td::TabularTd;
pub use tiles::{LinearTd, TileCoder};
