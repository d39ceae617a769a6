"""Open-loop response of the AUV depth plant FMU to a depth-plane doublet.

Writes <out>/plant_doublet.csv (time, delta_e and every plant output, SI units) and
<out>/plant_doublet.png, and prints a short summary.

Usage: python -m auv_fmu doublet [--out out] [--fmu target/fmu/AuvDepthPlant.fmu]
           [--amplitude-deg 5] [--t-on 1] [--width 2] [--stop-time 30] [--step 0.01]
           [--parameters target/fmu/parameter-sets/AuvDepthPlant/stern-plane.json]
"""

import argparse
import math
import os
import sys

import numpy as np

from .defaults import DEFAULT_STEP
from .figures import plot_doublet
from .fmu import Slave
from .master import open_loop, piecewise_constant
from .metrics import DEG
from .util import BUILD_HINT, default_plant_fmu, load_json, write_csv

OUTPUTS = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "dy_e", "Theta"]


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output directory (default: out)")
    ap.add_argument("--fmu", default=default_plant_fmu())
    ap.add_argument("--parameters", help="JSON {name: value} of start values, e.g. a parameter set")
    ap.add_argument("--amplitude-deg", type=float, default=5.0)
    ap.add_argument("--t-on", type=float, default=1.0, help="start of the doublet [s]")
    ap.add_argument("--width", type=float, default=2.0, help="duration of each half of the doublet [s]")
    ap.add_argument("--stop-time", type=float, default=30.0)
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="communication step [s]")
    return ap.parse_args(argv)


def doublet_schedule(amplitude, t_on, width):
    """+amplitude from t_on for width seconds, then -amplitude for width seconds, then 0."""
    return [(0.0, 0.0), (t_on, amplitude), (t_on + width, -amplitude), (t_on + 2 * width, 0.0)]


def simulate(args):
    if not os.path.isfile(args.fmu):
        raise SystemExit(f"{args.fmu} not found: {BUILD_HINT}")
    start_values = load_json(args.parameters) if args.parameters else {}
    schedule = doublet_schedule(math.radians(args.amplitude_deg), args.t_on, args.width)
    with Slave(args.fmu, role="plant") as plant:
        plant.initialize(start_values=start_values, start_time=0.0, stop_time=args.stop_time)
        return open_loop(plant, {"delta_e": piecewise_constant(schedule)}, args.stop_time, args.step, OUTPUTS)


def summary(result):
    t = result["time"]
    i_max = int(np.argmax(result["y_e"]))
    i_min = int(np.argmin(result["y_e"]))
    return "\n".join([
        f"plant doublet: {len(t) - 1} steps to t = {t[-1]:g} s",
        f"  y_e: final {result['y_e'][-1]:.4f} m, max {result['y_e'][i_max]:.4f} m at {t[i_max]:g} s, "
        f"min {result['y_e'][i_min]:.4f} m at {t[i_min]:g} s",
        f"  theta: max |theta| {np.max(np.abs(result['theta'])) * DEG:.3f} deg, final {result['theta'][-1] * DEG:.4f} deg",
        f"  alpha: max |alpha| {np.max(np.abs(result['alpha'])) * DEG:.3f} deg",
        f"  v: {np.min(result['v']):.4f} .. {np.max(result['v']):.4f} m/s",
        f"  x_e: final {result['x_e'][-1]:.2f} m",
    ])


def main(argv=None, prog="auv-fmu doublet"):
    args = parse_args(argv, prog)
    os.makedirs(args.out, exist_ok=True)
    result = simulate(args)
    csv_path = os.path.join(args.out, "plant_doublet.csv")
    png_path = os.path.join(args.out, "plant_doublet.png")
    write_csv(csv_path, result, ["time", "delta_e"] + OUTPUTS)
    title = f"AUV depth plant: {args.amplitude_deg:g} deg doublet from t = {args.t_on:g} s ({args.width:g} s each)"
    if args.parameters:
        title += f"\n{os.path.basename(args.parameters)}"
    plot_doublet(result, png_path, title)
    print(summary(result))
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
