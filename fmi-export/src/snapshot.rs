//! FMU state: in-memory snapshots (fmi2Get/SetFMUstate) and their serialized
//! form (versioned bytes without pointers, checked on load).

use crate::bytes::{fnv1a64, DecodeError, StateReader, StateWriter};
use crate::instance::{model_tag, Instance, Interface};
use crate::integrator::SolverState;
use crate::model::FmuModel;
use crate::state_machine::MachineState;

/// A restored state must satisfy what fmi2SetXXX enforces: every settable
/// Real finite, every settable value within its range. (Outputs may be
/// non-finite for extreme admissible inputs, and a state the FMU saved must
/// restore; each model checks its own internal states in `load_state`.)
fn check_values<M: FmuModel>(model: &M) -> Result<(), DecodeError> {
    use crate::variables::Access;
    for var in M::info().variables() {
        let value = match var.access {
            Access::Real { get, set: Some(_) } => get(model),
            Access::Integer { get, set: Some(_) } => get(model) as f64,
            _ => continue,
        };
        if !value.is_finite() {
            return Err(DecodeError(format!("'{}' = {value} is not finite", var.name)));
        }
        if let Err(allowed) = var.check_value(value) {
            return Err(DecodeError(format!("'{}' = {value} {allowed}", var.name)));
        }
    }
    Ok(())
}

/// Written first in every snapshot so a foreign pointer is recognised.
pub const SNAPSHOT_MAGIC: u64 = 0x4655_534e_4150_5332; // "FUSNAPS2"

/// The first bytes of every serialized state.
pub const SERIAL_MAGIC: &[u8; 8] = b"FMI2STAT";
/// Bump when the layout changes; older buffers are then rejected, not misread.
pub const SERIAL_FORMAT: u32 = 1;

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
        // Saved after a refresh, or rebuilt by load_state: current.
        instance.outputs_stale = false;
    }

    /// Envelope: magic, format, GUID, payload, FNV-1a checksum of all before.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = StateWriter::default();
        payload.u8(self.state.code());
        payload.f64(self.time);
        payload.f64(self.start_time);
        payload.bool(self.stop_time.is_some());
        payload.f64(self.stop_time.unwrap_or(0.0));
        let mut model = StateWriter::default();
        self.model.save_state(&mut model);
        payload.raw(&model.bytes);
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
        let model_bytes = p.raw()?;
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
        let mut model = template.clone();
        let mut mr = StateReader::new(model_bytes);
        model.load_state(&mut mr)?;
        mr.finish()?;
        check_values(&model)?;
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
