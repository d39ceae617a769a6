//! FMU state: in-memory snapshots (fmi2Get/SetFMUstate) and their serialized
//! form (versioned bytes without pointers, checked on load).
//!
//! Serialized layout (little-endian, see `bytes.rs`): magic `FMI2STAT`, u32
//! format [`SERIAL_FORMAT`], GUID (u64 length + bytes), payload (u64 length +
//! bytes), u64 FNV-1a checksum of everything before it. The payload: u8
//! machine state, f64 time, f64 start time, bool + f64 stop time, then two
//! length-prefixed parts:
//! 1. the settable variables, written by this layer from the variable table:
//!    u32 count, then for every variable with a setter, in table order, u32
//!    value reference, u8 type tag ([`TAG_REAL`], [`TAG_INTEGER`] (also
//!    Enumeration), [`TAG_BOOLEAN`]) and the value (f64, i32, u8 0/1);
//! 2. the model's internal state: the continuous states whose rows the
//!    master cannot set (calculated or local states, not in part 1), written
//!    by this layer as u64 count + f64s in the order of the derivatives
//!    (nothing when the model has none), then what its `save_state` writes.
//!
//! Time is the layer's (the payload's time and the solver's clock); no
//! model saves it.
//!
//! On load the saved value references must be the table's, in its order, and
//! each value must pass what fmi2SetXXX checks; the values are written
//! through the table's setters before the model's `load_state` reads its
//! internal state (which may then check against them).

use crate::core::bytes::{fnv1a64, DecodeError, StateReader, StateWriter};
use crate::core::instance::{model_tag, Instance, Interface};
use crate::core::integrator::SolverState;
use crate::core::model::FmuModel;
use crate::core::state_machine::MachineState;
use crate::core::variables::{Access, Variable};

/// Written first in every snapshot so a foreign pointer is recognised.
pub const SNAPSHOT_MAGIC: u64 = 0x4655_534e_4150_5332; // "FUSNAPS2"

/// The first bytes of every serialized state.
pub const SERIAL_MAGIC: &[u8; 8] = b"FMI2STAT";
/// Bump when the layout changes; older buffers are then rejected, not misread.
/// (2: the settable variables tagged by value reference, from the table;
/// 3: the layer saves the continuous states and time, models neither.)
pub const SERIAL_FORMAT: u32 = 3;

/// Type tags of the saved settable values.
pub const TAG_REAL: u8 = b'R';
pub const TAG_INTEGER: u8 = b'I';
pub const TAG_BOOLEAN: u8 = b'B';

/// The variables a serialized state carries: every one with a setter, in
/// table order.
fn settable<M: FmuModel>() -> impl Iterator<Item = &'static Variable<M>> {
    M::info().variables().iter().filter(|v| match v.access {
        Access::Real { set, .. } => set.is_some(),
        Access::Integer { set, .. } => set.is_some(),
        Access::Boolean { set, .. } => set.is_some(),
    })
}

fn write_variables<M: FmuModel>(model: &M, out: &mut StateWriter) {
    out.u32(settable::<M>().count() as u32);
    for var in settable::<M>() {
        out.u32(var.value_reference);
        match var.access {
            Access::Real { get, .. } => {
                out.u8(TAG_REAL);
                out.f64(get(model));
            }
            Access::Integer { get, .. } => {
                out.u8(TAG_INTEGER);
                out.i32(get(model));
            }
            Access::Boolean { get, .. } => {
                out.u8(TAG_BOOLEAN);
                out.bool(get(model));
            }
        }
    }
}

/// A saved value as read, before it is matched with the table.
#[derive(Clone, Copy)]
enum Saved {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Saved {
    fn type_name(self) -> &'static str {
        match self {
            Saved::Real(_) => "Real",
            Saved::Integer(_) => "Integer",
            Saved::Boolean(_) => "Boolean",
        }
    }
}

/// Read the settable variables into `model`, each checked as fmi2SetXXX
/// checks it (finite, within [min, max], an item of its enumeration).
fn read_variables<M: FmuModel>(model: &mut M, input: &mut StateReader) -> Result<(), DecodeError> {
    let n = input.u32()? as usize;
    // (The smallest entry has 6 bytes: no allocation beyond what the buffer holds.)
    let mut saved = Vec::with_capacity(n.min(input.remaining() / 6));
    for _ in 0..n {
        let vr = input.u32()?;
        let value = match input.u8()? {
            TAG_REAL => Saved::Real(input.f64()?),
            TAG_INTEGER => Saved::Integer(input.i32()?),
            TAG_BOOLEAN => Saved::Boolean(input.bool()?),
            tag => return Err(DecodeError(format!("value reference {vr}: unknown type tag {tag}"))),
        };
        saved.push((vr, value));
    }
    let table: Vec<&Variable<M>> = settable::<M>().collect();
    match_table(&table, &saved)?;
    for (var, &(vr, value)) in table.iter().zip(&saved) {
        let name = var.name;
        let bad = |why: String| DecodeError(format!("'{name}' (value reference {vr}) = {why}"));
        match (&var.access, value) {
            (Access::Real { set: Some(set), .. }, Saved::Real(x)) => {
                if !x.is_finite() {
                    return Err(bad(format!("{x} is not finite")));
                }
                var.check_value(x).map_err(|allowed| bad(format!("{x} {allowed}")))?;
                set(model, x);
            }
            (Access::Integer { set: Some(set), .. }, Saved::Integer(k)) => {
                var.check_value(k as f64).map_err(|allowed| bad(format!("{k} {allowed}")))?;
                set(model, k);
            }
            (Access::Boolean { set: Some(set), .. }, Saved::Boolean(b)) => set(model, b),
            _ => {
                return Err(DecodeError(format!(
                    "'{name}' (value reference {vr}) is {} in this FMU, the state holds a {}",
                    var.base_type().name(),
                    value.type_name()
                )))
            }
        }
    }
    Ok(())
}

