#!/usr/bin/env python3
"""The paper's AUV case study (section 5): closed-loop dive to 50 m with the NN adaptive controller.

Co-simulates target/fmu/AuvDepthPlant.fmu and target/fmu/NnDepthController.fmu (scripts/cosim.py,
closed_loop) and writes to <out>:
  case_study.csv      time and every recorded signal (plant.<output>, controller.<output>, SI units)
  fig4_depth.png      y_e and the filtered reference y_ref vs. time (the paper's Fig. 4)
  fig5_delta_e.png    delta_e in deg vs. time (the paper's Fig. 5)
  adaptation.png      k_hat, norms of W_ih and W_ho, b_hat_1..4 and S vs. time
and prints a summary (rise and settling time, overshoot, final error, max |theta|, max |delta_e|,
final estimates). Progress goes to stderr. The exit code is non-zero if the simulation raised.

Usage: .venv/bin/python scripts/case_study.py [--out out] [--step 0.01] [--master gauss-seidel|jacobi]
           [--stop-time 60] [--plant-parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
           [--controller-parameters JSON] [--plant-fmu PATH] [--controller-fmu PATH]
"""

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from cosim import CONTROLLER_PREFIX, MASTERS, PLANT_PREFIX, closed_loop, write_csv  # noqa: E402

# Section 5 of the paper, set explicitly (they are also the FMUs' defaults): initial state
# v = 30 m/s, y_e = 0, omega_z1 = 0; command 50 m; NN 8-10-1 with zero weights; Gamma_ho = 5 I,
# Gamma_ih = 0.2 I, Gamma_k = 0.05; S = de/dt + 4 e; epsilon = 0.3. The rest (tau_ref, Gamma_w,
# Lambda, the k_hat bounds, the input scales) are the spec's choices, left at the FMU defaults.
CASE_STUDY_PLANT = {"v_0": 30.0, "y_e_0": 0.0, "omega_z1_0": 0.0}
CASE_STUDY_CONTROLLER = {
    "y_cmd": 50.0,
    "hidden": 10,
    "Gamma_ho": 5.0,
    "Gamma_ih": 0.2,
    "Gamma_k": 0.05,
    "lambda": 4.0,
    "epsilon": 0.3,
}
DEG = 180.0 / math.pi
SETTLING_BAND = 0.02  # of the command


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--step", type=float, default=0.01, help="communication step h [s] (default 0.01)")
    ap.add_argument("--master", choices=MASTERS, default="gauss-seidel",
                    help="gauss-seidel (controller feedthrough used) or jacobi (one-step delay on delta_e)")
    ap.add_argument("--stop-time", type=float, default=60.0, help="[s] (default 60)")
    ap.add_argument("--plant-parameters", help="JSON {name: value} of plant start values, e.g. a parameter set")
    ap.add_argument("--controller-parameters", help="JSON {name: value} of controller start values")
    ap.add_argument("--plant-fmu", default=os.path.join(ROOT, "target", "fmu", "AuvDepthPlant.fmu"))
    ap.add_argument("--controller-fmu", default=os.path.join(ROOT, "target", "fmu", "NnDepthController.fmu"))
    return ap.parse_args(argv)


def load_json(path):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    if not isinstance(data, dict):
        raise SystemExit(f"{path}: expected a JSON object {{name: value}}, got {type(data).__name__}")
    return data


class ProgressBar:
    """A textual bar on stderr, redrawn when the fraction crosses a multiple of 2 %."""

    def __init__(self, label, width=40, stream=sys.stderr):
        self.label, self.width, self.stream = label, width, stream
        self.shown = -1
        self.t0 = time.monotonic()

    def __call__(self, fraction):
        pct = int(fraction * 100 + 1e-9) // 2 * 2
        if pct == self.shown:
            return
        self.shown = pct
        filled = self.width * pct // 100
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {pct:3d} % {time.monotonic() - self.t0:6.1f} s")
        self.stream.flush()

    def close(self):
        if self.shown >= 0:
            self.stream.write("\n")
            self.stream.flush()


# ---------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------


def first_crossing(t, y, level):
    """First time y reaches level (from y[0]'s side), linearly interpolated; None if never."""
    import numpy as np

    rising = level >= y[0]
    hit = np.nonzero(y >= level if rising else y <= level)[0]
    if len(hit) == 0:
        return None
    i = int(hit[0])
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (level - y0) / (y1 - y0))


def value_at(t, y, when):
    import numpy as np

    if when < t[0] - 1e-9 or when > t[-1] + 1e-9:
        return None
    return float(np.interp(when, t, y))


