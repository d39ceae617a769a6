//! Dev-only test machinery for models built on `fmi-export` (a dev-dependency
//! of the model crates; no FMU contains it).
//!
//! One framework for every interface: the description reader of both FMI
//! versions ([`description`]), what a test knows about an FMU and the value
//! generation ([`profile`]), the master's log ([`log`]), the exact leak
//! checks ([`memory`]), the random operations and their runner ([`runner`]),
//! the coverage of a run ([`coverage`]), the serialized state ([`serial`]).
//! On it, one driver per interface, each checked against its standard's
//! state tables written as independent data: FMI 2.0 co-simulation
//! ([`driver`]) and Model Exchange ([`me_driver`]) against [`reference`](mod@reference),
//! FMI 3.0 co-simulation and Model Exchange ([`fmi3_driver`]) against
//! [`fmi3_reference`]. [`harness`] has the straight-line FMI 2.0 tests
//! (sweeps, threads, memory); [`dependencies`] checks declared ModelStructure
//! dependencies.

pub mod coverage;
pub mod dependencies;
pub mod description;
pub mod driver;
pub mod expect;
pub mod fmi2;
pub mod fmi3_driver;
pub mod fmi3_reference;
pub mod harness;
pub mod log;
pub mod me_driver;
pub mod memory;
pub mod profile;
pub mod reference;
pub mod runner;
pub mod serial;

/// The [`fmi2::Fmi2Api`] of the shims `export_fmu!` defined in a module,
/// e.g. `fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)`.
pub use fmi_export::fmi2_api;
