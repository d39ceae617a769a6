//! AuvDepthPlant: the AUV depth dynamics of eq. (1) as an FMI 2.0
//! co-simulation FMU. Physics only; the FMI layer is `fmi-export`.

pub mod coefficients;
pub mod dynamics;

use coefficients::{Coefficients, Vehicle};

use dynamics::{Current, Servo, State};
use fmi_export::{
    export_fmu, field, model_info, CoSimulation, DecodeError, Experiment, FmuModel, ModelError, ParameterSet,
    ParameterValue, StateReader, Table, Variable,
};

/// The plant: coefficients, limits, initial conditions, state and input.
#[derive(Debug, Clone, PartialEq)]
pub struct AuvDepthPlant {
    pub k: Coefficients,
    /// Physical limit of the depth plane, rad: the input is clamped to it.
    pub delta_max: f64,
    /// Initial conditions (parameters v_0, alpha_0, ...).
    pub initial: State,
    pub state: State,
    /// The commanded deflection (input), rad, before clamping.
    pub delta_e: f64,
    /// Fin servo time constant, s; 0 = no servo (the clamped command acts at once).
    pub tau_delta: f64,
    /// Fin servo rate limit, rad/s; 0 = no limit.
    pub delta_rate_max: f64,
    /// The servo's position, rad (a state of the plant while the servo is on;
    /// starts at 0, the fin at neutral).
    pub servo_position: f64,
    /// The water current (inputs u_current, w_current), m/s; none by default.
    pub current: Current,
}

impl Default for AuvDepthPlant {
    fn default() -> Self {
        AuvDepthPlant {
            k: Vehicle::FORWARD_PLANE.coefficients(),
            delta_max: 30f64.to_radians(),
            initial: State::AT_REST_30,
            state: State::AT_REST_30,
            delta_e: 0.0,
            tau_delta: 0.0,
            delta_rate_max: 0.0,
            servo_position: 0.0,
            current: Current::default(),
        }
    }
}

impl AuvDepthPlant {
    /// The deflection actually applied: the input clamped to +-delta_max.
    pub fn applied_deflection(&self) -> f64 {
        // delta_max is range-checked on set and on restore; min/max cannot panic regardless.
        self.delta_e.min(self.delta_max).max(-self.delta_max)
    }

    /// The depth rate over ground, dy_e/dt = v sin(Theta) + w_current (what a
    /// differentiated pressure sensor measures; the current acts at once).
    pub fn depth_rate(&self) -> f64 {
        self.state.depth_rate() + self.current.w
    }

    /// The servo, if on (tau_delta > 0).
    pub fn servo(&self) -> Option<Servo> {
        (self.tau_delta > 0.0).then_some(Servo { tau: self.tau_delta, rate_max: self.delta_rate_max })
    }

    /// The deflection that acts in eq. (1): the clamped command without the
    /// servo, the servo's position with it.
    pub fn delta_applied(&self) -> f64 {
        self.delta_applied_at(self.servo_position)
    }

    /// [`AuvDepthPlant::delta_applied`] with the servo at `servo_position`.
    #[inline]
    fn delta_applied_at(&self, servo_position: f64) -> f64 {
        if self.servo().is_some() {
            servo_position
        } else {
            self.applied_deflection()
        }
    }

    /// The right-hand side of eq. (1) and of the servo, in the order of
    /// the state rows (v, alpha, omega_z1, theta, y_e, x_e, servo_position): eq. (1) sees the deflection that
    /// acts (`delta_applied`), the current carries the vehicle; without the
    /// servo its position stays put.
    pub fn state_derivatives(&self) -> [f64; 7] {
        self.derivatives_of(&self.state, self.servo_position)
    }

    /// [`AuvDepthPlant::state_derivatives`] at the state `x` and servo position
    /// (the RK4 stages evaluate it without storing their states).
    #[inline]
    fn derivatives_of(&self, x: &State, servo_position: f64) -> [f64; 7] {
        let body = self.current.carry(dynamics::derivative(&self.k, x, self.delta_applied_at(servo_position)));
        let servo_rate = match self.servo() {
            Some(servo) => servo.rate(self.applied_deflection(), servo_position),
            None => 0.0,
        };
        let d = body.to_array();
        [d[0], d[1], d[2], d[3], d[4], d[5], servo_rate]
    }

