//! Hardening: 10,000 instantiate/initialize/step/free cycles of AuvSensors
//! through its C API do not grow memory (a counting global allocator: the
//! same live blocks and bytes after every batch of 1,000 cycles as after the
//! warm-up; the resident set grows by less than 1 MiB). This binary has a
//! single test, so nothing else allocates meanwhile. FMU_HARDENING_CYCLES
//! changes the number of cycles; FMU_HARDENING_SKIP_RSS skips the RSS bound.

use fmi_testing::harness::{self as ts, CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_10000_cycles_leak_nothing_and_do_not_grow_the_rss() {
    let api = fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports);
    let p = Profile::shipped::<fmu_sensors::AuvSensors>()
        .good("delay_y_e", 0.0, 20.0)
        .good("delay_theta", 0.0, 20.0)
        .good("sigma_y_e", 0.0, 1.0)
        .good("period_theta", 1e-3, 0.1);
    ts::memory_test(&api, &p, 1 << 20);
}
