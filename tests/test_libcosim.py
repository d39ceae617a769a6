"""The FMUs in an independent importer: OSP libcosim (libcosimpy 0.0.6).

* the plant alone, driven through libcosim's override manipulator, against fmpy's simulate_fmu;
* the closed loop from the OspSystemStructure.xml that scripts/build_system.py writes
  (libcosim's OSP loader, fixedStep algorithm), from the SSP file, and with libcosim's ECCO
  adaptive-step algorithm, against the independent fmpy master of tests/fmpy_master.py;
* error paths: libcosim aborts the whole process (std::terminate on a cosim::error) when an FMU
  returns fmi2Error during initialization, so those run in a child process.

libcosim's fixedStep algorithm is a Jacobi master (all simulators step, then the connections
are copied). It counts time in integer nanoseconds and passes t_i = n_i / 1e9 and
h_i = t_i+1 - t_i to fmi2DoStep. Replayed on that grid, the fmpy Jacobi master gives the same
numbers bit for bit; on the grid i * 0.01 s the step sizes differ in the last bit, and the
chattering of the paper's law (delta_e switches between +-30 deg almost every step once
settled) amplifies those 1e-16 differences: measured max |y_e difference| 3e-13 m over
0-10 s, 4.5e-12 m over 0-20 s, 3e-6 m over 20-40 s, 8.8e-3 m over 40-60 s (the tolerances
below leave a factor of 5 to 300). A Gauss-Seidel master differs by 0.2 m within 5 s.
"""

import math
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import fmpy_master as fm  # noqa: E402

from libcosimpy.CosimAlgorithm import CosimAlgorithm, EccoParams  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

log_output_level(CosimLogLevel.WARNING)

REPO_ROOT = Path(__file__).resolve().parents[1]
OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
H = 0.01
H_NS = 10_000_000
STOP = 60.0
DELTA_5 = math.radians(5.0)

# Closed loop, libcosim fixedStep vs the fmpy Jacobi master on the grid i*h (see the docstring)
NOMINAL_GRID_TOLERANCES = [(0.0, 10.0, 1e-9), (0.0, 20.0, 1e-8), (20.0, 40.0, 1e-3), (40.0, 60.0, 0.05)]


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


def references(ex, slave):
    return {v.name.decode(): v.reference for v in ex.slave_variables(slave)}


def run_loop(ex, stop_time=STOP):
    """Step a libcosim execution of the closed loop until stop_time, recording after every step
    (libcosim initializes the FMUs in its first step, so there is no sample at t = 0).
    Returns {"time_ns", "time" (t_1 .. t_n), "plant.y_e", "plant.theta", "delta_e"}; delta_e is
    the controller's output at t_i, which the Jacobi transfer gives the plant over [t_i, t_i+1]."""
    p = ex.slave_index_from_instance_name("plant")
    c = ex.slave_index_from_instance_name("controller")
    assert p is not None and c is not None, "the execution has no slaves named plant and controller"
    pv, cv = references(ex, p), references(ex, c)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)
    stop_ns = int(round(stop_time * 1e9))
    tn, rec = [0], []
    while tn[-1] < stop_ns:
        assert ex.step(), f"libcosim step failed at t = {tn[-1] / 1e9} s"
        t = ex.status().current_time
        assert t > tn[-1], "libcosim time did not advance"
        tn.append(t)
        rec.append(obs.last_real_values(p, [pv["y_e"], pv["theta"]]) + obs.last_real_values(c, [cv["delta_e"]]))
    rec = np.array(rec)
    tn = np.array(tn[1:], dtype=np.int64)
    return {"time_ns": tn, "time": tn / 1e9, "plant.y_e": rec[:, 0], "plant.theta": rec[:, 1], "delta_e": rec[:, 2]}