    /// The rules no single range expresses, checked at
    /// fmi2ExitInitializationMode with a clear message (each parameter's own
    /// range, v_0 > 0 included, is in the variable table and checked on
    /// every set): tau_delta is 0 or at least the RK4 substep, and a rate
    /// limit needs the servo.
    pub fn validate(&self) -> Result<(), String> {
        if self.tau_delta > 0.0 && self.tau_delta < MIN_SERVO_TIME_CONSTANT {
            return Err(format!(
                "tau_delta = {:?} s rejected: a servo faster than the {MIN_SERVO_TIME_CONSTANT} s internal RK4 step \
                 cannot be integrated; use 0 (no servo) or at least {MIN_SERVO_TIME_CONSTANT} s",
                self.tau_delta
            ));
        }
        if self.delta_rate_max > 0.0 && self.tau_delta == 0.0 {
            return Err(format!(
                "delta_rate_max = {:?} rad/s rejected: a rate limit needs the fin servo (tau_delta > 0; it is 0)",
                self.delta_rate_max
            ));
        }
        Ok(())
    }
}

/// The fastest servo accepted: its time constant must not be below the RK4
/// substep, where RK4 stays accurate (h/tau = 1: 0.375 against e^-1 = 0.368)
/// and well inside its stability limit (h/tau = 2.78).
pub const MIN_SERVO_TIME_CONSTANT: f64 = dynamics::MAX_INTERNAL_STEP;

/// One coefficient of eq. (1) as a parameter: its value reference (fixed:
/// SSP files and masters address it by it), unit, role and accessors.
struct Coefficient {
    name: &'static str,
    value_reference: u32,
    unit: &'static str,
    description: &'static str,
    field: fmi_export::Field<AuvDepthPlant, f64>,
}

/// Every coefficient once, in the paper's order: `name = value reference, unit, role;`.
macro_rules! coefficient_table {
    ($($k:ident = $vr:literal, $unit:literal, $doc:literal;)*) => {
        /// The coefficients' names (the knowns the derivatives depend on in Initialization Mode).
        #[allow(dead_code)]
        const COEFFICIENT_NAMES: &[&str] = &[$(stringify!($k)),*];
        const COEFFICIENTS: &[Coefficient] = &[
            $(Coefficient {
                name: stringify!($k),
                value_reference: $vr,
                unit: $unit,
                description: $doc,
                field: field!(k.$k),
            }),*
        ];
    };
}
#[rustfmt::skip]
coefficient_table!(
    k11 = 10, "1/m", "k11: drag, dv/dt term k11 v^2 (eq. 1)";
    k14 = 11, "m/s2", "k14: weight along the path, dv/dt term k14 sin(Theta) (eq. 1)";
    k18 = 12, "m/s2", "k18: thrust, dv/dt term k18 cos(alpha) (eq. 1)";
    k21 = 13, "1/m", "k21: lift slope, dalpha/dt term k21 v alpha (eq. 1)";
    k22 = 14, "1", "k22: pitch-rate coupling, dalpha/dt term k22 omega_z1 (eq. 1)";
    k231 = 15, "m/s2", "k231: dalpha/dt term k231 alpha cos(alpha)/v (eq. 1)";
    k232 = 16, "m/s2", "k232: thrust normal component, dalpha/dt term k232 sin(alpha)/v (eq. 1)";
    k24 = 17, "m/s2", "k24: dalpha/dt term k24 alpha sin(Theta)/v (eq. 1)";
    k25 = 18, "m/s2", "k25: weight normal to the path, dalpha/dt term k25 cos(Theta)/v (eq. 1)";
    k26 = 19, "m/s2", "k26: dalpha/dt term k26 cos(theta)/v (eq. 1)";
    k27 = 20, "m/s2", "k27: dalpha/dt term k27 sin(theta)/v (eq. 1)";
    k28 = 21, "m/s2", "k28: constant normal force (disturbance), dalpha/dt term k28/v (eq. 1)";
    k29 = 22, "1/m", "k29: plane force, dalpha/dt term k29 v delta_e (eq. 1); g(x) of eq. (2)";
    k301 = 23, "1/s2", "k301: domega_z1/dt term k301 sin(alpha) (eq. 1)";
    k302 = 24, "1/s2", "k302: domega_z1/dt term k302 alpha cos(alpha) (eq. 1)";
    k31 = 25, "1/m2", "k31: static pitch moment, domega_z1/dt term k31 v^2 alpha (eq. 1)";
    k32 = 26, "1/m", "k32: pitch damping, domega_z1/dt term k32 v omega_z1 (eq. 1)";
    k34 = 27, "1/s2", "k34: domega_z1/dt term k34 alpha sin(Theta) (eq. 1)";
    k35 = 28, "1/s2", "k35: domega_z1/dt term k35 cos(Theta) (eq. 1)";
    k36 = 29, "1/s2", "k36: domega_z1/dt term k36 cos(theta) (eq. 1)";
    k37 = 30, "1/s2", "k37: metacentric restoring moment, domega_z1/dt term k37 sin(theta) (eq. 1)";
    k38 = 31, "1/s2", "k38: constant pitch moment (disturbance), domega_z1/dt term k38 (eq. 1)";
    k39 = 32, "1/m2", "k39: plane moment, domega_z1/dt term k39 v^2 delta_e (eq. 1)";
);

