//! Hardening, Model Exchange: 10,000 instantiate (fmi2ModelExchange) /
//! initialize / event iteration / integrate / terminate / free cycles of
//! Stair through its C API (`fmi_testing::me_driver::me_lifecycle`,
//! every status checked) leak nothing: the live allocations of a counting
//! allocator are back at their value after the warm-up after every batch of
//! 1,000 cycles, and the RSS grows by less than 1 MiB. This binary has a
//! single test, so nothing else allocates meanwhile. FMU_HARDENING_CYCLES
//! changes the number of cycles; FMU_HARDENING_SKIP_RSS skips the RSS bound.

use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_10000_model_exchange_cycles_leak_nothing_and_do_not_grow_the_rss() {
    let api = fmi_testing::fmi2_api!(stair::__fmi2_exports);
    // Experiments start at 0: the cycle's 0.2 s end before the first time event at 1 s.
    let p = Profile::shipped::<stair::Stair>();
    fmi_testing::harness::memory_test_of(&api, &p, 1 << 20, fmi_testing::me_driver::me_lifecycle);
}
