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
//!   FMU passes to it (declared categories, no format directives).
//! * [`Profile`]: what a test knows about the FMU, read from the
//!   modelDescription.xml it ships ([`crate::description`]), plus the
//!   test's good ranges.
//! * [`Driver`] ([`crate::driver`]): executes a random call sequence
//!   (decoded from proptest's words) and checks every returned status, error
//!   message and value read back against the reference model of the FMI
//!   2.0 co-simulation state machine ([`crate::reference`]), which is
//!   written from the standard, not from `state_machine.rs`.
//! * [`CountingAlloc`]: a counting global allocator (per thread), for exact
//!   leak checks; [`rss_bytes`] for the resident set size.
//! * [`Fmu`]: a small RAII wrapper for straight-line tests (threads, memory).
//!
//! What this module takes from `fmi-export` (every `fmi_export::` below):
//! the C types of `fmi2TypesPlatform.h`/`fmi2FunctionTypes.h`
//! (`fmi_export::fmi2::types`: the function table must name exactly the types of
//! the exported functions; they carry no behaviour, and the independent
//! importers (fmpy, the `fmi` crate) check the ABI), the `export_fmu!`
//! symbols themselves, and, for [`Profile::of`] only, the description text
//! `M::info().xml`. Status codes, fmi2Type, fmi2StatusKind and fmi2Boolean
//! values, log categories, variables, the state machine and the checksum of
//! the serialized state are the harness's own.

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

pub use crate::description::{Causality, CoSimulationCaps, Description, Initial, VarType, Variability};
use crate::driver::{bits, Values, WILD_REALS};
pub use crate::driver::{run_sequence, value_bits, warm_up, Coverage, Driver, Mix, OpWords, Picker, RefMeta};
use crate::reference::mentions;
pub use crate::reference::{
    effective_initial, settable, Expect, Function, Policy, Quality, RefState, VarFacts, ALL_STATES, CO_SIMULATION,
};
// The C types only (see the module documentation); no constants.
pub use fmi_export::fmi2::types::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2ComponentEnvironment,
    fmi2EventInfo, fmi2FMUstate, fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type,
    fmi2ValueReference,
};
use fmi_export::FmuModel;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::Mutex;

// The values of fmi2TypesPlatform.h and fmi2FunctionTypes.h (FMI 2.0.4).
pub const FMI2_TRUE: fmi2Boolean = 1;
pub const FMI2_FALSE: fmi2Boolean = 0;
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
pub const FMI2_CO_SIMULATION: fmi2Type = 1;
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

// ===========================================================================
// The C API of one FMU as a table of function pointers
// ===========================================================================

/// Every FMI 2.0 function of one FMU: the export layer's one list of the C API.
pub use fmi_export::fmi2::api::Fmi2Api;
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
    /// The categories the modelDescription declares; None: not checked.
    pub categories: Option<Vec<String>>,
}

