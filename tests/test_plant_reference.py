"""The plant FMU against an independent scipy integration of eq. (1), and the default
coefficients against an independent Python derivation from the spec's physical table."""

import math
import re
from decimal import Decimal

import numpy as np
import pytest
import scipy.linalg
from fmpy import simulate_fmu
from fmpy.simulation import Input

import reference_model as ref
from fmu_util import doublet, input_signal, run_loop
from reference_model import K_NAMES, OUTPUTS, STATES

# Largest admissible deviation from the tight-tolerance reference at communication points.
# A correct RK4 with 10 ms substeps stays 30x or more below these on every scenario here
# (measured with a Python RK4: <= 3e-9 in v, alpha, theta, y_e, x_e and Theta and <= 5e-8
# in omega_z1 and dy_e); y_e's 1e-6 m is the spec's.
TOL = {
    "v": 1e-7,
    "alpha": 1e-7,
    "omega_z1": 1e-6,
    "theta": 1e-7,
    "y_e": 1e-6,
    "x_e": 1e-6,
    "dy_e": 1e-6,
    "Theta": 1e-7,
}
TOL_VEC = np.array([TOL[n] for n in OUTPUTS])

DOUBLET = doublet()  # +5 deg at 1..3 s, -5 deg at 3..5 s, then 0; switches on the 10 ms and 100 ms grids
T_END = 20.0
X0_DEFAULT = [30.0, 0.0, 0.0, 0.0, 0.0, 0.0]


def assert_matches_reference(times, got, expected, context):
    err = np.abs(np.asarray(got) - np.asarray(expected))
    bad = err > TOL_VEC
    if bad.any():
        lines = []
        for j, name in enumerate(OUTPUTS):
            if bad[:, j].any():
                i = int(np.argmax(err[:, j]))
                lines.append(
                    f"{name}: max |FMU - reference| = {err[i, j]:.3e} > {TOL[name]:.0e} at t = {times[i]:g} "
                    f"(FMU {float(got[i][j])!r}, reference {float(expected[i][j])!r})"
                )
        pytest.fail(f"{context}:\n" + "\n".join(lines))


def x0_of(values):
    return [values.get(s + "_0", ref.INITIAL_DEFAULTS[s + "_0"]) for s in STATES]


# ---------------------------------------------------------------------------
# The derivation (pure Python: checks this file's reading of the spec)
# ---------------------------------------------------------------------------


def within_printed_precision(value, printed):
    d = Decimal(printed)
    half_ulp = Decimal(1).scaleb(d.as_tuple().exponent) / 2
    return abs(Decimal(repr(value)) - d) <= half_ulp


def test_python_derivation_reproduces_the_spec_quoted_values():
    k = ref.derive_coefficients()
    for name, printed in ref.SPEC_QUOTED.items():
        assert within_printed_precision(k[name], printed), f"{name}: derived {k[name]!r}, spec {printed}"
    zero = [n for n in K_NAMES if n not in ref.SPEC_QUOTED]
    assert all(k[n] == 0.0 for n in zero)


def transmission_zeros(k, v=30.0):
    """Zeros of delta_e -> y_e of eq. (1) linearised at straight and level flight."""
    x0 = np.array([v, 0, 0, 0, 0, 0], dtype=float)
    f = lambda x, u: np.array(ref.rhs(0.0, x, k, u))  # noqa: E731
    eps = 1e-6
    A = np.column_stack([(f(x0 + eps * e, 0.0) - f(x0 - eps * e, 0.0)) / (2 * eps) for e in np.eye(6)])
    B = ((f(x0, eps) - f(x0, -eps)) / (2 * eps)).reshape(6, 1)
    C = np.zeros((1, 6))
    C[0, 4] = 1.0
    M = np.block([[A, B], [C, np.zeros((1, 1))]])
    N = np.block([[np.eye(6), np.zeros((6, 1))], [np.zeros((1, 7))]])
    z = scipy.linalg.eigvals(M, N)
    return z[np.isfinite(z)]


def test_python_model_has_the_spec_zeros():
    """Spec: zeros at -7.33 +- 3.75j (forward plane) and +6.44 (stern plane)."""
    fwd = transmission_zeros(ref.derive_coefficients(0.4))
    assert np.min(np.abs(fwd - complex(-7.33, 3.75))) < 0.01
    assert np.min(np.abs(fwd - complex(-7.33, -3.75))) < 0.01
    assert all(z.real < 1e-6 for z in fwd), fwd
    stern = transmission_zeros(ref.derive_coefficients(-0.4))
    assert np.min(np.abs(stern - 6.44)) < 0.01, stern


