//! What both front-ends' modelDescription.xml writers share: the data
//! model's form (`model_description`, whose units, variability and initial
//! both FMI versions use) of the core's units and enums.

use crate::core::units::UnitSpec;
use crate::core::variables::{Initial, Variability};
use model_description as md;

/// The model-description form of a unit.
pub fn to_unit(spec: &UnitSpec) -> md::Unit {
    let nz = |e: i32| if e == 0 { None } else { Some(e) };
    let exps = [spec.kg, spec.m, spec.s, spec.rad];
    md::Unit {
        name: spec.name.to_string(),
        base_unit: Some(md::BaseUnit {
            kg: nz(spec.kg),
            m: nz(spec.m),
            s: nz(spec.s),
            rad: nz(spec.rad),
            // A dimensionless "1" still needs a BaseUnit, with factor 1.
            factor: if exps.iter().all(|&e| e == 0) { Some(1.0) } else { None },
            ..Default::default()
        }),
        display_units: spec
            .display
            .iter()
            .map(|&(name, factor)| md::DisplayUnit { name: name.to_string(), factor: Some(factor), offset: None })
            .collect(),
    }
}

/// The data model's form of the table's variability.
pub fn variability(v: Variability) -> md::Variability {
    match v {
        Variability::Constant => md::Variability::Constant,
        Variability::Fixed => md::Variability::Fixed,
        Variability::Tunable => md::Variability::Tunable,
        Variability::Discrete => md::Variability::Discrete,
        Variability::Continuous => md::Variability::Continuous,
    }
}

/// The data model's form of the table's initial.
pub fn initial(i: Initial) -> md::Initial {
    match i {
        Initial::Exact => md::Initial::Exact,
        Initial::Approx => md::Initial::Approx,
        Initial::Calculated => md::Initial::Calculated,
    }
}
