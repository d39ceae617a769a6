//! Hardening, FMI 3.0 with state events: random call sequences through the
//! FMI 3.0 C API of the ported BouncingBall, Model Exchange and
//! Co-Simulation, each call checked against the independent FMI 3.0
//! reference of `fmi_testing` (`fmi3_reference`: the standard's state
//! machines; variables, ranges and states from the FMI 3.0
//! modelDescription.xml the FMU ships). In Model Exchange the driver's Euler
//! master detects the bounce as a sign change of the event indicator and
//! runs the event iteration (fmi3EnterEventMode, fmi3UpdateDiscreteStates
//! until no discrete state needs an update, fmi3EnterContinuousTimeMode, the
//! changed states read back); the run must see state events (more than one
//! per four sequences). In Co-Simulation the bounces happen inside
//! fmi3DoStep. Cases: 512 sequences per interface unless PROPTEST_CASES
//! says otherwise.

use fmi_testing::fmi3_driver::{random_call_sequences3, Events, Fmi3Api, Kind};
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> Fmi3Api {
    fmi_export::fmi3_api!(bouncing_ball::__fmi3_exports)
}

/// Start heights from 1 cm to 0.2 m (set before initialization) and Euler
/// steps up to 50 ms, so that most sequences reach the floor (as the FMI 2.0
/// Model Exchange test).
fn profile() -> Profile {
    Profile::shipped_fmi3::<bouncing_ball::BouncingBall>().good("h", 0.01, 0.2).me_steps(&[5e-3, 0.01, 0.02, 0.05])
}

#[test]
fn fmi3_model_exchange_random_call_sequences_with_state_events() {
    random_call_sequences3(
        "BouncingBall FMI 3.0 ME",
        &api(),
        &profile(),
        Kind::ModelExchange,
        512,
        1..=150,
        Events::State,
    );
}

#[test]
fn fmi3_co_simulation_random_call_sequences() {
    random_call_sequences3(
        "BouncingBall FMI 3.0 CS",
        &api(),
        &profile(),
        Kind::CoSimulation,
        512,
        1..=150,
        Events::None,
    );
}

#[test]
fn the_fmi3_description_lists_h_and_v_and_one_event_indicator() {
    let p = profile();
    let me = p.me.as_ref().unwrap();
    assert_eq!((me.state_names.clone(), p.ni()), (vec!["h".to_string(), "v".to_string()], 1));
}
