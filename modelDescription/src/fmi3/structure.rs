//! Model structure (fmi3ModelDescription.xsd, `fmiModelDescription/ModelStructure`).

use super::DependencyKind;
use serde::{Deserialize, Serialize};

/// `<ModelStructure>`: the XSD's sequence of `<Output>`, `<ContinuousStateDerivative>`,
/// `<ClockedState>`, `<InitialUnknown>` and `<EventIndicator>` elements, each
/// kind contiguous, so one list per kind keeps the document order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Output>`: one per variable with causality `output`.
    #[serde(rename = "Output", default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Unknown>,
    /// `<ContinuousStateDerivative>`: one per continuous state, in state-vector order.
    #[serde(rename = "ContinuousStateDerivative", default, skip_serializing_if = "Vec::is_empty")]
    pub continuous_state_derivatives: Vec<Unknown>,
    /// `<ClockedState>`.
    #[serde(rename = "ClockedState", default, skip_serializing_if = "Vec::is_empty")]
    pub clocked_states: Vec<Unknown>,
    /// `<InitialUnknown>`: unknowns of Initialization Mode.
    #[serde(rename = "InitialUnknown", default, skip_serializing_if = "Vec::is_empty")]
    pub initial_unknowns: Vec<Unknown>,
    /// `<EventIndicator>`: one per event indicator, in `fmi3GetEventIndicators` order.
    #[serde(rename = "EventIndicator", default, skip_serializing_if = "Vec::is_empty")]
    pub event_indicators: Vec<Unknown>,
}

/// An unknown (type `fmi3Unknown`): a variable and the variables it depends on,
/// all by value reference.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unknown {
    /// `@valueReference` of the unknown.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// `@dependencies`: value references, space-separated. `None` omits the
    /// attribute (dependent on all knowns); `Some(vec![])` writes
    /// `dependencies=""` (depends on nothing).
    #[serde(rename = "@dependencies", default, with = "crate::list_attr", skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<Vec<u32>>,
    /// `@dependenciesKind`: one kind per entry of `dependencies`, space-separated.
    #[serde(rename = "@dependenciesKind", default, with = "crate::list_attr", skip_serializing_if = "Option::is_none")]
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}
