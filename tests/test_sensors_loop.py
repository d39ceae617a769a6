"""The three-FMU loop plant -> sensors -> controller -> plant (auv_fmu.master.closed_loop(...,
sensors=...)): bit for bit against an independent loop written here from fmpy's FMU2Slave calls
(tests/fmpy_master.Unit), with both masters; the seed selects the noise and repeats its bits; the
sensors' timing in the loop (perfect sensors deliver the plant's output of one step before); the
routing of the connections; the parameter sets by name and by path; case-study and mission with
--sensors (their CSVs equal closed_loop's three-FMU runs bit for bit).
(Without sensors the loop is pinned by test_closed_loop.py, test_master.py and the figures' tests.)"""

import csv
import subprocess
import sys
import types

import numpy as np
import pytest

import fmpy_master as fm
from auv_fmu.defaults import CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT
from auv_fmu.master import SENSORS_PREFIX, closed_loop, sensor_connections
from auv_fmu.util import sensors_parameters
from conftest import REPO_ROOT, SENSORS_SETS

TRUE = fm.SENSORS  # y_e, dy_e, theta, omega_z1, v
MEASURED = [x + "_measured" for x in TRUE]
STOP, H = 3.0, 0.01


def independent_loop(plant_fmu, sensors_fmu, controller_fmu, master, stop_time=STOP, step=H, sensors_start=None):
    """The three-FMU loop from the FMI calls, as the master's docstring defines it: Gauss-Seidel
    (plant, then sensors, then controller, each given the freshest outputs) or Jacobi (all outputs
    read, then all inputs set). Returns {"y_e", "measured" (n+1, 5), "delta_e"}: per communication
    point the plant's true y_e, the sensors' outputs read there and the delta_e the plant was given."""
    times = fm.grid(stop_time, step)
    plant = fm.Unit(plant_fmu, "plant")
    sens = fm.Unit(sensors_fmu, "sensors", sensors_start)
    ctrl = fm.Unit(controller_fmu, "controller")
    try:
        sens.set(TRUE, plant.get(TRUE))
        ctrl.set(TRUE, sens.get(MEASURED))
        plant.set(["delta_e"], ctrl.get(["delta_e"]))
        for u in (plant, sens, ctrl):
            u.fmu.exitInitializationMode()
        y_e, measured, delta_e = [], [], []
        for i, t in enumerate(times):
            true = plant.get(TRUE)
            if master == "gauss-seidel":
                sens.set(TRUE, true)
                meas = sens.get(MEASURED)
                ctrl.set(TRUE, meas)
                de = ctrl.get(["delta_e"])
            else:
                meas = sens.get(MEASURED)
                de = ctrl.get(["delta_e"])
                sens.set(TRUE, true)
                ctrl.set(TRUE, meas)
            y_e.append(true[0])
            measured.append(meas)
            delta_e.append(de[0])
            if i + 1 == len(times):
                break
            plant.set(["delta_e"], de)
            for u in (plant, sens, ctrl):
                u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=times[i + 1] - t)
    finally:
        for u in (plant, sens, ctrl):
            u.close()
    return {"y_e": np.array(y_e), "measured": np.array(measured), "delta_e": np.array(delta_e)}


@pytest.mark.parametrize("master", ["gauss-seidel", "jacobi"])
def test_three_fmu_loop_equals_an_independent_loop_bit_for_bit(plant_fmu, sensors_fmu, controller_fmu,
                                                               sensors_typical, master):
    start = {**sensors_typical, "seed": 7}
    ours = closed_loop(plant_fmu, controller_fmu, stop_time=STOP, step=H, master=master, sensors=sensors_fmu,
                       sensors_start=start)
    ref = independent_loop(plant_fmu, sensors_fmu, controller_fmu, master, sensors_start=start)
    assert np.array_equal(ours["plant.y_e"], ref["y_e"])
    assert np.array_equal(np.column_stack([ours[SENSORS_PREFIX + m] for m in MEASURED]), ref["measured"])
    assert np.array_equal(ours["controller.delta_e"], ref["delta_e"])
    # the noise is there: the measured depth is not the true one
    assert np.std(ours["sensors.y_e_measured"][1:] - ours["plant.y_e"][:-1]) > 0.02


def test_the_seed_selects_the_noise_and_repeats_its_bits(plant_fmu, sensors_fmu, controller_fmu, sensors_typical):
    def run(seed):
        return closed_loop(plant_fmu, controller_fmu, stop_time=1.0, step=H, sensors=sensors_fmu,
                           sensors_start={**sensors_typical, "seed": seed},
                           record=["plant.y_e", "sensors.y_e_measured", "controller.delta_e"])

    a, again, b = run(1), run(1), run(2)
    for key in a:
        assert np.array_equal(a[key], again[key]), key
    assert not np.array_equal(a["sensors.y_e_measured"], b["sensors.y_e_measured"])
    assert not np.array_equal(a["controller.delta_e"], b["controller.delta_e"])


