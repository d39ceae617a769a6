//! Hardening: random call sequences through the FMI 3.0 C API of
//! AuvDepthPlant, Co-Simulation and Model Exchange, every call checked
//! against the independent FMI 3.0 reference of `fmi_testing::fmi3_driver`
//! (states and allowed calls from the FMI 3.0 standard; variables, ranges,
//! start values, continuous states and log categories from the FMI 3.0
//! modelDescription.xml the FMU ships): exactly fmi3OK for a legal call with
//! good arguments, fmi3Error with a message naming the function (and the
//! variable) for a bad one, values and continuous states read back as set,
//! FMU states that restore the reference's state, corrupted serialized
//! states refused, no allocation left after a sequence. The run prints the
//! share of calls per state. PROPTEST_CASES changes the number of cases;
//! FMI_HARDENING_COUNT_FAILURES counts failing cases instead of shrinking.

use fmi_testing::fmi3_driver::{random_call_sequences3, Events, Fmi3Api, Kind};
use fmi_testing::harness::{CountingAlloc, Profile};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn api() -> Fmi3Api {
    fmi_export::fmi3_api!(fmu_plant::__fmi3_exports)
}

/// What the description cannot say (as for the FMI 2.0 hardening test):
/// any deflection command in +-0.5 rad keeps the vehicle flyable; a fin
/// servo time constant must be 0 (no servo) or at least 0.01 s, so the good
/// range is 0.05 to 0.2 s; a rate limit needs the servo, so it stays 0;
/// steps longer than 10,000 s are refused.
fn facts() -> Profile {
    Profile::shipped_fmi3::<fmu_plant::AuvDepthPlant>()
        .good("delta_e", -0.5, 0.5)
        .good("tau_delta", 0.05, 0.2)
        .good("delta_rate_max", 0.0, 0.0)
        .good("u_current", -3.0, 3.0)
        .good("w_current", -1.0, 1.0)
        .max_step(1e4)
}

#[test]
fn fmi3_co_simulation_random_call_sequences_get_the_statuses_fmi3_allows() {
    random_call_sequences3("plant FMI 3.0 CS", &api(), &facts(), Kind::CoSimulation, 1024, 1..=120, Events::None);
}

#[test]
fn fmi3_model_exchange_random_call_sequences_get_the_statuses_fmi3_allows() {
    random_call_sequences3("plant FMI 3.0 ME", &api(), &facts(), Kind::ModelExchange, 1024, 1..=120, Events::None);
}

/// The driver reads the FMI 3.0 description as it is: seven continuous
/// states in the order of `<ContinuousStateDerivative>`, no event
/// indicators, the six log categories, both interfaces without Event Mode.
#[test]
fn the_driver_reads_the_shipped_fmi3_description() {
    let f = facts();
    let name = |vr: u32| f.var(vr).map(|v| v.name.as_str()).unwrap_or("?");
    let me = f.me.as_ref().unwrap();
    let states: Vec<&str> = me.state_vrs.iter().map(|vr| name(*vr)).collect();
    assert_eq!(states, ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "servo_position"]);
    assert_eq!(me.state_names, states);
    assert_eq!(f.ni(), 0);
    assert_eq!(f.categories.len(), 6);
    let cs = f.caps.as_ref().unwrap();
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state && !cs.has_event_mode);
    assert!(me.caps.can_get_and_set_fmu_state && me.caps.can_serialize_fmu_state);
    let v_0 = f.vars.iter().find(|v| v.name == "v_0").unwrap();
    assert_eq!((v_0.start, v_0.min), (30.0, Some(5e-324)));
    assert!(f.unknown_vrs.iter().all(|vr| f.var(*vr).is_none()) && f.unknown_vrs.contains(&u32::MAX));
}
