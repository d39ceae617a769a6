"""Closed loop with the pitch cascade (the controller's default structure), issue 8: the forward- and
stern-plane vehicles, with and without the plant's fin servo, co-simulated by auv_fmu.master.closed_loop
for 60 s with the command 50 m; and the depth structure ({"structure": 2}) reproducing the paper's case study.

Acceptance (spec section 5): max |y_e - 50| over 50-60 s <= 0.1 m, max |theta| <= 30 deg, no sign reversal of
delta_e over 50-60 s, fin command rate after 10 s <= 60 deg/s. Each configuration runs once per session.
"""

import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

Y_CMD = 50.0
DELTA_MAX = math.radians(30.0)
SETTLED = 0.1  # m, over 50-60 s
THETA_LIMIT = math.radians(30.0)
RATE_LIMIT = math.radians(60.0)  # rad/s, max |d delta_e/dt| after 10 s
SERVO_RATE = math.radians(30.0)  # rad/s, the fin-servo set's rate limit
K39_PRIOR = 0.0126885

PLAIN = [("gauss-seidel", 0.001), ("gauss-seidel", 0.01), ("gauss-seidel", 0.05), ("jacobi", 0.01), ("jacobi", 0.05)]
WITH_SERVO = [("gauss-seidel", 0.01), ("gauss-seidel", 0.05)]
CASES = ([(plane, master, h, False) for plane in ("forward", "stern") for master, h in PLAIN]
         + [(plane, master, h, True) for plane in ("forward", "stern") for master, h in WITH_SERVO])
IDS = [f"{p}-{m}-{h * 1000:g}ms{'-servo' if s else ''}" for p, m, h, s in CASES]


def window(r, t0, t1=math.inf):
    t = r["time"]
    return (t >= t0 - 1e-9) & (t <= t1 + 1e-9)


def at(r, name, when):
    i = int(np.argmin(np.abs(r["time"] - when)))
    assert abs(r["time"][i] - when) < 1e-9, f"{when} s is not a communication point"
    return float(r[name][i])


def start_of(md, name):
    (v,) = [v for v in md.modelVariables if v.name == name]
    return float(v.start)


