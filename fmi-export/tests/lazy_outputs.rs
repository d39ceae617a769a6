//! Outputs are refreshed lazily: fmi2SetXXX marks them stale, and the model's
//! `update_outputs` runs once when a get, a step or a saved state needs them.
//! A model here counts its evaluations.

use fmi_export::core::instance::Instance;
use fmi_export::core::logging::Logger;
use fmi_export::{
    field, model_info, DecodeError, FmuModel, ModelError, StateReader, StateWriter, StepOutputs, Table, Variable,
};
use std::ffi::CString;

/// y = a u + x, x' = u; `evaluations` counts update_outputs calls.
#[derive(Clone, Debug, Default)]
struct Counted {
    a: f64,
    u: f64,
    x: f64,
    y: f64,
    evaluations: u64,
}

impl FmuModel for Counted {
    const MODEL_IDENTIFIER: &'static str = "Counted";
    const MODEL_NAME: &'static str = "Counted";
    const DESCRIPTION: &'static str = "counts its output evaluations";

    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.parameter("a", 1, "1", "gain", field!(a));
        t.input("u", 2, "m", "input", field!(u));
        t.output("y", 3, "m", "a u + x", &["u"], |m| m.y).initially(&["a", "u"]);
        t.into_vec()
    }

    model_info!(Counted);

    fn update_outputs(&mut self) {
        self.y = self.a * self.u + self.x;
        self.evaluations += 1;
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        // The layer hands over current outputs: y must match the inputs.
        assert_eq!(self.y, self.a * self.u + self.x, "do_step saw stale outputs");
        self.x += h * self.u;
        self.update_outputs();
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.x);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.x = input.f64()?;
        self.update_outputs();
        Ok(())
    }
}

/// A co-simulation instance of `M` in Step Complete, its input (value
/// reference 1) set to 2 before initialization.
fn initialized<M: FmuModel>(name: &str) -> Instance<M> {
    let mut inst = Instance::<M>::new(
        CString::new(name).unwrap(),
        Logger::silent(),
        fmi_export::Interface::CoSimulation,
        &fmi_export::fmi2::NAMES,
    );
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_real(&[1], &[2.0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

fn running() -> Instance<Counted> {
    initialized("lazy")
}

fn y(inst: &mut Instance<Counted>) -> f64 {
    let mut out = [0.0];
    inst.get_real(&[3], &mut out).unwrap();
    out[0]
}

#[test]
fn six_sets_then_a_get_evaluate_once() {
    let mut inst = running();
    let before = inst.model().evaluations;
    for k in 0..6 {
        inst.set_real(&[2], &[k as f64]).unwrap();
    }
    assert_eq!(inst.model().evaluations, before, "a set must not evaluate the outputs");
    assert_eq!(y(&mut inst), 2.0 * 5.0, "the get sees the last set");
    assert_eq!(inst.model().evaluations, before + 1);
    assert_eq!(y(&mut inst), 10.0);
    assert_eq!(inst.model().evaluations, before + 1, "a second get reads the same outputs");
}

#[test]
fn a_step_after_sets_starts_from_current_outputs() {
    let mut inst = running();
    inst.set_real(&[2], &[3.0]).unwrap();
    inst.do_step(0.0, 0.5).unwrap(); // the model asserts that y matches u
    assert_eq!(y(&mut inst), 2.0 * 3.0 + 1.5);
}

#[test]
fn in_initialization_mode_a_get_sees_every_set() {
    let mut inst = Instance::<Counted>::new(
        CString::new("lazy").unwrap(),
        Logger::silent(),
        fmi_export::Interface::CoSimulation,
        &fmi_export::fmi2::NAMES,
    );
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[1, 2], &[3.0, 5.0]).unwrap();
    assert_eq!(y(&mut inst), 15.0);
    inst.set_real(&[2], &[1.0]).unwrap();
    assert_eq!(y(&mut inst), 3.0);
}

/// y = a u + x (depends on u), z = x (on no input), v = w + x (on w),
/// x' = u; its step leaves the outputs to the layer, and checks that the
/// outputs it starts from are those of its inputs; `evaluations` counts
/// update_outputs calls.
#[derive(Clone, Debug, Default)]
struct Deferring {
    a: f64,
    u: f64,
    w: f64,
    x: f64,
    y: f64,
    z: f64,
    v: f64,
    evaluations: u64,
}

impl Deferring {
    fn outputs_current(&self) -> bool {
        (self.y, self.z, self.v) == (self.a * self.u + self.x, self.x, self.w + self.x)
    }
}

impl FmuModel for Deferring {
    const MODEL_IDENTIFIER: &'static str = "Deferring";
    const MODEL_NAME: &'static str = "Deferring";
    const DESCRIPTION: &'static str = "leaves its outputs to the layer after a step";

    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.parameter("a", 1, "1", "gain", field!(a));
        t.input("u", 2, "m", "input", field!(u));
        t.input("w", 5, "m", "another input", field!(w));
        t.output("y", 3, "m", "a u + x", &["u"], |m| m.y).initially(&["a", "u"]);
        t.output("z", 4, "m", "x", &[], |m| m.z).initially(&[]);
        t.output("v", 6, "m", "w + x", &["w"], |m| m.v).initially(&["w"]);
        t.into_vec()
    }

    model_info!(Deferring);

    fn update_outputs(&mut self) {
        (self.y, self.z, self.v) = (self.a * self.u + self.x, self.x, self.w + self.x);
        self.evaluations += 1;
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        self.do_step_deferring_outputs(t, h)?;
        self.update_outputs();
        Ok(())
    }

    fn do_step_deferring_outputs(&mut self, _t: f64, h: f64) -> Result<StepOutputs, ModelError> {
        // The step may use the outputs' evaluation: it must be of these inputs and state.
        assert!(self.outputs_current(), "the step starts from stale outputs: {self:?}");
        self.x += h * self.u;
        Ok(StepOutputs::Stale)
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.x);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.x = input.f64()?;
        self.update_outputs();
        Ok(())
    }
}

