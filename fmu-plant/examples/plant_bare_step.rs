//! Benchmark: the plant's step and output reads without the FMI layer
//! (run by scripts/bench.sh; see bench::bare).
fn main() {
    bench::bare::main::<fmu_plant::AuvDepthPlant>();
}
