//! NnDepthController: the NN adaptive depth controller of eqs. (13)-(19),
//! corrected as in the spec, as an FMI 2.0 co-simulation FMU, in two
//! structures: the pitch cascade (default; outer depth PI, command filter,
//! the NN law on pitch) and the paper's depth-channel law. Control only; the
//! FMI layer is `fmi-export`.

pub mod cascade;
pub mod estimator;
pub mod law;
pub mod network;
pub mod reference;

use cascade::{CascadeGains, CascadeSignals};
use estimator::{Estimate, EstimatorGains};
use fmi_export::{
    export_fmu, field, model_info, DecodeError, EnumerationItem, EnumerationType, Experiment, FmuModel, ModelError,
    ParameterSet, ParameterValue, StateReader, StateWriter, StepOutputs, Table, Variable,
};
use law::{Adaptive, Evaluation, Gains, Rates, ReferenceSignal, Sensors};
use network::{Network, N_INPUTS};
use reference::Reference;

/// The nominal plane-force coefficient k29 of the default vehicle: the
/// controller's prior (k_hat starts there; its bounds are 0.05 and 5 times it).
pub const K29_NOMINAL: f64 = -0.0147102;

/// Largest hidden layer accepted (a typo guard: 10 is the paper's size).
pub const MAX_HIDDEN: i32 = 1000;

/// The adaptation is integrated with explicit Euler substeps of at most this
/// length (see `do_step`).
pub const MAX_ADAPTATION_STEP: f64 = 0.01;

/// The most substeps one communication step may take (10,000 s), so an
/// absurd step is refused at once instead of blocking the master.
pub const MAX_SUBSTEPS: f64 = 1e6;

/// Names of the NN inputs, for the scale parameters (erratum 9).
pub const SCALE_NAMES: [&str; 7] =
    ["scale_e", "scale_de", "scale_theta", "scale_omega_z1", "scale_v", "scale_dy_ref", "scale_ddy_ref"];

/// Values of the `structure` parameter.
pub const PITCH_CASCADE: i32 = 1;
pub const DEPTH: i32 = 2;

/// The FMI Enumeration type of `structure`.
pub static STRUCTURE: EnumerationType = EnumerationType {
    name: "Structure",
    description: "Controller structure",
    items: &[
        EnumerationItem {
            name: "pitch_cascade",
            value: PITCH_CASCADE,
            description: "Outer path-angle PI on depth, command filter, NN adaptive sliding-mode law on pitch \
                          (flies forward and stern planes, with a fin servo)",
        },
        EnumerationItem {
            name: "depth",
            value: DEPTH,
            description: "The paper's NN adaptive sliding-mode law on the depth channel, eqs. (13)-(19) \
                          (forward plane only)",
        },
    ],
};

#[derive(Debug, Clone, PartialEq)]
pub struct NnDepthController {
    /// [`PITCH_CASCADE`] or [`DEPTH`].
    pub structure: i32,
    pub cascade: CascadeGains,
    /// The cascade's outer integral z (m s), z' = e.
    pub z: f64,
    /// The cascade's command filter: theta_d (rad) and theta_d' (rad/s), the
    /// prefilter's closed form on theta_c.
    pub filter: Reference,
    /// The cascade's signals at the current inputs and states.
    pub signals: CascadeSignals,
    /// The cascade's measurement estimator: its gains and state (estimator.rs).
    pub estimator_gains: EstimatorGains,
    pub estimate: Estimate,
    /// Depth-law gains; gamma_w, sigma and delta_max are shared.
    pub gains: Gains,
    pub hidden: i32,
    pub tau_ref: f64,
    pub k_hat_start: f64,
    pub scales: [f64; 7],
    pub sensors: Sensors,
    pub y_cmd: f64,
    pub reference: Reference,
    pub adaptive: Adaptive,
    /// The active structure's NN law evaluated at the current inputs and
    /// states (outputs read it): the depth law, or the cascade's inner law.
    pub eval: Evaluation,
    scratch: Scratch,
}

/// Buffers reused by `do_step` so that it does not allocate. They carry no
/// state: every comparison treats them as equal.
#[derive(Debug, Clone)]
struct Scratch {
    rates: Rates,
    backup: Adaptive,
    /// The prefilter's and the command filter's decays over the last substep.
    reference_decay: reference::DecayCache,
    filter_decay: reference::DecayCache,
}

impl PartialEq for Scratch {
    fn eq(&self, _: &Scratch) -> bool {
        true
    }
}

/// The case study's gains (section 5) with the spec's defaults for what it leaves open.
pub(crate) fn default_gains() -> Gains {
    Gains {
        gamma_ho: 5.0,
        gamma_ih: 0.2,
        gamma_k: 0.05,
        gamma_w: 0.01,
        lambda: 4.0,
        big_lambda: 1.0,
        epsilon: 0.3,
        delta_max: 30f64.to_radians(),
        k_min: 5.0 * K29_NOMINAL,
        k_max: 0.05 * K29_NOMINAL,
        sigma: 0.0,
        known_terms: false,
    }
}

