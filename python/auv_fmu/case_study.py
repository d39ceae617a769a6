"""The paper's AUV case study (section 5): closed-loop dive to 50 m with the NN adaptive controller.

Co-simulates target/fmu/AuvDepthPlant.fmu and target/fmu/NnDepthController.fmu (master.closed_loop)
twice: with the controller as given (its default structure, the pitch cascade, or
--controller-parameters) and with the paper's depth law ({"structure": 2}, the paper's gains) for
comparison (--no-paper-law skips it). Writes to <out>:
  case_study.csv            time and every recorded signal of the first run (plant.<output>,
                            controller.<output>, SI units)
  case_study_paper_law.csv  the same for the paper's law
  fig4_depth.png            y_e of both runs and the filtered reference y_ref vs. time, and y_e - y_ref
                            (the paper's Fig. 4)
  fig5_delta_e.png          delta_e in deg vs. time, one panel per run (the paper's Fig. 5)
  adaptation.png            the first run's k_hat (k_hat_t), weight norms, b_hat_1..4 and S (S_t)
and prints per run a summary (rise and settling time, overshoot, final error, max |theta|, max
|delta_e|, the smoothness of delta_e: sign reversals/s and share at +-delta_max over 50-60 s, max fin
command rate after 10 s, smooth yes/no; final estimates), then both side by side. Progress goes to
stderr. The exit code is non-zero if a simulation raised.

Usage: python -m auv_fmu case-study [--out out] [--step 0.01] [--master gauss-seidel|jacobi]
           [--stop-time 60] [--plant-parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
           [--controller-parameters JSON] [--no-paper-law] [--plant-fmu PATH] [--controller-fmu PATH]
"""

import argparse
import math
import os
import sys

from . import figures, metrics as mt
from .fmu import start_value as typed_start
from .master import CONTROLLER_PREFIX, MASTERS, PLANT_PREFIX, closed_loop
from .util import BUILD_HINT, ProgressBar, default_controller_fmu, default_plant_fmu, load_json, write_csv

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
PAPER_LAW = {"structure": 2}  # the paper's depth-channel law (target/fmu/parameter-sets/NnDepthController)
STRUCTURES = {1: "pitch cascade", 2: "depth law"}  # the controller's Enumeration `structure`
STOP_TIME = 60.0
DEFAULT_STEP = 0.01
DEG = mt.DEG
SETTLING_BAND = mt.SETTLING_BAND  # of the command
DEFAULT_DELTA_MAX = math.radians(30.0)
# the diagnostics of each structure: (k_hat, its bounds' parameters, S, its boundary layer)
ACTIVE_SIGNALS = {1: ("k_hat_t", None, "S_t", "epsilon_t"), 2: ("k_hat", ("k_min", "k_max"), "S", "epsilon")}
K39_BOUNDS = (0.5, 2.0)  # the cascade projects k_hat_t onto these times k39_prior (CASCADE_CONTRACT)


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="communication step h [s] (default 0.01)")
    ap.add_argument("--master", choices=MASTERS, default="gauss-seidel",
                    help="gauss-seidel (controller feedthrough used) or jacobi (one-step delay on delta_e)")
    ap.add_argument("--stop-time", type=float, default=STOP_TIME, help="[s] (default 60)")
    ap.add_argument("--plant-parameters", help="JSON {name: value} of plant start values, e.g. a parameter set")
    ap.add_argument("--controller-parameters", help="JSON {name: value} of controller start values (first run)")
    ap.add_argument("--no-paper-law", action="store_true",
                    help='skip the comparison run with the paper\'s law ({"structure": 2})')
    ap.add_argument("--plant-fmu", default=default_plant_fmu())
    ap.add_argument("--controller-fmu", default=default_controller_fmu())
    return ap.parse_args(argv)