def master_on_grid_of(run, plant_fmu, controller_fmu, master="jacobi", **kwargs):
    """The fmpy master on the communication points of a libcosim run (t = n / 1e9 with t_0 = 0,
    h_i = t_i+1 - t_i as libcosim computes them); rows 1.. line up with the run's samples."""
    times = np.concatenate([[0.0], run["time"]])
    r = fm.closed_loop(plant_fmu, controller_fmu, times, master=master, **kwargs)
    return {k: v[1:] for k, v in r.items()}


def doublet(t):
    """+5 deg over [1, 3) s, -5 deg over [3, 5) s, else 0 (the plant's open-loop test input)."""
    if 1.0 <= t + 1e-9 < 3.0:
        return DELTA_5
    if 3.0 <= t + 1e-9 < 5.0:
        return -DELTA_5
    return 0.0


DOUBLET_SIGNAL = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, DELTA_5), (3.0, DELTA_5), (3.0, -DELTA_5),
                           (5.0, -DELTA_5), (5.0, 0.0), (10.0, 0.0)], dtype=[("time", float), ("delta_e", float)])


def plant_doublet_in_libcosim(plant_fmu, stop_time=10.0, initial=None):
    """The plant alone in libcosim (fixed step H), delta_e set through the override manipulator
    before each step. Returns (times t_1..t_n, y_e)."""
    ex = CosimExecution.from_step_size(H_NS)
    p = ex.add_local_slave(CosimLocalSlave(fmu_path=str(plant_fmu), instance_name="plant"))
    pv = references(ex, p)
    for name, value in (initial or {}).items():
        assert ex.real_initial_value(p, pv[name], float(value))
    manipulator = CosimManipulator.create_override()
    assert ex.add_manipulator(manipulator)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)
    n = int(round(stop_time / H))
    times, y_e = [], []
    for i in range(n):
        t = ex.status().current_time / 1e9
        assert manipulator.slave_real_values(p, [pv["delta_e"]], [doublet(t)])
        assert ex.step()
        times.append(ex.status().current_time / 1e9)
        y_e.append(obs.last_real_values(p, [pv["y_e"]])[0])
    return np.array(times), np.array(y_e)


# ---------------------------------------------------------------------------
# fixtures
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def built(bs, plant_fmu, controller_fmu, tmp_path_factory):
    """The OSP folder and the SSP file, written by scripts/build_system.py into a temporary dir."""
    out = tmp_path_factory.mktemp("importers")
    osp = bs.build_osp(plant_fmu, controller_fmu, out / bs.OSP_DIR)
    ssp = out / f"{bs.SYSTEM_NAME}.ssp"
    bs.build_ssp(plant_fmu, controller_fmu, ssp)
    return {"osp": osp, "ssp": ssp, "bs": bs}


@pytest.fixture(scope="module")
def osp_run(built):
    return run_loop(CosimExecution.from_osp_config_file(str(built["osp"])))


@pytest.fixture(scope="module")
def jacobi_nominal(plant_fmu, controller_fmu):
    return fm.closed_loop(plant_fmu, controller_fmu, fm.grid(STOP, H), master="jacobi")


@pytest.fixture(scope="module")
def gauss_seidel_nominal(plant_fmu, controller_fmu):
    return fm.closed_loop(plant_fmu, controller_fmu, fm.grid(STOP, H), master="gauss-seidel")


# ---------------------------------------------------------------------------
# (a) the plant alone
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fmpy_doublet(plant_fmu):
    from fmpy import simulate_fmu

    return simulate_fmu(plant_fmu, stop_time=10.0, step_size=H, output_interval=H, input=DOUBLET_SIGNAL,
                        output=["y_e"])


