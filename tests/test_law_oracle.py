"""The controller FMU against an independent numpy oracle of its law (tests/law_oracle.py).

The oracle is written from the README / spec / contract text, not from the Rust, so a wrong
law in the FMU (a term dropped, a sign flipped, a norm swapped) shows up as a difference here,
where tests that recompute formulas from the FMU's own intermediates cannot see it.

The controller runs alone, through its C API (fmpy.fmi2.FMU2Slave on the unzipped FMU), with a
deterministic input sequence that exercises every path of the law: moving sensors (sines,
ramps, jumps), command changes, step sizes from 1 ms to 70 ms (so 1 to 7 Euler substeps),
a stretch with v = 0 and v < 0, a stretch with |dy_e| > v (asin clamp), a stretch that
saturates delta_e, and several parameter sets per structure. After initialization, after every
input change and after every step, EVERY Real output of the FMU is compared to the oracle.

Tolerance: |fmu - oracle| <= TOL * max(1, |oracle|), TOL = 1e-9. Both sides compute in IEEE
double with the same formulas but a different order of operations (BLAS-free numpy sums,
nalgebra norms, libm vs numpy exp), so they differ by a few ulp per evaluation; the law is
Lipschitz (sat, clamp, |.|, projection are continuous), so over the ~1,500 steps of a run these
grow to the 1e-13 relative range (measured max printed by the test). 1e-9 leaves four orders of
margin above that and is still far below what any wrong term produces (the planted bugs change
outputs by 1e-4 to 1e2). Relative for large values because norm_W_ho reaches ~100 and u_c ~1e3.

Two facts that come from neither implementation anchor the oracle itself: the prefilter's
closed-form step response, and hand-computed first evaluations and steps from zero weights.
"""

import itertools
import math

import pytest

from conftest import freed_after
from fmu_util import TypedSlave as Controller, has_structure, start_values
import law_oracle
from law_oracle import DEG

TOL = 1e-9
PITCH_CASCADE, DEPTH = 1, 2
K29 = -0.0147102
K39 = 0.0126885


# ---------------------------------------------------------------------------------------------
# The FMU, driven directly (fmu_util.TypedSlave: FMU2Slave with typed parameter sets)
# ---------------------------------------------------------------------------------------------

_oracle_names = itertools.count()


@pytest.fixture
def make_controller(controller_dir, controller_md):
    yield from freed_after(lambda: Controller(controller_dir, controller_md, f"oracle{next(_oracle_names)}"))


# ---------------------------------------------------------------------------------------------
# The input sequence
# ---------------------------------------------------------------------------------------------

# Step sizes between 1 ms and 70 ms: exact multiples of 10 ms (where n must not round up), just
# above and below them, and odd ones; cycled deterministically.
STEPS = (0.001, 0.0137, 0.07, 0.01, 0.02, 0.0333, 0.005, 0.05, 0.0101, 0.0099, 0.03, 0.0456, 0.002, 0.069, 0.06,
         0.0555)


def sensors(t):
    """Deterministic, varied measurements: sines, a ramp, jumps at 4 s and 9 s, a stretch with
    v = 0 then v < 0 (11-12.5 s), a stretch with |dy_e| > v (13-13.5 s), a large pitch jump that
    saturates delta_e (15-17 s), a 40 m depth jump (17.5-18.5 s), command changes at 3, 8, 14 s."""
    y_e = 20.0 + 5.0 * math.sin(0.7 * t) + 0.8 * t + (6.0 if t >= 4.0 else 0.0) - (9.0 if t >= 9.0 else 0.0)
    dy_e = 3.5 * math.cos(0.7 * t) + 0.8 + 1.5 * math.sin(2.3 * t)
    theta = 0.1 * math.sin(1.3 * t) + (0.05 if t >= 4.0 else 0.0)
    omega_z1 = 0.13 * math.cos(1.3 * t) + 0.02 * math.sin(5.1 * t)
    v = 30.0 + 2.0 * math.sin(0.2 * t) - 0.3 * t
    if 11.0 <= t < 11.7:
        v = 0.0
    elif 11.7 <= t < 12.5:
        v = -2.0
    elif 13.0 <= t < 13.5:
        v, dy_e = 2.0, 2.5 + math.sin(t)  # dy_e/v beyond 1: Theta = asin(clamp) = +-pi/2
    if 15.0 <= t < 17.0:
        theta += 0.6  # e_t of 0.6 rad: the cascade's delta_e saturates; the depth law's too via S
        y_e += 15.0
    if 17.5 <= t < 18.5:
        y_e += 40.0  # far below the reference: the cascade's u_o beyond -theta_max (the other anti-windup side)
    y_cmd = 50.0 if t < 3.0 else (30.0 if t < 8.0 else (60.0 if t < 14.0 else 45.0))
    return {"y_e": y_e, "dy_e": dy_e, "theta": theta, "omega_z1": omega_z1, "v": v, "y_cmd": y_cmd}


