"""Invalid use of the controller FMU is rejected, with messages naming what was wrong;
v <= 0 is not an error (delta_e = 0, estimates held)."""

import math
import re

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

import fmu_util

INPUTS = ["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"]
OUTPUTS = ["delta_e", "S", "e", "y_ref", "dy_ref", "ddy_ref", "Y_hat", "u_c", "k_hat", "norm_W_ih", "norm_W_ho",
           "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4"]
ESTIMATES = ["k_hat", "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4"]
SCALES = ["scale_e", "scale_de", "scale_theta", "scale_omega_z1", "scale_v", "scale_dy_ref", "scale_ddy_ref"]
GAMMAS = ["Gamma_ho", "Gamma_ih", "Gamma_k", "Gamma_w", "sigma"]  # min=0 (sigma: the leakage gain)
REAL_PARAMETERS = GAMMAS + ["lambda", "Lambda", "epsilon", "tau_ref", "delta_max", "k_hat_start", "k_min", "k_max"] + SCALES
K29 = -0.0147102
H = 0.01


def mention(name):
    """Matches name as a whole word (case-sensitive: lambda is not Lambda)."""
    return re.compile(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])")




def error_messages(c):
    return [m for (status, _, m) in c.messages() if status >= fmi2Error]


def sensors(t):
    """A smooth synthetic measurement: the vehicle diving with some pitch motion."""
    return {"y_e": 5.0 * (1.0 - math.cos(0.4 * t)), "dy_e": 2.0 * math.sin(0.4 * t),
            "theta": 0.1 * math.sin(0.7 * t), "omega_z1": 0.07 * math.cos(0.7 * t), "v": 30.0}


def drive(c, t0, t1, h=H, **override):
    t = t0
    for i in range(int(round((t1 - t0) / h))):
        t = t0 + i * h
        c.set(**dict(sensors(t), **override))
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    return t0 + int(round((t1 - t0) / h)) * h


# ---------------------------------------------------------------------------
# Invalid parameters: refused by the set (a value outside its own range) or at
# fmi2ExitInitializationMode (a rule across parameters); the message names them
# ---------------------------------------------------------------------------

# (id, real values, integer values, the names one of which the message must contain)
# Each parameter's own range is in the variable table (min/max in the XML; "> 0" as min = the
# smallest positive double): refused by the set, the value kept.
INVALID_AT_SET = [
    ("hidden=0", {}, {"hidden": 0}, ["hidden"]),
    ("hidden=-1", {}, {"hidden": -1}, ["hidden"]),
    ("hidden=1001", {}, {"hidden": 1001}, ["hidden"]),
    ("epsilon=0", {"epsilon": 0.0}, {}, ["epsilon"]),
    ("epsilon<0", {"epsilon": -0.3}, {}, ["epsilon"]),
    ("lambda=0", {"lambda": 0.0}, {}, ["lambda"]),
    ("lambda<0", {"lambda": -4.0}, {}, ["lambda"]),
    ("tau_ref<0", {"tau_ref": -1.0}, {}, ["tau_ref"]),
    ("delta_max=0", {"delta_max": 0.0}, {}, ["delta_max"]),
    ("delta_max<0", {"delta_max": -0.1}, {}, ["delta_max"]),
] + [(f"{s}={v}", {s: v}, {}, [s]) for s in SCALES for v in (0.0, -1.0)]

# Rules across parameters: checked at fmi2ExitInitializationMode.
INVALID_AT_EXIT = [
    ("k_min>k_max", {"k_min": 0.05 * K29, "k_max": 5.0 * K29}, {}, ["k_min", "k_max"]),
    ("k_min=k_max", {"k_min": K29, "k_max": K29, "k_hat_start": K29}, {}, ["k_min", "k_max"]),
    ("k range contains 0", {"k_min": 5.0 * K29, "k_max": -5.0 * K29}, {}, ["k_min", "k_max"]),
    ("k_max=0", {"k_min": 5.0 * K29, "k_max": 0.0}, {}, ["k_min", "k_max"]),
    ("k_min=0", {"k_min": 0.0, "k_max": -5.0 * K29, "k_hat_start": -K29}, {}, ["k_min", "k_max"]),
    ("k_hat_start<k_min", {"k_hat_start": 10.0 * K29}, {}, ["k_hat_start"]),
    ("k_hat_start>k_max", {"k_hat_start": 0.01 * K29}, {}, ["k_hat_start"]),
    ("k_hat_start of the wrong sign", {"k_hat_start": -K29}, {}, ["k_hat_start"]),
]


