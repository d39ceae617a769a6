//! The controller's declared ModelStructure dependencies (Outputs and
//! InitialUnknowns) against what it really reads, by perturbation. The
//! declarations hold for both structures (structure is a parameter), so the
//! points cover each regime of each in which a dependency shows: the raw step
//! (tau_ref = 0, where the command enters e directly), known_terms (where Y_hat
//! and so delta_e depend on the surface at initialization), no command filter
//! (tau_f = 0), a moving vehicle, and unsaturated commands.

use fmi_testing::dependencies::{check, OperatingPoint};
use fmu_controller::NnDepthController;

const MOVING: &[(&str, f64)] = &[("y_e", 3.0), ("dy_e", 1.5), ("theta", 0.1), ("omega_z1", 0.02), ("v", 29.0)];
const DEPTH: (&str, f64) = ("structure", 2.0);
/// The cascade on the raw sensors.
const RAW: (&str, f64) = ("estimator", 0.0);

#[test]
fn declared_dependencies_are_what_the_controller_reads() {
    let with = |extra: &[(&'static str, f64)]| [MOVING, extra].concat();
    let points = [
        // The depth-channel law (structure = 2).
        OperatingPoint::new("depth, defaults", &[DEPTH]),
        OperatingPoint::new("depth, moving", &with(&[DEPTH])),
        OperatingPoint::new("depth, moving, raw step", &with(&[DEPTH, ("tau_ref", 0.0)])),
        OperatingPoint::new("depth, moving, known terms", &with(&[DEPTH, ("known_terms", 1.0)])),
        OperatingPoint::new(
            "depth, moving, known terms, raw step",
            &with(&[DEPTH, ("known_terms", 1.0), ("tau_ref", 0.0)]),
        ),
        // Near the command and slow, so that delta_e is not saturated.
        OperatingPoint::new(
            "depth, near the command, known terms",
            &with(&[DEPTH, ("known_terms", 1.0), ("y_cmd", 3.5), ("dy_e", 0.1)]),
        ),
        OperatingPoint {
            steps: 30,
            ..OperatingPoint::new("depth, near the command", &with(&[DEPTH, ("y_cmd", 3.5), ("dy_e", 0.1)]))
        },
        // The pitch cascade (the default) on the raw sensors (estimator = false),
        // where the inputs reach the outputs directly.
        OperatingPoint::new("cascade, defaults", &[RAW]),
        OperatingPoint::new("cascade, moving", &with(&[RAW])),
        OperatingPoint::new("cascade, moving, raw step", &with(&[RAW, ("tau_ref", 0.0)])),
        OperatingPoint::new("cascade, moving, no command filter", &with(&[RAW, ("tau_f", 0.0)])),
        OperatingPoint::new(
            "cascade, moving, raw step, no command filter",
            &with(&[RAW, ("tau_ref", 0.0), ("tau_f", 0.0)]),
        ),
        OperatingPoint::new("cascade, near the command", &with(&[RAW, ("y_cmd", 3.5), ("dy_e", 0.1)])),
        OperatingPoint::new(
            "cascade, near the command, raw step",
            &with(&[RAW, ("y_cmd", 3.2), ("dy_e", 0.1), ("tau_ref", 0.0)]),
        ),
        OperatingPoint::new(
            "cascade, near the command, raw step, no command filter",
            &with(&[RAW, ("y_cmd", 3.2), ("dy_e", 0.1), ("tau_ref", 0.0), ("tau_f", 0.0)]),
        ),
        OperatingPoint {
            steps: 0,
            ..OperatingPoint::new(
                "cascade, near the command, just initialized",
                &with(&[RAW, ("y_cmd", 3.2), ("dy_e", 0.1)]),
            )
        },
        // The estimator on (the default): the estimates are states, so fewer
        // inputs show; what shows must be declared.
        OperatingPoint::new("cascade, estimator, moving", MOVING),
        OperatingPoint::new("cascade, estimator, near the command", &with(&[("y_cmd", 3.5), ("dy_e", 0.1)])),
    ];
    check::<NnDepthController>(&points).unwrap_or_else(|e| panic!("{e}"));
}
