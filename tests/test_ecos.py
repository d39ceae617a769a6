"""The FMUs in an independent importer: Ecos (ecospy 0.7.2), through its Python API only (the
wheel's helper executables ecos and proxyfmu lack the execute bit, so no out-of-process FMUs).

* the plant alone against fmpy's simulate_fmu;
* the closed loop, connected through Ecos's API and loaded from the SSP file, against the
  independent fmpy master of tests/fmpy_master.py;
* what Ecos does with an FMU's fmi2Error (it logs it and goes on), in a child process.

Ecos is a Jacobi master (all models step, then the connections are copied) with time kept as a
double: t_i+1 = t_i + h, fmi2DoStep(t_i, h). Replayed on that grid, the fmpy Jacobi master
reproduces Ecos's run bit for bit. On the grid i * 10 ms the communication points differ in the
last bits (t = 59.99999999999663 s at the end), and the chattering of the paper's law amplifies
that: measured max |y_e difference| 1.0e-12 m over 0-10 s, 4.9e-12 m over 0-20 s, 1.5e-6 m
over 20-40 s, 5.2e-3 m over 40-60 s.
"""

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import fmpy_master as fm  # noqa: E402

try:  # loading ecospy loads libecosc.so, which needs Debian's libtbb12
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
except (ImportError, OSError) as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"ecospy cannot be imported on this machine (pip install ecospy==0.7.2 and "
                f"apt-get install libtbb12): {exc}", allow_module_level=True)

EcosLib.set_log_level("warn")

REPO_ROOT = Path(__file__).resolve().parents[1]
H = 0.01
STOP = 60.0
N = int(round(STOP / H))
DELTA_5 = math.radians(5.0)
NOMINAL_GRID_TOLERANCES = [(0.0, 10.0, 1e-9), (0.0, 20.0, 1e-8), (20.0, 40.0, 1e-3), (40.0, 60.0, 0.05)]

DOUBLET_SIGNAL = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, DELTA_5), (3.0, DELTA_5), (3.0, -DELTA_5),
                           (5.0, -DELTA_5), (5.0, 0.0), (10.0, 0.0)], dtype=[("time", float), ("delta_e", float)])


def doublet(t):
    """+5 deg over [1, 3) s, -5 deg over [3, 5) s, else 0."""
    if 1.0 <= t + 1e-9 < 3.0:
        return DELTA_5
    if 3.0 <= t + 1e-9 < 5.0:
        return -DELTA_5
    return 0.0


def loop_structure(plant_fmu, controller_fmu):
    ss = EcosSimulationStructure()
    ss.add_model("plant", str(plant_fmu))
    ss.add_model("controller", str(controller_fmu))
    for n in fm.SENSORS:
        ss.make_real_connection(f"plant::{n}", f"controller::{n}")
    ss.make_real_connection("controller::delta_e", "plant::delta_e")
    return ss


def run_loop(sim, parameter_set=None, steps=N):
    """Initialize an Ecos simulation of the loop and step it; record at t_0 .. t_n."""
    assert sim.init(parameter_set=parameter_set)
    names = ["plant::y_e", "plant::theta", "controller::delta_e"]
    times, rec = [], []
    try:
        for i in range(steps + 1):
            if i:
                sim.step()
            times.append(sim.get_time())
            rec.append([sim.get_real(n) for n in names])
        sim.terminate()
    finally:
        sim.free()
    rec = np.array(rec)
    return {"time": np.array(times), "plant.y_e": rec[:, 0], "plant.theta": rec[:, 1], "delta_e": rec[:, 2]}


def master_on_grid_of(run, plant_fmu, controller_fmu, master="jacobi", **kwargs):
    """The fmpy master on Ecos's communication points, with Ecos's constant step H."""
    return fm.closed_loop(plant_fmu, controller_fmu, run["time"], steps=np.full(len(run["time"]) - 1, H),
                          master=master, **kwargs)


