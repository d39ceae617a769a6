//! Hardening: instances of AuvDepthPlant stepped in parallel threads give
//! bit-identical outputs to the same instances stepped one after another.
//!
//! 4 threads x 3 instances each, 2000 steps of 10 ms, every instance with
//! its own delta_e sequence and initial depth; each thread interleaves its
//! three instances step by step.

use fmi_testing::harness::{self as ts, Profile};

const H: f64 = 0.01;

/// The deflection command of instance `i` at step `k`: a doublet-like
/// signal with an instance-specific period, amplitude and offset.
fn delta_e(i: usize, k: usize) -> f64 {
    let t = k as f64 * H;
    let period = 4.0 + 1.3 * i as f64;
    let square = if (t / period).fract() < 0.5 { 1.0 } else { -1.0 };
    0.02 * (i as f64 + 1.0) * square + 0.05 * (t * (0.7 + 0.1 * i as f64)).sin() - 0.01 * i as f64
}

#[test]
fn hardening_parallel_instances_match_sequential_bit_for_bit() {
    ts::parallel_matches_sequential(
        &fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports),
        &Profile::shipped::<fmu_plant::AuvDepthPlant>(),
        (4, 3, 2000, H),
        |p, i| vec![(p.by_name("y_e_0").vr, 10.0 * i as f64)],
        |p, i, k| vec![(p.by_name("delta_e").vr, delta_e(i, k))],
    );
}
