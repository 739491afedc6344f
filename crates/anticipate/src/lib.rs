//! Reward anticipation in continuous time and space, without discretization.
//!
//! An implementation of Blanchard & Cañamero, *Anticipating Rewards in Continuous Time and
//! Space without Discretization*. Instead of values over a grid of states, the agent keeps
//! only the sensations worth reaching (*desired*, k > 0) and avoiding (*avoided*, k < 0):
//! running means of its sensory input weighted by `e^{k·r}`, partly forgetting the past, plus
//! a memory of the extreme values those means reach. Memory is constant; one presentation
//! of a reward is enough.
//!
//! # How the types relate
//!
//! - [`SoftmaxMean`] is the one primitive: an online mean of vectors weighted by
//!   `dt·e^{scale·key}`, kept in the log domain, with a [`Forgetting`] rule. With
//!   `key = r`, `scale = k` it is the desired (k > 0) or avoided (k < 0) sensation of
//!   eqs. (4)–(6).
//! - [`ExtremumMemory`] is the same primitive with the tracked value as its own key, per
//!   component, and no forgetting: eq. (7).
//! - [`Anticipator`] (built from [`Params`], which are checked once, by
//!   [`Params::build`]) is the paper's whole system: desired and avoided sensations and the
//!   four extremes (l > 0 and l < 0 of each), one update. [`Output`] names the six
//!   ([`Output::ALL`], [`Anticipator::get`]).
//! - [`Spectrum`] holds several k at once (section 2: from frequent small rewards to rare
//!   large ones).
//! - All three share one normaliser, kept in the log domain (see *Numerics*), and one
//!   [`Error`] type. [`Float`] is `f32` or `f64`.
//! - `naive` (feature `naive`) has the direct formulas, for comparison only: they overflow.
//!
//! ```
//! use anticipate::{Forgetting, Output, Params};
//!
//! // The paper's section 3: k = ±400, l = ±0.1, γ = 0.9.
//! let mut learner = Params::new()
//!     .k(400.0)
//!     .l(0.1)
//!     .forgetting(Forgetting::Discount { gamma: 0.9 })
//!     .build::<f32, _>([0.0_f32; 1])?;
//!
//! // Rewards of 1 at S = 75 and S = 425, none elsewhere: e^{400·1} overflows f32 and f64,
//! // the learner does not. The robot starts between the boxes (S = 250) and sweeps 0–500;
//! // eq. (7) remembers the whole trajectory of the means, start included.
//! for t in 0..1000 {
//!     let phase = (t * 5 + 250) % 1000;
//!     let s = if phase <= 500 { phase } else { 1000 - phase } as f32;
//!     let r = if (s - 75.0).abs() < 10.0 || (s - 425.0).abs() < 10.0 { 1.0 } else { 0.0 };
//!     learner.update(&[s], r)?;
//! }
//! assert!((learner.desired_min()[0] - 75.0).abs() < 10.0);
//! assert!((learner.get(Output::DesiredMax)[0] - 425.0).abs() < 10.0);
//!
//! // Bad input is refused and changes nothing.
//! let before = learner.clone();
//! assert!(learner.update(&[f32::NAN], 0.0).is_err());
//! assert_eq!(learner, before);
//! # Ok::<(), anticipate::Error>(())
//! ```
//!
//! # Conventions (where the paper's text is ambiguous)
//!
//! - **The normaliser includes the current term**: `r̃_t = r̃_{t−1} + e^{k·r_t}`, so
//!   `η_0 = 1` and `S̄_0 = S_0`. Eq. (5) prints `e^{k·r_{t−1}}`, but eqs. (3) and (4) (whose
//!   denominator runs to `e^{k·r_t}`) show that this is a typo.
//! - **Eq. (7) follows the mean at the same step** (it sees `S̄_t`), with no forgetting,
//!   and weighs each component on its own (`e^{l·S̄_t[j]}`).
//! - **Infinite k** gives eq. (1) as the limit of eq. (4): S at the best (k = +∞) or worst
//!   (k = −∞) reward so far. Exact ties are averaged, as that limit does; eq. (1)'s strict
//!   `>` would keep the first. Infinite l gives the running max/min of the mean.
//! - **Continuous time**: an update may carry a duration `dt > 0`; the sample then weighs
//!   `dt·e^{k·r}`, and the `Discount` rule decays the past by `γ^dt`. Without `dt` every
//!   sample lasts 1 and the results are the paper's.
//! - **Two forgetting rules**, see [`Forgetting`]: `Power` is eq. (6) as printed,
//!   `Discount` a leaky normaliser.
//!
//! # Numerics
//!
//! Each normaliser is kept as `ln r̃ = scale·lead + ln(mass)` with a bounded `mass`,
//! re-anchored at each new heaviest sample (Milakov & Gimelshein 2018,
//! <https://arxiv.org/abs/1805.02867>): one `exp` per update, results finite for any finite
//! `k·r`, in f32 as in f64. Every mean update is a convex combination, clamped so that
//! rounding never takes a mean outside the values it averages. All maths goes through
//! [`libm`], so results are the same bits on every target, but for the exps of
//! [`Anticipator`] in f64: its pairs of opposite scales (k and −k, l and −l) share one exp
//! per pair where that is exact to rounding, and compute it with the crate's own
//! table-driven exp (plain arithmetic, the same bits everywhere, within 1 ulp of libm's),
//! so that the whole system computes half the exps its six parts would. A [`Spectrum`] (and
//! the extremes of an `Anticipator` of 8 or more components, whose pairs still share their
//! exps) update their many normalisers in loops the compiler vectorises, in f64 with a
//! second exp of the crate's own (table-free, branchless, within 1 ulp of libm's). Updates
//! never allocate.
//!
//! # Features
//!
// The item exists only with `alloc`: a link without it would not resolve.
#![cfg_attr(
    feature = "alloc",
    doc = "- `alloc` (off by default): [`ManyRewardsDyn`], the many-rewards learner at a \
           capacity chosen at run time."
)]
#![cfg_attr(
    not(feature = "alloc"),
    doc = "- `alloc` (off by default): `ManyRewardsDyn`, the many-rewards learner at a \
           capacity chosen at run time."
)]
//! - `serde` (off by default): `Serialize`/`Deserialize` for [`SoftmaxMean`],
//!   [`ExtremumMemory`], [`Anticipator`], [`Spectrum`] (any N), [`Params`], [`Forgetting`]
//!   and [`Output`]. A learner is written as a *snapshot*: a `version` (now 1), its
//!   parameters as given, and the running state of each part (`lead`, `mass`, `mean`,
//!   `samples`; `leads`, `masses`, `values`, `samples` for an extremum memory). Nothing
//!   derived is stored: on load, everything else is rebuilt as [`Params::build`] (or `new`)
//!   builds it, and a value no learner could hold (a parameter out of range, a non-finite
//!   or negative state, parts of different dimensions or sample counts) is refused with a
//!   message naming the field, e.g. `snapshot field desired.mass = -0.5: expected a finite
//!   number > 0`. A restored learner equals the one saved and continues bit-identically
//!   (with a format that round-trips floats exactly). Infinite scales are written as enum
//!   variants, so JSON works too. Snapshots of anticipate 0.1, which had no `version`, are
//!   refused (`missing field version`).
//! - `naive` (off by default): the module `naive`, the paper's formulas with plain
//!   exponentials (they overflow once `k·r` passes ~709 in f64), for tests and benchmarks.
//!
//! The crate is `#![no_std]` and needs no allocator; it builds for `thumbv7em-none-eabihf`.

#![no_std]
#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]
// `!(x > 0.0)` is how a NaN parameter is refused along with the out-of-range ones.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "alloc")]
extern crate alloc;

mod anticipator;
mod background;
mod check;
mod error;
mod extremum;
mod fast_exp;
mod float;
mod forgetting;
mod many;
mod mean;
#[cfg(feature = "naive")]
pub mod naive;
mod normalizer;
mod output;
mod quantile;
mod scale_free;
#[cfg(feature = "serde")]
mod serde_array;
#[cfg(feature = "serde")]
mod serde_scale;
#[cfg(feature = "serde")]
mod snapshot;
mod spectrum;

pub use anticipator::{Anticipator, Params, OUTPUTS};
pub use error::Error;
pub use extremum::ExtremumMemory;
pub use float::Float;
pub use forgetting::Forgetting;
#[cfg(feature = "alloc")]
pub use many::ManyRewardsDyn;
pub use many::{Anticipation, Kind, ManyParams, ManyRewards};
pub use mean::SoftmaxMean;
pub use normalizer::toward;
pub use output::{Output, UnknownOutput};
pub use quantile::Quantile;
pub use scale_free::ScaleFree;
pub use spectrum::Spectrum;

// The README's examples are tests too.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;
