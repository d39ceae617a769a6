//! Model variables (fmi2ScalarVariable.xsd, `fmiModelDescription/ModelVariables`).

use serde::{Deserialize, Serialize};

/// `<ModelVariables>`: all variables, in the order that defines their 1-based
/// index used by `<ModelStructure>` (fmi2ModelDescription.xsd).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    /// `<ScalarVariable>` children.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>` (type `fmi2ScalarVariable`): common attributes plus exactly
/// one type element (`<Real>`, `<Integer>`, `<Boolean>`, `<String>`, `<Enumeration>`).
///
/// An `<Annotations>` child, if present when parsing, is skipped.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "ScalarVariableXml")]
pub struct ScalarVariable {
    /// `@name`, unique in the model.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@valueReference`, the handle used by `fmi2Get*`/`fmi2Set*`.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `@causality` (XSD default `local`).
    #[serde(rename = "@causality", default, skip_serializing_if = "Option::is_none")]
    pub causality: Option<Causality>,
    /// `@variability` (XSD default `continuous`).
    #[serde(rename = "@variability", default, skip_serializing_if = "Option::is_none")]
    pub variability: Option<Variability>,
    /// `@initial` (default depends on causality and variability).
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    /// `@canHandleMultipleSetPerTimeInstant` (only for inputs in Model Exchange).
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant", default, skip_serializing_if = "Option::is_none")]
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The type element (the XSD `xs:choice`), written as the only child element.
    #[serde(rename = "#content")]
    pub kind: VariableKind,
}

/// Parse-side mirror of [`ScalarVariable`] that also names the optional
/// `<Annotations>` child, so it is skipped instead of colliding with the
/// `#content` type element.
#[derive(Deserialize)]
struct ScalarVariableXml {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@causality", default)]
    causality: Option<Causality>,
    #[serde(rename = "@variability", default)]
    variability: Option<Variability>,
    #[serde(rename = "@initial", default)]
    initial: Option<Initial>,
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant", default)]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "#content")]
    kind: VariableKind,
    #[serde(rename = "Annotations", default)]
    _annotations: Option<serde::de::IgnoredAny>,
}

impl From<ScalarVariableXml> for ScalarVariable {
    fn from(x: ScalarVariableXml) -> Self {
        ScalarVariable {
            name: x.name,
            value_reference: x.value_reference,
            description: x.description,
            causality: x.causality,
            variability: x.variability,
            initial: x.initial,
            can_handle_multiple_set_per_time_instant: x.can_handle_multiple_set_per_time_instant,
            kind: x.kind,
        }
    }
}

/// The type element of a `<ScalarVariable>`; the variant name is the element name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VariableKind {
    /// `<Real>`.
    Real(RealVariable),
    /// `<Integer>`.
    Integer(IntegerVariable),
    /// `<Boolean>`.
    Boolean(BooleanVariable),
    /// `<String>`.
    String(StringVariable),
    /// `<Enumeration>`.
    Enumeration(EnumerationVariable),
}

impl Default for VariableKind {
    fn default() -> Self {
        VariableKind::Real(RealVariable::default())
    }
}

/// `<ScalarVariable><Real>`: `declaredType`, `fmi2RealAttributes`, `start`,
/// `derivative`, `reinit`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealVariable {
    /// `@declaredType`, a `SimpleType/@name`.
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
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
    /// `@start`.
    #[serde(rename = "@start", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// `@derivative`: 1-based index of the variable this one is the derivative of.
    #[serde(rename = "@derivative", default, skip_serializing_if = "Option::is_none")]
    pub derivative: Option<u32>,
    /// `@reinit` (XSD default false).
    #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
    pub reinit: Option<bool>,
}

/// `<ScalarVariable><Integer>`: `declaredType`, `fmi2IntegerAttributes`, `start`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerVariable {
    /// `@declaredType`.
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// `@start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ScalarVariable><Boolean>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanVariable {
    /// `@declaredType`.
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@start`, written `true`/`false`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// `<ScalarVariable><String>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringVariable {
    /// `@declaredType`.
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// `<ScalarVariable><Enumeration>`: `declaredType` is required by the XSD.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationVariable {
    /// `@declaredType`, the `SimpleType/@name` of an enumeration type.
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    /// `@quantity`.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// `@start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `ScalarVariable/@causality` (XSD default `local`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `local`.
    #[default]
    Local,
    /// `independent`.
    Independent,
}

/// `ScalarVariable/@variability` (XSD default `continuous`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// `constant`.
    Constant,
    /// `fixed`.
    Fixed,
    /// `tunable`.
    Tunable,
    /// `discrete`.
    Discrete,
    /// `continuous`.
    #[default]
    Continuous,
}

/// `ScalarVariable/@initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// `exact`.
    Exact,
    /// `approx`.
    Approx,
    /// `calculated`.
    Calculated,
}
