//! The one small float trait the learners are generic over.

use core::fmt::{Debug, Display};
use core::ops::{Add, Div, Mul, Neg, Sub};

/// The tuning constants of the numerics, per precision. The trait is public only in name:
/// its module is private, so users can neither name it nor implement [`Float`] (sealed).
pub(crate) mod tuning {
    pub trait Tuning {
        /// At or below this, `Float::exp` returns exactly 0 (libm: −103.972084 for f32,
        /// −745.134 for f64), so the call can be skipped without changing a bit. Its slow
        /// underflow path is where f32 learners spent most of their time.
        const EXP_IS_ZERO_BELOW: Self;
        /// A pair of normalisers of opposite scales derives one's weight from the other's
        /// where every exponent involved is within ±this (see `normalizer::push_pair`); 0:
        /// never. In f32 the arguments' rounding alone (up to ~1e-5 relative in the weight)
        /// would far exceed the bound of 1e-12 on a change of results, so f32 computes
        /// every exp.
        const SHARED_EXP_RANGE: Self;
        /// The exp of the pairs of `normalizer::push_pair`: f64's own (`fast_exp`, within 1
        /// ulp of libm's, without its division and call), libm's for f32.
        fn pair_exp(self) -> Self;
        /// `e^{−|x|}`, 0 where `exp_or_zero` is, in the loops over many normalisers (a
        /// `Spectrum`'s k, eq. (7)'s components; `normalizer::push_lane`): f64's
        /// branchless `fast_exp::exp_neg` (within 1 ulp of libm's), which the compiler
        /// vectorises; in f32 `exp_or_zero`, libm's, so f32 computes the bits of separate
        /// learners.
        fn lane_weight(self) -> Self;
        /// A rate below this leaves a concentration of at least
        /// `CONCENTRATION_ABSORBS` exactly as it was (see `normalizer::concentrate`): 1 − η
        /// rounds to 1, and η² is below half an ulp of that concentration. Every rate whose
        /// square is subnormal is below it.
        const NEGLIGIBLE_RATE: Self;
        /// See `NEGLIGIBLE_RATE`: half an ulp of this is above `NEGLIGIBLE_RATE²`.
        const CONCENTRATION_ABSORBS: Self;
        /// Below this a normaliser's mass is re-anchored (see `normalizer.rs`).
        const MASS_MIN: Self;
        /// Above this a normaliser's mass is re-anchored.
        const MASS_MAX: Self;
    }

    // The mass bounds leave ~8 decades of headroom to f32's normal range, so a sample's
    // relative weight (at most dt) can be added without underflow or overflow.
    impl Tuning for f32 {
        const EXP_IS_ZERO_BELOW: f32 = -104.0;
        const SHARED_EXP_RANGE: f32 = 0.0;
        #[inline]
        fn pair_exp(self) -> f32 {
            libm::expf(self)
        }
        #[inline]
        fn lane_weight(self) -> f32 {
            crate::float::exp_or_zero(crate::float::neg_abs(self))
        }
        // 2^−62 and 2^−100: η² < 2^−124, half an ulp of 2^−100; subnormal below 2^−126.
        const NEGLIGIBLE_RATE: f32 = 2.168_404_3e-19;
        const CONCENTRATION_ABSORBS: f32 = 7.888_609e-31;
        const MASS_MIN: f32 = 1e-30;
        const MASS_MAX: f32 = 1e30;
    }

    impl Tuning for f64 {
        const EXP_IS_ZERO_BELOW: f64 = -746.0;
        // e^{±700} is normal (f64's range is e^{±708}): no quotient or product of two
        // such weights loses a bit to underflow.
        const SHARED_EXP_RANGE: f64 = 700.0;
        #[inline]
        fn pair_exp(self) -> f64 {
            crate::fast_exp::exp(self)
        }
        #[inline(always)]
        fn lane_weight(self) -> f64 {
            // −|x| by its sign bit: one `orpd`.
            crate::fast_exp::exp_neg(f64::from_bits(self.to_bits() | (1 << 63)))
        }
        // 2^−510 and 2^−960: η² < 2^−1020 < 2^−1013, half an ulp of 2^−960; subnormal
        // below 2^−1022.
        const NEGLIGIBLE_RATE: f64 = 2.983_336_292_480_083e-154;
        const CONCENTRATION_ABSORBS: f64 = 1.026_134_200_324_594_1e-289;
        const MASS_MIN: f64 = 1e-200;
        const MASS_MAX: f64 = 1e200;
    }
}

/// A floating-point type the learners can run on: `f32` or `f64` (the trait is sealed).
///
/// Every transcendental function goes through [`libm`], on every target (or, for the exps
/// of the paper's system and of a spectrum in f64, through the crate's own, plain
/// arithmetic), so a learner
/// computes the same bits on a microcontroller as on a workstation.
pub trait Float:
    tuning::Tuning
    + Copy
    + PartialOrd
    + Debug
    + Display
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// +∞.
    const INFINITY: Self;
    /// −∞.
    const NEG_INFINITY: Self;
    /// Not a number.
    const NAN: Self;

    /// e^self.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// ln(1 + self), accurate near 0.
    fn ln_1p(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// NaN.
    fn is_nan(self) -> bool;
    /// Nearest value of this type (`as` conversion).
    fn from_f64(v: f64) -> Self;
    /// Exact widening (or identity) to f64.
    fn to_f64(self) -> f64;
}

macro_rules! impl_float {
    ($t:ty, $exp:path, $ln:path, $ln1p:path, $sqrt:path) => {
        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const INFINITY: Self = <$t>::INFINITY;
            const NEG_INFINITY: Self = <$t>::NEG_INFINITY;
            const NAN: Self = <$t>::NAN;

            #[inline]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                $ln(self)
            }
            #[inline]
            fn ln_1p(self) -> Self {
                $ln1p(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
        }
    };
}

impl_float!(f32, libm::expf, libm::logf, libm::log1pf, libm::sqrtf);
impl_float!(f64, libm::exp, libm::log, libm::log1p, libm::sqrt);

/// −|d|: the argument of the one exp a normaliser's push needs (`e^{−d}` to re-anchor when
/// `d > 0`, else `e^{d}`).
#[inline]
pub(crate) fn neg_abs<F: Float>(d: F) -> F {
    if d > F::ZERO {
        -d
    } else {
        d
    }
}

/// [`exp_or_zero`] through `Tuning::pair_exp`.
#[inline]
pub(crate) fn pair_exp_or_zero<F: Float>(x: F) -> F {
    if x == F::ZERO {
        F::ONE
    } else if x < F::EXP_IS_ZERO_BELOW {
        F::ZERO
    } else {
        x.pair_exp()
    }
}

/// e^x, skipping the call where it is exactly 0, or exactly 1 (a key equal to the lead,
/// as when a tracked mean has not moved).
#[inline]
pub(crate) fn exp_or_zero<F: Float>(x: F) -> F {
    if x == F::ZERO {
        F::ONE
    } else if x < F::EXP_IS_ZERO_BELOW {
        F::ZERO
    } else {
        x.exp()
    }
}
