"""Mission profile: a sequence of depth commands flown by the closed loop, for both vehicles.

The depth command y_cmd (the controller's input) is 50 m from t = 0 (the vehicle starts at 0 m),
20 m from 60 s and 80 m from 120 s, 180 s in all; the master changes it between communication steps
(master.closed_loop's input_schedule). Gauss-Seidel, h = 10 ms, the controller's defaults (the pitch
cascade, or --controller-parameters), four runs: the forward-plane and the stern-plane vehicle (the
plant FMU's parameter sets), each without and with the fin servo (fin-servo.json). Writes to <out>:
  mission.csv   time, y_cmd, and per run <run>.y_e, .y_ref, .theta, .delta_e, .delta_applied (SI units)
  mission.png   depth and command, pitch, delta_e vs. time (one color per vehicle; the servo runs dashed)
and prints per run and leg: max |y_e - cmd| over the last 10 s of the leg, max |theta| over the leg,
sign reversals/s of delta_e over the last 10 s of the leg, max fin command rate over the leg (from
10 s on, as everywhere), settled (<= 0.1 m) and smooth (<= 1 reversal/s, <= 60 deg/s): each leg
judged by auv_fmu.metrics.judge_run over its own samples.
With --sensors SET (sensors-typical, sensors-noisy or a JSON file) every run flies with the sensors FMU
between plant and controller; the files are then mission_<SET>.csv (also <run>.y_e_measured) and
mission_<SET>.png, and the table adds the fin rate's 99th percentile per leg.
Exit code 0 when the runs completed (whatever the figures), 1 if a simulation raised, 2 on bad options.

Usage: python -m auv_fmu mission [--out out] [--step 0.01] [--master gauss-seidel|jacobi]
           [--runs forward,stern,forward_servo,stern_servo] [--controller-parameters JSON]
           [--plant-fmu PATH] [--controller-fmu PATH] [--sensors SET] [--sensors-seed N] [--sensors-fmu PATH]
"""

import argparse
import os
import sys

from . import metrics as mt
from .defaults import CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT, DEFAULT_STEP, FIN_SERVO, SETTLE_SECONDS
from .defaults import SETTLED_TOLERANCE, VEHICLES
from .master import CONTROLLER_PREFIX, MASTERS, PLANT_PREFIX, SENSORS_PREFIX, closed_loop, piecewise_constant
from .util import BUILD_HINT, ProgressBar, add_sensors_options, default_controller_fmu, default_plant_fmu, load_json
from .util import parameter_set, sensors_option
from .util import write_csv as util_write_csv

LEGS = ((0.0, 50.0), (60.0, 20.0), (120.0, 80.0))  # (from t [s], depth command [m])
MISSION_STOP_TIME = 180.0  # s
# run name -> (vehicle parameter set of the plant FMU, fin servo)
RUNS = {"forward": (VEHICLES["forward"], False), "stern": (VEHICLES["stern"], False),
        "forward_servo": (VEHICLES["forward"], True), "stern_servo": (VEHICLES["stern"], True)}
SIGNALS = (PLANT_PREFIX + "y_e", CONTROLLER_PREFIX + "y_ref", PLANT_PREFIX + "theta", CONTROLLER_PREFIX + "delta_e",
           PLANT_PREFIX + "delta_applied")
MEASURED_SIGNALS = (SENSORS_PREFIX + "y_e_measured",)  # recorded too when the sensors fly along


def leg_windows(legs=LEGS, stop_time=MISSION_STOP_TIME):
    """[(t_start, t_end, command)] of the legs."""
    ends = [t for t, _ in legs[1:]] + [stop_time]
    return [(float(t0), float(t1), float(cmd)) for (t0, cmd), t1 in zip(legs, ends)]


