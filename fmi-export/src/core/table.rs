//! The checks of a model's variable table and what is read off it: unique
//! names and value references, known units, valid dependencies, and the
//! causality/variability/initial combinations the FMI standards allow; the
//! continuous states and the enumeration types in use.

use crate::core::model::FmuModel;
use crate::core::units;
use crate::core::variables::{Access, Causality, EnumerationType, Initial, Variability, Variable};

/// Check the table: unique names and value references, known units, valid
/// dependencies, and causality/variability/initial combinations that the
/// FMI 2.0 standard allows.
///
/// Each error about one variable starts with its row: "row 3 ('x'): ..."
/// (0-based, in the order of `variable_table()`), so that `cargo fmu build`
/// points at the line to fix.
pub fn validate_table<M: FmuModel>(vars: &[Variable<M>]) -> Result<(), String> {
    for (row, v) in vars.iter().enumerate() {
        validate_row(vars, row, v).map_err(|e| format!("row {row} ('{}'): {e}", v.name))?;
    }
    for i in state_indices(vars) {
        if vars[i].state_set.is_none() {
            return Err(format!(
                "'{}' is a continuous state (a derivative is of it) but its row gives no setter: \
                 declare it with state_output, calculated_state or local_state",
                vars[i].name
            ));
        }
    }
    if vars.iter().any(|v| v.derivative_of.is_some()) && !M::MODEL_EXCHANGE {
        return Err("a model with continuous states must offer Model Exchange".into());
    }
    Ok(())
}

/// The checks of row `row`, `v`, against the rows before it (duplicates) and
/// the whole table (references by name).
fn validate_row<M: FmuModel>(vars: &[Variable<M>], row: usize, v: &Variable<M>) -> Result<(), String> {
    if let Some(first) = vars[..row].iter().position(|x| x.name == v.name) {
        return Err(format!("duplicate name '{}' (also row {first})", v.name));
    }
    if let Some(first) = vars[..row].iter().position(|x| x.value_reference == v.value_reference) {
        return Err(format!(
            "duplicate value reference {} ('{}', also row {first} '{}')",
            v.value_reference, v.name, vars[first].name
        ));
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
    // A state output (continuous, initial = exact, settable: what
    // `Table::state_output` declares) is integrated only through a
    // derivative row; without one it would silently stay constant.
    let settable_exact_output = v.causality == Causality::Output
        && v.variability == Variability::Continuous
        && v.initial == Some(Initial::Exact)
        && matches!(v.access, Access::Real { set: Some(_), .. });
    if settable_exact_output && !is_state(vars, v.name) {
        return Err(format!("the continuous state '{}' has no derivative row (Table::derivative of it)", v.name));
    }
    // The start value the XML writes must be one the FMU accepts.
    if v.has_start() {
        let defaults = M::default();
        let start = match v.access {
            Access::Real { get, .. } => Some(get(&defaults)),
            Access::Integer { get, .. } if v.enumeration.is_none() => Some(get(&defaults) as f64),
            _ => None,
        };
        if let Some(x) = start {
            if !x.is_finite() {
                return Err(format!("'{}': start value {x} is not finite", v.name));
            }
            v.check_value(x).map_err(|why| format!("'{}': start value {x} {why}", v.name))?;
        }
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

    #[test]
    fn each_inconsistency_names_its_row() {
        let name = |i: usize| Decay::variable_table()[i].name;
        let e = with_edit(|v| v[2].name = v[0].name).unwrap_err();
        assert_eq!(e, format!("row 2 ('{0}'): duplicate name '{0}' (also row 0)", name(0)));
        let e = with_edit(|v| v[3].value_reference = v[1].value_reference).unwrap_err();
        assert!(e.starts_with(&format!("row 3 ('{}'): duplicate value reference", name(3))), "{e}");
        assert!(e.contains(&format!("also row 1 '{}'", name(1))), "{e}");
        let e = with_edit(|v| v[3].depends_on = Some(&["nope"])).unwrap_err();
        assert!(e.starts_with(&format!("row 3 ('{}'): ", name(3))) && e.contains("depends on 'nope'"), "{e}");
        // a = 1 by default; a range that excludes it.
        let a = Decay::variable_table().iter().position(|v| v.name == "a").unwrap();
        let e = with_edit(|v| v[a].max = Some(0.5)).unwrap_err();
        assert_eq!(e, format!("row {a} ('a'): 'a': start value 1 is outside its range [0, 0.5]"));
        let e = with_edit(|v| {
            let mut t = crate::Table::<Decay>::default();
            t.state_output("s", 99, "m", "a state", crate::field!(x));
            v.extend(t.into_vec());
        })
        .unwrap_err();
        assert!(e.contains("('s'): the continuous state 's' has no derivative row"), "{e}");
    }
}
