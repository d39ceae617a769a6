//! Whole-document tests: round trip, parsing a Reference-FMU-style description,
//! and the exact placement of attributes in the written XML.

use super::*;

fn real(name: &str, vr: u32, kind: RealVariable) -> ScalarVariable {
    ScalarVariable { name: name.into(), value_reference: vr, kind: VariableKind::Real(kind), ..Default::default() }
}

/// Writes `xml` into the directory named by `MODEL_DESCRIPTION_XML_OUT`, if set,
/// for checking the output with external tools (e.g. an XSD validator).
fn dump(file: &str, xml: &str) {
    if let Some(dir) = std::env::var_os("MODEL_DESCRIPTION_XML_OUT") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(file), xml).unwrap();
    }
}

/// A description using every modelled element and attribute kind.
fn full_description() -> FmiModelDescription {
    FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: "AuvDepth".into(),
        guid: "{8c4e810f-3df3-4a00-8276-176fa3c9f000}".into(),
        description: Some("Depth plant: \"heave\" & <pitch>, 2 DOF".into()),
        author: Some("AUV team".into()),
        version: Some("0.1.0".into()),
        copyright: Some("(c) 2024".into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some("model-description (Rust)".into()),
        generation_date_and_time: Some("2024-05-01T12:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        model_exchange: None,
        co_simulation: Some(CoSimulation {
            model_identifier: "auv_depth".into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(false),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(false),
            provides_directional_derivative: Some(false),
            max_output_derivative_order: Some(0),
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![
                Unit {
                    name: "m".into(),
                    base_unit: Some(BaseUnit { m: Some(1), ..Default::default() }),
                    display_units: vec![DisplayUnit { name: "cm".into(), factor: Some(100.0), offset: None }],
                },
                Unit {
                    name: "degC".into(),
                    base_unit: Some(BaseUnit {
                        kg: Some(0),
                        m: Some(0),
                        s: Some(0),
                        a: Some(0),
                        k: Some(1),
                        mol: Some(0),
                        cd: Some(0),
                        rad: Some(0),
                        factor: Some(1.0),
                        offset: Some(273.15),
                    }),
                    display_units: vec![
                        DisplayUnit { name: "degF".into(), factor: Some(1.8), offset: Some(32.0) },
                        DisplayUnit { name: "K".into(), factor: None, offset: Some(273.15) },
                    ],
                },
                Unit {
                    name: "rad".into(),
                    base_unit: Some(BaseUnit { rad: Some(1), ..Default::default() }),
                    display_units: vec![DisplayUnit {
                        name: "deg".into(),
                        factor: Some(180.0 / std::f64::consts::PI),
                        offset: None,
                    }],
                },
                Unit {
                    name: "N".into(),
                    base_unit: Some(BaseUnit { kg: Some(1), m: Some(1), s: Some(-2), ..Default::default() }),
                    display_units: vec![DisplayUnit { name: "kN".into(), factor: Some(0.001), offset: None }],
                },
                Unit {
                    name: "m/s".into(),
                    base_unit: Some(BaseUnit { m: Some(1), s: Some(-1), ..Default::default() }),
                    display_units: vec![],
                },
                Unit {
                    name: "m/s2".into(),
                    base_unit: Some(BaseUnit { m: Some(1), s: Some(-2), ..Default::default() }),
                    display_units: vec![],
                },
                Unit { name: "1".into(), base_unit: None, display_units: vec![] },
            ],
        }),
        type_definitions: Some(TypeDefinitions {
            simple_types: vec![
                SimpleType {
                    name: "Depth".into(),
                    description: Some("Depth below surface, positive down".into()),
                    kind: SimpleTypeKind::Real(RealType {
                        quantity: Some("Length".into()),
                        unit: Some("m".into()),
                        display_unit: Some("cm".into()),
                        relative_quantity: Some(false),
                        min: Some(0.0),
                        max: Some(6000.0),
                        nominal: Some(10.0),
                        unbounded: Some(false),
                    }),
                },
                SimpleType {
                    name: "Count".into(),
                    description: None,
                    kind: SimpleTypeKind::Integer(IntegerType {
                        quantity: Some("Count".into()),
                        min: Some(0),
                        max: Some(i32::MAX),
                    }),
                },
                SimpleType { name: "Flag".into(), description: None, kind: SimpleTypeKind::Boolean(BooleanType {}) },
                SimpleType { name: "Label".into(), description: None, kind: SimpleTypeKind::String(StringType {}) },
                SimpleType {
                    name: "Mode".into(),
                    description: Some("Controller mode".into()),
                    kind: SimpleTypeKind::Enumeration(EnumerationType {
                        quantity: Some("Mode".into()),
                        items: vec![
                            Item { name: "off".into(), value: 1, description: None },
                            Item {
                                name: "depthHold".into(),
                                value: 2,
                                description: Some("Hold commanded depth".into()),
                            },
                            Item { name: "surface".into(), value: -3, description: None },
                        ],
                    }),
                },
            ],
        }),
        log_categories: Some(LogCategories {
            categories: vec![
                Category { name: "logEvents".into(), description: Some("Log events".into()) },
                Category { name: "logStatusError".into(), description: None },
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
                // 1
                ScalarVariable {
                    description: Some("Simulation time".into()),
                    causality: Some(Causality::Independent),
                    variability: Some(Variability::Continuous),
                    ..real("time", 0, RealVariable::default())
                },
                // 2
                ScalarVariable {
                    causality: Some(Causality::Output),
                    variability: Some(Variability::Continuous),
                    initial: Some(Initial::Exact),
                    ..real(
                        "z",
                        1,
                        RealVariable { declared_type: Some("Depth".into()), start: Some(1.5), ..Default::default() },
                    )
                },
                // 3
                ScalarVariable {
                    causality: Some(Causality::Local),
                    initial: Some(Initial::Calculated),
                    ..real(
                        "der(z)",
                        2,
                        RealVariable { unit: Some("m/s".into()), derivative: Some(2), ..Default::default() },
                    )
                },
                // 4
                ScalarVariable {
                    causality: Some(Causality::Input),
                    can_handle_multiple_set_per_time_instant: Some(true),
                    ..real(
                        "thrust",
                        3,
                        RealVariable {
                            declared_type: None,
                            quantity: Some("Force".into()),
                            unit: Some("N".into()),
                            display_unit: Some("kN".into()),
                            relative_quantity: Some(true),
                            min: Some(-250.5),
                            max: Some(f64::INFINITY),
                            nominal: Some(100.0),
                            unbounded: Some(true),
                            start: Some(0.1 + 0.2),
                            derivative: None,
                            reinit: Some(false),
                        },
                    )
                },
                // 5
                ScalarVariable {
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Fixed),
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Integer(IntegerVariable {
                        declared_type: Some("Count".into()),
                        quantity: Some("Count".into()),
                        min: Some(-5),
                        max: Some(i32::MAX),
                        start: Some(i32::MIN),
                    }),
                    ..real("n", 4, RealVariable::default())
                },
                // 6
                ScalarVariable {
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Tunable),
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Boolean(BooleanVariable {
                        declared_type: Some("Flag".into()),
                        start: Some(true),
                    }),
                    ..real("enabled", 5, RealVariable::default())
                },
                // 7
                ScalarVariable {
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Fixed),
                    initial: Some(Initial::Exact),
                    description: Some("multi\nline\tattr".into()),
                    kind: VariableKind::String(StringVariable {
                        declared_type: Some("Label".into()),
                        start: Some("  <b>&'q\"  ".into()),
                    }),
                    ..real("label", 6, RealVariable::default())
                },
                // 8
                ScalarVariable {
                    causality: Some(Causality::Output),
                    variability: Some(Variability::Discrete),
                    initial: Some(Initial::Approx),
                    kind: VariableKind::Enumeration(EnumerationVariable {
                        declared_type: "Mode".into(),
                        quantity: Some("Mode".into()),
                        min: Some(1),
                        max: Some(3),
                        start: Some(2),
                    }),
                    ..real("mode", 7, RealVariable::default())
                },
                // 9
                ScalarVariable {
                    causality: Some(Causality::CalculatedParameter),
                    variability: Some(Variability::Tunable),
                    kind: VariableKind::String(StringVariable { declared_type: None, start: None }),
                    ..real("id", 8, RealVariable::default())
                },
                // 10
                ScalarVariable {
                    variability: Some(Variability::Constant),
                    initial: Some(Initial::Exact),
                    ..real(
                        "g",
                        9,
                        RealVariable { start: Some(-9.80665), unit: Some("m/s2".into()), ..Default::default() },
                    )
                },
                // 11
                ScalarVariable {
                    causality: Some(Causality::Output),
                    variability: Some(Variability::Discrete),
                    kind: VariableKind::Boolean(BooleanVariable::default()),
                    ..real("surfaced", 10, RealVariable::default())
                },
            ],
        },
        model_structure: ModelStructure {
            outputs: Some(Unknowns {
                unknowns: vec![
                    Unknown { index: 2, dependencies: Some(vec![]), dependencies_kind: Some(vec![]) },
                    Unknown {
                        index: 8,
                        dependencies: Some(vec![2, 4]),
                        dependencies_kind: Some(vec![DependencyKind::Dependent, DependencyKind::Discrete]),
                    },
                    Unknown { index: 11, dependencies: None, dependencies_kind: None },
                ],
            }),
            derivatives: Some(Unknowns {
                unknowns: vec![Unknown {
                    index: 3,
                    dependencies: Some(vec![2, 4, 10]),
                    dependencies_kind: Some(vec![
                        DependencyKind::Fixed,
                        DependencyKind::Constant,
                        DependencyKind::Tunable,
                    ]),
                }],
            }),
            initial_unknowns: Some(Unknowns {
                unknowns: vec![
                    Unknown { index: 3, dependencies: Some(vec![2, 10]), dependencies_kind: None },
                    Unknown { index: 8, dependencies: Some(vec![]), dependencies_kind: None },
                    Unknown { index: 9, dependencies: None, dependencies_kind: None },
                    Unknown { index: 11, dependencies: Some(vec![]), dependencies_kind: None },
                ],
            }),
        },
    }
}

