//! Hardening: instances of NnDepthController stepped in parallel threads
//! give bit-identical outputs to the same instances stepped one after
//! another.
//!
//! 4 threads x 3 instances each, 2000 steps of 10 ms, every instance with
//! its own synthetic sensor signals (a vehicle diving along an
//! instance-specific profile); each thread interleaves its three instances
//! step by step.

use fmi_export::test_support::{Fmi2Api, Profile, Sim};
use fmu_controller::NnDepthController;
use std::sync::Barrier;

const THREADS: usize = 4;
const PER_THREAD: usize = 3;
const STEPS: usize = 2000;
const H: f64 = 0.01;

fn api() -> Fmi2Api {
    fmi_export::fmi2_api!(fmu_controller::__fmi2_exports)
}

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

fn inputs(p: &Profile, i: usize, k: usize) -> Vec<(u32, f64)> {
    let names = ["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"];
    names.iter().zip(sensors(i, k)).map(|(n, x)| (p.by_name(n).vr, x)).collect()
}

fn start(api: &Fmi2Api, p: &Profile, i: usize) -> Sim {
    let y_e = p.by_name("y_e").vr;
    Sim::start(api, p, &[(y_e, sensors(i, 0)[0])], H).unwrap_or_else(|e| panic!("instance {i}: {e}"))
}

fn run_alone(api: &Fmi2Api, p: &Profile, i: usize) -> Vec<u64> {
    let mut sim = start(api, p, i);
    for k in 0..STEPS {
        sim.step(&inputs(p, i, k)).unwrap_or_else(|e| panic!("instance {i}, step {k}: {e}"));
    }
    std::mem::take(&mut sim.record)
}

#[test]
fn hardening_parallel_instances_match_sequential_bit_for_bit() {
    let (api, p) = (api(), Profile::of::<NnDepthController>());
    let sequential: Vec<Vec<u64>> = (0..THREADS * PER_THREAD).map(|i| run_alone(&api, &p, i)).collect();
    assert!(sequential.windows(2).all(|w| w[0] != w[1]), "the instances must differ for the test to mean anything");

    let barrier = Barrier::new(THREADS);
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..THREADS)
            .map(|th| {
                let (api, p, barrier) = (&api, &p, &barrier);
                s.spawn(move || {
                    let ids: Vec<usize> = (0..PER_THREAD).map(|j| th * PER_THREAD + j).collect();
                    let mut sims: Vec<Sim> = ids.iter().map(|&i| start(api, p, i)).collect();
                    barrier.wait();
                    for k in 0..STEPS {
                        for (sim, &i) in sims.iter_mut().zip(&ids) {
                            sim.step(&inputs(p, i, k)).unwrap_or_else(|e| panic!("instance {i}, step {k}: {e}"));
                        }
                    }
                    sims.into_iter().map(|mut s| std::mem::take(&mut s.record)).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("a thread panicked")).collect()
    });

    let outputs = p.outputs().len();
    for (i, (a, b)) in sequential.iter().zip(&parallel).enumerate() {
        if let Some(n) = a.iter().zip(b).position(|(x, y)| x != y) {
            panic!(
                "instance {i}: output {} at step {} differs: sequential {:e}, parallel {:e}",
                n % outputs,
                n / outputs,
                f64::from_bits(a[n]),
                f64::from_bits(b[n])
            );
        }
        assert_eq!(a.len(), STEPS * outputs);
        assert_eq!(a.len(), b.len());
    }
}
