//! Hardening: instances of AuvSensors stepped in parallel threads give
//! bit-identical outputs to the same instances stepped one after another
//! (4 threads x 3 instances, 2000 steps of 10 ms, each instance with its own
//! noise levels, bias, dropout and true values; each thread interleaves its
//! three instances step by step).

use fmi_testing::harness::{self as ts, Profile};

const H: f64 = 0.01;

#[test]
fn hardening_parallel_instances_match_sequential_bit_for_bit() {
    ts::parallel_matches_sequential(
        &fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports),
        &Profile::shipped::<fmu_sensors::AuvSensors>(),
        (4, 3, 2000, H),
        |p, i| {
            let f = 1.0 + i as f64;
            vec![
                (p.by_name("sigma_y_e").vr, 0.01 * f),
                (p.by_name("sigma_theta").vr, 0.001 * f),
                (p.by_name("bias_v").vr, 0.1 * f),
                (p.by_name("dropout_dy_e").vr, 0.05 * f),
                (p.by_name("period_omega_z1").vr, 0.01 * f),
            ]
        },
        |p, i, k| {
            let t = k as f64 * H;
            let f = i as f64;
            vec![
                (p.by_name("y_e").vr, 5.0 * f + 2.0 * t),
                (p.by_name("dy_e").vr, 2.0 + 0.1 * (t + f).sin()),
                (p.by_name("theta").vr, 0.1 * (0.5 * t + f).sin()),
                (p.by_name("omega_z1").vr, 0.05 * (0.5 * t + f).cos()),
                (p.by_name("v").vr, 28.0 + 0.2 * f),
            ]
        },
    );
}
