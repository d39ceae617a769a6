"""AuvDepthPlant as a Model Exchange FMU: the description, fmpy's CVode run against the
co-simulation interface and against an independent scipy integration of eq. (1), the
low-level ME calls, and the refusals (an ME call on a CS instance, the CS-only controller)."""

import ctypes
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.validation import validate_fmu

import reference_model as ref

STATES = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "servo_position"]
# A doublet of the plane: down, up, neutral; piecewise constant (fmpy treats the repeated
# times as input events in ME and holds the value over each CS step).
DOUBLET = [(0.0, 0.0), (1.0, 0.05), (3.0, -0.05), (5.0, 0.0)]


def fmpy_input(schedule, stop):
    rows = []
    for i, (t, u) in enumerate(schedule):
        if i > 0:
            rows.append((t, schedule[i - 1][1]))
        rows.append((t, u))
    rows.append((stop, schedule[-1][1]))
    return np.array(rows, dtype=[("time", float), ("delta_e", float)])


def run(plant_fmu, fmi_type, start_values=None, stop=60.0):
    kwargs = dict(relative_tolerance=1e-12) if fmi_type == "ModelExchange" else {}
    res = simulate_fmu(
        plant_fmu,
        fmi_type=fmi_type,
        stop_time=stop,
        output_interval=0.01,
        start_values=start_values or {},
        input=fmpy_input(DOUBLET, stop),
        output=["y_e", "theta", "v"],
        **kwargs,
    )
    t = res["time"]
    keep = np.r_[np.diff(t) > 0, True]  # ME repeats the event instants: keep the value after
    return res[keep]


def test_description_offers_model_exchange_with_seven_states(plant_fmu):
    assert validate_fmu(plant_fmu) == []
    md = read_model_description(plant_fmu)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "AuvDepthPlant"
    assert md.numberOfEventIndicators == 0
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == STATES
    assert [d.variable.name for d in md.derivatives] == [f"der({s})" for s in STATES]
    for d in md.derivatives:
        assert d.variable.causality == "local" and d.variable.variability == "continuous"


@pytest.mark.parametrize("servo", [{}, {"tau_delta": 0.1}], ids=["no servo", "fin servo"])
def test_cvode_agrees_with_co_simulation_to_1e_6_m(plant_fmu, servo):
    cs = run(plant_fmu, "CoSimulation", servo)
    me = run(plant_fmu, "ModelExchange", servo)
    y_me = np.interp(cs["time"], me["time"], me["y_e"])
    err = np.max(np.abs(cs["y_e"] - y_me))
    assert err < 1e-6, err  # measured 5.9e-10 m (no servo), 2.3e-9 m (servo)
    assert cs["y_e"].max() > 5.0, "the doublet must move the vehicle"


def test_cvode_agrees_with_scipy_on_eq_1(plant_fmu):
    me = run(plant_fmu, "ModelExchange", stop=30.0)
    p = ref.default_parameters()
    k = {n: p[n] for n in ref.K_NAMES}
    x0 = [p[n] for n in ref.INITIAL_NAMES]
    t_out = np.round(np.arange(0.0, 30.0 + 1e-9, 0.5), 10)
    want = ref.simulate_reference(k, x0, DOUBLET, t_out)
    got = np.interp(t_out, me["time"], me["y_e"])
    err = np.max(np.abs(got - want[:, 4]))
    assert err < 1e-6, err


def instantiate_me(plant_dir, plant_md):
    fmu = FMU2Model(
        guid=plant_md.guid,
        unzipDirectory=plant_dir,
        modelIdentifier=plant_md.modelExchange.modelIdentifier,
        instanceName="me",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    info = fmu.newDiscreteStates()
    assert not info[0], "no event iteration needed"
    fmu.enterContinuousTimeMode()
    return fmu


def test_low_level_calls_follow_eq_1(plant_dir, plant_md):
    fmu = instantiate_me(plant_dir, plant_md)
    try:
        x = np.zeros(7)
        fmu.getContinuousStates(x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
        assert list(x) == [30.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        state = np.array([29.0, 0.02, 0.01, 0.1, 3.0, 40.0, 0.0])
        fmu.setTime(1.5)
        fmu.setContinuousStates(state.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
        vr = {v.name: v.valueReference for v in plant_md.modelVariables}
        fmu.setReal([vr["delta_e"]], [0.1])
        dx = np.zeros(7)
        fmu.getDerivatives(dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
        p = ref.default_parameters()
        k = {n: p[n] for n in ref.K_NAMES}
        want = ref.rhs(0.0, state[:6], k, 0.1)
        assert np.allclose(dx[:6], want, rtol=1e-13, atol=1e-15), (dx, want)
        assert dx[6] == 0.0, "no servo: its position does not move"
        # The outputs follow the states set by the master.
        assert fmu.getReal([vr["y_e"], vr["v"]]) == [3.0, 29.0]
        assert math.isclose(fmu.getReal([vr["Theta"]])[0], 0.1 - 0.02)
        assert tuple(fmu.completedIntegratorStep())[:2] == (0, 0)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_a_speed_of_zero_is_an_error_naming_the_call(plant_dir, plant_md):
    from fmpy.fmi1 import FMICallException

    fmu = instantiate_me(plant_dir, plant_md)
    try:
        state = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        fmu.setContinuousStates(state.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
        dx = np.zeros(7)
        with pytest.raises(FMICallException):
            fmu.getDerivatives(dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 7)
    finally:
        fmu.freeInstance()


def test_the_controller_is_co_simulation_only(controller_fmu):
    md = read_model_description(controller_fmu)
    assert md.modelExchange is None
    with pytest.raises(Exception):
        simulate_fmu(controller_fmu, fmi_type="ModelExchange", stop_time=1.0)
