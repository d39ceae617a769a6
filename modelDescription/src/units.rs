//! Unit definitions (fmi2Unit.xsd, `fmiModelDescription/UnitDefinitions`).

use serde::{Deserialize, Serialize};

/// `<UnitDefinitions>`: the units used in the model (fmi2ModelDescription.xsd).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UnitDefinitions {
    /// `<Unit>` children (the XSD requires at least one).
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit>` (type `fmi2Unit`): a named unit, optionally with its SI base-unit
/// exponents and any number of display units.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unit {
    /// `@name`, e.g. `"m/s2"`.
    #[serde(rename = "@name")]
    pub name: String,
    /// Optional `<BaseUnit>` child.
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    /// `<DisplayUnit>` children.
    #[serde(rename = "DisplayUnit", default)]
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>` of `fmi2Unit`: SI exponents and the affine map
/// `value_SI = factor * value_unit + offset`. Absent attributes mean the XSD
/// defaults (exponents 0, factor 1, offset 0).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseUnit {
    /// `@kg` exponent.
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// `@m` exponent.
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// `@s` exponent.
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// `@A` (ampere) exponent.
    #[serde(rename = "@A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<i32>,
    /// `@K` (kelvin) exponent.
    #[serde(rename = "@K", default, skip_serializing_if = "Option::is_none")]
    pub k: Option<i32>,
    /// `@mol` exponent.
    #[serde(rename = "@mol", default, skip_serializing_if = "Option::is_none")]
    pub mol: Option<i32>,
    /// `@cd` (candela) exponent.
    #[serde(rename = "@cd", default, skip_serializing_if = "Option::is_none")]
    pub cd: Option<i32>,
    /// `@rad` exponent.
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
    /// `@factor` (XSD default 1).
    #[serde(rename = "@factor", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// `@offset` (XSD default 0).
    #[serde(rename = "@offset", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// `<DisplayUnit>` of `fmi2Unit`: `value_display = factor * value_unit + offset`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DisplayUnit {
    /// `@name`, e.g. `"km/h"`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@factor` (XSD default 1).
    #[serde(rename = "@factor", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// `@offset` (XSD default 0).
    #[serde(rename = "@offset", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}
