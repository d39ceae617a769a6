//! The FMI 2.0 C interface as the tests see it: the C types of
//! `fmi2TypesPlatform.h`/`fmi2FunctionTypes.h` (`fmi_export::fmi2::types`: the
//! function table must name exactly the types of the exported functions;
//! they carry no behaviour, and the independent importers check the ABI),
//! the export layer's one list of the C API ([`Fmi2Api`]), and the values of
//! the standard's constants, written here from FMI 2.0.4.

// The C types only; no constants.
pub use fmi_export::fmi2::types::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2ComponentEnvironment,
    fmi2EventInfo, fmi2FMUstate, fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type,
    fmi2ValueReference,
};

pub const FMI2_TRUE: fmi2Boolean = 1;
pub const FMI2_FALSE: fmi2Boolean = 0;
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
pub const FMI2_CO_SIMULATION: fmi2Type = 1;
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// Every FMI 2.0 function of one FMU: the export layer's one list of the C API.
pub use fmi_export::fmi2::api::Fmi2Api;
pub const OK: fmi2Status = 0;
pub const WARNING: fmi2Status = 1;
pub const DISCARD: fmi2Status = 2;
pub const ERROR: fmi2Status = 3;
pub const FATAL: fmi2Status = 4;
