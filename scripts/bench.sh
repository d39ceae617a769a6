#!/usr/bin/env bash
# Benchmarks: prints, for this machine, the cost of each FMU's fmi2DoStep +
# fmi2GetReal(outputs) through the C API (native harness) beside the same
# computation called directly in Rust, as wall time and as instruction counts
# (valgrind callgrind: deterministic on a noisy shared machine), memory per
# instance with 10,000 instances alive, and the closed loop through the
# Python master (python -m auv_fmu bench-cosim).
#
# Cases: the plant with the fin servo off (default) and on (fin-servo.json:
# tau_delta = 0.1 s, delta_rate_max = 30 deg/s); the controller's pitch cascade
# (structure = 1, the default) and the paper's depth law (structure = 2). The
# harness sets them with fmi2SetReal/fmi2SetInteger before initialization, the
# bare-Rust examples through the model's variable table (same `--set` option).
#
# The harness loads the binary that ships: each target/fmu/<id>.fmu is
# unpacked into out/bench-fmu/<id> and its binaries/linux64/<id>.so is loaded
# (the header says which build that is and which glibc it needs). The "host
# build" column is the same model built by plain `cargo build --release`
# (target/release/lib*.so) through the same harness: the cost of the
# glibc-2.17 (cargo-zigbuild) build is the difference.
#
# Also: a master's closed-loop call pattern (set the inputs, in one
# fmi2SetReal or one call per input, fmi2DoStep, get the one output the other
# FMU needs), a Gauss-Seidel master's order (set, get, fmi2DoStep) against
# fmi2DoStep + get alone, the plant's Model Exchange fmi2GetDerivatives, and the ported
# Reference models (target/fmu/{Dahlquist,VanDerPol,BouncingBall,Stair}.fmu)
# side by side with the C Reference FMUs of $REFERENCE_FMUS (default
# ../shared/reference-fmus/fmi2 beside the repository; skipped if missing).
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
cargo build --release -q -p bench --bin fmi-harness --bin fmi3-vs-fmi2
# The bare examples, and the host-toolchain libraries beside the shipped ones.
cargo build --release -q -p fmu-plant -p fmu-controller --lib --examples

harness=target/release/fmi-harness
reference_fmus=${REFERENCE_FMUS:-$ROOT/../shared/reference-fmus/fmi2}
ported=(Dahlquist VanDerPol BouncingBall Stair)
declare -A id=([fmu-plant]=AuvDepthPlant [fmu-controller]=NnDepthController)
declare -A bare=([fmu-plant]=target/release/examples/plant_bare_step
                 [fmu-controller]=target/release/examples/controller_bare_step)
declare -A host=([fmu-plant]=target/release/libfmu_plant.so [fmu-controller]=target/release/libfmu_controller.so)
declare -A zig=([fmu-plant]=target/x86_64-unknown-linux-gnu/release/libfmu_plant.so
                [fmu-controller]=target/x86_64-unknown-linux-gnu/release/libfmu_controller.so)

# The benchmarked cases: label | crate | parameters set before initialization.
cases=(
    "AuvDepthPlant, servo off|fmu-plant|"
    "AuvDepthPlant, servo on|fmu-plant|--set tau_delta=0.1 --set delta_rate_max=0.5235987755982988"
    "NnDepthController, cascade|fmu-controller|--set structure=1"
    "NnDepthController, depth law|fmu-controller|--set structure=2"
)

# Unpack the FMUs that ship.
for c in fmu-plant fmu-controller; do
    rm -rf "out/bench-fmu/${id[$c]}"
    .venv/bin/python -m zipfile -e "target/fmu/${id[$c]}.fmu" "out/bench-fmu/${id[$c]}"
done

# The ported Reference models, and the C Reference FMUs if present.
for m in "${ported[@]}"; do
    rm -rf "out/bench-fmu/$m" "out/bench-fmu/reference/$m"
    .venv/bin/python -m zipfile -e "target/fmu/$m.fmu" "out/bench-fmu/$m"
    if [ -f "$reference_fmus/$m.fmu" ]; then
        .venv/bin/python -m zipfile -e "$reference_fmus/$m.fmu" "out/bench-fmu/reference/$m"
    fi
done

# The highest GLIBC_x.y symbol version a library needs.
glibc_needed() { objdump -T "$1" 2>/dev/null | grep -oP 'GLIBC_\K[0-9.]+' | sort -V | tail -1; }
describe_binary() {
    local c=$1 so loaded sum build
    so="out/bench-fmu/${id[$c]}/binaries/linux64/${id[$c]}.so"
    loaded=$($harness --fmu-dir "out/bench-fmu/${id[$c]}" --steps 1 --mode count 2>&1 >/dev/null |
        grep -oP "fmi-harness: library \K.*")
    sum=$(sha256sum "$so" | cut -c1-16)
    if [ -f "${zig[$c]}" ] && cmp -s "$so" "${zig[$c]}"; then
        build="the cargo-zigbuild build (${zig[$c]})"
    elif cmp -s "$so" "${host[$c]}"; then
        build="the host-toolchain build (${host[$c]}; cargo-zigbuild was not available)"
    else
        build="neither build in target/ (stale FMU?)"
    fi
    echo "- ${id[$c]}: loaded ${loaded#"$ROOT/"} (from target/fmu/${id[$c]}.fmu, sha256 $sum...), $build," \
        "needs GLIBC_$(glibc_needed "$so"); host build ${host[$c]} needs GLIBC_$(glibc_needed "${host[$c]}")"
}

