//! The thin unsafe layer: each function checks its pointers, turns them into
//! slices and calls the safe [`Instance`] method, inside `catch_unwind` so a
//! panic becomes fmi2Fatal instead of crossing the C boundary.
//! [`export_fmu!`](crate::export_fmu) wraps these in `#[no_mangle] extern "C"` symbols.

use crate::core::instance::{model_tag, CallResult, Instance, Interface, INSTANCE_MAGIC};
use crate::core::model::FmuModel;
use crate::core::state_machine::Function;
use crate::fmi2::types::*;
use crate::fmi2::NAMES;
use crate::shim::{fmu_state, header_matches, null_argument, panic_message, slice, slice_mut};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// Run `f` on the instance behind `c`. Inlined into each C function (with
/// `f`): the checks are a NULL test and two compares, and `catch_unwind`
/// costs nothing unless something panics.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] for the same `M`
/// and not yet freed.
#[inline(always)]
unsafe fn with_instance<M: FmuModel>(
    c: fmi2Component,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return Status::Error.to_c();
    }
    let raw = c as *mut Instance<M>;
    // SAFETY: per the contract c points to an instance; reading its first
    // two words (magic, tag) rejects instances of other FMUs of this
    // exporter before any reference to an Instance<M> is made.
    if !unsafe { header_matches(c, INSTANCE_MAGIC, model_tag::<M>()) } {
        return Status::Error.to_c();
    }
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *raw }))) {
        Ok(Ok(())) => Status::Ok.to_c(),
        Ok(Err(status)) => status.to_c(),
        // SAFETY: raw is the live instance checked above.
        Err(payload) => unsafe { panicked(raw, function, payload) },
    }
}

/// A call panicked: log it and make the instance fatal.
///
/// # Safety
/// `raw` must point to a live instance.
#[cold]
#[inline(never)]
unsafe fn panicked<M: FmuModel>(
    raw: *mut Instance<M>,
    function: &str,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    let msg = format!("{function}: internal error (panic: {})", panic_message(&*payload));
    // Best effort: the instance may be inconsistent, so it becomes fatal.
    let _ = catch_unwind(AssertUnwindSafe(|| unsafe { &mut *raw }.fail(Status::Fatal, &msg)));
    Status::Fatal.to_c()
}

/// # Safety
/// Always safe: returns a static string.
pub unsafe fn get_types_platform<M: FmuModel>() -> fmi2String {
    c"default".as_ptr()
}

/// # Safety
/// Always safe: returns a static string.
pub unsafe fn get_version<M: FmuModel>() -> fmi2String {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL for a wrong GUID, a wrong fmuType, a NULL name or
/// NULL callbacks/logger (logged where a logger exists).
///
/// # Safety
/// Non-NULL string arguments must be NUL-terminated; `functions`, when not
/// NULL, must point to a valid fmi2CallbackFunctions.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return ptr::null_mut();
        }
        // SAFETY: checked non-NULL; the master owns the struct.
        let functions = unsafe { *functions };
        if functions.logger.is_none() {
            return ptr::null_mut();
        }
        let logger = crate::fmi2::logger::logger(&functions, logging_on != FMI2_FALSE);
        let unnamed = CString::new(M::MODEL_IDENTIFIER).unwrap_or_default();
        if instance_name.is_null() {
            logger.log(&unnamed, Status::Error, "fmi2Instantiate: instanceName is NULL");
            return ptr::null_mut();
        }
        // SAFETY: checked non-NULL, NUL-terminated per the contract.
        let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE if M::MODEL_EXCHANGE => Interface::ModelExchange,
            _ => {
                let offered = if M::MODEL_EXCHANGE {
                    "fmi2ModelExchange (0) and fmi2CoSimulation (1)"
                } else {
                    "fmi2CoSimulation (1) only: it is a co-simulation FMU"
                };
                logger.log(
                    &name,
                    Status::Error,
                    &format!(
                        "fmi2Instantiate: fmuType {fmu_type} is not supported: {} offers {offered}",
                        M::MODEL_IDENTIFIER
                    ),
                );
                return ptr::null_mut();
            }
        };
        let expected = &M::info().guid;
        let given = if fmu_guid.is_null() {
            None
        } else {
            // SAFETY: checked non-NULL, NUL-terminated per the contract.
            Some(unsafe { CStr::from_ptr(fmu_guid) }.to_string_lossy().into_owned())
        };
        if given.as_deref() != Some(expected.as_str()) {
            logger.log(
                &name,
                Status::Error,
                &format!("fmi2Instantiate: GUID {given:?} does not match this binary's {expected}: the modelDescription.xml is from another build"),
            );
            return ptr::null_mut();
        }
        let instance = Instance::<M>::new(name, logger, interface, &NAMES);
        instance.log_event("fmi2Instantiate");
        Box::into_raw(Box::new(instance)) as fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or a live instance from [`instantiate`] for `M`; it is
