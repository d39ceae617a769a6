#!/usr/bin/env bash
# All tests: system packages, style gate, Python venv, build the FMUs, Rust tests (also under
# valgrind), API docs, the publishable crates packed and built, Python tests.
# Usage: bash scripts/test-all.sh   (from anywhere)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

echo "== test-all: system packages (scripts/system-packages.sh test)"
bash scripts/system-packages.sh test

echo "== test-all: style (cargo fmt --all --check, cargo clippy --workspace --all-targets -- -D warnings)"
cargo fmt --all --check
cargo clippy --release --workspace --all-targets -- -D warnings

echo "== test-all: python venv"
bash scripts/venv.sh

echo "== test-all: build FMUs (cargo run --release -p packaging)"
cargo run --release -p packaging

echo "== test-all: Rust tests (cargo test --workspace --release)"
cargo test --workspace --release

echo "== test-all: Rust tests in debug (cargo test --workspace: what a developer types first; debug assertions on)"
cargo test --workspace

echo "== test-all: API docs (cargo doc --workspace --no-deps, RUSTDOCFLAGS=-D warnings: missing docs, broken links)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

# The crates meant for crates.io, one entry each. Packed together: cargo resolves their path
# dependencies on each other through a local registry overlay, and builds each from its packed
# sources alone (the verify build shares target/debug with the debug tests above). --allow-dirty:
# a developer's uncommitted changes are what is checked.
PUBLISHED_CRATES=(model-description fmi-export cargo-fmu)
echo "== test-all: publishable crates (cargo package ${PUBLISHED_CRATES[*]})"
cargo package --allow-dirty "${PUBLISHED_CRATES[@]/#/--package=}"

echo "== test-all: export layer and FMU hardening tests under valgrind (scripts/sanitize.sh)"
bash scripts/sanitize.sh

echo "== test-all: Python tests (pytest tests)"
rc=0
.venv/bin/python -m pytest tests -q || rc=$?
if [ "$rc" -eq 5 ]; then
    echo "test-all: pytest collected no tests; that is a failure" >&2
    exit 1
fi
if [ "$rc" -ne 0 ]; then
    echo "test-all: pytest failed (exit code $rc)" >&2
    exit "$rc"
fi
echo "== test-all: all tests passed"
