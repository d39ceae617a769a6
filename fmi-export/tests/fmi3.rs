//! The FMI 3.0 API of the test model, through the real `extern "C"` symbols
//! `export_fmu!(Decay)` generates, with a recording fmi3LogMessageCallback;
//! and the FMI 3.0 modelDescription.xml parsed back into the typed model
//! (and once with the `xml` crate, independent of serde).

mod common;

use common::test_model::__fmi2_exports as fmi2;
use common::test_model::__fmi3_exports::*;
use common::test_model::Decay;
use fmi_export::fmi3::types::*;
use fmi_export::FmuModel;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::Mutex;

const VR_A: u32 = 0;
const VR_X0: u32 = 1;
const VR_U: u32 = 2;
const VR_X: u32 = 3;
const VR_Y: u32 = 4;
const VR_N: u32 = 6;
const VR_FLAG: u32 = 7;
const VR_MODE: u32 = 8;
/// Decay uses 0..=8, so `time` gets 9.
const VR_TIME: u32 = 9;

const OK: fmi3Status = 0;
const DISCARD: fmi3Status = 2;
const ERROR: fmi3Status = 3;
const FATAL: fmi3Status = 4;

type Log = Mutex<Vec<(fmi3Status, String, String)>>;

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, s(category), s(message)));
}

fn token() -> CString {
    CString::new(Decay::info().guid.clone()).unwrap()
}

struct H {
    log: Box<Log>,
    c: fmi3Instance,
}

impl H {
    fn instantiate_cs(name: Option<&CStr>, token: Option<&CStr>, event_mode_used: bool) -> Self {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.map_or(ptr::null(), CStr::as_ptr),
                token.map_or(ptr::null(), CStr::as_ptr),
                ptr::null(),
                FMI3_FALSE,
                FMI3_FALSE,
                to_c_bool(event_mode_used),
                FMI3_FALSE,
                ptr::null(),
                0,
                &*log as *const Log as *mut _,
                Some(record),
                None,
            )
        };
        H { log, c }
    }
    #[track_caller]
    fn new() -> Self {
        let h = Self::instantiate_cs(Some(c"inst"), Some(&token()), false);
        assert!(!h.c.is_null(), "{:?}", h.messages());
        h
    }
    #[track_caller]
    fn ready() -> Self {
        let h = Self::new();
        h.ok(unsafe { fmi3EnterInitializationMode(h.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) });
        h.ok(unsafe { fmi3ExitInitializationMode(h.c) });
        h
    }
    fn messages(&self) -> Vec<String> {
        self.log.lock().unwrap().iter().map(|e| e.2.clone()).collect()
    }
    #[track_caller]
    fn ok(&self, status: fmi3Status) {
        assert_eq!(status, OK, "log: {:?}", self.messages());
    }
    /// `status` is `wanted` and the last message contains every needle and no FMI 2.0 name.
    #[track_caller]
    fn expect(&self, status: fmi3Status, wanted: fmi3Status, needles: &[&str]) {
        let log = std::mem::take(&mut *self.log.lock().unwrap());
        assert_eq!(status, wanted, "log: {log:?}");
        let (s, _, last) = log.last().cloned().expect("nothing logged");
        assert_eq!(s, wanted, "{last}");
        for n in needles {
            assert!(last.contains(n), "{last:?} lacks {n:?}");
        }
        assert!(!last.contains("fmi2"), "an FMI 2.0 name in an FMI 3.0 message: {last:?}");
    }
    fn set_f64(&self, vrs: &[u32], v: &[f64]) -> fmi3Status {
        unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get_f64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        (s, out)
    }
    /// fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime).
    fn step(&self, t: f64, h: f64) -> (fmi3Status, bool, bool, bool, f64) {
        let (mut e, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe { fmi3DoStep(self.c, t, h, FMI3_TRUE, &mut e, &mut term, &mut early, &mut last) };
        (s, is_true(e), is_true(term), is_true(early), last)
    }
}

impl Drop for H {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

#[test]
fn version_is_3_0() {
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str().unwrap(), "3.0");
}