#[test]
fn full_round_trip() {
    let md = full_description();
    let xml = md.to_xml().unwrap();
    dump("full.xml", &xml);
    let back = FmiModelDescription::from_xml(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    assert_eq!(back, md, "\n{xml}");
    // Writing again gives the identical document.
    assert_eq!(back.to_xml().unwrap(), xml);
}

#[test]
fn minimal_round_trip_and_empty_optionals() {
    let md = FmiModelDescription {
        model_name: "M".into(),
        guid: "g".into(),
        model_variables: ModelVariables { variables: vec![real("x", 0, RealVariable::default())] },
        model_structure: ModelStructure {
            outputs: Some(Unknowns { unknowns: vec![Unknown { index: 1, ..Default::default() }] }),
            ..Default::default()
        },
        ..Default::default()
    };
    let xml = md.to_xml().unwrap();
    assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
    assert!(xml.contains(r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">"#), "{xml}");
    assert!(xml.contains(r#"<ScalarVariable name="x" valueReference="0">"#), "{xml}");
    assert!(xml.contains("<Real />"), "{xml}");
    assert!(xml.contains(r#"<Unknown index="1" />"#), "{xml}");
    for absent in ["CoSimulation", "UnitDefinitions", "TypeDefinitions", "Derivatives", "dependencies"] {
        assert!(!xml.contains(absent), "{absent} in {xml}");
    }
}

#[test]
fn written_xml_places_attributes_and_elements() {
    let xml = full_description().to_xml().unwrap();
    let has = |s: &str| assert!(xml.contains(s), "missing `{s}` in\n{xml}");

    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription "));
    // Root attributes.
    has(r#"fmiVersion="2.0" modelName="AuvDepth" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}""#);
    has(r#"description="Depth plant: &quot;heave&quot; &amp; &lt;pitch&gt;, 2 DOF""#);
    has(r#"generationDateAndTime="2024-05-01T12:00:00Z""#);
    has(r#"variableNamingConvention="structured" numberOfEventIndicators="0">"#);
    // CoSimulation flags, spelled as in the XSD.
    has(
        r#"<CoSimulation modelIdentifier="auv_depth" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true""#,
    );
    has(r#"canRunAsynchronuously="false""#);
    has(r#"canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false""#);
    has(r#"providesDirectionalDerivative="false" maxOutputDerivativeOrder="0" />"#);
    // Units.
    has(r#"<Unit name="m">"#);
    has(r#"<BaseUnit m="1" />"#);
    has(r#"<DisplayUnit name="cm" factor="100" />"#);
    has(r#"<BaseUnit kg="0" m="0" s="0" A="0" K="1" mol="0" cd="0" rad="0" factor="1" offset="273.15" />"#);
    has(r#"<DisplayUnit name="degF" factor="1.8" offset="32" />"#);
    has(r#"<DisplayUnit name="deg" factor="57.29577951308232" />"#);
    has(r#"<Unit name="1" />"#);
    // Types.
    has(r#"<SimpleType name="Depth" description="Depth below surface, positive down">"#);
    has(
        r#"<Real quantity="Length" unit="m" displayUnit="cm" relativeQuantity="false" min="0" max="6000" nominal="10" unbounded="false" />"#,
    );
    has(r#"<Integer quantity="Count" min="0" max="2147483647" />"#);
    has("<Boolean />");
    has("<String />");
    has(r#"<Enumeration quantity="Mode">"#);
    has(r#"<Item name="depthHold" value="2" description="Hold commanded depth" />"#);
    has(r#"<Item name="surface" value="-3" />"#);
    has(r#"<Category name="logEvents" description="Log events" />"#);
    has(r#"<DefaultExperiment startTime="0" stopTime="60" tolerance="1e-6" stepSize="0.01" />"#);
    // Variables: common attributes on ScalarVariable, type attributes on the child.
    has(
        r#"<ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">"#,
    );
    has(r#"<ScalarVariable name="z" valueReference="1" causality="output" variability="continuous" initial="exact">"#);
    has(r#"<Real declaredType="Depth" start="1.5" />"#);
    has(r#"<Real unit="m/s" derivative="2" />"#);
    has(r#"valueReference="3" causality="input" canHandleMultipleSetPerTimeInstant="true">"#);
    has(
        r#"<Real quantity="Force" unit="N" displayUnit="kN" relativeQuantity="true" min="-250.5" max="INF" nominal="100" unbounded="true" start="0.30000000000000004" reinit="false" />"#,
    );
    has(r#"causality="calculatedParameter" variability="tunable">"#);
    has(r#"<Integer declaredType="Count" quantity="Count" min="-5" max="2147483647" start="-2147483648" />"#);
    has(r#"<Boolean declaredType="Flag" start="true" />"#);
    has(r#"description="multi&#xA;line&#x9;attr""#);
    has(r#"<String declaredType="Label" start="  &lt;b&gt;&amp;&apos;q&quot;  " />"#);
    has(r#"<Enumeration declaredType="Mode" quantity="Mode" min="1" max="3" start="2" />"#);
    has(r#"<Real unit="m/s2" start="-9.80665" />"#);
    // Model structure: empty list is an empty attribute, None omits it.
    has(r#"<Unknown index="2" dependencies="" dependenciesKind="" />"#);
    has(r#"<Unknown index="8" dependencies="2 4" dependenciesKind="dependent discrete" />"#);
    has(r#"<Unknown index="11" />"#);
    has(r#"<Unknown index="3" dependencies="2 4 10" dependenciesKind="fixed constant tunable" />"#);
    has(r#"<Unknown index="8" dependencies="" />"#);

    // Child elements follow the XSD sequence.
    let order = [
        "<CoSimulation ",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment ",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<Derivatives>",
        "<InitialUnknowns>",
    ];
    let pos: Vec<usize> = order.iter().map(|s| xml.find(s).unwrap()).collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");

    // One element per line.
    assert!(xml.lines().all(|l| l.matches('<').count() <= 1), "{xml}");
}

/// In the style of the Modelica Reference FMUs' BouncingBall (FMI 2.0), with
/// the parts this crate skips (ModelExchange, SourceFiles, VendorAnnotations,
/// Annotations, comments) and irregular whitespace.
const BOUNCING_BALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BouncingBall"
  description="This model calculates the trajectory, over time, of a ball dropped from a height of 1 m."
  guid="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
  generationTool="Reference FMUs (v0.0.29)"
  generationDateAndTime="2024-01-30T09:23:17Z"
  numberOfEventIndicators="1">

  <ModelExchange
    modelIdentifier="BouncingBall"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="BouncingBall"
    canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="g" factor="0.10197162129779283"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Position">
      <Real quantity="Position" unit="m"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
    </SimpleType>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Log events"/>
    <Category name="logStatusError" description="Log error messages"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="1e-2"/>

  <VendorAnnotations>
    <Tool name="Example"><anything goes="here"/></Tool>
  </VendorAnnotations>

  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="Position of the ball">
      <Real start="1" declaredType="Position"/>
      <Annotations>
        <Tool name="Example"><Note text="ignored"/></Tool>
      </Annotations>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" description="Derivative of h">
      <Real derivative="2" declaredType="Velocity"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="Velocity of the ball">
      <Real start="0" reinit="true" declaredType="Velocity"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" description="Derivative of v">
      <Real derivative="4" declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Gravity acting on the ball">
      <Real start="-9.81" declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="Coefficient of restitution">
      <Real start="0.7" min="0.5" max="1"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="v_min" valueReference="7" variability="constant" initial="exact" description="Velocity below which the ball stops bouncing">
      <Real start="0.1" declaredType="Velocity"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="bounces" valueReference="8" causality="output" variability="discrete" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="stopped" valueReference="9" causality="output" variability="discrete" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="4" dependencies="  2
        4 " dependenciesKind="dependent   dependent"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
"#;

#[test]
fn parses_reference_fmu_style_description() {
    let md = FmiModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "BouncingBall");
    assert_eq!(md.guid, "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}");
    assert_eq!(md.generation_tool.as_deref(), Some("Reference FMUs (v0.0.29)"));
    assert_eq!(md.generation_date_and_time.as_deref(), Some("2024-01-30T09:23:17Z"));
    assert_eq!(md.number_of_event_indicators, Some(1));
    assert_eq!(md.author, None);

    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "BouncingBall");
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(cs.can_interpolate_inputs, None);
    assert_eq!(cs.max_output_derivative_order, None);

    let units = &md.unit_definitions.as_ref().unwrap().units;
    assert_eq!(units.len(), 3);
    assert_eq!(units[1].name, "m/s");
    assert_eq!(units[1].base_unit, Some(BaseUnit { m: Some(1), s: Some(-1), ..Default::default() }));
    assert_eq!(
        units[2].display_units,
        vec![DisplayUnit { name: "g".into(), factor: Some(0.10197162129779283), offset: None }]
    );

    let types = &md.type_definitions.as_ref().unwrap().simple_types;
    assert_eq!(types.len(), 3);
    assert_eq!(types[2].name, "Acceleration");
    assert_eq!(
        types[2].kind,
        SimpleTypeKind::Real(RealType {
            quantity: Some("Acceleration".into()),
            unit: Some("m/s2".into()),
            ..Default::default()
        })
    );

    let cats = &md.log_categories.as_ref().unwrap().categories;
    assert_eq!(cats[1], Category { name: "logStatusError".into(), description: Some("Log error messages".into()) });

    assert_eq!(
        md.default_experiment,
        Some(DefaultExperiment { start_time: Some(0.0), stop_time: Some(3.0), tolerance: None, step_size: Some(0.01) })
    );

    let vars = &md.model_variables.variables;
    assert_eq!(vars.len(), 10);
    assert_eq!(vars[0].causality, Some(Causality::Independent));
    assert_eq!(vars[0].kind, VariableKind::Real(RealVariable::default()));
    let h = &vars[1];
    assert_eq!((h.name.as_str(), h.value_reference), ("h", 1));
    assert_eq!(h.description.as_deref(), Some("Position of the ball"));
    assert_eq!(h.causality, Some(Causality::Output));
    assert_eq!(h.variability, Some(Variability::Continuous));
    assert_eq!(h.initial, Some(Initial::Exact));
    assert_eq!(
        h.kind,
        VariableKind::Real(RealVariable {
            start: Some(1.0),
            declared_type: Some("Position".into()),
            ..Default::default()
        })
    );
    match &vars[3].kind {
        VariableKind::Real(r) => assert_eq!((r.start, r.reinit), (Some(0.0), Some(true))),
        k => panic!("{k:?}"),
    }
    match &vars[4].kind {
        VariableKind::Real(r) => assert_eq!(r.derivative, Some(4)),
        k => panic!("{k:?}"),
    }
    assert_eq!(vars[5].variability, Some(Variability::Fixed));
    match &vars[6].kind {
        VariableKind::Real(r) => {
            assert_eq!((r.start, r.min, r.max), (Some(0.7), Some(0.5), Some(1.0)))
        }
        k => panic!("{k:?}"),
    }
    assert_eq!(vars[7].causality, None);
    assert_eq!(vars[7].variability, Some(Variability::Constant));
    assert_eq!(vars[8].kind, VariableKind::Integer(IntegerVariable { start: Some(0), ..Default::default() }));
    assert_eq!(vars[9].kind, VariableKind::Boolean(BooleanVariable { start: Some(false), declared_type: None }));

    assert_eq!(md.variable_index("time"), Some(1));
    assert_eq!(md.variable_index("der(v)"), Some(5));
    assert_eq!(md.variable_index("stopped"), Some(10));
    assert_eq!(md.variable_index("nope"), None);

    let ms = &md.model_structure;
    let outputs = &ms.outputs.as_ref().unwrap().unknowns;
    assert_eq!(outputs[0], Unknown { index: 2, dependencies: Some(vec![]), dependencies_kind: None });
    assert_eq!(
        outputs[1],
        Unknown {
            index: 4,
            dependencies: Some(vec![2, 4]),
            dependencies_kind: Some(vec![DependencyKind::Dependent, DependencyKind::Dependent]),
        }
    );
    assert_eq!(outputs[2], Unknown { index: 9, dependencies: None, dependencies_kind: None });
    assert_eq!(outputs.len(), 4);
    let ders = &ms.derivatives.as_ref().unwrap().unknowns;
    assert_eq!(ders[1], Unknown { index: 5, dependencies: Some(vec![]), dependencies_kind: Some(vec![]) });
    let init = &ms.initial_unknowns.as_ref().unwrap().unknowns;
    assert_eq!(init.len(), 2);
    assert_eq!(init[0].dependencies, Some(vec![4]));
    assert_eq!(init[1], Unknown { index: 5, dependencies: None, dependencies_kind: None });

    // What was parsed writes and re-parses to the same model.
    let written = md.to_xml().unwrap();
    dump("bouncing_ball.xml", &written);
    let again = FmiModelDescription::from_xml(&written).unwrap();
    assert_eq!(again, md);
}

#[test]
fn parse_errors_are_reported() {
    // Missing required valueReference.
    let bad = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
        <ModelVariables><ScalarVariable name="x"><Real/></ScalarVariable></ModelVariables>
        <ModelStructure/></fmiModelDescription>"#;
    let err = FmiModelDescription::from_xml(bad).unwrap_err();
    assert!(err.to_string().contains("valueReference"), "{err}");
    assert!(std::error::Error::source(&err).is_some());

    let bad_kind = BOUNCING_BALL.replace(r#"dependenciesKind="dependent"/>"#, r#"dependenciesKind="sometimes"/>"#);
    let err = FmiModelDescription::from_xml(&bad_kind).unwrap_err();
    assert!(err.to_string().contains("sometimes"), "{err}");

    assert!(FmiModelDescription::from_xml("<fmiModelDescription").is_err());
}
