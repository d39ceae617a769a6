"""Static checks of the controller FMU: fmpy validation, model description, documentation."""

import math
import re
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

INPUTS = ["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"]
OUTPUTS = ["delta_e", "S", "e", "y_ref", "dy_ref", "ddy_ref", "Y_hat", "u_c", "k_hat", "norm_W_ih", "norm_W_ho",
           "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4"]
# The pitch cascade (issue 8): its outputs and Real parameters, and the Enumeration `structure`.
OUTPUTS += ["theta_c", "theta_d", "dtheta_d", "ddtheta_d", "z", "e_t", "S_t", "Y_hat_t", "u_c_t", "k_hat_t"]
CASCADE_PARAMETERS = ["k_p", "k_i", "theta_max", "tau_f", "lambda_t", "Lambda_t", "epsilon_t", "Gamma_ho_t",
                      "Gamma_ih_t", "Gamma_k_t", "k39_prior", "scale_e_t", "scale_de_t", "scale_Theta",
                      "scale_ddtheta_d"]
SCALES = ["scale_e", "scale_de", "scale_theta", "scale_omega_z1", "scale_v", "scale_dy_ref", "scale_ddy_ref"]
REAL_PARAMETERS = ["Gamma_ho", "Gamma_ih", "Gamma_k", "Gamma_w", "lambda", "Lambda", "epsilon", "tau_ref", "delta_max",
                   "k_hat_start", "k_min", "k_max"] + SCALES + ["sigma"]
REAL_PARAMETERS += CASCADE_PARAMETERS
# The cascade's measurement estimator (issue 16): its gains, its switch and its estimates.
ESTIMATOR_PARAMETERS = ["l_y_e", "l_theta", "l_omega_z1", "l_d", "l_v", "l_alpha", "a_delta", "w_delta"]
REAL_PARAMETERS += ESTIMATOR_PARAMETERS
OUTPUTS += ["y_e_hat", "theta_hat", "omega_z1_hat", "d_hat", "v_hat", "alpha_hat"]
PARAMETERS = REAL_PARAMETERS + ["hidden", "known_terms", "structure", "estimator"]

EXPECTED_UNITS = {
    "y_e": "m", "dy_e": "m/s", "theta": "rad", "omega_z1": "rad/s", "v": "m/s", "y_cmd": "m",
    "delta_e": "rad", "S": "m/s", "e": "m", "y_ref": "m", "dy_ref": "m/s", "ddy_ref": "m/s2",
    "tau_ref": "s", "delta_max": "rad", "epsilon": "m/s", "lambda": "1/s",
    "scale_e": "m", "scale_de": "m/s", "scale_theta": "rad", "scale_omega_z1": "rad/s", "scale_v": "m/s",
    "scale_dy_ref": "m/s", "scale_ddy_ref": "m/s2",
}
ANGLES = {"theta", "delta_e", "delta_max", "scale_theta"}  # rad, displayed in deg
ANGULAR_RATES = {"omega_z1", "scale_omega_z1"}  # rad/s, displayed in deg/s
ANGLES |= {"theta_max", "scale_e_t", "scale_Theta", "theta_c", "theta_d", "e_t"}  # the cascade's
ANGULAR_RATES |= {"epsilon_t", "scale_de_t", "dtheta_d", "S_t"}
ANGLES |= {"theta_hat", "alpha_hat"}  # the estimator's
ANGULAR_RATES |= {"omega_z1_hat"}
DEFAULTS = {"Gamma_ho": 5.0, "Gamma_ih": 0.2, "Gamma_k": 0.05, "Gamma_w": 0.01, "lambda": 4.0, "Lambda": 1.0,
            "epsilon": 0.3, "tau_ref": 5.0, "delta_max": math.radians(30.0), "y_cmd": 50.0, "sigma": 0.0}


def unit_of(var):
    if var.unit:
        return var.unit
    return var.declaredType.unit if var.declaredType is not None else None


def display_unit_of(var):
    if var.displayUnit:
        return var.displayUnit
    return var.declaredType.displayUnit if var.declaredType is not None else None


def mentions(text, name):
    return re.search(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])", text) is not None


@pytest.fixture(scope="module")
def md(controller_fmu):
    return read_model_description(controller_fmu, validate=True)


