"""The FMI 3.0 FMUs (target/fmu/fmi3/*.fmu, built by `cargo run --release -p packaging`): fmpy's
validator, their model descriptions against the FMI 2.0 ones, fmpy simulations of the FMI 3.0 plant
against the FMI 2.0 plant (co-simulation bit for bit, Model Exchange with CVode within 1e-9), and the
closed loop of the FMI 3.0 plant and controller under a small Gauss-Seidel master written here on
fmpy.fmi3.FMU3Slave against the project's FMI 2.0 master (auv_fmu.master.closed_loop), bit for bit.
"""

import ctypes
import shutil
import zipfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from auv_fmu import master

REPO_ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = REPO_ROOT / "target" / "fmu"
FMI3_DIR = FMU_DIR / "fmi3"
MODELS = ("AuvDepthPlant", "NnDepthController", "AuvSensors", "Dahlquist", "VanDerPol", "BouncingBall", "Stair")


def _path(directory, model):
    p = directory / f"{model}.fmu"
    if not p.is_file():
        pytest.fail(f"{p} is missing: build it with `cargo run --release -p packaging`", pytrace=False)
    return str(p)


@pytest.fixture(scope="module", params=MODELS)
def model(request):
    return request.param


@pytest.fixture(scope="module")
def plant2():
    return _path(FMU_DIR, "AuvDepthPlant")


@pytest.fixture(scope="module")
def plant3():
    return _path(FMI3_DIR, "AuvDepthPlant")


@pytest.fixture(scope="module")
def controller2():
    return _path(FMU_DIR, "NnDepthController")


@pytest.fixture(scope="module")
def controller3():
    return _path(FMI3_DIR, "NnDepthController")


def test_fmpy_validates_every_fmi3_fmu(model):
    assert validate_fmu(_path(FMI3_DIR, model)) == []


def test_the_validator_sees_a_planted_schema_error(tmp_path):
    """validate_fmu checks the FMI 3.0 schema: a copy with an invalid causality is reported."""
    src = _path(FMI3_DIR, "AuvDepthPlant")
    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(bad, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'causality="input"', b'causality="sideways"', 1)
            zout.writestr(item, data)
    assert validate_fmu(str(bad)) != []


def test_fmi3_description_has_the_fmi2_variables_and_structure(model):
    md2 = read_model_description(_path(FMU_DIR, model))
    md3 = read_model_description(_path(FMI3_DIR, model))
    assert md3.fmiVersion == "3.0"
    assert md3.guid == md2.guid, "the instantiationToken is the FMI 2.0 GUID (the binary checks one token)"
    assert md3.modelName == md2.modelName
    assert (md3.coSimulation is not None, md3.modelExchange is not None) == (
        md2.coSimulation is not None,
        md2.modelExchange is not None,
    )
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.unit) == ("time", "s")
    own = [v.name for v in md2.modelVariables if v.causality == "independent"]
    added = {time.name} if not own else set()
    if not own:  # FMI 3.0 requires one: added where the table has none
        assert time.valueReference not in {v.valueReference for v in md2.modelVariables}
    # One Float64 per event indicator, after the table's variables.
    indicators = [v.name for v in md3.modelVariables if v.name.startswith("event_indicator_")]
    assert indicators == [f"event_indicator_{k + 1}" for k in range(md2.numberOfEventIndicators)]
    assert [u.variable.name for u in md3.eventIndicators] == indicators
    v3 = {v.name: v for v in md3.modelVariables if v.name not in added | set(indicators)}
    assert list(v3) == [v.name for v in md2.modelVariables]
    for v in md2.modelVariables:
        w = v3[v.name]
        if w.type == "Enumeration":
            # FMI 2.0 declares an Enumeration as an Integer over its items (OSP libcosim drops
            # FMI 2.0 Enumerations), listing them in its description
            items = [(int(i.value), i.name) for i in w.declaredType.items]
            assert v.type == "Integer", v.name
            assert (int(v.min), int(v.max)) == (min(items)[0], max(items)[0]), v.name
            listing = ", ".join(f"{value} ({name})" for value, name in items)
            assert v.description == (f"{w.description} [an Integer here, the Enumeration {w.declaredType.name} "
                                     f"in FMI 3.0: {listing}]"), v.name
            assert (w.valueReference, w.causality, w.variability, w.initial, w.start) == (
                v.valueReference, v.causality, v.variability, v.initial, v.start), v.name
            continue
        assert (w.valueReference, w.causality, w.variability, w.initial, w.unit, w.min, w.max) == (
            v.valueReference,
            v.causality,
            v.variability,
            v.initial,
            v.unit,
            v.min,
            v.max,
        ), v.name
        assert w.type == types[v.type], v.name
        assert w.start == v.start, v.name
        if v.derivative is not None:
            assert w.derivative.name == v.derivative.name
        else:
            assert w.derivative is None
    for kind in ("outputs", "derivatives", "initialUnknowns"):
        u2, u3 = getattr(md2, kind), getattr(md3, kind)
        assert [u.variable.name for u in u3] == [u.variable.name for u in u2], kind
        for a, b in zip(u2, u3):
            assert [d.name for d in b.dependencies] == [d.name for d in a.dependencies], (kind, a.variable.name)
    assert [u.name for u in md3.unitDefinitions] == sorted(
        {u.name for u in md2.unitDefinitions} | {"s"}, key=[u.name for u in md3.unitDefinitions].index
    )