def test_plant_doublet_in_libcosim_equals_fmpy(plant_fmu, fmpy_doublet):
    """Measured: max |y_e difference| 1.1e-14 m over 10 s (y_e(10 s) = 12.53 m)."""
    times, y_e = plant_doublet_in_libcosim(plant_fmu)
    ref = fmpy_doublet
    assert len(times) == len(ref) - 1
    np.testing.assert_allclose(times, ref["time"][1:], rtol=0, atol=1e-12)
    assert ref["y_e"][-1] > 10.0, "the doublet should have taken the vehicle below 10 m"
    err = float(np.max(np.abs(y_e - ref["y_e"][1:])))
    assert err <= 1e-9, f"libcosim vs fmpy: max |y_e difference| = {err:.3e} m"


def test_plant_comparison_detects_a_changed_coefficient(plant_fmu, fmpy_doublet):
    """The comparison above can fail: k29 changed by 1 % in libcosim only moves y_e by far more
    than its tolerance (measured 0.014 m)."""
    from fmpy import read_model_description

    k29 = float({v.name: v for v in read_model_description(plant_fmu).modelVariables}["k29"].start)
    _, y_e = plant_doublet_in_libcosim(plant_fmu, initial={"k29": 1.01 * k29})
    err = float(np.max(np.abs(y_e - fmpy_doublet["y_e"][1:])))
    assert err > 1e-4, f"a 1 % change of k29 moved y_e by only {err:.3e} m"


# ---------------------------------------------------------------------------
# (b) the closed loop from the OspSystemStructure.xml of scripts/build_system.py
# ---------------------------------------------------------------------------


def test_osp_file_describes_the_closed_loop(built, plant_fmu, controller_fmu):
    from fmpy import read_model_description

    path = built["osp"]
    root = etree.parse(str(path)).getroot()
    assert root.tag == "{%s}OspSystemStructure" % OSP_NS["osp"] and root.get("version") == "0.1"
    assert float(root.findtext("osp:BaseStepSize", namespaces=OSP_NS)) == H
    assert float(root.findtext("osp:StartTime", namespaces=OSP_NS)) == 0.0
    assert root.findtext("osp:Algorithm", namespaces=OSP_NS) == "fixedStep"
    sims = {s.get("name"): s for s in root.findall("osp:Simulators/osp:Simulator", OSP_NS)}
    assert sorted(sims) == ["controller", "plant"]
    for name, fmu in (("plant", plant_fmu), ("controller", controller_fmu)):
        source = path.parent / sims[name].get("source")
        assert source.is_file(), f"{name}: {source} is missing"
        assert source.read_bytes() == Path(fmu).read_bytes(), f"{name}: {source} is not a copy of {fmu}"
    got = set()
    for conn in root.findall("osp:Connections/osp:VariableConnection", OSP_NS):
        a, b = conn.findall("osp:Variable", OSP_NS)
        got.add((a.get("simulator"), a.get("name"), b.get("simulator"), b.get("name")))
    want = {("plant", n, "controller", n) for n in fm.SENSORS} | {("controller", "delta_e", "plant", "delta_e")}
    assert got == want

    # InitialValues: the FMUs' defaults, which are the case study's values
    mds = {"plant": read_model_description(plant_fmu), "controller": read_model_description(controller_fmu)}
    initial = {}
    for name, sim in sims.items():
        variables = {v.name: v for v in mds[name].modelVariables}
        for iv in sim.findall("osp:InitialValues/osp:InitialValue", OSP_NS):
            (typed,) = list(iv)
            var = variables[iv.get("variable")]
            typ = etree.QName(typed).localname
            assert typ == var.type, f"{name}.{var.name}: {typ}, the FMU says {var.type}"
            value = typed.get("value")
            if typ == "Boolean":
                assert value == str(var.start).lower()
                value = value == "true"
            else:
                assert float(value) == float(var.start), f"{name}.{var.name} = {value}, default {var.start}"
                value = float(value)
            initial[f"{name}.{var.name}"] = value
    paper = {"plant.v_0": 30.0, "controller.Gamma_ho": 5.0, "controller.Gamma_ih": 0.2, "controller.Gamma_k": 0.05,
             "controller.lambda": 4.0, "controller.epsilon": 0.3, "controller.hidden": 10.0,
             "controller.y_cmd": 50.0, "controller.known_terms": False}
    for key, value in paper.items():
        assert initial.get(key) == value, f"{key}: {initial.get(key)!r}, the case study has {value!r}"


