//! Hardening: deterministic sweeps over the C API of AuvSensors: every
//! settable variable at every admissible extreme value (no fmi2Fatal, the FMU
//! restores its own serialized state), and every byte of a serialized state
//! changed (rejected with fmi2Error, or accepted and then never fatal).

use fmi_testing::harness::{self as ts, Profile};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports)
}

#[test]
fn hardening_extreme_admissible_values_never_fatal_and_states_restorable() {
    ts::assert_no_violations(
        "AuvSensors",
        ts::extreme_values_sweep(&api(), &Profile::shipped::<fmu_sensors::AuvSensors>()),
    );
}

#[test]
fn hardening_edited_state_bytes_are_rejected_or_harmless() {
    ts::assert_no_violations(
        "AuvSensors",
        ts::corrupted_state_sweep(
            &api(),
            &Profile::shipped::<fmu_sensors::AuvSensors>(),
            50,
            &[0x01, 0x10, 0x40, 0x80, 0xff],
        ),
    );
}
