//! Determinism and rollback through the FMI 2.0 C API: the same seed gives
//! the same bits in two instances (another seed other bits); a master that
//! saves the state, steps, restores it and steps again sees the same noise,
//! delays and dropouts bit for bit, from the state in memory and from its
//! serialized bytes in a fresh instance.

use fmi_testing::harness::{self as ts, Fmu, Profile};
use fmu_sensors::AuvSensors;

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports)
}

const INPUTS: [u32; 5] = [1, 2, 3, 4, 5];
const OUTPUTS: [u32; 5] = [11, 12, 13, 14, 15];
const SEED: u32 = 80;
const H: f64 = 0.01;

/// Every kind of channel behaviour at once: noise everywhere, a bias, a
/// quantization step, delays, dropouts and periods on and off the step grid.
const PARAMETERS: &[(u32, f64)] = &[
    (30, 0.05),   // sigma_y_e
    (31, 0.2),    // bias_y_e
    (40, 0.02),   // sigma_dy_e
    (45, 0.3),    // dropout_dy_e
    (50, 0.0017), // sigma_theta
    (52, 0.001),  // resolution_theta
    (54, 0.025),  // period_theta
    (60, 0.0017), // sigma_omega_z1
    (65, 0.1),    // dropout_omega_z1
    (70, 0.02),   // sigma_v
    (74, 0.05),   // period_v
];

/// delay_y_e and delay_omega_z1 (Integer), in samples.
const DELAYS: [(u32, i32); 2] = [(33, 3), (63, 2)];

/// An instance with `seed`, initialized at t = 0 with PARAMETERS.
fn started(seed: i32) -> Fmu {
    let fmu = Fmu::new(&api(), &Profile::of::<AuvSensors>().guid, false).unwrap();
    fmu.ok(fmu.setup(0.0, None), "setup").unwrap();
    let (vrs, values): (Vec<u32>, Vec<f64>) = PARAMETERS.iter().copied().unzip();
    fmu.ok(fmu.set_reals(&vrs, &values), "parameters").unwrap();
    let (vrs, values): (Vec<u32>, Vec<i32>) = DELAYS.iter().copied().chain([(SEED, seed)]).unzip();
    fmu.ok(fmu.set_integers(&vrs, &values), "delays, seed").unwrap();
    fmu.ok(fmu.set_reals(&INPUTS, &truth(0)), "inputs").unwrap();
    fmu.ok(fmu.enter(), "enter").unwrap();
    fmu.ok(fmu.exit(), "exit").unwrap();
    fmu
}

/// The true values before step k: a diving, pitching vehicle.
fn truth(k: usize) -> [f64; 5] {
    let t = k as f64 * H;
    [10.0 + 2.0 * t, 2.0 + 0.3 * (3.0 * t).sin(), 0.05 * (2.0 * t).sin(), 0.1 * (2.0 * t).cos(), 30.0]
}

/// Steps `from..to` (setting the true values first), the outputs' bits after each.
fn run(fmu: &Fmu, from: usize, to: usize) -> Vec<[u64; 5]> {
    (from..to)
        .map(|k| {
            fmu.ok(fmu.set_reals(&INPUTS, &truth(k)), "inputs").unwrap();
            fmu.ok(fmu.step(k as f64 * H, H), "fmi2DoStep").unwrap();
            let mut y = [0.0; 5];
            fmu.ok(fmu.get_reals(&OUTPUTS, &mut y), "outputs").unwrap();
            y.map(f64::to_bits)
        })
        .collect()
}

/// Equal runs, or the first step where they differ.
fn same(a: &[[u64; 5]], b: &[[u64; 5]], what: &str) {
    assert_eq!(a.len(), b.len());
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        let values = |r: &[u64; 5]| r.map(f64::from_bits);
        panic!("{what}: step {k} differs: {:?} against {:?}", values(&a[k]), values(&b[k]));
    }
}

#[test]
fn the_same_seed_gives_the_same_bits_and_another_seed_other_bits() {
    let (a, b, c) = (started(7), started(7), started(8));
    let (ra, rb, rc) = (run(&a, 0, 300), run(&b, 0, 300), run(&c, 0, 300));
    same(&ra, &rb, "two instances with seed 7");
    for ch in 0..5 {
        let differ = ra.iter().zip(&rc).filter(|(x, y)| x[ch] != y[ch]).count();
        assert!(differ > 100, "channel {ch}: seeds 7 and 8 differ in only {differ} of 300 steps");
    }
}

#[test]
fn a_restored_state_replays_the_same_noise_bit_for_bit() {
    let fmu = started(3);
    run(&fmu, 0, 57);
    let mut saved = std::ptr::null_mut();
    fmu.ok(fmu.get_state(&mut saved), "fmi2GetFMUstate").unwrap();
    let first = run(&fmu, 57, 257);
    fmu.ok(fmu.set_state(saved), "fmi2SetFMUstate").unwrap();
    let again = run(&fmu, 57, 257);
    same(&first, &again, "rolled back in the same instance");

    // Serialized into a fresh instance (another seed set before: the state's wins).
    let bytes = fmu.serialize(saved).unwrap();
    fmu.free_state(&mut saved);
    let fresh = started(99);
    run(&fresh, 0, 13);
    let mut restored = std::ptr::null_mut();
    assert_eq!(fresh.deserialize(&bytes, &mut restored), ts::OK, "{}", fresh.log.last());
    fresh.ok(fresh.set_state(restored), "fmi2SetFMUstate").unwrap();
    fresh.free_state(&mut restored);
    same(&run(&fresh, 57, 257), &first, "deserialized into a fresh instance");
}