#[test]
fn instantiate_refuses_a_wrong_token_a_missing_name_event_mode_and_model_exchange() {
    let h = H::instantiate_cs(Some(c"inst"), Some(c"{not-the-token}"), false);
    assert!(h.c.is_null());
    let m = h.messages().join("\n");
    assert!(
        m.contains("instantiationToken") && m.contains("{not-the-token}") && m.contains(&Decay::info().guid),
        "{m}"
    );
    assert!(H::instantiate_cs(Some(c"inst"), None, false).c.is_null());
    let h = H::instantiate_cs(None, Some(&token()), false);
    assert!(h.c.is_null() && h.messages()[0].contains("instanceName"), "{:?}", h.messages());
    assert!(H::instantiate_cs(Some(c""), Some(&token()), false).c.is_null());
    let h = H::instantiate_cs(Some(c"inst"), Some(&token()), true);
    assert!(h.c.is_null() && h.messages()[0].contains("eventModeUsed"), "{:?}", h.messages());
    // Decay has no Model Exchange.
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let c = unsafe {
        fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            FMI3_FALSE,
            FMI3_FALSE,
            &*log as *const Log as *mut _,
            Some(record),
        )
    };
    assert!(c.is_null());
    assert!(log.lock().unwrap()[0].2.contains("co-simulation FMU only"));
    // A NULL logMessage is allowed (nothing is logged), as in the Reference FMUs.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"quiet".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            FMI3_FALSE,
            FMI3_FALSE,
            FMI3_FALSE,
            FMI3_TRUE,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    assert_eq!(
        unsafe { fmi3DoStep(c, 0.0, 1.0, 0, ptr::null_mut(), ptr::null_mut(), ptr::null_mut(), ptr::null_mut()) },
        ERROR
    );
    unsafe { fmi3FreeInstance(c) };
}

#[test]
fn call_sequence_errors_name_the_fmi3_function_and_state() {
    let h = H::new();
    let (s, ..) = h.step(0.0, 0.1);
    h.expect(s, ERROR, &["fmi3DoStep", "illegal call sequence", "Instantiated"]);
    let h = H::new();
    h.expect(
        unsafe { fmi3ExitInitializationMode(h.c) },
        ERROR,
        &["fmi3ExitInitializationMode", "illegal call sequence"],
    );
    let h = H::ready();
    h.expect(unsafe { fmi3EnterStepMode(h.c) }, ERROR, &["fmi3EnterStepMode", "illegal call sequence", "StepMode"]);
    let h = H::ready();
    h.expect(unsafe { fmi3EnterEventMode(h.c) }, ERROR, &["fmi3EnterEventMode", "illegal call sequence"]);
    let h = H::ready();
    h.expect(unsafe { fmi3EnterContinuousTimeMode(h.c) }, ERROR, &["fmi3EnterContinuousTimeMode"]);
    let h = H::ready();
    h.ok(unsafe { fmi3Terminate(h.c) });
    let (s, ..) = h.step(0.0, 0.1);
    h.expect(s, ERROR, &["fmi3DoStep", "Terminated"]);
    // Values stay readable after termination; Reset returns to Instantiated.
    let h = H::ready();
    h.ok(unsafe { fmi3Terminate(h.c) });
    assert_eq!(h.get_f64(&[VR_X]), (OK, vec![2.0]));
    h.ok(unsafe { fmi3Reset(h.c) });
    let (s, ..) = h.step(0.0, 0.1);
    h.expect(s, ERROR, &["Instantiated"]);
    // An FMI 2.0 instance is not an FMI 3.0 one, and the reverse.
    let h = H::ready();
    assert_eq!(unsafe { fmi2::fmi2Terminate(h.c) }, ERROR);
    assert_eq!(unsafe { fmi3Terminate(ptr::null_mut()) }, ERROR);
}

