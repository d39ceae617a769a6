//! What the reference model knows about an FMU, read from the
//! modelDescription.xml it ships — with a generic XML reader (xml-rs events)
//! by the element and attribute names of fmi2ModelDescription.xsd, not
//! through the data model or the variable tables that wrote the file, so a
//! fact the description gets wrong shows up as a disagreement with the
//! binary.
//!
//! Only what the hardening tests need is read: the GUID, the
//! `<CoSimulation>` capability flags, the log categories, the type
//! definitions' ranges and enumeration items, and each ScalarVariable's value
//! reference, type, causality, variability, initial, range and start.

use std::collections::BTreeMap;
use xml::reader::{EventReader, XmlEvent};

/// The base type of a variable, as the C API accesses it (an Enumeration is
/// read and written with fmi2Get/SetInteger, FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// `causality` (FMI 2.0 section 2.2.7; default "local").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `variability` (default "continuous").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` (no default: section 2.2.7 derives it; see `reference::effective_initial`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One `<ScalarVariable>`, its declaredType resolved.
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
}

/// The facts of one modelDescription.xml.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Description {
    pub guid: String,
    pub model_name: String,
    /// None when the FMU has no `<CoSimulation>` element.
    pub co_simulation: Option<CoSimulationCaps>,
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

fn variability(x: Option<&str>) -> Result<Variability, String> {
    Ok(match x.unwrap_or("continuous") {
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

/// A variable's type element (`<Real>`, ...) before its declaredType is resolved.
struct TypeElement {
    ty: VarType,
    enumeration: bool,
    declared_type: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
}

fn type_element(local: &str, a: &Attrs) -> Result<Option<TypeElement>, String> {
    let (ty, enumeration) = match local {
        "Real" => (VarType::Real, false),
        "Integer" => (VarType::Integer, false),
        "Enumeration" => (VarType::Integer, true),
        "Boolean" => (VarType::Boolean, false),
        "String" => (VarType::String, false),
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
    }))
}

impl Description {
    /// Parse the text of a modelDescription.xml.
    pub fn parse(xml: &str) -> Result<Description, String> {
        let mut d = Description::default();
        let mut types: BTreeMap<String, SimpleType> = BTreeMap::new();
        // The SimpleType being read (name, value), and the ScalarVariable.
        let mut simple: Option<(String, SimpleType)> = None;
        let mut var: Option<(Attrs, Option<TypeElement>)> = None;
        let mut path: Vec<String> = Vec::new();
        for event in EventReader::new(xml.as_bytes()) {
            match event.map_err(|e| format!("modelDescription.xml: {e}"))? {
                XmlEvent::StartElement { name, attributes, .. } => {
                    let local = name.local_name;
                    let a: Attrs = attributes.into_iter().map(|a| (a.name.local_name, a.value)).collect();
                    let parent = path.last().map(String::as_str).unwrap_or("");
                    let at = |what: &str| format!("<{local}> in <{parent}>: {what}");
                    match (parent, local.as_str()) {
                        ("", "fmiModelDescription") => {
                            if a.get("fmiVersion").map(String::as_str) != Some("2.0") {
                                return Err(format!("fmiVersion {:?}, not 2.0", a.get("fmiVersion")));
                            }
                            d.guid = a.get("guid").cloned().ok_or_else(|| at("no guid"))?;
                            d.model_name = a.get("modelName").cloned().unwrap_or_default();
                        }
                        ("fmiModelDescription", "CoSimulation") => {
                            let flag = |k: &str| boolean(&a, k).map_err(|e| at(&e));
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
                                can_get_and_set_fmu_state: flag("canGetAndSetFMUstate")?,
                                can_serialize_fmu_state: flag("canSerializeFMUstate")?,
                                provides_directional_derivative: flag("providesDirectionalDerivative")?,
                            });
                        }
                        ("LogCategories", "Category") => {
                            d.log_categories.push(a.get("name").cloned().ok_or_else(|| at("no name"))?);
                        }
                        ("TypeDefinitions", "SimpleType") => {
                            simple =
                                Some((a.get("name").cloned().ok_or_else(|| at("no name"))?, SimpleType::default()));
                        }
                        ("SimpleType", "Real" | "Integer" | "Enumeration") => {
                            if let Some((_, t)) = simple.as_mut() {
                                t.min = number(&a, "min").map_err(|e| at(&e))?;
                                t.max = number(&a, "max").map_err(|e| at(&e))?;
                                if local == "Enumeration" {
                                    t.items = Some(Vec::new());
                                }
                            }
                        }
                        ("Enumeration", "Item") => {
                            if let Some((_, SimpleType { items: Some(items), .. })) = simple.as_mut() {
                                let v = number(&a, "value").map_err(|e| at(&e))?.ok_or_else(|| at("no value"))?;
                                items.push(v as i32);
                            }
                        }
                        ("ModelVariables", "ScalarVariable") => var = Some((a, None)),
                        ("ScalarVariable", _) => {
                            if let Some((_, te)) = var.as_mut() {
                                if let Some(t) = type_element(&local, &a).map_err(|e| at(&e))? {
                                    *te = Some(t);
                                }
                            }
                        }
                        _ => {}
                    }
                    path.push(local);
                }
                XmlEvent::EndElement { name } => {
                    path.pop();
                    match name.local_name.as_str() {
                        "SimpleType" => {
                            if let Some((n, t)) = simple.take() {
                                types.insert(n, t);
                            }
                        }
                        "ScalarVariable" => {
                            if let Some((a, te)) = var.take() {
                                d.variables.push(Self::variable(&a, te, &types)?);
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
        Ok(d)
    }

    fn variable(
        a: &Attrs,
        te: Option<TypeElement>,
        types: &BTreeMap<String, SimpleType>,
    ) -> Result<DescribedVariable, String> {
        let name = a.get("name").cloned().ok_or("a ScalarVariable without name")?;
        let at = |what: String| format!("ScalarVariable '{name}': {what}");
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
        Ok(DescribedVariable {
            value_reference,
            ty: te.ty,
            causality: causality(a.get("causality").map(String::as_str)).map_err(at)?,
            variability: variability(a.get("variability").map(String::as_str)).map_err(at)?,
            initial: initial(a.get("initial").map(String::as_str)).map_err(at)?,
            min: te.min.or(declared.and_then(|t| t.min)).or(lowest),
            max: te.max.or(declared.and_then(|t| t.max)).or(highest),
            items,
            start: te.start,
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
    fn rejects_what_it_cannot_read() {
        assert!(Description::parse("<fmiModelDescription fmiVersion=\"3.0\" guid=\"x\"/>").is_err());
        let bad = XML.replace("causality=\"input\"", "causality=\"sideways\"");
        assert!(Description::parse(&bad).unwrap_err().contains("sideways"));
        let bad = XML.replace("declaredType=\"Angle\"", "declaredType=\"Nope\"");
        assert!(Description::parse(&bad).unwrap_err().contains("Nope"));
    }
}
