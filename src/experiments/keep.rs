//! A result kept as bytes and restored from them, whole: its spec and every number, in CBOR
//! behind a header naming the format and the pitchroll version that wrote it. What a Python
//! result pickles into (multiprocessing, joblib); the bytes are for the same pitchroll version
//! only, and are refused by any other.

use serde::de::DeserializeOwned;
use serde::Serialize;

/// The header of kept bytes: their format.
pub const KEPT_FORMAT: &str = "pitchroll-result/1";

/// Why bytes do not restore a result.
#[derive(Debug, thiserror::Error)]
pub enum RestoreError {
    /// Not kept by pitchroll, or damaged.
    #[error("not a kept pitchroll result ({0})")]
    NotKept(String),
    /// Kept by another version, whose results may differ in shape.
    #[error("kept by pitchroll {kept}, not by this pitchroll {}: restore it with that version", env!("CARGO_PKG_VERSION"))]
    Version {
        /// The version that kept it.
        kept: String,
    },
}

/// A value that can be kept as bytes: every result (the bound comes with
/// [`super::ExperimentResult`]).
pub trait Keep {
    /// The value as bytes that [`restore`] turns back into it.
    fn keep(&self) -> Vec<u8>;
}

impl<T: Serialize> Keep for T {
    fn keep(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        ciborium::into_writer(&(KEPT_FORMAT, env!("CARGO_PKG_VERSION"), self), &mut bytes)
            .expect("a result serializes into memory");
        bytes
    }
}

/// The value `bytes` ([`Keep::keep`]) hold.
pub fn restore<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, RestoreError> {
    let (format, version, value): (String, String, ciborium::Value) =
        ciborium::from_reader(bytes).map_err(|e| RestoreError::NotKept(e.to_string()))?;
    if format != KEPT_FORMAT {
        return Err(RestoreError::NotKept(format!("its format is {format:?}")));
    }
    if version != env!("CARGO_PKG_VERSION") {
        return Err(RestoreError::Version { kept: version });
    }
    value
        .deserialized()
        .map_err(|e| RestoreError::NotKept(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_comes_back_whole_and_other_bytes_are_refused() {
        let value = (vec![1.5_f64, f64::NAN, -0.0], "A".to_owned(), Some(3_u32));
        let back: (Vec<f64>, String, Option<u32>) = restore(&value.keep()).unwrap();
        assert_eq!(back.0[0], 1.5);
        assert!(back.0[1].is_nan());
        assert!(back.0[2] == 0.0 && back.0[2].is_sign_negative());
        assert_eq!((back.1, back.2), (value.1, value.2));
        assert!(matches!(
            restore::<u32>(b"not cbor at all"),
            Err(RestoreError::NotKept(_))
        ));
        let mut other = Vec::new();
        ciborium::into_writer(&(KEPT_FORMAT, "0.0.0-other", 1_u32), &mut other).unwrap();
        assert!(matches!(
            restore::<u32>(&other),
            Err(RestoreError::Version { kept }) if kept == "0.0.0-other"
        ));
    }
}