def metrics(result, y_cmd):
    """Step-response figures of the depth y_e for the command y_cmd, and the controller's state."""
    import numpy as np

    t = result["time"]
    y = result[PLANT_PREFIX + "y_e"]
    de = result[CONTROLLER_PREFIX + "delta_e"]
    y0 = float(y[0])
    span = y_cmd - y0
    m = {"y_cmd": y_cmd, "y0": y0, "t_end": float(t[-1])}
    t10 = first_crossing(t, y, y0 + 0.1 * span) if span else None
    t90 = first_crossing(t, y, y0 + 0.9 * span) if span else None
    m["rise_time"] = t90 - t10 if t10 is not None and t90 is not None else None
    band = SETTLING_BAND * abs(y_cmd)
    outside = np.nonzero(np.abs(y - y_cmd) > band)[0]
    if len(outside) == 0:
        m["settling_time"] = float(t[0])
    elif outside[-1] == len(t) - 1:
        m["settling_time"] = None  # still outside the band at the end
    else:
        m["settling_time"] = float(t[outside[-1]])
    m["settling_band"] = band
    peak = float(np.max(y) if span >= 0 else np.min(y))
    m["peak"] = peak
    m["overshoot_pct"] = max(0.0, (peak - y_cmd) / span * 100.0) if span else 0.0
    m["final_error"] = float(y[-1] - y_cmd)
    m["max_abs_theta_deg"] = float(np.max(np.abs(result[PLANT_PREFIX + "theta"])) * DEG)
    m["max_abs_delta_e_deg"] = float(np.max(np.abs(de)) * DEG)
    m["y_e_10"] = value_at(t, y, 10.0)
    m["y_e_30"] = value_at(t, y, 30.0)
    late = t >= 50.0 - 1e-9
    m["max_err_50_60"] = float(np.max(np.abs(y[late] - y_cmd))) if t[-1] >= 60.0 - 1e-9 else None
    # how the deflection behaves over the last 10 s (or the whole run if shorter)
    tail = t >= t[-1] - 10.0 - 1e-9
    dmax = float(np.max(np.abs(de))) or 1.0
    d_tail = de[tail]
    m["tail_seconds"] = float(t[-1] - t[tail][0])
    m["tail_saturated_pct"] = float(np.mean(np.abs(d_tail) >= dmax * (1 - 1e-6)) * 100.0)
    signs = np.sign(d_tail[d_tail != 0])
    m["tail_sign_reversals_per_s"] = float(np.sum(signs[1:] != signs[:-1]) / max(m["tail_seconds"], 1e-12))
    for name in ("k_hat", "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4", "S"):
        key = CONTROLLER_PREFIX + name
        if key in result:
            m["final_" + name] = float(result[key][-1])
    return m


def fmt(x, unit="", digits=3):
    return "n/a" if x is None else f"{x:.{digits}f}{unit}"


