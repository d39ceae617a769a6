//! Which values a set makes stale, from the variable table's declared
//! dependencies (ModelStructure/Outputs and Derivatives: checked by
//! `describe::validate_table`, and against the running FMU by fmi-testing),
//! so that a get of an output that depends on none of the inputs set since
//! the outputs were last computed reads them without recomputing.
//!
//! Each output or state derivative that declares its dependencies gets a bit
//! of a [`StaleBits`] mask (the first 63 of them; any beyond share the last
//! bit). The last bit also stands for every other variable (locals,
//! parameters, ...): nothing says what those depend on, so every set marks it.
//! A set of an input marks the bits of the variables that depend on it; a set
//! of anything else (a parameter, a start value), and everything besides a
//! set (a step, new states, time, an event), marks all bits.

use crate::core::variables::{Causality, Variable};

/// One bit per tracked variable, 1 where its value may be stale.
pub type StaleBits = u64;

/// Every value may be stale.
pub const ALL: StaleBits = u64::MAX;

/// The bit shared by the variables without a bit of their own.
const SHARED: StaleBits = 1 << 63;

/// Per value reference: the bits a read waits for, and the bits a set marks.
pub struct Dependents {
    /// `reads[vr]`: the bit of `vr` (or [`SHARED`]).
    pub reads: Vec<StaleBits>,
    /// `sets[vr]`: what a set of `vr` makes stale while stepping.
    pub sets: Vec<StaleBits>,
}

impl Dependents {
    /// From the table (value references up to `max_vr`); unused references
    /// read and mark everything.
    pub fn of<M>(variables: &[Variable<M>], max_vr: usize) -> Self {
        let mut reads = vec![ALL; max_vr + 1];
        let mut sets = vec![ALL; max_vr + 1];
        let mut next_bit = 0;
        for v in variables {
            reads[v.value_reference as usize] = if v.depends_on.is_some() && next_bit < 63 {
                next_bit += 1;
                1 << (next_bit - 1)
            } else {
                SHARED
            };
        }
        for input in variables.iter().filter(|v| v.causality == Causality::Input) {
            let dependents = variables
                .iter()
                .filter(|v| v.depends_on.is_some_and(|deps| deps.contains(&input.name)))
                .fold(SHARED, |bits, v| bits | reads[v.value_reference as usize]);
            sets[input.value_reference as usize] = dependents;
        }
        Dependents { reads, sets }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;
    use crate::FmuModel;

    fn of_decay() -> (Dependents, Vec<Variable<Decay>>) {
        let vars = Decay::variable_table();
        let max_vr = vars.iter().map(|v| v.value_reference).max().unwrap() as usize;
        (Dependents::of(&vars, max_vr), vars)
    }

    /// A set of an input marks exactly the variables whose declared
    /// dependencies name it (and the shared bit); a parameter marks all.
    #[test]
    fn an_input_marks_its_dependents_and_a_parameter_everything() {
        let (d, vars) = of_decay();
        let mut checked_inputs = 0;
        for input in vars.iter().filter(|v| v.causality == Causality::Input) {
            for v in &vars {
                let depends = v.depends_on.is_some_and(|deps| deps.contains(&input.name));
                let marked = d.sets[input.value_reference as usize] & d.reads[v.value_reference as usize] != 0;
                let tracked = d.reads[v.value_reference as usize] != SHARED;
                assert_eq!(marked, depends || !tracked, "set {} -> read {}", input.name, v.name);
            }
            checked_inputs += 1;
        }
        assert!(checked_inputs > 0);
        for p in vars.iter().filter(|v| v.causality == Causality::Parameter) {
            assert_eq!(d.sets[p.value_reference as usize], ALL, "{}", p.name);
        }
        // The outputs have bits of their own, all different.
        let outputs: Vec<StaleBits> =
            vars.iter().filter(|v| v.depends_on.is_some()).map(|v| d.reads[v.value_reference as usize]).collect();
        assert!(outputs.len() >= 2, "{outputs:?}");
        for (i, a) in outputs.iter().enumerate() {
            assert_eq!(a.count_ones(), 1);
            assert!(outputs[i + 1..].iter().all(|b| a != b), "{outputs:?}");
        }
    }

    /// Past 63 tracked variables the rest share the last bit, which every
    /// set marks: never a stale read, only a recomputation more.
    #[test]
    fn beyond_63_tracked_variables_the_rest_share_the_bit_every_set_marks() {
        let mut t = crate::core::variables::Table::<Decay>::default();
        t.input("u", 0, "1", "input", crate::field!(u));
        for vr in 1..=70 {
            t.output("y", vr, "1", "output", &[], |_| 0.0);
        }
        let d = Dependents::of(&t.into_vec(), 70);
        assert_eq!(d.reads[1], 1);
        assert_eq!(d.reads[63], 1 << 62);
        assert_eq!(d.reads[64], SHARED);
        assert_eq!(d.reads[70], SHARED);
        assert_eq!(d.sets[0], SHARED, "no output depends on u");
    }
}
