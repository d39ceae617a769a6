//! The thin unsafe layer of the FMI 3.0 API: each function checks its
//! pointers, turns them into slices and calls the same safe [`Instance`]
//! methods as the FMI 2.0 shims, inside `catch_unwind`.
//! [`export_fmi3!`](crate::export_fmi3) wraps these in `#[no_mangle] extern "C"` symbols.
//!
//! An FMI 3.0 instance is an [`Instance3`]: its own header (so an FMI 2.0
//! instance handed to an fmi3 function, or the reverse, is refused) around
//! the version-neutral [`Instance`].

use super::names::NAMES;
use super::types::*;
use crate::core::instance::{model_tag, CallResult, Instance, Interface};
use crate::core::model::FmuModel;
use crate::core::state_machine::{Function, MachineState};
use crate::core::status::Status;
use crate::core::variables::{Access, BaseType};
use crate::shim::{fmu_state, header_matches, null_argument, panic_message, slice, slice_mut};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// Written first in every FMI 3.0 instance (differs from the FMI 2.0 one).
pub const INSTANCE3_MAGIC: u64 = 0x4655_4d49_4e53_5433; // "FUMINST3"

#[repr(C)]
pub struct Instance3<M: FmuModel> {
    magic: u64,
    tag: u64,
    pub inner: Instance<M>,
}

/// Run `f` on the instance behind `c`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] for the same `M`
/// and not yet freed.
#[inline(always)]
unsafe fn with_instance<M: FmuModel>(
    c: fmi3Instance,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    if c.is_null() {
        return Status::Error.to_c();
    }
    // SAFETY: per the contract; only the two header words are read before
    // a reference to an Instance3<M> is made.
    if !unsafe { header_matches(c, INSTANCE3_MAGIC, model_tag::<M>()) } {
        return Status::Error.to_c();
    }
    let raw = c as *mut Instance3<M>;
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut (*raw).inner }))) {
        Ok(Ok(())) => Status::Ok.to_c(),
        Ok(Err(status)) => status.to_c(),
        // SAFETY: raw is the live instance checked above.
        Err(payload) => unsafe { panicked(raw, function, payload) },
    }
}

/// A call panicked: log it and make the instance fatal (out of the hot path).
///
/// # Safety
/// `raw` must point to a live instance.
#[cold]
#[inline(never)]
unsafe fn panicked<M: FmuModel>(
    raw: *mut Instance3<M>,
    function: &str,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi3Status {
    let msg = format!("{function}: internal error (panic: {})", panic_message(&*payload));
    let _ = catch_unwind(AssertUnwindSafe(|| unsafe { &mut (*raw).inner }.fail(Status::Fatal, &msg)));
    Status::Fatal.to_c()
}

/// # Safety
/// Always safe (a static string); `unsafe` as every function of the list.
pub unsafe fn get_version<M: FmuModel>() -> *const fmi3Char {
    c"3.0".as_ptr()
}

/// The interface-specific arguments of fmi3InstantiateCoSimulation.
#[derive(Debug, Clone, Copy)]
pub struct CoSimulationOptions {
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    pub n_required_intermediate_variables: usize,
}

/// fmi3InstantiateModelExchange / fmi3InstantiateCoSimulation: NULL for a
/// NULL or empty instance name, a wrong instantiationToken (the GUID of the
/// FMI 2.0 description: one token per build), Model Exchange of a model
/// without it, `eventModeUsed` (hasEventMode is false: the layer handles
/// events inside fmi3DoStep) and required intermediate variables (none has
/// intermediateUpdate). `earlyReturnAllowed` is accepted and has no effect:
/// fmi3DoStep never returns early (mightReturnEarlyFromDoStep is false). A
/// NULL logMessage is allowed, as in the Reference FMUs: nothing is logged.
///
/// # Safety
/// Non-NULL string arguments must be NUL-terminated; `log_message`, when not
/// NULL, must be callable with `environment` until the instance is freed.
unsafe fn instantiate<M: FmuModel>(
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    co_simulation: Option<CoSimulationOptions>,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let f = match interface {
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger = super::logger::logger(log_message, environment, is_true(logging_on));
        let unnamed = CString::new(M::MODEL_IDENTIFIER).unwrap_or_default();
        let refuse = |name: &CString, msg: String| {
            logger.log(name, Status::Error, &msg);
            ptr::null_mut()
        };
        // SAFETY: checked non-NULL, NUL-terminated per the contract.
        let name = match (!instance_name.is_null()).then(|| unsafe { CStr::from_ptr(instance_name) }) {
            Some(n) if !n.is_empty() => n.to_owned(),
            _ => return refuse(&unnamed, format!("{f}: instanceName is NULL or empty")),
        };
        if interface == Interface::ModelExchange && !M::MODEL_EXCHANGE {
            return refuse(&name, format!("{f}: {} is a co-simulation FMU only", M::MODEL_IDENTIFIER));
        }
        let expected = &M::info().guid;
        // SAFETY: checked non-NULL, NUL-terminated per the contract.
        let given = (!token.is_null()).then(|| unsafe { CStr::from_ptr(token) }.to_string_lossy().into_owned());
        if given.as_deref() != Some(expected.as_str()) {
            return refuse(
                &name,
                format!(
                    "{f}: instantiationToken {given:?} does not match this binary's {expected}: \
                     the modelDescription.xml is from another build"
                ),
            );
        }
        if let Some(o) = co_simulation {
            if o.event_mode_used {
                return refuse(
                    &name,
                    format!("{f}: eventModeUsed = true is not supported (hasEventMode is false: events are handled inside fmi3DoStep)"),
                );
            }
            if o.n_required_intermediate_variables > 0 {
                return refuse(
                    &name,
                    format!(
                        "{f}: {} required intermediate variables, but providesIntermediateUpdate is false",
                        o.n_required_intermediate_variables
                    ),
                );
            }
        }
        let instance = Instance3 {
            magic: INSTANCE3_MAGIC,
            tag: model_tag::<M>(),
            inner: Instance::<M>::new(name, logger, interface, &NAMES),
        };
        instance.inner.log_event(f);
        Box::into_raw(Box::new(instance)) as fmi3Instance
    }));
    result.unwrap_or(ptr::null_mut())
}

