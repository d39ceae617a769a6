//! Hardening: instances of NnDepthController stepped in parallel threads
//! give bit-identical outputs to the same instances stepped one after
//! another.
//!
//! 4 threads x 3 instances each, 2000 steps of 10 ms, every instance with
//! its own synthetic sensor signals (a vehicle diving along an
//! instance-specific profile); each thread interleaves its three instances
//! step by step.

use fmi_testing::harness::{self as ts, Profile};

const H: f64 = 0.01;
const INPUTS: [&str; 6] = ["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"];

/// (y_e, dy_e, theta, omega_z1, v, y_cmd) of instance `i` at step `k`.
fn sensors(i: usize, k: usize) -> [f64; 6] {
    let t = k as f64 * H;
    let f = i as f64;
    let w = 0.2 + 0.03 * f;
    let depth = 5.0 * f + 20.0 * (1.0 - (-t / (3.0 + f)).exp()) + 0.5 * (w * t).sin();
    let rate = 20.0 / (3.0 + f) * (-t / (3.0 + f)).exp() + 0.5 * w * (w * t).cos();
    let theta = 0.1 * (0.5 * t + f).sin();
    let omega = 0.05 * (0.5 * t + f).cos();
    [depth, rate, theta, omega, 28.0 + 0.2 * f + 0.5 * (0.1 * t).sin(), 25.0 + 5.0 * f]
}

#[test]
fn hardening_parallel_instances_match_sequential_bit_for_bit() {
    ts::parallel_matches_sequential(
        &fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports),
        &Profile::shipped::<fmu_controller::NnDepthController>(),
        (4, 3, 2000, H),
        |p, i| vec![(p.by_name("y_e").vr, sensors(i, 0)[0])],
        |p, i, k| INPUTS.iter().zip(sensors(i, k)).map(|(n, x)| (p.by_name(n).vr, x)).collect(),
    );
}