@pytest.fixture(scope="module")
def fin_servo(stern_plane_path):
    with open(Path(stern_plane_path).parent / "fin-servo.json", encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def controller_sets(controller_fmu):
    """The controller's parameter sets as shipped in the FMU."""
    with zipfile.ZipFile(controller_fmu) as zf:
        return {Path(n).stem: json.loads(zf.read(n)) for n in zf.namelist()
                if n.startswith("resources/parameter-sets/") and n.endswith(".json")}


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def case(request, closed_loop_run, forward_plane, stern_plane, fin_servo):
    plane, master, h, servo = request.param
    start = dict(forward_plane if plane == "forward" else stern_plane)
    if servo:
        start.update(fin_servo)
    return request.param, closed_loop_run(step=h, master=master, plant_start=start)


def figures(r):
    late = window(r, 50.0, 60.0)
    d = r["controller.delta_e"]
    after = window(r, 10.0)
    rate = np.abs(np.diff(d[after]) / np.diff(r["time"][after]))
    return {
        "settling error (m)": float(np.max(np.abs(r["plant.y_e"][late] - Y_CMD))),
        "max |theta| (deg)": math.degrees(float(np.max(np.abs(r["plant.theta"])))),
        "reversals 50-60 s": int(np.sum(d[late][1:] * d[late][:-1] < 0)),
        "max fin command rate after 10 s (deg/s)": math.degrees(float(np.max(rate))),
    }


# ---------------------------------------------------------------------------
# Acceptance
# ---------------------------------------------------------------------------


def test_settles_within_10cm_smoothly_and_pitches_below_30deg(case):
    (plane, master, h, servo), r = case
    f = figures(r)
    print(f"{plane} {master} {h * 1000:g} ms servo={servo}: {f}")
    assert f["settling error (m)"] <= SETTLED, f
    assert f["max |theta| (deg)"] <= math.degrees(THETA_LIMIT), f
    assert f["reversals 50-60 s"] == 0, f
    assert f["max fin command rate after 10 s (deg/s)"] <= math.degrees(RATE_LIMIT), f


def test_every_output_is_finite_and_the_command_within_its_limit(case):
    _, r = case
    for name, x in r.items():
        assert np.all(np.isfinite(x)), name
    assert np.max(np.abs(r["controller.delta_e"])) <= DELTA_MAX * (1 + 1e-12)


def servo_response(d0, command, h, tau, rate):
    """The exact solution of d' = clamp((command - d)/tau, +-rate) over h, command held: a ramp at the rate
    limit until |command - d| = rate tau, then the exponential lag."""
    gap = command - d0
    ramp = max(abs(gap) - rate * tau, 0.0) / rate
    if ramp >= h:
        return d0 + math.copysign(rate * h, gap)
    d1 = command - math.copysign(min(abs(gap), rate * tau), gap)
    return command - (command - d1) * math.exp(-(h - ramp) / tau)


def test_the_fin_acts_as_configured(case, fin_servo):
    """Without the servo the plane deflection is the clamped command of the previous communication point
    (the plant's outputs are read before the controller's, both masters); with it, the fin follows the
    rate-limited lag, checked step by step against its exact solution."""
    (_, master, h, servo), r = case
    applied, command = r["plant.delta_applied"], np.clip(r["controller.delta_e"], -DELTA_MAX, DELTA_MAX)
    assert applied[0] == 0.0
    if not servo:
        assert np.array_equal(applied[1:], command[:-1])
        return
    tau, rate = fin_servo["tau_delta"], fin_servo["delta_rate_max"]
    assert (tau, rate) == (0.1, SERVO_RATE)
    want = [servo_response(applied[i], command[i], h, tau, rate) for i in range(len(applied) - 1)]
    assert np.max(np.abs(applied[1:] - want)) <= 1e-7
    assert np.max(np.abs(np.diff(applied) / np.diff(r["time"]))) <= SERVO_RATE * (1 + 1e-9)
    assert np.max(np.abs(applied - command)) > math.radians(0.2), "the test must see the servo lag"


# ---------------------------------------------------------------------------
# The cascade's diagnostic outputs (Gauss-Seidel: the controller saw the recorded plant outputs)
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def gs10(closed_loop_run, forward_plane):
    return closed_loop_run(step=0.01, master="gauss-seidel", plant_start=forward_plane)


def test_cascade_signals_are_consistent_with_the_sensors(gs10, controller_md):
    r = gs10
    lam_t = start_of(controller_md, "lambda_t")
    theta_max = start_of(controller_md, "theta_max")
    assert lam_t == 3.0 and theta_max == pytest.approx(math.radians(20.0), rel=1e-15)
    # The cascade reads its measurement estimator's estimates (the default, estimator = true) ...
    assert np.max(np.abs(r["controller.e"] - (r["controller.y_e_hat"] - r["controller.y_ref"]))) <= 1e-9
    assert np.max(np.abs(r["controller.e_t"] - (r["controller.theta_hat"] - r["controller.theta_d"]))) <= 1e-12
    s_t = (r["controller.omega_z1_hat"] - r["controller.dtheta_d"]) + lam_t * r["controller.e_t"]
    assert np.max(np.abs(r["controller.S_t"] - s_t)) <= 1e-12
    # ... which, with perfect sensors, stay close to them: theta_hat integrates the gyro and y_hat the
    # depth rate by Euler over the step with the rates of its start (measured: 0.011 deg, 0.012 m, in
    # the dive); omega_hat lags in the dive where the unmodelled rest of the pitch equation changes
    # fastest (measured 1.5 deg/s), and settles on the gyro.
    assert np.max(np.abs(r["controller.theta_hat"] - r["plant.theta"])) <= math.radians(0.02)
    assert np.max(np.abs(r["controller.y_e_hat"] - r["plant.y_e"])) <= 0.02
    assert np.max(np.abs(r["controller.omega_z1_hat"] - r["plant.omega_z1"])) <= math.radians(2.0)
    late = window(r, 50.0, 60.0)
    assert np.max(np.abs(r["controller.omega_z1_hat"][late] - r["plant.omega_z1"][late])) <= math.radians(0.01)
    assert np.max(np.abs(r["controller.theta_c"])) <= theta_max
    # The filter starts at rest at the measured pitch; the outer integral at 0.
    assert (r["controller.theta_d"][0], r["controller.dtheta_d"][0], r["controller.z"][0]) == (0.0, 0.0, 0.0)
    k = r["controller.k_hat_t"]
    assert k[0] == K39_PRIOR
    assert np.all(k >= 0.5 * K39_PRIOR) and np.all(k <= 2.0 * K39_PRIOR)


def test_outputs_of_the_inactive_depth_law(gs10, controller_md):
    for name in ("S", "Y_hat", "u_c"):
        assert np.all(gs10[f"controller.{name}"] == 0.0), name
    assert np.all(gs10["controller.k_hat"] == start_of(controller_md, "k_hat_start"))


# ---------------------------------------------------------------------------
# The depth structure: today's paper law
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_law(closed_loop_run):
    return closed_loop_run(step=0.01, master="gauss-seidel", controller_start={"structure": 2})


def test_structure_2_reproduces_the_papers_case_study(paper_law, controller_md):
    """The case study of the README at Gauss-Seidel 10 ms: y_e(10 s) 29.70 m, y_e(30 s) 49.12 m."""
    assert at(paper_law, "plant.y_e", 10.0) == pytest.approx(29.70, abs=0.005)
    assert at(paper_law, "plant.y_e", 30.0) == pytest.approx(49.12, abs=0.005)
    assert np.max(np.abs(paper_law["plant.y_e"][window(paper_law, 50.0, 60.0)] - Y_CMD)) <= SETTLED
    # Outputs of the inactive cascade.
    for name in ("theta_c", "theta_d", "dtheta_d", "ddtheta_d", "z", "e_t", "S_t", "Y_hat_t", "u_c_t"):
        assert np.all(paper_law[f"controller.{name}"] == 0.0), name
    assert np.all(paper_law["controller.k_hat_t"] == start_of(controller_md, "k39_prior"))
    assert np.any(paper_law["controller.S"] != 0.0)


def test_the_paper_law_parameter_set_is_structure_2_alone(controller_sets):
    assert controller_sets["paper-law"] == {"structure": 2}
    assert controller_sets["depth-known-terms"] == {"structure": 2, "known_terms": True,
                                                    "k_min": -0.0294204, "k_max": -0.0073551}


def test_the_pitch_cascade_set_lists_the_defaults(controller_sets, controller_md):
    cascade = controller_sets["pitch-cascade"]
    assert cascade["structure"] == 1 and isinstance(cascade["structure"], int)
    (structure,) = [v for v in controller_md.modelVariables if v.name == "structure"]
    assert structure.type == "Integer" and int(structure.start) == 1  # FMI 2.0: an Integer over the items
    assert "1 (pitch_cascade), 2 (depth)" in structure.description
    assert len(cascade) == 16
    for name, value in cascade.items():
        if name != "structure":
            assert start_of(controller_md, name) == value, name


def test_the_depth_law_loops_with_the_fin_servo(closed_loop_run, forward_plane, fin_servo, controller_sets):
    """Documented (spec section 5): with a rate-limited fin servo even the depth law with known_terms loops
    (theta passes 180 deg) instead of diving to 50 m, where the cascade settles."""
    r = closed_loop_run(step=0.01, master="gauss-seidel", plant_start={**forward_plane, **fin_servo},
                        controller_start=controller_sets["depth-known-terms"])
    assert math.degrees(float(np.max(np.abs(r["plant.theta"])))) > 180.0
    assert float(np.max(np.abs(r["plant.y_e"][window(r, 50.0, 60.0)] - Y_CMD))) > 1.0