#[test]
fn non_finite_values_and_wrong_types_are_rejected_naming_the_variable() {
    let h = H::ready();
    h.expect(h.set_f64(&[VR_U], &[f64::NAN]), ERROR, &["fmi3SetFloat64", "'u'", "NaN", "finite"]);
    let h = H::ready();
    h.expect(h.set_f64(&[VR_U], &[f64::INFINITY]), ERROR, &["'u'", "inf"]);
    let h = H::new();
    h.expect(h.set_f64(&[VR_A], &[-1.0]), ERROR, &["'a'", "outside its range"]);
    let h = H::ready();
    let mut k = [0i32];
    let s = unsafe { fmi3GetInt32(h.c, [VR_X].as_ptr(), 1, k.as_mut_ptr(), 1) };
    h.expect(s, ERROR, &["fmi3GetInt32", "'x'", "is Float64, not Int32"]);
    let h = H::ready();
    let s = unsafe { fmi3GetInt32(h.c, [VR_MODE].as_ptr(), 1, k.as_mut_ptr(), 1) };
    h.expect(s, ERROR, &["'mode'", "Enumeration", "fmi3GetInt64"]);
    let h = H::ready();
    let mut f = [0f32];
    let s = unsafe { fmi3GetFloat32(h.c, [VR_Y].as_ptr(), 1, f.as_mut_ptr(), 1) };
    h.expect(s, ERROR, &["fmi3GetFloat32", "'y'", "is Float64, not Float32"]);
    let h = H::ready();
    let s = unsafe { fmi3SetString(h.c, [VR_FLAG].as_ptr(), 1, [c"x".as_ptr()].as_ptr(), 1) };
    h.expect(s, ERROR, &["fmi3SetString", "'flag'", "Boolean, not String"]);
    let h = H::ready();
    let (s, _) = h.get_f64(&[77]);
    h.expect(s, ERROR, &["unknown value reference 77"]);
    let h = H::ready();
    let mut two = [0.0; 2];
    let s = unsafe { fmi3GetFloat64(h.c, [VR_X].as_ptr(), 1, two.as_mut_ptr(), 2) };
    h.expect(s, ERROR, &["nValues = 2", "nValueReferences = 1"]);
    let h = H::ready();
    let s = unsafe { fmi3GetFloat64(h.c, ptr::null(), 1, two.as_mut_ptr(), 1) };
    h.expect(s, ERROR, &["valueReferences", "NULL"]);
}

#[test]
fn integers_enumerations_and_booleans_go_through_their_fmi3_types() {
    let h = H::new();
    h.ok(unsafe { fmi3SetInt32(h.c, [VR_N].as_ptr(), 1, [42].as_ptr(), 1) });
    h.ok(unsafe { fmi3SetInt64(h.c, [VR_MODE].as_ptr(), 1, [3i64].as_ptr(), 1) });
    let s = unsafe { fmi3SetInt64(h.c, [VR_MODE].as_ptr(), 1, [2i64].as_ptr(), 1) };
    h.expect(s, ERROR, &["fmi3SetInt64", "'mode'", "not one of the items of Mode"]);
    let h = H::new();
    let s = unsafe { fmi3SetInt64(h.c, [VR_MODE].as_ptr(), 1, [1i64 << 40].as_ptr(), 1) };
    h.expect(s, ERROR, &["'mode'", "1099511627776"]);
    let h = H::new();
    h.ok(unsafe { fmi3SetInt32(h.c, [VR_N].as_ptr(), 1, [42].as_ptr(), 1) });
    h.ok(unsafe { fmi3SetInt64(h.c, [VR_MODE].as_ptr(), 1, [3i64].as_ptr(), 1) });
    h.ok(unsafe { fmi3SetBoolean(h.c, [VR_FLAG].as_ptr(), 1, [FMI3_FALSE].as_ptr(), 1) });
    h.ok(unsafe { fmi3EnterInitializationMode(h.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) });
    let (mut n, mut mode, mut flag) = ([0i32], [0i64], [7u8]);
    h.ok(unsafe { fmi3GetInt32(h.c, [VR_N].as_ptr(), 1, n.as_mut_ptr(), 1) });
    h.ok(unsafe { fmi3GetInt64(h.c, [VR_MODE].as_ptr(), 1, mode.as_mut_ptr(), 1) });
    h.ok(unsafe { fmi3GetBoolean(h.c, [VR_FLAG].as_ptr(), 1, flag.as_mut_ptr(), 1) });
    assert_eq!((n[0], mode[0], flag[0]), (42, 3, FMI3_FALSE));
}

