//! Benchmark support: load an FMU's shared library and call its FMI 2.0 C API
//! (the native harness), and the measurement helpers shared with the
//! bare-Rust benchmarks of the model crates.

pub mod bare;
pub mod harness;
pub mod measure;
