//! The NN adaptive control law, eqs. (13)-(19), with the spec's errata fixed.
//! Pure functions of the sensors, the reference and the adaptive state.

use crate::network::{Forward, InputVector, Network, N_INPUTS};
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

/// The adaptation gains of (16)-(19) and the leakage, as the rates need them
/// (the depth law's from [`Gains`], the pitch cascade's from its own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation {
    pub gamma_ho: f64,
    pub gamma_ih: f64,
    pub gamma_k: f64,
    pub gamma_w: f64,
    pub sigma: f64,
}

impl Gains {
    pub fn adaptation(&self) -> Adaptation {
        Adaptation {
            gamma_ho: self.gamma_ho,
            gamma_ih: self.gamma_ih,
            gamma_k: self.gamma_k,
            gamma_w: self.gamma_w,
            sigma: self.sigma,
        }
    }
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

impl Adaptive {
    /// Overwrite with `other`, reusing the buffers when the sizes match.
    pub fn copy_from(&mut self, other: &Adaptive) {
        self.network.copy_from(&other.network);
        self.k_hat = other.k_hat;
        self.b_hat = other.b_hat;
    }

    pub fn is_finite(&self) -> bool {
        self.network.is_finite() && self.k_hat.is_finite() && self.b_hat.iter().sum::<f64>().is_finite()
    }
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
    /// ||W_ih||_F and ||W_ho||_F.
    pub norm_w_ih: f64,
    pub norm_w_ho: f64,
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

impl Evaluation {
    /// An evaluation buffer for a network of `hidden` neurons.
    pub fn new(hidden: usize) -> Self {
        Evaluation {
            e: 0.0,
            de: 0.0,
            s: 0.0,
            s_delta: 0.0,
            x_a: InputVector::zeros(),
            forward: Forward::zeros(hidden),
            norm_w_ih: 0.0,
            norm_w_ho: 0.0,
            w: [0.0; 4],
            y_hat: 0.0,
            u_c: 0.0,
            g_factor: 0.0,
            delta_command: 0.0,
            delta_e: 0.0,
        }
    }
}

/// Theta = asin(dy_e / v) (erratum 8: alpha is not measured); 0 without
/// forward speed.
pub fn path_angle(sensors: &Sensors) -> f64 {
    if sensors.v > 0.0 {
        (sensors.dy_e / sensors.v).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    }
}

/// The part of the sliding-mode NN law that both structures share, for the
/// surface `s` and the NN input `x_a`: S_Delta, the forward pass (3), the
/// norms, w of (12) and u_c of (15). Leaves y_hat and the command to the
/// caller (see [`invert_into`]).
pub fn sliding_nn_into(s: f64, epsilon: f64, x_a: InputVector, adaptive: &Adaptive, out: &mut Evaluation) {
    sliding_nn_with_norms_into(s, epsilon, x_a, adaptive, adaptive.network.norms(), out);
}

/// [`sliding_nn_into`] with the weights' Frobenius norms given (`norms`
/// must be `adaptive.network.norms()`, e.g. kept from the last evaluation
/// when only the inputs changed since).
pub fn sliding_nn_with_norms_into(
    s: f64,
    epsilon: f64,
    x_a: InputVector,
    adaptive: &Adaptive,
    norms: (f64, f64),
    out: &mut Evaluation,
) {
    out.s = s;
    out.s_delta = s_delta(s, epsilon);
    out.x_a = x_a;
    adaptive.network.forward_into(&out.x_a, &mut out.forward);
    let (norm_ih, norm_ho) = norms;
    out.norm_w_ih = norm_ih;
    out.norm_w_ho = norm_ho;
    let norm_xa = out.x_a.norm();
    out.w = [1.0, norm_xa, norm_ho * norm_xa, norm_ih * norm_xa];
    let b_w: f64 = adaptive.b_hat.iter().zip(&out.w).map(|(b, w)| b * w).sum();
    out.u_c = -sat(s / epsilon) * b_w;
}

/// The command of (14) from `out.y_hat` and `out.u_c`: delta = (-Y_hat +
/// u_c) / g_hat with g_hat = k_hat g_factor (no command when g_hat = 0),
/// clamped to +-delta_max.
pub fn invert_into(out: &mut Evaluation, g_factor: f64, k_hat: f64, delta_max: f64) {
    out.g_factor = g_factor;
    let g_hat = k_hat * g_factor;
    // g_hat is kept away from 0 by the projection of k_hat; v = 0 is the only way left.
    out.delta_command = if g_hat != 0.0 { (-out.y_hat + out.u_c) / g_hat } else { 0.0 };
    // max/min rather than clamp: an invalid delta_max (rejected at
    // initialization) must not panic while it is being set.
    out.delta_e = out.delta_command.min(delta_max).max(-delta_max);
}

/// Evaluate the control law (13)-(15) for the current signals and estimates.
pub fn evaluate(
    gains: &Gains,
    scales: &[f64; 7],
    sensors: &Sensors,
    reference: &ReferenceSignal,
    adaptive: &Adaptive,
) -> Evaluation {
    let mut out = Evaluation::new(adaptive.network.hidden());
    evaluate_into(gains, scales, sensors, reference, adaptive, &mut out);
    out
}

/// [`evaluate`] into an existing buffer (no allocation once sized).
pub fn evaluate_into(
    gains: &Gains,
    scales: &[f64; 7],
    sensors: &Sensors,
    reference: &ReferenceSignal,
    adaptive: &Adaptive,
    out: &mut Evaluation,
) {
    evaluate_with_norms_into(gains, scales, sensors, reference, adaptive, adaptive.network.norms(), out);
}

/// [`evaluate_into`] with the weights' norms given (see [`sliding_nn_with_norms_into`]).
pub fn evaluate_with_norms_into(
    gains: &Gains,
    scales: &[f64; 7],
    sensors: &Sensors,
    reference: &ReferenceSignal,
    adaptive: &Adaptive,
    norms: (f64, f64),
    out: &mut Evaluation,
) {
    let e = sensors.y_e - reference.y;
    let de = sensors.dy_e - reference.dy;
    let s = de + gains.lambda * e;
    out.e = e;
    out.de = de;
    sliding_nn_with_norms_into(s, gains.epsilon, nn_input(sensors, reference, e, de, scales), adaptive, norms, out);
    out.y_hat = if gains.known_terms {
        out.forward.y_hat + gains.big_lambda * s + gains.lambda * de - reference.ddy
    } else {
        out.forward.y_hat
    };
    // Without forward speed the plane has no authority: g = 0, no command.
    let g_factor = if sensors.v > 0.0 { -sensors.v * sensors.v * path_angle(sensors).cos() } else { 0.0 };
    invert_into(out, g_factor, adaptive.k_hat, gains.delta_max);
}

/// Time derivatives of the adaptive state, eqs. (16)-(19) as corrected.
/// dW_ih of (17) is rank one plus the leakage, and is kept in that form:
/// `dW_ih(j, i) = w_ih_row[j] w_ih_column[i] - w_ih_leak W_ih(j, i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rates {
    pub w_ih_row: DVector<f64>,
    pub w_ih_column: InputVector,
    pub w_ih_leak: f64,
    pub w_ho: DVector<f64>,
    pub k_hat: f64,
    pub b_hat: [f64; 4],
}

impl Rates {
    pub fn zeros(hidden: usize) -> Self {
        Rates {
            w_ih_row: DVector::zeros(hidden),
            w_ih_column: InputVector::zeros(),
            w_ih_leak: 0.0,
            w_ho: DVector::zeros(hidden),
            k_hat: 0.0,
            b_hat: [0.0; 4],
        }
    }

