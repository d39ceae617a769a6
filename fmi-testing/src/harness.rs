//! Straight-line tests of an FMU's FMI 2.0 co-simulation interface,
//! shared by every FMU crate's tests/fmi_*.rs: [`Fmu`] (one instance with
//! its logger, freed on drop), [`Sim`] (stepping with recorded outputs),
//! the lifecycle of the memory test, FMU-state round trips, the sweeps of
//! extreme values and edited saved states, bad input by call, and threads.
//!
//! The machinery itself lives in modules of one job each, re-exported here
//! for the tests: the C interface ([`crate::fmi2`]), the master's log
//! ([`crate::log`]), the counting allocator ([`crate::memory`]), the
//! description and the value generation ([`crate::profile`]), the
//! serialized state ([`crate::serial`]) and the random call sequences
//! ([`crate::driver`], [`crate::me_driver`], [`crate::fmi3_driver`]).

// Test code: FMU states and components are opaque handles passed straight
// to the FMU's C functions (never dereferenced here).
#![allow(clippy::missing_safety_doc, clippy::not_unsafe_ptr_arg_deref)]

pub use crate::description::{Causality, CoSimulationCaps, Description, Initial, VarType, Variability};
pub use crate::driver::{random_call_sequences, run_sequence, warm_up, Driver, Mix, RefMeta};
pub use crate::fmi2::*;
pub use crate::log::{callbacks, mentions, test_logger, Log, LogEntry};
pub use crate::memory::{counting_installed, cycles_from_env, rss_bytes, thread_live, CountingAlloc};
use crate::memory::{run_cycle, Cycle};
use crate::profile::WILD_REALS;
pub use crate::profile::{
    bits, boolean_quality, good_value, integer_quality, real_quality, value_bits, MeFacts, Profile, Values, VarInfo,
    HUGE_STEP,
};
pub use crate::reference::{
    effective_initial, settable, Expect, Function, Policy, Quality, RefState, VarFacts, ALL_STATES, CO_SIMULATION,
};
use crate::runner::proptest_config;
pub use crate::serial::{fnv1a64, SavedVariable, SerialLayout, SerialMeta, SERIAL_MAGIC};
use proptest::prelude::any;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::ffi::CStr;
use std::ptr;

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
// Straight-line runs: threads and memory
// ===========================================================================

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

/// The co-simulation [`Cycle`] of one instance: good inputs of run `i`,
/// steps of 10 ms.
struct CsCycle<'a> {
    fmu: Fmu,
    p: &'a Profile,
    i: usize,
    inputs: Vec<&'a VarInfo>,
    t: f64,
}

impl CsCycle<'_> {
    fn set_inputs(&self, k: usize) -> Result<(), String> {
        let vrs: Vec<u32> = self.inputs.iter().map(|v| v.vr).collect();
        let vals: Vec<f64> = self.inputs.iter().map(|v| good_value(v, self.i, k)).collect();
        self.fmu.ok(self.fmu.set_reals(&vrs, &vals), "fmi2SetReal")
    }
}

impl Cycle for CsCycle<'_> {
    fn illegal_call(&mut self) -> Result<(), String> {
        let fmu = &self.fmu;
        fmu.ok(fmu.set_debug_logging(true, &[c"logAll"]), "fmi2SetDebugLogging")?;
        let mark = fmu.log.len();
        let st = fmu.step(0.0, 0.01);
        fmu.expect_rejected(st, mark, "fmi2DoStep", &[])
            .map_err(|e| format!("fmi2DoStep before initialization: {e}"))?;
        fmu.ok(fmu.reset(), "fmi2Reset")
    }
    fn initialize(&mut self) -> Result<(), String> {
        let fmu = &self.fmu;
        fmu.ok(fmu.setup(0.0, Some(10.0)), "fmi2SetupExperiment")?;
        self.set_inputs(0)?;
        fmu.ok(fmu.enter(), "fmi2EnterInitializationMode")?;
        fmu.ok(fmu.exit(), "fmi2ExitInitializationMode")?;
        self.t = 0.0;
        Ok(())
    }
    fn step(&mut self, k: usize) -> Result<(), String> {
        self.set_inputs(k)?;
        self.fmu.ok(self.fmu.step(self.t, 0.01), "fmi2DoStep")?;
        self.t += 0.01;
        let outputs = self.p.outputs();
        let mut out = vec![0.0; outputs.len()];
        self.fmu.ok(self.fmu.get_reals(&outputs, &mut out), "fmi2GetReal")
    }
    fn state_round_trip(&mut self) -> Result<(), String> {
        let fmu = &self.fmu;
        let mut s = ptr::null_mut();
        fmu.ok(fmu.get_state(&mut s), "fmi2GetFMUstate")?;
        let bytes = fmu.serialize(s)?;
        let mut d = ptr::null_mut();
        fmu.ok(fmu.deserialize(&bytes, &mut d), "fmi2DeSerializeFMUstate")?;
        fmu.ok(fmu.set_state(d), "fmi2SetFMUstate")?;
        fmu.ok(fmu.get_state(&mut d), "fmi2GetFMUstate (overwrite)")?;
        fmu.ok(fmu.free_state(&mut s), "fmi2FreeFMUstate")?;
        fmu.ok(fmu.free_state(&mut d), "fmi2FreeFMUstate")
    }
    fn reject_and_reset(&mut self) -> Result<(), String> {
        let fmu = &self.fmu;
        if let Some(v) = self.inputs.first() {
            let mark = fmu.log.len();
            let st = fmu.set_reals(&[v.vr], &[f64::NAN]);
            fmu.expect_rejected(st, mark, "fmi2SetReal", &[&v.name])
                .map_err(|e| format!("fmi2SetReal({} = NaN): {e}", v.name))?;
        }
        fmu.ok(fmu.reset(), "fmi2Reset")
    }
    fn terminate(&mut self) -> Result<(), String> {
        self.fmu.ok(self.fmu.terminate(), "fmi2Terminate")
    }
}

/// One instantiate/initialize/10 steps/free cycle through the co-simulation
/// C API, variant `i % 4` of [`run_cycle`].
pub fn lifecycle(api: &Fmi2Api, p: &Profile, i: usize) -> Result<(), String> {
    let fmu = Fmu::of(api, p, i % 4 == 3)?;
    let inputs = p.vars.iter().filter(|v| v.causality == Causality::Input && v.ty == VarType::Real).collect();
    run_cycle(&mut CsCycle { fmu, p, i, inputs, t: 0.0 }, i, 10)
}

/// The memory test of one FMU's co-simulation interface: `cycles`
/// [`lifecycle`]s (see [`crate::memory::memory_test`]).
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
    crate::memory::memory_test(&p.model, max_rss_growth, |i| lifecycle(api, p, i))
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

/// A bad-input case of [`expect_rejection`]: the values set, the call that
/// must refuse them, the names its message must give (one of).
pub type Rejection<'a> = (&'a [(&'a str, f64)], RejectedBy, &'a [&'a str]);

/// [`expect_rejection`] for every case; panics listing every case that went
/// otherwise (not only the first).
pub fn expect_rejections(api: &Fmi2Api, p: &Profile, cases: &[Rejection]) {
    let failures: Vec<String> =
        cases.iter().filter_map(|(values, by, names)| expect_rejection(api, p, values, *by, names).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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
