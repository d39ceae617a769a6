"""Package the closed depth loop (AuvDepthPlant + NnDepthController) as
  * an SSP 1.0 archive (SystemStructure.ssd + resources/*.fmu + a parameter set),
  * an OSP system structure (OspSystemStructure.xml beside copies of the two FMUs), for the
    Open Simulation Platform's libcosim (cosim CLI, libcosimpy), and
  * an FMI 2.0 co-simulation container FMU built with fmpy.container_fmu.

Usage:
    .venv/bin/python scripts/build_system.py [--fmu-dir target/fmu] [--out-dir target/fmu]
                                             [--fmi 2|3|both] [--fmi3-dir <fmu-dir>/fmi3]

writes <out-dir>/AuvDepthLoop.ssp, <out-dir>/AuvDepthLoop-osp/OspSystemStructure.xml (with
AuvDepthPlant.fmu and NnDepthController.fmu copied beside it, so the folder can be moved or
zipped whole) and <out-dir>/AuvDepthLoop.fmu, and prints what fmpy's validators say
(fmpy.ssp.ssd.read_ssd(validate=True), fmpy.validation.validate_fmu).

With --fmi 3 or both (the default) it also writes <out-dir>/AuvDepthLoop-fmi3.ssp: the same system
(SSD, parameter set, connectors) referencing the FMI 3.0 FMUs of --fmi3-dir (target/fmu/fmi3, from
`cargo run -p packaging`). SSP 1.0 is independent of the FMI version: the component type is the
same MIME type, an FMI 3.0 Float64 connector is an ssc:Real, an Int32 parameter an ssv:Integer.
The OSP folder and the container FMU stay FMI 2.0 (fmpy.container_fmu writes FMI 2.0 containers);
--fmi 3 writes only the FMI 3.0 SSP file.

Notes on fmpy (0.3.32) that shape what is written here:

* fmpy.ssp.simulation.simulate_ssp is a Jacobi master: every connector starts at 0.0, every
  component steps with the values of the previous step, and it sets (each step) exactly the
  connectors declared as inputs. Every declared input connector must be connected (fmpy's
  get_connections does not tolerate an unconnected one), so the controller's y_cmd is NOT a
  connector: its FMU start value (50 m) is used. The controller sees v = 0 on the first
  step; it then commands delta_e = 0 and holds its estimates.
* simulate_ssp applies no ParameterBindings of the SSD by itself, only its parameter_set
  argument, with names "<component>.<variable>". The SSD's system-level ParameterBinding
  (resources/AuvDepthLoop.ssv) uses exactly those names (the SSP rule for system-level
  bindings), so `read_ssd(ssp).system.parameterBindings[0].parameterValues[0]` can be passed
  as simulate_ssp(parameter_set=...). Only Real and Integer parameters are listed:
  fmpy's set_value turns any Boolean literal, also "false", into True.
* fmpy.container_fmu writes the type of a connection from the first start variable; for an
  FMI 2 component that is "Real", which the container's configuration reader does not know.
  The connections are therefore built from copies of the component variables with
  type "Float64" (same value references).
* The container runtime numbers its variables: value reference 0 is the time, value reference
  i >= 1 is the i-th entry of variableMappings. So the model description lists `time` first
  and then the mapped variables in the same order as the mapping (create_container_fmu
  renumbers the value references to the list positions).
* The container is NOT Jacobi: at every internal step (FIXED_STEP; a communication step must
  be a multiple of it) its runtime first copies the connections in the order they are listed
  (output get, input set), then steps the components. The five sensor connections come first
  and delta_e last, and the controller's delta_e depends directly on its inputs, so the
  delta_e given to the plant is the controller's response to the current sensors: a
  Gauss-Seidel step (plant outputs -> controller -> plant input). Its results equal a
  Gauss-Seidel master's (auv_fmu.master.closed_loop, master="gauss-seidel"), not a Jacobi master's
  (tests/test_container_coupling.py).
* The OSP system structure (OSP-IS, namespace OSP_NS, format version 0.1) runs in libcosim's
  fixedStep algorithm, which is a Jacobi master: all simulators step, then every connection
  is copied. Its InitialValues are the case study's values (the FMUs' start values, also
  Booleans, which libcosim sets correctly) and the depth command y_cmd = 50 m.
"""