/// The saved value references must be the table's settable ones, in its
/// order; otherwise say what differs.
fn match_table<M>(table: &[&Variable<M>], saved: &[(u32, Saved)]) -> Result<(), DecodeError> {
    let vr_at = |i: usize| saved.get(i).map(|s| s.0);
    let Some(i) = (0..table.len().max(saved.len())).find(|&i| vr_at(i) != table.get(i).map(|v| v.value_reference))
    else {
        return Ok(());
    };
    let mut msg = format!(
        "the saved settable variables are not this FMU's ({} saved, {} in its table): at position {i} the state has ",
        saved.len(),
        table.len()
    );
    msg += &match vr_at(i) {
        Some(vr) => format!("value reference {vr}"),
        None => "none".into(),
    };
    msg += &match table.get(i) {
        Some(v) => format!(", the table '{}' (value reference {})", v.name, v.value_reference),
        None => ", the table none".into(),
    };
    let missing: Vec<String> = table
        .iter()
        .filter(|v| !saved.iter().any(|s| s.0 == v.value_reference))
        .map(|v| format!("'{}' ({})", v.name, v.value_reference))
        .collect();
    if !missing.is_empty() {
        msg += &format!("; missing: {}", missing.join(", "));
    }
    let unknown: Vec<String> =
        saved.iter().filter(|s| !table.iter().any(|v| v.value_reference == s.0)).map(|s| s.0.to_string()).collect();
    if !unknown.is_empty() {
        msg += &format!("; unknown value references: {}", unknown.join(", "));
    }
    Err(DecodeError(msg))
}

/// Write the model's part of a serialized state: its settable variables
/// (from the table), then its internal state (`save_state`), each length-prefixed.
pub fn save_model<M: FmuModel>(model: &M, out: &mut StateWriter) {
    let mut variables = StateWriter::default();
    write_variables(model, &mut variables);
    out.raw(&variables.bytes);
    let mut internal = StateWriter::default();
    let hidden: Vec<f64> = M::info().states.iter().filter(|s| s.hidden).map(|s| (s.get)(model)).collect();
    if !hidden.is_empty() {
        internal.f64s(&hidden);
    }
    model.save_state(&mut internal);
    out.raw(&internal.bytes);
}

/// Read what [`save_model`] wrote into a clone of `template` (nothing is
/// changed on failure): the settable variables, checked as fmi2SetXXX would
/// and written through the table's setters, then the internal state
/// (`load_state`, which rejects internal states the model could never reach).
pub fn load_model<M: FmuModel>(template: &M, input: &mut StateReader) -> Result<M, DecodeError> {
    let variables = input.raw()?;
    let internal = input.raw()?;
    let mut model = template.clone();
    let mut r = StateReader::new(variables);
    read_variables(&mut model, &mut r)?;
    r.finish()?;
    let mut r = StateReader::new(internal);
    let hidden: Vec<_> = M::info().states.iter().filter(|s| s.hidden).collect();
    if !hidden.is_empty() {
        let x = r.f64s_exact(hidden.len())?;
        // The integrators never leave a non-finite state behind.
        if let Some(k) = x.iter().position(|x| !x.is_finite()) {
            return Err(DecodeError(format!("continuous state '{}' = {} rejected: not finite", hidden[k].name, x[k])));
        }
        for (state, x) in hidden.iter().zip(x) {
            (state.set)(&mut model, x);
        }
    }
    model.load_state(&mut r)?;
    r.finish()?;
    Ok(model)
}

#[repr(C)]
#[derive(Clone)]
pub struct Snapshot<M: FmuModel> {
    magic: u64,
    tag: u64,
    pub(crate) state: MachineState,
    pub(crate) model: M,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) interface: Interface,
    pub(crate) solver: SolverState,
}

impl<M: FmuModel> Snapshot<M> {
    pub fn of(instance: &Instance<M>) -> Self {
        Snapshot {
            magic: SNAPSHOT_MAGIC,
            tag: model_tag::<M>(),
            state: instance.state,
            model: instance.model.clone(),
            time: instance.time,
            start_time: instance.start_time,
            stop_time: instance.stop_time,
            interface: instance.interface,
            solver: instance.solver.clone(),
        }
    }

