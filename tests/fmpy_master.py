"""A small, independent fmpy co-simulation master for comparing other importers' runs of the
closed depth loop (tests/test_libcosim.py, test_ecos.py, test_container_coupling.py).

Written from the FMI 2.0 co-simulation API directly (fmpy.fmi2.FMU2Slave), not from
auv_fmu.master, so that it is a second implementation of the same two coupling schemes:

* "jacobi": at t_i read the plant's sensors and the controller's delta_e (computed from the
  sensors of t_i-1), then set both inputs, then step both: a one-step delay on delta_e.
* "gauss-seidel": at t_i read the sensors, give them to the controller, read its delta_e
  (which depends directly on them), give that to the plant, step both.

With a sensors FMU (sensors_fmu=...) the loop is plant -> sensors -> controller -> plant: the
plant's sensor outputs go to the sensors' inputs of the same names, the sensors' <x>_measured to
the controller. The sensors' outputs depend on no input directly, so both schemes copy them the
same way (the measurement the sensors hold at t_i); they differ on delta_e only.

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
                      "Enumeration": (self.fmu.setInteger, int), "Boolean": (self.fmu.setBoolean, bool)}[types[name]]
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
                controller_start=None, record=("y_e", "theta"), sensors_fmu=None, sensors_start=None,
                init="transfer"):
    """Run the loop over the communication points `times` (steps[i] is the step passed to
    fmi2DoStep at times[i]; default times[i+1] - times[i]).

    init="transfer": initialization as auv_fmu.master and libcosim do it: all FMUs in
    initialization mode, the plant's sensors copied to the controller (through the sensors FMU,
    whose outputs show sample 0 in Initialization Mode) and its delta_e to the plant, then all
    exit. init="none": as fmpy's simulate_ssp does it: nothing is set in initialization mode and
    the first step's inputs are all 0.0.

    Returns {"time", "plant.<name>" for name in record, "delta_e" (the value the plant was given
    over [t_i, t_i+1]; at the last point the controller's output there), "delta_e_now" (the
    controller's output once its inputs are the sensors of t_i; equal to delta_e for
    Gauss-Seidel, one step ahead of it for Jacobi)}, and with sensors "measured.<name>" (the
    sensors' <name>_measured at t_i, what the controller was given for the step from t_i)."""
    if master not in MASTERS:
        raise ValueError(f"master must be one of {MASTERS}")
    if init not in ("transfer", "none"):
        raise ValueError("init must be 'transfer' or 'none'")
    times = np.asarray(times, dtype=float)
    steps = np.diff(times) if steps is None else np.asarray(steps, dtype=float)
    assert len(steps) == len(times) - 1
    record = list(record)
    measured_names = [f"{n}_measured" for n in SENSORS]
    units = []
    try:
        plant = Unit(plant_fmu, "plant", plant_start, times[0])
        units.append(plant)
        sens = None
        if sensors_fmu is not None:
            sens = Unit(sensors_fmu, "sensors", sensors_start, times[0])
            units.append(sens)
        ctrl = Unit(controller_fmu, "controller", controller_start, times[0])
        units.append(ctrl)

        def measurements():
            """What the controller is given: the sensors' outputs (after their inputs were set
            to the plant's sensors of now), or the plant's sensors themselves."""
            if sens is None:
                return plant.get(SENSORS)
            sens.set(SENSORS, plant.get(SENSORS))
            return sens.get(measured_names)

        if init == "transfer":
            ctrl.set(SENSORS, measurements())
            plant.set(["delta_e"], ctrl.get(["delta_e"]))
        for u in units:
            u.fmu.exitInitializationMode()
        rec = np.empty((len(times), len(record)))
        meas = np.empty((len(times), len(SENSORS)))
        delta_e = np.empty(len(times))
        delta_e_now = np.empty(len(times))
        for i, t in enumerate(times):
            if init == "none" and i == 0:
                # fmpy's simulate_ssp: every connector 0.0 for the first step
                zeros = [0.0] * len(SENSORS)
                if sens is not None:
                    sens.set(SENSORS, zeros)
                ctrl.set(SENSORS, zeros)
                de = [0.0]
                y = zeros
            else:
                if sens is None:
                    y = plant.get(SENSORS)
                else:
                    # Jacobi: the sensors' outputs read before any input is set (they hold the
                    # samples of the earlier steps either way: no direct feedthrough)
                    y = sens.get(measured_names)
                    sens.set(SENSORS, plant.get(SENSORS))
                if master == "gauss-seidel":
                    ctrl.set(SENSORS, y)
                    de = ctrl.get(["delta_e"])
                else:
                    de = ctrl.get(["delta_e"])
                    ctrl.set(SENSORS, y)
            rec[i] = plant.get(record)
            meas[i] = y
            delta_e[i] = de[0]
            delta_e_now[i] = de[0] if master == "gauss-seidel" else ctrl.get(["delta_e"])[0]
            if i + 1 == len(times):
                break
            plant.set(["delta_e"], de)
            for u in units:
                u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=steps[i])
    finally:
        for u in units:
            u.close()
    out = {"time": times, "delta_e": delta_e, "delta_e_now": delta_e_now}
    for j, name in enumerate(record):
        out["plant." + name] = rec[:, j]
    if sens is not None:
        for j, name in enumerate(SENSORS):
            out["measured." + name] = meas[:, j]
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
