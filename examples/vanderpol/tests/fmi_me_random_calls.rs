//! Hardening, Model Exchange: random call sequences through the C API of the
//! ported Van der Pol oscillator (two states, no events) instantiated as
//! fmi2ModelExchange, checked against the Model Exchange table of
//! `fmi_testing`'s reference model (FMI 2.0.4 section 3.2.3) and the
//! description the FMU ships (see fmu-plant/tests/fmi_me_random_calls.rs
//! for what each call must return). Cases: 256 unless PROPTEST_CASES says otherwise.

use fmi_testing::harness::{CountingAlloc, Profile};
use fmi_testing::me_driver::{random_me_call_sequences, Events};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_model_exchange_random_call_sequences() {
    let api = fmi_testing::fmi2_api!(vanderpol::__fmi2_exports);
    let p = Profile::shipped::<vanderpol::VanDerPol>();
    let states = p.me.as_ref().map(|m| m.state_names.clone());
    assert_eq!(states, Some(vec!["x0".to_string(), "x1".to_string()]));
    random_me_call_sequences("VanDerPol (Model Exchange)", &api, &p, 256, 1..=100, Events::None);
}
