//! The version-neutral core: what a model is (its interface and variable
//! table), what an instance does with it (values, lifecycle, call
//! sequences, status escalation, lazy outputs, integration, FMU state) and
//! where messages go. It names no FMI version: the front-ends
//! ([`crate::fmi2`], [`crate::fmi3`]) hand it their call names
//! ([`names::Names`]) and log sink ([`logging::LogSink`]) and turn its
//! answers into their C types.

pub mod bytes;
pub mod info;
pub mod instance;
pub mod integrator;
pub mod logging;
pub mod model;
mod model_exchange;
pub mod names;
mod recent_set;
pub mod snapshot;
pub mod staleness;
pub mod state_machine;
pub mod status;
pub mod table;
pub mod units;
pub mod variables;
