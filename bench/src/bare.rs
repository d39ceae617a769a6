//! The bare-Rust counterpart of the harness: the same step and the same
//! output reads, called directly on the model without the FMI layer.

use crate::measure::{arg, ns_per_iteration, parameter_settings, parse_bool};
use fmi_export::core::integrator::{self, SolverState, Workspace};
use fmi_export::{Access, Causality, FmuModel};

/// Set the variable `name` of `m` to `value` through the model's variable
/// table (the setters fmi2SetReal/Integer/Boolean dispatch to), with the
/// range and enumeration checks fmi2SetXXX applies.
pub fn set<M: FmuModel>(m: &mut M, name: &str, value: &str) -> Result<(), String> {
    let v = M::info()
        .variables()
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("{}: no variable {name:?}", M::MODEL_IDENTIFIER))?;
    let bad = |e: String| format!("{name} = {value}: {e}");
    let not_settable = || format!("{name} has no setter");
    match v.access {
        Access::Real { set, .. } => {
            let x: f64 = value.parse().map_err(|e| bad(format!("{e}")))?;
            v.check_value(x).map_err(bad)?;
            set.ok_or_else(not_settable)?(m, x);
        }
        Access::Integer { set, .. } => {
            let x: i32 = value.parse().map_err(|e| bad(format!("{e}")))?;
            v.check_value(x as f64).map_err(bad)?;
            set.ok_or_else(not_settable)?(m, x);
        }
        Access::Boolean { set, .. } => set.ok_or_else(not_settable)?(m, parse_bool(value).map_err(bad)?),
    }
    Ok(())
}

/// The model after initialization with its default parameters and inputs
/// and then `settings` applied, as the harness's instance is (it sets them
/// between fmi2Instantiate and fmi2EnterInitializationMode).
pub fn initialized<M: FmuModel>(settings: &[(String, String)]) -> Result<M, String> {
    let mut m = M::default();
    for (name, value) in settings {
        set(&mut m, name, value)?;
    }
    m.update_initial_unknowns();
    m.exit_initialization(0.0).map_err(|e| format!("exit initialization: {e}"))?;
    m.update_outputs();
    Ok(m)
}

/// The getters of the Real outputs, in ModelVariables order (what the
/// harness passes to fmi2GetReal).
pub fn output_getters<M: FmuModel>() -> Vec<fn(&M) -> f64> {
    M::info()
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .filter_map(|v| match v.access {
            Access::Real { get, .. } => Some(get),
            _ => None,
        })
        .collect()
}

/// The model and what the layer's co-simulation step needs beside it.
pub struct Stepper<M: FmuModel> {
    pub model: M,
    solver: SolverState,
    work: Workspace,
}

impl<M: FmuModel> Stepper<M> {
    pub fn new(mut model: M) -> Self {
        let mut solver = SolverState::new::<M>();
        integrator::start(&mut model, &mut solver, 0.0);
        Stepper { model, solver, work: Workspace::new::<M>() }
    }
}

/// One step (the model's own, or the layer's integrator over its equations)
/// and one read of every output.
#[inline]
pub fn step_and_read<M: FmuModel>(s: &mut Stepper<M>, getters: &[fn(&M) -> f64], out: &mut [f64], t: f64, h: f64) {
    integrator::communication_step(&mut s.model, &mut s.solver, &mut s.work, 0.0, t, h).expect("the step succeeds");
    let m = &s.model;
    for (o, get) in out.iter_mut().zip(getters) {
        *o = get(m);
    }
}

/// `--h H --steps N [--mode time|count] [--set NAME=VALUE ...]`, as `fmi-harness`.
pub fn main<M: FmuModel>() {
    let h: f64 = arg("--h", 0.01);
    let steps: usize = arg("--steps", 10_000);
    let mode: String = arg("--mode", "time".to_string());
    let mut m = match parameter_settings().and_then(|s| initialized::<M>(&s)) {
        Ok(m) => Stepper::new(m),
        Err(e) => {
            eprintln!("{}: {e}", M::MODEL_IDENTIFIER);
            std::process::exit(2);
        }
    };
    let getters = output_getters::<M>();
    let mut out = vec![0.0; getters.len()];
    if mode == "count" {
        for i in 0..steps {
            step_and_read(&mut m, &getters, &mut out, i as f64 * h, h);
        }
        println!("{}", out[0]);
    } else {
        let mut t = 0.0;
        let ns = ns_per_iteration(7, steps, |_| {
            step_and_read(&mut m, &getters, &mut out, t, h);
            t += h;
        });
        println!("ns_per_step {ns:.1}");
    }
}
