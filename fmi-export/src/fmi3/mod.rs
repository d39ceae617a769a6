//! The FMI 3.0 front-end: the fmi3 C API and the FMI 3.0 modelDescription.xml
//! on the same version-neutral core as FMI 2.0 ([`crate::core::instance::Instance`],
//! the model's variable table, [`crate::core::snapshot`]), so one binary holds the
//! fmi2* and the fmi3* symbols of a model and both descriptions come from one
//! table.
//!
//! What maps onto what (FMI 3.0 standard section 5 / 3):
//! - states: Instantiated, InitializationMode, EventMode, ContinuousTimeMode
//!   and Terminated are the core's; Step Mode is the core's `StepComplete`,
//!   Step Discarded its `StepFailed` (a step that ended where the model asked
//!   to stop). Co-simulation has no Event Mode here: `eventModeUsed` is
//!   refused at instantiation (`hasEventMode = false`), events are handled
//!   inside fmi3DoStep as for FMI 2.0; `earlyReturnAllowed` is accepted and
//!   has no effect (`mightReturnEarlyFromDoStep = false`); no intermediate
//!   update (`providesIntermediateUpdate = false`, the callback is never called).
//! - values: Float64 = Real, Int32 = Integer, Boolean = Boolean, and an
//!   Enumeration is read and written with fmi3Get/SetInt64 (FMI 3.0 section
//!   2.4.7.3); every other type (Float32, Int8...UInt64, String, Binary,
//!   Clock) is an error naming the variable and its type. No variable is an
//!   array: nValues must equal nValueReferences.
//! - fmi3EnterInitializationMode carries fmi2SetupExperiment's arguments and checks.
//! - the FMU state and its serialized form are the FMI 2.0 ones (same
//!   versioned format), so a state saved through one API loads through the other.
//! - messages: the core names the FMI 2.0 functions; the FMI 3.0 logger
//!   ([`crate::core::logging::Logger::fmi3`]) passes every message through
//!   [`translate`], so a master reads fmi3SetFloat64, not fmi2SetReal.

pub mod describe;
pub mod ffi;
pub mod logger;
pub mod names;
pub mod types;