import argparse
import os
import shutil
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

PLANT_ID = "AuvDepthPlant"
CONTROLLER_ID = "NnDepthController"
SYSTEM_NAME = "AuvDepthLoop"
PLANT = "plant"  # component names in the SSD and the container
CONTROLLER = "controller"

START_TIME = 0.0
STOP_TIME = 60.0
FIXED_STEP = 0.01  # container's internal step and the SSP's recommended master step
Y_CMD_START = 50.0

# plant output -> controller input (same names on both sides)
SENSORS = ["y_e", "dy_e", "theta", "omega_z1", "v"]
# further connectors, recorded by simulate_ssp (unconnected outputs are allowed)
PLANT_EXTRA_OUTPUTS = ["alpha", "x_e", "Theta"]
CONTROLLER_EXTRA_OUTPUTS = ["e", "y_ref", "theta_c", "theta_d", "S_t", "k_hat_t", "S", "k_hat", "norm_W_ih", "norm_W_ho"]

# The case study's key parameters, of the default pitch cascade and of the paper's depth law;
# their values are the FMUs' defaults (read from the model descriptions), written explicitly
# into the SSP's parameter set.
CASE_STUDY_PARAMETERS = {
    PLANT: ["v_0", "y_e_0", "theta_0", "delta_max", "k29", "k39"],
    CONTROLLER: ["Gamma_ho", "Gamma_ih", "Gamma_k", "Gamma_w", "lambda", "epsilon", "hidden",
                 "tau_ref", "delta_max", "k_hat_start", "k_min", "k_max", "k_p", "k_i", "theta_max", "tau_f",
                 "lambda_t", "Lambda_t", "epsilon_t", "Gamma_ho_t", "Gamma_ih_t", "Gamma_k_t", "k39_prior"],
}

# Container variables: (container name, component, component variable)
CONTAINER_INPUTS = [("y_cmd", CONTROLLER, "y_cmd")]
CONTAINER_OUTPUTS = [
    ("y_e", PLANT, "y_e"),
    ("dy_e", PLANT, "dy_e"),
    ("theta", PLANT, "theta"),
    ("omega_z1", PLANT, "omega_z1"),
    ("v", PLANT, "v"),
    ("alpha", PLANT, "alpha"),
    ("x_e", PLANT, "x_e"),
    ("delta_e", CONTROLLER, "delta_e"),
    ("y_ref", CONTROLLER, "y_ref"),
    ("e", CONTROLLER, "e"),
    ("theta_d", CONTROLLER, "theta_d"),
    ("k_hat_t", CONTROLLER, "k_hat_t"),
]
# Container outputs that depend directly on the container input y_cmd (the controller's
# outputs with a declared dependency on its y_cmd); the plant's outputs change only by a step.
CONTAINER_FEEDTHROUGH = {"delta_e", "y_ref", "e", "theta_d"}

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSV_RESOURCE = f"resources/{SYSTEM_NAME}.ssv"


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


def _md(fmu):
    from fmpy import read_model_description

    return read_model_description(str(fmu), validate=True)


def _variables(md):
    return {v.name: v for v in md.modelVariables}


def _check_identifier(md, expected, path, fmi_version="2.0"):
    if md.fmiVersion != fmi_version or md.coSimulation is None:
        raise SystemExit(f"{path}: expected an FMI {fmi_version} co-simulation FMU, found FMI {md.fmiVersion}")
    if md.coSimulation.modelIdentifier != expected:
        raise SystemExit(f"{path}: modelIdentifier is {md.coSimulation.modelIdentifier}, expected {expected}")


def _unit_of(var):
    if var.unit:
        return var.unit
    return var.declaredType.unit if var.declaredType is not None else None