@pytest.mark.parametrize("reals,integers,names", [c[1:] for c in INVALID_AT_SET], ids=[c[0] for c in INVALID_AT_SET])
def test_a_value_outside_its_own_range_is_refused_by_the_set(new_controller, reals, integers, names):
    c = new_controller()
    (name, value), = (reals or integers).items()
    where, exc = fmu_util.initialize_collecting(c, reals, integers)
    assert where == ("setReal" if reals else "setInteger"), f"rejected in {where} ({exc}), expected the set"
    assert exc.status == fmi2Error
    errors = error_messages(c)
    assert any(mention(n).search(m) for m in errors for n in names), f"no error message names {names}: {errors}"
    assert c.get1(name) != value, "the refused value must not be kept"


@pytest.mark.parametrize("logging_on", [False, True], ids=["loggingOff", "loggingOn"])
@pytest.mark.parametrize("reals,integers,names", [c[1:] for c in INVALID_AT_EXIT], ids=[c[0] for c in INVALID_AT_EXIT])
def test_invalid_parameter_is_rejected_at_exit_initialization(new_controller, reals, integers, names, logging_on):
    c = new_controller(logging_on=logging_on)
    where, exc = fmu_util.initialize_collecting(c, reals, integers)
    assert exc is not None, f"{reals} {integers} was accepted through initialization"
    assert where == "fmi2ExitInitializationMode", f"rejected in {where} ({exc}), expected fmi2ExitInitializationMode"
    assert exc.status == fmi2Error, f"{where} returned status {exc.status}, expected fmi2Error"
    errors = error_messages(c)
    assert errors, f"rejected without an error message; log: {c.messages()}"
    assert any(mention(n).search(m) for m in errors for n in names), f"no error message names {names}: {errors}"
    # the instance is unusable until reset
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def test_the_instance_works_after_reset_following_a_rejected_initialization(new_controller):
    c = new_controller()
    where, _ = fmu_util.initialize_collecting(c, {"k_hat_start": -K29})
    assert where == "fmi2ExitInitializationMode"
    c.fmu.reset()
    where, exc = fmu_util.initialize_collecting(c)
    assert exc is None, f"{where}: {exc}"
    drive(c, 0.0, 0.1)
    assert c.get1("k_hat_start") == pytest.approx(K29)


@pytest.mark.parametrize("name", GAMMAS)
def test_negative_adaptation_gain_is_rejected_at_set_real(new_controller, name):
    """min=0 in the model description: rejected by fmi2SetReal already, with a message naming it.
    (The check at fmi2ExitInitializationMode cannot be reached through the API then.)"""
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, {name: -0.1})
    assert where == "setReal", f"{name} = -0.1 rejected in {where}, expected setReal"
    assert exc.status == fmi2Error
    errors = error_messages(c)
    assert any(mention(name).search(m) for m in errors), f"no error message names {name}: {errors}"


@pytest.mark.parametrize("name", GAMMAS)
def test_zero_adaptation_gain_is_accepted(new_controller, name):
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, {name: 0.0})
    assert exc is None, f"{name} = 0 (its declared min) rejected in {where}: {exc}"
    assert c.get1(name) == 0.0


def test_simulate_fmu_raises_for_an_invalid_parameter(controller_dir, controller_md):
    n = len(fmu_util.LOG)
    with pytest.raises(Exception):
        simulate_fmu(controller_dir, model_description=controller_md, stop_time=0.1, start_values={"epsilon": 0.0})
    new = [m for (_, status, _, m) in fmu_util.LOG[n:] if status >= fmi2Error]
    assert any(mention("epsilon").search(m) for m in new), f"log: {fmu_util.LOG[n:]}"


