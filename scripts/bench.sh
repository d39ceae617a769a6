#!/usr/bin/env bash
# Benchmarks: prints, for this machine, the cost of each FMU's fmi2DoStep +
# fmi2GetReal(outputs) through the C API (native harness) beside the same
# computation called directly in Rust, as wall time and as instruction counts
# (valgrind callgrind: deterministic on a noisy shared machine), memory per
# instance with 10,000 plant instances alive, and the closed loop through the
# Python master (python -m auv_fmu bench-cosim).
# Usage: bash scripts/bench.sh            (results also in out/bench.txt)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
mkdir -p out

if ! command -v valgrind >/dev/null 2>&1; then
    echo "bench: installing valgrind (for instruction counts)"
    apt-get update -q && apt-get install -y -q valgrind
fi
bash scripts/venv.sh >/dev/null
cargo run --release -q -p packaging >/dev/null
cargo build --release -q -p bench --bin fmi-harness
cargo build --release -q -p fmu-plant -p fmu-controller --examples

harness=target/release/fmi-harness
declare -A bare=([fmu-plant]=target/release/examples/plant_bare_step [fmu-controller]=target/release/examples/controller_bare_step)

# Instructions per step: difference of two runs, so start-up cancels out.
instructions() {
    local n1=200 n2=1200 a b
    a=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" --steps $n1 --mode count 2>&1 | grep -oP "Collected : \K[0-9]+")
    b=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" --steps $n2 --mode count 2>&1 | grep -oP "Collected : \K[0-9]+")
    echo $(( (b - a) / (n2 - n1) ))
}
ns() { "$@" --steps 20000 --mode time | grep -oP "ns_per_step \K[0-9.]+"; }

{
echo "# Benchmarks on $(uname -m), $(nproc) cores, $(date -u +%Y-%m-%d)"
echo
echo "## fmi2DoStep + fmi2GetReal(all outputs), per communication step"
echo
echo "| FMU | h | FMI ns | bare ns | FMI instructions | bare instructions | FMI / bare |"
echo "|---|---|---|---|---|---|---|"
for fmu in fmu-plant fmu-controller; do
    for h in 0.001 0.01 0.1; do
        fi=$(instructions $harness --fmu-dir target/fmu/staging/$fmu --h $h)
        bi=$(instructions ${bare[$fmu]} --h $h)
        ft=$(ns $harness --fmu-dir target/fmu/staging/$fmu --h $h)
        bt=$(ns ${bare[$fmu]} --h $h)
        ratio=$(python3 -c "print(f'{$fi / $bi:.3f}')")
        echo "| $fmu | $h s | $ft | $bt | $fi | $bi | $ratio |"
    done
done
echo
echo "## Memory"
echo
for fmu in fmu-plant fmu-controller; do
    echo "- $fmu: $($harness --fmu-dir target/fmu/staging/$fmu --mode memory --instances 10000)"
done
echo
echo "## Closed loop through the master (auv_fmu.master.closed_loop: fmpy FMU2Slave instances, Gauss-Seidel, 60 s)"
echo
native=""
for h in 0.001 0.01 0.05; do
    p=$(ns $harness --fmu-dir target/fmu/staging/fmu-plant --h $h)
    c=$(ns $harness --fmu-dir target/fmu/staging/fmu-controller --h $h)
    native="$native $h=$(python3 -c "print($p + $c)")"
done
.venv/bin/python -m auv_fmu bench-cosim $native
} | tee out/bench.txt
