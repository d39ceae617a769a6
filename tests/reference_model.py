"""Independent Python reference of the plant: eq. (1) of the paper and the default
coefficients derived from the physical table of docs spec section 1.

Written from the paper and the spec, not from the Rust code, so that it checks both the
Rust equations and the Rust derivation of the defaults.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

# ---------------------------------------------------------------------------
# Names
# ---------------------------------------------------------------------------

K_NAMES = (
    "k11 k14 k18 k21 k22 k231 k232 k24 k25 k26 k27 k28 k29 "
    "k301 k302 k31 k32 k34 k35 k36 k37 k38 k39"
).split()
STATES = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e"]
DERIVED = ["dy_e", "Theta"]
OUTPUTS = STATES + DERIVED
INITIAL_NAMES = [s + "_0" for s in STATES]
PARAMETERS = K_NAMES + ["delta_max"] + INITIAL_NAMES

DELTA_MAX_DEFAULT = math.radians(30.0)
INITIAL_DEFAULTS = {"v_0": 30.0, "alpha_0": 0.0, "omega_z1_0": 0.0, "theta_0": 0.0, "y_e_0": 0.0, "x_e_0": 0.0}

# ---------------------------------------------------------------------------
# Default coefficients from the spec's physical table
# ---------------------------------------------------------------------------

G = 9.81  # the spec's quoted k37 = -0.0146604 is reproduced with g = 9.81 (9.80665 gives -0.0146554)

PHYSICAL = {
    "rho": 1025.0,
    "L": 6.6,
    "D": 0.533,
    "m": 1600.0,
    "lambda11": 80.0,
    "C_D": 0.15,
    "C_Ya": 2.0,
    "C_Yw": 1.0,
    "m_za": -0.1,
    "m_zw": -0.6,
    "m_zd": 0.18,
    "h": 0.01,
    "v_design": 30.0,
}

# The values the spec prints (6 significant digits); every other k is 0.
SPEC_QUOTED = {
    "k11": "-0.0102099",
    "k18": "9.18888",
    "k21": "-0.0735509",
    "k22": "0.757282",
    "k232": "-4.96468",
    "k29": "-0.0147102",
    "k31": "-0.00704917",
    "k32": "-0.279147",
    "k37": "-0.0146604",
    "k39": "0.0126885",
}


def derive_coefficients(C_Yd=0.4, **overrides):
    """The 23 k's of eq. (1) from the physical table (C_Yd=+0.4 forward plane, -0.4 stern plane)."""
    p = dict(PHYSICAL, **overrides)
    rho, L, D, m = p["rho"], p["L"], p["D"], p["m"]
    S = math.pi * D**2 / 4.0
    lambda22 = rho * S * L
    J = 0.9 * m * L**2 / 12.0
    lambda66 = lambda22 * L**2 / 12.0
    m_x = m + p["lambda11"]
    m_y = m + lambda22
    J_z = J + lambda66
    q1 = 0.5 * rho * S
    v = p["v_design"]
    T = 0.5 * rho * v**2 * S * p["C_D"]  # thrust balancing drag at the design speed
    k = {name: 0.0 for name in K_NAMES}
    k["k11"] = -q1 * p["C_D"] / m_x
    k["k18"] = T / m_x
    k["k21"] = -q1 * p["C_Ya"] / m_y
    k["k22"] = 1.0 - q1 * L * p["C_Yw"] / m_y
    k["k232"] = -T / m_y
    k["k29"] = -q1 * C_Yd / m_y
    k["k31"] = q1 * L * p["m_za"] / J_z
    k["k32"] = q1 * L**2 * p["m_zw"] / J_z
    k["k37"] = -m * G * p["h"] / J_z
    k["k39"] = q1 * L * p["m_zd"] / J_z
    return k


def default_parameters():
    """All default parameter values of the plant FMU per the contract."""
    values = dict(derive_coefficients(0.4))
    values["delta_max"] = DELTA_MAX_DEFAULT
    values.update(INITIAL_DEFAULTS)
    return values