# Valid corners: must be accepted
VALID = [
    ("hidden=1", {}, {"hidden": 1}),
    ("hidden=1000", {}, {"hidden": 1000}),
    ("tau_ref=0 (raw step)", {"tau_ref": 0.0}, {}),
    ("positive k range", {"k_min": 0.001, "k_max": 0.05, "k_hat_start": 0.01}, {}),
    ("k_hat_start=k_min", {"k_hat_start": 5.0 * K29}, {}),
    ("k_hat_start=k_max", {"k_hat_start": 0.05 * K29}, {}),
    ("tiny positive epsilon, lambda, delta_max", {"epsilon": 1e-9, "lambda": 1e-9, "delta_max": 1e-9}, {}),
]


@pytest.mark.parametrize("reals,integers", [c[1:] for c in VALID], ids=[c[0] for c in VALID])
def test_valid_corner_values_are_accepted(new_controller, reals, integers):
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, reals, integers)
    assert exc is None, f"{reals} {integers} rejected in {where}: {exc}; log: {error_messages(c)}"
    drive(c, 0.0, 0.1)
    assert np.all(np.isfinite(c.get(*OUTPUTS)))


def test_known_terms_true_is_accepted(new_controller):
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, booleans={"known_terms": True})
    assert exc is None, f"{where}: {exc}"
    assert c.fmu.getBoolean([c.vr["known_terms"]]) == [True]
    drive(c, 0.0, 0.1)


# ---------------------------------------------------------------------------
# NaN and infinities: rejected by fmi2SetReal, the value is kept
# ---------------------------------------------------------------------------

NON_FINITE = [math.nan, math.inf, -math.inf]
NON_FINITE_IDS = ["nan", "inf", "-inf"]


@pytest.mark.parametrize("value", NON_FINITE, ids=NON_FINITE_IDS)
@pytest.mark.parametrize("name", INPUTS)
def test_non_finite_input_is_rejected_at_set_real(new_controller, name, value):
    c = new_controller()
    c.initialize()
    drive(c, 0.0, 0.05)
    before = c.get1(name)
    with pytest.raises(FMICallException) as exc:
        c.set(**{name: value})
    assert exc.value.status == fmi2Error
    assert any(mention(name).search(m) for m in error_messages(c)), error_messages(c)
    assert c.get1(name) == before, "a rejected fmi2SetReal changed the value"


@pytest.mark.parametrize("value", NON_FINITE, ids=NON_FINITE_IDS)
@pytest.mark.parametrize("name", REAL_PARAMETERS)
def test_non_finite_parameter_is_rejected_at_set_real(new_controller, name, value):
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, {name: value})
    assert where == "setReal", f"{name} = {value}: rejected in {where}, expected setReal"
    assert any(mention(name).search(m) for m in error_messages(c)), error_messages(c)


def test_non_finite_value_in_a_vector_call_changes_nothing(new_controller):
    c = new_controller()
    c.initialize()
    before = c.get("y_e", "dy_e")
    with pytest.raises(FMICallException):
        c.fmu.setReal([c.vr["y_e"], c.vr["dy_e"]], [1.0, math.nan])
    assert c.get("y_e", "dy_e") == before


# ---------------------------------------------------------------------------
# Misuse of the FMI API
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", OUTPUTS)
def test_set_real_on_an_output_is_rejected(new_controller, name):
    c = new_controller()
    c.initialize()
    with pytest.raises(FMICallException):
        c.set(**{name: 0.1})
    assert any(mention(name).search(m) for m in error_messages(c)), error_messages(c)


@pytest.mark.parametrize("name", ["delta_e", "k_hat"])
def test_set_real_on_an_output_before_initialization_is_rejected(new_controller, name):
    c = new_controller()
    with pytest.raises(FMICallException):
        c.set(**{name: 0.1})