    /// Element (j, i) of dW_ih/dt for the network `current`.
    pub fn w_ih(&self, j: usize, i: usize, current: &Network) -> f64 {
        self.w_ih_row[j] * self.w_ih_column[i] - self.w_ih_leak * current.w_ih(j, i)
    }
}

pub fn rates(gains: &Gains, ev: &Evaluation, adaptive: &Adaptive) -> Rates {
    let mut out = Rates::zeros(adaptive.network.hidden());
    rates_into(gains, ev, adaptive, &mut out);
    out
}

/// [`rates`] into an existing buffer (no allocation once sized).
pub fn rates_into(gains: &Gains, ev: &Evaluation, adaptive: &Adaptive, out: &mut Rates) {
    adaptation_rates_into(&gains.adaptation(), ev, adaptive, out);
}

/// Eqs. (16)-(19) for the evaluation `ev` of either structure: the gains
/// decide which (no allocation once `out` is sized).
pub fn adaptation_rates_into(gains: &Adaptation, ev: &Evaluation, adaptive: &Adaptive, out: &mut Rates) {
    let p = adaptive.network.hidden();
    if out.w_ho.len() != p {
        *out = Rates::zeros(p);
    }
    let f = &ev.forward;
    let sd = ev.s_delta;
    let net = &adaptive.network;
    let leak_ho = gains.sigma * gains.gamma_ho;
    // Neuron by neuron over the slices (no bounds checks).
    let neurons = f.s.as_slice().iter().zip(f.s_prime.as_slice()).zip(f.z.as_slice()).zip(net.w_ho.as_slice());
    let rates = out.w_ho.as_mut_slice().iter_mut().zip(out.w_ih_row.as_mut_slice());
    for ((((s, s_prime), z), w_ho), (rate_ho, row)) in neurons.zip(rates) {
        // (16): dW_ho^T/dt = Gamma_ho (s - s' W_ih x_a) S_Delta (erratum 3).
        *rate_ho = gains.gamma_ho * (s - s_prime * z) * sd - leak_ho * w_ho;
        // (17): dW_ih^T/dt = Gamma_ih x_a S_Delta W_ho s': row factor W_ho[j] s'[j] ...
        *row = w_ho * s_prime;
    }
    // ... and column factor Gamma_ih S_Delta x_a.
    out.w_ih_column = ev.x_a * (gains.gamma_ih * sd);
    out.w_ih_leak = gains.sigma * gains.gamma_ih;
    // (18) with the applied deflection (errata 5 and 11).
    out.k_hat = gains.gamma_k * sd * ev.g_factor * ev.delta_e;
    // (19): db_hat/dt = Gamma_w |S_Delta| w.
    for i in 0..4 {
        out.b_hat[i] = gains.gamma_w * (sd.abs() * ev.w[i] - gains.sigma * adaptive.b_hat[i]);
    }
}

/// Project k_hat onto [k_min, k_max] (erratum 6), so g_hat keeps its sign.
pub fn project_k(k: f64, gains: &Gains) -> f64 {
    project(k, gains.k_min, gains.k_max)
}

/// The projection onto [lo, hi] (18).
pub fn project(k: f64, lo: f64, hi: f64) -> f64 {
    // max/min rather than clamp: bounds from an edited saved state (k_min >
    // k_max) must not panic; initialization rejects such bounds anyway.
    k.max(lo).min(hi)
}

/// One explicit Euler step of the adaptation with the inputs held.
pub fn euler_step(adaptive: &mut Adaptive, r: &Rates, h: f64, gains: &Gains) {
    euler_step_projected(adaptive, r, h, gains.k_min, gains.k_max);
}

/// [`euler_step`] with k_hat projected onto [k_lo, k_hi].
pub fn euler_step_projected(adaptive: &mut Adaptive, r: &Rates, h: f64, k_lo: f64, k_hi: f64) {
    // W_ih^T += h (column row^T - leak W_ih^T): per hidden neuron j a
    // fixed-size update of its 8 input weights.
    let keep = 1.0 - h * r.w_ih_leak;
    // (r.w_ih_column * h, element by element, over fixed-size columns.)
    let column: [f64; N_INPUTS] = std::array::from_fn(|i| r.w_ih_column[i] * h);
    let columns = adaptive.network.w_ih_t.as_mut_slice().chunks_exact_mut(N_INPUTS);
    for (weights, &row) in columns.zip(r.w_ih_row.as_slice()) {
        let weights: &mut [f64; N_INPUTS] = weights.try_into().expect("chunks of N_INPUTS");
        for i in 0..N_INPUTS {
            weights[i] = keep * weights[i] + row * column[i];
        }
    }
    for (w, r) in adaptive.network.w_ho.as_mut_slice().iter_mut().zip(r.w_ho.as_slice()) {
        *w += h * r;
    }
    adaptive.k_hat = project(adaptive.k_hat + h * r.k_hat, k_lo, k_hi);
    for i in 0..4 {
        adaptive.b_hat[i] += h * r.b_hat[i];
    }
}

/// [`euler_step_projected`] out of place: `next` becomes `current` advanced
/// by h, bit for bit as the in-place step (`next` sized as `current`).
pub fn euler_step_projected_into(current: &Adaptive, r: &Rates, h: f64, k_lo: f64, k_hi: f64, next: &mut Adaptive) {
    let keep = 1.0 - h * r.w_ih_leak;
    // (r.w_ih_column * h, element by element, over fixed-size columns.)
    let column: [f64; N_INPUTS] = std::array::from_fn(|i| r.w_ih_column[i] * h);
    let old_columns = current.network.w_ih_t.as_slice().chunks_exact(N_INPUTS);
    let columns = next.network.w_ih_t.as_mut_slice().chunks_exact_mut(N_INPUTS);
    for ((weights, old), &row) in columns.zip(old_columns).zip(r.w_ih_row.as_slice()) {
        let weights: &mut [f64; N_INPUTS] = weights.try_into().expect("chunks of N_INPUTS");
        let old: &[f64; N_INPUTS] = old.try_into().expect("chunks of N_INPUTS");
        for i in 0..N_INPUTS {
            weights[i] = keep * old[i] + row * column[i];
        }
    }
    let old_w_ho = current.network.w_ho.as_slice();
    for ((w, &w_old), r) in next.network.w_ho.as_mut_slice().iter_mut().zip(old_w_ho).zip(r.w_ho.as_slice()) {
        *w = w_old + h * r;
    }
    next.k_hat = project(current.k_hat + h * r.k_hat, k_lo, k_hi);
    for i in 0..4 {
        next.b_hat[i] = current.b_hat[i] + h * r.b_hat[i];
    }
}

#[cfg(test)]
mod tests;
