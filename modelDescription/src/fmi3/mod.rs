//! Serde data model of the FMI 3.0 `fmiModelDescription` (fmi3ModelDescription.xsd
//! and the schemas it includes), written and parsed as XML with serde-xml-rs,
//! beside the FMI 2.0 one at the crate root.
//!
//! What FMI 3.0 shares with FMI 2.0 is the FMI 2.0 model's types, re-exported
//! here: units, log categories, the default experiment, variability, initial,
//! dependency kinds; so are the float and list attribute formats. What differs:
//! typed variable elements (`<Float64>`, `<Int32>`, ...) in one ordered
//! sequence ([`Variable`]), `instantiationToken` for the GUID, type
//! definitions named by type (`<Float64Type>`, `<EnumerationType>`), and a
//! ModelStructure that names value references instead of indices.
//!
//! Modelled are scalar variables of the types our FMUs write (Float64, Int32,
//! Int64, Boolean, Enumeration); `<Dimension>`, `<Alias>` and `<Annotations>`
//! children, `<ScheduledExecution>` and unknown attributes are skipped when
//! parsing. Another variable type is a parse error naming the element.
//!
//! ```
//! use model_description::fmi3::*;
//! let md = FmiModelDescription {
//!     model_name: "Demo".into(),
//!     instantiation_token: "{00000000-0000-0000-0000-000000000000}".into(),
//!     co_simulation: Some(CoSimulation { model_identifier: "demo".into(), ..Default::default() }),
//!     model_variables: ModelVariables { variables: vec![
//!         Variable::Float64(Float64Variable { name: "x".into(), value_reference: 1, ..Default::default() }),
//!         Variable::Int32(Int32Variable { name: "n".into(), value_reference: 2, ..Default::default() }),
//!     ] },
//!     ..Default::default()
//! };
//! let xml = md.to_xml().unwrap();
//! assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
//! assert_eq!(md.variable(2).map(Variable::name), Some("n"));
//! ```

use crate::Error;
use serde::{Deserialize, Serialize};

mod structure;
mod types;
mod variables;

pub use crate::{
    BaseUnit, Category, DefaultExperiment, DependencyKind, DisplayUnit, Initial, LogCategories, Unit, UnitDefinitions,
    Variability,
};
pub use structure::{ModelStructure, Unknown};
pub use types::{EnumerationType, Float64Type, Item, TypeDefinition, TypeDefinitions};
pub use variables::{
    BooleanVariable, Causality, EnumerationVariable, Float64Variable, Int32Variable, Int64Variable, ModelVariables,
    Variable,
};

#[cfg(test)]
mod tests;

