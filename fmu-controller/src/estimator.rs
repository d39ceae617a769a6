//! The measurement estimator of the pitch cascade (issue 16, item 3; spec
//! section 6): the cascade reads estimates of depth, pitch, pitch rate and
//! speed instead of the raw sensors, so that sensor noise does not reach the
//! fin command. Model-based, so that it adds no lag to what the controller
//! itself commands (docs/controller-design.md, "The measurement estimator"):
//!
//! ```text
//! y_hat'     = dy_e + l_y_e (y_e - y_hat)                   kinematics dy_e = v sin(Theta), measured
//! theta_hat' = omega_z1 + l_theta (theta - theta_hat)       the gyro integrated against the inclinometer
//! omega_hat' = k_hat_t v_hat^2 delta_e + d_hat + l_omega_z1 (omega_z1 - omega_hat)
//! d_hat'     = l_d (omega_z1 - omega_hat)                   the rest f_t of the pitch equation
//! v_hat'     = l_v (v - v_hat)
//! delta_lag' = w_delta (delta_e - delta_lag)                the command through the heave lag
//! alpha_hat' = l_alpha (theta_hat - asin(dy_e / v_hat) - a_delta delta_lag - alpha_hat)
//! ```
//!
//! with the sensors and delta_e (the command applied over the step) held.
//! alpha_hat is the angle between the pitch estimate and the measured path
//! angle that the fin's own motion does not explain (the vehicle's trim
//! angle of attack, a current, the slow error of theta_hat): the outer loop
//! commands theta_c = u_o + alpha_hat, so that the depth rate, which
//! measures the path itself, corrects the pitch the vehicle flies. The
//! fin's share a_delta delta_lag is left out because feeding it forward
//! would close a loop alpha_hat -> theta_c -> delta_e -> alpha
//! (docs/controller-design.md, "The pitch offset alpha_hat").
//! Pure functions of the gains, the state and the held inputs.

use crate::law::{path_angle, Sensors};

/// The estimator's gains (the FMU's parameters; SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorGains {
    /// Whether the cascade reads the estimates (false: the raw sensors, bit
    /// for bit the controller without an estimator).
    pub on: bool,
    /// Depth innovation gain, 1/s.
    pub l_y_e: f64,
    /// Pitch innovation gain, 1/s.
    pub l_theta: f64,
    /// Pitch-rate innovation gains: 1/s and 1/s^2 (the disturbance d_hat).
    pub l_omega_z1: f64,
    pub l_d: f64,
    /// Speed low-pass bandwidth, 1/s.
    pub l_v: f64,
    /// Pitch-offset bandwidth, 1/s (0: alpha_hat stays at its start).
    pub l_alpha: f64,
    /// The angle of attack the fin's own motion holds per radian of
    /// command, rad/rad, and the bandwidth of its lag, 1/s.
    pub a_delta: f64,
    pub w_delta: f64,
}

impl Default for EstimatorGains {
    /// Bandwidths from docs/controller-design.md: the pitch-rate observer's
    /// poles s^2 + 3 s + 49 (7 rad/s, damping 0.21), the pitch complementary
    /// filter's crossover at 1 rad/s (l_theta = sigma_omega / sigma_theta
    /// for equal per-sample noise), depth and speed at 0.5 rad/s; the pitch
    /// offset at 1 rad/s, the fin's share of alpha 0.6 rad/rad behind a
    /// 1.5 rad/s lag (the stern plane shows 0.46 at about 2 rad/s in closed
    /// loop; the Monte Carlo's slow-zero stern vehicles need more share and
    /// a slower lag, docs/controller-design.md).
    fn default() -> Self {
        EstimatorGains {
            on: true,
            l_y_e: 0.5,
            l_theta: 1.0,
            l_omega_z1: 3.0,
            l_d: 49.0,
            l_v: 0.5,
            l_alpha: 1.0,
            a_delta: 0.6,
            w_delta: 1.5,
        }
    }
}