# ---------------------------------------------------------------------------
# Default parameter values of the FMU
# ---------------------------------------------------------------------------


def test_default_start_values_equal_the_python_derivation(plant_md):
    expected = ref.default_parameters()
    starts = {v.name: v.start for v in plant_md.modelVariables}
    for name, want in expected.items():
        got = float(starts[name])
        if want == 0.0:
            assert got == 0.0, f"{name}: start {starts[name]}, expected 0"
        else:
            assert got == pytest.approx(want, rel=1e-12, abs=0), f"{name}: start {starts[name]}, derived {want!r}"


def test_default_start_values_equal_the_spec_quoted_values(plant_md):
    starts = {v.name: float(v.start) for v in plant_md.modelVariables if v.start is not None}
    for name, printed in ref.SPEC_QUOTED.items():
        assert within_printed_precision(starts[name], printed), f"{name}: start {starts[name]!r}, spec {printed}"


def test_values_in_initialization_mode_equal_the_start_values(new_plant, plant_md):
    """What the instance actually uses is the model description's start (FMI 2.0 allows
    fmi2GetReal from initialization mode on, not right after fmi2Instantiate)."""
    p = new_plant()
    p.fmu.setupExperiment(startTime=0.0)
    p.fmu.enterInitializationMode()
    names = ref.PARAMETERS
    got = p.get(*names)
    starts = {v.name: float(v.start) for v in plant_md.modelVariables if v.start is not None}
    for name, value in zip(names, got):
        assert value == starts[name], f"{name}: getReal {value!r}, start {starts[name]!r}"


def test_forward_plane_set_equals_the_defaults(forward_plane):
    expected = ref.default_parameters()
    for name, value in forward_plane.items():
        assert name in expected, f"forward-plane.json has unknown name {name}"
        assert value == pytest.approx(expected[name], rel=1e-12, abs=0 if expected[name] else 1e-300), name
    for name in K_NAMES:
        assert name in forward_plane, f"forward-plane.json lacks {name}"


# ---------------------------------------------------------------------------
# Default plant, 5 deg doublet, 20 s
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def reference_doublet_10ms():
    times = np.array([i * 0.01 for i in range(2001)])
    return times, ref.simulate_reference(ref.derive_coefficients(), X0_DEFAULT, DOUBLET, times)


def parse_calls(calls, vr_delta_e):
    """From fmpy's FMI call log: the delta_e value in force at each fmi2DoStep."""
    applied = []
    current = None
    for msg in calls:
        if msg.startswith("fmi2SetReal(") and re.search(r"vr=\[%d\]" % vr_delta_e, msg):
            current = float(re.search(r"value=\[([^\]]*)\]", msg).group(1))
        elif msg.startswith("fmi2DoStep("):
            t = float(re.search(r"currentCommunicationPoint=([^,]+),", msg).group(1))
            h = float(re.search(r"communicationStepSize=([^,]+),", msg).group(1))
            applied.append((t, h, current))
    return applied


def test_fmpy_input_interpolation_is_piecewise_constant_at_communication_points():
    """The assumption the simulate_fmu tests rest on, checked against fmpy's own interpolation."""
    sig = input_signal(DOUBLET, T_END)
    table = np.array([sig["delta_e"]])
    for h in (0.001, 0.01, 0.1):
        for i in range(int(round(T_END / h))):
            t = i * h
            value, _ = Input.interpolate(time=t, t=sig["time"], table=table, after_event=True)
            assert value[0] == pytest.approx(ref.piecewise(DOUBLET, t), abs=1e-16), (h, t)


@pytest.mark.parametrize("h", [0.01, 0.1])
def test_doublet_with_simulate_fmu(plant_dir, plant_md, h):
    calls = []
    res = simulate_fmu(
        plant_dir,
        model_description=plant_md,
        start_time=0.0,
        stop_time=T_END,
        output_interval=h,
        input=input_signal(DOUBLET, T_END),
        output=OUTPUTS,
        fmi_call_logger=calls.append,
    )
    # what fmpy actually applied: the schedule's value at the start of each step
    vr = {v.name: v.valueReference for v in plant_md.modelVariables}["delta_e"]
    applied = parse_calls(calls, vr)
    n = int(round(T_END / h))
    assert len(applied) == n, f"{len(applied)} doStep calls, expected {n}"
    for i, (t, step, u) in enumerate(applied):
        assert t == pytest.approx(i * h, abs=1e-9)
        assert step == pytest.approx(h, rel=1e-9)
        assert u == pytest.approx(ref.piecewise(DOUBLET, t), abs=1e-16), f"delta_e {u} applied at t={t}"

    times = res["time"]
    assert len(times) == n + 1
    got = np.column_stack([res[name] for name in OUTPUTS])
    expected = ref.simulate_reference(ref.derive_coefficients(), X0_DEFAULT, DOUBLET, times)
    assert_matches_reference(times, got, expected, f"simulate_fmu, output_interval {h}")
    assert abs(got[-1, OUTPUTS.index("y_e")] - expected[-1, OUTPUTS.index("y_e")]) <= 1e-6
    assert times[-1] == pytest.approx(T_END)


