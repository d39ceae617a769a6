"""An independent numpy implementation of the controller NnDepthController's two structures.

Written from the text only (README.md "The controller" and its errata, the spec
depth-control.md sections 2, 4, 5, and docs/controller-interface.md, now summarised in the
docstrings below), never from fmu-controller/src, so that tests comparing the FMU to it
catch a wrong law instead of recomputing the implementation's own intermediates.

Two structures:
- `DepthLaw`: the paper's depth-channel law, eqs. (12)-(19) with the errata, options
  `known_terms` and `sigma` (structure = 2, `depth`).
- `CascadeLaw`: the pitch cascade of the contract (structure = 1, `pitch_cascade`).

Both are driven like the FMU: construct with the parameters and the inputs measured at
initialization (= fmi2ExitInitializationMode), `set_inputs(...)` (inputs are held between
communication points), `step(h)` (= fmi2DoStep), `outputs()` (every Real output by name,
the law evaluated at the current states and held inputs). The states are plain numpy
arrays (attributes), so a test can also inspect them.

Readings of points the text leaves open are marked "READING:".
"""

import math

import numpy as np

DEG = math.pi / 180.0

# k29 and k39 of the default vehicle (spec section 1, README "Default coefficients"): the defaults
# of k_hat_start / k_min / k_max and k39_prior. Tests pass the FMU's own start values, so these only
# matter for standalone use of the oracle.
K29_DEFAULT = -0.0147102
K39_DEFAULT = 0.0126885

SUBSTEP_MAX = 0.01  # README: "explicit Euler in equal substeps of at most 10 ms"

INPUTS = ("y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd")

# Parameters shared by both structures (contract), with their defaults.
SHARED_DEFAULTS = {
    "Gamma_w": 0.01,
    "sigma": 0.0,
    "hidden": 10,
    "tau_ref": 5.0,
    "delta_max": 30.0 * DEG,
    "scale_theta": 0.5,
    "scale_omega_z1": 0.2,
    "scale_v": 30.0,
}

# The depth law's own parameters (README "The controller").
DEPTH_DEFAULTS = {
    "Gamma_ho": 5.0,
    "Gamma_ih": 0.2,
    "Gamma_k": 0.05,
    "lambda": 4.0,
    "Lambda": 1.0,
    "epsilon": 0.3,
    "k_hat_start": K29_DEFAULT,
    "k_min": 5.0 * K29_DEFAULT,
    "k_max": 0.05 * K29_DEFAULT,
    "scale_e": 10.0,
    "scale_de": 5.0,
    "scale_dy_ref": 5.0,
    "scale_ddy_ref": 1.0,
    "known_terms": False,
}

# The cascade's own parameters (contract table).
CASCADE_DEFAULTS = {
    "k_p": 0.45,
    "k_i": 0.07,
    "theta_max": 20.0 * DEG,
    "tau_f": 0.1,
    "lambda_t": 3.0,
    "Lambda_t": 6.0,
    "epsilon_t": 0.005,
    "Gamma_ho_t": 20.0,
    "Gamma_ih_t": 0.2,
    "Gamma_k_t": 0.5,
    "k39_prior": K39_DEFAULT,
    "scale_e_t": 0.1,
    "scale_de_t": 0.2,
    "scale_Theta": 0.2,
    "scale_ddtheta_d": 1.0,
}

# The cascade's measurement estimator (docs/controller-interface.md, "The measurement estimator").
ESTIMATOR_DEFAULTS = {
    "estimator": True,
    "l_y_e": 0.5,
    "l_theta": 1.0,
    "l_omega_z1": 3.0,
    "l_d": 49.0,
    "l_v": 0.5,
    "l_alpha": 1.0,
    "a_delta": 0.6,
    "w_delta": 1.5,
}

DEPTH_OUTPUTS = ("delta_e", "S", "e", "y_ref", "dy_ref", "ddy_ref", "Y_hat", "u_c", "k_hat",
                 "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4")
CASCADE_OUTPUTS = ("theta_c", "theta_d", "dtheta_d", "ddtheta_d", "z", "e_t", "S_t", "Y_hat_t", "u_c_t",
                   "k_hat_t", "y_e_hat", "theta_hat", "omega_z1_hat", "d_hat", "v_hat", "alpha_hat")


