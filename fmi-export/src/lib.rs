//! Generic FMI 2.0 export layer: co-simulation and Model Exchange.
//!
//! A model crate implements [`FmuModel`] (its variable table and equations)
//! and calls [`export_fmu!`] once; this crate owns the C API, the call-sequence
//! state machine, status escalation, logging, FMU state and the generated
//! modelDescription.xml. Layering as in the FMI Reference FMUs
//! (`fmi2Functions.c` + `cosimulation.c` generic, `model.c` per model).

pub mod api;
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
mod recent_set;
pub mod snapshot;
pub mod staleness;
pub mod state_machine;
pub mod types;
pub mod units;
pub mod variables;

pub use bytes::{DecodeError, StateReader, StateWriter};
pub use info::ModelInfo;
pub use instance::Interface;
pub use model::{
    CoSimulation, EventUpdate, Experiment, FmuModel, ModelError, ParameterSet, ParameterValue, StepOutputs,
};
pub use variables::{Access, Causality, EnumerationItem, EnumerationType, Initial, Table, Variability, Variable};

#[cfg(test)]
mod ffi_tests;
#[cfg(test)]
mod test_model;

/// Define every FMI 2.0 function (co-simulation and Model Exchange, from the
/// one list in [`api`]) as a `#[no_mangle] extern "C"` symbol that forwards to
/// [`ffi`] for the given model type, and every FMI 3.0 function
/// ([`export_fmi3!`]). Call once, in the model's cdylib crate.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmi3!($model);
        #[allow(non_snake_case)]
        #[doc(hidden)]
        pub mod __fmi2_exports {
            use super::*;
            use $crate::types::*;
            $crate::__fmi2_functions!(shims $model);
        }
    };
}
