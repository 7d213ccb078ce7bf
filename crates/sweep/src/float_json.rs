//! JSON for an `f64` that may not be finite. serde_json writes NaN and ±∞ as `null`, which
//! then fails to read back as a number (a shard file that cannot be merged); a field that can
//! hold them takes `#[serde(with = "modex_sweep::float_json")]`: finite values stay numbers,
//! the others are the strings `"NaN"`, `"inf"`, `"-inf"`.
//!
//! ```
//! #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
//! struct Reading {
//!     #[serde(with = "modex_sweep::float_json")]
//!     value: f64,
//! }
//! let text = serde_json::to_string(&Reading { value: f64::INFINITY }).unwrap();
//! assert_eq!(text, r#"{"value":"inf"}"#);
//! let back: Reading = serde_json::from_str(&text).unwrap();
//! assert_eq!(back.value, f64::INFINITY);
//! let nan: Reading = serde_json::from_str(r#"{"value":"NaN"}"#).unwrap();
//! assert!(nan.value.is_nan());
//! ```

use serde::{Deserialize, Deserializer, Serializer};

/// Writes a finite value as a number, NaN and ±∞ as `"NaN"`, `"inf"`, `"-inf"`.
pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    if value.is_finite() {
        serializer.serialize_f64(*value)
    } else if value.is_nan() {
        serializer.serialize_str("NaN")
    } else if *value > 0.0 {
        serializer.serialize_str("inf")
    } else {
        serializer.serialize_str("-inf")
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Written {
    Number(f64),
    Text(String),
}

/// Reads what [`serialize`] writes.
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    match Written::deserialize(deserializer)? {
        Written::Number(x) => Ok(x),
        Written::Text(t) => match t.as_str() {
            "NaN" => Ok(f64::NAN),
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            other => Err(serde::de::Error::custom(format!(
                "`{other}` is not a number (NaN, inf and -inf are the only words)"
            ))),
        },
    }
}
