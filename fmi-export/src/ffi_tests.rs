//! In-process calls of the exported C functions of the test model.

use crate::test_model::__fmi2_exports::*;
use crate::types::*;
use crate::FmuModel;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::Mutex;

/// Messages the logger received, per test (the environment pointer points here).
pub struct Log(pub Mutex<Vec<(i32, String)>>);

/// The test logger. Defining a C-variadic function needs unstable Rust, so
/// this takes the one vararg the export layer passes (the message for "%s")
/// as a fixed argument; on the x86-64 and AArch64 Linux ABIs a pointer vararg
/// is passed exactly like that.
unsafe extern "C" fn logger_fixed(env: fmi2ComponentEnvironment, _name: fmi2String, status: fmi2Status, _cat: fmi2String, fmt: fmi2String, msg: *const c_char) {
    let log = unsafe { &*(env as *const Log) };
    let fmt = unsafe { CStr::from_ptr(fmt) }.to_string_lossy();
    assert_eq!(fmt, "%s", "messages must go through %s");
    let msg = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.0.lock().unwrap().push((status, msg));
}

pub fn test_logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see logger_fixed.
    Some(unsafe { std::mem::transmute::<Fixed, unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>(logger_fixed) })
}

pub struct Harness {
    pub log: Box<Log>,
    pub functions: Box<fmi2CallbackFunctions>,
    pub c: fmi2Component,
}

impl Harness {
    pub fn new() -> Self {
        let log = Box::new(Log(Mutex::new(Vec::new())));
        let functions = Box::new(fmi2CallbackFunctions {
            logger: test_logger(),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut _,
        });
        let guid = CString::new(crate::test_model::Decay::info().guid.clone()).unwrap();
        let c = unsafe { fmi2Instantiate(c"inst".as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), ptr::null(), &*functions, 0, 0) };
        assert!(!c.is_null());
        Harness { log, functions, c }
    }
    pub fn messages(&self) -> Vec<String> {
        self.log.0.lock().unwrap().iter().map(|(_, m)| m.clone()).collect()
    }
    pub fn last(&self) -> String {
        self.messages().last().cloned().unwrap_or_default()
    }
    pub fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2EnterInitializationMode(self.c), 0);
            assert_eq!(fmi2ExitInitializationMode(self.c), 0);
        }
    }
    pub fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, 0, "{}", self.last());
        v
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn smoke_step_matches_exact_solution() {
    let h = Harness::new();
    h.init();
    unsafe {
        assert_eq!(fmi2DoStep(h.c, 0.0, 0.5, 1), 0);
    }
    assert!((h.get(3) - 2.0 * (-0.5f64).exp()).abs() < 1e-15);
}
