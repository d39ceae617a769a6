//! Random call sequences through the FMI 3.0 C API of an FMU exported with
//! `fmi-export`, each call checked against an independent reference model of
//! an FMI 3.0 instance, and a memory test of FMI 3.0 lifecycles.
//!
//! The reference ([`crate::fmi3_reference`]: `allowed`, `next_state`,
//! `settable`) is written from the FMI 3.0 standard (section 3.2: the Model Exchange state machine,
//! section 4.2: the Co-Simulation state machine, section 2.3.x: the functions
//! allowed in each state; section 2.4.7: which variables fmi3Set{VariableType}
//! may write in which state), not from the exporter's `state_machine.rs`.
//! The facts of the FMU (variables, ranges, start values, continuous states,
//! event indicators, log categories, capabilities) come from the FMI 3.0
//! modelDescription.xml it ships ([`Profile::shipped_fmi3`]: the FMI 3.0
//! description of `fmi_export::describe`; the same reader and value
//! generation as FMI 2.0).
//!
//! Model Exchange sequences integrate like a master: explicit Euler steps
//! (fmi3SetTime, fmi3SetContinuousStates, fmi3GetEventIndicators,
//! fmi3CompletedIntegratorStep) up to the announced next event time; a sign
//! change of an event indicator (state event) or a reached time event leads
//! through fmi3EnterEventMode and fmi3UpdateDiscreteStates (until no
//! discrete state needs an update) back to Continuous-Time Mode, and a
//! model's terminateSimulation to fmi3Terminate. Co-Simulation handles the
//! events inside fmi3DoStep; a model's request to stop ends the step with
//! terminateSimulation and lastSuccessfulTime within the step.
//!
//! Every call has exactly one expected status: fmi3OK for a legal call with
//! good arguments, fmi3Error, logged with a message that names the function
//! (and the variable where one is at fault) and no FMI 2.0 name, for a call
//! in the wrong state, an unknown value reference, a value of the wrong type,
//! NaN/Inf or a value outside [min, max], a wrong nValues/nx/nz, a corrupted
//! serialized state.
//!
//! Choices (the standard leaves them, or this FMU declares them):
//! * Error state. After fmi3Error "the simulation must not be continued";
//!   the standard names fmi3SetFMUState, fmi3Reset and fmi3FreeInstance as
//!   the ways on. The instance here enters an Error state in which, besides
//!   those, the other FMU-state functions, fmi3SetDebugLogging and the getters
//!   (values, and for Model Exchange states, derivatives, event indicators,
//!   nominals: for diagnostics, as FMI 2.0 allows) answer; every other call
//!   is refused. The reference requires exactly that.
//! * Values are readable from Initialization Mode on (the standard also
//!   allows fmi3Get{VariableType} in Instantiated; this layer refuses it, as
//!   in FMI 2.0; `fmu-plant/tests/fmi3_call_table.rs` lists it).
//! * Configuration Mode and Reconfiguration Mode: the FMUs have no
//!   structural parameters, so fmi3EnterConfigurationMode is always refused
//!   and both states are never reached (the coverage report shows 0).
//! * Co-Simulation without Event Mode (hasEventMode = false, eventModeUsed
//!   refused at instantiation): fmi3EnterEventMode and fmi3EnterStepMode are
//!   never legal; fmi3ExitInitializationMode enters Step Mode.
//! * fmi3GetNumberOfContinuousStates / EventIndicators: the layer answers in
//!   every state of both interfaces with the description's counts (the
//!   ContinuousStateDerivative and EventIndicator elements); the reference
//!   requires that. (The fmi3 headers group them with the Model Exchange
//!   functions; answering a co-simulation instance too is taken as harmless,
//!   not checked against the standard's text.)
//! * A DoStep past a defined stop time is refused; a step to which the model
//!   answers terminateSimulation leads to Step Discarded (not expected with
//!   good values; counted).
//! * fmi3Boolean is C bool: any non-zero byte is true and reads back as 1.

// Test code: FMU states and instances are opaque handles passed straight to
// the FMU's C functions (never dereferenced here).
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments, clippy::type_complexity)]

use crate::coverage::Coverage;
pub use crate::coverage::Events;
use crate::description::{Causality, VarType};
use crate::expect::{judge, Expect};
pub use crate::fmi3_reference::{allowed, next_state, settable, Kind, ALL_F3, ALL_S3, F3, S3};
use crate::log::{fmi3_log_message, Log};
use crate::memory::{counting_installed, leak_checked, run_cycle, Cycle};
use crate::profile::{bad_integers, bad_reals, good_integer, good_real, good_value, value_bits, Profile, VarInfo};
use crate::runner::{random_sequences, warm_up_ops, OpWords, Picker};
/// The FMI 3.0 functions (the export layer's one list of fmi3FunctionTypes.h),
/// built from a model crate's `export_fmu!` symbols with `fmi_export::fmi3_api!`.
pub use fmi_export::fmi3::api::Fmi3Api;
use fmi_export::fmi3::types::*;
use std::collections::BTreeMap;
use std::ffi::CString;
use std::ptr;

pub const OK: fmi3Status = 0;
pub const WARNING: fmi3Status = 1;
pub const ERROR: fmi3Status = 3;

type I = fmi3Instance;

