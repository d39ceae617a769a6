//! The FMU-state calls of both APIs: fmi2GetFMUstate ... fmi2DeSerializeFMUstate
//! and fmi3GetFMUState ... fmi3DeserializeFMUState, each given its name.

use super::{null_argument, slice, slice_mut, snapshot_ptr, snapshot_ref};
use crate::core::instance::{CallResult, Instance};
use crate::core::model::FmuModel;
use crate::core::snapshot::Snapshot;
use crate::core::state_machine::Function;
use crate::core::status::Status;
use std::ffi::c_void;
use std::ptr;

/// fmi?GetFMUState: a new snapshot, or the given one overwritten.
///
/// # Safety
/// `state` must be NULL or point to a state pointer that is NULL or from this FMU.
pub unsafe fn get<M: FmuModel>(inst: &mut Instance<M>, f: &str, name: &str, state: *mut *mut c_void) -> CallResult {
    inst.begin(Function::FmuState, f)?;
    if state.is_null() {
        return null_argument(inst, f, name);
    }
    // A saved state carries outputs that match its inputs.
    inst.refresh_outputs();
    let snapshot = Snapshot::of(inst);
    // SAFETY: per the contract.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snapshot)) as *mut c_void;
        } else {
            *snapshot_ptr(inst, f, *state)? = snapshot;
        }
    }
    Ok(())
}

/// fmi?SetFMUState: a state of the same interface only.
///
/// # Safety
/// `state` must be NULL or a state of this FMU, not freed.
pub unsafe fn set<M: FmuModel>(inst: &mut Instance<M>, f: &str, state: *mut c_void) -> CallResult {
    inst.begin(Function::FmuState, f)?;
    let snapshot = unsafe { snapshot_ref(inst, f, state)? };
    if snapshot.interface != inst.interface() {
        let msg = format!("{f}: a state of a {:?} instance, this is {:?}", snapshot.interface, inst.interface());
        return Err(inst.fail(Status::Error, &msg));
    }
    snapshot.restore_into(inst);
    inst.log_event(f);
    Ok(())
}

/// fmi?FreeFMUState: frees and NULLs the state (NULL is fine).
///
/// # Safety
/// As [`get`]; the state is invalid afterwards.
pub unsafe fn free<M: FmuModel>(inst: &mut Instance<M>, f: &str, state: *mut *mut c_void) -> CallResult {
    inst.begin(Function::FreeFmuState, f)?;
    // SAFETY: per the contract; the snapshot was made by Box::into_raw.
    unsafe {
        if state.is_null() || (*state).is_null() {
            return Ok(());
        }
        drop(Box::from_raw(snapshot_ptr(inst, f, *state)?));
        *state = ptr::null_mut();
    }
    Ok(())
}

/// fmi?SerializedFMUStateSize.
///
/// # Safety
/// As [`set`]; `size` NULL or writable.
pub unsafe fn size<M: FmuModel>(inst: &mut Instance<M>, f: &str, state: *mut c_void, size: *mut usize) -> CallResult {
    inst.begin(Function::FmuState, f)?;
    let snapshot = unsafe { snapshot_ref(inst, f, state)? };
    if size.is_null() {
        return null_argument(inst, f, "size");
    }
    // SAFETY: checked non-NULL, writable per the contract.
    unsafe { *size = snapshot.serialize().len() };
    Ok(())
}

/// fmi?SerializeFMUState into a buffer of `size` bytes.
///
/// # Safety
/// As [`set`]; `bytes` writable for `size` bytes.
pub unsafe fn serialize<M: FmuModel>(
    inst: &mut Instance<M>,
    f: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> CallResult {
    inst.begin(Function::FmuState, f)?;
    let serialized = unsafe { snapshot_ref(inst, f, state)? }.serialize();
    if serialized.len() > size {
        return Err(inst.fail(Status::Error, &format!("{f}: buffer of {size} bytes, {} needed", serialized.len())));
    }
    let Some(out) = (unsafe { slice_mut(bytes, serialized.len()) }) else {
        return null_argument(inst, f, "serializedState");
    };
    out.copy_from_slice(&serialized);
    Ok(())
}

/// fmi?DeserializeFMUState: a new snapshot, or the given one overwritten.
///
/// # Safety
/// `bytes` readable for `size` bytes; `state` as for [`get`].
pub unsafe fn deserialize<M: FmuModel>(
    inst: &mut Instance<M>,
    f: &str,
    name: &str,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> CallResult {
    inst.begin(Function::FmuState, f)?;
    let Some(input) = (unsafe { slice(bytes, size) }) else { return null_argument(inst, f, "serializedState") };
    if state.is_null() {
        return null_argument(inst, f, name);
    }
    let snapshot = match Snapshot::deserialize(input, inst.model()) {
        Ok(s) => s,
        Err(e) => return Err(inst.fail(Status::Error, &format!("{f}: rejected: {e}"))),
    };
    // SAFETY: per the contract.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snapshot)) as *mut c_void;
        } else {
            *snapshot_ptr(inst, f, *state)? = snapshot;
        }
    }
    Ok(())
}
