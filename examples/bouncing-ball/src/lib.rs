//! BouncingBall: a ball dropped from 1 m that bounces (a state event at
//! h = 0, handled by event iteration), ported from the Modelica Reference
//! FMUs (v0.0.41) to the `fmi-export` layer. Equations and the event only.

use fmi_export::{
    export_fmu, field, model_info, CoSimulation, EventUpdate, Experiment, FmuModel, ModelError, Table, Variable,
};

/// The Reference FMU's fixed solver step (config.h `FIXED_SOLVER_STEP`).
pub const FIXED_SOLVER_STEP: f64 = 1e-3;
/// Below this rebound speed the ball stops bouncing.
pub const V_MIN: f64 = 0.1;
/// The event indicator's hysteresis just below the floor.
pub const EVENT_EPSILON: f64 = 1e-10;

#[derive(Debug, Clone, PartialEq)]
pub struct BouncingBall {
    /// Position of the ball, m.
    pub h: f64,
    /// Velocity of the ball, m/s.
    pub v: f64,
    /// Gravity acting on the ball, m/s2 (set to 0 when the ball comes to rest).
    pub g: f64,
    /// Coefficient of restitution.
    pub e: f64,
}

impl Default for BouncingBall {
    fn default() -> Self {
        BouncingBall { h: 1.0, v: 0.0, g: -9.81, e: 0.7 }
    }
}

impl BouncingBall {
    /// The event indicator: h, held just below 0 while the ball leaves the
    /// floor (h in (-eps, 0] and v > 0), so it does not cross zero twice.
    pub fn indicator(&self) -> f64 {
        if self.h > -EVENT_EPSILON && self.h <= 0.0 && self.v > 0.0 {
            -EVENT_EPSILON
        } else {
            self.h
        }
    }
}

impl FmuModel for BouncingBall {
    const MODEL_IDENTIFIER: &'static str = "BouncingBall";
    const MODEL_NAME: &'static str = "BouncingBall";
    const DESCRIPTION: &'static str = "This model calculates the trajectory, over time, of a ball dropped from a \
        height of 1 m (Modelica Reference FMUs v0.0.41, ported to Rust)";
    const CO_SIMULATION: CoSimulation = CoSimulation::Euler { step: FIXED_SOLVER_STEP };
    const EVENT_INDICATORS: usize = 1;

    // Value references as in the Reference FMU: time 0, h 1, der(h) 2, v 3, der(v) 4, g 5, e 6, v_min 7.
    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.independent("time", 0, "s", "Simulation time");
        t.state_output("h", 1, "m", "Position of the ball", field!(h));
        t.derivative("der(h)", 2, "m/s", "Derivative of h", "h", &["v"], |m| m.v).initially(&["v"]);
        t.state_output("v", 3, "m/s", "Velocity of the ball", field!(v));
        t.derivative("der(v)", 4, "m/s2", "Derivative of v", "v", &[], |m| m.g).initially(&["g"]);
        t.parameter("g", 5, "m/s2", "Gravity acting on the ball", field!(g));
        t.tunable("e", 6, "1", "Coefficient of restitution", field!(e)).range(Some(0.5), Some(1.0));
        t.constant("v_min", 7, "m/s", "Velocity below which the ball stops bouncing", |_| V_MIN);
        t.into_vec()
    }

    model_info!(BouncingBall);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 3.0, step_size: 1e-2 }
    }

    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = self.indicator();
    }

    /// The bounce: on the floor and falling, the ball restarts just above
    /// it (so the indicator does not cross again) with the speed reversed
    /// and reduced by e; below v_min it comes to rest.
    fn event_update(&mut self, _t: f64) -> Result<EventUpdate, ModelError> {
        let bounced = self.h <= 0.0 && self.v < 0.0;
        if bounced {
            self.h = f64::MIN_POSITIVE;
            self.v = -self.v * self.e;
            if self.v < V_MIN {
                self.v = 0.0;
                self.g = 0.0;
            }
        }
        Ok(EventUpdate { values_of_continuous_states_changed: bounced, ..EventUpdate::default() })
    }
}

export_fmu!(BouncingBall);
