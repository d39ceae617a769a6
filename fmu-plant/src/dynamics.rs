//! Eq. (1): the AUV's depth dynamics and the fin servo's rate. The export
//! layer integrates them (Model Exchange: the master's solver; co-simulation:
//! the layer's RK4 in substeps of at most [`MAX_INTERNAL_STEP`]).

use crate::coefficients::Coefficients;

/// The state of eq. (1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Speed v, m/s.
    pub v: f64,
    /// Angle of attack alpha, rad.
    pub alpha: f64,
    /// Pitch rate omega_z1, rad/s.
    pub omega_z1: f64,
    /// Pitch theta, rad.
    pub theta: f64,
    /// Depth y_e, m (positive down: it grows when Theta > 0).
    pub y_e: f64,
    /// Distance along X_e, m.
    pub x_e: f64,
}

impl State {
    pub const AT_REST_30: State = State { v: 30.0, alpha: 0.0, omega_z1: 0.0, theta: 0.0, y_e: 0.0, x_e: 0.0 };

    /// Path angle Theta = theta - alpha.
    pub fn path_angle(&self) -> f64 {
        self.theta - self.alpha
    }

    /// Depth rate dy_e/dt = v sin(Theta), the last line of eq. (1).
    pub fn depth_rate(&self) -> f64 {
        self.v * self.path_angle().sin()
    }

    pub fn to_array(self) -> [f64; 6] {
        [self.v, self.alpha, self.omega_z1, self.theta, self.y_e, self.x_e]
    }

    pub fn from_array(a: [f64; 6]) -> Self {
        State { v: a[0], alpha: a[1], omega_z1: a[2], theta: a[3], y_e: a[4], x_e: a[5] }
    }

    pub fn axpy(self, h: f64, d: &State) -> State {
        State {
            v: self.v + h * d.v,
            alpha: self.alpha + h * d.alpha,
            omega_z1: self.omega_z1 + h * d.omega_z1,
            theta: self.theta + h * d.theta,
            y_e: self.y_e + h * d.y_e,
            x_e: self.x_e + h * d.x_e,
        }
    }

    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|x| x.is_finite())
    }
}

/// The right-hand side of eq. (1), every term as printed, for a plane
/// deflection `delta_e` (rad). Divides by v: callers keep v > 0.
#[inline]
pub fn derivative(k: &Coefficients, x: &State, delta_e: f64) -> State {
    let State { v, alpha: a, omega_z1: w, theta: q, .. } = *x;
    let big_theta = q - a;
    let (sin_t, cos_t) = big_theta.sin_cos();
    let (sin_a, cos_a) = a.sin_cos();
    let (sin_q, cos_q) = q.sin_cos();
    let v2 = v * v;
    State {
        v: k.k11 * v2 + k.k14 * sin_t + k.k18 * cos_a,
        alpha: (k.k21 * v2 * a
            + k.k22 * v * w
            + k.k231 * a * cos_a
            + k.k232 * sin_a
            + k.k24 * a * sin_t
            + k.k25 * cos_t
            + k.k26 * cos_q
            + k.k27 * sin_q
            + k.k28
            + k.k29 * v2 * delta_e)
            / v,
        omega_z1: k.k301 * sin_a
            + k.k302 * a * cos_a
            + k.k31 * v2 * a
            + k.k32 * v * w
            + k.k34 * a * sin_t
            + k.k35 * cos_t
            + k.k36 * cos_q
            + k.k37 * sin_q
            + k.k38
            + k.k39 * v2 * delta_e,
        theta: w,
        y_e: v * sin_t,
        x_e: v * cos_t,
    }
}

/// A uniform water current, earth frame, m/s. Eq. (1)'s v and alpha are
/// relative to the water, so the current only carries the vehicle: it adds
/// to the kinematic rows dy_e/dt and dx_e/dt and leaves the hydrodynamic
/// rows unchanged (exact for a steady current; the inertial force of a
/// changing current on the vehicle is neglected).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Current {
    /// Along X_e, m/s (negative: a head current for a vehicle moving along +X_e).
    pub u: f64,
    /// Down (along y_e), m/s: positive is a downwelling.
    pub w: f64,
}

impl Current {
    /// The earth-frame rates of `relative`, eq. (1)'s derivative in the
    /// water: dy_e/dt + w, dx_e/dt + u (adding 0.0 keeps every bit).
    #[inline]
    pub fn carry(&self, relative: State) -> State {
        State { y_e: relative.y_e + self.w, x_e: relative.x_e + self.u, ..relative }
    }
}

/// The optional fin servo between the command and the plane: a first-order
/// lag of time constant `tau` (s, > 0) with an optional rate limit (rad/s,
/// 0 = none), delta' = clamp((command - delta)/tau, +-rate_max).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    pub tau: f64,
    pub rate_max: f64,
}

impl Servo {
    /// The servo rate for the (already clamped) command and the fin position.
    pub fn rate(&self, command: f64, delta: f64) -> f64 {
        let rate = (command - delta) / self.tau;
        if self.rate_max > 0.0 {
            // max/min: a NaN-free clamp that cannot panic on odd bounds.
            rate.min(self.rate_max).max(-self.rate_max)
        } else {
            rate
        }
    }
}

/// The internal step bound of co-simulation (the export layer's RK4): one
/// RK4 step per 10 ms is accurate to about 2e-9 m in y_e over 20 s, so
/// results do not depend on the master's step.
pub const MAX_INTERNAL_STEP: f64 = 0.01;