/// fmi3InstantiateModelExchange (see [`instantiate`]); the resource path
/// is not needed, `visible` has no effect.
///
/// # Safety
/// As [`instantiate`].
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    unsafe {
        instantiate::<M>(Interface::ModelExchange, instance_name, token, logging_on, None, environment, log_message)
    }
}

/// fmi3InstantiateCoSimulation (see [`instantiate`]); the intermediate
/// update callback is never called (providesIntermediateUpdate is false).
///
/// # Safety
/// As [`instantiate`]; `required_intermediate_variables` is not read.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let options = CoSimulationOptions {
        event_mode_used: is_true(event_mode_used),
        early_return_allowed: is_true(early_return_allowed),
        n_required_intermediate_variables,
    };
    unsafe {
        instantiate::<M>(
            Interface::CoSimulation,
            instance_name,
            token,
            logging_on,
            Some(options),
            environment,
            log_message,
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance from [`instantiate`] for `M`; it is
/// invalid afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: fmi3Instance) {
    if c.is_null() || !unsafe { header_matches(c, INSTANCE3_MAGIC, model_tag::<M>()) } {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in instantiate; freed once.
        drop(unsafe { Box::from_raw(c as *mut Instance3<M>) });
    }));
}

/// # Safety
/// `c` as for [`free_instance`]; `categories` must point to `n` strings when `n > 0`.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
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
            inst.set_debug_logging(is_true(logging_on), &names)
        })
    }
}

/// fmi3EnterInitializationMode: the experiment (fmi2SetupExperiment's
/// checks), then Initialization Mode.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi3Boolean,
    stop_time: f64,
) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3EnterInitializationMode", |inst| {
            inst.setup_experiment(
                is_true(tolerance_defined).then_some(tolerance),
                start_time,
                is_true(stop_time_defined).then_some(stop_time),
            )?;
            inst.enter_initialization_mode()
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// fmi3EnterEventMode.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    unsafe {
        with_instance::<M>(c, F, |i| {
            // FMI 3.0 section 3.2: from Continuous-Time Mode (or Step Mode with
            // eventModeUsed) only; the core, like FMI 2.0 here, also takes it in Event Mode.
            if i.state() == MachineState::EventMode {
                let msg = format!("{F}: illegal call sequence (instance is in state EventMode)");
                return Err(i.fail(Status::Error, &msg));
            }
            i.enter_event_mode()
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn terminate<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3Terminate", |i| i.terminate()) }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn reset<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3Reset", |i| i.reset()) }
}

// ---------------------------------------------------------------------------
// Values
// ---------------------------------------------------------------------------

/// The FMI 3.0 types the table's variables have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type3 {
    Float64,
    Int32,
    /// An Enumeration: read and written with fmi3Get/SetInt64 in FMI 3.0.
    Int64,
    Boolean,
}

fn type3_name(t: BaseType) -> &'static str {
    match t {
        BaseType::Real => "Float64",
        BaseType::Integer => "Int32",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
        BaseType::Enumeration => "Enumeration (accessed with fmi3GetInt64/fmi3SetInt64)",
    }
}