def _units_used(mds, names_by_md):
    """The unit definitions (name -> fmpy Unit) of the variables listed, in first-use order."""
    units = {}
    for md, names in zip(mds, names_by_md):
        defs = {u.name: u for u in md.unitDefinitions}
        variables = _variables(md)
        for n in names:
            u = _unit_of(variables[n])
            if u and u not in units:
                if u not in defs:
                    raise SystemExit(f"unit {u} of {n} is not defined in {md.modelName}")
                units[u] = defs[u]
    return units


def _is_real(var):
    """An FMI 2.0 Real or an FMI 3.0 Float64 (both an ssc:Real in SSP 1.0)."""
    return var.type in ("Real", "Float64")


def _is_integer(var):
    """An FMI 2.0 Integer or an FMI 3.0 Int32 (an ssv:Integer)."""
    return var.type in ("Integer", "Int32")


def _float_literal(value):
    return repr(float(value))


def _check_connection_types(plant_vars, ctrl_vars):
    """Each connection joins an output to an input of the same type and unit."""
    pairs = [(plant_vars[n], ctrl_vars[n]) for n in SENSORS] + [(ctrl_vars["delta_e"], plant_vars["delta_e"])]
    for src, dst in pairs:
        if src.causality != "output" or dst.causality != "input":
            raise SystemExit(f"connection {src.name} -> {dst.name}: {src.causality} -> {dst.causality}")
        if not (_is_real(src) and _is_real(dst)):
            raise SystemExit(f"connection {src.name} -> {dst.name}: types {src.type} -> {dst.type}")
        if _unit_of(src) != _unit_of(dst):
            raise SystemExit(f"connection {src.name} -> {dst.name}: units {_unit_of(src)} -> {_unit_of(dst)}")


# ---------------------------------------------------------------------------
# SSP
# ---------------------------------------------------------------------------


def _connector_xml(var, kind, indent):
    unit = _unit_of(var)
    typ = f"<ssc:Real unit={quoteattr(unit)}/>" if unit else "<ssc:Real/>"
    return f'{indent}<ssd:Connector name={quoteattr(var.name)} kind="{kind}">{typ}</ssd:Connector>'


def _unit_xml(unit, indent):
    b = unit.baseUnit
    attrs = []
    if b is not None:
        for a in ("kg", "m", "s", "A", "K", "mol", "cd", "rad"):
            if getattr(b, a):
                attrs.append(f'{a}="{getattr(b, a)}"')
        if b.factor != 1.0:
            attrs.append(f'factor="{_float_literal(b.factor)}"')
        if b.offset != 0.0:
            attrs.append(f'offset="{_float_literal(b.offset)}"')
    return f'{indent}<ssc:Unit name={quoteattr(unit.name)}><ssc:BaseUnit {" ".join(attrs)}/></ssc:Unit>'


def case_study_parameters(plant_md, ctrl_md):
    """[(qualified name, type, value literal, unit)] of the case study's key parameters,
    valued with the FMUs' start values."""
    out = []
    for comp, md in ((PLANT, plant_md), (CONTROLLER, ctrl_md)):
        variables = _variables(md)
        for name in CASE_STUDY_PARAMETERS[comp]:
            v = variables[name]
            if v.causality != "parameter" or v.start is None:
                raise SystemExit(f"{comp}.{name} is not a parameter with a start value")
            if _is_real(v):
                out.append((f"{comp}.{name}", "Real", _float_literal(v.start), _unit_of(v)))
            elif _is_integer(v):
                out.append((f"{comp}.{name}", "Integer", str(int(v.start)), None))
            else:  # fmpy's simulate_ssp would turn a Boolean literal into True
                raise SystemExit(f"{comp}.{name}: {v.type} parameters are not written (fmpy sets Booleans wrongly)")
    return out


def ssv_xml(parameters, units):
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" xmlns:ssc="{SSC_NS}" version="1.0" name="CaseStudy">',
        "  <ssv:Parameters>",
    ]
    for name, typ, value, unit in parameters:
        u = f" unit={quoteattr(unit)}" if unit else ""
        lines.append(f'    <ssv:Parameter name={quoteattr(name)}><ssv:{typ} value="{value}"{u}/></ssv:Parameter>')
    lines.append("  </ssv:Parameters>")
    used = [units[u] for u in dict.fromkeys(p[3] for p in parameters if p[3])]
    if used:
        lines.append("  <ssv:Units>")
        lines += [_unit_xml(u, "    ") for u in used]
        lines.append("  </ssv:Units>")
    lines.append("</ssv:ParameterSet>")
    return "\n".join(lines) + "\n"