def plant_doublet_in_ecos(plant_fmu, parameters=None, stop_time=10.0):
    ss = EcosSimulationStructure()
    ss.add_model("plant", str(plant_fmu))
    if parameters:
        assert ss.add_parameter_set("changed", {f"plant::{k}": float(v) for k, v in parameters.items()})
    sim = EcosSimulation(structure=ss, step_size=H)
    assert sim.init(parameter_set="changed" if parameters else None)
    times, y_e = [sim.get_time()], [sim.get_real("plant::y_e")]
    try:
        for _ in range(int(round(stop_time / H))):
            sim.set_real("plant::delta_e", doublet(sim.get_time()))
            sim.step()
            times.append(sim.get_time())
            y_e.append(sim.get_real("plant::y_e"))
        sim.terminate()
    finally:
        sim.free()
    return np.array(times), np.array(y_e)


@pytest.fixture(scope="module")
def fmpy_doublet(plant_fmu):
    from fmpy import simulate_fmu

    return simulate_fmu(plant_fmu, stop_time=10.0, step_size=H, output_interval=H, input=DOUBLET_SIGNAL,
                        output=["y_e"])


@pytest.fixture(scope="module")
def ssp(bs, plant_fmu, controller_fmu, tmp_path_factory):
    path = tmp_path_factory.mktemp("ecos") / f"{bs.SYSTEM_NAME}.ssp"
    bs.build_ssp(plant_fmu, controller_fmu, path)
    return path


@pytest.fixture(scope="module")
def api_run(plant_fmu, controller_fmu):
    return run_loop(EcosSimulation(structure=loop_structure(plant_fmu, controller_fmu), step_size=H))


# ---------------------------------------------------------------------------
# the plant alone
# ---------------------------------------------------------------------------


def test_plant_doublet_in_ecos_equals_fmpy(plant_fmu, fmpy_doublet):
    """Measured: max |y_e difference| 8.5e-14 m over 10 s."""
    times, y_e = plant_doublet_in_ecos(plant_fmu)
    ref = fmpy_doublet
    assert len(times) == len(ref)
    np.testing.assert_allclose(times, ref["time"], rtol=0, atol=1e-9)
    assert ref["y_e"][-1] > 10.0
    err = float(np.max(np.abs(y_e - ref["y_e"])))
    assert err <= 1e-9, f"Ecos vs fmpy: max |y_e difference| = {err:.3e} m"


def test_plant_comparison_detects_a_changed_coefficient(plant_fmu, fmpy_doublet):
    """k29 changed by 1 % through an Ecos parameter set moves y_e far beyond the tolerance."""
    from fmpy import read_model_description

    k29 = float({v.name: v for v in read_model_description(plant_fmu).modelVariables}["k29"].start)
    _, y_e = plant_doublet_in_ecos(plant_fmu, parameters={"k29": 1.01 * k29})
    err = float(np.max(np.abs(y_e - fmpy_doublet["y_e"])))
    assert err > 1e-4, f"a 1 % change of k29 moved y_e by only {err:.3e} m"


# ---------------------------------------------------------------------------
# the closed loop
# ---------------------------------------------------------------------------


def test_loop_in_ecos_settles_at_50_m(api_run):
    r = api_run
    assert len(r["time"]) == N + 1 and abs(r["time"][-1] - STOP) < 1e-9
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        assert np.all(np.isfinite(r[k])), k
    err = fm.settling_error(r["time"], r["plant.y_e"])
    assert err <= 0.1, f"Ecos: max |y_e - 50| over 50-60 s = {err:.4f} m"
    assert float(np.max(np.abs(r["plant.theta"]))) < math.radians(45.0)
    assert float(np.max(np.abs(r["delta_e"]))) <= math.radians(30.0) + 1e-12
    assert 25.0 < float(r["plant.y_e"][1000]) < 35.0


