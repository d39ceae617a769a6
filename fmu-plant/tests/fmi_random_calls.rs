//! Hardening: random call sequences through the C API of AuvDepthPlant.
//!
//! Every returned status is checked against the FMI 2.0 reference model of
//! `fmi_export::test_support` (state machine, bad arguments, FMU states with
//! corrupted bytes), and after each sequence no allocation may be left.
//! Cases: 2048 random sequences, 1024 mostly valid ones, 512 state round
//! trips, unless PROPTEST_CASES says otherwise (a failure prints the shrunk
//! sequence; PROPTEST_RNG_SEED reproduces a run).

use fmi_export::test_support::{self as ts, CountingAlloc, Coverage, Mix, OpWords, Profile};
use fmu_plant::AuvDepthPlant;
use proptest::prelude::*;
use proptest::test_runner::{contextualize_config, Config, TestCaseError, TestError, TestRunner};
use std::sync::Mutex;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> ts::Fmi2Api {
    fmi_export::fmi2_api!(fmu_plant::__fmi2_exports)
}

/// The deflection command is clamped to +-delta_max: any value in +-0.5 rad
/// must keep the vehicle flyable for the sequence's few tens of seconds.
fn profile() -> Profile {
    Profile::of::<AuvDepthPlant>().good("delta_e", -0.5, 0.5)
}

fn config(default_cases: u32) -> Config {
    // Explicit defaults first, then PROPTEST_* from the environment win.
    contextualize_config(Config { cases: default_cases, failure_persistence: None, ..Config::default() })
}

fn ops(len: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Vec<OpWords>> {
    proptest::collection::vec((any::<u16>(), any::<u64>(), any::<u64>(), any::<u64>()), len)
}

fn run(name: &str, mix: Mix, cases: u32, strategy: impl Strategy<Value = Vec<OpWords>>) {
    let (api, p) = (api(), profile());
    assert!(ts::counting_installed());
    ts::warm_up(&api, &p);
    let total = Mutex::new(Coverage::default());
    let mut runner = TestRunner::new(config(cases));
    let result = runner.run(&strategy, |ops| {
        let cov = ts::run_sequence(&api, &p, mix, &ops).map_err(TestCaseError::fail)?;
        total.lock().unwrap().merge(&cov);
        Ok(())
    });
    match result {
        Ok(()) => total.lock().unwrap().assert_meaningful(),
        Err(TestError::Fail(why, ops)) => panic!("{name}: {why}\nminimal failing input ({} ops): {ops:?}", ops.len()),
        Err(e) => panic!("{name}: {e}"),
    }
}

#[test]
fn hardening_random_call_sequences_get_the_statuses_fmi2_allows() {
    run("plant", Mix::All, 2048, ops(1..=100));
}

/// FMU states taken at a random step, restored in memory and through their
/// bytes into a fresh instance, continue bit for bit; a corrupted copy is
/// rejected (512 cases unless PROPTEST_CASES says otherwise).
#[test]
fn hardening_state_round_trips_continue_bit_for_bit() {
    let (api, p) = (api(), profile());
    let steps = profile().good_steps;
    let mut runner = TestRunner::new(config(512));
    let strategy = (any::<usize>(), 1usize..150, any::<usize>(), 0..steps.len(), any::<usize>(), any::<u8>());
    let result = runner.run(&strategy, |(seed, n, k, h, pos, xor)| {
        ts::state_round_trip(&api, &p, seed, n, k % (n + 1), steps[h], (pos, xor)).map_err(TestCaseError::fail)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Sequences that mostly stay on the normal path, so they go deep into
/// stepping, FMU states and round trips.
#[test]
fn hardening_long_mostly_valid_sequences() {
    run("plant (mostly valid)", Mix::MostlyValid, 1024, ops(20..=200));
}