# ---------------------------------------------------------------------------------------------
# Shared pieces
# ---------------------------------------------------------------------------------------------

def sat(x):
    """sat of the boundary layer: clamp to [-1, 1]."""
    return min(1.0, max(-1.0, x))


def clamp(x, lo, hi):
    return min(hi, max(lo, x))


def substeps(h):
    """n = ceil(h/0.01 (1 - 1e-12)), at least 1 (contract, "Discretisation"): the factor keeps
    h = 0.01 (and 0.02, ...) from becoming n + 1 substeps through rounding of h/0.01."""
    return max(1, math.ceil(h / SUBSTEP_MAX * (1.0 - 1e-12)))


def critically_damped(x, dx, target, tau, dt):
    """Exact solution over dt of x'' = (target - x)/tau^2 - 2 x'/tau with target held:
    x(t) = target + (c1 + c2 t) e^(-t/tau), c1 = x(0) - target, c2 = x'(0) + c1/tau.
    tau = 0 is the raw step (README erratum 10): x = target, x' = 0."""
    if tau == 0.0:
        return target, 0.0
    c1 = x - target
    c2 = dx + c1 / tau
    decay = math.exp(-dt / tau)
    return target + (c1 + c2 * dt) * decay, (c2 - (c1 + c2 * dt) / tau) * decay


def second_derivative(x, dx, target, tau):
    """x'' of the critically damped filter at the current state (0 for the raw step)."""
    if tau == 0.0:
        return 0.0
    return (target - x) / tau**2 - 2.0 * dx / tau


def path_angle(dy_e, v):
    """Theta = asin(clamp(dy_e / v, -1, 1)) for v > 0, else 0 (README erratum 8, contract)."""
    if v > 0.0:
        return math.asin(clamp(dy_e / v, -1.0, 1.0))
    return 0.0


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


class Network:
    """The 8-p-1 network of eq. (3) with the adaptation (16), (17), (19) and the robust term
    (15) with w of (12). W_ih is p x 8, W_ho has p entries, b_hat 4."""

    def __init__(self, hidden):
        self.W_ih = np.zeros((hidden, 8))
        self.W_ho = np.zeros(hidden)
        self.b_hat = np.zeros(4)

    def forward(self, x_a):
        zz = self.W_ih @ x_a
        s = sigmoid(zz)
        ds = s * (1.0 - s)
        norm_x = float(np.linalg.norm(x_a))  # |x_a|, Euclidean
        # eq. (12): w = (1, |x_a|, ||W_ho||_F |x_a|, ||W_ih||_F |x_a|)
        w = np.array([1.0, norm_x, np.linalg.norm(self.W_ho) * norm_x, np.linalg.norm(self.W_ih) * norm_x])
        return {"zz": zz, "s": s, "ds": ds, "Y_n": float(self.W_ho @ s), "w": w, "x_a": x_a}

    def rates(self, f, S_delta, Gamma_ho, Gamma_ih, Gamma_w, sigma):
        # (16), erratum 3: S_Delta multiplies the whole bracket; sigma leakage -sigma Gamma W
        dW_ho = Gamma_ho * (f["s"] - f["ds"] * f["zz"]) * S_delta - sigma * Gamma_ho * self.W_ho
        # (17) as printed, in W_ih's shape: dW_ih[j, i] = Gamma_ih x_a[i] S_Delta W_ho[j] s'[j]
        dW_ih = Gamma_ih * S_delta * np.outer(self.W_ho * f["ds"], f["x_a"]) - sigma * Gamma_ih * self.W_ih
        # (19): db_hat = Gamma_w (|S_Delta| w - sigma b_hat)
        db = Gamma_w * (abs(S_delta) * f["w"] - sigma * self.b_hat)
        return dW_ho, dW_ih, db

    def euler(self, dt, dW_ho, dW_ih, db):
        self.W_ho = self.W_ho + dt * dW_ho
        self.W_ih = self.W_ih + dt * dW_ih
        self.b_hat = self.b_hat + dt * db

    def norm_outputs(self):
        return {"norm_W_ih": float(np.linalg.norm(self.W_ih)), "norm_W_ho": float(np.linalg.norm(self.W_ho)),
                "b_hat_1": float(self.b_hat[0]), "b_hat_2": float(self.b_hat[1]),
                "b_hat_3": float(self.b_hat[2]), "b_hat_4": float(self.b_hat[3])}


