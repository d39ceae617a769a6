//! Test support for FMUs exported with `fmi-export` (this dev-only crate is a
//! dev-dependency of the model crates, so no FMU binary contains it).
//!
//! The hardening tests of every model crate share this code:
//!
//! * [`Fmi2Api`] and [`fmi2_api!`](crate::fmi2_api): a table of the
//!   `extern "C"` functions that [`export_fmu!`](fmi_export::export_fmu) defined
//!   in a model crate, so generic code calls the real C symbols. Each test
//!   binary links exactly one model crate (two would define every `fmi2*`
//!   symbol twice).
//! * [`Log`] and [`callbacks`]: a master-side logger that checks what the
//!   FMU passes to it.
//! * [`Driver`]: executes a random call sequence (decoded from proptest's
//!   words) and checks every returned status against a *reference model* of
//!   the FMI 2.0 co-simulation state machine that is written here from the
//!   standard (section 4.2.4 and the settability rules of section 2.2.7),
//!   not from `state_machine.rs`.
//! * [`CountingAlloc`]: a counting global allocator (per thread), for exact
//!   leak checks; [`rss_bytes`] for the resident set size.
//! * [`Fmu`]: a small RAII wrapper for straight-line tests (threads, memory).
//!
//! Nothing here uses proptest itself (this crate's `[dependencies]` stay as
//! they are); the model crates' tests turn proptest's random words into
//! calls with [`run_sequence`].

// Test code: FMU states and components are opaque handles passed straight
// to the FMU's C functions (never dereferenced here); logs and junk buffers
// are boxed because the FMU holds their addresses.
#![allow(
    clippy::missing_safety_doc,
    clippy::too_many_arguments,
    clippy::not_unsafe_ptr_arg_deref,
    clippy::vec_box,
    clippy::nonminimal_bool
)]

use fmi_export::types::*;
use fmi_export::variables::{Access, Causality, Initial, Variability};
use fmi_export::FmuModel;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::Mutex;

// ===========================================================================
// The C API of one FMU as a table of function pointers
// ===========================================================================

/// Every FMI 2.0 function of one FMU: the export layer's one list of the C API.
pub use fmi_export::api::Fmi2Api;
pub const OK: fmi2Status = 0;
pub const WARNING: fmi2Status = 1;
pub const DISCARD: fmi2Status = 2;
pub const ERROR: fmi2Status = 3;
pub const FATAL: fmi2Status = 4;

// ===========================================================================
// The master's logger
// ===========================================================================

/// One message the logger received.
#[derive(Debug, Clone)]
pub struct LogEntry {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// What the logger of one instance received (its component environment
/// points here), and what was wrong with the calls.
#[derive(Default)]
pub struct Log {
    pub entries: Mutex<Vec<LogEntry>>,
    /// Arguments that break the logger's contract (NULL strings, a status
    /// outside fmi2Status, an undeclared category, a format with directives).
    pub violations: Mutex<Vec<String>>,
}

impl Log {
    pub fn entries(&self) -> Vec<LogEntry> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    pub fn violations(&self) -> Vec<String> {
        self.violations.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    pub fn last(&self) -> String {
        self.entries().last().map(|e| e.message.clone()).unwrap_or_default()
    }
    pub fn clear(&self) {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

/// The logger. Defining a C-variadic function needs unstable Rust, so this
/// takes the one vararg of a "%s" format as a fixed argument (on the x86-64
/// and AArch64 Linux ABIs a pointer vararg is passed exactly like that). It
/// only reads that argument when the format is "%s"; it never panics.
unsafe extern "C" fn logger_fixed(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: the environment is the Log of `callbacks`, alive as long as the instance.
        let log = unsafe { &*(env as *const Log) };
        let mut problems = Vec::new();
        let text =
            |p: *const c_char| (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        if name.is_null() {
            problems.push("instanceName is NULL".to_string());
        }
        if !(OK..=FATAL).contains(&status) {
            problems.push(format!("status {status} is not an fmi2Status"));
        }
        let category = text(category).unwrap_or_else(|| {
            problems.push("category is NULL".into());
            String::new()
        });
        if !fmi_export::logging::CATEGORIES.iter().any(|(c, _)| *c == category) {
            problems.push(format!("category {category:?} is not declared in the modelDescription"));
        }
        let message = match text(format).as_deref() {
            None => {
                problems.push("message format is NULL".into());
                String::new()
            }
            Some("%s") => text(arg).unwrap_or_else(|| {
                problems.push("the argument of \"%s\" is NULL".into());
                String::new()
            }),
            Some(f) => {
                if f.contains('%') {
                    problems.push(format!("message format {f:?} has directives this logger cannot check"));
                }
                f.to_string()
            }
        };
        if !problems.is_empty() {
            log.violations.lock().unwrap_or_else(|e| e.into_inner()).push(format!("{problems:?} in {message:?}"));
        }
        log.entries.lock().unwrap_or_else(|e| e.into_inner()).push(LogEntry { status, category, message });
    });
}

pub fn test_logger() -> fmi2CallbackLogger {
    type Fixed =
        unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see logger_fixed.
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(logger_fixed)
    })
}

/// The callback functions of a master whose logger writes into `log`.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: test_logger(),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const Log as *mut _,
    }
}

// ===========================================================================
// Counting allocator and RSS
// ===========================================================================

thread_local! {
    static LIVE_BLOCKS: Cell<i64> = const { Cell::new(0) };
    static LIVE_BYTES: Cell<i64> = const { Cell::new(0) };
}

fn count(blocks: i64, bytes: i64) {
    let _ = LIVE_BLOCKS.try_with(|c| c.set(c.get() + blocks));
    let _ = LIVE_BYTES.try_with(|c| c.set(c.get() + bytes));
}

/// The system allocator, counting the blocks and bytes allocated minus
/// freed *by the calling thread*, so tests running in parallel in the same
/// binary do not disturb each other. Install in a test binary with
/// `#[global_allocator] static A: CountingAlloc = CountingAlloc;`; the FMU's
/// Rust code, linked as an rlib, then allocates through it too.
pub struct CountingAlloc;

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        count(-1, -(layout.size() as i64));
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, layout, new_size) };
        if !q.is_null() {
            count(0, new_size as i64 - layout.size() as i64);
        }
        q
    }
}

/// (blocks, bytes) allocated and not yet freed by this thread, as counted by
/// [`CountingAlloc`] (always (0, 0) where it is not the global allocator).
pub fn thread_live() -> (i64, i64) {
    (LIVE_BLOCKS.with(|c| c.get()), LIVE_BYTES.with(|c| c.get()))
}

/// Whether [`CountingAlloc`] is this binary's global allocator.
pub fn counting_installed() -> bool {
    let before = thread_live();
    let b = std::hint::black_box(Box::new(0u64));
    let during = thread_live();
    drop(b);
    during != before
}

/// The resident set size of this process (/proc/self/statm).
pub fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: usize = statm.split_whitespace().nth(1).and_then(|s| s.parse().ok()).expect("statm format");
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    pages * page.max(4096) as usize
}

// ===========================================================================
// An instance for straight-line tests
// ===========================================================================

/// One instance with its logger; freed on drop.
pub struct Fmu {
    pub api: Fmi2Api,
    pub c: fmi2Component,
    pub log: Box<Log>,
    _functions: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    pub fn new(api: &Fmi2Api, guid: &CStr, logging_on: bool) -> Result<Fmu, String> {
        let log = Box::<Log>::default();
        let functions = Box::new(callbacks(&log));
        let c = unsafe {
            (api.instantiate)(
                c"instance".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                ptr::null(),
                &*functions,
                FMI2_FALSE,
                logging_on as fmi2Boolean,
            )
        };
        if c.is_null() {
            return Err(format!("fmi2Instantiate returned NULL: {:?}", log.entries()));
        }
        Ok(Fmu { api: *api, c, log, _functions: functions })
    }

    /// `Ok(())` for fmi2OK, else an error naming the call and the last message.
    pub fn ok(&self, status: fmi2Status, what: &str) -> Result<(), String> {
        if status == OK {
            Ok(())
        } else {
            Err(format!("{what} returned {status}: {:?}", self.log.last()))
        }
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            (self.api.setup_experiment)(
                self.c,
                FMI2_FALSE,
                0.0,
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> fmi2Status {
        unsafe { (self.api.enter_initialization_mode)(self.c) }
    }
    pub fn exit(&self) -> fmi2Status {
        unsafe { (self.api.exit_initialization_mode)(self.c) }
    }
    pub fn terminate(&self) -> fmi2Status {
        unsafe { (self.api.terminate)(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        unsafe { (self.api.reset)(self.c) }
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.api.do_step)(self.c, t, h, FMI2_TRUE) }
    }
    pub fn set_reals(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len());
        unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> fmi2Status {
        let p: Vec<fmi2String> = categories.iter().map(|c| c.as_ptr()).collect();
        unsafe { (self.api.set_debug_logging)(self.c, on as fmi2Boolean, p.len(), p.as_ptr()) }
    }
    pub fn get_state(&self, s: &mut fmi2FMUstate) -> fmi2Status {
        unsafe { (self.api.get_fmu_state)(self.c, s) }
    }
    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { (self.api.set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, s: &mut fmi2FMUstate) -> fmi2Status {
        unsafe { (self.api.free_fmu_state)(self.c, s) }
    }
    pub fn serialize(&self, s: fmi2FMUstate) -> Result<Vec<u8>, String> {
        let mut size = 0usize;
        self.ok(unsafe { (self.api.serialized_fmu_state_size)(self.c, s, &mut size) }, "fmi2SerializedFMUstateSize")?;
        let mut buf = vec![0u8; size];
        self.ok(
            unsafe { (self.api.serialize_fmu_state)(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, size) },
            "fmi2SerializeFMUstate",
        )?;
        Ok(buf)
    }
    pub fn deserialize(&self, bytes: &[u8], s: &mut fmi2FMUstate) -> fmi2Status {
        unsafe { (self.api.deserialize_fmu_state)(self.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), s) }
    }
    pub fn set_integers(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_integers(&self, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len());
        unsafe { (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }

    /// This instance's current state, serialized (fmi2GetFMUstate + fmi2SerializeFMUstate).
    pub fn current_state_bytes(&self) -> Result<Vec<u8>, String> {
        let mut s = ptr::null_mut();
        self.ok(self.get_state(&mut s), "fmi2GetFMUstate")?;
        let bytes = self.serialize(s);
        self.free_state(&mut s);
        bytes
    }

    /// Require fmi2DeSerializeFMUstate of `bytes` to return fmi2Error with no
    /// state, to log an error naming the function and containing `fragment`,
    /// and to leave the instance as it was (its serialized state unchanged).
    pub fn expect_state_rejected(&self, bytes: &[u8], fragment: &str) -> Result<(), String> {
        let before = self.current_state_bytes()?;
        self.log.clear();
        let mut d = ptr::null_mut();
        let st = self.deserialize(bytes, &mut d);
        let made_state = !d.is_null();
        if made_state {
            self.free_state(&mut d);
        }
        if st != ERROR || made_state {
            return Err(format!("fmi2DeSerializeFMUstate returned {st} (made a state: {made_state}), not fmi2Error"));
        }
        let errors: Vec<LogEntry> = self.log.entries().into_iter().filter(|e| e.status == ERROR).collect();
        match errors.last() {
            Some(e) if e.message.contains("fmi2DeSerializeFMUstate") && e.message.contains(fragment) => {}
            _ => return Err(format!("no error message with {fragment:?}: {:?}", self.log.entries())),
        }
        // fmi2Error moves the instance to the error state (FMI 2.0 4.2.4):
        // everything else (times, the model) must be as before.
        let after = self.current_state_bytes()?;
        let state_byte = SerialLayout::parse(&before).ok_or("unknown state layout")?.state;
        let without_state = |b: &[u8]| [&b[..state_byte], &b[state_byte + 1..b.len() - 8]].concat();
        if without_state(&after) != without_state(&before) {
            return Err("the rejected restore changed the instance".into());
        }
        Ok(())
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) };
    }
}

// ===========================================================================
// The model's variables, as the reference model needs them
// ===========================================================================

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// One variable of the model's table, with the range of "good" values: values
/// for which every later call must succeed (a model's own failure, e.g. a
/// diverging integration, is only accepted once other values were set).
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub start: f64,
    pub good: (f64, f64),
}

/// What the driver knows about one FMU.
#[derive(Debug, Clone)]
pub struct Profile {
    pub model: &'static str,
    pub guid: CString,
    pub vars: Vec<VarInfo>,
    /// Value references that are not in the table.
    pub unknown_vrs: Vec<u32>,
    /// Step sizes (s) for which a step from a good state must succeed.
    pub good_steps: Vec<f64>,
    /// Whether fmi2Instantiate accepts fmi2ModelExchange (the FMU declares
    /// `<ModelExchange>`; this co-simulation driver frees such instances at once).
    pub model_exchange: bool,
}

impl Profile {
    /// From `M::info().variables()`. Good values default to the start value
    /// +-1 % (+-1e-3 for a start value of 0), within the declared range;
    /// integers +-2.
    pub fn of<M: FmuModel>() -> Profile {
        let info = M::info();
        let model = M::default();
        let vars: Vec<VarInfo> = info
            .variables()
            .iter()
            .map(|v| {
                let (ty, start) = match v.access {
                    Access::Real { get, .. } => (VarType::Real, get(&model)),
                    Access::Integer { get, .. } => (VarType::Integer, get(&model) as f64),
                    Access::Boolean { get, .. } => (VarType::Boolean, get(&model) as i32 as f64),
                };
                let d = match ty {
                    VarType::Integer => 2.0,
                    _ if start == 0.0 => 1e-3,
                    _ => start.abs() * 1e-2,
                };
                let lo = (start - d).max(v.min.unwrap_or(f64::NEG_INFINITY));
                let hi = (start + d).min(v.max.unwrap_or(f64::INFINITY));
                VarInfo {
                    name: v.name,
                    vr: v.value_reference,
                    ty,
                    causality: v.causality,
                    variability: v.variability,
                    initial: v.initial,
                    min: v.min,
                    max: v.max,
                    start,
                    good: if ty == VarType::Boolean { (0.0, 1.0) } else { (lo, hi) },
                }
            })
            .collect();
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let mut unknown_vrs: Vec<u32> = (0..=max + 2).filter(|vr| !vars.iter().any(|v| v.vr == *vr)).collect();
        unknown_vrs.extend([max + 1000, u32::MAX / 2, u32::MAX - 1, u32::MAX]);
        Profile {
            model: M::MODEL_IDENTIFIER,
            guid: CString::new(info.guid.clone()).expect("GUID without NUL"),
            vars,
            unknown_vrs,
            good_steps: vec![1e-3, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0],
            model_exchange: M::MODEL_EXCHANGE,
        }
    }