impl Default for NnDepthController {
    fn default() -> Self {
        let gains = default_gains();
        let sensors = Sensors { y_e: 0.0, dy_e: 0.0, theta: 0.0, omega_z1: 0.0, v: 30.0 };
        let cascade = CascadeGains::default();
        let adaptive = Adaptive { network: Network::zeros(10), k_hat: cascade.k39_prior, b_hat: [0.0; 4] };
        let reference = Reference { y: 0.0, dy: 0.0 };
        let scales = [10.0, 5.0, 0.5, 0.2, 30.0, 5.0, 1.0];
        let mut c = NnDepthController {
            structure: PITCH_CASCADE,
            cascade,
            z: 0.0,
            filter: Reference { y: 0.0, dy: 0.0 },
            signals: CascadeSignals::ZERO,
            estimator_gains: EstimatorGains::default(),
            estimate: Estimate::at(&sensors),
            eval: law::evaluate(&gains, &scales, &sensors, &ReferenceSignal { y: 0.0, dy: 0.0, ddy: 0.0 }, &adaptive),
            gains,
            hidden: 10,
            tau_ref: 5.0,
            k_hat_start: K29_NOMINAL,
            scales,
            sensors,
            y_cmd: 50.0,
            reference,
            scratch: Scratch {
                rates: Rates::zeros(10),
                backup: adaptive.clone(),
                reference_decay: Default::default(),
                filter_decay: Default::default(),
            },
            adaptive,
        };
        c.update_outputs();
        c
    }
}

impl NnDepthController {
    fn reference_signal(&self) -> ReferenceSignal {
        let (y, dy, ddy) = self.reference.output(self.y_cmd, self.tau_ref);
        ReferenceSignal { y, dy, ddy }
    }

    /// Whether the pitch cascade is the active structure (anything but
    /// [`DEPTH`]: the export layer admits only the two items).
    pub fn cascade_active(&self) -> bool {
        self.structure != DEPTH
    }

    /// The initial k_hat of the active structure: k_hat_start (depth) or
    /// k39_prior (cascade).
    fn k_hat_initial(&self) -> f64 {
        if self.cascade_active() {
            self.cascade.k39_prior
        } else {
            self.k_hat_start
        }
    }

    /// The depth law's k_hat estimate (k_hat_start while the cascade runs).
    pub fn k_hat(&self) -> f64 {
        if self.cascade_active() {
            self.k_hat_start
        } else {
            self.adaptive.k_hat
        }
    }

    /// The cascade's k_hat_t estimate (k39_prior while the depth law runs).
    pub fn k_hat_t(&self) -> f64 {
        if self.cascade_active() {
            self.adaptive.k_hat
        } else {
            self.cascade.k39_prior
        }
    }

    /// An output of the depth law only: 0 while the cascade runs.
    fn depth_only(&self, x: f64) -> f64 {
        if self.cascade_active() {
            0.0
        } else {
            x
        }
    }

    /// An output of the cascade only: 0 while the depth law runs.
    fn cascade_only(&self, x: f64) -> f64 {
        if self.cascade_active() {
            x
        } else {
            0.0
        }
    }

    /// Depth error e = y_e - y_em, in both structures.
    pub fn depth_error(&self) -> f64 {
        if self.cascade_active() {
            self.signals.e
        } else {
            self.eval.e
        }
    }

    /// The rules across parameters, checked at fmi2ExitInitializationMode
    /// with a clear message (each parameter's own range is in the variable
    /// table and checked on every set). Both structures' parameters are
    /// checked, whichever is active.
    pub fn validate(&self) -> Result<(), String> {
        self.cascade.validate()?;
        let g = &self.gains;
        if !(g.k_min < g.k_max) {
            return Err(format!("k_min = {} must be below k_max = {}", g.k_min, g.k_max));
        }
        if !(g.k_min * g.k_max > 0.0) {
            return Err(format!(
                "[k_min, k_max] = [{}, {}] rejected: the range must not contain 0, since g_hat = k_hat (-v^2 cos Theta) is inverted and the sign of k29 must be known",
                g.k_min, g.k_max
            ));
        }
        if !(g.k_min..=g.k_max).contains(&self.k_hat_start) {
            return Err(format!(
                "k_hat_start = {} is outside [k_min, k_max] = [{}, {}]",
                self.k_hat_start, g.k_min, g.k_max
            ));
        }
        Ok(())
    }

    pub fn delta_e(&self) -> f64 {
        self.eval.delta_e
    }
}

