//! Eq. (1): the AUV's depth dynamics, and the fixed-step RK4 integrator that
//! advances it between communication points.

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

    fn axpy(self, h: f64, d: &State) -> State {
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

/// A state that RK4 can advance: `self + h d`.
pub trait Rk4State: Copy {
    fn axpy(self, h: f64, d: &Self) -> Self;
}

impl Rk4State for State {
    fn axpy(self, h: f64, d: &State) -> State {
        State::axpy(self, h, d)
    }
}

/// One classical RK4 step of length h of x' = f(x).
pub fn rk4<S: Rk4State>(f: impl Fn(&S) -> S, x: &S, h: f64) -> S {
    let k1 = f(x);
    let k2 = f(&x.axpy(0.5 * h, &k1));
    let k3 = f(&x.axpy(0.5 * h, &k2));
    let k4 = f(&x.axpy(h, &k3));
    let w = h / 6.0;
    x.axpy(w, &k1).axpy(2.0 * w, &k2).axpy(2.0 * w, &k3).axpy(w, &k4)
}

/// One classical RK4 step of length h of eq. (1) with `delta_e` held.
pub fn rk4_step(k: &Coefficients, x: &State, delta_e: f64, h: f64) -> State {
    rk4(|s| derivative(k, s, delta_e), x, h)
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

/// Eq. (1) with the servo: the fin position delta is a fifth continuous
/// state, and the plane acts with it instead of the command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoedState {
    pub body: State,
    /// The applied deflection (the servo's position), rad.
    pub delta: f64,
}

impl Rk4State for ServoedState {
    fn axpy(self, h: f64, d: &ServoedState) -> ServoedState {
        ServoedState { body: self.body.axpy(h, &d.body), delta: self.delta + h * d.delta }
    }
}

/// The internal step bound: one RK4 step per 10 ms is accurate to about
/// 2e-9 m in y_e over 20 s, so results do not depend on the master's step.
pub const MAX_INTERNAL_STEP: f64 = 0.01;

/// The most substeps one communication step may take (10,000 s of
/// simulated time), so that an absurd step is refused at once instead of
/// blocking the master for minutes.
pub const MAX_SUBSTEPS: f64 = 1e6;

/// The fewest equal substeps of at most [`MAX_INTERNAL_STEP`] covering `h`.
fn substeps(h: f64) -> Result<f64, String> {
    // Round so that h = 0.1 gives 10 substeps, not 11 from 0.1/0.01 = 10.000000000000002.
    let n = ((h / MAX_INTERNAL_STEP) * (1.0 - 1e-12)).ceil().max(1.0);
    if n > MAX_SUBSTEPS {
        return Err(format!(
            "step {h} s is too long: more than {MAX_SUBSTEPS:e} internal steps of {MAX_INTERNAL_STEP} s (use steps up to {} s)",
            MAX_SUBSTEPS * MAX_INTERNAL_STEP
        ));
    }
    Ok(n)
}

fn speed_error(v: f64) -> String {
    format!("speed v = {v} m/s reached zero or below: eq. (1) divides by v")
}

/// RK4 in `n` substeps of `h / n`; `body` gives the eq. (1) part of the
/// state, which is checked for v > 0 and finiteness around every substep.
fn integrate_substeps<S: Rk4State>(
    f: impl Fn(&S) -> S,
    body: impl Fn(&S) -> &State,
    x: &S,
    h: f64,
    finite: impl Fn(&S) -> bool,
) -> Result<S, String> {
    let n = substeps(h)?;
    let sub = h / n;
    let mut s = *x;
    for _ in 0..n as u64 {
        if !(body(&s).v > 0.0) {
            return Err(speed_error(body(&s).v));
        }
        s = rk4(&f, &s, sub);
        if !finite(&s) {
            return Err("the state became non-finite".into());
        }
    }
    if !(body(&s).v > 0.0) {
        return Err(speed_error(body(&s).v));
    }
    Ok(s)
}

/// Integrate over `h` in the fewest equal RK4 substeps of at most
/// [`MAX_INTERNAL_STEP`], with `delta_e` held.
pub fn integrate(k: &Coefficients, x: &State, delta_e: f64, h: f64) -> Result<State, String> {
    integrate_substeps(|s| derivative(k, s, delta_e), |s| s, x, h, State::is_finite)
}

/// [`integrate`] with the fin servo: eq. (1) and the servo state in the same
/// RK4 substeps, the (clamped) command held; eq. (1) sees the servo's position.
pub fn integrate_with_servo(
    k: &Coefficients,
    x: &ServoedState,
    servo: &Servo,
    command: f64,
    h: f64,
) -> Result<ServoedState, String> {
    integrate_substeps(
        |s: &ServoedState| ServoedState { body: derivative(k, &s.body, s.delta), delta: servo.rate(command, s.delta) },
        |s| &s.body,
        x,
        h,
        |s| s.body.is_finite() && s.delta.is_finite(),
    )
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
        let cases: Vec<(&str, fn(&mut Coefficients), [f64; 3])> = vec![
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
    fn rk4_is_fourth_order() {
        // Halving the step divides the error of y_e at 2 s by about 16.
        let x0 = State { omega_z1: 0.02, ..State::AT_REST_30 };
        let run = |h: f64| {
            let mut s = x0;
            for _ in 0..(2.0 / h).round() as usize {
                s = rk4_step(&k(), &s, 0.05, h);
            }
            s.y_e
        };
        let reference = run(0.0005);
        let e1 = (run(0.04) - reference).abs();
        let e2 = (run(0.02) - reference).abs();
        let ratio = e1 / e2;
        assert!((12.0..20.0).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn substeps_make_the_result_independent_of_the_step() {
        let x0 = State::AT_REST_30;
        let run = |h: f64| {
            let mut s = x0;
            for i in 0..(20.0 / h).round() as usize {
                let t = i as f64 * h;
                let d = if (1.0..3.0).contains(&t) { 0.1 } else { 0.0 };
                s = integrate(&k(), &s, d, h).unwrap();
            }
            s.y_e
        };
        let (a, b) = (run(0.001), run(0.1));
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        assert!(a.abs() > 1.0, "the doublet must move the depth: {a}");
    }

    #[test]
    fn an_absurdly_long_step_is_refused_at_once() {
        let err = integrate(&k(), &State::AT_REST_30, 0.0, 1e5).unwrap_err();
        assert!(err.contains("too long") && err.contains("10000"), "{err}");
        assert!(integrate(&k(), &State::AT_REST_30, 0.0, 100.0).is_ok());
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

    #[test]
    fn servo_without_rate_limit_is_the_first_order_lag() {
        // delta' = (c - delta)/tau does not depend on the body: delta = c (1 - e^(-t/tau)).
        let (c, mut x) = (0.2, ServoedState { body: State::AT_REST_30, delta: 0.0 });
        for i in 1..=50 {
            x = integrate_with_servo(&k(), &x, &SERVO, c, 0.01).unwrap();
            let want = c * (1.0 - (-(i as f64) * 0.01 / 0.1).exp());
            assert!((x.delta - want).abs() < 1e-7, "t = {}: {} vs {want}", i as f64 * 0.01, x.delta);
        }
    }

    #[test]
    fn rate_limited_servo_ramps_then_lags() {
        let servo = Servo { tau: 0.1, rate_max: 0.5235987755982988 };
        let c = 0.3;
        let mut x = ServoedState { body: State::AT_REST_30, delta: 0.0 };
        // Rate-limited while (c - delta)/tau > rate, i.e. up to delta = c - rate tau, at t = 0.4730 s.
        x = integrate_with_servo(&k(), &x, &servo, c, 0.3).unwrap();
        assert!((x.delta - 0.3 * servo.rate_max).abs() < 1e-14, "{}", x.delta);
        let t1 = (c - servo.rate_max * servo.tau) / servo.rate_max;
        x = integrate_with_servo(&k(), &x, &servo, c, 2.0 - 0.3).unwrap();
        let want = c - servo.rate_max * servo.tau * (-(2.0 - t1) / servo.tau).exp();
        assert!((x.delta - want).abs() < 1e-6, "{} vs {want}", x.delta);
    }

    #[test]
    fn eq_1_sees_the_servo_position_not_the_command() {
        // Reference: eq. (1) with the lag's closed form delta(t) = c (1 - e^(-t/tau))
        // as a time-varying input, integrated by the midpoint rule at 0.1 ms.
        let (c, tau, t_end): (f64, f64, f64) = (0.1, 0.1, 3.0);
        let delta = |t: f64| c * (1.0 - (-t / tau).exp());
        let h = 1e-4;
        let mut r = State::AT_REST_30;
        for i in 0..(t_end / h).round() as usize {
            let t = i as f64 * h;
            let mid = r.axpy(0.5 * h, &derivative(&k(), &r, delta(t)));
            r = r.axpy(h, &derivative(&k(), &mid, delta(t + 0.5 * h)));
        }
        let mut x = ServoedState { body: State::AT_REST_30, delta: 0.0 };
        for _ in 0..(t_end / 0.05).round() as usize {
            x = integrate_with_servo(&k(), &x, &SERVO, c, 0.05).unwrap();
        }
        let without = integrate(&k(), &State::AT_REST_30, c, t_end).unwrap();
        for (got, want) in x.body.to_array().iter().zip(r.to_array()) {
            assert!((got - want).abs() < 1e-5 * want.abs().max(1.0), "{got} vs {want}");
        }
        assert!((without.theta - r.theta).abs() > 1e-3, "the servo's lag must show: {} vs {}", without.theta, r.theta);
    }

    #[test]
    fn zero_speed_is_an_error_not_a_nan() {
        let x = State { v: 0.0, ..State::AT_REST_30 };
        assert!(integrate(&k(), &x, 0.0, 0.01).unwrap_err().contains("v ="));
    }
}
