//! One FMU instance and the safe implementation of every API call: the call
//! sequence, argument checks, status escalation and value dispatch. The
//! `extern "C"` shims in `ffi` only convert pointers and call these.

use crate::core::info::ModelInfo;
use crate::core::integrator::{self, SolverState, StepEnd, Workspace};
use crate::core::logging::Logger;
use crate::core::model::{FmuModel, StepOutputs};
use crate::core::names::Names;
use crate::core::recent_set::{self, RecentSet};
use crate::core::staleness::{self, StaleBits};
use crate::core::state_machine::{Function, MachineState};
use crate::core::status::Status;
use crate::core::variables::{Access, Causality, SetPhase, Variable};
use std::ffi::CString;

pub use crate::core::status::CallResult;

/// Written first in every instance so a foreign pointer is recognised.
pub const INSTANCE_MAGIC: u64 = 0x4655_4d49_4e53_5432; // "FUMINST2"

/// The interface an instance was created for (fmi2Type; FMI 3.0: which
/// fmi3Instantiate* made it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

#[repr(C)]
pub struct Instance<M: FmuModel> {
    magic: u64,
    /// Which model type this is, so another FMU's instance is not misread.
    tag: u64,
    pub(crate) info: &'static ModelInfo<M>,
    pub(crate) name: CString,
    pub(crate) logger: Logger,
    /// The front-end's names of the calls and states, for messages.
    pub(crate) names: &'static Names,
    pub(crate) state: MachineState,
    pub(crate) model: M,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// Which outputs may be stale ([`staleness`]): a set marks those that
    /// depend on what it set, a step or new states all. The outputs are
    /// recomputed (`update_outputs`, all at once) when something next needs a
    /// stale one — a get of it, a step, a saved state — rather than after
    /// every set (a master that sets six inputs one call each pays one
    /// evaluation, not six), as the Reference FMUs' dirty flag does; a get of
    /// an output that depends on none of the inputs set reads it as it is.
    pub(crate) stale_outputs: StaleBits,
    /// Something besides fmi2SetXXX changed the model since its outputs were
    /// last computed (Model Exchange: states, time, discrete states; a step
    /// that left the outputs to the layer): the
    /// refresh then calls `update_outputs`, otherwise (and for a model with
    /// its own do_step) `update_outputs_after_set`.
    pub(crate) states_changed: bool,
    pub(crate) interface: Interface,
    /// The co-simulation integrator's clock and event indicators (continuous models).
    pub(crate) solver: SolverState,
    pub(crate) work: Workspace,
    /// The last fmi2SetReal's references, for its fast path.
    recent_set: RecentSet<M>,
}

/// A per-model tag: a hash of the modelIdentifier.
pub fn model_tag<M: FmuModel>() -> u64 {
    crate::core::bytes::fnv1a64(M::MODEL_IDENTIFIER.as_bytes())
}

/// Relative tolerance for matching the master's communication point.
const TIME_TOLERANCE: f64 = 1e-9;

