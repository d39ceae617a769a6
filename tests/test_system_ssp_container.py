"""The closed loop packaged by scripts/build_system.py: the SSP archive (run with fmpy's
simulate_ssp) and the container FMU (fmpy.container_fmu, run with simulate_fmu)."""

import io
import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

REPO_ROOT = Path(__file__).resolve().parents[1]
BUILD_SCRIPT = REPO_ROOT / "scripts" / "build_system.py"
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}
SENSORS = ["y_e", "dy_e", "theta", "omega_z1", "v"]
TARGET = 50.0
THETA_LIMIT = math.radians(45.0)


@pytest.fixture(scope="module")
def built(bs, plant_fmu, controller_fmu, tmp_path_factory):
    """Both artefacts built once into a temporary directory: (ssp path, parsed SSD, container path,
    validate_fmu's problems)."""
    out = tmp_path_factory.mktemp("system")
    ssp = out / "AuvDepthLoop.ssp"
    fmu = out / "AuvDepthLoop.fmu"
    ssd = bs.build_ssp(plant_fmu, controller_fmu, ssp)
    problems = bs.build_container_fmu(plant_fmu, controller_fmu, fmu)
    return {"ssp": str(ssp), "ssd": ssd, "fmu": str(fmu), "problems": problems}


@pytest.fixture(scope="module")
def ssp_result(built):
    from fmpy.ssp.simulation import simulate_ssp

    return simulate_ssp(built["ssp"], stop_time=60, step_size=0.01)


@pytest.fixture(scope="module")
def container_result(built):
    from fmpy import simulate_fmu

    return simulate_fmu(built["fmu"], stop_time=60, output_interval=0.01)


def settled(time, y, target, t_from=50.0):
    window = time >= t_from
    assert window.sum() > 100, "the run does not cover the settling window"
    return float(np.max(np.abs(y[window] - target)))


# ---------------------------------------------------------------------------
# SSP
# ---------------------------------------------------------------------------


def test_ssp_archive_layout(built):
    with zipfile.ZipFile(built["ssp"]) as zf:
        names = set(zf.namelist())
        assert {"SystemStructure.ssd", "resources/AuvDepthPlant.fmu", "resources/NnDepthController.fmu"} <= names
        for fmu in ("resources/AuvDepthPlant.fmu", "resources/NnDepthController.fmu"):
            with zipfile.ZipFile(io.BytesIO(zf.read(fmu))) as inner:
                assert "modelDescription.xml" in inner.namelist(), f"{fmu} is not an FMU"


def test_ssd_validates_against_fmpys_ssp_1_0_schema(built):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(built["ssp"], validate=True)  # raises with the schema errors
    assert ssd.version == "1.0"


def test_ssd_components_and_connectors(built, plant_md, controller_md):
    system = built["ssd"].system
    comps = {e.name: e for e in system.elements}
    assert set(comps) == {"plant", "controller"}
    assert comps["plant"].source == "resources/AuvDepthPlant.fmu"
    assert comps["controller"].source == "resources/NnDepthController.fmu"
    for name, md in (("plant", plant_md), ("controller", controller_md)):
        variables = {v.name: v for v in md.modelVariables}
        for conn in comps[name].connectors:
            assert conn.name in variables, f"{name}.{conn.name} is not a variable of the FMU"
            assert variables[conn.name].causality == conn.kind, f"{name}.{conn.name}: kind {conn.kind}"
    plant_inputs = [c.name for c in comps["plant"].connectors if c.kind == "input"]
    ctrl_inputs = [c.name for c in comps["controller"].connectors if c.kind == "input"]
    assert plant_inputs == ["delta_e"]
    assert sorted(ctrl_inputs) == sorted(SENSORS), "y_cmd must not be a connector (fmpy would set it to 0)"
    assert "delta_e" in [c.name for c in comps["controller"].connectors if c.kind == "output"]
    assert set(SENSORS) <= {c.name for c in comps["plant"].connectors if c.kind == "output"}


def test_ssd_connections(built):
    got = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in built["ssd"].system.connections}
    want = {("plant", n, "controller", n) for n in SENSORS} | {("controller", "delta_e", "plant", "delta_e")}
    assert got == want