    /// Override the good range of the variable `name` (inputs, mostly).
    pub fn good(mut self, name: &str, lo: f64, hi: f64) -> Profile {
        let v = self
            .vars
            .iter_mut()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.model));
        v.good = (lo, hi);
        self
    }

    pub fn var(&self, vr: u32) -> Option<&VarInfo> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    pub fn by_name(&self, name: &str) -> &VarInfo {
        self.vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{}: no variable {name}", self.model))
    }

    pub fn vrs_of(&self, ty: VarType) -> Vec<u32> {
        self.vars.iter().filter(|v| v.ty == ty).map(|v| v.vr).collect()
    }

    pub fn outputs(&self) -> Vec<u32> {
        self.vars.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real).map(|v| v.vr).collect()
    }
}

// ===========================================================================
// The reference model (FMI 2.0, section 4.2.4, written from the standard)
// ===========================================================================

/// The states of a co-simulation slave (StepInProgress cannot occur: the
/// FMUs do not declare canRunAsynchronuously, so fmi2DoStep never returns
/// fmi2Pending).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

pub const ALL_STATES: [RefState; 8] = [
    RefState::Instantiated,
    RefState::InitializationMode,
    RefState::StepComplete,
    RefState::StepFailed,
    RefState::StepCanceled,
    RefState::Terminated,
    RefState::Error,
    RefState::Fatal,
];

impl RefState {
    fn index(self) -> usize {
        ALL_STATES.iter().position(|s| *s == self).unwrap()
    }

    /// The encoding of the state in a serialized FMU state (a format detail
    /// of this exporter: number i for the i-th state above).
    pub fn from_serialized(b: u8) -> Option<RefState> {
        ALL_STATES.iter().copied().find(|s| s.index() as u8 == b)
    }
}

/// The groups of functions of the table in section 4.2.4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    /// fmi2GetReal/Integer/Boolean/String.
    GetValues,
    /// fmi2SetReal/Integer/Boolean/String.
    SetValues,
    /// fmi2Get/SetFMUstate, fmi2SerializedFMUstateSize, fmi2(De)SerializeFMUstate.
    FmuState,
    FreeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    /// fmi2GetStatus and fmi2Get{Real,Integer,Boolean,String}Status.
    GetStatus,
}

impl Call {
    /// Whether the standard allows the call in state `s` (FMI 2.0.4, table of
    /// section 4.2.4). After fmi2Fatal only freeing memory is allowed.
    pub fn legal_in(self, s: RefState) -> bool {
        use RefState::*;
        match self {
            Call::FreeInstance | Call::FreeFmuState => true,
            Call::SetDebugLogging | Call::Reset | Call::FmuState => s != Fatal,
            Call::SetupExperiment | Call::EnterInitializationMode => s == Instantiated,
            Call::ExitInitializationMode => s == InitializationMode,
            Call::Terminate => matches!(s, StepComplete | StepFailed),
            Call::GetValues | Call::GetDirectionalDerivative => {
                matches!(s, InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error)
            }
            Call::SetValues | Call::SetRealInputDerivatives => {
                matches!(s, Instantiated | InitializationMode | StepComplete)
            }
            Call::GetRealOutputDerivatives => {
                matches!(s, StepComplete | StepFailed | StepCanceled | Terminated | Error)
            }
            Call::DoStep => s == StepComplete,
            // Only in StepInProgress, which never occurs.
            Call::CancelStep => false,
            Call::GetStatus => matches!(s, StepComplete | StepFailed | StepCanceled | Terminated),
        }
    }
}

/// The `initial` that applies when the attribute is absent (section 2.2.7).
fn effective_initial(v: &VarInfo) -> Option<Initial> {
    v.initial.or(match (v.causality, v.variability) {
        (Causality::Parameter, _) => Some(Initial::Exact),
        (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
        (Causality::Input | Causality::Independent, _) => None,
        (_, Variability::Constant) => Some(Initial::Exact),
        _ => Some(Initial::Calculated),
    })
}

/// May fmi2Set{Real,...} write `v` in state `s` (footnotes of the table in
/// section 4.2.4; an input's start value may be set before initialization)?
pub fn settable(v: &VarInfo, s: RefState) -> bool {
    if v.variability == Variability::Constant {
        return false;
    }
    let initial = effective_initial(v);
    match s {
        RefState::Instantiated => {
            v.causality == Causality::Input || matches!(initial, Some(Initial::Exact | Initial::Approx))
        }
        RefState::InitializationMode => v.causality == Causality::Input || initial == Some(Initial::Exact),
        RefState::StepComplete => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        _ => false,
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quality {
    /// Every later call must still succeed.
    Good,
    /// Admissible (the set must succeed), but the model may fail later.
    Wild,
    /// Not admissible: the set must return fmi2Error.
    Bad,
}

pub fn real_quality(v: &VarInfo, x: f64) -> Quality {
    if !x.is_finite() || v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        Quality::Bad
    } else if x >= v.good.0 && x <= v.good.1 {
        Quality::Good
    } else {
        Quality::Wild
    }
}

pub fn integer_quality(v: &VarInfo, x: i32) -> Quality {
    real_quality(v, x as f64)
}

/// fmi2Boolean is fmi2True or fmi2False; other values are the master's
/// error, which an FMU may read as true or reject.
pub fn boolean_quality(x: fmi2Boolean) -> Quality {
    if x == FMI2_TRUE || x == FMI2_FALSE {
        Quality::Good
    } else {
        Quality::Wild
    }
}

/// The reference model of one instance (or of one FMU state).
#[derive(Debug, Clone, Copy)]
pub struct RefMeta {
    pub state: RefState,
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
    /// Values outside the good ranges were accepted: the model may now fail
    /// (fmi2Error) in ExitInitializationMode or DoStep.
    pub tainted: bool,
    /// fmi2SetupExperiment was called (only steers the generator).
    pub setup_done: bool,
}

impl RefMeta {
    pub fn instantiated() -> RefMeta {
        RefMeta { state: RefState::Instantiated, time: 0.0, start: 0.0, stop: None, tainted: false, setup_done: false }
    }
}

/// Relative distance from the current time beyond which a communication
/// point is certainly wrong; below it (but not 0) an FMU may accept it.
pub const TIME_BAND: f64 = 1e-6;
/// Steps at least this long may be refused (or computed) by the FMU.
pub const HUGE_STEP: f64 = 1e8;

// ===========================================================================
// Serialized FMU states: the layout, for targeted corruption
// ===========================================================================

/// Offsets of the fields of a serialized state of this exporter
/// (`snapshot.rs`: magic, format, GUID, payload, FNV-1a checksum; in the
/// payload the machine state, the times, the settable variables and the
/// model's internal state).
#[derive(Debug, Clone)]
pub struct SerialLayout {
    pub format: usize,
    pub guid: std::ops::Range<usize>,
    pub payload_len: usize,
    pub state: usize,
    pub time: usize,
    pub start: usize,
    pub has_stop: usize,
    pub stop: usize,
    /// The settable variables' part: its length, its bytes.
    pub variables_len: usize,
    pub variables: std::ops::Range<usize>,
    /// The model's internal state (what its save_state writes).
    pub model_len: usize,
    pub model: std::ops::Range<usize>,
    pub checksum: usize,
}

/// One entry of the settable variables' part of a serialized state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SavedVariable {
    pub value_reference: u32,
    /// `snapshot::TAG_REAL`, `TAG_INTEGER` or `TAG_BOOLEAN`.
    pub tag: u8,
    /// Offset, in the whole buffer, of the entry (its u32 value reference;
    /// the tag follows, then the value at `at + 5`).
    pub at: usize,
}

impl SavedVariable {
    /// Offset of the value in the whole buffer.
    pub fn value_at(&self) -> usize {
        self.at + 5
    }
}

fn u64_at(b: &[u8], i: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?))
}
fn f64_at(b: &[u8], i: usize) -> f64 {
    f64::from_bits(u64_at(b, i).unwrap_or(0))
}

