//! The pitch cascade (spec section 5, contract of issue 8): a slow
//! path-angle PI on depth commands the pitch, a critically damped filter
//! smooths that command, and the paper's NN adaptive sliding-mode law
//! (3), (12)-(19) tracks it on the pitch channel, where the plane's moment
//! k39 v^2 delta acts directly. Pure functions of the sensors, the
//! reference, the outer integral, the command filter and the adaptive state.

use crate::law::{self, Adaptation, Adaptive, Evaluation, Gains, ReferenceSignal, Sensors};
use crate::network::InputVector;
use crate::reference::Reference;

/// The cascade's own parameters (the FMU's; SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeGains {
    /// Outer path-angle PI: proportional (1/s) and integral (1/s^2) gains.
    pub k_p: f64,
    pub k_i: f64,
    /// Bound of the pitch command theta_c, rad.
    pub theta_max: f64,
    /// Command filter time constant, s (0: theta_d = theta_c, no derivatives).
    pub tau_f: f64,
    /// Inner sliding surface S_t = de_t + lambda_t e_t, 1/s.
    pub lambda_t: f64,
    /// Known S-dynamics gain Lambda_t of the inner loop, 1/s.
    pub big_lambda_t: f64,
    /// Inner boundary layer, rad/s.
    pub epsilon_t: f64,
    /// Gains of (16) and (17) on the pitch channel.
    pub gamma_ho_t: f64,
    pub gamma_ih_t: f64,
    /// Gain of (18), normalised: the effective gain is gamma_k_t k39_prior^2.
    pub gamma_k_t: f64,
    /// Prior of the plane moment k39, 1/m^2: k_hat_t(0), and the projection
    /// range [0.5, 2] k39_prior.
    pub k39_prior: f64,
    /// NN input scales of e_t (rad), de_t (rad/s), Theta (rad), theta_d'' (rad/s^2).
    pub scale_e_t: f64,
    pub scale_de_t: f64,
    pub scale_big_theta: f64,
    pub scale_ddtheta_d: f64,
}

impl Default for CascadeGains {
    /// The spec's design: derived from the k39 prior alone (docs/controller-design.md).
    fn default() -> Self {
        CascadeGains {
            k_p: 0.45,
            k_i: 0.07,
            theta_max: 20f64.to_radians(),
            tau_f: 0.1,
            lambda_t: 3.0,
            big_lambda_t: 6.0,
            epsilon_t: 0.005,
            gamma_ho_t: 20.0,
            gamma_ih_t: 0.2,
            gamma_k_t: 0.5,
            k39_prior: K39_PRIOR,
            scale_e_t: 0.1,
            scale_de_t: 0.2,
            scale_big_theta: 0.2,
            scale_ddtheta_d: 1.0,
        }
    }
}

/// k39 of the default vehicle (the same for a forward and a stern plane).
pub const K39_PRIOR: f64 = 0.0126885;

/// The projection range of k_hat_t relative to the prior.
pub const K39_RANGE: (f64, f64) = (0.5, 2.0);

impl CascadeGains {
    /// The projection bounds of k_hat_t, [0.5, 2] k39_prior, sorted (a
    /// negative prior flips them).
    pub fn k_bounds(&self) -> (f64, f64) {
        let (a, b) = (K39_RANGE.0 * self.k39_prior, K39_RANGE.1 * self.k39_prior);
        (a.min(b), a.max(b))
    }

    /// The gains of (16)-(19) on the pitch channel; Gamma_w and sigma are
    /// shared with the depth law.
    pub fn adaptation(&self, shared: &Gains) -> Adaptation {
        Adaptation {
            gamma_ho: self.gamma_ho_t,
            gamma_ih: self.gamma_ih_t,
            gamma_k: self.gamma_k_t * self.k39_prior * self.k39_prior,
            gamma_w: shared.gamma_w,
            sigma: shared.sigma,
        }
    }

    /// The cascade's rule that no range expresses, checked at
    /// fmi2ExitInitializationMode (each parameter's range is in the variable
    /// table and checked on every set).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.k39_prior != 0.0 && self.k39_prior.is_finite()) {
            return Err(format!(
                "k39_prior = {:?} rejected: the prior of k39 must be nonzero and finite (g_hat = k_hat_t v^2 is \
                 inverted; k_hat_t stays in [0.5, 2] k39_prior)",
                self.k39_prior
            ));
        }
        Ok(())
    }
}

/// The outer loop's result at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outer {
    /// The unbounded path-angle command (dy_em - k_p e - k_i z)/v, rad.
    pub u_o: f64,
    /// The pitch command, u_o (plus the estimator's pitch offset alpha_hat)
    /// clamped to +-theta_max.
    pub theta_c: f64,
    /// dz/dt of the outer integral (0 while winding up against the bound).
    pub z_rate: f64,
}

/// The path-angle PI: the vehicle must climb at dy_em/v plus the
/// correction, as a pitch command (theta ~ Theta at small alpha). Without
/// forward speed there is no path to command: u_o = 0.
pub fn outer_loop(g: &CascadeGains, e: f64, z: f64, dy_em: f64, v: f64) -> Outer {
    outer_loop_with_offset(g, e, z, dy_em, v, None)
}

