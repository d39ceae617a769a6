//! Log categories and the master's logger callback.

use crate::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, Status};
use std::ffi::CString;

/// The LogCategories every FMU declares (name, description).
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Call sequence: instantiation, initialization, termination, reset"),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logStatusDiscard", "Calls that return fmi2Discard"),
    ("logStatusError", "Calls that return fmi2Error (always logged)"),
    ("logStatusFatal", "Calls that return fmi2Fatal (always logged)"),
    ("logAll", "Everything above"),
];

fn category_for(status: Status) -> &'static str {
    match status {
        Status::Ok | Status::Pending => "logEvents",
        Status::Warning => "logStatusWarning",
        Status::Discard => "logStatusDiscard",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

/// The logger callback with its environment and the categories switched on
/// by fmi2SetDebugLogging.
#[derive(Clone, Copy)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    /// The FMI 3.0 callback of an instance made by fmi3Instantiate*; when
    /// set, messages go there, with FMI 2.0 names translated
    /// ([`crate::fmi3::translate`]).
    fmi3: crate::fmi3::types::fmi3LogMessageCallback,
    environment: fmi2ComponentEnvironment,
    /// Bit i set: CATEGORIES[i] enabled.
    enabled: u32,
}

const ALL_CATEGORIES: u32 = (1 << CATEGORIES.len()) - 1;

// SAFETY: the environment pointer is opaque to us and only handed back to the
// master's own callback; the master decides where instances live.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(functions: &fmi2CallbackFunctions, logging_on: bool) -> Self {
        Logger {
            callback: functions.logger,
            fmi3: None,
            environment: functions.component_environment,
            enabled: if logging_on { ALL_CATEGORIES } else { 0 },
        }
    }

    /// The logger of an FMI 3.0 instance (`callback` may be NULL: then nothing is logged).
    pub fn fmi3(
        callback: crate::fmi3::types::fmi3LogMessageCallback,
        environment: fmi2ComponentEnvironment,
        logging_on: bool,
    ) -> Self {
        Logger { callback: None, fmi3: callback, environment, enabled: if logging_on { ALL_CATEGORIES } else { 0 } }
    }

    /// A logger that drops everything (tests, and instances without callbacks).
    pub fn silent() -> Self {
        Logger { callback: None, fmi3: None, environment: std::ptr::null_mut(), enabled: 0 }
    }

    /// fmi2SetDebugLogging (FMI 2.0 section 2.1.5): with no categories `on`
    /// switches all of them; `on` with categories outputs only those;
    /// off with categories switches those off. An unknown name is an error.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        let mut mask = 0u32;
        for name in categories {
            match CATEGORIES.iter().position(|(c, _)| c == name) {
                // logAll stands for every category.
                Some(_) if name == "logAll" => mask |= ALL_CATEGORIES,
                Some(i) => mask |= 1 << i,
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|(c, _)| *c).collect();
                    return Err(format!("unknown log category '{name}' (known: {})", known.join(", ")));
                }
            }
        }
        if categories.is_empty() {
            self.enabled = if on { ALL_CATEGORIES } else { 0 };
        } else if on {
            self.enabled = mask;
        } else {
            self.enabled &= !mask;
        }
        Ok(())
    }

    fn enabled(&self, category: &str) -> bool {
        let bit = |name: &str| CATEGORIES.iter().position(|(c, _)| *c == name).map(|i| self.enabled & (1 << i) != 0);
        bit(category).unwrap_or(false)
    }

    /// Whether a message of this status would reach the master.
    pub fn would_log(&self, status: Status) -> bool {
        matches!(status, Status::Error | Status::Fatal) || self.enabled(category_for(status))
    }

    /// Send a message. Errors and fatal errors always go out, so the master
    /// can tell the user why a call failed; the rest only when enabled.
    pub fn log(&self, instance_name: &CString, status: Status, message: &str) {
        if !self.would_log(status) {
            return;
        }
        let category = CString::new(category_for(status)).unwrap_or_default();
        if let Some(callback) = self.fmi3 {
            let message = CString::new(crate::fmi3::translate(message).replace('\0', " ")).unwrap_or_default();
            // SAFETY: the master gave us this callback; the strings are valid
            // NUL-terminated C strings that outlive the call.
            unsafe { callback(self.environment, status.to_c(), category.as_ptr(), message.as_ptr()) };
            return;
        }
        let Some(callback) = self.callback else { return };
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // The message goes through "%s" so a '%' in it is never a format directive.
        let format = c"%s";
        // SAFETY: the master gave us this callback; all strings are valid
        // NUL-terminated C strings that outlive the call.
        unsafe {
            callback(
                self.environment,
                instance_name.as_ptr(),
                status.to_c(),
                category.as_ptr(),
                format.as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_always_logged_events_only_when_enabled() {
        let mut l = Logger::silent();
        assert!(l.would_log(Status::Error));
        assert!(!l.would_log(Status::Ok));
        l.set_debug_logging(true, &[]).unwrap();
        assert!(l.would_log(Status::Ok));
        l.set_debug_logging(false, &["logEvents".into()]).unwrap();
        assert!(!l.would_log(Status::Ok));
        assert!(l.would_log(Status::Warning), "other categories keep their setting");
        assert!(l.would_log(Status::Fatal));
        l.set_debug_logging(false, &[]).unwrap();
        assert!(!l.would_log(Status::Warning));
    }

    #[test]
    fn categories_switch_individually() {
        let mut l = Logger::silent();
        l.set_debug_logging(true, &["logStatusWarning".into()]).unwrap();
        assert!(l.would_log(Status::Warning));
        assert!(!l.would_log(Status::Ok), "only the named category is switched on");
        l.set_debug_logging(true, &["logAll".into()]).unwrap();
        assert!(l.would_log(Status::Ok));
    }

    #[test]
    fn unknown_category_is_named() {
        let err = Logger::silent().set_debug_logging(true, &["logNothing".into()]).unwrap_err();
        assert!(err.contains("logNothing"), "{err}");
    }
}
