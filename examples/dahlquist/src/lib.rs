//! Dahlquist: the test equation der(x) = -k x, ported from the Modelica
//! Reference FMUs (v0.0.41) to the `fmi-export` layer. Equations only: the
//! layer supplies the C API, Model Exchange and (forward Euler at the
//! Reference FMUs' fixed solver step) co-simulation.

use fmi_export::{
    export_fmu, model_info, CoSimulation, DecodeError, Experiment, FmuModel, ModelError, StateReader, StateWriter,
    Table, Variable,
};

/// The Reference FMU's fixed solver step (config.h `FIXED_SOLVER_STEP`).
pub const FIXED_SOLVER_STEP: f64 = 0.1;

#[derive(Debug, Clone, PartialEq)]
pub struct Dahlquist {
    pub time: f64,
    /// The only state.
    pub x: f64,
    /// The decay rate.
    pub k: f64,
}

impl Default for Dahlquist {
    fn default() -> Self {
        Dahlquist { time: 0.0, x: 1.0, k: 1.0 }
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

    // Value references as in the Reference FMU: time 0, x 1, der(x) 2, k 3.
    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.independent("time", 0, "s", "Simulation time", |m| m.time);
        t.state_output("x", 1, "1", "the only state", |m| m.x, |m, v| m.x = v);
        t.derivative("der(x)", 2, "1/s", "der(x) = -k x", "x", &["x"], |m| m.der_x()).initially(&["x", "k"]);
        t.parameter("k", 3, "1/s", "decay rate k", |m| m.k, |m, v| m.k = v);
        t.into_vec()
    }

    model_info!(Dahlquist);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.1 }
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: usize = 1;
    const CO_SIMULATION: CoSimulation = CoSimulation::Euler { step: FIXED_SOLVER_STEP };

    fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }

    fn derivatives(&self, dx: &mut [f64]) -> Result<(), ModelError> {
        dx[0] = self.der_x();
        Ok(())
    }

    /// x and k are saved by the layer (they are settable); the time is ours.
    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.time);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.time = input.f64()?;
        if !self.time.is_finite() {
            return Err(DecodeError(format!("time {} is not finite", self.time)));
        }
        Ok(())
    }
}

export_fmu!(Dahlquist);