@pytest.mark.parametrize("master", ["gauss-seidel", "jacobi"])
def test_perfect_sensors_deliver_the_plants_outputs_one_step_late(plant_fmu, sensors_fmu, controller_fmu, master):
    """Sensors at their defaults (no noise, period 10 ms = h): at t_i they output the plant at t_i-1
    (sample 0: the plant at t_0), which is what the controller acts on."""
    r = closed_loop(plant_fmu, controller_fmu, stop_time=2.0, step=H, master=master, sensors=sensors_fmu)
    for x in TRUE:
        true, meas = r["plant." + x], r[SENSORS_PREFIX + x + "_measured"]
        assert meas[0] == true[0], x
        assert np.array_equal(meas[1:], true[:-1]), x
    assert np.any(r["plant.y_e"][1:] != r["plant.y_e"][:-1])  # (the plant moves: the comparison means something)


def fake(label, **causalities):
    variables = {n: types.SimpleNamespace(name=n, causality=c, type="Real") for n, c in causalities.items()}
    return types.SimpleNamespace(label=label, variables=variables)


def test_connections_are_routed_through_the_sensors_they_measure():
    plant = fake("plant", delta_e="input", y_e="output", theta="output", v="output")
    ctrl = fake("controller", y_e="input", theta="input", v="input", y_cmd="input", delta_e="output")
    sens = fake("sensors", y_e="input", theta="input", y_e_measured="output", theta_measured="output")
    p2s, s2c, p2c, act = sensor_connections(plant, sens, ctrl)
    assert p2s == [("y_e", "y_e"), ("theta", "theta")]
    assert s2c == [("y_e_measured", "y_e"), ("theta_measured", "theta")]
    assert p2c == [("v", "v")]  # not measured: straight from the plant
    assert act == [("delta_e", "delta_e")]
    with pytest.raises(ValueError, match="measures none"):
        sensor_connections(plant, fake("sensors", q="input", q_measured="output"), ctrl)


def test_parameter_sets_by_name_or_path(sensors_fmu):
    by_name = sensors_parameters("sensors-typical", sensors_fmu)
    by_path = sensors_parameters(str(SENSORS_SETS / "sensors-typical.json"), sensors_fmu)
    assert by_name == by_path and by_name["sigma_y_e"] == 0.05
    assert sensors_parameters("sensors-noisy", sensors_fmu)["sigma_y_e"] == pytest.approx(0.15)
    with pytest.raises(ValueError, match="no parameter set 'nope'"):
        sensors_parameters("nope", sensors_fmu)


# ------------------------------------------------------------------------------------------
# The tools' --sensors SET
# ------------------------------------------------------------------------------------------


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def test_case_study_with_sensors_writes_its_own_files(tmp_path, plant_fmu, controller_fmu, sensors_fmu,
                                                      sensors_typical):
    """case-study --sensors sensors-typical --sensors-seed 3: the CSV is closed_loop's three-FMU run with
    that seed, bit for bit (true and measured signals), in files of their own beside the usual ones."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "auv_fmu", "case-study", "--stop-time", "5", "--out", str(out),
                           "--no-paper-law", "--sensors", "sensors-typical", "--sensors-seed", "3",
                           "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu, "--sensors-fmu", sensors_fmu],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "adaptation_sensors-typical.png", "case_study_sensors-typical.csv", "fig4_depth_sensors-typical.png",
        "fig5_delta_e_sensors-typical.png", "measured_sensors-typical.png"]
    assert "p99" in proc.stdout and "delta_e std" in proc.stdout
    got = read_columns(out / "case_study_sensors-typical.csv")
    ref = closed_loop(plant_fmu, controller_fmu, stop_time=5.0, sensors=sensors_fmu,
                      plant_start=CASE_STUDY_PLANT, controller_start=CASE_STUDY_CONTROLLER,
                      sensors_start={**sensors_typical, "seed": 3})
    assert list(got) == list(ref)
    for key in ref:
        assert np.array_equal(got[key], ref[key]), key
    assert "sensors.y_e_measured" in got and "plant.y_e" in got


def test_mission_with_sensors(tmp_path, plant_fmu, controller_fmu, sensors_fmu):
    from auv_fmu import mission
    from auv_fmu.util import parameter_set

    proc = subprocess.run([sys.executable, "-m", "auv_fmu", "mission", "--out", str(tmp_path), "--runs", "forward",
                           "--sensors", "sensors-noisy", "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu,
                           "--sensors-fmu", sensors_fmu], cwd=REPO_ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (tmp_path / "mission_sensors-noisy.png").is_file() and not (tmp_path / "mission.csv").exists()
    got = read_columns(tmp_path / "mission_sensors-noisy.csv")
    start = {**sensors_parameters("sensors-noisy", sensors_fmu), "seed": 1}  # the FMU's default seed
    ref = mission.fly(plant_fmu, controller_fmu, parameter_set(plant_fmu, "forward-plane"), sensors=sensors_fmu,
                      sensors_start=start)
    assert np.array_equal(got["forward.y_e_measured"], ref["sensors.y_e_measured"])
    assert np.array_equal(got["forward.delta_e"], ref["controller.delta_e"])
    assert "p99 rate" in proc.stdout
