//! The driver of the random call sequences: it turns proptest's words into
//! FMI 2.0 calls on one FMU, predicts the status of each from the
//! [reference model](crate::reference) and the FMU's description
//! ([`Profile`]), and checks the status, the error message the logger
//! received, and the values read back.
//!
//! Every call has one expected status: fmi2OK for a legal call with good
//! arguments, fmi2Error (with a message naming the function and the
//! offending variable) for a bad one, fmi2Discard for a status the FMU
//! cannot deliver. Only two kinds of call may go either way (fmi2OK or
//! fmi2Error), and [`Coverage`] counts them: initialization and steps after
//! a profile's *wild* values (admissible, but the model's own rules or
//! numerics decide), and the restore of FMU-state bytes whose model part was
//! edited (the model decides what it can load).
//!
//! The sequences are mostly legal (Step Complete most of the time), with
//! about one bad call in ten, after which the instance is usually reset or
//! restored: [`Coverage::report`] prints the share of calls made in each
//! state.

// Test code: FMU states and components are opaque handles passed straight
// to the FMU's C functions (never dereferenced here); logs and junk buffers
// are boxed because the FMU holds their addresses.
#![allow(clippy::too_many_arguments, clippy::vec_box, clippy::nonminimal_bool)]

use crate::coverage::Coverage;
use crate::description::VarType;
use crate::expect::judge;
use crate::fmi2::*;
use crate::log::{callbacks, mentions, Log};
use crate::memory::{counting_installed, leak_checked};
use crate::profile::{
    bad_integers, bad_reals, bits, boolean_quality, good_integer, good_real, integer_quality, real_quality, value_bits,
    Profile, Values, VarInfo, HUGE_STEP, WILD_REALS,
};
use crate::reference::{settable, Expect, Function, Next, Policy, Quality, RefState, CO_SIMULATION};
use crate::runner::{random_sequences, warm_up_ops, weighted, OpWords, Picker};
use crate::serial::{SerialLayout, SerialMeta};
use std::ffi::{CStr, CString};
use std::ptr;

// ===========================================================================
// The reference model of one instance (or of one FMU state)
// ===========================================================================

/// What the reference knows about an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct RefMeta {
    pub state: RefState,
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
    /// fmi2SetupExperiment was called (only steers the generator).
    pub setup_done: bool,
    /// Value references that hold a wild value: the model may now fail
    /// (fmi2Error) in fmi2ExitInitializationMode or fmi2DoStep.
    pub wild: Vec<u32>,
    /// The model holds content of unknown meaning (accepted edited bytes,
    /// an unbounded step computed): it may fail anywhere a model may.
    pub opaque: bool,
    /// The known values of the settable variables, by index into
    /// [`Profile::vars`] (see [`value_bits`]); None where unknown.
    pub values: Vec<Option<u64>>,
}

impl RefMeta {
    /// A new (or reset) instance: the description's start values.
    pub fn instantiated(p: &Profile) -> RefMeta {
        RefMeta {
            state: RefState::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
            setup_done: false,
            wild: Vec::new(),
            opaque: false,
            values: p.start_bits(),
        }
    }

    /// Whether the model may fail where a clean model must not.
    pub fn tainted(&self) -> bool {
        self.opaque || !self.wild.is_empty()
    }
}

// ===========================================================================
// Random values
// ===========================================================================

fn random_real(p: &mut Picker, v: Option<&VarInfo>) -> f64 {
    match (p.pick(6), v) {
        (0..=2, Some(v)) => good_real(p, v),
        (3, Some(v)) if v.start.is_finite() => v.start,
        (5, _) => p.one_of(&bad_reals(v)),
        _ => p.one_of(&WILD_REALS),
    }
}

fn random_integer(p: &mut Picker, v: Option<&VarInfo>) -> i32 {
    match (p.pick(5), v) {
        (0..=2, Some(v)) => good_integer(p, v),
        (3, Some(v)) => {
            let mut xs = vec![0];
            xs.extend(v.min.map(|m| m as i64 - 1).filter(|x| *x >= i32::MIN as i64).map(|x| x as i32));
            xs.extend(v.max.map(|m| m as i64 + 1).filter(|x| *x <= i32::MAX as i64).map(|x| x as i32));
            p.one_of(&xs)
        }
        _ => p.one_of(&[0, -1, 1, 2, 1000, 1001, i32::MAX, i32::MIN]),
    }
}

fn random_boolean(p: &mut Picker) -> fmi2Boolean {
    if p.rare(1, 6) {
        p.one_of(&[2, -1, i32::MIN])
    } else {
        p.pick(2) as fmi2Boolean
    }
}

// ===========================================================================
// The driver
// ===========================================================================

/// An FMU state the driver holds, with what restoring it must give.
struct Snap {
    ptr: fmi2FMUstate,
    meta: RefMeta,
    /// Real values (as bits) when it was taken, if they could be read.
    reals: Option<Vec<u64>>,
}

/// The instance under test.
struct Slot {
    c: fmi2Component,
    log: Box<Log>,
    _functions: Box<fmi2CallbackFunctions>,
    r: RefMeta,
}

/// Executes operations on one FMU through its C API and checks every
/// returned status against the reference model.
pub struct Driver<'a> {
    api: &'a Fmi2Api,
    p: &'a Profile,
    slot: Option<Slot>,
    /// Logs of freed instances: the logger may be called until FreeInstance returns.
    old_logs: Vec<Box<Log>>,
    snaps: Vec<Snap>,
    junk: Vec<Box<[u64; 32]>>,
    trace: Vec<String>,
    failure: Option<String>,
    pub cov: Coverage,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Advance,
    SetGood,
    SetWild,
    StepGood,
    GetAll,
    GetGood,
    Status,
    DebugLogging,
    GetState,
    SetState,
    FreeState,
    Serial,
    RoundTrip,
    Terminate,
    Reset,
    Version,
    Instantiate,
    /// One bad call (see [`Driver::bad_call`]).
    Bad,
    /// Out of the Error state: fmi2Reset, or restore a good FMU state.
    Recover,
    /// A call made in the Error state (legal or not).
    InError,
}

/// Which operations a sequence is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mix {
    /// Mostly legal calls with about one bad call (bad value, unknown
    /// reference, wrong causality, wrong state, NULL, corrupted state) in
    /// ten, each followed mostly by fmi2Reset.
    All,
    /// Only the normal path (initialize, set inputs, step, FMU states,
    /// round trips), so sequences go deep into stepping.
    MostlyValid,
}

/// Outside the Error state (Mix::All): legal 87 %, wild 2 %, bad 11 %.
const ALL_KINDS: [(Kind, u32); 18] = [
    (Kind::Advance, 30),
    (Kind::SetGood, 10),
    (Kind::StepGood, 14),
    (Kind::GetAll, 4),
    (Kind::GetGood, 3),
    (Kind::Status, 3),
    (Kind::DebugLogging, 2),
    (Kind::GetState, 4),
    (Kind::SetState, 3),
    (Kind::FreeState, 2),
    (Kind::Serial, 3),
    (Kind::RoundTrip, 4),
    (Kind::Terminate, 2),
    (Kind::Reset, 1),
    (Kind::Version, 1),
    (Kind::Instantiate, 1),
    (Kind::SetWild, 2),
    (Kind::Bad, 11),
];

/// In the Error state (Mix::All): mostly out of it at once.
const ERROR_KINDS: [(Kind, u32); 2] = [(Kind::Recover, 90), (Kind::InError, 10)];

const VALID_KINDS: [(Kind, u32); 10] = [
    (Kind::Advance, 25),
    (Kind::SetGood, 20),
    (Kind::StepGood, 30),
    (Kind::GetAll, 4),
    (Kind::Status, 4),
    (Kind::GetState, 4),
    (Kind::SetState, 4),
    (Kind::Serial, 3),
    (Kind::RoundTrip, 8),
    (Kind::Terminate, 1),
];