def schedule(t_end):
    """(t, h) of each step."""
    out, t, i = [], 0.0, 0
    while t < t_end:
        h = STEPS[i % len(STEPS)]
        out.append((t, h))
        t += h
        i += 1
    return out


T_END = 20.0


# ---------------------------------------------------------------------------------------------
# Comparison
# ---------------------------------------------------------------------------------------------

class Comparison:
    def __init__(self, names):
        self.names = names
        self.worst = {n: 0.0 for n in names}
        self.count = 0
        self.saw = {"saturated": 0, "v_nonpositive": 0, "substeps": set(), "windup_high": 0, "windup_low": 0,
                    "estimated": 0}

    def check(self, where, fmu_out, oracle_out):
        self.count += 1
        missing = [n for n in self.names if n not in oracle_out]
        assert not missing, f"the oracle has no value for the FMU outputs {missing}"
        bad = []
        for n in self.names:
            a, b = fmu_out[n], oracle_out[n]
            err = abs(a - b) / max(1.0, abs(b))
            self.worst[n] = max(self.worst[n], err)
            if not err <= TOL:
                bad.append(f"{n}: fmu {a!r} oracle {b!r} (scaled diff {err:.3g})")
        assert not bad, f"{where}: FMU and oracle differ:\n  " + "\n  ".join(bad)

    def report(self, label):
        worst = max(self.worst.values())
        top = sorted(self.worst.items(), key=lambda kv: -kv[1])[:3]
        print(f"{label}: {self.count} comparisons, worst scaled difference {worst:.2e} "
              f"({', '.join(f'{n} {e:.1e}' for n, e in top)})")


def run_against_oracle(make_controller, controller_md, structure, overrides, label):
    params = start_values(controller_md)
    if has_structure(controller_md):
        params["structure"] = structure
    params.update(overrides)
    c = make_controller()
    u0 = sensors(0.0)
    c.init(params, u0)
    law = law_oracle.make_law(structure, params, u0)
    cmp = Comparison(c.outputs_real)
    cmp.check("after initialization", c.outputs(), law.outputs())
    delta_max = params["delta_max"]
    for t, h in schedule(T_END):
        u = sensors(t)
        c.set_inputs(u)
        law.set_inputs(**u)
        out = c.outputs()
        cmp.check(f"t = {t:.4f}, after setting the inputs", out, law.outputs())
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        law.step(h)
        out = c.outputs()
        cmp.check(f"t = {t + h:.4f}, after the step of h = {h}", out, law.outputs())
        cmp.saw["substeps"].add(law_oracle.substeps(h))
        cmp.saw["saturated"] += abs(out["delta_e"]) == pytest.approx(delta_max, abs=1e-12)
        cmp.saw["v_nonpositive"] += u["v"] <= 0.0
        if structure == PITCH_CASCADE:
            # the estimator (default on) does read something else than the raw sensors
            cmp.saw["estimated"] += abs(out["theta_hat"] - u["theta"]) > 1e-3 and abs(out["y_e_hat"] - u["y_e"]) > 1e-2
        if structure == PITCH_CASCADE and u["v"] > 0.0:
            ev = law.evaluate()
            cmp.saw["windup_high"] += ev["windup"] and ev["u_o"] > 0.0
            cmp.saw["windup_low"] += ev["windup"] and ev["u_o"] < 0.0
    cmp.report(label)
    # the sequence did exercise what it is meant to
    assert cmp.saw["substeps"] >= set(range(1, 8)), cmp.saw["substeps"]
    assert cmp.saw["saturated"] > 10, "no saturated stretch"
    assert cmp.saw["v_nonpositive"] > 10, "no v <= 0 stretch"
    if structure == PITCH_CASCADE:
        # (the estimator's default depth gain l_y_e = 0.5 passes only 40 % of the 1 s, 40 m jump that
        # drives u_o below -theta_max: that side needs the raw sensors or a fast depth gain)
        low_side = not params["estimator"] or params["l_y_e"] >= 5.0
        assert cmp.saw["windup_high"] > 10 and (cmp.saw["windup_low"] > 10 or not low_side), \
            f"anti-windup not exercised: {cmp.saw}"
        if params["estimator"]:
            assert cmp.saw["estimated"] > 100, f"the estimates never left the raw sensors: {cmp.saw}"
        else:
            assert cmp.saw["estimated"] == 0, f"estimator = false must read the raw sensors: {cmp.saw}"
    return c, law, cmp


