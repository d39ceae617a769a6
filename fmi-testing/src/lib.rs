//! Dev-only test machinery for models built on `fmi-export` (a dev-dependency
//! of the model crates; no FMU contains it).

pub mod dependencies;
pub mod description;
pub mod driver;
pub mod fmi3_driver;
pub mod harness;
pub mod me_driver;
pub mod reference;

/// The [`harness::Fmi2Api`] of the shims `export_fmu!` defined in a module,
/// e.g. `fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)`.
pub use fmi_export::fmi2_api;
