//! modelDescription.xml, GUID, documentation and parameter-set files, all
//! generated from a model's variable table.

use crate::bytes::fnv1a64;
use crate::logging::CATEGORIES;
use crate::model::FmuModel;
use crate::units;
use crate::variables::{Access, Causality, EnumerationType, Initial, Variability, Variable};
use model_description as md;
use std::collections::BTreeSet;

/// Check the table: unique names and value references, known units, valid
/// dependencies, and causality/variability/initial combinations that the
/// FMI 2.0 standard allows.
pub fn validate_table<M: FmuModel>(vars: &[Variable<M>]) -> Result<(), String> {
    let mut names = BTreeSet::new();
    let mut vrs = BTreeSet::new();
    for v in vars {
        if !names.insert(v.name) {
            return Err(format!("duplicate name '{}'", v.name));
        }
        if !vrs.insert(v.value_reference) {
            return Err(format!("duplicate value reference {} ('{}')", v.value_reference, v.name));
        }
        if v.description.is_empty() {
            return Err(format!("'{}' has no description", v.name));
        }
        match (&v.access, v.unit) {
            (Access::Real { .. }, None) => return Err(format!("Real '{}' has no unit", v.name)),
            (Access::Real { .. }, Some(u)) => {
                let spec = units::lookup(u).ok_or_else(|| format!("'{}': unknown unit '{u}'", v.name))?;
                if let Some(d) = v.display_unit {
                    if !spec.display.iter().any(|&(n, _)| n == d) {
                        return Err(format!("'{}': unit '{u}' has no display unit '{d}'", v.name));
                    }
                }
            }
            (_, Some(_)) => return Err(format!("'{}': only Real variables have units", v.name)),
            _ => {}
        }
        let settable = match v.access {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
        };
        match v.causality {
            Causality::Parameter | Causality::Input if !settable => {
                return Err(format!("'{}' is a {:?} without a setter", v.name, v.causality));
            }
            // An output with initial = exact has a settable start value.
            Causality::Output if settable && v.initial == Some(Initial::Exact) => {}
            Causality::Independent if settable => {
                return Err(format!("the independent variable '{}' has a setter", v.name));
            }
            Causality::Output | Causality::CalculatedParameter if settable => {
                return Err(format!("'{}' is a {:?} with a setter", v.name, v.causality));
            }
            _ => {}
        }
        let ok = matches!(
            (v.causality, v.variability, v.initial),
            (Causality::Parameter, Variability::Fixed | Variability::Tunable, None | Some(Initial::Exact))
                | (
                    Causality::CalculatedParameter,
                    Variability::Fixed | Variability::Tunable,
                    None | Some(Initial::Calculated) | Some(Initial::Approx),
                )
                | (Causality::Input, Variability::Discrete | Variability::Continuous, None)
                | (Causality::Output, Variability::Discrete | Variability::Continuous, _)
                | (Causality::Local, _, _)
                | (Causality::Independent, Variability::Continuous, None)
        );
        if !ok {
            return Err(format!(
                "'{}': causality {:?} with variability {:?} and initial {:?} is not allowed by FMI 2.0",
                v.name, v.causality, v.variability, v.initial
            ));
        }
        if let Some(e) = v.enumeration {
            if !matches!(v.access, Access::Integer { .. }) {
                return Err(format!("'{}': an Enumeration is accessed as Integer", v.name));
            }
            validate_enumeration(e)?;
            for other in vars.iter().filter_map(|x| x.enumeration) {
                if other.name == e.name && other != e {
                    return Err(format!("two different enumeration types are called '{}'", e.name));
                }
            }
            if let Access::Integer { get, .. } = v.access {
                let start = get(&M::default());
                if e.item(start).is_none() {
                    return Err(format!("'{}': start value {start} is not an item of {}", v.name, e.name));
                }
            }
        }
        if let Some(deps) = v.depends_on {
            if v.causality != Causality::Output && v.derivative_of.is_none() {
                return Err(format!("'{}': only outputs and state derivatives declare dependencies", v.name));
            }
            for d in deps {
                match vars.iter().find(|x| x.name == *d) {
                    Some(x) if x.causality == Causality::Input => {}
                    // A derivative depends on states and inputs (ModelStructure/Derivatives).
                    Some(x) if v.derivative_of.is_some() && is_state(vars, x.name) => {}
                    _ => return Err(format!("'{}' depends on '{d}', which is not an input or a state", v.name)),
                }
            }
        } else if v.causality == Causality::Output {
            return Err(format!("output '{}' declares no dependencies on inputs", v.name));
        }
        match (v.initial_depends_on, v.is_initial_unknown()) {
            (Some(deps), true) => {
                for d in deps {
                    match vars.iter().find(|x| x.name == *d) {
                        Some(x) if x.is_initial_known() => {}
                        _ => {
                            return Err(format!(
                                "'{}' depends initially on '{d}', which is not an input or parameter",
                                v.name
                            ))
                        }
                    }
                }
            }
            (None, true) => {
                return Err(format!("initial unknown '{}' declares no dependencies in Initialization Mode", v.name))
            }
            (Some(_), false) => {
                return Err(format!("'{}' is not an initial unknown but declares initial dependencies", v.name))
            }
            (None, false) => {}
        }
        if let Some(of) = v.derivative_of {
            match vars.iter().find(|x| x.name == of) {
                Some(x)
                    if matches!(x.access, Access::Real { .. })
                        && x.variability == Variability::Continuous
                        && x.derivative_of.is_none() => {}
                _ => return Err(format!("'{}' is the derivative of '{of}', which is not a continuous Real", v.name)),
            }
            if vars.iter().filter(|x| x.derivative_of == Some(of)).count() > 1 {
                return Err(format!("state '{of}' has more than one derivative"));
            }
        }
    }
    let derivatives = vars.iter().filter(|v| v.derivative_of.is_some()).count();
    if derivatives != M::CONTINUOUS_STATES {
        return Err(format!(
            "the table has {derivatives} state derivatives, the model {} continuous states",
            M::CONTINUOUS_STATES
        ));
    }
    if M::CONTINUOUS_STATES > 0 && !M::MODEL_EXCHANGE {
        return Err("a model with continuous states must offer Model Exchange".into());
    }
    Ok(())
}

