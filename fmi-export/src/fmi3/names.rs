//! The FMI 3.0 names of the core's calls and states, for its messages.

use crate::core::names::Names;
use crate::core::state_machine::MachineState;

/// The core's calls as FMI 3.0 names them: Real values are Float64, Integers
/// Int32; the experiment comes with fmi3EnterInitializationMode.
pub static NAMES: Names = Names {
    set_debug_logging: "fmi3SetDebugLogging",
    setup_experiment: "fmi3EnterInitializationMode",
    enter_initialization_mode: "fmi3EnterInitializationMode",
    exit_initialization_mode: "fmi3ExitInitializationMode",
    terminate: "fmi3Terminate",
    reset: "fmi3Reset",
    do_step: "fmi3DoStep",
    get_real: "fmi3GetFloat64",
    get_integer: "fmi3GetInt32",
    get_boolean: "fmi3GetBoolean",
    set_real: "fmi3SetFloat64",
    set_integer: "fmi3SetInt32",
    set_boolean: "fmi3SetBoolean",
    set_time: "fmi3SetTime",
    set_continuous_states: "fmi3SetContinuousStates",
    get_continuous_states: "fmi3GetContinuousStates",
    get_nominals_of_continuous_states: "fmi3GetNominalsOfContinuousStates",
    get_derivatives: "fmi3GetContinuousStateDerivatives",
    get_event_indicators: "fmi3GetEventIndicators",
    enter_event_mode: "fmi3EnterEventMode",
    new_discrete_states: "fmi3UpdateDiscreteStates",
    enter_continuous_time_mode: "fmi3EnterContinuousTimeMode",
    completed_integrator_step: "fmi3CompletedIntegratorStep",
    fmu_state: "FMUState",
    state: state_name,
};

/// The states as FMI 3.0 sections 3.2 and 4.2 name them (co-simulation's
/// Step Mode is the core's StepComplete, Step Discarded its StepFailed).
fn state_name(state: MachineState) -> &'static str {
    match state {
        MachineState::StepComplete => "StepMode",
        MachineState::StepFailed => "StepDiscarded",
        other => other.name(),
    }
}
