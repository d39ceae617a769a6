//! The bare-Rust counterpart of the harness: the same step and the same
//! output reads, called directly on the model without the FMI layer.

use crate::measure::{arg, ns_per_iteration};
use fmi_export::{Access, Causality, FmuModel};

/// The model after initialization with its default parameters and inputs,
/// as the harness's instance is.
pub fn initialized<M: FmuModel>() -> M {
    let mut m = M::default();
    m.update_initial_unknowns();
    m.exit_initialization(0.0).expect("default parameters are valid");
    m.update_outputs();
    m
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

/// One step and one read of every output.
#[inline]
pub fn step_and_read<M: FmuModel>(m: &mut M, getters: &[fn(&M) -> f64], out: &mut [f64], t: f64, h: f64) {
    m.do_step(t, h).expect("the step succeeds");
    for (o, get) in out.iter_mut().zip(getters) {
        *o = get(m);
    }
}

/// `--h H --steps N [--mode time|count]`, as `fmi-harness`.
pub fn main<M: FmuModel>() {
    let h: f64 = arg("--h", 0.01);
    let steps: usize = arg("--steps", 10_000);
    let mode: String = arg("--mode", "time".to_string());
    let mut m = initialized::<M>();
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
