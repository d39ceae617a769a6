#!/usr/bin/env python3
"""Wall time per communication step of the closed loop run by fmpy, and the
share of it spent inside the FMUs (in their fmi2* calls), at h = 1, 10, 50 ms."""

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
    print("| h | steps | wall per step | in fmpy + FMU calls | share |")
    print("|---|---|---|---|---|")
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
        print(f"| {h * 1000:g} ms | {steps} | {wall / steps * 1e6:.1f} us | {inside[0] / steps * 1e6:.1f} us | {inside[0] / wall:.0%} |")
    print()
    print("'in fmpy + FMU calls' is the time inside FMU2Slave methods, i.e. fmpy's ctypes wrappers plus the")
    print("FMU's own work; the FMU's own share is the native-harness figure above (a few microseconds per step).")


if __name__ == "__main__":
    main()
