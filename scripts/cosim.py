"""Minimal FMI 2.0 co-simulation master helpers on top of fmpy, shared by the case-study
scripts: an FMU2Slave wrapper with name-based access, a fixed-step open loop, and the
closed loop of the depth plant and the NN controller (closed_loop, Gauss-Seidel or Jacobi).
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

    def set_start_values(self, values):
        """Set {name: value} of any FMI type (Real, Integer, Boolean, String, Enumeration)."""
        by_type = {}
        for name, value in values.items():
            if name not in self.variables:
                raise KeyError(f"{os.path.basename(self.path)} has no variable {name!r}")
            by_type.setdefault(self.variables[name].type, []).append((self.vr[name], value))
        for typ, pairs in by_type.items():
            vrs = [vr for vr, _ in pairs]
            if typ == "Real":
                self.fmu.setReal(vrs, [float(v) for _, v in pairs])
            elif typ in ("Integer", "Enumeration"):
                self.fmu.setInteger(vrs, [int(v) for _, v in pairs])
            elif typ == "Boolean":
                self.fmu.setBoolean(vrs, [bool(v) for _, v in pairs])
            elif typ == "String":
                self.fmu.setString(vrs, [str(v) for _, v in pairs])
            else:
                raise TypeError(f"cannot set a variable of type {typ}")

    def enter_initialization(self, start_time=0.0, stop_time=None, start_values=None):
        """setupExperiment, the start values, enterInitializationMode (the caller exits it)."""
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        if start_values:
            self.set_start_values(start_values)
        self.fmu.enterInitializationMode()
        self.time = start_time

    def exit_initialization(self):
        self.fmu.exitInitializationMode()

    def initialize(self, start_time=0.0, stop_time=None, start_values=None):
        self.enter_initialization(start_time, stop_time, start_values)
        self.exit_initialization()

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


# ---------------------------------------------------------------------------
# Closed loop: plant <-> controller
# ---------------------------------------------------------------------------

PLANT_PREFIX = "plant."
CONTROLLER_PREFIX = "controller."
MASTERS = ("gauss-seidel", "jacobi")


def communication_points(start_time, stop_time, step):
    """[start + i*h for i = 0..n], n = round((stop - start)/h); stop must lie on that grid."""
    if not step > 0:
        raise ValueError(f"the communication step must be positive, got {step!r}")
    n = int(round((stop_time - start_time) / step))
    if n < 1 or abs(start_time + n * step - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise ValueError(f"stop time {stop_time!r} is not start + n*h for h = {step!r}")
    return [start_time + i * step for i in range(n)] + [float(stop_time)]


def closed_loop(plant_fmu, controller_fmu, stop_time=60.0, step=0.01, master="gauss-seidel",
                plant_start=None, controller_start=None, progress=None, start_time=0.0):
    """Fixed-step co-simulation of the depth plant FMU and the NN controller FMU.

    Connections, by name: every controller input that is also a plant output (the sensors
    y_e, dy_e, theta, omega_z1, v) is fed from the plant; every plant input that is a
    controller output (delta_e) from the controller. Other controller inputs (y_cmd) keep
    their start values (set them through controller_start).

    Initialization: both FMUs enter initialization mode, the plant's initial outputs are
    copied to the controller's sensor inputs and the controller's delta_e to the plant, then
    both exit; so the controller's reference prefilter starts at rest at the plant's y_e(0).

    master:
      "gauss-seidel": at each communication point t_i, read the plant's outputs, set the
        controller's inputs, read the controller's outputs (delta_e has direct feedthrough,
        so it reflects the sensors at t_i), set the plant's delta_e, step both t_i -> t_i+1.
      "jacobi": at t_i, read the outputs of both FMUs first, then set the inputs of both,
        then step both. The controller's outputs at t_i were computed with the sensor values
        of t_i-1, so the delta_e applied over [t_i, t_i+1] is one step late.

    Communication points are start_time + i*step (no accumulated rounding); stop_time must
    lie on that grid.

    Returns a dict of numpy arrays, one entry per communication point including start and
    stop: "time", "plant.<output>" for every plant output and "controller.<output>" for
    every controller output (prefixes PLANT_PREFIX / CONTROLLER_PREFIX). The controller's
    row at t_i holds what it output at t_i, i.e. (Gauss-Seidel) for the sensors of t_i, or
    (Jacobi) for the sensors of t_i-1: in both cases controller.delta_e[i] is the value the
    plant was given over [t_i, t_i+1].

    progress: None or callable(fraction in [0, 1]), called after initialization (0.0) and
    after every communication step (the last call is 1.0).
    """
    master = master.lower().replace("_", "-")
    if master not in MASTERS:
        raise ValueError(f"master must be one of {MASTERS}, got {master!r}")
    times = communication_points(start_time, stop_time, step)
    n = len(times) - 1

    with Slave(plant_fmu, instance_name="plant") as plant, \
            Slave(controller_fmu, instance_name="controller") as ctrl:
        p_out = plant.names("output")
        c_out = ctrl.names("output")
        sensors = [name for name in ctrl.names("input") if name in p_out]
        actuators = [name for name in plant.names("input") if name in c_out]
        if not sensors or not actuators:
            raise ValueError(f"nothing to connect: sensors {sensors}, actuators {actuators}")
        p_idx = [p_out.index(name) for name in sensors]
        c_idx = [c_out.index(name) for name in actuators]
        s_vr = [ctrl.vr[name] for name in sensors]
        a_vr = [plant.vr[name] for name in actuators]
        p_vr = [plant.vr[name] for name in p_out]
        c_vr = [ctrl.vr[name] for name in c_out]
        get_p, get_c = plant.fmu.getReal, ctrl.fmu.getReal
        set_p, set_c = plant.fmu.setReal, ctrl.fmu.setReal

        def feed_controller(yp):
            set_c(s_vr, [yp[j] for j in p_idx])

        def feed_plant(yc):
            set_p(a_vr, [yc[j] for j in c_idx])

        plant.enter_initialization(start_time, stop_time, plant_start)
        ctrl.enter_initialization(start_time, stop_time, controller_start)
        feed_controller(get_p(p_vr))
        feed_plant(get_c(c_vr))
        plant.exit_initialization()
        ctrl.exit_initialization()

        rec_p = np.empty((n + 1, len(p_out)))
        rec_c = np.empty((n + 1, len(c_out)))
        if progress:
            progress(0.0)
        gauss_seidel = master == "gauss-seidel"
        t = times[0]
        try:
            for i in range(n + 1):
                t = times[i]
                yp = get_p(p_vr)
                if gauss_seidel:
                    feed_controller(yp)
                    yc = get_c(c_vr)
                else:
                    yc = get_c(c_vr)
                    if i < n:
                        feed_controller(yp)
                rec_p[i] = yp
                rec_c[i] = yc
                if i == n:
                    break
                feed_plant(yc)
                h = times[i + 1] - t
                plant.step(t, h)
                ctrl.step(t, h)
                if progress:
                    progress((i + 1) / n)
        except Exception as exc:
            raise RuntimeError(f"closed loop ({master}, h = {step:g} s) failed at t = {t:.6g} s: {exc}") from exc

    result = {"time": np.array(times)}
    for j, name in enumerate(p_out):
        result[PLANT_PREFIX + name] = rec_p[:, j].copy()
    for j, name in enumerate(c_out):
        result[CONTROLLER_PREFIX + name] = rec_c[:, j].copy()
    return result
