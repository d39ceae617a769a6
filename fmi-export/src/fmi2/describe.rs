//! modelDescription.xml, GUID, documentation and parameter-set files, all
//! generated from a model's variable table.

use crate::core::bytes::fnv1a64;
use crate::core::logging::CATEGORIES;
use crate::core::model::FmuModel;
use crate::core::units;
use crate::core::variables::{Access, Causality, Variable};
use crate::description::{initial, to_unit, variability};
use model_description as md;
use std::collections::BTreeSet;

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

/// The ScalarVariable's description: the table's, and for an Enumeration (an
/// Integer in FMI 2.0) its items, so that a user of any tool sees the choices.
fn description<M>(v: &Variable<M>) -> String {
    match v.enumeration {
        Some(e) => {
            format!("{} [an Integer here, the Enumeration {} in FMI 3.0: {}]", v.description, e.name, e.listing())
        }
        None => v.description.to_string(),
    }
}

/// `index_of` gives a variable's 1-based ScalarVariable index by name.
fn start_of<M: FmuModel>(v: &Variable<M>, defaults: &M, index_of: impl Fn(&str) -> Option<u32>) -> md::VariableKind {
    let start = v.has_start();
    if let (Some(e), Access::Integer { get, .. }) = (v.enumeration, &v.access) {
        // FMI 2.0 importers differ on Enumerations (OSP libcosim warns and drops the
        // variable), all take an Integer: one ranging over the items, which the
        // description lists (`description`); FMI 3.0 keeps the Enumeration type. A value
        // between two items is still refused by the set (check_value).
        return md::VariableKind::Integer(md::IntegerVariable {
            min: e.items.iter().map(|i| i.value).min(),
            max: e.items.iter().map(|i| i.value).max(),
            start: start.then(|| get(defaults)),
            ..Default::default()
        });
    }
    match v.access {
        Access::Real { get, .. } => md::VariableKind::Real(md::RealVariable {
            unit: v.unit.map(str::to_string),
            display_unit: v.display_unit.map(str::to_string),
            min: v.min,
            max: v.max,
            start: start.then(|| get(defaults)),
            derivative: v.derivative_of.and_then(index_of),
            ..Default::default()
        }),
        Access::Integer { get, .. } => md::VariableKind::Integer(md::IntegerVariable {
            min: v.min.map(|x| x as i32),
            max: v.max.map(|x| x as i32),
            start: start.then(|| get(defaults)),
            ..Default::default()
        }),
        Access::Boolean { get, .. } => {
            md::VariableKind::Boolean(md::BooleanVariable { start: start.then(|| get(defaults)), ..Default::default() })
        }
    }
}

/// The description of the model, with the given GUID.
pub fn model_description<M: FmuModel>(vars: &[Variable<M>], guid: &str) -> md::FmiModelDescription {
    let defaults = M::default();
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).map(|i| i as u32 + 1);
    let used_units: BTreeSet<&str> = vars.iter().filter_map(|v| v.unit).collect();
    let unit_definitions = md::UnitDefinitions {
        units: units::CATALOGUE.iter().filter(|u| used_units.contains(u.name)).map(to_unit).collect(),
    };
    let model_variables = md::ModelVariables {
        variables: vars
            .iter()
            .map(|v| md::ScalarVariable {
                name: v.name.to_string(),
                value_reference: v.value_reference,
                description: Some(description(v)),
                causality: Some(causality(v.causality)),
                variability: Some(variability(v.variability)),
                initial: v.initial.map(initial),
                can_handle_multiple_set_per_time_instant: None,
                kind: start_of(v, &defaults, index_of),
            })
            .collect(),
    };
    // ModelStructure lists: the knowns' ScalarVariable indices in ascending
    // order (FMI 2.0 section 2.2.8), each entering without particular structure.
    let unknown = |i: usize, deps: &[&str]| {
        let mut indices: Vec<u32> = deps.iter().filter_map(|n| index_of(n)).collect();
        indices.sort_unstable();
        indices.dedup();
        md::Unknown {
            index: i as u32 + 1,
            dependencies_kind: Some(indices.iter().map(|_| md::DependencyKind::Dependent).collect()),
            dependencies: Some(indices),
        }
    };
    let outputs: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| unknown(i, v.depends_on.unwrap_or_default()))
        .collect();
    let derivatives: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.derivative_of.is_some())
        .map(|(i, v)| unknown(i, v.depends_on.unwrap_or_default()))
        .collect();
    // Initial unknowns: outputs that are not exact, calculated parameters,
    // continuous states and their derivatives.
    let initial_unknowns: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_initial_unknown())
        .map(|(i, v)| unknown(i, v.initial_depends_on.unwrap_or_default()))
        .collect();
    let experiment = M::default_experiment();
    md::FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: M::MODEL_NAME.into(),
        guid: guid.into(),
        description: Some(M::DESCRIPTION.into()),
        generation_tool: Some(format!("fmi-export {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(M::EVENT_INDICATORS as u32),
        model_exchange: M::MODEL_EXCHANGE.then(|| md::ModelExchange {
            model_identifier: M::MODEL_IDENTIFIER.into(),
            needs_execution_tool: Some(false),
            completed_integrator_step_not_needed: Some(true),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
        }),
        co_simulation: Some(md::CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER.into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
        }),
        unit_definitions: Some(unit_definitions),
        type_definitions: None,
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
        model_variables,
        model_structure: md::ModelStructure {
            outputs: (!outputs.is_empty()).then_some(md::Unknowns { unknowns: outputs }),
            derivatives: (!derivatives.is_empty()).then_some(md::Unknowns { unknowns: derivatives }),
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(md::Unknowns { unknowns: initial_unknowns }),
        },
        ..Default::default()
    }
}

