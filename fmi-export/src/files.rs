//! The files an FMU archive holds beside its modelDescription.xml and
//! binary, the same for every FMI version: documentation/index.html and the
//! parameter sets under resources/parameter-sets/, from the variable table.

use crate::core::model::{FmuModel, ParameterSet, ParameterValue};
use crate::core::table::enumeration_types;
use crate::core::units;
use crate::core::variables::{Access, Causality};
use std::collections::BTreeSet;

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// documentation/index.html: the model, every variable with its unit, and
/// the units. `interface` is the front-end's paragraph (FMI version,
/// interfaces, token, binary folder); `enumeration_access` says which calls
/// read and write an Enumeration.
pub fn documentation_html<M: FmuModel>(interface: &str, enumeration_access: &str) -> String {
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
            "<h2>Enumeration types</h2>\n<p>{enumeration_access}</p>\n\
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
{interface}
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
pub fn parameter_set_json(set: &ParameterSet) -> String {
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
pub fn check_parameter_set<M: FmuModel>(set: &ParameterSet) -> Result<(), String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;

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
