//! Bad input through the C API of NnDepthController: each value is
//! rejected by the call that must reject it (the set for values outside the
//! declared range or items, fmi2ExitInitializationMode for the law's rules
//! across variables), with fmi2Error and a message naming that function and
//! the variable; every call before it returns fmi2OK.

use fmi_testing::harness::{self as ts, Profile, RejectedBy};

const K29: f64 = -0.0147102;

fn check(cases: &[ts::Rejection]) {
    let api = fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports);
    ts::expect_rejections(&api, &Profile::shipped::<fmu_controller::NnDepthController>(), cases);
}

#[test]
fn values_outside_the_declared_range_are_rejected_by_the_set() {
    check(&[
        (&[("Gamma_ho", -1.0)], RejectedBy::Set, &["Gamma_ho"]),
        (&[("sigma", -0.1)], RejectedBy::Set, &["sigma"]),
        (&[("epsilon", f64::NAN)], RejectedBy::Set, &["epsilon"]),
        // Not an item of the Structure enumeration.
        (&[("structure", 3.0)], RejectedBy::Set, &["structure"]),
        (&[("structure", 0.0)], RejectedBy::Set, &["structure"]),
        // Each parameter's own range is in the table, "> 0" and integer ranges included.
        (&[("hidden", 0.0)], RejectedBy::Set, &["hidden"]),
        (&[("hidden", 1001.0)], RejectedBy::Set, &["hidden"]),
        (&[("epsilon", 0.0)], RejectedBy::Set, &["epsilon"]),
        (&[("lambda", -4.0)], RejectedBy::Set, &["lambda"]),
        (&[("Lambda", 0.0)], RejectedBy::Set, &["Lambda"]),
        (&[("tau_ref", -1.0)], RejectedBy::Set, &["tau_ref"]),
        (&[("delta_max", 0.0)], RejectedBy::Set, &["delta_max"]),
        (&[("scale_e", 0.0)], RejectedBy::Set, &["scale_e"]),
        (&[("tau_f", -1.0)], RejectedBy::Set, &["tau_f"]),
        (&[("epsilon_t", 0.0)], RejectedBy::Set, &["epsilon_t"]),
        (&[("k_p", -0.1)], RejectedBy::Set, &["k_p"]),
        // Inputs, set in Step Complete.
        (&[("y_e", f64::NAN)], RejectedBy::Set, &["y_e"]),
        (&[("v", f64::INFINITY)], RejectedBy::Set, &["v"]),
    ]);
}

#[test]
fn values_against_the_laws_rules_are_rejected_by_exit_initialization_mode() {
    check(&[
        (&[("k_min", 0.05 * K29), ("k_max", 5.0 * K29)], RejectedBy::Exit, &["k_min", "k_max"]),
        (&[("k_hat_start", 10.0 * K29)], RejectedBy::Exit, &["k_hat_start"]),
        (&[("k39_prior", 0.0)], RejectedBy::Exit, &["k39_prior"]),
    ]);
}
