//! Model-level tests: parameter validation, state save/load, stepping.

use super::*;
use fmi_export::core::snapshot::{load_model, save_model};

/// Save through the export layer (the settable variables from the table,
/// then save_state) and load into `template`.
fn round_trip(c: &NnDepthController, template: &NnDepthController) -> NnDepthController {
    let mut w = StateWriter::default();
    save_model(c, &mut w);
    let mut r = StateReader::new(&w.bytes);
    let restored = load_model(template, &mut r).unwrap();
    r.finish().unwrap();
    restored
}

/// The layer's load of `c` as saved: the error.
fn load_error(c: &NnDepthController) -> String {
    let mut w = StateWriter::default();
    save_model(c, &mut w);
    load_model(&NnDepthController::default(), &mut StateReader::new(&w.bytes)).unwrap_err().0
}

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

/// Why the variable table refuses `value` for `name` (what fmi2SetXXX and a
/// restored state report), or None when it admits it.
fn table_refuses(name: &str, value: f64) -> Option<String> {
    let var = NnDepthController::info().by_name(name).unwrap_or_else(|| panic!("no variable {name}"));
    var.check_value(value).err()
}

#[test]
fn each_parameters_own_range_is_in_the_table() {
    let refused = [
        ("hidden", 0.0),
        ("hidden", 1_000_000.0),
        ("epsilon", 0.0),
        ("epsilon", -1.0),
        ("lambda", 0.0),
        ("Lambda", -1.0),
        ("Gamma_w", -0.1),
        ("sigma", -0.1),
        ("tau_ref", -1.0),
        ("scale_omega_z1", 0.0),
        ("delta_max", 0.0),
        ("delta_max", -0.1),
        ("structure", 3.0),
        ("tau_f", -1.0),
        ("epsilon_t", 0.0),
        ("lambda_t", 0.0),
        ("Lambda_t", -1.0),
        ("theta_max", 0.0),
        ("k_p", -0.1),
        ("k_i", -0.1),
        ("Gamma_ho_t", -1.0),
        ("scale_Theta", 0.0),
        ("scale_ddtheta_d", -1.0),
    ];
    for (name, value) in refused {
        assert!(table_refuses(name, value).is_some(), "{name} = {value} must be refused");
    }
    // The admissible edges.
    for (name, value) in [("hidden", 1.0), ("hidden", 1000.0), ("tau_ref", 0.0), ("epsilon", 1e-300), ("k_p", 0.0)] {
        assert_eq!(table_refuses(name, value), None, "{name} = {value}");
    }
    assert!(table_refuses("epsilon", 0.0).unwrap().contains("not positive"));
}

