//! Outputs are refreshed lazily: fmi2SetXXX marks them stale, and the model's
//! `update_outputs` runs once when a get, a step or a saved state needs them.
//! A model here counts its evaluations.

use fmi_export::core::instance::Instance;
use fmi_export::core::logging::Logger;
use fmi_export::{model_info, DecodeError, FmuModel, ModelError, StateReader, StateWriter, Table, Variable};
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
        t.parameter("a", 1, "1", "gain", |m| m.a, |m, v| m.a = v);
        t.input("u", 2, "m", "input", |m| m.u, |m, v| m.u = v);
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

fn running() -> Instance<Counted> {
    let mut inst = Instance::<Counted>::new(
        CString::new("lazy").unwrap(),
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
