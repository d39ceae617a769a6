//! Log categories, the switches of SetDebugLogging and where messages go.
//! The core composes messages and decides which go out; the master's
//! callback is the front-end's ([`LogSink`]), so the core knows no C logger.

use crate::core::status::Status;
use std::ffi::{CStr, CString};

/// The LogCategories every FMU declares (name, description).
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Call sequence: instantiation, initialization, termination, reset"),
    ("logStatusWarning", "Calls that return a warning"),
    ("logStatusDiscard", "Calls that return discard"),
    ("logStatusError", "Calls that return an error (always logged)"),
    ("logStatusFatal", "Calls that return a fatal error (always logged)"),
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

/// The master's logger callback, as a front-end wraps it: one message of an
/// instance, with its status and category, as C strings.
pub trait LogSink: Send {
    /// Deliver one message of the instance `instance_name` to the master,
    /// with its status and its category (`logEvents`, `logStatusWarning`,
    /// `logStatusDiscard`, `logStatusError`, `logStatusFatal`).
    fn emit(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr);
}

/// The master's sink (if it gave one) and the categories switched on by
/// SetDebugLogging.
pub struct Logger {
    sink: Option<Box<dyn LogSink>>,
    /// Bit i set: CATEGORIES[i] enabled.
    enabled: u32,
}

const ALL_CATEGORIES: u32 = (1 << CATEGORIES.len()) - 1;

impl Logger {
    /// Messages go to `sink` (`None`: nothing is logged); `logging_on`
    /// switches every category on.
    pub fn new(sink: Option<Box<dyn LogSink>>, logging_on: bool) -> Self {
        Logger { sink, enabled: if logging_on { ALL_CATEGORIES } else { 0 } }
    }

    /// A logger that drops everything (tests, and instances without callbacks).
    pub fn silent() -> Self {
        Logger { sink: None, enabled: 0 }
    }

    /// SetDebugLogging (FMI 2.0 section 2.1.5, FMI 3.0 section 2.3.1): with no categories `on`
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
    pub fn log(&self, instance_name: &CStr, status: Status, message: &str) {
        if !self.would_log(status) {
            return;
        }
        let Some(sink) = &self.sink else { return };
        let category = CString::new(category_for(status)).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        sink.emit(instance_name, status, &category, &message);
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