def _simulate(path, fmi_type, **kw):
    return simulate_fmu(path, fmi_type=fmi_type, start_values={"delta_e": 0.05}, stop_time=60.0,
                        output_interval=0.01, **kw)


def test_fmi3_plant_co_simulation_equals_fmi2_bit_for_bit(plant2, plant3):
    r2 = _simulate(plant2, "CoSimulation", step_size=0.01)
    r3 = _simulate(plant3, "CoSimulation", step_size=0.01)
    assert r3.dtype.names == r2.dtype.names and len(r3) == len(r2) == 6001
    assert np.ptp(r2["y_e"]) > 10.0, "the run must move the plant"
    for name in r2.dtype.names:
        assert np.array_equal(r3[name], r2[name]), name


def test_fmi3_plant_model_exchange_equals_fmi2_with_the_same_solver(plant2, plant3):
    r2 = _simulate(plant2, "ModelExchange", solver="CVode", relative_tolerance=1e-8)
    r3 = _simulate(plant3, "ModelExchange", solver="CVode", relative_tolerance=1e-8)
    assert r3.dtype.names == r2.dtype.names and len(r3) == len(r2)
    assert np.ptp(r2["y_e"]) > 10.0
    worst = max(float(np.max(np.abs(r3[n] - r2[n]))) for n in r2.dtype.names)
    print(f"FMI 3.0 vs FMI 2.0 Model Exchange (CVode): max |difference| {worst:.3g}")
    assert worst <= 1e-9
    # ... and close to co-simulation (RK4 at 10 ms): y_e reaches about 960 m, CVode's error
    # (rtol 1e-8) grows to about 1e-7 of that.
    cs = _simulate(plant3, "CoSimulation", step_size=0.01)
    assert np.max(np.abs(cs["y_e"] - r3["y_e"])) < 1e-6 * np.max(np.abs(cs["y_e"]))


def test_the_controller_offers_no_model_exchange(controller3, tmp_path):
    md = read_model_description(controller3)
    assert md.modelExchange is None
    unzipped = extract(controller3, unzipdir=str(tmp_path / "c"))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="me")
    messages = []
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    assert any("co-simulation FMU only" in m for m in messages), messages


def _slave(path, name, tmp_path, messages=None):
    md = read_model_description(path)
    unzipped = extract(path, unzipdir=str(tmp_path / name))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    if messages is None:
        fmu.instantiate()
    else:
        fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    return md, fmu


def test_nan_is_refused_with_a_message_naming_the_variable(plant3, tmp_path):
    messages = []
    md, fmu = _slave(plant3, "p", tmp_path, messages)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.enterInitializationMode(startTime=0.0, stopTime=10.0)
    fmu.exitInitializationMode()
    with pytest.raises(Exception):
        fmu.setFloat64([vr["delta_e"]], [float("nan")])
    assert any("fmi3SetFloat64" in m and "'delta_e'" in m and "finite" in m for m in messages), messages
    fmu.freeInstance()