impl NnDepthController {
    /// The pitch cascade's parameters (value references 53-67) and outputs (70-79).
    #[rustfmt::skip]
    fn cascade_table(t: &mut Table<Self>) {
        const ALL_INPUTS: &[&str] = &["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"];
        // theta_c = clamp((dy_em - k_p e - k_i z)/v): y_e, v and (through y_em with tau_ref = 0) y_cmd.
        const OUTER_INPUTS: &[&str] = &["y_e", "v", "y_cmd"];
        const PITCH_INPUTS: &[&str] = &["y_e", "theta", "omega_z1", "v", "y_cmd"];
        // e_t = theta - theta_d: the pitch, and theta_d (through theta_c with tau_f = 0).
        const PITCH_ERROR_INPUTS: &[&str] = &["y_e", "theta", "v", "y_cmd"];
        t.parameter("k_p", 53, "1/s",
            "Cascade: proportional gain of the outer path-angle PI, u_o = (dy_em - k_p e - k_i z)/v",
            field!(cascade.k_p)).range(Some(0.0), None).group(CASCADE);
        t.parameter("k_i", 54, "1/s2",
            "Cascade: integral gain of the outer PI (z' = e, frozen while winding up against +-theta_max)",
            field!(cascade.k_i)).range(Some(0.0), None).group(CASCADE);
        t.parameter("theta_max", 55, "rad",
            "Cascade: bound of the pitch command, theta_c = clamp(u_o, +-theta_max)",
            field!(cascade.theta_max)).positive().group(CASCADE);
        t.parameter("tau_f", 56, "s",
            "Cascade: time constant of the critically damped command filter theta_c -> theta_d (0 = no filter)",
            field!(cascade.tau_f)).range(Some(0.0), None).group(CASCADE);
        t.parameter("lambda_t", 57, "1/s",
            "Cascade: slope of the inner sliding surface S_t = de_t + lambda_t e_t",
            field!(cascade.lambda_t)).positive().group(CASCADE);
        t.parameter("Lambda_t", 58, "1/s",
            "Cascade: known inner S-dynamics gain; Y_hat_t = NN + Lambda_t S_t + lambda_t de_t - theta_d''",
            field!(cascade.big_lambda_t)).positive().group(CASCADE);
        t.parameter("epsilon_t", 59, "rad/s",
            "Cascade: boundary-layer width of the inner S_Delta", field!(cascade.epsilon_t)).positive().group(CASCADE);
        t.parameter("Gamma_ho_t", 60, "1",
            "Cascade: adaptation gain of W_ho, eq. (16), pitch channel",
            field!(cascade.gamma_ho_t)).range(Some(0.0), None).group(CASCADE);
        t.parameter("Gamma_ih_t", 61, "1",
            "Cascade: adaptation gain of W_ih, eq. (17), pitch channel",
            field!(cascade.gamma_ih_t)).range(Some(0.0), None).group(CASCADE);
        t.parameter("Gamma_k_t", 62, "1",
            "Cascade: adaptation gain of k_hat_t, eq. (18), normalised: the effective gain is Gamma_k_t k39_prior^2",
            field!(cascade.gamma_k_t)).range(Some(0.0), None).group(CASCADE);
        t.parameter("k39_prior", 63, "1/m2",
            "Cascade: prior of the plane moment k39 (nonzero): k_hat_t(0), projection range [0.5, 2] k39_prior",
            field!(cascade.k39_prior)).group(CASCADE);
        t.parameter("scale_e_t", 64, "rad",
            "Cascade: scale of NN input e_t", field!(cascade.scale_e_t)).positive().group(CASCADE);
        t.parameter("scale_de_t", 65, "rad/s",
            "Cascade: scale of NN input de_t", field!(cascade.scale_de_t)).positive().group(CASCADE);
        t.parameter("scale_Theta", 66, "rad",
            "Cascade: scale of NN input Theta = asin(dy_e/v)",
            field!(cascade.scale_big_theta)).positive().group(CASCADE);
        t.parameter("scale_ddtheta_d", 67, "rad/s2",
            "Cascade: scale of NN input theta_d''", field!(cascade.scale_ddtheta_d)).positive().group(CASCADE);
        t.output("theta_c", 70, "rad",
            "Cascade: pitch command theta_c = clamp(u_o + alpha_hat) of the outer PI (0 in the depth law)",
            OUTER_INPUTS, |m| m.cascade_only(m.signals.outer.theta_c))
            .initially(&["k_p", "structure", "tau_ref", "theta_max", "v", "y_cmd", "y_e"]);
        t.output("theta_d", 71, "rad",
            "Cascade: filtered pitch command theta_d (0 in the depth law)",
            OUTER_INPUTS, |m| m.cascade_only(m.signals.theta_d))
            .initially(&["k_p", "structure", "tau_f", "tau_ref", "theta", "theta_max", "v", "y_cmd", "y_e"]);
        t.output("dtheta_d", 72, "rad/s",
            "Cascade: theta_d' of the command filter (0 in the depth law)",
            &[], |m| m.cascade_only(m.signals.dtheta_d)).initially(&[]);
        t.output("ddtheta_d", 73, "rad/s2",
            "Cascade: theta_d'' of the command filter (0 in the depth law)",
            OUTER_INPUTS, |m| m.cascade_only(m.signals.ddtheta_d))
            .initially(&["k_p", "structure", "tau_f", "tau_ref", "theta", "theta_max", "v", "y_cmd", "y_e"]);
        t.output("z", 74, "m.s",
            "Cascade: outer integral z, z' = e (0 in the depth law)", &[], |m| m.cascade_only(m.z)).initially(&[]);
        t.output("e_t", 75, "rad",
            "Cascade: pitch error e_t = theta - theta_d (0 in the depth law)",
            PITCH_ERROR_INPUTS, |m| m.cascade_only(m.eval.e))
            .initially(&["k_p", "structure", "tau_f", "tau_ref", "theta", "theta_max", "v", "y_cmd", "y_e"]);
        t.output("S_t", 76, "rad/s",
            "Cascade: inner sliding surface S_t = de_t + lambda_t e_t (0 in the depth law)",
            PITCH_INPUTS, |m| m.cascade_only(m.eval.s))
            .initially(&["k_p", "lambda_t", "omega_z1", "structure", "tau_f", "tau_ref", "theta", "theta_max", "v",
                "y_cmd", "y_e"]);
        t.output("Y_hat_t", 77, "rad/s2",
            "Cascade: Y_hat_t = NN + Lambda_t S_t + lambda_t de_t - theta_d'' (0 in the depth law)",
            ALL_INPUTS, |m| m.cascade_only(m.eval.y_hat))
            .initially(&["Lambda_t", "k_p", "lambda_t", "omega_z1", "structure", "tau_f", "tau_ref", "theta",
                "theta_max", "v", "y_cmd", "y_e"]);
        t.output("u_c_t", 78, "rad/s2",
            "Cascade: compensation term u_c_t of eq. (15) on pitch (0 in the depth law)",
            ALL_INPUTS, |m| m.cascade_only(m.eval.u_c)).initially(&[]);
        t.output("k_hat_t", 79, "1/m2",
            "Cascade: estimate k_hat_t of k39 (eq. 18), projected onto [0.5, 2] k39_prior (k39_prior in the depth law)",
            &[], |m| m.k_hat_t()).initially(&["k39_prior"]);
        Self::estimator_table(t);
    }