def fly(plant, controller, plant_start, controller_start=None, legs=LEGS, stop_time=MISSION_STOP_TIME,
        step=DEFAULT_STEP, master="gauss-seidel", progress=None, record=SIGNALS, sensors=None, sensors_start=None):
    """One mission: closed_loop with y_cmd = the legs' piecewise-constant command (held over each
    step, changed by the master at the legs' start times), with the sensors FMU between plant and
    controller when given (then also MEASURED_SIGNALS). Returns closed_loop's dict (record and
    controller.y_cmd)."""
    start = dict(CASE_STUDY_CONTROLLER)
    start.update(controller_start or {})
    record = list(record) + [CONTROLLER_PREFIX + "y_cmd"] + (list(MEASURED_SIGNALS) if sensors is not None else [])
    return closed_loop(plant, controller, stop_time=stop_time, step=step, master=master,
                       plant_start=dict(CASE_STUDY_PLANT, **plant_start), controller_start=start,
                       input_schedule={"y_cmd": piecewise_constant(list(legs))}, progress=progress,
                       record=record, sensors=sensors, sensors_start=sensors_start)


def judge_legs(t, y_e, theta, delta_e, legs=LEGS, stop_time=MISSION_STOP_TIME):
    """metrics.judge_run of each leg (leg_windows): its samples from its start t0 to its end t1, the
    command of the leg, the settling window its last SETTLE_SECONDS (10 s); max |theta| over the leg,
    the fin rate over the sample pairs in [max(t0, 10 s), t1]. Returns [RunFigures] (span = (t0, t1))."""
    return [mt.judge_run(t, y_e, theta, delta_e, cmd, window=(t1 - SETTLE_SECONDS, t1), span=(t0, t1))
            for t0, t1, cmd in leg_windows(legs, stop_time)]


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="communication step h [s] (default 0.01)")
    ap.add_argument("--master", choices=MASTERS, default="gauss-seidel")
    ap.add_argument("--runs", default=",".join(RUNS),
                    help=f"comma-separated runs out of {', '.join(RUNS)} (default: all)")
    ap.add_argument("--controller-parameters", help="JSON {name: value} of controller start values")
    ap.add_argument("--plant-fmu", default=default_plant_fmu())
    ap.add_argument("--controller-fmu", default=default_controller_fmu())
    add_sensors_options(ap)
    return ap.parse_args(argv)


def table(per_run, p99=False):
    """The printed figures: per_run = [(run name, [RunFigures of each leg])]; p99: also the fin
    rate's 99th percentile (the runs with sensors)."""
    lines = [f"{'run':<14} {'leg':<16} {'max|y_e-cmd|':>12} {'max|theta|':>10} {'rev/s':>6} {'max rate':>10} "
             + (f"{'p99 rate':>10} " if p99 else "") + f"{'settled':>7} {'smooth':>6}",
             f"{'':<14} {'':<16} {'last 10 s':>12} {'deg':>10} {'10 s':>6} {'deg/s':>10}"
             + (f" {'deg/s':>10}" if p99 else "")]
    for name, legs in per_run:
        for f in legs:
            leg = f"{f.span[0]:g}-{f.span[1]:g} s {f.y_cmd:g} m"
            lines.append(f"{name:<14} {leg:<16} {f.max_err:>10.4f} m {f.max_abs_theta_deg:>10.2f} "
                         f"{f.reversals_per_s:>6.1f} {f.max_rate_deg_s:>10.4g} "
                         + (f"{f.rate_p99_deg_s:>10.4g} " if p99 else "")
                         + f"{'yes' if f.settled else 'NO':>7} {'yes' if f.smooth else 'NO':>6}")
    return "\n".join(lines)


def plot(path, results, subtitle):
    """mission.png: depth and command, theta, delta_e; one color per vehicle, the servo runs dashed."""
    from .figures import _pyplot, finish

    plt = _pyplot()
    colors = {VEHICLES["forward"]: "C0", VEHICLES["stern"]: "C3"}
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 9.5))
    first = next(iter(results.values()))
    ax[0].step(first["time"], first[CONTROLLER_PREFIX + "y_cmd"], where="post", color="k", linewidth=0.9,
               linestyle=":", label="command y_cmd")
    for name, r in results.items():
        vehicle, servo = RUNS[name]
        style = {"color": colors.get(vehicle, "C2"), "linestyle": "--" if servo else "-",
                 "linewidth": 1.0 if servo else 1.5, "label": name.replace("_", " + ").replace("servo", "fin servo")}
        t = r["time"]
        ax[0].plot(t, r[PLANT_PREFIX + "y_e"], **style)
        ax[1].plot(t, r[PLANT_PREFIX + "theta"] * mt.DEG, **style)
        ax[2].plot(t, r[CONTROLLER_PREFIX + "delta_e"] * mt.DEG, **style)
    ax[0].invert_yaxis()
    ax[0].set_ylabel("depth y_e [m] (down)")
    ax[1].set_ylabel("pitch theta [deg]")
    ax[2].set_ylabel("delta_e [deg]")
    ax[2].set_xlabel("time [s]")
    finish(fig, ax, "Mission profile: 0 -> 50 m, 20 m at 60 s, 80 m at 120 s\n" + subtitle, path, dpi=110)


