//! Model-level tests: parameter validation, state save/load, stepping.

use super::*;

fn initialized() -> NnDepthController {
    let mut c = NnDepthController::default();
    c.exit_initialization(0.0).unwrap();
    c.update_outputs();
    c
}

#[test]
fn defaults_are_the_papers_case_study() {
    let c = NnDepthController::default();
    let g = &c.gains;
    assert_eq!((g.gamma_ho, g.gamma_ih, g.gamma_k, g.lambda, g.epsilon), (5.0, 0.2, 0.05, 4.0, 0.3));
    assert_eq!(c.hidden, 10);
    assert_eq!(c.y_cmd, 50.0);
    assert!(c.validate().is_ok());
    // k_hat in [0.05, 5] |k29| with the sign of k29.
    assert!((g.k_min - 5.0 * K29_NOMINAL).abs() < 1e-15 && (g.k_max - 0.05 * K29_NOMINAL).abs() < 1e-15);
}

#[test]
fn invalid_parameters_are_rejected_with_a_message_naming_them() {
    type Edit = fn(&mut NnDepthController);
    let cases: Vec<(Edit, &str)> = vec![
        (|c| c.hidden = 0, "hidden"),
        (|c| c.hidden = 1_000_000, "hidden"),
        (|c| c.gains.epsilon = 0.0, "epsilon"),
        (|c| c.gains.epsilon = -1.0, "epsilon"),
        (|c| c.gains.lambda = 0.0, "lambda"),
        (|c| c.gains.k_min = c.gains.k_max, "k_min"),
        (
            |c| {
                c.gains.k_min = -0.01;
                c.gains.k_max = 0.01;
                c.k_hat_start = -0.005
            },
            "contain 0",
        ),
        (|c| c.k_hat_start = 1.0, "k_hat_start"),
        (|c| c.gains.gamma_w = -0.1, "Gamma_w"),
        (|c| c.tau_ref = -1.0, "tau_ref"),
        (|c| c.scales[3] = 0.0, "scale_omega_z1"),
        (|c| c.gains.delta_max = 0.0, "delta_max"),
    ];
    for (break_it, word) in cases {
        let mut c = NnDepthController::default();
        break_it(&mut c);
        let err = c.exit_initialization(0.0).unwrap_err().0;
        assert!(err.contains(word), "{word}: {err}");
    }
}

#[test]
fn network_size_follows_hidden_and_weights_start_at_zero() {
    let mut c = NnDepthController { hidden: 3, ..NnDepthController::default() };
    c.exit_initialization(0.0).unwrap();
    assert_eq!(c.adaptive.network.w_ih_t.shape(), (8, 3));
    assert_eq!(c.adaptive.network.w_ho.len(), 3);
    assert!(c.adaptive.network.w_ih_t.iter().all(|&w| w == 0.0));
}

#[test]
fn save_and_load_restore_everything_bit_for_bit() {
    let mut c = initialized();
    c.sensors.y_e = 3.0;
    c.sensors.dy_e = 1.0;
    c.update_outputs();
    for i in 0..50 {
        c.do_step(i as f64 * 0.01, 0.01).unwrap();
    }
    c.update_outputs();
    let mut w = StateWriter::default();
    c.save_state(&mut w);
    let mut restored = NnDepthController::default();
    let mut r = StateReader::new(&w.bytes);
    restored.load_state(&mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(restored, c);
    assert!(c.adaptive.network.norms().0 > 0.0, "the test must carry nonzero weights");
}

#[test]
fn load_rejects_a_truncated_or_inconsistent_state() {
    let c = initialized();
    let mut w = StateWriter::default();
    c.save_state(&mut w);
    for cut in [0, 10, w.bytes.len() / 2, w.bytes.len() - 1] {
        let mut t = NnDepthController::default();
        assert!(t.load_state(&mut StateReader::new(&w.bytes[..cut])).is_err(), "cut {cut}");
    }
}

#[test]
fn one_long_step_stays_finite_and_close_to_many_short_ones() {
    let run = |h: f64, n: usize| {
        let mut c = initialized();
        c.sensors.dy_e = 0.5;
        c.update_outputs();
        for i in 0..n {
            c.do_step(i as f64 * h, h).unwrap();
        }
        c.update_outputs();
        c
    };
    let fine = run(0.01, 100);
    let coarse = run(1.0, 1);
    // Same held inputs, same substeps of 10 ms: the same result.
    assert!((fine.adaptive.k_hat - coarse.adaptive.k_hat).abs() < 1e-12);
    assert!((fine.eval.delta_e - coarse.eval.delta_e).abs() < 1e-9);
    let huge = run(1000.0, 1);
    assert!(huge.adaptive.network.is_finite() && huge.eval.delta_e.is_finite());
    assert!(huge.eval.delta_e.abs() <= huge.gains.delta_max);
}

#[test]
fn a_negative_deflection_limit_is_rejected_at_initialization_not_by_a_panic() {
    let mut c = NnDepthController::default();
    c.gains.delta_max = -0.1;
    c.update_outputs();
    assert!(c.exit_initialization(0.0).unwrap_err().0.contains("delta_max"));
}

#[test]
fn an_absurdly_long_step_is_refused_at_once_and_changes_nothing() {
    let mut c = initialized();
    let before = c.clone();
    assert!(c.do_step(0.0, 1e5).unwrap_err().0.contains("too long"));
    assert_eq!(c, before);
}

#[test]
fn negative_speed_commands_nothing() {
    let mut c = initialized();
    c.sensors.v = -30.0;
    c.sensors.y_e = -20.0;
    c.update_outputs();
    assert_eq!(c.eval.delta_e, 0.0);
}

#[test]
fn zero_speed_commands_nothing_and_holds_the_estimates() {
    let mut c = initialized();
    c.sensors.v = 0.0;
    c.sensors.y_e = -20.0;
    c.update_outputs();
    assert_eq!(c.eval.delta_e, 0.0);
    let before = c.adaptive.clone();
    c.do_step(0.0, 0.01).unwrap();
    assert_eq!(c.adaptive, before);
    assert!(c.reference.y > 0.0, "the prefilter still runs");
}
