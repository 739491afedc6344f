//! An agent that acts on what it anticipates (issue 12): the many-rewards learner
//! ([`anticipate::ManyRewards`], the paper's Fig. 12) says where the rewards and
//! punishments are, as sensations; an online model of how the agent's actions change its
//! sensations (recursive least squares with forgetting, learnt from its own steps, not
//! told) says how to get there; [`Agent::act`] turns both into a continuous action within
//! given bounds, each step.
//!
//! The paper's argument, in its own words: instead of estimating the values of every state
//! "and trying to reach the state anticipating the maximum reward", the agent memorizes
//! the sensations to reach and to avoid. [`Agent`] documents how it chooses.
//!
//! ```
//! use anticipate_agent::AgentParams;
//!
//! // Two sensations, two action components in [−1, 1], up to 8 anticipations.
//! let mut agent = AgentParams::new().build::<2, 2, 8>([-1.0; 2], [1.0; 2])?;
//! let a = agent.act(&[0.0, 0.0], 0.0, 1.0)?;
//! assert!(a.iter().all(|v| (-1.0..=1.0).contains(v)));
//! # Ok::<(), anticipate::Error>(())
//! ```
//!
//! Unlike the core, the agent is `f64` only and its storage is fixed-size arrays
//! (`Agent<D, A, N>`: D sensations, A action components, N anticipations), not a generic
//! `V: AsRef<[F]>`.
//!
//! # Features
//!
//! None. The crate is `no_std` and allocation-free per step; its state serialises with
//! serde (without std) and resumes bit-identically.

#![no_std]
#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![allow(clippy::needless_range_loop)]

#[cfg(test)]
extern crate std;

mod agent;
mod array;
mod model;
mod rng;

pub use agent::{Agent, AgentParams, Mode};
pub use array::Array;
