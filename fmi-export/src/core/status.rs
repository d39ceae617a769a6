//! The outcome of a call, as both C APIs rank it.

use std::os::raw::c_int;

/// A call's status, ordered by severity so that `max` escalates. The values
/// are those of fmi2Status and fmi3Status (FMI 3.0 has no `Pending`, which
/// only fmi2GetStatus reports).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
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
