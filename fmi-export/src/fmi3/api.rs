//! The FMI 3.0 C API, listed once: every function of fmi3FunctionTypes.h
//! with its C name, its name in [`crate::fmi3::ffi`] and its C signature, in
//! the header's order. From this one list come the `#[no_mangle]` shims of
//! [`export_fmi3!`](crate::export_fmi3), the table of function pointers
//! [`Fmi3Api`] that tests and benchmarks drive an FMU through (built from a
//! crate's shims with [`fmi3_api!`](crate::fmi3_api) or from a loaded
//! library with [`Fmi3Api::load`]) and [`FUNCTIONS`], which the tests
//! compare with the standard's headers. As [`crate::fmi2::api`] for FMI 2.0.
//!
//! The functions of capabilities the FMUs do not declare (clocks,
//! Configuration Mode, Scheduled Execution, directional derivatives, the
//! types no variable has) are in the list too: every symbol of the standard
//! is exported, and each answers fmi3Error naming itself (or NULL).

#![allow(clippy::missing_safety_doc)]

use super::types::*;
use std::ffi::{c_void, CStr};

/// Calls `$crate::__fmi3_expand!([$mode ...] list)` with the list of every
/// FMI 3.0 function.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_functions {
    ($($mode:tt)*) => {
        $crate::__fmi3_expand! { [$($mode)*]
            (fmi3GetVersion, get_version, () -> *const fmi3Char),
            (fmi3SetDebugLogging, set_debug_logging,
                (c: fmi3Instance, on: fmi3Boolean, n: usize, categories: *const fmi3String) -> fmi3Status),
            (fmi3InstantiateModelExchange, instantiate_model_exchange,
                (name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                 logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback)
                -> fmi3Instance),
            (fmi3InstantiateCoSimulation, instantiate_co_simulation,
                (name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                 logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean,
                 required: *const fmi3ValueReference, n_required: usize, env: fmi3InstanceEnvironment,
                 log: fmi3LogMessageCallback, intermediate_update: fmi3IntermediateUpdateCallback)
                -> fmi3Instance),
            (fmi3InstantiateScheduledExecution, instantiate_scheduled_execution,
                (name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                 logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
                 clock_update: fmi3ClockUpdateCallback, lock: fmi3LockPreemptionCallback,
                 unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance),
            (fmi3FreeInstance, free_instance, (c: fmi3Instance) -> ()),
            (fmi3EnterInitializationMode, enter_initialization_mode,
                (c: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64,
                 stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status),
            (fmi3ExitInitializationMode, exit_initialization_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3EnterEventMode, enter_event_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3Terminate, terminate, (c: fmi3Instance) -> fmi3Status),
            (fmi3Reset, reset, (c: fmi3Instance) -> fmi3Status),
            (fmi3GetFloat32, get_float32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float32, nv: usize) -> fmi3Status),
            (fmi3GetFloat64, get_float64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status),
            (fmi3GetInt8, get_int8,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int8, nv: usize) -> fmi3Status),
            (fmi3GetUInt8, get_uint8,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt8, nv: usize) -> fmi3Status),
            (fmi3GetInt16, get_int16,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int16, nv: usize) -> fmi3Status),
            (fmi3GetUInt16, get_uint16,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt16, nv: usize) -> fmi3Status),
            (fmi3GetInt32, get_int32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status),
            (fmi3GetUInt32, get_uint32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt32, nv: usize) -> fmi3Status),
            (fmi3GetInt64, get_int64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int64, nv: usize) -> fmi3Status),
            (fmi3GetUInt64, get_uint64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt64, nv: usize) -> fmi3Status),
            (fmi3GetBoolean, get_boolean,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status),
            (fmi3GetString, get_string,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3String, nv: usize) -> fmi3Status),
            (fmi3GetBinary, get_binary,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *mut usize, v: *mut fmi3Binary,
                 nv: usize) -> fmi3Status),
            (fmi3GetClock, get_clock,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Clock) -> fmi3Status),
            (fmi3SetFloat32, set_float32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float32, nv: usize) -> fmi3Status),
            (fmi3SetFloat64, set_float64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status),
            (fmi3SetInt8, set_int8,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int8, nv: usize) -> fmi3Status),
            (fmi3SetUInt8, set_uint8,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt8, nv: usize) -> fmi3Status),
            (fmi3SetInt16, set_int16,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int16, nv: usize) -> fmi3Status),
            (fmi3SetUInt16, set_uint16,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt16, nv: usize) -> fmi3Status),
            (fmi3SetInt32, set_int32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status),
            (fmi3SetUInt32, set_uint32,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt32, nv: usize) -> fmi3Status),
            (fmi3SetInt64, set_int64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int64, nv: usize) -> fmi3Status),
            (fmi3SetUInt64, set_uint64,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt64, nv: usize) -> fmi3Status),
            (fmi3SetBoolean, set_boolean,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status),
            (fmi3SetString, set_string,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3String, nv: usize) -> fmi3Status),
            (fmi3SetBinary, set_binary,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *const usize, v: *const fmi3Binary,
                 nv: usize) -> fmi3Status),
            (fmi3SetClock, set_clock,
                (c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Clock) -> fmi3Status),
            (fmi3GetNumberOfVariableDependencies, get_number_of_variable_dependencies,
                (c: fmi3Instance, vr: fmi3ValueReference, n: *mut usize) -> fmi3Status),
            (fmi3GetVariableDependencies, get_variable_dependencies,
                (c: fmi3Instance, dependent: fmi3ValueReference, element_indices_of_dependent: *mut usize,
                 independents: *mut fmi3ValueReference, element_indices_of_independents: *mut usize,
                 kinds: *mut fmi3DependencyKind, n: usize) -> fmi3Status),
            (fmi3GetFMUState, get_fmu_state, (c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status),
            (fmi3SetFMUState, set_fmu_state, (c: fmi3Instance, s: fmi3FMUState) -> fmi3Status),
            (fmi3FreeFMUState, free_fmu_state, (c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status),
            (fmi3SerializedFMUStateSize, serialized_fmu_state_size,
                (c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status),
            (fmi3SerializeFMUState, serialize_fmu_state,
                (c: fmi3Instance, s: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status),
            (fmi3DeserializeFMUState, deserialize_fmu_state,
                (c: fmi3Instance, bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status),
            (fmi3GetDirectionalDerivative, get_directional_derivative,
                (c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize,
                 knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize,
                 sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status),
            (fmi3GetAdjointDerivative, get_adjoint_derivative,
                (c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize,
                 knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize,
                 sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status),
            (fmi3EnterConfigurationMode, enter_configuration_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3ExitConfigurationMode, exit_configuration_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3GetIntervalDecimal, get_interval_decimal,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, intervals: *mut fmi3Float64,
                 qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status),
            (fmi3GetIntervalFraction, get_interval_fraction,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64,
                 resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status),
            (fmi3GetShiftDecimal, get_shift_decimal,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, shifts: *mut fmi3Float64) -> fmi3Status),
            (fmi3GetShiftFraction, get_shift_fraction,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64,
                 resolutions: *mut fmi3UInt64) -> fmi3Status),
            (fmi3SetIntervalDecimal, set_interval_decimal,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, intervals: *const fmi3Float64) -> fmi3Status),
            (fmi3SetIntervalFraction, set_interval_fraction,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64,
                 resolutions: *const fmi3UInt64) -> fmi3Status),
            (fmi3SetShiftDecimal, set_shift_decimal,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, shifts: *const fmi3Float64) -> fmi3Status),
            (fmi3SetShiftFraction, set_shift_fraction,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64,
                 resolutions: *const fmi3UInt64) -> fmi3Status),
            (fmi3EvaluateDiscreteStates, evaluate_discrete_states, (c: fmi3Instance) -> fmi3Status),
            (fmi3UpdateDiscreteStates, update_discrete_states,
                (c: fmi3Instance, need_update: *mut fmi3Boolean, terminate: *mut fmi3Boolean,
                 nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean,
                 next_defined: *mut fmi3Boolean, next: *mut fmi3Float64) -> fmi3Status),
            (fmi3EnterContinuousTimeMode, enter_continuous_time_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3CompletedIntegratorStep, completed_integrator_step,
                (c: fmi3Instance, no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
                 terminate: *mut fmi3Boolean) -> fmi3Status),
            (fmi3SetTime, set_time, (c: fmi3Instance, t: fmi3Float64) -> fmi3Status),
            (fmi3SetContinuousStates, set_continuous_states,
                (c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status),
            (fmi3GetContinuousStateDerivatives, get_continuous_state_derivatives,
                (c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status),
            (fmi3GetEventIndicators, get_event_indicators,
                (c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status),
            (fmi3GetContinuousStates, get_continuous_states,
                (c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status),
            (fmi3GetNominalsOfContinuousStates, get_nominals_of_continuous_states,
                (c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status),
            (fmi3GetNumberOfEventIndicators, get_number_of_event_indicators,
                (c: fmi3Instance, n: *mut usize) -> fmi3Status),
            (fmi3GetNumberOfContinuousStates, get_number_of_continuous_states,
                (c: fmi3Instance, n: *mut usize) -> fmi3Status),
            (fmi3EnterStepMode, enter_step_mode, (c: fmi3Instance) -> fmi3Status),
            (fmi3GetOutputDerivatives, get_output_derivatives,
                (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, orders: *const fmi3Int32,
                 v: *mut fmi3Float64, nv: usize) -> fmi3Status),
            (fmi3DoStep, do_step,
                (c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_set_prior: fmi3Boolean,
                 event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean,
                 early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64) -> fmi3Status),
            (fmi3ActivateModelPartition, activate_model_partition,
                (c: fmi3Instance, clock: fmi3ValueReference, t: fmi3Float64) -> fmi3Status),
        }
    };
}

/// Expands the list of [`__fmi3_functions!`] in one of its uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_expand {
    // The `#[no_mangle] extern "C"` symbols of a model type, each forwarding to `fmi3::ffi`.
    ([shims $model:ty] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        $(
            /// # Safety
            /// As the FMI 3.0 standard requires of the caller; the arguments are checked by
            /// the export layer's `fmi3::ffi` module.
            #[no_mangle]
            #[allow(clippy::unused_unit, clippy::too_many_arguments)]
            pub unsafe extern "C" fn $c($($a: $t),*) -> $r {
                unsafe { $crate::fmi3::ffi::$f::<$model>($($a),*) }
            }
        )*
    };
    // The table of function pointers, its loader and the list as data.
    ([table] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        /// Every FMI 3.0 function of one FMU.
        #[derive(Clone, Copy)]
        pub struct Fmi3Api {
            $(#[doc = concat!("`", stringify!($c), "`")] pub $f: unsafe extern "C" fn($($t),*) -> $r,)*
        }

        impl Fmi3Api {
            /// The functions found by `lookup` (e.g. dlsym on a loaded FMU
            /// binary), by their C names; the error names a missing one.
            ///
            /// # Safety
            /// Every non-NULL address `lookup` returns must be the FMI 3.0
            /// function of that name, living as long as the table is used.
            pub unsafe fn load(lookup: impl Fn(&CStr) -> *mut c_void) -> Result<Fmi3Api, String> {
                Ok(Fmi3Api {
                    $($f: {
                        let name = concat!(stringify!($c), "\0");
                        let p = lookup(CStr::from_bytes_with_nul(name.as_bytes()).unwrap());
                        if p.is_null() {
                            return Err(format!("symbol {} not found", stringify!($c)));
                        }
                        // SAFETY: per the contract, p is this function.
                        unsafe { std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($t),*) -> $r>(p) }
                    },)*
                })
            }
        }

        /// Every FMI 3.0 function as the list spells it (C name, parameter
        /// types, return type), for the tests against the standard's headers.
        pub const FUNCTIONS: &[CFunction] = &[
            $(CFunction { name: stringify!($c), parameters: &[$(stringify!($t)),*], returns: stringify!($r) },)*
        ];
    };
    // The table of a module's shims (from `export_fmi3!`).
    ([from $($m:ident)::+] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        {
            use $($m)::+ as shims;
            $crate::fmi3::api::Fmi3Api { $($f: shims::$c,)* }
        }
    };
}

/// One function of the list, its types as written there (Rust tokens).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CFunction {
    /// The C name, e.g. `fmi3DoStep`.
    pub name: &'static str,
    /// Each parameter's type, in order, as the list spells it (e.g. `fmi3Float64`).
    pub parameters: &'static [&'static str],
    /// The return type, e.g. `fmi3Status`.
    pub returns: &'static str,
}

