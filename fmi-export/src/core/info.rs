//! What is derived once per model from its variable table: the value-reference
//! index and fast-path tables, and the token and description a front-end
//! writes from it (passed in: the core writes no XML).

use crate::core::model::FmuModel;
use crate::core::staleness::{Dependents, StaleBits};
use crate::core::table;
use crate::core::variables::{Access, Causality, SetPhase, Variable};

/// The getter of a Real variable.
type RealGetter<M> = fn(&M) -> f64;

/// A Real variable as the fast path of fmi2SetReal sees it in one phase:
/// its setter, what a set of it makes stale while stepping
/// ([`Dependents::sets`]) and the values it accepts, [min, max]: its range,
/// +-f64::MAX where the table gives none (so the test rejects infinities and
/// NaN), and empty (min = +inf, max = -inf) where the variable may not be
/// set in the phase, has no setter, or is no Real.
pub struct RealSetter<M> {
    pub set: fn(&mut M, f64),
    pub min: f64,
    pub max: f64,
    pub marks: StaleBits,
}

impl<M> Clone for RealSetter<M> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M> Copy for RealSetter<M> {}

impl<M> RealSetter<M> {
    /// Accepts nothing.
    const REJECT: RealSetter<M> =
        RealSetter { set: keep::<M>, min: f64::INFINITY, max: f64::NEG_INFINITY, marks: crate::core::staleness::ALL };

    /// Whether `x` may be written: what the general path of fmi2SetReal
    /// accepts (settable now, finite, within the range).
    #[inline]
    pub fn accepts(&self, x: f64) -> bool {
        x >= self.min && x <= self.max
    }
}

/// The setter of [`RealSetter::REJECT`], and a placeholder in the fast path
/// of fmi2SetReal (never called for a value).
pub(crate) fn keep<M>(_: &mut M, _: f64) {}

/// A continuous state as the layer reads and writes it (from its row).
pub struct State<M> {
    /// Its row's name.
    pub name: &'static str,
    pub get: fn(&M) -> f64,
    pub set: fn(&mut M, f64),
    /// Whether its row has no setter for the master, so the layer saves it
    /// with the FMU state itself (the settable ones are saved as variables).
    pub hidden: bool,
}

pub struct ModelInfo<M: FmuModel> {
    variables: Vec<Variable<M>>,
    /// The continuous states, in the order of the table's derivatives
    /// (fmi2GetContinuousStates).
    pub states: Vec<State<M>>,
    /// The state derivatives' getters, in the table's order.
    pub derivatives: Vec<RealGetter<M>>,
    /// The value reference of the independent variable (`time`), if the
    /// table has one: the layer answers its reads.
    pub time_vr: Option<u32>,
    /// `by_vr[vr]` = index into `variables` + 1, 0 where no variable has `vr`.
    by_vr: Vec<u32>,
    /// `real_getters[vr]`: the getter of the Real variable `vr` (the fast
    /// path of fmi2GetReal); `None` for other types and unused references.
    real_getters: Vec<Option<RealGetter<M>>>,
    /// `real_setters[phase][vr]`: the Real variable `vr` as fmi2SetReal's
    /// fast path sees it in `phase`; one entry more, which rejects, for the
    /// references past the last.
    real_setters: [Vec<RealSetter<M>>; 4],
    /// `integer_getters[vr]`: the getter of the Integer (or Enumeration)
    /// variable `vr` (the fast path of fmi2GetInteger).
    integer_getters: Vec<Option<fn(&M) -> i32>>,
    /// Per value reference, which stale outputs a read waits for and which a
    /// set marks (from the table's declared dependencies).
    dependents: Dependents,
    /// The GUID (FMI 2.0) / instantiationToken (FMI 3.0): one per build,
    /// checked by both APIs at instantiation.
    pub guid: String,
    /// The FMI 2.0 modelDescription.xml that `guid` was made from.
    pub xml: String,
}

/// Writes the description of a table, returning (GUID, XML).
pub type Describe<M> = fn(&[Variable<M>]) -> (String, String);

