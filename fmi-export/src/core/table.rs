//! The checks of a model's variable table and what is read off it: unique
//! names and value references, known units, valid dependencies, and the
//! causality/variability/initial combinations the FMI standards allow; the
//! continuous states and the enumeration types in use.

use crate::core::model::FmuModel;
use crate::core::units;
use crate::core::variables::{Access, Causality, EnumerationType, Initial, Variability, Variable};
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
}
