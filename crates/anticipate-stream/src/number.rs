//! A number of a state file or summary that may be infinite (k or l = ∞, the paper's
//! eq. (1)): JSON has no infinity, so ±∞ are the strings `"inf"` and `"-inf"`; finite
//! numbers are numbers. Both are read back.

use serde::{Deserialize, Deserializer, Serializer};

/// `v` as JSON: a number, or `"inf"`/`"-inf"`.
pub fn json(v: f64) -> serde_json::Value {
    if v == f64::INFINITY {
        "inf".into()
    } else if v == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        serde_json::json!(v)
    }
}

/// Serde's side of [`json`].
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_infinite() {
        s.serialize_str(if *v > 0.0 { "inf" } else { "-inf" })
    } else {
        s.serialize_f64(*v)
    }
}

/// A number, or `"inf"`/`"-inf"`.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Number(f64),
        Text(String),
    }
    match Either::deserialize(d)? {
        Either::Number(v) => Ok(v),
        Either::Text(t) if t == "inf" => Ok(f64::INFINITY),
        Either::Text(t) if t == "-inf" => Ok(f64::NEG_INFINITY),
        Either::Text(t) => Err(serde::de::Error::custom(format!(
            "{}: expected a number, \"inf\" or \"-inf\"",
            crate::input::quote(&t)
        ))),
    }
}
