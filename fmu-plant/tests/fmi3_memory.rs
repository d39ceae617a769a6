//! Hardening: 10,000 FMI 3.0 co-simulation lifecycles of AuvDepthPlant
//! (instantiate, initialize, 20 steps, an FMU state taken, serialized,
//! deserialized and restored, terminate, reset, free) leak nothing: the
//! counting allocator shows the same live blocks after every batch of 1,000
//! cycles as after the warm-up, and the resident set grows by less than 1 MiB.
//! One test in this binary, so nothing else allocates meanwhile.
//! FMU_HARDENING_CYCLES changes the number of cycles (sanitize.sh lowers it
//! under valgrind); FMU_HARDENING_SKIP_RSS skips the RSS bound.

use fmi_testing::fmi3_driver::memory_test3;
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn fmi3_10000_cycles_leak_nothing_and_do_not_grow_the_rss() {
    let api = fmi_export::fmi3_api!(fmu_plant::__fmi3_exports);
    let facts = Profile::shipped_fmi3::<fmu_plant::AuvDepthPlant>().good("delta_e", -0.5, 0.5);
    memory_test3(&api, &facts, 1 << 20);
}
