"""The closed loop with sensors, plant -> AuvSensors -> controller -> plant, as scripts/build_system.py
packages it (AuvDepthLoopSensors.ssp, AuvDepthLoopSensors-osp/, AuvDepthLoopSensors.fmu), run by
each importer: fmpy's simulate_ssp, the container FMU through fmpy's simulate_fmu, OSP libcosim on
the OSP folder (and the SSP file), Ecos on the SSP file, and checked by fmutool. Each run is
compared with the independent master of tests/fmpy_master.py (fmpy FMU2Slave calls, the sensors
FMU in the loop, the sensors' values of sensors-typical.json read from the FMU here):

* the importers whose step order the master replays give the same numbers bit for bit: fmpy's
  simulate_ssp (a Jacobi master whose connectors start at 0.0: init="none", time accumulated by
  += h), libcosim fixedStep (Jacobi, on libcosim's integer-nanosecond grid) and Ecos (Jacobi,
  time += h);
* the container (Gauss-Seidel, its own time grid) agrees with the Gauss-Seidel master within
  tolerances that grow with time, for the reason given at its test.

The sensors' samples are taken at t0 + k period within 1e-6 period, so round-off in a master's
time moves no sample: the noise each run sees is the same draw (seed, channel, k).
"""

import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import fmpy_master as fm

REPO_ROOT = Path(__file__).resolve().parents[1]
BUILD_SCRIPT = REPO_ROOT / "scripts" / "build_system.py"
H = 0.01
H_NS = 10_000_000
STOP = 60.0
SENSORS = fm.SENSORS
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
# the figures of ordinary AUV sensors, per sample (independent of the FMU's set)
TYPICAL_SIGMAS = {"y_e": 0.05, "dy_e": 0.02, "theta": math.radians(0.1), "omega_z1": math.radians(0.1), "v": 0.02}


@pytest.fixture(scope="module")
def typical(sensors_fmu):
    """The sensors' values the system files must carry: the FMU's sensors-typical.json."""
    with zipfile.ZipFile(sensors_fmu) as zf:
        data = json.loads(zf.read("resources/parameter-sets/sensors-typical.json"))
    for c, sigma in TYPICAL_SIGMAS.items():
        assert data[f"sigma_{c}"] == pytest.approx(sigma, rel=1e-12), c
    return data


@pytest.fixture(scope="module")
def built(bs, plant_fmu, controller_fmu, sensors_fmu, tmp_path_factory):
    out = tmp_path_factory.mktemp("system-sensors")
    ssp = out / f"{bs.SENSORS_SYSTEM_NAME}.ssp"
    fmu = out / f"{bs.SENSORS_SYSTEM_NAME}.fmu"
    ssd = bs.build_ssp(plant_fmu, controller_fmu, ssp, sensors_fmu=sensors_fmu)
    osp = bs.build_osp(plant_fmu, controller_fmu, out / bs.LOOP_SENSORS.osp_dir, sensors_fmu=sensors_fmu)
    problems = bs.build_container_fmu(plant_fmu, controller_fmu, fmu, sensors_fmu=sensors_fmu)
    return {"ssp": ssp, "ssd": ssd, "osp": osp, "fmu": fmu, "problems": problems}


def master(plant_fmu, controller_fmu, sensors_fmu, typical, times, **kwargs):
    return fm.closed_loop(plant_fmu, controller_fmu, times, sensors_fmu=sensors_fmu, sensors_start=typical,
                          record=("y_e", "theta", "dy_e"), **kwargs)


def settled_true_depth(time, y_e, target=50.0):
    return fm.settling_error(time, y_e, target=target)


# ---------------------------------------------------------------------------
# the files
# ---------------------------------------------------------------------------


def test_ssd_has_three_components_and_eleven_connections(built):
    system = built["ssd"].system
    comps = {e.name: e for e in system.elements}
    assert set(comps) == {"plant", "sensors", "controller"}
    assert comps["sensors"].source == "resources/AuvSensors.fmu"
    got = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in system.connections}
    want = ({("plant", n, "sensors", n) for n in SENSORS} | {("sensors", f"{n}_measured", "controller", n) for n in SENSORS}
            | {("controller", "delta_e", "plant", "delta_e")})
    assert got == want
    with zipfile.ZipFile(built["ssp"]) as zf:
        names = set(zf.namelist())
        assert {"resources/AuvDepthPlant.fmu", "resources/AuvSensors.fmu", "resources/NnDepthController.fmu"} <= names
        for comp in ("AuvDepthPlant", "AuvSensors", "NnDepthController"):
            with zipfile.ZipFile(io.BytesIO(zf.read(f"resources/{comp}.fmu"))) as inner:
                assert "modelDescription.xml" in inner.namelist()