@pytest.fixture(scope="module")
def variables(md):
    return {v.name: v for v in md.modelVariables}


@pytest.fixture(scope="module")
def html(controller_fmu):
    with zipfile.ZipFile(controller_fmu) as zf:
        assert "documentation/index.html" in zf.namelist()
        return zf.read("documentation/index.html").decode("utf-8")


def test_validate_fmu_reports_no_problems(controller_fmu):
    assert validate_fmu(controller_fmu) == []


def test_fmi_version_identifier_and_guid(md):
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "not a co-simulation FMU"
    assert md.modelExchange is None
    assert md.coSimulation.modelIdentifier == "NnDepthController"
    assert md.guid and md.guid.strip(), "empty GUID"


def test_fmu_state_capabilities(md):
    assert md.coSimulation.canGetAndSetFMUstate is True
    assert md.coSimulation.canSerializeFMUstate is True


def test_binary_for_linux64_in_zip(controller_fmu):
    with zipfile.ZipFile(controller_fmu) as zf:
        names = zf.namelist()
    assert "modelDescription.xml" in names
    assert "binaries/linux64/NnDepthController.so" in names, names


def test_variable_names(md):
    names = [v.name for v in md.modelVariables]
    assert len(names) == len(set(names)), "duplicate variable names"
    assert sorted(names) == sorted(INPUTS + OUTPUTS + PARAMETERS)


def test_causality_variability_and_types(variables, md):
    v = variables
    for name in INPUTS:
        assert (v[name].causality, v[name].variability, v[name].type) == ("input", "continuous", "Real"), name
    for name in OUTPUTS:
        assert (v[name].causality, v[name].variability, v[name].type) == ("output", "continuous", "Real"), name
    for name in PARAMETERS:
        assert (v[name].causality, v[name].variability) == ("parameter", "fixed"), name
    for name in REAL_PARAMETERS:
        assert v[name].type == "Real", name
    assert v["hidden"].type == "Integer"
    assert v["known_terms"].type == "Boolean"
    assert v["estimator"].type == "Boolean"
    assert [x.name for x in md.modelVariables if x.causality == "input"] == INPUTS


def test_start_values(variables):
    for name in INPUTS + PARAMETERS:
        assert variables[name].start is not None, f"{name} has no start value"
    for name in OUTPUTS:
        assert variables[name].start is None, f"output {name} (initial=calculated) has a start value"
    for name, value in DEFAULTS.items():
        assert float(variables[name].start) == pytest.approx(value, rel=1e-15), name
    assert int(variables["hidden"].start) == 10
    assert variables["known_terms"].start in ("false", False)
    k_min, k_max, k0 = (float(variables[n].start) for n in ("k_min", "k_max", "k_hat_start"))
    assert k_min < k_max and k_min * k_max > 0, "the default k range must not contain 0"
    assert k_min <= k0 <= k_max
    for name in SCALES:
        assert float(variables[name].start) > 0, name


@pytest.mark.parametrize("name", ["Gamma_ho", "Gamma_ih", "Gamma_k", "Gamma_w", "sigma"])
def test_adaptation_gains_declare_min_0(variables, name):
    assert variables[name].min is not None and float(variables[name].min) == 0.0


def test_every_real_variable_has_a_unit(md):
    no_unit = [v.name for v in md.modelVariables if v.type == "Real" and not unit_of(v)]
    assert not no_unit, f"Real variables without a unit: {no_unit}"
    defined = {u.name for u in md.unitDefinitions}
    undefined = sorted({unit_of(v) for v in md.modelVariables if v.type == "Real"} - defined)
    assert not undefined, f"units used but not in UnitDefinitions: {undefined}"


@pytest.mark.parametrize("name", sorted(EXPECTED_UNITS))
def test_physical_units(variables, name):
    assert unit_of(variables[name]) == EXPECTED_UNITS[name]