def summary_metrics(result, y_cmd, delta_max=DEFAULT_DELTA_MAX, structure=1):
    """Step-response figures of the depth y_e for the command y_cmd, the smoothness of delta_e
    (auv_fmu.metrics: sign reversals/s and share at +-delta_max over 50-60 s -- the last 10 s when
    the run is shorter --, max fin command rate after 10 s, smooth) and the final estimates of the
    active structure (1: pitch cascade, 2: depth law)."""
    t = result["time"]
    y = result[PLANT_PREFIX + "y_e"]
    de = result[CONTROLLER_PREFIX + "delta_e"]
    band = SETTLING_BAND * abs(y_cmd)
    overshoot_pct, peak = mt.overshoot(y, y_cmd)
    window = mt.SETTLE_WINDOW if mt.covers(t, mt.SETTLE_WINDOW) else (float(t[-1]) - 10.0, float(t[-1]))
    m = {
        "y_cmd": y_cmd,
        "y0": float(y[0]),
        "t_end": float(t[-1]),
        "rise_time": mt.rise_time(t, y, y_cmd),
        "settling_time": mt.settling_time(t, y, y_cmd, band),
        "settling_band": band,
        "peak": peak,
        "overshoot_pct": overshoot_pct,
        "final_error": float(y[-1] - y_cmd),
        "max_abs_theta_deg": mt.max_abs(result[PLANT_PREFIX + "theta"]) * DEG,
        "max_abs_delta_e_deg": mt.max_abs(de) * DEG,
        "y_e_10": mt.value_at(t, y, 10.0),
        "y_e_30": mt.value_at(t, y, 30.0),
        "max_err_50_60": mt.max_abs_error(t, y, y_cmd, mt.SETTLE_WINDOW),
        "window": window,
        "window_seconds": mt.window_seconds(t, window),
        "saturated_share": mt.saturated_share(t, de, delta_max, window),
        "reversals_per_s": mt.reversals_per_second(t, de, window),
        "rate_after": mt.RATE_AFTER,
        "max_rate_deg_s": mt.max_rate_deg_s(t, de, mt.RATE_AFTER),
        "structure": structure,
    }
    m["smooth"] = mt.is_smooth(m["reversals_per_s"], m["max_rate_deg_s"])
    k_name, _, s_name, _ = ACTIVE_SIGNALS.get(structure, ACTIVE_SIGNALS[2])
    for name in (k_name, "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4", s_name):
        key = CONTROLLER_PREFIX + name
        if key in result:
            m["final_" + name] = float(result[key][-1])
    return m


def fmt(x, unit="", digits=3):
    return "n/a" if x is None or x != x else f"{x:.{digits}f}{unit}"


def summary(m, args, label=None):
    w0, w1 = m["window"]
    lines = [
        f"case study{': ' + label if label else ''}: {args.master}, h = {args.step:g} s, {m['t_end']:g} s, "
        f"command {m['y_cmd']:g} m"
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
        f"  {'delta_e, ' + format(w0, 'g') + '-' + format(w1, 'g') + ' s:':<28}"
        f"{fmt(m['reversals_per_s'], '', 1)} sign reversals/s, "
        f"at +-delta_max {fmt(100.0 * m['saturated_share'], '', 1)} % of the time",
        f"  {'max fin rate after ' + format(m['rate_after'], 'g') + ' s:':<28}{m['max_rate_deg_s']:.4g} deg/s",
        f"  smooth:                     {'yes' if m['smooth'] else 'no'} (criterion: <= {mt.SMOOTH_REVERSALS_PER_S:g} "
        f"reversal/s and <= {mt.SMOOTH_RATE_DEG_S:g} deg/s)",
    ]
    k_name, _, s_name, _ = ACTIVE_SIGNALS.get(m["structure"], ACTIVE_SIGNALS[2])
    finals = [f"{k[6:]} {m[k]:.6g}" for k in ("final_" + k_name, "final_norm_W_ih", "final_norm_W_ho") if k in m]
    lines.append("  final: " + ", ".join(finals))
    b = [f"{m['final_b_hat_' + str(i)]:.4g}" for i in range(1, 5) if "final_b_hat_" + str(i) in m]
    if b:
        lines.append("  final b_hat_1..4: " + ", ".join(b))
    return "\n".join(lines)


COMPARED = [  # (row label, key, format)
    ("y_e(10 s) [m]", "y_e_10", "{:.2f}"),
    ("y_e(30 s) [m]", "y_e_30", "{:.2f}"),
    ("rise time 10-90 % [s]", "rise_time", "{:.2f}"),
    ("settling time (2 %) [s]", "settling_time", "{:.2f}"),
    ("overshoot [%]", "overshoot_pct", "{:.2f}"),
    ("max |y_e - y_cmd| 50-60 s [m]", "max_err_50_60", "{:.4f}"),
    ("max |theta| [deg]", "max_abs_theta_deg", "{:.2f}"),
    ("max |delta_e| [deg]", "max_abs_delta_e_deg", "{:.2f}"),
    ("reversals/s 50-60 s", "reversals_per_s", "{:.1f}"),
    ("at +-delta_max 50-60 s [%]", "saturated_share", "pct"),
    ("max fin rate after 10 s [deg/s]", "max_rate_deg_s", "{:.4g}"),
    ("smooth", "smooth", "yesno"),
]


