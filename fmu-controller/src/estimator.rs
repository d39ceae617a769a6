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
//! ```
//!
//! with the sensors and delta_e (the command applied over the step) held.
//! Pure functions of the gains, the state and the held inputs.

use crate::law::Sensors;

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
}

impl Default for EstimatorGains {
    /// Bandwidths from docs/controller-design.md: the pitch-rate observer's
    /// poles s^2 + 3 s + 49 (7 rad/s, damping 0.21), the pitch complementary
    /// filter's crossover at 1 rad/s (l_theta = sigma_omega / sigma_theta
    /// for equal per-sample noise), depth and speed at 0.5 rad/s.
    fn default() -> Self {
        EstimatorGains { on: true, l_y_e: 0.5, l_theta: 1.0, l_omega_z1: 3.0, l_d: 49.0, l_v: 0.5 }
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
}

impl Estimate {
    /// At rest at the measurements (fmi2ExitInitializationMode): d_hat = 0.
    pub fn at(sensors: &Sensors) -> Estimate {
        Estimate { y_e: sensors.y_e, theta: sensors.theta, omega_z1: sensors.omega_z1, d: 0.0, v: sensors.v }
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
        [self.y_e, self.theta, self.omega_z1, self.d, self.v].iter().all(|x| x.is_finite())
    }

    pub fn to_array(&self) -> [f64; 5] {
        [self.y_e, self.theta, self.omega_z1, self.d, self.v]
    }

    pub fn from_array(a: &[f64]) -> Estimate {
        Estimate { y_e: a[0], theta: a[1], omega_z1: a[2], d: a[3], v: a[4] }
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
        let m = sensors(50.0, 0.0, 0.01, 0.0, 30.0);
        let e = Estimate::at(&m);
        let next = e.euler_step(&EstimatorGains::default(), &m, 0.0, 0.0126885, 0.01);
        assert_eq!(next, e);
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
