//! Model-level tests: the fin servo's parameters, output, validation and state.

use super::*;
use dynamics::{derivative, Current, State};
use fmi_export::core::snapshot::{load_model, save_model};
use fmi_export::files::check_parameter_set;
use fmi_export::StateWriter;

/// One co-simulation step of the plant through the export layer's RK4 (as fmi2DoStep does).
fn step(p: &mut AuvDepthPlant, h: f64) -> Result<(), String> {
    fmi_export::core::integrator::advance(p, 0.0, h).map(|_| ()).map_err(|e| e.0)
}

/// The plant at state `x` with the command `delta_e` and the given servo.
fn plant_at(x: State, delta_e: f64, tau_delta: f64, delta_rate_max: f64) -> AuvDepthPlant {
    let mut p = initialized(tau_delta, delta_rate_max);
    p.state = x;
    p.delta_e = delta_e;
    p
}

fn initialized(tau_delta: f64, delta_rate_max: f64) -> AuvDepthPlant {
    let mut p = AuvDepthPlant { tau_delta, delta_rate_max, ..AuvDepthPlant::default() };
    p.exit_initialization(0.0).unwrap();
    p
}

#[test]
fn servo_is_off_by_default_and_delta_applied_is_the_clamped_command() {
    let mut p = initialized(0.0, 0.0);
    assert!(p.servo().is_none());
    p.delta_e = 0.1;
    assert_eq!(p.delta_applied(), 0.1);
    p.delta_e = 2.0;
    assert_eq!(p.delta_applied(), p.delta_max);
    p.delta_e = -2.0;
    assert_eq!(p.delta_applied(), -p.delta_max);
}

#[test]
fn servo_off_steps_exactly_as_eq_1_with_the_clamped_command() {
    let mut p = initialized(0.0, 0.0);
    p.delta_e = 0.9;
    step(&mut p, 0.25).unwrap();
    let mut q = initialized(0.0, 0.0);
    q.delta_e = q.delta_max;
    step(&mut q, 0.25).unwrap();
    assert_eq!(p.state, q.state);
    assert_eq!(p.servo_position, 0.0, "no servo state moves");
}

#[test]
fn servo_on_starts_at_neutral_and_follows_the_clamped_command_at_its_rate() {
    let mut p = initialized(FIN_SERVO_TAU, FIN_SERVO_RATE);
    p.delta_e = 5.0; // clamped to 30 deg
    assert_eq!(p.delta_applied(), 0.0, "the fin starts at neutral");
    step(&mut p, 0.5).unwrap();
    assert!((p.delta_applied() - 0.5 * FIN_SERVO_RATE).abs() < 1e-14, "{}", p.delta_applied());
    for _ in 0..100 {
        step(&mut p, 0.05).unwrap();
    }
    assert!((p.delta_applied() - p.delta_max).abs() < 1e-9);
    assert!(p.delta_applied() <= p.delta_max);
}

#[test]
fn servo_validation_messages_name_the_parameter() {
    let cases: Vec<(f64, f64, &str)> = vec![
        (0.0, 0.5, "delta_rate_max = 0.5 rad/s rejected: a rate limit needs the fin servo"),
        (0.005, 0.0, "tau_delta = 0.005 s rejected"),
        (1e-300, 0.5, "tau_delta = 1e-300 s rejected"),
    ];
    for (tau, rate, needle) in cases {
        let mut p = AuvDepthPlant { tau_delta: tau, delta_rate_max: rate, ..AuvDepthPlant::default() };
        let err = p.exit_initialization(0.0).unwrap_err().0;
        assert!(err.contains(needle), "{needle}: {err}");
    }
    for (tau, rate) in [(0.0, 0.0), (MIN_SERVO_TIME_CONSTANT, 0.0), (0.1, 0.0), (0.1, 0.5), (100.0, 1e-6)] {
        assert!(initialized(tau, rate).validate().is_ok());
    }
}

