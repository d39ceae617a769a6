"""The controller's `structure` (issue 8) through fmpy: in FMI 2.0 an Integer over the items of the Enumeration
Structure (which FMI 3.0 declares; OSP libcosim drops FMI 2.0 Enumerations, issue 16), the items in its
description, read and written with fmi2Get/SetInteger, refused on set when no item, and validated cascade
parameters at initialization."""

import re

import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

import fmu_util

K39_PRIOR = 0.0126885


def errors(c):
    return [m for (status, _, m) in c.messages() if status >= fmi2Error]


def test_the_type_and_the_variable_in_the_model_description(controller_md):
    (v,) = [v for v in controller_md.modelVariables if v.name == "structure"]
    assert (v.type, v.causality, v.variability, int(v.start)) == ("Integer", "parameter", "fixed", 1)
    assert (int(v.min), int(v.max)) == (1, 2) and v.declaredType is None
    assert v.description.endswith("[an Integer here, the Enumeration Structure in FMI 3.0: 1 (pitch_cascade), 2 (depth)]")
    assert not controller_md.typeDefinitions


def test_structure_reads_and_writes_as_an_integer(new_controller):
    c = new_controller()
    vr = c.vr["structure"]
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    assert c.fmu.getInteger([vr]) == [1]
    c.fmu.setInteger([vr], [2])
    assert c.fmu.getInteger([vr]) == [2]
    c.fmu.exitInitializationMode()
    assert c.fmu.getInteger([vr]) == [2]
    # The depth law runs: its k_hat, not the cascade's.
    assert c.get1("k_hat_t") == K39_PRIOR


@pytest.mark.parametrize("bad", [0, 3, -1, 2**31 - 1])
def test_a_value_that_is_no_item_is_rejected_naming_the_variable_and_the_items(new_controller, bad):
    c = new_controller()
    with pytest.raises(FMICallException):
        c.fmu.setInteger([c.vr["structure"]], [bad])
    (msg,) = errors(c)
    assert "'structure'" in msg and str(bad) in msg, msg
    assert "1 (pitch_cascade), 2 (depth)" in msg, msg


def test_structure_is_fixed_after_initialization(new_controller):
    c = new_controller()
    c.initialize()
    with pytest.raises(FMICallException):
        c.fmu.setInteger([c.vr["structure"]], [2])
    assert "'structure'" in errors(c)[-1]
    assert c.fmu.getInteger([c.vr["structure"]]) == [1]


def test_simulate_fmu_sets_the_enumeration_from_start_values(controller_dir, controller_md):
    r = simulate_fmu(controller_dir, model_description=controller_md, stop_time=0.5,
                     start_values={"structure": 2, "y_e": 3.0}, output=["k_hat_t", "theta_c", "S"])
    assert (r["k_hat_t"] == K39_PRIOR).all() and (r["theta_c"] == 0.0).all()
    assert (r["S"] != 0.0).any()


@pytest.mark.parametrize("name, value", [("tau_f", -0.1), ("lambda_t", 0.0), ("Lambda_t", -1.0), ("epsilon_t", 0.0),
                                         ("theta_max", 0.0), ("k_p", -0.6), ("k_i", -0.05),
                                         ("scale_e_t", 0.0), ("scale_Theta", -0.2)])
def test_cascade_parameters_outside_their_range_are_refused_by_the_set(new_controller, name, value):
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, {name: value})
    assert where == "setReal", (where, exc)
    assert any(f"'{name}' = " in m for m in errors(c)), errors(c)


def test_a_zero_k39_prior_is_rejected_at_initialization(new_controller):
    """k39_prior != 0 is no range: checked at fmi2ExitInitializationMode."""
    c = new_controller()
    where, exc = fmu_util.initialize_collecting(c, {"k39_prior": 0.0})
    assert where == "fmi2ExitInitializationMode", (where, exc)
    assert any(re.search(r"(?<![A-Za-z0-9_])k39_prior = ", m) for m in errors(c)), errors(c)


@pytest.mark.parametrize("name", ["Gamma_ho_t", "Gamma_ih_t", "Gamma_k_t"])
def test_negative_cascade_gains_are_rejected_at_set(new_controller, name):
    c = new_controller()
    with pytest.raises(FMICallException):
        c.set(**{name: -1.0})
    assert f"'{name}'" in errors(c)[-1]
