"""Invalid use of the plant FMU is rejected; the stern-plane parameter set loads."""

import math
import re

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

import fmu_util
import reference_model as ref
from fmu_util import outputs, run_loop
from reference_model import K_NAMES, OUTPUTS, PARAMETERS

MENTIONS_V = re.compile(r"(?<![A-Za-z0-9])v(_0)?(?![A-Za-z0-9])")


# ---------------------------------------------------------------------------
# v_0 <= 0
# ---------------------------------------------------------------------------




@pytest.mark.parametrize("logging_on", [False, True], ids=["loggingOff", "loggingOn"])
@pytest.mark.parametrize("v0", [0.0, -1.0])
def test_nonpositive_v0_is_rejected_at_initialization(new_plant, v0, logging_on):
    p = new_plant(logging_on=logging_on)
    where, exc = fmu_util.initialize_collecting(p, {"v_0": v0})
    assert exc is not None, f"v_0 = {v0} was accepted through initialization"
    assert exc.status == fmi2Error, f"{where} returned status {exc.status}, expected fmi2Error"
    msgs = p.messages()
    assert msgs, f"v_0 = {v0} rejected in {where} without any log message"
    errors = [m for (status, _, m) in msgs if status >= fmi2Error]
    assert errors, f"no message logged with status error: {msgs}"
    assert any(MENTIONS_V.search(m) for m in errors), f"no error message mentions v / v_0: {errors}"


def test_nonpositive_v0_makes_simulate_fmu_raise(plant_dir, plant_md):
    n = len(fmu_util.LOG)
    with pytest.raises(Exception):
        simulate_fmu(plant_dir, model_description=plant_md, stop_time=1.0, start_values={"v_0": 0.0})
    new = [m for (_, status, _, m) in fmu_util.LOG[n:] if status >= fmi2Error]
    assert any(MENTIONS_V.search(m) for m in new), f"log: {fmu_util.LOG[n:]}"


def test_positive_v0_is_accepted(new_plant):
    p = new_plant()
    p.initialize({"v_0": 0.5})
    p.fmu.doStep(0.0, 0.01)
    assert p.get1("v") > 0


# ---------------------------------------------------------------------------
# NaN and infinities
# ---------------------------------------------------------------------------

NON_FINITE = [math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("value", NON_FINITE, ids=["nan", "inf", "-inf"])
def test_non_finite_delta_e_is_rejected(new_plant, value):
    p = new_plant()
    p.initialize()
    with pytest.raises(FMICallException):
        p.set(delta_e=value)  # rejected here or, at the latest, by the next step
        p.fmu.doStep(0.0, 0.01)


@pytest.mark.parametrize("value", NON_FINITE, ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("name", ["k29", "k11", "delta_max", "v_0", "alpha_0", "y_e_0"])
def test_non_finite_parameter_is_rejected(new_plant, name, value):
    p = new_plant()
    where, exc = fmu_util.initialize_collecting(p, {name: value})
    assert exc is not None, f"{name} = {value} was accepted through initialization"


def test_huge_finite_delta_e_is_clamped_not_rejected(new_plant):
    a = new_plant()
    a.initialize()
    a.set(delta_e=1e300)
    a.fmu.doStep(0.0, 0.1)
    b = new_plant()
    b.initialize()
    b.set(delta_e=math.radians(30.0))
    b.fmu.doStep(0.0, 0.1)
    assert np.all(np.isfinite(outputs(a)))
    assert np.max(np.abs(np.array(outputs(a)) - np.array(outputs(b)))) < 1e-12


# ---------------------------------------------------------------------------
# Misuse of the FMI API
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", OUTPUTS)
def test_set_real_on_an_output_after_initialization_is_rejected(new_plant, name):
    p = new_plant()
    p.initialize()
    with pytest.raises(FMICallException):
        p.set(**{name: 1.0})


@pytest.mark.parametrize("name", ["k29", "delta_max", "v_0"])
def test_set_real_on_a_fixed_parameter_after_initialization_is_rejected(new_plant, name):
    """FMI 2.0: a fixed parameter may only be set before fmi2ExitInitializationMode."""
    p = new_plant()
    p.initialize()
    with pytest.raises(FMICallException):
        p.set(**{name: 0.5})


@pytest.mark.parametrize("step", [0.0, -0.01])
def test_non_positive_step_is_rejected(new_plant, step):
    p = new_plant()
    p.initialize()
    with pytest.raises(FMICallException):
        p.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=step)


def test_do_step_before_initialization_is_rejected(new_plant):
    p = new_plant()
    p.fmu.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        p.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)


