//! Bad input through the C API of AuvDepthPlant: each value is rejected by
//! the call that must reject it (the set for values outside the declared
//! range, fmi2ExitInitializationMode for the model's rules across
//! variables, fmi2DoStep for a vehicle that diverges), with fmi2Error and a
//! message naming that function and the variable; every call before it
//! returns fmi2OK.

use fmi_testing::harness::{self as ts, Profile, RejectedBy};

fn check(cases: &[ts::Rejection]) {
    let api = fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports);
    ts::expect_rejections(&api, &Profile::shipped::<fmu_plant::AuvDepthPlant>(), cases);
}

#[test]
fn values_outside_the_declared_range_are_rejected_by_the_set() {
    check(&[
        (&[("k11", f64::NAN)], RejectedBy::Set, &["k11"]),
        (&[("k29", f64::NEG_INFINITY)], RejectedBy::Set, &["k29"]),
        (&[("delta_max", 2.0)], RejectedBy::Set, &["delta_max"]),
        (&[("delta_max", -0.1)], RejectedBy::Set, &["delta_max"]),
        (&[("tau_delta", -1.0)], RejectedBy::Set, &["tau_delta"]),
        (&[("delta_rate_max", -1.0)], RejectedBy::Set, &["delta_rate_max"]),
        (&[("v_0", f64::INFINITY)], RejectedBy::Set, &["v_0"]),
        // v_0 > 0 (eq. 1 divides by v): the table's min is the smallest positive double.
        (&[("v_0", 0.0)], RejectedBy::Set, &["v_0"]),
        (&[("v_0", -5.0)], RejectedBy::Set, &["v_0"]),
        // An input, set in Step Complete.
        (&[("delta_e", f64::NAN)], RejectedBy::Set, &["delta_e"]),
    ]);
}

#[test]
fn values_against_the_models_rules_are_rejected_by_exit_initialization_mode() {
    check(&[
        (&[("tau_delta", 0.005)], RejectedBy::Exit, &["tau_delta"]),
        (&[("delta_rate_max", 0.5)], RejectedBy::Exit, &["delta_rate_max"]),
    ]);
}

#[test]
fn a_diverging_vehicle_is_rejected_by_the_step() {
    check(&[(&[("k11", 1e300)], RejectedBy::Step, &[]), (&[("v_0", 1e300)], RejectedBy::Step, &[])]);
}