// Value references: input 1, outputs 2-9, coefficients 10-32 (in the table above), delta_max 33,
// initial conditions 34-39, servo parameters 40-41, output delta_applied 42, state derivatives 43-48,
// servo position 49 and its derivative 50, the current's inputs 51-52.

/// What the derivatives depend on at continuous time: the states, the
/// command (delta_e acts without the servo, servo_position with it).
const BODY_STATES: &[&str] = &["v", "alpha", "theta"];
const FORCE_DEPENDENCIES: &[&str] = &["v", "alpha", "omega_z1", "theta", "delta_e", "servo_position"];
/// The kinematic rows: the current carries the vehicle.
const DEPTH_RATE: &[&str] = &["v", "alpha", "theta", "w_current"];
const SPEED_OVER_X_E: &[&str] = &["v", "alpha", "theta", "u_current"];
/// ... and in Initialization Mode (where the states are their initial values).
const INITIAL_DEPTH_RATE: &[&str] = &["v_0", "alpha_0", "theta_0", "w_current"];
const INITIAL_SPEED_OVER_X_E: &[&str] = &["v_0", "alpha_0", "theta_0", "u_current"];
const INITIAL_SPEED: &[&str] = &["v_0", "alpha_0", "theta_0", "k11", "k14", "k18"];
const INITIAL_ALPHA: &[&str] = &[
    "v_0",
    "alpha_0",
    "omega_z1_0",
    "theta_0",
    "k21",
    "k22",
    "k231",
    "k232",
    "k24",
    "k25",
    "k26",
    "k27",
    "k28",
    "k29",
    "delta_e",
    "delta_max",
    "tau_delta",
];
const INITIAL_PITCH: &[&str] = &[
    "v_0",
    "alpha_0",
    "omega_z1_0",
    "theta_0",
    "k301",
    "k302",
    "k31",
    "k32",
    "k34",
    "k35",
    "k36",
    "k37",
    "k38",
    "k39",
    "delta_e",
    "delta_max",
    "tau_delta",
];

const CURRENT_U: &str = "Water current along X_e, m/s (uniform, earth frame; -2 is a 2 m/s head current): \
    dx_e/dt = v cos(Theta) + u_current; eq. (1)'s hydrodynamics are relative to the water and unchanged \
    (the inertial force of a changing current is neglected); default 0";
const CURRENT_W: &str = "Water current down, m/s (uniform, earth frame; positive: a downwelling): \
    dy_e/dt = v sin(Theta) + w_current, and dy_e with it at once; hydrodynamics unchanged (the inertial force \
    of a changing current is neglected); default 0";

fn coefficient_set(name: &'static str, description: &'static str, vehicle: Vehicle) -> ParameterSet {
    let plant = AuvDepthPlant { k: vehicle.coefficients(), ..AuvDepthPlant::default() };
    ParameterSet {
        name,
        description,
        values: COEFFICIENTS.iter().map(|c| (c.name, ParameterValue::Real((c.field.get)(&plant)))).collect(),
    }
}

/// The fin servo of the spec (section 5): tau 0.1 s, 30 deg/s.
pub const FIN_SERVO_TAU: f64 = 0.1;
pub const FIN_SERVO_RATE: f64 = 0.5235987755982988;