fn type3_of(t: BaseType) -> Option<Type3> {
    match t {
        BaseType::Real => Some(Type3::Float64),
        BaseType::Integer => Some(Type3::Int32),
        BaseType::Enumeration => Some(Type3::Int64),
        BaseType::Boolean => Some(Type3::Boolean),
        BaseType::String => None,
    }
}

/// How the independent variable `time` (not in the table) may be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Time {
    /// fmi3GetFloat64 reads it.
    Readable,
    /// fmi3SetFloat64 may not write it.
    NotSettable,
    /// A function of another type.
    OtherType,
}

/// Every reference must name a variable of the FMI 3.0 type `wanted`
/// (`None`: a type no variable has); the error names the first that does not.
fn check_types<M: FmuModel>(
    inst: &mut Instance<M>,
    f: &str,
    vrs: &[u32],
    wanted: Option<Type3>,
    what: &str,
    time: Time,
) -> CallResult {
    for &vr in vrs {
        let Some(var) = inst.info.variable(vr) else {
            let extras = super::describe::extras::<M>(inst.info.variables());
            let name = match extras.indicators.iter().position(|&r| r == vr) {
                Some(k) => Some(super::describe::indicator_name(k)),
                None => (extras.time == Some(vr)).then(|| super::describe::TIME_NAME.to_string()),
            };
            let msg = match (name, time) {
                (None, _) => format!("{f}: unknown value reference {vr}"),
                (Some(_), Time::Readable) => continue,
                (Some(n), Time::NotSettable) => format!(
                    "{f}: cannot set '{n}' (value reference {vr}): it is computed by the FMU \
                     (time: fmi3EnterInitializationMode, fmi3SetTime and fmi3DoStep advance it)"
                ),
                (Some(n), Time::OtherType) => {
                    format!("{f}: variable '{n}' (value reference {vr}) is Float64, not {what}")
                }
            };
            return Err(inst.fail(Status::Error, &msg));
        };
        let t = var.base_type();
        if wanted.is_none() || type3_of(t) != wanted {
            let msg = format!("{f}: variable '{}' (value reference {vr}) is {}, not {what}", var.name, type3_name(t));
            return Err(inst.fail(Status::Error, &msg));
        }
    }
    Ok(())
}

/// The array arguments of a getter or setter: one value per reference (no
/// variable is an array).
fn check_counts<M: FmuModel>(inst: &mut Instance<M>, f: &str, n_vr: usize, n_values: usize) -> CallResult {
    if n_vr == n_values {
        return Ok(());
    }
    let msg = format!(
        "{f}: nValues = {n_values}, nValueReferences = {n_vr}: the variables of {} are scalars, one value each",
        M::MODEL_IDENTIFIER
    );
    Err(inst.fail(Status::Error, &msg))
}

/// Shared by the getters: call sequence, counts, pointers and types, then `get`.
///
/// # Safety
/// `c` as for [`free_instance`]; `vr` must point to `n_vr` and `value` to
/// `n_values` elements when not NULL.
#[allow(clippy::too_many_arguments)]
unsafe fn get_values<M: FmuModel, T>(
    c: fmi3Instance,
    f: &'static str,
    wanted: Option<Type3>,
    what: &str,
    time: Time,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *mut T,
    n_values: usize,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> CallResult,
) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            inst.begin(Function::GetValues, f)?;
            check_counts(inst, f, n_vr, n_values)?;
            let Some(vrs) = slice(vr, n_vr) else { return null_argument(inst, f, "valueReferences") };
            check_types(inst, f, vrs, wanted, what, time)?;
            let Some(out) = slice_mut(value, n_vr) else { return null_argument(inst, f, "values") };
            get(inst, vrs, out)
        })
    }
}

/// # Safety
/// As [`get_values`].
#[allow(clippy::too_many_arguments)]
unsafe fn set_values<M: FmuModel, T>(
    c: fmi3Instance,
    f: &'static str,
    wanted: Option<Type3>,
    what: &str,
    time: Time,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *const T,
    n_values: usize,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> CallResult,
) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            inst.begin(Function::SetValues, f)?;
            check_counts(inst, f, n_vr, n_values)?;
            let Some(vrs) = slice(vr, n_vr) else { return null_argument(inst, f, "valueReferences") };
            check_types(inst, f, vrs, wanted, what, time)?;
            let Some(values) = slice(value, n_vr) else { return null_argument(inst, f, "values") };
            set(inst, vrs, values)
        })
    }
}

