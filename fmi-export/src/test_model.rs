//! A tiny model for the export layer's own tests: dx/dt = -a x + u, exact
//! exponential step, with a gain output y = x, a Boolean, an Integer and an
//! Enumeration (items 1 and 3: not contiguous, so membership is checked).

use super::*;

#[derive(Clone, Debug, PartialEq)]
pub struct Decay {
    pub a: f64,
    pub x0: f64,
    pub x: f64,
    pub u: f64,
    pub n: i32,
    pub flag: bool,
    pub tunable_gain: f64,
    pub mode: i32,
}

/// The test model's enumeration type.
pub static MODE: EnumerationType = EnumerationType {
    name: "Mode",
    description: "how the test model runs",
    items: &[
        EnumerationItem { name: "slow", value: 1, description: "the default" },
        EnumerationItem { name: "fast", value: 3, description: "another item" },
    ],
};

impl Default for Decay {
    fn default() -> Self {
        Decay { a: 1.0, x0: 2.0, x: 2.0, u: 0.0, n: 3, flag: false, tunable_gain: 1.0, mode: 1 }
    }
}

impl FmuModel for Decay {
    const MODEL_IDENTIFIER: &'static str = "Decay";
    const MODEL_NAME: &'static str = "Decay test model";
    const DESCRIPTION: &'static str = "dx/dt = -a x + u";

    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.parameter("a", 0, "1/s", "decay rate", field!(a)).range(Some(0.0), None);
        t.parameter("x0", 1, "m", "initial state", field!(x0));
        t.input("u", 2, "m/s", "input", field!(u));
        t.output("x", 3, "m", "state", &[], |m| m.x).initially(&["x0"]);
        t.output("y", 4, "m", "gain times state", &["u"], |m| m.tunable_gain * m.x).initially(&["x0", "gain"]);
        t.tunable("gain", 5, "1", "tunable gain", field!(tunable_gain));
        t.integer_parameter("n", 6, "an integer parameter", field!(n)).range(Some(1.0), Some(100.0));
        t.enumeration_parameter("mode", 8, &MODE, "an enumeration parameter", field!(mode));
        t.boolean_parameter("flag", 7, "a boolean parameter; true makes do_step panic", field!(flag));
        t.into_vec()
    }

    model_info!(Decay);

    fn update_initial_unknowns(&mut self) {
        self.x = self.x0;
    }

    fn exit_initialization(&mut self, _start: f64) -> Result<(), ModelError> {
        if self.x0 < 0.0 {
            return Err(ModelError(format!("x0 = {} must not be negative", self.x0)));
        }
        self.x = self.x0;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        if self.flag {
            panic!("deliberate panic for the test");
        }
        let next = if self.a > 0.0 {
            let e = (-self.a * h).exp();
            self.x * e + self.u / self.a * (1.0 - e)
        } else {
            self.x + self.u * h
        };
        if next > 1e6 {
            return Err(ModelError("x passed 1e6".into()));
        }
        self.x = next;
        Ok(())
    }

    /// The state x (the layer saves the parameters and the input).
    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.x);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.x = input.f64()?;
        if !self.x.is_finite() {
            return Err(DecodeError(format!("state x = {} is not finite", self.x)));
        }
        Ok(())
    }
}

export_fmu!(Decay);
