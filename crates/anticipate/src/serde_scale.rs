//! Serde for a weighting scale, which may be ±∞ (eq. (1)): as an enum, so formats without
//! infinities (JSON) and formats without self-description (postcard, bincode) both work.

use crate::Float;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Serialize, Deserialize)]
enum Scale {
    Finite(f64),
    PlusInfinity,
    MinusInfinity,
}

pub(crate) fn serialize<F: Float, S: Serializer>(
    scale: &F,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let v = scale.to_f64();
    let repr = if v == f64::INFINITY {
        Scale::PlusInfinity
    } else if v == f64::NEG_INFINITY {
        Scale::MinusInfinity
    } else {
        Scale::Finite(v)
    };
    repr.serialize(serializer)
}

pub(crate) fn deserialize<'de, F: Float, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<F, D::Error> {
    Ok(match Scale::deserialize(deserializer)? {
        Scale::Finite(v) if !v.is_nan() => F::from_f64(v),
        Scale::Finite(_) => return Err(serde::de::Error::custom("a scale cannot be NaN")),
        Scale::PlusInfinity => F::INFINITY,
        Scale::MinusInfinity => F::NEG_INFINITY,
    })
}
