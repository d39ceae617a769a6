#!/usr/bin/env python3
"""Wall time per communication step of the closed loop run by fmpy, and the
share of it spent inside the FMUs, at h = 1, 10, 50 ms.

Arguments `H=NS` (from scripts/bench.sh) give the native cost of both FMUs'
fmi2DoStep + fmi2GetReal at step H, measured by the native harness: the FMUs'
own share. The time inside fmpy's FMU2Slave methods (ctypes wrappers plus the
FMUs' work) is measured here."""

import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import cosim  # noqa: E402

PLANT = os.path.join(ROOT, "target", "fmu", "AuvDepthPlant.fmu")
CONTROLLER = os.path.join(ROOT, "target", "fmu", "NnDepthController.fmu")


class Timed:
    """Wraps an fmpy FMU2Slave: every call is timed into a shared counter."""

    def __init__(self, fmu, counter):
        self._fmu = fmu
        self._counter = counter

    def __getattr__(self, name):
        attr = getattr(self._fmu, name)
        if not callable(attr):
            return attr

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return attr(*args, **kwargs)
            finally:
                self._counter[0] += time.perf_counter() - start

        return timed


def main():
    native = {float(h): float(ns) for h, ns in (a.split("=") for a in sys.argv[1:])}
    print("| h | steps | wall per step | in FMU2Slave calls (fmpy + FMUs) | in the FMUs' own code | FMU share |")
    print("|---|---|---|---|---|---|")
    for h in (0.001, 0.01, 0.05):
        inside = [0.0]
        original = cosim.Slave.__init__

        def patched(self, *args, **kwargs):
            original(self, *args, **kwargs)
            self.fmu = Timed(self.fmu, inside)

        cosim.Slave.__init__ = patched
        try:
            start = time.perf_counter()
            cosim.closed_loop(PLANT, CONTROLLER, stop_time=60.0, step=h)
            wall = time.perf_counter() - start
        finally:
            cosim.Slave.__init__ = original
        steps = round(60.0 / h)
        per_step = wall / steps * 1e9
        own = native.get(h)
        own_text = f"{own / 1000:.2f} us" if own else "(run bench.sh)"
        share = f"{own / per_step:.1%}" if own else ""
        print(f"| {h * 1000:g} ms | {steps} | {per_step / 1000:.1f} us | {inside[0] / steps * 1e6:.1f} us "
              f"({inside[0] / wall:.0%}) | {own_text} | {share} |")
    print()
    print("The FMUs' own code is both FMUs' fmi2DoStep + fmi2GetReal as timed by the native harness (the")
    print("set calls, a few more per step, are not included); the rest of the step is Python and ctypes.")


if __name__ == "__main__":
    main()
