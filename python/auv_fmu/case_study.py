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
With --sensors SET (a parameter set of the sensors FMU, sensors-typical or sensors-noisy, or a JSON
file) the loop is plant -> sensors -> controller -> plant (master.closed_loop's sensors), the CSVs
also hold sensors.<output> (the measured signals), every file name gets the suffix _<SET> (e.g.
case_study_sensors-typical.csv, fig4_depth_sensors-typical.png) and measured_<SET>.png shows the
first run's true and measured depth and its fin command.
and prints per run a summary (auv_fmu.metrics.judge_run: rise and settling time, overshoot, final
error, max |y_e - y_cmd| over 50-60 s, max |theta|, max |delta_e|, the smoothness of delta_e: sign
reversals/s and share at +-delta_max over 50-60 s, max fin command rate after 10 s, smooth yes/no;
a run shorter than 60 s is judged over its last 10 s; final estimates), then both side by side.
Progress goes to stderr. The exit code is non-zero if a simulation raised.

Usage: python -m auv_fmu case-study [--out out] [--step 0.01] [--master gauss-seidel|jacobi]
           [--stop-time 60] [--plant-parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
           [--controller-parameters JSON] [--no-paper-law] [--plant-fmu PATH] [--controller-fmu PATH]
           [--sensors sensors-typical|sensors-noisy|FILE.json] [--sensors-seed N] [--sensors-fmu PATH]
"""

import argparse
import os
import sys
from dataclasses import dataclass

from . import figures, metrics as mt
from .defaults import CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT, DEFAULT_DELTA_MAX, DEFAULT_STEP, SMOOTH_RATE_DEG_S
from .defaults import SMOOTH_REVERSALS_PER_S, STOP_TIME
from .fmu import start_value as typed_start
from .master import CONTROLLER_PREFIX, MASTERS, PLANT_PREFIX, closed_loop
from .util import BUILD_HINT, ProgressBar, add_sensors_options, default_controller_fmu, default_plant_fmu, load_json
from .util import sensors_option, write_csv

PAPER_LAW = {"structure": 2}  # the paper's depth-channel law (target/fmu/parameter-sets/NnDepthController)
STRUCTURES = {1: "pitch cascade", 2: "depth law"}  # the controller's Enumeration `structure`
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
    add_sensors_options(ap)
    return ap.parse_args(argv)


@dataclass(frozen=True)
class Summary:
    """What the case study prints of one run: its figures (metrics.judge_run), y_e at 10 and 30 s
    (to compare with the paper's Fig. 4) and the final estimates of the active structure."""

    figures: mt.RunFigures
    structure: int
    y_e_10: float
    y_e_30: float
    finals: dict  # {name: value at the end}, e.g. k_hat_t, norm_W_ih, norm_W_ho, b_hat_1..4, S_t


def summary_metrics(result, y_cmd, delta_max=DEFAULT_DELTA_MAX, structure=1):
    """The Summary of one run of the given controller structure (1: pitch cascade, 2: depth law); the
    window of the tracking error and the smoothness is 50-60 s, the last 10 s when the run is shorter."""
    t = result["time"]
    y = result[PLANT_PREFIX + "y_e"]
    f = mt.judge_run(t, y, result[PLANT_PREFIX + "theta"], result[CONTROLLER_PREFIX + "delta_e"], y_cmd, delta_max)
    k_name, _, s_name, _ = ACTIVE_SIGNALS.get(structure, ACTIVE_SIGNALS[2])
    names = (k_name, "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4", s_name)
    finals = {n: float(result[CONTROLLER_PREFIX + n][-1]) for n in names if CONTROLLER_PREFIX + n in result}
    return Summary(f, structure, mt.value_at(t, y, 10.0), mt.value_at(t, y, 30.0), finals)


def window_text(f):
    return f"{f.window[0]:g}-{f.window[1]:g} s"


def fmt(x, unit="", digits=3):
    return "n/a" if x is None or x != x else f"{x:.{digits}f}{unit}"


def summary(m, args, label=None):
    f = m.figures
    w = window_text(f)
    lines = [
        f"case study{': ' + label if label else ''}: {args.master}, h = {args.step:g} s, {f.span[1]:g} s, "
        f"command {f.y_cmd:g} m"
        + (f", plant parameters {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ""),
        f"  rise time (10-90 %):        {fmt(f.rise_time, ' s', 2)}",
        f"  {'settling time (+-' + format(f.settling_band, 'g') + ' m):':<28}"
        + ("not settled (outside the band at the end)" if f.settling_time is None else f"{f.settling_time:.2f} s"),
        f"  overshoot:                  {f.overshoot_pct:.2f} % (peak {f.peak:.3f} m)",
        f"  final error y_e - y_cmd:    {f.final_error:+.4f} m",
        f"  y_e(10 s), y_e(30 s):       {fmt(m.y_e_10, ' m', 2)}, {fmt(m.y_e_30, ' m', 2)}",
        f"  {'max |y_e - y_cmd| ' + w + ':':<28}{fmt(f.max_err, ' m', 4)}",
        f"  max |theta|:                {f.max_abs_theta_deg:.2f} deg",
        f"  max |delta_e|:              {f.max_abs_delta_e_deg:.2f} deg",
        f"  {'delta_e, ' + w + ':':<28}"
        f"{fmt(f.reversals_per_s, '', 1)} sign reversals/s, "
        f"at +-delta_max {fmt(100.0 * f.saturated_share, '', 1)} % of the time",
        f"  {'max fin rate after ' + format(f.rate_from, 'g') + ' s:':<28}{f.max_rate_deg_s:.4g} deg/s "
        f"(p99 {f.rate_p99_deg_s:.4g} deg/s)",
        f"  {'delta_e std, ' + w + ':':<28}{f.delta_e_std_deg:.4g} deg",
        f"  smooth:                     {'yes' if f.smooth else 'no'} (criterion: <= {SMOOTH_REVERSALS_PER_S:g} "
        f"reversal/s and <= {SMOOTH_RATE_DEG_S:g} deg/s)",
    ]
    k_name, _, s_name, _ = ACTIVE_SIGNALS.get(m.structure, ACTIVE_SIGNALS[2])
    finals = [f"{k} {m.finals[k]:.6g}" for k in (k_name, "norm_W_ih", "norm_W_ho") if k in m.finals]
    lines.append("  final: " + ", ".join(finals))
    b = [f"{m.finals['b_hat_' + str(i)]:.4g}" for i in range(1, 5) if "b_hat_" + str(i) in m.finals]
    if b:
        lines.append("  final b_hat_1..4: " + ", ".join(b))
    return "\n".join(lines)


COMPARED = [  # (row label, {w}: the window, Summary -> value, format)
    ("y_e(10 s) [m]", lambda m: m.y_e_10, "{:.2f}"),
    ("y_e(30 s) [m]", lambda m: m.y_e_30, "{:.2f}"),
    ("rise time 10-90 % [s]", lambda m: m.figures.rise_time, "{:.2f}"),
    ("settling time (2 %) [s]", lambda m: m.figures.settling_time, "{:.2f}"),
    ("overshoot [%]", lambda m: m.figures.overshoot_pct, "{:.2f}"),
    ("max |y_e - y_cmd| {w} [m]", lambda m: m.figures.max_err, "{:.4f}"),
    ("max |theta| [deg]", lambda m: m.figures.max_abs_theta_deg, "{:.2f}"),
    ("max |delta_e| [deg]", lambda m: m.figures.max_abs_delta_e_deg, "{:.2f}"),
    ("reversals/s {w}", lambda m: m.figures.reversals_per_s, "{:.1f}"),
    ("at +-delta_max {w} [%]", lambda m: m.figures.saturated_share, "pct"),
    ("max fin rate after {rate} s [deg/s]", lambda m: m.figures.max_rate_deg_s, "{:.4g}"),
    ("fin rate p99 after {rate} s [deg/s]", lambda m: m.figures.rate_p99_deg_s, "{:.4g}"),
    ("delta_e std {w} [deg]", lambda m: m.figures.delta_e_std_deg, "{:.4g}"),
    ("smooth", lambda m: m.figures.smooth, "yesno"),
]


def comparison(runs):
    """The runs' figures side by side: runs = [(label, Summary)] (the rows name the first run's window)."""
    def cell(m, value, f):
        x = value(m)
        if f == "yesno":
            return "yes" if x else "no"
        if x is None or x != x:
            return "n/a"
        return f"{100.0 * x:.1f}" if f == "pct" else f.format(x)

    first = runs[0][1].figures
    w, rate = window_text(first), format(first.rate_from, "g")
    width = max(len(label) for label, _ in runs) + 2
    lines = ["side by side:", f"  {'':<32}" + "".join(f"{label:>{width}}" for label, _ in runs)]
    for row, value, f in COMPARED:
        lines.append(f"  {row.format(w=w, rate=rate):<32}" + "".join(f"{cell(m, value, f):>{width}}" for _, m in runs))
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
    try:
        sensors_fmu, sensors_start, tag = sensors_option(args)
    except ValueError as exc:
        print(f"case_study: {exc}", file=sys.stderr)
        return 2
    suffix = f"_{tag}" if tag else ""
    # (csv name, controller start values, label given by the parameters)
    configs = [(f"case_study{suffix}.csv", controller_start, args.controller_parameters)]
    if not args.no_paper_law:
        configs.append((f"case_study_paper_law{suffix}.csv", dict(CASE_STUDY_CONTROLLER, **PAPER_LAW), None))

    os.makedirs(args.out, exist_ok=True)
    parameter_names = ("structure", "k_min", "k_max", "delta_max", "epsilon", "epsilon_t", "k39_prior")
    runs, written = [], []
    for csv_name, start, parameters in configs:
        known = _start_values(args.controller_fmu, parameter_names, start)
        structure = int(known["structure"] or 2)  # an FMU without the Enumeration has only the depth law
        label = run_label(structure, parameters) if parameters or csv_name == configs[0][0] else \
            "paper's law (structure 2)"
        bar = ProgressBar(f"closed loop {label}, {args.master} h={args.step:g}s")
        try:
            result = closed_loop(args.plant_fmu, args.controller_fmu, stop_time=args.stop_time, step=args.step,
                                 master=args.master, plant_start=plant_start, controller_start=start, progress=bar,
                                 sensors=sensors_fmu, sensors_start=sensors_start)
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
        f", {os.path.basename(args.plant_parameters)}" if args.plant_parameters else ", forward-plane defaults") + (
        f", {tag}, seed {sensors_start.get('seed', '?')}" if tag else "")
    paths = {name: os.path.join(args.out, f"{name}{suffix}.png") for name in ("fig4_depth", "fig5_delta_e", "adaptation")}
    shown = [(label, result, m.figures) for label, result, m, _ in runs]
    figures.plot_depth(shown, paths["fig4_depth"], subtitle)
    figures.plot_delta_e(shown, paths["fig5_delta_e"], subtitle)
    label, result, m, known = runs[0]
    if tag:
        paths["measured"] = os.path.join(args.out, f"measured{suffix}.png")
        figures.plot_measured(result, m.figures, paths["measured"], f"{label}; {subtitle}")
    k_name, bound_names, s_name, eps_name = ACTIVE_SIGNALS.get(m.structure, ACTIVE_SIGNALS[2])
    if bound_names:
        k_bounds = [known[b] for b in bound_names]
    elif known["k39_prior"] is not None:
        k_bounds = sorted(f * float(known["k39_prior"]) for f in K39_BOUNDS)
    else:
        k_bounds = [None]
    cascade = m.structure == 1
    figures.plot_adaptation(result, paths["adaptation"], f"{label}; {subtitle}",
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
