//! Environments for the `anticipate` learner.
//!
//! [`Koala`] is the paper's section 3: a robot moving alternately forwards and backwards in
//! front of a landmark box. Its sensation S is the frontal distance reading; its reward
//! comes from its right-hand sensor, which sees boxes on its right at S ≈ 75 and S ≈ 425
//! (Fig. 9). [`KoalaParams`] holds every detail the paper leaves open, with defaults
//! justified in its docs; any number of boxes of any heights makes a corridor of rewards and
//! punishments. [`Arena`] is the same in two dimensions: a point robot on a random-waypoint
//! walk among Gaussian rewards and punishments ([`ArenaParams`]), sensing its position or
//! its distances to landmarks. Randomness comes only from a seeded [`rand_pcg::Pcg64`] and every
//! function of a float comes from `libm` (the reward curve's `exp`, the normal noise's `exp`
//! and `ln`), so a run is reproducible from its seed, to the bit, on any platform.
//!
//! ```
//! use anticipate_sim::{Koala, KoalaParams};
//! let robot = Koala::new(KoalaParams::default(), 7)?;
//! let first: Vec<_> = robot.take(3).collect();
//! assert_eq!(first[0].t, 0);
//! # Ok::<(), anticipate_sim::ParamError>(())
//! ```

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]

mod arena;
pub mod control;
mod exp;
mod koala;
mod normal;
mod shown;

pub use arena::{Arena, ArenaParams, ArenaSample, Bump, Sensing};
pub use koala::{Heading, Koala, KoalaParams, ParamError, Sample};
