//! The C types of the FMI 3.0 API (fmi3PlatformTypes.h, fmi3FunctionTypes.h).
//!
//! `fmi3Boolean` is C `bool`: it is taken as `u8` here, so a foreign byte
//! other than 0 or 1 is read as true instead of being undefined behaviour.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C `bool` (one byte); see the module documentation.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const c_char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C `bool`, like [`fmi3Boolean`].
pub type fmi3Clock = u8;

pub const FMI3_TRUE: fmi3Boolean = 1;
pub const FMI3_FALSE: fmi3Boolean = 0;

/// fmi3Status as the C API passes it (an enum, i.e. an int). Its values are
/// those of fmi2Status without fmi2Pending, so the core's [`crate::core::status::Status`] is
/// used; [`crate::core::status::Status::Pending`] never reaches an FMI 3.0 caller.
pub type fmi3Status = c_int;

/// fmi3DependencyKind (an int in the ABI).
pub type fmi3DependencyKind = c_int;
/// fmi3IntervalQualifier (an int in the ABI).
pub type fmi3IntervalQualifier = c_int;

/// fmi3LogMessageCallback: not variadic, unlike fmi2CallbackLogger.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// fmi3IntermediateUpdateCallback (never called: providesIntermediateUpdate is false).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// fmi3ClockUpdateCallback (Scheduled Execution, not offered).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// fmi3LockPreemptionCallback (Scheduled Execution, not offered).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// fmi3UnlockPreemptionCallback (Scheduled Execution, not offered).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// Whether a C bool byte is true.
#[inline]
pub fn is_true(b: fmi3Boolean) -> bool {
    b != FMI3_FALSE
}

#[inline]
pub fn to_c_bool(b: bool) -> fmi3Boolean {
    if b {
        FMI3_TRUE
    } else {
        FMI3_FALSE
    }
}