def test_ssp_binds_the_sensors_typical_values(built, typical, sensors_fmu):
    """The system-level set holds sensors.<name> = sensors-typical.json's values (and the FMU's
    seed); the sensors component's own binding the same values without the prefix."""
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssv

    params = {p.name: p for p in built["ssd"].system.parameterBindings[0].parameterValues[0].parameters}
    for name, value in typical.items():
        assert float(params[f"sensors.{name}"].value) == value, name
    seed = {v.name: v for v in read_model_description(sensors_fmu).modelVariables}["seed"]
    assert params["sensors.seed"].type == "Integer" and int(params["sensors.seed"].value) == int(seed.start)
    assert "plant.v_0" in params and "controller.Gamma_ho" in params
    (sensors,) = [e for e in built["ssd"].system.elements if e.name == "sensors"]
    (binding,) = sensors.parameterBindings
    own = {p.name: float(p.value) for p in read_ssv(str(built["ssp"]), resource=binding.source).parameters}
    assert own == {n[len("sensors."):]: float(p.value) for n, p in params.items() if n.startswith("sensors.")}


def test_osp_file_holds_the_loop_and_the_sensors_values(built, typical):
    root = etree.parse(str(built["osp"])).getroot()
    sims = {s.get("name"): s for s in root.findall("osp:Simulators/osp:Simulator", OSP_NS)}
    assert sorted(sims) == ["controller", "plant", "sensors"]
    for s in sims.values():
        assert (built["osp"].parent / s.get("source")).is_file()
    initial = {iv.get("variable"): float(list(iv)[0].get("value"))
               for iv in sims["sensors"].findall("osp:InitialValues/osp:InitialValue", OSP_NS)}
    for name, value in typical.items():
        assert initial[name] == value, name
    assert len(root.findall("osp:Connections/osp:VariableConnection", OSP_NS)) == 11


def test_container_validates_and_carries_the_sensors_values(built, typical):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert built["problems"] == [] and validate_fmu(str(built["fmu"])) == []
    md = read_model_description(str(built["fmu"]), validate=True)
    assert "Gauss-Seidel" in md.description
    v = {x.name: x for x in md.modelVariables}
    for name, value in typical.items():
        assert v[name].causality == "parameter" and float(v[name].start) == value, name
    for n in SENSORS:
        assert v[n].causality == "output" and v[f"{n}_measured"].causality == "output"
    with zipfile.ZipFile(built["fmu"]) as zf:
        config = json.loads(zf.read("resources/container.json"))
    assert [c["name"] for c in config["components"]] == ["plant", "sensors", "controller"]
    assert len(config["connections"]) == 11


def test_fmutool_check_reports_no_problems_on_the_container(built):
    from test_fmutool import COMPLIANT, NO_SEMANTIC_ERROR, check, problems

    code, messages, raw = check(built["fmu"])
    assert problems(messages) == [], raw
    texts = [t for _, t in messages]
    assert COMPLIANT in texts and NO_SEMANTIC_ERROR in texts and code == 0, raw


