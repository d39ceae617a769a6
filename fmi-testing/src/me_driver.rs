//! The driver of random Model Exchange call sequences: proptest's words
//! become FMI 2.0 Model Exchange calls on one instance (instantiated with
//! fmi2ModelExchange), each checked against the Model Exchange table of the
//! [reference model](crate::reference) (section 3.2.3) and the FMU's
//! description ([`Profile`], [`MeFacts`]).
//!
//! The driver is a small master with its own explicit Euler integrator:
//! setup, initialization, the event iteration (fmi2NewDiscreteStates until
//! no new discrete states are needed), Continuous-Time Mode with
//! fmi2SetTime / fmi2GetDerivatives / fmi2SetContinuousStates /
//! fmi2GetEventIndicators / fmi2CompletedIntegratorStep, state events (a
//! sign change of an indicator) and time events (nextEventTime), inputs set
//! in Continuous-Time Mode, FMU states taken and restored anywhere.
//!
//! Every call has exactly one expected status: fmi2OK for a legal call with
//! good arguments; fmi2Error, with a message naming the function (and the
//! offending variable, `nx` or `ni`), for a call in a state whose row does
//! not allow it or with bad arguments (a non-finite state or time, an array
//! length other than the description's, NULL, a variable the state's
//! footnote does not allow to set, a co-simulation FMU state). The only
//! outcome that depends on the model's numerics is the documented one of
//! [`MeFacts::positive`]: fmi2GetDerivatives fails exactly where such a
//! state is at or below 0.
//!
//! Values are checked too: continuous states read back bit for bit as set,
//! fmi2GetReal of the states and of the state derivatives agrees bit for bit
//! with fmi2GetContinuousStates and fmi2GetDerivatives, nominals are
//! positive, indicators finite, inputs and parameters read back as set,
//! restored FMU states give back their states.

#![allow(clippy::vec_box)]

use crate::coverage::Coverage;
use crate::description::{Causality, VarType};
use crate::expect::judge;
use crate::fmi2::*;
use crate::harness::Fmu;
use crate::log::{callbacks, Log};
use crate::memory::{counting_installed, leak_checked, run_cycle, Cycle};
use crate::profile::{bits, good_value, real_quality, value_bits, MeFacts, Profile, VarInfo};
use crate::reference::{settable, Expect, Function, Next, Quality, RefState, MODEL_EXCHANGE};
use crate::runner::{random_sequences, warm_up_ops, weighted, OpWords, Picker};
use crate::serial::SerialLayout;
use std::ffi::CString;
use std::ptr;

/// What the reference knows about the Model Exchange instance.
#[derive(Debug, Clone, PartialEq)]
pub struct MeMeta {
    pub state: RefState,
    pub time: f64,
    pub setup_done: bool,
    /// The continuous states, when known (set, or read since the last change).
    pub x: Option<Vec<f64>>,
    /// The event indicators after the last completed step (state events).
    pub z: Option<Vec<f64>>,
    /// The next time event the FMU announced.
    pub next_event: Option<f64>,
    /// Known values of parameters and inputs (bits), by index into [`Profile::vars`].
    pub values: Vec<Option<u64>>,
}

impl MeMeta {
    pub fn instantiated(p: &Profile) -> MeMeta {
        MeMeta {
            state: RefState::Instantiated,
            time: 0.0,
            setup_done: false,
            x: None,
            z: None,
            next_event: None,
            values: p.start_bits(),
        }
    }
}

struct Snap {
    ptr: fmi2FMUstate,
    meta: MeMeta,
}

/// The kinds of operation, weighted in [`KINDS`].
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// Towards Continuous-Time Mode, then integrator steps.
    Advance,
    Integrate,
    SetInput,
    /// Set a tunable parameter in Event Mode (legal there).
    EventSet,
    GetAll,
    Arrays,
    Consistency,
    EventIteration,
    SetTimeSame,
    GetState,
    SetState,
    RoundTrip,
    CsState,
    Terminate,
    Reset,
    /// A state of the model's documented undefined domain (MeFacts::positive).
    WildStates,
    Bad,
    Recover,
    InError,
}

const KINDS: [(Kind, u32); 17] = [
    (Kind::Advance, 24),
    (Kind::Integrate, 22),
    (Kind::SetInput, 8),
    (Kind::EventSet, 3),
    (Kind::GetAll, 4),
    (Kind::Arrays, 4),
    (Kind::Consistency, 4),
    (Kind::EventIteration, 4),
    (Kind::SetTimeSame, 1),
    (Kind::GetState, 3),
    (Kind::SetState, 3),
    (Kind::RoundTrip, 3),
    (Kind::CsState, 1),
    (Kind::Terminate, 2),
    (Kind::Reset, 1),
    (Kind::WildStates, 1),
    (Kind::Bad, 10),
];

const ERROR_KINDS: [(Kind, u32); 2] = [(Kind::Recover, 85), (Kind::InError, 15)];

fn kind_of(selector: u16, state: RefState) -> Kind {
    let table: &[(Kind, u32)] = if state == RefState::Error { &ERROR_KINDS } else { &KINDS };
    weighted(selector, table)
}

/// The Model Exchange driver of one FMU.
pub struct MeDriver<'a> {
    api: &'a Fmi2Api,
    p: &'a Profile,
    me: &'a MeFacts,
    c: fmi2Component,
    log: Box<Log>,
    _functions: Box<fmi2CallbackFunctions>,
    old_logs: Vec<Box<Log>>,
    r: MeMeta,
    snaps: Vec<Snap>,
    trace: Vec<String>,
    failure: Option<String>,
    pub cov: Coverage,
}