@pytest.mark.parametrize("h", [0.01, 0.05])
def test_doublet_with_fmu2slave_loop(new_plant, h, reference_doublet_10ms):
    p = new_plant()
    p.initialize()
    times, got = run_loop(p, DOUBLET, 0.0, T_END, h)
    ref_times, ref_out = reference_doublet_10ms
    step = int(round(h / 0.01))
    expected = ref_out[::step]
    assert np.allclose(ref_times[::step], times, atol=1e-9)
    assert_matches_reference(times, got, expected, f"FMU2Slave loop, step {h}")
    y_e = OUTPUTS.index("y_e")
    assert abs(got[-1, y_e] - expected[-1, y_e]) <= 1e-6, f"y_e(20 s) FMU {got[-1, y_e]!r} reference {expected[-1, y_e]!r}"
    # the doublet really moved the vehicle (guards against a plant that ignores delta_e)
    assert expected[-1, y_e] > 5.0


def test_simulate_fmu_and_fmu2slave_loop_agree(plant_dir, plant_md, new_plant):
    res = simulate_fmu(plant_dir, model_description=plant_md, stop_time=T_END, output_interval=0.01,
                       input=input_signal(DOUBLET, T_END), output=OUTPUTS)
    p = new_plant()
    p.initialize()
    _, got = run_loop(p, DOUBLET, 0.0, T_END, 0.01)
    fm = np.column_stack([res[name] for name in OUTPUTS])
    assert np.max(np.abs(fm - got)) < 1e-12


# ---------------------------------------------------------------------------
# Every term of eq. (1)
# ---------------------------------------------------------------------------

SHORT = [(0.0, 0.0), (1.0, math.radians(5.0)), (2.0, -math.radians(5.0)), (3.0, 0.0)]
# values for the coefficients that are 0 by default; the others are scaled by 1.1
NONZERO = {
    "k14": -0.5, "k231": 0.8, "k24": 2.0, "k25": 0.3, "k26": -0.3, "k27": 0.5, "k28": 0.2,
    "k301": -0.05, "k302": 0.05, "k34": 0.2, "k35": -0.02, "k36": 0.02, "k38": 0.01,
}
INITIAL_MODERATE = {"v_0": 28.0, "alpha_0": 0.03, "omega_z1_0": -0.02, "theta_0": 0.15, "y_e_0": 3.0, "x_e_0": -2.0}
INITIAL_LARGE = {"v_0": 25.0, "alpha_0": 0.3, "omega_z1_0": 0.2, "theta_0": 0.6, "y_e_0": 10.0, "x_e_0": -5.0}


def perturbed(name, k):
    return NONZERO[name] if name in NONZERO else 1.1 * k[name]


def all_terms_set():
    k = ref.derive_coefficients()
    return {n: perturbed(n, k) for n in K_NAMES}


def run_fmu(new_plant, start_values, schedule, t_end, h=0.01):
    p = new_plant()
    p.initialize(start_values)
    return run_loop(p, schedule, 0.0, t_end, h)


@pytest.mark.parametrize("name", K_NAMES)
def test_each_term_alone(new_plant, name):
    """One coefficient changed from its default (a zero one made nonzero), off-trim start."""
    k = ref.derive_coefficients()
    k[name] = perturbed(name, k)
    start = dict(INITIAL_MODERATE, **{name: k[name]})
    times, got = run_fmu(new_plant, start, SHORT, 5.0)
    expected = ref.simulate_reference(k, x0_of(start), SHORT, times)
    assert_matches_reference(times, got, expected, f"{name} = {k[name]!r}")


@pytest.mark.parametrize("initial", ["moderate", "large"])
def test_all_terms_together(new_plant, initial):
    k = all_terms_set()
    x0 = INITIAL_MODERATE if initial == "moderate" else INITIAL_LARGE
    start = dict(x0, **k)
    t_end = 5.0 if initial == "moderate" else 3.0
    times, got = run_fmu(new_plant, start, SHORT, t_end)
    expected = ref.simulate_reference(k, x0_of(start), SHORT, times)
    assert_matches_reference(times, got, expected, f"all 23 terms nonzero, {initial} initial state")