# ---------------------------------------------------------------------------
# Eq. (1)
# ---------------------------------------------------------------------------


def basis(x, delta_e):
    """The function each coefficient multiplies in eq. (1), grouped by equation.

    Returns (V, A, W): dv/dt = sum k*V[k]; dalpha/dt = (1/v) sum k*A[k]; domega/dt = sum k*W[k].
    """
    v, a, w, th = x[0], x[1], x[2], x[3]
    Th = th - a
    V = {
        "k11": v * v,
        "k14": math.sin(Th),
        "k18": math.cos(a),
    }
    A = {
        "k21": v * v * a,
        "k22": v * w,
        "k231": a * math.cos(a),
        "k232": math.sin(a),
        "k24": a * math.sin(Th),
        "k25": math.cos(Th),
        "k26": math.cos(th),
        "k27": math.sin(th),
        "k28": 1.0,
        "k29": v * v * delta_e,
    }
    W = {
        "k301": math.sin(a),
        "k302": a * math.cos(a),
        "k31": v * v * a,
        "k32": v * w,
        "k34": a * math.sin(Th),
        "k35": math.cos(Th),
        "k36": math.cos(th),
        "k37": math.sin(th),
        "k38": 1.0,
        "k39": v * v * delta_e,
    }
    return V, A, W


def rhs(t, x, k, delta_e, basis_fn=basis):
    v, a, th = x[0], x[1], x[3]
    V, A, W = basis_fn(x, delta_e)
    dv = sum(k[n] * f for n, f in V.items())
    da = sum(k[n] * f for n, f in A.items()) / v
    dw = sum(k[n] * f for n, f in W.items())
    Th = th - a
    return [dv, da, dw, x[2], v * math.sin(Th), v * math.cos(Th)]


def clamp(delta_e, delta_max):
    return max(-delta_max, min(delta_max, delta_e))


def simulate_reference(k, x0, schedule, t_out, delta_max=DELTA_MAX_DEFAULT, basis_fn=basis, rtol=1e-12, atol=1e-12):
    """Integrate eq. (1) with solve_ivp (DOP853), restarting at every switch of the
    piecewise-constant input. schedule: list of (t_switch, delta_e) sorted by time, the
    first at or before t_out[0]; delta_e holds from its t_switch to the next one.

    Returns an array (len(t_out), 8): the 6 states then dy_e and Theta.
    """
    t_out = np.asarray(t_out, dtype=float)
    t0 = float(t_out[0])
    t_end = float(t_out[-1])
    switches = [(float(ts), float(u)) for ts, u in schedule]
    assert switches[0][0] <= t0
    # segments [a, b) with constant input
    edges = [t0] + [ts for ts, _ in switches if t0 < ts < t_end] + [t_end]
    results = {}
    x = np.asarray(x0, dtype=float)
    results[0] = x.copy()
    for a, b in zip(edges[:-1], edges[1:]):
        u = [val for ts, val in switches if ts <= a + 1e-12][-1]
        u = clamp(u, delta_max)
        idx = [i for i, t in enumerate(t_out) if a < t <= b]
        t_eval = sorted(set([t_out[i] for i in idx] + [b]))
        sol = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=rtol, atol=atol, args=(k, u, basis_fn), t_eval=t_eval)
        assert sol.success, sol.message
        by_t = {t: sol.y[:, j] for j, t in enumerate(sol.t)}
        for i in idx:
            results[i] = by_t[t_out[i]]
        x = sol.y[:, -1]
    states = np.array([results[i] for i in range(len(t_out))])
    return with_derived(states)


def with_derived(states):
    v, a, th = states[:, 0], states[:, 1], states[:, 3]
    Th = th - a
    return np.column_stack([states, v * np.sin(Th), Th])


def piecewise(schedule, t):
    """Value of a piecewise-constant schedule at t (right-continuous)."""
    u = schedule[0][1]
    for ts, val in schedule:
        if ts <= t + 1e-9:
            u = val
    return u