/// fmi3GetFloat64: the hot path of every master. Where every reference has
/// a Real getter (what masters ask each step) straight to the core;
/// otherwise each reference is checked, and `time` read from the instance.
///
/// # Safety
/// As [`get_values`].
pub unsafe fn get_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *mut f64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetFloat64";
    // Fast path, one pass as fmi2GetReal's: a readable state, one value per
    // reference, every reference a Real of the table. Anything else (an
    // error, `time`) takes the checked path below, which rewrites `value`.
    let fast = unsafe {
        with_instance::<M>(c, F, |inst| {
            if n_vr != n_values || !Function::GetValues.allows(inst.state) {
                return Err(Status::Pending);
            }
            let (Some(vrs), Some(out)) = (slice(vr, n_vr), slice_mut(value, n_vr)) else {
                return Err(Status::Pending);
            };
            inst.refresh_outputs();
            let info = inst.info;
            for (slot, &r) in out.iter_mut().zip(vrs) {
                match info.real_getter(r) {
                    Some(get) => *slot = get(&inst.model),
                    None => return Err(Status::Pending),
                }
            }
            Ok(())
        })
    };
    // (with_instance passes Pending through: only the closure returns it.)
    if fast != Status::Pending.to_c() {
        return fast;
    }
    unsafe {
        get_values::<M, f64>(
            c,
            F,
            Some(Type3::Float64),
            "Float64",
            Time::Readable,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, o| {
                let info = i.info;
                if v.iter().all(|&r| info.real_getter(r).is_some()) {
                    return i.get_real(v, o);
                }
                let extras = super::describe::extras::<M>(info.variables());
                for (slot, &r) in o.iter_mut().zip(v) {
                    if info.variable(r).is_some() {
                        i.get_real(&[r], std::slice::from_mut(slot))?;
                    } else if let Some(k) = extras.indicators.iter().position(|&x| x == r) {
                        i.refresh_outputs();
                        let mut z = vec![0.0; M::EVENT_INDICATORS];
                        i.model.event_indicators(&mut z);
                        *slot = z[k];
                    } else {
                        // check_types let only the added `time` through.
                        *slot = i.time();
                    }
                }
                Ok(())
            },
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn set_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *const f64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, f64>(
            c,
            "fmi3SetFloat64",
            Some(Type3::Float64),
            "Float64",
            Time::NotSettable,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, x| i.set_real(v, x),
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn get_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *mut i32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        get_values::<M, i32>(
            c,
            "fmi3GetInt32",
            Some(Type3::Int32),
            "Int32",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, o| i.get_integer(v, o),
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn set_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *const i32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, i32>(
            c,
            "fmi3SetInt32",
            Some(Type3::Int32),
            "Int32",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, x| i.set_integer(v, x),
        )
    }
}

/// fmi3GetInt64: the Enumeration variables (FMI 3.0 section 2.4.7.3).
///
/// # Safety
/// As [`get_values`].
pub unsafe fn get_int64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *mut i64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetInt64";
    unsafe {
        get_values::<M, i64>(
            c,
            F,
            Some(Type3::Int64),
            "Int64 (an Enumeration)",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, o| {
                let mut narrow = vec![0i32; v.len()];
                i.get_values(F, "Int64", v, &mut narrow, |a| match a {
                    Access::Integer { get, .. } => Some(*get),
                    _ => None,
                })?;
                for (o, x) in o.iter_mut().zip(narrow) {
                    *o = i64::from(x);
                }
                Ok(())
            },
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn set_int64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *const i64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt64";
    unsafe {
        set_values::<M, i64>(
            c,
            F,
            Some(Type3::Int64),
            "Int64 (an Enumeration)",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, x| {
                let mut narrow = Vec::with_capacity(x.len());
                for (&vr, &value) in v.iter().zip(x) {
                    match i32::try_from(value) {
                        Ok(k) => narrow.push(k),
                        Err(_) => {
                            let name = i.info.variable(vr).map_or("?", |var| var.name);
                            let msg = format!("{F}: '{name}' = {value} is not one of the items of its enumeration");
                            return Err(i.fail(Status::Error, &msg));
                        }
                    }
                }
                i.set_values(
                    F,
                    "Int64",
                    v,
                    &narrow,
                    |a| match a {
                        Access::Integer { set, .. } => Some(*set),
                        _ => None,
                    },
                    |model, var, value| {
                        let kept = match var.access {
                            Access::Integer { get, .. } => get(model),
                            _ => 0,
                        };
                        var.check_value(f64::from(value)).map_err(|allowed| format!("{value} {allowed} (kept {kept})"))
                    },
                )
            },
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        get_values::<M, fmi3Boolean>(
            c,
            "fmi3GetBoolean",
            Some(Type3::Boolean),
            "Boolean",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, o| {
                let mut bools = vec![false; v.len()];
                i.get_boolean(v, &mut bools)?;
                for (o, b) in o.iter_mut().zip(bools) {
                    *o = to_c_bool(b);
                }
                Ok(())
            },
        )
    }
}

/// # Safety
/// As [`get_values`].
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    value: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, fmi3Boolean>(
            c,
            "fmi3SetBoolean",
            Some(Type3::Boolean),
            "Boolean",
            Time::OtherType,
            vr,
            n_vr,
            value,
            n_values,
            |i, v, x| {
                let bools: Vec<bool> = x.iter().map(|&b| is_true(b)).collect();
                i.set_boolean(v, &bools)
            },
        )
    }
}

/// The getters and setters of types no variable has (Float32, Int8, ...,
/// String, Binary, Clock): an error naming the first variable and its type.
/// `n_values` is `None` where the function has no such argument.
///
/// # Safety
/// `c` as for [`free_instance`]; `vr` must point to `n_vr` elements when not NULL.
pub unsafe fn no_such_type<M: FmuModel>(
    c: fmi3Instance,
    f: &'static str,
    set: bool,
    what: &'static str,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    n_values: Option<usize>,
) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            inst.begin(if set { Function::SetValues } else { Function::GetValues }, f)?;
            if let Some(n) = n_values {
                check_counts(inst, f, n_vr, n)?;
            }
            let Some(vrs) = slice(vr, n_vr) else { return null_argument(inst, f, "valueReferences") };
            check_types(inst, f, vrs, None, what, Time::OtherType)
        })
    }
}