# Parameter sets: (label, overrides). Values are chosen inside the validated ranges.
DEPTH_SETS = [
    ("defaults", {}),
    ("known_terms", {"known_terms": True, "k_min": -0.0294204, "k_max": -0.0073551}),
    ("sigma", {"sigma": 0.1}),
    ("hidden 3, tau_ref 0", {"hidden": 3, "tau_ref": 0.0}),
    ("mixed", {"hidden": 17, "known_terms": True, "sigma": 0.02, "Gamma_w": 0.05, "Gamma_ho": 2.0, "Gamma_ih": 0.5,
               "Gamma_k": 0.2, "epsilon": 0.1, "lambda": 2.0, "Lambda": 3.0, "tau_ref": 3.0,
               "delta_max": 20 * DEG, "k_hat_start": -0.02, "k_min": -0.04, "k_max": -0.005,
               "scale_e": 7.0, "scale_de": 3.0, "scale_theta": 0.4, "scale_omega_z1": 0.3, "scale_v": 25.0,
               "scale_dy_ref": 4.0, "scale_ddy_ref": 2.0}),
]

# The law's own sets run on the raw sensors (estimator = false); the estimator's sets need a depth
# gain that lets the input sequence's 40 m jump through to the outer loop (both anti-windup sides).
CASCADE_SETS = [
    ("defaults, estimator off", {"estimator": False}),
    ("sigma, hidden 4, tau_f 0", {"estimator": False, "sigma": 0.05, "hidden": 4, "tau_f": 0.0}),
    ("tau_ref 0, fast outer loop, negative k39_prior",
     {"estimator": False, "tau_ref": 0.0, "k_p": 0.8, "k_i": 0.16, "theta_max": 0.2, "k39_prior": -0.011,
      "epsilon_t": 0.02}),
    # (l_d 25: the estimator's model closes a loop delta_e -> omega_hat -> S_t -> delta_e within the
    # controller, and inside the boundary layer u_c_t amplifies by b_hat.w/epsilon_t; with the default
    # l_d = 49 and this sequence's jumps the two implementations' ulp differences grow to ~1e-9, measured
    # growing gradually through the boundary-layer passages (1e-14 at 5 s, 1e-11 at 8 s, 1e-9 at 10 s).)
    # (and the outer loop of before its retune, k_p 0.6, k_i 0.05, tau_f 0.3 s: the retuned one amplifies them
    # to 6e-8 over this sequence; theta_max 0.3: with the pitch offset alpha_hat in theta_c the sequence's
    # downward jumps reach the lower bound 8 times at 20 deg, too few to exercise its anti-windup)
    ("estimator, fast depth gain", {"l_y_e": 8.0, "l_d": 25.0, "k_p": 0.6, "k_i": 0.05, "tau_f": 0.3, "theta_max": 0.3}),
    ("estimator, defaults", {}),
    ("estimator, mixed gains, negative k39_prior, tau_f 0",
     {"l_y_e": 6.0, "l_theta": 3.0, "l_omega_z1": 12.0, "l_d": 20.0, "l_v": 2.0, "k39_prior": -0.011,
      "tau_f": 0.0, "hidden": 5, "sigma": 0.02}),
    ("mixed", {"estimator": False, "hidden": 13, "Gamma_ho_t": 50.0, "Gamma_ih_t": 0.7, "Gamma_k_t": 2.0, "Gamma_w": 0.03,
               "tau_f": 0.5, "lambda_t": 2.0, "Lambda_t": 4.0, "delta_max": 25 * DEG, "scale_e_t": 0.2,
               "scale_de_t": 0.3, "scale_Theta": 0.3, "scale_ddtheta_d": 2.0, "scale_theta": 0.7,
               "scale_omega_z1": 0.25, "scale_v": 20.0, "tau_ref": 2.0, "k_p": 0.6, "k_i": 0.05}),
]


