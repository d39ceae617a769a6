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


def rhs(t, x, k, delta_e, basis_fn=basis, current=(0.0, 0.0)):
    """Eq. (1) in the water; a uniform current (u along X_e, w down, m/s; spec section 6) only
    carries the vehicle: it adds to dx_e/dt and dy_e/dt."""
    v, a, th = x[0], x[1], x[3]
    V, A, W = basis_fn(x, delta_e)
    dv = sum(k[n] * f for n, f in V.items())
    da = sum(k[n] * f for n, f in A.items()) / v
    dw = sum(k[n] * f for n, f in W.items())
    Th = th - a
    u_c, w_c = current
    return [dv, da, dw, x[2], v * math.sin(Th) + w_c, v * math.cos(Th) + u_c]


class FinServo:
    """The fin servo of spec section 5: delta' = clamp((clamp(command, +-delta_max) - delta)/tau,
    +-rate_max) (rate_max 0: no rate limit), delta(0) = 0. rate_up / rate_down, when given, replace
    rate_max on one side (a deliberately wrong servo, for the guard tests)."""

    def __init__(self, tau, rate_max=0.0, rate_up=None, rate_down=None):
        assert tau > 0
        self.tau = tau
        self.rate_up = rate_max if rate_up is None else rate_up
        self.rate_down = rate_max if rate_down is None else rate_down

    def rate(self, command, delta):
        r = (command - delta) / self.tau
        if self.rate_up > 0 and r > self.rate_up:
            return self.rate_up
        if self.rate_down > 0 and r < -self.rate_down:
            return -self.rate_down
        return r


def rhs_with_servo(t, x, k, command, servo, basis_fn=basis, current=(0.0, 0.0)):
    """x: the 6 states of eq. (1) and the fin's position; eq. (1) sees the fin's position.
    command: the clamped delta_e."""
    return rhs(t, x[:6], k, x[6], basis_fn, current) + [servo.rate(command, x[6])]


def clamp(delta_e, delta_max):
    return max(-delta_max, min(delta_max, delta_e))


def simulate_reference(k, x0, schedule, t_out, delta_max=DELTA_MAX_DEFAULT, basis_fn=basis, rtol=1e-12, atol=1e-12,
                       servo=None, current=(0.0, 0.0), with_servo_position=False):
    """Integrate eq. (1) with solve_ivp (DOP853), restarting at every switch of the
    piecewise-constant input. schedule: list of (t_switch, delta_e) sorted by time, the
    first at or before t_out[0]; delta_e holds from its t_switch to the next one.
    servo: None (the clamped command acts at once) or a FinServo (its position, from 0, acts);
    current: the constant water current (u_current, w_current), m/s.

    Returns an array (len(t_out), 8): the 6 states then dy_e and Theta (with_servo_position: a
    ninth column, the deflection acting in eq. (1)).
    """
    t_out = np.asarray(t_out, dtype=float)
    t0 = float(t_out[0])
    t_end = float(t_out[-1])
    switches = [(float(ts), float(u)) for ts, u in schedule]
    assert switches[0][0] <= t0
    # segments [a, b) with constant input
    edges = [t0] + [ts for ts, _ in switches if t0 < ts < t_end] + [t_end]
    results = {}
    x = np.asarray(list(x0) + ([0.0] if servo else []), dtype=float)
    results[0] = x.copy()
    for a, b in zip(edges[:-1], edges[1:]):
        u = [val for ts, val in switches if ts <= a + 1e-12][-1]
        u = clamp(u, delta_max)
        idx = [i for i, t in enumerate(t_out) if a < t <= b]
        t_eval = sorted(set([t_out[i] for i in idx] + [b]))
        f, args = (rhs_with_servo, (k, u, servo, basis_fn, current)) if servo else (rhs, (k, u, basis_fn, current))
        sol = solve_ivp(f, (a, b), x, method="DOP853", rtol=rtol, atol=atol, args=args, t_eval=t_eval)
        assert sol.success, sol.message
        by_t = {t: sol.y[:, j] for j, t in enumerate(sol.t)}
        for i in idx:
            results[i] = by_t[t_out[i]]
        x = sol.y[:, -1]
    states = np.array([results[i] for i in range(len(t_out))])
    out = with_derived(states[:, :6], current)
    if not with_servo_position:
        return out
    acting = states[:, 6] if servo else np.array([clamp(piecewise(schedule, t), delta_max) for t in t_out])
    return np.column_stack([out, acting])


def with_derived(states, current=(0.0, 0.0)):
    """The states and the derived outputs dy_e (over ground: v sin(Theta) + w_current) and Theta."""
    v, a, th = states[:, 0], states[:, 1], states[:, 3]
    Th = th - a
    return np.column_stack([states, v * np.sin(Th) + current[1], Th])


def piecewise(schedule, t):
    """Value of a piecewise-constant schedule at t (right-continuous)."""
    u = schedule[0][1]
    for ts, val in schedule:
        if ts <= t + 1e-9:
            u = val
    return u


def simulate_rk4(k, x0, schedule, t_comm, delta_max=DELTA_MAX_DEFAULT, servo=None, current=(0.0, 0.0),
                 max_step=0.01):
    """What the FMU's co-simulation computes, by the method its documentation states: classical RK4 of
    this file's right-hand side in equal substeps of at most max_step per communication step, delta_e
    held at its value at the step's start. Where the right-hand side has a kink inside a substep (the
    servo leaving its rate limit) RK4 is only about second-order accurate; this reproduces that
    truncation error of the FMU, which simulate_reference (error-controlled, restarted only at input
    switches) bounds. Columns as simulate_reference(..., with_servo_position=True)."""
    x = np.asarray(list(x0) + [0.0], dtype=float)
    rows = [x.copy()]
    for a, b in zip(t_comm[:-1], t_comm[1:]):
        u = clamp(piecewise(schedule, a), delta_max)
        n = max(1, math.ceil((b - a) / max_step - 1e-9))
        h = (b - a) / n

        def f(y):
            if servo:
                return np.array(rhs_with_servo(0.0, y, k, u, servo, current=current))
            return np.array(rhs(0.0, y[:6], k, u, current=current) + [0.0])

        for _ in range(n):
            k1 = f(x)
            k2 = f(x + 0.5 * h * k1)
            k3 = f(x + 0.5 * h * k2)
            k4 = f(x + h * k3)
            x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        rows.append(x.copy())
    states = np.array(rows)
    acting = states[:, 6] if servo else np.array([clamp(piecewise(schedule, t), delta_max) for t in t_comm])
    return np.column_stack([with_derived(states[:, :6], current), acting])
