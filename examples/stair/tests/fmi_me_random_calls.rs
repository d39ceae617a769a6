//! Hardening, Model Exchange with time events: random call sequences
//! through the C API of the ported Stair instantiated as
//! fmi2ModelExchange, checked against the Model Exchange table of
//! `fmi_testing`'s reference model (FMI 2.0.4 section 3.2.3) and the
//! description the FMU ships. A model without continuous states: every
//! array call has nx = 0 (a longer array is refused, naming nx). The
//! driver's master integrates to the nextEventTime that
//! fmi2NewDiscreteStates announces and runs the event iteration there; at
//! counter 10 the model asks to terminate and the master calls
//! fmi2Terminate. The run must see time events.
//! Cases: 512 sequences unless PROPTEST_CASES says otherwise.

use fmi_testing::harness::{CountingAlloc, Profile};
use fmi_testing::me_driver::{random_me_call_sequences, Events};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_model_exchange_random_call_sequences_with_time_events() {
    let api = fmi_testing::fmi2_api!(stair::__fmi2_exports);
    // Steps up to 0.5 s, so that sequences reach the events a second apart.
    // The first time event is at t = 1 whatever the start time (as in the
    // Reference FMU's model.c), so experiments start before it.
    let p = Profile::shipped::<stair::Stair>().me_steps(&[0.05, 0.1, 0.2, 0.5]).me_start_times(&[0.0, 0.0, 0.5, -2.0]);
    assert_eq!(p.me.as_ref().map(|m| (m.nx(), m.ni)), Some((0, 0)));
    random_me_call_sequences("Stair (Model Exchange)", &api, &p, 512, 1..=150, Events::Time);
}