fn kind_of(selector: u16, mix: Mix, state: RefState) -> Kind {
    let table: &[(Kind, u32)] = match (mix, state) {
        (_, RefState::Error) => &ERROR_KINDS,
        (Mix::All, _) => &ALL_KINDS,
        (Mix::MostlyValid, _) => &VALID_KINDS,
    };
    match weighted(selector, table) {
        Kind::InError if mix == Mix::MostlyValid => Kind::Recover,
        k => k,
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Api {
    Real,
    Integer,
    Boolean,
    String,
}

impl Api {
    fn ty(self) -> VarType {
        match self {
            Api::Real => VarType::Real,
            Api::Integer => VarType::Integer,
            Api::Boolean => VarType::Boolean,
            Api::String => VarType::String,
        }
    }
    fn of(ty: VarType) -> Api {
        match ty {
            VarType::Real => Api::Real,
            VarType::Integer => Api::Integer,
            VarType::Boolean => Api::Boolean,
            VarType::String => Api::String,
        }
    }
    fn getter(self) -> Function {
        match self {
            Api::Real => Function::GetReal,
            Api::Integer => Function::GetInteger,
            Api::Boolean => Function::GetBoolean,
            Api::String => Function::GetString,
        }
    }
    fn setter(self) -> Function {
        match self {
            Api::Real => Function::SetReal,
            Api::Integer => Function::SetInteger,
            Api::Boolean => Function::SetBoolean,
            Api::String => Function::SetString,
        }
    }
}

/// How a step's arguments relate to the instance's time and stop time.
#[derive(Debug, PartialEq, PartialOrd)]
enum StepArgs {
    Fine,
    /// Within the band where the FMU may decide ([`Policy`]).
    Gap,
    /// Longer than the profile's max_step allows, and the profile sets none.
    Huge,
    Bad,
}

/// Run the operations decoded from `ops` on a fresh instance, free
/// everything, and check that nothing leaked (exactly, with
/// [`CountingAlloc`](crate::memory::CountingAlloc) installed). `Err` describes the first wrong status with
/// the trace of calls before it.
pub fn run_sequence(api: &Fmi2Api, p: &Profile, mix: Mix, ops: &[OpWords]) -> Result<Coverage, String> {
    leak_checked("the sequence", || {
        let mut d = Driver::new(api, p);
        for (i, op) in ops.iter().enumerate() {
            if d.failure.is_some() {
                break;
            }
            let kind = kind_of(op.0, mix, d.state());
            d.trace.push(format!("-- op {i}: {kind:?}"));
            d.run_op(kind, *op);
        }
        d.cleanup();
        let cov = d.cov.clone();
        d.finish().map(|()| cov)
    })
}

/// Do everything a first sequence does once (the model's lazily built
/// variable table, the logger's first use), so that the leak check of
/// [`run_sequence`] sees only what a sequence leaves behind.
pub fn warm_up(api: &Fmi2Api, p: &Profile) {
    let ops = warm_up_ops();
    let _ = run_sequence(api, p, Mix::All, &ops);
    let _ = run_sequence(api, p, Mix::MostlyValid, &ops);
}

/// Random call sequences of `len` operations, `cases` of them, each checked
/// by [`run_sequence`] against the reference model; the union of what they
/// reached must cover the main states ([`assert_meaningful`]).
/// Needs `CountingAlloc` as the test binary's global allocator.
pub fn random_call_sequences(
    name: &str,
    api: &Fmi2Api,
    p: &Profile,
    mix: Mix,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
) {
    assert!(counting_installed(), "{name}: install CountingAlloc as #[global_allocator]");
    let caps = p.caps.as_ref().unwrap_or_else(|| panic!("{name}: the description has no <CoSimulation>"));
    assert!(
        caps.can_get_and_set_fmu_state && caps.can_serialize_fmu_state && !caps.can_run_asynchronuously,
        "{name}: the driver needs canGetAndSetFMUstate, canSerializeFMUstate and no asynchronous steps"
    );
    warm_up(api, p);
    random_sequences(
        name,
        cases,
        len,
        |ops| run_sequence(api, p, mix, ops),
        |cov| cov.report(name, &RefState::names(), &Function::names_in(CO_SIMULATION)),
        |cov| assert_meaningful(cov, mix),
    );
}

/// Panics unless a run of at least 32 cases reached every state the
/// FMUs can reach, exercised steps, restores and values read back (with
/// [`Mix::All`] also corrupted states and error messages), kept the calls
/// in the Error state below 10 % and the undetermined calls below 2 %.
pub fn assert_meaningful(cov: &Coverage, mix: Mix) {
    if cov.cases < 32 {
        return;
    }
    use RefState::*;
    let mut reached = vec![Instantiated, InitializationMode, StepComplete, Terminated];
    if mix == Mix::All {
        reached.push(Error);
    }
    let reached: Vec<(usize, String)> = reached.into_iter().map(|s| (s.index(), format!("{s:?}"))).collect();
    cov.assert_states(&reached, 0.0, Error.index());
    assert!(cov.steps_ok > 10 * cov.cases / 32, "too few successful steps: {cov:?}");
    assert!(cov.states_restored > 0 && cov.round_trips_compared > 0, "no FMU state was restored: {cov:?}");
    assert!(cov.statuses[OK as usize] > 0 && cov.values_compared > 0, "{cov:?}");
    if mix == Mix::All {
        assert!(cov.corrupt_states_rejected > 0, "no corrupted FMU state was tried: {cov:?}");
        assert!(cov.statuses[ERROR as usize] > 0 && cov.messages_checked > 0, "{cov:?}");
    }
    assert!(
        cov.share_undetermined() < 0.02,
        "{:.2} % of the calls were undetermined",
        100.0 * cov.share_undetermined()
    );
}

/// A call in flight: the log position and state before it.
struct Pending {
    mark: usize,
    state: Option<RefState>,
}

impl<'a> Driver<'a> {
    pub fn new(api: &'a Fmi2Api, p: &'a Profile) -> Driver<'a> {
        let mut d = Driver {
            api,
            p,
            slot: None,
            old_logs: Vec::new(),
            snaps: Vec::new(),
            junk: Vec::new(),
            trace: Vec::new(),
            failure: None,
            cov: Coverage::one_case(),
        };
        d.instantiate_valid();
        d
    }

    fn finish(self) -> Result<(), String> {
        let mut violations = Vec::new();
        for log in self.slot.iter().map(|s| &s.log).chain(self.old_logs.iter()) {
            violations.extend(log.violations());
        }
        if let Some(f) = self.failure {
            let n = self.trace.len();
            let tail = self.trace[n.saturating_sub(40)..].join("\n  ");
            return Err(format!("{}: {f}\nlast calls:\n  {tail}", self.p.model));
        }
        if !violations.is_empty() {
            return Err(format!("{}: the logger was called wrongly: {violations:?}", self.p.model));
        }
        Ok(())
    }

    fn fail(&mut self, msg: String) {
        if self.failure.is_none() {
            let log = self.slot.as_ref().map(|s| s.log.entries()).unwrap_or_default();
            let n = log.len();
            self.failure = Some(format!("{msg}\nlast log messages: {:?}", &log[n.saturating_sub(3)..]));
        }
    }

    fn state(&self) -> RefState {
        self.slot.as_ref().map_or(RefState::Fatal, |s| s.r.state)
    }

    fn r(&mut self) -> &mut RefMeta {
        &mut self.slot.as_mut().expect("an instance").r
    }

    fn meta(&self) -> RefMeta {
        self.slot.as_ref().map_or_else(|| RefMeta::instantiated(self.p), |s| s.r.clone())
    }

    fn c(&self) -> fmi2Component {
        self.slot.as_ref().map_or(ptr::null_mut(), |s| s.c)
    }

    fn tainted(&self) -> bool {
        self.slot.as_ref().is_some_and(|s| s.r.tainted())
    }

    fn pending(&self) -> Pending {
        Pending { mark: self.slot.as_ref().map_or(0, |s| s.log.len()), state: self.slot.as_ref().map(|s| s.r.state) }
    }

    /// The expectation of a call of `f` that the state machine alone
    /// decides (`bad`: its arguments are wrong).
    fn by_table(&self, f: Function, bad: bool) -> Expect {
        if !f.legal_in(self.state()) || bad {
            Expect::error()
        } else {
            Expect::Ok
        }
    }

    /// Record a call, check its status and (for an instance with a logger)
    /// what it logged, and move the reference model by the table. Returns
    /// true if it returned fmi2OK as expected.
    fn done(&mut self, pending: Pending, f: Function, what: &str, exp: &Expect, got: fmi2Status) -> bool {
        let state = pending.state;
        let why = match exp {
            Expect::OkOrError { why, .. } => Some(*why),
            _ => None,
        };
        self.cov.count(state.map(RefState::index), f.index(), got, why);
        self.trace.push(format!("{what} in {state:?} -> {got} (expected {exp:?})"));
        // (Without an instance there is no logger to tell: the status only.)
        let problem = match &self.slot {
            Some(slot) => judge(exp, got, &slot.log.since(pending.mark), f.name(), None, crate::expect::WARNING),
            None => (!exp.allows(got)).then(|| format!("returned {got}; the reference expects {exp:?}")),
        };
        let fine = match problem {
            Some(p) => {
                self.fail(format!("{what} in {state:?}: {p}"));
                false
            }
            None => {
                self.cov.messages_checked += (got == ERROR && self.slot.is_some()) as u64;
                true
            }
        };
        if let Some(slot) = self.slot.as_mut() {
            let r = &mut slot.r;
            match got {
                OK | WARNING => {
                    if let Next::To(s) = f.row().next {
                        r.state = s;
                    }
                }
                ERROR if r.state != RefState::Fatal => r.state = RefState::Error,
                FATAL => r.state = RefState::Fatal,
                _ => {}
            }
        }
        fine && got == OK
    }

    // --- instances -----------------------------------------------------------

    fn instantiate_valid(&mut self) {
        self.instantiate(Some(c"inst"), FMI2_CO_SIMULATION, true, 0, 0, false, false);
    }

    /// fmi2Instantiate; `guid_variant` 0 is the right GUID, `callbacks` 0 valid.
    fn instantiate(
        &mut self,
        name: Option<&CStr>,
        kind: fmi2Type,
        resource: bool,
        guid_variant: usize,
        callbacks_variant: usize,
        visible: bool,
        logging_on: bool,
    ) {
        let right = self.p.guid.to_bytes();
        let guid: Option<Vec<u8>> = match guid_variant {
            0 => Some(right.to_vec()),
            1 => None,
            2 => Some(b"{00000000-0000-0000-0000-000000000000}".to_vec()),
            3 => Some([right, b"x"].concat()),
            _ => Some(right[..right.len().saturating_sub(1)].to_vec()),
        };
        let guid = guid.map(|g| CString::new(g).unwrap());
        let log = Box::new(Log::declaring(&self.p.categories));
        let mut functions = Box::new(callbacks(&log));
        if callbacks_variant == 2 {
            functions.logger = None;
        }
        let fptr: *const fmi2CallbackFunctions = if callbacks_variant == 1 { ptr::null() } else { &*functions };
        let c = unsafe {
            (self.api.instantiate)(
                name.map_or(ptr::null(), CStr::as_ptr),
                kind,
                guid.as_deref().map_or(ptr::null(), CStr::as_ptr),
                if resource { c"file:///nonexistent/resources/".as_ptr() } else { ptr::null() },
                fptr,
                visible as fmi2Boolean,
                logging_on as fmi2Boolean,
            )
        };
        // The interfaces the description declares.
        let kind_ok = (kind == FMI2_CO_SIMULATION && self.p.caps.is_some())
            || (kind == FMI2_MODEL_EXCHANGE && self.p.has_model_exchange);
        let args_valid = kind_ok && guid_variant == 0 && callbacks_variant == 0;
        let valid = args_valid && name.is_some_and(|n| !n.is_empty());
        // An empty instanceName breaks the master's side of the contract: either outcome.
        let may = valid || args_valid && name.is_some();
        let what = format!("fmi2Instantiate(name {name:?}, fmuType {kind}, GUID variant {guid_variant}, callbacks variant {callbacks_variant})");
        self.trace.push(format!("{what} -> {c:?}"));
        self.cov.calls += 1;
        if c.is_null() {
            self.cov.instantiate_null += 1;
            if valid {
                self.fail(format!("{what} returned NULL for valid arguments"));
            } else if callbacks_variant == 0
                && !log.entries().iter().any(|e| e.status == ERROR && mentions(&e.message, "fmi2Instantiate"))
            {
                // With a logger to tell, the refusal must say why.
                self.fail(format!(
                    "{what} returned NULL without an error message naming fmi2Instantiate: {:?}",
                    log.entries()
                ));
            }
            self.old_logs.push(log);
            return;
        }
        if !may {
            self.fail(format!("{what} returned an instance for invalid arguments"));
        }
        let slot = Slot { c, log, _functions: functions, r: RefMeta::instantiated(self.p) };
        if self.slot.is_none() && kind == FMI2_CO_SIMULATION {
            self.slot = Some(slot);
        } else {
            // A second instance (or one of another interface): free it at once.
            unsafe { (self.api.free_instance)(slot.c) };
            self.old_logs.push(slot.log);
        }
    }

    fn free_instance(&mut self) {
        if let Some(slot) = self.slot.take() {
            self.trace.push(format!("fmi2FreeInstance in {:?}", slot.r.state));
            unsafe { (self.api.free_instance)(slot.c) };
            self.old_logs.push(slot.log);
        }
    }

    // --- the call sequence ---------------------------------------------------

    fn setup(&mut self, tol: Option<f64>, start: f64, stop: Option<f64>, garbage: f64) {
        let bad = !start.is_finite()
            || tol.is_some_and(|t| !(t.is_finite() && t > 0.0))
            || stop.is_some_and(|s| !s.is_finite() || s < start);
        let exp = self.by_table(Function::SetupExperiment, bad);
        let pending = self.pending();
        let st = unsafe {
            (self.api.setup_experiment)(
                self.c(),
                tol.is_some() as fmi2Boolean,
                tol.unwrap_or(garbage),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(garbage),
            )
        };
        let what = format!("fmi2SetupExperiment(tol {tol:?}, start {start:e}, stop {stop:?}, undefined = {garbage})");
        if self.done(pending, Function::SetupExperiment, &what, &exp, st) {
            let r = self.r();
            r.time = start;
            r.start = start;
            r.stop = stop;
            r.setup_done = true;
        }
    }

    fn setup_good(&mut self, pk: &mut Picker) {
        let start = pk.one_of(&[0.0, 0.0, 0.0, 1.5, -10.0, 1e6]);
        let stop = if pk.rare(1, 3) { Some(start + pk.one_of(&[0.5, 10.0, 100.0, 1e4])) } else { None };
        let tol = if pk.rare(1, 3) { Some(1e-6) } else { None };
        self.setup(tol, start, stop, pk.one_of(&[0.0, f64::NAN, -1.0]));
    }

    fn setup_random(&mut self, pk: &mut Picker) {
        let tol =
            pk.one_of(&[None, Some(1e-6), Some(0.0), Some(-1.0), Some(f64::NAN), Some(f64::INFINITY), Some(1e-300)]);
        let start = pk.one_of(&[0.0, 1.0, -1e300, 1e300, f64::MAX, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        let stop = pk.one_of(&[None, Some(-1.0), Some(0.0), Some(1.0), Some(f64::NAN), Some(f64::INFINITY)]).map(|d| {
            if d.is_finite() {
                start + d
            } else {
                d
            }
        });
        self.setup(tol, start, stop, pk.one_of(&[0.0, f64::NAN, -1.0]));
    }

    fn enter(&mut self) {
        let exp = self.by_table(Function::EnterInitializationMode, false);
        let pending = self.pending();
        let st = unsafe { (self.api.enter_initialization_mode)(self.c()) };
        self.done(pending, Function::EnterInitializationMode, "fmi2EnterInitializationMode", &exp, st);
    }

    /// The names of the variables holding wild values (what a model's
    /// rejection of them in initialization must name).
    fn wild_names(&self) -> Vec<String> {
        let r = self.meta();
        if r.opaque {
            return Vec::new();
        }
        r.wild.iter().filter_map(|vr| self.p.var(*vr)).map(|v| v.name.clone()).collect()
    }

    fn exit(&mut self) {
        let mut exp = self.by_table(Function::ExitInitializationMode, false);
        if exp == Expect::Ok && self.tainted() {
            exp = Expect::OkOrError { names: self.wild_names(), why: "initialization after wild values" };
        }
        let tainted = self.tainted();
        let pending = self.pending();
        let st = unsafe { (self.api.exit_initialization_mode)(self.c()) };
        if self.done(pending, Function::ExitInitializationMode, "fmi2ExitInitializationMode", &exp, st) && tainted {
            // Initialized from wild values: the model's internal state (an
            // adaptation diverged, ...) stays of unknown meaning until a
            // reset, even after good values replace them.
            self.r().opaque = true;
        }
    }

    fn terminate(&mut self) {
        let exp = self.by_table(Function::Terminate, false);
        let pending = self.pending();
        let st = unsafe { (self.api.terminate)(self.c()) };
        self.done(pending, Function::Terminate, "fmi2Terminate", &exp, st);
    }

    fn reset(&mut self) {
        let exp = self.by_table(Function::Reset, false);
        let pending = self.pending();
        let st = unsafe { (self.api.reset)(self.c()) };
        if self.done(pending, Function::Reset, "fmi2Reset", &exp, st) {
            *self.r() = RefMeta::instantiated(self.p);
        }
    }

    fn classify_step(&self, t: f64, h: f64) -> StepArgs {
        let r = self.meta();
        if !(h.is_finite() && h > 0.0) || !t.is_finite() {
            return StepArgs::Bad;
        }
        let mut v = StepArgs::Fine;
        let worse = |v: &mut StepArgs, w: StepArgs| {
            if w > *v {
                *v = w
            }
        };
        let dt = (t - r.time).abs();
        let scale = r.time.abs().max(1.0);
        if dt > Policy::WRONG_TIME * scale {
            worse(&mut v, StepArgs::Bad);
        } else if dt > Policy::ROUNDING * scale {
            worse(&mut v, StepArgs::Gap);
        }
        if let Some(stop) = r.stop {
            let over = t + h - stop;
            let scale = stop.abs().max(1.0);
            if !(over <= Policy::WRONG_TIME * scale) {
                worse(&mut v, StepArgs::Bad);
            } else if over > Policy::ROUNDING * scale {
                worse(&mut v, StepArgs::Gap);
            }
        }
        match self.p.max_step {
            Some(m) if h > m => worse(&mut v, StepArgs::Bad),
            None if h >= HUGE_STEP => worse(&mut v, StepArgs::Huge),
            _ => {}
        }
        v
    }

    fn step(&mut self, t: f64, h: f64) -> bool {
        let time = self.meta().time;
        let exp = match (Function::DoStep.legal_in(self.state()), self.classify_step(t, h)) {
            (false, _) | (_, StepArgs::Bad) => Expect::error(),
            (true, StepArgs::Gap) => {
                Expect::OkOrError { names: vec![], why: "communication point in the tolerance band" }
            }
            (true, StepArgs::Huge) => Expect::OkOrError { names: vec![], why: "a step beyond any profile's bound" },
            (true, StepArgs::Fine) if self.tainted() => {
                Expect::OkOrError { names: vec![], why: "a step after wild values" }
            }
            (true, StepArgs::Fine) => Expect::Ok,
        };
        let huge = h >= HUGE_STEP;
        let pending = self.pending();
        let st = unsafe { (self.api.do_step)(self.c(), t, h, FMI2_TRUE) };
        let ok = self.done(
            pending,
            Function::DoStep,
            &format!("fmi2DoStep(t = {t:e}, h = {h:e}) at time {time:e}"),
            &exp,
            st,
        );
        let tainted = self.tainted();
        if ok {
            let r = self.r();
            r.time = t + h;
            // (A step from wild values leaves a state of unknown meaning.)
            r.opaque |= huge || tainted;
            self.cov.steps_ok += 1;
        }
        ok
    }

    /// A step from the current time that ends at or before the stop time.
    fn step_good(&mut self, pk: &mut Picker) -> bool {
        let r = self.meta();
        let mut h = pk.one_of(&self.p.good_steps);
        if let Some(stop) = r.stop {
            if r.time + h > stop {
                h = stop - r.time;
            }
            if !(h > 0.0) {
                // At the stop time: the normal path ends here.
                self.terminate();
                return false;
            }
        }
        self.step(r.time, h)
    }

    fn step_random(&mut self, pk: &mut Picker) {
        let time = self.meta().time;
        let off = time.abs().max(1.0) * 1e-3;
        let t = pk.one_of(&[
            time,
            time + off,
            time - off,
            time + 1.0 + off,
            time + off * 1e-2,
            time - off * 1e-2,
            time * (1.0 + 1e-13),
            0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]);
        let h = pk.one_of(&[
            0.01,
            0.0,
            -0.0,
            -0.01,
            -1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            1e-300,
            HUGE_STEP,
            1e12,
            1e300,
            f64::MAX,
        ]);
        self.step(t, h);
    }

    // --- values --------------------------------------------------------------

    /// A set call; `vrs`/`values` `None` pass NULL.
    fn set(&mut self, api: Api, vrs: Option<Vec<u32>>, n: usize, values: Option<Values>) {
        let state = self.state();
        let f = api.setter();
        // (index, bits, quality) of each value the call writes.
        let mut writes: Vec<(usize, u64, Quality)> = Vec::new();
        let exp = if !f.legal_in(state) || (n > 0 && (vrs.is_none() || values.is_none())) {
            Expect::error()
        } else {
            let mut offenders = Vec::new();
            for i in 0..n {
                let vr = vrs.as_ref().unwrap()[i];
                let Some(k) = self.p.index_of(vr) else {
                    offenders.push(vr.to_string());
                    continue;
                };
                let v = &self.p.vars[k];
                if v.ty != api.ty() || !settable(v, state) {
                    offenders.push(v.name.clone());
                    continue;
                }
                let (q, b) = match values.as_ref().unwrap() {
                    Values::Real(x) => (real_quality(v, x[i]), x[i].to_bits()),
                    Values::Integer(x) => (integer_quality(v, x[i]), value_bits(VarType::Integer, x[i] as f64)),
                    Values::Boolean(x) => (boolean_quality(x[i]), (x[i] != FMI2_FALSE) as u64),
                    Values::String(_) => (Quality::Good, 0),
                };
                if q == Quality::Bad {
                    offenders.push(v.name.clone());
                } else {
                    writes.push((k, b, q));
                }
            }
            if offenders.is_empty() {
                Expect::Ok
            } else {
                Expect::error_naming(offenders)
            }
        };
        let vp = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
        let c = self.c();
        let strings: Vec<fmi2String>;
        let pending = self.pending();
        let (st, shown) = unsafe {
            match &values {
                Some(Values::Real(x)) => ((self.api.set_real)(c, vp, n, x.as_ptr()), format!("{x:?}")),
                Some(Values::Integer(x)) => ((self.api.set_integer)(c, vp, n, x.as_ptr()), format!("{x:?}")),
                Some(Values::Boolean(x)) => ((self.api.set_boolean)(c, vp, n, x.as_ptr()), format!("{x:?}")),
                Some(Values::String(x)) => {
                    strings = x.iter().map(|s| s.as_ptr()).collect();
                    ((self.api.set_string)(c, vp, n, strings.as_ptr()), format!("{x:?}"))
                }
                None => {
                    let s = match api {
                        Api::Real => (self.api.set_real)(c, vp, n, ptr::null()),
                        Api::Integer => (self.api.set_integer)(c, vp, n, ptr::null()),
                        Api::Boolean => (self.api.set_boolean)(c, vp, n, ptr::null()),
                        Api::String => (self.api.set_string)(c, vp, n, ptr::null()),
                    };
                    (s, "NULL".into())
                }
            }
        };
        let what = format!("{}(vr {vrs:?}, n {n}, values {shown})", f.name());
        let ok = self.done(pending, f, &what, &exp, st);
        let p = self.p;
        let Some(slot) = self.slot.as_mut() else { return };
        let r = &mut slot.r;
        if ok {
            for (k, b, q) in writes {
                let ty = p.vars[k].ty;
                if ty != VarType::String {
                    r.values[k] = Some(b);
                }
                let vr = p.vars[k].vr;
                r.wild.retain(|w| *w != vr);
                if q == Quality::Wild {
                    r.wild.push(vr);
                }
            }
        } else if st != OK {
            // A rejected call may have written any of its values: unknown
            // now, and possibly wild.
            for &vr in vrs.iter().flatten().take(n) {
                if let Some(k) = p.index_of(vr) {
                    r.values[k] = None;
                    if !r.wild.contains(&vr) {
                        r.wild.push(vr);
                    }
                }
            }
        }
    }

    fn set_good(&mut self, pk: &mut Picker) {
        let state = self.state();
        let settable_now: Vec<&VarInfo> = self.p.vars.iter().filter(|v| settable(*v, state)).collect();
        let pool: Vec<&VarInfo> = if settable_now.is_empty() { self.p.vars.iter().collect() } else { settable_now };
        let first = pool[pk.pick(pool.len())];
        let same: Vec<&VarInfo> = pool.iter().copied().filter(|v| v.ty == first.ty).collect();
        let n = 1 + pk.pick(3);
        let vars: Vec<&VarInfo> = (0..n).map(|i| if i == 0 { first } else { same[pk.pick(same.len())] }).collect();
        let vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let values = match first.ty {
            VarType::Real => Values::Real(vars.iter().map(|v| good_real(pk, v)).collect()),
            VarType::Integer => Values::Integer(vars.iter().map(|v| good_integer(pk, v)).collect()),
            VarType::Boolean => Values::Boolean(vars.iter().map(|_| pk.pick(2) as fmi2Boolean).collect()),
            VarType::String => Values::String(vars.iter().map(|_| c"s".to_owned()).collect()),
        };
        self.set(Api::of(first.ty), Some(vrs), n, Some(values));
    }

    /// Set one variable that is settable now to an admissible (in range,
    /// finite) but extreme value: the set must succeed; initialization and
    /// steps may then fail with fmi2Error, but nothing may crash or become
    /// fatal.
    fn set_wild(&mut self, pk: &mut Picker) {
        let state = self.state();
        let settable_now: Vec<&VarInfo> =
            self.p.vars.iter().filter(|v| settable(*v, state) && v.ty != VarType::Boolean).collect();
        if settable_now.is_empty() {
            return self.set_good(pk);
        }
        let v = settable_now[pk.pick(settable_now.len())];
        let (api, values) = match v.ty {
            VarType::Integer => {
                let xs: Vec<i32> = [0, -1, 1000, 1001, i32::MAX, i32::MIN]
                    .into_iter()
                    .filter(|x| integer_quality(v, *x) != Quality::Bad)
                    .collect();
                (Api::Integer, Values::Integer(vec![if xs.is_empty() { v.start as i32 } else { pk.one_of(&xs) }]))
            }
            _ => {
                let xs: Vec<f64> = WILD_REALS.iter().copied().filter(|x| real_quality(v, *x) != Quality::Bad).collect();
                (Api::Real, Values::Real(vec![if xs.is_empty() { v.start } else { pk.one_of(&xs) }]))
            }
        };
        self.set(api, Some(vec![v.vr]), 1, Some(values));
    }

    /// A set of up to three variables that may be set now, exactly one of
    /// them to a value outside its declared range or items (non-finite, past
    /// min or max, not an item): the call must be refused naming it.
    fn set_bad(&mut self, pk: &mut Picker) {
        let state = self.state();
        let pool: Vec<&VarInfo> =
            self.p.vars.iter().filter(|v| settable(*v, state) && v.ty != VarType::String).collect();
        if pool.is_empty() {
            return self.set_random(pk);
        }
        let v = pool[pk.pick(pool.len())];
        let bad_ints = bad_integers(v);
        let api = match v.ty {
            // A Boolean or an Integer without a range has no bad value of its
            // own type: the Real API is the wrong one for it.
            VarType::Boolean => Api::Real,
            VarType::Integer if bad_ints.is_empty() => Api::Real,
            ty => Api::of(ty),
        };
        let same: Vec<&VarInfo> = pool.iter().copied().filter(|w| w.ty == api.ty()).collect();
        let n = 1 + pk.pick(3);
        let at = pk.pick(n);
        let mut vars: Vec<&VarInfo> =
            (0..n).map(|_| if same.is_empty() { v } else { same[pk.pick(same.len())] }).collect();
        vars[at] = v;
        let vrs: Vec<u32> = vars.iter().map(|w| w.vr).collect();
        let values = match api {
            Api::Integer => Values::Integer(
                (0..n).map(|i| if i == at { pk.one_of(&bad_ints) } else { good_integer(pk, vars[i]) }).collect(),
            ),
            _ => Values::Real(
                (0..n).map(|i| if i == at { pk.one_of(&bad_reals(Some(v))) } else { good_real(pk, vars[i]) }).collect(),
            ),
        };
        self.set(api, Some(vrs), n, Some(values));
    }

    fn random_vrs(&self, pk: &mut Picker, n: usize, ty: Option<VarType>) -> Vec<u32> {
        (0..n)
            .map(|_| {
                if pk.rare(1, 5) {
                    pk.one_of(&self.p.unknown_vrs)
                } else {
                    let typed: Vec<u32> = match ty {
                        Some(t) if !pk.rare(1, 4) => self.p.vrs_of(t),
                        _ => vec![],
                    };
                    if typed.is_empty() {
                        self.p.vars[pk.pick(self.p.vars.len())].vr
                    } else {
                        pk.one_of(&typed)
                    }
                }
            })
            .collect()
    }

    fn random_api(pk: &mut Picker) -> Api {
        pk.one_of(&[Api::Real, Api::Real, Api::Real, Api::Integer, Api::Boolean, Api::String])
    }

    fn set_random(&mut self, pk: &mut Picker) {
        let api = Self::random_api(pk);
        let n = pk.pick(5);
        let vrs = self.random_vrs(pk, n, Some(api.ty()));
        let vars: Vec<Option<&VarInfo>> = vrs.iter().map(|vr| self.p.var(*vr)).collect();
        let values = match api {
            Api::Real => Values::Real(vars.iter().map(|v| random_real(pk, *v)).collect()),
            Api::Integer => Values::Integer(vars.iter().map(|v| random_integer(pk, *v)).collect()),
            Api::Boolean => Values::Boolean(vars.iter().map(|_| random_boolean(pk)).collect()),
            Api::String => Values::String((0..n).map(|i| CString::new(format!("s{i}")).unwrap()).collect()),
        };
        let null_vrs = pk.rare(1, 8);
        let null_values = pk.rare(1, 8);
        self.set(api, (!null_vrs).then_some(vrs), n, (!null_values).then_some(values));
    }

    /// A get call; checks the values of a successful one (the value set
    /// last, or the start value, bit for bit; finite Reals from a model
    /// that only saw good values; fmi2Booleans 0 or 1) and that nothing was
    /// written past `n`. Returns the values (as bits) on fmi2OK.
    fn get(&mut self, api: Api, vrs: Option<Vec<u32>>, n: usize, null_values: bool) -> Option<Vec<u64>> {
        let tainted = self.tainted();
        let f = api.getter();
        let exp = if !f.legal_in(self.state()) || (n > 0 && (null_values || vrs.is_none())) {
            Expect::error()
        } else {
            let offenders: Vec<String> = vrs
                .iter()
                .flatten()
                .take(n)
                .filter_map(|vr| match self.p.var(*vr) {
                    None => Some(vr.to_string()),
                    Some(v) if v.ty != api.ty() => Some(v.name.clone()),
                    Some(_) => None,
                })
                .collect();
            if offenders.is_empty() {
                Expect::Ok
            } else {
                Expect::error_naming(offenders)
            }
        };
        let vp = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
        let c = self.c();
        const CANARY: u64 = 0x5a5a_5a5a_5a5a_5a5a;
        let what = format!("{}(vr {vrs:?}, n {n}{})", f.name(), if null_values { ", value NULL" } else { "" });
        let mut out: Vec<u64> = vec![CANARY; n + 1];
        let mut problems = Vec::new();
        let pending = self.pending();
        let st = unsafe {
            match api {
                Api::Real => {
                    let mut buf = vec![f64::from_bits(CANARY); n + 1];
                    let s = (self.api.get_real)(c, vp, n, if null_values { ptr::null_mut() } else { buf.as_mut_ptr() });
                    out = bits(&buf);
                    if s == OK && !tainted && buf[..n].iter().any(|x| !x.is_finite()) {
                        problems
                            .push(format!("non-finite values {:?} from a model that only saw good values", &buf[..n]));
                    }
                    s
                }
                Api::Integer => {
                    let mut buf = vec![CANARY as i32; n + 1];
                    let s =
                        (self.api.get_integer)(c, vp, n, if null_values { ptr::null_mut() } else { buf.as_mut_ptr() });
                    out = buf.iter().map(|x| value_bits(VarType::Integer, *x as f64)).collect();
                    out[n] = if buf[n] == CANARY as i32 { CANARY } else { 0 };
                    s
                }
                Api::Boolean => {
                    let mut buf = vec![CANARY as i32; n + 1];
                    let s =
                        (self.api.get_boolean)(c, vp, n, if null_values { ptr::null_mut() } else { buf.as_mut_ptr() });
                    if s == OK && buf[..n].iter().any(|b| *b != FMI2_TRUE && *b != FMI2_FALSE) {
                        problems.push(format!("fmi2Boolean values other than 0 and 1: {:?}", &buf[..n]));
                    }
                    out = buf.iter().map(|x| *x as u32 as u64).collect();
                    out[n] = if buf[n] == CANARY as i32 { CANARY } else { 0 };
                    s
                }
                Api::String => {
                    let mut buf: Vec<fmi2String> = vec![CANARY as usize as fmi2String; n + 1];
                    let s =
                        (self.api.get_string)(c, vp, n, if null_values { ptr::null_mut() } else { buf.as_mut_ptr() });
                    out = buf.iter().map(|p| *p as usize as u64).collect();
                    s
                }
            }
        };
        if out[n] != CANARY {
            problems.push(format!("wrote past the {n} values of the array"));
        }
        let fine = self.done(pending, f, &what, &exp, st);
        out.truncate(n);
        if fine && api != Api::String {
            let r = self.meta();
            for (i, vr) in vrs.iter().flatten().take(n).enumerate() {
                let Some(k) = self.p.index_of(*vr) else { continue };
                if let Some(expected) = r.values[k] {
                    self.cov.values_compared += 1;
                    if out[i] != expected {
                        problems.push(format!(
                            "'{}' reads {:#x}, but {:#x} was set last (or is its start value)",
                            self.p.vars[k].name, out[i], expected
                        ));
                    }
                }
            }
        }
        if !problems.is_empty() {
            self.fail(format!("{what}: {problems:?}"));
        }
        fine.then_some(out)
    }

    fn get_all(&mut self) -> Option<Vec<u64>> {
        let reals = self.p.vrs_of(VarType::Real);
        let ints = self.p.vrs_of(VarType::Integer);
        let bools = self.p.vrs_of(VarType::Boolean);
        let r = self.get(Api::Real, Some(reals.clone()), reals.len(), false);
        if !ints.is_empty() {
            self.get(Api::Integer, Some(ints.clone()), ints.len(), false);
        }
        if !bools.is_empty() {
            self.get(Api::Boolean, Some(bools.clone()), bools.len(), false);
        }
        r
    }

    /// A few variables of one type, by valid references.
    fn get_good(&mut self, pk: &mut Picker) {
        let first = &self.p.vars[pk.pick(self.p.vars.len())];
        let same = self.p.vrs_of(first.ty);
        let n = 1 + pk.pick(4);
        let vrs: Vec<u32> = (0..n).map(|i| if i == 0 { first.vr } else { pk.one_of(&same) }).collect();
        self.get(Api::of(first.ty), Some(vrs), n, false);
    }

    /// All Real values as bits, when the state allows reading them.
    fn reals_if_readable(&mut self) -> Option<Vec<u64>> {
        if !Function::GetReal.legal_in(self.state()) {
            return None;
        }
        let reals = self.p.vrs_of(VarType::Real);
        self.get(Api::Real, Some(reals.clone()), reals.len(), false)
    }

    fn get_random(&mut self, pk: &mut Picker) {
        let api = Self::random_api(pk);
        let n = pk.pick(5);
        let vrs = self.random_vrs(pk, n, Some(api.ty()));
        let null_vrs = pk.rare(1, 8);
        let null_values = pk.rare(1, 8);
        self.get(api, (!null_vrs).then_some(vrs), n, null_values);
    }

    // --- logging, status, unsupported functions ------------------------------

    /// fmi2SetDebugLogging; `good`: only declared categories, no NULLs.
    fn debug_logging(&mut self, pk: &mut Picker, good: bool) {
        let on = pk.pick(2) == 0;
        let n = pk.pick(4);
        let cats = &self.p.categories;
        let names: Vec<Option<CString>> = (0..n)
            .map(|_| match if good { 0 } else { pk.pick(8) } {
                0..=4 => Some(CString::new(cats[pk.pick(cats.len())].as_str()).unwrap()),
                5 => Some(CString::new("logNothing").unwrap()),
                6 => Some(CString::new("").unwrap()),
                _ => None,
            })
            .collect();
        let ptrs: Vec<fmi2String> = names.iter().map(|s| s.as_ref().map_or(ptr::null(), |s| s.as_ptr())).collect();
        let null_array = !good && n > 0 && pk.rare(1, 8);
        let f = Function::SetDebugLogging;
        let exp = if !f.legal_in(self.state()) || null_array {
            Expect::error()
        } else {
            // An undeclared category must be named; a NULL one has no name.
            let offenders: Vec<String> = names
                .iter()
                .filter_map(|s| match s {
                    None => Some(String::new()),
                    Some(s) if !cats.iter().any(|c| c.as_bytes() == s.as_bytes()) => {
                        Some(s.to_string_lossy().into_owned())
                    }
                    Some(_) => None,
                })
                .collect();
            if offenders.is_empty() {
                Expect::Ok
            } else {
                Expect::error_naming(offenders)
            }
        };
        let pending = self.pending();
        let st = unsafe {
            (self.api.set_debug_logging)(
                self.c(),
                on as fmi2Boolean,
                n,
                if null_array { ptr::null() } else { ptrs.as_ptr() },
            )
        };
        let what = format!("fmi2SetDebugLogging({on}, {names:?}{})", if null_array { ", NULL array" } else { "" });
        self.done(pending, f, &what, &exp, st);
    }

    /// fmi2Get*Status; `good`: a valid kind and a value pointer.
    fn status(&mut self, pk: &mut Picker, good: bool) {
        let which = pk.pick(5);
        let kind = if good { pk.pick(4) as i32 } else { pk.one_of(&[0, 1, 2, 3, -1, 4, 99, i32::MIN]) };
        let null = !good && pk.rare(1, 4);
        let f = [
            Function::GetStatus,
            Function::GetRealStatus,
            Function::GetIntegerStatus,
            Function::GetBooleanStatus,
            Function::GetStringStatus,
        ][which];
        let r = self.meta();
        let exp = if !f.legal_in(r.state) || null || !(FMI2_DO_STEP_STATUS..=FMI2_TERMINATED).contains(&kind) {
            Expect::error()
        } else if Policy::DELIVERABLE_STATUS.contains(&(f, kind)) {
            Expect::Ok
        } else {
            Expect::Discard
        };
        let c = self.c();
        let what = format!("{}(kind {kind}{})", f.name(), if null { ", value NULL" } else { "" });
        let mut problem = None;
        let pending = self.pending();
        let st = unsafe {
            match which {
                0 => {
                    let mut v: fmi2Status = -99;
                    (self.api.get_status)(c, kind, if null { ptr::null_mut() } else { &mut v })
                }
                1 => {
                    let mut v = f64::NAN;
                    let s = (self.api.get_real_status)(c, kind, if null { ptr::null_mut() } else { &mut v });
                    if s == OK && v.to_bits() != r.time.to_bits() {
                        problem = Some(format!(
                            "fmi2LastSuccessfulTime is {v:e}, the last communication point is {:e}",
                            r.time
                        ));
                    }
                    s
                }
                2 => {
                    let mut v = 0;
                    (self.api.get_integer_status)(c, kind, if null { ptr::null_mut() } else { &mut v })
                }
                3 => {
                    let mut v = -99;
                    let s = (self.api.get_boolean_status)(c, kind, if null { ptr::null_mut() } else { &mut v });
                    if s == OK && v != FMI2_FALSE {
                        problem = Some(format!("fmi2Terminated is {v}; the slave never asks to stop (fmi2False)"));
                    }
                    s
                }
                _ => {
                    let mut v: fmi2String = ptr::null();
                    (self.api.get_string_status)(c, kind, if null { ptr::null_mut() } else { &mut v })
                }
            }
        };
        self.done(pending, f, &what, &exp, st);
        if let Some(p) = problem {
            self.fail(format!("{what}: {p}"));
        }
    }

    /// Functions for capabilities the description does not declare (and
    /// fmi2CancelStep, legal only while a step is in progress): always
    /// fmi2Error, with a message naming the function.
    fn unsupported(&mut self, pk: &mut Picker) {
        let caps = self.p.caps.clone().unwrap_or_default();
        let mut choices = vec![Function::CancelStep];
        if !caps.provides_directional_derivative {
            choices.push(Function::GetDirectionalDerivative);
        }
        if !caps.can_interpolate_inputs {
            choices.push(Function::SetRealInputDerivatives);
        }
        if caps.max_output_derivative_order == 0 {
            choices.push(Function::GetRealOutputDerivatives);
        }
        let f = pk.one_of(&choices);
        let vr = self.p.vars[0].vr;
        let (mut dz, dv, order, mut out) = (0.0, 1.0, 1, 0.0);
        let c = self.c();
        let pending = self.pending();
        let st = unsafe {
            match f {
                Function::GetDirectionalDerivative => {
                    (self.api.get_directional_derivative)(c, &vr, 1, &vr, 1, &dv, &mut dz)
                }
                Function::SetRealInputDerivatives => (self.api.set_real_input_derivatives)(c, &vr, 1, &order, &dv),
                Function::GetRealOutputDerivatives => {
                    (self.api.get_real_output_derivatives)(c, &vr, 1, &order, &mut out)
                }
                _ => (self.api.cancel_step)(c),
            }
        };
        self.done(pending, f, f.name(), &Expect::error(), st);
    }

    // --- FMU state -----------------------------------------------------------

    fn snap_index(&self, pk: &mut Picker) -> Option<usize> {
        (!self.snaps.is_empty()).then(|| pk.pick(self.snaps.len()))
    }

    /// A pointer that is no FMU state (nor instance) of this FMU: a block
    /// of words that starts with ASCII "JUNKJUNK" (an FMU that took it for
    /// its own would be recognising its objects by something it did not write).
    fn junk(&mut self, pk: &mut Picker) -> *mut std::ffi::c_void {
        let seed = pk.pick(1 << 20) as u64;
        let mut b = Box::new([0u64; 32]);
        for (i, w) in b.iter_mut().enumerate() {
            *w = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(i as u32) ^ i as u64;
        }
        b[0] = u64::from_le_bytes(*b"JUNKJUNK");
        let p = b.as_mut_ptr() as *mut std::ffi::c_void;
        self.junk.push(b);
        p
    }

    /// fmi2GetFMUstate: `target` None = into a new state, Some(i) = overwrite
    /// snapshot i; `null` passes a NULL FMUstate pointer. Returns the index.
    fn get_state(&mut self, target: Option<usize>, null: bool) -> Option<usize> {
        let f = Function::GetFMUstate;
        let exp = self.by_table(f, null);
        let reals = self.reals_if_readable();
        let mut s: fmi2FMUstate = target.map_or(ptr::null_mut(), |i| self.snaps[i].ptr);
        let pending = self.pending();
        let st = unsafe { (self.api.get_fmu_state)(self.c(), if null { ptr::null_mut() } else { &mut s }) };
        let what = format!("fmi2GetFMUstate(into {target:?}{})", if null { ", NULL" } else { "" });
        let ok = self.done(pending, f, &what, &exp, st);
        let meta = self.meta();
        match (target, st == OK) {
            (None, _) if !s.is_null() => {
                if !ok {
                    self.fail(format!("fmi2GetFMUstate returned {st} but allocated a state"));
                }
                self.snaps.push(Snap { ptr: s, meta, reals });
                Some(self.snaps.len() - 1)
            }
            (None, true) => {
                self.fail("fmi2GetFMUstate returned fmi2OK and a NULL state".into());
                None
            }
            (Some(i), true) => {
                if s.is_null() {
                    self.fail("fmi2GetFMUstate returned fmi2OK and a NULL state".into());
                    self.snaps.remove(i);
                    return None;
                }
                self.snaps[i] = Snap { ptr: s, meta, reals };
                Some(i)
            }
            (Some(i), false) => {
                if s != self.snaps[i].ptr {
                    self.fail(format!("fmi2GetFMUstate returned {st} and changed the state pointer"));
                }
                None
            }
            (None, false) => None,
        }
    }

    /// fmi2SetFMUstate with snapshot i, or with a bad pointer (0 NULL,
    /// 1 the instance itself, 2 junk). Returns true on fmi2OK.
    fn set_state(&mut self, src: Result<usize, usize>, pk: &mut Picker) -> bool {
        let (ptr_, what) = match src {
            Ok(i) => (self.snaps[i].ptr, format!("fmi2SetFMUstate(snapshot {i} of {:?})", self.snaps[i].meta.state)),
            Err(0) => (ptr::null_mut(), "fmi2SetFMUstate(NULL)".into()),
            Err(1) => (self.c(), "fmi2SetFMUstate(the instance pointer)".into()),
            Err(_) => (self.junk(pk), "fmi2SetFMUstate(junk)".into()),
        };
        let f = Function::SetFMUstate;
        let exp = self.by_table(f, src.is_err());
        let pending = self.pending();
        let st = unsafe { (self.api.set_fmu_state)(self.c(), ptr_) };
        let restored = src.ok().map(|i| (self.snaps[i].meta.clone(), self.snaps[i].reals.clone()));
        let ok = self.done(pending, f, &what, &exp, st);
        if ok {
            if let Some((m, _)) = &restored {
                *self.r() = m.clone();
            }
            self.cov.states_restored += 1;
            // The values read when the state was taken must come back bit for bit.
            if let Some((_, Some(before))) = restored {
                if let Some(now) = self.reals_if_readable() {
                    self.cov.round_trips_compared += 1;
                    if now != before {
                        self.fail(format!("{what}: the Real values differ from those when the state was taken:\n  before {before:x?}\n  now    {now:x?}"));
                    }
                }
            }
        }
        ok
    }

    /// fmi2FreeFMUstate of snapshot i, or 0 a NULL pointer, 1 a pointer to
    /// NULL (both ignored, as the standard says), 2 junk (rejected).
    fn free_state(&mut self, target: Result<usize, usize>, pk: &mut Picker) {
        let f = Function::FreeFMUstate;
        let exp = self.by_table(f, target == Err(2));
        let c = self.c();
        let pending = self.pending();
        match target {
            Ok(i) => {
                let mut s = self.snaps[i].ptr;
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                if self.done(pending, f, &format!("fmi2FreeFMUstate(snapshot {i})"), &exp, st) {
                    if !s.is_null() {
                        self.fail("fmi2FreeFMUstate did not set the state pointer to NULL".into());
                    }
                    self.snaps.remove(i);
                }
            }
            Err(0) => {
                let st = unsafe { (self.api.free_fmu_state)(c, ptr::null_mut()) };
                self.done(pending, f, "fmi2FreeFMUstate(NULL)", &exp, st);
            }
            Err(1) => {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                self.done(pending, f, "fmi2FreeFMUstate(pointer to NULL)", &exp, st);
            }
            Err(_) => {
                let mut s = self.junk(pk);
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                self.done(pending, f, "fmi2FreeFMUstate(junk)", &exp, st);
            }
        }
    }

    /// Serialize snapshot `src` (size_mode: 0 exact, 1 larger, 2 smaller,
    /// 3 NULL buffer), corrupt it (`corruption`), deserialize it (into: 0 new,
    /// 1 over an existing snapshot, 2 NULL FMUstate pointer, 3 NULL bytes).
    /// Returns the index of the deserialized snapshot.
    fn serial(
        &mut self,
        src: usize,
        size_mode: usize,
        corruption: usize,
        into: usize,
        pk: &mut Picker,
    ) -> Option<usize> {
        let s = self.snaps[src].ptr;
        let c = self.c();
        let null_size = size_mode == 3 && pk.rare(1, 2);
        let mut size = usize::MAX;
        let f = Function::SerializedFMUstateSize;
        let exp = self.by_table(f, null_size);
        let pending = self.pending();
        let st =
            unsafe { (self.api.serialized_fmu_state_size)(c, s, if null_size { ptr::null_mut() } else { &mut size }) };
        let what = format!("fmi2SerializedFMUstateSize(snapshot {src}{})", if null_size { ", NULL" } else { "" });
        if !self.done(pending, f, &what, &exp, st) {
            return None;
        }
        if size == 0 || size > 1 << 24 {
            self.fail(format!("fmi2SerializedFMUstateSize gave {size} bytes"));
            return None;
        }
        let len = match size_mode {
            1 => size + 16,
            2 => size - 1,
            _ => size,
        };
        let mut buf = vec![0xa5u8; len + 16];
        let f = Function::SerializeFMUstate;
        let exp = self.by_table(f, size_mode >= 2);
        let pending = self.pending();
        let st = unsafe {
            (self.api.serialize_fmu_state)(
                c,
                s,
                if size_mode == 3 { ptr::null_mut() } else { buf.as_mut_ptr() as *mut fmi2Byte },
                len,
            )
        };
        let what = format!(
            "fmi2SerializeFMUstate(snapshot {src}, {len} bytes for {size}{})",
            if size_mode == 3 { ", NULL buffer" } else { "" }
        );
        let fine = self.done(pending, f, &what, &exp, st);
        if buf[size.min(len)..].iter().any(|b| *b != 0xa5) {
            self.fail(format!("{what}: wrote more than {} bytes", size.min(len)));
        }
        if !fine {
            return None;
        }
        buf.truncate(size);
        let Some(layout) = SerialLayout::parse(&buf) else {
            self.fail(format!("the serialized state does not have the layout of snapshot.rs: {buf:02x?}"));
            return None;
        };
        let original = self.snaps[src].meta.clone();
        // The reference model after restoring the bytes: Some(Some(meta))
        // accepted, Some(None) rejected, None either (model bytes changed, or
        // a state the model was not in: the model decides what it can load).
        let with = |m: SerialMeta, o: &RefMeta| RefMeta {
            state: m.state,
            time: m.time,
            start: m.start,
            stop: m.stop,
            ..o.clone()
        };
        let mut expect: Option<Option<RefMeta>>;
        let name;
        let mut why = "restoring edited model bytes";
        match corruption {
            0 => {
                name = "none".to_string();
                let m = layout.meta(&buf);
                if m.as_ref().is_none_or(|m| {
                    (m.state, m.time.to_bits(), m.start.to_bits(), m.stop.map(f64::to_bits))
                        != (
                            original.state,
                            original.time.to_bits(),
                            original.start.to_bits(),
                            original.stop.map(f64::to_bits),
                        )
                }) {
                    self.fail(format!("the serialized state says {m:?}, the state was taken as {original:?}"));
                }
                expect = Some(m.map(|m| with(m, &original)));
            }
            1 => {
                let i = pk.pick(buf.len());
                let x = 1 + pk.pick(255) as u8;
                buf[i] ^= x;
                name = format!("byte {i} ^= {x:#x}, checksum not fixed");
                expect = Some(None);
            }
            2 => {
                let n = pk.pick(buf.len());
                buf.truncate(n);
                name = format!("truncated to {n} bytes");
                expect = Some(None);
            }
            3 => {
                let n = 1 + pk.pick(16);
                buf.extend((0..n).map(|i| i as u8));
                name = format!("{n} bytes appended");
                expect = Some(None);
            }
            4 => {
                let b = pk.one_of(&[0u8, 1, 2, 3, 4, 8, 16, 32, 64, 128, 255]);
                buf[layout.state] = b;
                layout.fix_checksum(&mut buf);
                name = format!("state byte = {b}, checksum fixed");
                // A state the model was not in: its values may not fit it (the
                // controller refuses a k_hat outside [k_min, k_max] once it is
                // said to be initialized), so it may accept or refuse.
                expect = match layout.meta(&buf) {
                    None => Some(None),
                    Some(m) if m.state == original.state => Some(Some(RefMeta { opaque: true, ..with(m, &original) })),
                    Some(_) => {
                        why = "restoring a state the model was not in";
                        None
                    }
                };
            }
            5 => {
                let field = pk.one_of(&[layout.time, layout.start, layout.stop]);
                let v = pk.one_of(&[f64::NAN, f64::INFINITY, -1.0, 1e300, 0.0, 2.5]);
                buf[field..field + 8].copy_from_slice(&v.to_bits().to_le_bytes());
                layout.fix_checksum(&mut buf);
                name = format!("time field at {field} = {v}, checksum fixed");
                expect = Some(layout.meta(&buf).map(|m| with(m, &original)));
            }
            6 => {
                let b = pk.one_of(&[0u8, 1, 2, 255]);
                buf[layout.has_stop] = b;
                layout.fix_checksum(&mut buf);
                name = format!("has-stop byte = {b}, checksum fixed");
                expect = Some(layout.meta(&buf).map(|m| with(m, &original)));
            }
            7 => {
                let (field, what) = pk.one_of(&[
                    (layout.format, "format"),
                    (layout.guid.start + 5, "GUID"),
                    (layout.payload_len, "payload length"),
                    (layout.model_len, "model length"),
                ]);
                buf[field] ^= 1 + pk.pick(255) as u8;
                layout.fix_checksum(&mut buf);
                name = format!("{what} changed, checksum fixed");
                expect = Some(None);
            }
            _ => {
                let i = layout.model.start + pk.pick(layout.model.len());
                let x = 1 + pk.pick(255) as u8;
                buf[i] ^= x;
                layout.fix_checksum(&mut buf);
                name = format!("model byte {i} ^= {x:#x}, checksum fixed");
                expect = None;
            }
        }
        let (null_target, null_bytes) = (into == 2, into == 3 && !buf.is_empty());
        if null_target || null_bytes {
            expect = Some(None);
        }
        let f = Function::DeSerializeFMUstate;
        let exp = match (f.legal_in(self.state()), &expect) {
            (false, _) | (_, Some(None)) => Expect::error(),
            (_, Some(Some(_))) => Expect::Ok,
            (_, None) => Expect::OkOrError { names: vec![], why },
        };
        let target = (into == 1).then(|| self.snap_index(pk)).flatten();
        let mut out: fmi2FMUstate = target.map_or(ptr::null_mut(), |i| self.snaps[i].ptr);
        let pending = self.pending();
        let st = unsafe {
            (self.api.deserialize_fmu_state)(
                c,
                if null_bytes { ptr::null() } else { buf.as_ptr() as *const fmi2Byte },
                buf.len(),
                if null_target { ptr::null_mut() } else { &mut out },
            )
        };
        let what = format!(
            "fmi2DeSerializeFMUstate({} bytes, corruption: {name}, into {target:?}{}{})",
            buf.len(),
            if null_target { ", NULL FMUstate" } else { "" },
            if null_bytes { ", NULL bytes" } else { "" }
        );
        let ok = self.done(pending, f, &what, &exp, st);
        if corruption != 0 {
            if st == OK {
                self.cov.corrupt_states_accepted += 1;
            } else {
                self.cov.corrupt_states_rejected += 1;
            }
        }
        if st != OK {
            if target.is_none() && !out.is_null() {
                self.fail(format!("{what} returned {st} but allocated a state"));
                self.snaps.push(Snap { ptr: out, meta: RefMeta::instantiated(self.p), reals: None });
            }
            return None;
        }
        if !ok || out.is_null() {
            if out.is_null() {
                self.fail(format!("{what} returned fmi2OK and a NULL state"));
            }
            return None;
        }
        let meta = match expect {
            Some(Some(m)) => m,
            // Accepted changed model bytes: the times as written, the model's content unknown.
            _ => match layout.meta(&buf) {
                Some(m) => RefMeta { opaque: true, values: vec![None; self.p.vars.len()], ..with(m, &original) },
                None => {
                    self.fail(format!("{what} accepted an invalid state"));
                    RefMeta::instantiated(self.p)
                }
            },
        };
        // The values read when the original was taken, unless corrupted.
        let reals = (corruption == 0).then(|| self.snaps[src].reals.clone()).flatten();
        let snap = Snap { ptr: out, meta, reals };
        match target {
            Some(i) => {
                self.snaps[i] = snap;
                Some(i)
            }
            None => {
                self.snaps.push(snap);
                Some(self.snaps.len() - 1)
            }
        }
    }

    /// Take a state, serialize and deserialize it, step, restore either
    /// copy and step again: the same values bit for bit each time.
    fn round_trip(&mut self, pk: &mut Picker) {
        let Some(i) = self.get_state(None, false) else { return };
        let Some(j) = self.serial(i, 0, 0, 0, pk) else { return };
        if self.state() == RefState::StepComplete {
            let r = self.meta();
            let mut h = pk.one_of(&self.p.good_steps);
            if let Some(stop) = r.stop {
                h = h.min(stop - r.time);
            }
            if h > 0.0 && self.step(r.time, h) {
                let first = self.reals_if_readable();
                for k in [j, i] {
                    if self.set_state(Ok(k), pk) && self.step(r.time, h) {
                        let again = self.reals_if_readable();
                        self.cov.round_trips_compared += 1;
                        if again != first {
                            self.fail(format!(
                                "a step from a restored state (snapshot {k}) differs from the step from the original:\n  first {first:x?}\n  again {again:x?}"
                            ));
                        }
                    }
                }
            }
        }
        for k in [j.max(i), j.min(i)] {
            if k < self.snaps.len() {
                self.free_state(Ok(k), pk);
            }
        }
    }

    // --- foreign and NULL components -----------------------------------------

    /// A function of the API called with `c`, which is not an instance; all
    /// must return fmi2Error (FreeInstance must do nothing). There is no
    /// logger to tell.
    fn call_with(&mut self, c: fmi2Component, label: &str, pk: &mut Picker) {
        let vr = self.p.vars[0].vr;
        let mut x = 0.0;
        let mut s: fmi2FMUstate = ptr::null_mut();
        let (name, st) = unsafe {
            match pk.pick(12) {
                0 => ("fmi2SetupExperiment", (self.api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0)),
                1 => ("fmi2EnterInitializationMode", (self.api.enter_initialization_mode)(c)),
                2 => ("fmi2ExitInitializationMode", (self.api.exit_initialization_mode)(c)),
                3 => ("fmi2DoStep", (self.api.do_step)(c, 0.0, 0.01, 1)),
                4 => ("fmi2GetReal", (self.api.get_real)(c, &vr, 1, &mut x)),
                5 => ("fmi2SetReal", (self.api.set_real)(c, &vr, 1, &x)),
                6 => ("fmi2Reset", (self.api.reset)(c)),
                7 => ("fmi2Terminate", (self.api.terminate)(c)),
                8 => ("fmi2GetFMUstate", (self.api.get_fmu_state)(c, &mut s)),
                9 => ("fmi2SetDebugLogging", (self.api.set_debug_logging)(c, 1, 0, ptr::null())),
                10 => ("fmi2GetRealStatus", (self.api.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut x)),
                _ => {
                    (self.api.free_instance)(c);
                    ("fmi2FreeInstance", ERROR)
                }
            }
        };
        self.trace.push(format!("{name}({label}) -> {st}"));
        self.cov.calls += 1;
        if st != ERROR {
            self.fail(format!("{name}({label}) returned {st}, not fmi2Error"));
        }
        if !s.is_null() {
            self.fail(format!("{name}({label}) created an FMU state"));
        }
    }

    // --- one operation -------------------------------------------------------

    /// The next call(s) of the normal sequence: towards Step Complete, then steps.
    fn advance(&mut self, pk: &mut Picker) {
        let state = self.state();
        let all_the_way = pk.rare(1, 2);
        match state {
            RefState::StepComplete => {
                self.step_good(pk);
                return;
            }
            RefState::Fatal => {
                self.free_instance();
                return;
            }
            RefState::Instantiated | RefState::InitializationMode => {}
            _ => self.reset(),
        }
        loop {
            let before = (self.state(), self.meta().setup_done);
            match before {
                (RefState::Instantiated, false) => self.setup_good(pk),
                (RefState::Instantiated, true) => self.enter(),
                (RefState::InitializationMode, _) => {
                    if pk.rare(1, 2) {
                        self.set_good(pk);
                    }
                    self.exit()
                }
                _ => return,
            }
            let after = (self.state(), self.meta().setup_done);
            if !all_the_way || self.failure.is_some() || after == before {
                return;
            }
        }
    }

    /// Out of the Error state: mostly fmi2Reset, sometimes the restore of
    /// an FMU state taken outside it, rarely a new instance.
    fn recover(&mut self, pk: &mut Picker) {
        let good: Vec<usize> = (0..self.snaps.len())
            .filter(|&i| !matches!(self.snaps[i].meta.state, RefState::Error | RefState::Fatal))
            .collect();
        match pk.pick(20) {
            0..=13 => self.reset(),
            14..=18 if !good.is_empty() => {
                let i = pk.one_of(&good);
                self.set_state(Ok(i), pk);
            }
            19 => self.free_instance(),
            _ => self.reset(),
        }
    }

    /// A call made in the Error state: reads and FMU states are legal there,
    /// the rest must be refused.
    fn in_error(&mut self, pk: &mut Picker) {
        match pk.pick(12) {
            0 => {
                self.get_all();
            }
            1 => self.get_good(pk),
            2 => self.get_random(pk),
            3 => self.status(pk, true),
            4 => {
                let t = self.meta().time;
                self.step(t, 0.01);
            }
            5 => self.set_good(pk),
            6 => self.terminate(),
            7 => self.enter(),
            8 => self.exit(),
            9 => self.setup_good(pk),
            10 => {
                self.get_state(None, false);
            }
            _ => self.debug_logging(pk, true),
        }
    }

    /// Legal calls (fmi2Reset, fmi2SetupExperiment, fmi2Enter/ExitInitializationMode,
    /// fmi2Terminate) towards `target`; stops where a call does not lead on.
    fn go_to(&mut self, target: RefState, pk: &mut Picker) {
        use RefState::*;
        let order = [Instantiated, InitializationMode, StepComplete, Terminated];
        let rank = |s: RefState| order.iter().position(|o| *o == s);
        for _ in 0..6 {
            let now = self.state();
            if now == target || self.failure.is_some() {
                return;
            }
            match (rank(now), rank(target)) {
                (Some(a), Some(b)) if a < b => match now {
                    Instantiated if !self.meta().setup_done && pk.rare(1, 2) => self.setup_good(pk),
                    Instantiated => self.enter(),
                    InitializationMode => self.exit(),
                    _ => self.terminate(),
                },
                _ => self.reset(),
            }
        }
    }

    /// A function of the normal sequence, with good arguments, in a state
    /// (one of the four main ones, reached by legal calls) whose row of the
    /// table does not allow it: it must be refused.
    fn wrong_state_call(&mut self, pk: &mut Picker) {
        use RefState::*;
        let target = pk.one_of(&[Instantiated, InitializationMode, StepComplete, Terminated]);
        self.go_to(target, pk);
        let state = self.state();
        let candidates: Vec<Function> = [
            Function::SetupExperiment,
            Function::EnterInitializationMode,
            Function::ExitInitializationMode,
            Function::Terminate,
            Function::DoStep,
            Function::GetReal,
            Function::SetReal,
            Function::GetRealStatus,
        ]
        .into_iter()
        .filter(|f| !f.legal_in(state))
        .collect();
        if candidates.is_empty() {
            return self.set_bad(pk);
        }
        match pk.one_of(&candidates) {
            Function::SetupExperiment => self.setup_good(pk),
            Function::EnterInitializationMode => self.enter(),
            Function::ExitInitializationMode => self.exit(),
            Function::Terminate => self.terminate(),
            Function::DoStep => {
                let t = self.meta().time;
                self.step(t, 0.01);
            }
            Function::GetReal => self.get_good(pk),
            Function::SetReal => self.set_good(pk),
            _ => self.status(pk, true),
        }
    }

    /// One bad call: wrong values, references, causalities, states or
    /// pointers (or, now and then, a random call that happens to be good).
    fn bad_call(&mut self, pk: &mut Picker) {
        match pk.pick(20) {
            0..=3 => self.set_bad(pk),
            4..=7 => self.wrong_state_call(pk),
            8 | 9 => self.set_random(pk),
            10 => self.get_random(pk),
            11 | 12 => self.step_random(pk),
            13 => self.setup_random(pk),
            14 => self.status(pk, false),
            15 => self.debug_logging(pk, false),
            16 => self.unsupported(pk),
            17 => {
                let src = match self.snap_index(pk) {
                    Some(i) => i,
                    None => match self.get_state(None, false) {
                        Some(i) => i,
                        None => return,
                    },
                };
                let size_mode = if pk.rare(1, 3) { 1 + pk.pick(3) } else { 0 };
                let corruption = 1 + pk.pick(8);
                let into = if pk.rare(1, 4) { 1 + pk.pick(3) } else { 0 };
                self.serial(src, size_mode, corruption, into, pk);
            }
            18 => match pk.pick(3) {
                0 => {
                    self.get_state(None, true);
                }
                1 => {
                    let which = pk.pick(3);
                    self.set_state(Err(which), pk);
                }
                _ => self.free_state(Err(2), pk),
            },
            _ => match pk.pick(3) {
                0 => self.call_with(ptr::null_mut(), "NULL", pk),
                1 => {
                    let (c, label) = match self.snap_index(pk) {
                        Some(i) if pk.rare(1, 2) => (self.snaps[i].ptr, "an FMU state"),
                        _ => (self.junk(pk), "junk"),
                    };
                    self.call_with(c, label, pk)
                }
                _ => {
                    let name = pk.one_of(&[None, Some(c""), Some(c"inst")]);
                    let kind = pk.one_of(&[FMI2_MODEL_EXCHANGE, 2, -1, FMI2_CO_SIMULATION]);
                    let guid_variant = pk.pick(5);
                    let callbacks_variant = pk.pick(3);
                    self.instantiate(name, kind, false, guid_variant, callbacks_variant, false, false);
                }
            },
        }
    }

    fn run_op(&mut self, kind: Kind, (_, a, b, c): OpWords) {
        let mut pk = Picker::new([a, b, c]);
        if self.slot.is_none() {
            self.instantiate_valid();
            return;
        }
        let pk = &mut pk;
        match kind {
            Kind::Advance => self.advance(pk),
            Kind::SetGood => self.set_good(pk),
            Kind::SetWild => {
                // A few calls on with the wild value, then mostly a reset:
                // the calls whose outcome the model decides stay few.
                self.set_wild(pk);
                for _ in 0..pk.pick(4) {
                    self.advance(pk);
                }
                if pk.rare(3, 4) {
                    self.reset();
                }
            }
            Kind::StepGood => {
                if self.state() == RefState::StepComplete {
                    self.step_good(pk);
                } else {
                    self.advance(pk);
                }
            }
            Kind::GetAll => {
                self.get_all();
            }
            Kind::GetGood => self.get_good(pk),
            Kind::Status => self.status(pk, true),
            Kind::DebugLogging => self.debug_logging(pk, true),
            Kind::GetState => {
                let target = if pk.rare(1, 3) { self.snap_index(pk) } else { None };
                self.get_state(target, false);
            }
            Kind::SetState => {
                if let Some(i) = self.snap_index(pk) {
                    self.set_state(Ok(i), pk);
                } else {
                    self.get_state(None, false);
                }
            }
            Kind::FreeState => match self.snap_index(pk) {
                Some(i) if !pk.rare(1, 4) => self.free_state(Ok(i), pk),
                _ => self.free_state(Err(pk.pick(2)), pk),
            },
            Kind::Serial => {
                let src = match self.snap_index(pk) {
                    Some(i) => i,
                    None => match self.get_state(None, false) {
                        Some(i) => i,
                        None => return,
                    },
                };
                let size_mode = if pk.rare(1, 4) { 1 } else { 0 };
                let into = if pk.rare(1, 4) { 1 } else { 0 };
                self.serial(src, size_mode, 0, into, pk);
            }
            Kind::RoundTrip => self.round_trip(pk),
            Kind::Terminate => {
                if Function::Terminate.legal_in(self.state()) {
                    self.terminate()
                } else {
                    self.advance(pk)
                }
            }
            Kind::Reset => self.reset(),
            Kind::Version => {
                let (v, tp) = unsafe { ((self.api.get_version)(), (self.api.get_types_platform)()) };
                let v = (!v.is_null()).then(|| unsafe { CStr::from_ptr(v) }.to_owned());
                let tp = (!tp.is_null()).then(|| unsafe { CStr::from_ptr(tp) }.to_owned());
                if v.as_deref() != Some(c"2.0") || tp.as_deref() != Some(c"default") {
                    self.fail(format!("fmi2GetVersion {v:?}, fmi2GetTypesPlatform {tp:?}"));
                }
            }
            Kind::Instantiate => {
                // A second, valid instance (freed at once), with or without logging.
                let name = pk.one_of(&[c"inst", c"name with %s and %n"]);
                let (resource, visible, logging_on) = (pk.pick(2) == 1, pk.pick(2) == 1, pk.pick(2) == 1);
                self.instantiate(Some(name), FMI2_CO_SIMULATION, resource, 0, 0, visible, logging_on);
            }
            Kind::Bad => self.bad_call(pk),
            Kind::Recover => self.recover(pk),
            Kind::InError => self.in_error(pk),
        }
    }

    /// Free every FMU state (allowed in every state, also after fmi2Fatal)
    /// and the instance.
    fn cleanup(&mut self) {
        if self.slot.is_none() && !self.snaps.is_empty() {
            self.instantiate_valid();
        }
        while let Some(snap) = self.snaps.pop() {
            let mut s = snap.ptr;
            if self.slot.is_none() {
                self.fail("no instance to free the FMU states with".into());
                break;
            }
            let pending = self.pending();
            let st = unsafe { (self.api.free_fmu_state)(self.c(), &mut s) };
            let exp = self.by_table(Function::FreeFMUstate, false);
            self.done(pending, Function::FreeFMUstate, "fmi2FreeFMUstate (cleanup)", &exp, st);
        }
        self.free_instance();
    }
}