/// Is `name` a continuous state (the variable some derivative is of)?
pub fn is_state<M>(vars: &[Variable<M>], name: &str) -> bool {
    vars.iter().any(|v| v.derivative_of == Some(name))
}

/// The continuous states' table indices, in the order of their derivatives
/// (the order of fmi2GetContinuousStates).
pub fn state_indices<M>(vars: &[Variable<M>]) -> Vec<usize> {
    vars.iter().filter_map(|v| v.derivative_of).filter_map(|of| vars.iter().position(|x| x.name == of)).collect()
}

fn validate_enumeration(e: &EnumerationType) -> Result<(), String> {
    if e.items.is_empty() {
        return Err(format!("enumeration type '{}' has no items", e.name));
    }
    for (i, a) in e.items.iter().enumerate() {
        for b in &e.items[i + 1..] {
            if a.name == b.name || a.value == b.value {
                return Err(format!("enumeration type '{}': items '{}' and '{}' clash", e.name, a.name, b.name));
            }
        }
    }
    Ok(())
}

/// The enumeration types the variables use, once each, in order of first use.
pub fn enumeration_types<M>(vars: &[Variable<M>]) -> Vec<&'static EnumerationType> {
    let mut out: Vec<&'static EnumerationType> = Vec::new();
    for e in vars.iter().filter_map(|v| v.enumeration) {
        if !out.iter().any(|x| x.name == e.name) {
            out.push(e);
        }
    }
    out
}

fn type_definitions<M>(vars: &[Variable<M>]) -> Option<md::TypeDefinitions> {
    let simple_types: Vec<md::SimpleType> = enumeration_types(vars)
        .into_iter()
        .map(|e| md::SimpleType {
            name: e.name.to_string(),
            description: Some(e.description.to_string()),
            kind: md::SimpleTypeKind::Enumeration(md::EnumerationType {
                quantity: None,
                items: e
                    .items
                    .iter()
                    .map(|i| md::Item {
                        name: i.name.to_string(),
                        value: i.value,
                        description: Some(i.description.to_string()),
                    })
                    .collect(),
            }),
        })
        .collect();
    (!simple_types.is_empty()).then_some(md::TypeDefinitions { simple_types })
}