impl FmuModel for AuvDepthPlant {
    const MODEL_IDENTIFIER: &'static str = "AuvDepthPlant";
    const MODEL_NAME: &'static str = "AUV depth dynamics";
    const DESCRIPTION: &'static str = "Depth-plane dynamics of an autonomous underwater vehicle, eq. (1) of \
        'Adaptive Depth Control for AUVs Based on Feedforward Neural Networks', with all 23 coefficients as \
        parameters; defaults for a 6.6 m torpedo-shaped vehicle with a forward depth plane.";
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        t.input("delta_e", 1, "rad", "Depth-plane deflection command delta_e; clamped to +-delta_max", field!(delta_e));
        t.calculated_state("v", 2, "m/s", "Speed v", field!(state.v)).initially(&["v_0"]);
        t.calculated_state("alpha", 3, "rad", "Angle of attack alpha", field!(state.alpha)).initially(&["alpha_0"]);
        t.calculated_state("omega_z1", 4, "rad/s", "Pitch rate omega_z1", field!(state.omega_z1))
            .initially(&["omega_z1_0"]);
        t.calculated_state("theta", 5, "rad", "Pitch angle theta", field!(state.theta)).initially(&["theta_0"]);
        t.calculated_state("y_e", 6, "m", "Depth y_e (positive down)", field!(state.y_e)).initially(&["y_e_0"]);
        t.calculated_state("x_e", 7, "m", "Distance travelled along X_e", field!(state.x_e)).initially(&["x_e_0"]);
        t.output("dy_e", 8, "m/s", "Depth rate dy_e/dt = v sin(Theta) + w_current", &["w_current"], |m| m.depth_rate())
            .initially(&["v_0", "alpha_0", "theta_0", "w_current"]);
        t.output("Theta", 9, "rad", "Path angle Theta = theta - alpha", &[], |m| m.state.path_angle())
            .initially(&[])
            .initially(&["alpha_0", "theta_0"]);
        for c in COEFFICIENTS {
            t.parameter(c.name, c.value_reference, c.unit, c.description, c.field);
        }
        t.parameter("delta_max", 33, "rad", "Depth-plane deflection limit", field!(delta_max))
            .range(Some(0.0), Some(std::f64::consts::FRAC_PI_2));
        t.parameter("v_0", 34, "m/s", "Initial speed v(0); must be positive (eq. 1 divides by v)", field!(initial.v))
            .positive();
        t.parameter("alpha_0", 35, "rad", "Initial angle of attack alpha(0)", field!(initial.alpha));
        t.parameter("omega_z1_0", 36, "rad/s", "Initial pitch rate omega_z1(0)", field!(initial.omega_z1));
        t.parameter("theta_0", 37, "rad", "Initial pitch theta(0)", field!(initial.theta));
        t.parameter("y_e_0", 38, "m", "Initial depth y_e(0)", field!(initial.y_e));
        t.parameter("x_e_0", 39, "m", "Initial distance x_e(0)", field!(initial.x_e));
        t.parameter(
            "tau_delta",
            40,
            "s",
            "Fin servo time constant: delta_applied' = (clamped delta_e - delta_applied)/tau_delta, rate-limited; \
             0 = no servo (default); otherwise at least 0.01 s",
            field!(tau_delta),
        )
        .range(Some(0.0), None);
        t.parameter(
            "delta_rate_max",
            41,
            "rad/s",
            "Fin servo rate limit |delta_applied'| <= delta_rate_max; 0 = no limit (default); needs tau_delta > 0",
            field!(delta_rate_max),
        )
        .range(Some(0.0), None);
        t.output(
            "delta_applied",
            42,
            "rad",
            "Deflection acting in eq. (1): delta_e clamped to +-delta_max, or the fin servo's position when \
             tau_delta > 0 (starts at 0)",
            &["delta_e"],
            |m| m.delta_applied(),
        )
        .initially(&["delta_e", "delta_max", "tau_delta"]);
        // The state derivatives of eq. (1), in the order of the states.
        t.derivative("der(v)", 43, "m/s2", "dv/dt (eq. 1)", "v", BODY_STATES, |m| m.state_derivatives()[0])
            .initially(INITIAL_SPEED);
        t.derivative("der(alpha)", 44, "rad/s", "dalpha/dt (eq. 1)", "alpha", FORCE_DEPENDENCIES, |m| {
            m.state_derivatives()[1]
        })
        .initially(INITIAL_ALPHA);
        t.derivative("der(omega_z1)", 45, "rad/s2", "domega_z1/dt (eq. 1)", "omega_z1", FORCE_DEPENDENCIES, |m| {
            m.state_derivatives()[2]
        })
        .initially(INITIAL_PITCH);
        t.derivative("der(theta)", 46, "rad/s", "dtheta/dt = omega_z1 (eq. 1)", "theta", &["omega_z1"], |m| {
            m.state_derivatives()[3]
        })
        .initially(&["omega_z1_0"]);
        t.derivative("der(y_e)", 47, "m/s", "dy_e/dt = v sin(Theta) + w_current (eq. 1)", "y_e", DEPTH_RATE, |m| {
            m.state_derivatives()[4]
        })
        .initially(INITIAL_DEPTH_RATE);
        t.derivative("der(x_e)", 48, "m/s", "dx_e/dt = v cos(Theta) + u_current (eq. 1)", "x_e", SPEED_OVER_X_E, |m| {
            m.state_derivatives()[5]
        })
        .initially(INITIAL_SPEED_OVER_X_E);
        t.local_state(
            "servo_position",
            49,
            "rad",
            "Fin servo position (a state; starts at 0; stays 0 while tau_delta = 0)",
            field!(servo_position),
        )
        .initially(&[]);
        t.derivative(
            "der(servo_position)",
            50,
            "rad/s",
            "Fin servo rate: (clamped delta_e - servo_position)/tau_delta, rate-limited; 0 without the servo",
            "servo_position",
            &["delta_e", "servo_position"],
            |m| m.state_derivatives()[6],
        )
        .initially(&["delta_e", "delta_max", "tau_delta", "delta_rate_max"]);
        t.input("u_current", 51, "m/s", CURRENT_U, field!(current.u));
        t.input("w_current", 52, "m/s", CURRENT_W, field!(current.w));
        t.into_vec()
    }

    model_info!(AuvDepthPlant);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 60.0, step_size: 0.01 }
    }

    fn parameter_sets() -> Vec<ParameterSet> {
        vec![
            coefficient_set(
                "forward-plane",
                "The default: forward depth plane, C_Yd = +0.4 (minimum phase).",
                Vehicle::FORWARD_PLANE,
            ),
            ParameterSet {
                name: "fin-servo",
                description: "A fin servo for either vehicle: tau_delta = 0.1 s, delta_rate_max = 30 deg/s \
                    (combine with a plane set).",
                values: vec![
                    ("tau_delta", ParameterValue::Real(FIN_SERVO_TAU)),
                    ("delta_rate_max", ParameterValue::Real(FIN_SERVO_RATE)),
                ],
            },
            coefficient_set(
                "stern-plane",
                "Stern depth plane, C_Yd = -0.4: non-minimum phase (zero at +6.44 rad/s \
                at 30 m/s); the paper's controller loops instead of diving with it.",
                Vehicle::STERN_PLANE,
            ),
        ]
    }

    fn update_initial_unknowns(&mut self) {
        self.state = self.initial;
        self.servo_position = 0.0;
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.validate().map_err(ModelError)?;
        self.state = self.initial;
        // The fin starts at neutral.
        self.servo_position = 0.0;
        Ok(())
    }

    /// RK4 in substeps of at most 10 ms, accurate to about 2e-9 m in y_e over
    /// 20 s, so results do not depend on the master's step.
    const CO_SIMULATION: CoSimulation = CoSimulation::Rk4 { max_step: dynamics::MAX_INTERNAL_STEP };

    /// The RK4 stages: eq. (1) at `x` without storing it as the state.
    #[inline]
    fn derivatives_at(&mut self, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        let state = State { v: x[0], alpha: x[1], omega_z1: x[2], theta: x[3], y_e: x[4], x_e: x[5] };
        if !(state.v > 0.0) {
            return Err(ModelError(dynamics::speed_error(state.v)));
        }
        let d = self.derivatives_of(&state, x[6]);
        dx[..7].copy_from_slice(&d);
        Ok(())
    }

    fn check_states(&self) -> Result<(), ModelError> {
        if self.state.v > 0.0 {
            Ok(())
        } else {
            Err(ModelError(dynamics::speed_error(self.state.v)))
        }
    }

    /// The export layer saves the states of eq. (1) and the servo's position
    /// (the state rows), the coefficients, limits, initial conditions, servo
    /// parameters and delta_e (the settable rows): nothing else to save.
    /// The restored servo position is checked against the restored limit.
    fn load_state(&mut self, _input: &mut StateReader) -> Result<(), DecodeError> {
        // (delta_max, restored and range-checked by the export layer before
        // this, is the saved one.) The servo's position never leaves +-delta_max:
        // it moves towards a command clamped to that range, from 0.
        if !self.servo_position.is_finite() || self.servo_position.abs() > self.delta_max * (1.0 + 1e-12) {
            return Err(DecodeError(format!(
                "servo position {} rad outside +-delta_max = {} rad",
                self.servo_position, self.delta_max
            )));
        }
        Ok(())
    }
}

export_fmu!(AuvDepthPlant);

#[cfg(test)]
mod tests;
