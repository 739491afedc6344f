//! Serde for `[T; N]` of any N (serde's own impls stop at 32), as a tuple of N elements,
//! without allocation; and for an array of scales, which may be ±∞ (see `serde_scale`).

use crate::Float;
use core::fmt;
use core::marker::PhantomData;
use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub(crate) fn serialize<T: Serialize, S: Serializer, const N: usize>(
    array: &[T; N],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut tuple = serializer.serialize_tuple(N)?;
    for item in array {
        tuple.serialize_element(item)?;
    }
    tuple.end()
}

struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ArrayVisitor<T, N> {
    type Value = [T; N];

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of {N} elements")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut items: [Option<T>; N] = core::array::from_fn(|_| None);
        for (i, slot) in items.iter_mut().enumerate() {
            *slot = Some(
                seq.next_element()?
                    .ok_or_else(|| A::Error::invalid_length(i, &self))?,
            );
        }
        if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
            return Err(A::Error::invalid_length(N + 1, &self));
        }
        // Every slot was filled above, or the function returned an error.
        Ok(items.map(|item| item.expect("filled")))
    }
}

pub(crate) fn deserialize<'de, T: Deserialize<'de>, D: Deserializer<'de>, const N: usize>(
    deserializer: D,
) -> Result<[T; N], D::Error> {
    deserializer.deserialize_tuple(N, ArrayVisitor::<T, N>(PhantomData))
}

/// An array of scales: each element as `serde_scale` writes one.
pub(crate) mod scales {
    use super::*;
    use crate::serde_scale::Scale;

    pub(crate) fn serialize<F: Float, S: Serializer, const N: usize>(
        array: &[F; N],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        super::serialize(&array.map(Scale::from_float), serializer)
    }

    pub(crate) fn deserialize<'de, F: Float, D: Deserializer<'de>, const N: usize>(
        deserializer: D,
    ) -> Result<[F; N], D::Error> {
        let scales: [Scale; N] = super::deserialize(deserializer)?;
        let mut out = [F::ZERO; N];
        for (o, s) in out.iter_mut().zip(scales) {
            *o = s.into_float().map_err(D::Error::custom)?;
        }
        Ok(out)
    }
}
