"""The paper's AUV case study (section 5): closed-loop dive to 50 m with the NN adaptive controller.

Co-simulates target/fmu/AuvDepthPlant.fmu and target/fmu/NnDepthController.fmu (master.closed_loop)
and writes to <out>:
  case_study.csv      time and every recorded signal (plant.<output>, controller.<output>, SI units)
  fig4_depth.png      y_e and the filtered reference y_ref vs. time (the paper's Fig. 4)
  fig5_delta_e.png    delta_e in deg vs. time (the paper's Fig. 5)
  adaptation.png      k_hat, norms of W_ih and W_ho, b_hat_1..4 and S vs. time
and prints a summary (rise and settling time, overshoot, final error, max |theta|, max |delta_e|,
final estimates). Progress goes to stderr. The exit code is non-zero if the simulation raised.

Usage: python -m auv_fmu case-study [--out out] [--step 0.01] [--master gauss-seidel|jacobi]
           [--stop-time 60] [--plant-parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
           [--controller-parameters JSON] [--plant-fmu PATH] [--controller-fmu PATH]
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
STOP_TIME = 60.0
DEFAULT_STEP = 0.01
DEG = mt.DEG
SETTLING_BAND = mt.SETTLING_BAND  # of the command
DEFAULT_DELTA_MAX = math.radians(30.0)


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="communication step h [s] (default 0.01)")
    ap.add_argument("--master", choices=MASTERS, default="gauss-seidel",
                    help="gauss-seidel (controller feedthrough used) or jacobi (one-step delay on delta_e)")
    ap.add_argument("--stop-time", type=float, default=STOP_TIME, help="[s] (default 60)")
    ap.add_argument("--plant-parameters", help="JSON {name: value} of plant start values, e.g. a parameter set")
    ap.add_argument("--controller-parameters", help="JSON {name: value} of controller start values")
    ap.add_argument("--plant-fmu", default=default_plant_fmu())
    ap.add_argument("--controller-fmu", default=default_controller_fmu())
    return ap.parse_args(argv)


def summary_metrics(result, y_cmd, delta_max=DEFAULT_DELTA_MAX):
    """Step-response figures of the depth y_e for the command y_cmd, delta_e over the last 10 s (or
    the whole run if shorter) and the controller's final estimates."""
    t = result["time"]
    y = result[PLANT_PREFIX + "y_e"]
    de = result[CONTROLLER_PREFIX + "delta_e"]
    band = SETTLING_BAND * abs(y_cmd)
    overshoot_pct, peak = mt.overshoot(y, y_cmd)
    tail = (float(t[-1]) - 10.0, float(t[-1]))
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
        "tail_seconds": mt.window_seconds(t, tail),
        "tail_saturated_pct": mt.saturated_share(t, de, delta_max, tail) * 100.0,
        "tail_sign_reversals_per_s": mt.reversals_per_second(t, de, tail),
        "max_rate_deg_s": mt.max_rate_deg_s(t, de),
    }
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
        f"  {'delta_e, last ' + format(m['tail_seconds'], 'g') + ' s:':<28}at +-max {m['tail_saturated_pct']:.1f} % "
        f"of the samples, {m['tail_sign_reversals_per_s']:.1f} sign reversals/s",
    ]
    finals = [f"{k[6:]} {m[k]:.6g}" for k in ("final_k_hat", "final_norm_W_ih", "final_norm_W_ho") if k in m]
    lines.append("  final: " + ", ".join(finals))
    b = [f"{m['final_b_hat_' + str(i)]:.4g}" for i in range(1, 5) if "final_b_hat_" + str(i) in m]
    if b:
        lines.append("  final b_hat_1..4: " + ", ".join(b))
    return "\n".join(lines)


def _start_values(fmu_path, names, given):
    """{name: given value, else the FMU's start value} for the names (those the FMU has)."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(fmu_path, validate=False).modelVariables}
    return {n: given.get(n, typed_start(variables[n]) if n in variables else None) for n in names}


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

    known = _start_values(args.controller_fmu, ("k_min", "k_max", "delta_max", "epsilon"), controller_start)
    y_cmd = float(controller_start["y_cmd"])
    m = summary_metrics(result, y_cmd, float(known["delta_max"] or DEFAULT_DELTA_MAX))
    csv_path = os.path.join(args.out, "case_study.csv")
    write_csv(csv_path, result, list(result))
    subtitle = f"{args.master}, h = {args.step:g} s" + (
        f", {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ", forward-plane defaults")
    paths = {name: os.path.join(args.out, name) for name in ("fig4_depth.png", "fig5_delta_e.png", "adaptation.png")}
    figures.plot_depth(result, m, paths["fig4_depth.png"], subtitle)
    figures.plot_delta_e(result, paths["fig5_delta_e.png"], subtitle)
    k_bounds = [known["k_min"], known["k_max"]]
    figures.plot_adaptation(result, paths["adaptation.png"], subtitle,
                            k_bounds=[float(k) for k in k_bounds] if None not in k_bounds else None,
                            epsilon=controller_start.get("epsilon"))
    print(summary(m, args))
    for p in [csv_path] + list(paths.values()):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
