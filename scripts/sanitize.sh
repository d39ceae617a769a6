#!/usr/bin/env bash
# Run the export layer's Rust tests, the hardening tests of the two FMU
# crates, the Model Exchange hardening tests (plant, BouncingBall, Stair) and
# the FMI 3.0 hardening tests (plant, controller, BouncingBall, Stair), under
# valgrind memcheck. Fails (non-zero) on any invalid access or
# use of uninitialised memory, on any "definitely lost" or "indirectly lost"
# block, and on any test that fails under valgrind. "possibly lost" and
# "still reachable" (the test harness's threads, std's lazily allocated
# globals) do not fail the run.
#
# Usage: bash scripts/sanitize.sh            (from anywhere; a few minutes)
# Environment:
#   SANITIZE_PROFILE=release|debug   test binaries to use (default release:
#                                    what CI tests, and ~10x faster)
#   SANITIZE_TEST_ARGS="..."         extra arguments for every test binary
#                                    (e.g. "--skip hardening_extreme")
#   PROPTEST_CASES, FMU_HARDENING_CYCLES  override the reduced counts below
#   CARGO_TARGET_DIR                 honoured as by cargo
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

if ! command -v valgrind >/dev/null 2>&1; then
    if [ "$(id -u)" -eq 0 ]; then
        echo "sanitize: installing valgrind"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update
        apt-get install -y valgrind
    else
        echo "sanitize: valgrind is not installed and this is not root: apt-get install valgrind" >&2
        exit 2
    fi
fi
echo "sanitize: $(valgrind --version)"

profile="${SANITIZE_PROFILE:-release}"
profile_flag=()
[ "$profile" = release ] && profile_flag=(--release)

# Test binaries: the export layer's own tests (C API, state machine, FMU
# state, logging, ...) and the FMU crates' hardening tests. Built first,
# then found in cargo's JSON messages (profile.test and an executable).
list_executables() {
    python3 -c '
import json, sys
for line in sys.stdin:
    line = line.strip()
    if not line.startswith("{"):
        continue
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("profile", {}).get("test") and m.get("executable"):
        crate = m["package_id"].split("#")[0].rstrip("/").split("/")[-1]
        print(crate + "/" + m["target"]["name"], m["executable"])
'
}
hardening_tests=(--test fmi_random_calls --test fmi_parallel --test fmi_memory --test fmi_sweeps --test state_fields)
# Model Exchange hardening: the plant (continuous states, no events) and the
# ported BouncingBall (state events) and Stair (time events, no states).
me_tests=(--test fmi_me_random_calls --test fmi_me_memory)
me_crates=(fmu-plant bouncing-ball stair)
# FMI 3.0 hardening (random call sequences against the FMI 3.0 reference:
# plant CS and ME, controller and sensors CS; the plant's FMI 3.0 memory test).
fmi3_plant_tests=(--test fmi3_random_calls --test fmi3_memory)
fmi3_controller_tests=(--test fmi3_random_calls)
# FMI 3.0 hardening with events: the ported BouncingBall (state events) and
# Stair (time events, the model's request to stop), ME and CS.
fmi3_event_tests=(--test fmi3_random_calls)
fmi3_event_crates=(bouncing-ball stair)
# The export layer: its unit tests and its C API tests through the test model's
# fmi2*/fmi3* symbols (tests/ffi.rs, tests/fmi3.rs).
layer_tests=(--lib --test ffi --test fmi3)
json="$(mktemp)"
trap 'rm -f "$json"' EXIT
echo "sanitize: building test binaries ($profile)"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmi-export "${layer_tests[@]}" >"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-plant "${hardening_tests[@]}" >>"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-controller "${hardening_tests[@]}" >>"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-sensors "${hardening_tests[@]}" >>"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-plant "${fmi3_plant_tests[@]}" >>"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-controller "${fmi3_controller_tests[@]}" >>"$json"
cargo test "${profile_flag[@]}" --no-run --message-format=json -p fmu-sensors "${fmi3_controller_tests[@]}" >>"$json"
for crate in "${me_crates[@]}"; do
    cargo test "${profile_flag[@]}" --no-run --message-format=json -p "$crate" "${me_tests[@]}" >>"$json"