/// `index_of` gives a variable's 1-based ScalarVariable index by name.
fn start_of<M: FmuModel>(v: &Variable<M>, defaults: &M, index_of: impl Fn(&str) -> Option<u32>) -> md::VariableKind {
    let start = v.has_start();
    if let (Some(e), Access::Integer { get, .. }) = (v.enumeration, &v.access) {
        // The type holds the items; min and max follow from them.
        return md::VariableKind::Enumeration(md::EnumerationVariable {
            declared_type: e.name.to_string(),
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
        units: units::CATALOGUE.iter().filter(|u| used_units.contains(u.name)).map(units::to_unit).collect(),
    };
    let model_variables = md::ModelVariables {
        variables: vars
            .iter()
            .map(|v| md::ScalarVariable {
                name: v.name.to_string(),
                value_reference: v.value_reference,
                description: Some(v.description.to_string()),
                causality: Some(v.causality),
                variability: Some(v.variability),
                initial: v.initial,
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
        type_definitions: type_definitions(vars),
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

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// documentation/index.html: the model, every variable with its unit, and
/// the units.
pub fn documentation_html<M: FmuModel>() -> String {
    let info = M::info();
    let defaults = M::default();
    let mut rows = String::new();
    for v in info.variables() {
        let start = if v.has_start() {
            match v.access {
                Access::Real { get, .. } => get(&defaults).to_string(),
                Access::Integer { get, .. } => match v.enumeration.and_then(|e| e.item(get(&defaults))) {
                    Some(item) => format!("{} ({})", item.value, item.name),
                    None => get(&defaults).to_string(),
                },
                Access::Boolean { get, .. } => get(&defaults).to_string(),
            }
        } else {
            String::new()
        };
        rows += &format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(v.name),
            v.value_reference,
            v.causality,
            v.variability,
            v.base_type().name(),
            v.unit.unwrap_or(""),
            v.display_unit.unwrap_or(""),
            start,
            opt(v.min),
            opt(v.max),
            html_escape(v.description)
        );
    }
    let mut unit_rows = String::new();
    let used: BTreeSet<&str> = info.variables().iter().filter_map(|v| v.unit).collect();
    for u in units::CATALOGUE.iter().filter(|u| used.contains(u.name)) {
        let display: Vec<String> = u.display.iter().map(|(n, f)| format!("{n} (= {f} &times; {})", u.name)).collect();
        unit_rows += &format!(
            "<tr><td><code>{}</code></td><td>kg^{} m^{} s^{} rad^{}</td><td>{}</td></tr>\n",
            u.name,
            u.kg,
            u.m,
            u.s,
            u.rad,
            display.join(", ")
        );
    }
    let mut type_rows = String::new();
    for e in enumeration_types(info.variables()) {
        for i in e.items {
            type_rows += &format!(
                "<tr><td><code>{}</code></td><td>{}</td><td><code>{}</code></td><td>{}</td></tr>\n",
                html_escape(e.name),
                i.value,
                html_escape(i.name),
                html_escape(i.description)
            );
        }
    }
    let types = if type_rows.is_empty() {
        String::new()
    } else {
        format!(
            "<h2>Enumeration types</h2>\n<p>Set and read with fmi2SetInteger/fmi2GetInteger.</p>\n\
             <table><tr><th>type</th><th>value</th><th>item</th><th>description</th></tr>\n{type_rows}</table>\n"
        )
    };
    let sets: Vec<String> = M::parameter_sets()
        .iter()
        .map(|p| {
            format!("<li><code>resources/parameter-sets/{}.json</code>: {}</li>", p.name, html_escape(p.description))
        })
        .collect();
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px}}</style>
</head><body>
<h1>{name} ({id})</h1>
<p>{desc}</p>
<p>FMI 2.0 co-simulation, GUID <code>{guid}</code>. Binaries: <code>binaries/linux64/{id}.so</code>
(a build on Windows gives <code>binaries/win64/{id}.dll</code>, on macOS <code>binaries/darwin64/{id}.dylib</code>).</p>
{doc}
<h2>Parameter sets</h2>
<p>Load one with fmpy: <code>fmpy.simulate_fmu(fmu, start_values=json.load(open(path)))</code>.</p>
<ul>{sets}</ul>
<h2>Variables</h2>
<table><tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>
{rows}</table>
{types}<h2>Units</h2>
<table><tr><th>unit</th><th>SI base</th><th>display units</th></tr>
{unit_rows}</table>
</body></html>
"#,
        name = html_escape(M::MODEL_NAME),
        id = M::MODEL_IDENTIFIER,
        desc = html_escape(M::DESCRIPTION),
        guid = info.guid,
        doc = M::DOCUMENTATION_HTML,
        sets = sets.join("\n"),
    )
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out += "\\\"",
            '\\' => out += "\\\\",
            c if (c as u32) < 0x20 => out += &format!("\\u{:04x}", c as u32),
            c => out.push(c),
        }
    }
    out + "\""
}

