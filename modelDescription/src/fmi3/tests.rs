//! FMI 3.0 whole-document tests: round trip, document order of mixed variable
//! types, and parsing two Reference FMUs' descriptions (tests/data).

use super::*;

/// A description using every modelled element and attribute kind, with
/// variables of every type interleaved.
fn full_description() -> FmiModelDescription {
    let unknown = |vr: u32, deps: &[u32], kind: DependencyKind| Unknown {
        value_reference: vr,
        dependencies: Some(deps.to_vec()),
        dependencies_kind: Some(vec![kind; deps.len()]),
    };
    FmiModelDescription {
        fmi_version: "3.0".into(),
        model_name: "AuvDepth".into(),
        instantiation_token: "{8c4e810f-3df3-4a00-8276-176fa3c9f000}".into(),
        description: Some("Depth plant: \"heave\" & <pitch>, 'two'\tDOF\nline 2".into()),
        author: Some("AUV team".into()),
        version: Some("0.1.0".into()),
        copyright: Some("(c) 2024".into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some("model-description (Rust)".into()),
        generation_date_and_time: Some("2024-05-01T12:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        model_exchange: Some(ModelExchange {
            model_identifier: "auv_depth".into(),
            needs_execution_tool: Some(false),
            can_be_instantiated_only_once_per_process: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(false),
            provides_directional_derivatives: Some(false),
            provides_adjoint_derivatives: Some(true),
            provides_per_element_dependencies: Some(false),
            needs_completed_integrator_step: Some(true),
            provides_evaluate_discrete_states: Some(false),
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: "auv_depth".into(),
            needs_execution_tool: Some(true),
            can_handle_variable_communication_step_size: Some(true),
            fixed_internal_step_size: Some(1e-3),
            max_output_derivative_order: Some(0),
            recommended_intermediate_input_smoothness: Some(-1),
            provides_intermediate_update: Some(false),
            might_return_early_from_do_step: Some(true),
            can_return_early_after_intermediate_update: Some(false),
            has_event_mode: Some(true),
            provides_evaluate_discrete_states: Some(false),
            ..Default::default()
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![Unit {
                name: "rad".into(),
                base_unit: Some(BaseUnit { rad: Some(1), factor: Some(1.0), ..Default::default() }),
                display_units: vec![DisplayUnit {
                    name: "deg".into(),
                    factor: Some(180.0 / std::f64::consts::PI),
                    offset: Some(0.0),
                }],
            }],
        }),
        type_definitions: Some(TypeDefinitions {
            types: vec![
                TypeDefinition::EnumerationType(EnumerationType {
                    name: "Mode".into(),
                    description: Some("slow < fast".into()),
                    quantity: Some("Mode".into()),
                    items: vec![
                        Item { name: "slow".into(), value: 1, description: Some("a".into()) },
                        Item { name: "fast".into(), value: 1 << 40, description: None },
                    ],
                }),
                TypeDefinition::Float64Type(Float64Type {
                    name: "Angle".into(),
                    description: Some("an angle".into()),
                    quantity: Some("Angle".into()),
                    unit: Some("rad".into()),
                    display_unit: Some("deg".into()),
                    relative_quantity: Some(false),
                    unbounded: Some(true),
                    min: Some(-std::f64::consts::PI),
                    max: Some(std::f64::consts::PI),
                    nominal: Some(0.1),
                }),
            ],
        }),
        log_categories: Some(LogCategories {
            categories: vec![
                Category { name: "logEvents".into(), description: Some("Log events".into()) },
                Category { name: "logAll".into(), description: None },
            ],
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(60.0),
            tolerance: Some(1e-6),
            step_size: Some(0.01),
        }),
        model_variables: ModelVariables {
            variables: vec![
                Variable::Float64(Float64Variable {
                    name: "time".into(),
                    value_reference: 0,
                    causality: Some(Causality::Independent),
                    variability: Some(Variability::Continuous),
                    unit: Some("s".into()),
                    ..Default::default()
                }),
                Variable::Int32(Int32Variable {
                    name: "n".into(),
                    value_reference: 7,
                    description: Some("count".into()),
                    causality: Some(Causality::StructuralParameter),
                    variability: Some(Variability::Fixed),
                    initial: Some(Initial::Exact),
                    declared_type: Some("Count".into()),
                    quantity: Some("Count".into()),
                    min: Some(i32::MIN),
                    max: Some(100),
                    start: Some(-3),
                    ..Default::default()
                }),
                Variable::Float64(Float64Variable {
                    name: "theta".into(),
                    value_reference: 1,
                    description: Some("pitch".into()),
                    causality: Some(Causality::Output),
                    variability: Some(Variability::Continuous),
                    initial: Some(Initial::Approx),
                    can_handle_multiple_set_per_time_instant: Some(false),
                    intermediate_update: Some(true),
                    previous: Some(9),
                    declared_type: Some("Angle".into()),
                    quantity: Some("Angle".into()),
                    unit: Some("rad".into()),
                    display_unit: Some("deg".into()),
                    relative_quantity: Some(true),
                    unbounded: Some(false),
                    min: Some(-1.5),
                    max: Some(1.5),
                    nominal: Some(0.2),
                    start: Some(0.1),
                    derivative: None,
                    reinit: Some(true),
                }),
                Variable::Boolean(BooleanVariable {
                    name: "on".into(),
                    value_reference: 3,
                    causality: Some(Causality::Input),
                    variability: Some(Variability::Discrete),
                    declared_type: Some("Switch".into()),
                    start: Some(true),
                    ..Default::default()
                }),
                Variable::Float64(Float64Variable {
                    name: "der(theta)".into(),
                    value_reference: 2,
                    causality: Some(Causality::Local),
                    initial: Some(Initial::Calculated),
                    derivative: Some(1),
                    ..Default::default()
                }),
                Variable::Enumeration(EnumerationVariable {
                    name: "mode".into(),
                    value_reference: 4,
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Tunable),
                    declared_type: "Mode".into(),
                    quantity: Some("Mode".into()),
                    min: Some(1),
                    max: Some(1 << 40),
                    start: Some(1 << 40),
                    ..Default::default()
                }),
                Variable::Int64(Int64Variable {
                    name: "ticks".into(),
                    value_reference: 5,
                    causality: Some(Causality::CalculatedParameter),
                    variability: Some(Variability::Constant),
                    min: Some(i64::MIN),
                    max: Some(i64::MAX),
                    start: Some(-(1 << 50)),
                    ..Default::default()
                }),
            ],
        },
        model_structure: ModelStructure {
            outputs: vec![unknown(1, &[], DependencyKind::Dependent)],
            continuous_state_derivatives: vec![unknown(2, &[1, 3], DependencyKind::Constant)],
            clocked_states: vec![],
            initial_unknowns: vec![
                unknown(1, &[4], DependencyKind::Dependent),
                Unknown { value_reference: 2, dependencies: None, dependencies_kind: None },
            ],
            event_indicators: vec![Unknown { value_reference: 1, ..Default::default() }],
        },
    }
}