def test_osp_loop_in_libcosim_settles_at_50_m(osp_run):
    r = osp_run
    assert r["time_ns"][0] == H_NS and r["time_ns"][-1] == int(STOP * 1e9)
    assert np.all(np.diff(r["time_ns"]) == H_NS), "libcosim did not keep the base step of 10 ms"
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        assert np.all(np.isfinite(r[k])), k
    err = fm.settling_error(r["time"], r["plant.y_e"])
    assert err <= 0.1, f"libcosim: max |y_e - 50| over 50-60 s = {err:.4f} m"
    assert float(np.max(np.abs(r["plant.theta"]))) < math.radians(45.0)
    assert float(np.max(np.abs(r["delta_e"]))) <= math.radians(30.0) + 1e-12
    y10 = float(r["plant.y_e"][r["time_ns"] == 10 * 10**9][0])
    assert 25.0 < y10 < 35.0, f"y_e(10 s) = {y10:.2f} m (the case study: about 29.7 m)"


def test_osp_loop_equals_the_jacobi_master_on_libcosims_time_grid(osp_run, plant_fmu, controller_fmu):
    """Same communication points as libcosim: the fmpy Jacobi master reproduces libcosim's run
    over the whole 60 s (measured: bit for bit), chattering and all."""
    ref = master_on_grid_of(osp_run, plant_fmu, controller_fmu)
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        err = float(np.max(np.abs(osp_run[k] - ref[k])))
        assert err <= 1e-12, f"{k}: libcosim vs fmpy Jacobi master, max difference {err:.3e}"


@pytest.mark.parametrize("t0,t1,tol", NOMINAL_GRID_TOLERANCES)
def test_osp_loop_agrees_with_the_jacobi_master_on_the_nominal_grid(osp_run, jacobi_nominal, t0, t1, tol):
    """On the grid i * 10 ms the step sizes differ from libcosim's in the last bit; the
    chattering amplifies that, so the tolerance grows with time (module docstring)."""
    ref = jacobi_nominal
    np.testing.assert_allclose(osp_run["time"], ref["time"][1:], rtol=0, atol=1e-12)
    err = fm.window_max(osp_run["time"], osp_run["plant.y_e"] - ref["plant.y_e"][1:], t0, t1)
    assert err <= tol, f"[{t0}, {t1}] s: max |y_e difference| = {err:.3e} m > {tol:g} m"


def test_osp_loop_settles_like_the_jacobi_master(osp_run, jacobi_nominal):
    """Both settle within 0.1 m of 50 m, and their mean depths over 50-60 s agree within 0.02 m
    (measured: max |y_e - 50| 0.029 m and 0.032 m, means 0.003 m apart)."""
    w = osp_run["time"] >= 50.0
    ref = jacobi_nominal["plant.y_e"][1:][w]
    assert fm.settling_error(jacobi_nominal["time"], jacobi_nominal["plant.y_e"]) <= 0.1
    diff = abs(float(np.mean(osp_run["plant.y_e"][w])) - float(np.mean(ref)))
    assert diff <= 0.02, f"mean y_e over 50-60 s: libcosim vs fmpy Jacobi differ by {diff:.4f} m"


