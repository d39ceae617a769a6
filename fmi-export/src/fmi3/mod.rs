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
//! - messages: the core composes them with the FMI 3.0 names the instance
//!   is given ([`names::NAMES`]), so a master reads fmi3SetFloat64, not fmi2SetReal.
//! - the C API is one list ([`api`]): shims, [`api::Fmi3Api`] and its loader.

pub mod api;
pub mod describe;
pub mod ffi;
pub mod logger;
pub mod names;
pub mod types;

/// Define every FMI 3.0 function (from the one list in [`api`]) as a
/// `#[no_mangle] extern "C"` symbol that forwards to [`ffi`] for the given
/// model type; [`crate::export_fmu!`] calls it, so every FMU's binary also
/// exports the FMI 3.0 API.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case)]
        #[doc(hidden)]
        pub mod __fmi3_exports {
            use super::*;
            use $crate::fmi3::types::*;
            $crate::__fmi3_functions!(shims $model);
        }
    };
}
