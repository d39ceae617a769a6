//! Model-level tests: the fin servo's parameters, output, validation and state.

use super::*;
use fmi_export::describe::check_parameter_set;
use fmi_export::snapshot::{load_model, save_model};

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
    p.do_step(0.0, 0.25).unwrap();
    let want = dynamics::integrate(&p.k, &State::AT_REST_30, p.delta_max, 0.25).unwrap();
    assert_eq!(p.state, want);
    assert_eq!(p.servo_position, 0.0, "no servo state moves");
}

#[test]
fn servo_on_starts_at_neutral_and_follows_the_clamped_command_at_its_rate() {
    let mut p = initialized(FIN_SERVO_TAU, FIN_SERVO_RATE);
    p.delta_e = 5.0; // clamped to 30 deg
    assert_eq!(p.delta_applied(), 0.0, "the fin starts at neutral");
    p.do_step(0.0, 0.5).unwrap();
    assert!((p.delta_applied() - 0.5 * FIN_SERVO_RATE).abs() < 1e-14, "{}", p.delta_applied());
    for i in 0..100 {
        p.do_step(0.5 + i as f64 * 0.05, 0.05).unwrap();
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
    p.do_step(0.0, 0.3).unwrap();
    let mut w = StateWriter::default();
    save_model(&p, &mut w);
    let mut r = StateReader::new(&w.bytes);
    let q = load_model(&AuvDepthPlant::default(), &mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(q, p);
    assert!(q.servo_position < -0.1, "the test must carry a moved servo: {}", q.servo_position);
    // Continue bit for bit.
    let mut q = q;
    p.do_step(0.3, 0.3).unwrap();
    q.do_step(0.3, 0.3).unwrap();
    assert_eq!(q, p);
}

#[test]
fn load_rejects_a_servo_position_it_could_never_reach() {
    let mut p = initialized(FIN_SERVO_TAU, 0.0);
    for bad in [f64::NAN, f64::INFINITY, 0.6, -1.0] {
        p.servo_position = bad;
        let mut w = StateWriter::default();
        p.save_state(&mut w);
        let err = AuvDepthPlant::default().load_state(&mut StateReader::new(&w.bytes)).unwrap_err();
        assert!(err.0.contains("servo position"), "{bad}: {}", err.0);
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
    use crate::dynamics::{integrate, rk4_step};
    let k = crate::coefficients::Vehicle::FORWARD_PLANE.coefficients();
    let x = crate::dynamics::State { alpha: 0.05, theta: 0.2, omega_z1: 0.03, ..crate::dynamics::State::AT_REST_30 };
    let delta = 0.2;
    let once = integrate(&k, &x, delta, 0.02).unwrap();
    let twice = integrate(&k, &integrate(&k, &x, delta, 0.01).unwrap(), delta, 0.01).unwrap();
    assert_eq!(once, twice);
    assert_eq!(once, rk4_step(&k, &rk4_step(&k, &x, delta, 0.01), delta, 0.01));
    let single = rk4_step(&k, &x, delta, 0.02);
    assert!((single.omega_z1 - once.omega_z1).abs() > 1e-12, "a 20 ms RK4 step must differ from two of 10 ms");
}