/// A parameter set as a JSON object {name: value}, exact to the last bit:
/// Reals as numbers, Integers and Enumerations as integers, Booleans as
/// true/false (what fmpy's start_values expect for each type).
pub fn parameter_set_json(set: &crate::model::ParameterSet) -> String {
    use crate::model::ParameterValue;
    let body: Vec<String> = set
        .values
        .iter()
        .map(|(name, value)| {
            let shown = match value {
                ParameterValue::Real(x) => format!("{x:?}"),
                ParameterValue::Integer(x) => x.to_string(),
                ParameterValue::Boolean(x) => x.to_string(),
            };
            format!("  {}: {shown}", json_string(name))
        })
        .collect();
    format!("{{\n{}\n}}\n", body.join(",\n"))
}

/// Check a parameter set against the model's table: every name a settable
/// parameter, every value of its type, finite and admissible (what
/// fmi2SetXXX would accept before initialization), no name twice.
pub fn check_parameter_set<M: FmuModel>(set: &crate::model::ParameterSet) -> Result<(), String> {
    use crate::model::ParameterValue;
    let info = M::info();
    let mut seen = BTreeSet::new();
    for (name, value) in &set.values {
        let at = |why: String| format!("{}: parameter set '{}': '{name}' {why}", M::MODEL_IDENTIFIER, set.name);
        if !seen.insert(*name) {
            return Err(at("appears twice".into()));
        }
        let var = info.by_name(name).ok_or_else(|| at("is not a variable".into()))?;
        if var.causality != Causality::Parameter {
            return Err(at(format!("is a {:?}, not a parameter", var.causality)));
        }
        let x = match (value, &var.access) {
            (ParameterValue::Real(x), Access::Real { .. }) if x.is_finite() => *x,
            (ParameterValue::Integer(x), Access::Integer { .. }) => *x as f64,
            (ParameterValue::Boolean(_), Access::Boolean { .. }) => continue,
            _ => return Err(at(format!("= {value:?} does not fit its type {}", var.base_type().name()))),
        };
        var.check_value(x).map_err(|why| at(format!("= {x} {why}")))?;
    }
    Ok(())
}

/// The describe tool of an FMU crate: `<bin> DIR` writes modelDescription.xml,
/// documentation/index.html and resources/parameter-sets/*.json into DIR and
/// prints the modelIdentifier.
pub fn main<M: FmuModel>() {
    // `--fmi3`: the FMI 3.0 description (crate::fmi3::describe) instead.
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let fmi3 = args.iter().any(|a| a == "--fmi3");
    let Some(dir) = args.iter().find(|a| *a != "--fmi3").map(std::path::PathBuf::from) else {
        eprintln!("usage: describe [--fmi3] OUTPUT_DIR");
        std::process::exit(2);
    };
    let written = if fmi3 { crate::fmi3::describe::write_files::<M>(&dir) } else { write_files::<M>(&dir) };
    if let Err(e) = written {
        eprintln!("cannot write the description of {} to {}: {e}", M::MODEL_IDENTIFIER, dir.display());
        std::process::exit(1);
    }
    println!("{}", M::MODEL_IDENTIFIER);
}

