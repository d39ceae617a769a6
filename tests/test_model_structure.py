"""ModelStructure of both FMUs as an importer reads it (fmpy, and the raw XML): every Outputs and
InitialUnknowns entry lists its dependencies (an absent list means "all knowns", FMI 2.0 section
2.2.8), in ascending index order with a kind per entry; the plant's initial unknowns depend on its
initial-condition parameters, never on the input delta_e, so a master sees no algebraic loop at
initialization with the controller's feedthrough. (That the lists are what the models really read is
checked by perturbation in fmu-*/tests/model_structure.rs.)"""

import zipfile

import pytest
from fmpy import read_model_description
from lxml import etree

from conftest import FMU_DIR

FMUS = ["AuvDepthPlant", "NnDepthController"]


def raw_structure(model):
    with zipfile.ZipFile(FMU_DIR / f"{model}.fmu") as z:
        root = etree.fromstring(z.read("modelDescription.xml"))
    return root


@pytest.mark.parametrize("model", FMUS)
def test_every_unknown_lists_sorted_dependencies_with_kinds(model):
    root = raw_structure(model)
    variables = root.find("ModelVariables").findall("ScalarVariable")
    for section in ("Outputs", "InitialUnknowns"):
        unknowns = root.find("ModelStructure").find(section).findall("Unknown")
        assert unknowns, f"{model}: no {section}"
        for u in unknowns:
            name = variables[int(u.get("index")) - 1].get("name")
            assert u.get("dependencies") is not None, f"{model} {section}: {name} has no dependencies attribute"
            deps = [int(i) for i in u.get("dependencies").split()]
            kinds = u.get("dependenciesKind").split()
            assert deps == sorted(set(deps)), f"{model} {section}: {name}: indices not ascending"
            assert kinds == ["dependent"] * len(deps), f"{model} {section}: {name}: {kinds}"
            for i in deps:
                known = variables[i - 1]
                if section == "Outputs":
                    assert known.get("causality") == "input", f"{model}: output {name} depends on {known.get('name')}"
                else:
                    assert known.get("causality") in ("input", "parameter"), (model, name, known.get("name"))


def test_plant_initial_unknowns_depend_on_initial_conditions_not_on_delta_e():
    md = read_model_description(str(FMU_DIR / "AuvDepthPlant.fmu"))
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.initialUnknowns}
    assert deps["y_e"] == ["y_e_0"]
    # The depth rate is over ground: the downwelling w_current adds to it at once.
    assert deps["dy_e"] == ["alpha_0", "theta_0", "v_0", "w_current"]
    assert deps["Theta"] == ["alpha_0", "theta_0"]
    # Only the applied deflection passes the input through (with the fin servo off): the sensors the
    # controller reads do not depend on delta_e at initialization.
    assert deps["delta_applied"] == ["delta_e", "delta_max", "tau_delta"]
    outputs = {u.variable.name for u in md.outputs}
    assert all("delta_e" not in d for name, d in deps.items() if name in outputs and name != "delta_applied")
    # The state derivatives (Model Exchange) do see the plane: d alpha/dt and d omega_z1/dt through
    # k29 and k39 (and the servo's rate through its command).
    assert "delta_e" in deps["der(alpha)"] and "delta_e" in deps["der(omega_z1)"]
    assert "delta_e" in deps["der(servo_position)"] and "delta_e" not in deps["der(y_e)"]
    feedthrough = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs if u.dependencies}
    assert feedthrough == {"delta_applied": ["delta_e"], "dy_e": ["w_current"]}, \
        "only delta_applied passes delta_e through, only dy_e the current"
    assert "w_current" in deps["der(y_e)"] and "u_current" in deps["der(x_e)"]
    assert not any(c in deps[n] for c in ("u_current", "w_current") for n in ("der(v)", "der(alpha)", "der(omega_z1)"))


def test_controller_feedthrough_is_declared():
    md = read_model_description(str(FMU_DIR / "NnDepthController.fmu"))
    outputs = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    assert outputs["delta_e"] == {"y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"}
    assert outputs["k_hat"] == set()
    initial = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    assert {"y_e", "k_hat_start", "delta_max"} <= initial["delta_e"]
