//! The serialized FMU state of this exporter (its format, `snapshot.rs`, as
//! the tests' targeted edits need it; the same bytes for FMI 2.0 and FMI
//! 3.0): field offsets, the FNV-1a checksum written from its definition, and
//! what restoring a state must give.

use crate::fmi2::{fmi2Type, FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE};
use crate::reference::RefState;

/// The first bytes of a serialized state of this exporter (its format, as
/// the edits below need it; a changed format fails [`SerialLayout::parse`]
/// loudly rather than being misread).
pub const SERIAL_MAGIC: &[u8; 8] = b"FMI2STAT";

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3),
/// the checksum of the serialized state, written here from its definition
/// so that an edited state is re-sealed without the exporter's code.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// What the envelope of a serialized state says about the instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialMeta {
    pub state: RefState,
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
}

/// Offsets of the fields of a serialized state of this exporter
/// (`snapshot.rs`: magic, format, GUID, payload, FNV-1a checksum; in the
/// payload the machine state, the times, the settable variables and the
/// model's internal state).
#[derive(Debug, Clone)]
pub struct SerialLayout {
    pub format: usize,
    pub guid: std::ops::Range<usize>,
    pub payload_len: usize,
    pub state: usize,
    pub time: usize,
    pub start: usize,
    pub has_stop: usize,
    pub stop: usize,
    /// The settable variables' part: its length, its bytes.
    pub variables_len: usize,
    pub variables: std::ops::Range<usize>,
    /// The model's internal state (what its save_state writes).
    pub model_len: usize,
    pub model: std::ops::Range<usize>,
    /// The interface the state was taken in (0 Model Exchange, 1 co-simulation, as fmi2Type).
    pub interface: usize,
    pub checksum: usize,
}

/// One entry of the settable variables' part of a serialized state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SavedVariable {
    pub value_reference: u32,
    /// `snapshot::TAG_REAL`, `TAG_INTEGER` or `TAG_BOOLEAN`.
    pub tag: u8,
    /// Offset, in the whole buffer, of the entry (its u32 value reference;
    /// the tag follows, then the value at `at + 5`).
    pub at: usize,
}

impl SavedVariable {
    /// Offset of the value in the whole buffer.
    pub fn value_at(&self) -> usize {
        self.at + 5
    }
}

fn u64_at(b: &[u8], i: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?))
}
fn f64_at(b: &[u8], i: usize) -> f64 {
    f64::from_bits(u64_at(b, i).unwrap_or(0))
}

impl SerialLayout {
    pub fn parse(b: &[u8]) -> Option<SerialLayout> {
        if b.get(..8)? != SERIAL_MAGIC {
            return None;
        }
        let guid_len = usize::try_from(u64_at(b, 12)?).ok()?;
        let guid = 20..20usize.checked_add(guid_len)?;
        let payload_len = guid.end;
        let p = payload_len + 8;
        let plen = usize::try_from(u64_at(b, payload_len)?).ok()?;
        let variables_len = p + 26;
        let vlen = usize::try_from(u64_at(b, variables_len)?).ok()?;
        let variables = variables_len + 8..(variables_len + 8).checked_add(vlen)?;
        let model_len = variables.end;
        let mlen = usize::try_from(u64_at(b, model_len)?).ok()?;
        let model = model_len + 8..(model_len + 8).checked_add(mlen)?;
        let checksum = p.checked_add(plen)?;
        // After the model: the interface (1 byte), the solver's steps, time,
        // termination flag and event indicators (a counted f64 array).
        let indicators = usize::try_from(u64_at(b, model.end + 18)?).ok()?;
        if model.end + 26 + 8 * indicators != checksum || checksum + 8 != b.len() {
            return None;
        }
        Some(SerialLayout {
            format: 8,
            guid,
            payload_len,
            state: p,
            time: p + 1,
            start: p + 9,
            has_stop: p + 17,
            stop: p + 18,
            variables_len,
            variables,
            interface: model.end,
            model_len,
            model,
            checksum,
        })
    }