def unknown_vrs(md):
    known = {v.valueReference for v in md.modelVariables}
    return [vr for vr in (max(known) + 1, max(known) + 1000, 2**31 - 1) if vr not in known]


def test_get_real_of_unknown_value_reference_is_rejected(new_plant, plant_md):
    for vr in unknown_vrs(plant_md):
        p = new_plant()
        p.initialize()
        with pytest.raises(FMICallException):
            p.fmu.getReal([vr])


def test_set_real_of_unknown_value_reference_is_rejected(new_plant, plant_md):
    for vr in unknown_vrs(plant_md):
        p = new_plant()
        p.initialize()
        with pytest.raises(FMICallException):
            p.fmu.setReal([vr], [0.0])


# ---------------------------------------------------------------------------
# The stern-plane parameter set
# ---------------------------------------------------------------------------


def test_stern_plane_set_names_are_parameters(stern_plane, plant_md):
    params = {v.name for v in plant_md.modelVariables if v.causality == "parameter"}
    unknown = set(stern_plane) - params
    assert not unknown, f"stern-plane.json names that are not parameters of the FMU: {sorted(unknown)}"
    assert all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in stern_plane.values())


def test_stern_plane_k29_has_the_opposite_sign(stern_plane, plant_md):
    default_k29 = float({v.name: v.start for v in plant_md.modelVariables}["k29"])
    assert "k29" in stern_plane
    assert stern_plane["k29"] * default_k29 < 0
    assert stern_plane["k29"] == pytest.approx(-default_k29, rel=1e-12)


def test_stern_plane_set_equals_the_python_derivation(stern_plane):
    expected = dict(ref.default_parameters(), **ref.derive_coefficients(C_Yd=-0.4))
    for name, value in stern_plane.items():
        want = expected[name]
        assert value == pytest.approx(want, rel=1e-12, abs=0 if want else 1e-300), f"{name}: {value!r} vs {want!r}"
    for name in K_NAMES:
        assert name in stern_plane, f"stern-plane.json lacks {name}"


def test_stern_plane_set_loads_with_start_values(stern_plane, plant_dir, plant_md):
    """simulate_fmu(validate=True) raises if any start value could not be set."""
    step = [(0.0, math.radians(5.0))]
    from fmu_util import input_signal

    res = simulate_fmu(plant_dir, model_description=plant_md, stop_time=2.0, output_interval=0.01,
                       start_values=dict(stern_plane), input=input_signal(step, 2.0), output=OUTPUTS + ["k29"])
    assert res["k29"][0] == stern_plane["k29"]
    got = np.column_stack([res[n] for n in OUTPUTS])
    k = {n: stern_plane.get(n, ref.default_parameters()[n]) for n in K_NAMES}
    expected = ref.simulate_reference(k, [30.0, 0, 0, 0, 0, 0], step, res["time"])
    assert np.max(np.abs(got[:, OUTPUTS.index("y_e")] - expected[:, OUTPUTS.index("y_e")])) < 1e-6


def test_stern_plane_is_non_minimum_phase(stern_plane, new_plant):
    """A positive deflection first lifts the stern-plane vehicle (y_e < 0), then dives it;
    the forward-plane default dives at once."""
    step = [(0.0, math.radians(5.0))]
    _, fwd = run_loop(_initialized(new_plant, {}), step, 0.0, 2.0, 0.01)
    _, stern = run_loop(_initialized(new_plant, stern_plane), step, 0.0, 2.0, 0.01)
    y = OUTPUTS.index("y_e")
    i01 = 10  # t = 0.1 s
    assert fwd[i01, y] > 0
    assert stern[i01, y] < 0
    assert stern[-1, y] > 0


def _initialized(new_plant, start_values):
    p = new_plant()
    p.initialize(dict(start_values))
    return p


def test_every_parameter_is_settable_before_initialization(new_plant):
    p = new_plant()
    values = {name: 0.9 * value if value else 1e-3 for name, value in ref.default_parameters().items()}
    p.initialize(values)
    got = p.get(*PARAMETERS)
    for name, value in zip(PARAMETERS, got):
        assert value == values[name], name
