"""The closed loop (default controller, fin servo, Gauss-Seidel 10 ms) in a water current switched on
at 60 s, after the 50 m step (issue 16): a 2 m/s head current (u_current = -2) and, separately, a
0.5 m/s downwelling (w_current = +0.5). Criteria: the true depth back within 0.1 m of 50 m over
85-100 s with no sign reversal of delta_e there; dy_e shifts by w_current at once.

Measured (both planes; GS 1/10/50 ms, Jacobi 10/50 ms; fin servo): the head current moves the depth
by at most 0.005 m and leaves under 0.001 m over 85-100 s. The downwelling asks a path angle of about
-1 deg, which the estimator's pitch offset alpha_hat sees at once in the measured depth rate and the
outer loop's integral finds the rest of (k_p = 0.45 1/s, k_i = 0.07 1/s^2, docs/controller-design.md):
the depth peaks about 0.50 m (forward) / 0.64 m (stern) off (0.96 / 1.08 m before alpha_hat) and is
back within 0.002 m over 85-100 s; delta_e settles to its new trim (about -1e-3 deg) and its last sign
change is at about 72 s / 81 s, before the window. With the earlier gains (k_p = 0.6, k_i = 0.05,
tau_f = 0.3) the downwelling left 0.098 m / 0.110 m and one reversal in the window (this test failed)."""

import numpy as np
import pytest

from auv_fmu.master import piecewise_constant
from auv_fmu.metrics import sign_reversals

SERVO = {"tau_delta": 0.1, "delta_rate_max": 0.5235987755982988}
SWITCH_ON = 60.0
WINDOW = (85.0, 100.0)
CURRENTS = {"head current": ("u_current", -2.0), "downwelling": ("w_current", 0.5)}


@pytest.fixture(scope="module")
def current_run(cosim, plant_fmu, controller_fmu, stern_plane):
    cache = {}

    def run(plane, current):
        if (plane, current) not in cache:
            name, value = CURRENTS[current]
            start = dict(SERVO, **(stern_plane if plane == "stern" else {}))
            cache[plane, current] = cosim.closed_loop(
                plant_fmu, controller_fmu, stop_time=100.0, step=0.01, plant_start=start,
                plant_schedule={name: piecewise_constant([(0.0, 0.0), (SWITCH_ON, value)])})
        return cache[plane, current]

    return run


def depth_error_and_reversals(r):
    t = r["time"]
    window = (t >= WINDOW[0] - 1e-9) & (t <= WINDOW[1] + 1e-9)
    return np.max(np.abs(r["plant.y_e"][window] - 50.0)), sign_reversals(t, r["controller.delta_e"], WINDOW)


@pytest.mark.parametrize("plane", ["forward", "stern"])
def test_a_head_current_switched_on_at_60_s_is_held(current_run, plane):
    r = current_run(plane, "head current")
    t = r["time"]
    assert np.array_equal(r["plant.u_current"], np.where(t >= SWITCH_ON - 1e-9, -2.0, 0.0))
    error, reversals = depth_error_and_reversals(r)
    assert error <= 0.1 and reversals == 0, (error, reversals)  # measured 0.0010-0.0012 m, 0
    # The head current slows the vehicle over ground: x_e gains 2 m/s less after 60 s.
    before, after = np.diff(r["plant.x_e"][[5000, 5999]]) / 9.99, np.diff(r["plant.x_e"][[9000, 9999]]) / 9.99
    assert after[0] - before[0] == pytest.approx(-2.0, abs=0.01), (before, after)


@pytest.mark.parametrize("plane", ["forward", "stern"])
def test_dy_e_shifts_by_w_current_at_once(current_run, plane):
    """The runs agree bit for bit up to 60 s (no current yet; u_current does not enter dy_e); at
    60 s, before any step with it, the downwelling's dy_e is the head current's + 0.5 m/s."""
    head, down = current_run(plane, "head current"), current_run(plane, "downwelling")
    i = int(np.flatnonzero(head["time"] >= SWITCH_ON - 1e-9)[0])
    assert np.array_equal(head["plant.y_e"][:i + 1], down["plant.y_e"][:i + 1])
    assert np.array_equal(head["plant.dy_e"][:i], down["plant.dy_e"][:i])
    assert down["plant.dy_e"][i] - head["plant.dy_e"][i] == pytest.approx(0.5, abs=1e-12)
    assert down["plant.w_current"][i] == 0.5 and down["plant.w_current"][i - 1] == 0.0


@pytest.mark.parametrize("plane", ["forward", "stern"])
def test_a_downwelling_switched_on_at_60_s_is_held(current_run, plane):
    r = current_run(plane, "downwelling")
    error, reversals = depth_error_and_reversals(r)
    assert error <= 0.1 and reversals == 0, (error, reversals)  # measured 0.0015 / 0.0012 m, 0
    # The current really pushed the vehicle off (the test sees a disturbance, not a quiet run) and the
    # estimator's pitch offset and the outer integral took it up: after it the pitch is about 1 deg
    # nose-down against the path angle -asin(0.5/30) the depth asks for.
    t = r["time"]
    assert np.max(np.abs(r["plant.y_e"][t >= SWITCH_ON] - 50.0)) > 0.3
    assert np.mean(r["plant.theta"][t >= WINDOW[0]]) < np.mean(r["plant.theta"][(t >= 50.0) & (t < SWITCH_ON)]) - np.radians(0.5)
