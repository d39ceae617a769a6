//! Bad values through the C API of AuvSensors: each is rejected by the set
//! (the variable table's ranges) with fmi2Error and a message naming the
//! function and the variable, every call before it returning fmi2OK; values
//! whose measurement could overflow are refused by
//! fmi2ExitInitializationMode, naming the channel's variables.

use fmi_testing::harness::{self as ts, Profile, RejectedBy};

fn check(cases: &[ts::Rejection]) {
    let api = fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports);
    ts::expect_rejections(&api, &Profile::shipped::<fmu_sensors::AuvSensors>(), cases);
}

#[test]
fn values_outside_the_declared_range_are_rejected_by_the_set() {
    check(&[
        (&[("sigma_y_e", -0.01)], RejectedBy::Set, &["sigma_y_e"]),
        (&[("sigma_theta", f64::NAN)], RejectedBy::Set, &["sigma_theta"]),
        (&[("resolution_dy_e", -1e-3)], RejectedBy::Set, &["resolution_dy_e"]),
        (&[("dropout_v", -0.1)], RejectedBy::Set, &["dropout_v"]),
        (&[("dropout_omega_z1", 1.5)], RejectedBy::Set, &["dropout_omega_z1"]),
        (&[("delay_theta", -1.0)], RejectedBy::Set, &["delay_theta"]),
        (&[("delay_y_e", 10_001.0)], RejectedBy::Set, &["delay_y_e"]),
        (&[("period_y_e", 0.0)], RejectedBy::Set, &["period_y_e"]),
        (&[("period_v", -0.01)], RejectedBy::Set, &["period_v"]),
        (&[("bias_dy_e", f64::INFINITY)], RejectedBy::Set, &["bias_dy_e"]),
        (&[("y_e", f64::NAN)], RejectedBy::Set, &["y_e"]),
    ]);
}

#[test]
fn measurements_that_could_overflow_are_refused_by_exit_initialization_mode() {
    check(&[
        (&[("sigma_theta", 1e308)], RejectedBy::Exit, &["sigma_theta", "theta"]),
        (&[("y_e", 1e308), ("bias_y_e", 1e308)], RejectedBy::Exit, &["bias_y_e", "y_e"]),
    ]);
}