def ssd_xml(plant_md, ctrl_md):
    pv, cv = _variables(plant_md), _variables(ctrl_md)
    _check_connection_types(pv, cv)
    plant_conn = [("delta_e", "input")] + [(n, "output") for n in SENSORS + PLANT_EXTRA_OUTPUTS]
    ctrl_conn = [(n, "input") for n in SENSORS] + [(n, "output") for n in ["delta_e"] + CONTROLLER_EXTRA_OUTPUTS]
    for comp, variables, conns in ((PLANT, pv, plant_conn), (CONTROLLER, cv, ctrl_conn)):
        for n, kind in conns:
            if variables[n].causality != kind:
                raise SystemExit(f"{comp}.{n} is {variables[n].causality}, the connector says {kind}")
    units = _units_used([plant_md, ctrl_md], [[n for n, _ in plant_conn], [n for n, _ in ctrl_conn]])
    params = case_study_parameters(plant_md, ctrl_md)
    param_units = _units_used(
        [plant_md, ctrl_md],
        [[p[0].split(".", 1)[1] for p in params if p[0].startswith(PLANT + ".")],
         [p[0].split(".", 1)[1] for p in params if p[0].startswith(CONTROLLER + ".")]],
    )
    all_units = dict(units, **param_units)

    L = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" version="1.0" '
        f'name="{SYSTEM_NAME}" generationTool="scripts/build_system.py">',
        f'  <ssd:System name="{SYSTEM_NAME}" description="AUV depth control loop: NN adaptive controller '
        f'(NnDepthController) closing the loop around the AUV depth-plane model (AuvDepthPlant); '
        f'depth command y_cmd = the controller start value (50 m)">',
        "    <ssd:ParameterBindings>",
        f'      <ssd:ParameterBinding source="{SSV_RESOURCE}" '
        f'description="The case study of section 5: the FMUs\' default values, listed explicitly"/>',
        "    </ssd:ParameterBindings>",
        "    <ssd:Elements>",
    ]
    for comp, fmu_id, variables, conns, desc in (
        (PLANT, PLANT_ID, pv, plant_conn, "AUV longitudinal dynamics, eq. (1)"),
        (CONTROLLER, CONTROLLER_ID, cv, ctrl_conn, "NN adaptive depth controller, eqs. (13)-(19)"),
    ):
        L.append(f'      <ssd:Component name="{comp}" type="application/x-fmu-sharedlibrary" '
                 f'source="resources/{fmu_id}.fmu" description={quoteattr(desc)}>')
        L.append("        <ssd:Connectors>")
        L += [_connector_xml(variables[n], kind, "          ") for n, kind in conns]
        L.append("        </ssd:Connectors>")
        L.append("      </ssd:Component>")
    L.append("    </ssd:Elements>")
    L.append("    <ssd:Connections>")
    for n in SENSORS:
        L.append(f'      <ssd:Connection startElement="{PLANT}" startConnector="{n}" '
                 f'endElement="{CONTROLLER}" endConnector="{n}"/>')
    L.append(f'      <ssd:Connection startElement="{CONTROLLER}" startConnector="delta_e" '
             f'endElement="{PLANT}" endConnector="delta_e"/>')
    L.append("    </ssd:Connections>")
    L.append("  </ssd:System>")
    L.append("  <ssd:Units>")
    L += [_unit_xml(u, "    ") for u in all_units.values()]
    L.append("  </ssd:Units>")
    L.append(f'  <ssd:DefaultExperiment startTime="{START_TIME}" stopTime="{STOP_TIME}"/>')
    L.append("</ssd:SystemStructureDescription>")
    return "\n".join(L) + "\n", ssv_xml(params, all_units)


