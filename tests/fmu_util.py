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

from auv_fmu.fmu import LOG, Slave, messages_of  # noqa: F401  (LOG: (instance, status, category, message))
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

class TypedSlave(Slave):
    """auv_fmu.Slave with the conveniences of the per-step comparison tests: every Real output by
    name, inputs set inside Initialization Mode (so they are what the FMU measures at
    fmi2ExitInitializationMode)."""

    def __init__(self, unzipdir, md, name):
        super().__init__(unzipdir, model_description=md, instance_name=name)
        self.outputs_real = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]

    def set_parameters(self, params):
        self.set_values(params)

    def set_inputs(self, inputs):
        self.set_values(inputs)

    def get(self, *names):
        if len(names) == 1 and isinstance(names[0], (list, tuple)):
            names = tuple(names[0])
        return super().get(*names)

    def init(self, params, inputs=None):
        """setupExperiment, the parameters, then the inputs inside initialization mode."""
        self.enter_initialization(start_values=params)
        if inputs:
            self.set_values(inputs)
        self.exit_initialization()

    def outputs(self):
        return dict(zip(self.outputs_real, super().get(*self.outputs_real)))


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
