//! Hardening: deterministic sweeps over the C API of AuvDepthPlant.
//!
//! * every settable variable at every admissible extreme value (finite, in
//!   range): no fmi2Fatal, and the FMU can always restore its own
//!   serialized state;
//! * every byte of the settable variables' and the model's parts of a
//!   serialized state changed, the checksum recomputed: rejected with
//!   fmi2Error, or accepted and then never fatal.
//!
//! Each reports every violation it finds, not only the first.

use fmi_testing::harness::{self as ts, Profile};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)
}

#[test]
fn hardening_extreme_admissible_values_never_fatal_and_states_restorable() {
    ts::assert_no_violations(
        "AuvDepthPlant",
        ts::extreme_values_sweep(&api(), &Profile::shipped::<fmu_plant::AuvDepthPlant>()),
    );
}

#[test]
fn hardening_edited_state_bytes_are_rejected_or_harmless() {
    ts::assert_no_violations(
        "AuvDepthPlant",
        ts::corrupted_state_sweep(
            &api(),
            &Profile::shipped::<fmu_plant::AuvDepthPlant>(),
            50,
            &[0x01, 0x10, 0x40, 0x80, 0xff],
        ),
    );
}