#[test]
fn save_and_load_carry_the_servo() {
    // Through the export layer, which saves the parameters and the input;
    // save_state the states and the servo's position.
    let mut p = initialized(FIN_SERVO_TAU, FIN_SERVO_RATE);
    p.delta_e = -0.2;
    step(&mut p, 0.3).unwrap();
    let mut w = StateWriter::default();
    save_model(&p, &mut w);
    let mut r = StateReader::new(&w.bytes);
    let q = load_model(&AuvDepthPlant::default(), &mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(q, p);
    assert!(q.servo_position < -0.1, "the test must carry a moved servo: {}", q.servo_position);
    // Continue bit for bit.
    let mut q = q;
    step(&mut p, 0.3).unwrap();
    step(&mut q, 0.3).unwrap();
    assert_eq!(q, p);
}

#[test]
fn load_rejects_a_servo_position_it_could_never_reach() {
    let mut p = initialized(FIN_SERVO_TAU, 0.0);
    // (The layer saves and restores the servo position, a state row, and
    // rejects a non-finite one; the plant one beyond +-delta_max.)
    for bad in [f64::NAN, f64::INFINITY, 0.6, -1.0] {
        p.servo_position = bad;
        let mut w = StateWriter::default();
        save_model(&p, &mut w);
        let err = load_model(&AuvDepthPlant::default(), &mut StateReader::new(&w.bytes)).unwrap_err();
        assert!(err.0.contains("servo position") || err.0.contains("'servo_position'"), "{bad}: {}", err.0);
    }
}

#[test]
fn parameter_sets_are_admissible_and_the_fin_servo_set_is_the_specs() {
    let sets = AuvDepthPlant::parameter_sets();
    for s in &sets {
        check_parameter_set::<AuvDepthPlant>(s).unwrap();
    }
    let servo = sets.iter().find(|s| s.name == "fin-servo").expect("fin-servo set");
    assert_eq!(
        servo.values,
        vec![("tau_delta", ParameterValue::Real(0.1)), ("delta_rate_max", ParameterValue::Real(30f64.to_radians()))]
    );
}

#[test]
fn delta_applied_is_declared_with_its_direct_dependency_on_delta_e() {
    let info = AuvDepthPlant::info();
    let v = info.by_name("delta_applied").unwrap();
    assert_eq!(v.depends_on, Some(&["delta_e"][..]));
    assert_eq!(v.unit, Some("rad"));
    let rate = info.by_name("delta_rate_max").unwrap();
    assert_eq!((rate.unit, rate.display_unit), (Some("rad/s"), Some("deg/s")));
    // Existing value references unchanged.
    for (name, vr) in [("delta_e", 1), ("Theta", 9), ("k39", 32), ("delta_max", 33), ("x_e_0", 39)] {
        assert_eq!(info.by_name(name).unwrap().value_reference, vr, "{name}");
    }
}

#[test]
fn coefficient_value_references_are_the_published_ones() {
    // SSP files, OSP files and masters address the coefficients by these numbers: they are part
    // of the interface and must not follow the table's order.
    let published = [
        ("k11", 10),
        ("k14", 11),
        ("k18", 12),
        ("k21", 13),
        ("k22", 14),
        ("k231", 15),
        ("k232", 16),
        ("k24", 17),
        ("k25", 18),
        ("k26", 19),
        ("k27", 20),
        ("k28", 21),
        ("k29", 22),
        ("k301", 23),
        ("k302", 24),
        ("k31", 25),
        ("k32", 26),
        ("k34", 27),
        ("k35", 28),
        ("k36", 29),
        ("k37", 30),
        ("k38", 31),
        ("k39", 32),
    ];
    let info = AuvDepthPlant::info();
    for (name, vr) in published {
        assert_eq!(info.by_name(name).map(|v| v.value_reference), Some(vr), "{name}");
    }
    // And each reaches its own coefficient: set all to distinct values, then read each back.
    let accessors = |name: &str| match info.by_name(name).unwrap().access {
        fmi_export::Access::Real { get, set: Some(set) } => (get, set),
        _ => panic!("{name} is not a settable Real"),
    };
    let mut m = AuvDepthPlant::default();
    for (name, vr) in published {
        (accessors(name).1)(&mut m, vr as f64);
    }
    for (name, vr) in published {
        assert_eq!((accessors(name).0)(&m), vr as f64, "{name}");
    }
    assert_eq!((m.k.k29, m.k.k39), (22.0, 32.0));
}

#[test]
fn internal_steps_are_at_most_10_ms() {
    // The documented bound: a 20 ms communication step is two RK4 steps of 10 ms, bit for bit,
    // and not one of 20 ms (which differs by far more than rounding).
    let x = State { alpha: 0.05, theta: 0.2, omega_z1: 0.03, ..State::AT_REST_30 };
    let mut once = plant_at(x, 0.2, 0.0, 0.0);
    step(&mut once, 0.02).unwrap();
    let mut twice = plant_at(x, 0.2, 0.0, 0.0);
    step(&mut twice, 0.01).unwrap();
    step(&mut twice, 0.01).unwrap();
    assert_eq!(once.state, twice.state);
    let mut single = plant_at(x, 0.2, 0.0, 0.0);
    single.state = rk4_reference(&single, x, 0.02);
    assert!(
        (single.state.omega_z1 - once.state.omega_z1).abs() > 1e-12,
        "a 20 ms RK4 step must differ from two of 10 ms"
    );
    let mut two = plant_at(x, 0.2, 0.0, 0.0);
    two.state = rk4_reference(&two, rk4_reference(&two, x, 0.01), 0.01);
    assert_eq!(two.state, once.state, "the layer's RK4 is classical RK4");
}

/// Classical RK4 of eq. (1) written out here, with the command held and no servo.
fn rk4_reference(p: &AuvDepthPlant, x: State, h: f64) -> State {
    let f = |s: &State| derivative(&p.k, s, p.applied_deflection());
    let k1 = f(&x);
    let k2 = f(&x.axpy(0.5 * h, &k1));
    let k3 = f(&x.axpy(0.5 * h, &k2));
    let k4 = f(&x.axpy(h, &k3));
    let w = h / 6.0;
    x.axpy(w, &k1).axpy(2.0 * w, &k2).axpy(2.0 * w, &k3).axpy(w, &k4)
}

#[test]
fn rk4_is_fourth_order() {
    // Halving the step divides the error of y_e at 2 s by about 16.
    let x0 = State { omega_z1: 0.02, ..State::AT_REST_30 };
    let p = plant_at(x0, 0.05, 0.0, 0.0);
    let run = |h: f64| {
        let mut s = x0;
        for _ in 0..(2.0 / h).round() as usize {
            s = rk4_reference(&p, s, h);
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
    let run = |h: f64| {
        let mut p = plant_at(State::AT_REST_30, 0.0, 0.0, 0.0);
        for i in 0..(20.0 / h).round() as usize {
            let t = i as f64 * h;
            p.delta_e = if (1.0..3.0).contains(&t) { 0.1 } else { 0.0 };
            step(&mut p, h).unwrap();
        }
        p.state.y_e
    };
    let (a, b) = (run(0.001), run(0.1));
    assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    assert!(a.abs() > 1.0, "the doublet must move the depth: {a}");
}

#[test]
fn an_absurdly_long_step_is_refused_at_once() {
    let mut p = plant_at(State::AT_REST_30, 0.0, 0.0, 0.0);
    let err = step(&mut p, 1e5).unwrap_err();
    assert!(err.contains("too long") && err.contains("10000"), "{err}");
    assert_eq!(p.state, State::AT_REST_30, "a refused step changes nothing");
    assert!(step(&mut p, 100.0).is_ok());
}

#[test]
fn servo_without_rate_limit_is_the_first_order_lag() {
    // delta' = (c - delta)/tau does not depend on the body: delta = c (1 - e^(-t/tau)).
    let c = 0.2;
    let mut p = plant_at(State::AT_REST_30, c, 0.1, 0.0);
    for i in 1..=50 {
        step(&mut p, 0.01).unwrap();
        let want = c * (1.0 - (-(i as f64) * 0.01 / 0.1).exp());
        assert!((p.servo_position - want).abs() < 1e-7, "t = {}: {} vs {want}", i as f64 * 0.01, p.servo_position);
    }
}

#[test]
fn rate_limited_servo_ramps_then_lags() {
    let (tau, rate_max, c) = (0.1, 0.5235987755982988, 0.3);
    let mut p = plant_at(State::AT_REST_30, c, tau, rate_max);
    // Rate-limited while (c - delta)/tau > rate, i.e. up to delta = c - rate tau, at t = 0.4730 s.
    step(&mut p, 0.3).unwrap();
    assert!((p.servo_position - 0.3 * rate_max).abs() < 1e-14, "{}", p.servo_position);
    let t1 = (c - rate_max * tau) / rate_max;
    step(&mut p, 2.0 - 0.3).unwrap();
    let want = c - rate_max * tau * (-(2.0 - t1) / tau).exp();
    assert!((p.servo_position - want).abs() < 1e-6, "{} vs {want}", p.servo_position);
}

#[test]
fn eq_1_sees_the_servo_position_not_the_command() {
    // Reference: eq. (1) with the lag's closed form delta(t) = c (1 - e^(-t/tau))
    // as a time-varying input, integrated by the midpoint rule at 0.1 ms.
    let (c, tau, t_end): (f64, f64, f64) = (0.1, 0.1, 3.0);
    let k = Vehicle::FORWARD_PLANE.coefficients();
    let delta = |t: f64| c * (1.0 - (-t / tau).exp());
    let h = 1e-4;
    let mut r = State::AT_REST_30;
    for i in 0..(t_end / h).round() as usize {
        let t = i as f64 * h;
        let mid = r.axpy(0.5 * h, &derivative(&k, &r, delta(t)));
        r = r.axpy(h, &derivative(&k, &mid, delta(t + 0.5 * h)));
    }
    let mut p = plant_at(State::AT_REST_30, c, tau, 0.0);
    for _ in 0..(t_end / 0.05).round() as usize {
        step(&mut p, 0.05).unwrap();
    }
    let mut without = plant_at(State::AT_REST_30, c, 0.0, 0.0);
    step(&mut without, t_end).unwrap();
    for (got, want) in p.state.to_array().iter().zip(r.to_array()) {
        assert!((got - want).abs() < 1e-5 * want.abs().max(1.0), "{got} vs {want}");
    }
    assert!(
        (without.state.theta - r.theta).abs() > 1e-3,
        "the servo's lag must show: {} vs {}",
        without.state.theta,
        r.theta
    );
}

#[test]
fn zero_speed_is_an_error_not_a_nan() {
    let mut p = plant_at(State { v: 0.0, ..State::AT_REST_30 }, 0.0, 0.0, 0.0);
    assert!(step(&mut p, 0.01).unwrap_err().contains("v ="));
    let mut dx = [0.0; 7];
    assert!(p.derivatives(&mut dx).unwrap_err().0.contains("v ="));
}

#[test]
fn continuous_states_round_trip_in_the_order_of_the_derivatives() {
    let mut p =
        plant_at(State { v: 29.0, alpha: 0.01, omega_z1: 0.02, theta: 0.03, y_e: 4.0, x_e: 5.0 }, 0.1, 0.1, 0.0);
    p.servo_position = 0.07;
    let mut x = [0.0; 7];
    p.continuous_states(&mut x);
    assert_eq!(x, [29.0, 0.01, 0.02, 0.03, 4.0, 5.0, 0.07]);
    let mut q = AuvDepthPlant::default();
    q.set_continuous_states(&x);
    assert_eq!((q.state, q.servo_position), (p.state, p.servo_position));
    // The derivatives follow eq. (1) with the servo's position, and the servo's lag.
    let mut dx = [0.0; 7];
    p.derivatives(&mut dx).unwrap();
    let body = derivative(&p.k, &p.state, 0.07).to_array();
    assert_eq!(&dx[..6], &body[..]);
    assert_eq!(dx[6], (0.1 - 0.07) / 0.1);
}

#[test]
fn a_current_carries_the_vehicle_without_touching_eq_1() {
    // v, alpha, omega_z1 and theta are relative to the water: bit for bit the same with a current;
    // y_e and x_e move by w_current t and u_current t more, dy_e by w_current at once.
    let x = State { alpha: 0.02, theta: 0.05, omega_z1: 0.01, ..State::AT_REST_30 };
    let mut still = plant_at(x, 0.05, FIN_SERVO_TAU, FIN_SERVO_RATE);
    let mut carried = still.clone();
    carried.current = Current { u: -2.0, w: 0.5 };
    assert_eq!(carried.depth_rate(), still.depth_rate() + 0.5, "dy_e shifts at once");
    for _ in 0..30 {
        step(&mut still, 0.1).unwrap();
        step(&mut carried, 0.1).unwrap();
    }
    let (a, b) = (still.state, carried.state);
    assert_eq!((a.v, a.alpha, a.omega_z1, a.theta), (b.v, b.alpha, b.omega_z1, b.theta));
    assert_eq!(carried.servo_position, still.servo_position);
    assert!((b.y_e - a.y_e - 0.5 * 3.0).abs() < 1e-11, "{} vs {}", b.y_e, a.y_e);
    assert!((b.x_e - a.x_e + 2.0 * 3.0).abs() < 1e-10, "{} vs {}", b.x_e, a.x_e);
    assert!((carried.depth_rate() - still.depth_rate() - 0.5).abs() < 1e-15);
}

#[test]
fn no_current_is_bit_for_bit_eq_1() {
    // A current of 0 (the default) adds +0.0 to the kinematic rows: the derivatives are eq. (1)'s own.
    let x = State { v: 29.0, alpha: -0.03, omega_z1: 0.02, theta: -0.1, y_e: 4.0, x_e: 5.0 };
    let p = plant_at(x, 0.1, 0.0, 0.0);
    assert_eq!(p.current, Current::default());
    let mut dx = [0.0; 7];
    p.derivatives(&mut dx).unwrap();
    assert_eq!(dx[..6], derivative(&p.k, &x, 0.1).to_array());
    assert_eq!(p.depth_rate().to_bits(), x.depth_rate().to_bits());
}

#[test]
fn currents_are_inputs_with_their_feedthrough_declared() {
    let info = AuvDepthPlant::info();
    for (name, vr) in [("u_current", 51), ("w_current", 52)] {
        let v = info.by_name(name).unwrap();
        assert_eq!((v.value_reference, v.causality, v.unit), (vr, fmi_export::Causality::Input, Some("m/s")), "{name}");
        let fmi_export::Access::Real { get, .. } = v.access else { panic!("{name} is not a Real") };
        assert_eq!(get(&AuvDepthPlant::default()), 0.0, "{name} starts at 0");
    }
    // Only the depth rate feeds w_current through at once; the derivatives of the kinematic rows see them.
    assert_eq!(info.by_name("dy_e").unwrap().depends_on, Some(&["w_current"][..]));
    assert!(info.by_name("der(y_e)").unwrap().depends_on.unwrap().contains(&"w_current"));
    assert!(info.by_name("der(x_e)").unwrap().depends_on.unwrap().contains(&"u_current"));
    for name in ["y_e", "x_e", "delta_applied", "der(v)", "der(alpha)", "der(omega_z1)"] {
        let deps = info.by_name(name).unwrap().depends_on.unwrap();
        assert!(!deps.contains(&"u_current") && !deps.contains(&"w_current"), "{name}: {deps:?}");
    }
}

#[test]
fn save_and_load_carry_the_current() {
    let mut p = initialized(0.0, 0.0);
    p.current = Current { u: -2.0, w: 0.5 };
    step(&mut p, 0.3).unwrap();
    let mut w = StateWriter::default();
    save_model(&p, &mut w);
    let mut r = StateReader::new(&w.bytes);
    let mut q = load_model(&AuvDepthPlant::default(), &mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(q, p);
    step(&mut p, 0.3).unwrap();
    step(&mut q, 0.3).unwrap();
    assert_eq!(q, p);
}