impl<M: FmuModel> Instance<M> {
    /// A new instance of `interface`; its messages name calls and states as `names` does.
    pub fn new(name: CString, logger: Logger, interface: Interface, names: &'static Names) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
            tag: model_tag::<M>(),
            info: M::info(),
            name,
            logger,
            names,
            state: MachineState::Instantiated,
            model: M::default(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            stale_outputs: 0,
            states_changed: false,
            interface,
            solver: SolverState::new::<M>(),
            work: Workspace::new::<M>(),
            recent_set: RecentSet::new(),
        }
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Bring the outputs up to date with the inputs and parameters set since
    /// they were last computed.
    #[inline]
    pub fn refresh_outputs(&mut self) {
        self.refresh_outputs_for(staleness::ALL);
    }

    /// As [`Instance::refresh_outputs`] when one of the values of `needs`
    /// ([`crate::ModelInfo::read_needs`]) may be stale.
    #[inline]
    pub fn refresh_outputs_for(&mut self, needs: StaleBits) {
        if self.stale_outputs & needs != 0 {
            // (The layer's integrators change states without update_outputs,
            // so their models always get the full update; a model's own
            // do_step leaves its outputs current, or says it did not.)
            let integrated = !matches!(M::CO_SIMULATION, crate::core::model::CoSimulation::ModelStep);
            if self.states_changed || integrated {
                self.model.update_outputs();
            } else {
                self.model.update_outputs_after_set();
            }
            self.stale_outputs = 0;
            self.states_changed = false;
        }
    }

    /// Refresh the outputs if a value of `vrs` may be stale: at once when
    /// all may be (after a step), else as their [`crate::ModelInfo::read_needs`] say.
    #[inline]
    fn refresh_outputs_read_by(&mut self, vrs: &[u32]) {
        match self.stale_outputs {
            0 => {}
            staleness::ALL => self.refresh_outputs(),
            _ => {
                let info = self.info;
                self.refresh_outputs_for(vrs.iter().fold(0, |needs, &vr| needs | info.read_needs(vr)));
            }
        }
    }

    pub fn state(&self) -> MachineState {
        self.state
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The time the model's equations are at, which the `time` variable
    /// reads: the communication point, or with the layer's integrator after
    /// initialization its solver's clock (Euler: on its grid start + n step,
    /// as the Reference FMUs' `time`).
    pub fn model_time(&self) -> f64 {
        let integrated = !matches!(M::CO_SIMULATION, crate::core::model::CoSimulation::ModelStep);
        let initialized = !matches!(self.state, MachineState::Instantiated | MachineState::InitializationMode);
        if self.interface == Interface::CoSimulation && integrated && initialized {
            self.solver.time
        } else {
            self.time
        }
    }

    /// (outputs stale, states changed since the outputs were computed): what
    /// the next refresh will do, for the layer's tests.
    #[doc(hidden)]
    pub fn staleness(&self) -> (bool, bool) {
        (self.stale_outputs != 0, self.states_changed)
    }

    /// The front-end's names of the calls and states.
    pub fn names(&self) -> &'static Names {
        self.names
    }

    /// Log and escalate: an fmi2Error puts the instance into the error state,
    /// an fmi2Fatal into the fatal state; nothing ever de-escalates here.
    pub fn fail(&mut self, status: Status, message: &str) -> Status {
        self.logger.log(&self.name, status, message);
        match status {
            Status::Fatal => self.state = MachineState::Fatal,
            Status::Error if self.state != MachineState::Fatal => self.state = MachineState::Error,
            _ => {}
        }
        status
    }

    pub fn log_event(&self, message: &str) {
        self.logger.log(&self.name, Status::Ok, message);
    }

    /// Check the call sequence; the error names the function. Inlined: with
    /// `function` a constant it is one mask test and one compare.
    #[inline]
    pub fn begin(&mut self, function: Function, name: &str) -> CallResult {
        let wrong_interface = match self.interface {
            Interface::CoSimulation => function.model_exchange_only(),
            Interface::ModelExchange => function.co_simulation_only(),
        };
        if function.allows(self.state) && !wrong_interface {
            Ok(())
        } else {
            Err(self.refuse(function, name))
        }
    }

    /// Why `begin` refused the call: logged, and the instance goes to the error state.
    #[cold]
    #[inline(never)]
    fn refuse(&mut self, function: Function, name: &str) -> Status {
        let msg = if function.allows(self.state) {
            format!("{name}: not available in an instance created for {:?}", self.interface)
        } else {
            // fail() leaves a fatal instance fatal.
            format!("{name}: illegal call sequence (instance is in state {})", (self.names.state)(self.state))
        };
        self.fail(Status::Error, &msg)
    }

    fn error<T>(&mut self, message: String) -> CallResult<T> {
        Err(self.fail(Status::Error, &message))
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> CallResult {
        self.begin(Function::SetDebugLogging, self.names.set_debug_logging)?;
        match self.logger.set_debug_logging(on, categories) {
            Ok(()) => Ok(()),
            Err(e) => self.error(format!("{}: {e}", self.names.set_debug_logging)),
        }
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> CallResult {
        let f = self.names.setup_experiment;
        self.begin(Function::SetupExperiment, f)?;
        if !start.is_finite() {
            return self.error(format!("{f}: start time {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return self
                    .error(format!("{f}: stop time {stop} must be finite and not before the start time {start}"));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.error(format!("{f}: tolerance {tol} must be positive"));
            }
        }
        self.start_time = start;
        self.time = start;
        // A model that reads time (its `time` variable) sees the start time in Initialization Mode.
        self.model.set_time(start);
        self.stop_time = stop;
        self.log_event(&format!("{f}: start {start}, stop {stop:?}"));
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.begin(Function::EnterInitializationMode, self.names.enter_initialization_mode)?;
        self.state = MachineState::InitializationMode;
        self.model.update_initial_unknowns();
        self.model.update_outputs();
        (self.stale_outputs, self.states_changed) = (0, false);
        self.log_event(self.names.enter_initialization_mode);
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let f = self.names.exit_initialization_mode;
        self.begin(Function::ExitInitializationMode, f)?;
        let mut candidate = self.model.clone();
        match candidate.exit_initialization(self.start_time) {
            Ok(()) => {
                self.model = candidate;
                self.model.update_outputs();
                (self.stale_outputs, self.states_changed) = (0, false);
                integrator::start(&mut self.model, &mut self.solver, self.start_time);
                self.state = match self.interface {
                    Interface::CoSimulation => MachineState::StepComplete,
                    Interface::ModelExchange => MachineState::EventMode,
                };
                self.log_event(f);
                Ok(())
            }
            Err(e) => self.error(format!("{f}: {e}")),
        }
    }

    pub fn terminate(&mut self) -> CallResult {
        self.begin(Function::Terminate, self.names.terminate)?;
        self.state = MachineState::Terminated;
        self.log_event(self.names.terminate);
        Ok(())
    }

    pub fn reset(&mut self) -> CallResult {
        self.begin(Function::Reset, self.names.reset)?;
        self.model = M::default();
        (self.stale_outputs, self.states_changed) = (0, false);
        self.solver = SolverState::new::<M>();
        self.state = MachineState::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.log_event(self.names.reset);
        Ok(())
    }

    /// Whether `t` is the instance's communication point (NaN and infinite
    /// values fail the comparison).
    #[inline]
    fn at_communication_point(&self, t: f64) -> bool {
        (t - self.time).abs() <= TIME_TOLERANCE * self.time.abs().max(1.0)
    }

    /// Whether a step to `t_next` stays within the stop time (if any).
    #[inline]
    fn before_stop_time(&self, t_next: f64) -> bool {
        match self.stop_time {
            Some(stop) => t_next <= stop + TIME_TOLERANCE * stop.abs().max(1.0),
            None => true,
        }
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        let f = self.names.do_step;
        self.begin(Function::DoStep, f)?;
        // h positive and finite (NaN fails both), t the instance's time, t + h
        // not past the stop time: the messages are composed off the hot path.
        let h_ok = h > 0.0 && h != f64::INFINITY;
        if !(h_ok && self.at_communication_point(t) && self.before_stop_time(t + h)) {
            return Err(self.refuse_step(t, h));
        }
        // The model steps from outputs that match its inputs.
        self.refresh_outputs();
        let end = integrator::communication_step_deferring_outputs(
            &mut self.model,
            &mut self.solver,
            &mut self.work,
            self.start_time,
            t,
            h,
        );
        match end {
            Ok((StepEnd::Completed, outputs)) => {
                self.time = t + h;
                if outputs == StepOutputs::Stale {
                    (self.stale_outputs, self.states_changed) = (staleness::ALL, true);
                }
                Ok(())
            }
            Ok((StepEnd::Terminated, _)) => Err(self.step_not_completed(t, Ok(StepEnd::Terminated))),
            Err(e) => Err(self.step_not_completed(t, Err(e))),
        }
    }

    /// Why fmi2DoStep refused its arguments (the first check that fails).
    #[cold]
    #[inline(never)]
    fn refuse_step(&mut self, t: f64, h: f64) -> Status {
        let f = self.names.do_step;
        let msg = if !(h.is_finite() && h > 0.0) {
            format!("{f}: communication step size {h} must be positive and finite")
        } else if !t.is_finite() || !self.at_communication_point(t) {
            format!("{f}: communication point {t} does not match the instance's time {}", self.time)
        } else {
            format!("{f}: step to {} passes the stop time {}", t + h, self.stop_time.unwrap_or(f64::NAN))
        };
        self.fail(Status::Error, &msg)
    }

    /// A step that ended early (the model asked to stop) or failed.
    #[cold]
    #[inline(never)]
    fn step_not_completed(&mut self, t: f64, end: Result<StepEnd, crate::core::model::ModelError>) -> Status {
        let f = self.names.do_step;
        match end {
            Ok(_) => {
                // fmi2Discard: the step ended early at the solver's time,
                // where the model asked to stop (fmi2GetBooleanStatus(fmi2Terminated)).
                self.time = self.solver.time;
                self.state = MachineState::StepFailed;
                let msg = format!("{f}: the model requested termination at t = {}", self.solver.time);
                self.fail(Status::Discard, &msg)
            }
            Err(e) => self.fail(Status::Error, &format!("{f}: at t = {t}: {e}")),
        }
    }

    #[inline]
    fn phase(&self) -> SetPhase {
        // A look-up by the state's bit rather than a chain of compares (on
        // the fast path of every fmi2SetReal).
        const BY_STATE_BIT: [SetPhase; 16] = {
            let mut phases = [SetPhase::Stepping; 16];
            phases[(MachineState::Instantiated as u16).trailing_zeros() as usize] = SetPhase::BeforeInitialization;
            phases[(MachineState::InitializationMode as u16).trailing_zeros() as usize] = SetPhase::Initialization;
            phases[(MachineState::ContinuousTimeMode as u16).trailing_zeros() as usize] = SetPhase::ContinuousTime;
            phases
        };
        BY_STATE_BIT[(self.state as u16).trailing_zeros() as usize % 16]
    }

    /// Find a variable, or an error naming the value reference.
    #[inline]
    fn lookup(&mut self, f: &str, vr: u32) -> CallResult<&'static Variable<M>> {
        match self.info.variable(vr) {
            Some(v) => Ok(v),
            None => self.unknown_reference(f, vr),
        }
    }

    #[cold]
    fn unknown_reference<T>(&mut self, f: &str, vr: u32) -> CallResult<T> {
        self.error(format!("{f}: unknown value reference {vr}"))
    }

    fn wrong_type<T>(&mut self, f: &str, var: &Variable<M>, wanted: &str) -> CallResult<T> {
        self.error(format!(
            "{f}: variable '{}' (value reference {}) is {}, not {wanted}",
            var.name,
            var.value_reference,
            var.base_type().name()
        ))
    }

    /// Shared by the typed getters: `getter` picks the accessor of type T,
    /// `None` for a variable of another type.
    pub(crate) fn get_values<T>(
        &mut self,
        f: &str,
        wanted: &str,
        vrs: &[u32],
        out: &mut [T],
        getter: impl Fn(&Access<M>) -> Option<fn(&M) -> T>,
    ) -> CallResult {
        self.begin(Function::GetValues, f)?;
        self.refresh_outputs();
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let var = self.lookup(f, vr)?;
            match getter(&var.access) {
                Some(get) => *slot = get(&self.model),
                None => return self.wrong_type(f, var, wanted),
            }
        }
        Ok(())
    }

    /// fmi2GetReal. The fast path (what masters ask for each step: every
    /// reference a Real) is a table look-up and a call per value; anything
    /// else takes the general path, which also reports what is wrong.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        if Function::GetValues.allows(self.state) {
            self.refresh_outputs_read_by(vrs);
            let info = self.info;
            for (slot, &vr) in out.iter_mut().zip(vrs) {
                match info.real_getter(vr) {
                    Some(get) => *slot = get(&self.model),
                    None => return self.get_real_general(vrs, out),
                }
            }
            return Ok(());
        }
        self.get_real_general(vrs, out)
    }