impl<'a> MeDriver<'a> {
    /// A new instance (fmi2ModelExchange), with debug logging `logging_on`.
    pub fn new(api: &'a Fmi2Api, p: &'a Profile, logging_on: bool) -> MeDriver<'a> {
        let me = p.me.as_ref().expect("a description with <ModelExchange>");
        let log = Box::new(Log::declaring(&p.categories));
        let functions = Box::new(callbacks(&log));
        let c = unsafe {
            (api.instantiate)(
                c"me".as_ptr(),
                FMI2_MODEL_EXCHANGE,
                p.guid.as_ptr(),
                ptr::null(),
                &*functions,
                FMI2_FALSE,
                logging_on as fmi2Boolean,
            )
        };
        let mut d = MeDriver {
            api,
            p,
            me,
            c,
            log,
            _functions: functions,
            old_logs: Vec::new(),
            r: MeMeta::instantiated(p),
            snaps: Vec::new(),
            trace: vec!["fmi2Instantiate(fmi2ModelExchange)".into()],
            failure: None,
            cov: Coverage::one_case(),
        };
        if c.is_null() {
            d.fail(format!("fmi2Instantiate(fmi2ModelExchange) returned NULL: {:?}", d.log.entries()));
        }
        d
    }

    fn fail(&mut self, msg: String) {
        if self.failure.is_none() {
            let log = self.log.entries();
            let n = log.len();
            self.failure = Some(format!("{msg}\nlast log messages: {:?}", &log[n.saturating_sub(3)..]));
        }
    }

    fn ok_so_far(&self) -> bool {
        self.failure.is_none()
    }

    fn state(&self) -> RefState {
        self.r.state
    }

    fn by_table(&self, f: Function, bad: bool) -> Expect {
        if !f.me_legal_in(self.state()) || bad {
            Expect::error()
        } else {
            Expect::Ok
        }
    }

    /// Record a call, check its status and what it logged, move the
    /// reference model by the Model Exchange table. True on fmi2OK as expected.
    fn done(&mut self, mark: usize, f: Function, what: &str, exp: &Expect, got: fmi2Status) -> bool {
        let state = self.r.state;
        let why = match exp {
            Expect::OkOrError { why, .. } => Some(*why),
            _ => None,
        };
        self.cov.count(Some(state.index()), f.index(), got, why);
        self.trace.push(format!("{what} in {state:?} -> {got} (expected {exp:?})"));
        let fine = match judge(exp, got, &self.log.since(mark), f.name(), None, crate::expect::WARNING) {
            Some(p) => {
                self.fail(format!("{what} in {state:?}: {p}"));
                false
            }
            None => {
                self.cov.messages_checked += (got == ERROR) as u64;
                true
            }
        };
        match got {
            OK | WARNING => {
                if let Next::To(s) = f.me_row().next {
                    self.r.state = s;
                }
            }
            ERROR if self.r.state != RefState::Fatal => {
                self.r.state = RefState::Error;
                // A rejected call may have changed anything it was given.
                self.r.x = None;
                self.r.z = None;
            }
            FATAL => self.r.state = RefState::Fatal,
            _ => {}
        }
        fine && got == OK
    }

    // --- the common calls ----------------------------------------------------

    fn setup(&mut self, start: f64) {
        let exp = self.by_table(Function::SetupExperiment, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.setup_experiment)(self.c, FMI2_FALSE, 0.0, start, FMI2_FALSE, 0.0) };
        if self.done(mark, Function::SetupExperiment, &format!("fmi2SetupExperiment(start {start})"), &exp, st) {
            self.r.time = start;
            self.r.setup_done = true;
        }
    }

    fn enter_init(&mut self) {
        let exp = self.by_table(Function::EnterInitializationMode, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.enter_initialization_mode)(self.c) };
        self.done(mark, Function::EnterInitializationMode, "fmi2EnterInitializationMode", &exp, st);
    }

    fn exit_init(&mut self) {
        let exp = self.by_table(Function::ExitInitializationMode, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.exit_initialization_mode)(self.c) };
        if self.done(mark, Function::ExitInitializationMode, "fmi2ExitInitializationMode", &exp, st) {
            // The initial states are computed now.
            self.r.x = None;
            self.r.z = None;
        }
    }

    fn terminate(&mut self) {
        let exp = self.by_table(Function::Terminate, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.terminate)(self.c) };
        self.done(mark, Function::Terminate, "fmi2Terminate", &exp, st);
    }

    fn reset(&mut self) {
        let exp = self.by_table(Function::Reset, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.reset)(self.c) };
        if self.done(mark, Function::Reset, "fmi2Reset", &exp, st) {
            self.r = MeMeta::instantiated(self.p);
        }
    }

    // --- Model Exchange calls --------------------------------------------------

    fn enter_event_mode(&mut self) -> bool {
        let exp = self.by_table(Function::EnterEventMode, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.enter_event_mode)(self.c) };
        self.done(mark, Function::EnterEventMode, "fmi2EnterEventMode", &exp, st)
    }

    fn enter_ctm(&mut self) -> bool {
        let exp = self.by_table(Function::EnterContinuousTimeMode, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.enter_continuous_time_mode)(self.c) };
        self.done(mark, Function::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", &exp, st)
    }

    /// fmi2NewDiscreteStates; the event info on fmi2OK.
    fn new_discrete_states(&mut self, null: bool) -> Option<fmi2EventInfo> {
        let exp = self.by_table(Function::NewDiscreteStates, null);
        let mark = self.log.len();
        let mut info = fmi2EventInfo { new_discrete_states_needed: -7, ..fmi2EventInfo::default() };
        let st = unsafe { (self.api.new_discrete_states)(self.c, if null { ptr::null_mut() } else { &mut info }) };
        let what = format!("fmi2NewDiscreteStates({})", if null { "NULL" } else { "info" });
        if !self.done(mark, Function::NewDiscreteStates, &what, &exp, st) {
            return None;
        }
        let flags = [
            info.new_discrete_states_needed,
            info.terminate_simulation,
            info.nominals_of_continuous_states_changed,
            info.values_of_continuous_states_changed,
            info.next_event_time_defined,
        ];
        if flags.iter().any(|b| *b != FMI2_TRUE && *b != FMI2_FALSE) {
            self.fail(format!("{what}: fmi2EventInfo flags other than fmi2True/fmi2False: {info:?}"));
        }
        if info.next_event_time_defined == FMI2_TRUE && !(info.next_event_time >= self.r.time) {
            self.fail(format!("{what}: next event time {} before the time {}", info.next_event_time, self.r.time));
        }
        if info.values_of_continuous_states_changed == FMI2_TRUE {
            self.r.x = None;
            // An event may change parameters the model owns (a ball at rest
            // turns gravity off): only inputs keep their known values.
            for (k, v) in self.p.vars.iter().enumerate() {
                if v.causality != Causality::Input {
                    self.r.values[k] = None;
                }
            }
        }
        self.r.next_event = (info.next_event_time_defined == FMI2_TRUE).then_some(info.next_event_time);
        Some(info)
    }

    /// The event iteration: fmi2NewDiscreteStates until no new discrete
    /// states are needed (at most 20 rounds), then Continuous-Time Mode (or
    /// fmi2Terminate if the model asks to stop).
    fn event_iteration(&mut self) {
        for _ in 0..20 {
            let Some(info) = self.new_discrete_states(false) else { return };
            if info.terminate_simulation == FMI2_TRUE {
                self.cov.terminations += 1;
                self.terminate();
                return;
            }
            if info.new_discrete_states_needed == FMI2_FALSE {
                self.enter_ctm();
                return;
            }
        }
        self.fail("20 event iterations without convergence".into());
    }

    fn set_time(&mut self, t: f64) -> bool {
        let exp = self.by_table(Function::SetTime, !t.is_finite());
        let mark = self.log.len();
        let st = unsafe { (self.api.set_time)(self.c, t) };
        let ok = self.done(mark, Function::SetTime, &format!("fmi2SetTime({t:e})"), &exp, st);
        if ok {
            self.r.time = t;
        }
        ok
    }

    /// fmi2SetContinuousStates with `x` and length `nx` (`None`: NULL).
    fn set_states(&mut self, x: Option<&[f64]>, nx: usize) -> bool {
        let right = nx == self.me.nx();
        let finite = x.is_none_or(|x| x.iter().take(nx).all(|v| v.is_finite()));
        let null = x.is_none() && nx > 0;
        let mut exp = self.by_table(Function::SetContinuousStates, !right || !finite || null);
        if matches!(exp, Expect::Error { .. }) && Function::SetContinuousStates.me_legal_in(self.state()) && !right {
            exp = Expect::error_naming(["nx".to_string()]);
        }
        let mark = self.log.len();
        let st = unsafe { (self.api.set_continuous_states)(self.c, x.map_or(ptr::null(), |x| x.as_ptr()), nx) };
        let what = format!("fmi2SetContinuousStates({x:?}, nx {nx})");
        let ok = self.done(mark, Function::SetContinuousStates, &what, &exp, st);
        if ok {
            self.r.x = Some(x.unwrap_or(&[]).to_vec());
        }
        ok
    }

    /// One of the Real-array getters with length `n` (`null`: a NULL
    /// array). Returns the values on fmi2OK and checks nothing was written past `n`.
    fn get_array(&mut self, f: Function, n: usize, null: bool) -> Option<Vec<f64>> {
        let (right, arg) = match f {
            Function::GetEventIndicators => (self.me.ni, "ni"),
            _ => (self.me.nx(), "nx"),
        };
        let legal = f.me_legal_in(self.state());
        let mut exp = self.by_table(f, n != right || (null && n > 0));
        if legal && n != right {
            exp = Expect::error_naming([arg.to_string()]);
        }
        if legal && n == right && !(null && n > 0) && f == Function::GetDerivatives {
            exp = self.derivatives_expectation();
        }
        const CANARY: f64 = 1.2345e-300;
        let mut buf = vec![CANARY; n + 1];
        let out = if null { ptr::null_mut() } else { buf.as_mut_ptr() };
        let mark = self.log.len();
        let st = unsafe {
            match f {
                Function::GetDerivatives => (self.api.get_derivatives)(self.c, out, n),
                Function::GetEventIndicators => (self.api.get_event_indicators)(self.c, out, n),
                Function::GetContinuousStates => (self.api.get_continuous_states)(self.c, out, n),
                _ => (self.api.get_nominals_of_continuous_states)(self.c, out, n),
            }
        };
        let what = format!("{}({arg} {n}{})", f.name(), if null { ", NULL" } else { "" });
        let ok = self.done(mark, f, &what, &exp, st);
        if buf[n].to_bits() != CANARY.to_bits() {
            self.fail(format!("{what}: wrote past the {n} values of the array"));
        }
        if !ok {
            return None;
        }
        buf.truncate(n);
        if buf.iter().any(|v| !v.is_finite()) {
            self.fail(format!("{what}: non-finite values {buf:?}"));
        }
        match f {
            Function::GetNominalsOfContinuousStates if buf.iter().any(|v| !(*v > 0.0)) => {
                self.fail(format!("{what}: nominals must be positive (section 3.2.2): {buf:?}"));
            }
            Function::GetContinuousStates => {
                if let Some(x) = &self.r.x {
                    self.cov.values_compared += n as u64;
                    if bits(x) != bits(&buf) {
                        let x = x.clone();
                        self.fail(format!("{what}: {buf:?}, but the states are {x:?} (set last or read before)"));
                    }
                }
                self.r.x = Some(buf.clone());
            }
            Function::GetEventIndicators => {}
            _ => {}
        }
        Some(buf)
    }

    /// fmi2GetDerivatives with good arguments in a state that allows it:
    /// fmi2OK, unless a state of [`MeFacts::positive`] is at or below 0.
    fn derivatives_expectation(&self) -> Expect {
        match &self.r.x {
            Some(x) => {
                let bad: Vec<String> = self
                    .me
                    .positive
                    .iter()
                    .filter(|&&i| !(x[i] > 0.0))
                    .map(|&i| self.me.state_names[i].clone())
                    .collect();
                if bad.is_empty() {
                    Expect::Ok
                } else {
                    Expect::error_naming(bad)
                }
            }
            // The driver reads the states before (see `derivatives`); only
            // a state it could not read leaves this open.
            None if self.me.positive.is_empty() => Expect::Ok,
            None => Expect::OkOrError { names: vec![], why: "states unknown" },
        }
    }

    /// The states, read if unknown.
    fn known_states(&mut self) -> Option<Vec<f64>> {
        if self.r.x.is_none() && Function::GetContinuousStates.me_legal_in(self.state()) {
            self.get_array(Function::GetContinuousStates, self.me.nx(), false);
        }
        self.r.x.clone()
    }

    fn derivatives(&mut self) -> Option<Vec<f64>> {
        self.known_states();
        self.get_array(Function::GetDerivatives, self.me.nx(), false)
    }

    fn completed_integrator_step(&mut self, null: bool) -> Option<(bool, bool)> {
        let exp = self.by_table(Function::CompletedIntegratorStep, null);
        let (mut enter, mut stop) = (-7, -7);
        let mark = self.log.len();
        let st = unsafe {
            (self.api.completed_integrator_step)(
                self.c,
                FMI2_TRUE,
                if null { ptr::null_mut() } else { &mut enter },
                &mut stop,
            )
        };
        let what = format!("fmi2CompletedIntegratorStep({})", if null { "NULL" } else { "flags" });
        if !self.done(mark, Function::CompletedIntegratorStep, &what, &exp, st) {
            return None;
        }
        if ![enter, stop].iter().all(|b| *b == FMI2_TRUE || *b == FMI2_FALSE) {
            self.fail(format!("{what}: enterEventMode {enter}, terminateSimulation {stop}"));
        }
        Some((enter == FMI2_TRUE, stop == FMI2_TRUE))
    }

    /// One step of the master's explicit Euler integrator in
    /// Continuous-Time Mode, to the next time event at most; a state event
    /// (an indicator changing sign), a time event or a step event leads
    /// through Event Mode back to Continuous-Time Mode.
    fn integrate(&mut self, h: f64) -> bool {
        if self.state() != RefState::ContinuousTimeMode {
            return false;
        }
        let t = self.r.time;
        let Some(x) = self.known_states() else { return false };
        let Some(dx) = self.derivatives() else { return false };
        let (mut t1, mut time_event) = (t + h, false);
        if let Some(te) = self.r.next_event {
            if te <= t1 {
                (t1, time_event) = (te.max(t), true);
            }
        }
        if !self.set_time(t1) {
            return false;
        }
        let x1: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + (t1 - t) * d).collect();
        if !self.set_states(Some(&x1), x1.len()) {
            return false;
        }
        let mut state_event = false;
        if self.me.ni > 0 {
            let Some(z) = self.get_array(Function::GetEventIndicators, self.me.ni, false) else { return false };
            if let Some(z0) = &self.r.z {
                state_event = z0.iter().zip(&z).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
            }
            self.r.z = Some(z);
        }
        let Some((step_event, stop)) = self.completed_integrator_step(false) else { return false };
        self.cov.steps_ok += 1;
        if stop {
            self.terminate();
            return false;
        }
        if state_event || time_event || step_event {
            if !self.enter_event_mode() {
                return false;
            }
            self.cov.events += 1;
            self.cov.state_events += state_event as u64;
            self.cov.time_events += time_event as u64;
            self.event_iteration();
            self.r.z = None;
        }
        self.ok_so_far()
    }

    // --- values ------------------------------------------------------------------

    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> bool {
        let f = Function::SetReal;
        let state = self.state();
        let mut offenders = Vec::new();
        for (&vr, &x) in vrs.iter().zip(values) {
            match self.p.var(vr) {
                None => offenders.push(vr.to_string()),
                Some(v) => {
                    if v.ty != VarType::Real || !settable(v, state) || real_quality(v, x) == Quality::Bad {
                        offenders.push(v.name.clone());
                    }
                }
            }
        }
        let exp = if !f.me_legal_in(state) {
            Expect::error()
        } else if offenders.is_empty() {
            Expect::Ok
        } else {
            Expect::error_naming(offenders)
        };
        let mark = self.log.len();
        let st = unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        let ok = self.done(mark, f, &format!("fmi2SetReal(vr {vrs:?}, {values:?})"), &exp, st);
        for (&vr, &x) in vrs.iter().zip(values) {
            if let Some(k) = self.p.index_of(vr) {
                if matches!(self.p.vars[k].causality, Causality::Parameter | Causality::Input) {
                    self.r.values[k] = ok.then_some(x.to_bits());
                }
            }
        }
        if ok && matches!(state, RefState::Instantiated | RefState::InitializationMode) {
            // Start values and parameters decide the initial states.
            self.r.x = None;
        }
        ok
    }

    /// Good values for variables settable now (in Continuous-Time Mode the
    /// continuous inputs); `None` if there are none.
    fn set_good(&mut self, pk: &mut Picker) -> bool {
        let state = self.state();
        let pool: Vec<&VarInfo> = self
            .p
            .vars
            .iter()
            .filter(|v| v.ty == VarType::Real && settable(*v, state) && v.good.0 <= v.good.1)
            .filter(|_| !matches!(state, RefState::Instantiated | RefState::InitializationMode) || pk.rare(1, 2))
            .collect();
        if pool.is_empty() {
            return false;
        }
        let n = 1 + pk.pick(3);
        let vars: Vec<&VarInfo> = (0..n).map(|_| pool[pk.pick(pool.len())]).collect();
        let vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let values: Vec<f64> = vars.iter().map(|v| v.good.0 + pk.frac() * (v.good.1 - v.good.0)).collect();
        self.set_reals(&vrs, &values)
    }

    /// fmi2SetReal of a parameter where the state's footnote does not allow
    /// it (a fixed parameter after initialization, any parameter in
    /// Continuous-Time Mode), with a good value: refused, naming it.
    fn set_forbidden(&mut self, pk: &mut Picker) {
        let state = self.state();
        let pool: Vec<&VarInfo> = self
            .p
            .vars
            .iter()
            .filter(|v| v.ty == VarType::Real && v.causality == Causality::Parameter && !settable(*v, state))
            .filter(|v| v.good.0 <= v.good.1)
            .collect();
        if pool.is_empty() {
            return;
        }
        let v = pool[pk.pick(pool.len())];
        let x = v.good.0 + pk.frac() * (v.good.1 - v.good.0);
        self.set_reals(&[v.vr], &[x]);
    }

    /// Every Real, Integer and Boolean by one call each; checks the known
    /// values and, with the states known, the state variables.
    fn get_all(&mut self) -> Option<Vec<f64>> {
        let f = Function::GetReal;
        let reals = self.p.vrs_of(VarType::Real);
        let exp = self.by_table(f, false);
        let mut buf = vec![0.0; reals.len()];
        let mark = self.log.len();
        let st = unsafe { (self.api.get_real)(self.c, reals.as_ptr(), reals.len(), buf.as_mut_ptr()) };
        if !self.done(mark, f, "fmi2GetReal(every Real)", &exp, st) {
            return None;
        }
        for (i, &vr) in reals.iter().enumerate() {
            let k = self.p.index_of(vr).unwrap();
            if let Some(b) = self.r.values[k] {
                self.cov.values_compared += 1;
                if buf[i].to_bits() != b {
                    let name = self.p.vars[k].name.clone();
                    self.fail(format!(
                        "fmi2GetReal: '{name}' reads {:e}, {:e} was set last",
                        buf[i],
                        f64::from_bits(b)
                    ));
                }
            }
            // The independent variable reads the time of fmi2SetupExperiment / fmi2SetTime.
            if self.p.vars[k].causality == Causality::Independent && self.r.state != RefState::Error {
                self.cov.values_compared += 1;
                if buf[i].to_bits() != self.r.time.to_bits() {
                    let name = self.p.vars[k].name.clone();
                    self.fail(format!("fmi2GetReal: '{name}' reads {:e}, the time is {:e}", buf[i], self.r.time));
                }
            }
            if self.r.state != RefState::Error && !buf[i].is_finite() {
                let name = self.p.vars[k].name.clone();
                self.fail(format!("fmi2GetReal: '{name}' is {} in a model that saw only good values", buf[i]));
            }
        }
        for (ty, f) in [(VarType::Integer, Function::GetInteger), (VarType::Boolean, Function::GetBoolean)] {
            let vrs = self.p.vrs_of(ty);
            if vrs.is_empty() {
                continue;
            }
            let mut out = vec![-7i32; vrs.len()];
            let mark = self.log.len();
            let st = unsafe {
                match ty {
                    VarType::Integer => (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                    _ => (self.api.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                }
            };
            if self.done(mark, f, &format!("{}(every one)", f.name()), &exp, st) {
                for (i, &vr) in vrs.iter().enumerate() {
                    let k = self.p.index_of(vr).unwrap();
                    let v = &self.p.vars[k];
                    let in_range = v.min.is_none_or(|m| out[i] as f64 >= m) && v.max.is_none_or(|m| out[i] as f64 <= m);
                    let boolean = ty != VarType::Boolean || out[i] == FMI2_TRUE || out[i] == FMI2_FALSE;
                    if !in_range || !boolean {
                        let name = v.name.clone();
                        self.fail(format!("{}: '{name}' reads {}, outside its declared range", f.name(), out[i]));
                    }
                    if let Some(b) = self.r.values[k] {
                        self.cov.values_compared += 1;
                        if value_bits(ty, out[i] as f64) != b {
                            let name = self.p.vars[k].name.clone();
                            self.fail(format!("{}: '{name}' reads {}, {b} was set last", f.name(), out[i]));
                        }
                    }
                }
            }
        }
        if let Some(x) = self.r.x.clone() {
            for (i, vr) in self.me.state_vrs.clone().into_iter().enumerate() {
                let at = reals.iter().position(|r| *r == vr).unwrap();
                self.cov.values_compared += 1;
                if buf[at].to_bits() != x[i].to_bits() {
                    let name = self.me.state_names[i].clone();
                    self.fail(format!("fmi2GetReal: state '{name}' reads {:e}, the states are {x:?}", buf[at]));
                }
            }
        }
        Some(buf)
    }

    /// fmi2GetContinuousStates, fmi2GetDerivatives and fmi2GetReal of the
    /// state and derivative variables agree bit for bit.
    fn consistency(&mut self) {
        let Some(x) = self.get_array(Function::GetContinuousStates, self.me.nx(), false) else { return };
        let Some(dx) = self.get_array(Function::GetDerivatives, self.me.nx(), false) else { return };
        let vrs: Vec<u32> = self.me.state_vrs.iter().chain(&self.me.derivative_vrs).copied().collect();
        let mut buf = vec![0.0; vrs.len()];
        let exp = self.by_table(Function::GetReal, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), buf.as_mut_ptr()) };
        if !self.done(mark, Function::GetReal, "fmi2GetReal(states and derivatives)", &exp, st) {
            return;
        }
        let both: Vec<f64> = x.iter().chain(&dx).copied().collect();
        self.cov.round_trips_compared += 1;
        if bits(&both) != bits(&buf) {
            self.fail(format!(
                "fmi2GetReal of the states and derivatives {buf:?} differs from fmi2GetContinuousStates + fmi2GetDerivatives {both:?}"
            ));
        }
    }

    /// The four array getters with the right lengths.
    fn arrays(&mut self) {
        let nx = self.me.nx();
        self.get_array(Function::GetNominalsOfContinuousStates, nx, false);
        self.known_states();
        self.get_array(Function::GetDerivatives, nx, false);
        self.get_array(Function::GetEventIndicators, self.me.ni, false);
        self.get_array(Function::GetContinuousStates, nx, false);
    }

    // --- FMU states --------------------------------------------------------------

    fn get_state(&mut self) -> Option<usize> {
        let f = Function::GetFMUstate;
        let exp = self.by_table(f, false);
        if Function::GetContinuousStates.me_legal_in(self.state()) {
            self.known_states();
        }
        let mut s: fmi2FMUstate = ptr::null_mut();
        let mark = self.log.len();
        let st = unsafe { (self.api.get_fmu_state)(self.c, &mut s) };
        let ok = self.done(mark, f, "fmi2GetFMUstate", &exp, st);
        if ok && s.is_null() {
            self.fail("fmi2GetFMUstate returned fmi2OK and NULL".into());
        }
        if !s.is_null() {
            let meta = self.r.clone();
            self.snaps.push(Snap { ptr: s, meta });
            return ok.then(|| self.snaps.len() - 1);
        }
        None
    }

    fn set_state(&mut self, i: usize) -> bool {
        let f = Function::SetFMUstate;
        let exp = self.by_table(f, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.set_fmu_state)(self.c, self.snaps[i].ptr) };
        let what = format!("fmi2SetFMUstate(snapshot {i} of {:?})", self.snaps[i].meta.state);
        let ok = self.done(mark, f, &what, &exp, st);
        if ok {
            self.r = self.snaps[i].meta.clone();
            self.cov.states_restored += 1;
            if let Some(x) = self.r.x.clone() {
                if Function::GetContinuousStates.me_legal_in(self.state()) {
                    self.r.x = None;
                    if let Some(now) = self.get_array(Function::GetContinuousStates, self.me.nx(), false) {
                        self.cov.round_trips_compared += 1;
                        if bits(&now) != bits(&x) {
                            self.fail(format!("{what}: states {now:?}, taken with {x:?}"));
                        }
                    }
                }
            }
        }
        ok
    }

    fn free_state(&mut self, i: usize) {
        let f = Function::FreeFMUstate;
        let exp = self.by_table(f, false);
        let mut s = self.snaps[i].ptr;
        let mark = self.log.len();
        let st = unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
        if self.done(mark, f, "fmi2FreeFMUstate", &exp, st) {
            self.snaps.remove(i);
        }
    }

    /// Serialize snapshot `i` and deserialize it into a new snapshot.
    fn serial(&mut self, i: usize) -> Option<usize> {
        let s = self.snaps[i].ptr;
        let mut size = 0usize;
        let exp = self.by_table(Function::SerializedFMUstateSize, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.serialized_fmu_state_size)(self.c, s, &mut size) };
        if !self.done(mark, Function::SerializedFMUstateSize, "fmi2SerializedFMUstateSize", &exp, st) {
            return None;
        }
        let mut buf = vec![0u8; size];
        let exp = self.by_table(Function::SerializeFMUstate, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.serialize_fmu_state)(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, size) };
        if !self.done(mark, Function::SerializeFMUstate, "fmi2SerializeFMUstate", &exp, st) {
            return None;
        }
        let layout = SerialLayout::parse(&buf);
        if layout.as_ref().is_none_or(|l| buf[l.interface] as fmi2Type != FMI2_MODEL_EXCHANGE) {
            self.fail("the serialized state of a Model Exchange instance does not say fmi2ModelExchange".into());
            return None;
        }
        let mut out: fmi2FMUstate = ptr::null_mut();
        let exp = self.by_table(Function::DeSerializeFMUstate, false);
        let mark = self.log.len();
        let st = unsafe { (self.api.deserialize_fmu_state)(self.c, buf.as_ptr() as *const fmi2Byte, size, &mut out) };
        let ok = self.done(mark, Function::DeSerializeFMUstate, "fmi2DeSerializeFMUstate", &exp, st);
        if out.is_null() {
            return None;
        }
        let meta = self.snaps[i].meta.clone();
        self.snaps.push(Snap { ptr: out, meta });
        ok.then(|| self.snaps.len() - 1)
    }

    /// Take a state, integrate on, restore it (in memory or through its
    /// bytes) and integrate again by the same steps: the same states bit for bit.
    fn round_trip(&mut self, pk: &mut Picker) {
        let Some(i) = self.get_state() else { return };
        let j = if pk.rare(1, 2) { self.serial(i) } else { Some(i) };
        if let Some(j) = j {
            if self.state() == RefState::ContinuousTimeMode {
                let h = pk.one_of(&self.me.steps);
                let steps = 1 + pk.pick(3);
                let run = |d: &mut Self| -> Option<Vec<f64>> {
                    for _ in 0..steps {
                        if !d.integrate(h) {
                            return None;
                        }
                    }
                    d.r.x = None;
                    d.known_states()
                };
                let first = run(self);
                if first.is_some() && self.set_state(j) {
                    let again = run(self);
                    self.cov.round_trips_compared += 1;
                    if again.as_ref().map(|v| bits(v)) != first.as_ref().map(|v| bits(v)) {
                        self.fail(format!("integrating from a restored state: {again:?}, from the original {first:?}"));
                    }
                }
            } else {
                self.set_state(j);
            }
        }
        while self.snaps.len() > 4 {
            self.free_state(0);
        }
    }

    /// A co-simulation instance's FMU state restored into this Model
    /// Exchange instance (and this instance's state into the co-simulation
    /// one) must be refused: the machine states do not exist in the other
    /// interface.
    fn cs_state(&mut self) {
        if self.p.caps.is_none() {
            return;
        }
        let cs = match Fmu::of(self.api, self.p, false) {
            Ok(f) => f,
            Err(e) => return self.fail(format!("a co-simulation instance: {e}")),
        };
        let mut s: fmi2FMUstate = ptr::null_mut();
        let prepared = cs.ok(cs.setup(0.0, None), "fmi2SetupExperiment (co-simulation)").and_then(|_| {
            cs.ok(cs.enter(), "fmi2EnterInitializationMode (co-simulation)")?;
            cs.ok(cs.exit(), "fmi2ExitInitializationMode (co-simulation)")?;
            cs.ok(cs.get_state(&mut s), "fmi2GetFMUstate (co-simulation)")
        });
        if let Err(e) = prepared {
            return self.fail(e);
        }
        let f = Function::SetFMUstate;
        let exp = self.by_table(f, true);
        let mark = self.log.len();
        let st = unsafe { (self.api.set_fmu_state)(self.c, s) };
        if self.done(mark, f, "fmi2SetFMUstate(a co-simulation instance's state)", &exp, st) {
            self.fail("a co-simulation FMU state was restored into a Model Exchange instance".into());
        } else {
            self.cov.corrupt_states_rejected += 1;
        }
        // And the other way round.
        if let Some(i) = self.get_state() {
            let mark = cs.log.len();
            let st = cs.set_state(self.snaps[i].ptr);
            if let Err(e) = cs.expect_rejected(st, mark, "fmi2SetFMUstate", &[]) {
                self.fail(format!("a Model Exchange state restored into a co-simulation instance: {e}"));
            }
            self.free_state(i);
        }
        cs.free_state(&mut s);
    }

    // --- the normal path -----------------------------------------------------------

    /// Towards Continuous-Time Mode by legal calls (from Error, Terminated
    /// or Fatal through fmi2Reset), then an integrator step.
    fn advance(&mut self, pk: &mut Picker) {
        for _ in 0..8 {
            if !self.ok_so_far() {
                return;
            }
            match self.state() {
                RefState::ContinuousTimeMode => {
                    let h = pk.one_of(&self.me.steps);
                    self.integrate(h);
                    return;
                }
                RefState::Instantiated if !self.r.setup_done => self.setup(pk.one_of(&self.me.start_times)),
                RefState::Instantiated => {
                    if pk.rare(1, 3) {
                        self.set_good(pk);
                    }
                    self.enter_init()
                }
                RefState::InitializationMode => {
                    if pk.rare(1, 3) {
                        self.set_good(pk);
                    }
                    self.exit_init()
                }
                RefState::EventMode => self.event_iteration(),
                _ => self.reset(),
            }
        }
    }

    /// Legal calls towards `target` (one of Instantiated, InitializationMode,
    /// EventMode, ContinuousTimeMode, Terminated).
    fn go_to(&mut self, target: RefState, pk: &mut Picker) {
        use RefState::*;
        let order = [Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated];
        let rank = |s: RefState| order.iter().position(|o| *o == s);
        for _ in 0..8 {
            let now = self.state();
            if now == target || !self.ok_so_far() {
                return;
            }
            match (rank(now), rank(target)) {
                (Some(a), Some(b)) if a < b => match now {
                    Instantiated if !self.r.setup_done && pk.rare(1, 2) => self.setup(0.0),
                    Instantiated => self.enter_init(),
                    InitializationMode => self.exit_init(),
                    EventMode if target == Terminated && pk.rare(1, 2) => self.terminate(),
                    EventMode => self.event_iteration(),
                    _ => self.terminate(),
                },
                (Some(_), Some(_)) if now == ContinuousTimeMode && target == EventMode => {
                    self.enter_event_mode();
                }
                _ => self.reset(),
            }
        }
    }

    /// A Model Exchange (or co-simulation) function with good arguments in
    /// a state, reached by legal calls, whose row does not allow it.
    fn wrong_state_call(&mut self, pk: &mut Picker) {
        use RefState::*;
        let target = pk.one_of(&[Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated]);
        self.go_to(target, pk);
        if !self.ok_so_far() {
            return;
        }
        let state = self.state();
        let candidates: Vec<Function> = [
            Function::SetupExperiment,
            Function::EnterInitializationMode,
            Function::ExitInitializationMode,
            Function::Terminate,
            Function::EnterEventMode,
            Function::NewDiscreteStates,
            Function::EnterContinuousTimeMode,
            Function::CompletedIntegratorStep,
            Function::SetTime,
            Function::SetContinuousStates,
            Function::GetDerivatives,
            Function::GetEventIndicators,
            Function::GetContinuousStates,
            Function::GetReal,
            Function::SetInteger,
            Function::DoStep,
            Function::GetRealStatus,
        ]
        .into_iter()
        .filter(|f| !f.me_legal_in(state))
        .collect();
        if candidates.is_empty() {
            return;
        }
        let nx = self.me.nx();
        match pk.one_of(&candidates) {
            Function::SetupExperiment => self.setup(0.0),
            Function::EnterInitializationMode => self.enter_init(),
            Function::ExitInitializationMode => self.exit_init(),
            Function::Terminate => self.terminate(),
            Function::EnterEventMode => {
                self.enter_event_mode();
            }
            Function::NewDiscreteStates => {
                self.new_discrete_states(false);
            }
            Function::EnterContinuousTimeMode => {
                self.enter_ctm();
            }
            Function::CompletedIntegratorStep => {
                self.completed_integrator_step(false);
            }
            Function::SetTime => {
                let t = self.r.time;
                self.set_time(t);
            }
            Function::SetContinuousStates => {
                // Good values: the states as they are (or the nominals).
                let x = self.r.x.clone().unwrap_or_else(|| vec![1.0; nx]);
                self.set_states(Some(&x), nx);
            }
            Function::GetReal => {
                self.get_all();
            }
            Function::SetInteger => {
                // An Integer variable (or none: n = 0) in Continuous-Time
                // Mode, Terminated or Error: the table has no "x" for
                // fmi2SetInteger there, whatever the variables.
                let vrs = self.p.vrs_of(VarType::Integer);
                let (vr, n) = if vrs.is_empty() || pk.rare(1, 3) { (0, 0) } else { (pk.one_of(&vrs), 1) };
                let k = self.p.index_of(vr);
                let x = k.map(|k| self.p.vars[k].start).filter(|s| s.is_finite()).map_or(0, |s| s as i32);
                let mark = self.log.len();
                let st = unsafe { (self.api.set_integer)(self.c, &vr, n, &x) };
                let what = format!("fmi2SetInteger(vr {vr}, {x}, n {n})");
                if self.done(mark, Function::SetInteger, &what, &Expect::error(), st) && n == 1 {
                    self.r.values[k.unwrap()] = Some(value_bits(VarType::Integer, x as f64));
                }
            }
            Function::DoStep => {
                let (exp, t) = (Expect::error(), self.r.time);
                let mark = self.log.len();
                let st = unsafe { (self.api.do_step)(self.c, t, 0.01, FMI2_TRUE) };
                self.done(mark, Function::DoStep, "fmi2DoStep in a Model Exchange instance", &exp, st);
            }
            Function::GetRealStatus => {
                let mut v = 0.0;
                let mark = self.log.len();
                let st = unsafe { (self.api.get_real_status)(self.c, FMI2_LAST_SUCCESSFUL_TIME, &mut v) };
                self.done(mark, Function::GetRealStatus, "fmi2GetRealStatus in Model Exchange", &Expect::error(), st);
            }
            f => {
                let n = if f == Function::GetEventIndicators { self.me.ni } else { nx };
                self.get_array(f, n, false);
            }
        }
    }

    /// One bad call.
    fn bad_call(&mut self, pk: &mut Picker) {
        let nx = self.me.nx();
        match pk.pick(10) {
            0..=2 => self.wrong_state_call(pk),
            3 | 4 => {
                // Continuous-Time Mode: a non-finite state among good ones,
                // or the wrong nx, or NULL.
                self.go_to(RefState::ContinuousTimeMode, pk);
                let Some(mut x) = self.known_states() else { return };
                match pk.pick(4) {
                    0 | 1 if nx > 0 => {
                        let i = pk.pick(nx);
                        x[i] = pk.one_of(&[f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
                        self.set_states(Some(&x), nx);
                    }
                    2 => {
                        x.push(1.0);
                        let n = pk.one_of(&[nx.saturating_sub(1), nx + 1, 0]);
                        let n = if n == nx { nx + 1 } else { n };
                        self.set_states(Some(&x), n);
                    }
                    _ => {
                        if nx > 0 {
                            self.set_states(None, nx);
                        }
                    }
                }
            }
            5 => {
                // An array getter with the wrong length, in a state that allows it.
                let target = pk.one_of(&[RefState::EventMode, RefState::ContinuousTimeMode]);
                self.go_to(target, pk);
                let f = pk.one_of(&[
                    Function::GetDerivatives,
                    Function::GetEventIndicators,
                    Function::GetContinuousStates,
                    Function::GetNominalsOfContinuousStates,
                ]);
                let right = if f == Function::GetEventIndicators { self.me.ni } else { nx };
                let n = pk.one_of(&[right + 1, right + 5, right.wrapping_sub(1)]);
                let n = if n > right + 5 { right + 2 } else { n };
                self.known_states();
                self.get_array(f, n, false);
            }
            6 => {
                // A parameter set where its footnote forbids it.
                let target = pk.one_of(&[RefState::EventMode, RefState::ContinuousTimeMode]);
                self.go_to(target, pk);
                self.set_forbidden(pk);
            }
            7 => {
                self.go_to(RefState::ContinuousTimeMode, pk);
                let t = pk.one_of(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
                self.set_time(t);
            }
            8 => {
                let target = pk.one_of(&[RefState::EventMode, RefState::ContinuousTimeMode]);
                self.go_to(target, pk);
                match self.state() {
                    RefState::EventMode => {
                        self.new_discrete_states(true);
                    }
                    RefState::ContinuousTimeMode => {
                        self.completed_integrator_step(true);
                    }
                    _ => {}
                }
            }
            _ => {
                let target = pk.one_of(&[RefState::EventMode, RefState::ContinuousTimeMode]);
                self.go_to(target, pk);
                let f = pk.one_of(&[Function::GetDerivatives, Function::GetContinuousStates]);
                self.known_states();
                if nx > 0 {
                    self.get_array(f, nx, true);
                }
            }
        }
    }

    /// States where the model's equations are undefined (documented): the
    /// set succeeds, fmi2GetDerivatives must fail naming the state.
    fn wild_states(&mut self, pk: &mut Picker) {
        if self.me.positive.is_empty() {
            return self.advance(pk);
        }
        self.go_to(RefState::ContinuousTimeMode, pk);
        let Some(mut x) = self.known_states() else { return };
        let i = pk.one_of(&self.me.positive.clone());
        x[i] = pk.one_of(&[0.0, -0.0, -1.0, -30.0, -f64::MIN_POSITIVE]);
        if self.set_states(Some(&x), x.len()) {
            self.get_array(Function::GetDerivatives, x.len(), false);
        }
    }

    fn recover(&mut self, pk: &mut Picker) {
        let good: Vec<usize> = (0..self.snaps.len())
            .filter(|&i| !matches!(self.snaps[i].meta.state, RefState::Error | RefState::Fatal))
            .filter(|&i| self.snaps[i].meta.x.as_ref().is_none_or(|x| self.me.positive.iter().all(|&k| x[k] > 0.0)))
            .collect();
        if !good.is_empty() && pk.rare(1, 4) {
            let i = pk.one_of(&good);
            self.set_state(i);
        } else {
            self.reset();
        }
    }

    /// A call in the Error state: reads are legal there (for debugging),
    /// the Model Exchange calls that change the instance are refused.
    fn in_error(&mut self, pk: &mut Picker) {
        let nx = self.me.nx();
        match pk.pick(8) {
            0 => {
                self.get_all();
            }
            1 => {
                self.get_array(Function::GetContinuousStates, nx, false);
            }
            2 => {
                self.derivatives();
            }
            3 => {
                self.get_array(Function::GetNominalsOfContinuousStates, nx, false);
            }
            4 => {
                let t = self.r.time;
                self.set_time(t);
            }
            5 => {
                let x = vec![1.0; nx];
                self.set_states(Some(&x), nx);
            }
            6 => {
                self.enter_event_mode();
            }
            _ => {
                self.get_state();
            }
        }
    }

    fn run_op(&mut self, kind: Kind, (_, a, b, c): OpWords) {
        let pk = &mut Picker::new([a, b, c]);
        match kind {
            Kind::Advance => self.advance(pk),
            Kind::Integrate => {
                if self.state() == RefState::ContinuousTimeMode {
                    let h = pk.one_of(&self.me.steps);
                    for _ in 0..1 + pk.pick(8) {
                        if !self.integrate(h) {
                            break;
                        }
                    }
                } else {
                    self.advance(pk)
                }
            }
            Kind::SetInput => {
                if !self.set_good(pk) {
                    self.advance(pk);
                }
            }
            Kind::EventSet => {
                self.go_to(RefState::EventMode, pk);
                if self.state() == RefState::EventMode {
                    self.set_good(pk);
                    self.event_iteration();
                }
            }
            Kind::GetAll => {
                if Function::GetReal.me_legal_in(self.state()) {
                    self.get_all();
                } else {
                    self.advance(pk);
                }
            }
            Kind::Arrays => self.arrays(),
            Kind::Consistency => {
                if Function::GetDerivatives.me_legal_in(self.state()) {
                    self.consistency();
                } else {
                    self.advance(pk);
                }
            }
            Kind::EventIteration => {
                if self.state() == RefState::ContinuousTimeMode && self.enter_event_mode() {
                    self.cov.events += 1;
                }
                if self.state() == RefState::EventMode {
                    self.event_iteration();
                }
            }
            Kind::SetTimeSame => {
                if matches!(self.state(), RefState::EventMode | RefState::ContinuousTimeMode) {
                    let t = self.r.time;
                    self.set_time(t);
                }
            }
            Kind::GetState => {
                self.get_state();
                while self.snaps.len() > 4 {
                    self.free_state(0);
                }
            }
            Kind::SetState => {
                if self.snaps.is_empty() {
                    self.get_state();
                } else {
                    let i = pk.pick(self.snaps.len());
                    self.set_state(i);
                }
            }
            Kind::RoundTrip => self.round_trip(pk),
            Kind::CsState => self.cs_state(),
            Kind::Terminate => {
                if Function::Terminate.me_legal_in(self.state()) {
                    self.terminate();
                } else {
                    self.advance(pk);
                }
            }
            Kind::Reset => self.reset(),
            Kind::WildStates => self.wild_states(pk),
            Kind::Bad => self.bad_call(pk),
            Kind::Recover => self.recover(pk),
            Kind::InError => self.in_error(pk),
        }
    }

    fn cleanup(&mut self) {
        while !self.snaps.is_empty() {
            let n = self.snaps.len();
            self.free_state(n - 1);
            if self.snaps.len() == n {
                break;
            }
        }
        if !self.c.is_null() {
            unsafe { (self.api.free_instance)(self.c) };
            self.c = ptr::null_mut();
        }
    }

    fn finish(mut self) -> Result<(), String> {
        self.cleanup();
        let mut violations = self.log.violations();
        for l in &self.old_logs {
            violations.extend(l.violations());
        }
        if let Some(f) = self.failure.take() {
            let n = self.trace.len();
            let tail = self.trace[n.saturating_sub(40)..].join("\n  ");
            return Err(format!("{} (Model Exchange): {f}\nlast calls:\n  {tail}", self.p.model));
        }
        if !violations.is_empty() {
            return Err(format!("{}: the logger was called wrongly: {violations:?}", self.p.model));
        }
        Ok(())
    }
}

pub use crate::coverage::Events;

/// Panics unless a run of at least 32 cases reached every Model Exchange
/// state but Fatal, integrated, restored states, checked error messages,
/// saw the events `needs` asks for (on average one per four sequences at
/// least) and kept the calls in the Error state below 10 %.
pub fn assert_meaningful(c: &Coverage, needs: Events) {
    if c.cases < 32 {
        return;
    }
    use RefState::*;
    let reached: Vec<(usize, String)> =
        [Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]
            .into_iter()
            .map(|s| (s.index(), format!("{s:?}")))
            .collect();
    c.assert_states(&reached, 0.0, Error.index());
    for s in [StepComplete, StepFailed, StepCanceled] {
        assert_eq!(c.calls_in[s.index()], 0, "a Model Exchange instance was in {s:?}");
    }
    assert!(c.steps_ok > 10 * c.cases, "too few integrator steps: {c:?}");
    assert!(c.states_restored > 0 && c.round_trips_compared > 0, "{c:?}");
    assert!(c.messages_checked > 0 && c.corrupt_states_rejected > 0, "{c:?}");
    // (A model without states, parameters and inputs has no value to compare.)
    assert!(c.values_compared > 0 || !c.comparable, "no value was compared: {c:?}");
    c.assert_events(needs);
}

/// Run the operations decoded from `ops` on a fresh Model Exchange
/// instance, free everything and check that nothing leaked.
pub fn run_me_sequence(api: &Fmi2Api, p: &Profile, ops: &[OpWords]) -> Result<Coverage, String> {
    leak_checked("the Model Exchange sequence", || {
        let mut d = MeDriver::new(api, p, false);
        for (i, op) in ops.iter().enumerate() {
            if d.failure.is_some() {
                break;
            }
            let kind = if d.state() == RefState::Fatal { Kind::Reset } else { kind_of(op.0, d.state()) };
            d.trace.push(format!("-- op {i}: {kind:?}"));
            d.run_op(kind, *op);
        }
        let mut cov = d.cov.clone();
        cov.comparable = d.me.nx() > 0 || d.r.values.iter().any(Option::is_some);
        d.finish().map(|()| cov)
    })
}

/// Random Model Exchange call sequences (see [`crate::runner::random_sequences`]
/// for the environment variables): `cases` sequences of `len` operations.
pub fn random_me_call_sequences(
    name: &str,
    api: &Fmi2Api,
    p: &Profile,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
    needs: Events,
) {
    assert!(counting_installed(), "{name}: install CountingAlloc as #[global_allocator]");
    let me = p.me.as_ref().unwrap_or_else(|| panic!("{name}: the description has no <ModelExchange>"));
    assert!(me.caps.can_get_and_set_fmu_state && me.caps.can_serialize_fmu_state, "{name}: needs FMU states");
    let _ = run_me_sequence(api, p, &warm_up_ops());
    random_sequences(
        name,
        cases,
        len,
        |ops| run_me_sequence(api, p, ops),
        |cov| cov.report(name, &RefState::names(), &Function::names_in(MODEL_EXCHANGE)),
        |cov| assert_meaningful(cov, needs),
    );
}

/// The Model Exchange [`Cycle`] of one instance: a small master (the
/// driver's checked calls); its failures are recorded in the driver (the
/// methods return Err only to stop early).
struct MeCycle<'a> {
    d: MeDriver<'a>,
    pk: Picker,
    /// Every Real settable before initialization that has a good range, with a good value.
    starts: Vec<(u32, f64)>,
    h: f64,
}

impl MeCycle<'_> {
    fn so_far(&self) -> Result<(), String> {
        match &self.d.failure {
            Some(f) => Err(f.clone()),
            None => Ok(()),
        }
    }
}

