//! The master's fmi2CallbackLogger as the core's [`LogSink`].

use crate::core::logging::{LogSink, Logger};
use crate::core::status::Status;
use crate::fmi2::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2String};
use std::ffi::CStr;

/// fmi2CallbackLogger with its environment.
struct Fmi2Sink {
    callback: unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
    environment: fmi2ComponentEnvironment,
}

// SAFETY: the environment pointer is opaque to us and only handed back to the
// master's own callback; the master decides where instances live.
unsafe impl Send for Fmi2Sink {}

impl LogSink for Fmi2Sink {
    fn emit(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr) {
        // The message goes through "%s" so a '%' in it is never a format directive.
        // SAFETY: the master gave us this callback; all strings are valid
        // NUL-terminated C strings that outlive the call.
        unsafe {
            (self.callback)(
                self.environment,
                instance_name.as_ptr(),
                status.to_c(),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// The logger of an FMI 2.0 instance: the callbacks' logger (NULL: nothing is logged).
pub fn logger(functions: &fmi2CallbackFunctions, logging_on: bool) -> Logger {
    let callback: fmi2CallbackLogger = functions.logger;
    let sink = callback.map(|callback| {
        Box::new(Fmi2Sink { callback, environment: functions.component_environment }) as Box<dyn LogSink>
    });
    Logger::new(sink, logging_on)
}
