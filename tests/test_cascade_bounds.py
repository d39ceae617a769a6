"""Boundedness and Lyapunov behaviour of the pitch cascade in closed loop with the plant FMU.

A 300 s Gauss-Seidel co-simulation at 10 ms (fmpy.fmi2.FMU2Slave directly, the controller's
feedthrough honoured), the depth command changing 0 -> 50 -> 30 -> 70 -> 40 m.

What the theory gives (the paper's proof, applied to the pitch channel as the spec's section 5 does):
with the composite Lyapunov function V_total = S_t^2/2 + the weighted squared estimation errors of
W_ho, W_ih, k_hat_t and b_hat, the laws (16)-(19) make V_total' <= -Lambda_t S_Delta^2 in continuous
time, provided b_hat.w bounds the approximation error. So (a) every estimate stays bounded (k_hat_t
also by its projection), (b) S_Delta -> 0: |S_t| ends inside the boundary layer epsilon_t, (c) with
sigma = 0 the estimates move only while |S_t| > epsilon_t (S_Delta = 0 inside: a dead zone) and b_hat
never decreases ((19) is |S_Delta| w >= 0). V_total is not observable (the ideal weights are unknown),
so for V = S_t^2/2 alone: outside the layer S_t' = -Lambda_t S_t - sat(S_t/eps) b_hat.w + D, D the
part of the pitch dynamics not yet learnt, so V' <= -Lambda_t S_t^2 + |S_t| (|D| - b_hat.w): V can
only grow while a forcing |D| > Lambda_t |S_t| acts, i.e. while the command filter's acceleration
excites the unlearnt dynamics after a command change, and decays otherwise.

The assertions follow, with thresholds from what was measured (numbers in the comments; first with
the oracle of tests/law_oracle.py in this loop, then with the FMU):
- the estimates stay within bounds about 10x the measured maxima, k_hat_t within [0.5, 2] k39_prior;
- dead zone: a step that starts with |S_t| < epsilon_t leaves every estimate unchanged (to rounding);
  b_hat never decreases, and grows in every step that starts outside the layer;
- |S_t| <= 10 epsilon_t throughout (measured peak 4.1-4.5 epsilon_t at the 50 m dive), and
  <= 1.1 epsilon_t from 20 s after each command change on (measured <= 1.017);
- every excursion of |S_t| beyond 1.5 epsilon_t starts within 10 s of a command change (measured:
  two per change, within 3 s; a small third one at 8 s for the stern plane), and V decreases at
  every step from the excursion's peak until |S_t| is back within the margin (measured: each
  excursion rises while forced, then decreases monotonically);
- the estimates settle: over the last 40 s each changes by at most 1 % of its largest value.
"""

import json
import math

import numpy as np
import pytest

from fmu_util import TypedSlave, has_structure, start_values

H = 0.01
T_END = 300.0
COMMANDS = ((0.0, 50.0), (80.0, 30.0), (150.0, 70.0), (220.0, 40.0))
SENSORS = ("y_e", "dy_e", "theta", "omega_z1", "v")
ESTIMATES = ("norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4", "k_hat_t")
PITCH_CASCADE = 1

# Bounds about ten times the largest values measured over the run (forward plane / stern plane
# with the fin servo): norm_W_ih 1.6e-4 / 2.8e-4, norm_W_ho 0.38 / 0.50, b_hat_1 6.8e-4 / 1.0e-3,
# b_hat_2 1.0e-3 / 1.6e-3, b_hat_3 1.4e-4 / 2.6e-4, b_hat_4 7e-8 / 2e-7.
BOUNDS = {"norm_W_ih": 3e-3, "norm_W_ho": 5.0, "b_hat_1": 1e-2, "b_hat_2": 2e-2, "b_hat_3": 3e-3, "b_hat_4": 3e-6}
S_PEAK_MAX = 10.0  # x epsilon_t, whole run
S_SETTLED_MAX = 1.1  # x epsilon_t, from SETTLE_TIME after each command change
SETTLE_TIME = 20.0
MARGIN = 1.5  # x epsilon_t: excursions beyond it are the transients
TRANSIENT_TIME = 10.0


def command(t):
    y = COMMANDS[0][1]
    for t_change, value in COMMANDS:
        if t >= t_change:
            y = value
    return y