/// The fmi3Get{Type} / fmi3Set{Type} of a type no variable has, each
/// answering with [`no_such_type`].
macro_rules! no_such_type_functions {
    ($($f:ident($c:literal, $set:literal, $what:literal, $values:ty)),* $(,)?) => {$(
        #[doc = concat!("`", $c, "`: no variable is ", $what, " (see [`no_such_type`]).")]
        ///
        /// # Safety
        /// As [`no_such_type`]; the values are not accessed.
        pub unsafe fn $f<M: FmuModel>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            n_vr: usize,
            _values: $values,
            n_values: usize,
        ) -> fmi3Status {
            unsafe { no_such_type::<M>(c, $c, $set, $what, vr, n_vr, Some(n_values)) }
        }
    )*};
}

no_such_type_functions! {
    get_float32("fmi3GetFloat32", false, "Float32", *mut fmi3Float32),
    get_int8("fmi3GetInt8", false, "Int8", *mut fmi3Int8),
    get_uint8("fmi3GetUInt8", false, "UInt8", *mut fmi3UInt8),
    get_int16("fmi3GetInt16", false, "Int16", *mut fmi3Int16),
    get_uint16("fmi3GetUInt16", false, "UInt16", *mut fmi3UInt16),
    get_uint32("fmi3GetUInt32", false, "UInt32", *mut fmi3UInt32),
    get_uint64("fmi3GetUInt64", false, "UInt64", *mut fmi3UInt64),
    get_string("fmi3GetString", false, "String", *mut fmi3String),
    set_float32("fmi3SetFloat32", true, "Float32", *const fmi3Float32),
    set_int8("fmi3SetInt8", true, "Int8", *const fmi3Int8),
    set_uint8("fmi3SetUInt8", true, "UInt8", *const fmi3UInt8),
    set_int16("fmi3SetInt16", true, "Int16", *const fmi3Int16),
    set_uint16("fmi3SetUInt16", true, "UInt16", *const fmi3UInt16),
    set_uint32("fmi3SetUInt32", true, "UInt32", *const fmi3UInt32),
    set_uint64("fmi3SetUInt64", true, "UInt64", *const fmi3UInt64),
    set_string("fmi3SetString", true, "String", *const fmi3String),
}

/// fmi3GetBinary: no variable is Binary (see [`no_such_type`]).
///
/// # Safety
/// As [`no_such_type`]; sizes and values are not accessed.
pub unsafe fn get_binary<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    _value_sizes: *mut usize,
    _values: *mut fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    unsafe { no_such_type::<M>(c, "fmi3GetBinary", false, "Binary", vr, n_vr, Some(n_values)) }
}

/// fmi3SetBinary: no variable is Binary (see [`no_such_type`]).
///
/// # Safety
/// As [`no_such_type`]; sizes and values are not accessed.
pub unsafe fn set_binary<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    _value_sizes: *const usize,
    _values: *const fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    unsafe { no_such_type::<M>(c, "fmi3SetBinary", true, "Binary", vr, n_vr, Some(n_values)) }
}

/// fmi3GetClock: no variable is a Clock (see [`no_such_type`]).
///
/// # Safety
/// As [`no_such_type`]; the values are not accessed.
pub unsafe fn get_clock<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    unsafe { no_such_type::<M>(c, "fmi3GetClock", false, "Clock", vr, n_vr, None) }
}

/// fmi3SetClock: no variable is a Clock (see [`no_such_type`]).
///
/// # Safety
/// As [`no_such_type`]; the values are not accessed.
pub unsafe fn set_clock<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    unsafe { no_such_type::<M>(c, "fmi3SetClock", true, "Clock", vr, n_vr, None) }
}