def write_csv(path, results):
    """mission.csv: time, y_cmd, then SIGNALS (and MEASURED_SIGNALS, when recorded) of each run as
    <run>.<signal> (util.write_csv)."""
    first = results[next(iter(results))]
    columns = {"time": first["time"], "y_cmd": first[CONTROLLER_PREFIX + "y_cmd"]}
    for name, r in results.items():
        for key in SIGNALS + MEASURED_SIGNALS:
            if key in r:
                columns[f"{name}.{key.split('.', 1)[1]}"] = r[key]
    util_write_csv(path, columns, list(columns))


def main(argv=None, prog="auv-fmu mission"):
    args = parse_args(argv, prog)
    names = [n.strip() for n in args.runs.split(",") if n.strip()]
    unknown = [n for n in names if n not in RUNS]
    if unknown or not names:
        print(f"mission: --runs {args.runs!r}: expected names out of {', '.join(RUNS)}", file=sys.stderr)
        return 2
    for path, what in ((args.plant_fmu, "plant"), (args.controller_fmu, "controller")):
        if not os.path.isfile(path):
            print(f"mission: the {what} FMU {path} is missing: {BUILD_HINT}", file=sys.stderr)
            return 2
    controller_start = load_json(args.controller_parameters) if args.controller_parameters else {}
    try:
        sets = {s: parameter_set(args.plant_fmu, s) for s in {RUNS[n][0] for n in names} | {FIN_SERVO}}
        sensors_fmu, sensors_start, tag = sensors_option(args)
    except ValueError as exc:
        print(f"mission: {exc}", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    results = {}
    for name in names:
        vehicle, servo = RUNS[name]
        plant_start = dict(sets[vehicle], **(sets[FIN_SERVO] if servo else {}))
        bar = ProgressBar(f"mission {name}, {args.master} h={args.step:g}s")
        try:
            results[name] = fly(args.plant_fmu, args.controller_fmu, plant_start, controller_start, step=args.step,
                                master=args.master, progress=bar, sensors=sensors_fmu, sensors_start=sensors_start)
        except Exception as exc:  # the FMUs or the master raised: report it and fail
            bar.close()
            print(f"mission: simulation failed ({name}): {exc}", file=sys.stderr)
            return 1
        bar.close()
    per_run = [(name, judge_legs(r["time"], r[PLANT_PREFIX + "y_e"], r[PLANT_PREFIX + "theta"],
                                  r[CONTROLLER_PREFIX + "delta_e"])) for name, r in results.items()]
    suffix = f"_{tag}" if tag else ""
    csv_path, png_path = (os.path.join(args.out, f"mission{suffix}.{ext}") for ext in ("csv", "png"))
    write_csv(csv_path, results)
    controller = os.path.basename(args.controller_parameters) if args.controller_parameters else "controller defaults"
    subtitle = f"{args.master}, h = {args.step:g} s, {controller}" + (
        f", sensors {tag} (seed {sensors_start.get('seed', '?')})" if tag else "")
    plot(png_path, results, subtitle)
    print(f"mission: {', '.join(f'{cmd:g} m from {t:g} s' for t, cmd in LEGS)}, {MISSION_STOP_TIME:g} s; {subtitle}")
    print(table(per_run, p99=bool(tag)))
    ok = all(f.settled and f.smooth for _, legs in per_run for f in legs)
    print(f"every leg settled (<= {SETTLED_TOLERANCE:g} m over its last {SETTLE_SECONDS:g} s) and smooth: "
          f"{'yes' if ok else 'NO'}")
    print(f"wrote {csv_path}\nwrote {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