@pytest.mark.parametrize("label,overrides", DEPTH_SETS, ids=[s[0] for s in DEPTH_SETS])
def test_depth_law_matches_the_oracle(make_controller, controller_md, label, overrides):
    run_against_oracle(make_controller, controller_md, DEPTH, overrides, f"depth, {label}")


def _require_structure(controller_md):
    if not has_structure(controller_md):
        pytest.skip("the controller FMU has no `structure` parameter (the pitch cascade has not been merged yet)")


@pytest.mark.parametrize("label,overrides", CASCADE_SETS, ids=[s[0] for s in CASCADE_SETS])
def test_pitch_cascade_matches_the_oracle(make_controller, controller_md, label, overrides):
    _require_structure(controller_md)
    run_against_oracle(make_controller, controller_md, PITCH_CASCADE, overrides, f"cascade, {label}")


# ---------------------------------------------------------------------------------------------
# Facts from neither implementation
# ---------------------------------------------------------------------------------------------

def test_oracle_prefilter_matches_the_closed_form_step_response():
    """y_ref(t) = 50 (1 - (1 + t/5) e^(-t/5)) for a 50 m step from rest at 0, tau_ref = 5 s, and its
    derivatives 50 t/25 e^(-t/5), 2 (1 - t/5) e^(-t/5), whatever the step sizes."""
    law = law_oracle.DepthLaw({}, {"y_e": 0.0, "y_cmd": 50.0})
    t = 0.0
    for i in range(400):
        o = law.outputs()
        x = math.exp(-t / 5.0)
        assert o["y_ref"] == pytest.approx(50.0 * (1.0 - (1.0 + t / 5.0) * x), abs=1e-11)
        assert o["dy_ref"] == pytest.approx(50.0 * t / 25.0 * x, abs=1e-11)
        assert o["ddy_ref"] == pytest.approx(2.0 * (1.0 - t / 5.0) * x, abs=1e-11)
        h = STEPS[i % len(STEPS)]
        law.step(h)
        t += h
    assert t > 10.0


def test_fmu_prefilter_matches_the_closed_form_step_response(make_controller, controller_md):
    """The same fact on the FMU itself (depth structure)."""
    params = start_values(controller_md)
    if has_structure(controller_md):
        params["structure"] = DEPTH
    c = make_controller()
    c.init(params, {"y_e": 0.0, "dy_e": 0.0, "theta": 0.0, "omega_z1": 0.0, "v": 30.0, "y_cmd": 50.0})
    t = 0.0
    for i in range(200):
        o = c.outputs()
        x = math.exp(-t / 5.0)
        assert o["y_ref"] == pytest.approx(50.0 * (1.0 - (1.0 + t / 5.0) * x), abs=1e-11)
        assert o["dy_ref"] == pytest.approx(50.0 * t / 25.0 * x, abs=1e-11)
        h = STEPS[i % len(STEPS)]
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h


