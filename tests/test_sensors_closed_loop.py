"""The controller's measurement estimator in the three-FMU loop plant -> AuvSensors -> controller
(issue 16, item 3): with the noise of ordinary AUV sensors the fin command stays smooth enough for the
30 deg/s fin servo, and the vehicle still holds depth.

Loop: auv_fmu.master.closed_loop(..., sensors=AuvSensors.fmu) (Gauss-Seidel or Jacobi, fixed step; the
sensors' parameter sets as shipped: 10 ms sample period, seed 80), 60 s, command 50 m, the plant's fin
servo on, both planes.

Targets (issue 16, "Done when"), on the TRUE depth and the controller's command delta_e:
- sensors-typical.json: max |y_e - 50| over 50-60 s <= 0.1 m, p99 of |d delta_e/dt| after 10 s
  <= 5 deg/s, std of delta_e over 50-60 s <= 0.05 deg;
- sensors-noisy.json: within 0.15 m, p99 <= 15 deg/s.
Configurations: Gauss-Seidel 10 and 50 ms, Jacobi 10 ms. Each run once per session.

No known miss since the estimator's pitch offset alpha_hat (docs/controller-design.md): before it, at
50 ms with sensors-noisy.json the true depth wandered 0.165 / 0.197 m (forward / stern), the
inclinometer's and gyro's noise at 20 samples/s flown as a path-angle error; KNOWN_MISS and
KNOWN_STD_MISS stay, empty, for the strict xfails a miss would get.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from auv_fmu import master as cosim
from auv_fmu.defaults import SENSOR_GOALS

REPO = Path(__file__).resolve().parents[1]
SETS = REPO / "target" / "fmu" / "parameter-sets"
SENSORS_FMU = REPO / "target" / "fmu" / "AuvSensors.fmu"
Y_CMD = 50.0

# The goals of issue 16 (the check's, `auv-fmu check --sensors`): settle (true depth), p99, std (None: none).
TARGETS = {noise: SENSOR_GOALS[f"sensors-{noise}"] for noise in ("typical", "noisy")}
CONFIGS = [("gauss-seidel", 0.01), ("gauss-seidel", 0.05), ("jacobi", 0.01)]
CASES = [(noise, plane, master, h) for noise in TARGETS for plane in ("forward", "stern") for master, h in CONFIGS]
IDS = [f"{n}-{p}-{m}-{h * 1000:g}ms" for n, p, m, h in CASES]
KNOWN_MISS = set()  # (noisy at GS 50 ms: 0.165 / 0.197 m before the estimator's pitch offset alpha_hat)
KNOWN_STD_MISS = set()  # (stern at 50 ms: 0.0498 deg since the outer loop's retune; 0.053 before)


def load(*parts):
    with open(SETS.joinpath(*parts), encoding="utf-8") as f:
        return json.load(f)


def figures(r):
    t = r["time"]
    late, after = t >= 50.0 - 1e-9, t >= 10.0 - 1e-9
    d = r["controller.delta_e"]
    rate = np.abs(np.diff(d[after]) / np.diff(t[after]))
    return {
        "depth": float(np.max(np.abs(r["plant.y_e"][late] - Y_CMD))),
        "p99": math.degrees(float(np.percentile(rate, 99))),
        "std": math.degrees(float(np.std(d[late]))),
        "max_theta": math.degrees(float(np.max(np.abs(r["plant.theta"])))),
    }


_runs = {}


def loop(plant_fmu, controller_fmu, noise, plane, how, h, controller_start=None, record=()):
    key = (noise, plane, how, h, tuple(sorted((controller_start or {}).items())))
    if key not in _runs:
        if not SENSORS_FMU.is_file():
            pytest.fail(f"{SENSORS_FMU} is missing: build it with `cargo run --release -p packaging`", pytrace=False)
        plant = {**load("AuvDepthPlant", f"{plane}-plane.json"), **load("AuvDepthPlant", "fin-servo.json")}
        sensors = load("AuvSensors", f"sensors-{noise}.json") if noise else {}
        _runs[key] = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=60.0, step=h, master=how,
                                       plant_start=plant, controller_start=controller_start, sensors=str(SENSORS_FMU),
                                       sensors_start=sensors)
    return _runs[key]


def test_the_goals_are_those_of_issue_16():
    """The goals live in auv_fmu.defaults (the check reads them too); loosening them must show here."""
    assert SENSOR_GOALS == {"sensors-typical": {"settle": 0.10, "p99": 5.0, "std": 0.05},
                            "sensors-noisy": {"settle": 0.15, "p99": 15.0, "std": None}}


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def case(request, plant_fmu, controller_fmu):
    noise, plane, master, h = request.param
    r = loop(plant_fmu, controller_fmu, noise, plane, master, h)
    f = figures(r)
    print(f"{noise} {plane} {master} {h * 1000:g} ms: " + ", ".join(f"{k} {v:.4f}" for k, v in f.items()))
    return request.param, f


def test_the_fin_command_rate_is_one_the_servo_follows(case):
    (noise, *_), f = case
    assert f["p99"] <= TARGETS[noise]["p99"], f


def test_the_fin_command_is_still_when_settled(case, request):
    (noise, plane, master, h), f = case
    if TARGETS[noise]["std"] is None:
        pytest.skip("no std target with sensors-noisy.json")
    if (noise, plane, master, h) in KNOWN_STD_MISS:
        request.applymarker(pytest.mark.xfail(strict=True, reason="known miss: stern at 50 ms, std 0.053 deg (README)"))
    assert f["std"] <= TARGETS[noise]["std"], f


def test_the_true_depth_holds(case, request):
    (noise, plane, master, h), f = case
    if (noise, plane, master, h) in KNOWN_MISS:
        request.applymarker(pytest.mark.xfail(strict=True, reason="known miss: noisy sensors at 50 ms (README)"))
    assert f["depth"] <= TARGETS[noise]["settle"], f
    assert f["max_theta"] <= 30.0, f


@pytest.mark.parametrize("plane", ["forward", "stern"])
def test_without_the_estimator_the_fin_jitters(plant_fmu, controller_fmu, plane):
    """The reason for the estimator (spec section 6): with estimator = false (the raw sensors) the same
    loop commands a fin rate p99 of ~70 deg/s at 10 ms, more than twice what the servo follows."""
    f = figures(loop(plant_fmu, controller_fmu, "typical", plane, "gauss-seidel", 0.01, {"estimator": False}))
    assert f["p99"] > 50.0 and f["std"] > 0.15, f


def test_the_estimates_follow_the_truth_closer_than_the_sensors(plant_fmu, controller_fmu):
    """theta_hat and y_e_hat against the plant's true pitch and depth over 10-60 s: their errors are
    several times smaller than the measurements' (the sensors' noise plus their one sample of delay)."""
    r = loop(plant_fmu, controller_fmu, "typical", "stern", "gauss-seidel", 0.01,
             record=("theta_hat", "y_e_hat", "omega_z1_hat"))
    w = r["time"] >= 10.0
    for est, meas, truth in [("theta_hat", "theta_measured", "theta"), ("y_e_hat", "y_e_measured", "y_e")]:
        err_est = np.std(r[f"controller.{est}"][w] - r[f"plant.{truth}"][w])
        err_meas = np.std(r[f"sensors.{meas}"][w] - r[f"plant.{truth}"][w])
        assert err_est < err_meas / 3, (est, err_est, err_meas)
    # the pitch rate: the gyro's noise is 0.1 deg/s per sample
    err_rate = np.std(r["controller.omega_z1_hat"][w] - r["plant.omega_z1"][w])
    assert err_rate < math.radians(0.1) / 2, err_rate


@pytest.mark.parametrize("master,h", [("gauss-seidel", 0.01), ("gauss-seidel", 0.05), ("jacobi", 0.01)])
def test_without_noise_the_estimates_are_the_truth(plant_fmu, controller_fmu, master, h):
    """Perfect sensors: settled (50-60 s) the estimates are the true depth and pitch; in the dive they
    lag the truth by at most twice what the sensors' own sample of delay does (theta_hat integrates the
    measured rate, y_hat the measured depth rate, by Euler over the step with the rates of its start)."""
    r = loop(plant_fmu, controller_fmu, None, "forward", master, h, record=("theta_hat", "y_e_hat"))
    late = r["time"] >= 50.0
    assert np.max(np.abs(r["controller.theta_hat"][late] - r["plant.theta"][late])) <= math.radians(0.005)
    assert np.max(np.abs(r["controller.y_e_hat"][late] - r["plant.y_e"][late])) <= 0.005
    for est, meas, truth in [("theta_hat", "theta_measured", "theta"), ("y_e_hat", "y_e_measured", "y_e")]:
        lag_estimate = np.max(np.abs(r[f"controller.{est}"] - r[f"plant.{truth}"]))
        lag_sensor = np.max(np.abs(r[f"sensors.{meas}"] - r[f"plant.{truth}"]))
        assert 0 < lag_estimate <= 2 * lag_sensor, (est, lag_estimate, lag_sensor)
