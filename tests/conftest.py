"""Fixtures for the plant and closed-loop FMU tests.

The FMU is built by `cargo run --release -p packaging` (scripts/test-all.sh does that first). The
tooling under test and the FMU wrapper come from the package auv_fmu (python/, installed editable
into .venv by scripts/venv.sh); pytest puts this directory on sys.path for the test helpers
(fmu_util, reference_model).
"""

import importlib.util
import itertools
import json
import os
import shutil
from pathlib import Path

import pytest

from auv_fmu import Slave, master  # auv_fmu.fmu installs the session-wide FMU logger (fmu_util.LOG)

REPO_ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = REPO_ROOT / "target" / "fmu"
# AUV_PLANT_FMU / AUV_PLANT_PARAMETER_SETS point the tests at another build (e.g. a debug one)
PLANT_FMU = Path(os.environ.get("AUV_PLANT_FMU", FMU_DIR / "AuvDepthPlant.fmu"))
PARAMETER_SETS = Path(os.environ.get("AUV_PLANT_PARAMETER_SETS", FMU_DIR / "parameter-sets" / "AuvDepthPlant"))
# AUV_CONTROLLER_FMU likewise for the controller
CONTROLLER_FMU = Path(os.environ.get("AUV_CONTROLLER_FMU", FMU_DIR / "NnDepthController.fmu"))
# AUV_SENSORS_FMU likewise for the sensors
SENSORS_FMU = Path(os.environ.get("AUV_SENSORS_FMU", FMU_DIR / "AuvSensors.fmu"))
SENSORS_SETS = FMU_DIR / "parameter-sets" / "AuvSensors"
SCRIPTS_DIR = REPO_ROOT / "scripts"

BUILD_HINT = "build it first with `cargo run --release -p packaging` (or run `bash scripts/test-all.sh`)"


def _require(path, what):
    if not path.is_file():
        pytest.fail(f"{what} is missing ({path}): {BUILD_HINT}", pytrace=False)
    return path


@pytest.fixture(scope="session")
def bs():
    """scripts/build_system.py as a module: the builders of the SSP file, the OSP folder and the container FMU."""
    spec = importlib.util.spec_from_file_location("build_system", SCRIPTS_DIR / "build_system.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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


_plant_names = itertools.count()


def freed_after(create):
    """A fixture body: yields a factory that calls create(*args, **kwargs) and frees every instance
    it made when the test ends (a test that already freed one, or whose FMU failed, is fine)."""
    made = []

    def make(*args, **kwargs):
        instance = create(*args, **kwargs)
        made.append(instance)
        return instance

    yield make
    for instance in made:
        try:
            instance.free()
        except Exception:
            pass


@pytest.fixture
def new_plant(plant_dir, plant_md):
    """Factory of plant instances (auv_fmu.Slave on the extracted FMU), freed after the test."""
    yield from freed_after(lambda logging_on=False, name=None: Slave(
        plant_dir, plant_md, instance_name=name or f"plant{next(_plant_names)}", role="plant",
        logging_on=logging_on))


@pytest.fixture(scope="session")
def controller_fmu():
    """Path (str) of the built NN controller FMU; fails clearly when it has not been built."""
    return str(_require(CONTROLLER_FMU, "The controller FMU"))


@pytest.fixture(scope="session")
def controller_md(controller_fmu):
    from fmpy import read_model_description

    return read_model_description(controller_fmu, validate=False)


@pytest.fixture(scope="session")
def sensors_fmu():
    """Path (str) of the built sensors FMU; fails clearly when it has not been built."""
    return str(_require(SENSORS_FMU, "The sensors FMU"))


@pytest.fixture(scope="session")
def sensors_typical(sensors_fmu):
    """The sensors' parameter set sensors-typical.json {name: value}."""
    return _load_json(SENSORS_SETS / "sensors-typical.json")


@pytest.fixture(scope="session")
def cosim():
    """The master module auv_fmu.master (closed_loop, open_loop, communication_points, ...)."""
    return master


@pytest.fixture(scope="session")
def closed_loop_run(cosim, plant_fmu, controller_fmu):
    """Cached closed-loop simulations: closed_loop_run(step=..., master=..., stop_time=...,
    plant_start=..., controller_start=...) runs auv_fmu.master.closed_loop once per distinct
    argument set per session and returns its dict of arrays (do not modify them)."""
    cache = {}

    def run(step=0.01, master="gauss-seidel", stop_time=60.0, plant_start=None, controller_start=None):
        key = (float(step), master, float(stop_time),
               tuple(sorted((plant_start or {}).items())), tuple(sorted((controller_start or {}).items())))
        if key not in cache:
            cache[key] = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=stop_time, step=step, master=master,
                                           plant_start=plant_start, controller_start=controller_start)
        return cache[key]

    return run


def pytest_report_header(config):
    state = "present" if PLANT_FMU.is_file() else "MISSING"
    return f"plant FMU: {PLANT_FMU} ({state})"


os.environ.setdefault("MPLBACKEND", "Agg")


# ---------------------------------------------------------------------------
# The controller FMU (appended for tests/test_controller_*.py and tests/test_system_ssp_container.py)
# ---------------------------------------------------------------------------

# (controller_fmu and controller_md are defined above)
_controller_names = itertools.count()


@pytest.fixture(scope="session")
def controller_dir(controller_fmu, tmp_path_factory):
    """The controller FMU extracted once per session."""
    from fmpy import extract

    target = tmp_path_factory.mktemp("NnDepthController")
    extract(controller_fmu, unzipdir=str(target))
    yield str(target)
    shutil.rmtree(target, ignore_errors=True)


@pytest.fixture
def new_controller(controller_dir, controller_md):
    """Factory of controller instances (auv_fmu.Slave on the extracted FMU), freed after the test."""
    yield from freed_after(lambda logging_on=False, name=None: Slave(
        controller_dir, controller_md, instance_name=name or f"controller{next(_controller_names)}",
        role="controller", logging_on=logging_on))
