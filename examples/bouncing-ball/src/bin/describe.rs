//! Writes the FMU's generated files (modelDescription.xml, documentation)
//! into a directory for `packaging`.
fn main() {
    fmi_export::describe::main::<bouncing_ball::BouncingBall>();
}