#[test]
fn rules_across_parameters_are_checked_at_initialization_with_a_message_naming_them() {
    type Edit = fn(&mut NnDepthController);
    let cases: Vec<(Edit, &str)> = vec![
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
        (|c| c.cascade.k39_prior = 0.0, "k39_prior"),
        // The cascade's rule is checked with the depth law active too.
        (
            |c| {
                c.structure = DEPTH;
                c.cascade.k39_prior = 0.0
            },
            "k39_prior",
        ),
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
    let restored = round_trip(&c, &NnDepthController::default());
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
        // (The estimator's model holds the command over the master's step, so
        // one long step and many short ones differ by design.)
        c.estimator_gains.on = false;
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

// ---------------------------------------------------------------------------
// The structure parameter and the pitch cascade
// ---------------------------------------------------------------------------

fn cascade_flying() -> NnDepthController {
    let mut c = NnDepthController {
        sensors: Sensors { y_e: 2.0, dy_e: 0.5, theta: 0.08, omega_z1: 0.01, v: 30.0 },
        ..NnDepthController::default()
    };
    c.update_initial_unknowns();
    c.exit_initialization(0.0).unwrap();
    c.update_outputs();
    c
}

#[test]
fn the_default_structure_is_the_pitch_cascade() {
    let c = NnDepthController::default();
    assert_eq!(c.structure, PITCH_CASCADE);
    assert!(c.cascade_active());
    assert_eq!(c.cascade, CascadeGains::default());
    let v = NnDepthController::info().by_name("structure").unwrap();
    assert_eq!(v.value_reference, 52);
    assert_eq!(v.enumeration.map(|e| e.name), Some("Structure"));
    let items: Vec<(&str, i32)> = STRUCTURE.items.iter().map(|i| (i.name, i.value)).collect();
    assert_eq!(items, vec![("pitch_cascade", 1), ("depth", 2)]);
}

#[test]
fn existing_value_references_are_unchanged() {
    let info = NnDepthController::info();
    let want = [
        ("y_e", 1),
        ("y_cmd", 6),
        ("delta_e", 10),
        ("S", 11),
        ("e", 12),
        ("k_hat", 18),
        ("b_hat_4", 24),
        ("Gamma_ho", 30),
        ("hidden", 37),
        ("scale_ddy_ref", 49),
        ("known_terms", 50),
        ("sigma", 51),
    ];
    for (name, vr) in want {
        assert_eq!(info.by_name(name).unwrap().value_reference, vr, "{name}");
    }
}

#[test]
fn initialization_starts_the_cascade_at_rest_at_the_measured_pitch() {
    let c = cascade_flying();
    assert_eq!((c.z, c.filter), (0.0, Reference { y: 0.08, dy: 0.0 }));
    assert_eq!(c.adaptive.k_hat, cascade::K39_PRIOR);
    assert_eq!(c.reference, Reference { y: 2.0, dy: 0.0 });
    assert!(c.adaptive.network.w_ih_t.iter().all(|&w| w == 0.0) && c.adaptive.b_hat == [0.0; 4]);
    // e_t = 0 at the start: the filter starts at theta.
    assert_eq!(c.eval.e, 0.0);
    // Outputs of the inactive depth law.
    assert_eq!((c.depth_only(c.eval.s), c.k_hat(), c.k_hat_t()), (0.0, c.k_hat_start, cascade::K39_PRIOR));
}

#[test]
fn the_depth_structure_shows_the_cascade_outputs_as_zero_and_k_hat_t_as_the_prior() {
    let mut c = NnDepthController { structure: DEPTH, ..NnDepthController::default() };
    c.sensors.y_e = 3.0;
    c.update_initial_unknowns();
    c.exit_initialization(0.0).unwrap();
    c.update_outputs();
    c.do_step(0.0, 0.5).unwrap();
    let info = NnDepthController::info();
    let real = |name: &str| match info.by_name(name).unwrap().access {
        fmi_export::Access::Real { get, .. } => get(&c),
        _ => unreachable!(),
    };
    for name in ["theta_c", "theta_d", "dtheta_d", "ddtheta_d", "z", "e_t", "S_t", "Y_hat_t", "u_c_t"] {
        assert_eq!(real(name), 0.0, "{name}");
    }
    assert_eq!(real("k_hat_t"), cascade::K39_PRIOR);
    assert_eq!(real("k_hat"), c.adaptive.k_hat);
    assert_ne!(real("S"), 0.0);
    assert_eq!(real("e"), c.eval.e);
}

#[test]
fn one_step_is_the_contracts_substeps_in_order() {
    // h = 0.02: two substeps of 0.01, each: evaluate; Euler (rates of that
    // evaluation, then project), z += dt z'; filter with that theta_c; prefilter.
    let mut c = cascade_flying();
    for i in 0..30 {
        c.do_step(i as f64 * 0.01, 0.01).unwrap();
    }
    let mut manual = c.clone();
    c.do_step(0.3, 0.02).unwrap();
    let (lo, hi) = manual.cascade.k_bounds();
    let adaptation = manual.cascade.adaptation(&manual.gains);
    // The estimator's model takes the command of the step's start over both substeps.
    let delta_applied = manual.eval.delta_e;
    for _ in 0..2 {
        manual.update_outputs();
        let k_hat_t = manual.adaptive.k_hat;
        let r = law::rates(&manual.gains, &manual.eval, &manual.adaptive);
        let mut r2 = r.clone();
        law::adaptation_rates_into(&adaptation, &manual.eval, &manual.adaptive, &mut r2);
        assert_ne!(r, r2, "the cascade adapts with its own gains");
        law::euler_step_projected(&mut manual.adaptive, &r2, 0.01, lo, hi);
        manual.z += 0.01 * manual.signals.outer.z_rate;
        manual.estimate =
            manual.estimate.euler_step(&manual.estimator_gains, &manual.sensors, delta_applied, k_hat_t, 0.01);
        manual.filter = manual.filter.advance(manual.signals.outer.theta_c, manual.cascade.tau_f, 0.01);
        manual.reference = manual.reference.advance(manual.y_cmd, manual.tau_ref, 0.01);
    }
    manual.update_outputs();
    assert_eq!(c, manual);
    assert!(c.z != 0.0 && c.filter.dy != 0.0 && c.adaptive.network.norms().1 > 0.0, "the test must move the states");
    assert!(c.estimate.d != 0.0 && c.estimate.theta != c.sensors.theta, "the test must move the estimator");
}

#[test]
fn without_speed_the_cascade_commands_nothing_and_holds_z_and_the_estimates() {
    let mut c = cascade_flying();
    for i in 0..20 {
        c.do_step(i as f64 * 0.01, 0.01).unwrap();
    }
    c.sensors.v = 0.0;
    c.update_outputs();
    assert_eq!(c.eval.delta_e, 0.0);
    assert_eq!(c.signals.outer.theta_c, 0.0);
    let (adaptive, z, filter) = (c.adaptive.clone(), c.z, c.filter);
    c.do_step(0.2, 0.05).unwrap();
    assert_eq!((c.adaptive.clone(), c.z), (adaptive, z));
    assert_ne!(c.filter, filter, "the command filter still runs (towards theta_c = 0)");
    let tau_f = c.cascade.tau_f;
    let mut want = filter;
    for _ in 0..5 {
        want = want.advance(0.0, tau_f, 0.01);
    }
    assert_eq!(c.filter, want);
}

#[test]
fn cascade_state_round_trips_bit_for_bit_and_continues() {
    let mut c = cascade_flying();
    c.cascade.tau_f = 0.25;
    // A parameter changed behind the export layer's back: refresh the outputs, as a set would.
    c.update_outputs();
    for i in 0..70 {
        c.do_step(i as f64 * 0.01, 0.01).unwrap();
    }
    let mut restored = round_trip(&c, &NnDepthController { structure: DEPTH, ..NnDepthController::default() });
    assert_eq!(restored, c);
    assert!(c.z != 0.0 && c.filter.dy != 0.0, "the test must carry cascade states");
    c.do_step(0.7, 0.05).unwrap();
    restored.do_step(0.7, 0.05).unwrap();
    assert_eq!(restored, c);
}

#[test]
fn load_rejects_non_finite_cascade_states_and_unknown_structures() {
    let c = cascade_flying();
    let breaks: [(fn(&mut NnDepthController), &str); 4] = [
        (|c| c.z = f64::NAN, "outer integral"),
        (|c| c.filter.y = f64::INFINITY, "command filter"),
        (|c| c.filter.dy = f64::NAN, "command filter"),
        (|c| c.structure = 0, "'structure' (value reference 52) = 0 is not one of the items of Structure"),
    ];
    for (break_it, needle) in breaks {
        let mut bad = c.clone();
        break_it(&mut bad);
        let err = load_error(&bad);
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn parameter_sets_are_admissible_and_as_the_contract_lists() {
    use fmi_export::files::check_parameter_set;
    let sets = NnDepthController::parameter_sets();
    let names: Vec<&str> = sets.iter().map(|s| s.name).collect();
    assert_eq!(names, ["paper-law", "depth-known-terms", "pitch-cascade"]);
    for s in &sets {
        check_parameter_set::<NnDepthController>(s).unwrap();
    }
    assert_eq!(sets[0].values, vec![("structure", ParameterValue::Integer(2))]);
    assert_eq!(
        sets[1].values,
        vec![
            ("structure", ParameterValue::Integer(2)),
            ("known_terms", ParameterValue::Boolean(true)),
            ("k_min", ParameterValue::Real(-0.0294204)),
            ("k_max", ParameterValue::Real(-0.0073551)),
        ]
    );
    let cascade = &sets[2].values;
    assert_eq!(cascade.len(), 16);
    assert_eq!(cascade[0], ("structure", ParameterValue::Integer(1)));
    assert!(cascade.contains(&("k39_prior", ParameterValue::Real(0.0126885))));
    assert!(cascade.contains(&("theta_max", ParameterValue::Real(0.3490658503988659))));
    assert!(cascade.contains(&("Gamma_k_t", ParameterValue::Real(0.5))));
}

#[test]
fn adaptation_substeps_are_at_most_10_ms() {
    // The documented bound, for both structures: a 20 ms step is two Euler substeps of 10 ms, bit
    // for bit the same as two 10 ms steps, and not one of 20 ms.
    for structure in [1, DEPTH] {
        let mut start = NnDepthController { structure, ..cascade_flying() };
        // (The estimator's model holds the command over the master's step: two steps differ from one by design.)
        start.estimator_gains.on = false;
        start.update_outputs();
        let mut once = start.clone();
        once.do_step(0.0, 0.02).unwrap();
        let mut twice = start.clone();
        twice.do_step(0.0, 0.01).unwrap();
        twice.do_step(0.01, 0.01).unwrap();
        assert_eq!(once, twice, "structure {structure}");
        assert_ne!(once.adaptive, start.adaptive, "structure {structure}: the step must adapt");
    }
}

/// After fmi2SetXXX of inputs (the layer then calls
/// update_outputs_after_set, which keeps the weights' norms of the last
/// evaluation) the outputs are those of a full update_outputs, bit for bit,
/// in both structures and as the weights adapt.
#[test]
fn outputs_after_a_set_are_those_of_a_full_update() {
    for structure in [PITCH_CASCADE, DEPTH] {
        let mut c = cascade_flying();
        c.structure = structure;
        c.update_outputs();
        for i in 0..40 {
            c.do_step(i as f64 * 0.01, 0.01).unwrap();
            c.sensors.y_e += 0.01;
            c.sensors.theta -= 0.002;
            c.y_cmd = 3.0;
            let mut full = c.clone();
            full.update_outputs();
            c.update_outputs_after_set();
            assert_eq!(c, full, "structure {structure}, step {i}");
        }
        assert!(c.adaptive.network.norms().0 > 0.0, "the weights must have adapted");
    }
}

/// A step that diverges (here: a huge but finite measured pitch makes the
/// adaptation rates overflow) fails and leaves the adaptive state, the reference and the
/// outputs as they were, with one substep (the update written out of place
/// and swapped) and with two (in place, from the copy).
#[test]
fn a_diverging_step_leaves_everything_as_it_was() {
    // With the estimator the law reads theta_hat, which the huge pitch moves
    // only after the first substep: two substeps diverge, and the estimate is
    // restored too.
    for (h, estimator) in [(0.01, false), (0.02, false), (0.02, true)] {
        let mut c = cascade_flying();
        c.estimator_gains.on = estimator;
        c.update_outputs();
        for i in 0..20 {
            c.do_step(i as f64 * 0.01, 0.01).unwrap();
        }
        c.sensors.theta = 1e300;
        c.update_outputs();
        let before = c.clone();
        let e = c.do_step(0.2, h).unwrap_err();
        assert!(e.0.contains("diverged"), "{e}");
        assert_eq!(c, before, "h = {h}");
        assert!(c.adaptive.network.norms().0 > 0.0, "the test must carry adapted weights");
        // And it steps on normally once the input is sane again.
        c.sensors.theta = 0.05;
        c.update_outputs();
        c.do_step(0.2, h).unwrap();
        assert_ne!(c.adaptive, before.adaptive);
    }
}
