#!/usr/bin/env python3
"""Open-loop response of the AUV depth plant FMU to a depth-plane doublet.

Writes <out>/plant_doublet.csv (time, delta_e and every plant output, SI units) and
<out>/plant_doublet.png, and prints a short summary.

Usage: .venv/bin/python scripts/plant_doublet.py [--out out] [--fmu target/fmu/AuvDepthPlant.fmu]
           [--amplitude-deg 5] [--t-on 1] [--width 2] [--stop-time 30] [--step 0.01]
           [--parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
"""

import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from cosim import Slave, open_loop, piecewise_constant, write_csv  # noqa: E402

OUTPUTS = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "dy_e", "Theta"]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--fmu", default=os.path.join(ROOT, "target", "fmu", "AuvDepthPlant.fmu"))
    ap.add_argument("--parameters", help="JSON {name: value} of start values, e.g. a parameter set")
    ap.add_argument("--amplitude-deg", type=float, default=5.0)
    ap.add_argument("--t-on", type=float, default=1.0, help="start of the doublet [s]")
    ap.add_argument("--width", type=float, default=2.0, help="duration of each half of the doublet [s]")
    ap.add_argument("--stop-time", type=float, default=30.0)
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s]")
    return ap.parse_args(argv)


def doublet_schedule(amplitude, t_on, width):
    return [(0.0, 0.0), (t_on, amplitude), (t_on + width, -amplitude), (t_on + 2 * width, 0.0)]


def simulate(args):
    if not os.path.isfile(args.fmu):
        raise SystemExit(f"{args.fmu} not found: build it with `cargo run --release -p packaging`")
    start_values = {}
    if args.parameters:
        with open(args.parameters, encoding="utf-8") as f:
            start_values = json.load(f)
    schedule = doublet_schedule(math.radians(args.amplitude_deg), args.t_on, args.width)
    with Slave(args.fmu, instance_name="plant") as plant:
        plant.initialize(start_time=0.0, stop_time=args.stop_time, start_values=start_values)
        return open_loop(plant, {"delta_e": piecewise_constant(schedule)}, args.stop_time, args.step, OUTPUTS)


def plot(result, path, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = result["time"]
    deg = 180.0 / math.pi
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    ax[0].step(t, result["delta_e"] * deg, where="post", color="k")
    ax[0].set_ylabel("delta_e [deg]")
    ax[1].plot(t, result["y_e"], color="C0")
    ax[1].set_ylabel("y_e [m] (down)")
    ax[1].invert_yaxis()
    ax[2].plot(t, result["theta"] * deg, label="theta")
    ax[2].plot(t, result["alpha"] * deg, label="alpha")
    ax[2].plot(t, result["Theta"] * deg, label="Theta", linestyle="--")
    ax[2].set_ylabel("angle [deg]")
    ax[2].legend(loc="best")
    ax[3].plot(t, result["v"], color="C3")
    ax[3].set_ylabel("v [m/s]")
    ax[3].set_xlabel("time [s]")
    ax[3].ticklabel_format(axis="y", useOffset=False)
    if np.ptp(result["v"]) < 1e-2:  # a nearly constant speed: keep the axis readable
        mid = float(np.mean(result["v"]))
        ax[3].set_ylim(mid - 0.01, mid + 0.01)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def summary(result):
    import numpy as np

    deg = 180.0 / math.pi
    t = result["time"]
    i_max = int(np.argmax(result["y_e"]))
    i_min = int(np.argmin(result["y_e"]))
    return "\n".join([
        f"plant doublet: {len(t) - 1} steps to t = {t[-1]:g} s",
        f"  y_e: final {result['y_e'][-1]:.4f} m, max {result['y_e'][i_max]:.4f} m at {t[i_max]:g} s, "
        f"min {result['y_e'][i_min]:.4f} m at {t[i_min]:g} s",
        f"  theta: max |theta| {np.max(np.abs(result['theta'])) * deg:.3f} deg, final {result['theta'][-1] * deg:.4f} deg",
        f"  alpha: max |alpha| {np.max(np.abs(result['alpha'])) * deg:.3f} deg",
        f"  v: {np.min(result['v']):.4f} .. {np.max(result['v']):.4f} m/s",
        f"  x_e: final {result['x_e'][-1]:.2f} m",
    ])


def main(argv=None):
    args = parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    result = simulate(args)
    csv_path = os.path.join(args.out, "plant_doublet.csv")
    png_path = os.path.join(args.out, "plant_doublet.png")
    write_csv(csv_path, result, ["time", "delta_e"] + OUTPUTS)
    title = f"AUV depth plant: {args.amplitude_deg:g} deg doublet from t = {args.t_on:g} s ({args.width:g} s each)"
    if args.parameters:
        title += f"\n{os.path.basename(args.parameters)}"
    plot(result, png_path, title)
    print(summary(result))
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
