//! The outcome of a call, as both C APIs rank it.

use std::os::raw::c_int;

/// A call's status, ordered by severity so that `max` escalates. The values
/// are those of fmi2Status and fmi3Status (FMI 3.0 has no `Pending`, which
/// only fmi2GetStatus reports).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// The call succeeded.
    Ok = 0,
    /// The call succeeded, but something is doubtful (logged).
    Warning = 1,
    /// The call failed without harm (e.g. a step ended early because the model
    /// asked to stop); the instance goes on.
    Discard = 2,
    /// The call failed; the instance can then only be read, reset, set to a
    /// saved FMU state or freed.
    Error = 3,
    /// The instance is unusable; only freeing it is allowed.
    Fatal = 4,
    /// FMI 2.0 only: an asynchronous step is still running (never: steps are
    /// synchronous).
    Pending = 5,
}

impl Status {
    /// The status as the C APIs pass it (fmi2Status and fmi3Status are ints
    /// with these values).
    pub fn to_c(self) -> c_int {
        self as c_int
    }
}

/// A call's outcome: `Err` carries the status to return after escalation.
pub type CallResult<T = ()> = Result<T, Status>;
