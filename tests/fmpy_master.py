"""A small, independent fmpy co-simulation master for comparing other importers' runs of the
closed depth loop (tests/test_libcosim.py, test_ecos.py, test_container_coupling.py).

Written from the FMI 2.0 co-simulation API directly (fmpy.fmi2.FMU2Slave), not from
auv_fmu.master, so that it is a second implementation of the same two coupling schemes:

* "jacobi": at t_i read the plant's sensors and the controller's delta_e (computed from the
  sensors of t_i-1), then set both inputs, then step both: a one-step delay on delta_e.
* "gauss-seidel": at t_i read the sensors, give them to the controller, read its delta_e
  (which depends directly on them), give that to the plant, step both.

The communication points are given explicitly (times, and optionally the step sizes passed
to fmi2DoStep), so a run can replay another master's exact time grid: libcosim counts time in
integer nanoseconds (t_i = n_i / 1e9, h_i = t_i+1 - t_i as doubles), Ecos adds h to a double.
"""

import shutil
import tempfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

SENSORS = ["y_e", "dy_e", "theta", "omega_z1", "v"]
MASTERS = ("jacobi", "gauss-seidel")


class Unit:
    """One FMU instance, instantiated and in initialization mode after construction."""

    def __init__(self, path, instance_name, start=None, start_time=0.0):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self._tmp = tempfile.mkdtemp(prefix="fmpy_master_")
        extract(str(path), unzipdir=self._tmp)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._tmp,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance_name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=start_time)
        for name, value in (start or {}).items():
            setter = {"Real": (self.fmu.setReal, float), "Integer": (self.fmu.setInteger, int),
                      "Boolean": (self.fmu.setBoolean, bool)}[types[name]]
            setter[0]([self.vr[name]], [setter[1](value)])
        self.fmu.enterInitializationMode()

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], [float(x) for x in values])

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()
            shutil.rmtree(self._tmp, ignore_errors=True)


def grid(stop_time, step):
    """Communication points i*step, i = 0..n (no accumulated rounding)."""
    n = int(round(stop_time / step))
    return np.arange(n + 1) * step


def closed_loop(plant_fmu, controller_fmu, times, steps=None, master="jacobi", plant_start=None,
                controller_start=None, record=("y_e", "theta")):
    """Run the loop over the communication points `times` (steps[i] is the step passed to
    fmi2DoStep at times[i]; default times[i+1] - times[i]).

    Initialization as auv_fmu.master and libcosim do it: both FMUs in initialization mode,
    the plant's sensors copied to the controller and its delta_e to the plant, then both exit.

    Returns {"time", "plant.<name>" for name in record, "delta_e" (the value the plant was given
    over [t_i, t_i+1]; at the last point the controller's output there), "delta_e_now" (the
    controller's output once its inputs are the sensors of t_i; equal to delta_e for
    Gauss-Seidel, one step ahead of it for Jacobi)}."""
    if master not in MASTERS:
        raise ValueError(f"master must be one of {MASTERS}")
    times = np.asarray(times, dtype=float)
    steps = np.diff(times) if steps is None else np.asarray(steps, dtype=float)
    assert len(steps) == len(times) - 1
    record = list(record)
    plant = Unit(plant_fmu, "plant", plant_start, times[0])
    ctrl = Unit(controller_fmu, "controller", controller_start, times[0])
    try:
        ctrl.set(SENSORS, plant.get(SENSORS))
        plant.set(["delta_e"], ctrl.get(["delta_e"]))
        plant.fmu.exitInitializationMode()
        ctrl.fmu.exitInitializationMode()
        rec = np.empty((len(times), len(record)))
        delta_e = np.empty(len(times))
        delta_e_now = np.empty(len(times))
        for i, t in enumerate(times):
            sensors = plant.get(SENSORS)
            if master == "gauss-seidel":
                ctrl.set(SENSORS, sensors)
                de = ctrl.get(["delta_e"])
            else:
                de = ctrl.get(["delta_e"])
                ctrl.set(SENSORS, sensors)
            rec[i] = plant.get(record)
            delta_e[i] = de[0]
            delta_e_now[i] = de[0] if master == "gauss-seidel" else ctrl.get(["delta_e"])[0]
            if i + 1 == len(times):
                break
            plant.set(["delta_e"], de)
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=steps[i])
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=steps[i])
    finally:
        plant.close()
        ctrl.close()
    out = {"time": times, "delta_e": delta_e, "delta_e_now": delta_e_now}
    for j, name in enumerate(record):
        out["plant." + name] = rec[:, j]
    return out


def window_max(time, diff, t0, t1):
    """max |diff| over t0 <= time <= t1."""
    w = (time >= t0 - 1e-9) & (time <= t1 + 1e-9)
    assert w.any(), f"no samples in [{t0}, {t1}]"
    return float(np.max(np.abs(diff[w])))


def settling_error(time, y, target=50.0, t_from=50.0):
    """max |y - target| over time >= t_from."""
    w = time >= t_from - 1e-9
    assert w.sum() > 10, "the run does not cover the settling window"
    return float(np.max(np.abs(y[w] - target)))
