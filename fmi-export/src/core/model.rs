//! What a model supplies to the export layer: its variables and its equations.

use crate::core::bytes::DecodeError;
use crate::core::bytes::{StateReader, StateWriter};
use crate::core::variables::Variable;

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

/// How fmi2DoStep advances a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoSimulation {
    /// The model's own [`FmuModel::do_step`] (a sampled, discrete-time model).
    ModelStep,
    /// The layer integrates the model's continuous states (its Model Exchange
    /// part) with forward Euler at a fixed solver step on the grid
    /// start + n step, and handles state and time events after each solver
    /// step, as the Reference FMUs' `cosimulation.c` does.
    Euler { step: f64 },
    /// The layer integrates the continuous states with classical RK4 in the
    /// fewest equal substeps of at most `max_step` covering each
    /// communication step (no events), so results hardly depend on the
    /// master's step.
    Rk4 { max_step: f64 },
}

/// What a step left of the outputs ([`FmuModel::do_step_deferring_outputs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutputs {
    /// Computed for the new state.
    Current,
    /// Not computed: `update_outputs` must run before anything reads them.
    Stale,
}

/// What an event update (fmi2NewDiscreteStates) found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventUpdate {
    /// Another event iteration is needed at the same time instant.
    pub new_discrete_states_needed: bool,
    /// The model asks the master to stop.
    pub terminate_simulation: bool,
    /// The update changed continuous states (e.g. a bounce reinitialised v).
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// A model for FMI export. The export layer owns the C API, the call
/// sequence, logging, FMU state and (for continuous models) the
/// co-simulation integrator; the model owns values and equations.
///
/// A discrete-time model implements [`FmuModel::do_step`]. A continuous
/// model declares its states and their derivatives in its table
/// ([`crate::Table::state_output`], [`crate::Table::derivative`], ...): the
/// layer reads and writes the states, evaluates the derivatives and saves
/// the states with the FMU state from those rows. It adds event indicators
/// and events if it has them, and is exported for Model Exchange and,
/// through [`FmuModel::CO_SIMULATION`], for co-simulation from the same
/// equations. The layer keeps time: hooks that need it take it as an
/// argument; a model never stores or saves it.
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

    /// As `update_outputs`, when only fmi2SetXXX calls (inputs, parameters)
    /// changed the model since its outputs were last computed (by
    /// `update_outputs` or the model's own `do_step`): a model may reuse
    /// what depends on its internal states alone. The layer calls it on
    /// refreshing the outputs before a get or a step.
    fn update_outputs_after_set(&mut self) {
        self.update_outputs();
    }

    /// fmi2ExitInitializationMode: validate the parameters and fix the
    /// initial state. An error leaves the instance in the error state.
    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advance from `t` by `h > 0` with the inputs held, leaving the outputs
    /// current. On error the model's state must be left as it was. Only
    /// called with [`CoSimulation::ModelStep`].
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), ModelError> {
        Err(ModelError(format!("{} has no co-simulation step of its own", Self::MODEL_IDENTIFIER)))
    }

    /// As `do_step`, but the model may leave its outputs for the layer to
    /// compute (it answers [`StepOutputs::Stale`]): the layer then calls
    /// `update_outputs` when a get of an output, the next step or a saved
    /// state needs them. A Gauss-Seidel master sets new inputs before it
    /// reads an output, so outputs computed at the step's end would be
    /// computed again; and the next step starts from the outputs' evaluation
    /// at its inputs (the layer refreshes them first), which the model may
    /// reuse. On error, as `do_step`: the state as it was, outputs current.
    /// The instance calls this one; the default is `do_step`.
    fn do_step_deferring_outputs(&mut self, t: f64, h: f64) -> Result<StepOutputs, ModelError> {
        self.do_step(t, h).map(|()| StepOutputs::Current)
    }

    /// How co-simulation advances this model.
    const CO_SIMULATION: CoSimulation = CoSimulation::ModelStep;

    /// Whether the FMU offers Model Exchange: by default when the layer
    /// co-simulates the model through its Model Exchange part (Euler, RK4),
    /// which has every hook then (Stair: time events and no states). A model
    /// with states and a step of its own sets it.
    const MODEL_EXCHANGE: bool = !matches!(Self::CO_SIMULATION, CoSimulation::ModelStep);

    /// The number of event indicators (state events where one changes sign).
    const EVENT_INDICATORS: usize = 0;

    /// fmi2SetTime, every solver step of the layer's integrator and a
    /// restored state: for a model whose derivatives read time (the layer
    /// keeps time and answers the `time` variable itself; a model that uses
    /// this hook holds a copy and does not save it).
    fn set_time(&mut self, _t: f64) {}

    /// Write the continuous states into `x` (one per state row, in the order
    /// of the derivatives): read through the rows' getters.
    #[inline]
    fn continuous_states(&self, x: &mut [f64]) {
        for (x, state) in x.iter_mut().zip(&Self::info().states) {
            *x = (state.get)(self);
        }
    }

    /// Take the continuous states from `x` (finite): through the rows' setters.
    #[inline]
    fn set_continuous_states(&mut self, x: &[f64]) {
        for (&x, state) in x.iter().zip(&Self::info().states) {
            (state.set)(self, x);
        }
    }

    /// The state derivatives at the current time, states and inputs: the
    /// derivative rows' getters, once [`FmuModel::check_states`] accepts the
    /// states. An error (e.g. a state where the equations are undefined)
    /// reaches the master as fmi2Error naming the call.
    #[inline]
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), ModelError> {
        self.check_states()?;
        for (dx, get) in dx.iter_mut().zip(&Self::info().derivatives) {
            *dx = get(self);
        }
        Ok(())
    }

    /// The state derivatives at the continuous states `x` (the current time
    /// and inputs), into `dx`: the layer's RK4 evaluates its stages with it.
    /// The default takes the states (`set_continuous_states`) and calls
    /// `derivatives`; a model may instead evaluate at `x` directly and leave
    /// its own states as they are (the integrator sets the states it settles
    /// on), as long as the result is the same.
    #[inline]
    fn derivatives_at(&mut self, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        self.set_continuous_states(x);
        self.derivatives(dx)
    }

    /// The event indicators (`EVENT_INDICATORS` long).
    fn event_indicators(&self, _z: &mut [f64]) {}

    /// Nominal values of the continuous states (all 1 unless said otherwise).
    fn nominals(&self, x: &mut [f64]) {
        x.fill(1.0);
    }

    /// The states after a solver step of the layer's integrator, and before
    /// the default [`FmuModel::derivatives`] evaluates them: a model rejects
    /// a state where its equations break down (e.g. v <= 0), before the next
    /// step integrates through it.
    fn check_states(&self) -> Result<(), ModelError> {
        Ok(())
    }

    /// The next time event, if any (the model keeps it in its state).
    fn next_event_time(&self) -> Option<f64> {
        None
    }

    /// Event Mode (after initialization, at a state or time event): update
    /// the discrete states. Called until it no longer asks for another
    /// iteration.
    fn event_update(&mut self, _t: f64) -> Result<EventUpdate, ModelError> {
        Ok(EventUpdate::default())
    }

    /// Write the internal state: what, beyond the settable variables, is
    /// needed to continue bit for bit (states, estimates, filters, modes).
    /// The export layer saves every variable of the table that has a setter
    /// (parameters, inputs) itself; values the outputs are computed from need
    /// not be saved if `load_state` recomputes them; the layer also saves
    /// the continuous states and time. Nothing by default.
    fn save_state(&self, _out: &mut StateWriter) {}

    /// Read what `save_state` wrote, into `self`: a clone of the current
    /// model into which the export layer has already written the saved
    /// settable variables, each checked as fmi2SetXXX would (so the internal
    /// state may be checked against them); on error the caller discards it.
    /// Reject internal states the model could never have reached (NaN,
    /// infinite, out of their range), and leave the outputs current. The
    /// continuous states are restored (and checked finite) before.
    fn load_state(&mut self, _input: &mut StateReader) -> Result<(), DecodeError> {
        Ok(())
    }

    /// A restored state, once its variables and internal state are loaded:
    /// `after_initialization` says whether it was saved after
    /// initialization ended (stepping, Event or Continuous-Time Mode,
    /// Terminated), where the model's invariants that depend on its
    /// parameters hold (e.g. an estimate within its projection range).
    /// Before, parameters may still change, so only `load_state`'s checks
    /// apply.
    fn check_restored(&self, _after_initialization: bool) -> Result<(), DecodeError> {
        Ok(())
    }
}
