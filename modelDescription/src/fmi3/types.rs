//! Type definitions (fmi3Type.xsd, `fmiModelDescription/TypeDefinitions`).

use serde::{Deserialize, Serialize};

/// `<TypeDefinitions>`: named types, each an element named by its base type,
/// in document order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeDefinitions {
    /// The type elements, in order.
    #[serde(rename = "#content", default)]
    pub types: Vec<TypeDefinition>,
}

/// One type definition; the variant name is the element name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TypeDefinition {
    /// `<Float64Type>`.
    Float64Type(Float64Type),
    /// `<EnumerationType>`.
    EnumerationType(EnumerationType),
}

/// `<Float64Type>`: a name and `fmi3Float64Attributes`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64Type {
    /// `@name`, referenced by a variable's `declaredType`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@unit`, a `Unit/@name`.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// `@displayUnit`.
    #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// `@relativeQuantity` (XSD default false).
    #[serde(rename = "@relativeQuantity", default, skip_serializing_if = "Option::is_none")]
    pub relative_quantity: Option<bool>,
    /// `@unbounded` (XSD default false).
    #[serde(rename = "@unbounded", default, skip_serializing_if = "Option::is_none")]
    pub unbounded: Option<bool>,
    /// `@min`.
    #[serde(rename = "@min", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// `@max`.
    #[serde(rename = "@max", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// `@nominal`.
    #[serde(rename = "@nominal", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
}

/// `<EnumerationType>`: a named enumeration and its items.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationType {
    /// `@name`, referenced by an `<Enumeration>`'s `declaredType`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `<Item>` children (the XSD requires at least one).
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<EnumerationType><Item>`: one named value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Item {
    /// `@name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@value` (`xs:long`).
    #[serde(rename = "@value")]
    pub value: i64,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}