    /// The cascade's measurement estimator (estimator.rs): its switch and
    /// gains (value references 80-88) and its estimates (90-95).
    fn estimator_table(t: &mut Table<Self>) {
        t.boolean_parameter(
            "estimator",
            80,
            "Cascade: read the model-based estimates of y_e, theta, omega_z1 and v instead of the raw sensors \
             (false: the raw sensors, bit for bit the controller without an estimator)",
            field!(estimator_gains.on),
        );
        t.parameter(
            "l_y_e",
            81,
            "1/s",
            "Estimator: depth innovation gain, y_hat' = dy_e + l_y_e (y_e - y_hat)",
            field!(estimator_gains.l_y_e),
        )
        .range(Some(0.0), None);
        t.parameter(
            "l_theta",
            82,
            "1/s",
            "Estimator: pitch innovation gain, theta_hat' = omega_hat + l_theta (theta - theta_hat)",
            field!(estimator_gains.l_theta),
        )
        .range(Some(0.0), None);
        t.parameter(
            "l_omega_z1",
            83,
            "1/s",
            "Estimator: pitch-rate innovation gain, omega_hat' = k_hat_t v_hat^2 delta_e + d_hat + l_omega_z1 (omega_z1 - omega_hat)",
            field!(estimator_gains.l_omega_z1),
        )
        .range(Some(0.0), None);
        t.parameter(
            "l_d",
            84,
            "1/s2",
            "Estimator: gain of the pitch equation's unmodelled rest, d_hat' = l_d (omega_z1 - omega_hat)",
            field!(estimator_gains.l_d),
        )
        .range(Some(0.0), None);
        t.parameter(
            "l_v",
            85,
            "1/s",
            "Estimator: speed low-pass bandwidth, v_hat' = l_v (v - v_hat)",
            field!(estimator_gains.l_v),
        )
        .range(Some(0.0), None);
        t.parameter(
            "l_alpha",
            86,
            "1/s",
            "Estimator: pitch-offset bandwidth, alpha_hat' = l_alpha (theta_hat - asin(dy_e/v_hat) - a_delta delta_lag - alpha_hat); \
             the outer loop commands theta_c = u_o + alpha_hat",
            field!(estimator_gains.l_alpha),
        )
        .range(Some(0.0), None);
        t.parameter(
            "a_delta",
            87,
            "1",
            "Estimator: the angle of attack the fin's own motion holds per radian of command (left out of alpha_hat)",
            field!(estimator_gains.a_delta),
        );
        t.parameter(
            "w_delta",
            88,
            "1/s",
            "Estimator: bandwidth of the command's lag, delta_lag' = w_delta (delta_e - delta_lag)",
            field!(estimator_gains.w_delta),
        )
        .range(Some(0.0), None);
        // What the cascade reads: the estimate, or (estimator = false) the
        // measurement itself, hence the dependency on that input.
        t.output(
            "y_e_hat",
            90,
            "m",
            "Cascade: the depth the cascade reads, the estimate y_hat (the measured y_e with estimator = false; 0 in the depth law)",
            &["y_e"],
            |m| m.cascade_only(m.read_sensors().y_e),
        )
        .initially(&["structure", "y_e"]);
        t.output(
            "theta_hat",
            91,
            "rad",
            "Cascade: the pitch the cascade reads, the estimate theta_hat (the measured theta with estimator = false; 0 in the depth law)",
            &["theta"],
            |m| m.cascade_only(m.read_sensors().theta),
        )
        .initially(&["structure", "theta"]);
        t.output(
            "omega_z1_hat",
            92,
            "rad/s",
            "Cascade: the pitch rate the cascade reads, the estimate omega_hat (the measured omega_z1 with estimator = false; 0 in the depth law)",
            &["omega_z1"],
            |m| m.cascade_only(m.read_sensors().omega_z1),
        )
        .initially(&["omega_z1", "structure"]);
        t.output(
            "d_hat",
            93,
            "rad/s2",
            "Cascade: the estimator's estimate of the pitch equation's rest f_t (0 with estimator = false or in the depth law)",
            &[],
            |m| m.cascade_only(if m.estimator_gains.on { m.estimate.d } else { 0.0 }),
        )
        .initially(&[]);
        t.output(
            "v_hat",
            94,
            "m/s",
            "Cascade: the speed the cascade reads, the estimate v_hat (the measured v with estimator = false; 0 in the depth law)",
            &["v"],
            |m| m.cascade_only(m.read_sensors().v),
        )
        .initially(&["structure", "v"]);
        t.output(
            "alpha_hat",
            95,
            "rad",
            "Cascade: the estimator's pitch offset alpha_hat, theta_c = clamp(u_o + alpha_hat) (0 with estimator = false or in the depth law)",
            &[],
            |m| m.cascade_only(if m.estimator_gains.on { m.estimate.alpha } else { 0.0 }),
        )
        .initially(&[]);
    }

    /// The sensors the cascade reads: the estimates, or the raw sensors with
    /// the estimator off.
    pub fn read_sensors(&self) -> law::Sensors {
        if self.estimator_gains.on {
            self.estimate.sensors(&self.sensors)
        } else {
            self.sensors
        }
    }
}

impl NnDepthController {
    /// The active structure's NN law at the current inputs and states, with
    /// `norms` = `adaptive.network.norms()`.
    fn evaluate(&mut self, norms: (f64, f64)) {
        let reference = self.reference_signal();
        if self.cascade_active() {
            // The estimator off: the raw sensors, the same bits as without it.
            let estimated = self.estimate.sensors(&self.sensors);
            let sensors = if self.estimator_gains.on { &estimated } else { &self.sensors };
            cascade::evaluate_with_norms_into(
                &self.cascade,
                &self.gains,
                &self.scales,
                sensors,
                self.estimator_gains.on.then_some(self.estimate.alpha),
                &reference,
                self.z,
                &self.filter,
                &self.adaptive,
                norms,
                &mut self.signals,
                &mut self.eval,
            );
        } else {
            let (g, sc, se, a) = (&self.gains, &self.scales, &self.sensors, &self.adaptive);
            law::evaluate_with_norms_into(g, sc, se, &reference, a, norms, &mut self.eval);
            self.signals = CascadeSignals::ZERO;
        }
    }
}