def closed_loop(plant, controller):
    """Gauss-Seidel at H: plant outputs at t -> controller inputs (and y_cmd) -> delta_e at t (direct
    feedthrough) -> plant input; then both step. Records the controller's outputs at each t (after its
    inputs are set: S_t and the estimates the step from t starts with) and the plant's."""
    n = int(round(T_END / H))
    names = controller.outputs_real
    rows, plant_rows = [], []
    for i in range(n + 1):
        t = i * H
        y = dict(zip(SENSORS, plant.get(SENSORS)))
        controller.set_inputs({**y, "y_cmd": command(t)})
        out = controller.get(names)
        rows.append(out)
        plant_rows.append([y[s] for s in SENSORS])
        if i == n:
            break
        plant.set_inputs({"delta_e": out[names.index("delta_e")]})
        plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        controller.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
    rec = {name: np.array(col) for name, col in zip(names, np.array(rows).T)}
    rec.update({name: np.array(col) for name, col in zip(SENSORS, np.array(plant_rows).T)})
    rec["time"] = np.arange(n + 1) * H
    return rec


def _servo_parameters(plant_md):
    if any(v.name == "tau_delta" for v in plant_md.modelVariables):
        return {"tau_delta": 0.1, "delta_rate_max": 30.0 * math.pi / 180.0}  # the contract's fin-servo.json
    return {}


@pytest.fixture(scope="module")
def runs(controller_dir, controller_md, plant_dir, plant_md):
    """The two closed loops, run once: forward plane without servo, stern plane with the fin servo
    (when the plant has it)."""
    if not has_structure(controller_md):
        pytest.skip("the controller FMU has no `structure` parameter (the pitch cascade has not been merged yet)")
    from conftest import PARAMETER_SETS

    stern = json.loads((PARAMETER_SETS / "stern-plane.json").read_text())
    cases = {"forward plane": {}, "stern plane, fin servo": {**stern, **_servo_parameters(plant_md)}}
    out = {}
    for label, plant_params in cases.items():
        plant = TypedSlave(plant_dir, plant_md, f"bounds-plant-{len(out)}")
        controller = TypedSlave(controller_dir, controller_md, f"bounds-controller-{len(out)}")
        try:
            plant.init(plant_params)
            y0 = dict(zip(SENSORS, plant.get(SENSORS)))
            params = start_values(controller_md)
            params["structure"] = PITCH_CASCADE
            controller.init(params, {**y0, "y_cmd": command(0.0)})
            out[label] = (closed_loop(plant, controller), params)
        finally:
            plant.free()
            controller.free()
    return out


CASES = ("forward plane", "stern plane, fin servo")


def holds(rec):
    """(start, end) index ranges of the constant-command stretches."""
    t = rec["time"]
    edges = [t_change for t_change, _ in COMMANDS] + [T_END + H]
    return [(np.searchsorted(t, a - 1e-9), np.searchsorted(t, b - 1e-9)) for a, b in zip(edges[:-1], edges[1:])]


@pytest.mark.parametrize("case", CASES)
def test_the_loop_tracks_and_stays_finite(runs, case):
    rec, _ = runs[case]
    for name, col in rec.items():
        assert np.isfinite(col).all(), f"{case}: {name} not finite"
    for (i0, i1), (_, y_cmd) in zip(holds(rec), COMMANDS):
        last = slice(i1 - 1000, i1)  # the last 10 s of each 70-80 s hold
        err = np.abs(rec["y_e"][last] - y_cmd).max()
        print(f"{case}: hold at {y_cmd} m: max |y_e - y_cmd| over its last 10 s {err:.3f} m")
        assert err < 0.2, f"{case}: does not settle at {y_cmd} m ({err:.3f} m)"
    assert np.degrees(np.abs(rec["theta"]).max()) < 20.0


@pytest.mark.parametrize("case", CASES)
def test_estimates_stay_bounded(runs, case):
    rec, params = runs[case]
    for name, bound in BOUNDS.items():
        peak = np.abs(rec[name]).max()
        print(f"{case}: max |{name}| = {peak:.3g} (bound {bound:g})")
        assert peak <= bound, f"{case}: {name} reaches {peak:.3g} > {bound:g}"
    lo, hi = sorted((0.5 * params["k39_prior"], 2.0 * params["k39_prior"]))
    k = rec["k_hat_t"]
    assert ((k >= lo) & (k <= hi)).all(), f"{case}: k_hat_t leaves [{lo}, {hi}]: {k.min()}..{k.max()}"