def _mutant(replace):
    def basis_fn(x, u):
        V, A, W = ref.basis(x, u)
        v, a, w, th = x[0], x[1], x[2], x[3]
        env = {"v": v, "a": a, "w": w, "th": th, "Th": th - a, "u": u, "sin": math.sin, "cos": math.cos}
        groups = {"V": V, "A": A, "W": W}
        for (group, name), expr in replace.items():
            if name == "*":
                for n in groups[group]:
                    groups[group][n] = groups[group][n] * eval(expr, env)
            else:
                groups[group][name] = eval(expr, env)
        return V, A, W

    return basis_fn


GROUP = {n: ("V" if n in ("k11", "k14", "k18") else "A" if n[:2] == "k2" else "W") for n in K_NAMES}
FORM_MUTANTS = {
    "alpha eq. without 1/v": {("A", "*"): "v"},
    "k231/k232 forms swapped": {("A", "k231"): "sin(a)", ("A", "k232"): "a*cos(a)"},
    "k301/k302 forms swapped": {("W", "k301"): "a*cos(a)", ("W", "k302"): "sin(a)"},
    "k26/k27 forms swapped": {("A", "k26"): "sin(th)", ("A", "k27"): "cos(th)"},
    "k36/k37 forms swapped": {("W", "k36"): "sin(th)", ("W", "k37"): "cos(th)"},
    "k25 with theta": {("A", "k25"): "cos(th)"},
    "k35 with theta": {("W", "k35"): "cos(th)"},
    "k24 with theta": {("A", "k24"): "a*sin(th)"},
    "k34 with theta": {("W", "k34"): "a*sin(th)"},
    "k14 with theta": {("V", "k14"): "sin(th)"},
    "k18 without cos": {("V", "k18"): "1.0"},
    "k22 without v": {("A", "k22"): "w"},
    "k29 with v not v^2": {("A", "k29"): "v*u"},
    "k39 with v not v^2": {("W", "k39"): "v*u"},
    "k32 without v": {("W", "k32"): "w"},
}


def test_the_reference_comparison_detects_wrong_equations():
    """Guard on this file: dropping any one term, or the typical slips in the trigonometric
    terms, changes the result by far more than TOL in the scenarios above."""
    k0 = ref.derive_coefficients()
    times = np.linspace(0.0, 5.0, 51)

    def worst(k, start, mutant, t):
        a = ref.simulate_reference(k, x0_of(start), SHORT, t)
        b = ref.simulate_reference(k, x0_of(start), SHORT, t, basis_fn=mutant)
        return np.max(np.abs(a - b) / TOL_VEC)

    for name in K_NAMES:
        k = dict(k0)
        k[name] = perturbed(name, k0)
        dropped = _mutant({(GROUP[name], name): "0.0"})
        assert worst(k, INITIAL_MODERATE, dropped, times) > 100, f"dropping {name} is not detected"
    k = all_terms_set()
    t_large = np.linspace(0.0, 3.0, 31)
    for label, replace in FORM_MUTANTS.items():
        assert worst(k, INITIAL_LARGE, _mutant(replace), t_large) > 100, f"'{label}' is not detected"


# ---------------------------------------------------------------------------
# Clamping of delta_e
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_command_beyond_delta_max_is_clamped(new_plant, sign):
    big = [(0.0, 0.0), (1.0, sign * math.radians(60.0)), (2.0, 0.0)]
    limit = [(0.0, 0.0), (1.0, sign * math.radians(30.0)), (2.0, 0.0)]
    times, got_big = run_fmu(new_plant, {}, big, 4.0)
    _, got_limit = run_fmu(new_plant, {}, limit, 4.0)
    assert np.max(np.abs(got_big - got_limit)) < 1e-12, "a 60 deg command does not behave as 30 deg"
    expected = ref.simulate_reference(ref.derive_coefficients(), X0_DEFAULT, limit, times)
    assert_matches_reference(times, got_limit, expected, "30 deg command")
    unclamped = ref.simulate_reference(ref.derive_coefficients(), X0_DEFAULT, big, times, delta_max=math.inf)
    assert np.max(np.abs(unclamped - expected) / TOL_VEC) > 100  # the check above can fail


def test_delta_max_parameter_sets_the_limit(new_plant):
    limit = math.radians(10.0)
    cmd = [(0.0, 0.0), (1.0, math.radians(20.0)), (2.0, -math.radians(20.0)), (3.0, 0.0)]
    times, got = run_fmu(new_plant, {"delta_max": limit}, cmd, 4.0)
    expected = ref.simulate_reference(ref.derive_coefficients(), X0_DEFAULT, cmd, times, delta_max=limit)
    assert_matches_reference(times, got, expected, "delta_max = 10 deg, 20 deg commands")