impl FmuModel for NnDepthController {
    const MODEL_IDENTIFIER: &'static str = "NnDepthController";
    const MODEL_NAME: &'static str = "NN adaptive AUV depth controller";
    const DESCRIPTION: &'static str = "Neural-network adaptive sliding-mode depth controller, eqs. (13)-(19) of \
        'Adaptive Depth Control for AUVs Based on Feedforward Neural Networks', with the errata of the spec fixed.";
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    #[rustfmt::skip]
    fn variable_table() -> Vec<Variable<Self>> {
        const ALL_INPUTS: &[&str] = &["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"];
        const DEPTH_INPUTS: &[&str] = &["y_e", "dy_e", "y_cmd"];
        const ERROR_INPUTS: &[&str] = &["y_e", "y_cmd"];
        let mut t = Table::<Self>::default();
        t.input("y_e", 1, "m", "Measured depth y_e (pressure sensor)", field!(sensors.y_e));
        t.input("dy_e", 2, "m/s", "Measured depth rate dy_e/dt", field!(sensors.dy_e));
        t.input("theta", 3, "rad", "Measured pitch theta (inclinometer)", field!(sensors.theta));
        t.input("omega_z1", 4, "rad/s", "Measured pitch rate omega_z1 (rate gyro)", field!(sensors.omega_z1));
        t.input("v", 5, "m/s", "Measured speed v", field!(sensors.v));
        t.input("y_cmd", 6, "m", "Depth command (passed through the reference prefilter)", field!(y_cmd));
        t.output("delta_e", 10, "rad",
            "Depth-plane deflection delta_e, eq. (14) (of the inner law in the cascade), clamped to +-delta_max",
            ALL_INPUTS, |m| m.eval.delta_e)
            .initially(&["Lambda", "Lambda_t", "delta_max", "dy_e", "k39_prior", "k_hat_start", "k_p", "known_terms",
                "lambda", "lambda_t", "omega_z1", "structure", "tau_f", "tau_ref", "theta", "theta_max", "v", "y_cmd",
                "y_e"]);
        t.output("S", 11, "m/s",
            "Sliding surface S = de/dt + lambda e (depth structure; 0 in the cascade)",
            DEPTH_INPUTS, |m| m.depth_only(m.eval.s))
            .initially(&["dy_e", "lambda", "structure", "tau_ref", "y_cmd", "y_e"]);
        t.output("e", 12, "m",
            "Tracking error e = y_e - y_em (both structures)",
            ERROR_INPUTS, |m| m.depth_error()).initially(&["tau_ref", "y_cmd", "y_e"]);
        t.output("y_ref", 13, "m",
            "Filtered reference depth y_em",
            &["y_cmd"], |m| m.reference_signal().y).initially(&["tau_ref", "y_cmd", "y_e"]);
        t.output("dy_ref", 14, "m/s", "Reference depth rate dy_em/dt", &[], |m| m.reference_signal().dy).initially(&[]);
        t.output("ddy_ref", 15, "m/s2",
            "Reference depth acceleration d2y_em/dt2",
            &["y_cmd"], |m| m.reference_signal().ddy).initially(&["tau_ref", "y_cmd", "y_e"]);
        t.output("Y_hat", 16, "m/s2",
            "Estimate of Y(x) of eq. (7) used in eq. (14) (depth structure; 0 in the cascade)",
            ALL_INPUTS, |m| m.depth_only(m.eval.y_hat))
            .initially(&["Lambda", "dy_e", "known_terms", "lambda", "tau_ref", "y_cmd", "y_e"]);
        t.output("u_c", 17, "m/s2",
            "Compensation term u_c of eq. (15) (depth structure; 0 in the cascade)",
            ALL_INPUTS, |m| m.depth_only(m.eval.u_c)).initially(&[]);
        t.output("k_hat", 18, "1/m",
            "Estimate k_hat of k29 (eq. 18), projected onto [k_min, k_max] (depth structure; k_hat_start in the cascade)",
            &[], |m| m.k_hat()).initially(&["k_hat_start"]);
        t.output("norm_W_ih", 19, "1",
            "Frobenius norm of W_ih_hat (the active structure's network)", &[], |m| m.eval.norm_w_ih).initially(&[]);
        t.output("norm_W_ho", 20, "1",
            "Frobenius norm of W_ho_hat (the active structure's network; m/s2 in the depth law, rad/s2 in the cascade)",
            &[], |m| m.eval.norm_w_ho).initially(&[]);
        t.output("b_hat_1", 21, "1", "b_hat_1 of eq. (19)", &[], |m| m.adaptive.b_hat[0]).initially(&[]);
        t.output("b_hat_2", 22, "1", "b_hat_2 of eq. (19)", &[], |m| m.adaptive.b_hat[1]).initially(&[]);
        t.output("b_hat_3", 23, "1", "b_hat_3 of eq. (19)", &[], |m| m.adaptive.b_hat[2]).initially(&[]);
        t.output("b_hat_4", 24, "1", "b_hat_4 of eq. (19)", &[], |m| m.adaptive.b_hat[3]).initially(&[]);
        t.parameter("Gamma_ho", 30, "1",
            "Gamma_ho: adaptation gain of W_ho, eq. (16) (paper: 5 I)", field!(gains.gamma_ho)).range(Some(0.0), None);
        t.parameter("Gamma_ih", 31, "1",
            "Gamma_ih: adaptation gain of W_ih, eq. (17) (paper: 0.2 I)",
            field!(gains.gamma_ih)).range(Some(0.0), None);
        t.parameter("Gamma_k", 32, "1",
            "Gamma_k: adaptation gain of k_hat, eq. (18) (paper: 0.05)", field!(gains.gamma_k)).range(Some(0.0), None);
        t.parameter("Gamma_w", 33, "1",
            "Gamma_w: adaptation gain of b_hat, eq. (19) (not in the paper; 0.01 to 0.1 converge, 0 diverges)",
            field!(gains.gamma_w)).range(Some(0.0), None);
        t.parameter("lambda", 34, "1/s",
            "lambda: slope of the sliding surface S = de/dt + lambda e (paper: 4)", field!(gains.lambda)).positive();
        t.parameter("Lambda", 35, "1/s",
            "Lambda of eq. (6): the S-dynamics the NN's Y of eq. (7) contains; used by the law only with known_terms",
            field!(gains.big_lambda)).positive();
        t.parameter("epsilon", 36, "m/s",
            "epsilon: boundary-layer width of S_Delta (paper: 0.3)", field!(gains.epsilon)).positive();
        t.integer_parameter("hidden", 37,
            "p: number of hidden neurons of the NN, eq. (3) (paper: 10)",
            field!(hidden)).range(Some(1.0), Some(MAX_HIDDEN as f64));
        t.parameter("tau_ref", 38, "s",
            "Time constant of the critically damped reference prefilter (0 = raw step)",
            field!(tau_ref)).range(Some(0.0), None);
        t.parameter("delta_max", 39, "rad",
            "delta_max: deflection limit; delta_e is clamped to +-delta_max", field!(gains.delta_max)).positive();
        t.parameter("k_hat_start", 40, "1/m", "k_hat(0): initial estimate of k29", field!(k_hat_start));
        t.parameter("k_min", 41, "1/m",
            "Lower projection bound of k_hat (same sign as k_max, not containing 0)", field!(gains.k_min));
        t.parameter("k_max", 42, "1/m", "Upper projection bound of k_hat", field!(gains.k_max));
        t.parameter("scale_e", 43, "m", "Scale of NN input e", field!(scales[0])).positive();
        t.parameter("scale_de", 44, "m/s", "Scale of NN input de/dt", field!(scales[1])).positive();
        t.parameter("scale_theta", 45, "rad", "Scale of NN input theta", field!(scales[2])).positive();
        t.parameter("scale_omega_z1", 46, "rad/s", "Scale of NN input omega_z1", field!(scales[3])).positive();
        t.parameter("scale_v", 47, "m/s", "Scale of NN input v", field!(scales[4])).positive();
        t.parameter("scale_dy_ref", 48, "m/s", "Scale of NN input dy_em/dt", field!(scales[5])).positive();
        t.parameter("scale_ddy_ref", 49, "m/s2", "Scale of NN input d2y_em/dt2", field!(scales[6])).positive();
        t.parameter("sigma", 51, "1",
            "sigma-modification (leakage) of eqs. (16), (17), (19): adds -sigma Gamma W to each law (0: the paper's laws)",
            field!(gains.sigma)).range(Some(0.0), None);
        t.boolean_parameter("known_terms", 50,
            "Compute the known part Lambda S + lambda de/dt - d2y_em/dt2 of Y (7) explicitly, the NN learns f(x) only (false: the paper's law)",
            field!(gains.known_terms));
        t.enumeration_parameter("structure", 52, &STRUCTURE,
            "Controller structure: pitch_cascade (the default) or depth (the paper's law; its parameters above)",
            field!(structure));
        Self::cascade_table(&mut t);

        t.into_vec()
    }

