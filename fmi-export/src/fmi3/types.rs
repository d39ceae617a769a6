//! The C types of the FMI 3.0 API (fmi3PlatformTypes.h, fmi3FunctionTypes.h).
//!
//! `fmi3Boolean` is C `bool`: it is taken as `u8` here, so a foreign byte
//! other than 0 or 1 is read as true instead of being undefined behaviour.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_int, c_void};

/// The instance handle every call takes: a pointer to the layer's instance, checked before use.
pub type fmi3Instance = *mut c_void;
/// The master's opaque pointer, passed back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// A saved FMU state handle (fmi3GetFMUState): a pointer to the layer's snapshot.
pub type fmi3FMUState = *mut c_void;
/// A variable's value reference.
pub type fmi3ValueReference = u32;
/// A Float32 value.
pub type fmi3Float32 = f32;
/// A Float64 value (FMI 2.0's Real).
pub type fmi3Float64 = f64;
/// An Int8 value.
pub type fmi3Int8 = i8;
/// A UInt8 value.
pub type fmi3UInt8 = u8;
/// An Int16 value.
pub type fmi3Int16 = i16;
/// A UInt16 value.
pub type fmi3UInt16 = u16;
/// An Int32 value (FMI 2.0's Integer).
pub type fmi3Int32 = i32;
/// A UInt32 value.
pub type fmi3UInt32 = u32;
/// An Int64 value.
pub type fmi3Int64 = i64;
/// A UInt64 value.
pub type fmi3UInt64 = u64;
/// C `bool` (one byte); see the module documentation.
pub type fmi3Boolean = u8;
/// A character of a C string.
pub type fmi3Char = c_char;
/// A NUL-terminated C string, owned by whoever passed it.
pub type fmi3String = *const c_char;
/// A byte of a Binary value or a serialized FMU state.
pub type fmi3Byte = u8;
/// A Binary value: a pointer to bytes whose length is passed beside it.
pub type fmi3Binary = *const fmi3Byte;
/// C `bool`, like [`fmi3Boolean`].
pub type fmi3Clock = u8;

/// The fmi3Boolean the FMU writes for true.
pub const FMI3_TRUE: fmi3Boolean = 1;
/// The fmi3Boolean for false.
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

/// The C bool byte for `b`: 1 or 0.
#[inline]
pub fn to_c_bool(b: bool) -> fmi3Boolean {
    if b {
        FMI3_TRUE
    } else {
        FMI3_FALSE
    }
}
