"""The closed loop as an SSP file with FMI 3.0 components (scripts/build_system.py --fmi 3:
target/fmu/AuvDepthLoop-fmi3.ssp, referencing target/fmu/fmi3/*.fmu).

* Well-formed: fmpy's reader validates the SSD and the SSV against the SSP 1.0 schemas.
* The same system as the FMI 2.0 SSP file: components, connectors, connections, parameter set.
* Every component resolves, inside the archive, to the FMI 3.0 FMU of target/fmu/fmi3 (the same
  bytes; fmiVersion 3.0, its instantiationToken); every connector to a variable of that FMU with
  the connector's causality, type (Float64 for ssc:Real) and unit; every parameter of the set to a
  parameter of that FMU with the same start value.
* Simulated: fmpy 0.3.32's simulate_ssp instantiates every component with FMU2Slave (it cannot
  load an FMI 3.0 binary). Its master loop (Jacobi, connectors from the SSD, the parameter set)
  is run here with one piece swapped: the instantiation, by fmpy.fmi3.FMU3Slave behind the
  FMI 2.0 calls fmpy's loop makes (getReal -> fmi3GetFloat64, ...). The FMI 3.0 SSP then gives
  the FMI 2.0 SSP's results bit for bit (one model core behind both APIs).
"""

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.ssp import simulation as ssp_sim
from fmpy.ssp.ssd import read_ssd

REPO_ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = REPO_ROOT / "target" / "fmu"
FMI3_DIR = FMU_DIR / "fmi3"


def _fmu(directory, model):
    p = directory / f"{model}.fmu"
    if not p.is_file():
        pytest.fail(f"{p} is missing: build it with `cargo run --release -p packaging`", pytrace=False)
    return p