impl Log {
    /// A log that requires every message's category to be one of `categories`.
    pub fn declaring(categories: &[String]) -> Log {
        Log { categories: Some(categories.to_vec()), ..Log::default() }
    }
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The entries from index `mark` on.
    pub fn since(&self, mark: usize) -> Vec<LogEntry> {
        let e = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        e[mark.min(e.len())..].to_vec()
    }
    /// The last error message, if any.
    pub fn last_error(&self) -> Option<String> {
        self.entries().iter().rev().find(|e| e.status == ERROR).map(|e| e.message.clone())
    }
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
        if log.categories.as_ref().is_some_and(|cats| !cats.contains(&category)) {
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
    /// An instance whose logger accepts any category.
    pub fn new(api: &Fmi2Api, guid: &CStr, logging_on: bool) -> Result<Fmu, String> {
        Fmu::with_log(api, guid, Box::<Log>::default(), logging_on)
    }

    /// An instance of the FMU of `p`, whose logger requires the declared categories.
    pub fn of(api: &Fmi2Api, p: &Profile, logging_on: bool) -> Result<Fmu, String> {
        Fmu::with_log(api, &p.guid, Box::new(Log::declaring(&p.categories)), logging_on)
    }

    fn with_log(api: &Fmi2Api, guid: &CStr, log: Box<Log>, logging_on: bool) -> Result<Fmu, String> {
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

    /// Require `status` to be fmi2Error, and an error message logged since
    /// the log had `mark` entries that names `function` and (if `names` is
    /// not empty) one of `names`, each as a word: which call rejected what.
    pub fn expect_rejected(
        &self,
        status: fmi2Status,
        mark: usize,
        function: &str,
        names: &[&str],
    ) -> Result<(), String> {
        if status != ERROR {
            return Err(format!("{function} returned {status}, not fmi2Error"));
        }
        let new = self.log.since(mark);
        let named = |e: &LogEntry| {
            e.status == ERROR
                && mentions(&e.message, function)
                && (names.is_empty() || names.iter().any(|n| mentions(&e.message, n)))
        };
        if new.iter().any(named) {
            Ok(())
        } else {
            Err(format!("{function} returned fmi2Error without a message naming it and one of {names:?}: {new:?}"))
        }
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

/// One variable of the modelDescription.xml, with the range of "good"
/// values: values for which every later call must succeed. (Values in the
/// declared range but outside the good one are *wild*: the set must
/// succeed, a model's own failure afterwards is accepted.)
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// An Enumeration's item values.
    pub items: Option<Vec<i32>>,
    /// The start value (NaN where the description gives none).
    pub start: f64,
    pub good: (f64, f64),
}

impl VarFacts for VarInfo {
    fn causality(&self) -> Causality {
        self.causality
    }
    fn variability(&self) -> Variability {
        self.variability
    }
    fn initial(&self) -> Option<Initial> {
        self.initial
    }
}

/// What the driver knows about one FMU: its modelDescription.xml, and what
/// the test adds (good ranges, good steps, the longest step it accepts).
#[derive(Debug, Clone)]
pub struct Profile {
    /// The modelIdentifier of `<CoSimulation>` (else the modelName).
    pub model: String,
    pub guid: CString,
    pub vars: Vec<VarInfo>,
    /// Value references that are not in the description.
    pub unknown_vrs: Vec<u32>,
    /// Step sizes (s) for which a step from a good state must succeed.
    pub good_steps: Vec<f64>,
    /// Steps longer than this (s) must be refused with fmi2Error; None:
    /// steps of [`HUGE_STEP`] and more may go either way.
    pub max_step: Option<f64>,
    /// The declared log categories.
    pub categories: Vec<String>,
    /// The `<CoSimulation>` capabilities (None: no co-simulation interface).
    pub caps: Option<CoSimulationCaps>,
    /// Whether the description has a `<ModelExchange>` element.
    pub has_model_exchange: bool,
    /// The Model Exchange facts (None without `<ModelExchange>`).
    pub me: Option<MeFacts>,
}

/// What a Model Exchange driver knows from the description.
#[derive(Debug, Clone)]
pub struct MeFacts {
    pub caps: crate::description::ModelExchangeCaps,
    /// numberOfEventIndicators.
    pub ni: usize,
    /// The continuous states: value references of the states and of their
    /// derivatives, in the order of `<Derivatives>`.
    pub state_vrs: Vec<u32>,
    pub derivative_vrs: Vec<u32>,
    /// The state names, in that order.
    pub state_names: Vec<String>,
    /// States (indices into `state_vrs`) at or below 0 of which the model's
    /// equations are undefined: fmi2GetDerivatives must return fmi2Error
    /// naming the state there, and only there (set by the test from the
    /// model's documentation, [`Profile::derivatives_need_positive`]).
    pub positive: Vec<usize>,
    /// The step sizes (s) of the driver's Euler integrator.
    pub steps: Vec<f64>,
    /// The start times of fmi2SetupExperiment the driver uses.
    pub start_times: Vec<f64>,
}

impl MeFacts {
    pub fn nx(&self) -> usize {
        self.state_vrs.len()
    }
}

impl Profile {
    /// From the text of a modelDescription.xml. Good values default to the
    /// start value +-1 % (+-1e-3 for a start value of 0), within the
    /// declared range; integers +-2; both Booleans.
    pub fn from_description(xml: &str) -> Result<Profile, String> {
        let d = Description::parse(xml)?;
        let vars: Vec<VarInfo> = d
            .variables
            .iter()
            .map(|v| {
                let start = v.start.unwrap_or(f64::NAN);
                let good = match v.ty {
                    VarType::Boolean => (0.0, 1.0),
                    _ if !start.is_finite() => (f64::NAN, f64::NAN),
                    ty => {
                        let d = match ty {
                            VarType::Integer => 2.0,
                            _ if start == 0.0 => 1e-3,
                            _ => start.abs() * 1e-2,
                        };
                        (
                            (start - d).max(v.min.unwrap_or(f64::NEG_INFINITY)),
                            (start + d).min(v.max.unwrap_or(f64::INFINITY)),
                        )
                    }
                };
                VarInfo {
                    name: v.name.clone(),
                    vr: v.value_reference,
                    ty: v.ty,
                    causality: v.causality,
                    variability: v.variability,
                    initial: v.initial,
                    min: v.min,
                    max: v.max,
                    items: v.items.clone(),
                    start,
                    good,
                }
            })
            .collect();
        let me = d.model_exchange.clone().map(|caps| {
            let cs = d.continuous_states();
            MeFacts {
                caps,
                ni: d.number_of_event_indicators,
                state_vrs: cs.iter().map(|&(s, _)| d.variables[s].value_reference).collect(),
                derivative_vrs: cs.iter().map(|&(_, k)| d.variables[k].value_reference).collect(),
                state_names: cs.iter().map(|&(s, _)| d.variables[s].name.clone()).collect(),
                positive: Vec::new(),
                steps: vec![1e-3, 2e-3, 5e-3, 0.01, 0.02],
                start_times: vec![0.0, 0.0, 1.5, -2.0],
            }
        });
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let mut unknown_vrs: Vec<u32> = (0..=max + 2).filter(|vr| !vars.iter().any(|v| v.vr == *vr)).collect();
        unknown_vrs.extend([max + 1000, u32::MAX / 2, u32::MAX - 1, u32::MAX]);
        Ok(Profile {
            model: d.co_simulation.as_ref().map_or(d.model_name.clone(), |c| c.model_identifier.clone()),
            guid: CString::new(d.guid.clone()).map_err(|_| "a GUID with NUL".to_string())?,
            vars,
            unknown_vrs,
            good_steps: vec![1e-3, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0],
            max_step: None,
            categories: d.log_categories.clone(),
            caps: d.co_simulation.clone(),
            has_model_exchange: d.model_exchange.is_some(),
            me,
        })
    }

    /// The description the FMU ships: the describe tool of the FMU crate
    /// (`env!("CARGO_BIN_EXE_<crate>-describe")` in its integration tests,
    /// the program `packaging` runs to write the FMU's files) writes it into
    /// a temporary directory, from which it is read. Read once per process
    /// and tool.
    pub fn shipped(describe_tool: &str) -> Profile {
        static CACHE: Mutex<Vec<(String, Profile)>> = Mutex::new(Vec::new());
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cache.iter().find(|(t, _)| t == describe_tool) {
            return p.clone();
        }
        let dir = std::env::temp_dir().join(format!("fmi-testing-{}-{}", std::process::id(), cache.len()));
        let out = std::process::Command::new(describe_tool)
            .arg(&dir)
            .output()
            .unwrap_or_else(|e| panic!("cannot run the describe tool {describe_tool}: {e}"));
        assert!(out.status.success(), "{describe_tool} failed: {}", String::from_utf8_lossy(&out.stderr));
        let path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let _ = std::fs::remove_dir_all(&dir);
        let p = Profile::from_description(&xml).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        cache.push((describe_tool.to_string(), p.clone()));
        p
    }

    /// From the modelDescription.xml text that `M`'s describe tool writes
    /// into the FMU (`M::info().xml`; only the text, none of the tables it
    /// was generated from). The hardening tests use [`Profile::shipped`],
    /// which reads the written file.
    pub fn of<M: FmuModel>() -> Profile {
        Profile::from_description(&M::info().xml).unwrap_or_else(|e| panic!("{}: {e}", M::MODEL_IDENTIFIER))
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

    /// The model's equations are undefined where the continuous state `name`
    /// is at or below 0 (its documentation says so): fmi2GetDerivatives must
    /// fail there, naming it, and succeed everywhere else.
    pub fn derivatives_need_positive(mut self, name: &str) -> Profile {
        let model = self.model.clone();
        let me = self.me.as_mut().unwrap_or_else(|| panic!("{model}: no <ModelExchange>"));
        let i = me.state_names.iter().position(|n| n == name).unwrap_or_else(|| panic!("{model}: no state {name}"));
        me.positive.push(i);
        self
    }

    /// The step sizes of the Model Exchange driver's Euler integrator.
    pub fn me_steps(mut self, steps: &[f64]) -> Profile {
        self.me.as_mut().expect("a <ModelExchange>").steps = steps.to_vec();
        self
    }

    /// The start times of the Model Exchange driver's experiments.
    pub fn me_start_times(mut self, starts: &[f64]) -> Profile {
        self.me.as_mut().expect("a <ModelExchange>").start_times = starts.to_vec();
        self
    }

    /// Steps longer than `h` must be refused with fmi2Error (the model's
    /// documented bound).
    pub fn max_step(mut self, h: f64) -> Profile {
        self.max_step = Some(h);
        self
    }

    pub fn var(&self, vr: u32) -> Option<&VarInfo> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    pub fn index_of(&self, vr: u32) -> Option<usize> {
        self.vars.iter().position(|v| v.vr == vr)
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

pub fn real_quality(v: &VarInfo, x: f64) -> Quality {
    if !x.is_finite() || v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        Quality::Bad
    } else if x >= v.good.0 && x <= v.good.1 {
        Quality::Good
    } else {
        Quality::Wild
    }
}

/// An Integer (or Enumeration: only its items are admissible).
pub fn integer_quality(v: &VarInfo, x: i32) -> Quality {
    if v.items.as_ref().is_some_and(|items| !items.contains(&x)) {
        return Quality::Bad;
    }
    real_quality(v, x as f64)
}

/// Every fmi2Boolean is admissible ([`Policy::NONZERO_IS_TRUE`]).
pub fn boolean_quality(_: fmi2Boolean) -> Quality {
    Quality::Good
}

/// Steps at least this long may be refused (or computed) by an FMU whose
/// profile sets no [`Profile::max_step`].
pub const HUGE_STEP: f64 = 1e8;

// ===========================================================================
// Serialized FMU states: the layout, for targeted corruption
// ===========================================================================

/// The first bytes of a serialized state of this exporter (its format, as
/// the edits below need it; a changed format fails [`SerialLayout::parse`]
/// loudly rather than being misread).
pub const SERIAL_MAGIC: &[u8; 8] = b"FMI2STAT";

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3),
/// the checksum of the serialized state, written here from its definition
/// so that an edited state is re-sealed without the exporter's code.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// What the envelope of a serialized state says about the instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialMeta {
    pub state: RefState,
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
}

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
    /// The interface the state was taken in (0 Model Exchange, 1 co-simulation, as fmi2Type).
    pub interface: usize,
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
        if b.get(..8)? != SERIAL_MAGIC {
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
            interface: model.end,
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
        let sum = fnv1a64(&b);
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
        use fmi_export::core::snapshot::{TAG_BOOLEAN, TAG_INTEGER, TAG_REAL};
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
        let sum = fnv1a64(&b[..self.checksum]);
        b[self.checksum..].copy_from_slice(&sum.to_le_bytes());
    }

    /// What restoring these bytes must give: `None` when the standard's
    /// invariants or the format reject it (a state that cannot be restored:
    /// Fatal or no state; non-finite times; an invalid boolean).
    pub fn meta(&self, b: &[u8]) -> Option<SerialMeta> {
        let state = RefState::from_serialized(b[self.state]).filter(|s| *s != RefState::Fatal)?;
        // A state of the other interface's state machine cannot be restored.
        use RefState::*;
        let foreign = match b[self.interface] as fmi2Type {
            FMI2_CO_SIMULATION => matches!(state, EventMode | ContinuousTimeMode),
            FMI2_MODEL_EXCHANGE => matches!(state, StepComplete | StepFailed | StepCanceled),
            _ => true,
        };
        if foreign {
            return None;
        }
        let (time, start, stop) = (f64_at(b, self.time), f64_at(b, self.start), f64_at(b, self.stop));
        let stop = match b[self.has_stop] {
            0 => None,
            1 => Some(stop),
            _ => return None,
        };
        if !time.is_finite() || !start.is_finite() || stop.is_some_and(|s| !s.is_finite()) {
            return None;
        }
        Some(SerialMeta { state, time, start, stop })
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
        let fmu = Fmu::of(api, p, false)?;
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
    let fmu = Fmu::of(api, p, variant == 3)?;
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
        let mark = fmu.log.len();
        let st = fmu.step(0.0, 0.01);
        fmu.expect_rejected(st, mark, "fmi2DoStep", &[])
            .map_err(|e| format!("fmi2DoStep before initialization: {e}"))?;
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
            let mark = fmu.log.len();
            let st = fmu.set_reals(&vrs[..1], &bad);
            fmu.expect_rejected(st, mark, "fmi2SetReal", &[&inputs[0].name])
                .map_err(|e| format!("fmi2SetReal({} = NaN): {e}", inputs[0].name))?;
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
    memory_test_of(api, p, max_rss_growth, lifecycle)
}

/// [`memory_test`] with another cycle (e.g. [`crate::me_driver::me_lifecycle`]).
pub fn memory_test_of(
    api: &Fmi2Api,
    p: &Profile,
    max_rss_growth: usize,
    lifecycle: fn(&Fmi2Api, &Profile, usize) -> Result<(), String>,
) {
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
    let fresh = Fmu::of(api, p, false)?;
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
    let third = Fmu::of(api, p, false)?;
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
    let fmu = Fmu::of(api, p, false)?;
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
/// i32::MAX, i32::MIN and the declared bounds): parameters before
/// initialization, inputs after it. The set must return fmi2OK;
/// fmi2ExitInitializationMode may then reject the value, with fmi2Error and
/// a message naming itself and the variable, and a step may fail, with
/// fmi2Error and a message naming fmi2DoStep; nothing may be fatal. The
/// instance's own FMU state must round-trip through its bytes (fmi2OK); a
/// fresh instance must be unaffected. Returns every violation, and prints
/// which call rejected which value.
pub fn extreme_values_sweep(api: &Fmi2Api, p: &Profile) -> Vec<String> {
    let mut failures = Vec::new();
    let mut rejected: Vec<String> = Vec::new();
    let mut accepted = 0;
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
            let setter = if v.ty == VarType::Real { "fmi2SetReal" } else { "fmi2SetInteger" };
            let result = (|| -> Result<Option<String>, String> {
                let fmu = Fmu::of(api, p, false)?;
                let set = |fmu: &Fmu| unsafe {
                    match &x {
                        Values::Real(x) => (fmu.api.set_real)(fmu.c, &v.vr, 1, x.as_ptr()),
                        Values::Integer(x) => (fmu.api.set_integer)(fmu.c, &v.vr, 1, x.as_ptr()),
                        _ => unreachable!(),
                    }
                };
                fmu.ok(fmu.setup(0.0, None), "fmi2SetupExperiment")?;
                if before_init {
                    fmu.ok(set(&fmu), &format!("{setter} before initialization"))?;
                }
                fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
                let mark = fmu.log.len();
                let exit = fmu.exit();
                let mut outcome = None;
                if exit != OK {
                    // Only the model's own rules may reject an admissible value here, naming it.
                    fmu.expect_rejected(exit, mark, "fmi2ExitInitializationMode", &[&v.name])?;
                    outcome = Some(format!("fmi2ExitInitializationMode: {}", fmu.log.last_error().unwrap_or_default()));
                } else {
                    if stepping {
                        fmu.ok(set(&fmu), &format!("{setter} in Step Complete"))?;
                    }
                    let mark = fmu.log.len();
                    let st = fmu.step(0.0, 0.01);
                    if st != OK {
                        fmu.expect_rejected(st, mark, "fmi2DoStep", &[])?;
                        outcome = Some(format!("fmi2DoStep: {}", fmu.log.last_error().unwrap_or_default()));
                    }
                }
                own_state_round_trip(&fmu)?;
                let other = initialized(api, p)?;
                other.ok(other.step(0.0, 0.01), "fmi2DoStep of another instance")?;
                Ok(outcome)
            })();
            match result {
                Ok(None) => accepted += 1,
                Ok(Some(why)) => rejected.push(format!("{label}: {}", why.chars().take(160).collect::<String>())),
                Err(e) => failures.push(format!("{label}: {e}")),
            }
        }
    }
    eprintln!(
        "{}: {} admissible extreme values accepted by every call; {} rejected (which call, what it said):\n  {}",
        p.model,
        accepted,
        rejected.len(),
        rejected.join("\n  ")
    );
    failures
}

/// The call that must reject a bad value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RejectedBy {
    /// fmi2SetReal / fmi2SetInteger itself (out of the declared range, not finite).
    Set,
    /// fmi2ExitInitializationMode (the model's rules across variables).
    Exit,
    /// fmi2DoStep.
    Step,
}

impl RejectedBy {
    fn function(self, ty: VarType) -> &'static str {
        match (self, ty) {
            (RejectedBy::Set, VarType::Integer) => "fmi2SetInteger",
            (RejectedBy::Set, VarType::Boolean) => "fmi2SetBoolean",
            (RejectedBy::Set, _) => "fmi2SetReal",
            (RejectedBy::Exit, _) => "fmi2ExitInitializationMode",
            (RejectedBy::Step, _) => "fmi2DoStep",
        }
    }
}

