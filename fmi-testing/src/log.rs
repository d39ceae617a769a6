//! The master's log: what an FMU passes to its logger callback, for FMI 2.0
//! (`fmi2CallbackLogger`, through [`callbacks`]) and FMI 3.0
//! (`fmi3LogMessageCallback`: [`fmi3_log_message`]), checked against the
//! callback's contract (declared categories, a status of the FMI, no format
//! directives, no FMI 2.0 name reaching an FMI 3.0 master), and
//! [`mentions`], by which a message is required to name a function or a
//! variable.

use crate::fmi2::*;
use fmi_export::fmi3::types::{fmi3InstanceEnvironment, fmi3Status, fmi3String};
use std::ffi::{c_char, CStr};
use std::sync::Mutex;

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
    /// An FMI 3.0 instance's log: a message naming an FMI 2.0 function
    /// (`fmi2...`) breaks the contract too.
    pub fmi3: bool,
}

impl Log {
    /// A log that requires every message's category to be one of `categories`.
    pub fn declaring(categories: &[String]) -> Log {
        Log { categories: Some(categories.to_vec()), ..Log::default() }
    }
    /// The log of an FMI 3.0 instance (see [`fmi3_log_message`]) that
    /// requires the declared `categories`.
    pub fn fmi3_declaring(categories: &[String]) -> Log {
        Log { fmi3: true, ..Log::declaring(categories) }
    }
    /// The log of an FMI 3.0 instance that accepts any category.
    pub fn fmi3() -> Log {
        Log { fmi3: true, ..Log::default() }
    }
    /// This log as the `instanceEnvironment` of an FMI 3.0 instance.
    pub fn environment(&self) -> fmi3InstanceEnvironment {
        self as *const Log as fmi3InstanceEnvironment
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

    /// Keep one message, with the contract checks both versions share (the
    /// status, the declared category, no FMI 2.0 name in an FMI 3.0 log) and
    /// the `problems` the version's callback found.
    fn record(&self, status: i32, category: String, message: String, mut problems: Vec<String>) {
        if !(OK..=FATAL).contains(&status) {
            problems.push(format!("status {status} is not a status of the FMI"));
        }
        if self.categories.as_ref().is_some_and(|cats| !cats.contains(&category)) {
            problems.push(format!("category {category:?} is not declared in the modelDescription"));
        }
        if self.fmi3 && message.contains("fmi2") {
            problems.push("an FMI 2.0 name in an FMI 3.0 message".into());
        }
        if !problems.is_empty() {
            self.violations.lock().unwrap_or_else(|e| e.into_inner()).push(format!("{problems:?} in {message:?}"));
        }
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).push(LogEntry { status, category, message });
    }
}

/// Whether `token` occurs in `text` as a word (not inside a longer
/// identifier: "v" is not found in "v_0", "fmi2GetReal" not in
/// "fmi2GetRealStatus").
pub fn mentions(text: &str, token: &str) -> bool {
    if token.is_empty() {
        return true;
    }
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    text.match_indices(token).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + token.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

/// The `fmi3LogMessageCallback` of a master whose instance environment is a
/// [`Log`] (see [`Log::environment`]): the FMI 3.0 callback is not variadic.
/// It never panics.
///
/// # Safety
/// `env` is NULL or a [`Log`] that outlives the call; `category` and
/// `message` are NULL or NUL-terminated strings (the callback's contract).
pub unsafe extern "C" fn fmi3_log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: the environment is a Log that outlives the instance.
        let log = unsafe { &*(env as *const Log) };
        let mut problems = Vec::new();
        let mut text = |p: *const c_char, what: &str| {
            if p.is_null() {
                problems.push(format!("{what} is NULL"));
                return String::new();
            }
            // SAFETY: a non-NULL string of the callback's contract.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        };
        let category = text(category, "category");
        let message = text(message, "message");
        log.record(status, category, message, problems);
    });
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
        let category = text(category).unwrap_or_else(|| {
            problems.push("category is NULL".into());
            String::new()
        });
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
        log.record(status, category, message, problems);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_found_whole() {
        assert!(mentions("fmi2SetReal: 'v' = NaN rejected", "v"));
        assert!(!mentions("fmi2SetReal: 'v_0' = NaN", "v"));
        assert!(!mentions("fmi2GetRealStatus: ...", "fmi2GetReal"));
        assert!(mentions("unknown value reference 4294967295", "4294967295"));
        assert!(!mentions("unknown value reference 42", "4"));
    }

    #[test]
    fn the_fmi3_callback_records_and_checks_the_contract() {
        let log = Log::fmi3_declaring(&["logEvents".to_string()]);
        let call = |cat: &std::ffi::CStr, msg: &std::ffi::CStr, status| unsafe {
            fmi3_log_message(log.environment(), status, cat.as_ptr(), msg.as_ptr())
        };
        call(c"logEvents", c"fmi3DoStep: fine", OK);
        assert!(log.violations().is_empty());
        call(c"logOther", c"fmi3DoStep: x", ERROR);
        call(c"logEvents", c"fmi2DoStep: x", ERROR);
        call(c"logEvents", c"x", 9);
        assert_eq!((log.len(), log.violations().len()), (4, 3));
        assert_eq!(log.last_error().as_deref(), Some("fmi2DoStep: x"));
        unsafe { fmi3_log_message(log.environment(), OK, std::ptr::null(), c"m".as_ptr()) };
        assert!(log.violations()[3].contains("category is NULL"));
    }
}