def comparison(runs):
    """The runs' figures side by side: runs = [(label, metrics)]."""
    def cell(m, key, f):
        x = m.get(key)
        if f == "yesno":
            return "yes" if x else "no"
        if x is None or x != x:
            return "n/a"
        return f"{100.0 * x:.1f}" if f == "pct" else f.format(x)

    width = max(len(label) for label, _ in runs) + 2
    lines = ["side by side:", f"  {'':<32}" + "".join(f"{label:>{width}}" for label, _ in runs)]
    for row, key, f in COMPARED:
        lines.append(f"  {row:<32}" + "".join(f"{cell(m, key, f):>{width}}" for _, m in runs))
    return "\n".join(lines)


def _start_values(fmu_path, names, given):
    """{name: given value, else the FMU's start value} for the names (those the FMU has)."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(fmu_path, validate=False).modelVariables}
    return {n: given.get(n, typed_start(variables[n]) if n in variables else None) for n in names}


def run_label(structure, controller_parameters=None):
    name = STRUCTURES.get(structure, f"structure {structure}")
    if controller_parameters:
        return f"{name} ({os.path.basename(controller_parameters)})"
    return name + (" (default)" if structure == 1 else "")


def main(argv=None, prog="auv-fmu case-study"):
    args = parse_args(argv, prog)
    for path, what in ((args.plant_fmu, "plant"), (args.controller_fmu, "controller")):
        if not os.path.isfile(path):
            print(f"case_study: the {what} FMU {path} is missing: {BUILD_HINT}", file=sys.stderr)
            return 2
    plant_start = dict(CASE_STUDY_PLANT)
    if args.plant_parameters:
        plant_start.update(load_json(args.plant_parameters))
    controller_start = dict(CASE_STUDY_CONTROLLER)
    if args.controller_parameters:
        controller_start.update(load_json(args.controller_parameters))
    # (csv name, controller start values, label given by the parameters)
    configs = [("case_study.csv", controller_start, args.controller_parameters)]
    if not args.no_paper_law:
        configs.append(("case_study_paper_law.csv", dict(CASE_STUDY_CONTROLLER, **PAPER_LAW), None))

    os.makedirs(args.out, exist_ok=True)
    parameter_names = ("structure", "k_min", "k_max", "delta_max", "epsilon", "epsilon_t", "k39_prior")
    runs, written = [], []
    for csv_name, start, parameters in configs:
        known = _start_values(args.controller_fmu, parameter_names, start)
        structure = int(known["structure"] or 2)  # an FMU without the Enumeration has only the depth law
        label = run_label(structure, parameters) if parameters or csv_name == "case_study.csv" else \
            "paper's law (structure 2)"
        bar = ProgressBar(f"closed loop {label}, {args.master} h={args.step:g}s")
        try:
            result = closed_loop(args.plant_fmu, args.controller_fmu, stop_time=args.stop_time, step=args.step,
                                 master=args.master, plant_start=plant_start, controller_start=start, progress=bar)
        except Exception as exc:  # the FMUs or the master raised: report it and fail
            bar.close()
            print(f"case_study: simulation failed ({label}): {exc}", file=sys.stderr)
            return 1
        bar.close()
        y_cmd = float(start["y_cmd"])
        m = summary_metrics(result, y_cmd, float(known["delta_max"] or DEFAULT_DELTA_MAX), structure)
        csv_path = os.path.join(args.out, csv_name)
        write_csv(csv_path, result, list(result))
        written.append(csv_path)
        runs.append((label, result, m, known))

    subtitle = f"{args.master}, h = {args.step:g} s" + (
        f", {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ", forward-plane defaults")
    paths = {name: os.path.join(args.out, name) for name in ("fig4_depth.png", "fig5_delta_e.png", "adaptation.png")}
    shown = [(label, result, m) for label, result, m, _ in runs]
    figures.plot_depth(shown, paths["fig4_depth.png"], subtitle)
    figures.plot_delta_e(shown, paths["fig5_delta_e.png"], subtitle)
    label, result, m, known = runs[0]
    k_name, bound_names, s_name, eps_name = ACTIVE_SIGNALS.get(m["structure"], ACTIVE_SIGNALS[2])
    if bound_names:
        k_bounds = [known[b] for b in bound_names]
    elif known["k39_prior"] is not None:
        k_bounds = sorted(f * float(known["k39_prior"]) for f in K39_BOUNDS)
    else:
        k_bounds = [None]
    cascade = m["structure"] == 1
    figures.plot_adaptation(result, paths["adaptation.png"], f"{label}; {subtitle}",
                            k_bounds=[float(k) for k in k_bounds] if None not in k_bounds else None,
                            epsilon=known[eps_name], k_name=k_name, s_name=s_name,
                            k_unit="1/m2" if cascade else "1/m", s_unit="rad/s" if cascade else "m/s")
    print("\n\n".join(summary(m, args, label) for label, _, m, _ in runs))
    if len(runs) > 1:
        print()
        print(comparison([(label, m) for label, _, m, _ in runs]))
    for p in written + list(paths.values()):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