def test_loop_in_ecos_equals_the_jacobi_master_on_its_time_grid(api_run, plant_fmu, controller_fmu):
    """Ecos's get_real("controller::delta_e") reads the FMU after the connections were copied,
    so it returns the controller's response to the sensors of t_i (the master's delta_e_now),
    not the one-step-older value the plant is given over [t_i, t_i+1]; y_e and theta show that
    the plant gets the Jacobi value."""
    ref = master_on_grid_of(api_run, plant_fmu, controller_fmu)
    for k, k_ref in (("plant.y_e", "plant.y_e"), ("plant.theta", "plant.theta"), ("delta_e", "delta_e_now")):
        err = float(np.max(np.abs(api_run[k] - ref[k_ref])))
        assert err <= 1e-12, f"{k}: Ecos vs fmpy Jacobi master, max difference {err:.3e}"


@pytest.mark.parametrize("t0,t1,tol", NOMINAL_GRID_TOLERANCES)
def test_loop_in_ecos_agrees_with_the_jacobi_master_on_the_nominal_grid(api_run, jacobi_nominal, t0, t1, tol):
    err = fm.window_max(api_run["time"], api_run["plant.y_e"] - jacobi_nominal["plant.y_e"], t0, t1)
    assert err <= tol, f"[{t0}, {t1}] s: max |y_e difference| = {err:.3e} m > {tol:g} m"


@pytest.fixture(scope="module")
def jacobi_nominal(plant_fmu, controller_fmu):
    return fm.closed_loop(plant_fmu, controller_fmu, fm.grid(STOP, H), master="jacobi")


def test_ecos_is_a_jacobi_not_a_gauss_seidel_master(api_run, plant_fmu, controller_fmu, jacobi_nominal):
    """Within 5 s a Gauss-Seidel master is 1.8e-7 m away from Ecos with the pitch cascade (its
    measurement estimator passes the sensors to delta_e only through its states: 3e-3 m with
    estimator = false, 0.198 m with the paper's chattering law), the Jacobi master 1e-12 m."""
    gs = fm.closed_loop(plant_fmu, controller_fmu, fm.grid(5.0, H), master="gauss-seidel")
    n = len(gs["time"])
    assert float(np.max(np.abs(api_run["plant.y_e"][:n] - gs["plant.y_e"]))) > 1e-8
    assert float(np.max(np.abs(api_run["plant.y_e"][:n] - jacobi_nominal["plant.y_e"][:n]))) <= 1e-9


def test_ssp_file_in_ecos_equals_the_api_run(ssp, api_run):
    """Ecos loads AuvDepthLoop.ssp (components, connectors, connections) and runs the same loop
    as connected through its API. (Ecos does not apply the SSD's system-level ParameterBinding;
    its values are the FMUs' defaults.)"""
    r = run_loop(EcosSimulation(ssp_path=str(ssp), step_size=H))
    assert np.array_equal(r["time"], api_run["time"])
    for k in ("plant.y_e", "plant.theta", "delta_e"):
        err = float(np.max(np.abs(r[k] - api_run[k])))
        assert err <= 1e-12, f"{k}: SSP vs API run in Ecos differ by {err:.3e}"


def test_parameters_set_through_ecos_reach_the_controller(plant_fmu, controller_fmu):
    """An Ecos parameter set with y_cmd = 30 m: the vehicle dives to 30 m, as the fmpy master
    with the same start value says."""
    ss = loop_structure(plant_fmu, controller_fmu)
    assert ss.add_parameter_set("shallow", {"controller::y_cmd": 30.0})
    r = run_loop(EcosSimulation(structure=ss, step_size=H), parameter_set="shallow")
    err = fm.settling_error(r["time"], r["plant.y_e"], target=30.0)
    assert err <= 0.5, f"y_cmd = 30: max |y_e - 30| over 50-60 s = {err:.4f} m"
    ref = master_on_grid_of(r, plant_fmu, controller_fmu, controller_start={"y_cmd": 30.0})
    assert float(np.max(np.abs(r["plant.y_e"] - ref["plant.y_e"]))) <= 1e-12


