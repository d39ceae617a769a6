//! Generic FMI 2.0 export layer: co-simulation and Model Exchange.
//!
//! A model crate implements [`FmuModel`] (its variable table and equations)
//! and calls [`export_fmu!`] once; this crate owns the C API, the call-sequence
//! state machine, status escalation, logging, FMU state and the generated
//! modelDescription.xml. Layering as in the FMI Reference FMUs
//! (`fmi2Functions.c` + `cosimulation.c` generic, `model.c` per model).

pub mod bytes;
pub mod describe;
pub mod ffi;
pub mod fmi3;
mod info;
pub mod instance;
pub mod integrator;
pub mod logging;
pub mod model;
mod model_exchange;
pub mod snapshot;
pub mod state_machine;
pub mod types;
pub mod units;
pub mod variables;

pub use bytes::{DecodeError, StateReader, StateWriter};
pub use info::ModelInfo;
pub use instance::Interface;
pub use model::{CoSimulation, EventUpdate, Experiment, FmuModel, ModelError, ParameterSet, ParameterValue};
pub use variables::{Access, Causality, EnumerationItem, EnumerationType, Initial, Table, Variability, Variable};

#[cfg(test)]
mod ffi_tests;
#[cfg(test)]
mod test_model;

/// Define every FMI 2.0 co-simulation function as a `#[no_mangle] extern "C"`
/// symbol that forwards to [`ffi`] for the given model type, and every FMI
/// 3.0 function ([`export_fmi3!`]). Call once, in the model's cdylib crate.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmi3!($model);
        #[allow(non_snake_case)]
        #[doc(hidden)]
        pub mod __fmi2_exports {
            use super::*;
            use $crate::ffi;
            use $crate::types::*;
            type M = $model;

            /// # Safety
            /// Always safe: returns a static string.
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
                ffi::get_types_platform()
            }
            /// # Safety
            /// Always safe: returns a static string.
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String {
                ffi::get_version()
            }
            /// # Safety
            /// See [`ffi::set_debug_logging`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, cats) }
            }
            /// # Safety
            /// See [`ffi::instantiate`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { ffi::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on) }
            }
            /// # Safety
            /// See [`ffi::free_instance`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::setup_experiment`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_defined: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            /// # Safety
            /// See [`ffi::enter_initialization_mode`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_initialization_mode::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::exit_initialization_mode`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::exit_initialization_mode::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::terminate`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::terminate::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::reset`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::reset::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::get_real`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::get_integer`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::get_integer::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::get_boolean`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::get_boolean::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::get_string`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::get_string::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::set_real`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::set_real::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::set_integer`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::set_integer::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::set_boolean`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::set_boolean::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::set_string`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::set_string::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// See [`ffi::get_fmu_state`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::get_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// See [`ffi::set_fmu_state`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::set_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// See [`ffi::free_fmu_state`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::free_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// See [`ffi::serialized_fmu_state_size`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { ffi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            /// # Safety
            /// See [`ffi::serialize_fmu_state`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { ffi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            /// # Safety
            /// See [`ffi::deserialize_fmu_state`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            /// # Safety
            /// See [`ffi::get_directional_derivative`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _u: *const fmi2ValueReference,
                _nu: usize,
                _z: *const fmi2ValueReference,
                _nz: usize,
                _dv: *const fmi2Real,
                _dz: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_directional_derivative::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::set_real_input_derivatives`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::set_real_input_derivatives::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::get_real_output_derivatives`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real_output_derivatives::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::do_step`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_set_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::do_step::<M>(c, t, h, no_set_prior) }
            }
            /// # Safety
            /// See [`ffi::cancel_step`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::cancel_step::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::get_status_status`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { ffi::get_status_status::<M>(c, k, v) }
            }
            /// # Safety
            /// See [`ffi::get_real_status`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real_status::<M>(c, k, v) }
            }
            /// # Safety
            /// See [`ffi::get_integer_status`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::get_integer_status::<M>(c, k, v) }
            }
            /// # Safety
            /// See [`ffi::get_boolean_status`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::get_boolean_status::<M>(c, k, v) }
            }
            /// # Safety
            /// See [`ffi::get_string_status`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::get_string_status::<M>(c, k, v) }
            }
            /// # Safety
            /// See [`ffi::enter_event_mode`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_event_mode::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::new_discrete_states`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { ffi::new_discrete_states::<M>(c, info) }
            }
            /// # Safety
            /// See [`ffi::enter_continuous_time_mode`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_continuous_time_mode::<M>(c) }
            }
            /// # Safety
            /// See [`ffi::completed_integrator_step`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_set_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::completed_integrator_step::<M>(c, no_set_prior, enter_event_mode, terminate) }
            }
            /// # Safety
            /// See [`ffi::set_time`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { ffi::set_time::<M>(c, t) }
            }
            /// # Safety
            /// See [`ffi::set_continuous_states`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { ffi::set_continuous_states::<M>(c, x, nx) }
            }
            /// # Safety
            /// See [`ffi::get_derivatives`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { ffi::get_derivatives::<M>(c, dx, nx) }
            }
            /// # Safety
            /// See [`ffi::get_event_indicators`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                unsafe { ffi::get_event_indicators::<M>(c, z, ni) }
            }
            /// # Safety
            /// See [`ffi::get_continuous_states`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { ffi::get_continuous_states::<M>(c, x, nx) }
            }
            /// # Safety
            /// See [`ffi::get_nominals_of_continuous_states`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { ffi::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
        }
    };
}
