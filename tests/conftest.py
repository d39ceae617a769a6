"""Fixtures for the plant FMU tests.

The FMU is built by `cargo run --release -p packaging` (scripts/test-all.sh does that first).
"""

import json
import os
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmu_util  # noqa: E402  (installs the session-wide FMU logger)

REPO_ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = REPO_ROOT / "target" / "fmu"
# AUV_PLANT_FMU / AUV_PLANT_PARAMETER_SETS point the tests at another build (e.g. a debug one)
PLANT_FMU = Path(os.environ.get("AUV_PLANT_FMU", FMU_DIR / "AuvDepthPlant.fmu"))
PARAMETER_SETS = Path(os.environ.get("AUV_PLANT_PARAMETER_SETS", FMU_DIR / "parameter-sets" / "AuvDepthPlant"))

BUILD_HINT = "build it first with `cargo run --release -p packaging` (or run `bash scripts/test-all.sh`)"


def _require(path, what):
    if not path.is_file():
        pytest.fail(f"{what} is missing ({path}): {BUILD_HINT}", pytrace=False)
    return path


@pytest.fixture(scope="session")
def plant_fmu():
    """Path (str) of the built plant FMU; fails clearly when it has not been built."""
    return str(_require(PLANT_FMU, "The plant FMU"))


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    from fmpy import read_model_description

    return read_model_description(plant_fmu, validate=False)


@pytest.fixture(scope="session")
def plant_dir(plant_fmu, tmp_path_factory):
    """The plant FMU extracted once per session (fmpy accepts the directory everywhere)."""
    from fmpy import extract

    target = tmp_path_factory.mktemp("AuvDepthPlant")
    extract(plant_fmu, unzipdir=str(target))
    yield str(target)
    shutil.rmtree(target, ignore_errors=True)


def _load_json(path):
    with open(_require(path, "The parameter set"), encoding="utf-8") as f:
        data = json.load(f)
    if not isinstance(data, dict):
        pytest.fail(f"{path} must hold a JSON object {{name: value}}, got {type(data).__name__}", pytrace=False)
    return data


@pytest.fixture(scope="session")
def stern_plane_path(plant_fmu):
    return str(_require(PARAMETER_SETS / "stern-plane.json", "The stern-plane parameter set"))


@pytest.fixture(scope="session")
def stern_plane(stern_plane_path):
    """The stern-plane parameter set {name: value}, usable as simulate_fmu(start_values=...)."""
    return _load_json(Path(stern_plane_path))


@pytest.fixture(scope="session")
def forward_plane(plant_fmu):
    return _load_json(PARAMETER_SETS / "forward-plane.json")


@pytest.fixture
def new_plant(plant_dir, plant_md):
    """Factory of FMU2Slave-backed plant instances, freed after the test."""
    made = []

    def make(**kwargs):
        p = fmu_util.Plant(plant_dir, plant_md, **kwargs)
        made.append(p)
        return p

    yield make
    for p in made:
        try:
            p.free()
        except Exception:
            pass


def pytest_report_header(config):
    state = "present" if PLANT_FMU.is_file() else "MISSING"
    return f"plant FMU: {PLANT_FMU} ({state})"


os.environ.setdefault("MPLBACKEND", "Agg")
