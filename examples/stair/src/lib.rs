//! Stair: a counter that steps up by one every second (time events) and
//! stops the simulation at 10, ported from the Modelica Reference FMUs
//! (v0.0.41) to the `fmi-export` layer. The event logic only.

use fmi_export::{
    export_fmu, field, model_info, CoSimulation, DecodeError, EventUpdate, Experiment, FmuModel, ModelError,
    StateReader, StateWriter, Table, Variable,
};

/// The Reference FMU's fixed solver step (config.h `FIXED_SOLVER_STEP`).
pub const FIXED_SOLVER_STEP: f64 = 0.2;
/// The largest value of the counter; reaching it stops the simulation.
pub const COUNTER_MAX: i32 = 10;

#[derive(Debug, Clone, PartialEq)]
pub struct Stair {
    /// Counts the seconds.
    pub counter: i32,
    /// The next time event, s.
    pub next_event_time: f64,
}

impl Default for Stair {
    fn default() -> Self {
        Stair { counter: 1, next_event_time: 1.0 }
    }
}

/// Equal within 1e-5, absolutely or relatively: the Reference FMUs' test of
/// "the time event is now".
fn is_close(a: f64, b: f64) -> bool {
    let d = (a - b).abs();
    d <= 1e-5 || d <= 1e-5 * a.abs().max(b.abs())
}

impl FmuModel for Stair {
    const MODEL_IDENTIFIER: &'static str = "Stair";
    const MODEL_NAME: &'static str = "Stair";
    const DESCRIPTION: &'static str = "This model generates a stair signal using time events (Modelica Reference \
        FMUs v0.0.41, ported to Rust)";

    // Value references as in the Reference FMU: time 0, counter 1.
    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.independent("time", 0, "s", "Simulation time");
        t.integer_output("counter", 1, "counts the seconds", field!(counter)).range(None, Some(COUNTER_MAX as f64));
        t.into_vec()
    }

    model_info!(Stair);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.2 }
    }

    /// The layer's Euler co-simulation: Model Exchange follows (time events, no states).
    const CO_SIMULATION: CoSimulation = CoSimulation::Euler { step: FIXED_SOLVER_STEP };

    fn next_event_time(&self) -> Option<f64> {
        Some(self.next_event_time)
    }

    /// At the time event the counter steps up and the next event is a
    /// second later; at 10 the model asks to stop.
    fn event_update(&mut self, t: f64) -> Result<EventUpdate, ModelError> {
        if is_close(t, self.next_event_time) {
            self.counter += 1;
            self.next_event_time += 1.0;
        }
        if self.counter > COUNTER_MAX {
            return Err(ModelError(format!("counter = {} cannot be incremented beyond {COUNTER_MAX}", self.counter)));
        }
        Ok(EventUpdate {
            terminate_simulation: self.counter >= COUNTER_MAX,
            next_event_time: Some(self.next_event_time),
            ..EventUpdate::default()
        })
    }

    /// The counter and time are saved by the layer; the next time event is ours.
    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.next_event_time);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.next_event_time = input.f64()?;
        if !self.next_event_time.is_finite() {
            return Err(DecodeError(format!("next event time {} must be finite", self.next_event_time)));
        }
        Ok(())
    }
}

export_fmu!(Stair);