def test_cli_writes_the_sensors_artefacts(bs, plant_fmu, tmp_path):
    """build_system.py writes the loop with sensors beside today's when AuvSensors.fmu is there."""
    import subprocess
    import sys

    fmu_dir = Path(plant_fmu).parent
    proc = subprocess.run([sys.executable, str(BUILD_SCRIPT), "--fmu-dir", str(fmu_dir), "--out-dir", str(tmp_path),
                           "--fmi", "2"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for name in ("AuvDepthLoop.ssp", "AuvDepthLoop.fmu", "AuvDepthLoopSensors.ssp", "AuvDepthLoopSensors.fmu"):
        assert (tmp_path / name).is_file(), name
    assert sorted(p.name for p in (tmp_path / "AuvDepthLoopSensors-osp").iterdir()) == [
        "AuvDepthPlant.fmu", "AuvSensors.fmu", "NnDepthController.fmu", "OspSystemStructure.xml"]


# ---------------------------------------------------------------------------
# fmpy: simulate_ssp and the container FMU
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ssp_run(built):
    from fmpy.ssp.simulation import simulate_ssp

    pset = built["ssd"].system.parameterBindings[0].parameterValues[0]
    return simulate_ssp(str(built["ssp"]), stop_time=STOP, step_size=H, parameter_set=pset)


def fmpy_ssp_grid(n):
    """simulate_ssp's communication points: time += h from 0 (round-off included)."""
    t, out = 0.0, [0.0]
    for _ in range(n):
        t += H
        out.append(t)
    return np.array(out)


@pytest.fixture(scope="module")
def ssp_master(plant_fmu, controller_fmu, sensors_fmu, typical, ssp_run):
    times = fmpy_ssp_grid(len(ssp_run))  # fmi2DoStep(t, h) with the constant h, as simulate_ssp calls it
    return master(plant_fmu, controller_fmu, sensors_fmu, typical, times, steps=np.full(len(times) - 1, H),
                  master="jacobi", init="none")


def test_simulate_ssp_equals_the_jacobi_master_bit_for_bit(ssp_run, ssp_master):
    """simulate_ssp's row at t holds the connectors after the step from t: the master's t + h."""
    r, ref = ssp_run, ssp_master
    assert np.array_equal(r["time"], ref["time"][:-1])
    for k, k_ref in (("plant.y_e", "plant.y_e"), ("plant.theta", "plant.theta"), ("plant.delta_e", "delta_e")):
        assert np.array_equal(r[k], ref[k_ref][1:]), f"{k}: max difference {np.max(np.abs(r[k] - ref[k_ref][1:])):.3e}"
    for n in SENSORS:  # the measurements the controller got for its step from t + h
        assert np.array_equal(r[f"controller.{n}"], ref[f"measured.{n}"][1:]), n
        assert np.array_equal(r[f"sensors.{n}_measured"], r[f"controller.{n}"]), n


def test_simulate_ssp_settles_with_noisy_measurements(ssp_run, typical):
    r = ssp_run
    err = settled_true_depth(r["time"], r["plant.y_e"])
    assert err <= 0.1, f"simulate_ssp with sensors: max |y_e - 50| over 50-60 s = {err:.4f} m"
    w = r["time"] >= 10.0
    noise = r["sensors.y_e_measured"][w][1:] - r["plant.y_e"][w][:-1]  # the sample of the input one step back
    assert abs(float(np.std(noise)) - typical["sigma_y_e"]) < 0.1 * typical["sigma_y_e"], float(np.std(noise))


@pytest.fixture(scope="module")
def container_run(built):
    from fmpy import simulate_fmu

    return simulate_fmu(str(built["fmu"]), stop_time=STOP, output_interval=H)


@pytest.fixture(scope="module")
def gauss_seidel(plant_fmu, controller_fmu, sensors_fmu, typical):
    return master(plant_fmu, controller_fmu, sensors_fmu, typical, fm.grid(STOP, H), master="gauss-seidel")


# The container steps on its own grid (its runtime's time, n * fixedStepSize), the master on
# i * h: the step sizes passed to fmi2DoStep differ in the last bit, and the plant's integration
# carries that along. The samples do not move (they are taken within 1e-6 period of their
# instant), and the default pitch cascade does not amplify the difference (measured: 7.0e-13 m
# over 0-60 s; the two-FMU container's 7.2e-8 m over 0-20 s was measured with the paper's
# chattering law). A tolerance of 1e-9 m over the whole run, 1e-6 of the noise's sigma.
CONTAINER_TOLERANCES = [(0.0, 60.0, 1e-9)]


@pytest.mark.parametrize("t0,t1,tol", CONTAINER_TOLERANCES)
def test_container_equals_the_gauss_seidel_master(container_run, gauss_seidel, t0, t1, tol):
    r, ref = container_run, gauss_seidel
    np.testing.assert_allclose(r["time"], ref["time"], rtol=0, atol=1e-9)
    err = fm.window_max(r["time"], r["y_e"] - ref["plant.y_e"], t0, t1)
    assert err <= tol, f"[{t0}, {t1}] s: container vs Gauss-Seidel master, max |y_e difference| {err:.3e} m"


def test_container_measurements_are_the_masters(container_run, gauss_seidel):
    """The same draws reach the controller: y_e_measured over 0-10 s equals the master's."""
    err = fm.window_max(container_run["time"], container_run["y_e_measured"] - gauss_seidel["measured.y_e"], 0.0, 10.0)
    assert err <= 1e-9, err


def test_container_is_not_a_jacobi_coupling(container_run, plant_fmu, controller_fmu, sensors_fmu, typical):
    """The comparison tells the schemes apart: a Jacobi master (the sensors' link is the same,
    delta_e one step late) is 1.8e-7 m away within 5 s (measured; 2.8e-3 m before the controller's
    measurement estimator, which leaves delta_e a direct function of dy_e and v only, so the two
    schemes now differ that little), two orders above the container's 1e-9 m tolerance."""
    jac = master(plant_fmu, controller_fmu, sensors_fmu, typical, fm.grid(5.0, H), master="jacobi")
    n = len(jac["time"])
    err = fm.window_max(jac["time"], container_run["y_e"][:n] - jac["plant.y_e"], 0.0, 5.0)
    assert err > 1e-8, f"the container is within {err:.3e} m of a Jacobi master"


def test_container_settles(container_run):
    err = settled_true_depth(container_run["time"], container_run["y_e"])
    assert err <= 0.1, f"container with sensors: max |y_e - 50| over 50-60 s = {err:.4f} m"


def test_the_noise_matters(plant_fmu, controller_fmu, sensors_fmu, typical, gauss_seidel):
    """Guard: the comparisons above see the sensors: the loop with perfect sensors is far from
    the one with sensors-typical (more than 1e-3 m within 10 s)."""
    perfect = fm.closed_loop(plant_fmu, controller_fmu, fm.grid(10.0, H), master="gauss-seidel")
    n = len(perfect["time"])
    err = float(np.max(np.abs(perfect["plant.y_e"] - gauss_seidel["plant.y_e"][:n])))
    assert err > 1e-3, err


# ---------------------------------------------------------------------------
# OSP libcosim
# ---------------------------------------------------------------------------


def libcosim_run(ex, stop_time=STOP):
    """Step a libcosim execution of the loop, recording after every step (no sample at t = 0)."""
    from libcosimpy.CosimObserver import CosimObserver

    def refs(s):
        return {v.name.decode(): v.reference for v in ex.slave_variables(s)}

    p, s, c = (ex.slave_index_from_instance_name(n) for n in ("plant", "sensors", "controller"))
    pv, sv, cv = refs(p), refs(s), refs(c)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)
    stop_ns = int(round(stop_time * 1e9))
    tn, rec = [0], []
    while tn[-1] < stop_ns:
        assert ex.step(), f"libcosim step failed at t = {tn[-1] / 1e9} s"
        tn.append(ex.status().current_time)
        rec.append(obs.last_real_values(p, [pv["y_e"], pv["theta"]]) + obs.last_real_values(c, [cv["delta_e"]])
                   + obs.last_real_values(s, [sv["y_e_measured"]]))
    rec = np.array(rec)
    tn = np.array(tn[1:], dtype=np.int64)
    return {"time_ns": tn, "time": tn / 1e9, "plant.y_e": rec[:, 0], "plant.theta": rec[:, 1], "delta_e": rec[:, 2],
            "measured.y_e": rec[:, 3]}


@pytest.fixture(scope="module")
def osp_run(built):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    return libcosim_run(CosimExecution.from_osp_config_file(str(built["osp"])))


def test_osp_loop_in_libcosim_equals_the_jacobi_master_on_its_grid(osp_run, plant_fmu, controller_fmu, sensors_fmu,
                                                                    typical):
    r = osp_run
    assert np.all(np.diff(np.concatenate([[0], r["time_ns"]])) == H_NS)
    ref = master(plant_fmu, controller_fmu, sensors_fmu, typical, np.concatenate([[0.0], r["time"]]), master="jacobi")
    for k in ("plant.y_e", "plant.theta", "delta_e", "measured.y_e"):
        err = float(np.max(np.abs(r[k] - ref[k][1:])))
        assert err == 0.0, f"{k}: libcosim vs fmpy Jacobi master, max difference {err:.3e}"
    assert settled_true_depth(r["time"], r["plant.y_e"]) <= 0.1


def test_ssp_file_in_libcosim_equals_the_osp_run(built, osp_run):
    """libcosim's SSP loader applies the sensors component's ParameterBinding (not the
    system-level one; the other components' values there are their defaults): the same run."""
    from libcosimpy.CosimExecution import CosimExecution

    r = libcosim_run(CosimExecution.from_ssp_file(str(built["ssp"]), step_size=H_NS))
    assert np.array_equal(r["time_ns"], osp_run["time_ns"])
    for k in ("plant.y_e", "plant.theta", "delta_e", "measured.y_e"):
        assert np.array_equal(r[k], osp_run[k]), k


# ---------------------------------------------------------------------------
# Ecos
# ---------------------------------------------------------------------------


def test_ssp_file_in_ecos_equals_the_jacobi_master(built, plant_fmu, controller_fmu, sensors_fmu, typical):
    try:
        from ecospy import EcosLib, EcosSimulation
    except (ImportError, OSError) as exc:  # pragma: no cover - depends on the machine
        pytest.skip(f"ecospy cannot be imported: {exc}")
    EcosLib.set_log_level("warn")
    sim = EcosSimulation(ssp_path=str(built["ssp"]), step_size=H)
    names = ["plant::y_e", "plant::theta", "controller::delta_e", "sensors::y_e_measured"]
    # Ecos reads the sensors component's ParameterBinding as a parameter set named after its SSV
    # (not the system-level one); without it the sensors would be perfect (measured: the
    # master with perfect sensors is then the bit-for-bit match)
    assert sim.init(parameter_set="sensors-typical")
    assert sim.get_real("sensors::sigma_y_e") == typical["sigma_y_e"]
    times, rec = [], []
    try:
        for i in range(int(round(STOP / H)) + 1):
            if i:
                sim.step()
            times.append(sim.get_time())
            rec.append([sim.get_real(n) for n in names])
        sim.terminate()
    finally:
        sim.free()
    rec, times = np.array(rec), np.array(times)
    ref = master(plant_fmu, controller_fmu, sensors_fmu, typical, times, steps=np.full(len(times) - 1, H),
                 master="jacobi")
    # Ecos's get_real reads after the connections were copied: delta_e is the master's delta_e_now
    for j, k in enumerate(("plant.y_e", "plant.theta", "delta_e_now", "measured.y_e")):
        err = float(np.max(np.abs(rec[:, j] - ref[k])))
        assert err == 0.0, f"{k}: Ecos vs fmpy Jacobi master, max difference {err:.3e}"
    assert settled_true_depth(times, rec[:, 0]) <= 0.1


# ---------------------------------------------------------------------------
# auv_fmu.master's three-FMU loop (closed_loop(sensors=...))
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_auv_fmu_master_equals_the_independent_master(cosim, plant_fmu, controller_fmu, sensors_fmu, typical,
                                                      gauss_seidel, scheme):
    """The project's master with sensors= gives the independent master's run bit for bit over 60 s
    (so every importer above agrees with it as with the independent one)."""
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=STOP, step=H, master=scheme, sensors=sensors_fmu,
                          sensors_start=typical)
    ref = gauss_seidel if scheme == "gauss-seidel" else master(plant_fmu, controller_fmu, sensors_fmu, typical,
                                                               fm.grid(STOP, H), master="jacobi")
    assert np.array_equal(r["time"], ref["time"])
    for k, k_ref in (("plant.y_e", "plant.y_e"), ("plant.theta", "plant.theta"), ("controller.delta_e", "delta_e")):
        assert np.array_equal(r[k], ref[k_ref]), f"{k}: max difference {np.max(np.abs(r[k] - ref[k_ref])):.3e}"


def test_container_equals_the_auv_fmu_gauss_seidel_master(cosim, container_run, plant_fmu, controller_fmu,
                                                          sensors_fmu, typical):
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=STOP, step=H, master="gauss-seidel",
                          sensors=sensors_fmu, sensors_start=typical)
    err = fm.window_max(container_run["time"], container_run["y_e"] - r["plant.y_e"], 0.0, STOP)
    assert err <= 1e-9, f"container vs auv_fmu.master Gauss-Seidel: {err:.3e} m"
