//! Hardening, Model Exchange: random call sequences through the C API of
//! AuvDepthPlant instantiated as fmi2ModelExchange.
//!
//! Every call is checked against the Model Exchange table of `fmi_testing`'s
//! reference model (FMI 2.0.4 section 3.2.3: Instantiated,
//! InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error) and
//! the description the FMU ships: fmi2OK for a legal call with good
//! arguments, fmi2Error naming the function (and the variable, nx or ni)
//! otherwise. The driver integrates with its own Euler steps (fmi2SetTime,
//! fmi2GetDerivatives, fmi2SetContinuousStates, fmi2CompletedIntegratorStep),
//! sets delta_e in Continuous-Time Mode (allowed) and the fixed parameters
//! (refused), saves and restores FMU states (a co-simulation state must be
//! refused), and checks for leaks after every sequence. The one outcome left
//! to the model's numerics is documented: eq. (1) divides by v, so
//! fmi2GetDerivatives must fail, naming v, exactly where v <= 0.
//! Cases: 1024 sequences unless PROPTEST_CASES says otherwise
//! (FMI_HARDENING_COUNT_FAILURES counts failing cases instead of shrinking).

use fmi_testing::harness::{self as ts, CountingAlloc, Profile};
use fmi_testing::me_driver::{random_me_call_sequences, Events};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

/// As the co-simulation hardening test's profile (tests/fmi_random_calls.rs),
/// plus the documented domain of the derivatives.
fn profile() -> Profile {
    Profile::shipped::<fmu_plant::AuvDepthPlant>()
        .good("delta_e", -0.5, 0.5)
        .good("tau_delta", 0.05, 0.2)
        .good("delta_rate_max", 0.0, 0.0)
        .good("u_current", -3.0, 3.0)
        .good("w_current", -1.0, 1.0)
        .derivatives_need_positive("v")
}

#[test]
fn hardening_model_exchange_random_call_sequences_get_the_statuses_fmi2_allows() {
    let api = fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports);
    random_me_call_sequences("plant (Model Exchange)", &api, &profile(), 1024, 1..=100, Events::None);
}

#[test]
fn hardening_model_exchange_long_sequences() {
    let api = fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports);
    random_me_call_sequences("plant (Model Exchange, long)", &api, &profile(), 128, 100..=300, Events::None);
}

#[test]
fn the_description_lists_seven_states_in_the_order_of_the_derivatives() {
    let p = profile();
    let me = p.me.as_ref().unwrap();
    assert_eq!(me.state_names, ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "servo_position"]);
    assert_eq!((me.nx(), me.ni), (7, 0));
    let _ = ts::OK;
}
