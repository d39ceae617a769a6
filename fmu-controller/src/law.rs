//! The NN adaptive control law, eqs. (13)-(19), with the spec's errata fixed.
//! Pure functions of the sensors, the reference and the adaptive state.

use crate::network::{Forward, InputVector, InputWeights, Network};
use nalgebra::DVector;

/// Gains and limits of the law (the FMU's parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// Gamma_ho of eq. (16) (a scalar times I).
    pub gamma_ho: f64,
    /// Gamma_ih of eq. (17).
    pub gamma_ih: f64,
    /// Gamma_k of eq. (18).
    pub gamma_k: f64,
    /// Gamma_w of eq. (19) (not given in the paper; spec erratum 7).
    pub gamma_w: f64,
    /// lambda of the sliding surface S = de/dt + lambda e.
    pub lambda: f64,
    /// Lambda of eq. (6): only used by the law when `known_terms` is set.
    pub big_lambda: f64,
    /// epsilon: boundary-layer width of S_Delta.
    pub epsilon: f64,
    /// Deflection limit delta_max, rad (erratum 11).
    pub delta_max: f64,
    /// Projection bounds of k_hat (erratum 6); same sign, k_min < k_max.
    pub k_min: f64,
    pub k_max: f64,
    /// sigma-modification (leakage): each law gets a term -sigma Gamma W that
    /// pulls the estimate back to 0, bounding it without persistent
    /// excitation. 0: the paper's laws.
    pub sigma: f64,
    /// Compute the known part Lambda S + lambda de/dt - d2y_em/dt2 of Y (7)
    /// explicitly and let the NN approximate only f(x). Off: the paper's law.
    pub known_terms: bool,
}

/// The measured signals (controller inputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    pub y_e: f64,
    pub dy_e: f64,
    pub theta: f64,
    pub omega_z1: f64,
    pub v: f64,
}

/// The filtered reference y_em and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSignal {
    pub y: f64,
    pub dy: f64,
    pub ddy: f64,
}

/// What the law adapts: the network, k_hat and b_hat.
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptive {
    pub network: Network,
    pub k_hat: f64,
    pub b_hat: [f64; 4],
}

/// sat(h) of section 4.
pub fn sat(h: f64) -> f64 {
    h.clamp(-1.0, 1.0)
}

/// S_Delta = S - epsilon sat(S / epsilon): zero inside the boundary layer.
pub fn s_delta(s: f64, epsilon: f64) -> f64 {
    s - epsilon * sat(s / epsilon)
}

/// Everything the law computes at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// e = y_e - y_em (erratum 1) and its rate.
    pub e: f64,
    pub de: f64,
    /// Sliding surface S = de + lambda e (erratum 2) and S_Delta.
    pub s: f64,
    pub s_delta: f64,
    /// The NN input x_a = (x / scales, -1) (erratum 9).
    pub x_a: InputVector,
    pub forward: Forward,
    /// w of eq. (12): (1, |x_a|, |W_ho|_F |x_a|, |W_ih|_F |x_a|).
    pub w: [f64; 4],
    /// The estimate of Y (7) used in (14).
    pub y_hat: f64,
    /// u_c of eq. (15).
    pub u_c: f64,
    /// -v^2 cos(Theta), Theta = asin(dy_e / v) (erratum 8): g_hat = k_hat times this.
    pub g_factor: f64,
    /// Eq. (14) before and after the clamp to +-delta_max.
    pub delta_command: f64,
    pub delta_e: f64,
}

/// The NN input of erratum 9, each signal divided by its scale.
pub fn nn_input(sensors: &Sensors, reference: &ReferenceSignal, e: f64, de: f64, scales: &[f64; 7]) -> InputVector {
    let x = [e, de, sensors.theta, sensors.omega_z1, sensors.v, reference.dy, reference.ddy];
    let mut x_a = InputVector::zeros();
    for i in 0..7 {
        x_a[i] = x[i] / scales[i];
    }
    x_a[7] = -1.0;
    x_a
}

