//! The value references of an instance's last fmi2SetReal, with their
//! entries of the setter table: a master sets the same inputs every step, so
//! the fast path finds them by comparing references instead of looking each
//! up again. The entries depend on the model type's table and the phase
//! only, never on the instance's values: nothing else invalidates them.

use crate::core::info::ModelInfo;
use crate::core::info::RealSetter;
use crate::core::model::FmuModel;
use crate::core::staleness::StaleBits;
use crate::core::variables::SetPhase;

impl<M: FmuModel> Default for RecentSet<M> {
    fn default() -> Self {
        Self::new()
    }
}

/// The most references remembered (a master's inputs of one FMU, usually);
/// a call with more takes another path.
pub const CAPACITY: usize = 8;

pub struct RecentSet<M> {
    /// How many references are remembered (0: none yet).
    len: usize,
    phase: SetPhase,
    vrs: [u32; CAPACITY],
    /// Their entries' ranges and setters, side by side so that the check of
    /// the values runs without a branch per value.
    mins: [f64; CAPACITY],
    maxs: [f64; CAPACITY],
    setters: [fn(&mut M, f64); CAPACITY],
    /// What a set of all of them makes stale.
    marks: StaleBits,
}

impl<M: FmuModel> RecentSet<M> {
    pub fn new() -> Self {
        RecentSet {
            len: 0,
            phase: SetPhase::BeforeInitialization,
            vrs: [0; CAPACITY],
            mins: [f64::INFINITY; CAPACITY],
            maxs: [f64::NEG_INFINITY; CAPACITY],
            setters: [crate::core::info::keep::<M>; CAPACITY],
            marks: 0,
        }
    }

    /// Remember the entries of `vrs` (at most [`CAPACITY`]) in `phase`:
    /// compared with the last call's, looked up in `info` if they differ.
    #[inline]
    pub fn remember(&mut self, info: &ModelInfo<M>, phase: SetPhase, vrs: &[u32]) -> &Self {
        let n = vrs.len().min(CAPACITY);
        if !(self.len == n && self.phase == phase && self.holds(&vrs[..n])) {
            self.look_up(info, phase, &vrs[..n]);
        }
        self
    }

    /// Whether `vrs` (as many as remembered) are the references remembered:
    /// from 4 on, as two blocks of four (overlapping), otherwise one by one,
    /// without a branch per reference or a call to memcmp.
    #[inline]
    fn holds(&self, vrs: &[u32]) -> bool {
        let n = vrs.len();
        let block = |v: &[u32], from: usize| -> [u32; 4] { [v[from], v[from + 1], v[from + 2], v[from + 3]] };
        if n >= 4 {
            block(vrs, 0) == block(&self.vrs, 0) && block(vrs, n - 4) == block(&self.vrs, n - 4)
        } else {
            vrs.iter().zip(&self.vrs).fold(0, |d, (a, b)| d | (a ^ b)) == 0
        }
    }

    #[inline(never)]
    fn look_up(&mut self, info: &ModelInfo<M>, phase: SetPhase, vrs: &[u32]) {
        self.marks = 0;
        for (i, &vr) in vrs.iter().enumerate() {
            let entry: &RealSetter<M> = info.real_setter(phase, vr);
            (self.vrs[i], self.mins[i], self.maxs[i], self.setters[i]) = (vr, entry.min, entry.max, entry.set);
            self.marks |= entry.marks;
        }
        (self.len, self.phase) = (vrs.len(), phase);
    }

    /// Whether every value is acceptable for its reference
    /// ([`RealSetter::accepts`]), `values` in the order of the references.
    #[inline]
    pub fn accepts(&self, values: &[f64]) -> bool {
        let within = |((&x, &min), &max): ((&f64, &f64), &f64)| (x >= min) & (x <= max);
        values.iter().zip(&self.mins[..self.len]).zip(&self.maxs).fold(true, |ok, v| ok & within(v))
    }

    /// The setters, in the order of the references.
    #[inline]
    pub fn setters(&self) -> &[fn(&mut M, f64)] {
        &self.setters[..self.len]
    }

    /// What setting them all makes stale.
    #[inline]
    pub fn marks(&self) -> StaleBits {
        self.marks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;

    /// Whatever the calls before, the setters, ranges and marks are the
    /// table's for the references and phase of this call.
    #[test]
    fn what_is_remembered_is_the_tables_for_the_references_and_phase_asked() {
        let info = Decay::info();
        let mut recent = RecentSet::new();
        // (Before initialization a, x0, u and gain (0, 1, 2, 5) are settable,
        // each with its own setter; while stepping only u and gain.)
        let before = SetPhase::BeforeInitialization;
        let calls: [(SetPhase, &[u32]); 16] = [
            (SetPhase::Stepping, &[2, 5]),
            (SetPhase::Stepping, &[2, 5]),
            (SetPhase::Stepping, &[5, 2]),
            (SetPhase::Stepping, &[5]),
            (before, &[5]),
            (SetPhase::Stepping, &[0, 99, 2]),
            (SetPhase::Stepping, &[]),
            (before, &[0, 1, 2, 5, 0, 1]),
            (before, &[0, 1, 2, 5, 0, 2]),
            (before, &[0, 1, 2, 5, 1, 2]),
            (before, &[0, 1, 5, 5, 1, 2]),
            (before, &[1, 1, 5, 5, 1, 2]),
            (before, &[0, 1, 5, 5, 1, 2, 0, 1]),
            (before, &[0, 1, 5, 5, 1, 2, 0, 2]),
            (before, &[0, 1, 5, 5, 2, 2, 0, 2]),
            (before, &[1, 1, 5, 5, 2, 2, 0, 2]),
        ];
        let values = [-1.0, 0.0, 0.5, 1e300, f64::INFINITY, f64::NAN];
        for (phase, vrs) in calls {
            let recent = recent.remember(info, phase, vrs);
            assert_eq!(recent.setters().len(), vrs.len());
            let mut expected_marks = 0;
            for (&set, &vr) in recent.setters().iter().zip(vrs) {
                let entry = info.real_setter(phase, vr);
                assert!(std::ptr::fn_addr_eq(set, entry.set), "{vr} in {phase:?}");
                expected_marks |= entry.marks;
            }
            assert_eq!(recent.marks(), expected_marks, "{vrs:?} in {phase:?}");
            // The check of a call's values is each entry's.
            for x in values {
                let each: Vec<f64> = vrs.iter().map(|_| x).collect();
                let expected = vrs.iter().all(|&vr| info.real_setter(phase, vr).accepts(x));
                assert_eq!(recent.accepts(&each), expected, "{vrs:?} = {x} in {phase:?}");
            }
        }
    }
}
