//! Hardening: random call sequences through the FMI 2.0 C API of AuvSensors,
//! every call checked against the reference model of `fmi_testing` (see
//! fmu-controller/tests/fmi_random_calls.rs for what each call must return):
//! statuses, values read back as set, FMU states that restore bit for bit
//! (the generators' positions, delay lines and held outputs included),
//! corrupted ones rejected, no allocation left. Cases: 2048 random
//! sequences, 1024 mostly valid ones, 512 state round trips, unless
//! PROPTEST_CASES says otherwise.

use fmi_testing::harness::{self as ts, CountingAlloc, Mix, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports)
}

/// What the description cannot say: ordinary sensor settings (a period of at
/// least 1 ms, so that a step of at most 1 s takes a few hundred samples,
/// delays up to 50 samples) and true values of a vehicle in normal operation.
pub fn profile() -> Profile {
    let mut p = Profile::shipped::<fmu_sensors::AuvSensors>();
    for (name, lo, hi) in
        [("y_e", -5.0, 100.0), ("dy_e", -3.0, 3.0), ("theta", -0.5, 0.5), ("omega_z1", -0.5, 0.5), ("v", 0.0, 40.0)]
    {
        p = p
            .good(name, lo, hi)
            .good(&format!("sigma_{name}"), 0.0, 1.0)
            .good(&format!("bias_{name}"), -1.0, 1.0)
            .good(&format!("resolution_{name}"), 0.0, 0.1)
            .good(&format!("delay_{name}"), 0.0, 50.0)
            .good(&format!("period_{name}"), 1e-3, 1.0)
            .good(&format!("dropout_{name}"), 0.0, 1.0);
    }
    p
}

#[test]
fn hardening_random_call_sequences_get_the_statuses_fmi2_allows() {
    ts::random_call_sequences("sensors", &api(), &profile(), Mix::All, 2048, 1..=100);
}

/// FMU states taken at a random step, restored in memory and through their
/// bytes into a fresh instance, continue bit for bit; a corrupted copy is rejected.
#[test]
fn hardening_state_round_trips_continue_bit_for_bit() {
    ts::state_round_trips(&api(), &profile(), 512);
}

#[test]
fn hardening_long_mostly_valid_sequences() {
    ts::random_call_sequences("sensors (mostly valid)", &api(), &profile(), Mix::MostlyValid, 1024, 20..=200);
}