# Instructions per step: difference of two runs, so start-up cancels out
# (N1, N2: the runs' steps, for a model that stops early, as Stair does at 9 s).
instructions() {
    local n1=${N1:-200} n2=${N2:-1200} a b
    a=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" --steps $n1 --mode count 2>&1 | grep -oP "Collected : \K[0-9]+")
    b=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" --steps $n2 --mode count 2>&1 | grep -oP "Collected : \K[0-9]+")
    echo $(( (b - a) / (n2 - n1) ))
}
ns() { "$@" --steps 20000 --mode time 2>/dev/null | grep -oP "ns_per_step \K[0-9.]+"; }
ratio() { python3 -c "print(f'{$1 / $2:.3f}')"; }
# "met" when $1 <= $2, else "missed (+N %)".
goal() { python3 -c "print('met' if $1 <= $2 else f'missed (+{100 * ($1 / $2 - 1):.0f} %)')"; }
thousands() { python3 -c "print(f'{round($1):,}')"; }

{
echo "# Benchmarks on $(uname -m), $(nproc) cores, $(date -u +%Y-%m-%d)"
echo
echo "## Binaries"
echo
for c in fmu-plant fmu-controller; do describe_binary $c; done
echo
echo "## fmi2DoStep + fmi2GetReal(all Real outputs), per communication step"
echo
echo "FMI: the shipped binary through the C API; bare: the same step and output reads called in Rust;"
echo "host build: the FMI column with target/release's library (host toolchain) instead of the shipped one."
echo
echo "| FMU | h | FMI instructions | bare Rust | FMI / bare | FMI ns | bare ns | host build instructions | shipped / host |"
echo "|---|---|---|---|---|---|---|---|---|"
for case in "${cases[@]}"; do
    IFS='|' read -r label c params <<<"$case"
    # shellcheck disable=SC2206  # the settings split into words on purpose
    params=($params)
    dir="out/bench-fmu/${id[$c]}"
    for h in 0.001 0.01 0.1; do
        fmi_i=$(instructions $harness --fmu-dir "$dir" --h $h "${params[@]}")
        host_i=$(instructions $harness --fmu-dir "$dir" --library "${host[$c]}" --h $h "${params[@]}")
        bare_i=$(instructions "${bare[$c]}" --h $h "${params[@]}")
        fmi_t=$(ns $harness --fmu-dir "$dir" --h $h "${params[@]}")
        bare_t=$(ns "${bare[$c]}" --h $h "${params[@]}")
        echo "| $label | $(python3 -c "print(f'{$h * 1000:g}')") ms | $(thousands $fmi_i) | $(thousands $bare_i) |" \
            "$(ratio $fmi_i $bare_i) | $(thousands $fmi_t) | $(thousands $bare_t) | $(thousands $host_i) |" \
            "$(ratio $fmi_i $host_i) |"
    done
done
echo
echo "## Closed-loop call pattern at h = 10 ms (instructions per communication step)"
echo
echo "A master's step on one FMU: fmi2SetReal of every Real input (in one call, or one call per input as"
echo "libcosim-style masters do), fmi2DoStep, fmi2GetReal of the one output the other FMU needs."
echo
echo "| FMU | inputs | get | one fmi2SetReal | one per input | goal (one call) |"
echo "|---|---|---|---|---|---|"
for row in "AuvDepthPlant|1 (delta_e)|y_e|2000" "NnDepthController|6|delta_e|2500"; do
    IFS='|' read -r m inputs out limit <<<"$row"
    one=$(instructions $harness --fmu-dir "out/bench-fmu/$m" --h 0.01 --pattern loop --get "$out")
    each=$(instructions $harness --fmu-dir "out/bench-fmu/$m" --h 0.01 --pattern loop --get "$out" --one-by-one)
    echo "| $m | $inputs | $out | $(thousands "$one") | $(thousands "$each") | <= $(thousands $limit): $(goal "$one" $limit) |"
done
echo
echo "## Gauss-Seidel order at h = 10 ms (instructions per communication step)"
echo
echo "A Gauss-Seidel master's step on the FMU it updates first: fmi2SetReal of every Real input (one call),"
echo "fmi2GetReal of the output the other FMU needs, at those inputs, then fmi2DoStep (\`--pattern gauss-seidel\`);"
echo "against fmi2DoStep + fmi2GetReal of that output alone, the inputs held (\`--pattern step-get\`: set once,"
echo "off their start values, as the moving inputs of the other patterns put the plant off its rest state,"
echo "where libm's sincos takes a shortcut for zero arguments worth about 600 instructions a step). Before:"
echo "the same harness on the host build of main at 8a10bb4 (with the inputs at rest: 1,790 and 3,217)."
echo
echo "| FMU | get | set + get + doStep | doStep + get | difference | goal | before: set + get + doStep | before: doStep + get |"
echo "|---|---|---|---|---|---|---|---|"
for row in "AuvDepthPlant|y_e|120|2,534|2,402" "NnDepthController|delta_e|250|4,939|3,223"; do
    IFS='|' read -r m out limit before_gs before_sg <<<"$row"
    gs=$(instructions $harness --fmu-dir "out/bench-fmu/$m" --h 0.01 --pattern gauss-seidel --get "$out")
    sg=$(instructions $harness --fmu-dir "out/bench-fmu/$m" --h 0.01 --pattern step-get --get "$out")
    echo "| $m | $out | $(thousands "$gs") | $(thousands "$sg") | +$((gs - sg)) |" \
        "<= +$limit: $(goal $((gs - sg)) "$limit") | $before_gs | $before_sg |"
done
echo
echo "## Model Exchange: the plant's fmi2GetDerivatives (instructions per call)"
echo
d=$(instructions $harness --fmu-dir out/bench-fmu/AuvDepthPlant --pattern derivatives)
echo "- AuvDepthPlant: $(thousands "$d") (goal <= 600: $(goal "$d" 600))"
echo
echo "## FMI 3.0 against FMI 2.0: fmi3DoStep + fmi3GetFloat64 vs fmi2DoStep + fmi2GetReal (all Real outputs, h = 10 ms, one binary)"
echo
echo "| FMU | FMI 2.0 | FMI 3.0 | FMI 3.0 / FMI 2.0 | goal (within 5 %) |"
echo "|---|---|---|---|---|"
for id3 in AuvDepthPlant NnDepthController; do
    i2=$(instructions target/release/fmi3-vs-fmi2 --fmu-dir "out/bench-fmu/$id3" --h 0.01 --count fmi2)
    i3=$(instructions target/release/fmi3-vs-fmi2 --fmu-dir "out/bench-fmu/$id3" --h 0.01 --count fmi3)
    echo "| $id3 | $(thousands "$i2") | $(thousands "$i3") | $(ratio "$i3" "$i2") | $(goal "$i3" "$(python3 -c "print(1.05 * $i2)")") |"
done
echo
echo "## The ported Reference models against the C Reference FMUs (fmi2DoStep + fmi2GetReal(all Real outputs))"
echo
if [ -d "$reference_fmus" ]; then
    echo "Rust: target/fmu/<model>.fmu (the fmi-export layer's Euler); C: $reference_fmus/<model>.fmu"
    echo "(Modelica Reference FMUs), both through the same harness. Instructions per communication step."
    echo
    echo "| model | h | Rust | C | Rust / C | goal (Rust <= C) |"
    echo "|---|---|---|---|---|---|"
    for m in "${ported[@]}"; do
        for h in 0.001 0.01; do
            # Stair terminates at 9 s: 100 and 800 steps of 10 ms.
            n=(200 1200)
            if [ "$m" = Stair ] && [ $h = 0.01 ]; then n=(100 800); fi
            r=$(N1=${n[0]} N2=${n[1]} instructions $harness --fmu-dir "out/bench-fmu/$m" --h $h)
            c=$(N1=${n[0]} N2=${n[1]} instructions $harness --fmu-dir "out/bench-fmu/reference/$m" --h $h)
            echo "| $m | $(python3 -c "print(f'{$h * 1000:g}')") ms | $(thousands "$r") | $(thousands "$c") |" \
                "$(ratio "$r" "$c") | $(goal "$r" "$c") |"
        done
    done
else
    echo "(skipped: no C Reference FMUs in $reference_fmus; set REFERENCE_FMUS to their fmi2 folder)"
fi
echo
echo "## Memory (resident set growth per instance, 10,000 instances alive, each initialized and stepped)"
echo
for case in "${cases[@]}"; do
    IFS='|' read -r label c params <<<"$case"
    # shellcheck disable=SC2206
    params=($params)
    echo "- $label: $($harness --fmu-dir "out/bench-fmu/${id[$c]}" --mode memory --instances 10000 "${params[@]}" 2>/dev/null)"
done
echo
echo "## Closed loop through the master (auv_fmu.master.closed_loop: fmpy FMU2Slave instances, Gauss-Seidel, 60 s)"
for structure in 1 2; do
    if [ $structure = 1 ]; then clabel="NnDepthController, cascade"; else clabel="NnDepthController, depth law"; fi
    echo
    echo "### AuvDepthPlant (servo off) + $clabel (structure = $structure)"
    echo
    native=""
    for h in 0.001 0.01 0.05; do
        p=$(ns $harness --fmu-dir out/bench-fmu/AuvDepthPlant --h $h)
        k=$(ns $harness --fmu-dir out/bench-fmu/NnDepthController --h $h --set structure=$structure)
        native="$native $h=$(python3 -c "print($p + $k)")"
    done
    .venv/bin/python -m auv_fmu bench-cosim $native --controller-start structure=$structure
done
} | tee out/bench.txt