/// [`outer_loop`] with the estimator's pitch offset: theta_c = clamp(u_o +
/// alpha_hat), the pitch that flies the path angle u_o (None: theta_c =
/// clamp(u_o), bit for bit the loop without an estimator).
pub fn outer_loop_with_offset(g: &CascadeGains, e: f64, z: f64, dy_em: f64, v: f64, alpha_hat: Option<f64>) -> Outer {
    let u_o = if v > 0.0 { (dy_em - g.k_p * e - g.k_i * z) / v } else { 0.0 };
    // (Without forward speed no offset either: theta_c = 0, no authority.)
    let u_p = match alpha_hat {
        Some(a) if v > 0.0 => u_o + a,
        _ => u_o,
    };
    // max/min: a bound edited into a saved state must not panic.
    let theta_c = u_p.min(g.theta_max).max(-g.theta_max);
    // Anti-windup: z is frozen while the command is beyond a bound and e would push it further.
    let winding_up = (u_p > g.theta_max && e < 0.0) || (u_p < -g.theta_max && e > 0.0);
    Outer { u_o, theta_c, z_rate: if winding_up { 0.0 } else { e } }
}

/// Everything the cascade computes at one instant besides the inner law's
/// [`Evaluation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeSignals {
    /// Depth error e = y_e - y_em.
    pub e: f64,
    pub outer: Outer,
    /// The command filter's output theta_d, theta_d', theta_d''.
    pub theta_d: f64,
    pub dtheta_d: f64,
    pub ddtheta_d: f64,
}

impl CascadeSignals {
    pub const ZERO: CascadeSignals = CascadeSignals {
        e: 0.0,
        outer: Outer { u_o: 0.0, theta_c: 0.0, z_rate: 0.0 },
        theta_d: 0.0,
        dtheta_d: 0.0,
        ddtheta_d: 0.0,
    };
}

/// The inner law's NN input x_a = (e_t, de_t, theta, omega_z1, v, Theta,
/// theta_d'') / scales, -1. `shared_scales` are the FMU's seven scales, of
/// which theta's, omega_z1's and v's (indices 2-4) are shared.
fn inner_input(
    g: &CascadeGains,
    shared_scales: &[f64; 7],
    sensors: &Sensors,
    e_t: f64,
    de_t: f64,
    ddtheta_d: f64,
) -> InputVector {
    let mut x_a = InputVector::zeros();
    x_a[0] = e_t / g.scale_e_t;
    x_a[1] = de_t / g.scale_de_t;
    x_a[2] = sensors.theta / shared_scales[2];
    x_a[3] = sensors.omega_z1 / shared_scales[3];
    x_a[4] = sensors.v / shared_scales[4];
    x_a[5] = law::path_angle(sensors) / g.scale_big_theta;
    x_a[6] = ddtheta_d / g.scale_ddtheta_d;
    x_a[7] = -1.0;
    x_a
}

/// Evaluate the cascade for the held sensors and the current states: the
/// outer PI on the depth error, the command filter's output, and the inner
/// NN law on the pitch error, into `signals` and `inner` (no allocation once
/// `inner` is sized). `adaptive.k_hat` is k_hat_t; `alpha_hat` the
/// estimator's pitch offset (None without the estimator).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_into(
    g: &CascadeGains,
    shared: &Gains,
    shared_scales: &[f64; 7],
    sensors: &Sensors,
    alpha_hat: Option<f64>,
    reference: &ReferenceSignal,
    z: f64,
    filter: &Reference,
    adaptive: &Adaptive,
    signals: &mut CascadeSignals,
    inner: &mut Evaluation,
) {
    let norms = adaptive.network.norms();
    evaluate_with_norms_into(
        g,
        shared,
        shared_scales,
        sensors,
        alpha_hat,
        reference,
        z,
        filter,
        adaptive,
        norms,
        signals,
        inner,
    );
}

/// [`evaluate_into`] with the weights' norms given (see
/// [`law::sliding_nn_with_norms_into`]).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_with_norms_into(
    g: &CascadeGains,
    shared: &Gains,
    shared_scales: &[f64; 7],
    sensors: &Sensors,
    alpha_hat: Option<f64>,
    reference: &ReferenceSignal,
    z: f64,
    filter: &Reference,
    adaptive: &Adaptive,
    norms: (f64, f64),
    signals: &mut CascadeSignals,
    inner: &mut Evaluation,
) {
    let e = sensors.y_e - reference.y;
    let outer = outer_loop_with_offset(g, e, z, reference.dy, sensors.v, alpha_hat);
    // The command filter is the reference prefilter's critically damped
    // second-order filter, here on theta_c (tau_f = 0 passes it through).
    let (theta_d, dtheta_d, ddtheta_d) = filter.output(outer.theta_c, g.tau_f);
    *signals = CascadeSignals { e, outer, theta_d, dtheta_d, ddtheta_d };
    let e_t = sensors.theta - theta_d;
    let de_t = sensors.omega_z1 - dtheta_d;
    let s_t = de_t + g.lambda_t * e_t;
    inner.e = e_t;
    inner.de = de_t;
    let x_a = inner_input(g, shared_scales, sensors, e_t, de_t, ddtheta_d);
    law::sliding_nn_with_norms_into(s_t, g.epsilon_t, x_a, adaptive, norms, inner);
    // dS_t/dt = f_t + k39 v^2 delta + lambda_t de_t - theta_d'': the known
    // part Lambda_t S_t + lambda_t de_t - theta_d'' is explicit, the NN
    // approximates f_t.
    inner.y_hat = inner.forward.y_hat + g.big_lambda_t * s_t + g.lambda_t * de_t - ddtheta_d;
    // g_hat = k_hat_t v^2: k39 has the same sign for either plane; no
    // forward speed, no authority.
    let g_factor = if sensors.v > 0.0 { sensors.v * sensors.v } else { 0.0 };
    law::invert_into(inner, g_factor, adaptive.k_hat, shared.delta_max);
}

#[cfg(test)]
mod tests;
