//! Model variables (fmi3Variable.xsd, `fmiModelDescription/ModelVariables`).

use super::{Initial, Variability};
use serde::{Deserialize, Serialize};

/// `<ModelVariables>`: the variables in document order. FMI 3.0 writes each as
/// an element named by its type, in any mix, so they are one sequence of
/// [`Variable`]s: written and parsed in the order they stand.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    /// The variable elements, in order.
    #[serde(rename = "#content", default)]
    pub variables: Vec<Variable>,
}

/// One variable element; the variant name is the element name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Variable {
    /// `<Float64>`.
    Float64(Float64Variable),
    /// `<Int32>`.
    Int32(Int32Variable),
    /// `<Int64>`.
    Int64(Int64Variable),
    /// `<Boolean>`.
    Boolean(BooleanVariable),
    /// `<Enumeration>`.
    Enumeration(EnumerationVariable),
}

/// `$body` evaluated with `$v` bound to the variable of whichever type.
macro_rules! each_type {
    ($variable:expr, $v:ident => $body:expr) => {
        match $variable {
            Variable::Float64($v) => $body,
            Variable::Int32($v) => $body,
            Variable::Int64($v) => $body,
            Variable::Boolean($v) => $body,
            Variable::Enumeration($v) => $body,
        }
    };
}

impl Variable {
    /// `@name`.
    pub fn name(&self) -> &str {
        each_type!(self, v => &v.name)
    }
    /// `@valueReference`.
    pub fn value_reference(&self) -> u32 {
        each_type!(self, v => v.value_reference)
    }
    /// `@description`.
    pub fn description(&self) -> Option<&str> {
        each_type!(self, v => v.description.as_deref())
    }
    /// `@causality` (`None`: the XSD default `local`).
    pub fn causality(&self) -> Option<Causality> {
        each_type!(self, v => v.causality)
    }
    /// `@variability` (`None`: the standard's default for the type).
    pub fn variability(&self) -> Option<Variability> {
        each_type!(self, v => v.variability)
    }
    /// `@initial` (`None`: the standard's default for causality and variability).
    pub fn initial(&self) -> Option<Initial> {
        each_type!(self, v => v.initial)
    }
}

/// Declares the struct of one variable element: the attributes every typed
/// scalar variable has (`fmi3AbstractVariable` plus `initial`), followed by
/// the fields given (the type's own attributes).
macro_rules! variable_type {
    ($(#[$meta:meta])* pub struct $name:ident { $($fields:tt)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct $name {
            /// `@name`, unique in the model.
            #[serde(rename = "@name")]
            pub name: String,
            /// `@valueReference`, the handle of `fmi3Get...`/`fmi3Set...`.
            #[serde(rename = "@valueReference")]
            pub value_reference: u32,
            /// `@description`.
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            /// `@causality` (XSD default `local`).
            #[serde(rename = "@causality", default, skip_serializing_if = "Option::is_none")]
            pub causality: Option<Causality>,
            /// `@variability`.
            #[serde(rename = "@variability", default, skip_serializing_if = "Option::is_none")]
            pub variability: Option<Variability>,
            /// `@initial`.
            #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
            pub initial: Option<Initial>,
            /// `@canHandleMultipleSetPerTimeInstant` (inputs in Model Exchange).
            #[serde(rename = "@canHandleMultipleSetPerTimeInstant", default, skip_serializing_if = "Option::is_none")]
            pub can_handle_multiple_set_per_time_instant: Option<bool>,
            /// `@intermediateUpdate`.
            #[serde(rename = "@intermediateUpdate", default, skip_serializing_if = "Option::is_none")]
            pub intermediate_update: Option<bool>,
            /// `@previous`: value reference of the variable holding this one's previous value.
            #[serde(rename = "@previous", default, skip_serializing_if = "Option::is_none")]
            pub previous: Option<u32>,
            $($fields)*
        }
    };
}

variable_type! {
    /// `<Float64>`: a scalar `fmi3Float64`.
    pub struct Float64Variable {
        /// `@declaredType`, a `Float64Type/@name`.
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
        /// `@start`.
        #[serde(rename = "@start", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
        pub start: Option<f64>,
        /// `@derivative`: the value reference of the state this is the derivative of.
        #[serde(rename = "@derivative", default, skip_serializing_if = "Option::is_none")]
        pub derivative: Option<u32>,
        /// `@reinit` (XSD default false).
        #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
        pub reinit: Option<bool>,
    }
}

variable_type! {
    /// `<Int32>`: a scalar `fmi3Int32`.
    pub struct Int32Variable {
        /// `@declaredType`, an `Int32Type/@name`.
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
}

variable_type! {
    /// `<Int64>`: a scalar `fmi3Int64`.
    pub struct Int64Variable {
        /// `@declaredType`, an `Int64Type/@name`.
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        /// `@quantity`.
        #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
        pub quantity: Option<String>,
        /// `@min`.
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<i64>,
        /// `@max`.
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<i64>,
        /// `@start`.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<i64>,
    }
}

variable_type! {
    /// `<Boolean>`: a scalar `fmi3Boolean`.
    pub struct BooleanVariable {
        /// `@declaredType`, a `BooleanType/@name`.
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        /// `@start`, written `true`/`false`.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<bool>,
    }
}

variable_type! {
    /// `<Enumeration>`: a scalar of an `<EnumerationType>` (read and written as Int64).
    pub struct EnumerationVariable {
        /// `@declaredType`, the `EnumerationType/@name` (required by the XSD).
        #[serde(rename = "@declaredType")]
        pub declared_type: String,
        /// `@quantity`.
        #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
        pub quantity: Option<String>,
        /// `@min`.
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<i64>,
        /// `@max`.
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<i64>,
        /// `@start`.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<i64>,
    }
}

/// `@causality` of an FMI 3.0 variable: FMI 2.0's causalities and
/// `structuralParameter` (XSD default `local`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
    /// `structuralParameter`.
    StructuralParameter,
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
