"""Helpers shared by the FMU tests: the session-wide message capture (auv_fmu.fmu's), a fixed-step
plant loop, input signals for fmpy.simulate_fmu and an initialization that collects its failure.

The FMU instances are auv_fmu.Slave (the project's one wrapper; see the conftest fixtures
new_plant and new_controller). auv_fmu.fmu installs one process-wide FMU logger when it is
imported (fmpy's native logger proxy keeps a single global pointer to the Python logger): every
message of every FMU in the process, also those of simulate_fmu's default callbacks, lands in LOG.
"""

import math

import numpy as np
from fmpy.fmi1 import FMICallException

from auv_fmu.fmu import LOG, messages_of  # noqa: F401  (LOG: (instance, status, category, message))
from reference_model import OUTPUTS, piecewise


def outputs(p):
    """The plant's outputs in the reference model's order (reference_model.OUTPUTS)."""
    return p.get(*OUTPUTS)


def comm_points(t_start, t_end, h):
    n = int(round((t_end - t_start) / h))
    assert abs(t_start + n * h - t_end) < 1e-9 * max(1.0, abs(t_end)), "t_end is not on the step grid"
    return [t_start + i * h for i in range(n + 1)]


def run_loop(plant, schedule, t_start, t_end, h, record=True):
    """Fixed-step master loop (the same time arithmetic as fmpy.simulate_fmu: t_i = t_start + i*h,
    step size t_{i+1} - t_i). Before each step delta_e is set to the schedule's value at t_i.

    Returns (times, outputs array (n+1, 8)) including the starting point."""
    ts = comm_points(t_start, t_end, h)
    rows = [outputs(plant)] if record else []
    for t, t_next in zip(ts[:-1], ts[1:]):
        plant.set(delta_e=piecewise(schedule, t))
        plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        if record:
            rows.append(outputs(plant))
    return np.array(ts), np.array(rows)


def input_signal(schedule, t_end):
    """A structured array for simulate_fmu(input=...) that fmpy turns into a piecewise-constant
    delta_e: fmpy interpolates continuous inputs linearly and, at a repeated time stamp,
    takes the value after the event. So every switch gets two rows (old value, new value)."""
    rows = []
    u_prev = schedule[0][1]
    rows.append((0.0 if schedule[0][0] > 0 else schedule[0][0], u_prev))
    for ts, u in schedule[1:]:
        rows.append((ts, u_prev))
        rows.append((ts, u))
        u_prev = u
    rows.append((max(t_end, rows[-1][0] + 1.0), u_prev))
    return np.array(rows, dtype=[("time", np.double), ("delta_e", np.double)])


DOUBLET_DEG = 5.0


def doublet(amplitude=math.radians(DOUBLET_DEG), t_on=1.0, width=2.0):
    """+amplitude from t_on for width seconds, then -amplitude for width seconds, then 0."""
    return [(0.0, 0.0), (t_on, amplitude), (t_on + width, -amplitude), (t_on + 2 * width, 0.0)]


def initialize_collecting(c, reals=None, integers=None, booleans=None):
    """setupExperiment, set the start values, enter/exit initialization; returns (where, exception)
    of the first call that raised, or (None, None)."""
    c.fmu.setupExperiment(startTime=0.0)
    reals, integers, booleans = reals or {}, integers or {}, booleans or {}
    steps = [
        ("setReal", lambda: c.set(**reals) if reals else None),
        ("setInteger", lambda: c.fmu.setInteger([c.vr[n] for n in integers], [int(v) for v in integers.values()])
         if integers else None),
        ("setBoolean", lambda: c.fmu.setBoolean([c.vr[n] for n in booleans], [bool(v) for v in booleans.values()])
         if booleans else None),
        ("fmi2EnterInitializationMode", c.fmu.enterInitializationMode),
        ("fmi2ExitInitializationMode", c.fmu.exitInitializationMode),
    ]
    for where, call in steps:
        try:
            call()
        except FMICallException as e:
            return where, e
    return None, None


# ---------------------------------------------------------------------------
# Typed access (controller parameters of every FMI type)
# ---------------------------------------------------------------------------

class TypedSlave:
    """One FMU instance through FMU2Slave: typed parameter sets (Real, Integer, Enumeration, Boolean),
    inputs by name, every Real output by name."""

    def __init__(self, unzipdir, md, name):
        self.md = md
        self.var = {v.name: v for v in md.modelVariables}
        self.name = name
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=CALLBACKS, loggingOn=False)
        self.outputs_real = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        self._out_vrs = [self.var[n].valueReference for n in self.outputs_real]

    def set_parameters(self, params):
        for name, value in params.items():
            v = self.var[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                raise TypeError(f"{name}: {v.type}")

    def set_inputs(self, inputs):
        names = list(inputs)
        self.fmu.setReal([self.var[n].valueReference for n in names], [float(inputs[n]) for n in names])

    def get(self, names):
        return self.fmu.getReal([self.var[n].valueReference for n in names])

    def init(self, params, inputs=None):
        """setupExperiment, the parameters, then the inputs inside initialization mode (so they are
        what the FMU measures at fmi2ExitInitializationMode)."""
        self.fmu.setupExperiment(startTime=0.0)
        self.set_parameters(params)
        self.fmu.enterInitializationMode()
        if inputs:
            self.set_inputs(inputs)
        self.fmu.exitInitializationMode()

    def outputs(self):
        return dict(zip(self.outputs_real, self.fmu.getReal(self._out_vrs)))

    def free(self):
        self.fmu.freeInstance()


def start_values(md):
    """Every parameter's start value from the model description, typed."""
    out = {}
    for v in md.modelVariables:
        if v.causality != "parameter":
            continue
        if v.type == "Real":
            out[v.name] = float(v.start)
        elif v.type in ("Integer", "Enumeration"):
            out[v.name] = int(v.start)
        elif v.type == "Boolean":
            out[v.name] = v.start in (True, "true", "1", 1)
    return out


def has_structure(md):
    """Whether the controller FMU has the `structure` parameter (the pitch cascade is merged)."""
    return any(v.name == "structure" for v in md.modelVariables)
