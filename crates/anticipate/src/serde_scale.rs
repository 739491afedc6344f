//! Serde for a weighting scale, which may be ±∞ (eq. (1)): as an enum, so formats without
//! infinities (JSON) and formats without self-description (postcard, bincode) both work.

use crate::Float;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Clone, Copy, Serialize, Deserialize)]
pub(crate) enum Scale {
    Finite(f64),
    PlusInfinity,
    MinusInfinity,
}

impl Scale {
    pub(crate) fn from_float<F: Float>(scale: F) -> Scale {
        let v = scale.to_f64();
        if v == f64::INFINITY {
            Scale::PlusInfinity
        } else if v == f64::NEG_INFINITY {
            Scale::MinusInfinity
        } else {
            Scale::Finite(v)
        }
    }

    /// The scale as a number: NaN stays NaN, for the learner's own check to name it.
    pub(crate) fn value(self) -> f64 {
        match self {
            Scale::Finite(v) => v,
            Scale::PlusInfinity => f64::INFINITY,
            Scale::MinusInfinity => f64::NEG_INFINITY,
        }
    }

    fn into_float<F: Float>(self) -> Result<F, &'static str> {
        match self {
            Scale::Finite(v) if !v.is_nan() => Ok(F::from_f64(v)),
            Scale::Finite(_) => Err("a scale cannot be NaN"),
            Scale::PlusInfinity => Ok(F::INFINITY),
            Scale::MinusInfinity => Ok(F::NEG_INFINITY),
        }
    }
}

pub(crate) fn serialize<F: Float, S: Serializer>(
    scale: &F,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    Scale::from_float(*scale).serialize(serializer)
}

pub(crate) fn deserialize<'de, F: Float, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<F, D::Error> {
    Scale::deserialize(deserializer)?
        .into_float()
        .map_err(serde::de::Error::custom)
}