/// Whether `f` (a get or set of one type) has variables of `p` to access
/// (true for other functions).
pub fn has_variables_for(p: &Profile, f: F3) -> bool {
    match f {
        F3::GetInt32 | F3::SetInt32 => p.vars.iter().any(|v| v.ty == VarType::Integer && v.items.is_none()),
        F3::GetInt64 | F3::SetInt64 => p.vars.iter().any(|v| v.items.is_some()),
        F3::GetBoolean | F3::SetBoolean => p.vars.iter().any(|v| v.ty == VarType::Boolean),
        _ => true,
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Model {
    state: S3,
    time: f64,
    stop: Option<f64>,
    /// Parameters and inputs: value bits (Float64), or the integer / Boolean value as i64 bits.
    /// None after an error (the values are undefined then).
    values: Option<BTreeMap<u32, u64>>,
    /// The continuous states as last set or read (ME).
    x: Option<Vec<f64>>,
    /// The event indicators after the last completed integrator step (ME: state events).
    z: Option<Vec<f64>>,
    /// The next time event the model announced (ME).
    next_event: Option<f64>,
    /// The event iteration ran since Event Mode was entered (ME).
    updated: bool,
}

impl Model {
    fn instantiated(p: &Profile) -> Model {
        Model {
            state: S3::Instantiated,
            time: 0.0,
            stop: None,
            values: Some(starts(p)),
            x: None,
            z: None,
            next_event: None,
            updated: false,
        }
    }
}

pub struct Driver3<'a> {
    api: &'a Fmi3Api,
    f: &'a Profile,
    kind: Kind,
    log: Box<Log>,
    c: I,
    m: Model,
    states: Vec<(fmi3FMUState, Model)>,
    blobs: Vec<(Vec<u8>, Model)>,
    cov: Coverage,
    trace: Vec<String>,
}

/// Whether the reference keeps the value of `v` (see [`Profile::start_bits`]).
fn known_value(v: &VarInfo) -> bool {
    v.keeps_its_value()
}

fn starts(f: &Profile) -> BTreeMap<u32, u64> {
    f.vars.iter().zip(f.start_bits()).filter_map(|(v, b)| b.map(|b| (v.vr, b))).collect()
}

impl<'a> Driver3<'a> {
    pub fn new(api: &'a Fmi3Api, f: &'a Profile, kind: Kind, logging_on: bool) -> Result<Driver3<'a>, String> {
        let log = Box::new(Log::fmi3_declaring(&f.categories));
        let env = log.environment();
        let on = logging_on as fmi3Boolean;
        let c = unsafe {
            match kind {
                Kind::ModelExchange => (api.instantiate_model_exchange)(
                    c"me".as_ptr(),
                    f.guid.as_ptr(),
                    ptr::null(),
                    0,
                    on,
                    env,
                    Some(fmi3_log_message),
                ),
                Kind::CoSimulation => (api.instantiate_co_simulation)(
                    c"cs".as_ptr(),
                    f.guid.as_ptr(),
                    ptr::null(),
                    0,
                    on,
                    0,
                    0,
                    ptr::null(),
                    0,
                    env,
                    Some(fmi3_log_message),
                    None,
                ),
            }
        };
        if c.is_null() {
            return Err(format!("fmi3Instantiate{kind:?} returned NULL"));
        }
        let m = Model::instantiated(f);
        Ok(Driver3 {
            api,
            f,
            kind,
            log,
            c,
            m,
            states: Vec::new(),
            blobs: Vec::new(),
            cov: Coverage::one_case(),
            trace: Vec::new(),
        })
    }

    fn mark(&self) -> usize {
        self.log.len()
    }

    fn fail(&self, what: &str) -> String {
        let n = self.trace.len();
        let recent = self.trace[n.saturating_sub(8)..].join("\n  ");
        let log: Vec<String> = self.log.entries().iter().rev().take(3).map(|e| e.message.clone()).collect();
        format!("{what}\n  in state {:?}; the last calls:\n  {recent}\n  last messages: {log:?}", self.m.state)
    }

    /// Check a call's answer against `exp`; Ok(true) for fmi3OK.
    fn done(&mut self, f: F3, what: String, exp: &Expect, st: fmi3Status, mark: usize) -> Result<bool, String> {
        self.cov.count(Some(self.m.state.index()), f.index(), st, None);
        self.trace.push(format!("{what} -> {st}"));
        if let Some(v) = self.log.violations().first() {
            return Err(self.fail(&format!("{what}: logger contract: {v}")));
        }
        let alias = (f == F3::SerializeFMUState).then_some("fmi3SerializedFMUStateSize");
        if let Some(p) = judge(exp, st, &self.log.since(mark), &f.name(), alias, crate::expect::ERROR) {
            return Err(self.fail(&format!("{what}: {p}")));
        }
        if st != ERROR {
            return Ok(true);
        }
        self.cov.messages_checked += 1;
        self.m.state = S3::Error;
        self.m.values = None;
        self.m.x = None;
        self.m.z = None;
        Ok(false)
    }

    fn state_exp(&self, f: F3) -> Option<Expect> {
        (!allowed(self.kind, self.m.state, f)).then(Expect::error)
    }

    /// One operation from proptest's words.
    pub fn op(&mut self, (sel, a, b, c): OpWords) -> Result<(), String> {
        let mut pk = Picker::new([a, b, c]);
        let r = sel % 100;
        if self.kind == Kind::ModelExchange && self.m.state == S3::ContinuousTimeMode && r < 40 {
            // A few steps of the master's integrator.
            let h = pk.one_of(self.me_steps());
            for _ in 0..1 + pk.pick(4) {
                if self.m.state != S3::ContinuousTimeMode {
                    break;
                }
                self.integrate(h, &mut pk)?;
            }
            return Ok(());
        }
        let legal: Vec<F3> = ALL_F3
            .iter()
            .copied()
            .filter(|f| allowed(self.kind, self.m.state, *f) && has_variables_for(self.f, *f) && self.can_set(*f))
            .collect();
        let (f, good) = if self.m.state == S3::Error && r < 95 {
            // Recover: the ways on after fmi3Error.
            if !self.states.is_empty() && pk.pick(2) == 0 {
                (F3::SetFMUState, true)
            } else {
                (F3::Reset, true)
            }
        } else if r < 87 {
            (self.weighted(&legal, &mut pk), true)
        } else if r < 94 {
            (pk.one_of(&legal), false)
        } else {
            (pk.one_of(&ALL_F3), pk.pick(4) != 0)
        };
        self.call(f, good, &mut pk)
    }

    /// False for a set of a type of which no variable may be written now
    /// (so that a good call is one that must succeed).
    fn can_set(&self, f: F3) -> bool {
        !matches!(f, F3::SetFloat64 | F3::SetInt32 | F3::SetInt64 | F3::SetBoolean)
            || self.vars_of(f).iter().any(|v| settable(v, self.m.state))
    }

    /// A legal function, weighted towards the normal path of the state.
    fn weighted(&self, legal: &[F3], pk: &mut Picker) -> F3 {
        let prefer: &[F3] = match (self.kind, self.m.state) {
            (_, S3::Instantiated) => &[F3::SetFloat64, F3::EnterInitializationMode, F3::EnterInitializationMode],
            (_, S3::InitializationMode) => &[F3::SetFloat64, F3::GetFloat64, F3::ExitInitializationMode],
            (Kind::CoSimulation, S3::StepMode) => {
                &[F3::DoStep, F3::DoStep, F3::DoStep, F3::SetFloat64, F3::GetFloat64, F3::GetFMUState, F3::Terminate]
            }
            (Kind::ModelExchange, S3::EventMode) => {
                &[F3::UpdateDiscreteStates, F3::EnterContinuousTimeMode, F3::EnterContinuousTimeMode, F3::Terminate]
            }
            (Kind::ModelExchange, S3::ContinuousTimeMode) => &[
                F3::GetContinuousStates,
                F3::GetContinuousStateDerivatives,
                F3::SetTime,
                F3::SetContinuousStates,
                F3::CompletedIntegratorStep,
                F3::SetFloat64,
                F3::EnterEventMode,
            ],
            (_, S3::Terminated) => &[F3::Reset, F3::GetFloat64],
            _ => &[],
        };
        let prefer: Vec<F3> = prefer.iter().copied().filter(|f| legal.contains(f)).collect();
        if !prefer.is_empty() && pk.pick(3) != 0 {
            pk.one_of(&prefer)
        } else {
            pk.one_of(legal)
        }
    }

    fn call(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        match f {
            F3::GetFloat64 | F3::GetInt32 | F3::GetInt64 | F3::GetBoolean => self.get_values(f, good, pk),
            F3::SetFloat64 | F3::SetInt32 | F3::SetInt64 | F3::SetBoolean => self.set_values(f, good, pk),
            F3::SetDebugLogging => self.debug_logging(good, pk),
            F3::EnterInitializationMode => self.enter_initialization(good, pk),
            F3::DoStep => self.do_step(good, pk),
            F3::GetFMUState | F3::SetFMUState | F3::FreeFMUState | F3::SerializeFMUState | F3::DeserializeFMUState => {
                self.fmu_state(f, good, pk)
            }
            F3::SetTime => self.set_time(good, pk),
            F3::SetContinuousStates => self.set_continuous_states(good, pk),
            F3::GetContinuousStateDerivatives
            | F3::GetEventIndicators
            | F3::GetContinuousStates
            | F3::GetNominalsOfContinuousStates => self.get_vector(f, good, pk).map(|_| ()),
            F3::GetNumberOfContinuousStates => self.get_number(),
            F3::CompletedIntegratorStep => self.completed_integrator_step(pk.pick(2) as u8).map(|_| ()),
            F3::UpdateDiscreteStates => self.update_discrete_states(),
            F3::EnterContinuousTimeMode if self.m.state == S3::EventMode && !self.m.updated => {
                // A master runs the event iteration before it leaves Event
                // Mode (so that it knows the next time event).
                self.update_discrete_states()?;
                if self.m.state == S3::EventMode {
                    self.plain(f)?;
                }
                Ok(())
            }
            _ => self.plain(f),
        }
    }

    /// The functions that take only the instance.
    fn plain(&mut self, f: F3) -> Result<(), String> {
        let a = self.api;
        let g = match f {
            F3::ExitInitializationMode => a.exit_initialization_mode,
            F3::EnterEventMode => a.enter_event_mode,
            F3::Terminate => a.terminate,
            F3::Reset => a.reset,
            F3::EnterConfigurationMode => a.enter_configuration_mode,
            F3::EnterStepMode => a.enter_step_mode,
            F3::EnterContinuousTimeMode => a.enter_continuous_time_mode,
            _ => unreachable!("{f:?}"),
        };
        let exp = self.state_exp(f).unwrap_or(Expect::Ok);
        let mark = self.mark();
        let st = unsafe { g(self.c) };
        if self.done(f, f.name(), &exp, st, mark)? {
            if let Some(s) = next_state(self.kind, f) {
                self.m.state = s;
                self.m.updated = false;
            }
            match f {
                F3::Reset => self.m = Model::instantiated(self.f),
                // The initial states follow from the parameters.
                F3::ExitInitializationMode => {
                    self.m.x = None;
                    self.m.z = None;
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn vars_of(&self, f: F3) -> Vec<&'a VarInfo> {
        Self::pool_of(self.f, f)
    }

    /// The variables of `p` that the get or set `f` accesses.
    fn pool_of(p: &'a Profile, f: F3) -> Vec<&'a VarInfo> {
        p.vars
            .iter()
            .filter(|v| match f {
                F3::GetFloat64 | F3::SetFloat64 => v.ty == VarType::Real,
                F3::GetInt32 | F3::SetInt32 => v.ty == VarType::Integer && v.items.is_none(),
                F3::GetInt64 | F3::SetInt64 => v.items.is_some(),
                _ => v.ty == VarType::Boolean,
            })
            .collect()
    }

    /// 1 to 3 distinct variables of `pool`.
    fn pick_vars(pool: &[&'a VarInfo], pk: &mut Picker) -> Vec<&'a VarInfo> {
        let n = 1 + pk.pick(3.min(pool.len()));
        let mut out: Vec<&VarInfo> = Vec::new();
        for _ in 0..n {
            let v = pk.one_of(pool);
            if !out.iter().any(|o| o.vr == v.vr) {
                out.push(v);
            }
        }
        out
    }

    /// A good value of `v` (the shared generator; a Boolean is any C bool byte).
    fn good_value(v: &VarInfo, pk: &mut Picker) -> f64 {
        match v.ty {
            VarType::Boolean => pk.one_of(&[0.0, 1.0, 2.0, 255.0]),
            VarType::Integer => good_integer(pk, v) as f64,
            _ => good_real(pk, v),
        }
    }

    /// A value that fmi3Set must refuse for `v` (None: it has none).
    fn bad_value(v: &VarInfo, pk: &mut Picker) -> Option<f64> {
        match v.ty {
            VarType::Boolean => None,
            VarType::Integer => {
                let xs = bad_integers(v);
                (!xs.is_empty()).then(|| pk.one_of(&xs) as f64)
            }
            _ => Some(pk.one_of(&bad_reals(Some(v)))),
        }
    }

    fn values_call(&mut self, f: F3, vrs: &[u32], nv: usize, values: &[f64]) -> (fmi3Status, Vec<f64>) {
        let (a, c, n) = (self.api, self.c, vrs.len());
        let mut out = vec![0.0f64; nv.max(n) + 1];
        let st = unsafe {
            match f {
                F3::GetFloat64 => (a.get_float64)(c, vrs.as_ptr(), n, out.as_mut_ptr(), nv),
                F3::SetFloat64 => (a.set_float64)(c, vrs.as_ptr(), n, values.as_ptr(), nv),
                F3::GetInt32 | F3::SetInt32 => {
                    let mut b: Vec<i32> = values.iter().map(|x| *x as i32).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetInt32 {
                        (a.get_int32)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_int32)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
                F3::GetInt64 | F3::SetInt64 => {
                    let mut b: Vec<i64> = values.iter().map(|x| *x as i64).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetInt64 {
                        (a.get_int64)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_int64)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
                _ => {
                    let mut b: Vec<u8> = values.iter().map(|x| *x as u8).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetBoolean {
                        (a.get_boolean)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_boolean)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
            }
        };
        (st, out)
    }

    /// A wrong nValues for `n` value references.
    fn wrong_nv(n: usize, pk: &mut Picker) -> usize {
        if n > 1 && pk.pick(2) == 0 {
            n - 1
        } else if pk.pick(2) == 0 {
            n + 1
        } else {
            0
        }
    }

    fn get_values(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let pool = self.vars_of(f);
        if pool.is_empty() {
            return self.get_unknown(f, pk);
        }
        let vars = Self::pick_vars(&pool, pk);
        let mut vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let mut nv = vrs.len();
        let mut exp = self.state_exp(f);
        if !good {
            match pk.pick(3) {
                0 => {
                    let u = pk.one_of(&self.f.unknown_vrs);
                    let i = pk.pick(vrs.len());
                    vrs[i] = u;
                    exp.get_or_insert(Expect::error_naming(vec![u.to_string()]));
                }
                1 => {
                    nv = Self::wrong_nv(vrs.len(), pk);
                    exp.get_or_insert(Expect::error());
                }
                _ => {
                    // A variable of another type.
                    let other: Vec<&VarInfo> =
                        self.f.vars.iter().filter(|v| !pool.iter().any(|p| p.vr == v.vr)).collect();
                    if other.is_empty() {
                        nv += 1;
                        exp.get_or_insert(Expect::error());
                    } else {
                        let o = pk.one_of(&other);
                        let i = pk.pick(vrs.len());
                        vrs[i] = o.vr;
                        exp.get_or_insert(Expect::error_naming(vec![o.name.clone()]));
                    }
                }
            }
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let mark = self.mark();
        let (st, out) = self.values_call(f, &vrs, nv, &[]);
        let what = format!("{}({vrs:?}, nValues {nv})", f.name());
        if self.done(f, what.clone(), &exp, st, mark)? {
            for (i, v) in vars.iter().enumerate() {
                let x = out[i];
                if v.ty == VarType::Boolean && x != 0.0 && x != 1.0 {
                    return Err(self.fail(&format!("{what}: {} reads {x}, not a C bool", v.name)));
                }
                if !x.is_finite() {
                    return Err(self.fail(&format!("{what}: {} reads {x}", v.name)));
                }
                if let Some(known) = self.m.values.as_ref().and_then(|m| m.get(&v.vr)) {
                    self.cov.values_compared += 1;
                    if value_bits(v.ty, x) != *known {
                        return Err(
                            self.fail(&format!("{what}: {} reads {x}, the reference holds bits {known:#x}", v.name))
                        );
                    }
                }
            }
        }
        Ok(())
    }

    /// A getter of a type the FMU has no variable of: any value reference is unknown.
    fn get_unknown(&mut self, f: F3, pk: &mut Picker) -> Result<(), String> {
        let u = pk.one_of(&self.f.unknown_vrs);
        let exp = self.state_exp(f).unwrap_or(Expect::error_naming(vec![u.to_string()]));
        let mark = self.mark();
        let (st, _) = self.values_call(f, &[u], 1, &[0.0]);
        self.done(f, format!("{}([{u}])", f.name()), &exp, st, mark).map(|_| ())
    }

    fn set_values(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let pool = self.vars_of(f);
        if pool.is_empty() {
            return self.get_unknown(f, pk);
        }
        let s = self.m.state;
        let settable_pool: Vec<&VarInfo> = pool.iter().copied().filter(|v| settable(v, s)).collect();
        let mut exp = self.state_exp(f);
        let vars =
            if settable_pool.is_empty() { Self::pick_vars(&pool, pk) } else { Self::pick_vars(&settable_pool, pk) };
        let mut vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let mut values: Vec<f64> = vars.iter().map(|v| Self::good_value(v, pk)).collect();
        let mut nv = vrs.len();
        if settable_pool.is_empty() && exp.is_none() {
            // Nothing of this type may be written now: a refusal naming the variable.
            exp = Some(Expect::error_naming(vars.iter().map(|v| v.name.clone())));
        }
        if !good && !settable_pool.is_empty() {
            match pk.pick(4) {
                0 => {
                    let u = pk.one_of(&self.f.unknown_vrs);
                    let i = pk.pick(vrs.len());
                    vrs[i] = u;
                    exp.get_or_insert(Expect::error_naming(vec![u.to_string()]));
                }
                1 => {
                    nv = Self::wrong_nv(vrs.len(), pk);
                    exp.get_or_insert(Expect::error());
                }
                2 => {
                    let i = pk.pick(vars.len());
                    match Self::bad_value(vars[i], pk) {
                        Some(x) => {
                            values[i] = x;
                            exp.get_or_insert(Expect::error_naming(vec![vars[i].name.clone()]));
                        }
                        None => {
                            nv += 1;
                            exp.get_or_insert(Expect::error());
                        }
                    }
                }
                _ => {
                    // A variable not settable in this state (e.g. an output).
                    let fixed: Vec<&VarInfo> = pool.iter().copied().filter(|v| !settable(v, s)).collect();
                    if fixed.is_empty() {
                        nv += 1;
                        exp.get_or_insert(Expect::error());
                    } else {
                        let o = pk.one_of(&fixed);
                        let i = pk.pick(vrs.len());
                        if !vrs.contains(&o.vr) {
                            vrs[i] = o.vr;
                        }
                        exp.get_or_insert(Expect::error_naming(vec![o.name.clone()]));
                    }
                }
            }
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let mark = self.mark();
        let (st, _) = self.values_call(f, &vrs, nv, &values);
        let what = format!("{}({vrs:?}, {values:?}, nValues {nv})", f.name());
        if self.done(f, what, &exp, st, mark)? {
            if let Some(m) = self.m.values.as_mut() {
                // (A state's start value is not kept: the dynamics change it.)
                let kept = vars.iter().zip(&values).filter(|(v, _)| known_value(v));
                for (v, x) in kept {
                    let x = if v.ty == VarType::Boolean && *x != 0.0 { 1.0 } else { *x };
                    m.insert(v.vr, value_bits(v.ty, x));
                }
            }
            if s == S3::InitializationMode {
                // Initial states follow from parameters.
                self.m.x = None;
            }
        }
        Ok(())
    }

    fn debug_logging(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let on = pk.pick(2) as fmi3Boolean;
        let n = pk.pick(3);
        let cats = &self.f.categories;
        let mut names: Vec<CString> =
            (0..n).map(|_| CString::new(cats[pk.pick(cats.len())].as_str()).unwrap()).collect();
        let mut exp = self.state_exp(F3::SetDebugLogging);
        if !good {
            names.push(CString::new("logNothingSuchDeclared").unwrap());
            exp.get_or_insert(Expect::error_naming(vec!["logNothingSuchDeclared".into()]));
        }
        let ptrs: Vec<fmi3String> = names.iter().map(|s| s.as_ptr()).collect();
        let exp = exp.unwrap_or(Expect::Ok);
        let mark = self.mark();
        let st = unsafe { (self.api.set_debug_logging)(self.c, on, ptrs.len(), ptrs.as_ptr()) };
        self.done(F3::SetDebugLogging, format!("fmi3SetDebugLogging({on}, {names:?})"), &exp, st, mark).map(|_| ())
    }

    fn enter_initialization(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let start = pk.one_of(self.f.start_times());
        let stop_defined = pk.pick(2) == 0;
        let stop = start + pk.one_of(&[1.0, 10.0, 100.0]);
        let tol_defined = pk.pick(3) == 0;
        let tol = pk.one_of(&[1e-4, 1e-6, 1e-8]);
        let (mut start_, mut stop_, mut tol_, mut stop_d, mut tol_d) = (start, stop, tol, stop_defined, tol_defined);
        let mut exp = self.state_exp(F3::EnterInitializationMode);
        if !good {
            match pk.pick(3) {
                0 => start_ = pk.one_of(&bad_reals(None)),
                1 => {
                    stop_d = true;
                    stop_ = pk.one_of(&[start - 1.0, f64::NAN, f64::INFINITY]);
                }
                _ => {
                    tol_d = true;
                    tol_ = pk.one_of(&[0.0, -1e-6, f64::NAN]);
                }
            }
            exp.get_or_insert(Expect::error());
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let mark = self.mark();
        let st =
            unsafe { (self.api.enter_initialization_mode)(self.c, tol_d as u8, tol_, start_, stop_d as u8, stop_) };
        let what = format!("fmi3EnterInitializationMode(tol {tol_d} {tol_}, start {start_}, stop {stop_d} {stop_})");
        if self.done(F3::EnterInitializationMode, what, &exp, st, mark)? {
            self.m.state = S3::InitializationMode;
            self.m.time = start_;
            self.m.stop = stop_d.then_some(stop_);
        }
        Ok(())
    }

    fn do_step(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let t = self.m.time;
        let fits = |h: f64| self.f.max_step.is_none_or(|m| h <= m) && self.m.stop.is_none_or(|s| t + h <= s);
        let steps: Vec<f64> = self.f.good_steps.iter().copied().filter(|h| fits(*h)).collect();
        let mut exp = self.state_exp(F3::DoStep);
        let (mut tc, mut h) = (t, steps.first().copied().unwrap_or(0.01));
        if !steps.is_empty() {
            h = pk.one_of(&steps);
        } else if exp.is_none() {
            // At the stop time: any step passes it.
            exp = Some(Expect::error());
        }
        if !good {
            match pk.pick(3) {
                0 => h = pk.one_of(&[0.0, -0.01, f64::NAN, f64::INFINITY]),
                1 => tc = pk.one_of(&[t + 1.0, t - 0.5, f64::NAN]),
                _ => {
                    let over = [self.f.max_step.map(|m| m * 10.0), self.m.stop.map(|s| s - t + 0.5)];
                    h = over.iter().flatten().copied().next().unwrap_or(f64::NAN);
                }
            }
            exp.get_or_insert(Expect::error());
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let (mut ev, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let nsp = pk.pick(2) as u8;
        let mark = self.mark();
        let st = unsafe { (self.api.do_step)(self.c, tc, h, nsp, &mut ev, &mut term, &mut early, &mut last) };
        let what = format!("fmi3DoStep({tc}, {h})");
        if self.done(F3::DoStep, what.clone(), &exp, st, mark)? {
            let end = t + h;
            let tol = 1e-9 * end.abs().max(1.0);
            // A model's request to stop ends the step early, within it.
            let last_fits = match term {
                0 => (last - end).abs() <= tol,
                1 => last >= t - tol && last <= end + tol,
                _ => false,
            };
            if ev != 0 || early != 0 || !last_fits {
                return Err(self.fail(&format!(
                    "{what}: eventHandlingNeeded {ev}, earlyReturn {early}, terminateSimulation {term}, lastSuccessfulTime {last} (step end {end})"
                )));
            }
            self.m.time = last;
            if self.f.ni() > 0 {
                // State events inside the step may change parameters the
                // model owns (a ball at rest turns gravity off).
                self.forget_owned_values();
            }
            if term == 1 {
                self.m.state = S3::StepDiscarded;
                self.cov.terminations += 1;
            } else {
                self.cov.steps_ok += 1;
            }
        }
        Ok(())
    }

    fn set_time(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let mut t = self.m.time + if pk.pick(4) == 0 { 0.0 } else { pk.one_of(self.me_steps()) };
        // A master does not pass an announced time event, and does not move
        // time forward before the event iteration has told it the next one
        // (Event Mode after initialization: the FMU's answer to a passed
        // event is not defined then).
        match self.m.next_event {
            Some(te) => t = t.min(te.max(self.m.time)),
            None if self.m.state == S3::EventMode && !self.m.updated => t = t.min(self.m.time),
            None => {}
        }
        let mut exp = self.state_exp(F3::SetTime);
        if !good {
            t = pk.one_of(&bad_reals(None));
            exp.get_or_insert(Expect::error());
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let mark = self.mark();
        let st = unsafe { (self.api.set_time)(self.c, t) };
        if self.done(F3::SetTime, format!("fmi3SetTime({t})"), &exp, st, mark)? {
            self.m.time = t;
        }
        Ok(())
    }

    fn set_continuous_states(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let nx = self.f.nx();
        let Some(x0) = self.m.x.clone().filter(|_| allowed(self.kind, self.m.state, F3::SetContinuousStates)) else {
            // Not known (or not legal): read them first, or expect the refusal.
            if allowed(self.kind, self.m.state, F3::GetContinuousStates) {
                return self.get_vector(F3::GetContinuousStates, true, pk).map(|_| ());
            }
            let exp = self.state_exp(F3::SetContinuousStates).unwrap_or(Expect::Ok);
            let x = vec![1.0; nx];
            let mark = self.mark();
            let st = unsafe { (self.api.set_continuous_states)(self.c, x.as_ptr(), nx) };
            return self
                .done(F3::SetContinuousStates, "fmi3SetContinuousStates(ones)".into(), &exp, st, mark)
                .map(|_| ());
        };
        // A small move of the known states (a step of the master's integrator).
        let mut x: Vec<f64> = x0.iter().map(|xi| xi + 1e-6 * pk.frac() * xi.abs().max(1e-3)).collect();
        let mut n = nx;
        let mut exp = None;
        if !good {
            if pk.pick(2) == 0 && nx > 0 {
                let i = pk.pick(nx);
                x[i] = pk.one_of(&bad_reals(None));
            } else {
                n = Self::wrong_nv(nx, pk);
                if n == nx {
                    // (nx = 0: a longer array)
                    n += 1;
                }
            }
            exp = Some(Expect::error());
        }
        let exp = exp.unwrap_or(Expect::Ok);
        x.resize(nx + 1, 0.0);
        let mark = self.mark();
        let st = unsafe { (self.api.set_continuous_states)(self.c, x.as_ptr(), n) };
        x.truncate(nx);
        if self.done(F3::SetContinuousStates, format!("fmi3SetContinuousStates({x:?}, {n})"), &exp, st, mark)? {
            self.m.x = Some(x);
        }
        Ok(())
    }

    /// One of the vector getters (`good`: with the right length); the values on fmi3OK.
    fn get_vector(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<Option<Vec<f64>>, String> {
        let want = if f == F3::GetEventIndicators { self.f.ni() } else { self.f.nx() };
        let mut n = want;
        let mut exp = self.state_exp(f);
        if !good {
            n = Self::wrong_nv(want, pk).max(if want == 0 { 1 } else { 0 });
            if n == want {
                n += 1;
            }
            exp.get_or_insert(Expect::error());
        }
        let exp = exp.unwrap_or(Expect::Ok);
        let mut out = vec![f64::NAN; n.max(want) + 1];
        let (a, c) = (self.api, self.c);
        let g = match f {
            F3::GetContinuousStateDerivatives => a.get_continuous_state_derivatives,
            F3::GetEventIndicators => a.get_event_indicators,
            F3::GetContinuousStates => a.get_continuous_states,
            _ => a.get_nominals_of_continuous_states,
        };
        let mark = self.mark();
        let st = unsafe { g(c, out.as_mut_ptr(), n) };
        let what = format!("{}(n {n})", f.name());
        if self.done(f, what.clone(), &exp, st, mark)? {
            let out = &out[..want];
            if let Some(i) = out.iter().position(|v| !v.is_finite()) {
                return Err(self.fail(&format!("{what}: element {i} is {}", out[i])));
            }
            if f == F3::GetNominalsOfContinuousStates && out.iter().any(|v| *v <= 0.0) {
                return Err(self.fail(&format!("{what}: nominals {out:?} not positive")));
            }
            if f == F3::GetContinuousStates {
                if let Some(known) = &self.m.x {
                    if known.iter().zip(out).any(|(k, o)| k.to_bits() != o.to_bits()) {
                        return Err(self.fail(&format!("{what}: {out:?}, the reference holds {known:?}")));
                    }
                }
                self.m.x = Some(out.to_vec());
            }
            return Ok(Some(out.to_vec()));
        }
        Ok(None)
    }

    fn get_number(&mut self) -> Result<(), String> {
        let f = F3::GetNumberOfContinuousStates;
        let exp = self.state_exp(f).unwrap_or(Expect::Ok);
        let (mut nx, mut ni) = (usize::MAX, usize::MAX);
        let mark = self.mark();
        let st = unsafe { (self.api.get_number_of_continuous_states)(self.c, &mut nx) };
        if self.done(f, "fmi3GetNumberOfContinuousStates".into(), &exp, st, mark)? {
            let st = unsafe { (self.api.get_number_of_event_indicators)(self.c, &mut ni) };
            if nx != self.f.nx() || ni != self.f.ni() || st != OK {
                return Err(self.fail(&format!(
                    "fmi3GetNumberOf...: {nx} states, {ni} event indicators ({st}); the description: {}, {}",
                    self.f.nx(),
                    self.f.ni()
                )));
            }
        }
        Ok(())
    }

    /// fmi3CompletedIntegratorStep; on fmi3OK (enterEventMode, terminateSimulation).
    fn completed_integrator_step(&mut self, no_prior: u8) -> Result<Option<(bool, bool)>, String> {
        let f = F3::CompletedIntegratorStep;
        let exp = self.state_exp(f).unwrap_or(Expect::Ok);
        let (mut ev, mut term) = (7u8, 7u8);
        let mark = self.mark();
        let st = unsafe { (self.api.completed_integrator_step)(self.c, no_prior, &mut ev, &mut term) };
        if !self.done(f, f.name(), &exp, st, mark)? {
            return Ok(None);
        }
        if ev > 1 || term > 1 {
            return Err(self.fail(&format!("fmi3CompletedIntegratorStep: enterEventMode {ev}, terminate {term}")));
        }
        Ok(Some((ev == 1, term == 1)))
    }

    /// fmi3UpdateDiscreteStates until no discrete state needs an update (at
    /// most 20 rounds): every flag a C bool of 0 or 1, a next event time not
    /// before the time; changed continuous states (and parameters the model
    /// owns) unknown after it; a request to stop answered with fmi3Terminate.
    fn update_discrete_states(&mut self) -> Result<(), String> {
        let f = F3::UpdateDiscreteStates;
        for round in 0..20 {
            let exp = self.state_exp(f).unwrap_or(Expect::Ok);
            let mut b = [7u8; 5];
            let mut next = f64::NAN;
            let mark = self.mark();
            let [b0, b1, b2, b3, b4] = &mut b;
            let st = unsafe { (self.api.update_discrete_states)(self.c, b0, b1, b2, b3, b4, &mut next) };
            let what = format!("fmi3UpdateDiscreteStates (round {round})");
            if !self.done(f, what.clone(), &exp, st, mark)? {
                return Ok(());
            }
            let [needs_update, terminate, _nominals_changed, values_changed, next_defined] = b;
            if b.iter().any(|x| *x > 1) || (next_defined == 1 && !(next >= self.m.time)) {
                return Err(self.fail(&format!("{what}: flags {b:?}, next event time {next} at time {}", self.m.time)));
            }
            if values_changed == 1 {
                self.m.x = None;
                self.forget_owned_values();
            }
            self.m.next_event = (next_defined == 1).then_some(next);
            if terminate == 1 {
                self.cov.terminations += 1;
                return self.plain(F3::Terminate);
            }
            if needs_update == 0 {
                self.m.updated = true;
                return Ok(());
            }
        }
        Err(self.fail("fmi3UpdateDiscreteStates: 20 rounds without convergence"))
    }

    /// An event may change parameters the model owns (a ball at rest turns
    /// gravity off): only inputs keep their known values.
    fn forget_owned_values(&mut self) {
        let f: &Profile = self.f;
        if let Some(values) = self.m.values.as_mut() {
            values.retain(|vr, _| f.var(*vr).is_some_and(|v| v.causality == Causality::Input));
        }
    }

    /// The Euler steps of ME sequences.
    fn me_steps(&self) -> &'a [f64] {
        let f: &'a Profile = self.f;
        f.me.as_ref().map_or(&[0.01][..], |m| &m.steps)
    }

    /// One explicit Euler step of a master in Continuous-Time Mode, to the
    /// next time event at most; a state event (an indicator changing sign),
    /// a time event or the FMU's enterEventMode leads through Event Mode
    /// back to Continuous-Time Mode, a request to stop to fmi3Terminate.
    fn integrate(&mut self, h: f64, pk: &mut Picker) -> Result<(), String> {
        let t = self.m.time;
        let x = match self.m.x.clone() {
            Some(x) => x,
            None => match self.get_vector(F3::GetContinuousStates, true, pk)? {
                Some(x) => x,
                None => return Ok(()),
            },
        };
        let Some(dx) = self.get_vector(F3::GetContinuousStateDerivatives, true, pk)? else { return Ok(()) };
        let (mut t1, mut time_event) = (t + h, false);
        if let Some(te) = self.m.next_event {
            if te <= t1 {
                (t1, time_event) = (te.max(t), true);
            }
        }
        let mark = self.mark();
        let st = unsafe { (self.api.set_time)(self.c, t1) };
        if !self.done(F3::SetTime, format!("fmi3SetTime({t1}) (integrator)"), &Expect::Ok, st, mark)? {
            return Ok(());
        }
        self.m.time = t1;
        let x1: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + (t1 - t) * d).collect();
        let mark = self.mark();
        let st = unsafe { (self.api.set_continuous_states)(self.c, x1.as_ptr(), x1.len()) };
        let what = format!("fmi3SetContinuousStates({x1:?}) (integrator)");
        if !self.done(F3::SetContinuousStates, what, &Expect::Ok, st, mark)? {
            return Ok(());
        }
        self.m.x = Some(x1);
        let mut state_event = false;
        if self.f.ni() > 0 {
            let Some(z) = self.get_vector(F3::GetEventIndicators, true, pk)? else { return Ok(()) };
            if let Some(z0) = &self.m.z {
                state_event = z0.iter().zip(&z).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
            }
            self.m.z = Some(z);
        }
        let Some((step_event, stop)) = self.completed_integrator_step(1)? else { return Ok(()) };
        self.cov.steps_ok += 1;
        if stop {
            self.cov.terminations += 1;
            return self.plain(F3::Terminate);
        }
        if state_event || time_event || step_event {
            self.plain(F3::EnterEventMode)?;
            if self.m.state != S3::EventMode {
                return Ok(());
            }
            self.cov.events += 1;
            self.cov.state_events += state_event as u64;
            self.cov.time_events += time_event as u64;
            self.update_discrete_states()?;
            if self.m.state == S3::EventMode {
                self.plain(F3::EnterContinuousTimeMode)?;
            }
            self.m.z = None;
        }
        Ok(())
    }

    fn fmu_state(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let (a, c) = (self.api, self.c);
        let mark = self.mark();
        match f {
            F3::GetFMUState => {
                if self.states.len() >= 4 {
                    return self.fmu_state(F3::FreeFMUState, true, pk);
                }
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = unsafe { (a.get_fmu_state)(c, &mut s) };
                if self.done(f, f.name(), &Expect::Ok, st, mark)? {
                    if s.is_null() {
                        return Err(self.fail("fmi3GetFMUState: fmi3OK and NULL"));
                    }
                    self.states.push((s, self.m.clone()));
                }
            }
            F3::SetFMUState => {
                if self.states.is_empty() && good {
                    return self.fmu_state(F3::GetFMUState, true, pk);
                }
                let pick = (!self.states.is_empty() && good).then(|| pk.pick(self.states.len()));
                let s = pick.map_or(ptr::null_mut(), |i| self.states[i].0);
                let exp = if pick.is_some() { Expect::Ok } else { Expect::error() };
                let st = unsafe { (a.set_fmu_state)(c, s) };
                if self.done(f, format!("fmi3SetFMUState({pick:?})"), &exp, st, mark)? {
                    self.m = self.states[pick.unwrap()].1.clone();
                    self.cov.states_restored += 1;
                }
            }
            F3::FreeFMUState => {
                // Freeing NULL is a no-op (the standard: "If *FMUState is NULL, the call is ignored").
                let pick = (!self.states.is_empty() && pk.pick(4) != 0).then(|| pk.pick(self.states.len()));
                let mut s = pick.map_or(ptr::null_mut(), |i| self.states[i].0);
                let st = unsafe { (a.free_fmu_state)(c, &mut s) };
                if let Some(i) = pick {
                    self.states.remove(i);
                }
                if self.done(f, format!("fmi3FreeFMUState({pick:?})"), &Expect::Ok, st, mark)? && !s.is_null() {
                    return Err(self.fail("fmi3FreeFMUState: the pointer was not set to NULL"));
                }
            }
            F3::SerializeFMUState => {
                if self.states.is_empty() {
                    return self.fmu_state(F3::GetFMUState, true, pk);
                }
                let i = pk.pick(self.states.len());
                let (s, snapshot) = (self.states[i].0, self.states[i].1.clone());
                let mut size = 0usize;
                let st = unsafe { (a.serialized_fmu_state_size)(c, s, &mut size) };
                if !self.done(f, "fmi3SerializedFMUStateSize".into(), &Expect::Ok, st, mark)? {
                    return Ok(());
                }
                let short = !good && size > 0;
                let mut bytes = vec![0u8; size];
                let exp = if short { Expect::error() } else { Expect::Ok };
                let mark = self.mark();
                let st = unsafe { (a.serialize_fmu_state)(c, s, bytes.as_mut_ptr(), size - short as usize) };
                if self.done(f, format!("fmi3SerializeFMUState({i}, {size})"), &exp, st, mark)? {
                    if self.blobs.len() >= 3 {
                        self.blobs.remove(0);
                    }
                    self.blobs.push((bytes, snapshot));
                }
            }
            _ => {
                if self.blobs.is_empty() {
                    return self.fmu_state(F3::SerializeFMUState, true, pk);
                }
                if self.states.len() >= 4 {
                    return self.fmu_state(F3::FreeFMUState, true, pk);
                }
                let i = pk.pick(self.blobs.len());
                let mut bytes = self.blobs[i].0.clone();
                let snapshot = self.blobs[i].1.clone();
                let mut exp = Expect::Ok;
                if !good && !bytes.is_empty() {
                    if pk.pick(2) == 0 {
                        bytes.truncate(pk.pick(bytes.len()));
                    } else {
                        let at = pk.pick(bytes.len());
                        bytes[at] ^= 1 << pk.pick(8);
                    }
                    exp = Expect::error();
                }
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = unsafe { (a.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut s) };
                if self.done(f, format!("fmi3DeserializeFMUState({i}, {} bytes)", bytes.len()), &exp, st, mark)? {
                    if s.is_null() {
                        return Err(self.fail("fmi3DeserializeFMUState: fmi3OK and NULL"));
                    }
                    self.states.push((s, snapshot));
                } else if !s.is_null() {
                    return Err(self.fail("fmi3DeserializeFMUState: fmi3Error and an FMU state"));
                } else if !good {
                    self.cov.corrupt_states_rejected += 1;
                }
            }
        }
        Ok(())
    }

    /// Free every FMU state and the instance.
    pub fn finish(mut self) -> Result<Coverage, String> {
        for (mut s, _) in std::mem::take(&mut self.states) {
            let st = unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
            if st != OK {
                return Err(self.fail(&format!("fmi3FreeFMUState at the end: {st}")));
            }
        }
        unsafe { (self.api.free_instance)(self.c) };
        self.c = ptr::null_mut();
        Ok(self.cov.clone())
    }
}

impl Drop for Driver3<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            for (mut s, _) in std::mem::take(&mut self.states) {
                unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
            }
            unsafe { (self.api.free_instance)(self.c) };
        }
    }
}

/// One sequence: instantiate, the operations, free; then no allocation of
/// this thread may be left (needs `CountingAlloc`).
pub fn run_sequence3(
    api: &Fmi3Api,
    f: &Profile,
    kind: Kind,
    logging: bool,
    ops: &[OpWords],
) -> Result<Coverage, String> {
    leak_checked("the sequence", || {
        let mut d = Driver3::new(api, f, kind, logging)?;
        for op in ops {
            d.op(*op)?;
        }
        d.finish()
    })
}

/// `cases` random sequences of `len` operations on instances of `kind`
/// (see [`crate::runner::random_sequences`] for the environment
/// variables); the run must have seen the events `needs` asks for.
pub fn random_call_sequences3(
    name: &str,
    api: &Fmi3Api,
    f: &Profile,
    kind: Kind,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
    needs: Events,
) {
    assert!(counting_installed(), "{name}: install CountingAlloc as #[global_allocator]");
    let caps = match kind {
        Kind::CoSimulation => {
            f.caps.as_ref().map(|c| (c.can_get_and_set_fmu_state, c.can_serialize_fmu_state, c.has_event_mode))
        }
        Kind::ModelExchange => {
            f.me.as_ref().map(|m| (m.caps.can_get_and_set_fmu_state, m.caps.can_serialize_fmu_state, false))
        }
    };
    let caps = caps.unwrap_or_else(|| panic!("{name}: the description has no {kind:?} element"));
    assert!(caps.0 && caps.1 && !caps.2, "{name}: needs FMU states and no Event Mode in co-simulation: {caps:?}");
    // Warm-up: lazily allocated statics of the FMU and std are not leaks.
    let _ = run_sequence3(api, f, kind, true, &warm_up_ops());
    let logging = |ops: &[OpWords]| ops.first().is_some_and(|o| o.1 % 2 == 0);
    random_sequences(
        name,
        cases,
        len,
        |ops| run_sequence3(api, f, kind, logging(ops), ops),
        |cov| {
            // (The functions of the interface: those some state allows.)
            let functions: Vec<(usize, String)> = ALL_F3
                .iter()
                .filter(|f| ALL_S3.iter().any(|s| allowed(kind, *s, **f)))
                .map(|f| (f.index(), f.name()))
                .collect();
            cov.report(name, &S3::names(), &functions)
        },
        |cov| assert_meaningful(cov, kind, f, needs),
    );
}

/// The run went where it should: the main states of `kind` reached often
/// (2 % of the calls at least), Error below 10 %, every function legal in
/// `kind` answered fmi3OK at least once and every one refused at least
/// once, and the events `needs` asks for seen.
pub fn assert_meaningful(cov: &Coverage, kind: Kind, p: &Profile, needs: Events) {
    let main: &[S3] = match kind {
        Kind::CoSimulation => &[S3::Instantiated, S3::InitializationMode, S3::StepMode, S3::Terminated],
        Kind::ModelExchange => {
            &[S3::Instantiated, S3::InitializationMode, S3::EventMode, S3::ContinuousTimeMode, S3::Terminated]
        }
    };
    let main: Vec<(usize, String)> = main.iter().map(|s| (s.index(), format!("{s:?}"))).collect();
    cov.assert_states(&main, 0.02, S3::Error.index());
    for f in ALL_F3 {
        let can_succeed = ALL_S3.iter().any(|s| allowed(kind, *s, f));
        let is_set = matches!(f, F3::SetFloat64 | F3::SetInt32 | F3::SetInt64 | F3::SetBoolean);
        let settable_somewhere =
            Driver3::pool_of(p, f).iter().any(|v| ALL_S3.iter().any(|s| allowed(kind, *s, f) && settable(v, *s)));
        if can_succeed && has_variables_for(p, f) && (!is_set || settable_somewhere) {
            assert!(cov.ok_by_function[f.index()] > 0, "{} never answered fmi3OK", f.name());
        }
        // Legal everywhere and without a bad argument the driver passes: never refused.
        let refusable = !matches!(f, F3::Reset | F3::GetFMUState | F3::FreeFMUState | F3::GetNumberOfContinuousStates);
        if refusable {
            assert!(cov.error_by_function[f.index()] > 0, "{} was never refused", f.name());
        }
    }
    cov.assert_events(needs);
}

// ===========================================================================
// Memory
// ===========================================================================

/// The FMI 3.0 co-simulation [`Cycle`] of one instance: good inputs of run
/// `i`, steps of 10 ms; every call must answer fmi3OK, or fmi3Error naming
/// the call (and the variable) where the variant makes a bad one.
struct Cs3Cycle<'a> {
    d: Driver3<'a>,
    i: usize,
    inputs: Vec<&'a VarInfo>,
    t: f64,
}

impl Cs3Cycle<'_> {
    fn ok(&self, st: fmi3Status, what: &str) -> Result<(), String> {
        if st == OK {
            Ok(())
        } else {
            Err(format!("{what}: status {st}: {:?}", self.d.log.entries().last()))
        }
    }
    /// `st` must be fmi3Error with a message since `mark` naming `function` and one of `names`.
    fn refused(&self, st: fmi3Status, mark: usize, function: &str, names: &[&str]) -> Result<(), String> {
        let exp = Expect::error_naming(names.iter().map(|n| n.to_string()));
        match judge(&exp, st, &self.d.log.since(mark), function, None, ERROR) {
            Some(p) => Err(format!("{function}: {p}")),
            None => Ok(()),
        }
    }
    fn set_inputs(&self, k: usize) -> Result<(), String> {
        let vrs: Vec<u32> = self.inputs.iter().map(|v| v.vr).collect();
        let u: Vec<f64> = self.inputs.iter().map(|v| good_value(v, self.i, k)).collect();
        self.ok(
            unsafe { (self.d.api.set_float64)(self.d.c, vrs.as_ptr(), vrs.len(), u.as_ptr(), u.len()) },
            "fmi3SetFloat64",
        )
    }
}

impl Cycle for Cs3Cycle<'_> {
    fn illegal_call(&mut self) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        let cats: Vec<CString> = self.d.f.categories.iter().map(|s| CString::new(s.as_str()).unwrap()).collect();
        let ptrs: Vec<fmi3String> = cats.iter().map(|s| s.as_ptr()).collect();
        self.ok(unsafe { (a.set_debug_logging)(c, 1, ptrs.len(), ptrs.as_ptr()) }, "fmi3SetDebugLogging")?;
        let mark = self.d.mark();
        let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let st = unsafe { (a.do_step)(c, 0.0, 0.01, 1, &mut ev, &mut term, &mut early, &mut last) };
        self.refused(st, mark, "fmi3DoStep", &[]).map_err(|e| format!("before initialization: {e}"))?;
        self.ok(unsafe { (a.reset)(c) }, "fmi3Reset")
    }
    fn initialize(&mut self) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        self.set_inputs(0)?;
        self.ok(unsafe { (a.enter_initialization_mode)(c, 0, 0.0, 0.0, 0, 0.0) }, "fmi3EnterInitializationMode")?;
        self.ok(unsafe { (a.exit_initialization_mode)(c) }, "fmi3ExitInitializationMode")?;
        self.t = 0.0;
        Ok(())
    }
    fn step(&mut self, k: usize) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        self.set_inputs(k)?;
        let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        self.ok(unsafe { (a.do_step)(c, self.t, 0.01, 1, &mut ev, &mut term, &mut early, &mut last) }, "fmi3DoStep")?;
        self.t += 0.01;
        let outputs: Vec<u32> = self.d.f.outputs();
        let mut y = vec![0.0; outputs.len()];
        self.ok(
            unsafe { (a.get_float64)(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr(), y.len()) },
            "fmi3GetFloat64",
        )
    }
    fn state_round_trip(&mut self) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        let mut s: fmi3FMUState = ptr::null_mut();
        unsafe {
            self.ok((a.get_fmu_state)(c, &mut s), "fmi3GetFMUState")?;
            let mut size = 0;
            self.ok((a.serialized_fmu_state_size)(c, s, &mut size), "fmi3SerializedFMUStateSize")?;
            let mut bytes = vec![0u8; size];
            self.ok((a.serialize_fmu_state)(c, s, bytes.as_mut_ptr(), size), "fmi3SerializeFMUState")?;
            let mut s2: fmi3FMUState = ptr::null_mut();
            self.ok((a.deserialize_fmu_state)(c, bytes.as_ptr(), size, &mut s2), "fmi3DeserializeFMUState")?;
            self.ok((a.set_fmu_state)(c, s2), "fmi3SetFMUState")?;
            self.ok((a.free_fmu_state)(c, &mut s2), "fmi3FreeFMUState")?;
            self.ok((a.free_fmu_state)(c, &mut s), "fmi3FreeFMUState")
        }
    }
    fn reject_and_reset(&mut self) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        if let Some(v) = self.inputs.first() {
            let mark = self.d.mark();
            let st = unsafe { (a.set_float64)(c, &v.vr, 1, &f64::NAN, 1) };
            self.refused(st, mark, "fmi3SetFloat64", &[&v.name]).map_err(|e| format!("{} = NaN: {e}", v.name))?;
        }
        self.ok(unsafe { (a.reset)(c) }, "fmi3Reset")
    }
    fn terminate(&mut self) -> Result<(), String> {
        let (a, c) = (self.d.api, self.d.c);
        self.ok(unsafe { (a.terminate)(c) }, "fmi3Terminate")?;
        self.ok(unsafe { (a.reset)(c) }, "fmi3Reset")
    }
}

/// One FMI 3.0 co-simulation lifecycle: instantiate, initialize, 20 steps,
/// terminate, reset, free; variant `i % 4` of [`run_cycle`].
pub fn lifecycle3(api: &Fmi3Api, f: &Profile, i: usize) -> Result<(), String> {
    let d = Driver3::new(api, f, Kind::CoSimulation, i % 4 == 3)?;
    let inputs = f
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real && v.good.0 <= v.good.1)
        .collect();
    let mut c = Cs3Cycle { d, i, inputs, t: 0.0 };
    run_cycle(&mut c, i, 20)?;
    c.d.finish().map(|_| ())
}

/// The memory test of FMI 3.0 co-simulation [`lifecycle3`]s (see
/// [`crate::memory::memory_test`]).
pub fn memory_test3(api: &Fmi3Api, f: &Profile, max_rss_growth: usize) {
    crate::memory::memory_test(&format!("{} (FMI 3.0)", f.model), max_rss_growth, |i| lifecycle3(api, f, i))
}