#[test]
fn do_step_equals_fmi2_bit_for_bit_and_reports_its_outputs_and_time() {
    let h = H::ready();
    let guid = token();
    let fns = fmi_export::fmi2::types::fmi2CallbackFunctions {
        logger: common::test_logger(),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    };
    let c2 = unsafe { fmi2::fmi2Instantiate(c"two".as_ptr(), 1, guid.as_ptr(), ptr::null(), &fns, 0, 0) };
    assert!(!c2.is_null());
    unsafe {
        assert_eq!(fmi2::fmi2SetupExperiment(c2, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2::fmi2EnterInitializationMode(c2), OK);
        assert_eq!(fmi2::fmi2ExitInitializationMode(c2), OK);
    }
    let mut t = 0.0;
    for k in 0..50 {
        let u = (k as f64 * 0.3).sin();
        h.ok(h.set_f64(&[VR_U], &[u]));
        let (s, event, term, early, last) = h.step(t, 0.01);
        h.ok(s);
        assert!(!event && !term && !early);
        assert_eq!(last, t + 0.01);
        let mut y2 = [0.0; 2];
        unsafe {
            assert_eq!(fmi2::fmi2SetReal(c2, [VR_U].as_ptr(), 1, [u].as_ptr()), OK);
            assert_eq!(fmi2::fmi2DoStep(c2, t, 0.01, 1), OK);
            assert_eq!(fmi2::fmi2GetReal(c2, [VR_Y, VR_U].as_ptr(), 2, y2.as_mut_ptr()), OK);
        }
        t += 0.01;
        let (s, y3) = h.get_f64(&[VR_Y, VR_U, VR_TIME]);
        h.ok(s);
        assert_eq!(y3[0].to_bits(), y2[0].to_bits(), "y at step {k}");
        assert_eq!(y3[1].to_bits(), y2[1].to_bits(), "u at step {k}");
        assert_eq!(y3[2], t, "time");
    }
    unsafe { fmi2::fmi2FreeInstance(c2) };
    h.expect(h.set_f64(&[VR_TIME], &[1.0]), ERROR, &["cannot set 'time'", "computed by the FMU"]);
}

#[test]
fn a_panic_becomes_fatal_and_only_free_remains() {
    let h = H::new();
    h.ok(unsafe { fmi3SetBoolean(h.c, [VR_FLAG].as_ptr(), 1, [FMI3_TRUE].as_ptr(), 1) });
    h.ok(unsafe { fmi3EnterInitializationMode(h.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) });
    h.ok(unsafe { fmi3ExitInitializationMode(h.c) });
    let (s, ..) = h.step(0.0, 0.1);
    h.expect(s, FATAL, &["fmi3DoStep", "panic", "deliberate"]);
    assert_eq!(unsafe { fmi3Reset(h.c) }, ERROR);
}

#[test]
fn fmu_state_round_trips_in_memory_and_serialized() {
    let h = H::ready();
    h.ok(h.set_f64(&[VR_U], &[0.5]));
    h.ok(h.step(0.0, 0.5).0);
    let mut state: fmi3FMUState = ptr::null_mut();
    h.ok(unsafe { fmi3GetFMUState(h.c, &mut state) });
    h.ok(h.set_f64(&[VR_U], &[-3.0]));
    h.ok(h.step(0.5, 0.5).0);
    let (_, after_first) = h.get_f64(&[VR_X, VR_TIME]);
    // Back to t = 0.5 with u = 0.5: the same step gives another result than with u = -3.
    h.ok(unsafe { fmi3SetFMUState(h.c, state) });
    assert_eq!(h.get_f64(&[VR_U, VR_TIME]).1, vec![0.5, 0.5]);
    h.ok(h.set_f64(&[VR_U], &[-3.0]));
    h.ok(h.step(0.5, 0.5).0);
    assert_eq!(h.get_f64(&[VR_X, VR_TIME]).1, after_first, "restored state repeats the step bit for bit");
    // Serialized, and loaded into another instance.
    let mut size = 0usize;
    h.ok(unsafe { fmi3SerializedFMUStateSize(h.c, state, &mut size) });
    let mut bytes = vec![0u8; size];
    h.ok(unsafe { fmi3SerializeFMUState(h.c, state, bytes.as_mut_ptr(), size) });
    let other = H::new();
    let mut loaded: fmi3FMUState = ptr::null_mut();
    other.ok(unsafe { fmi3DeserializeFMUState(other.c, bytes.as_ptr(), size, &mut loaded) });
    other.ok(unsafe { fmi3SetFMUState(other.c, loaded) });
    other.ok(other.set_f64(&[VR_U], &[-3.0]));
    other.ok(other.step(0.5, 0.5).0);
    assert_eq!(other.get_f64(&[VR_X, VR_TIME]).1, after_first);
    // A corrupted buffer is refused with a reason.
    bytes[size / 2] ^= 0xff;
    let mut bad: fmi3FMUState = ptr::null_mut();
    let s = unsafe { fmi3DeserializeFMUState(other.c, bytes.as_ptr(), size, &mut bad) };
    other.expect(s, ERROR, &["fmi3DeserializeFMUState", "rejected"]);
    assert!(bad.is_null());
    other.ok(unsafe { fmi3FreeFMUState(other.c, &mut loaded) });
    assert!(loaded.is_null());
    h.ok(unsafe { fmi3FreeFMUState(h.c, &mut state) });
}

#[test]
fn unsupported_functions_return_an_error_saying_why() {
    let h = H::ready();
    let s = unsafe {
        fmi3GetDirectionalDerivative(h.c, ptr::null(), 0, ptr::null(), 0, ptr::null(), 0, ptr::null_mut(), 0)
    };
    h.expect(s, ERROR, &["fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false"]);
    let h = H::ready();
    h.expect(unsafe { fmi3EnterConfigurationMode(h.c) }, ERROR, &["structural parameters"]);
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let c = unsafe {
        fmi3InstantiateScheduledExecution(
            c"s".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            0,
            0,
            &*log as *const Log as *mut _,
            Some(record),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null() && log.lock().unwrap()[0].2.contains("Scheduled Execution"));
}

// ---------------------------------------------------------------------------
// The FMI 3.0 modelDescription.xml, parsed back.
// ---------------------------------------------------------------------------

/// The table's dependency names as ascending value references.
fn value_references(table: &[fmi_export::Variable<Decay>], names: Option<&[&str]>) -> Option<Vec<u32>> {
    let mut refs: Vec<u32> =
        names.unwrap().iter().map(|n| table.iter().find(|x| x.name == *n).unwrap().value_reference).collect();
    refs.sort_unstable();
    Some(refs)
}

#[test]
fn model_description_parses_back_to_the_table() {
    use fmi_export::core::variables::{Access, Causality};
    use model_description::fmi3 as md;
    let xml = fmi_export::fmi3::describe::xml::<Decay>();
    assert!(!xml.contains("fmi2"), "FMI 2.0 names in the FMI 3.0 description");
    let d = md::FmiModelDescription::from_xml(&xml).expect("the written description parses");
    assert_eq!(d.fmi_version, "3.0");
    assert_eq!(d.instantiation_token, Decay::info().guid);
    assert_eq!(d.model_name, Decay::MODEL_NAME);
    assert_eq!(d.description.as_deref(), Some(Decay::DESCRIPTION));
    assert!(d.model_exchange.is_none(), "Decay is co-simulation only");
    let cs = d.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "Decay");
    assert_eq!((cs.has_event_mode, cs.can_serialize_fmu_state), (Some(false), Some(true)));
    assert_eq!(cs.fixed_internal_step_size, None, "Decay steps itself");
    let units: Vec<&str> = d.unit_definitions.as_ref().unwrap().units.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(units, ["1", "s", "m", "m/s", "1/s"], "the units the table names and s, in catalogue order");
    let [md::TypeDefinition::EnumerationType(mode)] = d.type_definitions.as_ref().unwrap().types.as_slice() else {
        panic!("{:?}", d.type_definitions)
    };
    let items: Vec<(&str, i64)> = mode.items.iter().map(|i| (i.name.as_str(), i.value)).collect();
    assert_eq!((mode.name.as_str(), items), ("Mode", vec![("slow", 1), ("fast", 3)]));
    let cats: Vec<&str> = d.log_categories.as_ref().unwrap().categories.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(cats, fmi_export::core::logging::CATEGORIES.iter().map(|c| c.0).collect::<Vec<_>>());
    let (e, want) = (d.default_experiment.as_ref().unwrap(), Decay::default_experiment());
    assert_eq!(
        (e.start_time, e.stop_time, e.step_size),
        (Some(want.start_time), Some(want.stop_time), Some(want.step_size))
    );

    // Every variable of the table once, in table order after the added time,
    // with its type, attributes and start.
    let vars = &d.model_variables.variables;
    let defaults = Decay::default();
    let table = Decay::info().variables();
    let md::Variable::Float64(time) = &vars[0] else { panic!("{:?}", vars[0]) };
    assert_eq!((time.name.as_str(), time.value_reference), ("time", VR_TIME));
    assert_eq!((time.causality, time.unit.as_deref()), (Some(md::Causality::Independent), Some("s")));
    assert_eq!(vars.len(), table.len() + 1);
    for (v, el) in table.iter().zip(&vars[1..]) {
        assert_eq!((el.name(), el.value_reference()), (v.name, v.value_reference));
        assert_eq!(el.description(), Some(v.description), "{}", v.name);
        // The data model's enums and the table's have the same variant names.
        let names = |x: &dyn std::fmt::Debug| format!("{x:?}");
        assert_eq!(names(&el.causality().unwrap()), names(&v.causality), "{}", v.name);
        assert_eq!(names(&el.variability().unwrap()), names(&v.variability), "{}", v.name);
        assert_eq!(el.initial().map(|i| names(&i)), v.initial.map(|i| names(&i)), "{}", v.name);
        let start = v.has_start();
        match (&v.access, v.enumeration, el) {
            (Access::Integer { get, .. }, Some(e), md::Variable::Enumeration(x)) => {
                assert_eq!(x.declared_type, e.name);
                assert_eq!(x.start, start.then(|| get(&defaults).into()), "{}", v.name);
            }
            (Access::Real { get, .. }, None, md::Variable::Float64(x)) => {
                assert_eq!((x.unit.as_deref(), x.display_unit.as_deref()), (v.unit, v.display_unit), "{}", v.name);
                assert_eq!((x.min, x.max), (v.min, v.max), "{}", v.name);
                assert_eq!(x.start.map(f64::to_bits), start.then(|| get(&defaults).to_bits()), "{}", v.name);
                assert_eq!(x.derivative, None, "Decay has no derivatives");
            }
            (Access::Integer { get, .. }, None, md::Variable::Int32(x)) => {
                assert_eq!(x.start, start.then(|| get(&defaults)), "{}", v.name);
                assert_eq!((x.min, x.max), (Some(1), Some(100)));
            }
            (Access::Boolean { get, .. }, None, md::Variable::Boolean(x)) => {
                assert_eq!(x.start, start.then(|| get(&defaults)), "{}", v.name);
            }
            _ => panic!("{} is written as {el:?}", v.name),
        }
    }
    // ModelStructure: outputs and initial unknowns by value reference, with
    // the dependencies' value references, each `dependent`.
    let ms = &d.model_structure;
    let entries = |list: &[md::Unknown]| -> Vec<(u32, Option<Vec<u32>>)> {
        for u in list {
            let n = u.dependencies.as_ref().map_or(0, Vec::len);
            assert_eq!(u.dependencies_kind, Some(vec![md::DependencyKind::Dependent; n]), "{u:?}");
        }
        list.iter().map(|u| (u.value_reference, u.dependencies.clone())).collect()
    };
    let outputs = table.iter().filter(|v| v.causality == Causality::Output);
    let expected: Vec<_> = outputs.map(|v| (v.value_reference, value_references(table, v.depends_on))).collect();
    assert_eq!(entries(&ms.outputs), expected);
    assert_eq!(entries(&ms.outputs), [(VR_X, Some(vec![])), (VR_Y, Some(vec![VR_U]))]);
    let initial = table.iter().filter(|v| v.is_initial_unknown());
    let expected: Vec<_> =
        initial.map(|v| (v.value_reference, value_references(table, v.initial_depends_on))).collect();
    assert_eq!(entries(&ms.initial_unknowns), expected);
    assert_eq!(entries(&ms.initial_unknowns), [(VR_X, Some(vec![VR_X0])), (VR_Y, Some(vec![VR_X0, 5]))]);
    assert!(ms.continuous_state_derivatives.is_empty() && ms.event_indicators.is_empty());
}

/// An element's start tag: nesting depth (0 for the root), name, attributes.
type StartTag = (usize, String, Vec<(String, String)>);

/// The start tags of `xml`, read by the `xml` crate's parser (not the serde
/// model), which fails on malformed XML.
fn start_tags(xml: &str) -> Vec<StartTag> {
    use xml::reader::{EventReader, XmlEvent};
    let (mut tags, mut depth) = (Vec::new(), 0);
    for event in EventReader::from_str(xml) {
        match event.expect("well-formed XML") {
            XmlEvent::StartElement { name, attributes, .. } => {
                let attributes = attributes.into_iter().map(|a| (a.name.local_name, a.value)).collect();
                tags.push((depth, name.local_name, attributes));
                depth += 1;
            }
            XmlEvent::EndElement { .. } => depth -= 1,
            _ => {}
        }
    }
    tags
}

#[test]
fn another_parser_reads_the_escaped_description_in_schema_order() {
    // Decay's table with XML's special characters in a description and the token.
    let tricky = "x < 1 & \"y\" > 'z'\tend";
    let mut table = Decay::variable_table();
    table[0].description = tricky;
    let xml = fmi_export::fmi3::describe::model_description::<Decay>(&table, "{a&b<c>\"d\"}").to_xml().unwrap();
    let tags = start_tags(&xml);
    let attr = |tag: &StartTag, name: &str| tag.2.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone());
    assert_eq!(tags[0].1, "fmiModelDescription");
    assert_eq!(attr(&tags[0], "instantiationToken").as_deref(), Some("{a&b<c>\"d\"}"));
    let a = tags.iter().find(|t| attr(t, "name").as_deref() == Some("a")).unwrap();
    assert_eq!((a.1.as_str(), attr(a, "description").as_deref()), ("Float64", Some(tricky)));
    // The root's children in the XSD's order.
    let children: Vec<&str> = tags.iter().filter(|t| t.0 == 1).map(|t| t.1.as_str()).collect();
    assert_eq!(
        children,
        [
            "CoSimulation",
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );
    assert!(tags.iter().any(|t| t.1 == "EnumerationType") && tags.iter().any(|t| t.1 == "Output"));
}

#[test]
fn setting_debug_logging_accepts_known_categories_only() {
    let h = H::new();
    let cats = [c"logEvents".as_ptr()];
    h.ok(unsafe { fmi3SetDebugLogging(h.c, FMI3_TRUE, 1, cats.as_ptr()) });
    let bad = [c"logNothing".as_ptr()];
    h.expect(
        unsafe { fmi3SetDebugLogging(h.c, FMI3_TRUE, 1, bad.as_ptr()) },
        ERROR,
        &["fmi3SetDebugLogging", "logNothing"],
    );
    let _ = DISCARD;
}

#[test]
fn documentation_names_the_fmi3_interfaces_token_and_folder() {
    let page = fmi_export::fmi3::describe::documentation_html::<Decay>();
    assert!(page.contains("FMI 3.0 Co-Simulation, instantiationToken"), "{page}");
    assert!(page.contains(&Decay::info().guid) && page.contains("binaries/x86_64-linux/Decay.so"));
    assert!(!page.contains("binaries/linux64"), "the FMI 2.0 paragraph is replaced");
}
