"""auv_fmu.master: the connections of the loop (with a name mapping), restricted recording, any
step size; and the command line (python -m auv_fmu, the thin wrappers in scripts/).
(The masters' Gauss-Seidel and Jacobi behaviour and the acceptance runs: test_closed_loop.py.)"""

import subprocess
import sys
import types

import numpy as np
import pytest

from auv_fmu import FmuError, MissingVariable
from auv_fmu.master import closed_loop, connections
from conftest import REPO_ROOT


def fake(label, **causalities):
    """An FMU stand-in: {name: causality}, all Real."""
    variables = {n: types.SimpleNamespace(name=n, causality=c, type="Real") for n, c in causalities.items()}
    return types.SimpleNamespace(label=label, variables=variables)


PLANT = fake("plant FMU P.fmu", delta_e="input", y_e="output", theta="output", v="output", k29="parameter")
CONTROLLER = fake("controller FMU C.fmu", y_e="input", theta="input", v="input", y_cmd="input", delta_e="output",
                  S="output")


def test_connections_by_name():
    sensors, actuators = connections(PLANT, CONTROLLER)
    assert sensors == [("y_e", "y_e"), ("theta", "theta"), ("v", "v")]  # y_cmd: no plant output, left alone
    assert actuators == [("delta_e", "delta_e")]


def test_mapping_renames_controller_variables_into_the_plants_names():
    ctrl = fake("controller FMU C.fmu", depth="input", theta="input", speed="input", fin="output")
    sensors, actuators = connections(PLANT, ctrl, {"depth": "y_e", "speed": "v", "fin": "delta_e"})
    assert sensors == [("y_e", "depth"), ("theta", "theta"), ("v", "speed")]
    assert actuators == [("fin", "delta_e")]


def test_a_mapped_name_hides_the_same_named_variable():
    """delta_e -> plant's fin: the controller's delta_e no longer feeds the plant's delta_e."""
    plant = fake("plant FMU P.fmu", delta_e="input", fin="input", y_e="output")
    ctrl = fake("controller FMU C.fmu", y_e="input", delta_e="output")
    assert connections(plant, ctrl, {"delta_e": "fin"})[1] == [("delta_e", "fin")]


@pytest.mark.parametrize("mapping, error, text", [
    ({"nope": "y_e"}, MissingVariable, "controller FMU C.fmu has no variable 'nope'"),
    ({"y_e": "depth"}, MissingVariable, "plant FMU P.fmu has no variable 'depth'"),
    ({"y_e": "delta_e"}, FmuError, "a connection joins an output and an input"),
    ({"S": "delta_e"}, FmuError, "would be fed by the controller outputs"),
])
def test_bad_mappings_are_refused_with_a_message(mapping, error, text):
    with pytest.raises(error, match=text):
        connections(PLANT, CONTROLLER, mapping)


def test_nothing_to_connect_is_refused():
    with pytest.raises(ValueError, match="nothing to connect"):
        connections(PLANT, fake("controller FMU C.fmu", a="input", b="output"))


def test_restricted_record_holds_the_same_values(plant_fmu, controller_fmu):
    full = closed_loop(plant_fmu, controller_fmu, stop_time=2.0, step=0.01)
    part = closed_loop(plant_fmu, controller_fmu, stop_time=2.0, step=0.01,
                       record=["plant.y_e", "controller.delta_e", "controller.k_hat"])
    assert list(part) == ["time", "plant.y_e", "controller.delta_e", "controller.k_hat"]
    for key, values in part.items():
        assert np.array_equal(values, full[key]), key
    with pytest.raises(MissingVariable):
        closed_loop(plant_fmu, controller_fmu, stop_time=0.1, step=0.01, record=["plant.nope"])


def test_any_step_that_divides_the_interval(plant_fmu, controller_fmu):
    r = closed_loop(plant_fmu, controller_fmu, stop_time=3.0, step=0.025, master="jacobi")
    assert len(r["time"]) == 121 and r["time"][-1] == 3.0
    assert np.all(np.isfinite(r["plant.y_e"]))


def prefilter_response(t, schedule, tau):
    """The controller's critically damped prefilter (y_em'' = (y_cmd - y_em)/tau^2 - 2 y_em'/tau), at rest
    at 0, driven by a piecewise constant command [(t_k, value)] (value from t_k on): superposition of
    the step responses c (1 - (1 + s/tau) e^(-s/tau)), s = t - t_k."""
    y, previous = np.zeros_like(t), 0.0
    for tk, value in schedule:
        s = np.clip(t - tk, 0.0, None)
        y += (value - previous) * (1.0 - (1.0 + s / tau) * np.exp(-s / tau))
        previous = value
    return y


SCHEDULE = [(0.0, 10.0), (1.5, 4.0), (2.25, 12.0)]  # switches on communication points of h = 10 ms and 25 ms


@pytest.mark.parametrize("master, step", [("gauss-seidel", 0.01), ("jacobi", 0.01), ("gauss-seidel", 0.025)])
def test_input_schedule_drives_the_command_between_steps(plant_fmu, controller_fmu, master, step):
    """y_cmd = f(t) set by the master at every communication point: the controller's reference y_ref is
    the prefilter's response to the piecewise-constant command held over each step (closed form here),
    with either master; the schedule overrides the start value; the record holds f(t_i)."""
    from auv_fmu.master import piecewise_constant

    f = piecewise_constant(SCHEDULE)
    tau = 0.7
    r = closed_loop(plant_fmu, controller_fmu, stop_time=3.0, step=step, master=master,
                    controller_start={"y_cmd": 99.0, "tau_ref": tau}, input_schedule={"y_cmd": f})
    t = r["time"]
    assert np.array_equal(r["controller.y_cmd"], [f(x) for x in t])
    assert r["controller.y_cmd"][0] == 10.0 and r["controller.y_cmd"][-1] == 12.0
    assert np.max(np.abs(r["controller.y_ref"] - prefilter_response(t, SCHEDULE, tau))) < 1e-9


