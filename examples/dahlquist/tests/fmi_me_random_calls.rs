//! Hardening, Model Exchange: random call sequences through the C API of the
//! ported Dahlquist test equation (der(x) = -k x, one state, no events)
//! instantiated as fmi2ModelExchange, checked against the Model Exchange
//! table of `fmi_testing`'s reference model (FMI 2.0.4 section 3.2.3) and
//! the description the FMU ships (see fmu-plant/tests/fmi_me_random_calls.rs
//! for what each call must return). Cases: 256 unless PROPTEST_CASES says otherwise.

use fmi_testing::harness::{CountingAlloc, Profile};
use fmi_testing::me_driver::{random_me_call_sequences, Events};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_model_exchange_random_call_sequences() {
    let api = fmi_testing::fmi2_api!(dahlquist::__fmi2_exports);
    let p = Profile::shipped::<dahlquist::Dahlquist>();
    assert_eq!(p.me.as_ref().map(|m| (m.state_names.clone(), m.ni)), Some((vec!["x".to_string()], 0)));
    random_me_call_sequences("Dahlquist (Model Exchange)", &api, &p, 256, 1..=100, Events::None);
}