// ---------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------

/// # Safety
/// `c` as for [`free_instance`]; `state` must be NULL or point to an
/// fmi3FMUState that is NULL or was returned by this FMU.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::get(inst, F, "FMUState", state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or an FMU state of this FMU.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::set(inst, F, state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` NULL or pointing to an FMU state
/// pointer that is NULL or from this FMU; it is NULL afterwards.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::free(inst, F, state)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` as for [`set_fmu_state`]; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::size(inst, F, state, size)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `state` as for [`set_fmu_state`]; `bytes`
/// writable for `size` bytes.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::serialize(inst, F, state, bytes, size)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `bytes` readable for `size` bytes; `state`
/// as for [`get_fmu_state`].
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    unsafe { with_instance::<M>(c, F, |inst| fmu_state::deserialize(inst, F, "FMUState", bytes, size, state)) }
}

// ---------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------

/// fmi3DoStep: the core's communication step; the FMI 3.0 outputs say
/// whether the model asked to stop (then the status is fmi3OK with
/// terminateSimulation, lastSuccessfulTime the time reached). Events are
/// handled inside the step (no Event Mode), and it never returns early.
///
/// # Safety
/// `c` as for [`free_instance`]; the four output pointers must be writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: FmuModel>(
    c: fmi3Instance,
    t: f64,
    h: f64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut f64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return null_output(
                    inst,
                    [event_handling_needed, terminate_simulation, early_return],
                    last_successful_time,
                );
            }
            let result = inst.do_step(t, h);
            *event_handling_needed = FMI3_FALSE;
            *early_return = FMI3_FALSE;
            *terminate_simulation = to_c_bool(inst.terminate_requested());
            *last_successful_time = inst.time();
            match result {
                // The model asked to stop: as the Reference FMUs' fmi3DoStep,
                // fmi3OK with terminateSimulation (fmi2DoStep says fmi2Discard);
                // the instance is in Step Discarded, where fmi3Terminate follows.
                Err(Status::Discard) if inst.terminate_requested() => Ok(()),
                other => other,
            }
        })
    }
}

/// Which output argument of fmi3DoStep is NULL (off the hot path).
#[cold]
#[inline(never)]
fn null_output<M: FmuModel>(inst: &mut Instance<M>, flags: [*mut fmi3Boolean; 3], time: *mut f64) -> CallResult {
    const F: &str = "fmi3DoStep";
    inst.begin(Function::DoStep, F)?;
    let name = match (flags[0].is_null(), flags[1].is_null(), flags[2].is_null(), time.is_null()) {
        (true, ..) => "eventHandlingNeeded",
        (_, true, ..) => "terminateSimulation",
        (_, _, true, _) => "earlyReturn",
        _ => "lastSuccessfulTime",
    };
    null_argument(inst, F, name)
}

/// fmi3EnterStepMode: only after Event Mode, which a co-simulation instance
/// here never enters (eventModeUsed is refused): always a call-sequence error.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_step_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterStepMode";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            if inst.interface() == Interface::CoSimulation && inst.state() == MachineState::EventMode {
                inst.state = MachineState::StepComplete;
                return Ok(());
            }
            let msg = match inst.interface() {
                Interface::ModelExchange => format!("{F}: not available in an instance created for ModelExchange"),
                Interface::CoSimulation => format!(
                    "{F}: illegal call sequence (instance is in state {:?}; without Event Mode \
                     fmi3ExitInitializationMode enters Step Mode itself)",
                    inst.state()
                ),
            };
            Err(inst.fail(Status::Error, &msg))
        })
    }
}

// ---------------------------------------------------------------------------
// Model Exchange
// ---------------------------------------------------------------------------

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_continuous_time_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
}

/// # Safety
/// `c` as for [`free_instance`]; the output pointers writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let (event, stop) = inst.completed_integrator_step()?;
            if enter_event_mode.is_null() {
                return null_argument(inst, F, "enterEventMode");
            }
            if terminate.is_null() {
                return null_argument(inst, F, "terminateSimulation");
            }
            *enter_event_mode = to_c_bool(event);
            *terminate = to_c_bool(stop);
            Ok(())
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn set_time<M: FmuModel>(c: fmi3Instance, t: f64) -> fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3SetTime", |i| i.set_time(t)) }
}

/// # Safety
/// `c` as for [`free_instance`]; `x` must point to `nx` elements when not NULL.
pub unsafe fn set_continuous_states<M: FmuModel>(c: fmi3Instance, x: *const f64, nx: usize) -> fmi3Status {
    const F: &str = "fmi3SetContinuousStates";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(x) = slice(x, nx) else { return null_argument(inst, F, "continuousStates") };
            inst.set_continuous_states(x)
        })
    }
}

