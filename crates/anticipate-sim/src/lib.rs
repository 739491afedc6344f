//! Environments for the `anticipate` learner.
//!
//! [`Koala`] is the paper's section 3: a robot moving alternately forwards and backwards in
//! front of a landmark box. Its sensation S is the frontal distance reading; its reward
//! comes from its right-hand sensor, which sees boxes on its right at S ≈ 75 and S ≈ 425
//! (Fig. 9). [`KoalaParams`] holds every detail the paper leaves open, with defaults
//! justified in its docs; any number of boxes of any heights makes a corridor of rewards and
//! punishments. [`Arena`] is the same in two dimensions: a point robot on a random-waypoint
//! walk among Gaussian rewards and punishments ([`ArenaParams`]), sensing its position or
//! its distances to landmarks.
//!
//! Four simulators give logs of other scales, for learning from data whose units are not the
//! paper's (issue 11). Each is an endless iterator of [`Row`]s (time, sensation components,
//! reward, episode) from a checked parameter struct and a seed, names its sensation columns
//! in `COLUMNS`, and states its ground truth, the [`RewardedState`] where the reward is
//! highest, in its parameters' `rewarded_state()`:
//!
//! | simulator | sensation (scale) | reward (scale) | rewarded state |
//! |---|---|---|---|
//! | [`Pendulum`]: Gymnasium's Pendulum-v1, swing-up policy | cos θ, sin θ (1), θ̇ (8) | −16…0 | upright at rest, (1, 0, 0) |
//! | [`MountainCar`]: MountainCarContinuous-v0, energy pumping | position (1), velocity (10⁻²) | +100 at the goal, −0.1·u² | x ≥ 0.45, v ≥ 0 |
//! | [`Furnace`]: a lumped furnace, random firing schedule | temperature (10³ K) | a 0.02 bump | 1100 K |
//! | [`CartPole`]: CartPole-v1, random policy | x, ẋ, θ, θ̇ (1) | +1 on every step | none: nothing to learn |
//!
//! Randomness comes only from a seeded [`rand_pcg::Pcg64`] and every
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
//!
//! A log of another scale, and its ground truth:
//!
//! ```
//! use anticipate_sim::{MountainCar, MountainCarParams};
//! let params = MountainCarParams::default();
//! let goal = params.rewarded_state();
//! let car = MountainCar::new(params, 1)?;
//! let rewarded = car.take(2000).filter(|row| row.reward > 50.0).collect::<Vec<_>>();
//! assert!(!rewarded.is_empty());
//! assert!(rewarded.iter().all(|row| goal.contains(&row.sensation)));
//! # Ok::<(), anticipate_sim::ParamError>(())
//! ```
//!
//! # Features
//!
//! - `serde`: `serde::Serialize` for the parameters of the robot and of the four simulators
//!   above (off by default).

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]

mod arena;
mod cart_pole;
pub mod control;
mod error;
mod exp;
mod furnace;
mod koala;
mod log;
mod mountain_car;
mod normal;
mod pendulum;
mod shown;

pub use arena::{Arena, ArenaParams, ArenaSample, Bump, Sensing};
pub use cart_pole::{CartPole, CartPoleParams};
pub use error::ParamError;
pub use furnace::{Furnace, FurnaceParams};
pub use koala::{Heading, Koala, KoalaParams, Sample};
pub use log::{RewardedState, Row};
pub use mountain_car::{CarStep, MountainCar, MountainCarParams};
pub use pendulum::{angle_normalize, Pendulum, PendulumParams};