class _Law:
    """Common driver: parameters, held inputs, the reference prefilter, substeps."""

    DEFAULTS = {}

    def __init__(self, params=None, inputs=None):
        p = dict(SHARED_DEFAULTS)
        p.update(self.DEFAULTS)
        p.update(params or {})  # names of the other structure are kept (their outputs hold some of them)
        p["hidden"] = int(p["hidden"])
        p["known_terms"] = bool(p.get("known_terms", False))
        self.p = p
        self.u = {"y_e": 0.0, "dy_e": 0.0, "theta": 0.0, "omega_z1": 0.0, "v": 30.0, "y_cmd": 50.0}
        self.set_inputs(**(inputs or {}))
        self.time = 0.0
        self.net = Network(p["hidden"])
        # Reference "at rest at the depth the controller measures at initialization" (erratum 10).
        # READING: with tau_ref = 0 (raw step) the reference is the command itself from the start.
        if p["tau_ref"] == 0.0:
            self.y_em, self.dy_em = self.u["y_cmd"], 0.0
        else:
            self.y_em, self.dy_em = self.u["y_e"], 0.0

    def set_inputs(self, **values):
        for name, value in values.items():
            if name not in INPUTS:
                raise KeyError(name)
            self.u[name] = float(value)

    def reference(self):
        tau = self.p["tau_ref"]
        if tau == 0.0:
            return self.u["y_cmd"], 0.0, 0.0
        return self.y_em, self.dy_em, second_derivative(self.y_em, self.dy_em, self.u["y_cmd"], tau)

    def advance_reference(self, dt):
        self.y_em, self.dy_em = critically_damped(self.y_em, self.dy_em, self.u["y_cmd"], self.p["tau_ref"], dt)

    def step(self, h):
        """fmi2DoStep(t, h): n substeps of dt = h/n, each: evaluate the law at the held inputs and
        current states, Euler-advance the adaptation (only if v > 0), advance the filters in closed form."""
        n = substeps(h)
        dt = h / n
        for _ in range(n):
            self._substep(dt)
        self.time += h

    def delta_e(self):
        return self.outputs()["delta_e"]


# ---------------------------------------------------------------------------------------------
# (a) The depth-channel law (structure 2)
# ---------------------------------------------------------------------------------------------