def test_libcosim_fixed_step_is_a_jacobi_not_a_gauss_seidel_master(osp_run, jacobi_nominal, gauss_seidel_nominal):
    """The comparison tells the coupling schemes apart: within 5 s the Gauss-Seidel master is
    1.8e-7 m away from libcosim with the pitch cascade (its measurement estimator passes the sensors
    to delta_e only through its states: 3e-3 m with estimator = false, 0.198 m with the paper's
    chattering law), the Jacobi master 2.5e-14 m."""
    t, y = osp_run["time"], osp_run["plant.y_e"]
    gs = fm.window_max(t, y - gauss_seidel_nominal["plant.y_e"][1:], 0.0, 5.0)
    jac = fm.window_max(t, y - jacobi_nominal["plant.y_e"][1:], 0.0, 5.0)
    assert gs > 1e-8, f"libcosim is within {gs:.3e} m of the Gauss-Seidel master"
    assert jac <= 1e-9


def test_osp_initial_values_reach_the_fmus(built, plant_fmu, controller_fmu):
    """libcosim applies the file's InitialValues: the same file with y_cmd = 30 m dives to 30 m."""
    text = built["osp"].read_text(encoding="utf-8")
    old = '<InitialValue variable="y_cmd"><Real value="50.0"/></InitialValue>'
    assert old in text
    changed = built["osp"].parent / "OspSystemStructure_y_cmd_30.xml"
    changed.write_text(text.replace(old, old.replace("50.0", "30.0")), encoding="utf-8")
    try:
        r = run_loop(CosimExecution.from_osp_config_file(str(changed)))
    finally:
        changed.unlink()
    err = fm.settling_error(r["time"], r["plant.y_e"], target=30.0)
    assert err <= 0.5, f"y_cmd = 30: max |y_e - 30| over 50-60 s = {err:.4f} m"
    ref = master_on_grid_of(r, plant_fmu, controller_fmu, controller_start={"y_cmd": 30.0})
    assert float(np.max(np.abs(r["plant.y_e"] - ref["plant.y_e"]))) <= 1e-12


def test_structure_is_a_libcosim_variable_written_in_the_osp_file(built, controller_fmu):
    """FMI 2.0 declares structure an Integer (libcosim drops Enumerations): libcosim lists it, and
    the OSP file sets it (1, the default pitch cascade), where a user selects the paper's law."""
    ex = CosimExecution.from_osp_config_file(str(built["osp"]))
    c = ex.slave_index_from_instance_name("controller")
    (v,) = [v for v in ex.slave_variables(c) if v.name.decode() == "structure"]
    assert v.type == 1  # libcosim's variable_type: 0 real, 1 integer, 2 string, 3 boolean
    assert '<InitialValue variable="structure"><Integer value="1"/></InitialValue>' in built["osp"].read_text()


def test_an_osp_file_with_structure_2_runs_the_papers_law(built, plant_fmu, controller_fmu, osp_run):
    """The OSP file with structure = 2: libcosim runs the paper's depth law, the same bits as
    fmpy's FMU2Slave calls with the start value structure = 2 on libcosim's grid, far from the
    default cascade's run."""
    text = built["osp"].read_text(encoding="utf-8")
    old = '<InitialValue variable="structure"><Integer value="1"/></InitialValue>'
    changed = built["osp"].parent / "OspSystemStructure_structure_2.xml"
    changed.write_text(text.replace(old, old.replace('value="1"', 'value="2"')), encoding="utf-8")
    try:
        ex = CosimExecution.from_osp_config_file(str(changed))
        c = ex.slave_index_from_instance_name("controller")
        cv = references(ex, c)
        obs_k = CosimObserver.create_last_value()
        assert ex.add_observer(obs_k)
        r = run_loop(ex, stop_time=20.0)
        k_hat_t = obs_k.last_real_values(c, [cv["k_hat_t"]])[0]
    finally:
        changed.unlink()
    ref = master_on_grid_of(r, plant_fmu, controller_fmu, controller_start={"structure": 2})
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        assert np.array_equal(r[k], ref[k]), f"{k}: max difference {np.max(np.abs(r[k] - ref[k])):.3e}"
    assert k_hat_t == 0.0126885  # the depth law reports the cascade's k_hat_t at its prior (k39_prior)
    n = len(r["time"])
    assert float(np.max(np.abs(r["delta_e"] - osp_run["delta_e"][:n]))) > 1e-2, "structure = 2 changed nothing"