@pytest.fixture(scope="module")
def ssps(bs, tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp3")
    ssp2, ssp3 = out / f"{bs.SYSTEM_NAME}.ssp", out / f"{bs.SYSTEM_NAME}-fmi3.ssp"
    bs.build_ssp(_fmu(FMU_DIR, bs.PLANT_ID), _fmu(FMU_DIR, bs.CONTROLLER_ID), ssp2)
    bs.build_ssp(_fmu(FMI3_DIR, bs.PLANT_ID), _fmu(FMI3_DIR, bs.CONTROLLER_ID), ssp3, fmi_version="3.0")
    return ssp2, ssp3


SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSC = "{http://ssp-standard.org/SSP1/SystemStructureCommon}"


def _connectors(ssp):
    """{component: [(connector, kind, ssc type, unit)]} from the SSD text (fmpy's reader drops type and unit)."""
    with zipfile.ZipFile(ssp) as zf:
        root = ET.fromstring(zf.read("SystemStructure.ssd"))
    out = {}
    for comp in root.iter(f"{SSD}Component"):
        rows = []
        for c in comp.iter(f"{SSD}Connector"):
            (t,) = list(c)
            rows.append((c.get("name"), c.get("kind"), t.tag.replace(SSC, ""), t.get("unit")))
        out[comp.get("name")] = rows
    return out


def _structure(ssd, ssp):
    sys_ = ssd.system
    comps = [(e.name, e.source, e.type) for e in sys_.elements] + [_connectors(ssp)]
    conns = [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in sys_.connections]
    params = [(p.name, p.type, p.value, p.unit) for p in sys_.parameterBindings[0].parameterValues[0].parameters]
    return comps, conns, params


def test_the_fmi3_ssp_is_valid_and_the_same_system_as_the_fmi2_ssp(ssps):
    ssd2, ssd3 = read_ssd(str(ssps[0]), validate=True), read_ssd(str(ssps[1]), validate=True)
    s2, s3 = _structure(ssd2, ssps[0]), _structure(ssd3, ssps[1])
    assert s3 == s2
    comps, conns, params = s3
    assert [c[0] for c in comps[:2]] == ["plant", "controller"] and len(conns) == 6 and params


def test_components_resolve_to_the_fmi3_fmus_and_their_variables(bs, ssps, tmp_path):
    ssd = read_ssd(str(ssps[1]), validate=True)
    params = ssd.system.parameterBindings[0].parameterValues[0].parameters
    ids = {bs.PLANT: bs.PLANT_ID, bs.CONTROLLER: bs.CONTROLLER_ID}
    connectors = _connectors(ssps[1])
    with zipfile.ZipFile(ssps[1]) as zf:
        for comp in ssd.system.elements:
            assert comp.type == "application/x-fmu-sharedlibrary"
            shipped = _fmu(FMI3_DIR, ids[comp.name])
            inside = tmp_path / f"{comp.name}.fmu"
            inside.write_bytes(zf.read(comp.source))
            assert inside.read_bytes() == shipped.read_bytes(), f"{comp.source} is not {shipped}"
            md = read_model_description(str(inside), validate=True)
            assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == ids[comp.name]
            assert md.instantiationToken == read_model_description(str(shipped)).instantiationToken
            variables = {v.name: v for v in md.modelVariables}
            assert [c.name for c in comp.connectors] == [c[0] for c in connectors[comp.name]]
            for name, kind, typ, unit in connectors[comp.name]:
                v = variables.get(name)
                assert v is not None, f"{comp.name}.{name}: no such variable in {comp.source}"
                assert typ == "Real" and (v.causality, v.type, v.unit) == (kind, "Float64", unit), (comp.name, name)
            for p in params:
                if not p.name.startswith(comp.name + "."):
                    continue
                v = variables[p.name.split(".", 1)[1]]
                assert v.causality == "parameter", p.name
                assert {"Real": "Float64", "Integer": "Int32"}[p.type] == v.type, p.name
                assert float(p.value) == float(v.start), (p.name, p.value, v.start)


def test_the_builder_refuses_fmi2_fmus_for_the_fmi3_file(bs, tmp_path):
    with pytest.raises(SystemExit, match="FMI 3.0"):
        bs.build_ssp(_fmu(FMU_DIR, bs.PLANT_ID), _fmu(FMU_DIR, bs.CONTROLLER_ID), tmp_path / "x.ssp",
                     fmi_version="3.0")


class _Fmi3AsFmi2:
    """The FMI 2.0 calls fmpy's SSP master makes, on an fmpy.fmi3.FMU3Slave."""

    def __init__(self, slave):
        self.s = slave

    def getReal(self, vrs):
        return self.s.getFloat64(vrs)

    def setReal(self, vrs, values):
        self.s.setFloat64(vrs, values)

    def getInteger(self, vrs):
        return self.s.getInt32(vrs)

    def setInteger(self, vrs, values):
        self.s.setInt32(vrs, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        self.s.doStep(currentCommunicationPoint=currentCommunicationPoint,
                      communicationStepSize=communicationStepSize)

    def terminate(self):
        self.s.terminate()

    def freeInstance(self):
        self.s.freeInstance()


def _instantiate_fmi3(component, ssp_unzipdir, start_time, stop_time=None, parameter_set=None):
    """fmpy.ssp.simulation.instantiate_fmu for an FMI 3.0 component (same sequence: instantiate,
    start time, the parameter set, initialization)."""
    fmu_filename = str(Path(ssp_unzipdir) / component.source)
    component.unzipdir = extract(fmu_filename)
    md = read_model_description(fmu_filename, validate=False)
    assert md.fmiVersion == "3.0", "this master is for the FMI 3.0 SSP"
    types = {"Float64": "Real", "Int32": "Integer"}
    component.variables = {v.name: SimpleNamespace(valueReference=v.valueReference, type=types.get(v.type, v.type))
                           for v in md.modelVariables}
    slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=component.unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
    slave.instantiate()
    component.fmu = _Fmi3AsFmi2(slave)
    if parameter_set is not None:
        ssp_sim.set_parameters(component, parameter_set)
    slave.enterInitializationMode(startTime=start_time)
    slave.exitInitializationMode()


def test_the_fmi3_ssp_simulates_as_the_fmi2_ssp_bit_for_bit(ssps, monkeypatch):
    params = read_ssd(str(ssps[0])).system.parameterBindings[0].parameterValues[0]
    kw = dict(stop_time=5.0, step_size=0.01, parameter_set=params)
    r2 = ssp_sim.simulate_ssp(str(ssps[0]), **kw)
    monkeypatch.setattr(ssp_sim, "instantiate_fmu", _instantiate_fmi3)
    r3 = ssp_sim.simulate_ssp(str(ssps[1]), **kw)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) >= 500
    for name in r2.dtype.names:
        assert np.array_equal(r2[name], r3[name]), name
    # the loop ran: the plant moved and the controller commanded a deflection
    assert np.ptp(r3["plant.y_e"]) > 0.01 and np.max(np.abs(r3["controller.delta_e"])) > 1e-4


# ---------------------------------------------------------------------------
# the loop with sensors (AuvDepthLoopSensors-fmi3.ssp)
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sensors_ssps(bs, tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp3-sensors")
    ssp2, ssp3 = out / f"{bs.SENSORS_SYSTEM_NAME}.ssp", out / f"{bs.SENSORS_SYSTEM_NAME}-fmi3.ssp"
    bs.build_ssp(_fmu(FMU_DIR, bs.PLANT_ID), _fmu(FMU_DIR, bs.CONTROLLER_ID), ssp2,
                 sensors_fmu=_fmu(FMU_DIR, bs.SENSORS_ID))
    bs.build_ssp(_fmu(FMI3_DIR, bs.PLANT_ID), _fmu(FMI3_DIR, bs.CONTROLLER_ID), ssp3, fmi_version="3.0",
                 sensors_fmu=_fmu(FMI3_DIR, bs.SENSORS_ID))
    return ssp2, ssp3


def test_the_fmi3_sensors_ssp_is_the_fmi2_one_with_fmi3_fmus(bs, sensors_ssps):
    ssd2, ssd3 = read_ssd(str(sensors_ssps[0]), validate=True), read_ssd(str(sensors_ssps[1]), validate=True)
    assert _structure(ssd3, sensors_ssps[1]) == _structure(ssd2, sensors_ssps[0])
    assert [e.name for e in ssd3.system.elements] == ["plant", "sensors", "controller"]
    with zipfile.ZipFile(sensors_ssps[1]) as zf:
        assert zf.read("resources/AuvSensors.fmu") == _fmu(FMI3_DIR, bs.SENSORS_ID).read_bytes()


def test_the_fmi3_sensors_ssp_simulates_as_the_fmi2_one_bit_for_bit(sensors_ssps, monkeypatch):
    """With the sensors' noise (the bound sensors-typical values): the same draws, the same bits."""
    params = read_ssd(str(sensors_ssps[0])).system.parameterBindings[0].parameterValues[0]
    kw = dict(stop_time=5.0, step_size=0.01, parameter_set=params)
    r2 = ssp_sim.simulate_ssp(str(sensors_ssps[0]), **kw)
    monkeypatch.setattr(ssp_sim, "instantiate_fmu", _instantiate_fmi3)
    r3 = ssp_sim.simulate_ssp(str(sensors_ssps[1]), **kw)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) >= 500
    for name in r2.dtype.names:
        assert np.array_equal(r2[name], r3[name]), name
    noise = r3["sensors.y_e_measured"][100:] - r3["plant.y_e"][99:-1]
    assert 0.03 < float(np.std(noise)) < 0.07, "the sensors' noise did not reach the FMI 3.0 run"