pub fn speed_error(v: f64) -> String {
    format!("speed v = {v} m/s reached zero or below: eq. (1) divides by v")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::Vehicle;

    fn k() -> Coefficients {
        Vehicle::FORWARD_PLANE.coefficients()
    }

    #[test]
    fn straight_and_level_at_design_speed_is_nearly_an_equilibrium() {
        // Thrust balances drag, so v is steady; the weight-buoyancy balance
        // leaves only the small hydrostatic term k232 sin(alpha) at alpha = 0.
        let d = derivative(&k(), &State::AT_REST_30, 0.0);
        assert!(d.v.abs() < 1e-12);
        assert_eq!(d.alpha, 0.0);
        assert_eq!(d.omega_z1, 0.0);
        assert_eq!(d.y_e, 0.0);
        assert_eq!(d.x_e, 30.0);
    }

    #[test]
    fn each_coefficient_enters_its_own_term() {
        // Perturb one coefficient at a time and check the derivative moves by
        // exactly that term of eq. (1).
        let x = State { v: 20.0, alpha: 0.1, omega_z1: 0.05, theta: 0.3, y_e: 1.0, x_e: 2.0 };
        let d = 0.2;
        let (a, q, w, v) = (x.alpha, x.theta, x.omega_z1, x.v);
        let t = q - a;
        let base = derivative(&Coefficients::default(), &x, d);
        type Edit = fn(&mut Coefficients);
        let cases: Vec<(&str, Edit, [f64; 3])> = vec![
            ("k11", |k| k.k11 = 1.0, [v * v, 0.0, 0.0]),
            ("k14", |k| k.k14 = 1.0, [t.sin(), 0.0, 0.0]),
            ("k18", |k| k.k18 = 1.0, [a.cos(), 0.0, 0.0]),
            ("k21", |k| k.k21 = 1.0, [0.0, v * a, 0.0]),
            ("k22", |k| k.k22 = 1.0, [0.0, w, 0.0]),
            ("k231", |k| k.k231 = 1.0, [0.0, a * a.cos() / v, 0.0]),
            ("k232", |k| k.k232 = 1.0, [0.0, a.sin() / v, 0.0]),
            ("k24", |k| k.k24 = 1.0, [0.0, a * t.sin() / v, 0.0]),
            ("k25", |k| k.k25 = 1.0, [0.0, t.cos() / v, 0.0]),
            ("k26", |k| k.k26 = 1.0, [0.0, q.cos() / v, 0.0]),
            ("k27", |k| k.k27 = 1.0, [0.0, q.sin() / v, 0.0]),
            ("k28", |k| k.k28 = 1.0, [0.0, 1.0 / v, 0.0]),
            ("k29", |k| k.k29 = 1.0, [0.0, v * d, 0.0]),
            ("k301", |k| k.k301 = 1.0, [0.0, 0.0, a.sin()]),
            ("k302", |k| k.k302 = 1.0, [0.0, 0.0, a * a.cos()]),
            ("k31", |k| k.k31 = 1.0, [0.0, 0.0, v * v * a]),
            ("k32", |k| k.k32 = 1.0, [0.0, 0.0, v * w]),
            ("k34", |k| k.k34 = 1.0, [0.0, 0.0, a * t.sin()]),
            ("k35", |k| k.k35 = 1.0, [0.0, 0.0, t.cos()]),
            ("k36", |k| k.k36 = 1.0, [0.0, 0.0, q.cos()]),
            ("k37", |k| k.k37 = 1.0, [0.0, 0.0, q.sin()]),
            ("k38", |k| k.k38 = 1.0, [0.0, 0.0, 1.0]),
            ("k39", |k| k.k39 = 1.0, [0.0, 0.0, v * v * d]),
        ];
        assert_eq!(cases.len(), 23);
        for (name, set, want) in cases {
            let mut c = Coefficients::default();
            set(&mut c);
            let got = derivative(&c, &x, d);
            let diff = [got.v - base.v, got.alpha - base.alpha, got.omega_z1 - base.omega_z1];
            for i in 0..3 {
                assert!((diff[i] - want[i]).abs() < 1e-12, "{name}: component {i}: {} vs {}", diff[i], want[i]);
            }
        }
        assert_eq!(base.theta, w);
        assert!((base.y_e - v * t.sin()).abs() < 1e-15);
        assert!((base.x_e - v * t.cos()).abs() < 1e-15);
    }

    #[test]
    fn a_current_carries_the_vehicle_and_leaves_the_hydrodynamics_alone() {
        let x = State { v: 20.0, alpha: 0.1, omega_z1: 0.05, theta: 0.3, y_e: 1.0, x_e: 2.0 };
        let water = derivative(&k(), &x, 0.1);
        let earth = Current { u: -2.0, w: 0.5 }.carry(water);
        assert_eq!((earth.y_e, earth.x_e), (water.y_e + 0.5, water.x_e - 2.0));
        assert_eq!(
            (earth.v, earth.alpha, earth.omega_z1, earth.theta),
            (water.v, water.alpha, water.omega_z1, water.theta)
        );
        assert_eq!(Current::default().carry(water), water, "no current: bit for bit eq. (1)");
    }

    const SERVO: Servo = Servo { tau: 0.1, rate_max: 0.0 };

    #[test]
    fn servo_rate_is_the_lag_clamped_to_the_rate_limit() {
        assert!((SERVO.rate(0.2, 0.05) - 1.5).abs() < 1e-15);
        let limited = Servo { rate_max: 0.5, ..SERVO };
        assert_eq!(limited.rate(0.2, 0.05), 0.5);
        assert_eq!(limited.rate(-0.2, 0.05), -0.5);
        assert!((limited.rate(0.06, 0.05) - 0.1).abs() < 1e-15, "inside the limit: the lag");
    }
}
