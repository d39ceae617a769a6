//! What the layer's C API tests share: the test model (the crate's own
//! `src/test_model.rs`, with its exported fmi2*/fmi3* symbols) and a
//! recording fmi2CallbackLogger.
#![allow(dead_code)]

pub use fmi_export::*;

#[path = "../../src/test_model.rs"]
pub mod test_model;

use fmi_export::fmi2::types::*;
use std::ffi::{c_char, CStr};
use std::sync::Mutex;

/// One message the logger received.
#[derive(Debug, Clone)]
pub struct Entry {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// Messages the logger received, per instance (the environment pointer points here).
pub struct Log(pub Mutex<Vec<Entry>>);

/// The test logger. Defining a C-variadic function needs unstable Rust, so
/// this takes the one vararg the export layer passes (the message for "%s")
/// as a fixed argument; on the x86-64 and AArch64 Linux ABIs a pointer vararg
/// is passed exactly like that.
unsafe extern "C" fn logger_fixed(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    cat: fmi2String,
    fmt: fmi2String,
    msg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let fmt = unsafe { CStr::from_ptr(fmt) }.to_string_lossy();
    assert_eq!(fmt, "%s", "messages must go through %s");
    let category = unsafe { CStr::from_ptr(cat) }.to_string_lossy().into_owned();
    let message = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.0.lock().unwrap().push(Entry { status, category, message });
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
