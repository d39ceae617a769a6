//! The controller's declared ModelStructure dependencies (Outputs and
//! InitialUnknowns) against what it really reads, by perturbation. The points
//! cover each regime in which a dependency shows: the raw step (tau_ref = 0,
//! where the command enters e directly), known_terms (where Y_hat and so
//! delta_e depend on the surface at initialization) and a moving vehicle.

use fmi_testing::dependencies::{check, OperatingPoint};
use fmu_controller::NnDepthController;

const MOVING: &[(&str, f64)] = &[("y_e", 3.0), ("dy_e", 1.5), ("theta", 0.1), ("omega_z1", 0.02), ("v", 29.0)];

#[test]
fn declared_dependencies_are_what_the_controller_reads() {
    let with = |extra: &[(&'static str, f64)]| [MOVING, extra].concat();
    let points = [
        OperatingPoint::new("defaults", &[]),
        OperatingPoint::new("moving", MOVING),
        OperatingPoint::new("moving, raw step", &with(&[("tau_ref", 0.0)])),
        OperatingPoint::new("moving, known terms", &with(&[("known_terms", 1.0)])),
        OperatingPoint::new("moving, known terms, raw step", &with(&[("known_terms", 1.0), ("tau_ref", 0.0)])),
        // Near the command and slow, so that delta_e is not saturated.
        OperatingPoint::new(
            "near the command, known terms",
            &with(&[("known_terms", 1.0), ("y_cmd", 3.5), ("dy_e", 0.1)]),
        ),
        OperatingPoint {
            steps: 30,
            ..OperatingPoint::new("near the command", &with(&[("y_cmd", 3.5), ("dy_e", 0.1)]))
        },
    ];
    check::<NnDepthController>(&points).unwrap_or_else(|e| panic!("{e}"));
}
