"""Minimal FMI 2.0 co-simulation master helpers on top of fmpy, shared by the case-study
scripts: an FMU2Slave wrapper with name-based access and a fixed-step loop.

Closed loop later: instantiate a second Slave (the controller), and in the loop body
get the plant's outputs, set them as the controller's inputs, step the controller, take
its delta_e and set it on the plant (Gauss-Seidel), or use the previous step's values (Jacobi).
"""

import csv
import os
import shutil
import tempfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Slave:
    """One FMU instance (co-simulation, FMI 2.0), addressed by variable names."""

    def __init__(self, fmu_path, instance_name=None, logging_on=False):
        self.path = os.path.abspath(fmu_path)
        self.md = read_model_description(self.path)
        if self.md.coSimulation is None:
            raise SystemExit(f"{fmu_path}: not a co-simulation FMU")
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.vr = {n: v.valueReference for n, v in self.variables.items()}
        self._tmp = tempfile.mkdtemp(prefix="fmu_")
        self.unzipdir = extract(self.path, unzipdir=self._tmp)
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name or self.md.coSimulation.modelIdentifier,
        )
        self.fmu.instantiate(loggingOn=logging_on)
        self.time = None

    def names(self, causality):
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def set(self, **values):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def initialize(self, start_time=0.0, stop_time=None, start_values=None):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        if start_values:
            self.set(**start_values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time = start_time

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        self.time = t + h

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def piecewise_constant(schedule):
    """schedule: [(t_switch, value), ...] sorted; returns u(t), right-continuous."""
    times = [t for t, _ in schedule]
    values = [v for _, v in schedule]

    def u(t):
        value = values[0]
        for ts, v in zip(times, values):
            if ts <= t + 1e-9:
                value = v
        return value

    return u


def open_loop(slave, inputs, stop_time, step_size, outputs=None, start_time=0.0):
    """Drive an initialized slave with input functions {name: u(t)} held over each step.

    Returns a dict of numpy arrays: 'time', each input (value applied from that time on;
    the last row repeats the last applied value) and each output."""
    outputs = outputs or slave.names("output")
    n = int(round((stop_time - start_time) / step_size))
    times = [start_time + i * step_size for i in range(n + 1)]
    rec = {name: [] for name in ["time"] + list(inputs) + outputs}
    applied = {}
    for i, t in enumerate(times):
        if i < n:
            applied = {name: u(t) for name, u in inputs.items()}
            slave.set(**applied)
        rec["time"].append(t)
        for name in inputs:
            rec[name].append(applied[name])
        for name, value in zip(outputs, slave.get(*outputs)):
            rec[name].append(value)
        if i < n:
            slave.step(t, times[i + 1] - t)
    return {k: np.array(v) for k, v in rec.items()}


def write_csv(path, result, columns):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in zip(*(result[c] for c in columns)):
            w.writerow([repr(float(x)) for x in row])