/// # Safety
/// `c` as for [`free_instance`]; `out` must point to `n` writable elements when not NULL.
unsafe fn get_array<M: FmuModel>(
    c: fmi3Instance,
    f: &'static str,
    arg: &str,
    out: *mut f64,
    n: usize,
    get: impl FnOnce(&mut Instance<M>, &mut [f64]) -> CallResult,
) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let Some(out) = slice_mut(out, n) else { return null_argument(inst, f, arg) };
            get(inst, out)
        })
    }
}

/// # Safety
/// As [`get_array`].
pub unsafe fn get_continuous_state_derivatives<M: FmuModel>(c: fmi3Instance, dx: *mut f64, nx: usize) -> fmi3Status {
    unsafe {
        get_array::<M>(c, "fmi3GetContinuousStateDerivatives", "derivatives", dx, nx, |i, o| i.get_derivatives(o))
    }
}

/// # Safety
/// As [`get_array`].
pub unsafe fn get_event_indicators<M: FmuModel>(c: fmi3Instance, z: *mut f64, ni: usize) -> fmi3Status {
    unsafe { get_array::<M>(c, "fmi3GetEventIndicators", "eventIndicators", z, ni, |i, o| i.get_event_indicators(o)) }
}

/// # Safety
/// As [`get_array`].
pub unsafe fn get_continuous_states<M: FmuModel>(c: fmi3Instance, x: *mut f64, nx: usize) -> fmi3Status {
    unsafe {
        get_array::<M>(c, "fmi3GetContinuousStates", "continuousStates", x, nx, |i, o| i.get_continuous_states(o))
    }
}

/// # Safety
/// As [`get_array`].
pub unsafe fn get_nominals_of_continuous_states<M: FmuModel>(c: fmi3Instance, x: *mut f64, nx: usize) -> fmi3Status {
    unsafe {
        get_array::<M>(c, "fmi3GetNominalsOfContinuousStates", "nominals", x, nx, |i, o| {
            i.get_nominals_of_continuous_states(o)
        })
    }
}

/// fmi3GetNumberOfContinuousStates / fmi3GetNumberOfEventIndicators (any
/// state but fatal, either interface).
///
/// # Safety
/// `c` as for [`free_instance`]; `n` NULL or writable.
unsafe fn get_number<M: FmuModel>(c: fmi3Instance, f: &'static str, n: *mut usize, value: usize) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            inst.begin(Function::SetDebugLogging, f)?;
            if n.is_null() {
                return null_argument(inst, f, "n");
            }
            *n = value;
            Ok(())
        })
    }
}

/// # Safety
/// As [`get_number`].
pub unsafe fn get_number_of_event_indicators<M: FmuModel>(c: fmi3Instance, n: *mut usize) -> fmi3Status {
    unsafe { get_number::<M>(c, "fmi3GetNumberOfEventIndicators", n, M::EVENT_INDICATORS) }
}

/// # Safety
/// As [`get_number`].
pub unsafe fn get_number_of_continuous_states<M: FmuModel>(c: fmi3Instance, n: *mut usize) -> fmi3Status {
    unsafe { get_number::<M>(c, "fmi3GetNumberOfContinuousStates", n, M::info().n_states()) }
}

/// fmi3UpdateDiscreteStates: one event iteration (fmi2NewDiscreteStates).
///
/// # Safety
/// `c` as for [`free_instance`]; the six output pointers writable.
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut f64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    unsafe {
        with_instance::<M>(c, F, |inst| {
            for (p, name) in [
                (discrete_states_need_update.is_null(), "discreteStatesNeedUpdate"),
                (terminate_simulation.is_null(), "terminateSimulation"),
                (nominals_changed.is_null(), "nominalsOfContinuousStatesChanged"),
                (values_changed.is_null(), "valuesOfContinuousStatesChanged"),
                (next_event_time_defined.is_null(), "nextEventTimeDefined"),
                (next_event_time.is_null(), "nextEventTime"),
            ] {
                if p {
                    inst.begin(Function::NewDiscreteStates, F)?;
                    return null_argument(inst, F, name);
                }
            }
            let (update, next) = inst.new_discrete_states()?;
            *discrete_states_need_update = to_c_bool(update.new_discrete_states_needed);
            *terminate_simulation = to_c_bool(update.terminate_simulation);
            *nominals_changed = FMI3_FALSE;
            *values_changed = to_c_bool(update.values_of_continuous_states_changed);
            *next_event_time_defined = to_c_bool(next.is_some());
            *next_event_time = next.unwrap_or(0.0);
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------
// What the FMUs do not offer
// ---------------------------------------------------------------------------

/// A function of a capability the modelDescription does not declare:
/// fmi3Error with a message saying which.
///
/// # Safety
/// `c` as for [`free_instance`].
unsafe fn unsupported<M: FmuModel>(c: fmi3Instance, f: &'static str, why: &'static str) -> fmi3Status {
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let msg = format!("{f}: not supported ({why})");
            Err(inst.fail(Status::Error, &msg))
        })
    }
}