/// A bad-input check: a fresh instance gets `values` (by name, one call
/// each; parameters before initialization, inputs in Step Complete) and
/// runs to its first step. Every call must return fmi2OK until the one of
/// `by`, which must return fmi2Error with a message naming that function
/// and one of `names` (as words). Returns what went otherwise.
pub fn expect_rejection(
    api: &Fmi2Api,
    p: &Profile,
    values: &[(&str, f64)],
    by: RejectedBy,
    names: &[&str],
) -> Result<(), String> {
    let fmu = Fmu::of(api, p, false)?;
    let vars: Vec<(&VarInfo, f64)> = values.iter().map(|(n, x)| (p.by_name(n), *x)).collect();
    let set = |v: &VarInfo, x: f64| unsafe {
        match v.ty {
            VarType::Integer => (fmu.api.set_integer)(fmu.c, &v.vr, 1, &(x as i32)),
            VarType::Boolean => (fmu.api.set_boolean)(fmu.c, &v.vr, 1, &(x as i32)),
            _ => (fmu.api.set_real)(fmu.c, &v.vr, 1, &x),
        }
    };
    // The first call that does not return fmi2OK, and what it was.
    let mut first: Option<(RejectedBy, &'static str, fmi2Status, usize, String)> = None;
    let mut run = |call: RejectedBy, f: &'static str, what: String, c: &dyn Fn() -> fmi2Status| -> bool {
        let mark = fmu.log.len();
        let st = c();
        if st != OK && first.is_none() {
            first = Some((call, f, st, mark, what));
        }
        st == OK
    };
    let ok = run(RejectedBy::Set, "fmi2SetupExperiment", "fmi2SetupExperiment".into(), &|| fmu.setup(0.0, None))
        && vars.iter().filter(|(v, _)| v.causality != Causality::Input).all(|&(v, x)| {
            run(RejectedBy::Set, RejectedBy::Set.function(v.ty), format!("set {} = {x:e}", v.name), &|| set(v, x))
        })
        && run(RejectedBy::Exit, "fmi2EnterInitializationMode", "fmi2EnterInitializationMode".into(), &|| fmu.enter())
        && run(RejectedBy::Exit, "fmi2ExitInitializationMode", "fmi2ExitInitializationMode".into(), &|| fmu.exit())
        && vars.iter().filter(|(v, _)| v.causality == Causality::Input).all(|&(v, x)| {
            run(RejectedBy::Set, RejectedBy::Set.function(v.ty), format!("set {} = {x:e}", v.name), &|| set(v, x))
        })
        && run(RejectedBy::Step, "fmi2DoStep", "fmi2DoStep".into(), &|| fmu.step(0.0, 0.01));
    let wanted = by.function(vars.first().map_or(VarType::Real, |(v, _)| v.ty));
    match first {
        None if ok => Err(format!("{values:?}: accepted by every call; {wanted} should have rejected it")),
        None => unreachable!(),
        Some((call, f, st, mark, what)) => {
            if call != by || (by == RejectedBy::Set && f != wanted) {
                return Err(format!(
                    "{values:?}: {what} returned {st} ({:?}); {wanted} should have rejected it",
                    fmu.log.last_error().unwrap_or_default()
                ));
            }
            fmu.expect_rejected(st, mark, f, names).map_err(|e| format!("{values:?}: {e}"))
        }
    }
}