# ---------------------------------------------------------------------------
# an FMU's fmi2Error under Ecos
# ---------------------------------------------------------------------------

CHILD = textwrap.dedent("""
    import sys
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
    EcosLib.set_log_level("debug")  # Ecos logs an FMU's messages at debug level
    fmu, name, value = sys.argv[1], sys.argv[2], float(sys.argv[3])
    ss = EcosSimulationStructure()
    ss.add_model("plant", fmu)
    ss.add_parameter_set("p", {"plant::" + name: value})
    sim = EcosSimulation(structure=ss, step_size=0.01)
    print("INIT", sim.init(parameter_set="p"), flush=True)
    sim.set_real("plant::delta_e", 0.1)
    sim.step(100)
    print(f"AFTER t={sim.get_time():.6f} y_e={sim.get_real('plant::y_e')!r} v={sim.get_real('plant::v')!r}", flush=True)
    sim.free()
""")


def run_child(plant_fmu, name, value):
    return subprocess.run([sys.executable, "-c", CHILD, str(plant_fmu), name, repr(value)], capture_output=True,
                          text=True, timeout=120, cwd=REPO_ROOT)


def test_ecos_logs_the_plants_initialization_error_and_the_plant_refuses_to_step(plant_fmu):
    """Ecos does not stop on fmi2Error (init() still returns True; a limitation of Ecos). The
    plant reports a rate limit without the servo (delta_rate_max = 0.5 with tau_delta = 0) with its
    message, then refuses every further call as an illegal call sequence and never integrates: y_e
    stays 0 with delta_e = 0.1 rad applied for 1 s."""
    proc = run_child(plant_fmu, "delta_rate_max", 0.5)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log
    assert "fmi2Error fmi2ExitInitializationMode: delta_rate_max = 0.5 rad/s rejected" in log, log
    assert "fmi2DoStep: illegal call sequence (instance is in state Error)" in log, log
    assert "AFTER t=1.000000 y_e=0.0 v=30.0" in proc.stdout, proc.stdout


def test_the_same_child_with_a_good_v_0_dives(plant_fmu):
    """Control for the test above: v_0 = 30 m/s, the same input, the plant dives."""
    proc = run_child(plant_fmu, "v_0", 30.0)
    assert proc.returncode == 0, proc.stderr
    assert "rejected" not in proc.stdout + proc.stderr and "illegal call" not in proc.stdout + proc.stderr
    line = next(x for x in proc.stdout.splitlines() if x.startswith("AFTER"))
    y_e = float(line.split("y_e=")[1].split()[0])
    assert y_e > 0.5, line


def test_structure_2_through_an_ecos_parameter_set_runs_the_papers_law(plant_fmu, controller_fmu, api_run):
    """structure is an FMI 2.0 Integer (an Enumeration before issue 16, which Ecos too ignores: "No
    variable named 'structure' of type int registered", the loop then runs the cascade): an Ecos
    parameter set with structure = 2 runs the paper's law, the Jacobi master with start value
    structure = 2 bit for bit."""
    ss = loop_structure(plant_fmu, controller_fmu)
    assert ss.add_parameter_set("paper", {"controller::structure": 2})
    r = run_loop(EcosSimulation(structure=ss, step_size=H), parameter_set="paper", steps=1000)
    ref = master_on_grid_of(r, plant_fmu, controller_fmu, controller_start={"structure": 2})
    for k, k_ref in (("plant.y_e", "plant.y_e"), ("plant.theta", "plant.theta"), ("delta_e", "delta_e_now")):
        assert np.array_equal(r[k], ref[k_ref]), f"{k}: max difference {np.max(np.abs(r[k] - ref[k_ref])):.3e}"
    assert float(np.max(np.abs(r["delta_e"] - api_run["delta_e"][:1001]))) > 1e-2, "structure = 2 changed nothing"