/// invalid afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let raw = c as *mut Instance<M>;
    // SAFETY: per the contract; see with_instance.
    if !unsafe { header_matches(c, INSTANCE_MAGIC, model_tag::<M>()) } {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in instantiate; freed once.
        drop(unsafe { Box::from_raw(raw) });
    }));
}

/// # Safety
/// `c` as for [`free_instance`]; `categories` must point to `n` strings when `n > 0`.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(cats) = slice(categories, n) else { return null_argument(inst, F, "categories") };
            let mut names = Vec::with_capacity(n);
            for &p in cats {
                if p.is_null() {
                    return null_argument(inst, F, "categories[i]");
                }
                names.push(CStr::from_ptr(p).to_string_lossy().into_owned());
            }
            inst.set_debug_logging(logging_on != FMI2_FALSE, &names)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(
                (tolerance_defined != FMI2_FALSE).then_some(tolerance),
                start_time,
                (stop_time_defined != FMI2_FALSE).then_some(stop_time),
            )
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode()) }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Reset", |i| i.reset()) }
}

/// Shared by the typed getters: check both arrays, then call `get`.
///
/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
unsafe fn get_values<M: FmuModel, T>(
    c: fmi2Component,
    f: &'static str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut T,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> CallResult,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, f, "vr") };
            let Some(out) = slice_mut(value, n) else { return null_argument(inst, f, "value") };
            get(inst, vrs, out)
        })
    }
}

