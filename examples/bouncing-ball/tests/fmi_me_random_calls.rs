//! Hardening, Model Exchange with state events: random call sequences
//! through the C API of the ported BouncingBall instantiated as
//! fmi2ModelExchange, checked against the Model Exchange table of
//! `fmi_testing`'s reference model (FMI 2.0.4 section 3.2.3) and the
//! description the FMU ships. The driver's Euler master detects the bounce
//! as a sign change of the event indicator and runs the event iteration
//! (fmi2EnterEventMode, fmi2NewDiscreteStates until no new discrete states
//! are needed, fmi2EnterContinuousTimeMode, the changed states read back);
//! sets e in Event Mode (tunable: allowed) and e or g in Continuous-Time
//! Mode (refused: only continuous inputs may change there, footnote 5 of
//! the table); restores FMU states taken in any mode. The run must see
//! events (more than one per sequence on average).
//! Cases: 512 sequences unless PROPTEST_CASES says otherwise.

use fmi_testing::harness::{CountingAlloc, Profile};
use fmi_testing::me_driver::{random_me_call_sequences, Events};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

/// Start heights from 1 cm to 0.2 m (set before initialization) and Euler
/// steps up to 50 ms, so that most sequences reach the floor.
fn profile() -> Profile {
    Profile::shipped::<bouncing_ball::BouncingBall>().good("h", 0.01, 0.2).me_steps(&[5e-3, 0.01, 0.02, 0.05])
}

#[test]
fn hardening_model_exchange_random_call_sequences_with_state_events() {
    let api = fmi_testing::fmi2_api!(bouncing_ball::__fmi2_exports);
    random_me_call_sequences("BouncingBall (Model Exchange)", &api, &profile(), 512, 1..=150, Events::State);
}

#[test]
fn the_description_lists_h_and_v_and_one_event_indicator() {
    let p = profile();
    let me = p.me.as_ref().unwrap();
    assert_eq!((me.state_names.clone(), me.ni), (vec!["h".to_string(), "v".to_string()], 1));
}