def _depth_first_step_facts(get):
    """Hand-computed from README's law. Initialization at y_e = 0 (reference at rest at 0, command
    50 m, so ddy_em = 50/25 = 2), then the inputs y_e = 2, dy_e = 1, theta = 0.1, omega_z1 = 0, v = 30:
      e = 2, de = 1, S = 1 + 4*2 = 9, S_D = 9 - 0.3 = 8.7; W = 0, b_hat = 0: Y_hat = 0, u_c = 0, delta_e = 0.
    One step of h = 10 ms (one Euler substep) at those rates:
      W_ho_j = 0.01 * 5 * (0.5 - 0.25*0) * 8.7 = 0.2175 for each of the 10 neurons; W_ih stays 0 (its rate
      has the factor W_ho = 0); k_hat unchanged (delta_e = 0);
      x_a = (0.2, 0.2, 0.2, 0, 1, 0, 2, -1), |x_a| = sqrt(6.12); w = (1, |x_a|, 0, 0);
      b_hat = 0.01 * 0.01 * 8.7 * w.
    After the step, with W_ih = 0 every hidden output is 0.5 whatever x_a: Y_hat = 10 * 0.2175 * 0.5."""
    o0, o1 = get()
    assert o0["S"] == pytest.approx(9.0, abs=1e-12)
    assert o0["e"] == pytest.approx(2.0, abs=1e-12)
    assert o0["ddy_ref"] == pytest.approx(2.0, abs=1e-12)
    assert o0["Y_hat"] == 0.0 and o0["u_c"] == 0.0 and o0["delta_e"] == 0.0
    assert o1["norm_W_ho"] == pytest.approx(math.sqrt(10) * 0.2175, rel=1e-12)
    assert o1["norm_W_ih"] == 0.0
    assert o1["k_hat"] == pytest.approx(K29, rel=1e-12)
    assert o1["b_hat_1"] == pytest.approx(8.7e-4, rel=1e-12)
    assert o1["b_hat_2"] == pytest.approx(8.7e-4 * math.sqrt(6.12), rel=1e-12)
    assert o1["b_hat_3"] == 0.0 and o1["b_hat_4"] == 0.0
    assert o1["Y_hat"] == pytest.approx(10 * 0.2175 * 0.5, rel=1e-12)


DEPTH_INIT = {"y_e": 0.0, "dy_e": 0.0, "theta": 0.0, "omega_z1": 0.0, "v": 30.0, "y_cmd": 50.0}
DEPTH_MOVED = {"y_e": 2.0, "dy_e": 1.0, "theta": 0.1}


def test_oracle_first_depth_step_by_hand():
    def get():
        law = law_oracle.DepthLaw({"k_hat_start": K29}, DEPTH_INIT)
        law.set_inputs(**DEPTH_MOVED)
        o0 = law.outputs()
        law.step(0.01)
        return o0, law.outputs()

    _depth_first_step_facts(get)


def _fmu_first_step(make_controller, params, init, moved):
    """The FMU's outputs after initialization at `init` with `moved` set, and after one 10 ms step."""
    c = make_controller()
    c.init(params, init)
    c.set_inputs(moved)
    o0 = c.outputs()
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    return o0, c.outputs()


def test_fmu_first_depth_step_by_hand(make_controller, controller_md):
    def get():
        params = start_values(controller_md)
        if has_structure(controller_md):
            params["structure"] = DEPTH
        return _fmu_first_step(make_controller, params, DEPTH_INIT, DEPTH_MOVED)

    _depth_first_step_facts(get)


def test_oracle_known_terms_first_command_by_hand():
    """known_terms, zero weights: delta_e = -(Lambda S + lambda de - ddy_em)/g_hat, with (init at 0, then)
    y_e = 0.2, dy_e = 0.1, v = 30: S = 0.1 + 0.8 = 0.9, known part 0.9 + 0.4 - 2 = -0.7,
    g_hat = k29 (-900 cos asin(0.1/30)) = k29 (-900 sqrt(1 - (0.1/30)^2))."""
    law = law_oracle.DepthLaw({"known_terms": True, "k_hat_start": K29}, DEPTH_INIT)
    law.set_inputs(y_e=0.2, dy_e=0.1)
    g_hat = K29 * (-900.0 * math.sqrt(1.0 - (0.1 / 30.0) ** 2))
    assert law.outputs()["delta_e"] == pytest.approx(0.7 / g_hat, rel=1e-12)
    assert law.outputs()["Y_hat"] == pytest.approx(-0.7, rel=1e-12)