impl Cycle for MeCycle<'_> {
    /// fmi2SetContinuousStates before initialization (its row has no "x" there).
    fn illegal_call(&mut self) -> Result<(), String> {
        let d = &mut self.d;
        let cats: Vec<CString> = d.p.categories.iter().map(|c| CString::new(c.as_str()).unwrap()).collect();
        let ptrs: Vec<fmi2String> = cats.iter().map(|c| c.as_ptr()).collect();
        let mark = d.log.len();
        let st = unsafe { (d.api.set_debug_logging)(d.c, FMI2_TRUE, ptrs.len(), ptrs.as_ptr()) };
        d.done(mark, Function::SetDebugLogging, "fmi2SetDebugLogging", &Expect::Ok, st);
        let nx = d.me.nx();
        d.set_states(Some(&vec![1.0; nx]), nx);
        d.reset();
        self.so_far()
    }
    fn initialize(&mut self) -> Result<(), String> {
        let d = &mut self.d;
        d.setup(0.0);
        let (vrs, values): (Vec<u32>, Vec<f64>) = self.starts.iter().copied().unzip();
        d.set_reals(&vrs, &values);
        d.enter_init();
        d.exit_init();
        d.event_iteration();
        self.so_far()
    }
    /// An Euler step of the profile's middle step size (with the events it meets).
    fn step(&mut self, k: usize) -> Result<(), String> {
        if k.is_multiple_of(5) {
            self.d.set_good(&mut self.pk);
        }
        self.d.integrate(self.h);
        self.so_far()
    }
    fn state_round_trip(&mut self) -> Result<(), String> {
        let d = &mut self.d;
        if let Some(s) = d.get_state() {
            if let Some(t) = d.serial(s) {
                d.set_state(t);
            }
        }
        while !d.snaps.is_empty() {
            d.free_state(0);
        }
        self.so_far()
    }
    /// A NaN state (a NaN time for a model without states).
    fn reject_and_reset(&mut self) -> Result<(), String> {
        let d = &mut self.d;
        let nx = d.me.nx();
        if nx > 0 {
            let mut x = d.known_states().unwrap_or_else(|| vec![1.0; nx]);
            x[0] = f64::NAN;
            d.set_states(Some(&x), nx);
        } else {
            d.set_time(f64::NAN);
        }
        d.reset();
        self.so_far()
    }
    fn terminate(&mut self) -> Result<(), String> {
        // (Unless the model asked to stop and the master terminated already.)
        if self.d.state() != RefState::Terminated {
            self.d.terminate();
        }
        self.so_far()
    }
}

/// One Model Exchange lifecycle through the C API, every status checked:
/// instantiate (fmi2ModelExchange), setup, initialize, event iteration,
/// 20 Euler steps of the profile's middle step size in Continuous-Time Mode
/// (with the events they meet), terminate, free; variant `i % 4` of
/// [`run_cycle`].
pub fn me_lifecycle(api: &Fmi2Api, p: &Profile, i: usize) -> Result<(), String> {
    let d = MeDriver::new(api, p, i % 4 == 3);
    let starts: Vec<(u32, f64)> = p
        .vars
        .iter()
        .filter(|v| v.ty == VarType::Real && settable(*v, RefState::Instantiated) && v.good.0 <= v.good.1)
        .map(|v| (v.vr, good_value(v, i, 0)))
        .collect();
    let h = d.me.steps[d.me.steps.len() / 2];
    let pk = Picker::new([i as u64, (i as u64).wrapping_mul(0x9e37_79b9), 7]);
    let mut c = MeCycle { d, pk, starts, h };
    // (A failure is recorded in the driver, whose finish reports it with the trace.)
    let _ = run_cycle(&mut c, i, 20);
    c.d.finish()
}