#[test]
fn full_round_trip() {
    let md = full_description();
    let xml = md.to_xml().unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"), "{xml}");
    assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md, "{xml}");
    // The special characters are escaped (so the round trip above keeps them).
    assert!(!xml.contains("<pitch>") && !xml.contains('\t') && xml.contains("&amp;"), "{xml}");
}

#[test]
fn variables_keep_document_order_across_types() {
    let md = full_description();
    let xml = md.to_xml().unwrap();
    let names: Vec<&str> = md.model_variables.variables.iter().map(Variable::name).collect();
    assert_eq!(names, ["time", "n", "theta", "on", "der(theta)", "mode", "ticks"]);
    // Written in that order, each under its type's element name.
    let mut at = 0;
    for (element, name) in [
        ("Float64", "time"),
        ("Int32", "n"),
        ("Float64", "theta"),
        ("Boolean", "on"),
        ("Float64", "der(theta)"),
        ("Enumeration", "mode"),
        ("Int64", "ticks"),
    ] {
        let tag = format!("<{element} name=\"{name}\"");
        let found = xml[at..].find(&tag).unwrap_or_else(|| panic!("{tag} not after byte {at} in {xml}"));
        at += found + tag.len();
    }
    // And parsed back in document order.
    let back = FmiModelDescription::from_xml(&xml).unwrap();
    let back_names: Vec<&str> = back.model_variables.variables.iter().map(Variable::name).collect();
    assert_eq!(back_names, names);
    assert_eq!(back.variable(2).map(|v| (v.name(), v.initial())), Some(("der(theta)", Some(Initial::Calculated))));
    assert_eq!(back.variable(7).and_then(Variable::causality), Some(Causality::StructuralParameter));
    assert!(back.variable(99).is_none());
}

