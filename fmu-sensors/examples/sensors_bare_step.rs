//! Benchmark: the sensors' step and output reads without the FMI layer
//! (see bench::bare; `--set sigma_y_e=0.05 ...` as for the other FMUs).
fn main() {
    bench::bare::main::<fmu_sensors::AuvSensors>();
}
