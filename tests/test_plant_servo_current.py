"""The plant's fin servo (rate limit and lag) and water current against the independent scipy
reference (reference_model.rhs_with_servo, FinServo, the current in rhs), in co-simulation and
Model Exchange: a doublet fast enough to drive the servo into its rate limit upwards and downwards,
with and without a current, on both planes; the low-level ME derivatives at states where the servo
is rate-limited either way or lags; and guards that a one-sided rate limit twice as fast, or a
current term of the wrong sign, changes these scenarios by far more than the tolerances."""

import ctypes
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

import reference_model as ref
from fmu_util import comm_points
from reference_model import OUTPUTS, piecewise
from test_plant_reference import TOL

RATE = math.radians(30.0)  # the fin-servo parameter set: tau 0.1 s, 30 deg/s
TAU = 0.1
SERVO = {"tau_delta": TAU, "delta_rate_max": RATE}
# +10 deg for 1 s, -10 deg for 1 s, then 0: each switch asks 100-200 deg/s of a 30 deg/s servo, so it
# is rate-limited up (0.5 s, 2.5 s) and down (1.5 s) before it settles into its lag.
FAST_DOUBLET = [(0.0, 0.0), (0.5, math.radians(10.0)), (1.5, -math.radians(10.0)), (2.5, 0.0)]
T_END = 5.0
COMPARED = OUTPUTS + ["delta_applied"]
# Against the error-controlled reference: where the servo leaves its rate limit inside an RK4 substep
# the right-hand side has a kink and the FMU's RK4 (10 ms) is about second-order there. Measured over
# these 5 s (both planes, h 10-50 ms, with and without the current): y_e 5.3e-5 m, dy_e 2.7e-5 m/s,
# x_e 3.8e-6 m, omega_z1 3.1e-6 rad/s, theta 9.3e-7 rad, alpha 5.4e-7 rad, delta_applied 6.2e-6 rad,
# all of it reproduced (to <= 5e-13) by a Python RK4 of the reference right-hand side. So two checks:
# against that RK4 (TOL_RK4: the equations), and against the exact solution (TOL_EXACT: the method).
TOL_EXACT = np.array([1e-7, 2e-6, 1e-5, 3e-6, 2e-4, 2e-5, 1e-4, 3e-6, 2e-5])
TOL_RK4 = np.full(len(COMPARED), 1e-10)
# CVode (relative tolerance 1e-12) steps onto the kinks under error control: measured <= 4.8e-10 (y_e).
TOL_ME = np.full(len(COMPARED), 1e-8)
HEAD_AND_DOWN = (-2.0, 0.5)  # a 2 m/s head current and a 0.5 m/s downwelling
CURRENTS = {"no current": (0.0, 0.0), "head current and downwelling": HEAD_AND_DOWN}


def coefficients(plane, stern_plane):
    return ref.derive_coefficients() if plane == "forward" else {n: stern_plane[n] for n in ref.K_NAMES}


def reference(k, t_out, current, servo=None, schedule=FAST_DOUBLET):
    servo = servo or ref.FinServo(TAU, RATE)
    return ref.simulate_reference(k, [30.0, 0, 0, 0, 0, 0], schedule, t_out, servo=servo, current=current,
                                  with_servo_position=True)


def rk4_reference(k, times, current, servo=None):
    servo = servo or ref.FinServo(TAU, RATE)
    return ref.simulate_rk4(k, [30.0, 0, 0, 0, 0, 0], FAST_DOUBLET, times, servo=servo, current=current)


def run_cs(new_plant, start, current, h, schedule=FAST_DOUBLET, t_end=T_END):
    """The plant in co-simulation: delta_e from the schedule at each t_i, the current held throughout."""
    p = new_plant()
    p.initialize(dict(start, u_current=current[0], w_current=current[1]))
    ts = comm_points(0.0, t_end, h)
    rows = [p.get(*COMPARED)]
    for t, t_next in zip(ts[:-1], ts[1:]):
        p.set(delta_e=piecewise(schedule, t))
        p.step(t, t_next - t)
        rows.append(p.get(*COMPARED))
    return np.array(ts), np.array(rows)


