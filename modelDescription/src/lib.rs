#![warn(missing_docs)]
//! Serde data model of the FMI 2.0 `fmiModelDescription` (fmi2ModelDescription.xsd
//! and the schemas it includes), written and parsed as XML with serde-xml-rs;
//! the FMI 3.0 one is [`fmi3`], which reuses the parts both versions share.
//!
//! Attributes are fields renamed `@name`; child elements are fields named after
//! the element; an `xs:choice` of type elements (`<Real>`, `<Integer>`, ...) is a
//! `#content` field holding an enum whose variant names are the element names.
//! Optional attributes are `Option` and omitted when `None`.
//!
//! ```
//! use model_description::*;
//! let md = FmiModelDescription {
//!     model_name: "Demo".into(),
//!     guid: "{00000000-0000-0000-0000-000000000000}".into(),
//!     co_simulation: Some(CoSimulation { model_identifier: "demo".into(), ..Default::default() }),
//!     model_variables: ModelVariables { variables: vec![ScalarVariable {
//!         name: "x".into(),
//!         value_reference: 0,
//!         causality: Some(Causality::Output),
//!         kind: VariableKind::Real(RealVariable::default()),
//!         ..Default::default()
//!     }] },
//!     ..Default::default()
//! };
//! let xml = md.to_xml().unwrap();
//! assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
//! assert_eq!(md.variable_index("x"), Some(1));
//! ```

use serde::{Deserialize, Serialize};
use std::fmt;

pub mod float;
pub mod fmi3;
pub mod list_attr;
mod structure;
mod types;
mod units;
mod variables;

pub use structure::{DependencyKind, ModelStructure, Unknown, Unknowns};
pub use types::{
    BooleanType, EnumerationType, IntegerType, Item, RealType, SimpleType, SimpleTypeKind, StringType, TypeDefinitions,
};
pub use units::{BaseUnit, DisplayUnit, Unit, UnitDefinitions};
pub use variables::{
    BooleanVariable, Causality, EnumerationVariable, Initial, IntegerVariable, ModelVariables, RealVariable,
    ScalarVariable, StringVariable, Variability, VariableKind,
};

#[cfg(test)]
mod tests;

/// Error reading or writing a model description.
#[derive(Debug)]
pub enum Error {
    /// The XML could not be written or parsed into the data model.
    Xml(serde_xml_rs::Error),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Xml(e) => write!(f, "modelDescription.xml: {e}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Xml(e) => Some(e),
        }
    }
}

impl From<serde_xml_rs::Error> for Error {
    fn from(e: serde_xml_rs::Error) -> Self {
        Error::Xml(e)
    }
}

/// Root element `<fmiModelDescription>` (fmi2ModelDescription.xsd).
///
/// Field order is the XSD sequence, so child elements are written in schema
/// order. `<VendorAnnotations>` is not modelled; it is skipped when parsing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// `@fmiVersion`, fixed to `"2.0"` by the XSD.
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// `@modelName`.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// `@guid`, also passed to `fmi2Instantiate`.
    #[serde(rename = "@guid")]
    pub guid: String,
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
    /// `@generationDateAndTime` (`xs:dateTime`, e.g. `2024-01-01T00:00:00Z`).
    #[serde(rename = "@generationDateAndTime", default, skip_serializing_if = "Option::is_none")]
    pub generation_date_and_time: Option<String>,
    /// `@variableNamingConvention`: `"flat"` (XSD default) or `"structured"`.
    #[serde(rename = "@variableNamingConvention", default, skip_serializing_if = "Option::is_none")]
    pub variable_naming_convention: Option<String>,
    /// `@numberOfEventIndicators`.
    #[serde(rename = "@numberOfEventIndicators", default, skip_serializing_if = "Option::is_none")]
    pub number_of_event_indicators: Option<u32>,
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
    /// Empty description with `fmi_version = "2.0"`.
    fn default() -> Self {
        FmiModelDescription {
            fmi_version: "2.0".to_owned(),
            model_name: String::new(),
            guid: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            number_of_event_indicators: None,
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
        write_document(self)
    }

    /// Parses a `modelDescription.xml` document.
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        Ok(serde_xml_rs::from_str(xml)?)
    }

    /// 1-based index of the variable called `name` in `<ModelVariables>`, as
    /// used by `Unknown/@index`, `@dependencies` and `Real/@derivative`.
    pub fn variable_index(&self, name: &str) -> Option<u32> {
        self.model_variables.variables.iter().position(|v| v.name == name).map(|i| i as u32 + 1)
    }
}

/// Writes a data model whose text is all in attributes (FMI 2.0 and 3.0) as an
/// indented XML document starting with `<?xml version="1.0" encoding="UTF-8"?>`.
fn write_document<T: Serialize>(model: &T) -> Result<String, Error> {
    let emitter = xml::EmitterConfig::new().perform_indent(true).indent_string("  ");
    let out = serde_xml_rs::SerdeXml::new().emitter(emitter).to_string(model)?;
    // xml-rs escapes `\n` and `\r` in attribute values but writes tabs raw, which
    // a parser normalizes to spaces. Every character of the document outside
    // markup is inside an attribute value (the models have no text content and
    // indentation uses spaces), so escaping all tabs is exact.
    let mut out = out.replace('\t', "&#x9;");
    out.push('\n');
    Ok(out)
}

