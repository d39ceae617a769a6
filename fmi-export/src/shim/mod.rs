//! What the two C front-ends' shims share: the header check of a handle,
//! C arrays as slices, panic messages, NULL arguments, and the FMU-state
//! calls (get, set, free, serialize), written once for both APIs.

use crate::core::instance::{model_tag, CallResult, Instance};
use crate::core::model::FmuModel;
use crate::core::snapshot::{Snapshot, SNAPSHOT_MAGIC};
use crate::core::status::Status;
use std::ffi::c_void;
use std::ptr;

pub mod fmu_state;

/// Whether the object behind `p` starts with `magic` and `tag` (the first
/// two fields of the `#[repr(C)]` Instance and Snapshot).
///
/// # Safety
/// `p` must be non-NULL and point to at least 16 readable, 8-byte aligned bytes.
pub(crate) unsafe fn header_matches(p: *const c_void, magic: u64, tag: u64) -> bool {
    let words = p as *const u64;
    // SAFETY: per the contract.
    unsafe { ptr::read(words) == magic && ptr::read(words.add(1)) == tag }
}

pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// A slice from a C array, or an error naming the argument when it is NULL
/// while `n > 0`.
///
/// # Safety
/// When not NULL, `p` must point to `n` valid elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// As [`slice`], for writing.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

pub(crate) fn null_argument<M: FmuModel>(inst: &mut Instance<M>, function: &str, arg: &str) -> CallResult {
    Err(inst.fail(Status::Error, &format!("{function}: argument '{arg}' is NULL")))
}

/// Borrow a snapshot handed back by the master, checking its tag.
///
/// # Safety
/// `state` must be NULL or an FMU state returned by this FMU and not freed.
pub(crate) unsafe fn snapshot_ptr<M: FmuModel>(
    inst: &mut Instance<M>,
    f: &str,
    state: *mut c_void,
) -> CallResult<*mut Snapshot<M>> {
    if state.is_null() {
        return Err(inst.fail(Status::Error, &format!("{f}: {} is NULL", inst.names().fmu_state)));
    }
    let snapshot = state as *mut Snapshot<M>;
    // SAFETY: per the contract; the header is read before any reference is made.
    if !unsafe { header_matches(state, SNAPSHOT_MAGIC, model_tag::<M>()) } {
        return Err(inst.fail(Status::Error, &format!("{f}: not an FMU state of {}", M::MODEL_IDENTIFIER)));
    }
    Ok(snapshot)
}

/// # Safety
/// As [`snapshot_ptr`].
pub(crate) unsafe fn snapshot_ref<'a, M: FmuModel>(
    inst: &mut Instance<M>,
    f: &str,
    state: *mut c_void,
) -> CallResult<&'a Snapshot<M>> {
    Ok(unsafe { &*snapshot_ptr(inst, f, state)? })
}