def test_a_constant_schedule_equals_the_start_value(plant_fmu, controller_fmu):
    record = ["plant.y_e", "controller.delta_e", "controller.y_ref"]
    plain = closed_loop(plant_fmu, controller_fmu, stop_time=2.0, controller_start={"y_cmd": 30.0}, record=record)
    sched = closed_loop(plant_fmu, controller_fmu, stop_time=2.0, input_schedule={"y_cmd": lambda t: 30.0},
                        record=record + ["controller.y_cmd"])
    for key in record:
        assert np.array_equal(plain[key], sched[key]), key
    assert list(sched) == ["time"] + record + ["controller.y_cmd"]


@pytest.mark.parametrize("schedule, error, text", [
    ({"nope": lambda t: 0.0}, MissingVariable, "has no variable 'nope'"),
    ({"y_e": lambda t: 0.0}, FmuError, "input y_e is fed by the plant"),
    ({"delta_e": lambda t: 0.0}, FmuError, "delta_e is a Real output"),
    ({"y_cmd": 50.0}, TypeError, "expected a function of time"),
])
def test_bad_input_schedules_are_refused(plant_fmu, controller_fmu, schedule, error, text):
    with pytest.raises(error, match=text):
        closed_loop(plant_fmu, controller_fmu, stop_time=0.1, input_schedule=schedule)


@pytest.mark.parametrize("schedule, error, text", [
    ({"nope": lambda t: 0.0}, MissingVariable, "has no variable 'nope'"),
    ({"delta_e": lambda t: 0.0}, FmuError, "input delta_e is fed by the controller"),
    ({"y_e": lambda t: 0.0}, FmuError, "y_e is a Real output"),
    ({"w_current": 0.5}, TypeError, "expected a function of time"),
])
def test_bad_plant_schedules_are_refused(plant_fmu, controller_fmu, schedule, error, text):
    with pytest.raises(error, match=text):
        closed_loop(plant_fmu, controller_fmu, stop_time=0.1, plant_schedule=schedule)


@pytest.mark.parametrize("master", ["gauss-seidel", "jacobi"])
def test_a_plant_schedule_is_set_before_the_plants_outputs_are_read(plant_fmu, controller_fmu, master):
    """f(t_i) reaches the plant at t_i with either master: dy_e (direct feedthrough of w_current)
    shows it in the same row, and over [t_i, t_i+1] the depth moves by it."""
    from auv_fmu.master import piecewise_constant

    record = ["plant.y_e", "plant.dy_e", "controller.delta_e"]
    plain = closed_loop(plant_fmu, controller_fmu, stop_time=1.0, master=master, record=record)
    f = piecewise_constant([(0.0, 0.0), (0.5, 0.25)])
    sched = closed_loop(plant_fmu, controller_fmu, stop_time=1.0, master=master, record=record + ["plant.w_current"],
                        plant_schedule={"w_current": f})
    t = sched["time"]
    assert np.array_equal(sched["plant.w_current"], [f(x) for x in t])
    i = int(np.flatnonzero(t >= 0.5 - 1e-9)[0])
    assert np.array_equal(plain["plant.y_e"][:i + 1], sched["plant.y_e"][:i + 1])
    assert sched["plant.dy_e"][i] - plain["plant.dy_e"][i] == pytest.approx(0.25, abs=1e-12)
    assert sched["plant.y_e"][i + 1] - plain["plant.y_e"][i + 1] == pytest.approx(0.25 * 0.01, rel=0.05)


def run(*cmd):
    return subprocess.run([sys.executable, *map(str, cmd)], capture_output=True, text=True, timeout=120,
                          cwd=REPO_ROOT)


def test_cli_lists_its_subcommands_and_refuses_unknown_ones():
    proc = run("-m", "auv_fmu", "--help")
    assert proc.returncode == 0
    for name in ("case-study", "doublet", "mission", "monte-carlo", "check", "bench-cosim"):
        assert f"  {name} " in proc.stdout
    proc = run("-m", "auv_fmu", "frobnicate")
    assert proc.returncode == 2 and "unknown subcommand 'frobnicate'" in proc.stderr


@pytest.mark.parametrize("script, command", [("case_study.py", "case-study"), ("plant_doublet.py", "doublet"),
                                             ("monte_carlo.py", "monte-carlo")])
def test_scripts_are_thin_wrappers_of_the_subcommands(script, command):
    wrapper = run(REPO_ROOT / "scripts" / script, "--help")
    module = run("-m", "auv_fmu", command, "--help")
    assert wrapper.returncode == 0 and module.returncode == 0
    assert wrapper.stdout == module.stdout
    assert f"usage: auv-fmu {command}" in wrapper.stdout


def test_doublet_subcommand_writes_csv_and_figure(plant_fmu, tmp_path):
    proc = run("-m", "auv_fmu", "doublet", "--fmu", plant_fmu, "--out", tmp_path, "--stop-time", "5")
    assert proc.returncode == 0, proc.stderr
    header = (tmp_path / "plant_doublet.csv").read_text().splitlines()[0]
    assert header == "time,delta_e,v,alpha,omega_z1,theta,y_e,x_e,dy_e,Theta"
    assert (tmp_path / "plant_doublet.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "plant doublet: 500 steps to t = 5 s" in proc.stdout
