#!/usr/bin/env bash
# The main job: build the FMU(s) and run the case study, writing results to out/.
# Usage: bash scripts/main-job.sh   (from anywhere; results in <repo>/out)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

echo "== main-job: python venv"
bash scripts/venv.sh

echo "== main-job: build FMUs (cargo run --release -p packaging)"
cargo run --release -p packaging

echo "== main-job: plant doublet response"
.venv/bin/python scripts/plant_doublet.py --out out

echo "== main-job: done; results in $ROOT/out"