impl SerialLayout {
    pub fn parse(b: &[u8]) -> Option<SerialLayout> {
        if b.get(..8)? != fmi_export::snapshot::SERIAL_MAGIC {
            return None;
        }
        let guid_len = usize::try_from(u64_at(b, 12)?).ok()?;
        let guid = 20..20usize.checked_add(guid_len)?;
        let payload_len = guid.end;
        let p = payload_len + 8;
        let plen = usize::try_from(u64_at(b, payload_len)?).ok()?;
        let variables_len = p + 26;
        let vlen = usize::try_from(u64_at(b, variables_len)?).ok()?;
        let variables = variables_len + 8..(variables_len + 8).checked_add(vlen)?;
        let model_len = variables.end;
        let mlen = usize::try_from(u64_at(b, model_len)?).ok()?;
        let model = model_len + 8..(model_len + 8).checked_add(mlen)?;
        let checksum = p.checked_add(plen)?;
        // After the model: the interface (1 byte), the solver's steps, time,
        // termination flag and event indicators (a counted f64 array).
        let indicators = usize::try_from(u64_at(b, model.end + 18)?).ok()?;
        if model.end + 26 + 8 * indicators != checksum || checksum + 8 != b.len() {
            return None;
        }
        Some(SerialLayout {
            format: 8,
            guid,
            payload_len,
            state: p,
            time: p + 1,
            start: p + 9,
            has_stop: p + 17,
            stop: p + 18,
            variables_len,
            variables,
            model_len,
            model,
            checksum,
        })
    }

    /// `bytes` (a serialized state of this layout) with the model part
    /// replaced by `model`: the lengths and the checksum recomputed, so
    /// that only the model's own checks can reject it.
    pub fn with_model(&self, bytes: &[u8], model: &[u8]) -> Vec<u8> {
        let mut b = bytes[..self.model_len].to_vec();
        b.extend_from_slice(&(model.len() as u64).to_le_bytes());
        b.extend_from_slice(model);
        b.extend_from_slice(&bytes[self.model.end..self.checksum]);
        let payload_len = (b.len() - self.state) as u64;
        b[self.payload_len..self.payload_len + 8].copy_from_slice(&payload_len.to_le_bytes());
        let sum = fmi_export::bytes::fnv1a64(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// `bytes` with the f64 at byte `offset` of the model part replaced by
    /// `value`, the checksum recomputed.
    pub fn with_model_f64(&self, bytes: &[u8], offset: usize, value: f64) -> Vec<u8> {
        let mut model = bytes[self.model.clone()].to_vec();
        model[offset..offset + 8].copy_from_slice(&value.to_bits().to_le_bytes());
        self.with_model(bytes, &model)
    }

    /// The entries of the settable variables' part, in order (`None` if it
    /// does not parse).
    pub fn saved_variables(&self, b: &[u8]) -> Option<Vec<SavedVariable>> {
        use fmi_export::snapshot::{TAG_BOOLEAN, TAG_INTEGER, TAG_REAL};
        let part = b.get(self.variables.clone())?;
        let n = u32::from_le_bytes(part.get(..4)?.try_into().ok()?);
        let mut i = 4;
        let mut out = Vec::new();
        for _ in 0..n {
            let value_reference = u32::from_le_bytes(part.get(i..i + 4)?.try_into().ok()?);
            let tag = *part.get(i + 4)?;
            let width = match tag {
                TAG_REAL => 8,
                TAG_INTEGER => 4,
                TAG_BOOLEAN => 1,
                _ => return None,
            };
            out.push(SavedVariable { value_reference, tag, at: self.variables.start + i });
            i += 5 + width;
        }
        (i == part.len()).then_some(out)
    }

    /// The saved entry of value reference `vr`.
    pub fn saved_variable(&self, b: &[u8], vr: u32) -> Option<SavedVariable> {
        self.saved_variables(b)?.into_iter().find(|v| v.value_reference == vr)
    }

    /// `bytes` with `patch` written at offset `at` (in the whole buffer),
    /// the checksum recomputed (for edits that keep every length).
    pub fn patched(&self, bytes: &[u8], at: usize, patch: &[u8]) -> Vec<u8> {
        let mut b = bytes.to_vec();
        b[at..at + patch.len()].copy_from_slice(patch);
        self.fix_checksum(&mut b);
        b
    }

    /// Recompute the checksum after a patch.
    pub fn fix_checksum(&self, b: &mut [u8]) {
        let sum = fmi_export::bytes::fnv1a64(&b[..self.checksum]);
        b[self.checksum..].copy_from_slice(&sum.to_le_bytes());
    }

    /// What restoring these bytes must give: `None` when the standard's
    /// invariants or the format reject it (a state that cannot be restored:
    /// Fatal or no state; non-finite times; an invalid boolean).
    pub fn meta(&self, b: &[u8], tainted: bool, setup_done: bool) -> Option<RefMeta> {
        let state = RefState::from_serialized(b[self.state]).filter(|s| *s != RefState::Fatal)?;
        let (time, start, stop) = (f64_at(b, self.time), f64_at(b, self.start), f64_at(b, self.stop));
        let stop = match b[self.has_stop] {
            0 => None,
            1 => Some(stop),
            _ => return None,
        };
        if !time.is_finite() || !start.is_finite() || stop.is_some_and(|s| !s.is_finite()) {
            return None;
        }
        Some(RefMeta { state, time, start, stop, tainted, setup_done })
    }
}

// ===========================================================================
// Random choices from proptest's words
// ===========================================================================

/// The words of one random operation: a selector and three words from which
/// the operation's choices are taken in mixed radix, so that proptest's
/// shrinking (towards 0) gives the plainest operation and arguments.
pub type OpWords = (u16, u64, u64, u64);

pub struct Picker {
    w: [u64; 3],
    k: usize,
}

impl Picker {
    pub fn new(w: [u64; 3]) -> Picker {
        Picker { w, k: 0 }
    }
    /// A number in 0..n (0 for n <= 1).
    pub fn pick(&mut self, n: usize) -> usize {
        if n <= 1 {
            return 0;
        }
        let i = self.k % 3;
        self.k += 1;
        let v = self.w[i] % n as u64;
        self.w[i] /= n as u64;
        v as usize
    }
    /// True with probability num/den; false when the words are 0.
    pub fn rare(&mut self, num: usize, den: usize) -> bool {
        self.pick(den) >= den - num
    }
    pub fn one_of<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.pick(xs.len())]
    }
    /// A fraction in [0, 1].
    pub fn frac(&mut self) -> f64 {
        self.pick(1 << 16) as f64 / ((1 << 16) - 1) as f64
    }
}

const WILD_REALS: [f64; 12] =
    [0.0, -0.0, 1.0, -1.0, 1e6, -1e6, 1e300, -1e300, 5e-324, f64::MAX, f64::MIN, f64::MIN_POSITIVE];

fn bad_reals(v: Option<&VarInfo>) -> Vec<f64> {
    let mut xs = vec![f64::NAN, -f64::NAN, f64::from_bits(0x7ff0_0000_0000_0001), f64::INFINITY, f64::NEG_INFINITY];
    if let Some(v) = v {
        xs.extend(v.min.map(|m| m - 1.0 - m.abs() * 1e-3));
        xs.extend(v.max.map(|m| m + 1.0 + m.abs() * 1e-3));
    }
    xs
}

fn good_real(p: &mut Picker, v: &VarInfo) -> f64 {
    let (lo, hi) = v.good;
    if p.rare(1, 8) {
        return v.start.clamp(lo, hi);
    }
    (lo + p.frac() * (hi - lo)).clamp(lo, hi)
}

fn good_integer(p: &mut Picker, v: &VarInfo) -> i32 {
    let (lo, hi) = (v.good.0.ceil() as i64, v.good.1.floor() as i64);
    (lo + p.pick((hi - lo + 1).max(1) as usize) as i64) as i32
}

fn random_real(p: &mut Picker, v: Option<&VarInfo>) -> f64 {
    match (p.pick(6), v) {
        (0..=2, Some(v)) => good_real(p, v),
        (3, Some(v)) => v.start,
        (4, _) => p.one_of(&WILD_REALS),
        (5, _) => p.one_of(&bad_reals(v)),
        _ => p.one_of(&WILD_REALS),
    }
}

