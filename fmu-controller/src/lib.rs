//! NnDepthController: the NN adaptive depth controller of eqs. (13)-(19),
//! corrected as in the spec, as an FMI 2.0 co-simulation FMU. Control only;
//! the FMI layer is `fmi-export`.

pub mod law;
pub mod network;
pub mod reference;

use fmi_export::{
    export_fmu, model_info, DecodeError, Experiment, FmuModel, ModelError, StateReader, StateWriter, Table, Variable,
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

#[derive(Debug, Clone, PartialEq)]
pub struct NnDepthController {
    pub gains: Gains,
    pub hidden: i32,
    pub tau_ref: f64,
    pub k_hat_start: f64,
    pub scales: [f64; 7],
    pub sensors: Sensors,
    pub y_cmd: f64,
    pub reference: Reference,
    pub adaptive: Adaptive,
    /// The law evaluated at the current inputs and states (outputs read it).
    pub eval: Evaluation,
    scratch: Scratch,
}

/// Buffers reused by `do_step` so that it does not allocate. They carry no
/// state: every comparison treats them as equal.
#[derive(Debug, Clone)]
struct Scratch {
    rates: Rates,
    backup: Adaptive,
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
        let adaptive = Adaptive { network: Network::zeros(10), k_hat: K29_NOMINAL, b_hat: [0.0; 4] };
        let reference = Reference { y: 0.0, dy: 0.0 };
        let scales = [10.0, 5.0, 0.5, 0.2, 30.0, 5.0, 1.0];
        let mut c = NnDepthController {
            eval: law::evaluate(&gains, &scales, &sensors, &ReferenceSignal { y: 0.0, dy: 0.0, ddy: 0.0 }, &adaptive),
            gains,
            hidden: 10,
            tau_ref: 5.0,
            k_hat_start: K29_NOMINAL,
            scales,
            sensors,
            y_cmd: 50.0,
            reference,
            scratch: Scratch { rates: Rates::zeros(10), backup: adaptive.clone() },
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

    /// Parameter checks of fmi2ExitInitializationMode, each with a clear message.
    pub fn validate(&self) -> Result<(), String> {
        let g = &self.gains;
        if !(1..=MAX_HIDDEN).contains(&self.hidden) {
            return Err(format!("hidden = {} rejected: the hidden layer needs 1 to {MAX_HIDDEN} neurons", self.hidden));
        }
        if !(g.epsilon > 0.0) {
            return Err(format!("epsilon = {} rejected: the boundary layer must be positive (S/epsilon)", g.epsilon));
        }
        if !(g.lambda > 0.0) {
            return Err(format!(
                "lambda = {} rejected: the sliding surface S = de/dt + lambda e needs lambda > 0",
                g.lambda
            ));
        }
        if !(g.big_lambda > 0.0) {
            return Err(format!("Lambda = {} rejected: it must be positive (eq. 6)", g.big_lambda));
        }
        for (name, value) in [
            ("Gamma_ho", g.gamma_ho),
            ("Gamma_ih", g.gamma_ih),
            ("Gamma_k", g.gamma_k),
            ("Gamma_w", g.gamma_w),
            ("sigma", g.sigma),
        ] {
            if value < 0.0 {
                return Err(format!("{name} = {value} rejected: adaptation gains must not be negative"));
            }
        }
        if self.tau_ref < 0.0 {
            return Err(format!("tau_ref = {} rejected: must be >= 0 (0 = raw step)", self.tau_ref));
        }
        if !(g.delta_max > 0.0) {
            return Err(format!("delta_max = {} rejected: must be positive", g.delta_max));
        }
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
        for (name, s) in SCALE_NAMES.iter().zip(&self.scales) {
            if !(*s > 0.0) {
                return Err(format!("{name} = {s} rejected: NN input scales must be positive"));
            }
        }
        Ok(())
    }

    pub fn delta_e(&self) -> f64 {
        self.eval.delta_e
    }
}

impl FmuModel for NnDepthController {
    const MODEL_IDENTIFIER: &'static str = "NnDepthController";
    const MODEL_NAME: &'static str = "NN adaptive AUV depth controller";
    const DESCRIPTION: &'static str = "Neural-network adaptive sliding-mode depth controller, eqs. (13)-(19) of \
        'Adaptive Depth Control for AUVs Based on Feedforward Neural Networks', with the errata of the spec fixed.";
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    fn variable_table() -> Vec<Variable<Self>> {
        const ALL_INPUTS: &[&str] = &["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"];
        const DEPTH_INPUTS: &[&str] = &["y_e", "dy_e", "y_cmd"];
        const ERROR_INPUTS: &[&str] = &["y_e", "y_cmd"];
        let mut t = Table::<Self>::default();
        t.input("y_e", 1, "m", "Measured depth y_e (pressure sensor)", |m| m.sensors.y_e, |m, v| m.sensors.y_e = v);
        t.input("dy_e", 2, "m/s", "Measured depth rate dy_e/dt", |m| m.sensors.dy_e, |m, v| m.sensors.dy_e = v);
        t.input(
            "theta",
            3,
            "rad",
            "Measured pitch theta (inclinometer)",
            |m| m.sensors.theta,
            |m, v| m.sensors.theta = v,
        );
        t.input(
            "omega_z1",
            4,
            "rad/s",
            "Measured pitch rate omega_z1 (rate gyro)",
            |m| m.sensors.omega_z1,
            |m, v| m.sensors.omega_z1 = v,
        );
        t.input("v", 5, "m/s", "Measured speed v", |m| m.sensors.v, |m, v| m.sensors.v = v);
        t.input(
            "y_cmd",
            6,
            "m",
            "Depth command (passed through the reference prefilter)",
            |m| m.y_cmd,
            |m, v| m.y_cmd = v,
        );
        t.output(
            "delta_e",
            10,
            "rad",
            "Depth-plane deflection delta_e, eq. (14), clamped to +-delta_max",
            ALL_INPUTS,
            |m| m.eval.delta_e,
        )
        .initially(&[
            "y_e",
            "dy_e",
            "v",
            "y_cmd",
            "lambda",
            "Lambda",
            "tau_ref",
            "delta_max",
            "k_hat_start",
            "known_terms",
        ]);
        t.output("S", 11, "m/s", "Sliding surface S = de/dt + lambda e", DEPTH_INPUTS, |m| m.eval.s)
            .initially(&["y_e", "dy_e", "y_cmd", "lambda", "tau_ref"]);
        t.output("e", 12, "m", "Tracking error e = y_e - y_em", ERROR_INPUTS, |m| m.eval.e)
            .initially(&["y_e", "y_cmd", "tau_ref"]);
        t.output("y_ref", 13, "m", "Filtered reference depth y_em", &["y_cmd"], |m| m.reference_signal().y)
            .initially(&["y_e", "y_cmd", "tau_ref"]);
        t.output("dy_ref", 14, "m/s", "Reference depth rate dy_em/dt", &[], |m| m.reference_signal().dy).initially(&[]);
        t.output("ddy_ref", 15, "m/s2", "Reference depth acceleration d2y_em/dt2", &["y_cmd"], |m| {
            m.reference_signal().ddy
        })
        .initially(&["y_e", "y_cmd", "tau_ref"]);
        t.output("Y_hat", 16, "m/s2", "Estimate of Y(x) of eq. (7) used in eq. (14)", ALL_INPUTS, |m| m.eval.y_hat)
            .initially(&["y_e", "dy_e", "y_cmd", "lambda", "Lambda", "tau_ref", "known_terms"]);
        t.output("u_c", 17, "m/s2", "Compensation term u_c of eq. (15)", ALL_INPUTS, |m| m.eval.u_c).initially(&[]);
        t.output("k_hat", 18, "1/m", "Estimate k_hat of k29 (eq. 18), projected onto [k_min, k_max]", &[], |m| {
            m.adaptive.k_hat
        })
        .initially(&["k_hat_start"]);
        t.output("norm_W_ih", 19, "1", "Frobenius norm of W_ih_hat", &[], |m| m.eval.norm_w_ih).initially(&[]);
        t.output("norm_W_ho", 20, "m/s2", "Frobenius norm of W_ho_hat", &[], |m| m.eval.norm_w_ho).initially(&[]);
        t.output("b_hat_1", 21, "1", "b_hat_1 of eq. (19)", &[], |m| m.adaptive.b_hat[0]).initially(&[]);
        t.output("b_hat_2", 22, "1", "b_hat_2 of eq. (19)", &[], |m| m.adaptive.b_hat[1]).initially(&[]);
        t.output("b_hat_3", 23, "1", "b_hat_3 of eq. (19)", &[], |m| m.adaptive.b_hat[2]).initially(&[]);
        t.output("b_hat_4", 24, "1", "b_hat_4 of eq. (19)", &[], |m| m.adaptive.b_hat[3]).initially(&[]);
        t.parameter(
            "Gamma_ho",
            30,
            "1",
            "Gamma_ho: adaptation gain of W_ho, eq. (16) (paper: 5 I)",
            |m| m.gains.gamma_ho,
            |m, v| m.gains.gamma_ho = v,
        )
        .range(Some(0.0), None);
        t.parameter(
            "Gamma_ih",
            31,
            "1",
            "Gamma_ih: adaptation gain of W_ih, eq. (17) (paper: 0.2 I)",
            |m| m.gains.gamma_ih,
            |m, v| m.gains.gamma_ih = v,
        )
        .range(Some(0.0), None);
        t.parameter(
            "Gamma_k",
            32,
            "1",
            "Gamma_k: adaptation gain of k_hat, eq. (18) (paper: 0.05)",
            |m| m.gains.gamma_k,
            |m, v| m.gains.gamma_k = v,
        )
        .range(Some(0.0), None);
        t.parameter(
            "Gamma_w",
            33,
            "1",
            "Gamma_w: adaptation gain of b_hat, eq. (19) (not in the paper; 0.01 to 0.1 converge, 0 diverges)",
            |m| m.gains.gamma_w,
            |m, v| m.gains.gamma_w = v,
        )
        .range(Some(0.0), None);
        t.parameter(
            "lambda",
            34,
            "1/s",
            "lambda: slope of the sliding surface S = de/dt + lambda e (paper: 4)",
            |m| m.gains.lambda,
            |m, v| m.gains.lambda = v,
        );
        t.parameter(
            "Lambda",
            35,
            "1/s",
            "Lambda of eq. (6): the S-dynamics the NN's Y of eq. (7) contains; used by the law only with known_terms",
            |m| m.gains.big_lambda,
            |m, v| m.gains.big_lambda = v,
        );
        t.parameter(
            "epsilon",
            36,
            "m/s",
            "epsilon: boundary-layer width of S_Delta (paper: 0.3)",
            |m| m.gains.epsilon,
            |m, v| m.gains.epsilon = v,
        );
        t.integer_parameter(
            "hidden",
            37,
            "p: number of hidden neurons of the NN, eq. (3) (paper: 10)",
            |m| m.hidden,
            |m, v| m.hidden = v,
        );
        t.parameter(
            "tau_ref",
            38,
            "s",
            "Time constant of the critically damped reference prefilter (0 = raw step)",
            |m| m.tau_ref,
            |m, v| m.tau_ref = v,
        );
        t.parameter(
            "delta_max",
            39,
            "rad",
            "delta_max: deflection limit; delta_e is clamped to +-delta_max",
            |m| m.gains.delta_max,
            |m, v| m.gains.delta_max = v,
        );
        t.parameter(
            "k_hat_start",
            40,
            "1/m",
            "k_hat(0): initial estimate of k29",
            |m| m.k_hat_start,
            |m, v| m.k_hat_start = v,
        );
        t.parameter(
            "k_min",
            41,
            "1/m",
            "Lower projection bound of k_hat (same sign as k_max, not containing 0)",
            |m| m.gains.k_min,
            |m, v| m.gains.k_min = v,
        );
        t.parameter("k_max", 42, "1/m", "Upper projection bound of k_hat", |m| m.gains.k_max, |m, v| m.gains.k_max = v);
        t.parameter("scale_e", 43, "m", "Scale of NN input e", |m| m.scales[0], |m, v| m.scales[0] = v);
        t.parameter("scale_de", 44, "m/s", "Scale of NN input de/dt", |m| m.scales[1], |m, v| m.scales[1] = v);
        t.parameter("scale_theta", 45, "rad", "Scale of NN input theta", |m| m.scales[2], |m, v| m.scales[2] = v);
        t.parameter(
            "scale_omega_z1",
            46,
            "rad/s",
            "Scale of NN input omega_z1",
            |m| m.scales[3],
            |m, v| m.scales[3] = v,
        );
        t.parameter("scale_v", 47, "m/s", "Scale of NN input v", |m| m.scales[4], |m, v| m.scales[4] = v);
        t.parameter("scale_dy_ref", 48, "m/s", "Scale of NN input dy_em/dt", |m| m.scales[5], |m, v| m.scales[5] = v);
        t.parameter(
            "scale_ddy_ref",
            49,
            "m/s2",
            "Scale of NN input d2y_em/dt2",
            |m| m.scales[6],
            |m, v| m.scales[6] = v,
        );
        t.parameter("sigma", 51, "1", "sigma-modification (leakage) of eqs. (16), (17), (19): adds -sigma Gamma W to each law (0: the paper's laws)",
                    |m| m.gains.sigma, |m, v| m.gains.sigma = v)
            .range(Some(0.0), None);
        t.boolean_parameter("known_terms", 50, "Compute the known part Lambda S + lambda de/dt - d2y_em/dt2 of Y (7) explicitly, the NN learns f(x) only (false: the paper's law)",
                            |m| m.gains.known_terms, |m, v| m.gains.known_terms = v);
        t.into_vec()
    }

    model_info!(NnDepthController);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 60.0, step_size: 0.01 }
    }

    fn update_initial_unknowns(&mut self) {
        self.reference = Reference { y: self.sensors.y_e, dy: 0.0 };
        self.adaptive.k_hat = self.k_hat_start;
    }

    fn update_outputs(&mut self) {
        let reference = self.reference_signal();
        law::evaluate_into(&self.gains, &self.scales, &self.sensors, &reference, &self.adaptive, &mut self.eval);
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.validate().map_err(ModelError)?;
        // Weights start at 0 (section 5), sized by `hidden`; the reference
        // starts at rest at the measured depth.
        self.adaptive =
            Adaptive { network: Network::zeros(self.hidden as usize), k_hat: self.k_hat_start, b_hat: [0.0; 4] };
        self.reference = Reference { y: self.sensors.y_e, dy: 0.0 };
        Ok(())
    }

    /// Integrate the adaptation laws (16)-(19) over the step with the inputs
    /// held: explicit Euler in equal substeps of at most 10 ms, the prefilter
    /// in closed form. Euler suffices because the laws are not stiff (dW_ho
    /// does not depend on W_ho, and W_ih enters only through the bounded
    /// sigmoid); the substep bound keeps each increment small whatever step
    /// the master takes, and the projection keeps k_hat in range exactly.
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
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
                let fresh =
                    law::evaluate(&self.gains, &self.scales, &self.sensors, &self.reference_signal(), &self.adaptive);
                // Bitwise, so that NaN (from extreme but admissible inputs) compares equal to itself.
                [(fresh.delta_e, self.eval.delta_e), (fresh.s_delta, self.eval.s_delta), (fresh.y_hat, self.eval.y_hat)]
                    .iter()
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            },
            "do_step needs self.eval current: call update_outputs after changing inputs or states"
        );
        self.scratch.backup.copy_from(&self.adaptive);
        let reference_at_start = self.reference;
        for k in 0..n as u64 {
            if k > 0 {
                // The first substep uses self.eval, which update_outputs keeps
                // current for these inputs and states.
                self.update_outputs();
            }
            if adapt {
                law::rates_into(&self.gains, &self.eval, &self.adaptive, &mut self.scratch.rates);
                law::euler_step(&mut self.adaptive, &self.scratch.rates, sub, &self.gains);
            }
            self.reference = self.reference.advance(self.y_cmd, self.tau_ref, sub);
        }
        if !self.adaptive.is_finite() {
            self.adaptive.copy_from(&self.scratch.backup);
            self.reference = reference_at_start;
            self.update_outputs();
            return Err(ModelError("the adaptation diverged (non-finite weights)".into()));
        }
        self.update_outputs();
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        let g = &self.gains;
        out.f64s(&[
            g.gamma_ho,
            g.gamma_ih,
            g.gamma_k,
            g.gamma_w,
            g.lambda,
            g.big_lambda,
            g.epsilon,
            g.delta_max,
            g.k_min,
            g.k_max,
            g.sigma,
        ]);
        out.bool(g.known_terms);
        out.i32(self.hidden);
        out.f64(self.tau_ref);
        out.f64(self.k_hat_start);
        out.f64s(&self.scales);
        let s = &self.sensors;
        out.f64s(&[s.y_e, s.dy_e, s.theta, s.omega_z1, s.v, self.y_cmd, self.reference.y, self.reference.dy]);
        let net = &self.adaptive.network;
        out.u32(net.hidden() as u32);
        out.f64s(net.w_ih_t.as_slice());
        out.f64s(net.w_ho.as_slice());
        out.f64(self.adaptive.k_hat);
        out.f64s(&self.adaptive.b_hat);
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        let g = input.f64s_exact(11)?;
        let known_terms = input.bool()?;
        self.gains = Gains {
            gamma_ho: g[0],
            gamma_ih: g[1],
            gamma_k: g[2],
            gamma_w: g[3],
            lambda: g[4],
            big_lambda: g[5],
            epsilon: g[6],
            delta_max: g[7],
            k_min: g[8],
            k_max: g[9],
            sigma: g[10],
            known_terms,
        };
        self.hidden = input.i32()?;
        self.tau_ref = input.f64()?;
        self.k_hat_start = input.f64()?;
        self.scales = input.f64s_exact(7)?.try_into().unwrap();
        let s = input.f64s_exact(8)?;
        self.sensors = Sensors { y_e: s[0], dy_e: s[1], theta: s[2], omega_z1: s[3], v: s[4] };
        self.y_cmd = s[5];
        self.reference = Reference { y: s[6], dy: s[7] };
        let p = input.u32()? as usize;
        if p == 0 || p > MAX_HIDDEN as usize {
            return Err(DecodeError(format!("hidden layer of {p} neurons")));
        }
        let w_ih = input.f64s_exact(p * N_INPUTS)?;
        let w_ho = input.f64s_exact(p)?;
        self.adaptive.network = Network::from_parts(p, &w_ih, &w_ho);
        self.adaptive.k_hat = input.f64()?;
        self.adaptive.b_hat = input.f64s_exact(4)?.try_into().unwrap();
        // do_step never leaves non-finite estimates or reference behind.
        if !(self.adaptive.is_finite() && self.reference.y.is_finite() && self.reference.dy.is_finite()) {
            return Err(DecodeError("non-finite adaptive state or reference".into()));
        }
        self.update_outputs();
        Ok(())
    }
}

export_fmu!(NnDepthController);

#[cfg(test)]
mod tests;
