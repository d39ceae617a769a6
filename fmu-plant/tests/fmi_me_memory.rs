//! Hardening, Model Exchange: 10,000 instantiate (fmi2ModelExchange) /
//! initialize / event iteration / integrate / terminate / free cycles of
//! AuvDepthPlant through its C API do not grow memory (the cycle:
//! `fmi_testing::me_driver::me_lifecycle`, every status checked). As
//! tests/fmi_memory.rs: the live allocations of a counting allocator are
//! back at their value after the warm-up after every batch of 1,000 cycles,
//! and the RSS grows by less than 1 MiB. FMU_HARDENING_CYCLES changes the
//! number of cycles; FMU_HARDENING_SKIP_RSS skips the RSS bound.

use fmi_testing::harness::{self as ts, CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn hardening_10000_model_exchange_cycles_leak_nothing_and_do_not_grow_the_rss() {
    let api = fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports);
    let p = Profile::shipped::<fmu_plant::AuvDepthPlant>()
        .good("delta_e", -0.5, 0.5)
        .good("tau_delta", 0.05, 0.2)
        .good("delta_rate_max", 0.0, 0.0)
        .good("u_current", -3.0, 3.0)
        .good("w_current", -1.0, 1.0)
        .derivatives_need_positive("v");
    ts::memory_test_of(&api, &p, 1 << 20, fmi_testing::me_driver::me_lifecycle);
}
