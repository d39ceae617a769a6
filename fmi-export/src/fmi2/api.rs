//! The FMI 2.0 C API, listed once: every function with its C name, its
//! name in [`crate::fmi2::ffi`] and its C signature. From this one list come the
//! `#[no_mangle]` shims of [`export_fmu!`](crate::export_fmu), the table of
//! function pointers [`Fmi2Api`] that tests and benchmarks drive an FMU
//! through (built from a crate's shims with [`fmi2_api!`](crate::fmi2_api)
//! or from a loaded library with [`Fmi2Api::load`]).

#![allow(clippy::missing_safety_doc)]

use crate::fmi2::types::*;
use std::ffi::{c_void, CStr};

/// Calls `$crate::__fmi2_expand!([$mode ...] list)` with the list of every
/// FMI 2.0 function (co-simulation, then Model Exchange).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_functions {
    ($($mode:tt)*) => {
        $crate::__fmi2_expand! { [$($mode)*]
            (fmi2GetTypesPlatform, get_types_platform, () -> fmi2String),
            (fmi2GetVersion, get_version, () -> fmi2String),
            (fmi2SetDebugLogging, set_debug_logging,
                (c: fmi2Component, on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status),
            (fmi2Instantiate, instantiate,
                (name: fmi2String, kind: fmi2Type, guid: fmi2String, resources: fmi2String,
                 functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean)
                -> fmi2Component),
            (fmi2FreeInstance, free_instance, (c: fmi2Component) -> ()),
            (fmi2SetupExperiment, setup_experiment,
                (c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real, start: fmi2Real,
                 stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status),
            (fmi2EnterInitializationMode, enter_initialization_mode, (c: fmi2Component) -> fmi2Status),
            (fmi2ExitInitializationMode, exit_initialization_mode, (c: fmi2Component) -> fmi2Status),
            (fmi2Terminate, terminate, (c: fmi2Component) -> fmi2Status),
            (fmi2Reset, reset, (c: fmi2Component) -> fmi2Status),
            (fmi2GetReal, get_real,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status),
            (fmi2GetInteger, get_integer,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status),
            (fmi2GetBoolean, get_boolean,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status),
            (fmi2GetString, get_string,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status),
            (fmi2SetReal, set_real,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status),
            (fmi2SetInteger, set_integer,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status),
            (fmi2SetBoolean, set_boolean,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status),
            (fmi2SetString, set_string,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status),
            (fmi2GetFMUstate, get_fmu_state, (c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status),
            (fmi2SetFMUstate, set_fmu_state, (c: fmi2Component, s: fmi2FMUstate) -> fmi2Status),
            (fmi2FreeFMUstate, free_fmu_state, (c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status),
            (fmi2SerializedFMUstateSize, serialized_fmu_state_size,
                (c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status),
            (fmi2SerializeFMUstate, serialize_fmu_state,
                (c: fmi2Component, s: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status),
            (fmi2DeSerializeFMUstate, deserialize_fmu_state,
                (c: fmi2Component, bytes: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status),
            (fmi2GetDirectionalDerivative, get_directional_derivative,
                (c: fmi2Component, u: *const fmi2ValueReference, nu: usize, z: *const fmi2ValueReference,
                 nz: usize, dv: *const fmi2Real, dz: *mut fmi2Real) -> fmi2Status),
            (fmi2SetRealInputDerivatives, set_real_input_derivatives,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer,
                 v: *const fmi2Real) -> fmi2Status),
            (fmi2GetRealOutputDerivatives, get_real_output_derivatives,
                (c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer,
                 v: *mut fmi2Real) -> fmi2Status),
            (fmi2DoStep, do_step, (c: fmi2Component, t: fmi2Real, h: fmi2Real, no_set_prior: fmi2Boolean) -> fmi2Status),
            (fmi2CancelStep, cancel_step, (c: fmi2Component) -> fmi2Status),
            (fmi2GetStatus, get_status, (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status),
            (fmi2GetRealStatus, get_real_status, (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status),
            (fmi2GetIntegerStatus, get_integer_status,
                (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status),
            (fmi2GetBooleanStatus, get_boolean_status,
                (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status),
            (fmi2GetStringStatus, get_string_status,
                (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status),
            (fmi2EnterEventMode, enter_event_mode, (c: fmi2Component) -> fmi2Status),
            (fmi2NewDiscreteStates, new_discrete_states, (c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status),
            (fmi2EnterContinuousTimeMode, enter_continuous_time_mode, (c: fmi2Component) -> fmi2Status),
            (fmi2CompletedIntegratorStep, completed_integrator_step,
                (c: fmi2Component, no_set_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean,
                 terminate: *mut fmi2Boolean) -> fmi2Status),
            (fmi2SetTime, set_time, (c: fmi2Component, t: fmi2Real) -> fmi2Status),
            (fmi2SetContinuousStates, set_continuous_states, (c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status),
            (fmi2GetDerivatives, get_derivatives, (c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status),
            (fmi2GetEventIndicators, get_event_indicators, (c: fmi2Component, z: *mut fmi2Real, ni: usize) -> fmi2Status),
            (fmi2GetContinuousStates, get_continuous_states, (c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status),
            (fmi2GetNominalsOfContinuousStates, get_nominals_of_continuous_states,
                (c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status),
        }
    };
}

/// Expands the list of [`__fmi2_functions!`] in one of its uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_expand {
    // The `#[no_mangle] extern "C"` symbols of a model type, each forwarding to `ffi`.
    ([shims $model:ty] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        $(
            /// # Safety
            /// As the FMI 2.0 standard requires of the caller; the arguments are checked by
            /// the export layer's `ffi` module.
            #[no_mangle]
            #[allow(clippy::unused_unit)]
            pub unsafe extern "C" fn $c($($a: $t),*) -> $r {
                unsafe { $crate::fmi2::ffi::$f::<$model>($($a),*) }
            }
        )*
    };
    // The table of function pointers.
    ([table] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        /// Every FMI 2.0 function of one FMU (co-simulation and Model Exchange).
        #[derive(Clone, Copy)]
        pub struct Fmi2Api {
            $(#[doc = concat!("`", stringify!($c), "`")] pub $f: unsafe extern "C" fn($($t),*) -> $r,)*
        }

        impl Fmi2Api {
            /// The functions found by `lookup` (e.g. dlsym on a loaded FMU
            /// binary), by their C names; the error names a missing one.
            ///
            /// # Safety
            /// Every non-NULL address `lookup` returns must be the FMI 2.0
            /// function of that name, living as long as the table is used.
            pub unsafe fn load(lookup: impl Fn(&CStr) -> *mut c_void) -> Result<Fmi2Api, String> {
                Ok(Fmi2Api {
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

        /// The C names of every FMI 2.0 function.
        pub const FUNCTION_NAMES: &[&str] = &[$(stringify!($c)),*];
    };
    // The table of a module's shims (from `export_fmu!`).
    ([from $($m:ident)::+] $(($c:ident, $f:ident, ($($a:ident : $t:ty),* $(,)?) -> $r:ty)),* $(,)?) => {
        {
            use $($m)::+ as shims;
            $crate::fmi2::api::Fmi2Api { $($f: shims::$c,)* }
        }
    };
}

__fmi2_functions!(table);

/// The [`Fmi2Api`] of the functions that `export_fmu!` defined in a module,
/// e.g. `fmi_export::fmi2_api!(fmu_plant::__fmi2_exports)`.
#[macro_export]
macro_rules! fmi2_api {
    ($($m:ident)::+) => {
        $crate::__fmi2_functions!(from $($m)::+)
    };
}

#[cfg(test)]
mod tests {
    /// The function types of the standard's fmi2Functions.h (2.0.4), copied here by hand.
    const STANDARD: &str = "fmi2CancelStep fmi2CompletedIntegratorStep fmi2DeSerializeFMUstate fmi2DoStep \
        fmi2EnterContinuousTimeMode fmi2EnterEventMode fmi2EnterInitializationMode fmi2ExitInitializationMode \
        fmi2FreeFMUstate fmi2FreeInstance fmi2GetBooleanStatus fmi2GetBoolean fmi2GetContinuousStates \
        fmi2GetDerivatives fmi2GetDirectionalDerivative fmi2GetEventIndicators fmi2GetFMUstate fmi2GetIntegerStatus \
        fmi2GetInteger fmi2GetNominalsOfContinuousStates fmi2GetRealOutputDerivatives fmi2GetRealStatus fmi2GetReal \
        fmi2GetStatus fmi2GetStringStatus fmi2GetString fmi2GetTypesPlatform fmi2GetVersion fmi2Instantiate \
        fmi2NewDiscreteStates fmi2Reset fmi2SerializeFMUstate fmi2SerializedFMUstateSize fmi2SetBoolean \
        fmi2SetContinuousStates fmi2SetDebugLogging fmi2SetFMUstate fmi2SetInteger fmi2SetRealInputDerivatives \
        fmi2SetReal fmi2SetString fmi2SetTime fmi2SetupExperiment fmi2Terminate";

    #[test]
    fn the_list_is_the_standards_api() {
        let mut ours: Vec<&str> = super::FUNCTION_NAMES.to_vec();
        let mut standard: Vec<&str> = STANDARD.split_whitespace().collect();
        ours.sort_unstable();
        standard.sort_unstable();
        assert_eq!(ours, standard);
    }

    /// The names the core's messages carry for FMI 2.0 are functions of the list.
    #[test]
    fn every_name_of_the_messages_is_a_function_of_the_list() {
        for name in crate::fmi2::NAMES.calls() {
            assert!(super::FUNCTION_NAMES.contains(&name), "{name} is no FMI 2.0 function");
        }
    }

    #[test]
    fn the_table_of_the_test_model_is_its_symbols() {
        let api = crate::fmi2_api!(crate::test_model::__fmi2_exports);
        // SAFETY: static strings.
        let version = unsafe { std::ffi::CStr::from_ptr((api.get_version)()) };
        assert_eq!(version.to_str().unwrap(), "2.0");
        assert!(std::ptr::fn_addr_eq(
            api.do_step,
            crate::test_model::__fmi2_exports::fmi2DoStep as unsafe extern "C" fn(_, _, _, _) -> _
        ));
    }
}
