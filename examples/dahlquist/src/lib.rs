//! Dahlquist: the test equation der(x) = -k x, ported from the Modelica
//! Reference FMUs (v0.0.41) to the `fmi-export` layer. Equations only: the
//! layer supplies the C API, Model Exchange and (forward Euler at the
//! Reference FMUs' fixed solver step) co-simulation, time, the state's
//! get/set and its saving, all from the table.

use fmi_export::{export_fmu, field, model_info, CoSimulation, Experiment, FmuModel, Table, Variable};

/// The Reference FMU's fixed solver step (config.h `FIXED_SOLVER_STEP`).
pub const FIXED_SOLVER_STEP: f64 = 0.1;

#[derive(Debug, Clone, PartialEq)]
pub struct Dahlquist {
    /// The only state.
    pub x: f64,
    /// The decay rate.
    pub k: f64,
}

impl Default for Dahlquist {
    fn default() -> Self {
        Dahlquist { x: 1.0, k: 1.0 }
    }
}

impl Dahlquist {
    pub fn der_x(&self) -> f64 {
        -self.k * self.x
    }
}

impl FmuModel for Dahlquist {
    const MODEL_IDENTIFIER: &'static str = "Dahlquist";
    const MODEL_NAME: &'static str = "Dahlquist";
    const DESCRIPTION: &'static str =
        "This model implements the Dahlquist test equation (Modelica Reference FMUs v0.0.41, ported to Rust)";
    const CO_SIMULATION: CoSimulation = CoSimulation::Euler { step: FIXED_SOLVER_STEP };

    // Value references as in the Reference FMU: time 0, x 1, der(x) 2, k 3.
    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.independent("time", 0, "s", "Simulation time");
        t.state_output("x", 1, "1", "the only state", field!(x));
        t.derivative("der(x)", 2, "1/s", "der(x) = -k x", "x", &["x"], |m| m.der_x()).initially(&["x", "k"]);
        t.parameter("k", 3, "1/s", "decay rate k", field!(k));
        t.into_vec()
    }

    model_info!(Dahlquist);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.1 }
    }
}

export_fmu!(Dahlquist);
