//! The FMI 2.0 front-end: the C types (`fmi2TypesPlatform.h`,
//! `fmi2FunctionTypes.h`), the one list of the C API ([`api`]) from which
//! the `extern "C"` shims, the tests' function table and the benchmarks'
//! loader come, the thin unsafe shims ([`ffi`]) on the core's
//! [`Instance`](crate::core::instance::Instance), and the FMI 2.0
//! modelDescription.xml and documentation ([`describe`]).

pub mod api;
pub mod describe;
pub mod ffi;
pub mod logger;
pub mod types;

use crate::core::names::Names;
use crate::core::state_machine::MachineState;

/// The FMI 2.0 names of the core's calls and states, for its messages.
pub static NAMES: Names = Names {
    set_debug_logging: "fmi2SetDebugLogging",
    setup_experiment: "fmi2SetupExperiment",
    enter_initialization_mode: "fmi2EnterInitializationMode",
    exit_initialization_mode: "fmi2ExitInitializationMode",
    terminate: "fmi2Terminate",
    reset: "fmi2Reset",
    do_step: "fmi2DoStep",
    get_real: "fmi2GetReal",
    get_integer: "fmi2GetInteger",
    get_boolean: "fmi2GetBoolean",
    set_real: "fmi2SetReal",
    set_integer: "fmi2SetInteger",
    set_boolean: "fmi2SetBoolean",
    set_time: "fmi2SetTime",
    set_continuous_states: "fmi2SetContinuousStates",
    get_continuous_states: "fmi2GetContinuousStates",
    get_nominals_of_continuous_states: "fmi2GetNominalsOfContinuousStates",
    get_derivatives: "fmi2GetDerivatives",
    get_event_indicators: "fmi2GetEventIndicators",
    enter_event_mode: "fmi2EnterEventMode",
    new_discrete_states: "fmi2NewDiscreteStates",
    enter_continuous_time_mode: "fmi2EnterContinuousTimeMode",
    completed_integrator_step: "fmi2CompletedIntegratorStep",
    fmu_state: "FMUstate",
    // FMI 2.0 names the states as the core does.
    state: MachineState::name,
};