def build_ssp(plant_fmu, controller_fmu, out_path, fmi_version="2.0"):
    """Write the SSP archive of the two FMUs (both of FMI `fmi_version`, "2.0" or "3.0");
    validate it with fmpy's reader (SSD and SSV schemas). Returns the parsed fmpy
    SystemStructureDescription."""
    from fmpy.ssp.ssd import read_ssd

    plant_fmu, controller_fmu, out_path = Path(plant_fmu), Path(controller_fmu), Path(out_path)
    plant_md, ctrl_md = _md(plant_fmu), _md(controller_fmu)
    _check_identifier(plant_md, PLANT_ID, plant_fmu, fmi_version)
    _check_identifier(ctrl_md, CONTROLLER_ID, controller_fmu, fmi_version)
    ssd, ssv = ssd_xml(plant_md, ctrl_md)

    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(out_path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        zf.writestr(SSV_RESOURCE, ssv)
        # FMUs are zip files already: store them uncompressed
        zf.write(plant_fmu, f"resources/{PLANT_ID}.fmu", compress_type=zipfile.ZIP_STORED)
        zf.write(controller_fmu, f"resources/{CONTROLLER_ID}.fmu", compress_type=zipfile.ZIP_STORED)
    try:
        parsed = read_ssd(str(tmp), validate=True)  # raises with the schema errors
    except Exception:
        tmp.unlink()
        raise
    os.replace(tmp, out_path)
    return parsed


# ---------------------------------------------------------------------------
# Container FMU
# ---------------------------------------------------------------------------


def container_model_description(plant_md, ctrl_md):
    """The container's FMI 2.0 model description and its variable mappings
    [(container variable, component name, component variable)] in value-reference order."""
    from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

    comp_vars = {PLANT: _variables(plant_md), CONTROLLER: _variables(ctrl_md)}

    def copy_of(comp, name, new_name, causality):
        src = comp_vars[comp][name]
        return ModelVariable(
            name=new_name,
            type="Real",
            causality=causality,
            variability="continuous",
            description=f"{comp}.{name}: {src.description}" if src.description else f"{comp}.{name}",
            unit=_unit_of(src),
            displayUnit=src.displayUnit,
        )

    time = ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                         description="Simulation time")
    mapped = []
    for new_name, comp, name in CONTAINER_INPUTS:
        v = copy_of(comp, name, new_name, "input")
        v.start = _float_literal(Y_CMD_START) if new_name == "y_cmd" else comp_vars[comp][name].start
        mapped.append((v, comp, comp_vars[comp][name]))
    for new_name, comp, name in CONTAINER_OUTPUTS:
        v = copy_of(comp, name, new_name, "output")
        v.initial = "calculated"
        mapped.append((v, comp, comp_vars[comp][name]))

    units = _units_used(
        [plant_md, ctrl_md],
        [[n for _, c, n in CONTAINER_INPUTS + CONTAINER_OUTPUTS if c == PLANT],
         [n for _, c, n in CONTAINER_INPUTS + CONTAINER_OUTPUTS if c == CONTROLLER]],
    )
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"{SYSTEM_NAME}:{plant_md.guid}:{ctrl_md.guid}")) + "}"
    md = ModelDescription(
        fmiVersion="2.0",
        modelName=SYSTEM_NAME,
        instantiationToken=guid,
        description="AUV depth control loop: AuvDepthPlant and NnDepthController in an fmpy container FMU, "
                    "fixed internal step 10 ms; Gauss-Seidel coupling: at each internal step the plant's "
                    "sensor outputs are copied to the controller, then the controller's delta_e (direct "
                    "feedthrough) to the plant, then both step; y_cmd is the depth command",
        generationTool="scripts/build_system.py (fmpy.container_fmu)",
        variableNamingConvention="flat",
        defaultExperiment=DefaultExperiment(startTime=str(START_TIME), stopTime=str(STOP_TIME),
                                            stepSize=str(FIXED_STEP)),
        coSimulation=CoSimulation(
            modelIdentifier="container_fmu",
            canHandleVariableCommunicationStepSize=False,
            fixedInternalStepSize=FIXED_STEP,
        ),
        unitDefinitions=list(units.values()),
        modelVariables=[time] + [v for v, _, _ in mapped],
    )
    inputs = [v for v, _, _ in mapped if v.causality == "input"]
    for v, _, _ in mapped:
        if v.causality == "output":
            deps = inputs if v.name in CONTAINER_FEEDTHROUGH else []
            md.outputs.append(Unknown(variable=v, dependencies=list(deps), dependenciesKind=["dependent"] * len(deps)))
            md.initialUnknowns.append(Unknown(variable=v))
    return md, mapped