impl<M: FmuModel> ModelInfo<M> {
    /// Build from the table; `describe` writes the GUID and description. An
    /// inconsistent table is a programming error of the model, caught by
    /// `validate_table` in the model's own tests.
    pub fn build(variables: Vec<Variable<M>>, describe: Describe<M>) -> Self {
        if let Err(e) = table::validate_table(&variables) {
            panic!("{}: invalid variable table: {e}", M::MODEL_IDENTIFIER);
        }
        let max_vr = variables.iter().map(|v| v.value_reference).max().unwrap_or(0) as usize;
        let mut by_vr = vec![0u32; max_vr + 1];
        for (i, v) in variables.iter().enumerate() {
            by_vr[v.value_reference as usize] = i as u32 + 1;
        }
        let mut real_getters = vec![None; max_vr + 1];
        let mut real_setters: [Vec<RealSetter<M>>; 4] = Default::default();
        for table in &mut real_setters {
            *table = vec![RealSetter::REJECT; max_vr + 2];
        }
        let mut integer_getters = vec![None; max_vr + 1];
        let states = table::state_indices(&variables)
            .into_iter()
            .map(|i| {
                let v = &variables[i];
                let (get, settable) = match v.access {
                    Access::Real { get, set } => (get, set.is_some()),
                    _ => unreachable!("validate_table: a state is a Real"),
                };
                let set = v.state_set.expect("validate_table: a state has a setter");
                State { name: v.name, get, set, hidden: !settable }
            })
            .collect();
        let derivatives = variables
            .iter()
            .filter(|v| v.derivative_of.is_some())
            .filter_map(|v| match v.access {
                Access::Real { get, .. } => Some(get),
                _ => None,
            })
            .collect();
        let time_vr = variables.iter().find(|v| v.causality == Causality::Independent).map(|v| v.value_reference);
        let dependents = Dependents::of(&variables, max_vr);
        for v in &variables {
            if let Access::Integer { get, .. } = v.access {
                integer_getters[v.value_reference as usize] = Some(get);
            }
            if let Access::Real { get, set } = v.access {
                // (Time is the layer's: its reads take the general path.)
                if v.causality != Causality::Independent {
                    real_getters[v.value_reference as usize] = Some(get);
                }
                if let (Some(set), None) = (set, v.enumeration) {
                    // Finite bounds: x within them is finite.
                    let min = v.min.unwrap_or(f64::NEG_INFINITY).max(-f64::MAX);
                    let max = v.max.unwrap_or(f64::INFINITY).min(f64::MAX);
                    let marks = dependents.sets[v.value_reference as usize];
                    for phase in SetPhase::ALL.into_iter().filter(|&p| v.settable(p)) {
                        real_setters[phase as usize][v.value_reference as usize] = RealSetter { set, min, max, marks };
                    }
                }
            }
        }
        let (guid, xml) = describe(&variables);
        ModelInfo {
            variables,
            states,
            derivatives,
            time_vr,
            by_vr,
            real_getters,
            real_setters,
            integer_getters,
            dependents,
            guid,
            xml,
        }
    }

    /// The number of continuous states.
    #[inline]
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    pub fn variables(&self) -> &[Variable<M>] {
        &self.variables
    }

    #[inline]
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        match self.by_vr.get(vr as usize) {
            Some(&i) if i > 0 => Some(&self.variables[i as usize - 1]),
            _ => None,
        }
    }

    #[inline]
    pub fn real_getter(&self, vr: u32) -> Option<fn(&M) -> f64> {
        self.real_getters.get(vr as usize).copied().flatten()
    }

    #[inline]
    pub fn integer_getter(&self, vr: u32) -> Option<fn(&M) -> i32> {
        self.integer_getters.get(vr as usize).copied().flatten()
    }

    /// The Real `vr` as fmi2SetReal's fast path sees it in `phase` (one
    /// that rejects every value if it may not be set then).
    #[inline]
    pub fn real_setter(&self, phase: SetPhase, vr: u32) -> &RealSetter<M> {
        let table = &self.real_setters[phase as usize];
        // (Branch-free: past the last reference, the entry that rejects.)
        &table[(vr as usize).min(table.len() - 1)]
    }

    /// The stale bits a read of `vr` waits for (all for an unknown reference).
    #[inline]
    pub fn read_needs(&self, vr: u32) -> StaleBits {
        self.dependents.reads.get(vr as usize).copied().unwrap_or(crate::core::staleness::ALL)
    }

    /// The stale bits a set of `vr` marks while stepping.
    #[inline]
    pub fn set_marks(&self, vr: u32) -> StaleBits {
        self.dependents.sets.get(vr as usize).copied().unwrap_or(crate::core::staleness::ALL)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable<M>> {
        self.variables.iter().find(|v| v.name == name)
    }
}

#[cfg(test)]
mod tests {
    use crate::core::variables::{Access, SetPhase};
    use crate::test_model::Decay;
    use crate::FmuModel;

    /// The fast path of fmi2SetReal accepts exactly what the general path
    /// accepts: a Real with a setter, settable in the phase, finite, in range.
    #[test]
    fn real_setters_accept_what_the_variable_accepts() {
        let info = Decay::info();
        let values = [-1.0, 0.0, 0.5, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let mut fast_accepted = 0;
        for v in info.variables() {
            for phase in SetPhase::ALL {
                for x in values {
                    let general = matches!(v.access, Access::Real { set: Some(_), .. })
                        && v.settable(phase)
                        && x.is_finite()
                        && v.check_value(x).is_ok();
                    let fast = info.real_setter(phase, v.value_reference).accepts(x);
                    assert_eq!(fast, general, "{} = {x} in {phase:?}", v.name);
                    fast_accepted += fast as usize;
                }
            }
        }
        // a rejects -1 (min 0); u and gain are settable while stepping.
        assert!(fast_accepted > 20, "{fast_accepted}");
        for phase in SetPhase::ALL {
            for x in values {
                assert!(!info.real_setter(phase, 3).accepts(x), "the output x has no setter");
                assert!(!info.real_setter(phase, 99).accepts(x), "no variable has the reference 99");
                assert!(!info.real_setter(phase, u32::MAX).accepts(x));
            }
        }
    }
}
