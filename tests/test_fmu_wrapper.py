"""auv_fmu.Slave, the project's FMU wrapper: typed get/set by name, start values, errors that name
the FMU, the variable and the function, reset, free."""

import os
import types

import pytest
from fmpy.fmi1 import FMICallException

from auv_fmu import FmiError, MissingVariable, Slave
from auv_fmu.fmu import convert


def test_typed_get_and_set_of_real_integer_boolean(new_controller):
    c = new_controller()
    c.enter_initialization()  # (FMI 2.0 allows no get before it)
    assert c.get("hidden", "known_terms", "epsilon") == [10, False, 0.3]
    assert [type(x) for x in c.get("hidden", "known_terms", "epsilon")] == [int, bool, float]
    c.set_values({"hidden": 7, "known_terms": "true", "epsilon": "0.25"})  # strings are parsed by type
    assert c.get("hidden", "known_terms", "epsilon") == [7, True, 0.25]
    c.set(hidden=12.0)  # an integral float is an Integer
    assert c.get1("hidden") == 12
    c.exit_initialization()
    assert c.get("known_terms", "hidden") == [True, 12]


def test_start_values_are_typed_from_the_model_description(new_controller):
    c = new_controller()
    assert c.start_value("hidden") == 10 and type(c.start_value("hidden")) is int
    assert c.start_value("known_terms") is False
    assert c.start_value("lambda") == 4.0


def test_enumeration_is_set_with_set_integer():
    """FMI 2.0: an Enumeration is accessed with fmi2SetInteger/fmi2GetInteger (our FMUs have none
    yet, so the dispatch is checked on a recording stand-in for fmpy's FMU2Slave)."""
    calls = []

    class Recorder:
        def __getattr__(self, name):
            return lambda *args, **kwargs: calls.append((name, args)) or [2]

    s = Slave.__new__(Slave)
    s.label, s.name, s.time = "controller FMU X.fmu", "x", None
    s.variables = {"structure": types.SimpleNamespace(name="structure", type="Enumeration", valueReference=77)}
    s.vr = {"structure": 77}
    s.fmu = Recorder()
    s.set_values({"structure": "2"})
    assert calls == [("setInteger", ([77], [2]))]
    assert s.get("structure") == [2] and calls[-1] == ("getInteger", ([77],))
    with pytest.raises(Exception, match="not an integer"):
        s.set_values({"structure": 1.5})


def test_convert_refuses_what_is_not_of_the_type():
    real = types.SimpleNamespace(name="x", type="Real")
    flag = types.SimpleNamespace(name="b", type="Boolean")
    assert convert(real, "1e-3") == 0.001
    assert convert(flag, "Off") is False and convert(flag, 1) is True
    for var, bad in ((real, "abc"), (flag, "maybe"), (types.SimpleNamespace(name="n", type="Integer"), "1.5")):
        with pytest.raises(ValueError):
            convert(var, bad)


def test_missing_variable_names_the_fmu_and_the_variable(new_controller):
    c = new_controller()
    with pytest.raises(MissingVariable, match=r"^controller FMU NnDepthController has no variable 'nope'$"):
        c.get("nope")
    with pytest.raises(MissingVariable, match="'nope'"):
        c.set(nope=1.0)


def test_failed_call_raises_fmi_error_with_function_and_fmu_message(new_controller):
    c = new_controller()
    with pytest.raises(FmiError) as exc:
        c.initialize({"k_hat_start": 1.0})  # outside [k_min, k_max]: a rule across parameters
    e = exc.value
    assert isinstance(e, FMICallException) and e.status == 3 and e.function == "fmi2ExitInitializationMode"
    text = str(e)
    assert "\n" not in text
    assert text.startswith("controller FMU NnDepthController: fmi2ExitInitializationMode returned error at t = 0 s: ")
    assert "k_hat_start" in text  # the FMU's own message


def test_reset_gives_a_working_instance_again(new_controller):
    c = new_controller()
    with pytest.raises(FmiError):
        c.initialize({"k_hat_start": 1.0})  # outside [k_min, k_max]: a rule across parameters
    c.reset()
    c.initialize()
    c.set(y_e=0.0, dy_e=0.0, theta=0.0, omega_z1=0.0, v=30.0)
    c.step(0.0, 0.01)
    assert c.time == 0.01
    assert c.get1("y_ref") > 0.0  # the prefilter moves towards the 50 m command


def test_a_step_error_names_the_time(new_plant):
    p = new_plant()
    p.initialize()
    with pytest.raises(FmiError, match=r"fmi2DoStep returned error at t = 1 s"):
        p.step(1.0, 0.01)  # the instance is at t = 0


def test_opened_from_an_fmu_file_it_removes_its_copy_at_free(plant_fmu):
    s = Slave(plant_fmu, role="plant")
    assert s.label == "plant FMU AuvDepthPlant.fmu"
    unzipped = s.unzipdir
    assert os.path.isdir(unzipped)
    s.initialize()
    s.close()
    s.free()  # again: nothing happens
    assert not os.path.exists(unzipped)


def test_not_found_is_a_clear_error(tmp_path):
    with pytest.raises(Exception, match="plant FMU .*missing.fmu not found"):
        Slave(tmp_path / "missing.fmu", role="plant")