@pytest.mark.parametrize("name", ["Gamma_ho", "lambda", "epsilon", "tau_ref", "delta_max", "k_min", "scale_v"])
def test_set_real_on_a_fixed_parameter_after_initialization_is_rejected(new_controller, name):
    """FMI 2.0: a fixed parameter may only be set before fmi2ExitInitializationMode."""
    c = new_controller()
    c.initialize()
    before = c.get1(name)
    with pytest.raises(FMICallException):
        c.set(**{name: before * 0.9 if before else 0.5})
    assert any(mention(name).search(m) for m in error_messages(c)), error_messages(c)
    assert c.get1(name) == before


def test_set_integer_on_hidden_after_initialization_is_rejected(new_controller):
    c = new_controller()
    c.initialize()
    with pytest.raises(FMICallException):
        c.fmu.setInteger([c.vr["hidden"]], [5])
    assert c.fmu.getInteger([c.vr["hidden"]]) == [10]


def test_set_boolean_on_known_terms_after_initialization_is_rejected(new_controller):
    c = new_controller()
    c.initialize()
    with pytest.raises(FMICallException):
        c.fmu.setBoolean([c.vr["known_terms"]], [True])
    assert c.fmu.getBoolean([c.vr["known_terms"]]) == [False]


def test_fixed_parameters_can_be_set_in_initialization_mode(new_controller):
    c = new_controller()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.set(Gamma_ho=2.0)
    c.fmu.setInteger([c.vr["hidden"]], [4])
    c.fmu.exitInitializationMode()
    assert c.get1("Gamma_ho") == 2.0
    assert c.fmu.getInteger([c.vr["hidden"]]) == [4]


def test_wrong_type_accessors_are_rejected(new_controller):
    for call in (
        lambda c: c.fmu.setReal([c.vr["hidden"]], [5.0]),
        lambda c: c.fmu.getReal([c.vr["known_terms"]]),
        lambda c: c.fmu.getInteger([c.vr["delta_e"]]),
        lambda c: c.fmu.setBoolean([c.vr["y_cmd"]], [True]),
    ):
        c = new_controller()
        c.initialize()
        with pytest.raises(FMICallException):
            call(c)


def unknown_vrs(md):
    known = {v.valueReference for v in md.modelVariables}
    gaps = [vr for vr in range(min(known), max(known)) if vr not in known][:2]  # holes in the numbering
    return gaps + [vr for vr in (0, max(known) + 1, max(known) + 1000, 2**31 - 1) if vr not in known]


@pytest.mark.parametrize("accessor", ["getReal", "setReal", "getInteger", "setInteger", "getBoolean"])
def test_unknown_value_reference_is_rejected(new_controller, controller_md, accessor):
    vrs = unknown_vrs(controller_md)
    assert len(vrs) >= 4
    for vr in vrs:
        c = new_controller()
        c.initialize()
        f = getattr(c.fmu, accessor)
        with pytest.raises(FMICallException):
            f([vr], [0.0] if accessor == "setReal" else [0]) if accessor.startswith("set") else f([vr])
        assert any(str(vr) in m for m in error_messages(c)), f"{accessor}({vr}): {error_messages(c)}"


@pytest.mark.parametrize("step", [0.0, -0.01, math.nan, math.inf], ids=["0", "-0.01", "nan", "inf"])
def test_non_positive_or_non_finite_step_is_rejected(new_controller, step):
    c = new_controller()
    c.initialize()
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=step)


def test_step_from_the_wrong_communication_point_is_rejected(new_controller):
    c = new_controller()
    c.initialize()
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=H)


def test_step_past_the_stop_time_is_rejected(new_controller):
    c = new_controller()
    c.initialize(stop_time=0.05)
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.05)
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=0.05, communicationStepSize=H)


# call sequences that FMI 2.0 forbids: (id, calls before the bad one, the bad one)
def _setup(c):
    c.fmu.setupExperiment(startTime=0.0)


