//! Hardening: random call sequences through the C API of AuvDepthPlant.
//!
//! Every call is checked against the reference model of `fmi_testing`
//! (the FMI 2.0 co-simulation state machine from its own table, the FMU's
//! variables, ranges and log categories from the modelDescription.xml it
//! ships): one expected status per call (fmi2OK for a legal call with good
//! arguments, fmi2Error with a message naming the function and the
//! variable for a bad one), values read back as set, FMU states that
//! restore bit for bit, corrupted ones rejected, and after each sequence no
//! allocation left. The run prints the share of calls per state (below
//! 10 % in the Error state) and of calls whose outcome the model decides.
//! Cases: 2048 random sequences, 1024 mostly valid ones, 512 state round
//! trips, unless PROPTEST_CASES says otherwise (a failure prints the shrunk
//! sequence; PROPTEST_RNG_SEED reproduces a run; FMI_HARDENING_COUNT_FAILURES
//! counts the failing cases instead of shrinking the first).

use fmi_testing::harness::{self as ts, CountingAlloc, Mix, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)
}

/// The description the FMU ships, and what it cannot say:
/// * the deflection command is clamped to +-delta_max: any value in
///   +-0.5 rad must keep the vehicle flyable for the sequence's few tens of
///   seconds;
/// * the fin servo: any time constant from 0.05 to 0.2 s must work; a rate
///   limit is only admissible with the servo on, which a per-variable range
///   cannot say, so rate limits count as wild values (an error is allowed,
///   and must name the variable);
/// * the currents carry the vehicle: any u_current in +-3 m/s and w_current
///   in +-1 m/s must work (no range limits them: any finite value is admitted);
/// * steps longer than 10,000 s (1e6 internal steps of 10 ms) are refused.
fn profile() -> Profile {
    Profile::shipped::<fmu_plant::AuvDepthPlant>()
        .good("delta_e", -0.5, 0.5)
        .good("tau_delta", 0.05, 0.2)
        .good("delta_rate_max", 0.0, 0.0)
        .good("u_current", -3.0, 3.0)
        .good("w_current", -1.0, 1.0)
        .max_step(1e4)
}

#[test]
fn hardening_random_call_sequences_get_the_statuses_fmi2_allows() {
    ts::random_call_sequences("plant", &api(), &profile(), Mix::All, 2048, 1..=100);
}

/// FMU states taken at a random step, restored in memory and through their
/// bytes into a fresh instance, continue bit for bit; a corrupted copy is
/// rejected.
#[test]
fn hardening_state_round_trips_continue_bit_for_bit() {
    ts::state_round_trips(&api(), &profile(), 512);
}

/// Sequences that mostly stay on the normal path, so they go deep into
/// stepping, FMU states and round trips.
#[test]
fn hardening_long_mostly_valid_sequences() {
    ts::random_call_sequences("plant (mostly valid)", &api(), &profile(), Mix::MostlyValid, 1024, 20..=200);
}
