//! Dev-only test machinery for models built on `fmi-export` (a dev-dependency
//! of the model crates; no FMU contains it).

pub mod dependencies;
pub mod description;
pub mod driver;
pub mod harness;
pub mod reference;