/// The functions of capabilities the modelDescription does not declare,
/// each answering with [`unsupported`]; none reads its other arguments.
macro_rules! unsupported_functions {
    ($($f:ident($c:literal, $why:expr $(, $a:ident: $t:ty)* $(,)?)),* $(,)?) => {$(
        #[doc = concat!("`", $c, "`: not supported (see [`unsupported`]).")]
        ///
        /// # Safety
        /// `c` as for [`free_instance`]; the other arguments are not accessed.
        #[allow(clippy::too_many_arguments)]
        pub unsafe fn $f<M: FmuModel>(c: fmi3Instance $(, $a: $t)*) -> fmi3Status {
            unsafe { unsupported::<M>(c, $c, $why) }
        }
    )*};
}

const NO_PER_ELEMENT_DEPENDENCIES: &str = "providesPerElementDependencies is false; see ModelStructure";
const NO_STRUCTURAL_PARAMETERS: &str = "the model has no structural parameters";
const NO_CLOCKS: &str = "the model has no clocks";

unsupported_functions! {
    get_number_of_variable_dependencies("fmi3GetNumberOfVariableDependencies", NO_PER_ELEMENT_DEPENDENCIES,
        _vr: fmi3ValueReference, _n: *mut usize),
    get_variable_dependencies("fmi3GetVariableDependencies", NO_PER_ELEMENT_DEPENDENCIES,
        _dependent: fmi3ValueReference, _element_indices_of_dependent: *mut usize,
        _independents: *mut fmi3ValueReference, _element_indices_of_independents: *mut usize,
        _kinds: *mut fmi3DependencyKind, _n: usize),
    get_directional_derivative("fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false",
        _unknowns: *const fmi3ValueReference, _n_unknowns: usize, _knowns: *const fmi3ValueReference,
        _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize),
    get_adjoint_derivative("fmi3GetAdjointDerivative", "providesAdjointDerivatives is false",
        _unknowns: *const fmi3ValueReference, _n_unknowns: usize, _knowns: *const fmi3ValueReference,
        _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize),
    enter_configuration_mode("fmi3EnterConfigurationMode", NO_STRUCTURAL_PARAMETERS),
    exit_configuration_mode("fmi3ExitConfigurationMode", NO_STRUCTURAL_PARAMETERS),
    get_interval_decimal("fmi3GetIntervalDecimal", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _intervals: *mut f64, _qualifiers: *mut fmi3IntervalQualifier),
    get_interval_fraction("fmi3GetIntervalFraction", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _counters: *mut u64, _resolutions: *mut u64,
        _qualifiers: *mut fmi3IntervalQualifier),
    get_shift_decimal("fmi3GetShiftDecimal", NO_CLOCKS, _vr: *const fmi3ValueReference, _n: usize, _shifts: *mut f64),
    get_shift_fraction("fmi3GetShiftFraction", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _counters: *mut u64, _resolutions: *mut u64),
    set_interval_decimal("fmi3SetIntervalDecimal", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _intervals: *const f64),
    set_interval_fraction("fmi3SetIntervalFraction", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64),
    set_shift_decimal("fmi3SetShiftDecimal", NO_CLOCKS, _vr: *const fmi3ValueReference, _n: usize, _shifts: *const f64),
    set_shift_fraction("fmi3SetShiftFraction", NO_CLOCKS,
        _vr: *const fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64),
    evaluate_discrete_states("fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false"),
    get_output_derivatives("fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0",
        _vr: *const fmi3ValueReference, _n: usize, _orders: *const fmi3Int32, _values: *mut f64, _n_values: usize),
    activate_model_partition("fmi3ActivateModelPartition", "no Scheduled Execution",
        _clock: fmi3ValueReference, _activation_time: f64),
}

/// fmi3InstantiateScheduledExecution: not offered (no ScheduledExecution element).
///
/// # Safety
/// `log_message`, when not NULL, must be callable with `environment`; no
/// other argument is read.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_scheduled_execution<M: FmuModel>(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock_preemption: fmi3LockPreemptionCallback,
    _unlock_preemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let logger = super::logger::logger(log_message, environment, false);
        let name = CString::new(M::MODEL_IDENTIFIER).unwrap_or_default();
        logger.log(
            &name,
            Status::Error,
            &format!("fmi3InstantiateScheduledExecution: {} offers no Scheduled Execution", M::MODEL_IDENTIFIER),
        );
    }));
    ptr::null_mut()
}
