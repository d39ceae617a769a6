"""The Reference FMUs ported to the export layer (examples/), run by FMPy, reproduce the Modelica
Reference FMUs' own results (v0.0.41, the CSVs committed with their license under
examples/<crate>/tests/data): co-simulation in the default experiment, and Model Exchange with FMPy's
forward Euler where FMPy's master takes the same steps as the Reference FMUs' fixed-step solver.

FMPy's Euler takes one step per output interval (it has no substeps), records no row when the
model terminates, and detects a crossing as (z_prev < 0 and z >= 0) or (z_prev > 0 and z <= 0)
(the Reference FMUs: z_prev <= 0 and z > 0, or z_prev > 0 and z <= 0). So BouncingBall, whose
reference solver step is 1e-3 s under 0.01 s output rows, runs with a 1e-3 s output interval and
is compared at the reference rows; Stair's last reference row (t = 9 s, counter 10, where the model
stops the simulation) is absent from FMPy's ME result.
"""

import csv
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, REPO_ROOT, _require

# model identifier -> example crate
PORTS = {"Dahlquist": "dahlquist", "VanDerPol": "vanderpol", "BouncingBall": "bouncing-ball", "Stair": "stair"}
# The Reference FMUs' FIXED_SOLVER_STEP (config.h).
SOLVER_STEP = {"Dahlquist": 0.1, "VanDerPol": 1e-2, "BouncingBall": 1e-3, "Stair": 0.2}
TOL = 1e-9


def reference(model):
    path = REPO_ROOT / "examples" / PORTS[model] / "tests" / "data" / f"{model}_out.csv"
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return names, data


def fmu(model):
    return str(_require(FMU_DIR / f"{model}.fmu", f"The {model} FMU"))


def max_errors(result, names, data):
    """Largest |result - reference| per column (time included), rows matched one to one."""
    assert len(result) == len(data), f"{len(result)} rows, the reference has {len(data)}"
    return {n: float(np.max(np.abs(result[n].astype(float) - data[:, i]))) for i, n in enumerate(names)}


@pytest.mark.parametrize("model", list(PORTS))
def test_the_port_validates_and_offers_both_interfaces(model):
    assert validate_fmu(fmu(model)) == []
    md = read_model_description(fmu(model))
    assert md.modelExchange is not None and md.coSimulation is not None
    names, _ = reference(model)
    variables = {v.name: v for v in md.modelVariables}
    assert variables["time"].causality == "independent"
    for n in names[1:]:
        assert variables[n].causality == "output"


@pytest.mark.parametrize("model", list(PORTS))
def test_co_simulation_reproduces_the_reference(model):
    names, data = reference(model)
    md = read_model_description(fmu(model))
    experiment = md.defaultExperiment
    result = simulate_fmu(
        fmu(model),
        fmi_type="CoSimulation",
        stop_time=float(experiment.stopTime),
        output_interval=float(experiment.stepSize),
        output=names[1:],
    )
    errors = max_errors(result, names, data)
    print(model, "CS", errors)
    assert max(errors.values()) <= TOL, errors


@pytest.mark.parametrize("model", list(PORTS))
def test_model_exchange_with_fmpys_euler_reproduces_the_reference(model):
    names, data = reference(model)
    md = read_model_description(fmu(model))
    h = SOLVER_STEP[model]
    result = simulate_fmu(
        fmu(model),
        fmi_type="ModelExchange",
        solver="Euler",
        stop_time=float(md.defaultExperiment.stopTime),
        step_size=h,
        output_interval=h,
        record_events=False,
        output=names[1:],
    )
    # The reference rows: every (output interval / solver step)-th sample.
    every = round(float(md.defaultExperiment.stepSize) / h)
    result = result[::every]
    if model == "Stair":
        # FMPy stops at the terminating event (t = 9 s) without recording it.
        assert result["time"][-1] == pytest.approx(8.8) and data[-1, 0] == 9.0
        data = data[:-1]
    errors = max_errors(result, names, data)
    print(model, "ME Euler", errors)
    assert max(errors.values()) <= TOL, errors
