//! Hardening: random call sequences through the C API of NnDepthController.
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
    fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports)
}

/// The description the FMU ships, and what it cannot say: sensor values of
/// a vehicle in normal operation, for which the law and its adaptation must
/// stay finite over the sequence's few tens of seconds; steps longer than
/// 10,000 s (1e6 adaptation substeps of 10 ms) are refused.
fn profile() -> Profile {
    Profile::shipped::<fmu_controller::NnDepthController>()
        .good("y_e", -5.0, 80.0)
        .good("dy_e", -3.0, 3.0)
        .good("theta", -0.4, 0.4)
        .good("omega_z1", -0.3, 0.3)
        .good("v", 5.0, 40.0)
        .good("y_cmd", 0.0, 80.0)
        .max_step(1e4)
}

#[test]
fn hardening_random_call_sequences_get_the_statuses_fmi2_allows() {
    ts::random_call_sequences("controller", &api(), &profile(), Mix::All, 2048, 1..=100);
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
    ts::random_call_sequences("controller (mostly valid)", &api(), &profile(), Mix::MostlyValid, 1024, 20..=200);
}

/// Found by CI (a random draw): k_max set to 0 in Instantiated, a state
/// taken there, its state byte changed to one after initialization and the
/// checksum fixed. The controller refuses it (k_hat = 0.0127 outside
/// [0, 0], which the projection (18) never leaves after initialization);
/// the reference model must allow a refusal of a state the model was not in.
#[test]
fn hardening_a_state_byte_changed_to_after_initialization_may_be_refused() {
    let ops = [
        (65087, 2385302755250916998, 0, 10457488343996005317),
        (22630, 97777490, 0, 0),
        (33975, 0, 3225498071667726116, 0),
        (24889, 379189712469231437, 7802407808594320808, 15711783795556524264),
    ];
    if let Err(e) = ts::run_sequence(&api(), &profile(), Mix::All, &ops) {
        panic!("{e}");
    }
}
