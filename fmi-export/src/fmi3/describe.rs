//! The FMI 3.0 modelDescription.xml (fmi3ModelDescription.xsd), built from
//! the same variable table as the FMI 2.0 one as the typed data model
//! [`model_description::fmi3`], which writes the XML. What differs from FMI
//! 2.0: typed variable elements (`<Float64>`, `<Int32>`, `<Boolean>`,
//! `<Enumeration>`) instead of `<ScalarVariable>`; `instantiationToken` for
//! the GUID; ModelStructure entries (`<Output>`, `<ContinuousStateDerivative>`,
//! `<InitialUnknown>`) refer to value references, not indices; `derivative`
//! names the state's value reference; the one independent variable `time` is
//! declared (added where the table has none, with the event indicators'
//! variables: [`Extras`]); `<EnumerationType>` in TypeDefinitions.

use crate::core::logging::CATEGORIES;
use crate::core::model::{CoSimulation, FmuModel};
use crate::core::table::enumeration_types;
use crate::core::units;
use crate::core::variables::{Access, Causality, Variable};
use crate::description::{initial, to_unit, variability};
use model_description::fmi3 as md;
use std::collections::BTreeSet;

/// The variables an FMI 3.0 description needs beyond the table: the one
/// independent variable `time` (FMI 3.0 requires exactly one) where the
/// table declares none, and one Float64 per event indicator (FMI 3.0
/// ModelStructure/EventIndicator refers to a variable). fmi3GetFloat64
/// reads them from the instance (its time, `event_indicators`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Extras {
    /// The value reference of the added `time`: 0 where the table leaves it
    /// free (as in the Reference FMUs), else one above the table's largest.
    /// `None` when the table has its own independent variable.
    pub time: Option<u32>,
    /// The value references of the event indicators' variables, after the table's (and `time`'s).
    pub indicators: Vec<u32>,
}

pub fn extras<M: FmuModel>(vars: &[Variable<M>]) -> Extras {
    let mut next = vars.iter().map(|v| v.value_reference + 1).max().unwrap_or(0);
    let time = if vars.iter().any(|v| v.causality == Causality::Independent) {
        None
    } else if vars.iter().all(|v| v.value_reference != 0) {
        Some(0)
    } else {
        next += 1;
        Some(next - 1)
    };
    let indicators = (next..).take(M::EVENT_INDICATORS).collect();
    Extras { time, indicators }
}

/// The name of the added independent variable.
pub const TIME_NAME: &str = "time";

/// The name of the added variable of event indicator `k` (0-based).
pub fn indicator_name(k: usize) -> String {
    format!("event_indicator_{}", k + 1)
}

/// The data model's form of the table's causality, variability and initial.
fn causality(c: Causality) -> md::Causality {
    match c {
        Causality::Parameter => md::Causality::Parameter,
        Causality::CalculatedParameter => md::Causality::CalculatedParameter,
        Causality::Input => md::Causality::Input,
        Causality::Output => md::Causality::Output,
        Causality::Local => md::Causality::Local,
        Causality::Independent => md::Causality::Independent,
    }
}

/// A ModelStructure entry: the unknown's value reference and its
/// dependencies' (ascending, each `dependent`).
fn unknown<M>(vars: &[Variable<M>], v: &Variable<M>, deps: &[&str]) -> md::Unknown {
    let mut refs: Vec<u32> =
        deps.iter().filter_map(|n| vars.iter().find(|x| x.name == *n)).map(|x| x.value_reference).collect();
    refs.sort_unstable();
    refs.dedup();
    md::Unknown {
        value_reference: v.value_reference,
        dependencies_kind: Some(vec![md::DependencyKind::Dependent; refs.len()]),
        dependencies: Some(refs),
    }
}