/// # Safety
/// As [`get_values`].
unsafe fn set_values<M: FmuModel, T>(
    c: fmi2Component,
    f: &'static str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> CallResult,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, f, "vr") };
            let Some(values) = slice(value, n) else { return null_argument(inst, f, "value") };
            set(inst, vrs, values)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    unsafe { get_values::<M, f64>(c, "fmi2GetReal", vr, n, value, |i, v, out| i.get_real(v, out)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { get_values::<M, i32>(c, "fmi2GetInteger", vr, n, value, |i, v, out| i.get_integer(v, out)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_values::<M, fmi2Boolean>(c, "fmi2GetBoolean", vr, n, value, |i, v, out| {
            let mut bools = vec![false; v.len()];
            i.get_boolean(v, &mut bools)?;
            for (o, b) in out.iter_mut().zip(bools) {
                *o = if b { FMI2_TRUE } else { FMI2_FALSE };
            }
            Ok(())
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        get_values::<M, fmi2String>(c, "fmi2GetString", vr, n, value, |i, v, _| {
            i.get_or_set_string("fmi2GetString", false, v)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    unsafe { set_values::<M, f64>(c, "fmi2SetReal", vr, n, value, |i, v, x| i.set_real(v, x)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe { set_values::<M, i32>(c, "fmi2SetInteger", vr, n, value, |i, v, x| i.set_integer(v, x)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_values::<M, fmi2Boolean>(c, "fmi2SetBoolean", vr, n, value, |i, v, x| {
            let bools: Vec<bool> = x.iter().map(|&b| b != FMI2_FALSE).collect();
            i.set_boolean(v, &bools)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `vr` and `value` must point to `n` elements when `n > 0`.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_values::<M, fmi2String>(c, "fmi2SetString", vr, n, value, |i, v, _| {
            i.get_or_set_string("fmi2SetString", true, v)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` must be NULL or point to an
/// fmi2FMUstate that is NULL or was returned by this FMU.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::get(inst, F, "FMUstate", state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or an FMU state of this FMU, not yet freed.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::set(inst, F, state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or pointing to an fmi2FMUstate
/// that is NULL or from this FMU; it is NULL afterwards.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::free(inst, F, state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or an FMU state of this FMU, not yet freed; `size` NULL
/// or writable.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::size(inst, F, state, size)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or an FMU state of this FMU, not yet freed; `bytes`
/// writable for `size` bytes.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::serialize(inst, F, state, bytes as *mut u8, size)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `bytes` readable for `size` bytes; `state`
/// as for [`get_fmu_state`].
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        with_instance::<M>(c, F, |inst| fmu_state::deserialize(inst, F, "FMUstate", bytes as *const u8, size, state))
    }
}

/// The FMU-state calls of both front-ends (FMI 2.0 here, FMI 3.0 in
/// `fmi3::ffi`), on an instance the caller has checked: `f` names the C
/// function in messages, `name` the state argument as the standard spells it
/// (FMI 2.0 "FMUstate", 3.0 "FMUState"). An FMU state is an opaque pointer
/// to a boxed [`Snapshot`](crate::core::snapshot::Snapshot) in both versions.
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    _unknowns: *const fmi2ValueReference,
    _n_unknowns: usize,
    _knowns: *const fmi2ValueReference,
    _n_knowns: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    unsafe {
        with_instance::<M>(c, F, |i| {
            i.unsupported(Function::GetDirectionalDerivative, F, "providesDirectionalDerivative is false")
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn set_real_input_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        with_instance::<M>(c, F, |i| {
            i.unsupported(Function::SetRealInputDerivatives, F, "canInterpolateInputs is false")
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn get_real_output_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    unsafe {
        with_instance::<M>(c, F, |i| {
            i.unsupported(Function::GetRealOutputDerivatives, F, "maxOutputDerivativeOrder is 0")
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn do_step<M: FmuModel>(c: fmi2Component, t: f64, h: f64, _no_set_prior: fmi2Boolean) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2DoStep", |i| i.do_step(t, h)) }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn cancel_step<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    unsafe {
        with_instance::<M>(c, F, |i| i.unsupported(Function::CancelStep, F, "fmi2DoStep never returns fmi2Pending"))
    }
}

/// fmi2Get*Status. `write` stores the answer; `None` means the kind is not
/// available here (fmi2Discard, as the standard says).
///
/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
unsafe fn status_query<M: FmuModel, T>(
    c: fmi2Component,
    f: &'static str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&mut Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            inst.begin(Function::GetStatus, f)?;
            if value.is_null() {
                return null_argument(inst, f, "value");
            }
            if !(FMI2_DO_STEP_STATUS..=FMI2_TERMINATED).contains(&kind) {
                return Err(inst.fail(Status::Error, &format!("{f}: unknown fmi2StatusKind {kind}")));
            }
            match answer(inst, kind) {
                Some(v) => {
                    *value = v;
                    Ok(())
                }
                None => Err(inst.fail(
                    Status::Discard,
                    &format!("{f}: status kind {kind} is not available (fmi2DoStep never returns fmi2Pending)"),
                )),
            }
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
pub unsafe fn get_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    unsafe { status_query::<M, fmi2Status>(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
pub unsafe fn get_real_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind, value: *mut f64) -> fmi2Status {
    unsafe {
        status_query::<M, f64>(c, "fmi2GetRealStatus", kind, value, |i, k| {
            (k == FMI2_LAST_SUCCESSFUL_TIME).then(|| i.time())
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
pub unsafe fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_query::<M, fmi2Integer>(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // fmi2Terminated: whether the model asked to stop (a step that returned fmi2Discard).
    unsafe {
        status_query::<M, fmi2Boolean>(c, "fmi2GetBooleanStatus", kind, value, |i, k| {
            (k == FMI2_TERMINATED).then_some(if i.terminate_requested() { FMI2_TRUE } else { FMI2_FALSE })
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `value` NULL or writable.
pub unsafe fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_query::<M, fmi2String>(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}

// ---------------------------------------------------------------------------
// Model Exchange
// ---------------------------------------------------------------------------

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode()) }
}

/// # Safety
/// `c` as for [`free_instance`]; `info` NULL or writable.
pub unsafe fn new_discrete_states<M: FmuModel>(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            if info.is_null() {
                inst.begin(Function::NewDiscreteStates, F)?;
                return null_argument(inst, F, "fmi2eventInfo");
            }
            let (update, next) = inst.new_discrete_states()?;
            let b = |x: bool| if x { FMI2_TRUE } else { FMI2_FALSE };
            *info = fmi2EventInfo {
                new_discrete_states_needed: b(update.new_discrete_states_needed),
                terminate_simulation: b(update.terminate_simulation),
                nominals_of_continuous_states_changed: FMI2_FALSE,
                values_of_continuous_states_changed: b(update.values_of_continuous_states_changed),
                next_event_time_defined: b(next.is_some()),
                next_event_time: next.unwrap_or(0.0),
            };
            Ok(())
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_continuous_time_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
}

/// # Safety
/// `c` as for [`free_instance`]; `enter_event_mode` and `terminate` NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let (event, stop) = inst.completed_integrator_step()?;
            if enter_event_mode.is_null() {
                return null_argument(inst, F, "enterEventMode");
            }
            if terminate.is_null() {
                return null_argument(inst, F, "terminateSimulation");
            }
            *enter_event_mode = if event { FMI2_TRUE } else { FMI2_FALSE };
            *terminate = if stop { FMI2_TRUE } else { FMI2_FALSE };
            Ok(())
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn set_time<M: FmuModel>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2SetTime", |i| i.set_time(t)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `x` must point to `nx` elements when `nx > 0`.
pub unsafe fn set_continuous_states<M: FmuModel>(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(x) = slice(x, nx) else { return null_argument(inst, F, "x") };
            inst.set_continuous_states(x)
        })
    }
}

/// Shared by the Model Exchange getters of a Real array.
///
/// # Safety
/// `c` as for [`free_instance`]; `out` must point to `n` writable elements when `n > 0`.
unsafe fn get_array<M: FmuModel>(
    c: fmi2Component,
    f: &'static str,
    arg: &str,
    out: *mut fmi2Real,
    n: usize,
    get: impl FnOnce(&mut Instance<M>, &mut [f64]) -> CallResult,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let Some(out) = slice_mut(out, n) else { return null_argument(inst, f, arg) };
            get(inst, out)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `dx` must point to `nx` writable elements when `nx > 0`.
pub unsafe fn get_derivatives<M: FmuModel>(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
    unsafe { get_array::<M>(c, "fmi2GetDerivatives", "derivatives", dx, nx, |i, out| i.get_derivatives(out)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `z` must point to `ni` writable elements when `ni > 0`.
pub unsafe fn get_event_indicators<M: FmuModel>(c: fmi2Component, z: *mut fmi2Real, ni: usize) -> fmi2Status {
    unsafe {
        get_array::<M>(c, "fmi2GetEventIndicators", "eventIndicators", z, ni, |i, out| i.get_event_indicators(out))
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `x` must point to `nx` writable elements when `nx > 0`.
pub unsafe fn get_continuous_states<M: FmuModel>(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    unsafe { get_array::<M>(c, "fmi2GetContinuousStates", "x", x, nx, |i, out| i.get_continuous_states(out)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `x_nominal` must point to `nx` writable elements when `nx > 0`.
pub unsafe fn get_nominals_of_continuous_states<M: FmuModel>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        get_array::<M>(c, "fmi2GetNominalsOfContinuousStates", "x_nominal", x_nominal, nx, |i, out| {
            i.get_nominals_of_continuous_states(out)
        })
    }
}