def test_ssd_connector_types_and_units(built):
    with zipfile.ZipFile(built["ssp"]) as zf:
        root = etree.fromstring(zf.read("SystemStructure.ssd"))
    units = {u.get("name") for u in root.findall("ssd:Units/ssc:Unit", SSD_NS)}
    connectors = root.findall(".//ssd:Component/ssd:Connectors/ssd:Connector", SSD_NS)
    assert connectors
    for c in connectors:
        real = c.find("ssc:Real", SSD_NS)
        assert real is not None, f"connector {c.get('name')} has no Real type"
        assert real.get("unit") in units, f"unit {real.get('unit')} of {c.get('name')} not in the SSD's Units"


def test_ssd_default_experiment(built):
    with zipfile.ZipFile(built["ssp"]) as zf:
        root = etree.fromstring(zf.read("SystemStructure.ssd"))
    de = root.find("ssd:DefaultExperiment", SSD_NS)
    assert de is not None
    assert float(de.get("startTime")) == 0.0 and float(de.get("stopTime")) == 60.0


def test_ssd_parameter_binding_holds_the_case_study_defaults(built, plant_md, controller_md):
    bindings = built["ssd"].system.parameterBindings
    assert len(bindings) == 1 and bindings[0].parameterValues, "no parameter set bound to the system"
    parameters = bindings[0].parameterValues[0].parameters
    names = {p.name for p in parameters}
    for key in ("plant.v_0", "controller.Gamma_ho", "controller.Gamma_ih", "controller.Gamma_k", "controller.lambda",
                "controller.epsilon", "controller.hidden", "controller.tau_ref"):
        assert key in names, f"{key} is not in the SSP's parameter set"
    mds = {"plant": plant_md, "controller": controller_md}
    for p in parameters:
        comp, var = p.name.split(".", 1)
        v = {x.name: x for x in mds[comp].modelVariables}[var]
        assert v.causality == "parameter" and v.type == p.type, p.name
        assert float(p.value) == float(v.start), f"{p.name} = {p.value}, the FMU's default is {v.start}"
    paper = {"plant.v_0": 30.0, "controller.Gamma_ho": 5.0, "controller.Gamma_ih": 0.2, "controller.Gamma_k": 0.05,
             "controller.lambda": 4.0, "controller.epsilon": 0.3, "controller.hidden": 10}
    for p in parameters:
        if p.name in paper:
            assert float(p.value) == paper[p.name], p.name


def test_simulate_ssp_reaches_50_m(ssp_result):
    r = ssp_result
    assert r["time"][-1] >= 60.0 - 0.011
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), f"{name} is not finite"
    err = settled(r["time"], r["plant.y_e"], TARGET)
    assert err <= 0.1, f"simulate_ssp: max |y_e - 50| over 50..60 s is {err:.4f} m"
    theta = float(np.max(np.abs(r["plant.theta"])))
    assert theta < THETA_LIMIT, f"simulate_ssp: max |theta| = {math.degrees(theta):.1f} deg"
    # the recorded connectors: the connections copied the plant's outputs to the controller's inputs
    for n in SENSORS:
        assert np.array_equal(r["controller." + n], r["plant." + n]), n
    assert np.array_equal(r["plant.delta_e"], r["controller.delta_e"])


def test_simulate_ssp_with_the_bound_parameter_set_reproduces_the_default_run(built, ssp_result):
    """fmpy's simulate_ssp ignores the SSD's bindings; passed explicitly, the bound set (the
    FMUs' defaults) gives the same run bit for bit."""
    from fmpy.ssp.simulation import simulate_ssp

    pset = built["ssd"].system.parameterBindings[0].parameterValues[0]
    r = simulate_ssp(built["ssp"], stop_time=5, step_size=0.01, parameter_set=pset)
    n = len(r)
    for name in ("plant.y_e", "plant.theta", "controller.delta_e", "controller.k_hat"):
        assert np.array_equal(r[name], ssp_result[name][:n]), name


# ---------------------------------------------------------------------------
# Container FMU
# ---------------------------------------------------------------------------


def test_container_validate_fmu_reports_no_problems(built):
    assert built["problems"] == []
    from fmpy.validation import validate_fmu

    assert validate_fmu(built["fmu"]) == []