def assert_close(times, got, want, tol, context):
    err = np.abs(got - want)
    bad = err > tol
    if bad.any():
        lines = []
        for j, name in enumerate(COMPARED):
            if bad[:, j].any():
                i = int(np.argmax(err[:, j]))
                lines.append(f"{name}: max |FMU - reference| = {err[i, j]:.3e} > {tol[j]:.0e} at t = {times[i]:g}")
        pytest.fail(f"{context}:\n" + "\n".join(lines))


def fin_rate(times, acting):
    return np.diff(acting) / np.diff(times)


# ---------------------------------------------------------------------------
# The scenario drives the rate limit both ways (pure Python: guards the comparisons below)
# ---------------------------------------------------------------------------


def test_the_fast_doublet_saturates_the_servo_rate_up_and_down():
    t = np.round(np.arange(0.0, T_END + 1e-9, 0.001), 6)
    out = reference(ref.derive_coefficients(), t, (0.0, 0.0))
    rate = fin_rate(t, out[:, 8])
    limited_up = np.sum(rate > RATE * (1 - 1e-6)) * 0.001
    limited_down = np.sum(rate < -RATE * (1 - 1e-6)) * 0.001
    assert limited_up > 0.3 and limited_down > 0.4, (limited_up, limited_down)
    assert np.max(np.abs(rate)) <= RATE * (1 + 1e-6)
    lagging = (np.abs(rate) < 0.9 * RATE) & (np.abs(rate) > 0.01)  # the lag between and after the ramps
    assert np.sum(lagging) * 0.001 > 0.5


# ---------------------------------------------------------------------------
# Co-simulation
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("current", list(CURRENTS), ids=list(CURRENTS))
@pytest.mark.parametrize("plane, h", [("forward", 0.01), ("forward", 0.05), ("stern", 0.02)])
def test_co_simulation_follows_the_reference_servo_and_current(new_plant, stern_plane, plane, h, current):
    k = coefficients(plane, stern_plane)
    start = dict(SERVO, **(stern_plane if plane == "stern" else {}))
    times, got = run_cs(new_plant, start, CURRENTS[current], h)
    assert_close(times, got, rk4_reference(k, times, CURRENTS[current]), TOL_RK4,
                 f"{plane} plane, h = {h}, {current}, against RK4 of the reference right-hand side")
    want = reference(k, times, CURRENTS[current])
    assert_close(times, got, want, TOL_EXACT, f"{plane} plane, h = {h}, {current}, against the exact solution")
    y_e = OUTPUTS.index("y_e")
    assert abs(want[-1, y_e]) > 1.0, "the doublet must move the vehicle"


def test_dy_e_follows_w_current_at_once_and_x_e_u_current(new_plant):
    """Direct feedthrough: setting w_current between steps moves the dy_e output before any step;
    over a step the depth and the distance take the current's displacement."""
    p = new_plant()
    p.initialize(dict(SERVO))
    for i in range(100):
        p.set(delta_e=0.05)
        p.step(i * 0.01, 0.01)
    dy_before, y_before, x_before = p.get("dy_e", "y_e", "x_e")
    p.set(w_current=0.5, u_current=-2.0)
    assert p.get1("dy_e") == dy_before + 0.5
    assert p.get("y_e", "x_e") == [y_before, x_before], "the states only move with time"
    q = new_plant()  # the same run without the current: the hydrodynamics are unchanged
    q.initialize(dict(SERVO))
    for i in range(100):
        q.set(delta_e=0.05)
        q.step(i * 0.01, 0.01)
    for i in range(100, 200):
        p.set(delta_e=0.05)
        p.step(i * 0.01, 0.01)
        q.set(delta_e=0.05)
        q.step(i * 0.01, 0.01)
    body = ["v", "alpha", "omega_z1", "theta", "delta_applied"]
    assert p.get(*body) == q.get(*body)
    (yp, xp), (yq, xq) = p.get("y_e", "x_e"), q.get("y_e", "x_e")
    assert yp - yq == pytest.approx(0.5 * 1.0, abs=1e-9) and xp - xq == pytest.approx(-2.0 * 1.0, abs=1e-9)


# ---------------------------------------------------------------------------
# Model Exchange
# ---------------------------------------------------------------------------


