//! What the drivers know about an FMU, read from the modelDescription.xml
//! it ships, FMI 2.0 or FMI 3.0 — with a generic XML reader (xml-rs events)
//! by the element and attribute names of fmi2ModelDescription.xsd and
//! fmi3ModelDescription.xsd, not through the data model or the variable
//! tables that wrote the file, so a fact the description gets wrong shows up
//! as a disagreement with the binary.
//!
//! Only what the hardening tests need is read: the GUID (FMI 3.0: the
//! instantiationToken), the interfaces' capability flags, the log
//! categories, the type definitions' ranges and enumeration items, each
//! variable's value reference, type, causality, variability, initial, range
//! and start, the continuous states and their derivatives, and the number of
//! event indicators. Both versions give the same [`Description`].

use std::collections::BTreeMap;
use xml::reader::{EventReader, XmlEvent};

/// The version of the standard a description is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FmiVersion {
    #[default]
    V2,
    V3,
}

/// The base type of a variable, as the C API accesses it. FMI 2.0: an
/// Enumeration is read and written with fmi2Get/SetInteger (section 2.2.7);
/// FMI 3.0: Float64 is Real, Int32 and Enumeration are Integer (an
/// Enumeration, with its items, through fmi3Get/SetInt64).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// `causality` (FMI 2.0 section 2.2.7, FMI 3.0 section 2.4.7; default "local").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `variability` (default FMI 2.0: "continuous"; FMI 3.0: "continuous" for
/// Float64, "discrete" otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` (no default: the standard derives it; see `reference::effective_initial`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One variable, its declaredType resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct DescribedVariable {
    pub name: String,
    pub value_reference: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// `min`/`max` of the variable, else of its declared type; for an
    /// Enumeration without them, its lowest and highest item.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The item values of an Enumeration (None for other types).
    pub items: Option<Vec<i32>>,
    /// `start` (Boolean: 1 for true, 0 for false).
    pub start: Option<f64>,
    /// A Real's `derivative` attribute, resolved: the index (in
    /// [`Description::variables`]) of the state this variable is the
    /// derivative of (FMI 2.0 writes the 1-based index, FMI 3.0 the value
    /// reference).
    pub derivative: Option<usize>,
}

/// The `<CoSimulation>` element's capability flags (xsd defaults: false, 0).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoSimulationCaps {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// FMI 3.0 `hasEventMode` (FMI 2.0: false).
    pub has_event_mode: bool,
}

