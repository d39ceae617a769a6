//! The plant's declared ModelStructure dependencies (Outputs, state
//! derivatives and InitialUnknowns) against what it really reads, by perturbation.

use fmi_testing::dependencies::{check, OperatingPoint};
use fmu_plant::AuvDepthPlant;

#[test]
fn declared_dependencies_are_what_the_plant_reads() {
    let points = [
        OperatingPoint::new("defaults", &[]),
        OperatingPoint::new(
            "moving, deflected",
            &[("alpha_0", 0.05), ("theta_0", 0.2), ("omega_z1_0", 0.01), ("y_e_0", 3.0), ("delta_e", 0.1)],
        ),
        OperatingPoint::new("saturated command", &[("delta_e", 1.0), ("theta_0", 0.1)]),
        OperatingPoint::new("fin servo", &[("tau_delta", 0.1), ("delta_e", 0.1), ("theta_0", 0.1)]),
        OperatingPoint::new(
            "rate-limited fin servo",
            &[("tau_delta", 0.1), ("delta_rate_max", 0.5), ("delta_e", 0.1), ("theta_0", 0.1)],
        ),
        OperatingPoint::new("saturated fin servo", &[("tau_delta", 0.1), ("delta_e", 1.0)]),
        OperatingPoint::new("currents", &[("u_current", -2.0), ("w_current", 0.5), ("theta_0", 0.1)]),
        // The weight terms are 0 for the default vehicle: with them, the pitch enters dv/dt and dalpha/dt.
        OperatingPoint::new("weight terms", &[("k14", -0.5), ("k25", 0.3), ("theta_0", 0.1), ("alpha_0", 0.02)]),
    ];
    check::<AuvDepthPlant>(&points).unwrap_or_else(|e| panic!("{e}"));
}