/// Root element `<fmiModelDescription>` (fmi3ModelDescription.xsd).
///
/// Field order is the XSD sequence, so child elements are written in schema
/// order. `<ScheduledExecution>` is not modelled; it is skipped when parsing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// `@fmiVersion`, `"3.0"`.
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// `@modelName`.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// `@instantiationToken`, also passed to `fmi3Instantiate...`.
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `@author`.
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    /// `@version` (of the model).
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// `@copyright`.
    #[serde(rename = "@copyright", default, skip_serializing_if = "Option::is_none")]
    pub copyright: Option<String>,
    /// `@license`.
    #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    /// `@generationTool`.
    #[serde(rename = "@generationTool", default, skip_serializing_if = "Option::is_none")]
    pub generation_tool: Option<String>,
    /// `@generationDateAndTime` (`xs:dateTime`).
    #[serde(rename = "@generationDateAndTime", default, skip_serializing_if = "Option::is_none")]
    pub generation_date_and_time: Option<String>,
    /// `@variableNamingConvention`: `"flat"` (XSD default) or `"structured"`.
    #[serde(rename = "@variableNamingConvention", default, skip_serializing_if = "Option::is_none")]
    pub variable_naming_convention: Option<String>,
    /// `<ModelExchange>`.
    #[serde(rename = "ModelExchange", default, skip_serializing_if = "Option::is_none")]
    pub model_exchange: Option<ModelExchange>,
    /// `<CoSimulation>`.
    #[serde(rename = "CoSimulation", default, skip_serializing_if = "Option::is_none")]
    pub co_simulation: Option<CoSimulation>,
    /// `<UnitDefinitions>`.
    #[serde(rename = "UnitDefinitions", default, skip_serializing_if = "Option::is_none")]
    pub unit_definitions: Option<UnitDefinitions>,
    /// `<TypeDefinitions>`.
    #[serde(rename = "TypeDefinitions", default, skip_serializing_if = "Option::is_none")]
    pub type_definitions: Option<TypeDefinitions>,
    /// `<LogCategories>`.
    #[serde(rename = "LogCategories", default, skip_serializing_if = "Option::is_none")]
    pub log_categories: Option<LogCategories>,
    /// `<DefaultExperiment>`.
    #[serde(rename = "DefaultExperiment", default, skip_serializing_if = "Option::is_none")]
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>` (required).
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// `<ModelStructure>` (required).
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

impl Default for FmiModelDescription {
    /// Empty description with `fmi_version = "3.0"`.
    fn default() -> Self {
        FmiModelDescription {
            fmi_version: "3.0".to_owned(),
            model_name: String::new(),
            instantiation_token: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            model_exchange: None,
            co_simulation: None,
            unit_definitions: None,
            type_definitions: None,
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables::default(),
            model_structure: ModelStructure::default(),
        }
    }
}

impl FmiModelDescription {
    /// Writes the description as an indented XML document starting with
    /// `<?xml version="1.0" encoding="UTF-8"?>`.
    pub fn to_xml(&self) -> Result<String, Error> {
        crate::write_document(self)
    }

    /// Parses an FMI 3.0 `modelDescription.xml` document.
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        Ok(serde_xml_rs::from_str(xml)?)
    }

    /// The variable with value reference `vr` (ModelStructure entries and
    /// `Float64/@derivative` refer to variables this way).
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.model_variables.variables.iter().find(|v| v.value_reference() == vr)
    }
}

/// Declares a struct for one interface element, starting with the attributes
/// of `fmi3InterfaceType` that `<ModelExchange>` and `<CoSimulation>` share,
/// followed by the fields given. Absent flags mean the XSD default `false`.
macro_rules! interface_type {
    ($(#[$meta:meta])* pub struct $name:ident { $($fields:tt)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct $name {
            /// `@modelIdentifier`: the shared library's base name and the C symbol prefix.
            #[serde(rename = "@modelIdentifier")]
            pub model_identifier: String,
            /// `@needsExecutionTool`.
            #[serde(rename = "@needsExecutionTool", default, skip_serializing_if = "Option::is_none")]
            pub needs_execution_tool: Option<bool>,
            /// `@canBeInstantiatedOnlyOncePerProcess`.
            #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default, skip_serializing_if = "Option::is_none")]
            pub can_be_instantiated_only_once_per_process: Option<bool>,
            /// `@canGetAndSetFMUState`.
            #[serde(rename = "@canGetAndSetFMUState", default, skip_serializing_if = "Option::is_none")]
            pub can_get_and_set_fmu_state: Option<bool>,
            /// `@canSerializeFMUState`.
            #[serde(rename = "@canSerializeFMUState", default, skip_serializing_if = "Option::is_none")]
            pub can_serialize_fmu_state: Option<bool>,
            /// `@providesDirectionalDerivatives`.
            #[serde(rename = "@providesDirectionalDerivatives", default, skip_serializing_if = "Option::is_none")]
            pub provides_directional_derivatives: Option<bool>,
            /// `@providesAdjointDerivatives`.
            #[serde(rename = "@providesAdjointDerivatives", default, skip_serializing_if = "Option::is_none")]
            pub provides_adjoint_derivatives: Option<bool>,
            /// `@providesPerElementDependencies`.
            #[serde(rename = "@providesPerElementDependencies", default, skip_serializing_if = "Option::is_none")]
            pub provides_per_element_dependencies: Option<bool>,
            $($fields)*
        }
    };
}

interface_type! {
    /// `<ModelExchange>`: capabilities of the Model Exchange interface.
    pub struct ModelExchange {
        /// `@needsCompletedIntegratorStep`.
        #[serde(rename = "@needsCompletedIntegratorStep", default, skip_serializing_if = "Option::is_none")]
        pub needs_completed_integrator_step: Option<bool>,
        /// `@providesEvaluateDiscreteStates`.
        #[serde(rename = "@providesEvaluateDiscreteStates", default, skip_serializing_if = "Option::is_none")]
        pub provides_evaluate_discrete_states: Option<bool>,
    }
}

interface_type! {
    /// `<CoSimulation>`: capabilities of the Co-Simulation interface.
    pub struct CoSimulation {
        /// `@canHandleVariableCommunicationStepSize`.
        #[serde(rename = "@canHandleVariableCommunicationStepSize", default, skip_serializing_if = "Option::is_none")]
        pub can_handle_variable_communication_step_size: Option<bool>,
        /// `@fixedInternalStepSize` in seconds.
        #[serde(rename = "@fixedInternalStepSize", default, with = "crate::float", skip_serializing_if = "Option::is_none")]
        pub fixed_internal_step_size: Option<f64>,
        /// `@maxOutputDerivativeOrder`.
        #[serde(rename = "@maxOutputDerivativeOrder", default, skip_serializing_if = "Option::is_none")]
        pub max_output_derivative_order: Option<u32>,
        /// `@recommendedIntermediateInputSmoothness`.
        #[serde(rename = "@recommendedIntermediateInputSmoothness", default, skip_serializing_if = "Option::is_none")]
        pub recommended_intermediate_input_smoothness: Option<i32>,
        /// `@providesIntermediateUpdate`.
        #[serde(rename = "@providesIntermediateUpdate", default, skip_serializing_if = "Option::is_none")]
        pub provides_intermediate_update: Option<bool>,
        /// `@mightReturnEarlyFromDoStep`.
        #[serde(rename = "@mightReturnEarlyFromDoStep", default, skip_serializing_if = "Option::is_none")]
        pub might_return_early_from_do_step: Option<bool>,
        /// `@canReturnEarlyAfterIntermediateUpdate`.
        #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate", default, skip_serializing_if = "Option::is_none")]
        pub can_return_early_after_intermediate_update: Option<bool>,
        /// `@hasEventMode`.
        #[serde(rename = "@hasEventMode", default, skip_serializing_if = "Option::is_none")]
        pub has_event_mode: Option<bool>,
        /// `@providesEvaluateDiscreteStates`.
        #[serde(rename = "@providesEvaluateDiscreteStates", default, skip_serializing_if = "Option::is_none")]
        pub provides_evaluate_discrete_states: Option<bool>,
    }
}