@pytest.mark.parametrize("name", sorted(ANGLES | ANGULAR_RATES))
def test_angles_in_rad_displayed_in_deg(variables, md, name):
    var = variables[name]
    unit, display = ("rad", "deg") if name in ANGLES else ("rad/s", "deg/s")
    assert unit_of(var) == unit
    assert display_unit_of(var) == display
    u = [x for x in md.unitDefinitions if x.name == unit]
    assert u, f"unit {unit} is not defined in UnitDefinitions"
    assert u[0].baseUnit is not None and u[0].baseUnit.rad == 1
    d = [x for x in u[0].displayUnits if x.name == display]
    assert d, f"display unit {display} of {unit} is not defined"
    assert d[0].factor == pytest.approx(180.0 / math.pi, rel=1e-12)
    assert d[0].offset == 0.0


def test_no_other_real_is_an_undeclared_angle(md):
    """Every Real in rad or rad/s is one of the angle variables above (so none lacks its display unit check)."""
    angular = {v.name for v in md.modelVariables if v.type == "Real" and unit_of(v) in ("rad", "rad/s")}
    assert angular == ANGLES | ANGULAR_RATES


def test_model_structure_outputs(md):
    listed = [u.variable.name for u in md.outputs]
    assert sorted(listed) == sorted(OUTPUTS), "ModelStructure/Outputs must list exactly the outputs"
    initial = {u.variable.name for u in md.initialUnknowns}
    assert set(OUTPUTS) <= initial, f"outputs missing from InitialUnknowns: {sorted(set(OUTPUTS) - initial)}"


def test_delta_e_depends_directly_on_all_six_inputs(md):
    """Direct feedthrough: a master must set the inputs before reading delta_e."""
    (u,) = [u for u in md.outputs if u.variable.name == "delta_e"]
    assert u.dependencies is not None, "no dependencies attribute (it would mean: depends on everything)"
    assert sorted(d.name for d in u.dependencies) == sorted(INPUTS)
    if u.dependenciesKind is not None:
        assert len(u.dependenciesKind) == len(u.dependencies)


def test_declared_dependencies_are_inputs(md):
    """FMI 2.0 CS: output dependencies may only name inputs (and states, of which there are none)."""
    for u in md.outputs:
        for d in u.dependencies or []:
            assert d.causality == "input", f"{u.variable.name} depends on {d.name} ({d.causality})"


def test_default_experiment(md):
    de = md.defaultExperiment
    assert de is not None
    assert float(de.startTime) == 0.0 and float(de.stopTime) == 60.0
    assert float(de.stepSize) == pytest.approx(0.01)


def test_documentation_mentions_every_variable(html, md):
    missing = [v.name for v in md.modelVariables if not mentions(html, v.name)]
    assert not missing, f"documentation/index.html does not mention: {missing}"


# The errata of the paper the spec corrects, each as it has to appear in the documentation.
ERRATA = {
    "sign of the tracking error": r"e = y_e - y_em",
    "sliding surface with lambda": r"S = de/dt \+ lambda e",
    "Lambda of (6) is a separate gain": r"Lambda of \(6\)",
    "S_Delta multiplies the whole bracket of (16)": r"\(16\)[^<]*S_Delta",
    "delta_e in (18), the clamped value": r"\(18\)[^<]*delta_e[^<]*clamped",
    "Gamma_w of (19) and its default": r"\(19\)[^<]*Gamma_w[^<]*0\.01",
    "projection of k_hat to a range of known sign": r"k_hat is projected",
    "Theta from dy_e/v, alpha not measured": r"alpha is not measured[^<]*Theta = asin\(dy_e ?/ ?v\)",
    "8 NN inputs: 7 scaled signals and the bias": r"8 NN inputs[^<]*bias",
    "reference prefilter": r"prefilter[^<]*tau_ref",
}


def test_documentation_lists_the_errata(html):
    m = re.search(r"<h2>[^<]*[Ee]rrat[^<]*</h2>(.*?)(?=<h2>|\Z)", html, re.S)
    assert m, "documentation/index.html has no errata section (<h2>...Errata...</h2>)"
    section = re.sub(r"\s+", " ", m.group(1))
    missing = [what for what, pattern in ERRATA.items() if not re.search(pattern, section)]
    assert not missing, f"the errata section does not state: {missing}"


def test_documentation_states_the_stern_plane_limitation(html):
    text = re.sub(r"\s+", " ", html).lower()
    assert "stern" in text and "minimum phase" in text.replace("-", " ")
