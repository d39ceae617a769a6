//! Hardening: instances of AuvDepthPlant stepped in parallel threads give
//! bit-identical outputs to the same instances stepped one after another.
//!
//! 4 threads x 3 instances each, 2000 steps of 10 ms, every instance with
//! its own delta_e sequence; each thread interleaves its three instances
//! step by step. Any state shared between instances (or a data race) shows
//! up as a differing bit.

use fmi_export::test_support::{Fmi2Api, Profile, Sim};
use fmu_plant::AuvDepthPlant;
use std::sync::Barrier;

const THREADS: usize = 4;
const PER_THREAD: usize = 3;
const STEPS: usize = 2000;
const H: f64 = 0.01;

fn api() -> Fmi2Api {
    fmi_export::fmi2_api!(fmu_plant::__fmi2_exports)
}

/// The deflection command of instance `i` at step `k`: a doublet-like
/// signal with an instance-specific period, amplitude and offset.
fn delta_e(i: usize, k: usize) -> f64 {
    let t = k as f64 * H;
    let period = 4.0 + 1.3 * i as f64;
    let square = if (t / period).fract() < 0.5 { 1.0 } else { -1.0 };
    0.02 * (i as f64 + 1.0) * square + 0.05 * (t * (0.7 + 0.1 * i as f64)).sin() - 0.01 * i as f64
}

fn start(api: &Fmi2Api, p: &Profile, i: usize) -> Sim {
    // A different initial depth per instance, too.
    let y0 = p.by_name("y_e_0").vr;
    Sim::start(api, p, &[(y0, 10.0 * i as f64)], H).unwrap_or_else(|e| panic!("instance {i}: {e}"))
}

fn run_alone(api: &Fmi2Api, p: &Profile, i: usize) -> Vec<u64> {
    let vr = p.by_name("delta_e").vr;
    let mut sim = start(api, p, i);
    for k in 0..STEPS {
        sim.step(&[(vr, delta_e(i, k))]).unwrap_or_else(|e| panic!("instance {i}, step {k}: {e}"));
    }
    std::mem::take(&mut sim.record)
}

#[test]
fn hardening_parallel_instances_match_sequential_bit_for_bit() {
    let (api, p) = (api(), Profile::of::<AuvDepthPlant>());
    let vr = p.by_name("delta_e").vr;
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
                            sim.step(&[(vr, delta_e(i, k))]).unwrap_or_else(|e| panic!("instance {i}, step {k}: {e}"));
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