/// `<CoSimulation>`: capabilities of the co-simulation interface
/// (fmi2ModelDescription.xsd). Absent flags mean the XSD default `false`
/// (`maxOutputDerivativeOrder` default 0). `<SourceFiles>` is not modelled and
/// skipped when parsing.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CoSimulation {
    /// `@modelIdentifier`: the shared library's base name and the C symbol prefix.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// `@needsExecutionTool`.
    #[serde(rename = "@needsExecutionTool", default, skip_serializing_if = "Option::is_none")]
    pub needs_execution_tool: Option<bool>,
    /// `@canHandleVariableCommunicationStepSize`.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default, skip_serializing_if = "Option::is_none")]
    pub can_handle_variable_communication_step_size: Option<bool>,
    /// `@canInterpolateInputs`.
    #[serde(rename = "@canInterpolateInputs", default, skip_serializing_if = "Option::is_none")]
    pub can_interpolate_inputs: Option<bool>,
    /// `@canRunAsynchronuously` (sic, the XSD's spelling).
    #[serde(rename = "@canRunAsynchronuously", default, skip_serializing_if = "Option::is_none")]
    pub can_run_asynchronuously: Option<bool>,
    /// `@canBeInstantiatedOnlyOncePerProcess`.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default, skip_serializing_if = "Option::is_none")]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    /// `@canNotUseMemoryManagementFunctions`.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default, skip_serializing_if = "Option::is_none")]
    pub can_not_use_memory_management_functions: Option<bool>,
    /// `@canGetAndSetFMUstate`.
    #[serde(rename = "@canGetAndSetFMUstate", default, skip_serializing_if = "Option::is_none")]
    pub can_get_and_set_fmu_state: Option<bool>,
    /// `@canSerializeFMUstate`.
    #[serde(rename = "@canSerializeFMUstate", default, skip_serializing_if = "Option::is_none")]
    pub can_serialize_fmu_state: Option<bool>,
    /// `@providesDirectionalDerivative`.
    #[serde(rename = "@providesDirectionalDerivative", default, skip_serializing_if = "Option::is_none")]
    pub provides_directional_derivative: Option<bool>,
    /// `@maxOutputDerivativeOrder`.
    #[serde(rename = "@maxOutputDerivativeOrder", default, skip_serializing_if = "Option::is_none")]
    pub max_output_derivative_order: Option<u32>,
}

/// `<ModelExchange>`: capabilities of the Model Exchange interface
/// (fmi2ModelDescription.xsd). Absent flags mean the XSD default `false`.
/// `<SourceFiles>` is not modelled and skipped when parsing.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelExchange {
    /// `@modelIdentifier`: the shared library's base name and the C symbol prefix.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// `@needsExecutionTool`.
    #[serde(rename = "@needsExecutionTool", default, skip_serializing_if = "Option::is_none")]
    pub needs_execution_tool: Option<bool>,
    /// `@completedIntegratorStepNotNeeded`.
    #[serde(rename = "@completedIntegratorStepNotNeeded", default, skip_serializing_if = "Option::is_none")]
    pub completed_integrator_step_not_needed: Option<bool>,
    /// `@canBeInstantiatedOnlyOncePerProcess`.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default, skip_serializing_if = "Option::is_none")]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    /// `@canNotUseMemoryManagementFunctions`.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default, skip_serializing_if = "Option::is_none")]
    pub can_not_use_memory_management_functions: Option<bool>,
    /// `@canGetAndSetFMUstate`.
    #[serde(rename = "@canGetAndSetFMUstate", default, skip_serializing_if = "Option::is_none")]
    pub can_get_and_set_fmu_state: Option<bool>,
    /// `@canSerializeFMUstate`.
    #[serde(rename = "@canSerializeFMUstate", default, skip_serializing_if = "Option::is_none")]
    pub can_serialize_fmu_state: Option<bool>,
    /// `@providesDirectionalDerivative`.
    #[serde(rename = "@providesDirectionalDerivative", default, skip_serializing_if = "Option::is_none")]
    pub provides_directional_derivative: Option<bool>,
}

/// `<LogCategories>`: the categories accepted by `fmi2SetDebugLogging`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LogCategories {
    /// `<Category>` children (the XSD requires at least one).
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<LogCategories><Category>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Category {
    /// `@name`, e.g. `"logEvents"`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@description`.
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

/// `<DefaultExperiment>`: suggested simulation settings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DefaultExperiment {
    /// `@startTime` in seconds.
    #[serde(rename = "@startTime", default, with = "float", skip_serializing_if = "Option::is_none")]
    pub start_time: Option<f64>,
    /// `@stopTime` in seconds.
    #[serde(rename = "@stopTime", default, with = "float", skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    /// `@tolerance`.
    #[serde(rename = "@tolerance", default, with = "float", skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// `@stepSize` in seconds (communication step size for co-simulation).
    #[serde(rename = "@stepSize", default, with = "float", skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

/// The crate README's code blocks, compiled and run as doctests so that the README cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