    pub fn restore_into(&self, instance: &mut Instance<M>) {
        instance.state = self.state;
        instance.model = self.model.clone();
        instance.time = self.time;
        instance.start_time = self.start_time;
        instance.stop_time = self.stop_time;
        instance.solver.clone_from(&self.solver);
        let t = instance.model_time();
        instance.model.set_time(t);
        // Saved after a refresh, or rebuilt by load_state: current.
        (instance.stale_outputs, instance.states_changed) = (0, false);
    }

    /// Envelope: magic, format, GUID, payload, FNV-1a checksum of all before.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = StateWriter::default();
        payload.u8(self.state.code());
        payload.f64(self.time);
        payload.f64(self.start_time);
        payload.bool(self.stop_time.is_some());
        payload.f64(self.stop_time.unwrap_or(0.0));
        save_model(&self.model, &mut payload);
        // The layer's own part after the model's: interface and solver.
        payload.u8(match self.interface {
            Interface::ModelExchange => 0,
            Interface::CoSimulation => 1,
        });
        payload.u64(self.solver.steps);
        payload.f64(self.solver.time);
        payload.bool(self.solver.terminate_requested);
        payload.f64s(&self.solver.previous_indicators);

        let mut w = StateWriter::default();
        w.bytes.extend_from_slice(SERIAL_MAGIC);
        w.u32(SERIAL_FORMAT);
        w.raw(M::info().guid.as_bytes());
        w.raw(&payload.bytes);
        let checksum = fnv1a64(&w.bytes);
        w.u64(checksum);
        w.bytes
    }

    /// Parse and check a buffer from `serialize`, possibly written by another
    /// process. `template` provides the model to load into (a clone of the
    /// current one), so nothing is trusted or changed on failure.
    pub fn deserialize(bytes: &[u8], template: &M) -> Result<Self, DecodeError> {
        if bytes.len() < SERIAL_MAGIC.len() + 4 + 8 || &bytes[..8] != SERIAL_MAGIC {
            return Err(DecodeError("not a serialized FMU state of this exporter".into()));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let checksum = u64::from_le_bytes(tail.try_into().unwrap());
        if fnv1a64(body) != checksum {
            return Err(DecodeError("checksum mismatch: the buffer is corrupt".into()));
        }
        let mut r = StateReader::new(&body[8..]);
        let format = r.u32()?;
        if format != SERIAL_FORMAT {
            return Err(DecodeError(format!("format version {format}, this FMU reads {SERIAL_FORMAT}")));
        }
        let guid = r.raw()?;
        if guid != M::info().guid.as_bytes() {
            return Err(DecodeError(format!(
                "state of another model (GUID {}), this is {} {}",
                String::from_utf8_lossy(guid),
                M::MODEL_IDENTIFIER,
                M::info().guid
            )));
        }
        let payload = r.raw()?;
        r.finish()?;
        let mut p = StateReader::new(payload);
        let state_bit = p.u8()?;
        let state = MachineState::from_code(state_bit)
            .filter(|s| *s != MachineState::Fatal)
            .ok_or_else(|| DecodeError(format!("invalid machine state {state_bit}")))?;
        let time = p.f64()?;
        let start_time = p.f64()?;
        let has_stop = p.bool()?;
        let stop = p.f64()?;
        let model = load_model(template, &mut p)?;
        let interface = match p.u8()? {
            0 => Interface::ModelExchange,
            1 => Interface::CoSimulation,
            other => return Err(DecodeError(format!("invalid interface {other}"))),
        };
        use MachineState as S;
        let foreign = match interface {
            Interface::CoSimulation => matches!(state, S::EventMode | S::ContinuousTimeMode),
            Interface::ModelExchange => matches!(state, S::StepComplete | S::StepFailed | S::StepCanceled),
        };
        if foreign {
            return Err(DecodeError(format!("machine state {state:?} does not occur in {interface:?}")));
        }
        let solver_steps = p.u64()?;
        let solver_time = p.f64()?;
        let terminate_requested = p.bool()?;
        let previous_indicators = p.f64s_exact(M::EVENT_INDICATORS)?;
        if !solver_time.is_finite() || previous_indicators.iter().any(|z| !z.is_finite()) {
            return Err(DecodeError("non-finite solver state".into()));
        }
        if !time.is_finite() || !start_time.is_finite() || (has_stop && !stop.is_finite()) {
            return Err(DecodeError("non-finite time".into()));
        }
        p.finish()?;
        let after_initialization = matches!(
            state,
            S::StepComplete | S::StepFailed | S::StepCanceled | S::Terminated | S::EventMode | S::ContinuousTimeMode
        );
        model.check_restored(after_initialization)?;
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            tag: model_tag::<M>(),
            state,
            model,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            interface,
            solver: SolverState { steps: solver_steps, time: solver_time, previous_indicators, terminate_requested },
        })
    }
}