def _drop_self_archive(src, dst):
    """Copy the zip src to dst without the stray "Container.zip" entry: create_container_fmu
    runs shutil.make_archive inside the directory it archives, so the archive contains the
    first bytes of itself."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst.with_name(dst.name + ".part"), "w") as zout:
        for info in zin.infolist():
            if info.filename == "Container.zip":
                continue
            zout.writestr(info, zin.read(info.filename), compress_type=zipfile.ZIP_DEFLATED)
    os.replace(dst.with_name(dst.name + ".part"), dst)


def build_container_fmu(plant_fmu, controller_fmu, out_path):
    """Write the container FMU with fmpy.container_fmu; returns fmpy.validation.validate_fmu's
    list of problems (empty when it finds none)."""
    import attrs
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.validation import validate_fmu

    plant_fmu, controller_fmu, out_path = Path(plant_fmu).resolve(), Path(controller_fmu).resolve(), Path(out_path)
    plant_md, ctrl_md = _md(plant_fmu), _md(controller_fmu)
    _check_identifier(plant_md, PLANT_ID, plant_fmu)
    _check_identifier(ctrl_md, CONTROLLER_ID, controller_fmu)
    pv, cv = _variables(plant_md), _variables(ctrl_md)
    _check_connection_types(pv, cv)

    md, mapped = container_model_description(plant_md, ctrl_md)
    # write_configuration takes each component's resource folder name from the file stem
    plant = Component(name=PLANT, filename=plant_fmu, modelDescription=plant_md)
    controller = Component(name=CONTROLLER, filename=controller_fmu, modelDescription=ctrl_md)
    if plant_fmu.stem != PLANT_ID or controller_fmu.stem != CONTROLLER_ID:
        raise SystemExit("the FMU files must be named AuvDepthPlant.fmu and NnDepthController.fmu")
    components = {PLANT: plant, CONTROLLER: controller}

    def f64(var):  # see the module docstring: FMI 2 "Real" connections must be labelled Float64
        return attrs.evolve(var, type="Float64")

    # Order matters: the runtime copies connections in this order before each step, so the
    # sensors first and delta_e last make it a Gauss-Seidel coupling (see the module docstring).
    connections = [Connection(plant, [f64(pv[n])], controller, [f64(cv[n])]) for n in SENSORS]
    connections.append(Connection(controller, [f64(cv["delta_e"])], plant, [f64(pv["delta_e"])]))
    mappings = {v: [(components[comp], var)] for v, comp, var in mapped}  # insertion order = value refs 1..n
    config = Configuration(parallelDoStep=False, modelDescription=md, components=[plant, controller],
                           connections=connections, variableMappings=mappings)

    out_path = out_path.resolve()
    out_path.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=".container-", dir=out_path.parent))  # same file system: os.rename
    tmp_fmu = work.parent / (out_path.name + ".tmp")
    try:
        unzipdir = work / "unzipped"
        unzipdir.mkdir()  # create_container_fmu deletes and recreates it
        create_container_fmu(config, unzipdir, tmp_fmu)
        _drop_self_archive(tmp_fmu, out_path)
    finally:
        shutil.rmtree(work, ignore_errors=True)
        if tmp_fmu.exists():
            tmp_fmu.unlink()
    return validate_fmu(str(out_path))


# ---------------------------------------------------------------------------
# OSP system structure (libcosim)
# ---------------------------------------------------------------------------

OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
OSP_DIR = f"{SYSTEM_NAME}-osp"
OSP_FILE = "OspSystemStructure.xml"
# InitialValues beyond the case study's parameters: the depth command (a controller input,
# not a connection) and the switch that keeps the paper's law
OSP_EXTRA_INITIAL_VALUES = {PLANT: [], CONTROLLER: ["y_cmd", "known_terms"]}


def osp_initial_values(plant_md, ctrl_md):
    """{component: [(variable, OSP type element, value literal)]}: the case study's parameters,
    y_cmd and known_terms, valued with the FMUs' start values."""
    out = {}
    for comp, md in ((PLANT, plant_md), (CONTROLLER, ctrl_md)):
        variables = _variables(md)
        rows = []
        for name in CASE_STUDY_PARAMETERS[comp] + OSP_EXTRA_INITIAL_VALUES[comp]:
            v = variables[name]
            if v.causality not in ("parameter", "input") or v.start is None:
                raise SystemExit(f"{comp}.{name} is not a parameter or input with a start value")
            if v.type == "Real":
                rows.append((name, "Real", _float_literal(v.start)))
            elif v.type == "Integer":
                rows.append((name, "Integer", str(int(v.start))))
            elif v.type == "Boolean":
                rows.append((name, "Boolean", "true" if str(v.start).lower() in ("true", "1") else "false"))
            else:
                raise SystemExit(f"{comp}.{name}: type {v.type} is not written")
        out[comp] = rows
    y_cmd = dict((n, val) for n, _, val in out[CONTROLLER])["y_cmd"]
    if float(y_cmd) != Y_CMD_START:
        raise SystemExit(f"controller.y_cmd starts at {y_cmd}, the case study commands {Y_CMD_START} m")
    return out


