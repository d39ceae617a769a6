"""Wall time per communication step of the closed loop run by master.closed_loop, and the share of
it spent inside the FMU calls, at h = 1, 10, 50 ms.

The FMU instances are made once and reset between runs, so instantiation and extraction are not
timed (the wall time per step is a whole closed_loop call, initialization included, over its steps).
Arguments `H=NS` (from scripts/bench.sh) give the native cost of both FMUs' fmi2DoStep +
fmi2GetReal at step H, measured by the native harness: the FMUs' own share. The time inside the
master's ctypes calls of fmi2GetReal/SetReal/DoStep (ctypes plus the FMUs' work) is measured here
in a second, instrumented run; the wall time per step comes from an uninstrumented one.

--plant-start / --controller-start NAME=VALUE (repeatable) set parameters before initialization,
e.g. `--controller-start structure=2` for the paper's depth law instead of the default cascade.

Usage: python -m auv_fmu bench-cosim [H=NS ...] [--plant-fmu P] [--controller-fmu C]
       [--plant-start NAME=VALUE ...] [--controller-start NAME=VALUE ...]
"""

import argparse
import sys
import time

from .defaults import STOP_TIME
from .fmu import Slave
from .master import closed_loop
from .util import default_controller_fmu, default_plant_fmu

STEPS = (0.001, 0.01, 0.05)


class _Timed:
    """A ctypes function whose every call adds its duration to a shared counter."""

    def __init__(self, fn, counter):
        self.fn, self.counter = fn, counter

    def __call__(self, *args):
        start = time.perf_counter()
        try:
            return self.fn(*args)
        finally:
            self.counter[0] += time.perf_counter() - start


def timed_run(plant, controller, h, counter, plant_start=None, controller_start=None):
    """closed_loop on the (reset) Slaves with every raw FMI call of the hot loop timed into counter[0]."""
    original = Slave.raw_functions

    def raw_functions(self):
        component, functions = original(self)
        return component, {name: _Timed(fn, counter) for name, fn in functions.items()}

    Slave.raw_functions = raw_functions
    try:
        return closed_loop(plant, controller, stop_time=STOP_TIME, step=h, plant_start=plant_start,
                           controller_start=controller_start)
    finally:
        Slave.raw_functions = original


def main(argv=None, prog="auv-fmu bench-cosim"):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("native", nargs="*", metavar="H=NS", help="native ns per step of both FMUs at step H")
    ap.add_argument("--plant-fmu", default=default_plant_fmu())
    ap.add_argument("--controller-fmu", default=default_controller_fmu())
    ap.add_argument("--plant-start", action="append", default=[], metavar="NAME=VALUE",
                    help="a plant parameter set before initialization (repeatable)")
    ap.add_argument("--controller-start", action="append", default=[], metavar="NAME=VALUE",
                    help="a controller parameter set before initialization (repeatable)")
    args = ap.parse_args(argv)
    native = {float(h): float(ns) for h, ns in (a.split("=") for a in args.native)}
    starts = []
    for given in (args.plant_start, args.controller_start):
        pairs = [a.split("=", 1) for a in given]
        bad = [a for a, p in zip(given, pairs) if len(p) != 2]
        if bad:
            ap.error(f"expected NAME=VALUE, got {bad[0]!r}")
        starts.append({name.strip(): value for name, value in pairs} or None)
    plant_start, controller_start = starts
    print("| h | steps | wall per step | in the FMI calls (ctypes + FMUs) | in the FMUs' own code | FMU share |")
    print("|---|---|---|---|---|---|")
    with Slave(args.plant_fmu, role="plant") as plant, Slave(args.controller_fmu, role="controller") as ctrl:
        for h in STEPS:  # the instances are made (and the FMUs extracted) once: the loop alone is timed
            plant.reset()
            ctrl.reset()
            start = time.perf_counter()
            closed_loop(plant, ctrl, stop_time=STOP_TIME, step=h, plant_start=plant_start,
                        controller_start=controller_start)
            wall = time.perf_counter() - start
            plant.reset()
            ctrl.reset()
            inside = [0.0]
            start = time.perf_counter()
            timed_run(plant, ctrl, h, inside, plant_start, controller_start)
            timed_wall = time.perf_counter() - start
            steps = round(STOP_TIME / h)
            per_step = wall / steps * 1e9
            own = native.get(h)
            own_text = f"{own / 1000:.2f} us" if own else "(run bench.sh)"
            share = f"{own / per_step:.1%}" if own else ""
            print(f"| {h * 1000:g} ms | {steps} | {per_step / 1000:.1f} us | {inside[0] / steps * 1e6:.1f} us "
                  f"({inside[0] / timed_wall:.0%} of the instrumented run) | {own_text} | {share} |")
    print()
    print("The FMUs' own code is both FMUs' fmi2DoStep + fmi2GetReal as timed by the native harness (the")
    print("set calls, a few more per step, are not included); the rest of the step is Python and ctypes.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