/// The GUID is a hash of the description written without it, so it changes
/// whenever anything in the description does; then the final XML.
pub fn guid_and_xml<M: FmuModel>(vars: &[Variable<M>]) -> (String, String) {
    let unsigned = model_description(vars, "")
        .to_xml()
        .unwrap_or_else(|e| panic!("{}: cannot write modelDescription: {e}", M::MODEL_IDENTIFIER));
    let a = fnv1a64(unsigned.as_bytes());
    let b = fnv1a64(format!("{}{unsigned}", M::MODEL_IDENTIFIER).as_bytes());
    let guid = format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    );
    let xml = model_description(vars, &guid)
        .to_xml()
        .unwrap_or_else(|e| panic!("{}: cannot write modelDescription: {e}", M::MODEL_IDENTIFIER));
    (guid, xml)
}

/// documentation/index.html of the FMI 2.0 FMU.
pub fn documentation_html<M: FmuModel>() -> String {
    let id = M::MODEL_IDENTIFIER;
    let interface = format!(
        "<p>FMI 2.0 co-simulation, GUID <code>{guid}</code>. Binaries: <code>binaries/linux64/{id}.so</code>\n\
         (a build on Windows gives <code>binaries/win64/{id}.dll</code>, on macOS <code>binaries/darwin64/{id}.dylib</code>).</p>",
        guid = M::info().guid
    );
    crate::files::documentation_html::<M>(
        &interface,
        "FMI 2.0 declares each variable of these types as an Integer ranging over the items (OSP libcosim \
         and other FMI 2.0 importers drop Enumeration variables), its description listing them; set and read \
         with fmi2SetInteger/fmi2GetInteger, a value that is not an item is refused.",
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::table::validate_table;
    use crate::test_model::Decay;

    /// The Decay table with one variable of each kind the Reference FMUs'
    /// ports need: the independent time, a state output, an Integer output
    /// and a constant.
    fn with_reference_kinds() -> Vec<Variable<Decay>> {
        let mut t = crate::Table::<Decay>::default();
        t.independent("time", 20, "s", "simulation time");
        t.state_output("z", 21, "m", "a state that is an output", crate::field!(x));
        t.integer_output("k", 22, "a discrete Integer output", crate::field!(n)).range(None, Some(100.0));
        t.constant("c", 23, "m/s", "a constant", |_| 0.5);
        let mut vars = Decay::variable_table();
        vars.extend(t.into_vec());
        vars
    }

    #[test]
    fn independent_state_outputs_integer_outputs_and_constants_are_described() {
        let vars = with_reference_kinds();
        // Decay has no continuous states, so the state output has no
        // derivative row here; the table is otherwise consistent.
        let e = validate_table(&vars).unwrap_err();
        assert!(e.starts_with("row 10 ('z'): the continuous state 'z' has no derivative row"), "{e}");
        let md = model_description(&vars, "{x}");
        let by_name = |n: &str| md.model_variables.variables.iter().find(|v| v.name == n).unwrap();
        let index = |n: &str| md.model_variables.variables.iter().position(|v| v.name == n).unwrap() as u32 + 1;
        let time = by_name("time");
        assert_eq!((time.causality, time.initial), (Some(md::Causality::Independent), None));
        assert_eq!(
            time.kind,
            md::VariableKind::Real(md::RealVariable { unit: Some("s".into()), ..Default::default() })
        );
        let z = by_name("z");
        assert_eq!((z.causality, z.initial), (Some(md::Causality::Output), Some(md::Initial::Exact)));
        assert!(matches!(&z.kind, md::VariableKind::Real(r) if r.start == Some(2.0)));
        let k = by_name("k");
        assert_eq!((k.variability, k.initial), (Some(md::Variability::Discrete), Some(md::Initial::Exact)));
        assert!(matches!(&k.kind, md::VariableKind::Integer(i) if i.start == Some(3) && i.max == Some(100)));
        let c = by_name("c");
        assert_eq!((c.causality, c.variability), (Some(md::Causality::Local), Some(md::Variability::Constant)));
        assert!(matches!(&c.kind, md::VariableKind::Real(r) if r.start == Some(0.5)));
        // Outputs with initial = exact are outputs but not initial unknowns; time is neither.
        let outputs: Vec<u32> = md.model_structure.outputs.unwrap().unknowns.iter().map(|u| u.index).collect();
        let initial: Vec<u32> = md.model_structure.initial_unknowns.unwrap().unknowns.iter().map(|u| u.index).collect();
        assert!(outputs.contains(&index("z")) && outputs.contains(&index("k")), "{outputs:?}");
        for n in ["time", "z", "k", "c"] {
            assert!(!initial.contains(&index(n)), "{n} listed as an initial unknown: {initial:?}");
        }
        assert!(!outputs.contains(&index("time")));
    }

    #[test]
    fn a_state_output_is_settable_only_before_initialization_ends() {
        use crate::core::variables::SetPhase;
        let vars = with_reference_kinds();
        for n in ["z", "k"] {
            let v = vars.iter().find(|v| v.name == n).unwrap();
            assert!(v.settable(SetPhase::BeforeInitialization) && v.settable(SetPhase::Initialization), "{n}");
            assert!(!v.settable(SetPhase::Stepping) && !v.settable(SetPhase::ContinuousTime), "{n}");
        }
        // A calculated output stays unsettable.
        assert!(!vars.iter().find(|v| v.name == "x").unwrap().settable(SetPhase::BeforeInitialization));
        for n in ["time", "c"] {
            let v = vars.iter().find(|v| v.name == n).unwrap();
            assert!(!v.settable(SetPhase::BeforeInitialization), "{n}");
        }
    }

    #[test]
    fn the_independent_variable_and_calculated_outputs_have_no_setter() {
        let mut vars = with_reference_kinds();
        let i = vars.iter().position(|v| v.name == "time").unwrap();
        vars[i].access = Access::Real { get: |_| 0.0, set: Some(|m, v| m.x = v) };
        let e = validate_table(&vars).unwrap_err();
        assert!(e.contains("independent variable 'time' has a setter"), "{e}");
        let mut vars = with_reference_kinds();
        let i = vars.iter().position(|v| v.name == "z").unwrap();
        vars[i].initial = Some(crate::core::variables::Initial::Calculated);
        let e = validate_table(&vars).unwrap_err();
        assert!(e.contains("'z' is a Output with a setter"), "{e}");
    }

    #[test]
    fn structure_lists_dependencies_as_ascending_indices_with_kinds() {
        let md = model_description(&Decay::variable_table(), "{x}");
        let init = &md.model_structure.initial_unknowns.unwrap().unknowns;
        // y (index 5) depends initially on x0 (2) and gain (6), declared as ["x0", "gain"].
        let y = init.iter().find(|u| u.index == 5).unwrap();
        assert_eq!(y.dependencies, Some(vec![2, 6]));
        assert_eq!(y.dependencies_kind.as_ref().map(Vec::len), Some(2));
        let outputs = &md.model_structure.outputs.unwrap().unknowns;
        assert_eq!(outputs.iter().find(|u| u.index == 4).unwrap().dependencies, Some(vec![]));
    }
}