def osp_system_structure_xml(plant_md, ctrl_md):
    """OspSystemStructure.xml of the closed loop: the two FMUs (sources relative to the file),
    the six connections, the case study's InitialValues, base step FIXED_STEP."""
    _check_connection_types(_variables(plant_md), _variables(ctrl_md))
    initial = osp_initial_values(plant_md, ctrl_md)
    L = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {SYSTEM_NAME}: NnDepthController closing the depth loop around AuvDepthPlant (case study of "
        f"section 5); written by scripts/build_system.py -->",
        f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
        f"  <StartTime>{START_TIME!r}</StartTime>",
        f"  <EndTime>{STOP_TIME!r}</EndTime>",
        f"  <BaseStepSize>{FIXED_STEP!r}</BaseStepSize>",
        "  <Algorithm>fixedStep</Algorithm>",
        "  <Simulators>",
    ]
    for comp, fmu_id in ((PLANT, PLANT_ID), (CONTROLLER, CONTROLLER_ID)):
        L.append(f'    <Simulator name="{comp}" source="{fmu_id}.fmu" stepSize="{FIXED_STEP!r}">')
        L.append("      <InitialValues>")
        for name, typ, value in initial[comp]:
            L.append(f'        <InitialValue variable={quoteattr(name)}><{typ} value="{value}"/></InitialValue>')
        L.append("      </InitialValues>")
        L.append("    </Simulator>")
    L.append("  </Simulators>")
    L.append("  <Connections>")
    pairs = [(PLANT, n, CONTROLLER, n) for n in SENSORS] + [(CONTROLLER, "delta_e", PLANT, "delta_e")]
    for src, sv, dst, dv in pairs:
        L.append(f'    <VariableConnection><Variable simulator="{src}" name="{sv}"/>'
                 f'<Variable simulator="{dst}" name="{dv}"/></VariableConnection>')
    L.append("  </Connections>")
    L.append("</OspSystemStructure>")
    return "\n".join(L) + "\n"


