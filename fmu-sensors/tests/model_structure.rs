//! The declared ModelStructure dependencies against what the FMU really
//! reads, by perturbation: no output depends on an input at communication
//! points (the inputs are sampled at the next step), and in Initialization
//! Mode each measurement depends on its true value, bias, resolution, noise
//! and the seed (sample 0), not on the delay, period or dropout.

use fmi_testing::dependencies::{check, OperatingPoint};
use fmu_sensors::AuvSensors;

#[test]
fn declared_dependencies_are_what_the_sensors_read() {
    // True values off every grid; noise (so that sigma, bias and the seed show), then a
    // coarse quantization alone (so that the resolution shows; the probe changes it by 1e-3,
    // which noise quantized finely could hide); delay, dropout and a period off the step grid.
    let truth = [("y_e", 3.3), ("dy_e", 0.77), ("theta", 0.123), ("omega_z1", -0.031), ("v", 29.3)];
    let each = |prefix: &str, x: f64| -> Vec<(&'static str, f64)> {
        fmu_sensors::CHANNELS.iter().map(|c| (&*format!("{prefix}_{c}").leak(), x)).collect()
    };
    let noisy = [&truth[..], &each("sigma", 0.05)].concat();
    let quantized = [&truth[..], &each("resolution", 0.0137)].concat();
    let delayed = [&noisy[..], &[("delay_y_e", 2.0), ("dropout_theta", 0.5), ("period_v", 0.03)]].concat();
    let points = [
        OperatingPoint::new("noisy", &noisy),
        OperatingPoint::new("quantized", &quantized),
        OperatingPoint::new("noisy, delayed, dropouts", &delayed),
        OperatingPoint { steps: 0, ..OperatingPoint::new("just initialized", &noisy) },
    ];
    check::<AuvSensors>(&points).unwrap_or_else(|e| panic!("{e}"));
}