CASCADE_INIT = {"y_e": 0.0, "dy_e": 0.0, "theta": 0.0, "omega_z1": 0.0, "v": 30.0, "y_cmd": 50.0}
CASCADE_MOVED = {"y_e": 1.0, "dy_e": 0.5, "theta": 0.05, "omega_z1": 0.1}


def _cascade_first_step_facts(get, hidden=10):
    """Hand-computed from the contract with its defaults. Initialization at rest (reference at 0,
    theta_d = 0), then y_e = 1, dy_e = 0.5, theta = 0.05, omega_z1 = 0.1, v = 30:
      e = 1, z = 0: u_o = (0 - 0.45)/30 = -0.015 = theta_c (inside +-20 deg);
      theta_d'' = -0.015/0.01 (tau_f = 0.1 s); e_t = 0.05, de_t = 0.1, S_t = 0.1 + 3*0.05 = 0.25, S_D = 0.245;
      Y_hat_t = 0 + 6*0.25 + 3*0.1 + 0.015/0.01; u_c_t = 0; g_hat = k39 * 900;
      delta_e = -Y_hat_t/g_hat = -0.2890 rad (not clamped).
    One step of 10 ms: W_ho_j = 0.01*20*0.5*0.245 = 0.0245; z = 0.01; b_hat_1 = 0.01*0.01*0.245;
      k_hat_t = k39 + 0.01 * 0.5 k39^2 * 0.245 * 900 * delta_e (inside [0.5, 2] k39)."""
    o0, o1 = get()
    y_hat = 6 * 0.25 + 0.3 + 0.015 / 0.01
    delta = -y_hat / (K39 * 900.0)
    assert o0["theta_c"] == pytest.approx(-0.015, rel=1e-12)
    assert o0["ddtheta_d"] == pytest.approx(-0.015 / 0.01, rel=1e-12)
    assert o0["S_t"] == pytest.approx(0.25, rel=1e-12)
    assert o0["Y_hat_t"] == pytest.approx(y_hat, rel=1e-12)
    assert o0["u_c_t"] == 0.0
    assert o0["delta_e"] == pytest.approx(delta, rel=1e-12)
    assert o1["norm_W_ho"] == pytest.approx(math.sqrt(hidden) * 0.0245, rel=1e-12)
    assert o1["z"] == pytest.approx(0.01, rel=1e-12)
    assert o1["b_hat_1"] == pytest.approx(0.01 * 0.01 * 0.245, rel=1e-12)
    assert o1["k_hat_t"] == pytest.approx(K39 + 0.01 * 0.5 * K39**2 * 0.245 * 900 * delta, rel=1e-12)
    assert o1["norm_W_ih"] == 0.0


def test_oracle_first_cascade_step_by_hand():
    def get():
        law = law_oracle.CascadeLaw({"k39_prior": K39, "estimator": False}, CASCADE_INIT)
        law.set_inputs(**CASCADE_MOVED)
        o0 = law.outputs()
        law.step(0.01)
        return o0, law.outputs()

    _cascade_first_step_facts(get)


def test_fmu_first_cascade_step_by_hand(make_controller, controller_md):
    _require_structure(controller_md)

    def get():
        params = start_values(controller_md)
        params["structure"] = PITCH_CASCADE
        params["estimator"] = False
        return _fmu_first_step(make_controller, params, CASCADE_INIT, CASCADE_MOVED)

    _cascade_first_step_facts(get)


# The estimator's first steps (defaults l_y_e = l_v = 0.5, l_theta = 1, l_omega_z1 = 3, l_d = 49).
ESTIMATOR_INIT = {"y_e": 0.0, "dy_e": 0.0, "theta": 0.05, "omega_z1": 0.1, "v": 30.0, "y_cmd": 50.0}


