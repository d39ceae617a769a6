"""A fixed-step master of the three-FMU loop plant -> sensors -> controller -> plant, for the tests of
the controller's measurement estimator (tests/test_sensors_closed_loop.py), until
auv_fmu.master.closed_loop takes `sensors=` (branch sensors-loop).

Connections by name: the plant's y_e, dy_e, theta, omega_z1, v to the sensors' inputs of the same
names, the sensors' <name>_measured to the controller's <name>, the controller's delta_e to the plant.
Communication points t_i = i h.

- "gauss-seidel": at t_i read the plant's outputs and set them on the sensors, read the sensors'
  outputs and set them on the controller, read delta_e and set it on the plant; step plant, sensors,
  controller. The sensors FMU has no direct feedthrough: what the controller reads at t_i is the
  measurement of the plant's outputs at t_i-1 (one sample of delay with the sensors' 10 ms period
  at h = 10 ms, and at any h).
- "jacobi": at t_i read the outputs of all three first, then set all inputs, then step all: delta_e
  applied over [t_i, t_i+1] was computed from the controller's inputs of t_i-1.

The record holds, at every communication point: time, the plant's y_e, theta, delta_applied, the
sensors' y_e_measured and theta_measured, and the controller's delta_e and the recorded extras.
"""

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
import numpy as np

CHANNELS = ("y_e", "dy_e", "theta", "omega_z1", "v")
_unzipped = {}


class _Fmu:
    def __init__(self, path, name):
        if path not in _unzipped:
            _unzipped[path] = (read_model_description(path), extract(path))
        md, where = _unzipped[path]
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier=md.coSimulation.modelIdentifier,
                           instanceName=name)
        self.s.instantiate()

    def start(self, values):
        for name, x in (values or {}).items():
            vr = [self.vr[name]]
            if self.type[name] == "Real":
                self.s.setReal(vr, [float(x)])
            elif self.type[name] == "Boolean":
                self.s.setBoolean(vr, [bool(x)])
            else:
                self.s.setInteger(vr, [int(x)])

    def get(self, names):
        return self.s.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.s.setReal([self.vr[n] for n in names], list(values))


def run(plant_fmu, sensors_fmu, controller_fmu, step, master="gauss-seidel", stop_time=60.0, plant_start=None,
        sensors_start=None, controller_start=None, record=()):
    """The closed loop over [0, stop_time]; returns {name: array} (see the module docstring)."""
    fmus = p, s, c = (_Fmu(plant_fmu, "plant"), _Fmu(sensors_fmu, "sensors"), _Fmu(controller_fmu, "controller"))
    try:
        p.start(plant_start)
        s.start(sensors_start)
        c.start(controller_start)
        for f in fmus:
            f.s.setupExperiment(startTime=0.0, stopTime=stop_time)
            f.s.enterInitializationMode()
        measured = [ch + "_measured" for ch in CHANNELS]
        s.set(CHANNELS, p.get(CHANNELS))
        c.set(CHANNELS, s.get(measured))
        p.set(["delta_e"], c.get(["delta_e"]))
        for f in fmus:
            f.s.exitInitializationMode()
        n = int(round(stop_time / step))
        keys = ["time", "plant.y_e", "plant.theta", "plant.omega_z1", "plant.delta_applied", "sensors.y_e_measured",
                "sensors.theta_measured", "controller.delta_e"] + [f"controller.{k}" for k in record]
        out = {k: np.zeros(n + 1) for k in keys}
        for i in range(n + 1):
            t = i * step
            truth = p.get(CHANNELS)
            if master == "gauss-seidel":
                s.set(CHANNELS, truth)
                m = s.get(measured)
                c.set(CHANNELS, m)
                d = c.get(["delta_e"])
                p.set(["delta_e"], d)
            else:
                m, d = s.get(measured), c.get(["delta_e"])
                s.set(CHANNELS, truth)
                c.set(CHANNELS, m)
                p.set(["delta_e"], d)
            out["time"][i] = t
            out["plant.y_e"][i], out["plant.theta"][i], out["plant.omega_z1"][i] = truth[0], truth[2], truth[3]
            out["plant.delta_applied"][i] = p.get(["delta_applied"])[0]
            out["sensors.y_e_measured"][i], out["sensors.theta_measured"][i] = m[0], m[2]
            out["controller.delta_e"][i] = d[0]
            for k, x in zip(record, c.get(list(record)) if record else []):
                out[f"controller.{k}"][i] = x
            if i == n:
                break
            for f in fmus:
                f.s.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        for f in fmus:
            f.s.terminate()
        return out
    finally:
        for f in fmus:
            f.s.freeInstance()
