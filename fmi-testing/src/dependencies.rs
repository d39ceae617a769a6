//! Checks a model's declared ModelStructure dependencies against what the model
//! really reads, by perturbation through the export layer's own instance API
//! (the code path fmi2SetXXX/fmi2GetXXX take):
//!
//! * Outputs (and state derivatives): after initialization and a few steps,
//!   each input in turn is perturbed; an output that changes depends on it.
//!   (A derivative's dependencies on states are not probed.)
//! * InitialUnknowns: in Initialization Mode, each known (input or parameter)
//!   in turn is perturbed; an initial unknown that changes depends on it.
//!
//! An observed dependency that is not declared is an error (a master would
//! order its calls wrongly); a declared one that no operating point shows is an
//! error too (the declaration is wrong or the points miss a regime: add one).

use fmi_export::core::instance::Instance;
use fmi_export::core::logging::Logger;
use fmi_export::{Access, Causality, FmuModel, Variable};
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::CString;

/// One operating point: values set by name before initialization (parameters
/// and inputs), then `steps` communication steps of `step` seconds before the
/// outputs are probed.
pub struct OperatingPoint {
    pub name: &'static str,
    pub values: Vec<(&'static str, f64)>,
    pub steps: usize,
    pub step: f64,
}

impl OperatingPoint {
    pub fn new(name: &'static str, values: &[(&'static str, f64)]) -> Self {
        OperatingPoint { name, values: values.to_vec(), steps: 10, step: 0.01 }
    }
}

type Observed = BTreeMap<&'static str, BTreeSet<&'static str>>;

fn var<M: FmuModel>(name: &str) -> &'static Variable<M> {
    M::info().by_name(name).unwrap_or_else(|| panic!("{}: no variable '{name}'", M::MODEL_IDENTIFIER))
}

fn read<M: FmuModel>(inst: &mut Instance<M>, v: &Variable<M>) -> f64 {
    let vr = [v.value_reference];
    let ok = match v.access {
        Access::Real { .. } => {
            let mut out = [0.0];
            inst.get_real(&vr, &mut out).map(|_| out[0])
        }
        Access::Integer { .. } => {
            let mut out = [0];
            inst.get_integer(&vr, &mut out).map(|_| out[0] as f64)
        }
        Access::Boolean { .. } => {
            let mut out = [false];
            inst.get_boolean(&vr, &mut out).map(|_| out[0] as u8 as f64)
        }
    };
    ok.unwrap_or_else(|s| panic!("reading '{}' failed with {s:?}", v.name))
}

fn write<M: FmuModel>(inst: &mut Instance<M>, v: &Variable<M>, value: f64) -> bool {
    let vr = [v.value_reference];
    match v.access {
        Access::Real { .. } => inst.set_real(&vr, &[value]).is_ok(),
        Access::Integer { .. } => inst.set_integer(&vr, &[value as i32]).is_ok(),
        Access::Boolean { .. } => inst.set_boolean(&vr, &[value != 0.0]).is_ok(),
    }
}

/// Candidate perturbed values of `v` at `x`, tried in order until one is accepted.
fn perturbations<M>(v: &Variable<M>, x: f64) -> Vec<f64> {
    match v.access {
        Access::Real { .. } => {
            let d = 1e-3 * x.abs().max(1.0);
            vec![x + d, x - d]
        }
        Access::Integer { .. } => vec![x + 1.0, x - 1.0],
        Access::Boolean { .. } => vec![if x != 0.0 { 0.0 } else { 1.0 }],
    }
}

fn fresh<M: FmuModel>(point: &OperatingPoint) -> Instance<M> {
    let mut inst = Instance::<M>::new(
        CString::new("probe").unwrap(),
        Logger::silent(),
        fmi_export::Interface::CoSimulation,
        &fmi_export::fmi2::NAMES,
    );
    inst.setup_experiment(None, 0.0, None).expect("fmi2SetupExperiment");
    for &(name, value) in &point.values {
        assert!(write(&mut inst, var::<M>(name), value), "{}: cannot set {name} = {value}", point.name);
    }
    inst
}

