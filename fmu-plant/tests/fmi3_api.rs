//! AuvDepthPlant through its FMI 3.0 symbols (the same binary's fmi3*
//! functions): Model Exchange against the FMI 2.0 Model Exchange calls of
//! the same binary, bit for bit along a forward-Euler integration driven
//! from here; the ME call sequence; refusals naming the variable or call.

use fmi_export::fmi2::types::fmi2Component;
use fmi_export::fmi3::types::*;
use fmi_export::FmuModel;
use fmi_testing::log::{callbacks, fmi3_log_message, Log};
use fmu_plant::__fmi2_exports as fmi2;
use fmu_plant::__fmi3_exports::*;
use fmu_plant::AuvDepthPlant;
use std::ffi::CString;
use std::ptr;

const OK: fmi3Status = 0;
const ERROR: fmi3Status = 3;
const NX: usize = 7;

fn vr(name: &str) -> u32 {
    AuvDepthPlant::info().by_name(name).unwrap_or_else(|| panic!("no variable {name}")).value_reference
}

fn token() -> CString {
    CString::new(AuvDepthPlant::info().guid.clone()).unwrap()
}

struct Me3 {
    log: Box<Log>,
    c: fmi3Instance,
}

impl Me3 {
    fn new() -> Self {
        let log: Box<Log> = Box::new(Log::fmi3());
        let c = unsafe {
            fmi3InstantiateModelExchange(
                c"me3".as_ptr(),
                token().as_ptr(),
                ptr::null(),
                FMI3_FALSE,
                FMI3_FALSE,
                log.environment(),
                Some(fmi3_log_message),
            )
        };
        assert!(!c.is_null(), "{:?}", log.entries());
        Me3 { log, c }
    }
    /// An instance in Continuous-Time Mode at t = 0.
    fn continuous() -> Self {
        let m = Self::new();
        unsafe {
            m.ok(fmi3EnterInitializationMode(m.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0));
            m.ok(fmi3ExitInitializationMode(m.c));
            m.ok(fmi3EnterContinuousTimeMode(m.c));
        }
        m
    }
    fn last(&self) -> String {
        self.log.last()
    }
    #[track_caller]
    fn ok(&self, s: fmi3Status) {
        assert_eq!(s, OK, "{:?}", self.log.entries());
    }
}

impl Drop for Me3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

/// An FMI 2.0 Model Exchange instance of the same binary.
struct Me2 {
    _log: Box<Log>,
    _functions: Box<fmi_export::fmi2::types::fmi2CallbackFunctions>,
    c: fmi2Component,
}

impl Me2 {
    fn new() -> Self {
        let log = Box::<Log>::default();
        let functions = Box::new(callbacks(&log));
        let c = unsafe { fmi2::fmi2Instantiate(c"me2".as_ptr(), 0, token().as_ptr(), ptr::null(), &*functions, 0, 0) };
        assert!(!c.is_null());
        Me2 { _log: log, _functions: functions, c }
    }
}

impl Drop for Me2 {
    fn drop(&mut self) {
        unsafe { fmi2::fmi2FreeInstance(self.c) };
    }
}