/// The variable element of table entry `v`, its start taken from the model's defaults.
fn variable<M: FmuModel>(vars: &[Variable<M>], v: &Variable<M>, defaults: &M) -> md::Variable {
    // The attributes every element has, then the type's own.
    macro_rules! element {
        ($kind:ident($element:ident { $($field:ident: $value:expr),* $(,)? })) => {
            md::Variable::$kind(md::$element {
                name: v.name.into(),
                value_reference: v.value_reference,
                description: Some(v.description.into()),
                causality: Some(causality(v.causality)),
                variability: Some(variability(v.variability)),
                initial: v.initial.map(initial),
                $($field: $value,)*
                ..Default::default()
            })
        };
    }
    let start = v.has_start();
    match (&v.access, v.enumeration) {
        (Access::Integer { get, .. }, Some(e)) => element!(Enumeration(EnumerationVariable {
            declared_type: e.name.into(),
            start: start.then(|| get(defaults).into()),
        })),
        (Access::Real { get, .. }, _) => element!(Float64(Float64Variable {
            unit: v.unit.map(Into::into),
            display_unit: v.display_unit.map(Into::into),
            min: v.min,
            max: v.max,
            start: start.then(|| get(defaults)),
            derivative: v.derivative_of.and_then(|of| vars.iter().find(|s| s.name == of)).map(|s| s.value_reference),
        })),
        (Access::Integer { get, .. }, None) => element!(Int32(Int32Variable {
            min: v.min.map(|m| m as i32),
            max: v.max.map(|m| m as i32),
            start: start.then(|| get(defaults)),
        })),
        (Access::Boolean { get, .. }, _) => element!(Boolean(BooleanVariable { start: start.then(|| get(defaults)) })),
    }
}

/// A continuous Float64 the description adds to the table's variables.
fn added_float64(
    name: String,
    value_reference: u32,
    causality: md::Causality,
    description: String,
) -> md::Float64Variable {
    md::Float64Variable {
        name,
        value_reference,
        description: Some(description),
        causality: Some(causality),
        variability: Some(md::Variability::Continuous),
        ..Default::default()
    }
}