class DepthLaw(_Law):
    """The paper's law on the depth channel (README "The controller" and its errata):

        e = y_e - y_em, de = dy_e - dy_em, S = de + lambda e, S_D = S - eps sat(S/eps)
        x_a = (e/scale_e, de/scale_de, theta/scale_theta, omega_z1/scale_omega_z1, v/scale_v,
               dy_em/scale_dy_ref, ddy_em/scale_ddy_ref, -1)
        Y_hat = W_ho s(W_ih x_a)  [+ Lambda S + lambda de - ddy_em if known_terms]
        Theta = asin(dy_e / v), g_hat = k_hat (-v^2 cos Theta)                         (13)
        delta_e = clamp((-Y_hat + u_c)/g_hat, +-delta_max), u_c = -sat(S/eps) b_hat.w  (14), (15)
        (16), (17), (19) in Network.rates; (18): dk_hat = Gamma_k S_D (-v^2 cos Theta) delta_e,
        delta_e the clamped value, k_hat projected onto [k_min, k_max].
        v <= 0: g_hat = 0, delta_e = 0, estimates held.
    """

    DEFAULTS = DEPTH_DEFAULTS

    def __init__(self, params=None, inputs=None):
        super().__init__(params, inputs)
        self.k_hat = float(self.p["k_hat_start"])

    def evaluate(self):
        p, u = self.p, self.u
        y_em, dy_em, ddy_em = self.reference()
        e = u["y_e"] - y_em
        de = u["dy_e"] - dy_em
        S = de + p["lambda"] * e
        eps = p["epsilon"]
        S_delta = S - eps * sat(S / eps)
        x_a = np.array([e / p["scale_e"], de / p["scale_de"], u["theta"] / p["scale_theta"],
                        u["omega_z1"] / p["scale_omega_z1"], u["v"] / p["scale_v"], dy_em / p["scale_dy_ref"],
                        ddy_em / p["scale_ddy_ref"], -1.0])
        f = self.net.forward(x_a)
        Y_hat = f["Y_n"]
        if p["known_terms"]:
            # README erratum 2: the known part Lambda S + lambda de - ddy_em of Y (7) explicit
            # READING: the output Y_hat is the whole estimate used in delta_e (network + known part).
            Y_hat = Y_hat + p["Lambda"] * S + p["lambda"] * de - ddy_em
        u_c = -sat(S / eps) * float(self.net.b_hat @ f["w"])
        v = u["v"]
        Theta = path_angle(u["dy_e"], v)
        # dg/d(k): the regressor of k_hat in g_hat = k_hat (-v^2 cos Theta); 0 when v <= 0
        phi = -v * v * math.cos(Theta) if v > 0.0 else 0.0
        g_hat = self.k_hat * phi
        # READING: "commands 0" whenever g_hat is 0 (only v <= 0 can make it 0: k_hat's range excludes 0)
        delta_cmd = (-Y_hat + u_c) / g_hat if g_hat != 0.0 else 0.0
        delta_e = clamp(delta_cmd, -p["delta_max"], p["delta_max"])
        return {"f": f, "e": e, "de": de, "S": S, "S_delta": S_delta, "Y_hat": Y_hat, "u_c": u_c, "phi": phi,
                "delta_e": delta_e, "y_em": y_em, "dy_em": dy_em, "ddy_em": ddy_em}

    def _substep(self, dt):
        p = self.p
        ev = self.evaluate()
        if self.u["v"] > 0.0:
            rates = self.net.rates(ev["f"], ev["S_delta"], p["Gamma_ho"], p["Gamma_ih"], p["Gamma_w"], p["sigma"])
            dk = p["Gamma_k"] * ev["S_delta"] * ev["phi"] * ev["delta_e"]  # (18) with erratum 5
            self.net.euler(dt, *rates)
            self.k_hat = clamp(self.k_hat + dt * dk, p["k_min"], p["k_max"])  # projection, erratum 6
        self.advance_reference(dt)

    def outputs(self):
        ev = self.evaluate()
        out = {"delta_e": ev["delta_e"], "S": ev["S"], "e": ev["e"], "y_ref": ev["y_em"], "dy_ref": ev["dy_em"],
               "ddy_ref": ev["ddy_em"], "Y_hat": ev["Y_hat"], "u_c": ev["u_c"], "k_hat": self.k_hat}
        out.update(self.net.norm_outputs())
        # contract: outputs of the inactive structure are 0, except k_hat_t, which holds k39_prior
        for name in CASCADE_OUTPUTS:
            out[name] = 0.0
        out["k_hat_t"] = float(self.p.get("k39_prior", K39_DEFAULT))
        return out


# ---------------------------------------------------------------------------------------------
# (b) The pitch cascade (structure 1, contract "The cascade law at one instant")
# ---------------------------------------------------------------------------------------------

