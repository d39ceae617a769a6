//! Hardening: random call sequences through the FMI 3.0 Co-Simulation C API
//! of AuvSensors, every call checked against the independent FMI 3.0
//! reference of `fmi_testing::fmi3_driver` (Float64 and Int32 access).
//! PROPTEST_CASES changes the number of cases.

use fmi_testing::fmi3_driver::{random_call_sequences3, Events, Fmi3Api, Kind};
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> Fmi3Api {
    fmi_export::fmi3_api!(fmu_sensors::__fmi3_exports)
}

#[test]
fn fmi3_co_simulation_random_call_sequences_get_the_statuses_fmi3_allows() {
    let facts = Profile::shipped_fmi3::<fmu_sensors::AuvSensors>();
    random_call_sequences3("sensors FMI 3.0 CS", &api(), &facts, Kind::CoSimulation, 1024, 1..=120, Events::None);
}
