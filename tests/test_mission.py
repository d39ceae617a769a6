"""The mission profile (python -m auv_fmu mission): the depth command 50 m from t = 0, 20 m from 60 s,
80 m from 120 s, changed by the master between steps (Gauss-Seidel, h = 10 ms, the controller's
defaults: the pitch cascade), flown by the forward-plane vehicle and by the stern-plane vehicle with the
fin servo. Acceptance, computed here from mission.csv: each 60 s leg settles (|y_e - cmd| <= 0.1 m over
its last 10 s) and is smooth (delta_e: at most 1 sign reversal/s over the leg's last 10 s, fin command
rate at most 60 deg/s over the leg from 10 s on); the printed table says the same.
"""

import csv
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO_ROOT

LEGS = [(0.0, 60.0, 50.0), (60.0, 120.0, 20.0), (120.0, 180.0, 80.0)]
RUNS = ["forward", "stern_servo"]
TOL = 1e-9


@pytest.fixture(scope="module")
def mission(plant_fmu, controller_fmu, tmp_path_factory):
    out = tmp_path_factory.mktemp("mission")
    proc = subprocess.run([sys.executable, "-m", "auv_fmu", "mission", "--out", str(out), "--runs", ",".join(RUNS),
                           "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out / "mission.csv", newline="") as f:
        rows = list(csv.reader(f))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return out, proc, {name: data[:, i] for i, name in enumerate(rows[0])}


def figures(t, y_e, theta, d, t0, t1, cmd):
    """A leg's figures from the definitions: max |y_e - cmd| over [t1 - 10, t1]; sign changes of delta_e
    between consecutive samples over [t1 - 10, t1] (|delta_e| <= 1e-6 rad has no sign) per second; max
    |difference quotient| of delta_e over the samples in [max(t0, 10), t1]; max |theta| over [t0, t1]."""
    tail = (t >= t1 - 10.0 - TOL) & (t <= t1 + TOL)
    signed = d[tail][np.abs(d[tail]) > 1e-6]
    leg = (t >= max(t0, 10.0) - TOL) & (t <= t1 + TOL)
    return {
        "err": float(np.max(np.abs(y_e[tail] - cmd))),
        "rev": int(np.sum(np.sign(signed[1:]) != np.sign(signed[:-1]))) / 10.0,
        "rate": math.degrees(float(np.max(np.abs(np.diff(d[leg]) / np.diff(t[leg]))))),
        "theta": math.degrees(float(np.max(np.abs(theta[(t >= t0 - TOL) & (t <= t1 + TOL)])))),
    }


def test_the_command_is_the_profile(mission):
    _, _, c = mission
    t = c["time"]
    assert t[0] == 0.0 and t[-1] == 180.0 and len(t) == 18001
    expected = np.select([t < 60.0 - TOL, t < 120.0 - TOL], [50.0, 20.0], 80.0)
    assert np.array_equal(c["y_cmd"], expected)
    for name in RUNS:
        assert c[f"{name}.y_e"][0] == 0.0
        # the reference follows each new command: near 50 m just before 60 s, near 20 m before 120 s
        assert abs(c[f"{name}.y_ref"][5999] - 50.0) < 0.05 and abs(c[f"{name}.y_ref"][11999] - 20.0) < 0.05


@pytest.mark.parametrize("name", RUNS)
@pytest.mark.parametrize("leg", LEGS, ids=[f"{int(a)}-{int(b)}s" for a, b, _ in LEGS])
def test_each_leg_settles_and_is_smooth(mission, name, leg):
    _, _, c = mission
    f = figures(c["time"], c[f"{name}.y_e"], c[f"{name}.theta"], c[f"{name}.delta_e"], *leg)
    assert f["err"] <= 0.1, f
    assert f["rev"] <= 1.0 and f["rate"] <= 60.0, f
    assert f["theta"] <= 30.0, f


def test_the_servo_acts_on_the_stern_run(mission):
    """delta_applied at t_i (the plant's output, read before its input is set) is the result of the step
    t_i-1 -> t_i: without the servo the clamped delta_e of t_i-1, with it a lagging fin."""
    _, _, c = mission
    limit = math.radians(30)
    command = {name: np.clip(c[f"{name}.delta_e"][:-1], -limit, limit) for name in RUNS}
    assert np.array_equal(c["forward.delta_applied"][1:], command["forward"])
    lag = np.abs(c["stern_servo.delta_applied"][1:] - command["stern_servo"])
    assert np.max(lag) > 1e-3  # rad: the fin lags its command


def test_the_printed_table_is_the_csvs(mission):
    out, proc, c = mission
    assert (out / "mission.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for name in RUNS:
        for t0, t1, cmd in LEGS:
            line = re.search(rf"^{name} +{t0:g}-{t1:g} s {cmd:g} m +([0-9.]+) m +([0-9.]+) +([0-9.]+) +([0-9.e+-]+) "
                             r"+(yes|NO) +(yes|NO)$", proc.stdout, re.M)
            assert line, proc.stdout
            f = figures(c["time"], c[f"{name}.y_e"], c[f"{name}.theta"], c[f"{name}.delta_e"], t0, t1, cmd)
            err, theta, rev, rate = map(float, line.groups()[:4])
            assert err == pytest.approx(f["err"], abs=5e-5)
            assert theta == pytest.approx(f["theta"], abs=5e-3)
            assert rev == pytest.approx(f["rev"], abs=0.05)
            assert rate == pytest.approx(f["rate"], rel=1e-3)
            assert line.group(5) == line.group(6) == "yes"
    assert "every leg settled (<= 0.1 m over its last 10 s) and smooth: yes" in proc.stdout


def test_bad_runs_are_refused(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "auv_fmu", "mission", "--out", str(tmp_path), "--runs", "sideways"],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "expected names out of forward" in proc.stderr
    assert not (tmp_path / "mission.csv").exists()
