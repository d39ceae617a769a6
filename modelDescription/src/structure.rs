//! Model structure (fmi2VariableDependency.xsd, `fmiModelDescription/ModelStructure`).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// `<ModelStructure>`: outputs, derivatives and initial unknowns with their
/// dependencies (fmi2ModelDescription.xsd). Children are written in XSD order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Outputs>`: one `<Unknown>` per variable with causality `output`.
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Unknowns>,
    /// `<Derivatives>`: one `<Unknown>` per continuous-time state derivative.
    #[serde(rename = "Derivatives", default, skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<Unknowns>,
    /// `<InitialUnknowns>`: unknowns of Initialization Mode.
    #[serde(rename = "InitialUnknowns", default, skip_serializing_if = "Option::is_none")]
    pub initial_unknowns: Option<Unknowns>,
}

/// Content of `<Outputs>`, `<Derivatives>` or `<InitialUnknowns>`
/// (type `fmi2VariableDependency`): a list of `<Unknown>` elements.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unknowns {
    /// `<Unknown>` children (the XSD requires at least one).
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// `<Unknown>`: a variable and the variables it depends on.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unknown {
    /// `@index`: 1-based index into `<ModelVariables>`.
    #[serde(rename = "@index")]
    pub index: u32,
    /// `@dependencies`: 1-based indices, space-separated. `None` omits the
    /// attribute (dependent on all knowns); `Some(vec![])` writes
    /// `dependencies=""` (depends on nothing).
    #[serde(rename = "@dependencies", default, with = "crate::list_attr", skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<Vec<u32>>,
    /// `@dependenciesKind`: one kind per entry of `dependencies`, space-separated.
    #[serde(rename = "@dependenciesKind", default, with = "crate::list_attr", skip_serializing_if = "Option::is_none")]
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// One item of `Unknown/@dependenciesKind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum DependencyKind {
    /// `dependent`: no particular structure.
    Dependent,
    /// `constant`: constant factor (Real only).
    Constant,
    /// `fixed`: fixed-parameter factor (Real only).
    Fixed,
    /// `tunable`: tunable-parameter factor (Real only).
    Tunable,
    /// `discrete`: discrete factor (Real only).
    Discrete,
}

impl DependencyKind {
    /// The XML spelling, e.g. `"dependent"`.
    pub fn as_str(self) -> &'static str {
        match self {
            DependencyKind::Dependent => "dependent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
            DependencyKind::Discrete => "discrete",
        }
    }
}

impl fmt::Display for DependencyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for DependencyKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "dependent" => DependencyKind::Dependent,
            "constant" => DependencyKind::Constant,
            "fixed" => DependencyKind::Fixed,
            "tunable" => DependencyKind::Tunable,
            "discrete" => DependencyKind::Discrete,
            other => return Err(format!("unknown dependenciesKind {other:?}")),
        })
    }
}
