//! Writes the FMU's generated files (modelDescription.xml, documentation,
//! parameter sets) into a directory for `packaging`.
fn main() {
    fmi_export::describe::main::<fmu_sensors::AuvSensors>();
}