def _estimator_first_step_facts(get):
    """Hand-computed from the contract. (a) Initialization at rest at CASCADE_INIT, then the inputs
    of CASCADE_MOVED: the estimates have not moved (no direct feedthrough), so the law sees the
    sensors of initialization: e = 0, e_t = 0, de_t = 0, delta_e = 0. One step of 10 ms (Euler, the
    moment k39 v^2 * 0 = 0):
      y_hat = 0 + 0.01 (0.5 + 0.5 (1 - 0)) = 0.01, theta_hat = 0.01 (0.1 + 1 * 0.05) = 0.0015,
      omega_hat = 0.01 (3 * 0.1) = 0.003, d_hat = 0.01 * 49 * 0.1 = 0.049, v_hat = 30.
    (b) Initialization at ESTIMATOR_INIT (theta 0.05, omega_z1 0.1): theta_d = 0.05, theta_c = 0, so
      theta_d'' = -0.05/0.09, S_t = 0.1, Y_hat_t = 6 * 0.1 + 3 * 0.1 + 0.05/0.09, delta_e = -Y_hat_t/(k39 900);
      one step of 10 ms with the inputs unchanged: no innovation, omega_hat = 0.1 + 0.01 k39 900 delta_e
      = 0.1 - 0.01 Y_hat_t (the plane's moment of the applied command), theta_hat = 0.05 + 0.01 * 0.1."""
    (a0, a1), (b0, b1) = get()
    for name in ("delta_e", "e_t", "S_t", "theta_c"):
        assert a0[name] == 0.0, name
    assert (a0["y_e_hat"], a0["theta_hat"], a0["omega_z1_hat"], a0["d_hat"], a0["v_hat"]) == (0.0, 0.0, 0.0, 0.0, 30.0)
    assert a1["y_e_hat"] == pytest.approx(0.01, rel=1e-12)
    assert a1["theta_hat"] == pytest.approx(0.0015, rel=1e-12)
    assert a1["omega_z1_hat"] == pytest.approx(0.003, rel=1e-12)
    assert a1["d_hat"] == pytest.approx(0.049, rel=1e-12)
    assert a1["v_hat"] == 30.0
    y_hat = 0.9 + 0.05 / 0.09
    assert b0["Y_hat_t"] == pytest.approx(y_hat, rel=1e-12)
    assert b0["delta_e"] == pytest.approx(-y_hat / (K39 * 900.0), rel=1e-12)
    assert b1["omega_z1_hat"] == pytest.approx(0.1 - 0.01 * y_hat, rel=1e-12)
    assert b1["theta_hat"] == pytest.approx(0.051, rel=1e-12)
    assert b1["d_hat"] == 0.0


def test_oracle_first_estimator_step_by_hand():
    def run(init, moved):
        law = law_oracle.CascadeLaw({"k39_prior": K39, "tau_f": 0.3}, init)
        law.set_inputs(**moved)
        o0 = law.outputs()
        law.step(0.01)
        return o0, law.outputs()

    _estimator_first_step_facts(lambda: (run(CASCADE_INIT, CASCADE_MOVED), run(ESTIMATOR_INIT, ESTIMATOR_INIT)))


def test_fmu_first_estimator_step_by_hand(make_controller, controller_md):
    _require_structure(controller_md)

    def run(init, moved):
        params = start_values(controller_md)
        params["structure"] = PITCH_CASCADE
        params["tau_f"] = 0.3  # (the hand facts' command filter)
        return _fmu_first_step(make_controller, params, init, moved)

    _estimator_first_step_facts(lambda: (run(CASCADE_INIT, CASCADE_MOVED), run(ESTIMATOR_INIT, ESTIMATOR_INIT)))


def test_substep_count_rounds_exact_multiples_down():
    """n = ceil(h/0.01 (1 - 1e-12)): 10 ms is one substep, 70 ms seven (70/10 is 7.000000000000001 in
    floating point), 10.1 ms two, 1 ms one."""
    assert [law_oracle.substeps(h) for h in (0.001, 0.01, 0.0101, 0.03, 0.07, 0.069)] == [1, 1, 2, 3, 7, 7]
    assert 0.07 / 0.01 > 7.0  # the rounding the factor guards against
