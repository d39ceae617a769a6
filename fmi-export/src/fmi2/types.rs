//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// The instance handle every call takes: a pointer to the layer's instance, checked before use.
pub type fmi2Component = *mut c_void;
/// The master's opaque pointer, passed back to its logger and step-finished callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// A saved FMU state handle (fmi2GetFMUstate): a pointer to the layer's snapshot.
pub type fmi2FMUstate = *mut c_void;
/// A variable's value reference (`unsigned int`).
pub type fmi2ValueReference = c_uint;
/// A Real value (`double`).
pub type fmi2Real = f64;
/// An Integer or Enumeration value (`int`).
pub type fmi2Integer = c_int;
/// A Boolean value (`int`: [`FMI2_FALSE`] is false, any other value true).
pub type fmi2Boolean = c_int;
/// A character of a C string.
pub type fmi2Char = c_char;
/// A NUL-terminated C string, owned by whoever passed it.
pub type fmi2String = *const c_char;
/// A byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// The fmi2Boolean the FMU writes for true.
pub const FMI2_TRUE: fmi2Boolean = 1;
/// The fmi2Boolean for false.
pub const FMI2_FALSE: fmi2Boolean = 0;

pub use crate::core::status::Status;

/// fmi2Status as the C API passes it (an int, so that a foreign value cannot be UB).
pub type fmi2Status = c_int;

/// fmi2Type (an int in the ABI).
pub type fmi2Type = c_int;
/// fmi2ModelExchange: fmi2Instantiate for Model Exchange.
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// fmi2CoSimulation: fmi2Instantiate for co-simulation.
pub const FMI2_CO_SIMULATION: fmi2Type = 1;

/// fmi2StatusKind (an int in the ABI).
pub type fmi2StatusKind = c_int;

/// fmi2EventInfo of fmi2FunctionTypes.h (Model Exchange).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed at this time instant.
    pub new_discrete_states_needed: fmi2Boolean,
    /// The model asks the master to stop.
    pub terminate_simulation: fmi2Boolean,
    /// The states' nominal values changed (never here: they are constant).
    pub nominals_of_continuous_states_changed: fmi2Boolean,
    /// The event changed the continuous states: the master reads them again.
    pub values_of_continuous_states_changed: fmi2Boolean,
    /// Whether `next_event_time` holds a time event.
    pub next_event_time_defined: fmi2Boolean,
    /// The next time event, in seconds, if `next_event_time_defined`.
    pub next_event_time: fmi2Real,
}
/// fmi2DoStepStatus: the status of an asynchronous step (never pending here).
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
/// fmi2PendingStatus: the status string of a pending step.
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
/// fmi2LastSuccessfulTime: the time the last step reached, in seconds.
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
/// fmi2Terminated: whether the model asked to stop the simulation.
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// fmi2CallbackLogger: C-variadic; we always pass the message through a "%s" format.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
/// The master's calloc (`nobj`, `size`); the layer allocates with Rust's allocator instead.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The master's free, the counterpart of its allocator.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// Called by an asynchronous fmi2DoStep when it finishes (never: steps complete synchronously).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// fmi2CallbackFunctions.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The master's message logger (required: fmi2Instantiate refuses NULL).
    pub logger: fmi2CallbackLogger,
    /// The master's allocator (required by the standard, unused by the layer).
    pub allocate_memory: fmi2CallbackAllocateMemory,
    /// The master's deallocator (required by the standard, unused by the layer).
    pub free_memory: fmi2CallbackFreeMemory,
    /// The asynchronous step callback (optional, unused).
    pub step_finished: fmi2StepFinished,
    /// Passed back as the first argument of `logger`.
    pub component_environment: fmi2ComponentEnvironment,
}
