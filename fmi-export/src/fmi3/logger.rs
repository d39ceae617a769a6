//! The master's fmi3LogMessageCallback as the core's [`LogSink`].

use crate::core::logging::{LogSink, Logger};
use crate::core::status::Status;
use crate::fmi3::types::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status, fmi3String};
use std::ffi::CStr;

/// fmi3LogMessageCallback (not variadic) with its environment.
struct Fmi3Sink {
    callback: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    environment: fmi3InstanceEnvironment,
}

// SAFETY: the environment pointer is opaque to us and only handed back to the
// master's own callback; the master decides where instances live.
unsafe impl Send for Fmi3Sink {}

impl LogSink for Fmi3Sink {
    fn emit(&self, _instance_name: &CStr, status: Status, category: &CStr, message: &CStr) {
        // SAFETY: the master gave us this callback; the strings are valid
        // NUL-terminated C strings that outlive the call.
        unsafe { (self.callback)(self.environment, status.to_c(), category.as_ptr(), message.as_ptr()) };
    }
}

/// The logger of an FMI 3.0 instance (`callback` may be NULL: then nothing is logged).
pub fn logger(callback: fmi3LogMessageCallback, environment: fmi3InstanceEnvironment, logging_on: bool) -> Logger {
    let sink = callback.map(|callback| Box::new(Fmi3Sink { callback, environment }) as Box<dyn LogSink>);
    Logger::new(sink, logging_on)
}
