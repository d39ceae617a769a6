//! The FMI 3.0 C API of one FMU as a table of function pointers, built from
//! a model crate's `export_fmu!` symbols.

// Test code: instances and FMU states are opaque handles.
#![allow(clippy::type_complexity)]

use fmi_export::fmi3::types::*;

type I = fmi3Instance;
type Vr = *const fmi3ValueReference;

/// The FMI 3.0 functions the driver calls (fmi3Functions.h of FMI 3.0),
/// built from a model crate's `export_fmu!` symbols with [`fmi3_api!`](crate::fmi3_api).
pub struct Fmi3Api {
    pub instantiate_model_exchange: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3InstanceEnvironment,
        fmi3LogMessageCallback,
    ) -> I,
    pub instantiate_co_simulation: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        Vr,
        usize,
        fmi3InstanceEnvironment,
        fmi3LogMessageCallback,
        fmi3IntermediateUpdateCallback,
    ) -> I,
    pub free_instance: unsafe extern "C" fn(I),
    pub set_debug_logging: unsafe extern "C" fn(I, fmi3Boolean, usize, *const fmi3String) -> fmi3Status,
    pub enter_initialization_mode: unsafe extern "C" fn(I, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status,
    pub exit_initialization_mode: unsafe extern "C" fn(I) -> fmi3Status,
    pub enter_event_mode: unsafe extern "C" fn(I) -> fmi3Status,
    pub terminate: unsafe extern "C" fn(I) -> fmi3Status,
    pub reset: unsafe extern "C" fn(I) -> fmi3Status,
    pub get_float64: unsafe extern "C" fn(I, Vr, usize, *mut f64, usize) -> fmi3Status,
    pub set_float64: unsafe extern "C" fn(I, Vr, usize, *const f64, usize) -> fmi3Status,
    pub get_int32: unsafe extern "C" fn(I, Vr, usize, *mut i32, usize) -> fmi3Status,
    pub set_int32: unsafe extern "C" fn(I, Vr, usize, *const i32, usize) -> fmi3Status,
    pub get_int64: unsafe extern "C" fn(I, Vr, usize, *mut i64, usize) -> fmi3Status,
    pub set_int64: unsafe extern "C" fn(I, Vr, usize, *const i64, usize) -> fmi3Status,
    pub get_boolean: unsafe extern "C" fn(I, Vr, usize, *mut fmi3Boolean, usize) -> fmi3Status,
    pub set_boolean: unsafe extern "C" fn(I, Vr, usize, *const fmi3Boolean, usize) -> fmi3Status,
    pub get_fmu_state: unsafe extern "C" fn(I, *mut fmi3FMUState) -> fmi3Status,
    pub set_fmu_state: unsafe extern "C" fn(I, fmi3FMUState) -> fmi3Status,
    pub free_fmu_state: unsafe extern "C" fn(I, *mut fmi3FMUState) -> fmi3Status,
    pub serialized_fmu_state_size: unsafe extern "C" fn(I, fmi3FMUState, *mut usize) -> fmi3Status,
    pub serialize_fmu_state: unsafe extern "C" fn(I, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status,
    pub deserialize_fmu_state: unsafe extern "C" fn(I, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status,
    pub enter_configuration_mode: unsafe extern "C" fn(I) -> fmi3Status,
    pub enter_step_mode: unsafe extern "C" fn(I) -> fmi3Status,
    pub do_step: unsafe extern "C" fn(
        I,
        f64,
        f64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut f64,
    ) -> fmi3Status,
    pub enter_continuous_time_mode: unsafe extern "C" fn(I) -> fmi3Status,
    pub completed_integrator_step:
        unsafe extern "C" fn(I, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean) -> fmi3Status,
    pub set_time: unsafe extern "C" fn(I, f64) -> fmi3Status,
    pub set_continuous_states: unsafe extern "C" fn(I, *const f64, usize) -> fmi3Status,
    pub get_continuous_state_derivatives: unsafe extern "C" fn(I, *mut f64, usize) -> fmi3Status,
    pub get_event_indicators: unsafe extern "C" fn(I, *mut f64, usize) -> fmi3Status,
    pub get_continuous_states: unsafe extern "C" fn(I, *mut f64, usize) -> fmi3Status,
    pub get_nominals_of_continuous_states: unsafe extern "C" fn(I, *mut f64, usize) -> fmi3Status,
    pub get_number_of_continuous_states: unsafe extern "C" fn(I, *mut usize) -> fmi3Status,
    pub get_number_of_event_indicators: unsafe extern "C" fn(I, *mut usize) -> fmi3Status,
    pub update_discrete_states: unsafe extern "C" fn(
        I,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut f64,
    ) -> fmi3Status,
}

/// The [`Fmi3Api`] of the FMI 3.0 symbols `export_fmu!` defined in a module,
/// e.g. `fmi_testing::fmi3_api!(fmu_plant::__fmi3_exports)`.
#[macro_export]
macro_rules! fmi3_api {
    ($($m:ident)::+) => {
        $crate::fmi3_driver::Fmi3Api {
            instantiate_model_exchange: $($m)::+::fmi3InstantiateModelExchange,
            instantiate_co_simulation: $($m)::+::fmi3InstantiateCoSimulation,
            free_instance: $($m)::+::fmi3FreeInstance,
            set_debug_logging: $($m)::+::fmi3SetDebugLogging,
            enter_initialization_mode: $($m)::+::fmi3EnterInitializationMode,
            exit_initialization_mode: $($m)::+::fmi3ExitInitializationMode,
            enter_event_mode: $($m)::+::fmi3EnterEventMode,
            terminate: $($m)::+::fmi3Terminate,
            reset: $($m)::+::fmi3Reset,
            get_float64: $($m)::+::fmi3GetFloat64,
            set_float64: $($m)::+::fmi3SetFloat64,
            get_int32: $($m)::+::fmi3GetInt32,
            set_int32: $($m)::+::fmi3SetInt32,
            get_int64: $($m)::+::fmi3GetInt64,
            set_int64: $($m)::+::fmi3SetInt64,
            get_boolean: $($m)::+::fmi3GetBoolean,
            set_boolean: $($m)::+::fmi3SetBoolean,
            get_fmu_state: $($m)::+::fmi3GetFMUState,
            set_fmu_state: $($m)::+::fmi3SetFMUState,
            free_fmu_state: $($m)::+::fmi3FreeFMUState,
            serialized_fmu_state_size: $($m)::+::fmi3SerializedFMUStateSize,
            serialize_fmu_state: $($m)::+::fmi3SerializeFMUState,
            deserialize_fmu_state: $($m)::+::fmi3DeserializeFMUState,
            enter_configuration_mode: $($m)::+::fmi3EnterConfigurationMode,
            enter_step_mode: $($m)::+::fmi3EnterStepMode,
            do_step: $($m)::+::fmi3DoStep,
            enter_continuous_time_mode: $($m)::+::fmi3EnterContinuousTimeMode,
            completed_integrator_step: $($m)::+::fmi3CompletedIntegratorStep,
            set_time: $($m)::+::fmi3SetTime,
            set_continuous_states: $($m)::+::fmi3SetContinuousStates,
            get_continuous_state_derivatives: $($m)::+::fmi3GetContinuousStateDerivatives,
            get_event_indicators: $($m)::+::fmi3GetEventIndicators,
            get_continuous_states: $($m)::+::fmi3GetContinuousStates,
            get_nominals_of_continuous_states: $($m)::+::fmi3GetNominalsOfContinuousStates,
            get_number_of_continuous_states: $($m)::+::fmi3GetNumberOfContinuousStates,
            get_number_of_event_indicators: $($m)::+::fmi3GetNumberOfEventIndicators,
            update_discrete_states: $($m)::+::fmi3UpdateDiscreteStates,
        }
    };
}