class CascadeLaw(_Law):
    """Outer path-angle PI with anti-windup -> pitch command theta_c -> critically damped command
    filter (theta_d, dtheta_d, ddtheta_d) -> the NN adaptive sliding-mode law on pitch (eqs. (12)-(19)
    with S_t = de_t + lambda_t e_t, g_hat = k_hat_t v^2, known part explicit)."""

    DEFAULTS = {**CASCADE_DEFAULTS, **ESTIMATOR_DEFAULTS}

    def __init__(self, params=None, inputs=None):
        super().__init__(params, inputs)
        p = self.p
        p["estimator"] = bool(p["estimator"])
        # the estimator at rest at the measurements, d_hat = 0, no pitch offset yet (contract)
        u = self.u
        self.est = {"y_e": u["y_e"], "theta": u["theta"], "omega_z1": u["omega_z1"], "d": 0.0, "v": u["v"],
                    "alpha": 0.0, "delta_lag": 0.0}
        self.k_hat_t = float(p["k39_prior"])
        self.k_bounds = sorted((0.5 * p["k39_prior"], 2.0 * p["k39_prior"]))
        self.z = 0.0
        # theta_d = measured theta, dtheta_d = 0 at initialization (contract)
        self.theta_d = self.u["theta"]
        self.dtheta_d = 0.0
        # the depth structure's k_hat output holds k_hat_start when inactive
        self.k_hat_start = float(p.get("k_hat_start", K29_DEFAULT))

    def read(self):
        """The sensors the cascade reads: the estimates (and the measured dy_e), or the raw inputs
        with estimator = false."""
        if not self.p["estimator"]:
            return dict(self.u)
        x = self.est
        # v_hat only while the measured v > 0 (no forward speed measured: no authority at once)
        v = x["v"] if self.u["v"] > 0.0 else self.u["v"]
        return {"y_e": x["y_e"], "dy_e": self.u["dy_e"], "theta": x["theta"], "omega_z1": x["omega_z1"],
                "v": v, "y_cmd": self.u["y_cmd"]}

    def evaluate(self):
        p, u = self.p, self.read()
        y_em, dy_em, ddy_em = self.reference()
        v = u["v"]
        e = u["y_e"] - y_em
        u_o = (dy_em - p["k_p"] * e - p["k_i"] * self.z) / v if v > 0.0 else 0.0
        theta_max = p["theta_max"]
        # the pitch that flies the path angle u_o: plus the estimator's offset (with forward speed)
        u_p = u_o + self.est["alpha"] if p["estimator"] and v > 0.0 else u_o
        theta_c = clamp(u_p, -theta_max, theta_max)
        # anti-windup: freeze z while the command is beyond the bound and e would push it further
        windup = (u_p > theta_max and e < 0.0) or (u_p < -theta_max and e > 0.0)
        dz = 0.0 if windup else e
        tau_f = p["tau_f"]
        if tau_f > 0.0:
            theta_d, dtheta_d = self.theta_d, self.dtheta_d
            ddtheta_d = (theta_c - theta_d) / tau_f**2 - 2.0 * dtheta_d / tau_f
        else:
            # READING: tau_f = 0 passes theta_c through at every evaluation (theta_d := theta_c, 0, 0),
            # so the outputs theta_d etc. are those of the current theta_c.
            theta_d, dtheta_d, ddtheta_d = theta_c, 0.0, 0.0
        e_t = u["theta"] - theta_d
        de_t = u["omega_z1"] - dtheta_d
        lam = p["lambda_t"]
        S_t = de_t + lam * e_t
        eps = p["epsilon_t"]
        S_delta = S_t - eps * sat(S_t / eps)
        Theta = path_angle(u["dy_e"], v)
        x_a = np.array([e_t / p["scale_e_t"], de_t / p["scale_de_t"], u["theta"] / p["scale_theta"],
                        u["omega_z1"] / p["scale_omega_z1"], v / p["scale_v"], Theta / p["scale_Theta"],
                        ddtheta_d / p["scale_ddtheta_d"], -1.0])
        f = self.net.forward(x_a)
        Y_hat_t = f["Y_n"] + p["Lambda_t"] * S_t + lam * de_t - ddtheta_d
        u_c_t = -sat(S_t / eps) * float(self.net.b_hat @ f["w"])
        phi = v * v if v > 0.0 else 0.0
        g_hat = self.k_hat_t * phi
        delta_cmd = (-Y_hat_t + u_c_t) / g_hat if g_hat != 0.0 else 0.0
        delta_e = clamp(delta_cmd, -p["delta_max"], p["delta_max"])
        return {"f": f, "e": e, "y_em": y_em, "dy_em": dy_em, "ddy_em": ddy_em, "u_o": u_o, "theta_c": theta_c,
                "dz": dz, "windup": windup, "theta_d": theta_d, "dtheta_d": dtheta_d, "ddtheta_d": ddtheta_d, "e_t": e_t,
                "de_t": de_t, "S_t": S_t, "S_delta": S_delta, "Y_hat_t": Y_hat_t, "u_c_t": u_c_t, "phi": phi,
                "delta_e": delta_e}

    def step(self, h):
        """As _Law.step; the estimator's model takes the command applied over the whole step, the
        output at the step's start (held by the master)."""
        self.delta_applied = self.evaluate()["delta_e"]
        super().step(h)

    def _advance_estimator(self, dt, k_hat_t):
        """One explicit Euler step, every rate from the substep's start, the inputs held."""
        p, m, x = self.p, self.u, self.est
        moment = k_hat_t * x["v"] * x["v"] * self.delta_applied if x["v"] > 0.0 else 0.0
        innovation = m["omega_z1"] - x["omega_z1"]
        self.est = {
            "y_e": x["y_e"] + dt * (m["dy_e"] + p["l_y_e"] * (m["y_e"] - x["y_e"])),
            "theta": x["theta"] + dt * (m["omega_z1"] + p["l_theta"] * (m["theta"] - x["theta"])),
            "omega_z1": x["omega_z1"] + dt * (moment + x["d"] + p["l_omega_z1"] * innovation),
            "d": x["d"] + dt * p["l_d"] * innovation,
            "v": x["v"] + dt * p["l_v"] * (m["v"] - x["v"]),
            # the offset between the pitch estimate and the measured path angle that the fin's own
            # (lagged) share a_delta delta_lag does not explain
            "alpha": x["alpha"] + dt * p["l_alpha"] * (x["theta"] - path_angle(m["dy_e"], x["v"])
                                                       - p["a_delta"] * x["delta_lag"] - x["alpha"]),
            "delta_lag": x["delta_lag"] + dt * p["w_delta"] * (self.delta_applied - x["delta_lag"]),
        }

    def _substep(self, dt):
        p = self.p
        ev = self.evaluate()
        k_hat_t = self.k_hat_t  # the estimator's rates are of the substep's start
        # the adaptation and the outer integral run while the MEASURED v > 0 (the estimator's v_hat
        # only enters the law)
        if self.u["v"] > 0.0:
            rates = self.net.rates(ev["f"], ev["S_delta"], p["Gamma_ho_t"], p["Gamma_ih_t"], p["Gamma_w"],
                                   p["sigma"])
            # (18) normalised gain; READING: no sigma leakage on k_hat (the contract lists none)
            dk = p["Gamma_k_t"] * p["k39_prior"] ** 2 * ev["S_delta"] * ev["phi"] * ev["delta_e"]
            self.net.euler(dt, *rates)
            self.k_hat_t = clamp(self.k_hat_t + dt * dk, *self.k_bounds)
            self.z += dt * ev["dz"]
        if p["estimator"]:
            self._advance_estimator(dt, k_hat_t)
        tau_f = p["tau_f"]
        if tau_f > 0.0:
            self.theta_d, self.dtheta_d = critically_damped(self.theta_d, self.dtheta_d, ev["theta_c"], tau_f, dt)
        else:
            self.theta_d, self.dtheta_d = ev["theta_c"], 0.0
        self.advance_reference(dt)

    def outputs(self):
        ev = self.evaluate()
        out = {"delta_e": ev["delta_e"], "e": ev["e"], "y_ref": ev["y_em"], "dy_ref": ev["dy_em"],
               "ddy_ref": ev["ddy_em"], "theta_c": ev["theta_c"], "theta_d": ev["theta_d"],
               "dtheta_d": ev["dtheta_d"], "ddtheta_d": ev["ddtheta_d"], "z": self.z, "e_t": ev["e_t"],
               "S_t": ev["S_t"], "Y_hat_t": ev["Y_hat_t"], "u_c_t": ev["u_c_t"], "k_hat_t": self.k_hat_t}
        r = self.read()
        out.update({"y_e_hat": r["y_e"], "theta_hat": r["theta"], "omega_z1_hat": r["omega_z1"], "v_hat": r["v"],
                    "d_hat": self.est["d"] if self.p["estimator"] else 0.0,
                    "alpha_hat": self.est["alpha"] if self.p["estimator"] else 0.0})
        out.update(self.net.norm_outputs())
        # the depth structure's diagnostics: 0, k_hat holds k_hat_start (contract)
        out.update({"S": 0.0, "Y_hat": 0.0, "u_c": 0.0, "k_hat": self.k_hat_start})
        return out


def make_law(structure, params=None, inputs=None):
    """structure: 1 = pitch_cascade, 2 = depth (the contract's Enumeration items)."""
    return {1: CascadeLaw, 2: DepthLaw}[int(structure)](params, inputs)