def test_container_layout(built):
    with zipfile.ZipFile(built["fmu"]) as zf:
        names = set(zf.namelist())
    assert "modelDescription.xml" in names
    assert "binaries/linux64/container_fmu.so" in names
    assert "resources/container.json" in names
    assert "resources/AuvDepthPlant/binaries/linux64/AuvDepthPlant.so" in names
    assert "resources/NnDepthController/binaries/linux64/NnDepthController.so" in names
    assert "Container.zip" not in names, "stray self-archive left in the container FMU"


def test_container_model_description(built):
    from fmpy import read_model_description

    md = read_model_description(built["fmu"], validate=True)
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    v = {x.name: x for x in md.modelVariables}
    for name in ("y_e", "theta", "delta_e"):
        assert v[name].causality == "output", name
    assert v["y_cmd"].causality in ("input", "parameter")
    assert float(v["y_cmd"].start) == 50.0
    assert v["y_e"].unit == "m" and v["y_cmd"].unit == "m"
    assert v["theta"].unit == "rad" and v["delta_e"].unit == "rad"
    assert {u.variable.name for u in md.outputs} == {n for n, x in v.items() if x.causality == "output"}
    assert float(md.defaultExperiment.stopTime) == 60.0


def test_container_configuration_labels_connections_float64(built):
    with zipfile.ZipFile(built["fmu"]) as zf:
        config = json.loads(zf.read("resources/container.json"))
    assert [c["name"] for c in config["components"]] == ["plant", "controller"]
    assert len(config["connections"]) == 6
    assert {c["variableType"] for c in config["connections"]} == {"Float64"}
    assert config["fixedStepSize"] == pytest.approx(0.01)


def test_container_reaches_50_m(container_result):
    r = container_result
    assert r["time"][-1] == pytest.approx(60.0)
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), f"{name} is not finite"
    err = settled(r["time"], r["y_e"], TARGET)
    assert err <= 0.1, f"container: max |y_e - 50| over 50..60 s is {err:.4f} m"
    theta = float(np.max(np.abs(r["theta"])))
    assert theta < THETA_LIMIT, f"container: max |theta| = {math.degrees(theta):.1f} deg"
    assert np.max(np.abs(r["delta_e"])) <= math.radians(30.0) + 1e-12


def test_container_honours_a_changed_y_cmd(built, container_result):
    from fmpy import simulate_fmu

    r = simulate_fmu(built["fmu"], stop_time=60, output_interval=0.01, start_values={"y_cmd": 30.0})
    err = settled(r["time"], r["y_e"], 30.0)
    assert err <= 0.5, f"y_cmd = 30: max |y_e - 30| over 50..60 s is {err:.4f} m"
    assert np.max(r["y_e"]) < 40.0, "the vehicle went on towards the default 50 m"
    assert float(np.max(np.abs(r["theta"]))) < THETA_LIMIT


# ---------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------


def test_cli_writes_the_artefacts(plant_fmu, controller_fmu, tmp_path):
    fmu_dir = Path(plant_fmu).parent
    assert Path(controller_fmu).parent == fmu_dir
    proc = subprocess.run([sys.executable, str(BUILD_SCRIPT), "--fmu-dir", str(fmu_dir), "--out-dir", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (tmp_path / "AuvDepthLoop.ssp").is_file()
    assert (tmp_path / "AuvDepthLoop-fmi3.ssp").is_file()  # --fmi both (default): FMUs of <fmu-dir>/fmi3
    assert (tmp_path / "AuvDepthLoop.fmu").is_file()
    osp = tmp_path / "AuvDepthLoop-osp"
    assert sorted(p.name for p in osp.iterdir()) == ["AuvDepthPlant.fmu", "NnDepthController.fmu",
                                                     "OspSystemStructure.xml"]
    assert "validate_fmu reports no problems" in proc.stdout
    expected = ("AuvDepthLoop.ssp", "AuvDepthLoop-fmi3.ssp", "AuvDepthLoop.fmu", "AuvDepthLoop-osp",
                # the loop with sensors, when AuvSensors.fmu is there (tests/test_system_sensors.py)
                "AuvDepthLoopSensors.ssp", "AuvDepthLoopSensors-fmi3.ssp", "AuvDepthLoopSensors.fmu",
                "AuvDepthLoopSensors-osp")
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in expected]
    assert not leftovers, f"temporary files left behind: {leftovers}"