    model_info!(NnDepthController);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 60.0, step_size: 0.01 }
    }

    fn parameter_sets() -> Vec<ParameterSet> {
        let d = NnDepthController::default();
        let info = NnDepthController::info();
        // The cascade's parameters as the defaults have them, read through the table.
        let cascade_values: Vec<(&'static str, ParameterValue)> = info
            .variables()
            .iter()
            .filter(|v| v.group == Some(CASCADE))
            .map(|v| match v.access {
                fmi_export::Access::Real { get, .. } => (v.name, ParameterValue::Real(get(&d))),
                _ => unreachable!("{} is a Real parameter of the table", v.name),
            })
            .collect();
        vec![
            ParameterSet {
                name: "paper-law",
                description: "The paper's depth-channel law with its case-study gains (today's defaults).",
                values: vec![("structure", ParameterValue::Integer(DEPTH))],
            },
            ParameterSet {
                name: "depth-known-terms",
                description: "The depth-channel law with the known part of Y computed explicitly and k_hat \
                    projected onto [0.5, 2] x the prior (no chattering; forward plane only).",
                values: vec![
                    ("structure", ParameterValue::Integer(DEPTH)),
                    ("known_terms", ParameterValue::Boolean(true)),
                    ("k_min", ParameterValue::Real(-0.0294204)),
                    ("k_max", ParameterValue::Real(-0.0073551)),
                ],
            },
            ParameterSet {
                name: "pitch-cascade",
                description: "The pitch cascade with its default parameters, explicit (the default structure).",
                values: std::iter::once(("structure", ParameterValue::Integer(PITCH_CASCADE)))
                    .chain(cascade_values)
                    .collect(),
            },
        ]
    }

    fn update_initial_unknowns(&mut self) {
        self.reference = Reference { y: self.sensors.y_e, dy: 0.0 };
        self.adaptive.k_hat = self.k_hat_initial();
        self.z = 0.0;
        self.filter = Reference { y: self.sensors.theta, dy: 0.0 };
        self.estimate = Estimate::at(&self.sensors);
    }

    fn update_outputs(&mut self) {
        self.evaluate(self.adaptive.network.norms());
    }

    /// Only inputs and parameters changed since `eval` was computed, none of
    /// which moves the weights (`hidden` sizes them at
    /// fmi2ExitInitializationMode only): the weights' norms in `eval` are
    /// current, and the evaluation after the last step need not repeat them.
    fn update_outputs_after_set(&mut self) {
        let norms = (self.eval.norm_w_ih, self.eval.norm_w_ho);
        debug_assert_eq!(norms, self.adaptive.network.norms(), "eval's norms are of the current weights");
        self.evaluate(norms);
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.validate().map_err(ModelError)?;
        // Weights start at 0 (section 5), sized by `hidden`; the reference
        // starts at rest at the measured depth; the cascade's integral at 0
        // and its command filter at rest at the measured pitch.
        self.adaptive =
            Adaptive { network: Network::zeros(self.hidden as usize), k_hat: self.k_hat_initial(), b_hat: [0.0; 4] };
        self.reference = Reference { y: self.sensors.y_e, dy: 0.0 };
        self.z = 0.0;
        self.filter = Reference { y: self.sensors.theta, dy: 0.0 };
        // The estimator at rest at the measurements.
        self.estimate = Estimate::at(&self.sensors);
        Ok(())
    }

    /// Integrate the adaptation laws (16)-(19) over the step with the inputs
    /// held: explicit Euler in equal substeps of at most 10 ms, the prefilter
    /// in closed form. Euler suffices because the laws are not stiff (dW_ho
    /// does not depend on W_ho, and W_ih enters only through the bounded
    /// sigmoid); the substep bound keeps each increment small whatever step
    /// the master takes, and the projection keeps k_hat in range exactly.
    /// The cascade also advances its outer integral by Euler and its command
    /// filter in closed form with theta_c of the substep's start held.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        self.advance(t, h)?;
        self.update_outputs();
        Ok(())
    }

    /// As `do_step`, without evaluating the law for the outputs at the step's
    /// end: a Gauss-Seidel master sets new inputs before it reads delta_e, and
    /// the export layer evaluates it then (`update_outputs`), once; the next
    /// step starts from that evaluation.
    fn do_step_deferring_outputs(&mut self, t: f64, h: f64) -> Result<StepOutputs, ModelError> {
        self.advance(t, h)?;
        Ok(StepOutputs::Stale)
    }

    /// The internal states: the reference prefilter, the network's weights
    /// (with its size), k_hat, b_hat, and the cascade's outer integral and
    /// command filter. The export layer saves the parameters, the structure
    /// and the inputs from the table; the outputs are recomputed on load.
    fn save_state(&self, out: &mut StateWriter) {
        out.f64s(&[self.reference.y, self.reference.dy]);
        let net = &self.adaptive.network;
        out.u32(net.hidden() as u32);
        out.f64s(net.w_ih_t.as_slice());
        out.f64s(net.w_ho.as_slice());
        out.f64(self.adaptive.k_hat);
        out.f64s(&self.adaptive.b_hat);
        out.f64s(&[self.z, self.filter.y, self.filter.dy]);
        out.f64s(&self.estimate.to_array());
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        let r = input.f64s_exact(2)?;
        self.reference = Reference { y: r[0], dy: r[1] };
        // (The network's size is its own: `hidden` sizes it only at
        // fmi2ExitInitializationMode.)
        let p = input.u32()? as usize;
        if p == 0 || p > MAX_HIDDEN as usize {
            return Err(DecodeError(format!("hidden layer of {p} neurons")));
        }
        let w_ih = input.f64s_exact(p * N_INPUTS)?;
        let w_ho = input.f64s_exact(p)?;
        self.adaptive.network = Network::from_parts(p, &w_ih, &w_ho);
        self.adaptive.k_hat = input.f64()?;
        self.adaptive.b_hat = input.f64s_exact(4)?.try_into().unwrap();
        let c = input.f64s_exact(3)?;
        (self.z, self.filter) = (c[0], Reference { y: c[1], dy: c[2] });
        self.estimate = Estimate::from_array(&input.f64s_exact(Estimate::LEN)?);
        // do_step never leaves non-finite estimates, reference or cascade states behind.
        if !(self.adaptive.is_finite() && self.reference.y.is_finite() && self.reference.dy.is_finite()) {
            return Err(DecodeError("non-finite adaptive state or reference".into()));
        }
        if !(self.z.is_finite() && self.filter.y.is_finite() && self.filter.dy.is_finite()) {
            return Err(DecodeError("non-finite outer integral or command filter".into()));
        }
        if !self.estimate.is_finite() {
            return Err(DecodeError("non-finite measurement estimate".into()));
        }
        // (structure, restored by the export layer before this, is one of
        // its items, as update_outputs below requires.)
        self.check_reachable()?;
        self.update_outputs();
        Ok(())
    }

    /// After initialization the projection (18) keeps k_hat within the
    /// active structure's range: a restored k_hat outside it is no state
    /// do_step could have left.
    fn check_restored(&self, after_initialization: bool) -> Result<(), DecodeError> {
        let (lo, hi) =
            if self.cascade_active() { self.cascade.k_bounds() } else { (self.gains.k_min, self.gains.k_max) };
        if after_initialization && !(lo..=hi).contains(&self.adaptive.k_hat) {
            return Err(DecodeError(format!(
                "k_hat = {} outside its projection range [{lo}, {hi}] in a state saved after initialization",
                self.adaptive.k_hat
            )));
        }
        Ok(())
    }
}