/// Define every FMI 3.0 function as a `#[no_mangle] extern "C"` symbol that
/// forwards to [`ffi`] for the given model type; [`crate::export_fmu!`]
/// calls it, so every FMU's binary also exports the FMI 3.0 API.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::too_many_arguments)]
        #[doc(hidden)]
        pub mod __fmi3_exports {
            use super::*;
            use $crate::fmi3::ffi;
            use $crate::fmi3::types::*;
            use $crate::Interface;
            type M = $model;

            /// Always safe: returns a static string.
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::os::raw::c_char {
                ffi::get_version()
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetDebugLogging: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, cats) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3InstantiateModelExchange: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                unsafe { ffi::instantiate::<M>(Interface::ModelExchange, name, token, logging_on, None, env, log) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3InstantiateCoSimulation: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                _required: *const fmi3ValueReference,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                let options = ffi::CoSimulationOptions {
                    event_mode_used: is_true(event_mode_used),
                    early_return_allowed: is_true(early_return_allowed),
                    n_required_intermediate_variables: n_required,
                };
                unsafe {
                    ffi::instantiate::<M>(Interface::CoSimulation, name, token, logging_on, Some(options), env, log)
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3InstantiateScheduledExecution: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _name: fmi3String,
                _token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3PreemptionCallback,
                _unlock: fmi3PreemptionCallback,
            ) -> fmi3Instance {
                unsafe { ffi::instantiate_scheduled_execution::<M>(env, log) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3FreeInstance: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3EnterInitializationMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                tol_defined: fmi3Boolean,
                tol: fmi3Float64,
                start: fmi3Float64,
                stop_defined: fmi3Boolean,
                stop: fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3ExitInitializationMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::exit_initialization_mode::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3EnterEventMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::enter_event_mode::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3Terminate: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::terminate::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3Reset: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::reset::<M>(c) }
            }

            // Values of the types the table has.
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetFloat64: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_float64::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetFloat64: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::set_float64::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetInt32: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_int32::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetInt32: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::set_int32::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetInt64: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Int64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_int64::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetInt64: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Int64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::set_int64::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetBoolean: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_boolean::<M>(c, vr, nvr, v, nv) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetBoolean: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, v, nv) }
            }

            // Types no variable has: an error naming the variable.
            $crate::__fmi3_no_such_type! {
                fmi3GetFloat32(get, "Float32", fmi3Float32),
                fmi3GetInt8(get, "Int8", fmi3Int8),
                fmi3GetUInt8(get, "UInt8", fmi3UInt8),
                fmi3GetInt16(get, "Int16", fmi3Int16),
                fmi3GetUInt16(get, "UInt16", fmi3UInt16),
                fmi3GetUInt32(get, "UInt32", fmi3UInt32),
                fmi3GetUInt64(get, "UInt64", fmi3UInt64),
                fmi3GetString(get, "String", fmi3String),
                fmi3SetFloat32(set, "Float32", fmi3Float32),
                fmi3SetInt8(set, "Int8", fmi3Int8),
                fmi3SetUInt8(set, "UInt8", fmi3UInt8),
                fmi3SetInt16(set, "Int16", fmi3Int16),
                fmi3SetUInt16(set, "UInt16", fmi3UInt16),
                fmi3SetUInt32(set, "UInt32", fmi3UInt32),
                fmi3SetUInt64(set, "UInt64", fmi3UInt64),
                fmi3SetString(set, "String", fmi3String),
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetBinary: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                _v: *mut fmi3Binary,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetBinary", false, "Binary", vr, nvr, Some(nv)) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetBinary: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                _v: *const fmi3Binary,
                nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetBinary", true, "Binary", vr, nvr, Some(nv)) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetClock: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3Clock,
            ) -> fmi3Status {
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetClock", false, "Clock", vr, nvr, None) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetClock: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3Clock,
            ) -> fmi3Status {
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetClock", true, "Clock", vr, nvr, None) }
            }

            // FMU state.
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetFMUState: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { ffi::get_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetFMUState: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                unsafe { ffi::set_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3FreeFMUState: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { ffi::free_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SerializedFMUStateSize: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                unsafe { ffi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SerializeFMUState: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                bytes: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                unsafe { ffi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3DeserializeFMUState: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                bytes: *const fmi3Byte,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }

            // Co-Simulation.
            /// # Safety
            /// The FMI 3.0 contract of fmi3EnterStepMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::enter_step_mode::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3DoStep: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                no_set_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    ffi::do_step::<M>(
                        c,
                        t,
                        h,
                        no_set_prior,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    )
                }
            }

            // Model Exchange.
            /// # Safety
            /// The FMI 3.0 contract of fmi3EnterContinuousTimeMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                unsafe { ffi::enter_continuous_time_mode::<M>(c) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3CompletedIntegratorStep: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                no_set_prior: fmi3Boolean,
                enter_event_mode: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
            ) -> fmi3Status {
                unsafe { ffi::completed_integrator_step::<M>(c, no_set_prior, enter_event_mode, terminate_simulation) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetTime: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                unsafe { ffi::set_time::<M>(c, t) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetContinuousStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                x: *const fmi3Float64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { ffi::set_continuous_states::<M>(c, x, nx) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetContinuousStateDerivatives: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                dx: *mut fmi3Float64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_continuous_state_derivatives::<M>(c, dx, nx) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetEventIndicators: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                z: *mut fmi3Float64,
                nz: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_event_indicators::<M>(c, z, nz) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetContinuousStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                x: *mut fmi3Float64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_continuous_states::<M>(c, x, nx) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetNominalsOfContinuousStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                x: *mut fmi3Float64,
                nx: usize,
            ) -> fmi3Status {
                unsafe { ffi::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetNumberOfEventIndicators: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe {
                    ffi::get_number::<M>(
                        c,
                        "fmi3GetNumberOfEventIndicators",
                        n,
                        <M as $crate::FmuModel>::EVENT_INDICATORS,
                    )
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetNumberOfContinuousStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe {
                    ffi::get_number::<M>(
                        c,
                        "fmi3GetNumberOfContinuousStates",
                        n,
                        <M as $crate::FmuModel>::CONTINUOUS_STATES,
                    )
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3UpdateDiscreteStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                need_update: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean,
                values_changed: *mut fmi3Boolean,
                next_defined: *mut fmi3Boolean,
                next: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    ffi::update_discrete_states::<M>(
                        c,
                        need_update,
                        terminate,
                        nominals_changed,
                        values_changed,
                        next_defined,
                        next,
                    )
                }
            }

            // Capabilities the modelDescription does not declare.
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetNumberOfVariableDependencies: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                _vr: fmi3ValueReference,
                _n: *mut usize,
            ) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi3GetNumberOfVariableDependencies",
                        "providesPerElementDependencies is false; see ModelStructure",
                    )
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetVariableDependencies: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi3GetVariableDependencies",
                        "providesPerElementDependencies is false; see ModelStructure",
                    )
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetDirectionalDerivative: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(c, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false")
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetAdjointDerivative: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3EnterConfigurationMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(c, "fmi3EnterConfigurationMode", "the model has no structural parameters")
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3ExitConfigurationMode: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(c, "fmi3ExitConfigurationMode", "the model has no structural parameters")
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetIntervalDecimal: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetIntervalDecimal", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetIntervalFraction: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetIntervalFraction", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetShiftDecimal: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetShiftDecimal", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetShiftFraction: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetShiftFraction", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetIntervalDecimal: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3SetIntervalDecimal", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetIntervalFraction: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3SetIntervalFraction", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetShiftDecimal: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3SetShiftDecimal", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3SetShiftFraction: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3SetShiftFraction", "the model has no clocks") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3EvaluateDiscreteStates: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                unsafe {
                    ffi::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false")
                }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3GetOutputDerivatives: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _n: usize,
                _orders: *const fmi3Int32,
                _v: *mut fmi3Float64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0") }
            }
            /// # Safety
            /// The FMI 3.0 contract of fmi3ActivateModelPartition: an instance from this FMU (or NULL), pointers
            /// valid for their counts; see the function it forwards to in [`ffi`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _t: fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi::unsupported::<M>(c, "fmi3ActivateModelPartition", "no Scheduled Execution") }
            }
        }
    };
}

/// The getters and setters of the FMI 3.0 types that no variable has.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_such_type {
    ($($name:ident($dir:ident, $what:literal, $t:ty)),* $(,)?) => {
        $( $crate::__fmi3_no_such_type!(@one $name, $dir, $what, $t); )*
    };
    (@one $name:ident, get, $what:literal, $t:ty) => {
        /// # Safety
        /// The FMI 3.0 contract: an instance from this FMU, pointers valid for their counts.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _v: *mut $t,
            nv: usize,
        ) -> fmi3Status {
            unsafe { ffi::no_such_type::<M>(c, stringify!($name), false, $what, vr, nvr, Some(nv)) }
        }
    };
    (@one $name:ident, set, $what:literal, $t:ty) => {
        /// # Safety
        /// The FMI 3.0 contract: an instance from this FMU, pointers valid for their counts.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _v: *const $t,
            nv: usize,
        ) -> fmi3Status {
            unsafe { ffi::no_such_type::<M>(c, stringify!($name), true, $what, vr, nvr, Some(nv)) }
        }
    };
}