fn random_integer(p: &mut Picker, v: Option<&VarInfo>) -> i32 {
    match (p.pick(5), v) {
        (0..=2, Some(v)) => good_integer(p, v),
        (3, Some(v)) => {
            let mut xs = vec![];
            xs.extend(v.min.map(|m| m as i64 - 1).filter(|x| *x >= i32::MIN as i64).map(|x| x as i32));
            xs.extend(v.max.map(|m| m as i64 + 1).filter(|x| *x <= i32::MAX as i64).map(|x| x as i32));
            xs.push(0);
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

const EXPECT_OK: &[fmi2Status] = &[OK];
const EXPECT_ERROR: &[fmi2Status] = &[ERROR];
const EXPECT_OK_OR_ERROR: &[fmi2Status] = &[OK, ERROR];
const EXPECT_OK_OR_DISCARD: &[fmi2Status] = &[OK, DISCARD];
const EXPECT_DISCARD_OR_ERROR: &[fmi2Status] = &[DISCARD, ERROR];

/// How many calls of one run ended in each state and what was reached: the
/// test asserts the generator is not vacuous.
#[derive(Debug, Clone, Default)]
pub struct Coverage {
    pub cases: u64,
    pub calls: u64,
    /// Calls made in each state of [`ALL_STATES`].
    pub calls_in: [u64; 8],
    /// Returned statuses 0..=4.
    pub statuses: [u64; 5],
    pub steps_ok: u64,
    pub states_restored: u64,
    pub corrupt_states_accepted: u64,
    pub corrupt_states_rejected: u64,
    pub round_trips_compared: u64,
    pub instantiate_null: u64,
}

impl Coverage {
    pub fn merge(&mut self, o: &Coverage) {
        self.cases += o.cases;
        self.calls += o.calls;
        for i in 0..8 {
            self.calls_in[i] += o.calls_in[i];
        }
        for i in 0..5 {
            self.statuses[i] += o.statuses[i];
        }
        self.steps_ok += o.steps_ok;
        self.states_restored += o.states_restored;
        self.corrupt_states_accepted += o.corrupt_states_accepted;
        self.corrupt_states_rejected += o.corrupt_states_rejected;
        self.round_trips_compared += o.round_trips_compared;
        self.instantiate_null += o.instantiate_null;
    }

    /// Panics unless a run of at least 32 cases reached every state the
    /// FMUs can reach and exercised steps, restores and corrupted states.
    pub fn assert_meaningful(&self) {
        eprintln!("coverage: {self:?}");
        if self.cases < 32 {
            return;
        }
        use RefState::*;
        for s in [Instantiated, InitializationMode, StepComplete, Terminated, Error] {
            assert!(self.calls_in[s.index()] > 0, "no call was made in state {s:?}: {self:?}");
        }
        assert!(self.steps_ok > 10 * self.cases / 32, "too few successful steps: {self:?}");
        assert!(self.states_restored > 0 && self.round_trips_compared > 0, "no FMU state was restored: {self:?}");
        assert!(self.corrupt_states_rejected > 0, "no corrupted FMU state was tried: {self:?}");
        assert!(self.statuses[OK as usize] > 0 && self.statuses[ERROR as usize] > 0, "{self:?}");
    }
}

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
    SetRandom,
    GetRandom,
    StepRandom,
    Setup,
    Enter,
    Exit,
    Terminate,
    Reset,
    DebugLogging,
    Status,
    Unsupported,
    GetState,
    SetState,
    FreeState,
    Serial,
    RoundTrip,
    NullComponent,
    ForeignComponent,
    Instantiate,
    FreeInstance,
    Version,
}

/// Which operations a sequence is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mix {
    /// Every operation, most of them with bad arguments or out of order.
    All,
    /// Mostly the normal path (initialize, set inputs, step, FMU states,
    /// round trips), so sequences go deep into stepping.
    MostlyValid,
}

const ALL_KINDS: [(Kind, u32); 26] = [
    (Kind::Advance, 30),
    (Kind::SetGood, 10),
    (Kind::SetWild, 5),
    (Kind::StepGood, 12),
    (Kind::GetAll, 4),
    (Kind::SetRandom, 7),
    (Kind::GetRandom, 5),
    (Kind::StepRandom, 6),
    (Kind::Setup, 3),
    (Kind::Enter, 2),
    (Kind::Exit, 2),
    (Kind::Terminate, 4),
    (Kind::Reset, 2),
    (Kind::DebugLogging, 3),
    (Kind::Status, 5),
    (Kind::Unsupported, 2),
    (Kind::GetState, 5),
    (Kind::SetState, 5),
    (Kind::FreeState, 3),
    (Kind::Serial, 7),
    (Kind::RoundTrip, 5),
    (Kind::NullComponent, 1),
    (Kind::ForeignComponent, 1),
    (Kind::Instantiate, 2),
    (Kind::FreeInstance, 1),
    (Kind::Version, 1),
];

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

fn kind_of(selector: u16, mix: Mix) -> Kind {
    let table: &[(Kind, u32)] = match mix {
        Mix::All => &ALL_KINDS,
        Mix::MostlyValid => &VALID_KINDS,
    };
    let total: u32 = table.iter().map(|k| k.1).sum();
    let mut x = selector as u32 % total;
    for &(k, w) in table {
        if x < w {
            return k;
        }
        x -= w;
    }
    unreachable!()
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
}

/// Values for a typed set call.
enum Values {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<fmi2Boolean>),
    String(Vec<CString>),
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// Run the operations decoded from `ops` on a fresh instance, free
/// everything, and check that nothing leaked (exactly, with
/// [`CountingAlloc`] installed). `Err` describes the first wrong status with
/// the trace of calls before it.
pub fn run_sequence(api: &Fmi2Api, p: &Profile, mix: Mix, ops: &[OpWords]) -> Result<Coverage, String> {
    let before = thread_live();
    let (result, cov) = {
        let mut d = Driver::new(api, p);
        for (i, op) in ops.iter().enumerate() {
            if d.failure.is_some() {
                break;
            }
            d.trace.push(format!("-- op {i}: {:?}", kind_of(op.0, mix)));
            d.run_op(kind_of(op.0, mix), *op);
        }
        d.cleanup();
        let cov = d.cov.clone();
        (d.finish(), cov)
    };
    let after = thread_live();
    result?;
    if after != before {
        return Err(format!(
            "leak: {} blocks ({} bytes) allocated during the sequence are still live after freeing every instance and FMU state",
            after.0 - before.0,
            after.1 - before.1
        ));
    }
    Ok(cov)
}

/// Do everything a first sequence does once (the model's lazily built
/// variable table, the logger's first use), so that the leak check of
/// [`run_sequence`] sees only what a sequence leaves behind.
pub fn warm_up(api: &Fmi2Api, p: &Profile) {
    let ops: Vec<OpWords> = (0..64u16)
        .map(|i| (i * 37, 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(i as u64 + 1), i as u64, !(i as u64)))
        .collect();
    let _ = run_sequence(api, p, Mix::All, &ops);
    let _ = run_sequence(api, p, Mix::MostlyValid, &ops);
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
            cov: Coverage { cases: 1, ..Coverage::default() },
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

    fn c(&self) -> fmi2Component {
        self.slot.as_ref().map_or(ptr::null_mut(), |s| s.c)
    }

    /// Record a call and check its status; true if it was as expected.
    fn check(&mut self, what: &str, expected: &[fmi2Status], got: fmi2Status) -> bool {
        let state = self.slot.as_ref().map(|s| s.r.state);
        self.cov.calls += 1;
        if let Some(s) = state {
            self.cov.calls_in[s.index()] += 1;
        }
        if (OK..=FATAL).contains(&got) {
            self.cov.statuses[got as usize] += 1;
        }
        self.trace.push(format!("{what} in {state:?} -> {got} (allowed {expected:?})"));
        if !(OK..=FATAL).contains(&got) {
            self.fail(format!("{what} in {state:?} returned {got}, which is not an fmi2Status"));
            false
        } else if !expected.contains(&got) {
            self.fail(format!("{what} in {state:?} returned {got}; the standard allows only {expected:?} here"));
            false
        } else {
            true
        }
    }

    /// Update the reference model after a call that returned `got`.
    fn apply(&mut self, got: fmi2Status, on_ok: impl FnOnce(&mut RefMeta)) {
        let r = self.r();
        match got {
            OK | WARNING => on_ok(r),
            ERROR if r.state != RefState::Fatal => r.state = RefState::Error,
            FATAL => r.state = RefState::Fatal,
            _ => {}
        }
    }

    /// Check and apply in one.
    fn checked(
        &mut self,
        what: &str,
        expected: &[fmi2Status],
        got: fmi2Status,
        on_ok: impl FnOnce(&mut RefMeta),
    ) -> bool {
        let fine = self.check(what, expected, got);
        self.apply(got, on_ok);
        fine && got == OK
    }

    fn expect(&self, call: Call, bad: bool) -> &'static [fmi2Status] {
        if !call.legal_in(self.state()) || bad {
            EXPECT_ERROR
        } else {
            EXPECT_OK
        }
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
        let log = Box::<Log>::default();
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
        let me = kind == FMI2_MODEL_EXCHANGE && self.p.model_exchange;
        let args_valid = (kind == FMI2_CO_SIMULATION || me) && guid_variant == 0 && callbacks_variant == 0;
        let valid = args_valid && name.is_some_and(|n| !n.is_empty());
        // An empty instanceName is not forbidden by the standard: either outcome.
        let may = valid || args_valid && name.is_some();
        let what = format!("fmi2Instantiate(name {name:?}, fmuType {kind}, GUID variant {guid_variant}, callbacks variant {callbacks_variant})");
        self.trace.push(format!("{what} -> {c:?}"));
        self.cov.calls += 1;
        if c.is_null() {
            self.cov.instantiate_null += 1;
            if valid {
                self.fail(format!("{what} returned NULL for valid arguments"));
            }
            self.old_logs.push(log);
            return;
        }
        if !may {
            self.fail(format!("{what} returned an instance for invalid arguments"));
        }
        if me {
            // A Model Exchange instance: not what this driver's reference models.
            unsafe { (self.api.free_instance)(c) };
            self.old_logs.push(log);
            return;
        }
        let slot = Slot { c, log, _functions: functions, r: RefMeta::instantiated() };
        if self.slot.is_none() {
            self.slot = Some(slot);
        } else {
            // A second instance: free it at once.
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
        let exp = self.expect(Call::SetupExperiment, bad);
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
        self.checked(
            &format!("fmi2SetupExperiment(tol {tol:?}, start {start:e}, stop {stop:?}, undefined = {garbage})"),
            exp,
            st,
            |r| {
                r.time = start;
                r.start = start;
                r.stop = stop;
                r.setup_done = true;
            },
        );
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
        let tainted = self.slot.as_ref().is_some_and(|s| s.r.tainted);
        let mut exp = self.expect(Call::EnterInitializationMode, false);
        if exp == EXPECT_OK && tainted {
            exp = EXPECT_OK_OR_ERROR;
        }
        let st = unsafe { (self.api.enter_initialization_mode)(self.c()) };
        self.checked("fmi2EnterInitializationMode", exp, st, |r| r.state = RefState::InitializationMode);
    }

    fn exit(&mut self) {
        let tainted = self.slot.as_ref().is_some_and(|s| s.r.tainted);
        let mut exp = self.expect(Call::ExitInitializationMode, false);
        if exp == EXPECT_OK && tainted {
            exp = EXPECT_OK_OR_ERROR;
        }
        let st = unsafe { (self.api.exit_initialization_mode)(self.c()) };
        self.checked("fmi2ExitInitializationMode", exp, st, |r| r.state = RefState::StepComplete);
    }

    fn terminate(&mut self) {
        let exp = self.expect(Call::Terminate, false);
        let st = unsafe { (self.api.terminate)(self.c()) };
        self.checked("fmi2Terminate", exp, st, |r| r.state = RefState::Terminated);
    }

    fn reset(&mut self) {
        let exp = self.expect(Call::Reset, false);
        let st = unsafe { (self.api.reset)(self.c()) };
        self.checked("fmi2Reset", exp, st, |r| *r = RefMeta::instantiated());
    }

    fn step(&mut self, t: f64, h: f64) -> bool {
        #[derive(PartialEq, PartialOrd)]
        enum V {
            Fine,
            Maybe,
            Bad,
        }
        let r = self.slot.as_ref().map_or(RefMeta::instantiated(), |s| s.r);
        let mut v = V::Fine;
        if !(h.is_finite() && h > 0.0) || !t.is_finite() {
            v = V::Bad;
        } else {
            let dt = (t - r.time).abs();
            if dt > TIME_BAND * r.time.abs().max(1.0) {
                v = V::Bad;
            } else if dt != 0.0 {
                v = V::Maybe;
            }
            if let Some(stop) = r.stop {
                if t + h > stop + TIME_BAND * stop.abs().max(1.0) {
                    v = V::Bad;
                } else if t + h > stop && v == V::Fine {
                    v = V::Maybe;
                }
            }
            if (h >= HUGE_STEP || r.tainted) && v == V::Fine {
                v = V::Maybe;
            }
        }
        let exp = match (Call::DoStep.legal_in(r.state), v) {
            (false, _) | (_, V::Bad) => EXPECT_ERROR,
            (true, V::Maybe) => EXPECT_OK_OR_ERROR,
            (true, V::Fine) => EXPECT_OK,
        };
        let st = unsafe { (self.api.do_step)(self.c(), t, h, FMI2_TRUE) };
        let ok = self.checked(&format!("fmi2DoStep(t = {t:e}, h = {h:e}) at time {:e}", r.time), exp, st, |r| {
            r.time = t + h;
            if h >= HUGE_STEP {
                r.tainted = true;
            }
        });
        if ok {
            self.cov.steps_ok += 1;
        }
        ok
    }

    fn step_good(&mut self, pk: &mut Picker) -> bool {
        let t = self.slot.as_ref().map_or(0.0, |s| s.r.time);
        let h = pk.one_of(&self.p.good_steps);
        self.step(t, h)
    }

    fn step_random(&mut self, pk: &mut Picker) {
        let time = self.slot.as_ref().map_or(0.0, |s| s.r.time);
        let t = pk.one_of(&[
            time,
            time + 1e-3,
            time - 1e-3,
            time + 1.0,
            time * (1.0 + 1e-12),
            time + time.abs() * 0.5,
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
        let mut bad = n > 0 && (vrs.is_none() || values.is_none());
        let mut wild = false;
        if !bad {
            for i in 0..n {
                let vr = vrs.as_ref().unwrap()[i];
                let Some(var) = self.p.var(vr) else {
                    bad = true;
                    break;
                };
                if var.ty != api.ty() || !settable(var, state) {
                    bad = true;
                    break;
                }
                let q = match values.as_ref().unwrap() {
                    Values::Real(x) => real_quality(var, x[i]),
                    Values::Integer(x) => integer_quality(var, x[i]),
                    Values::Boolean(x) => boolean_quality(x[i]),
                    Values::String(_) => Quality::Bad,
                };
                match q {
                    Quality::Bad => {
                        bad = true;
                        break;
                    }
                    Quality::Wild => wild = true,
                    Quality::Good => {}
                }
            }
        }
        let exp = self.expect(Call::SetValues, bad);
        let vp = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
        let c = self.c();
        let strings: Vec<fmi2String>;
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
        self.checked(&format!("fmi2Set{api:?}(vr {vrs:?}, n {n}, values {shown})"), exp, st, |r| r.tainted |= wild);
    }

    fn set_good(&mut self, pk: &mut Picker) {
        let state = self.state();
        let settable_now: Vec<&VarInfo> = self.p.vars.iter().filter(|v| settable(v, state)).collect();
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
            VarType::String => unreachable!(),
        };
        let api = match first.ty {
            VarType::Real => Api::Real,
            VarType::Integer => Api::Integer,
            _ => Api::Boolean,
        };
        self.set(api, Some(vrs), n, Some(values));
    }

    /// Set one variable that is settable now to an admissible (in range,
    /// finite) but extreme value: the set must succeed, later calls may fail
    /// with fmi2Error, but nothing may crash or become fatal.
    fn set_wild(&mut self, pk: &mut Picker) {
        let state = self.state();
        let settable_now: Vec<&VarInfo> = self.p.vars.iter().filter(|v| settable(v, state)).collect();
        if settable_now.is_empty() {
            return self.set_random(pk);
        }
        let v = settable_now[pk.pick(settable_now.len())];
        let (api, values) = match v.ty {
            VarType::Real => {
                let xs: Vec<f64> = WILD_REALS.iter().copied().filter(|x| real_quality(v, *x) != Quality::Bad).collect();
                (Api::Real, Values::Real(vec![if xs.is_empty() { v.start } else { pk.one_of(&xs) }]))
            }
            VarType::Integer => {
                let xs: Vec<i32> = [0, -1, 1000, 1001, i32::MAX, i32::MIN]
                    .into_iter()
                    .filter(|x| integer_quality(v, *x) != Quality::Bad)
                    .collect();
                (Api::Integer, Values::Integer(vec![if xs.is_empty() { v.start as i32 } else { pk.one_of(&xs) }]))
            }
            _ => (Api::Boolean, Values::Boolean(vec![pk.one_of(&[2, -1])])),
        };
        self.set(api, Some(vec![v.vr]), 1, Some(values));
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

    /// A get call; checks the values of a successful one and that nothing
    /// was written past `n`. Returns the values (as bits) on fmi2OK.
    fn get(&mut self, api: Api, vrs: Option<Vec<u32>>, n: usize, null_values: bool) -> Option<Vec<u64>> {
        let tainted = self.slot.as_ref().is_some_and(|s| s.r.tainted);
        let bad = n > 0
            && (null_values
                || vrs
                    .as_ref()
                    .is_none_or(|vrs| vrs[..n].iter().any(|vr| self.p.var(*vr).is_none_or(|v| v.ty != api.ty()))));
        let exp = self.expect(Call::GetValues, bad);
        let vp = vrs.as_ref().map_or(ptr::null(), |v| v.as_ptr());
        let c = self.c();
        const CANARY: u64 = 0x5a5a_5a5a_5a5a_5a5a;
        let what = format!("fmi2Get{api:?}(vr {vrs:?}, n {n}{})", if null_values { ", value NULL" } else { "" });
        let mut out: Vec<u64> = vec![CANARY; n + 1];
        let mut problems = Vec::new();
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
                    out = buf.iter().map(|x| *x as u32 as u64).collect();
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
        let fine = self.checked(&what, exp, st, |_| {});
        if !problems.is_empty() {
            self.fail(format!("{what}: {problems:?}"));
        }
        out.truncate(n);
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

    /// All Real values as bits, when the state allows reading them.
    fn reals_if_readable(&mut self) -> Option<Vec<u64>> {
        if !Call::GetValues.legal_in(self.state()) {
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

    fn debug_logging(&mut self, pk: &mut Picker) {
        let on = pk.pick(2) == 0;
        let n = pk.pick(4);
        let names: Vec<Option<CString>> = (0..n)
            .map(|_| match pk.pick(8) {
                0..=4 => Some(CString::new(pk.one_of(fmi_export::logging::CATEGORIES).0).unwrap()),
                5 => Some(CString::new("logNothing").unwrap()),
                6 => Some(CString::new("").unwrap()),
                _ => None,
            })
            .collect();
        let ptrs: Vec<fmi2String> = names.iter().map(|s| s.as_ref().map_or(ptr::null(), |s| s.as_ptr())).collect();
        let null_array = n > 0 && pk.rare(1, 8);
        let known = |s: &CString| fmi_export::logging::CATEGORIES.iter().any(|(c, _)| c.as_bytes() == s.as_bytes());
        let bad = null_array || names.iter().any(|s| s.as_ref().is_none_or(|s| !known(s)));
        let exp = self.expect(Call::SetDebugLogging, bad);
        let st = unsafe {
            (self.api.set_debug_logging)(
                self.c(),
                on as fmi2Boolean,
                n,
                if null_array { ptr::null() } else { ptrs.as_ptr() },
            )
        };
        self.checked(
            &format!("fmi2SetDebugLogging({on}, {names:?}{})", if null_array { ", NULL array" } else { "" }),
            exp,
            st,
            |_| {},
        );
    }

    fn status(&mut self, pk: &mut Picker) {
        let f = pk.pick(5);
        let kind = pk.one_of(&[0, 1, 2, 3, 0, 1, 2, 3, -1, 4, 99, i32::MIN]);
        let null = pk.rare(1, 8);
        // (function, kind) pairs of the standard: DoStepStatus -> GetStatus,
        // PendingStatus -> GetStringStatus, LastSuccessfulTime ->
        // GetRealStatus, Terminated -> GetBooleanStatus.
        let matched = [0, 2, -100, 3, 1][f] == kind;
        let r = self.slot.as_ref().map_or(RefMeta::instantiated(), |s| s.r);
        let exp = if !Call::GetStatus.legal_in(r.state) || null || !(0..=3).contains(&kind) {
            EXPECT_ERROR
        } else if matched {
            EXPECT_OK_OR_DISCARD
        } else {
            EXPECT_DISCARD_OR_ERROR
        };
        let c = self.c();
        let names = [
            "fmi2GetStatus",
            "fmi2GetRealStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetBooleanStatus",
            "fmi2GetStringStatus",
        ];
        let what = format!("{}(kind {kind}{})", names[f], if null { ", value NULL" } else { "" });
        let mut problem = None;
        let st = unsafe {
            match f {
                0 => {
                    let mut v: fmi2Status = -99;
                    let s = (self.api.get_status)(c, kind, if null { ptr::null_mut() } else { &mut v });
                    if s == OK && !(OK..=5).contains(&v) {
                        problem = Some(format!("delivered {v}, not an fmi2Status"));
                    }
                    s
                }
                1 => {
                    let mut v = f64::NAN;
                    let s = (self.api.get_real_status)(c, kind, if null { ptr::null_mut() } else { &mut v });
                    if s == OK && kind == FMI2_LAST_SUCCESSFUL_TIME && v.to_bits() != r.time.to_bits() {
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
                    if s == OK && v != FMI2_TRUE && v != FMI2_FALSE {
                        problem = Some(format!("delivered {v}, not an fmi2Boolean"));
                    }
                    s
                }
                _ => {
                    let mut v: fmi2String = ptr::null();
                    let s = (self.api.get_string_status)(c, kind, if null { ptr::null_mut() } else { &mut v });
                    if s == OK && v.is_null() {
                        problem = Some("delivered a NULL string".into());
                    }
                    s
                }
            }
        };
        self.checked(&what, exp, st, |_| {});
        if let Some(p) = problem {
            self.fail(format!("{what}: {p}"));
        }
    }

    /// Functions for capabilities the FMUs do not declare (and CancelStep,
    /// legal only while a step is in progress): always fmi2Error.
    fn unsupported(&mut self, pk: &mut Picker) {
        let vr = self.p.vars[0].vr;
        let (mut dz, dv, order, mut out) = (0.0, 1.0, 1, 0.0);
        let c = self.c();
        let (name, st) = unsafe {
            match pk.pick(4) {
                0 => (
                    "fmi2GetDirectionalDerivative",
                    (self.api.get_directional_derivative)(c, &vr, 1, &vr, 1, &dv, &mut dz),
                ),
                1 => ("fmi2SetRealInputDerivatives", (self.api.set_real_input_derivatives)(c, &vr, 1, &order, &dv)),
                2 => (
                    "fmi2GetRealOutputDerivatives",
                    (self.api.get_real_output_derivatives)(c, &vr, 1, &order, &mut out),
                ),
                _ => ("fmi2CancelStep", (self.api.cancel_step)(c)),
            }
        };
        self.checked(name, EXPECT_ERROR, st, |_| {});
    }

    // --- FMU state -----------------------------------------------------------

    fn snap_index(&self, pk: &mut Picker) -> Option<usize> {
        (!self.snaps.is_empty()).then(|| pk.pick(self.snaps.len()))
    }

    /// A pointer that is no FMU state (nor instance) of this FMU.
    fn junk(&mut self, pk: &mut Picker) -> *mut std::ffi::c_void {
        let seed = pk.pick(1 << 20) as u64;
        let mut b = Box::new([0u64; 32]);
        for (i, w) in b.iter_mut().enumerate() {
            *w = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(i as u32) ^ i as u64;
        }
        if b[0] == fmi_export::instance::INSTANCE_MAGIC || b[0] == fmi_export::snapshot::SNAPSHOT_MAGIC {
            b[0] = !b[0];
        }
        let p = b.as_mut_ptr() as *mut std::ffi::c_void;
        self.junk.push(b);
        p
    }

    /// fmi2GetFMUstate: `target` None = into a new state, Some(i) = overwrite
    /// snapshot i; `null` passes a NULL FMUstate pointer. Returns the index.
    fn get_state(&mut self, target: Option<usize>, null: bool) -> Option<usize> {
        let exp = self.expect(Call::FmuState, null);
        let reals = self.reals_if_readable();
        let mut s: fmi2FMUstate = target.map_or(ptr::null_mut(), |i| self.snaps[i].ptr);
        let st = unsafe { (self.api.get_fmu_state)(self.c(), if null { ptr::null_mut() } else { &mut s }) };
        let ok = self.checked(
            &format!("fmi2GetFMUstate(into {target:?}{})", if null { ", NULL" } else { "" }),
            exp,
            st,
            |_| {},
        );
        let meta = self.slot.as_ref().map(|s| s.r).unwrap();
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
        let exp = self.expect(Call::FmuState, src.is_err());
        let st = unsafe { (self.api.set_fmu_state)(self.c(), ptr_) };
        let restored = src.ok().map(|i| (self.snaps[i].meta, self.snaps[i].reals.clone()));
        let ok = self.checked(&what, exp, st, |r| {
            if let Some((m, _)) = restored {
                *r = m;
            }
        });
        if ok {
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
    /// NULL (both ignored), 2 junk (rejected).
    fn free_state(&mut self, target: Result<usize, usize>, pk: &mut Picker) {
        let exp = self.expect(Call::FreeFmuState, target == Err(2));
        let c = self.c();
        match target {
            Ok(i) => {
                let mut s = self.snaps[i].ptr;
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                if self.checked(&format!("fmi2FreeFMUstate(snapshot {i})"), exp, st, |_| {}) {
                    if !s.is_null() {
                        self.fail("fmi2FreeFMUstate did not set the state pointer to NULL".into());
                    }
                    self.snaps.remove(i);
                }
            }
            Err(0) => {
                let st = unsafe { (self.api.free_fmu_state)(c, ptr::null_mut()) };
                self.checked("fmi2FreeFMUstate(NULL)", exp, st, |_| {});
            }
            Err(1) => {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                self.checked("fmi2FreeFMUstate(pointer to NULL)", exp, st, |_| {});
            }
            Err(_) => {
                let mut s = self.junk(pk);
                let st = unsafe { (self.api.free_fmu_state)(c, &mut s) };
                self.checked("fmi2FreeFMUstate(junk)", exp, st, |_| {});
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
        let st =
            unsafe { (self.api.serialized_fmu_state_size)(c, s, if null_size { ptr::null_mut() } else { &mut size }) };
        let exp = self.expect(Call::FmuState, null_size);
        if !self.checked(
            &format!("fmi2SerializedFMUstateSize(snapshot {src}{})", if null_size { ", NULL" } else { "" }),
            exp,
            st,
            |_| {},
        ) {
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
        let st = unsafe {
            (self.api.serialize_fmu_state)(
                c,
                s,
                if size_mode == 3 { ptr::null_mut() } else { buf.as_mut_ptr() as *mut fmi2Byte },
                len,
            )
        };
        let exp = self.expect(Call::FmuState, size_mode >= 2);
        let what = format!(
            "fmi2SerializeFMUstate(snapshot {src}, {len} bytes for {size}{})",
            if size_mode == 3 { ", NULL buffer" } else { "" }
        );
        let fine = self.checked(&what, exp, st, |_| {});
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
        let (tainted, setup_done) = (self.snaps[src].meta.tainted, self.snaps[src].meta.setup_done);
        // What restoring must give: Some(Some(meta)) accepted, Some(None)
        // rejected, None either (model bytes changed, the model decides).
        let mut expect: Option<Option<RefMeta>>;
        let name;
        match corruption {
            0 => {
                name = "none".to_string();
                let m = layout.meta(&buf, tainted, setup_done);
                let o = self.snaps[src].meta;
                if m.is_none_or(|m| {
                    (m.state, m.time.to_bits(), m.start.to_bits(), m.stop.map(f64::to_bits))
                        != (o.state, o.time.to_bits(), o.start.to_bits(), o.stop.map(f64::to_bits))
                }) {
                    self.fail(format!("the serialized state says {m:?}, the state was taken as {o:?}"));
                }
                expect = Some(m);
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
                expect = Some(layout.meta(&buf, true, setup_done));
            }
            5 => {
                let field = pk.one_of(&[layout.time, layout.start, layout.stop]);
                let v = pk.one_of(&[f64::NAN, f64::INFINITY, -1.0, 1e300, 0.0, 2.5]);
                buf[field..field + 8].copy_from_slice(&v.to_bits().to_le_bytes());
                layout.fix_checksum(&mut buf);
                name = format!("time field at {field} = {v}, checksum fixed");
                expect = Some(layout.meta(&buf, tainted, setup_done));
            }
            6 => {
                let b = pk.one_of(&[0u8, 1, 2, 255]);
                buf[layout.has_stop] = b;
                layout.fix_checksum(&mut buf);
                name = format!("has-stop byte = {b}, checksum fixed");
                expect = Some(layout.meta(&buf, tainted, setup_done));
            }
            7 => {
                let (field, what) = pk.one_of(&[
                    (layout.format, "format"),
                    (layout.guid.start + 5, "GUID"),
                    (layout.payload_len, "payload length"),
                    (layout.variables_len, "variables length"),
                    (layout.model_len, "model length"),
                ]);
                buf[field] ^= 1 + pk.pick(255) as u8;
                layout.fix_checksum(&mut buf);
                name = format!("{what} changed, checksum fixed");
                expect = Some(None);
            }
            _ => {
                // A byte of the settable variables or of the model's internal state.
                let i = layout.variables.start + pk.pick(layout.model.end - layout.variables.start);
                let x = 1 + pk.pick(255) as u8;
                buf[i] ^= x;
                layout.fix_checksum(&mut buf);
                name = format!("variables or model byte {i} ^= {x:#x}, checksum fixed");
                expect = None;
            }
        }
        let (null_target, null_bytes) = (into == 2, into == 3 && !buf.is_empty());
        if null_target || null_bytes {
            expect = Some(None);
        }
        let exp = match (Call::FmuState.legal_in(self.state()), &expect) {
            (false, _) | (_, Some(None)) => EXPECT_ERROR,
            (_, Some(Some(_))) => EXPECT_OK,
            (_, None) => EXPECT_OK_OR_ERROR,
        };
        let target = (into == 1).then(|| self.snap_index(pk)).flatten();
        let mut out: fmi2FMUstate = target.map_or(ptr::null_mut(), |i| self.snaps[i].ptr);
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
        let ok = self.checked(&what, exp, st, |_| {});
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
                self.snaps.push(Snap { ptr: out, meta: RefMeta::instantiated(), reals: None });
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
            // Accepted changed model bytes: as the original, but anything may happen now.
            _ => match layout.meta(&buf, true, setup_done) {
                Some(m) => m,
                None => {
                    self.fail(format!("{what} accepted an invalid state"));
                    RefMeta::instantiated()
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
            let (t, h) = (self.r().time, pk.one_of(&self.p.good_steps));
            if self.step(t, h) {
                let first = self.reals_if_readable();
                for k in [j, i] {
                    if self.set_state(Ok(k), pk) && self.step(t, h) {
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
    /// must return fmi2Error (FreeInstance must do nothing).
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
            RefState::Error if !self.snaps.is_empty() && pk.rare(1, 3) => {
                let i = pk.pick(self.snaps.len());
                self.set_state(Ok(i), pk);
                return;
            }
            RefState::Instantiated | RefState::InitializationMode => {}
            _ => self.reset(),
        }
        loop {
            let before = (self.state(), self.slot.as_ref().is_some_and(|s| s.r.setup_done));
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
            let after = (self.state(), self.slot.as_ref().is_some_and(|s| s.r.setup_done));
            if !all_the_way || self.failure.is_some() || after == before {
                return;
            }
        }
    }

    fn run_op(&mut self, kind: Kind, (_, a, b, c): OpWords) {
        let mut pk = Picker::new([a, b, c]);
        if self.slot.is_none() && !matches!(kind, Kind::Instantiate | Kind::NullComponent | Kind::Version) {
            self.instantiate_valid();
            return;
        }
        let pk = &mut pk;
        match kind {
            Kind::Advance => self.advance(pk),
            Kind::SetGood => self.set_good(pk),
            Kind::SetWild => {
                self.set_wild(pk);
                if pk.rare(2, 3) {
                    self.step_good(pk);
                }
            }
            Kind::StepGood => {
                self.step_good(pk);
            }
            Kind::GetAll => {
                self.get_all();
            }
            Kind::SetRandom => self.set_random(pk),
            Kind::GetRandom => self.get_random(pk),
            Kind::StepRandom => self.step_random(pk),
            Kind::Setup => {
                if pk.rare(1, 2) {
                    self.setup_random(pk)
                } else {
                    self.setup_good(pk)
                }
            }
            Kind::Enter => self.enter(),
            Kind::Exit => self.exit(),
            Kind::Terminate => self.terminate(),
            Kind::Reset => self.reset(),
            Kind::DebugLogging => self.debug_logging(pk),
            Kind::Status => self.status(pk),
            Kind::Unsupported => self.unsupported(pk),
            Kind::GetState => {
                let target = if pk.rare(1, 3) { self.snap_index(pk) } else { None };
                let null = pk.rare(1, 8);
                self.get_state(target, null);
            }
            Kind::SetState => {
                let src = match self.snap_index(pk) {
                    Some(i) if !pk.rare(1, 5) => Ok(i),
                    _ => Err(pk.pick(3)),
                };
                self.set_state(src, pk);
            }
            Kind::FreeState => {
                let target = match self.snap_index(pk) {
                    Some(i) if !pk.rare(1, 4) => Ok(i),
                    _ => Err(pk.pick(3)),
                };
                self.free_state(target, pk);
            }
            Kind::Serial => {
                let src = match self.snap_index(pk) {
                    Some(i) => i,
                    None => match self.get_state(None, false) {
                        Some(i) => i,
                        None => return,
                    },
                };
                let size_mode = if pk.rare(1, 5) { 1 + pk.pick(3) } else { 0 };
                let corruption = pk.pick(9);
                let into = if pk.rare(1, 4) { 1 + pk.pick(3) } else { 0 };
                self.serial(src, size_mode, corruption, into, pk);
            }
            Kind::RoundTrip => self.round_trip(pk),
            Kind::NullComponent => self.call_with(ptr::null_mut(), "NULL", pk),
            Kind::ForeignComponent => {
                let (c, label) = match self.snap_index(pk) {
                    Some(i) if pk.rare(1, 2) => (self.snaps[i].ptr, "an FMU state"),
                    _ => (self.junk(pk), "junk"),
                };
                self.call_with(c, label, pk)
            }
            Kind::Instantiate => {
                let name = pk.one_of(&[Some(c"inst"), None, Some(c""), Some(c"name with %s and %n")]);
                let kind = pk.one_of(&[FMI2_CO_SIMULATION, FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE, 2, -1]);
                let guid_variant = if pk.rare(1, 2) { pk.pick(5) } else { 0 };
                let callbacks_variant = if pk.rare(1, 4) { 1 + pk.pick(2) } else { 0 };
                let (resource, visible, logging_on) = (pk.pick(2) == 1, pk.pick(2) == 1, pk.pick(2) == 1);
                self.instantiate(name, kind, resource, guid_variant, callbacks_variant, visible, logging_on);
            }
            Kind::FreeInstance => self.free_instance(),
            Kind::Version => {
                let (v, tp) = unsafe { ((self.api.get_version)(), (self.api.get_types_platform)()) };
                let v = (!v.is_null()).then(|| unsafe { CStr::from_ptr(v) }.to_owned());
                let tp = (!tp.is_null()).then(|| unsafe { CStr::from_ptr(tp) }.to_owned());
                if v.as_deref() != Some(c"2.0") || tp.as_deref() != Some(c"default") {
                    self.fail(format!("fmi2GetVersion {v:?}, fmi2GetTypesPlatform {tp:?}"));
                }
            }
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
            let st = unsafe { (self.api.free_fmu_state)(self.c(), &mut s) };
            self.check("fmi2FreeFMUstate (cleanup)", EXPECT_OK, st);
            self.apply(st, |_| {});
        }
        self.free_instance();
    }
}

// ===========================================================================
// Straight-line runs: threads and memory
// ===========================================================================

/// A value in the good range of `v` that varies with (a, b) deterministically.
pub fn good_value(v: &VarInfo, a: usize, b: usize) -> f64 {
    let frac = ((a as u64).wrapping_mul(7919).wrapping_add((b as u64).wrapping_mul(104_729)) % 1000) as f64 / 999.0;
    v.good.0 + frac * (v.good.1 - v.good.0)
}

/// One initialized instance stepped with given inputs, recording its Real
/// outputs after every step as bits.
pub struct Sim {
    pub fmu: Fmu,
    pub t: f64,
    pub h: f64,
    outputs: Vec<u32>,
    values: Vec<f64>,
    pub record: Vec<u64>,
}

impl Sim {
    /// Instantiate, set `params` (before initialization), initialize at t = 0.
    pub fn start(api: &Fmi2Api, p: &Profile, params: &[(u32, f64)], h: f64) -> Result<Sim, String> {
        let fmu = Fmu::new(api, &p.guid, false)?;
        fmu.ok(fmu.setup(0.0, None), "fmi2SetupExperiment")?;
        let (vrs, vals): (Vec<u32>, Vec<f64>) = params.iter().copied().unzip();
        fmu.ok(fmu.set_reals(&vrs, &vals), "fmi2SetReal (parameters)")?;
        fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
        fmu.ok(fmu.exit(), "fmi2ExitInitializationMode")?;
        let outputs = p.outputs();
        Ok(Sim { fmu, t: 0.0, h, values: vec![0.0; outputs.len()], outputs, record: Vec::new() })
    }

    /// A Sim of an instance that is already stepping, at time `t`.
    pub fn resume(fmu: Fmu, p: &Profile, t: f64, h: f64) -> Sim {
        let outputs = p.outputs();
        Sim { fmu, t, h, values: vec![0.0; outputs.len()], outputs, record: Vec::new() }
    }

    /// Set the inputs, step by h, read and record the outputs.
    pub fn step(&mut self, inputs: &[(u32, f64)]) -> Result<(), String> {
        let (vrs, vals): (Vec<u32>, Vec<f64>) = inputs.iter().copied().unzip();
        self.fmu.ok(self.fmu.set_reals(&vrs, &vals), "fmi2SetReal (inputs)")?;
        self.fmu.ok(self.fmu.step(self.t, self.h), "fmi2DoStep")?;
        self.t += self.h;
        self.fmu.ok(self.fmu.get_reals(&self.outputs, &mut self.values), "fmi2GetReal")?;
        self.record.extend(self.values.iter().map(|x| x.to_bits()));
        Ok(())
    }
}

/// One instantiate/initialize/step/free cycle through the C API; `i`
/// selects a variant, so that a run of cycles covers the FMU-state
/// functions, an error with fmi2Reset and debug logging as well:
/// 0 plain, 1 with get/serialize/deserialize/set/free of FMU states,
/// 2 a rejected value, fmi2Reset and a second initialization, 3 debug
/// logging on and an illegal call. Every status is checked.
pub fn lifecycle(api: &Fmi2Api, p: &Profile, i: usize) -> Result<(), String> {
    let variant = i % 4;
    let fmu = Fmu::new(api, &p.guid, variant == 3)?;
    let inputs: Vec<&VarInfo> =
        p.vars.iter().filter(|v| v.causality == Causality::Input && v.ty == VarType::Real).collect();
    let vrs: Vec<u32> = inputs.iter().map(|v| v.vr).collect();
    let init = |fmu: &Fmu| -> Result<(), String> {
        fmu.ok(fmu.setup(0.0, Some(10.0)), "fmi2SetupExperiment")?;
        let vals: Vec<f64> = inputs.iter().map(|v| good_value(v, i, 0)).collect();
        fmu.ok(fmu.set_reals(&vrs, &vals), "fmi2SetReal")?;
        fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
        fmu.ok(fmu.exit(), "fmi2ExitInitializationMode")
    };
    if variant == 3 {
        fmu.ok(fmu.set_debug_logging(true, &[c"logAll"]), "fmi2SetDebugLogging")?;
        if fmu.step(0.0, 0.01) != ERROR {
            return Err("fmi2DoStep before initialization did not return fmi2Error".into());
        }
        fmu.ok(fmu.reset(), "fmi2Reset")?;
    }
    init(&fmu)?;
    let outputs = p.outputs();
    let mut out = vec![0.0; outputs.len()];
    let mut t = 0.0;
    for k in 0..10 {
        let vals: Vec<f64> = inputs.iter().map(|v| good_value(v, i, k)).collect();
        fmu.ok(fmu.set_reals(&vrs, &vals), "fmi2SetReal")?;
        fmu.ok(fmu.step(t, 0.01), "fmi2DoStep")?;
        t += 0.01;
        fmu.ok(fmu.get_reals(&outputs, &mut out), "fmi2GetReal")?;
        if k == 4 && variant == 1 {
            let mut s = ptr::null_mut();
            fmu.ok(fmu.get_state(&mut s), "fmi2GetFMUstate")?;
            let bytes = fmu.serialize(s)?;
            let mut d = ptr::null_mut();
            fmu.ok(fmu.deserialize(&bytes, &mut d), "fmi2DeSerializeFMUstate")?;
            fmu.ok(fmu.set_state(d), "fmi2SetFMUstate")?;
            fmu.ok(fmu.get_state(&mut d), "fmi2GetFMUstate (overwrite)")?;
            fmu.ok(fmu.free_state(&mut s), "fmi2FreeFMUstate")?;
            fmu.ok(fmu.free_state(&mut d), "fmi2FreeFMUstate")?;
        }
        if k == 4 && variant == 2 {
            let bad = [f64::NAN];
            if fmu.set_reals(&vrs[..1], &bad) != ERROR {
                return Err("fmi2SetReal(NaN) did not return fmi2Error".into());
            }
            fmu.ok(fmu.reset(), "fmi2Reset")?;
            init(&fmu)?;
            t = 0.0;
        }
    }
    fmu.ok(fmu.terminate(), "fmi2Terminate")?;
    Ok(())
}

/// `FMU_HARDENING_CYCLES` or the default.
pub fn cycles_from_env(default: usize) -> usize {
    std::env::var("FMU_HARDENING_CYCLES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// The memory test of one FMU: `cycles` lifecycles (10,000 unless
/// FMU_HARDENING_CYCLES says otherwise). After a warm-up of a tenth of them,
/// the live allocations of this thread must be back at their value after the
/// warm-up after every batch of that size (exact; needs [`CountingAlloc`]),
/// and the resident set may grow by less than `max_rss_growth` bytes
/// (skipped when FMU_HARDENING_SKIP_RSS is set, e.g. under valgrind).
pub fn memory_test(api: &Fmi2Api, p: &Profile, max_rss_growth: usize) {
    assert!(counting_installed(), "install CountingAlloc as the global allocator of this test binary");
    let cycles = cycles_from_env(10_000).max(20);
    let batch = cycles / 10;
    let mut i = 0;
    for _ in 0..batch {
        lifecycle(api, p, i).unwrap_or_else(|e| panic!("{}: cycle {i}: {e}", p.model));
        i += 1;
    }
    let base = thread_live();
    let rss0 = rss_bytes();
    while i < cycles {
        for _ in 0..batch.min(cycles - i) {
            lifecycle(api, p, i).unwrap_or_else(|e| panic!("{}: cycle {i}: {e}", p.model));
            i += 1;
        }
        let now = thread_live();
        assert_eq!(
            now,
            base,
            "{}: after {i} cycles {} blocks ({} bytes) more are live than after the warm-up of {batch} cycles",
            p.model,
            now.0 - base.0,
            now.1 - base.1
        );
    }
    let rss1 = rss_bytes();
    let growth = rss1.saturating_sub(rss0);
    eprintln!("{}: {cycles} cycles; RSS {rss0} -> {rss1} bytes (+{growth}); live blocks constant at {base:?}", p.model);
    if std::env::var_os("FMU_HARDENING_SKIP_RSS").is_none() {
        assert!(
            growth < max_rss_growth,
            "{}: RSS grew by {growth} bytes over {} cycles after the warm-up",
            p.model,
            cycles - batch
        );
    }
}

/// The inputs of step `k` of run `seed`: good values of every Real input.
pub fn good_inputs(p: &Profile, seed: usize, k: usize) -> Vec<(u32, f64)> {
    p.vars
        .iter()
        .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real)
        .map(|v| (v.vr, good_value(v, seed, k)))
        .collect()
}

/// FMU-state round trips. An instance runs `steps` steps of `h` with good
/// inputs; its state is taken after `k` of them and serialized. Restoring it
/// must give back every Real value bit for bit, and from step k on the same
/// outputs must come from (1) the same
/// instance restored with fmi2SetFMUstate after it went on, and (2) a fresh
/// instance (only instantiated) that deserializes the bytes and sets the
/// state. A copy of the bytes with byte `flip.0 % len` XOR `flip.1` (made
/// non-zero) must be rejected by a third instance with fmi2Error, leaving no
/// FMU state, and that instance must work after fmi2Reset.
pub fn state_round_trip(
    api: &Fmi2Api,
    p: &Profile,
    seed: usize,
    steps: usize,
    k: usize,
    h: f64,
    flip: (usize, u8),
) -> Result<(), String> {
    let k = k.min(steps);
    let mut a = Sim::start(api, p, &[], h)?;
    for j in 0..k {
        a.step(&good_inputs(p, seed, j))?;
    }
    let t_k = a.t;
    // Every Real (inputs and parameters too) as bits: restoring must give them back.
    let reals = p.vrs_of(VarType::Real);
    let read_all = |fmu: &Fmu| -> Result<Vec<u64>, String> {
        let mut x = vec![0.0; reals.len()];
        fmu.ok(fmu.get_reals(&reals, &mut x), "fmi2GetReal")?;
        Ok(bits(&x))
    };
    let at_k = read_all(&a.fmu)?;
    let mut s = ptr::null_mut();
    a.fmu.ok(a.fmu.get_state(&mut s), "fmi2GetFMUstate")?;
    let bytes = a.fmu.serialize(s)?;
    let run_on = |sim: &mut Sim| -> Result<Vec<u64>, String> {
        sim.record.clear();
        for j in k..steps {
            sim.step(&good_inputs(p, seed, j))?;
        }
        Ok(std::mem::take(&mut sim.record))
    };
    let reference = run_on(&mut a)?;

    // (1) In memory, into the instance that went on.
    a.fmu.ok(a.fmu.set_state(s), "fmi2SetFMUstate")?;
    if read_all(&a.fmu)? != at_k {
        return Err(format!(
            "restored in memory after {k} steps: the Real values differ from those when the state was taken"
        ));
    }
    a.t = t_k;
    let again = run_on(&mut a)?;
    a.fmu.ok(a.fmu.free_state(&mut s), "fmi2FreeFMUstate")?;
    if again != reference {
        return Err(format!("restored in memory after {k} steps: the outputs of the {} steps after differ", steps - k));
    }

    // (2) Serialized, into a fresh instance.
    let fresh = Fmu::new(api, &p.guid, false)?;
    let mut d = ptr::null_mut();
    fresh.ok(fresh.deserialize(&bytes, &mut d), "fmi2DeSerializeFMUstate")?;
    fresh.ok(fresh.set_state(d), "fmi2SetFMUstate")?;
    fresh.ok(fresh.free_state(&mut d), "fmi2FreeFMUstate")?;
    if read_all(&fresh)? != at_k {
        return Err(format!("deserialized into a fresh instance after {k} steps: the Real values differ from those when the state was taken"));
    }
    let mut b = Sim::resume(fresh, p, t_k, h);
    let other = run_on(&mut b)?;
    if other != reference {
        return Err(format!(
            "deserialized into a fresh instance after {k} steps: the outputs of the {} steps after differ",
            steps - k
        ));
    }

    // (3) A corrupted copy is rejected.
    let mut bad = bytes.clone();
    let i = flip.0 % bad.len();
    bad[i] ^= flip.1.max(1);
    let third = Fmu::new(api, &p.guid, false)?;
    let mut e = ptr::null_mut();
    let st = third.deserialize(&bad, &mut e);
    if st != ERROR || !e.is_null() {
        if !e.is_null() {
            third.free_state(&mut e);
        }
        return Err(format!(
            "byte {i} of {} changed: fmi2DeSerializeFMUstate returned {st} (state {e:?}), not fmi2Error",
            bad.len()
        ));
    }
    third.ok(third.reset(), "fmi2Reset after the rejected state")?;
    third.ok(third.setup(0.0, None), "fmi2SetupExperiment")?;
    third.ok(third.enter(), "fmi2EnterInitializationMode")?;
    third.ok(third.exit(), "fmi2ExitInitializationMode")?;
    third.ok(third.step(0.0, h), "fmi2DoStep")?;
    Ok(())
}

// ===========================================================================
// Deterministic sweeps
// ===========================================================================

/// An instance initialized with the model's defaults, at t = 0 in Step Complete.
fn initialized(api: &Fmi2Api, p: &Profile) -> Result<Fmu, String> {
    let fmu = Fmu::new(api, &p.guid, false)?;
    fmu.ok(fmu.setup(0.0, None), "fmi2SetupExperiment")?;
    fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
    fmu.ok(fmu.exit(), "fmi2ExitInitializationMode")?;
    Ok(fmu)
}

/// Take, serialize, deserialize (into a new state) and set the instance's
/// FMU state: every call must return fmi2OK, whatever admissible values the
/// instance holds (the FMU wrote these bytes itself).
fn own_state_round_trip(fmu: &Fmu) -> Result<(), String> {
    let mut s = ptr::null_mut();
    fmu.ok(fmu.get_state(&mut s), "fmi2GetFMUstate")?;
    let bytes = fmu.serialize(s);
    let mut d = ptr::null_mut();
    let result = bytes
        .and_then(|b| fmu.ok(fmu.deserialize(&b, &mut d), "fmi2DeSerializeFMUstate of the FMU's own bytes"))
        .and_then(|()| fmu.ok(fmu.set_state(d), "fmi2SetFMUstate"));
    fmu.free_state(&mut s);
    fmu.free_state(&mut d);
    result
}

/// Every variable that may be set, set to every admissible (finite, in
/// range) extreme value of [`WILD_REALS`] (integers: 0, -1, 1000,
/// i32::MAX, i32::MIN): parameters before initialization, inputs after it.
/// The set must return fmi2OK; initialization and a step may then fail with
/// fmi2Error but must not be fatal; the instance's own FMU state must
/// round-trip through its bytes (fmi2OK); a fresh instance must be unaffected.
/// Returns every violation.
pub fn extreme_values_sweep(api: &Fmi2Api, p: &Profile) -> Vec<String> {
    let mut failures = Vec::new();
    for v in &p.vars {
        let values: Vec<Values> = match v.ty {
            VarType::Real => WILD_REALS
                .iter()
                .filter(|x| real_quality(v, **x) != Quality::Bad)
                .map(|x| Values::Real(vec![*x]))
                .collect(),
            // The declared bounds too (an Enumeration's lowest and highest item).
            VarType::Integer => [0, -1, 1000, i32::MAX, i32::MIN]
                .into_iter()
                .chain(v.min.map(|m| m as i32))
                .chain(v.max.map(|m| m as i32))
                .filter(|x| integer_quality(v, *x) != Quality::Bad)
                .map(|x| Values::Integer(vec![x]))
                .collect(),
            _ => continue,
        };
        let before_init = settable(v, RefState::Instantiated) && v.causality != Causality::Input;
        let stepping = settable(v, RefState::StepComplete);
        if !before_init && !stepping {
            continue;
        }
        for x in values {
            let shown = match &x {
                Values::Real(x) => format!("{:e}", x[0]),
                Values::Integer(x) => format!("{}", x[0]),
                _ => unreachable!(),
            };
            let label = format!("{} = {shown}", v.name);
            let result = (|| -> Result<(), String> {
                let fmu = Fmu::new(api, &p.guid, false)?;
                let set = |fmu: &Fmu| unsafe {
                    match &x {
                        Values::Real(x) => (fmu.api.set_real)(fmu.c, &v.vr, 1, x.as_ptr()),
                        Values::Integer(x) => (fmu.api.set_integer)(fmu.c, &v.vr, 1, x.as_ptr()),
                        _ => unreachable!(),
                    }
                };
                fmu.ok(fmu.setup(0.0, None), "fmi2SetupExperiment")?;
                if before_init {
                    fmu.ok(set(&fmu), "fmi2SetXXX before initialization")?;
                }
                fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
                let exit = fmu.exit();
                if exit != OK && exit != ERROR {
                    return Err(format!("fmi2ExitInitializationMode returned {exit}: {}", fmu.log.last()));
                }
                if exit == OK {
                    if stepping {
                        fmu.ok(set(&fmu), "fmi2SetXXX in Step Complete")?;
                    }
                    let st = fmu.step(0.0, 0.01);
                    if st != OK && st != ERROR {
                        return Err(format!("fmi2DoStep returned {st}: {}", fmu.log.last()));
                    }
                }
                own_state_round_trip(&fmu)?;
                let other = initialized(api, p)?;
                other.ok(other.step(0.0, 0.01), "fmi2DoStep of another instance")
            })();
            if let Err(e) = result {
                failures.push(format!("{label}: {e}"));
            }
        }
    }
    failures
}

/// The serialized state of an instance that ran `steps` good steps: every
/// byte of the settable variables' and the model's parts XOR each of `masks`, the checksum recomputed (as a
/// master or tool that edits saved states would). Deserializing may fail
/// (fmi2Error) or succeed; if it succeeds, setting the state and stepping
/// may fail with fmi2Error but must never be fatal. Returns every violation
/// (one per byte position).
pub fn corrupted_state_sweep(api: &Fmi2Api, p: &Profile, steps: usize, masks: &[u8]) -> Vec<String> {
    let mut failures = Vec::new();
    let bytes = (|| -> Result<Vec<u8>, String> {
        let mut sim = Sim::start(api, p, &[], 0.01)?;
        for k in 0..steps {
            sim.step(&good_inputs(p, 1, k))?;
        }
        let mut s = ptr::null_mut();
        sim.fmu.ok(sim.fmu.get_state(&mut s), "fmi2GetFMUstate")?;
        let b = sim.fmu.serialize(s);
        sim.fmu.free_state(&mut s);
        b
    })();
    let bytes = match bytes {
        Ok(b) => b,
        Err(e) => return vec![format!("could not make a state: {e}")],
    };
    let Some(layout) = SerialLayout::parse(&bytes) else {
        return vec!["the serialized state has an unknown layout".into()];
    };
    // The settable variables' part, its length-prefix and the model's part.
    for i in layout.variables.start..layout.model.end {
        for &mask in masks {
            let mut b = bytes.clone();
            b[i] ^= mask;
            layout.fix_checksum(&mut b);
            let result = (|| -> Result<(), String> {
                let fmu = Fmu::new(api, &p.guid, false)?;
                let mut d = ptr::null_mut();
                let st = fmu.deserialize(&b, &mut d);
                if st == ERROR && d.is_null() {
                    return Ok(());
                }
                if st != OK || d.is_null() {
                    return Err(format!("fmi2DeSerializeFMUstate returned {st} and state {d:?}"));
                }
                let set = fmu.set_state(d);
                fmu.free_state(&mut d);
                fmu.ok(set, "fmi2SetFMUstate of an accepted state")?;
                let st = fmu.step(steps as f64 * 0.01, 0.01);
                if st != OK && st != ERROR {
                    return Err(format!("fmi2DoStep after restoring it returned {st}: {}", fmu.log.last()));
                }
                Ok(())
            })();
            if let Err(e) = result {
                let at = if i < layout.model_len {
                    format!("variables byte {}", i - layout.variables.start)
                } else if i < layout.model.start {
                    format!("model length byte {}", i - layout.model_len)
                } else {
                    format!("model byte {}", i - layout.model.start)
                };
                failures.push(format!("{at} ^ {mask:#04x}: {e}"));
                break;
            }
        }
    }
    failures
}

// ---------------------------------------------------------------------------
// The hardening tests' runners, shared by every FMU crate's tests/fmi_*.rs.
// ---------------------------------------------------------------------------

use proptest::prelude::any;
use proptest::test_runner::{contextualize_config, Config, TestCaseError, TestError, TestRunner};

/// proptest's configuration with `default_cases`; PROPTEST_* from the
/// environment win. No failure files are written into the source tree.
fn proptest_config(default_cases: u32) -> Config {
    contextualize_config(Config { cases: default_cases, failure_persistence: None, ..Config::default() })
}

/// Random call sequences of `len` operations, `cases` of them, each checked
/// by [`run_sequence`] against the reference model; the union of what they
/// reached must cover the main states ([`Coverage::assert_meaningful`]).
/// Needs [`CountingAlloc`] as the test binary's global allocator.
pub fn random_call_sequences(
    name: &str,
    api: &Fmi2Api,
    p: &Profile,
    mix: Mix,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
) {
    assert!(counting_installed(), "{name}: install CountingAlloc as #[global_allocator]");
    warm_up(api, p);
    let strategy = proptest::collection::vec((any::<u16>(), any::<u64>(), any::<u64>(), any::<u64>()), len);
    let total = Mutex::new(Coverage::default());
    let mut runner = TestRunner::new(proptest_config(cases));
    let result = runner.run(&strategy, |ops| {
        let cov = run_sequence(api, p, mix, &ops).map_err(TestCaseError::fail)?;
        total.lock().unwrap().merge(&cov);
        Ok(())
    });
    match result {
        Ok(()) => total.lock().unwrap().assert_meaningful(),
        Err(TestError::Fail(why, ops)) => panic!("{name}: {why}\nminimal failing input ({} ops): {ops:?}", ops.len()),
        Err(e) => panic!("{name}: {e}"),
    }
}

/// `cases` random [`state_round_trip`]s: a state taken at a random step,
/// restored in memory and through its bytes, continues bit for bit; a
/// corrupted copy is rejected.
pub fn state_round_trips(api: &Fmi2Api, p: &Profile, cases: u32) {
    let steps = p.good_steps.clone();
    let mut runner = TestRunner::new(proptest_config(cases));
    let strategy = (any::<usize>(), 1usize..150, any::<usize>(), 0..steps.len(), any::<usize>(), any::<u8>());
    let result = runner.run(&strategy, |(seed, n, k, h, pos, xor)| {
        state_round_trip(api, p, seed, n, k % (n + 1), steps[h], (pos, xor)).map_err(TestCaseError::fail)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Panic with up to 25 of a sweep's violations, if it found any.
pub fn assert_no_violations(what: &str, failures: Vec<String>) {
    if !failures.is_empty() {
        let n = failures.len();
        let shown: Vec<String> = failures.iter().take(25).map(|s| s.chars().take(300).collect()).collect();
        panic!("{what}: {n} violations:\n  {}", shown.join("\n  "));
    }
}

/// `threads` threads of `per_thread` instances, each thread interleaving its
/// instances step by step, give bit-identical outputs to the same instances
/// run one after another. Instance `i` starts with the values `start(p, i)`
/// and gets `inputs(p, i, k)` before step `k`. Any state shared between
/// instances (or a data race) shows up as a differing bit.
pub fn parallel_matches_sequential(
    api: &Fmi2Api,
    p: &Profile,
    (threads, per_thread, steps, h): (usize, usize, usize, f64),
    start: impl Fn(&Profile, usize) -> Vec<(u32, f64)> + Sync,
    inputs: impl Fn(&Profile, usize, usize) -> Vec<(u32, f64)> + Sync,
) {
    let begin = |i: usize| Sim::start(api, p, &start(p, i), h).unwrap_or_else(|e| panic!("instance {i}: {e}"));
    let step = |sim: &mut Sim, i: usize, k: usize| {
        sim.step(&inputs(p, i, k)).unwrap_or_else(|e| panic!("instance {i}, step {k}: {e}"))
    };
    let sequential: Vec<Vec<u64>> = (0..threads * per_thread)
        .map(|i| {
            let mut sim = begin(i);
            for k in 0..steps {
                step(&mut sim, i, k);
            }
            std::mem::take(&mut sim.record)
        })
        .collect();
    assert!(sequential.windows(2).all(|w| w[0] != w[1]), "the instances must differ for the test to mean anything");

    let barrier = std::sync::Barrier::new(threads);
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|th| {
                let (barrier, begin, step) = (&barrier, &begin, &step);
                s.spawn(move || {
                    let ids: Vec<usize> = (0..per_thread).map(|j| th * per_thread + j).collect();
                    let mut sims: Vec<Sim> = ids.iter().map(|&i| begin(i)).collect();
                    barrier.wait();
                    for k in 0..steps {
                        for (sim, &i) in sims.iter_mut().zip(&ids) {
                            step(sim, i, k);
                        }
                    }
                    sims.into_iter().map(|mut s| std::mem::take(&mut s.record)).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("a thread panicked")).collect()
    });

    let outputs = p.outputs().len();
    for (i, (a, b)) in sequential.iter().zip(&parallel).enumerate() {
        if let Some(n) = a.iter().zip(b).position(|(x, y)| x != y) {
            panic!(
                "instance {i}: output {} at step {} differs: sequential {:e}, parallel {:e}",
                n % outputs,
                n / outputs,
                f64::from_bits(a[n]),
                f64::from_bits(b[n])
            );
        }
        assert_eq!(a.len(), steps * outputs);
        assert_eq!(a.len(), b.len());
    }
}
