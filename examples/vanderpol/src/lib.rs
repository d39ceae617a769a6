//! VanDerPol: the Van der Pol oscillator, ported from the Modelica Reference
//! FMUs (v0.0.41) to the `fmi-export` layer. Equations only.

use fmi_export::{export_fmu, field, model_info, CoSimulation, Experiment, FmuModel, Table, Variable};

/// The Reference FMU's fixed solver step (config.h `FIXED_SOLVER_STEP`).
pub const FIXED_SOLVER_STEP: f64 = 1e-2;

#[derive(Debug, Clone, PartialEq)]
pub struct VanDerPol {
    pub x0: f64,
    pub x1: f64,
    pub mu: f64,
}

impl Default for VanDerPol {
    fn default() -> Self {
        VanDerPol { x0: 2.0, x1: 0.0, mu: 1.0 }
    }
}

impl VanDerPol {
    pub fn der_x0(&self) -> f64 {
        self.x1
    }

    /// der(x1) = mu (1 - x0^2) x1 - x0, evaluated as the Reference FMU does.
    pub fn der_x1(&self) -> f64 {
        self.mu * ((1.0 - self.x0 * self.x0) * self.x1) - self.x0
    }
}

impl FmuModel for VanDerPol {
    const MODEL_IDENTIFIER: &'static str = "VanDerPol";
    const MODEL_NAME: &'static str = "Van der Pol oscillator";
    const DESCRIPTION: &'static str =
        "This model implements the van der Pol oscillator (Modelica Reference FMUs v0.0.41, ported to Rust)";
    const CO_SIMULATION: CoSimulation = CoSimulation::Euler { step: FIXED_SOLVER_STEP };

    // Value references as in the Reference FMU: time 0, x0 1, der(x0) 2, x1 3, der(x1) 4, mu 5.
    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.independent("time", 0, "s", "Simulation time");
        t.state_output("x0", 1, "1", "the first state", field!(x0));
        t.derivative("der(x0)", 2, "1/s", "der(x0) = x1", "x0", &["x1"], |m| m.der_x0()).initially(&["x1"]);
        t.state_output("x1", 3, "1", "the second state", field!(x1));
        t.derivative("der(x1)", 4, "1/s", "der(x1) = mu (1 - x0^2) x1 - x0", "x1", &["x0", "x1"], |m| m.der_x1())
            .initially(&["x0", "x1", "mu"]);
        t.parameter("mu", 5, "1", "damping mu", field!(mu));
        t.into_vec()
    }

    model_info!(VanDerPol);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 20.0, step_size: 1e-2 }
    }
}

export_fmu!(VanDerPol);