# ---------------------------------------------------------------------------
# (c) the SSP file through libcosim's SSP loader
# ---------------------------------------------------------------------------


def test_ssp_file_in_libcosim_equals_the_osp_run(built, osp_run):
    """libcosim loads AuvDepthLoop.ssp (step 10 ms) and runs the same loop as from the OSP file.
    (libcosim does not apply the SSD's system-level ParameterBinding; its values are the FMUs'
    defaults, so the run is the same.)"""
    ex = CosimExecution.from_ssp_file(str(built["ssp"]), step_size=H_NS)
    assert ex.num_slaves() == 2
    r = run_loop(ex)
    assert np.array_equal(r["time_ns"], osp_run["time_ns"])
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        err = float(np.max(np.abs(r[k] - osp_run[k])))
        assert err <= 1e-12, f"{k}: SSP vs OSP run in libcosim differ by {err:.3e}"
    assert fm.settling_error(r["time"], r["plant.y_e"]) <= 0.1


# ---------------------------------------------------------------------------
# ECCO: libcosim's adaptive-step algorithm
# ---------------------------------------------------------------------------


def test_ecco_adaptive_steps_equal_the_jacobi_master_replaying_them(plant_fmu, controller_fmu):
    """ECCO adapts the step from the energy residual of declared power bonds. The loop has no
    physical power bond, so (dy_e, delta_e) is declared as one only to make ECCO vary the step
    (without a bond it keeps the initial step). libcosim then takes steps of 1 to 10 ms; the fmpy
    Jacobi master on the same communication points gives the same y_e (measured: bit for bit)."""
    params = EccoParams(step_size=H, min_step_size=1e-3, max_step_size=0.05)
    algorithm = CosimAlgorithm.create_ecco_algorithm(params)
    ex = CosimExecution.from_algorithm(algorithm)
    p = ex.add_local_slave(CosimLocalSlave(fmu_path=str(plant_fmu), instance_name="plant"))
    c = ex.add_local_slave(CosimLocalSlave(fmu_path=str(controller_fmu), instance_name="controller"))
    pv, cv = references(ex, p), references(ex, c)
    for n in fm.SENSORS:
        assert ex.connect_real_variables(p, pv[n], c, cv[n]) == 0
    assert ex.connect_real_variables(c, cv["delta_e"], p, pv["delta_e"]) == 0
    assert algorithm.add_power_bond(p, pv["dy_e"], pv["delta_e"], c, cv["delta_e"], cv["dy_e"]) == 0
    r = run_loop(ex)
    steps = np.diff(np.concatenate([[0], r["time_ns"]]))
    assert len(np.unique(steps)) > 1, "ECCO kept a constant step"
    assert steps.min() >= 10**6 - 1 and steps.max() <= 5 * 10**7 + 1
    assert fm.settling_error(r["time"], r["plant.y_e"]) <= 0.1
    ref = master_on_grid_of(r, plant_fmu, controller_fmu)
    err = float(np.max(np.abs(r["plant.y_e"] - ref["plant.y_e"])))
    assert err <= 1e-12, f"ECCO run vs fmpy Jacobi master on its grid: max |y_e difference| = {err:.3e} m"


# ---------------------------------------------------------------------------
# (d) error paths, in a child process
# ---------------------------------------------------------------------------

CHILD = textwrap.dedent("""
    import sys
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave
    from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
    log_output_level(CosimLogLevel.WARNING)
    fmu, var, typ, value, steps = sys.argv[1:6]
    ex = CosimExecution.from_step_size(10_000_000)
    s = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="unit"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(s)}[var]
    ok = ex.real_initial_value(s, vr, float(value)) if typ == "Real" else ex.integer_initial_value(s, vr, int(value))
    assert ok
    print("INITIAL VALUE SET", flush=True)
    ok = ex.step(int(steps))
    print(f"STEPPED ok={ok} t_ns={ex.status().current_time}", flush=True)
""")