/// What each unknown changes with, at one point, in Initialization Mode or after it.
fn observe<M: FmuModel>(point: &OperatingPoint, initialization: bool) -> Observed {
    let vars = M::info().variables();
    let unknowns: Vec<&'static Variable<M>> =
        vars.iter().filter(|v| if initialization { v.is_initial_unknown() } else { v.depends_on.is_some() }).collect();
    let knowns: Vec<&'static Variable<M>> = vars
        .iter()
        .filter(|v| if initialization { v.is_initial_known() } else { v.causality == fmi_export::Causality::Input })
        .collect();
    let prepare = |inst: &mut Instance<M>| {
        inst.enter_initialization_mode().expect("fmi2EnterInitializationMode");
        if !initialization {
            inst.exit_initialization_mode().unwrap_or_else(|_| panic!("{}: initialization fails", point.name));
            for k in 0..point.steps {
                inst.do_step(k as f64 * point.step, point.step).expect("fmi2DoStep");
            }
        }
    };
    let mut base = fresh::<M>(point);
    prepare(&mut base);
    let baseline: Vec<f64> = unknowns.iter().map(|u| read(&mut base, u)).collect();
    let mut observed = Observed::new();
    for known in knowns {
        let x = read(&mut base, known);
        let mut inst = fresh::<M>(point);
        prepare(&mut inst);
        if !perturbations(known, x).into_iter().any(|p| write(&mut inst, known, p)) {
            continue; // no admissible neighbour (a range end): not probed here
        }
        for (u, before) in unknowns.iter().zip(&baseline) {
            let after = read(&mut inst, u);
            // Equal values (0.0 and -0.0 too) or NaN both times: unchanged.
            if !(after == *before || (after.is_nan() && before.is_nan())) {
                observed.entry(u.name).or_default().insert(known.name);
            }
        }
    }
    observed
}

/// Declared dependencies of every unknown of the phase.
fn declared<M: FmuModel>(initialization: bool) -> Observed {
    M::info()
        .variables()
        .iter()
        .filter_map(|v| {
            let deps = if initialization { v.initial_depends_on } else { v.depends_on };
            // At communication points only inputs are perturbed: a state
            // derivative's dependencies on states are not probed here.
            let probed =
                |d: &&str| initialization || M::info().by_name(d).is_some_and(|x| x.causality == Causality::Input);
            deps.map(|d| (v.name, d.iter().copied().filter(probed).collect()))
        })
        .collect()
}

fn compare(phase: &str, declared: &Observed, observed_at: &[(&str, Observed)]) -> Vec<String> {
    let mut problems = Vec::new();
    for (point, observed) in observed_at {
        for (unknown, knowns) in observed {
            for k in knowns {
                if !declared.get(unknown).is_some_and(|d| d.contains(k)) {
                    problems.push(format!(
                        "{phase}: '{unknown}' changes with '{k}' (at '{point}') but does not declare it"
                    ));
                }
            }
        }
    }
    for (unknown, knowns) in declared {
        for k in knowns {
            if !observed_at.iter().any(|(_, o)| o.get(unknown).is_some_and(|s| s.contains(k))) {
                problems.push(format!("{phase}: '{unknown}' declares '{k}', which no operating point shows"));
            }
        }
    }
    problems
}

/// Check the declared Outputs and InitialUnknowns dependencies of `M` at the
/// given operating points; `Err` lists every discrepancy.
pub fn check<M: FmuModel>(points: &[OperatingPoint]) -> Result<(), String> {
    let mut problems = Vec::new();
    for (phase, initialization) in [("InitialUnknowns", true), ("Outputs", false)] {
        let observed: Vec<(&str, Observed)> =
            points.iter().map(|p| (p.name, observe::<M>(p, initialization))).collect();
        problems.extend(compare(phase, &declared::<M>(initialization), &observed));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("{}: {} dependency problem(s):\n{}", M::MODEL_IDENTIFIER, problems.len(), problems.join("\n")))
    }
}
