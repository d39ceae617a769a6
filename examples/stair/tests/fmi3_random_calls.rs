//! Hardening, FMI 3.0 with time events and the model's request to stop:
//! random call sequences through the FMI 3.0 C API of the ported Stair,
//! Model Exchange and Co-Simulation, each call checked against the
//! independent FMI 3.0 reference of `fmi_testing` (`fmi3_reference`) and
//! the FMI 3.0 modelDescription.xml the FMU ships. A model without
//! continuous states (nx = 0: a longer array is refused). In Model Exchange
//! the driver's master integrates to the next event time that
//! fmi3UpdateDiscreteStates announces and runs the event iteration there;
//! at counter 10 the model asks to stop and the master calls fmi3Terminate.
//! In Co-Simulation the time events happen inside fmi3DoStep, and the
//! request to stop ends the step with terminateSimulation and
//! lastSuccessfulTime = 9 s (then only fmi3Terminate, getters and FMU-state
//! calls are legal). The runs must see time events (ME) and requests to
//! stop (CS). Cases: 512 sequences per interface unless PROPTEST_CASES says
//! otherwise.

use fmi_testing::fmi3_driver::{random_call_sequences3, run_sequence3, Events, Fmi3Api, Kind};
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> Fmi3Api {
    fmi_export::fmi3_api!(stair::__fmi3_exports)
}

/// Euler steps up to 0.5 s, so that sequences reach the events a second
/// apart (ME), and communication steps of 0.5 to 5 s, so that they reach
/// t = 9 s (CS). The first time event is at t = 1 whatever the start time
/// (as in the Reference FMU's model.c), so experiments start before it.
fn profile() -> Profile {
    Profile::shipped_fmi3::<stair::Stair>()
        .me_steps(&[0.05, 0.1, 0.2, 0.5])
        .me_start_times(&[0.0, 0.0, 0.5, -2.0])
        .good_steps(&[0.5, 1.0, 2.0, 5.0])
}

#[test]
fn fmi3_model_exchange_random_call_sequences_with_time_events() {
    let p = profile();
    assert_eq!((p.nx(), p.ni()), (0, 0));
    random_call_sequences3("Stair FMI 3.0 ME", &api(), &p, Kind::ModelExchange, 512, 1..=150, Events::Time);
}

#[test]
fn fmi3_co_simulation_random_call_sequences_with_the_request_to_stop() {
    random_call_sequences3(
        "Stair FMI 3.0 CS",
        &api(),
        &profile(),
        Kind::CoSimulation,
        512,
        1..=150,
        Events::Termination,
    );
}

/// Found by CI (a random draw): after fmi3ExitInitializationMode the master
/// set the time from 0.55 to 1.05 in Event Mode before the event iteration
/// had announced the first time event (t = 1), then read a next event time
/// before its time. A master that has not yet learned the next time event
/// does not move time forward; this sequence must pass.
#[test]
fn fmi3_model_exchange_set_time_before_the_first_event_iteration() {
    let ops = [
        (200, 18504759534948658, 0, 0),
        (0, 961952116908736519, 4407691675261843967, 0),
        (0, 0, 1504134818058484513, 0),
        (0, 69934550644813348, 3574567022276909436, 0),
        (0, 114986650409956021, 0, 12407052583559420190),
        (500, 0, 7121632349407707617, 0),
        (0, 4399265792244811776, 4133327317734216467, 495309134965389649),
        (100, 6578882469236683389, 14553088510194830639, 4468124393664938153),
        (0, 0, 16524168988884807, 0),
        (0, 1025828034135850333, 14370622424334747098, 471841702926626425),
    ];
    let logging = ops[0].1 % 2 == 0;
    if let Err(e) = run_sequence3(&api(), &profile(), Kind::ModelExchange, logging, &ops) {
        panic!("{e}");
    }
}