def run_child(fmu, var, typ, value, steps=100):
    return subprocess.run([sys.executable, "-c", CHILD, str(fmu), var, typ, repr(value), str(steps)],
                          capture_output=True, text=True, timeout=120, cwd=REPO_ROOT)


@pytest.mark.parametrize("which,var,typ,value,message", [
    # Rules across parameters (a value outside its own range is refused by the set already).
    ("plant", "delta_rate_max", "Real", 0.5, "fmi2ExitInitializationMode: delta_rate_max = 0.5 rad/s rejected"),
    ("controller", "k_hat_start", "Real", 1.0, "fmi2ExitInitializationMode: k_hat_start = 1 is outside"),
    # structure is an FMI 2.0 Integer over its items: libcosim sets it, the FMU refuses a non-item
    ("controller", "structure", "Integer", 3,
     "fmi2SetInteger: 'structure' = 3 is not one of the items of Structure: 1 (pitch_cascade), 2 (depth)"),
])
def test_initialization_error_aborts_the_libcosim_process_with_the_fmus_message(
        plant_fmu, controller_fmu, which, var, typ, value, message):
    fmu = plant_fmu if which == "plant" else controller_fmu
    proc = run_child(fmu, var, typ, value)
    assert "INITIAL VALUE SET" in proc.stdout, proc.stdout + proc.stderr
    assert "STEPPED" not in proc.stdout, "libcosim went on after the FMU's fmi2Error"
    assert proc.returncode == -signal.SIGABRT, f"child exit {proc.returncode}: {proc.stderr}"
    assert message in proc.stderr, proc.stderr
    assert "Model error" in proc.stderr  # libcosim's cosim::error carries the FMU's message


def test_a_good_structure_lets_the_same_child_run(controller_fmu):
    """The same child with structure = 2 (an item) steps 1 s and exits 0, and libcosim no longer
    warns that it drops the variable."""
    proc = run_child(controller_fmu, "structure", "Integer", 2)
    assert proc.returncode == 0, proc.stderr
    assert "STEPPED ok=True t_ns=1000000000" in proc.stdout
    assert "will be ignored" not in proc.stdout + proc.stderr


def test_a_good_initial_value_lets_the_same_child_run(plant_fmu):
    """The harness above tells an abort from a run: v_0 = 25 m/s steps 1 s and exits 0."""
    proc = run_child(plant_fmu, "v_0", "Real", 25.0)
    assert proc.returncode == 0, proc.stderr
    assert "STEPPED ok=True t_ns=1000000000" in proc.stdout
    assert "rejected" not in proc.stderr


def test_a_step_error_stops_libcosim_at_the_failing_step(plant_fmu):
    """A step that drives v to zero (k18 = -1000 m/s^2 of deceleration) fails with fmi2Error and
    the FMU's message; libcosim reports the failed step (no abort) and stays at the last good
    communication point, 0.02 s."""
    proc = run_child(plant_fmu, "k18", "Real", -1000.0)
    assert proc.returncode == 0, proc.stderr
    assert "STEPPED ok=False t_ns=20000000" in proc.stdout, proc.stdout
    log = proc.stdout + proc.stderr  # libcosim's log goes to stdout
    assert "fmi2DoStep: at t = 0.02: speed v = " in log and "reached zero or below" in log, log


def test_the_parent_survives_the_aborted_children(plant_fmu, fmpy_doublet):
    """After the children aborted, libcosim in this process still runs the plant correctly."""
    _, y_e = plant_doublet_in_libcosim(plant_fmu, stop_time=2.0)
    err = float(np.max(np.abs(y_e - fmpy_doublet["y_e"][1:201])))
    assert err <= 1e-9 and y_e[-1] > 0.5