def _enter(c):
    c.fmu.enterInitializationMode()


def _exit(c):
    c.fmu.exitInitializationMode()


def _step(c):
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def _terminate(c):
    c.fmu.terminate()


BAD_SEQUENCES = [
    ("doStep before initialization", [_setup], _step),
    ("doStep in initialization mode", [_setup, _enter], _step),
    ("exitInitializationMode without enter", [_setup], _exit),
    ("enterInitializationMode twice", [_setup, _enter], _enter),
    ("setupExperiment in initialization mode", [_setup, _enter], _setup),
    ("setupExperiment after initialization", [_setup, _enter, _exit], _setup),
    ("enterInitializationMode after initialization", [_setup, _enter, _exit], _enter),
    ("terminate before initialization", [_setup], _terminate),
    ("doStep after terminate", [_setup, _enter, _exit, _terminate], _step),
    ("setReal on an input after terminate", [_setup, _enter, _exit, _terminate], lambda c: c.set(y_e=1.0)),
]


@pytest.mark.parametrize("before,bad", [s[1:] for s in BAD_SEQUENCES], ids=[s[0] for s in BAD_SEQUENCES])
def test_illegal_call_sequence_is_rejected(new_controller, before, bad):
    c = new_controller()
    for call in before:
        call(c)
    with pytest.raises(FMICallException) as exc:
        bad(c)
    assert exc.value.status == fmi2Error
    assert error_messages(c), "rejected without an error message"


def test_reset_after_an_illegal_call_gives_a_working_instance(new_controller):
    c = new_controller()
    _setup(c)
    with pytest.raises(FMICallException):
        _step(c)
    c.fmu.reset()
    c.initialize()
    drive(c, 0.0, 0.1)
    assert np.all(np.isfinite(c.get(*OUTPUTS)))


# ---------------------------------------------------------------------------
# v <= 0: not an error; delta_e = 0 and the estimates are held
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("v", [0.0, -1.0, -30.0])
def test_nonpositive_speed_commands_zero_and_holds_the_estimates(new_controller, v):
    c = new_controller()
    c.initialize()
    t = drive(c, 0.0, 2.0)  # adapted: the estimates have moved
    moved = c.get(*ESTIMATES)
    assert max(abs(x) for x in moved[1:]) > 0, "the estimates did not move in 2 s; the test would be vacuous"
    # a large tracking error, so that a law that kept running would act and adapt
    c.set(**dict(sensors(t), y_e=20.0, dy_e=1.5, v=v))
    assert c.get1("delta_e") == 0.0, f"v = {v}: delta_e = {c.get1('delta_e')!r} right after setting v, expected 0"
    held = c.get(*ESTIMATES)
    for i in range(50):
        c.fmu.doStep(currentCommunicationPoint=t + i * H, communicationStepSize=H)  # no error
        out = c.get(*OUTPUTS)
        assert np.all(np.isfinite(out)), f"v = {v}: non-finite outputs {dict(zip(OUTPUTS, out))}"
        assert c.get1("delta_e") == 0.0, f"v = {v}: delta_e = {c.get1('delta_e')!r} after step {i + 1}, expected 0"
        assert c.get(*ESTIMATES) == held, f"v = {v}: estimates changed in step {i + 1}"
    # speed back: the controller acts again
    c.set(v=30.0)
    c.fmu.doStep(currentCommunicationPoint=t + 50 * H, communicationStepSize=H)
    assert c.get1("delta_e") != 0.0
    assert c.get(*ESTIMATES) != held


def test_zero_speed_from_the_start_as_in_fmpys_ssp_master(new_controller):
    """fmpy's simulate_ssp sets every connected input to 0.0 for the first step."""
    c = new_controller()
    c.initialize()
    c.set(y_e=0.0, dy_e=0.0, theta=0.0, omega_z1=0.0, v=0.0)
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    assert c.get1("delta_e") == 0.0
    assert c.get1("k_hat") == K29
    assert np.all(np.isfinite(c.get(*OUTPUTS)))