#[test]
fn model_exchange_equals_the_fmi2_calls_bit_for_bit_along_an_euler_run() {
    let m3 = Me3::new();
    let m2 = Me2::new();
    let delta = [vr("delta_e")];
    unsafe {
        m3.ok(fmi3EnterInitializationMode(m3.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0));
        m3.ok(fmi3ExitInitializationMode(m3.c));
        assert_eq!(fmi2::fmi2SetupExperiment(m2.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2::fmi2EnterInitializationMode(m2.c), OK);
        assert_eq!(fmi2::fmi2ExitInitializationMode(m2.c), OK);
        // Event Mode after initialization: one event iteration, nothing to do.
        let (mut need, mut term, mut nom, mut val, mut def, mut next) = (9u8, 9u8, 9u8, 9u8, 9u8, -1.0);
        m3.ok(fmi3UpdateDiscreteStates(m3.c, &mut need, &mut term, &mut nom, &mut val, &mut def, &mut next));
        assert_eq!((need, term, nom, val, def), (0, 0, 0, 0, 0));
        let mut info = fmi_export::fmi2::types::fmi2EventInfo::default();
        assert_eq!(fmi2::fmi2NewDiscreteStates(m2.c, &mut info), OK);
        m3.ok(fmi3EnterContinuousTimeMode(m3.c));
        assert_eq!(fmi2::fmi2EnterContinuousTimeMode(m2.c), OK);

        let (mut n, mut nz) = (0usize, 9usize);
        m3.ok(fmi3GetNumberOfContinuousStates(m3.c, &mut n));
        m3.ok(fmi3GetNumberOfEventIndicators(m3.c, &mut nz));
        assert_eq!((n, nz), (NX, 0));
        let (mut nom3, mut nom2) = ([0.0; NX], [0.0; NX]);
        m3.ok(fmi3GetNominalsOfContinuousStates(m3.c, nom3.as_mut_ptr(), NX));
        assert_eq!(fmi2::fmi2GetNominalsOfContinuousStates(m2.c, nom2.as_mut_ptr(), NX), OK);
        assert_eq!(nom3, nom2);

        let (mut x3, mut x2) = ([0.0; NX], [0.0; NX]);
        m3.ok(fmi3GetContinuousStates(m3.c, x3.as_mut_ptr(), NX));
        assert_eq!(fmi2::fmi2GetContinuousStates(m2.c, x2.as_mut_ptr(), NX), OK);
        assert_eq!(x3, x2);
        assert!(x3[0] > 0.0, "v(0) > 0");
        let h = 1e-3;
        let (mut dx3, mut dx2) = ([0.0; NX], [0.0; NX]);
        let mut moved = 0.0f64;
        for k in 0..5000 {
            let t = k as f64 * h;
            let u = 0.1 * (t * 0.7).sin();
            m3.ok(fmi3SetTime(m3.c, t));
            m3.ok(fmi3SetFloat64(m3.c, delta.as_ptr(), 1, [u].as_ptr(), 1));
            m3.ok(fmi3SetContinuousStates(m3.c, x3.as_ptr(), NX));
            m3.ok(fmi3GetContinuousStateDerivatives(m3.c, dx3.as_mut_ptr(), NX));
            assert_eq!(fmi2::fmi2SetTime(m2.c, t), OK);
            assert_eq!(fmi2::fmi2SetReal(m2.c, delta.as_ptr(), 1, [u].as_ptr()), OK);
            assert_eq!(fmi2::fmi2SetContinuousStates(m2.c, x2.as_ptr(), NX), OK);
            assert_eq!(fmi2::fmi2GetDerivatives(m2.c, dx2.as_mut_ptr(), NX), OK);
            for i in 0..NX {
                assert_eq!(dx3[i].to_bits(), dx2[i].to_bits(), "der {i} at step {k}");
                x3[i] += h * dx3[i];
                x2[i] += h * dx2[i];
            }
            let (mut enter, mut stop) = (9u8, 9u8);
            m3.ok(fmi3CompletedIntegratorStep(m3.c, FMI3_TRUE, &mut enter, &mut stop));
            assert_eq!((enter, stop), (0, 0));
            moved = moved.max((x3[4] - x2[4]).abs());
        }
        assert_eq!(moved, 0.0);
        // The outputs follow the states set (y_e is state 4), and time is readable.
        let mut y = [0.0; 2];
        m3.ok(fmi3SetContinuousStates(m3.c, x3.as_ptr(), NX));
        m3.ok(fmi3GetFloat64(m3.c, [vr("y_e"), 0].as_ptr(), 2, y.as_mut_ptr(), 2));
        assert_eq!(y[0], x3[4]);
        assert!(y[0].abs() > 1e-3, "the run must move the depth, y_e = {}", y[0]);
        assert_eq!(y[1], 4999.0 * h, "time (value reference 0) is the last fmi3SetTime");
        m3.ok(fmi3EnterEventMode(m3.c));
        m3.ok(fmi3Terminate(m3.c));
    }
}

#[test]
fn model_exchange_refusals_name_the_call_and_the_argument() {
    let m = Me3::new();
    unsafe {
        let mut x = [0.0; NX];
        assert_eq!(fmi3SetContinuousStates(m.c, x.as_ptr(), NX), ERROR);
        assert!(
            m.last().contains("fmi3SetContinuousStates") && m.last().contains("illegal call sequence"),
            "{}",
            m.last()
        );
        let m = Me3::new();
        m.ok(fmi3EnterInitializationMode(m.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0));
        m.ok(fmi3ExitInitializationMode(m.c));
        let (mut step_event, mut a, mut b, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(fmi3DoStep(m.c, 0.0, 0.01, 1, &mut step_event, &mut a, &mut b, &mut last), ERROR);
        assert!(m.last().contains("fmi3DoStep") && m.last().contains("illegal call sequence"), "{}", m.last());
        let m = Me3::new();
        m.ok(fmi3EnterInitializationMode(m.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0));
        m.ok(fmi3ExitInitializationMode(m.c));
        m.ok(fmi3EnterContinuousTimeMode(m.c));
        m.ok(fmi3GetContinuousStates(m.c, x.as_mut_ptr(), NX));
        assert_eq!(fmi3GetContinuousStates(m.c, x.as_mut_ptr(), 3), ERROR);
        assert!(m.last().contains("nx = 3") && m.last().contains("has 7"), "{}", m.last());
        let m = Me3::continuous();
        m.ok(fmi3GetContinuousStates(m.c, x.as_mut_ptr(), NX));
        x[2] = f64::NAN;
        assert_eq!(fmi3SetContinuousStates(m.c, x.as_ptr(), NX), ERROR);
        assert!(m.last().contains("x[2] = NaN"), "{}", m.last());
        // v = 0: eq. (1) divides by v.
        let m = Me3::continuous();
        m.ok(fmi3GetContinuousStates(m.c, x.as_mut_ptr(), NX));
        x[0] = 0.0;
        m.ok(fmi3SetContinuousStates(m.c, x.as_ptr(), NX));
        let mut dx = [0.0; NX];
        assert_eq!(fmi3GetContinuousStateDerivatives(m.c, dx.as_mut_ptr(), NX), ERROR);
        assert!(m.last().starts_with("fmi3GetContinuousStateDerivatives"), "{}", m.last());
        assert!(!m.last().contains("fmi2"), "{}", m.last());
    }
}

#[test]
fn co_simulation_rejects_nan_naming_the_input_and_keeps_the_old_value() {
    let log: Box<Log> = Box::new(Log::fmi3());
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"cs3".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            log.environment(),
            Some(fmi3_log_message),
            None,
        )
    };
    assert!(!c.is_null());
    let d = [vr("delta_e")];
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 10.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        assert_eq!(fmi3SetFloat64(c, d.as_ptr(), 1, [0.01].as_ptr(), 1), OK);
        assert_eq!(fmi3SetFloat64(c, d.as_ptr(), 1, [f64::NAN].as_ptr(), 1), ERROR);
        let msg = log.last();
        assert!(msg.contains("fmi3SetFloat64") && msg.contains("'delta_e'") && msg.contains("kept 0.01"), "{msg}");
        // The instance (now in the error state) still shows the kept value.
        let mut d2 = [0.0];
        assert_eq!(fmi3GetFloat64(c, d.as_ptr(), 1, d2.as_mut_ptr(), 1), OK);
        assert_eq!(d2[0], 0.01);
        fmi3FreeInstance(c);
    }
}