#[test]
fn minimal_description_writes_required_parts_only() {
    let md = FmiModelDescription { model_name: "M".into(), instantiation_token: "{t}".into(), ..Default::default() };
    let xml = md.to_xml().unwrap();
    assert!(xml.contains("fmiVersion=\"3.0\""), "{xml}");
    assert!(xml.contains("<ModelVariables />") && xml.contains("<ModelStructure />"), "{xml}");
    for absent in ["description=", "CoSimulation", "UnitDefinitions", "TypeDefinitions", "Output"] {
        assert!(!xml.contains(absent), "{absent} in {xml}");
    }
    assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
}

#[test]
fn empty_dependencies_are_written_and_absent_ones_omitted() {
    let xml = full_description().to_xml().unwrap();
    assert!(xml.contains("<Output valueReference=\"1\" dependencies=\"\" dependenciesKind=\"\" />"), "{xml}");
    assert!(xml.contains("<InitialUnknown valueReference=\"2\" />"), "{xml}");
    assert!(
        xml.contains("<ContinuousStateDerivative valueReference=\"2\" dependencies=\"1 3\" dependenciesKind=\"constant constant\" />"),
        "{xml}"
    );
    assert!(xml.contains("fixedInternalStepSize=\"0.001\""), "{xml}");
}

const BOUNCING_BALL: &str = include_str!("../../tests/data/BouncingBall-fmi3.xml");
const STAIR: &str = include_str!("../../tests/data/Stair-fmi3.xml");