/// The estimator's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub y_e: f64,
    pub theta: f64,
    pub omega_z1: f64,
    /// The estimated rest of the pitch equation, rad/s^2.
    pub d: f64,
    pub v: f64,
    /// The pitch offset alpha_hat, rad, and the lagged command delta_lag, rad.
    pub alpha: f64,
    pub delta_lag: f64,
}

impl Estimate {
    /// At rest at the measurements (fmi2ExitInitializationMode): d_hat = 0,
    /// and no offset yet, alpha_hat = delta_lag = 0 (alpha_hat learns the
    /// offset within about 1/l_alpha; the outputs at initialization then
    /// depend on no further input).
    pub fn at(sensors: &Sensors) -> Estimate {
        Estimate {
            y_e: sensors.y_e,
            theta: sensors.theta,
            omega_z1: sensors.omega_z1,
            d: 0.0,
            v: sensors.v,
            alpha: 0.0,
            delta_lag: 0.0,
        }
    }

    /// The sensors the cascade reads: the estimates, and the measured depth
    /// rate (its noise hardly matters, spec section 6; it drives y_hat).
    /// v_hat only while the measured speed is positive: without forward speed
    /// measured the plane has no authority at once (delta_e = 0, as without
    /// the estimator), not after v_hat has decayed.
    pub fn sensors(&self, measured: &Sensors) -> Sensors {
        let v = if measured.v > 0.0 { self.v } else { measured.v };
        Sensors { y_e: self.y_e, dy_e: measured.dy_e, theta: self.theta, omega_z1: self.omega_z1, v }
    }

    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|x| x.is_finite())
    }

    /// The saved state's order.
    pub const LEN: usize = 7;

    pub fn to_array(&self) -> [f64; Self::LEN] {
        [self.y_e, self.theta, self.omega_z1, self.d, self.v, self.alpha, self.delta_lag]
    }

    pub fn from_array(a: &[f64]) -> Estimate {
        Estimate { y_e: a[0], theta: a[1], omega_z1: a[2], d: a[3], v: a[4], alpha: a[5], delta_lag: a[6] }
    }

    /// One explicit Euler step of length dt, every rate from the state at the
    /// step's start, the sensors `m` and the applied command `delta_e` held;
    /// `k_hat_t` is the inner law's estimate of k39. The plane moment uses
    /// v_hat^2 only with forward speed (as g_hat = k_hat_t v^2 does).
    pub fn euler_step(&self, g: &EstimatorGains, m: &Sensors, delta_e: f64, k_hat_t: f64, dt: f64) -> Estimate {
        let moment = if self.v > 0.0 { k_hat_t * self.v * self.v * delta_e } else { 0.0 };
        let innovation_omega = m.omega_z1 - self.omega_z1;
        Estimate {
            y_e: self.y_e + dt * (m.dy_e + g.l_y_e * (m.y_e - self.y_e)),
            theta: self.theta + dt * (m.omega_z1 + g.l_theta * (m.theta - self.theta)),
            omega_z1: self.omega_z1 + dt * (moment + self.d + g.l_omega_z1 * innovation_omega),
            d: self.d + dt * g.l_d * innovation_omega,
            v: self.v + dt * g.l_v * (m.v - self.v),
            alpha: self.alpha
                + dt * g.l_alpha
                    * (self.theta - path_angle(&Sensors { v: self.v, ..*m }) - g.a_delta * self.delta_lag - self.alpha),
            delta_lag: self.delta_lag + dt * g.w_delta * (delta_e - self.delta_lag),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensors(y_e: f64, dy_e: f64, theta: f64, omega_z1: f64, v: f64) -> Sensors {
        Sensors { y_e, dy_e, theta, omega_z1, v }
    }

    #[test]
    fn at_rest_at_the_measurements_stays_there() {
        // Level flight (pitch and path angle 0) and a pitched one with no offset.
        let level = sensors(50.0, 0.0, 0.0, 0.0, 30.0);
        let e = Estimate::at(&level);
        assert_eq!(e.euler_step(&EstimatorGains::default(), &level, 0.0, 0.0126885, 0.01), e);
        let pitched = sensors(50.0, 30.0 * 0.25f64.sin(), 0.25, 0.0, 30.0);
        let e = Estimate::at(&pitched);
        let next = e.euler_step(&EstimatorGains::default(), &pitched, 0.0, 0.0126885, 0.01);
        assert!(next.alpha.abs() < 1e-17, "{next:?}");
        // (y_hat moves with the measured depth rate.)
        assert_eq!(Estimate { alpha: e.alpha, y_e: e.y_e, ..next }, e);
    }

    #[test]
    fn the_pitch_offset_is_what_the_path_angle_and_the_fin_leave() {
        // Steady flight at pitch 0.02 rad on a path of 0.005 rad (an angle of attack of 0.015),
        // the fin held at 0.01 rad: alpha_hat -> 0.02 - 0.005 - a_delta 0.01, delta_lag -> 0.01,
        // with the time constants 1/l_alpha and 1/w_delta (k_hat_t = 0: the fin moves no pitch rate here).
        let g = EstimatorGains::default();
        let m = sensors(50.0, 30.0 * 0.005f64.sin(), 0.02, 0.0, 30.0);
        let mut e = Estimate::at(&m);
        assert_eq!((e.alpha, e.delta_lag), (0.0, 0.0));
        let dt = 0.01;
        let mut at_1s = e;
        for k in 0..3000 {
            if k == 100 {
                at_1s = e;
            }
            e = e.euler_step(&g, &m, 0.01, 0.0, dt);
        }
        assert!((e.delta_lag - 0.01).abs() < 1e-15, "{e:?}");
        let want = 0.02 - 0.005 - g.a_delta * 0.01;
        assert!((e.alpha - want).abs() < 1e-12, "{e:?} want {want}");
        // After 1 s (100 Euler steps) the lag is 1 - (1 - w_delta dt)^100 of the way, alpha_hat
        // behind a first-order step of its own (two first-order stages).
        assert!((at_1s.delta_lag - 0.01 * (1.0 - (1.0 - g.w_delta * dt).powi(100))).abs() < 1e-15, "{at_1s:?}");
        assert!(at_1s.alpha > 0.0 && at_1s.alpha < 0.015 * (1.0 - (-1.0f64).exp()) + 1e-4, "{at_1s:?}");
        // Without forward speed the measured path is 0: the offset is the pitch.
        let still = Estimate { v: 0.0, ..Estimate::at(&m) };
        let next = still.euler_step(&g, &Sensors { v: 0.0, ..m }, 0.0, 0.0126885, dt);
        assert!((next.alpha - dt * g.l_alpha * 0.02).abs() < 1e-18, "{next:?}");
    }

    #[test]
    fn the_moment_of_the_command_moves_the_pitch_rate_without_an_innovation() {
        // Pure prediction: omega_hat' = k39 v^2 delta_e, exactly what the plane's moment does.
        let m = sensors(0.0, 0.0, 0.0, 0.0, 30.0);
        let e = Estimate::at(&m);
        let next = e.euler_step(&EstimatorGains::default(), &m, 0.01, 0.0126885, 0.01);
        assert!((next.omega_z1 - 0.01 * 0.0126885 * 900.0 * 0.01).abs() < 1e-15);
        assert_eq!(next.theta, 0.0);
    }

    #[test]
    fn a_constant_pitch_rate_is_tracked_without_a_steady_error() {
        // omega = 0.1 rad/s, theta = 0.1 t: the observer's error decays to 0 (d_hat absorbs nothing).
        let g = EstimatorGains::default();
        let mut e = Estimate::at(&sensors(0.0, 0.0, 0.0, 0.0, 30.0));
        let dt = 0.01;
        for k in 0..2000 {
            let t = k as f64 * dt;
            e = e.euler_step(&g, &sensors(0.0, 0.0, 0.1 * t, 0.1, 30.0), 0.0, 0.0126885, dt);
        }
        assert!((e.omega_z1 - 0.1).abs() < 1e-9, "{e:?}");
        assert!((e.theta - 0.1 * 20.0).abs() < 1e-3, "{e:?}");
        assert!(e.d.abs() < 1e-9, "{e:?}");
    }
}
