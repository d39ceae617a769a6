//! (De)serialization of optional space-separated list attributes (`xs:list`),
//! as used by `Unknown/@dependencies` and `Unknown/@dependenciesKind`
//! (fmi2VariableDependency.xsd).
//!
//! `Some(vec![])` is written as an empty attribute (`dependencies=""`), which in
//! FMI 2.0 means "depends on nothing"; `None` must be skipped by the caller
//! (`skip_serializing_if = "Option::is_none"`) and means "dependencies unknown".
//! Parsing splits on any XML whitespace, so `"1  2\n3"` is accepted.
//!
//! Use with `#[serde(default, with = "crate::list_attr", skip_serializing_if = "Option::is_none")]`.

use serde::{Deserialize, Deserializer, Serializer};
use std::fmt::Display;
use std::str::FromStr;

/// Joins the items with single spaces (an empty list gives an empty string).
pub fn join<T: Display>(items: &[T]) -> String {
    items.iter().map(ToString::to_string).collect::<Vec<_>>().join(" ")
}

/// Splits on whitespace and parses every token.
pub fn split<T>(s: &str) -> Result<Vec<T>, String>
where
    T: FromStr,
    T::Err: Display,
{
    s.split_whitespace().map(|tok| tok.parse::<T>().map_err(|e| format!("invalid list item {tok:?}: {e}"))).collect()
}

/// Serializes `Some(list)` as one space-separated string.
pub fn serialize<T: Display, S: Serializer>(value: &Option<Vec<T>>, serializer: S) -> Result<S::Ok, S::Error> {
    match value {
        Some(items) => serializer.serialize_str(&join(items)),
        None => serializer.serialize_none(),
    }
}

/// Deserializes a present attribute (possibly empty) as `Some(list)`.
pub fn deserialize<'de, T, D>(deserializer: D) -> Result<Option<Vec<T>>, D::Error>
where
    T: FromStr,
    T::Err: Display,
    D: Deserializer<'de>,
{
    let s = String::deserialize(deserializer)?;
    split(&s).map(Some).map_err(serde::de::Error::custom)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn join_and_split() {
        assert_eq!(join::<u32>(&[]), "");
        assert_eq!(join(&[1u32, 2, 30]), "1 2 30");
        assert_eq!(split::<u32>("").unwrap(), Vec::<u32>::new());
        assert_eq!(split::<u32>("  ").unwrap(), Vec::<u32>::new());
        assert_eq!(split::<u32>(" 1\t2\n 30 ").unwrap(), vec![1, 2, 30]);
        assert!(split::<u32>("1 x").is_err());
    }
}
