//! Generic FMI export layer: a Rust model becomes an FMI 2.0 and FMI 3.0
//! FMU, co-simulation and (for continuous models) Model Exchange.
//!
//! A model crate implements [`FmuModel`] (its variable table and equations)
//! and calls [`export_fmu!`] once. Three parts, dependencies pointing one
//! way, as in the FMI Reference FMUs (`model.h` + `cosimulation.c` generic,
//! `fmi2Functions.c` / `fmi3Functions.c` thin fronts, `model.c` per model):
//!
//! ```text
//!   fmi2/ (C types, API list, shims,     fmi3/ (C types, shims,
//!          modelDescription 2.0)                modelDescription 3.0)
//!            |        \                    /        |
//!            |         shim (pointer checks, panics, FMU-state calls)
//!            |                  |                   |
//!            +----------> core/ (model, variable table, instance,
//!                                lifecycle, state machine, integrators,
//!                                snapshot, status, logging sink)
//! ```
//!
//! [`files`] writes what both versions' archives share (documentation,
//! parameter sets); [`describe`] gives a model's files of either version, and
//! its C function `fmu_export_describe` (exported by [`export_fmu!`]) is how
//! `cargo fmu` reads them from a built library.
//! Nothing in [`core`] imports a front-end.

pub mod core;
pub mod describe;
pub mod description;
pub mod files;
pub mod fmi2;
pub mod fmi3;
pub mod shim;

pub use crate::core::bytes::{DecodeError, StateReader, StateWriter};
pub use crate::core::info::ModelInfo;
pub use crate::core::instance::Interface;
pub use crate::core::model::{
    CoSimulation, EventUpdate, Experiment, FmuModel, ModelError, ParameterSet, ParameterValue, StepOutputs,
};
pub use crate::core::status::Status;
pub use crate::core::variables::{
    Access, Causality, EnumerationItem, EnumerationType, Field, Initial, Table, Variability, Variable,
};

#[cfg(test)]
mod test_model;

/// A row's accessor of a model field, named once: `field!(cascade.k_p)` is
/// the [`Field`] with getter `|m| m.cascade.k_p` and setter
/// `|m, v| m.cascade.k_p = v` (the row's method fixes the model type).
#[macro_export]
macro_rules! field {
    ($($path:tt)+) => {
        $crate::Field { get: |m| m.$($path)+, set: |m, v| m.$($path)+ = v }
    };
}

/// Implements `FmuModel::info` for a concrete model type, caching its
/// [`ModelInfo`] in a per-type static (immutable once built); the GUID is
/// the FMI 2.0 description's hash, which both front-ends check.
#[macro_export]
macro_rules! model_info {
    ($ty:ty) => {
        fn info() -> &'static $crate::ModelInfo<$ty> {
            static INFO: ::std::sync::OnceLock<$crate::ModelInfo<$ty>> = ::std::sync::OnceLock::new();
            INFO.get_or_init(|| {
                $crate::ModelInfo::build(
                    <$ty as $crate::FmuModel>::variable_table(),
                    $crate::fmi2::describe::guid_and_xml::<$ty>,
                )
            })
        }
    };
}

/// Define every FMI 2.0 function (co-simulation and Model Exchange, from the
/// one list in [`fmi2::api`]) as a `#[no_mangle] extern "C"` symbol that
/// forwards to [`fmi2::ffi`] for the given model type, and every FMI 3.0
/// function ([`export_fmi3!`]), and the describe function
/// `fmu_export_describe` ([`describe::DESCRIBE_SYMBOL`]) through which
/// `cargo fmu` takes the FMU's files from the built library. Call once, in
/// the model's cdylib crate.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmi3!($model);
        #[doc(hidden)]
        pub mod __fmu_export_describe {
            use super::*;
            /// Writes the FMU's files of FMI `fmi_version` into `dir`
            /// (`fmi_export::describe::DESCRIBE_SYMBOL`).
            ///
            /// # Safety
            /// `dir`: NULL or a NUL-terminated string; `message`: NULL or
            /// `capacity` writable bytes.
            #[no_mangle]
            pub unsafe extern "C" fn fmu_export_describe(
                fmi_version: ::std::ffi::c_int,
                dir: *const ::std::ffi::c_char,
                message: *mut ::std::ffi::c_char,
                capacity: usize,
            ) -> ::std::ffi::c_int {
                // SAFETY: the caller's contract is describe_c's.
                unsafe { $crate::describe::describe_c::<$model>(fmi_version, dir, message, capacity) }
            }
        }
        #[allow(non_snake_case)]
        #[doc(hidden)]
        pub mod __fmi2_exports {
            use super::*;
            use $crate::fmi2::types::*;
            $crate::__fmi2_functions!(shims $model);
        }
    };
}
