//! Type definitions (fmi2Type.xsd, `fmiModelDescription/TypeDefinitions`).

use serde::{Deserialize, Serialize};

/// `<TypeDefinitions>`: reusable variable types (fmi2ModelDescription.xsd).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeDefinitions {
    /// `<SimpleType>` children (the XSD requires at least one).
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// `<SimpleType>` (type `fmi2SimpleType`): a named type with exactly one of
/// `<Real>`, `<Integer>`, `<Boolean>`, `<String>`, `<Enumeration>` as child.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimpleType {
    /// `@name`, referenced by a variable's `declaredType`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The type element (the XSD `xs:choice`), written as the only child element.
    #[serde(rename = "#content")]
    pub kind: SimpleTypeKind,
}

/// The `xs:choice` inside `fmi2SimpleType`; the variant name is the element name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SimpleTypeKind {
    /// `<Real>` with `fmi2RealAttributes`.
    Real(RealType),
    /// `<Integer>` with `fmi2IntegerAttributes`.
    Integer(IntegerType),
    /// `<Boolean/>`.
    Boolean(BooleanType),
    /// `<String/>`.
    String(StringType),
    /// `<Enumeration>` with `<Item>` children.
    Enumeration(EnumerationType),
}

impl Default for SimpleTypeKind {
    fn default() -> Self {
        SimpleTypeKind::Real(RealType::default())
    }
}

/// `<SimpleType><Real>`: attribute group `fmi2RealAttributes` (fmi2AttributeGroups.xsd).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealType {
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@unit`, a `Unit/@name` from the unit definitions.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// `@displayUnit`.
    #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// `@relativeQuantity` (XSD default false).
    #[serde(rename = "@relativeQuantity", default, skip_serializing_if = "Option::is_none")]
    pub relative_quantity: Option<bool>,
    /// `@min`.
    #[serde(rename = "@min", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// `@max`.
    #[serde(rename = "@max", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// `@nominal`.
    #[serde(rename = "@nominal", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    /// `@unbounded` (XSD default false).
    #[serde(rename = "@unbounded", default, skip_serializing_if = "Option::is_none")]
    pub unbounded: Option<bool>,
}

/// `<SimpleType><Integer>`: attribute group `fmi2IntegerAttributes`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerType {
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
}

/// `<SimpleType><Boolean/>` (no attributes).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanType {}

/// `<SimpleType><String/>` (no attributes).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringType {}

/// `<SimpleType><Enumeration>`: a quantity and the enumeration's items.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationType {
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `<Item>` children (the XSD requires at least one).
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<Enumeration><Item>`: one named enumeration value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Item {
    /// `@name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@value` (`xs:int`).
    #[serde(rename = "@value")]
    pub value: i32,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}
