//! (De)serialization of optional `xs:double` attributes.
//!
//! Values are written in the shortest form that parses back to the identical
//! `f64` (Rust's `Display`/`LowerExp` guarantee this), switching to exponent
//! notation for very large or very small magnitudes, and using the XSD spellings
//! `INF`, `-INF` and `NaN` for non-finite values. Parsing trims surrounding
//! whitespace (`xs:double` collapses it) and accepts the XSD spellings.
//!
//! Use with `#[serde(default, with = "crate::float", skip_serializing_if = "Option::is_none")]`.

use serde::{Deserialize, Deserializer, Serializer};

/// Formats `v` as an `xs:double` lexical value that round-trips exactly.
pub fn format(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_owned()
    } else if v.is_infinite() {
        if v > 0.0 { "INF" } else { "-INF" }.to_owned()
    } else {
        let a = v.abs();
        if a != 0.0 && !(1e-5..1e16).contains(&a) {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    }
}

/// Parses an `xs:double` lexical value.
pub fn parse(s: &str) -> Result<f64, std::num::ParseFloatError> {
    // Rust accepts "inf"/"infinity"/"nan" case-insensitively, which covers INF/-INF/NaN.
    s.trim().parse::<f64>()
}

/// Serializes `Some(v)` as its `xs:double` text (`None` should be skipped by the caller).
pub fn serialize<S: Serializer>(value: &Option<f64>, serializer: S) -> Result<S::Ok, S::Error> {
    match value {
        Some(v) => serializer.serialize_str(&format(*v)),
        None => serializer.serialize_none(),
    }
}

/// Deserializes an attribute's text as `Some(f64)`.
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<f64>, D::Error> {
    let s = String::deserialize(deserializer)?;
    parse(&s).map(Some).map_err(|e| serde::de::Error::custom(format_args!("invalid xs:double {s:?}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_are_valid_xsd_double_and_round_trip() {
        let values = [
            0.0,
            -0.0,
            1.0,
            1.5,
            -9.81,
            0.1,
            1.0 / 3.0,
            std::f64::consts::PI,
            1e-5,
            1.2345e-7,
            5e-324,
            f64::MIN_POSITIVE,
            1e15,
            1e16,
            1.7976931348623157e308,
            -2.5e300,
            123_456_789.123_456_79,
        ];
        for v in values {
            let s = format(v);
            let back = parse(&s).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} -> {s} -> {back}");
            assert!(s.len() < 32, "{s} is too long");
            assert!(!s.contains("inf") && !s.contains('+'), "{s}");
        }
        assert_eq!(format(1.0), "1");
        assert_eq!(format(0.001), "0.001");
        assert_eq!(format(1e20), "1e20");
        assert_eq!(format(2.5e-9), "2.5e-9");
    }

    #[test]
    fn non_finite_use_xsd_spelling() {
        assert_eq!(format(f64::INFINITY), "INF");
        assert_eq!(format(f64::NEG_INFINITY), "-INF");
        assert_eq!(format(f64::NAN), "NaN");
        assert_eq!(parse("INF").unwrap(), f64::INFINITY);
        assert_eq!(parse("-INF").unwrap(), f64::NEG_INFINITY);
        assert!(parse("NaN").unwrap().is_nan());
        assert_eq!(parse(" 2.5E3 ").unwrap(), 2500.0);
        assert!(parse("abc").is_err());
    }
}