/// The FMI 3.0 description of the model with this table and token.
pub fn model_description<M: FmuModel>(vars: &[Variable<M>], token: &str) -> md::FmiModelDescription {
    let defaults = M::default();
    let extra = extras::<M>(vars);
    let time = extra.time.map(|vr| md::Float64Variable {
        unit: Some("s".into()),
        ..added_float64(TIME_NAME.into(), vr, md::Causality::Independent, "Simulation time".into())
    });
    let indicators = extra.indicators.iter().enumerate().map(|(k, &vr)| md::Float64Variable {
        initial: Some(md::Initial::Calculated),
        ..added_float64(
            indicator_name(k),
            vr,
            md::Causality::Local,
            format!("Event indicator {} (fmi3GetEventIndicators)", k + 1),
        )
    });
    let variables = (time.into_iter().map(md::Variable::Float64))
        .chain(vars.iter().map(|v| variable(vars, v, &defaults)))
        .chain(indicators.map(md::Variable::Float64))
        .collect();

    // Units: those the variables name, and "s" for time.
    let mut used: BTreeSet<&str> = vars.iter().filter_map(|v| v.unit).collect();
    used.insert("s");
    let enumerations: Vec<md::TypeDefinition> = enumeration_types(vars)
        .into_iter()
        .map(|e| {
            md::TypeDefinition::EnumerationType(md::EnumerationType {
                name: e.name.into(),
                description: Some(e.description.into()),
                quantity: None,
                items: e
                    .items
                    .iter()
                    .map(|i| md::Item {
                        name: i.name.into(),
                        value: i.value.into(),
                        description: Some(i.description.into()),
                    })
                    .collect(),
            })
        })
        .collect();
    let experiment = M::default_experiment();
    md::FmiModelDescription {
        fmi_version: "3.0".into(),
        model_name: M::MODEL_NAME.into(),
        instantiation_token: token.into(),
        description: Some(M::DESCRIPTION.into()),
        generation_tool: Some(format!("fmi-export {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("flat".into()),
        model_exchange: M::MODEL_EXCHANGE.then(|| md::ModelExchange {
            model_identifier: M::MODEL_IDENTIFIER.into(),
            needs_execution_tool: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivatives: Some(false),
            provides_adjoint_derivatives: Some(false),
            provides_per_element_dependencies: Some(false),
            needs_completed_integrator_step: Some(false),
            provides_evaluate_discrete_states: Some(false),
        }),
        co_simulation: Some(md::CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER.into(),
            needs_execution_tool: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivatives: Some(false),
            provides_adjoint_derivatives: Some(false),
            provides_per_element_dependencies: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            fixed_internal_step_size: match M::CO_SIMULATION {
                CoSimulation::Euler { step } => Some(step),
                CoSimulation::ModelStep | CoSimulation::Rk4 { .. } => None,
            },
            max_output_derivative_order: Some(0),
            recommended_intermediate_input_smoothness: None,
            provides_intermediate_update: Some(false),
            might_return_early_from_do_step: Some(false),
            can_return_early_after_intermediate_update: Some(false),
            has_event_mode: Some(false),
            provides_evaluate_discrete_states: Some(false),
        }),
        unit_definitions: Some(md::UnitDefinitions {
            units: units::CATALOGUE.iter().filter(|u| used.contains(u.name)).map(to_unit).collect(),
        }),
        type_definitions: (!enumerations.is_empty()).then_some(md::TypeDefinitions { types: enumerations }),
        log_categories: Some(md::LogCategories {
            categories: CATEGORIES
                .iter()
                .map(|&(name, d)| md::Category { name: name.into(), description: Some(d.into()) })
                .collect(),
        }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(experiment.start_time),
            stop_time: Some(experiment.stop_time),
            tolerance: None,
            step_size: Some(experiment.step_size),
        }),
        model_variables: md::ModelVariables { variables },
        // In the XSD's order: outputs, state derivatives (their order is the
        // state vector's), initial unknowns, event indicators.
        model_structure: md::ModelStructure {
            outputs: (vars.iter().filter(|v| v.causality == Causality::Output))
                .map(|v| unknown(vars, v, v.depends_on.unwrap_or_default()))
                .collect(),
            continuous_state_derivatives: (vars.iter().filter(|v| v.derivative_of.is_some()))
                .map(|v| unknown(vars, v, v.depends_on.unwrap_or_default()))
                .collect(),
            clocked_states: Vec::new(),
            initial_unknowns: (vars.iter().filter(|v| v.is_initial_unknown()))
                .map(|v| unknown(vars, v, v.initial_depends_on.unwrap_or_default()))
                .collect(),
            event_indicators: (extra.indicators.iter())
                .map(|&vr| md::Unknown { value_reference: vr, ..Default::default() })
                .collect(),
        },
        ..Default::default()
    }
}

/// The FMI 3.0 description of `M`, with the GUID of the FMI 2.0 one as
/// instantiationToken (the binary checks one token for both APIs).
pub fn xml<M: FmuModel>() -> String {
    let info = M::info();
    model_description::<M>(info.variables(), &info.guid)
        .to_xml()
        .unwrap_or_else(|e| panic!("{}: cannot write the FMI 3.0 modelDescription: {e}", M::MODEL_IDENTIFIER))
}

/// documentation/index.html of the FMI 3.0 FMU.
pub fn documentation_html<M: FmuModel>() -> String {
    let interfaces = if M::MODEL_EXCHANGE { "Co-Simulation and Model Exchange" } else { "Co-Simulation" };
    let id = M::MODEL_IDENTIFIER;
    let interface = format!(
        "<p>FMI 3.0 {interfaces}, instantiationToken <code>{guid}</code>. Binaries: \
         <code>binaries/x86_64-linux/{id}.so</code> (the same library also exports the FMI 2.0 API). \
         Enumerations are read and written with fmi3GetInt64/fmi3SetInt64, Integers with \
         fmi3GetInt32/fmi3SetInt32, Reals with fmi3GetFloat64/fmi3SetFloat64.</p>",
        guid = M::info().guid
    );
    crate::files::documentation_html::<M>(&interface, "Set and read with fmi3SetInt64/fmi3GetInt64.")
}
