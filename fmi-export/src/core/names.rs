//! What the core calls the API's functions and states in its messages. The
//! core names no FMI version: each front-end hands its instances its own
//! [`Names`] (FMI 2.0: `fmi2SetReal`, state `StepComplete`; FMI 3.0:
//! `fmi3SetFloat64`, state `StepMode`), so every message is composed with
//! the front-end's words, never rewritten afterwards.

use crate::core::state_machine::MachineState;

/// The names of the calls the core implements and checks, one field each.
#[derive(Debug)]
pub struct Names {
    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`: switches debug logging and its categories.
    pub set_debug_logging: &'static str,
    /// The call that carries the experiment (start, stop, tolerance).
    pub setup_experiment: &'static str,
    /// `fmi2EnterInitializationMode` / `fmi3EnterInitializationMode`: starts Initialization Mode.
    pub enter_initialization_mode: &'static str,
    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`: ends Initialization Mode.
    pub exit_initialization_mode: &'static str,
    /// `fmi2Terminate` / `fmi3Terminate`: ends the simulation.
    pub terminate: &'static str,
    /// `fmi2Reset` / `fmi3Reset`: returns to the instantiated state.
    pub reset: &'static str,
    /// `fmi2DoStep` / `fmi3DoStep`: a co-simulation step.
    pub do_step: &'static str,
    /// `fmi2GetReal` / `fmi3GetFloat64`: reads Real (FMI 3.0: Float64) values.
    pub get_real: &'static str,
    /// `fmi2GetInteger` / `fmi3GetInt32`: reads Integer (FMI 3.0: Int32) values.
    pub get_integer: &'static str,
    /// `fmi2GetBoolean` / `fmi3GetBoolean`: reads Boolean values.
    pub get_boolean: &'static str,
    /// `fmi2SetReal` / `fmi3SetFloat64`: writes Real (FMI 3.0: Float64) values.
    pub set_real: &'static str,
    /// `fmi2SetInteger` / `fmi3SetInt32`: writes Integer (FMI 3.0: Int32) values.
    pub set_integer: &'static str,
    /// `fmi2SetBoolean` / `fmi3SetBoolean`: writes Boolean values.
    pub set_boolean: &'static str,
    /// `fmi2SetTime` / `fmi3SetTime`: Model Exchange: sets the time.
    pub set_time: &'static str,
    /// `fmi2SetContinuousStates` / `fmi3SetContinuousStates`: Model Exchange: sets the states.
    pub set_continuous_states: &'static str,
    /// `fmi2GetContinuousStates` / `fmi3GetContinuousStates`: Model Exchange: reads the states.
    pub get_continuous_states: &'static str,
    /// `fmi2GetNominalsOfContinuousStates` / `fmi3GetNominalsOfContinuousStates`: Model Exchange: reads
    /// the states' nominal values.
    pub get_nominals_of_continuous_states: &'static str,
    /// `fmi2GetDerivatives` / `fmi3GetContinuousStateDerivatives`: Model Exchange: reads the state derivatives.
    pub get_derivatives: &'static str,
    /// `fmi2GetEventIndicators` / `fmi3GetEventIndicators`: Model Exchange: reads the event indicators.
    pub get_event_indicators: &'static str,
    /// `fmi2EnterEventMode` / `fmi3EnterEventMode`: Model Exchange: enters Event Mode.
    pub enter_event_mode: &'static str,
    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: Model Exchange: one event iteration.
    pub new_discrete_states: &'static str,
    /// `fmi2EnterContinuousTimeMode` / `fmi3EnterContinuousTimeMode`: Model Exchange: enters Continuous-Time Mode.
    pub enter_continuous_time_mode: &'static str,
    /// `fmi2CompletedIntegratorStep` / `fmi3CompletedIntegratorStep`: Model Exchange: the end of an integrator step.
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