/// The serialized state of an instance that ran `steps` good steps: every
/// byte of the settable variables' and the model's parts XOR each of `masks`, the checksum recomputed (as a
/// master or tool that edits saved states would). Deserializing may fail
/// (fmi2Error, with a message naming fmi2DeSerializeFMUstate) or succeed;
/// if it succeeds, setting the state must succeed and stepping may fail
/// (fmi2Error, with a message naming fmi2DoStep) but must never be fatal.
/// Returns every violation (one per byte position).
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
                let fmu = Fmu::of(api, p, false)?;
                let mut d = ptr::null_mut();
                let mark = fmu.log.len();
                let st = fmu.deserialize(&b, &mut d);
                if st == ERROR && d.is_null() {
                    return fmu.expect_rejected(st, mark, "fmi2DeSerializeFMUstate", &[]);
                }
                if st != OK || d.is_null() {
                    return Err(format!("fmi2DeSerializeFMUstate returned {st} and state {d:?}"));
                }
                let set = fmu.set_state(d);
                fmu.free_state(&mut d);
                fmu.ok(set, "fmi2SetFMUstate of an accepted state")?;
                let mark = fmu.log.len();
                let st = fmu.step(steps as f64 * 0.01, 0.01);
                if st != OK {
                    fmu.expect_rejected(st, mark, "fmi2DoStep", &[]).map_err(|e| format!("after restoring it: {e}"))?;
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
    let caps = p.caps.as_ref().unwrap_or_else(|| panic!("{name}: the description has no <CoSimulation>"));
    assert!(
        caps.can_get_and_set_fmu_state && caps.can_serialize_fmu_state && !caps.can_run_asynchronuously,
        "{name}: the driver needs canGetAndSetFMUstate, canSerializeFMUstate and no asynchronous steps"
    );
    warm_up(api, p);
    let strategy = proptest::collection::vec((any::<u16>(), any::<u64>(), any::<u64>(), any::<u64>()), len);
    let total = Mutex::new(Coverage::default());
    let mut runner = TestRunner::new(proptest_config(cases));
    // FMI_HARDENING_COUNT_FAILURES: run every case (no shrinking) and count
    // the failing ones, to measure how quickly a planted bug is caught.
    if std::env::var_os("FMI_HARDENING_COUNT_FAILURES").is_some() {
        let (mut failed, mut first) = (0u32, None);
        for i in 0..runner.config().cases {
            let ops = proptest::strategy::ValueTree::current(
                &proptest::strategy::Strategy::new_tree(&strategy, &mut runner).unwrap(),
            );
            match run_sequence(api, p, mix, &ops) {
                Ok(cov) => total.lock().unwrap().merge(&cov),
                Err(e) => {
                    failed += 1;
                    first.get_or_insert((i, e));
                }
            }
        }
        let cases = runner.config().cases;
        if let Some((i, e)) = first {
            panic!("{name}: {failed} of {cases} cases failed; the first (case {i}): {e}");
        }
        eprintln!("{name}: 0 of {cases} cases failed");
    }
    let result = runner.run(&strategy, |ops| {
        let cov = run_sequence(api, p, mix, &ops).map_err(TestCaseError::fail)?;
        total.lock().unwrap().merge(&cov);
        Ok(())
    });
    match result {
        Ok(()) => {
            let total = total.lock().unwrap();
            eprintln!("{}", total.report(name));
            total.assert_meaningful(mix);
        }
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