/// Evaluate the control law (13)-(15) for the current signals and estimates.
pub fn evaluate(gains: &Gains, scales: &[f64; 7], sensors: &Sensors, reference: &ReferenceSignal, adaptive: &Adaptive) -> Evaluation {
    let e = sensors.y_e - reference.y;
    let de = sensors.dy_e - reference.dy;
    let s = de + gains.lambda * e;
    let s_delta = s_delta(s, gains.epsilon);
    let x_a = nn_input(sensors, reference, e, de, scales);
    let forward = adaptive.network.forward(&x_a);
    let (norm_ih, norm_ho) = adaptive.network.norms();
    let norm_xa = x_a.norm();
    let w = [1.0, norm_xa, norm_ho * norm_xa, norm_ih * norm_xa];
    let y_hat = if gains.known_terms {
        forward.y_hat + gains.big_lambda * s + gains.lambda * de - reference.ddy
    } else {
        forward.y_hat
    };
    let b_w: f64 = adaptive.b_hat.iter().zip(&w).map(|(b, w)| b * w).sum();
    let u_c = -sat(s / gains.epsilon) * b_w;
    // Theta from the depth rate: alpha is not measured.
    let path_angle = if sensors.v > 0.0 { (sensors.dy_e / sensors.v).clamp(-1.0, 1.0).asin() } else { 0.0 };
    let g_factor = -sensors.v * sensors.v * path_angle.cos();
    let g_hat = adaptive.k_hat * g_factor;
    // g_hat is kept away from 0 by the projection of k_hat; v = 0 is the only way left.
    let delta_command = if g_hat != 0.0 { (-y_hat + u_c) / g_hat } else { 0.0 };
    let delta_e = delta_command.clamp(-gains.delta_max, gains.delta_max);
    Evaluation { e, de, s, s_delta, x_a, forward, w, y_hat, u_c, g_factor, delta_command, delta_e }
}

/// Time derivatives of the adaptive state, eqs. (16)-(19) as corrected.
#[derive(Debug, Clone, PartialEq)]
pub struct Rates {
    pub w_ih: InputWeights,
    pub w_ho: DVector<f64>,
    pub k_hat: f64,
    pub b_hat: [f64; 4],
}

pub fn rates(gains: &Gains, ev: &Evaluation, adaptive: &Adaptive) -> Rates {
    let f = &ev.forward;
    let sd = ev.s_delta;
    // (16): dW_ho^T/dt = Gamma_ho (s - s' W_ih x_a) S_Delta (erratum 3).
    let net = &adaptive.network;
    let w_ho = (&f.s - f.s_prime.component_mul(&f.z)) * (gains.gamma_ho * sd) - &net.w_ho * (gains.sigma * gains.gamma_ho);
    // (17): dW_ih^T/dt = Gamma_ih x_a S_Delta W_ho s'  =>  dW_ih = Gamma_ih S_Delta (W_ho s')^T x_a^T.
    let w_ho_s = net.w_ho.component_mul(&f.s_prime);
    let w_ih = &w_ho_s * ev.x_a.transpose() * (gains.gamma_ih * sd) - &net.w_ih * (gains.sigma * gains.gamma_ih);
    // (18) with the applied deflection (errata 5 and 11).
    let k_hat = gains.gamma_k * sd * ev.g_factor * ev.delta_e;
    // (19): db_hat/dt = Gamma_w |S_Delta| w.
    let mut b_hat = ev.w.map(|w| gains.gamma_w * sd.abs() * w);
    for (rate, b) in b_hat.iter_mut().zip(&adaptive.b_hat) {
        *rate -= gains.sigma * gains.gamma_w * b;
    }
    Rates { w_ih, w_ho, k_hat, b_hat }
}

/// Project k_hat onto [k_min, k_max] (erratum 6), so g_hat keeps its sign.
pub fn project_k(k: f64, gains: &Gains) -> f64 {
    k.clamp(gains.k_min, gains.k_max)
}

/// One explicit Euler step of the adaptation with the inputs held.
pub fn euler_step(adaptive: &mut Adaptive, r: &Rates, h: f64, gains: &Gains) {
    adaptive.network.w_ih += &r.w_ih * h;
    adaptive.network.w_ho += &r.w_ho * h;
    adaptive.k_hat = project_k(adaptive.k_hat + h * r.k_hat, gains);
    for i in 0..4 {
        adaptive.b_hat[i] += h * r.b_hat[i];
    }
}

#[cfg(test)]
mod tests;