    #[inline(never)]
    fn get_real_general(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get_values(self.names.get_real, "Real", vrs, out, |a| match a {
            Access::Real { get, .. } => Some(*get),
            _ => None,
        })?;
        // The independent variable is the layer's clock.
        if let Some(time_vr) = self.info.time_vr {
            let t = self.model_time();
            for (slot, _) in out.iter_mut().zip(vrs).filter(|(_, &vr)| vr == time_vr) {
                *slot = t;
            }
        }
        Ok(())
    }

    /// fmi2GetInteger, with a fast path as [`Instance::get_real`]'s.
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        if Function::GetValues.allows(self.state) {
            self.refresh_outputs_read_by(vrs);
            let info = self.info;
            for (slot, &vr) in out.iter_mut().zip(vrs) {
                match info.integer_getter(vr) {
                    Some(get) => *slot = get(&self.model),
                    None => return self.get_integer_general(vrs, out),
                }
            }
            return Ok(());
        }
        self.get_integer_general(vrs, out)
    }

    #[inline(never)]
    fn get_integer_general(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get_values(self.names.get_integer, "Integer", vrs, out, |a| match a {
            Access::Integer { get, .. } => Some(*get),
            _ => None,
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get_values(self.names.get_boolean, "Boolean", vrs, out, |a| match a {
            Access::Boolean { get, .. } => Some(*get),
            _ => None,
        })
    }

    /// No model declares String variables: every reference is unknown or of
    /// another type.
    pub fn get_or_set_string(&mut self, f: &str, set: bool, vrs: &[u32]) -> CallResult {
        self.begin(if set { Function::SetDiscreteValues } else { Function::GetValues }, f)?;
        // The first reference decides: it is unknown or of another type.
        match vrs.first() {
            Some(&vr) => {
                let var = self.lookup(f, vr)?;
                self.wrong_type(f, var, "String")
            }
            None => Ok(()),
        }
    }

    /// Check that `var` may be written now; the error names it.
    fn check_settable(&mut self, f: &str, var: &'static Variable<M>) -> CallResult {
        let phase = self.phase();
        if var.settable(phase) {
            return Ok(());
        }
        let why = match (var.causality, phase) {
            (Causality::Output, _) => "it is an output".to_string(),
            (Causality::CalculatedParameter, _) => "it is a calculated parameter".to_string(),
            (_, SetPhase::Stepping) => format!(
                "it is a {:?} {:?} variable and may only be set before initialization ends",
                var.variability, var.causality
            )
            .to_lowercase(),
            _ => "it is not settable".to_string(),
        };
        self.error(format!("{f}: cannot set '{}' (value reference {}): {why}", var.name, var.value_reference))
    }

    /// Shared by the typed setters. Validate every value first, then write
    /// them all: a rejected call changes nothing. `setter` picks the setter of
    /// type T (`None`: another type; `Some(None)`: read-only); `check` returns
    /// why a value is not acceptable.
    pub(crate) fn set_values<T: Copy>(
        &mut self,
        f: &str,
        wanted: &str,
        vrs: &[u32],
        values: &[T],
        setter: impl Fn(&Access<M>) -> Option<Option<fn(&mut M, T)>>,
        check: impl Fn(&M, &Variable<M>, T) -> Result<(), String>,
    ) -> CallResult {
        self.begin(if wanted == "Real" { Function::SetValues } else { Function::SetDiscreteValues }, f)?;
        let phase = self.phase();
        let mut writes = Vec::with_capacity(vrs.len());
        let mut marks = 0;
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = self.lookup(f, vr)?;
            let Some(set) = setter(&var.access) else {
                return self.wrong_type(f, var, wanted);
            };
            self.check_settable(f, var)?;
            let Some(set) = set else {
                return self.error(format!("{f}: '{}' is read-only", var.name));
            };
            if let Err(why) = check(&self.model, var, value) {
                return self.error(format!("{f}: '{}' = {why}", var.name));
            }
            writes.push((set, value));
            marks |= self.info.set_marks(vr);
        }
        for (set, value) in writes {
            set(&mut self.model, value);
        }
        self.after_set(phase, marks);
        Ok(())
    }

    /// fmi2SetReal. Fast path: every reference a settable Real and every
    /// value acceptable (what masters send each step): check them all, then
    /// write them all, without allocating; the setters of the references of
    /// the call before are at hand ([`RecentSet`]). Otherwise (or if a value
    /// is not acceptable) the general path, which also says what is wrong.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        if Function::SetValues.allows(self.state) {
            let phase = self.phase();
            if let ([vr], [x]) = (vrs, values) {
                // One value (a master that sets each input in a call of its
                // own): the table is at hand at once.
                let entry = self.info.real_setter(phase, *vr);
                if entry.accepts(*x) {
                    (entry.set)(&mut self.model, *x);
                    self.after_set(phase, entry.marks);
                    return Ok(());
                }
            } else if vrs.len() <= recent_set::CAPACITY {
                let recent = self.recent_set.remember(self.info, phase, vrs);
                if recent.accepts(values) {
                    for (set, &x) in recent.setters().iter().zip(values) {
                        set(&mut self.model, x);
                    }
                    let marks = recent.marks();
                    self.after_set(phase, marks);
                    return Ok(());
                }
            } else if let Some(marks) = self.write_reals(phase, vrs, values) {
                self.after_set(phase, marks);
                return Ok(());
            }
        }
        self.set_real_general(vrs, values)
    }

    /// The fast path of fmi2SetReal for more values than [`RecentSet`]
    /// holds: check every value, then write them all (`None`, and nothing
    /// written, if one is not acceptable); what the writes make stale.
    #[inline(never)]
    fn write_reals(&mut self, phase: SetPhase, vrs: &[u32], values: &[f64]) -> Option<StaleBits> {
        let info = self.info;
        if !vrs.iter().zip(values).all(|(&vr, &x)| info.real_setter(phase, vr).accepts(x)) {
            return None;
        }
        let mut marks = 0;
        for (&vr, &x) in vrs.iter().zip(values) {
            let setter = info.real_setter(phase, vr);
            (setter.set)(&mut self.model, x);
            marks |= setter.marks;
        }
        Some(marks)
    }

    #[inline(never)]
    fn set_real_general(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_values(
            self.names.set_real,
            "Real",
            vrs,
            values,
            |a| match a {
                Access::Real { set, .. } => Some(*set),
                _ => None,
            },
            |model, var, value| {
                let kept = match var.access {
                    Access::Real { get, .. } => get(model),
                    _ => f64::NAN,
                };
                if !value.is_finite() {
                    return Err(format!("{value} rejected: values must be finite (kept {kept})"));
                }
                var.check_value(value).map_err(|allowed| format!("{value} {allowed} (kept {kept})"))
            },
        )
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_values(
            self.names.set_integer,
            "Integer",
            vrs,
            values,
            |a| match a {
                Access::Integer { set, .. } => Some(*set),
                _ => None,
            },
            |model, var, value| {
                let kept = match var.access {
                    Access::Integer { get, .. } => get(model),
                    _ => 0,
                };
                var.check_value(value as f64).map_err(|allowed| format!("{value} {allowed} (kept {kept})"))
            },
        )
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.set_values(
            self.names.set_boolean,
            "Boolean",
            vrs,
            values,
            |a| match a {
                Access::Boolean { set, .. } => Some(*set),
                _ => None,
            },
            |_, _, _| Ok(()),
        )
    }

    /// After a set in `phase` (the instance's): the values `marks` depend
    /// on what was set while stepping; before initialization ends every
    /// value follows its initial dependencies (parameters included), so all
    /// are marked.
    #[inline]
    fn after_set(&mut self, phase: SetPhase, marks: StaleBits) {
        let marks = match phase {
            SetPhase::Initialization => {
                self.model.update_initial_unknowns();
                staleness::ALL
            }
            SetPhase::BeforeInitialization => staleness::ALL,
            SetPhase::Stepping | SetPhase::ContinuousTime => marks,
        };
        self.stale_outputs |= marks;
    }

    /// A capability this FMU does not declare: fmi2Error with a message.
    pub fn unsupported(&mut self, function: Function, name: &str, what: &str) -> CallResult {
        self.begin(function, name)?;
        self.error(format!("{name}: not supported ({what})"))
    }
}