def build_osp(plant_fmu, controller_fmu, out_dir):
    """Write out_dir/OspSystemStructure.xml and copies of the two FMUs beside it (replacing an
    older out_dir whole); returns the path of the XML file."""
    from xml.etree import ElementTree

    plant_fmu, controller_fmu, out_dir = Path(plant_fmu), Path(controller_fmu), Path(out_dir)
    plant_md, ctrl_md = _md(plant_fmu), _md(controller_fmu)
    _check_identifier(plant_md, PLANT_ID, plant_fmu)
    _check_identifier(ctrl_md, CONTROLLER_ID, controller_fmu)
    xml = osp_system_structure_xml(plant_md, ctrl_md)
    root = ElementTree.fromstring(xml)  # well-formed, and what a reader sees
    if len(root.findall(f"{{{OSP_NS}}}Connections/{{{OSP_NS}}}VariableConnection")) != len(SENSORS) + 1:
        raise SystemExit("OspSystemStructure.xml: wrong number of connections")

    out_dir.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}-", dir=out_dir.parent))
    try:
        os.chmod(work, 0o755)  # mkdtemp makes it private; the result is an ordinary folder
        shutil.copyfile(plant_fmu, work / f"{PLANT_ID}.fmu")
        shutil.copyfile(controller_fmu, work / f"{CONTROLLER_ID}.fmu")
        (work / OSP_FILE).write_text(xml, encoding="utf-8")
        if out_dir.exists():
            shutil.rmtree(out_dir)
        os.replace(work, out_dir)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out_dir / OSP_FILE


# ---------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu-dir", default="target/fmu", help="where AuvDepthPlant.fmu and NnDepthController.fmu are")
    ap.add_argument("--out-dir", default="target/fmu",
                    help="where AuvDepthLoop.ssp, AuvDepthLoop-fmi3.ssp, AuvDepthLoop-osp/ and AuvDepthLoop.fmu go")
    ap.add_argument("--fmi", choices=["2", "3", "both"], default="both",
                    help="2: the FMI 2.0 SSP file, OSP folder and container FMU; 3: the FMI 3.0 SSP file "
                         "(AuvDepthLoop-fmi3.ssp); both (default): all of them")
    ap.add_argument("--fmi3-dir", default=None, help="where the FMI 3.0 FMUs are (default: <fmu-dir>/fmi3)")
    args = ap.parse_args(argv)
    fmu_dir, out_dir = Path(args.fmu_dir), Path(args.out_dir)
    fmi3_dir = Path(args.fmi3_dir) if args.fmi3_dir else fmu_dir / "fmi3"
    plant, ctrl = fmu_dir / f"{PLANT_ID}.fmu", fmu_dir / f"{CONTROLLER_ID}.fmu"
    plant3, ctrl3 = fmi3_dir / f"{PLANT_ID}.fmu", fmi3_dir / f"{CONTROLLER_ID}.fmu"
    needed = ([plant, ctrl] if args.fmi != "3" else []) + ([plant3, ctrl3] if args.fmi != "2" else [])
    for p in needed:
        if not p.is_file():
            raise SystemExit(f"{p} is missing: build it with `cargo run --release -p packaging`")

    if args.fmi != "2":
        ssp3 = out_dir / f"{SYSTEM_NAME}-fmi3.ssp"
        ssd3 = build_ssp(plant3, ctrl3, ssp3, fmi_version="3.0")
        print(f"wrote {ssp3} (FMI 3.0 components): read_ssd(validate=True) OK; components "
              f"{[e.name for e in ssd3.system.elements]}, {len(ssd3.system.connections)} connections")
        if args.fmi == "3":
            return 0

    ssp = out_dir / f"{SYSTEM_NAME}.ssp"
    ssd = build_ssp(plant, ctrl, ssp)
    comps = [e.name for e in ssd.system.elements]
    print(f"wrote {ssp}: read_ssd(validate=True) OK (SSD and SSV schemas); components {comps}, "
          f"{len(ssd.system.connections)} connections")

    osp = build_osp(plant, ctrl, out_dir / OSP_DIR)
    print(f"wrote {osp} (with copies of both FMUs beside it)")

    fmu = out_dir / f"{SYSTEM_NAME}.fmu"
    problems = build_container_fmu(plant, ctrl, fmu)
    if problems:
        print(f"wrote {fmu}: fmpy.validation.validate_fmu reports {len(problems)} problem(s):")
        for p in problems:
            print("  " + p)
        return 1
    print(f"wrote {fmu}: fmpy.validation.validate_fmu reports no problems")
    return 0


if __name__ == "__main__":
    sys.exit(main())
