"""Static checks of the plant FMU: fmpy validation, model description, documentation."""

import math
import re
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from reference_model import INITIAL_NAMES, K_NAMES, OUTPUTS, PARAMETERS

ANGLES = {"delta_e", "alpha", "theta", "Theta", "delta_max", "alpha_0", "theta_0"}
EXPECTED_UNITS = {
    "delta_e": "rad",
    "v": "m/s",
    "alpha": "rad",
    "omega_z1": "rad/s",
    "theta": "rad",
    "y_e": "m",
    "x_e": "m",
    "dy_e": "m/s",
    "Theta": "rad",
    "delta_max": "rad",
    "v_0": "m/s",
    "alpha_0": "rad",
    "omega_z1_0": "rad/s",
    "theta_0": "rad",
    "y_e_0": "m",
    "x_e_0": "m",
}


def unit_of(var):
    if var.unit:
        return var.unit
    return var.declaredType.unit if var.declaredType is not None else None


def display_unit_of(var):
    if var.displayUnit:
        return var.displayUnit
    return var.declaredType.displayUnit if var.declaredType is not None else None


@pytest.fixture(scope="module")
def md(plant_fmu):
    return read_model_description(plant_fmu, validate=True)


@pytest.fixture(scope="module")
def variables(md):
    return {v.name: v for v in md.modelVariables}


def test_validate_fmu_reports_no_problems(plant_fmu):
    assert validate_fmu(plant_fmu) == []


def test_fmi_version_identifier_and_guid(md):
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "not a co-simulation FMU"
    assert md.coSimulation.modelIdentifier == "AuvDepthPlant"
    assert md.guid and md.guid.strip(), "empty GUID"


def test_fmu_state_capabilities(md):
    assert md.coSimulation.canGetAndSetFMUstate is True
    assert md.coSimulation.canSerializeFMUstate is True


def test_binary_for_linux64_in_zip(plant_fmu):
    with zipfile.ZipFile(plant_fmu) as zf:
        names = zf.namelist()
    assert "modelDescription.xml" in names
    assert "binaries/linux64/AuvDepthPlant.so" in names, names


def test_variable_names(variables):
    expected = set(["delta_e"] + OUTPUTS + PARAMETERS)
    missing = expected - set(variables)
    assert not missing, f"missing variables: {sorted(missing)}"


def test_causality_and_variability(variables, md):
    v = variables
    assert v["delta_e"].causality == "input"
    assert v["delta_e"].variability == "continuous"
    for name in OUTPUTS:
        assert v[name].causality == "output", name
        assert v[name].variability == "continuous", name
    for name in PARAMETERS:
        assert v[name].causality == "parameter", name
        assert v[name].variability == "fixed", name
    inputs = [x.name for x in md.modelVariables if x.causality == "input"]
    assert inputs == ["delta_e", "u_current", "w_current"]  # the water current: issue 16
    for name in ("u_current", "w_current"):
        assert (v[name].variability, v[name].unit, float(v[name].start)) == ("continuous", "m/s", 0.0), name
    outputs = sorted(x.name for x in md.modelVariables if x.causality == "output")
    assert outputs == sorted(OUTPUTS + ["delta_applied"])  # delta_applied: the fin servo's output (issue 8)
    structure_outputs = sorted(u.variable.name for u in md.outputs)
    assert structure_outputs == sorted(OUTPUTS + ["delta_applied"])


def test_every_variable_is_real_with_a_unit(md):
    no_unit = [v.name for v in md.modelVariables if v.type == "Real" and not unit_of(v)]
    assert not no_unit, f"Real variables without a unit: {no_unit}"


@pytest.mark.parametrize("name", sorted(EXPECTED_UNITS))
def test_physical_units(variables, name):
    assert unit_of(variables[name]) == EXPECTED_UNITS[name]


@pytest.mark.parametrize("name", sorted(ANGLES))
def test_angles_in_rad_displayed_in_deg(variables, md, name):
    var = variables[name]
    assert unit_of(var) == "rad"
    assert display_unit_of(var) == "deg"
    rad = [u for u in md.unitDefinitions if u.name == "rad"]
    assert rad, "unit rad is not defined in UnitDefinitions"
    deg = [d for d in rad[0].displayUnits if d.name == "deg"]
    assert deg, "display unit deg of rad is not defined"
    assert deg[0].factor == pytest.approx(180.0 / math.pi, rel=1e-12)
    assert deg[0].offset == 0.0


def test_parameter_start_values_present(variables):
    for name in PARAMETERS:
        assert variables[name].start is not None, f"{name} has no start value"
    assert float(variables["delta_max"].start) == pytest.approx(math.radians(30.0), rel=1e-15)
    assert float(variables["v_0"].start) == 30.0
    for name in INITIAL_NAMES:
        if name != "v_0":
            assert float(variables[name].start) == 0.0, name


def test_documentation_mentions_every_variable(plant_fmu, md):
    with zipfile.ZipFile(plant_fmu) as zf:
        assert "documentation/index.html" in zf.namelist()
        html = zf.read("documentation/index.html").decode("utf-8")
    missing = [v.name for v in md.modelVariables if not re.search(r"(?<![A-Za-z0-9_])" + re.escape(v.name) + r"(?![A-Za-z0-9_])", html)]
    assert not missing, f"documentation/index.html does not mention: {missing}"
    for name in K_NAMES:
        assert name in html


def test_documentation_states_the_stern_plane_limitation(plant_fmu):
    """Spec section 1: document the stern-plane (non-minimum-phase) limitation where users read it."""
    with zipfile.ZipFile(plant_fmu) as zf:
        html = zf.read("documentation/index.html").decode("utf-8").lower()
    assert "stern" in html
    assert "minimum" in html and "phase" in html, "the non-minimum-phase limitation is not explained"