__fmi3_functions!(table);

/// The [`Fmi3Api`] of the functions that `export_fmu!` defined in a module,
/// e.g. `fmi_export::fmi3_api!(fmu_plant::__fmi3_exports)`.
#[macro_export]
macro_rules! fmi3_api {
    ($($m:ident)::+) => {
        $crate::__fmi3_functions!(from $($m)::+)
    };
}

#[cfg(test)]
mod tests {
    /// The names the core's messages carry for FMI 3.0 are functions of the list.
    #[test]
    fn fmi3_every_name_of_the_messages_is_a_function_of_the_list() {
        for name in crate::fmi3::names::NAMES.calls() {
            assert!(super::FUNCTIONS.iter().any(|f| f.name == name), "{name} is no FMI 3.0 function");
        }
    }

    #[test]
    fn the_table_of_the_test_model_is_its_symbols() {
        let api = crate::fmi3_api!(crate::test_model::__fmi3_exports);
        // SAFETY: static strings.
        let version = unsafe { std::ffi::CStr::from_ptr((api.get_version)()) };
        assert_eq!(version.to_str().unwrap(), "3.0");
        assert!(std::ptr::fn_addr_eq(
            api.do_step,
            crate::test_model::__fmi3_exports::fmi3DoStep as unsafe extern "C" fn(_, _, _, _, _, _, _, _) -> _
        ));
    }
}
