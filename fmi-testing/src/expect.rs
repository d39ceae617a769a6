//! What a call must answer, in either version (the status codes of FMI 2.0
//! and FMI 3.0 are the same numbers), and the one judge of an answer and the
//! messages the call logged ([`judge`]), used by every driver.

use crate::log::{mentions, LogEntry};

const OK: i32 = 0;
/// The lowest status of a message a legal FMI 2.0 call may not log.
pub const WARNING: i32 = 1;
const DISCARD: i32 = 2;
/// The lowest status of a message a legal FMI 3.0 call may not log.
pub const ERROR: i32 = 3;
const FATAL: i32 = 4;

/// How a value relates to a variable's declared range and its profile's good range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quality {
    /// Every later call must still succeed.
    Good,
    /// Admissible (the set must succeed), but the model may fail later in
    /// fmi2ExitInitializationMode or fmi2DoStep (its own rules across
    /// variables and its numerics, which a description cannot state).
    Wild,
    /// Not admissible (non-finite, outside [min, max], not an item of the
    /// enumeration): the set must return fmi2Error.
    Bad,
}

/// What a call must return.
#[derive(Debug, Clone, PartialEq)]
pub enum Expect {
    Ok,
    /// fmi2Discard (a status kind that is not available).
    Discard,
    /// fmi2Error, with a logged error message that names the function and,
    /// if `names` is not empty, at least one of them as a word (the
    /// offending variable, or an unknown value reference).
    Error {
        names: Vec<String>,
    },
    /// Either fmi2OK or fmi2Error: only where the model's own numerics or
    /// cross-variable rules decide (values a profile calls wild, accepted
    /// model bytes of unknown meaning). On fmi2Error the message must name
    /// the function and, if `names` is not empty, one of them.
    OkOrError {
        names: Vec<String>,
        why: &'static str,
    },
}

impl Expect {
    pub fn error() -> Expect {
        Expect::Error { names: Vec::new() }
    }
    pub fn error_naming(names: impl IntoIterator<Item = String>) -> Expect {
        Expect::Error { names: names.into_iter().collect() }
    }
    pub fn allows(&self, status: i32) -> bool {
        match self {
            Expect::Ok => status == OK,
            Expect::Discard => status == DISCARD,
            Expect::Error { .. } => status == ERROR,
            Expect::OkOrError { .. } => status == OK || status == ERROR,
        }
    }
}

/// What is wrong with the answer `got` of a call of `function` (also named
/// `alias` in messages, if given) that logged `new`, against `exp`: a status
/// outside the FMI's, one `exp` does not allow, an Error without a logged
/// error message naming the function and (if `exp` names any) one of the
/// names as words, or an OK that logged a message of status `quiet_below`
/// or above (FMI 2.0 drivers: Warning; FMI 3.0: Error, because the layer
/// logs a model's request to stop at Discard while fmi3DoStep answers OK).
/// None: fine.
pub fn judge(
    exp: &Expect,
    got: i32,
    new: &[LogEntry],
    function: &str,
    alias: Option<&str>,
    quiet_below: i32,
) -> Option<String> {
    if !(OK..=FATAL).contains(&got) {
        return Some(format!("returned {got}, which is not a status"));
    }
    if !exp.allows(got) {
        return Some(format!("returned {got}; the reference expects {exp:?}"));
    }
    let names: &[String] = match exp {
        Expect::Error { names } | Expect::OkOrError { names, .. } => names,
        _ => &[],
    };
    match got {
        ERROR => {
            let named = |e: &LogEntry| {
                e.status == ERROR
                    && (mentions(&e.message, function) || alias.is_some_and(|a| mentions(&e.message, a)))
                    && (names.is_empty() || names.iter().any(|n| mentions(&e.message, n)))
            };
            (!new.iter().any(named))
                .then(|| format!("no error message naming {function} and one of {names:?}: {new:?}"))
        }
        OK => new.iter().find(|e| e.status >= quiet_below).map(|e| format!("OK, but it logged {e:?}")),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(status: i32, message: &str) -> LogEntry {
        LogEntry { status, category: "logStatusError".into(), message: message.into() }
    }

    #[test]
    fn an_answer_is_judged_by_status_and_message() {
        let nan = [entry(ERROR, "fmi3SetFloat64: 'v' = NaN")];
        assert_eq!(judge(&Expect::error_naming(["v".to_string()]), ERROR, &nan, "fmi3SetFloat64", None, WARNING), None);
        assert!(judge(&Expect::error_naming(["w".to_string()]), ERROR, &nan, "fmi3SetFloat64", None, WARNING).is_some());
        assert!(judge(&Expect::error(), ERROR, &nan, "fmi3SetFloat", None, WARNING).is_some());
        assert_eq!(judge(&Expect::error(), ERROR, &nan, "fmi3GetFloat64", Some("fmi3SetFloat64"), WARNING), None);
        assert!(judge(&Expect::Ok, ERROR, &nan, "fmi3SetFloat64", None, WARNING).unwrap().contains("expects Ok"));
        assert!(judge(&Expect::Ok, OK, &[entry(WARNING, "w")], "f", None, WARNING).unwrap().contains("logged"));
        assert_eq!(judge(&Expect::Ok, OK, &[entry(OK, "fine")], "f", None, WARNING), None);
        assert_eq!(judge(&Expect::Ok, OK, &[entry(DISCARD, "stop")], "f", None, ERROR), None);
        assert!(judge(&Expect::Ok, 7, &[], "f", None, WARNING).unwrap().contains("not a status"));
        let either = Expect::OkOrError { names: vec![], why: "states unknown" };
        assert_eq!(
            (judge(&either, OK, &[], "f", None, WARNING), judge(&either, DISCARD, &[], "f", None, WARNING).is_some()),
            (None, true)
        );
    }
}