def summary(m, args):
    lines = [
        f"case study: {args.master}, h = {args.step:g} s, {m['t_end']:g} s, command {m['y_cmd']:g} m"
        + (f", plant parameters {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ""),
        f"  rise time (10-90 %):        {fmt(m['rise_time'], ' s', 2)}",
        f"  {'settling time (+-' + format(m['settling_band'], 'g') + ' m):':<28}"
        + ("not settled (outside the band at the end)" if m["settling_time"] is None else f"{m['settling_time']:.2f} s"),
        f"  overshoot:                  {m['overshoot_pct']:.2f} % (peak {m['peak']:.3f} m)",
        f"  final error y_e - y_cmd:    {m['final_error']:+.4f} m",
        f"  y_e(10 s), y_e(30 s):       {fmt(m['y_e_10'], ' m', 2)}, {fmt(m['y_e_30'], ' m', 2)}",
        f"  max |y_e - y_cmd| 50-60 s:  {fmt(m['max_err_50_60'], ' m', 4)}",
        f"  max |theta|:                {m['max_abs_theta_deg']:.2f} deg",
        f"  max |delta_e|:              {m['max_abs_delta_e_deg']:.2f} deg",
        f"  {'delta_e, last ' + format(m['tail_seconds'], 'g') + ' s:':<28}at +-max {m['tail_saturated_pct']:.1f} % of the samples, "
        f"{m['tail_sign_reversals_per_s']:.1f} sign reversals/s",
    ]
    finals = [f"{k[6:]} {m[k]:.6g}" for k in ("final_k_hat", "final_norm_W_ih", "final_norm_W_ho") if k in m]
    lines.append("  final: " + ", ".join(finals))
    b = [f"{m['final_b_hat_' + str(i)]:.4g}" for i in range(1, 5) if "final_b_hat_" + str(i) in m]
    if b:
        lines.append("  final b_hat_1..4: " + ", ".join(b))
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def moving_average(t, x, window):
    import numpy as np

    if len(t) < 2:
        return x
    n = max(1, int(round(window / (t[1] - t[0]))))
    if n <= 1 or n > len(x):
        return x
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    out[n - 1:] = (c[n:] - c[:-n]) / n
    out[: n - 1] = c[1:n] / np.arange(1, n)
    return out


def plot_depth(result, m, path, subtitle):
    plt = _pyplot()
    t = result["time"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, result[PLANT_PREFIX + "y_e"], label="y_e (depth)", color="C0")
    ax.plot(t, result[CONTROLLER_PREFIX + "y_ref"], label="y_ref (filtered reference y_em)", color="C1", linestyle="--")
    ax.axhline(m["y_cmd"], color="0.5", linewidth=0.8, linestyle=":", label=f"command {m['y_cmd']:g} m")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("depth y_e [m] (positive down)")
    ax.set_title("Depth response of the AUV (cf. the paper's Fig. 4)\n" + subtitle, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_delta_e(result, path, subtitle):
    plt = _pyplot()
    t = result["time"]
    d = result[CONTROLLER_PREFIX + "delta_e"] * DEG
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.step(t, d, where="post", color="k", linewidth=0.6, label="delta_e (held over each step)")
    ax.plot(t, moving_average(t, d, 1.0), color="C3", linewidth=1.5, label="1 s moving average")
    lim = float(max(abs(d.min()), abs(d.max())))
    for s in (-1, 1):
        ax.axhline(s * lim, color="0.5", linewidth=0.8, linestyle=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("delta_e [deg]")
    ax.set_title("Control input: depth-plane deflection (cf. the paper's Fig. 5)\n" + subtitle, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_adaptation(result, path, subtitle, k_bounds=None, epsilon=None):
    plt = _pyplot()
    t = result["time"]
    c = lambda name: result[CONTROLLER_PREFIX + name]  # noqa: E731
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 10))
    ax[0].plot(t, c("k_hat"), color="C0", label="k_hat")
    if k_bounds:
        for b, lab in zip(k_bounds, ("k_min", "k_max")):
            ax[0].axhline(b, color="0.5", linewidth=0.8, linestyle=":")
            ax[0].annotate(lab, (t[-1], b), fontsize=8, ha="right", va="bottom", color="0.4")
    ax[0].set_ylabel("k_hat [1/m]")
    ax[1].plot(t, c("norm_W_ih"), label="||W_ih||")
    ax[1].plot(t, c("norm_W_ho"), label="||W_ho||")
    ax[1].set_ylabel("weight norms")
    for i in range(1, 5):
        ax[2].plot(t, c(f"b_hat_{i}"), label=f"b_hat_{i}")
    ax[2].set_ylabel("b_hat")
    ax[3].plot(t, c("S"), color="C4", linewidth=0.8, label="S")
    if epsilon:
        for s in (-1, 1):
            ax[3].axhline(s * epsilon, color="0.5", linewidth=0.8, linestyle=":")
    ax[3].set_ylabel("S [m/s]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    fig.suptitle("Adaptation: k_hat, NN weight norms, b_hat, sliding surface\n" + subtitle, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------


def start_value(fmu_path, name):
    from fmpy import read_model_description

    for v in read_model_description(fmu_path).modelVariables:
        if v.name == name:
            return float(v.start) if v.start is not None else None
    return None


def main(argv=None):
    args = parse_args(argv)
    for path, what in ((args.plant_fmu, "plant"), (args.controller_fmu, "controller")):
        if not os.path.isfile(path):
            print(f"case_study: the {what} FMU {path} is missing: build it with `cargo run --release -p packaging`",
                  file=sys.stderr)
            return 2
    plant_start = dict(CASE_STUDY_PLANT)
    if args.plant_parameters:
        plant_start.update(load_json(args.plant_parameters))
    controller_start = dict(CASE_STUDY_CONTROLLER)
    if args.controller_parameters:
        controller_start.update(load_json(args.controller_parameters))

    os.makedirs(args.out, exist_ok=True)
    bar = ProgressBar(f"closed loop {args.master} h={args.step:g}s")
    try:
        result = closed_loop(args.plant_fmu, args.controller_fmu, stop_time=args.stop_time, step=args.step,
                             master=args.master, plant_start=plant_start, controller_start=controller_start,
                             progress=bar)
    except Exception as exc:  # the FMUs or the master raised: report it and fail
        bar.close()
        print(f"case_study: simulation failed: {exc}", file=sys.stderr)
        return 1
    bar.close()

    y_cmd = float(controller_start["y_cmd"])
    m = metrics(result, y_cmd)
    csv_path = os.path.join(args.out, "case_study.csv")
    write_csv(csv_path, result, list(result))
    subtitle = f"{args.master}, h = {args.step:g} s" + (
        f", {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ", forward-plane defaults")
    paths = {name: os.path.join(args.out, name) for name in ("fig4_depth.png", "fig5_delta_e.png", "adaptation.png")}
    plot_depth(result, m, paths["fig4_depth.png"], subtitle)
    plot_delta_e(result, paths["fig5_delta_e.png"], subtitle)
    k_bounds = [controller_start.get(k, start_value(args.controller_fmu, k)) for k in ("k_min", "k_max")]
    plot_adaptation(result, paths["adaptation.png"], subtitle,
                    k_bounds=k_bounds if None not in k_bounds else None,
                    epsilon=controller_start.get("epsilon"))
    print(summary(m, args))
    for p in [csv_path] + list(paths.values()):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