#[test]
fn parses_the_reference_bouncing_ball() {
    let md = FmiModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!((md.fmi_version.as_str(), md.model_name.as_str()), ("3.0", "BouncingBall"));
    assert_eq!(md.instantiation_token, "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}");
    let me = md.model_exchange.as_ref().unwrap();
    assert_eq!((me.can_get_and_set_fmu_state, me.needs_completed_integrator_step), (Some(true), None));
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "BouncingBall");
    assert_eq!((cs.fixed_internal_step_size, cs.has_event_mode), (Some(1e-3), Some(true)));
    assert_eq!(cs.might_return_early_from_do_step, Some(true));
    let units = &md.unit_definitions.as_ref().unwrap().units;
    assert_eq!(units.iter().map(|u| u.name.as_str()).collect::<Vec<_>>(), ["m", "m/s", "m/s2"]);
    assert_eq!(units[0].display_units[0].factor, Some(3.280839895));
    assert_eq!(units[2].base_unit.as_ref().map(|b| (b.m, b.s)), Some((Some(1), Some(-2))));
    let types = &md.type_definitions.as_ref().unwrap().types;
    assert_eq!(types.len(), 3);
    let TypeDefinition::Float64Type(position) = &types[0] else { panic!("{types:?}") };
    assert_eq!((position.name.as_str(), position.unit.as_deref()), ("Position", Some("m")));
    assert_eq!(md.log_categories.as_ref().unwrap().categories[1].name, "logStatusError");
    let e = md.default_experiment.as_ref().unwrap();
    assert_eq!((e.start_time, e.stop_time, e.step_size), (Some(0.0), Some(3.0), Some(0.01)));

    let vars = &md.model_variables.variables;
    let names: Vec<&str> = vars.iter().map(Variable::name).collect();
    assert_eq!(names, ["time", "h", "der(h)", "v", "der(v)", "g", "e", "v_min"]);
    // `h` has an <Alias> child, skipped.
    let Some(Variable::Float64(h)) = md.variable(1) else { panic!("{vars:?}") };
    assert_eq!(h.declared_type.as_deref(), Some("Position"));
    assert_eq!((h.start, h.reinit, h.intermediate_update), (Some(1.0), Some(true), Some(true)));
    assert_eq!((h.causality, h.initial), (Some(Causality::Output), Some(Initial::Exact)));
    let Some(Variable::Float64(der_v)) = md.variable(4) else { panic!() };
    assert_eq!(der_v.derivative, Some(3));
    let Some(Variable::Float64(e)) = md.variable(6) else { panic!() };
    assert_eq!((e.start, e.min, e.max, e.variability), (Some(0.7), Some(0.5), Some(1.0), Some(Variability::Tunable)));
    let v_min = md.variable(7).unwrap();
    assert_eq!((v_min.causality(), v_min.variability()), (None, Some(Variability::Constant)));

    let ms = &md.model_structure;
    assert_eq!(
        ms.outputs.iter().map(|u| (u.value_reference, u.dependencies.clone())).collect::<Vec<_>>(),
        [(1, Some(vec![])), (3, Some(vec![]))]
    );
    assert_eq!(ms.continuous_state_derivatives[1].dependencies, Some(vec![5]));
    assert_eq!(ms.continuous_state_derivatives[1].dependencies_kind, Some(vec![DependencyKind::Constant]));
    assert_eq!(ms.initial_unknowns.len(), 2);
    assert_eq!(ms.event_indicators, [Unknown { value_reference: 1, dependencies: None, dependencies_kind: None }]);

    // What was parsed writes back to the same model.
    assert_eq!(FmiModelDescription::from_xml(&md.to_xml().unwrap()).unwrap(), md);
}

#[test]
fn parses_the_reference_stair() {
    let md = FmiModelDescription::from_xml(STAIR).unwrap();
    assert!(md.unit_definitions.is_none() && md.type_definitions.is_none());
    let Some(Variable::Int32(counter)) = md.variable(1) else { panic!("{:?}", md.model_variables) };
    assert_eq!(counter.name, "counter");
    assert_eq!((counter.start, counter.max, counter.min), (Some(1), Some(10), None));
    assert_eq!((counter.variability, counter.initial), (Some(Variability::Discrete), Some(Initial::Exact)));
    assert_eq!(md.model_structure.outputs, [Unknown { value_reference: 1, ..Default::default() }]);
}

#[test]
fn unmodelled_types_and_bad_values_are_errors() {
    let doc = |vars: &str| {
        format!(
            "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"M\" instantiationToken=\"t\">\
             <ModelVariables>{vars}</ModelVariables><ModelStructure/></fmiModelDescription>"
        )
    };
    assert!(FmiModelDescription::from_xml(&doc("<Float64 name=\"x\" valueReference=\"1\"/>")).is_ok());
    for bad in [
        "<Float32 name=\"x\" valueReference=\"1\"/>",
        "<Float64 name=\"x\"/>",
        "<Float64 name=\"x\" valueReference=\"-1\"/>",
        "<Float64 name=\"x\" valueReference=\"1\" causality=\"sideways\"/>",
        "<Int32 name=\"x\" valueReference=\"1\" start=\"1.5\"/>",
        "<Enumeration name=\"x\" valueReference=\"1\"/>",
    ] {
        let e = FmiModelDescription::from_xml(&doc(bad)).expect_err(bad);
        assert!(e.to_string().starts_with("modelDescription.xml: "), "{e}");
    }
}