/// The `<ModelExchange>` element's capability flags (xsd defaults: false).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelExchangeCaps {
    pub model_identifier: String,
    /// FMI 2.0 `completedIntegratorStepNotNeeded`; FMI 3.0: not `needsCompletedIntegratorStep`.
    pub completed_integrator_step_not_needed: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// The facts of one modelDescription.xml.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Description {
    pub version: FmiVersion,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`.
    pub guid: String,
    pub model_name: String,
    /// None when the FMU has no `<CoSimulation>` element.
    pub co_simulation: Option<CoSimulationCaps>,
    /// None when the FMU has no `<ModelExchange>` element.
    pub model_exchange: Option<ModelExchangeCaps>,
    /// FMI 2.0 `numberOfEventIndicators` (default 0); FMI 3.0 the number of
    /// `<EventIndicator>` elements.
    pub number_of_event_indicators: usize,
    /// The continuous states as (state, derivative) indices into
    /// `variables`, in the order of the state vector (FMI 2.0
    /// `<Derivatives>`, FMI 3.0 `<ContinuousStateDerivative>`).
    pub states: Vec<(usize, usize)>,
    /// `<LogCategories>` names, in order.
    pub log_categories: Vec<String>,
    pub variables: Vec<DescribedVariable>,
}

#[derive(Debug, Clone, Default)]
struct SimpleType {
    min: Option<f64>,
    max: Option<f64>,
    items: Option<Vec<i32>>,
}

type Attrs = BTreeMap<String, String>;

fn boolean(a: &Attrs, key: &str) -> Result<bool, String> {
    match a.get(key).map(String::as_str) {
        None => Ok(false),
        Some("true" | "1") => Ok(true),
        Some("false" | "0") => Ok(false),
        Some(x) => Err(format!("{key}=\"{x}\" is not an xs:boolean")),
    }
}

fn number(a: &Attrs, key: &str) -> Result<Option<f64>, String> {
    a.get(key).map(|x| x.trim().parse::<f64>().map_err(|_| format!("{key}=\"{x}\" is not a number"))).transpose()
}

fn causality(x: Option<&str>) -> Result<Causality, String> {
    Ok(match x.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => return Err(format!("causality=\"{other}\"")),
    })
}

fn variability(x: &str) -> Result<Variability, String> {
    Ok(match x {
        "constant" => Variability::Constant,
        "fixed" => Variability::Fixed,
        "tunable" => Variability::Tunable,
        "discrete" => Variability::Discrete,
        "continuous" => Variability::Continuous,
        other => return Err(format!("variability=\"{other}\"")),
    })
}

fn initial(x: Option<&str>) -> Result<Option<Initial>, String> {
    Ok(match x {
        None => None,
        Some("exact") => Some(Initial::Exact),
        Some("approx") => Some(Initial::Approx),
        Some("calculated") => Some(Initial::Calculated),
        Some(other) => return Err(format!("initial=\"{other}\"")),
    })
}

/// A variable's type element (FMI 2.0 `<Real>` in a ScalarVariable, FMI 3.0
/// the variable element itself) before its declaredType is resolved.
struct TypeElement {
    ty: VarType,
    enumeration: bool,
    declared_type: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
    /// The raw `derivative` attribute (FMI 2.0 an index, FMI 3.0 a value reference).
    derivative: Option<u32>,
}

/// The type element named `local` (None: not a type element of `version`).
fn type_element(version: FmiVersion, local: &str, a: &Attrs) -> Result<Option<TypeElement>, String> {
    let (ty, enumeration) = match (version, local) {
        (FmiVersion::V2, "Real") | (FmiVersion::V3, "Float64") => (VarType::Real, false),
        (FmiVersion::V2, "Integer") | (FmiVersion::V3, "Int32") => (VarType::Integer, false),
        (_, "Enumeration") => (VarType::Integer, true),
        (_, "Boolean") => (VarType::Boolean, false),
        (_, "String") => (VarType::String, false),
        (FmiVersion::V3, other) if other.starts_with("Float") || other.contains("Int") || other == "Binary" => {
            return Err(format!("<{other}>: a type the drivers do not access"))
        }
        _ => return Ok(None),
    };
    let start = match ty {
        VarType::Boolean => a.get("start").map(|s| matches!(s.as_str(), "true" | "1") as i32 as f64),
        VarType::String => None,
        _ => number(a, "start")?,
    };
    Ok(Some(TypeElement {
        ty,
        enumeration,
        declared_type: a.get("declaredType").cloned(),
        min: number(a, "min")?,
        max: number(a, "max")?,
        start,
        derivative: number(a, "derivative")?.map(|d| d as u32),
    }))
}

impl Description {
    /// Parse the text of an FMI 2.0 or FMI 3.0 modelDescription.xml.
    pub fn parse(xml: &str) -> Result<Description, String> {
        use FmiVersion::{V2, V3};
        let mut d = Description::default();
        let mut types: BTreeMap<String, SimpleType> = BTreeMap::new();
        // The SimpleType being read (name, value), and the variable (its
        // attributes: FMI 2.0 of the ScalarVariable, FMI 3.0 of the element).
        let mut simple: Option<(String, SimpleType)> = None;
        let mut var: Option<(Attrs, Option<TypeElement>)> = None;
        let mut raw_states: Vec<u32> = Vec::new();
        let mut path: Vec<String> = Vec::new();
        for event in EventReader::new(xml.as_bytes()) {
            match event.map_err(|e| format!("modelDescription.xml: {e}"))? {
                XmlEvent::StartElement { name, attributes, .. } => {
                    let local = name.local_name;
                    let a: Attrs = attributes.into_iter().map(|a| (a.name.local_name, a.value)).collect();
                    let parent = path.last().map(String::as_str).unwrap_or("");
                    let at = |what: &str| format!("<{local}> in <{parent}>: {what}");
                    let v = d.version;
                    match (v, parent, local.as_str()) {
                        (_, "", "fmiModelDescription") => {
                            let version = a.get("fmiVersion").map(String::as_str).unwrap_or("");
                            let token = match version {
                                "2.0" => "guid",
                                x if x.starts_with("3.") => {
                                    d.version = V3;
                                    "instantiationToken"
                                }
                                x => return Err(format!("fmiVersion {x:?}, neither 2.0 nor 3.x")),
                            };
                            d.guid = a.get(token).cloned().ok_or_else(|| at(&format!("no {token}")))?;
                            d.model_name = a.get("modelName").cloned().unwrap_or_default();
                            d.number_of_event_indicators =
                                number(&a, "numberOfEventIndicators").map_err(|e| at(&e))?.unwrap_or(0.0) as usize;
                        }
                        (_, "fmiModelDescription", "CoSimulation") => {
                            let flag = |k: &str| boolean(&a, k).map_err(|e| at(&e));
                            let fmu_state = if v == V2 { "FMUstate" } else { "FMUState" };
                            d.co_simulation = Some(CoSimulationCaps {
                                model_identifier: a.get("modelIdentifier").cloned().ok_or_else(|| at("no id"))?,
                                can_handle_variable_communication_step_size: flag(
                                    "canHandleVariableCommunicationStepSize",
                                )?,
                                can_interpolate_inputs: flag("canInterpolateInputs")?,
                                max_output_derivative_order: number(&a, "maxOutputDerivativeOrder")
                                    .map_err(|e| at(&e))?
                                    .unwrap_or(0.0) as u32,
                                can_run_asynchronuously: flag("canRunAsynchronuously")?,
                                can_get_and_set_fmu_state: flag(&format!("canGetAndSet{fmu_state}"))?,
                                can_serialize_fmu_state: flag(&format!("canSerialize{fmu_state}"))?,
                                provides_directional_derivative: flag(if v == V2 {
                                    "providesDirectionalDerivative"
                                } else {
                                    "providesDirectionalDerivatives"
                                })?,
                                has_event_mode: flag("hasEventMode")?,
                            });
                        }
                        (_, "fmiModelDescription", "ModelExchange") => {
                            let flag = |k: &str| boolean(&a, k).map_err(|e| at(&e));
                            let fmu_state = if v == V2 { "FMUstate" } else { "FMUState" };
                            d.model_exchange = Some(ModelExchangeCaps {
                                model_identifier: a.get("modelIdentifier").cloned().ok_or_else(|| at("no id"))?,
                                completed_integrator_step_not_needed: if v == V2 {
                                    flag("completedIntegratorStepNotNeeded")?
                                } else {
                                    !flag("needsCompletedIntegratorStep")?
                                },
                                can_get_and_set_fmu_state: flag(&format!("canGetAndSet{fmu_state}"))?,
                                can_serialize_fmu_state: flag(&format!("canSerialize{fmu_state}"))?,
                                provides_directional_derivative: flag(if v == V2 {
                                    "providesDirectionalDerivative"
                                } else {
                                    "providesDirectionalDerivatives"
                                })?,
                            });
                        }
                        (V2, "Derivatives", "Unknown") => {
                            let i = number(&a, "index").map_err(|e| at(&e))?.ok_or_else(|| at("no index"))?;
                            raw_states.push(i as u32);
                        }
                        (V3, "ModelStructure", "ContinuousStateDerivative") => {
                            let vr = number(&a, "valueReference").map_err(|e| at(&e))?;
                            raw_states.push(vr.ok_or_else(|| at("no valueReference"))? as u32);
                        }
                        (V3, "ModelStructure", "EventIndicator") => d.number_of_event_indicators += 1,
                        (_, "LogCategories", "Category") => {
                            d.log_categories.push(a.get("name").cloned().ok_or_else(|| at("no name"))?);
                        }
                        (V2, "TypeDefinitions", "SimpleType")
                        | (V3, "TypeDefinitions", "Float64Type" | "Int32Type" | "EnumerationType") => {
                            let mut t = SimpleType::default();
                            if v == V3 {
                                t.min = number(&a, "min").map_err(|e| at(&e))?;
                                t.max = number(&a, "max").map_err(|e| at(&e))?;
                                if local == "EnumerationType" {
                                    t.items = Some(Vec::new());
                                }
                            }
                            simple = Some((a.get("name").cloned().ok_or_else(|| at("no name"))?, t));
                        }
                        (V2, "SimpleType", "Real" | "Integer" | "Enumeration") => {
                            if let Some((_, t)) = simple.as_mut() {
                                t.min = number(&a, "min").map_err(|e| at(&e))?;
                                t.max = number(&a, "max").map_err(|e| at(&e))?;
                                if local == "Enumeration" {
                                    t.items = Some(Vec::new());
                                }
                            }
                        }
                        (V2, "Enumeration", "Item") | (V3, "EnumerationType", "Item") => {
                            if let Some((_, SimpleType { items: Some(items), .. })) = simple.as_mut() {
                                let v = number(&a, "value").map_err(|e| at(&e))?.ok_or_else(|| at("no value"))?;
                                items.push(v as i32);
                            }
                        }
                        (V2, "ModelVariables", "ScalarVariable") => var = Some((a, None)),
                        (V2, "ScalarVariable", _) => {
                            if let Some((_, te)) = var.as_mut() {
                                if let Some(t) = type_element(v, &local, &a).map_err(|e| at(&e))? {
                                    *te = Some(t);
                                }
                            }
                        }
                        (V3, "ModelVariables", _) => {
                            let te = type_element(v, &local, &a).map_err(|e| at(&e))?;
                            var = Some((a, Some(te.ok_or_else(|| at("not a variable element"))?)));
                        }
                        _ => {}
                    }
                    path.push(local);
                }
                XmlEvent::EndElement { name } => {
                    path.pop();
                    let parent = path.last().map(String::as_str).unwrap_or("");
                    match (parent, name.local_name.as_str()) {
                        ("TypeDefinitions", _) => {
                            if let Some((n, t)) = simple.take() {
                                types.insert(n, t);
                            }
                        }
                        ("ModelVariables", _) => {
                            if let Some((a, te)) = var.take() {
                                d.variables.push(Self::variable(d.version, &a, te, &types)?);
                            }
                        }
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        if d.guid.is_empty() {
            return Err("no <fmiModelDescription> element".into());
        }
        d.resolve_states(&raw_states)?;
        Ok(d)
    }

    /// The `derivative` attributes and the state list as indices into `variables`.
    fn resolve_states(&mut self, raw_states: &[u32]) -> Result<(), String> {
        let version = self.version;
        let index_of = |vars: &[DescribedVariable], raw: u32| match version {
            FmiVersion::V2 => (raw as usize).checked_sub(1).filter(|i| *i < vars.len()),
            FmiVersion::V3 => vars.iter().position(|v| v.value_reference == raw),
        };
        let raw_derivatives: Vec<Option<u32>> = self.variables.iter().map(|v| v.derivative.map(|d| d as u32)).collect();
        for (k, raw) in raw_derivatives.into_iter().enumerate() {
            if let Some(raw) = raw {
                let state = index_of(&self.variables, raw);
                if state.is_none() {
                    return Err(format!("'{}': derivative=\"{raw}\" is no variable", self.variables[k].name));
                }
                self.variables[k].derivative = state;
            }
        }
        for &raw in raw_states {
            let k = index_of(&self.variables, raw);
            let state = k.and_then(|k| self.variables[k].derivative);
            match (k, state) {
                (Some(k), Some(s)) => self.states.push((s, k)),
                _ => return Err(format!("state derivative {raw} is not a Real with a valid derivative attribute")),
            }
        }
        Ok(())
    }

    /// The continuous states, in the order of the state vector: (state, derivative) indices into `variables`.
    pub fn continuous_states(&self) -> Vec<(usize, usize)> {
        self.states.clone()
    }

    fn variable(
        version: FmiVersion,
        a: &Attrs,
        te: Option<TypeElement>,
        types: &BTreeMap<String, SimpleType>,
    ) -> Result<DescribedVariable, String> {
        let name = a.get("name").cloned().ok_or("a variable without name")?;
        let at = |what: String| format!("variable '{name}': {what}");
        let te = te.ok_or_else(|| at("no type element".into()))?;
        let value_reference = a
            .get("valueReference")
            .and_then(|v| v.parse::<u32>().ok())
            .ok_or_else(|| at("no valid valueReference".into()))?;
        let declared = match &te.declared_type {
            Some(t) => Some(types.get(t).ok_or_else(|| at(format!("unknown declaredType '{t}'")))?),
            None => None,
        };
        let items = if te.enumeration {
            Some(declared.and_then(|t| t.items.clone()).ok_or_else(|| at("an Enumeration without items".into()))?)
        } else {
            None
        };
        let lowest = items.as_ref().and_then(|i| i.iter().min()).map(|&x| x as f64);
        let highest = items.as_ref().and_then(|i| i.iter().max()).map(|&x| x as f64);
        let default_variability = match (version, te.ty) {
            (FmiVersion::V3, VarType::Real) | (FmiVersion::V2, _) => "continuous",
            (FmiVersion::V3, _) => "discrete",
        };
        Ok(DescribedVariable {
            value_reference,
            ty: te.ty,
            causality: causality(a.get("causality").map(String::as_str)).map_err(at)?,
            variability: variability(a.get("variability").map_or(default_variability, String::as_str)).map_err(at)?,
            initial: initial(a.get("initial").map(String::as_str)).map_err(at)?,
            min: te.min.or(declared.and_then(|t| t.min)).or(lowest),
            max: te.max.or(declared.and_then(|t| t.max)).or(highest),
            items,
            start: te.start,
            derivative: te.derivative.map(|d| d as usize),
            name,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUstate="true" canSerializeFMUstate="1" maxOutputDerivativeOrder="0"/>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real min="-1.5" max="1.5"/></SimpleType>
    <SimpleType name="Mode"><Enumeration><Item name="a" value="3"/><Item name="b" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logA"/><Category name="logB" description="b"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="7" causality="input"><Real start="0" declaredType="Angle" max="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="8" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="3"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="9" causality="parameter" variability="tunable"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="10" causality="output" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="11"><Integer min="2"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn reads_the_facts_the_reference_model_needs() {
        let d = Description::parse(XML).unwrap();
        assert_eq!(d.guid, "{g}");
        let cs = d.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "m");
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state && !cs.can_run_asynchronuously);
        assert_eq!(d.log_categories, ["logA", "logB"]);
        let v = |n: &str| d.variables.iter().find(|v| v.name == n).unwrap();
        // The variable's own max overrides the type's; min comes from the type.
        assert_eq!((v("u").min, v("u").max, v("u").causality), (Some(-1.5), Some(1.0), Causality::Input));
        assert_eq!(v("u").variability, Variability::Continuous);
        // An Enumeration is an Integer to the C API, ranging over its items.
        let m = v("mode");
        assert_eq!(
            (m.ty, m.items.clone(), m.min, m.max, m.start),
            (VarType::Integer, Some(vec![3, 1]), Some(1.0), Some(3.0), Some(3.0))
        );
        assert_eq!(
            (v("on").ty, v("on").start, v("on").variability),
            (VarType::Boolean, Some(1.0), Variability::Tunable)
        );
        assert_eq!((v("y").initial, v("y").start), (Some(Initial::Calculated), None));
        assert_eq!(
            (v("x").causality, v("x").min, v("x").max, v("x").value_reference),
            (Causality::Local, Some(2.0), None, 11)
        );
    }

    #[test]
    fn reads_the_model_exchange_facts() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="B" guid="{b}" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="b" canGetAndSetFMUstate="true" completedIntegratorStepNotNeeded="true"/>
  <ModelVariables>
    <ScalarVariable name="v" valueReference="3"><Real/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1"><Real/></ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="4"><Real derivative="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Derivatives><Unknown index="2"/><Unknown index="4"/></Derivatives></ModelStructure>
</fmiModelDescription>"#;
        let d = Description::parse(xml).unwrap();
        let me = d.model_exchange.as_ref().unwrap();
        assert!(me.can_get_and_set_fmu_state && !me.can_serialize_fmu_state && me.completed_integrator_step_not_needed);
        assert_eq!((d.number_of_event_indicators, d.co_simulation.is_none()), (2, true));
        // (state, derivative) in the order of <Derivatives>: h first, then v.
        assert_eq!(d.continuous_states(), [(2, 1), (0, 3)]);
        let bad = xml.replace("derivative=\"1\"", "derivative=\"9\"");
        assert!(Description::parse(&bad).unwrap_err().contains("derivative=\"9\""));
    }

    #[test]
    fn reads_an_fmi3_description_into_the_same_facts() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="B" instantiationToken="{t}">
  <ModelExchange modelIdentifier="b" canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <CoSimulation modelIdentifier="b" canGetAndSetFMUState="true" hasEventMode="false"/>
  <TypeDefinitions>
    <EnumerationType name="Mode"><Item name="a" value="1"/><Item name="b" value="2"/></EnumerationType>
  </TypeDefinitions>
  <LogCategories><Category name="logEvents"/></LogCategories>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Float64 name="h" valueReference="1" causality="output" initial="exact" start="1" min="0"/>
    <Float64 name="der(h)" valueReference="2" derivative="1"/>
    <Int32 name="n" valueReference="3" causality="output" start="0"/>
    <Enumeration name="mode" valueReference="4" causality="parameter" variability="tunable" declaredType="Mode" start="2"/>
    <Boolean name="on" valueReference="5" causality="input" start="true"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <ContinuousStateDerivative valueReference="2"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>"#;
        let d = Description::parse(xml).unwrap();
        assert_eq!((d.version, d.guid.as_str(), d.number_of_event_indicators), (FmiVersion::V3, "{t}", 1));
        let me = d.model_exchange.as_ref().unwrap();
        assert!(me.can_get_and_set_fmu_state && me.can_serialize_fmu_state && me.completed_integrator_step_not_needed);
        let cs = d.co_simulation.as_ref().unwrap();
        assert!(cs.can_get_and_set_fmu_state && !cs.can_serialize_fmu_state && !cs.has_event_mode);
        assert_eq!(d.continuous_states(), [(1, 2)]);
        let v = |n: &str| d.variables.iter().find(|v| v.name == n).unwrap();
        assert_eq!((v("time").causality, v("h").start, v("h").min), (Causality::Independent, Some(1.0), Some(0.0)));
        // FMI 3.0: a non-Float64 variable is discrete unless it says otherwise.
        assert_eq!((v("n").ty, v("n").variability), (VarType::Integer, Variability::Discrete));
        assert_eq!((v("der(h)").variability, v("der(h)").derivative), (Variability::Continuous, Some(1)));
        let m = v("mode");
        assert_eq!((m.items.clone(), m.min, m.max, m.start), (Some(vec![1, 2]), Some(1.0), Some(2.0), Some(2.0)));
        assert_eq!((v("on").ty, v("on").start), (VarType::Boolean, Some(1.0)));
        assert!(Description::parse(&xml.replace("<Int32", "<UInt16").replace("</Int32", "</UInt16")).is_err());
        assert!(Description::parse(&xml.replace("derivative=\"1\"", "derivative=\"9\"")).is_err());
    }

    #[test]
    fn rejects_what_it_cannot_read() {
        assert!(Description::parse("<fmiModelDescription fmiVersion=\"3.0\" guid=\"x\"/>").is_err());
        let bad = XML.replace("causality=\"input\"", "causality=\"sideways\"");
        assert!(Description::parse(&bad).unwrap_err().contains("sideways"));
        let bad = XML.replace("declaredType=\"Angle\"", "declaredType=\"Nope\"");
        assert!(Description::parse(&bad).unwrap_err().contains("Nope"));
    }
}