@pytest.mark.parametrize("case", CASES)
def test_dead_zone_and_monotone_b_hat(runs, case):
    """sigma = 0: inside the boundary layer S_Delta = 0, so (16)-(19) are all 0 and a step leaves the
    estimates as they were. Up to rounding: S - eps (S/eps) is a few ulp of eps (~1e-18), not 0, so
    the changes are ~1e-19 (measured <= 1.4e-19 on norm_W_ho ~ 0.4), against 1e-3 to 1e-2 of the
    estimate per step outside; the bound is 1e-12 of each estimate's scale. b_hat never decreases,
    and it grows in every step that starts outside the layer."""
    rec, params = runs[case]
    eps = params["epsilon_t"]
    inside = np.abs(rec["S_t"][:-1]) < eps
    assert inside.sum() > 1000 and (~inside).sum() > 100, "the run does not visit both regions"
    for name in ESTIMATES:
        col = rec[name]
        scale = abs(params["k39_prior"]) if name == "k_hat_t" else np.abs(col).max()
        change = np.abs(np.diff(col))
        worst = change[inside].max()
        print(f"{case}: {name}: largest change in a step inside the layer {worst:.2g}, outside "
              f"{change[~inside].max():.2g} (scale {scale:.2g})")
        assert worst <= 1e-12 * scale, (
            f"{case}: {name} changed by {worst:.3g} in a step that started inside the boundary layer "
            f"(first at t = {rec['time'][:-1][inside & (change > 1e-12 * scale)][0]:.2f} s)")
    for i in range(1, 5):
        b = rec[f"b_hat_{i}"]
        assert (np.diff(b) >= 0).all(), f"{case}: b_hat_{i} decreases"
    outside = np.abs(rec["S_t"][:-1]) > 1.01 * eps
    assert (np.diff(rec["b_hat_1"]) > 0)[outside].all(), "b_hat_1 must grow in every step that starts outside the layer"


@pytest.mark.parametrize("case", CASES)
def test_sliding_variable_enters_the_boundary_layer_and_stays(runs, case):
    rec, params = runs[case]
    eps = params["epsilon_t"]
    s = np.abs(rec["S_t"]) / eps
    print(f"{case}: max |S_t| = {s.max():.2f} epsilon_t")
    assert s.max() <= S_PEAK_MAX
    t = rec["time"]
    for (i0, i1), (t_change, _) in zip(holds(rec), COMMANDS):
        settled = (t[i0:i1] >= t_change + SETTLE_TIME)
        worst = s[i0:i1][settled].max()
        print(f"{case}: from {t_change + SETTLE_TIME:.0f} s to the next change: max |S_t| = {worst:.4f} epsilon_t")
        assert worst <= S_SETTLED_MAX, f"{case}: |S_t| reaches {worst:.3f} epsilon_t after {t_change + SETTLE_TIME} s"


def excursions(s, margin):
    """Maximal index runs where s > margin."""
    idx = np.flatnonzero(s > margin)
    if len(idx) == 0:
        return []
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)


@pytest.mark.parametrize("case", CASES)
def test_lyapunov_function_decreases_after_each_transient_peak(runs, case):
    rec, params = runs[case]
    eps = params["epsilon_t"]
    t = rec["time"]
    S = rec["S_t"]
    V = 0.5 * S**2
    runs_out = excursions(np.abs(S) / eps, MARGIN)
    assert runs_out, "no excursion beyond the margin: the run has no transient to examine"
    changes = np.array([c for c, _ in COMMANDS])
    for run in runs_out:
        t0 = t[run[0]]
        since = t0 - changes[changes <= t0].max()
        assert since <= TRANSIENT_TIME, (
            f"{case}: |S_t| leaves {MARGIN} epsilon_t at t = {t0:.2f} s, {since:.1f} s after the last command "
            "change: outside any transient")
        seg = V[run[0]:run[-1] + 2]  # up to the first step back within the margin
        peak = int(np.argmax(seg))
        rises_after_peak = np.flatnonzero(np.diff(seg[peak:]) >= 0)
        print(f"{case}: excursion {t0:.2f}-{t[run[-1]]:.2f} s, peak {math.sqrt(2 * seg[peak]) / eps:.2f} epsilon_t "
              f"at {t[run[0] + peak]:.2f} s")
        assert len(rises_after_peak) == 0, (
            f"{case}: V = S_t^2/2 grows again at t = {t[run[0] + peak + rises_after_peak[0]]:.2f} s after its peak, "
            f"while |S_t| > {MARGIN} epsilon_t")
    per_change = np.bincount(np.searchsorted(changes, [t[r[0]] for r in runs_out], side="right") - 1)
    assert per_change.max() <= 3, f"{case}: excursions per command change {per_change.tolist()}"


@pytest.mark.parametrize("case", CASES)
def test_estimates_settle(runs, case):
    rec, params = runs[case]
    last = rec["time"] >= T_END - 40.0
    for name in ESTIMATES:
        col = rec[name]
        scale = abs(params["k39_prior"]) if name == "k_hat_t" else np.abs(col).max()
        drift = np.ptp(col[last])
        print(f"{case}: {name} changes by {drift:.3g} over the last 40 s (scale {scale:.3g})")
        assert drift <= 0.01 * scale, f"{case}: {name} still moves by {drift:.3g} over the last 40 s"
