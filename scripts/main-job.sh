#!/usr/bin/env bash
# The main job: build the FMUs, run the plant's open-loop doublet, the closed-loop case study (the
# headline result: out/case_study.csv and case_study_paper_law.csv, fig4_depth.png, fig5_delta_e.png with
# the default pitch cascade beside the paper's law, adaptation.png) and the mission profile (out/mission.csv,
# mission.png: 50, 20, 80 m over 180 s, both vehicles, with and without the fin servo), and the case study
# again with the sensors FMU between plant and controller (sensors-typical.json: out/case_study_sensors-typical.csv,
# measured_sensors-typical.png: true and measured depth, the fin command; the files above stay as they are).
# Usage: bash scripts/main-job.sh   (from anywhere; results in <repo>/out)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

echo "== main-job: system packages (scripts/system-packages.sh main)"
bash scripts/system-packages.sh main

echo "== main-job: python venv"
bash scripts/venv.sh

echo "== main-job: build FMUs, FMI 2.0 and FMI 3.0 (cargo run --release -p packaging: target/fmu/*.fmu, target/fmu/fmi3/*.fmu)"
cargo run --release -p packaging

echo "== main-job: the closed loop, and the loop with sensors, as SSP files (FMI 2.0 and FMI 3.0 components), OSP folders and container FMUs (target/fmu/AuvDepthLoop.ssp, AuvDepthLoop-fmi3.ssp, AuvDepthLoop-osp/, AuvDepthLoop.fmu; AuvDepthLoopSensors*)"
.venv/bin/python scripts/build_system.py --fmu-dir target/fmu --out-dir target/fmu --fmi both

echo "== main-job: plant doublet response"
.venv/bin/python -m auv_fmu doublet --out out

echo "== main-job: closed-loop case study (paper section 5; Gauss-Seidel, h = 10 ms, 60 s; default and paper's law)"
.venv/bin/python -m auv_fmu case-study --out out

echo "== main-job: the case study with sensors (plant -> sensors -> controller -> plant; sensors-typical.json, its default seed; GS h = 10 ms, 60 s, forward plane as above)"
.venv/bin/python -m auv_fmu case-study --out out --sensors sensors-typical --no-paper-law

echo "== main-job: mission profile (50 m, 20 m at 60 s, 80 m at 120 s; Gauss-Seidel, h = 10 ms; both vehicles, fin servo)"
.venv/bin/python -m auv_fmu mission --out out

echo "== main-job: done; results in $ROOT/out"