fn deferring() -> Instance<Deferring> {
    initialized("deferring")
}

fn read(inst: &mut Instance<Deferring>, vr: u32) -> f64 {
    let mut out = [0.0];
    inst.get_real(&[vr], &mut out).unwrap();
    out[0]
}

/// A Gauss-Seidel master (set, get, step): one evaluation per step, the
/// get's, which the step starts from.
#[test]
fn in_the_gauss_seidel_order_each_step_costs_one_evaluation() {
    let mut inst = deferring();
    let before = inst.model().evaluations;
    let mut x = 0.0;
    for k in 0..10 {
        let u = 0.5 + k as f64;
        inst.set_real(&[2, 5], &[u, -u]).unwrap();
        assert_eq!(read(&mut inst, 3), 2.0 * u + x, "step {k}: y at the inputs just set");
        inst.do_step(k as f64 * 0.1, 0.1).unwrap();
        x += 0.1 * u;
        assert_eq!(inst.model().evaluations, before + k + 1, "step {k}: the step evaluated again");
    }
    // After a step nothing is current: the next read evaluates (the new state).
    assert_eq!(read(&mut inst, 4), x);
    assert_eq!(inst.model().evaluations, before + 11);
}

/// A set marks stale only the outputs that depend on what it set.
#[test]
fn a_get_of_an_output_that_depends_on_none_of_the_inputs_set_does_not_evaluate() {
    let mut inst = deferring();
    read(&mut inst, 3);
    let before = inst.model().evaluations;
    inst.set_real(&[5], &[7.0]).unwrap();
    assert_eq!(read(&mut inst, 4), 0.0, "z = x");
    assert_eq!(read(&mut inst, 3), 0.0, "y = a u + x, u unchanged");
    assert_eq!(inst.model().evaluations, before, "neither z nor y depends on w");
    assert_eq!(read(&mut inst, 6), 7.0, "v = w + x");
    assert_eq!(inst.model().evaluations, before + 1);
    inst.set_real(&[2], &[3.0]).unwrap();
    assert_eq!(read(&mut inst, 6), 7.0, "v does not depend on u");
    assert_eq!(inst.model().evaluations, before + 1);
    // Several references in one call: one of them stale is enough.
    let mut out = [0.0; 3];
    inst.get_real(&[4, 6, 3], &mut out).unwrap();
    assert_eq!(out, [0.0, 7.0, 6.0]);
    assert_eq!(inst.model().evaluations, before + 2);
    // A parameter (tunable or not) may change anything.
    inst.set_real(&[5], &[1.0]).unwrap();
    inst.set_real(&[2], &[3.0]).unwrap();
    assert_eq!(read(&mut inst, 4), 0.0);
    assert_eq!(inst.model().evaluations, before + 2, "z depends on neither u nor w");
}

/// The step after a set starts from outputs evaluated at the inputs set,
/// however the set was made, and never from an earlier get's.
#[test]
fn a_set_after_the_get_makes_the_step_evaluate_again() {
    let mut inst = deferring();
    for (k, values) in [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]].iter().enumerate() {
        read(&mut inst, 3);
        let before = inst.model().evaluations;
        // fmi2SetReal's fast paths: one value, a few (the references
        // remembered), more than it remembers (the last of each counts).
        match k {
            0 => inst.set_real(&[2], &values[..1]).unwrap(),
            1 => inst.set_real(&[2, 5], values).unwrap(),
            _ => inst
                .set_real(&[2, 5, 2, 5, 2, 5, 2, 5, 2], &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, values[0]])
                .unwrap(),
        }
        // (The model asserts that its outputs are those of the inputs.)
        inst.do_step(k as f64 * 0.1, 0.1).unwrap();
        assert_eq!(inst.model().evaluations, before + 1, "call {k}: one evaluation before the step");
    }
}
