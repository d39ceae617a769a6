//! Hardening: 10,000 instantiate/initialize/step/free cycles of
//! NnDepthController through its C API do not grow memory.
//!
//! The precise check: a counting global allocator (which the FMU's Rust
//! code, linked as an rlib, allocates through too) must show the same number
//! of live blocks and bytes after every batch of 1,000 cycles as after the
//! warm-up. The coarse check: the resident set grows by less than 1 MiB.
//! This binary has a single test, so nothing else allocates meanwhile.
//! FMU_HARDENING_CYCLES changes the number of cycles (sanitize.sh lowers it
//! under valgrind); FMU_HARDENING_SKIP_RSS skips the RSS bound.

use fmi_testing::harness::{self as ts, CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_10000_cycles_leak_nothing_and_do_not_grow_the_rss() {
    let api = fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports);
    let p = Profile::shipped::<fmu_controller::NnDepthController>()
        .good("v", 5.0, 40.0)
        .good("theta", -0.4, 0.4)
        .good("omega_z1", -0.3, 0.3)
        .good("dy_e", -3.0, 3.0)
        .good("y_e", -5.0, 80.0)
        .good("y_cmd", 0.0, 80.0);
    ts::memory_test(&api, &p, 1 << 20);
}