def test_serialized_state_round_trip_through_fmpy(plant3, tmp_path):
    md, fmu = _slave(plant3, "p", tmp_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.setFloat64([vr["delta_e"]], [0.1])
    for i in range(100):
        fmu.doStep(i * 0.01, 0.01)
    state = fmu.getFMUState()
    data = fmu.serializeFMUState(state)
    fmu.freeFMUState(state)

    def run_on():
        for i in range(100, 200):
            fmu.doStep(i * 0.01, 0.01)
        return fmu.getFloat64([vr["y_e"], vr["theta"], vr["time"]])

    first = run_on()
    fmu.setFMUState(fmu.deserializeFMUState(data))
    assert fmu.getFloat64([vr["time"]]) == pytest.approx([1.0], abs=1e-12)
    assert run_on() == first
    fmu.terminate()
    fmu.freeInstance()


def _fmi3_closed_loop(plant_path, ctrl_path, tmp_path, stop_time, step):
    """A Gauss-Seidel master on fmpy.fmi3.FMU3Slave doing what auv_fmu.master.closed_loop does for
    FMI 2.0: connections by name (from the FMI 2.0 master's rule), the same communication points,
    the same initialization (plant outputs to the controller, the controller's outputs to the plant,
    in Initialization Mode) and per step: plant outputs -> controller inputs, controller outputs ->
    plant inputs, step plant, step controller."""
    pmd, plant = _slave(plant_path, "plant", tmp_path)
    cmd, ctrl = _slave(ctrl_path, "controller", tmp_path)
    ns = lambda md, label: SimpleNamespace(  # noqa: E731 - the shape master.connections reads
        label=label,
        variables={v.name: SimpleNamespace(name=v.name, causality=v.causality,
                                           type="Real" if v.type == "Float64" else v.type)
                   for v in md.modelVariables})
    sensors, actuators = master.connections(ns(pmd, "plant"), ns(cmd, "controller"))
    pvr = {v.name: v.valueReference for v in pmd.modelVariables}
    cvr = {v.name: v.valueReference for v in cmd.modelVariables}
    p_out = [v.name for v in pmd.modelVariables if v.causality == "output" and v.type == "Float64"]
    c_out = [v.name for v in cmd.modelVariables if v.causality == "output" and v.type == "Float64"]
    s_src, s_dst = [pvr[p] for p, _ in sensors], [cvr[c] for _, c in sensors]
    a_src, a_dst = [cvr[c] for c, _ in actuators], [pvr[p] for _, p in actuators]
    times = master.communication_points(0.0, stop_time, step)
    n = len(times) - 1
    rec_p, rec_c = np.zeros((n + 1, len(p_out))), np.zeros((n + 1, len(c_out)))
    p_all, c_all = [pvr[x] for x in p_out], [cvr[x] for x in c_out]
    plant.enterInitializationMode(startTime=times[0], stopTime=times[-1])
    ctrl.enterInitializationMode(startTime=times[0], stopTime=times[-1])
    ctrl.setFloat64(s_dst, plant.getFloat64(s_src))
    plant.setFloat64(a_dst, ctrl.getFloat64(a_src))
    plant.exitInitializationMode()
    ctrl.exitInitializationMode()
    for i in range(n + 1):
        ctrl.setFloat64(s_dst, plant.getFloat64(s_src))
        u = ctrl.getFloat64(a_src)
        rec_p[i] = plant.getFloat64(p_all)
        rec_c[i] = ctrl.getFloat64(c_all)
        if i == n:
            break
        plant.setFloat64(a_dst, u)
        h = times[i + 1] - times[i]
        for fmu in (plant, ctrl):
            event, terminate, early, last = fmu.doStep(times[i], h)
            assert not (event or terminate or early) and last == times[i] + h
    for fmu in (plant, ctrl):
        fmu.terminate()
        fmu.freeInstance()
    result = {"time": np.array(times)}
    result.update({"plant." + x: rec_p[:, k] for k, x in enumerate(p_out)})
    result.update({"controller." + x: rec_c[:, k] for k, x in enumerate(c_out)})
    return result


def test_fmi3_closed_loop_equals_the_fmi2_loop_bit_for_bit(plant2, controller2, plant3, controller3, tmp_path):
    r2 = master.closed_loop(plant2, controller2, stop_time=60.0, step=0.01)
    r3 = _fmi3_closed_loop(plant3, controller3, tmp_path, stop_time=60.0, step=0.01)
    assert set(r3) == set(r2)
    assert len(r3["time"]) == 6001
    # The loop dives from 0 to the command of 50 m.
    assert abs(r2["plant.y_e"][-1] - 50.0) < 1.0 and r2["plant.y_e"][0] == 0.0
    for key in r2:
        assert np.array_equal(r3[key], r2[key]), key


def test_a_fmi3_instance_is_not_an_fmi2_one(plant3, tmp_path):
    """One binary, two APIs: an FMI 3.0 instance handed to fmi2DoStep is refused, not misread."""
    md, fmu = _slave(plant3, "p", tmp_path)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    lib = ctypes.CDLL(str(Path(fmu.unzipDirectory) / "binaries" / "x86_64-linux" / "AuvDepthPlant.so"))
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert lib.fmi2DoStep(fmu.component, 0.0, 0.01, 1) == 3  # fmi2Error
    fmu.doStep(0.0, 0.01)  # the instance itself is unharmed
    fmu.freeInstance()
    shutil.rmtree(fmu.unzipDirectory, ignore_errors=True)


# ---------------------------------------------------------------------------
# The ported Reference FMUs (examples/) as FMI 3.0
# ---------------------------------------------------------------------------

PORTS = ("Dahlquist", "VanDerPol", "BouncingBall", "Stair")


@pytest.mark.parametrize("model", PORTS)
def test_fmi3_port_co_simulation_equals_fmi2_and_the_reference(model):
    """The reference CSVs of examples/<crate>/tests/data (FMI 2.0 and 3.0 Reference FMUs give the
    same results), through the FMI 3.0 API, and bit for bit the FMI 2.0 run of the same binary
    (Stair: the model stops at t = 9 s, fmi3DoStep says so with terminateSimulation)."""
    import test_reference_ports as ports

    names, data = ports.reference(model)
    md = read_model_description(_path(FMI3_DIR, model))
    kw = dict(fmi_type="CoSimulation", stop_time=float(md.defaultExperiment.stopTime),
              output_interval=float(md.defaultExperiment.stepSize), output=names[1:])
    r3 = simulate_fmu(_path(FMI3_DIR, model), **kw)
    r2 = simulate_fmu(_path(FMU_DIR, model), **kw)
    errors = ports.max_errors(r3, names, data)
    print(model, "FMI 3.0 CS", errors)
    assert max(errors.values()) <= ports.TOL, errors
    for n in names:
        assert np.array_equal(r3[n], r2[n]), n


@pytest.mark.parametrize("model", PORTS)
def test_fmi3_port_model_exchange_with_fmpys_euler_equals_fmi2_and_the_reference(model):
    import test_reference_ports as ports

    names, data = ports.reference(model)
    md = read_model_description(_path(FMI3_DIR, model))
    h = ports.SOLVER_STEP[model]
    kw = dict(fmi_type="ModelExchange", solver="Euler", stop_time=float(md.defaultExperiment.stopTime),
              step_size=h, output_interval=h, record_events=False, output=names[1:])
    r3 = simulate_fmu(_path(FMI3_DIR, model), **kw)
    r2 = simulate_fmu(_path(FMU_DIR, model), **kw)
    assert len(r3) == len(r2)
    for n in names:
        assert np.array_equal(r3[n], r2[n]), n
    every = round(float(md.defaultExperiment.stepSize) / h)
    r3 = r3[::every]
    if model == "Stair":
        data = data[:-1]  # FMPy stops at the terminating event without recording it
    errors = ports.max_errors(r3, names, data)
    print(model, "FMI 3.0 ME Euler", errors)
    assert max(errors.values()) <= ports.TOL, errors


def test_bouncing_ball_event_indicator_is_readable_as_its_variable(tmp_path):
    md = read_model_description(_path(FMI3_DIR, "BouncingBall"))
    unzipped = extract(_path(FMI3_DIR, "BouncingBall"), unzipdir=str(tmp_path / "bb"))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="BouncingBall", instanceName="bb")
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    z = (ctypes.c_double * 1)()
    fmu.getEventIndicators(z, 1)
    assert fmu.getFloat64([vr["event_indicator_1"]]) == list(z) == fmu.getFloat64([vr["h"]]) == [1.0]
    with pytest.raises(Exception):
        fmu.setFloat64([vr["event_indicator_1"]], [0.5])
    fmu.freeInstance()
