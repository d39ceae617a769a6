//! Unit tests of the model through its FmuModel interface.

use super::*;

fn started(configure: impl FnOnce(&mut AuvSensors)) -> AuvSensors {
    let mut m = AuvSensors::default();
    configure(&mut m);
    m.update_initial_unknowns();
    m.exit_initialization(0.0).unwrap();
    m
}

fn outputs(m: &AuvSensors) -> [u64; 5] {
    std::array::from_fn(|i| m.channels[i].output.to_bits())
}

#[test]
fn the_initialization_mode_outputs_are_sample_zero() {
    let mut m = AuvSensors::default();
    m.channels[0].p.sigma = 0.3;
    m.channels[0].input = 12.0;
    m.update_initial_unknowns();
    let shown = outputs(&m);
    m.exit_initialization(0.0).unwrap();
    assert_eq!(outputs(&m), shown);
    assert_ne!(m.channels[0].output, 12.0);
}

#[test]
fn outputs_change_only_at_sample_instants() {
    let mut m = started(|m| {
        for c in &mut m.channels {
            c.p.sigma = 0.1;
            c.p.period = 0.05;
        }
    });
    let mut t = 0.0;
    let mut last = outputs(&m);
    for k in 1..=50 {
        m.channels[0].input = k as f64;
        m.do_step(t, 0.01).unwrap();
        t = k as f64 * 0.01;
        let now = outputs(&m);
        assert_eq!(now != last, k % 5 == 0, "step {k} ending at {t}");
        last = now;
    }
    assert_eq!(m.channels[0].next, 11);
}

#[test]
fn one_long_step_takes_the_samples_of_many_short_ones() {
    let configure = |m: &mut AuvSensors| {
        for c in &mut m.channels {
            (c.p.sigma, c.p.delay, c.p.dropout, c.p.period) = (0.2, 2, 0.3, 0.01);
        }
        m.channels[3].p.period = 0.03;
    };
    let mut short = started(configure);
    let mut long = started(configure);
    for k in 0..10 {
        short.do_step(k as f64 * 0.01, 0.01).unwrap();
    }
    long.do_step(0.0, 0.1).unwrap();
    assert_eq!(long, short);
}

#[test]
fn a_refused_step_changes_nothing() {
    let mut m = started(|m| m.channels[2].p.period = 1e-9);
    let before = m.clone();
    let e = m.do_step(0.0, 1.0).unwrap_err();
    assert!(e.0.contains("period_theta"), "{e}");
    assert_eq!(m, before);
    m.channels[1].input = 1e308;
    m.channels[1].p.sigma = 1e308;
    let before = m.clone();
    // (dy_e's sample at 10 ms comes before theta's ten million in the check.)
    let e = m.do_step(0.0, 0.01).unwrap_err();
    assert!(e.0.contains("sigma_dy_e") && e.0.contains("overflow"), "{e}");
    assert_eq!(m, before);
    // A step that takes no sample of the channel is not refused for it.
    m.do_step(0.0, 1e-12).unwrap();
    assert_eq!(m, before);
}

#[test]
fn a_saved_state_continues_bit_for_bit() {
    let mut m = started(|m| {
        for c in &mut m.channels {
            (c.p.sigma, c.p.delay, c.p.dropout) = (0.2, 3, 0.25);
        }
    });
    for k in 0..7 {
        m.do_step(k as f64 * 0.01, 0.01).unwrap();
    }
    let mut w = StateWriter::default();
    m.save_state(&mut w);
    let bytes = w.bytes;
    let mut a = m.clone();
    for k in 7..40 {
        a.do_step(k as f64 * 0.01, 0.01).unwrap();
    }
    // Into a model whose internal state is elsewhere (the layer writes the settable values first).
    let mut b = started(|x| {
        x.channels = m.channels.clone();
    });
    b.do_step(0.0, 0.3).unwrap();
    b.load_state(&mut StateReader::new(&bytes)).unwrap();
    for k in 7..40 {
        b.do_step(k as f64 * 0.01, 0.01).unwrap();
    }
    assert_eq!(a, b);
}

#[test]
fn the_parameter_sets_hold_the_typical_sigmas_and_three_times_them() {
    let sets = AuvSensors::parameter_sets();
    let value = |set: &ParameterSet, name: &str| match set.values.iter().find(|(n, _)| *n == name) {
        Some((_, ParameterValue::Real(x))) => *x,
        other => panic!("{name}: {other:?}"),
    };
    let (typical, noisy) = (&sets[0], &sets[1]);
    assert_eq!((typical.name, noisy.name), ("sensors-typical", "sensors-noisy"));
    // The figures, in the table's units (angles in rad).
    let expected = [
        ("sigma_y_e", 0.05),
        ("sigma_dy_e", 0.02),
        ("sigma_theta", 0.1f64.to_radians()),
        ("sigma_omega_z1", 0.1f64.to_radians()),
        ("sigma_v", 0.02),
    ];
    for (name, sigma) in expected {
        assert!((value(typical, name) - sigma).abs() <= 1e-15 * sigma, "{name}");
        assert!((value(noisy, name) - 3.0 * sigma).abs() <= 1e-15 * sigma, "{name}");
    }
    for name in ["bias_y_e", "bias_dy_e", "bias_theta", "bias_omega_z1", "bias_v"] {
        assert_eq!((value(typical, name), value(noisy, name)), (0.0, 0.0));
    }
}