def fmpy_inputs(schedule, stop, current):
    """Piecewise-constant delta_e (a repeated time stamp is an input event in ME) and a held current."""
    rows = []
    for i, (t, u) in enumerate(schedule):
        if i > 0:
            rows.append((t, schedule[i - 1][1], *current))
        rows.append((t, u, *current))
    rows.append((stop, schedule[-1][1], *current))
    return np.array(rows, dtype=[("time", float), ("delta_e", float), ("u_current", float), ("w_current", float)])


@pytest.mark.parametrize("current", list(CURRENTS), ids=list(CURRENTS))
def test_model_exchange_follows_the_reference_servo_and_current(plant_fmu, current):
    res = simulate_fmu(plant_fmu, fmi_type="ModelExchange", stop_time=T_END, output_interval=0.01,
                       relative_tolerance=1e-12, start_values=dict(SERVO),
                       input=fmpy_inputs(FAST_DOUBLET, T_END, CURRENTS[current]), output=COMPARED)
    t = res["time"]
    res = res[np.r_[np.diff(t) > 0, True]]  # ME repeats the event instants: keep the value after
    t_out = np.round(np.arange(0.0, T_END + 1e-9, 0.1), 10)
    got = np.column_stack([np.interp(t_out, res["time"], res[n]) for n in COMPARED])
    want = reference(ref.derive_coefficients(), t_out, CURRENTS[current])
    # (t_out lies on the 10 ms output grid: the interpolation returns the output points themselves.)
    assert_close(t_out, got, want, TOL_ME, f"Model Exchange (CVode), {current}")


# The fin position where the servo is rate-limited up, rate-limited down, and lags (command 0.1 rad).
SERVO_POSITIONS = {"limited up": -0.05, "limited down": 0.2, "lag": 0.09}


def test_model_exchange_servo_rate_is_the_references_both_ways(plant_dir, plant_md):
    from fmpy.fmi2 import FMU2Model

    fmu = FMU2Model(guid=plant_md.guid, unzipDirectory=plant_dir,
                    modelIdentifier=plant_md.modelExchange.modelIdentifier, instanceName="me-servo")
    fmu.instantiate()
    try:
        vr = {v.name: v.valueReference for v in plant_md.modelVariables}
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["tau_delta"], vr["delta_rate_max"]], [TAU, RATE])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        servo = ref.FinServo(TAU, RATE)
        k = ref.derive_coefficients()
        seen = set()
        for where, position in SERVO_POSITIONS.items():
            state = np.array([29.0, 0.02, 0.01, 0.1, 3.0, 40.0, position])
            fmu.setContinuousStates(state.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
            fmu.setReal([vr["delta_e"], vr["u_current"], vr["w_current"]], [0.1, -2.0, 0.5])
            dx = np.zeros(7)
            fmu.getDerivatives(dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
            want = ref.rhs_with_servo(0.0, state, k, 0.1, servo, current=(-2.0, 0.5))
            assert np.allclose(dx, want, rtol=1e-13, atol=1e-15), (where, dx, want)
            seen.add("up" if want[6] == RATE else "down" if want[6] == -RATE else "lag")
        assert seen == {"up", "down", "lag"}, seen
    finally:
        fmu.terminate()
        fmu.freeInstance()


# ---------------------------------------------------------------------------
# Guards: the comparisons above see a one-sided rate limit and a current of the wrong sign
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("mutant", ["rate limit twice as fast up", "rate limit twice as fast down",
                                    "w_current with the wrong sign", "u_current with the wrong sign"])
def test_the_comparisons_detect_a_wrong_servo_or_current(mutant):
    k = ref.derive_coefficients()
    t = np.round(np.arange(0.0, T_END + 1e-9, 0.05), 10)
    current = HEAD_AND_DOWN
    right = reference(k, t, current)
    servo, wrong_current = ref.FinServo(TAU, RATE), current
    if mutant == "rate limit twice as fast up":
        servo = ref.FinServo(TAU, RATE, rate_up=2 * RATE)
    elif mutant == "rate limit twice as fast down":
        servo = ref.FinServo(TAU, RATE, rate_down=2 * RATE)
    elif mutant == "w_current with the wrong sign":
        wrong_current = (current[0], -current[1])
    else:
        wrong_current = (-current[0], current[1])
    wrong = reference(k, t, wrong_current, servo=servo)
    assert np.max(np.abs(wrong - right) / TOL_EXACT) > 100, mutant