impl NnDepthController {
    /// One communication step of the adaptation (see `do_step`), from
    /// `self.eval` at the step's start; the outputs are left for
    /// `update_outputs` (on error they are current, for the state restored).
    fn advance(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        // Without forward speed the plane has no authority and g_hat = 0:
        // the law then commands 0 and the estimates are held (a master that
        // starts its connections at 0, as fmpy's SSP runner does, sees this
        // on the first step).
        let adapt = self.sensors.v > 0.0;
        let n = ((h / MAX_ADAPTATION_STEP) * (1.0 - 1e-12)).ceil().max(1.0);
        if n > MAX_SUBSTEPS {
            return Err(ModelError(format!(
                "step {h} s is too long: more than {MAX_SUBSTEPS:e} adaptation substeps of {MAX_ADAPTATION_STEP} s (use steps up to {} s)",
                MAX_SUBSTEPS * MAX_ADAPTATION_STEP
            )));
        }
        let sub = h / n;
        debug_assert!(
            {
                let mut copy = self.clone();
                copy.update_outputs();
                let fresh = copy.eval;
                // Bitwise, so that NaN (from extreme but admissible inputs) compares equal to itself.
                [(fresh.delta_e, self.eval.delta_e), (fresh.s_delta, self.eval.s_delta), (fresh.y_hat, self.eval.y_hat)]
                    .iter()
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            },
            "do_step needs self.eval current: call update_outputs after changing inputs or states"
        );
        // The rollback needs the estimates from before the step. In one
        // substep the update writes into the backup's buffers and the two
        // swap, which leaves the old estimates there without a copy.
        let swap = n == 1.0 && adapt && self.scratch.backup.network.hidden() == self.adaptive.network.hidden();
        if !swap {
            self.scratch.backup.copy_from(&self.adaptive);
        }
        let (reference_at_start, z_at_start, filter_at_start) = (self.reference, self.z, self.filter);
        let estimate_at_start = self.estimate;
        let cascade = self.cascade_active();
        let estimating = cascade && self.estimator_gains.on;
        // The command the master applies over the whole step (held): the
        // output at its start, which the estimator's model of the plane's
        // moment takes (not the substeps' evaluations, which only feed the
        // adaptation).
        let delta_applied = self.eval.delta_e;
        let (adaptation, (k_lo, k_hi)) = if cascade {
            (self.cascade.adaptation(&self.gains), self.cascade.k_bounds())
        } else {
            (self.gains.adaptation(), (self.gains.k_min, self.gains.k_max))
        };
        for k in 0..n as u64 {
            if k > 0 {
                // The first substep uses self.eval, which update_outputs keeps
                // current for these inputs and states.
                self.update_outputs();
            }
            // k_hat_t at the substep's start, for the estimator (all its rates are of the start).
            let k_hat_t = self.adaptive.k_hat;
            if adapt {
                law::adaptation_rates_into(&adaptation, &self.eval, &self.adaptive, &mut self.scratch.rates);
                let rates = &self.scratch.rates;
                if swap {
                    law::euler_step_projected_into(&self.adaptive, rates, sub, k_lo, k_hi, &mut self.scratch.backup);
                    std::mem::swap(&mut self.adaptive, &mut self.scratch.backup);
                } else {
                    law::euler_step_projected(&mut self.adaptive, rates, sub, k_lo, k_hi);
                }
                if cascade {
                    self.z += sub * self.signals.outer.z_rate;
                }
            }
            if estimating {
                self.estimate =
                    self.estimate.euler_step(&self.estimator_gains, &self.sensors, delta_applied, k_hat_t, sub);
            }
            // (Reference::advance, the decays e^(-sub/tau) kept between steps.)
            if cascade {
                let tau_f = self.cascade.tau_f;
                let decay = if tau_f > 0.0 { self.scratch.filter_decay.get(tau_f, sub) } else { 0.0 };
                self.filter = self.filter.advance_with_decay(self.signals.outer.theta_c, tau_f, sub, decay);
            }
            let tau = self.tau_ref;
            let decay = if tau > 0.0 { self.scratch.reference_decay.get(tau, sub) } else { 0.0 };
            self.reference = self.reference.advance_with_decay(self.y_cmd, tau, sub, decay);
        }
        let finite = |r: &Reference| r.y.is_finite() && r.dy.is_finite();
        if !(self.adaptive.is_finite()
            && self.z.is_finite()
            && finite(&self.filter)
            && finite(&self.reference)
            && self.estimate.is_finite())
        {
            // (A huge but finite y_cmd can overflow the prefilter; load_state
            // relies on never seeing a non-finite state.)
            self.adaptive.copy_from(&self.scratch.backup);
            (self.reference, self.z, self.filter) = (reference_at_start, z_at_start, filter_at_start);
            self.estimate = estimate_at_start;
            self.update_outputs();
            return Err(ModelError("the adaptation diverged (non-finite weights, reference or cascade states)".into()));
        }
        Ok(())
    }
}

impl NnDepthController {
    /// Reject a restored adaptive state that do_step could never leave
    /// behind, whatever the parameters were set to before initialization.
    /// (k_hat's range is checked by check_restored, for states saved after
    /// initialization only; the network's size is not: before initialization
    /// the bounds and `hidden` may still change, and every state the FMU
    /// saves must restore.)
    fn check_reachable(&self) -> Result<(), DecodeError> {
        let a = &self.adaptive;
        // (19): b_hat += h Gamma_w (|S_Delta| w - sigma b_hat) with w >= 0,
        // from 0: never negative while h Gamma_w sigma <= 1/2 (h at most
        // MAX_ADAPTATION_STEP; the margin covers rounding).
        if self.gains.gamma_w * self.gains.sigma * MAX_ADAPTATION_STEP <= 0.5 {
            if let Some(b) = a.b_hat.iter().find(|b| !(**b >= 0.0)) {
                return Err(DecodeError(format!("b_hat = {b} is negative: eq. (19) never decreases it below 0")));
            }
        }
        Ok(())
    }
}

/// The row group of the pitch cascade's parameters (its parameter set).
pub const CASCADE: &str = "cascade";

export_fmu!(NnDepthController);

#[cfg(test)]
mod tests;
