//! Hardening: random call sequences through the FMI 3.0 Co-Simulation C API
//! of NnDepthController, every call checked against the independent FMI 3.0
//! reference of `fmi_testing::fmi3_driver` (see fmu-plant/tests/fmi3_random_calls.rs):
//! Float64, Int32 (hidden), Int64 (the Enumeration structure) and Boolean
//! (known_terms) access included. PROPTEST_CASES changes the number of cases.

use fmi_testing::fmi3_driver::{random_call_sequences3, Events, Fmi3Api, Kind};
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> Fmi3Api {
    fmi_export::fmi3_api!(fmu_controller::__fmi3_exports)
}

#[test]
fn fmi3_co_simulation_random_call_sequences_get_the_statuses_fmi3_allows() {
    let facts = Profile::shipped_fmi3::<fmu_controller::NnDepthController>();
    random_call_sequences3("controller FMI 3.0 CS", &api(), &facts, Kind::CoSimulation, 1024, 1..=120, Events::None);
}