done
for crate in "${fmi3_event_crates[@]}"; do
    cargo test "${profile_flag[@]}" --no-run --message-format=json -p "$crate" "${fmi3_event_tests[@]}" >>"$json"
done
mapfile -t binaries < <(list_executables <"$json" | sort -u)  # "crate/target path"
# the export layer's library and C API tests, each hardening test of each of the three FMU
# crates (plant, controller, sensors), and each Model Exchange hardening test of each of its crates
# and the FMI 3.0 hardening tests, with events for the ported models (the
# arrays hold "--test NAME" pairs)
expected=$((1 + 2 + 3 * ${#hardening_tests[@]} / 2 + ${#me_crates[@]} * ${#me_tests[@]} / 2 \
    + ${#fmi3_plant_tests[@]} / 2 + 2 * ${#fmi3_controller_tests[@]} / 2 \
    + ${#fmi3_event_crates[@]} * ${#fmi3_event_tests[@]} / 2))
if [ "${#binaries[@]}" -ne "$expected" ]; then
    printf 'sanitize: expected %s test binaries, found %s:\n' "$expected" "${#binaries[@]}" >&2
    printf '  %s\n' "${binaries[@]}" >&2
    exit 2
fi

# Fewer cases and cycles: valgrind is ~20-50x slower. The RSS bound of the
# memory tests means nothing under valgrind (its own heap); the exact count
# of live allocations still runs.
export PROPTEST_CASES="${PROPTEST_CASES:-64}"
export FMU_HARDENING_CYCLES="${FMU_HARDENING_CYCLES:-1000}"
export FMU_HARDENING_SKIP_RSS=1
export RUST_BACKTRACE=0

logdir="$(mktemp -d)"
memory_errors=()
test_failures=()
for entry in "${binaries[@]}"; do
    name="${entry%% *}"
    bin="${entry#* }"
    log="$logdir/${name//\//_}.valgrind.log"
    echo "== sanitize: $name"
    start=$SECONDS
    rc=0
    # shellcheck disable=SC2086
    valgrind --tool=memcheck --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        --error-exitcode=86 --num-callers=40 --log-file="$log" \
        "$bin" --test-threads=1 -q ${SANITIZE_TEST_ARGS:-} || rc=$?
    errors="$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$log" | tail -1 | tr -d ,)"
    definite="$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$log" | tail -1 | tr -d ,)"
    indirect="$(sed -n 's/.*indirectly lost: \([0-9,]*\) bytes.*/\1/p' "$log" | tail -1 | tr -d ,)"
    echo "   exit $rc, $((SECONDS - start)) s; valgrind: ${errors:-?} errors, definitely lost ${definite:-0} B, indirectly lost ${indirect:-0} B"
    if [ -z "$errors" ]; then
        echo "   no valgrind summary in $log" >&2
        memory_errors+=("$name (no summary)")
    elif [ "$rc" -eq 86 ] || [ "$errors" != 0 ] || [ "${definite:-0}" != 0 ] || [ "${indirect:-0}" != 0 ]; then
        memory_errors+=("$name")
        grep -E "Invalid|uninitialised|definitely lost in|indirectly lost in|^==[0-9]+==    (at|by) " "$log" | head -60 >&2 || true
        echo "   full log: $log" >&2
    elif [ "$rc" -ne 0 ]; then
        test_failures+=("$name (exit $rc)")
    fi
done

if [ "${#memory_errors[@]}" -gt 0 ]; then
    echo "sanitize: MEMORY ERRORS OR LEAKS in: ${memory_errors[*]} (logs in $logdir)" >&2
    exit 1
fi
if [ "${#test_failures[@]}" -gt 0 ]; then
    echo "sanitize: no memory errors or leaks, but tests FAILED under valgrind: ${test_failures[*]} (logs in $logdir)" >&2
    exit 1
fi
rm -rf "$logdir"
echo "sanitize: ${#binaries[@]} test binaries clean: no invalid access, nothing definitely or indirectly lost"
