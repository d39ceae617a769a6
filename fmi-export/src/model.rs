//! What a model supplies to the export layer: its variables and its equations.

use crate::bytes::DecodeError;
use crate::bytes::{StateReader, StateWriter};
use crate::variables::Variable;

/// A failure of the model's own computation or validation, reported to the
/// master as fmi2Error with this message.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

/// A named set of parameter values shipped with the FMU (as JSON in
/// `resources/parameter-sets/NAME.json`, loadable as fmpy `start_values`).
pub struct ParameterSet {
    pub name: &'static str,
    pub description: &'static str,
    pub values: Vec<(&'static str, ParameterValue)>,
}

/// A value in a parameter set, of the variable's FMI type: written as a JSON
/// number (Real), integer (Integer, Enumeration) or true/false (Boolean).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParameterValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl From<f64> for ParameterValue {
    fn from(x: f64) -> Self {
        ParameterValue::Real(x)
    }
}

impl From<i32> for ParameterValue {
    fn from(x: i32) -> Self {
        ParameterValue::Integer(x)
    }
}

impl From<bool> for ParameterValue {
    fn from(x: bool) -> Self {
        ParameterValue::Boolean(x)
    }
}

/// The default experiment a tool proposes.
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A co-simulation model. The export layer owns the C API, the call sequence,
/// logging and FMU state; the model owns values and equations.
pub trait FmuModel: Default + Clone + Send + 'static {
    /// modelIdentifier: the name of the shared library and of the .fmu.
    const MODEL_IDENTIFIER: &'static str;
    const MODEL_NAME: &'static str;
    const DESCRIPTION: &'static str;
    /// An HTML fragment for documentation/index.html (model equations, caveats).
    const DOCUMENTATION_HTML: &'static str = "";

    /// The variable table: the one place the model declares its variables.
    fn variable_table() -> Vec<Variable<Self>>;

    /// The table and what is derived from it, built once: implement with
    /// `fmi_export::model_info!(Type);`.
    fn info() -> &'static crate::ModelInfo<Self>;

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.01 }
    }

    fn parameter_sets() -> Vec<ParameterSet> {
        Vec::new()
    }

    /// Recompute the initial unknowns from the knowns (called on entering
    /// Initialization Mode and after every set in it).
    fn update_initial_unknowns(&mut self) {}

    /// Recompute outputs that depend directly on inputs or states (called
    /// after every set and on entering and leaving Initialization Mode;
    /// `do_step` leaves them current itself), so getters only read.
    fn update_outputs(&mut self) {}

    /// fmi2ExitInitializationMode: validate the parameters and fix the
    /// initial state. An error leaves the instance in the error state.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError>;

    /// Advance from `t` by `h > 0` with the inputs held, leaving the outputs
    /// current. On error the model's state must be left as it was.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError>;

    /// Write the internal state: what, beyond the settable variables, is
    /// needed to continue bit for bit (states, estimates, filters, modes).
    /// The export layer saves every variable of the table that has a setter
    /// (parameters, inputs) itself; values the outputs are computed from need
    /// not be saved if `load_state` recomputes them.
    fn save_state(&self, out: &mut StateWriter);

    /// Read what `save_state` wrote, into `self`: a clone of the current
    /// model into which the export layer has already written the saved
    /// settable variables, each checked as fmi2SetXXX would (so the internal
    /// state may be checked against them); on error the caller discards it.
    /// Reject internal states the model could never have reached (NaN,
    /// infinite, out of their range), and leave the outputs current.
    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError>;
}
