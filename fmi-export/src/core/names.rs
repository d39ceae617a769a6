//! What the core calls the API's functions and states in its messages. The
//! core names no FMI version: each front-end hands its instances its own
//! [`Names`] (FMI 2.0: `fmi2SetReal`, state `StepComplete`; FMI 3.0:
//! `fmi3SetFloat64`, state `StepMode`), so every message is composed with
//! the front-end's words, never rewritten afterwards.

use crate::core::state_machine::MachineState;

/// The names of the calls the core implements and checks, one field each.
#[derive(Debug)]
pub struct Names {
    pub set_debug_logging: &'static str,
    /// The call that carries the experiment (start, stop, tolerance).
    pub setup_experiment: &'static str,
    pub enter_initialization_mode: &'static str,
    pub exit_initialization_mode: &'static str,
    pub terminate: &'static str,
    pub reset: &'static str,
    pub do_step: &'static str,
    pub get_real: &'static str,
    pub get_integer: &'static str,
    pub get_boolean: &'static str,
    pub set_real: &'static str,
    pub set_integer: &'static str,
    pub set_boolean: &'static str,
    pub set_time: &'static str,
    pub set_continuous_states: &'static str,
    pub get_continuous_states: &'static str,
    pub get_nominals_of_continuous_states: &'static str,
    pub get_derivatives: &'static str,
    pub get_event_indicators: &'static str,
    pub enter_event_mode: &'static str,
    pub new_discrete_states: &'static str,
    pub enter_continuous_time_mode: &'static str,
    pub completed_integrator_step: &'static str,
    /// The name of an FMU-state argument (`FMUstate`, `FMUState`).
    pub fmu_state: &'static str,
    /// The standard's name of a state, as messages show it.
    pub state: fn(MachineState) -> &'static str,
}

impl Names {
    /// Every call name a message may carry (not the FMU-state argument's).
    pub fn calls(&self) -> [&'static str; 23] {
        [
            self.set_debug_logging,
            self.setup_experiment,
            self.enter_initialization_mode,
            self.exit_initialization_mode,
            self.terminate,
            self.reset,
            self.do_step,
            self.get_real,
            self.get_integer,
            self.get_boolean,
            self.set_real,
            self.set_integer,
            self.set_boolean,
            self.set_time,
            self.set_continuous_states,
            self.get_continuous_states,
            self.get_nominals_of_continuous_states,
            self.get_derivatives,
            self.get_event_indicators,
            self.enter_event_mode,
            self.new_discrete_states,
            self.enter_continuous_time_mode,
            self.completed_integrator_step,
        ]
    }
}