    /// `bytes` (a serialized state of this layout) with the model part
    /// replaced by `model`: the lengths and the checksum recomputed, so
    /// that only the model's own checks can reject it.
    pub fn with_model(&self, bytes: &[u8], model: &[u8]) -> Vec<u8> {
        let mut b = bytes[..self.model_len].to_vec();
        b.extend_from_slice(&(model.len() as u64).to_le_bytes());
        b.extend_from_slice(model);
        b.extend_from_slice(&bytes[self.model.end..self.checksum]);
        let payload_len = (b.len() - self.state) as u64;
        b[self.payload_len..self.payload_len + 8].copy_from_slice(&payload_len.to_le_bytes());
        let sum = fnv1a64(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// `bytes` with the f64 at byte `offset` of the model part replaced by
    /// `value`, the checksum recomputed.
    pub fn with_model_f64(&self, bytes: &[u8], offset: usize, value: f64) -> Vec<u8> {
        let mut model = bytes[self.model.clone()].to_vec();
        model[offset..offset + 8].copy_from_slice(&value.to_bits().to_le_bytes());
        self.with_model(bytes, &model)
    }

    /// The entries of the settable variables' part, in order (`None` if it
    /// does not parse).
    pub fn saved_variables(&self, b: &[u8]) -> Option<Vec<SavedVariable>> {
        use fmi_export::core::snapshot::{TAG_BOOLEAN, TAG_INTEGER, TAG_REAL};
        let part = b.get(self.variables.clone())?;
        let n = u32::from_le_bytes(part.get(..4)?.try_into().ok()?);
        let mut i = 4;
        let mut out = Vec::new();
        for _ in 0..n {
            let value_reference = u32::from_le_bytes(part.get(i..i + 4)?.try_into().ok()?);
            let tag = *part.get(i + 4)?;
            let width = match tag {
                TAG_REAL => 8,
                TAG_INTEGER => 4,
                TAG_BOOLEAN => 1,
                _ => return None,
            };
            out.push(SavedVariable { value_reference, tag, at: self.variables.start + i });
            i += 5 + width;
        }
        (i == part.len()).then_some(out)
    }

    /// The saved entry of value reference `vr`.
    pub fn saved_variable(&self, b: &[u8], vr: u32) -> Option<SavedVariable> {
        self.saved_variables(b)?.into_iter().find(|v| v.value_reference == vr)
    }

    /// `bytes` with `patch` written at offset `at` (in the whole buffer),
    /// the checksum recomputed (for edits that keep every length).
    pub fn patched(&self, bytes: &[u8], at: usize, patch: &[u8]) -> Vec<u8> {
        let mut b = bytes.to_vec();
        b[at..at + patch.len()].copy_from_slice(patch);
        self.fix_checksum(&mut b);
        b
    }

    /// Recompute the checksum after a patch.
    pub fn fix_checksum(&self, b: &mut [u8]) {
        let sum = fnv1a64(&b[..self.checksum]);
        b[self.checksum..].copy_from_slice(&sum.to_le_bytes());
    }

    /// What restoring these bytes must give: `None` when the standard's
    /// invariants or the format reject it (a state that cannot be restored:
    /// Fatal or no state; non-finite times; an invalid boolean).
    pub fn meta(&self, b: &[u8]) -> Option<SerialMeta> {
        let state = RefState::from_serialized(b[self.state]).filter(|s| *s != RefState::Fatal)?;
        // A state of the other interface's state machine cannot be restored.
        use RefState::*;
        let foreign = match b[self.interface] as fmi2Type {
            FMI2_CO_SIMULATION => matches!(state, EventMode | ContinuousTimeMode),
            FMI2_MODEL_EXCHANGE => matches!(state, StepComplete | StepFailed | StepCanceled),
            _ => true,
        };
        if foreign {
            return None;
        }
        let (time, start, stop) = (f64_at(b, self.time), f64_at(b, self.start), f64_at(b, self.stop));
        let stop = match b[self.has_stop] {
            0 => None,
            1 => Some(stop),
            _ => return None,
        };
        if !time.is_finite() || !start.is_finite() || stop.is_some_and(|s| !s.is_finite()) {
            return None;
        }
        Some(SerialMeta { state, time, start, stop })
    }
}