pub fn write_files<M: FmuModel>(dir: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir.join("documentation"))?;
    std::fs::write(dir.join("modelDescription.xml"), &M::info().xml)?;
    std::fs::write(dir.join("documentation/index.html"), documentation_html::<M>())?;
    let sets = M::parameter_sets();
    if !sets.is_empty() {
        std::fs::create_dir_all(dir.join("resources/parameter-sets"))?;
        for set in &sets {
            check_parameter_set::<M>(set).map_err(std::io::Error::other)?;
            std::fs::write(dir.join(format!("resources/parameter-sets/{}.json", set.name)), parameter_set_json(set))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;

    fn with_edit(edit: impl Fn(&mut Vec<Variable<Decay>>)) -> Result<(), String> {
        let mut vars = Decay::variable_table();
        edit(&mut vars);
        validate_table(&vars)
    }

    #[test]
    fn every_initial_unknown_must_declare_its_initial_dependencies() {
        assert_eq!(with_edit(|_| {}), Ok(()));
        let e = with_edit(|v| v[3].initial_depends_on = None).unwrap_err();
        assert!(e.contains("'x' declares no dependencies in Initialization Mode"), "{e}");
        let e = with_edit(|v| v[3].initial_depends_on = Some(&["y"])).unwrap_err();
        assert!(e.contains("not an input or parameter"), "{e}");
        let e = with_edit(|v| v[3].depends_on = None).unwrap_err();
        assert!(e.contains("declares no dependencies on inputs"), "{e}");
    }

    /// The Decay table with one variable of each kind the Reference FMUs'
    /// ports need: the independent time, a state output, an Integer output
    /// and a constant.
    fn with_reference_kinds() -> Vec<Variable<Decay>> {
        let mut t = crate::Table::<Decay>::default();
        t.independent("time", 20, "s", "simulation time", |_| 0.0);
        t.state_output("z", 21, "m", "a state that is an output", |m| m.x, |m, v| m.x = v);
        t.integer_output("k", 22, "a discrete Integer output", |m| m.n, |m, v| m.n = v).range(None, Some(100.0));
        t.constant("c", 23, "m/s", "a constant", |_| 0.5);
        let mut vars = Decay::variable_table();
        vars.extend(t.into_vec());
        vars
    }

    #[test]
    fn independent_state_outputs_integer_outputs_and_constants_are_described() {
        let vars = with_reference_kinds();
        assert_eq!(validate_table(&vars), Ok(()));
        let md = model_description(&vars, "{x}");
        let by_name = |n: &str| md.model_variables.variables.iter().find(|v| v.name == n).unwrap();
        let index = |n: &str| md.model_variables.variables.iter().position(|v| v.name == n).unwrap() as u32 + 1;
        let time = by_name("time");
        assert_eq!((time.causality, time.initial), (Some(Causality::Independent), None));
        assert_eq!(
            time.kind,
            md::VariableKind::Real(md::RealVariable { unit: Some("s".into()), ..Default::default() })
        );
        let z = by_name("z");
        assert_eq!((z.causality, z.initial), (Some(Causality::Output), Some(Initial::Exact)));
        assert!(matches!(&z.kind, md::VariableKind::Real(r) if r.start == Some(2.0)));
        let k = by_name("k");
        assert_eq!((k.variability, k.initial), (Some(Variability::Discrete), Some(Initial::Exact)));
        assert!(matches!(&k.kind, md::VariableKind::Integer(i) if i.start == Some(3) && i.max == Some(100)));
        let c = by_name("c");
        assert_eq!((c.causality, c.variability), (Some(Causality::Local), Some(Variability::Constant)));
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
        use crate::variables::SetPhase;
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
        vars[i].initial = Some(Initial::Calculated);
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

    use crate::model::{ParameterSet, ParameterValue};

    fn set(values: Vec<(&'static str, ParameterValue)>) -> ParameterSet {
        ParameterSet { name: "s", description: "a set", values }
    }

    #[test]
    fn parameter_set_values_are_written_as_json_of_their_type() {
        let s = set(vec![
            ("a", 0.1.into()),
            ("x0", (-2.0).into()),
            ("n", 7.into()),
            ("mode", ParameterValue::Integer(3)),
            ("flag", true.into()),
        ]);
        assert_eq!(
            parameter_set_json(&s),
            "{\n  \"a\": 0.1,\n  \"x0\": -2.0,\n  \"n\": 7,\n  \"mode\": 3,\n  \"flag\": true\n}\n"
        );
        assert_eq!(check_parameter_set::<Decay>(&s), Ok(()));
    }

    #[test]
    fn parameter_sets_that_set_would_reject_are_caught() {
        let cases: Vec<(Vec<(&'static str, ParameterValue)>, &str)> = vec![
            (vec![("nope", 1.0.into())], "is not a variable"),
            (vec![("x", 1.0.into())], "not a parameter"),
            (vec![("u", 1.0.into())], "not a parameter"),
            (vec![("a", 1.into())], "does not fit its type Real"),
            (vec![("n", 1.0.into())], "does not fit its type Integer"),
            (vec![("mode", true.into())], "does not fit its type Enumeration"),
            (vec![("a", f64::NAN.into())], "does not fit"),
            (vec![("a", (-1.0).into())], "outside its range"),
            (vec![("n", 0.into())], "outside its range"),
            (vec![("mode", 2.into())], "not one of the items of Mode"),
            (vec![("a", 1.0.into()), ("a", 2.0.into())], "twice"),
        ];
        for (values, needle) in cases {
            let err = check_parameter_set::<Decay>(&set(values)).unwrap_err();
            assert!(err.contains(needle) && err.contains("parameter set 's'"), "{needle}: {err}");
        }
    }
}
