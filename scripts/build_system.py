"""Package the closed depth loop (AuvDepthPlant + NnDepthController), and the loop with sensors
(AuvDepthPlant -> AuvSensors -> NnDepthController -> AuvDepthPlant), each as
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
(fmpy.ssp.ssd.read_ssd(validate=True), fmpy.validation.validate_fmu). When <fmu-dir> holds
AuvSensors.fmu it also writes the same three artefacts of the three-FMU loop with sensors,
AuvDepthLoopSensors.ssp, AuvDepthLoopSensors-osp/ and AuvDepthLoopSensors.fmu (and
AuvDepthLoopSensors-fmi3.ssp), the sensors' parameters being the values of the sensors FMU's
parameter set sensors-typical.json (read from the FMU's resources/parameter-sets/).

The loop with sensors: the plant's y_e, dy_e, theta, omega_z1, v go to the sensors' inputs of the
same names, the sensors' <x>_measured to the controller's inputs y_e ... v, the controller's
delta_e back to the plant. No sensors output depends directly on an input, so the sensors link
is the same in a Jacobi and a Gauss-Seidel coupling; only the delta_e link tells them apart.
Where the sensors' parameters are:
* SSP: in the system-level parameter set (resources/AuvDepthLoopSensors.ssv, names
  "sensors.sigma_y_e" ...), like the other components' case-study values: the set fmpy's
  simulate_ssp takes as parameter_set; and again in a ParameterBinding of the sensors component
  (resources/sensors-typical.ssv, names without prefix), which libcosim's SSP loader applies and
  Ecos offers as the parameter set "sensors-typical" (neither reads the system-level binding);
* OSP: InitialValues of the sensors simulator;
* container FMU: container parameters (sigma_y_e ..., seed) whose start values the
  container runtime sets on the sensors component when it is instantiated.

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
import json
import os
import shutil
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

PLANT_ID = "AuvDepthPlant"
CONTROLLER_ID = "NnDepthController"
SENSORS_ID = "AuvSensors"
SYSTEM_NAME = "AuvDepthLoop"
SENSORS_SYSTEM_NAME = "AuvDepthLoopSensors"
PLANT = "plant"  # component names in the SSD, the OSP file and the container
CONTROLLER = "controller"
SENSORS_COMPONENT = "sensors"

START_TIME = 0.0
STOP_TIME = 60.0
FIXED_STEP = 0.01  # container's internal step and the SSP's recommended master step
Y_CMD_START = 50.0

# plant output -> controller input (same names on both sides); in the loop with sensors, plant
# output -> sensors input of the same name, sensors output <name>_measured -> controller input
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
# The sensors' values: this parameter set of the sensors FMU (its resources/parameter-sets/), and
# the seed (the FMU's default), listed so that a user sees where to draw other noise.
SENSORS_PARAMETER_SET = "sensors-typical"
SENSORS_EXTRA_PARAMETERS = ["seed"]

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

OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
OSP_DIR = f"{SYSTEM_NAME}-osp"
OSP_FILE = "OspSystemStructure.xml"
# InitialValues beyond the case study's parameters: the depth command (a controller input,
# not a connection), the switch that keeps the paper's law and the controller structure (1 the
# pitch cascade, 2 the paper's depth law: an FMI 2.0 Integer, which libcosim sets, where an
# Enumeration would be dropped)
OSP_EXTRA_INITIAL_VALUES = {PLANT: [], CONTROLLER: ["y_cmd", "known_terms", "structure"]}


@dataclass(frozen=True)
class System:
    """One closed loop: which FMUs, how they are connected, which values are written."""

    name: str
    description: str
    # (component name, FMU modelIdentifier, description), in stepping order
    components: tuple
    # (start component, output, end component, input), in the order a container copies them
    connections: tuple
    extra_outputs: dict
    # component -> names of parameters written with the FMU's start values
    parameters: dict
    # component -> a parameter set of the FMU (resources/parameter-sets/<name>.json) whose values
    # are written too (and override the start values)
    parameter_sets: dict = field(default_factory=dict)
    osp_extra_initial_values: dict = field(default_factory=dict)
    container_outputs: tuple = ()
    # (container parameter, component, variable): set at instantiation with the written values
    container_parameters: tuple = ()

    @property
    def ids(self):
        return {c: fmu_id for c, fmu_id, _ in self.components}

    @property
    def ssv_resource(self):
        return f"resources/{self.name}.ssv"

    @property
    def osp_dir(self):
        return f"{self.name}-osp"

    def connectors(self, comp):
        """[(variable, kind)]: the inputs it receives, then the outputs it sends and its extras."""
        inputs = [dv for _, _, d, dv in self.connections if d == comp]
        outputs = list(dict.fromkeys(sv for s, sv, _, _ in self.connections if s == comp))
        return [(n, "input") for n in inputs] + [(n, "output") for n in outputs + self.extra_outputs.get(comp, [])]


LOOP = System(
    name=SYSTEM_NAME,
    description="AUV depth control loop: NN adaptive controller (NnDepthController) closing the loop around the "
                "AUV depth-plane model (AuvDepthPlant); depth command y_cmd = the controller start value (50 m)",
    components=((PLANT, PLANT_ID, "AUV longitudinal dynamics, eq. (1)"),
                (CONTROLLER, CONTROLLER_ID, "NN adaptive depth controller, eqs. (13)-(19)")),
    connections=tuple((PLANT, n, CONTROLLER, n) for n in SENSORS) + ((CONTROLLER, "delta_e", PLANT, "delta_e"),),
    extra_outputs={PLANT: PLANT_EXTRA_OUTPUTS, CONTROLLER: CONTROLLER_EXTRA_OUTPUTS},
    parameters=CASE_STUDY_PARAMETERS,
    osp_extra_initial_values=OSP_EXTRA_INITIAL_VALUES,
    container_outputs=tuple(CONTAINER_OUTPUTS),
)

# The loop with sensors: plant -> sensors -> controller -> plant. The sensors' outputs are also
# connectors / container outputs, so a run shows true and measured values side by side.
LOOP_SENSORS = System(
    name=SENSORS_SYSTEM_NAME,
    description="AUV depth control loop with sensors: the plant's true y_e, dy_e, theta, omega_z1, v go to the "
                "sensors FMU (AuvSensors, ordinary AUV sensor noise: sensors-typical), its measurements to the "
                "NN adaptive controller (NnDepthController), its fin command delta_e back to the plant "
                "(AuvDepthPlant); depth command y_cmd = the controller start value (50 m)",
    components=((PLANT, PLANT_ID, "AUV longitudinal dynamics, eq. (1)"),
                (SENSORS_COMPONENT, SENSORS_ID, "AUV sensors: sampled, noisy, quantized, delayed measurements"),
                (CONTROLLER, CONTROLLER_ID, "NN adaptive depth controller, eqs. (13)-(19)")),
    connections=tuple((PLANT, n, SENSORS_COMPONENT, n) for n in SENSORS)
    + tuple((SENSORS_COMPONENT, f"{n}_measured", CONTROLLER, n) for n in SENSORS)
    + ((CONTROLLER, "delta_e", PLANT, "delta_e"),),
    extra_outputs={PLANT: PLANT_EXTRA_OUTPUTS, CONTROLLER: CONTROLLER_EXTRA_OUTPUTS},
    parameters=dict(CASE_STUDY_PARAMETERS, **{SENSORS_COMPONENT: SENSORS_EXTRA_PARAMETERS}),
    parameter_sets={SENSORS_COMPONENT: SENSORS_PARAMETER_SET},
    osp_extra_initial_values=dict(OSP_EXTRA_INITIAL_VALUES, **{SENSORS_COMPONENT: []}),
    container_outputs=tuple(CONTAINER_OUTPUTS[:5])
    + tuple((f"{n}_measured", SENSORS_COMPONENT, f"{n}_measured") for n in SENSORS)
    + tuple(CONTAINER_OUTPUTS[5:]),
)

SYSTEMS = (LOOP, LOOP_SENSORS)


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


def _load(system, fmus, fmi_version="2.0"):
    """{component: (path, model description)} of the FMUs {component: path}, checked."""
    if set(fmus) != set(system.ids):
        raise SystemExit(f"{system.name} needs the FMUs of {sorted(system.ids)}, got {sorted(fmus)}")
    out = {}
    for comp, fmu_id in system.ids.items():
        path = Path(fmus[comp])
        md = _md(path)
        _check_identifier(md, fmu_id, path, fmi_version)
        out[comp] = (path, md)
    return out


def _system_and_fmus(plant_fmu, controller_fmu, sensors_fmu):
    fmus = {PLANT: plant_fmu, CONTROLLER: controller_fmu}
    if sensors_fmu is None:
        return LOOP, fmus
    return LOOP_SENSORS, dict(fmus, **{SENSORS_COMPONENT: sensors_fmu})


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


def _check_connection_types(system, mds):
    """Each connection joins an output to an input of the same type and unit."""
    for s, sv, d, dv in system.connections:
        src, dst = _variables(mds[s])[sv], _variables(mds[d])[dv]
        if src.causality != "output" or dst.causality != "input":
            raise SystemExit(f"connection {s}.{sv} -> {d}.{dv}: {src.causality} -> {dst.causality}")
        if not (_is_real(src) and _is_real(dst)):
            raise SystemExit(f"connection {s}.{sv} -> {d}.{dv}: types {src.type} -> {dst.type}")
        if _unit_of(src) != _unit_of(dst):
            raise SystemExit(f"connection {s}.{sv} -> {d}.{dv}: units {_unit_of(src)} -> {_unit_of(dst)}")


def fmu_parameter_set(fmu, name):
    """{variable: value} of the parameter set resources/parameter-sets/<name>.json in the FMU."""
    with zipfile.ZipFile(fmu) as zf:
        try:
            data = json.loads(zf.read(f"resources/parameter-sets/{name}.json"))
        except KeyError:
            raise SystemExit(f"{fmu} has no parameter set {name}.json") from None
    if not isinstance(data, dict):
        raise SystemExit(f"{fmu}: parameter set {name}.json is not an object")
    return data


def written_values(system, loaded):
    """{component: [(variable, fmpy variable, value)]}: the parameters the system's files set,
    the listed ones with the FMUs' start values, then each bound parameter set's values."""
    out = {}
    for comp, (path, md) in loaded.items():
        variables = _variables(md)
        values = {}
        for name in system.parameters.get(comp, []):
            v = variables[name]
            if v.causality != "parameter" or v.start is None:
                raise SystemExit(f"{comp}.{name} is not a parameter with a start value")
            values[name] = v.start
        if comp in system.parameter_sets:
            for name, value in fmu_parameter_set(path, system.parameter_sets[comp]).items():
                if name not in variables or variables[name].causality != "parameter":
                    raise SystemExit(f"{comp}.{name} of {system.parameter_sets[comp]} is not a parameter")
                values[name] = value
        out[comp] = [(n, variables[n], value) for n, value in values.items()]
    return out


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


def _ssv_parameter(name, var, value):
    """(name, SSV type, value literal, unit) of one written value."""
    if _is_real(var):
        return (name, "Real", _float_literal(value), _unit_of(var))
    if _is_integer(var):
        return (name, "Integer", str(int(value)), None)
    # fmpy's simulate_ssp would turn a Boolean literal into True
    raise SystemExit(f"{name}: {var.type} parameters are not written (fmpy sets Booleans wrongly)")


def system_parameters(system, loaded):
    """[(qualified name, type, value literal, unit)] of the values the system-level parameter set holds."""
    values = written_values(system, loaded)
    return [_ssv_parameter(f"{comp}.{n}", v, value) for comp in system.ids for n, v, value in values[comp]]


def case_study_parameters(plant_md, ctrl_md):
    """[(qualified name, type, value literal, unit)] of the case study's key parameters,
    valued with the FMUs' start values."""
    return system_parameters(LOOP, {PLANT: (None, plant_md), CONTROLLER: (None, ctrl_md)})


def ssv_xml(parameters, units, name="CaseStudy"):
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" xmlns:ssc="{SSC_NS}" version="1.0" name="{name}">',
        "  <ssv:Parameters>",
    ]
    for pname, typ, value, unit in parameters:
        u = f" unit={quoteattr(unit)}" if unit else ""
        lines.append(f'    <ssv:Parameter name={quoteattr(pname)}><ssv:{typ} value="{value}"{u}/></ssv:Parameter>')
    lines.append("  </ssv:Parameters>")
    used = [units[u] for u in dict.fromkeys(p[3] for p in parameters if p[3])]
    if used:
        lines.append("  <ssv:Units>")
        lines += [_unit_xml(u, "    ") for u in used]
        lines.append("  </ssv:Units>")
    lines.append("</ssv:ParameterSet>")
    return "\n".join(lines) + "\n"


def component_ssv_resource(system, comp):
    """The component-level parameter set of a bound FMU parameter set (names without prefix)."""
    return f"resources/{system.parameter_sets[comp]}.ssv"


def system_ssd_xml(system, loaded):
    """(SystemStructure.ssd, {resource: SSV text}) of the system."""
    mds = {c: md for c, (_, md) in loaded.items()}
    _check_connection_types(system, mds)
    conns = {c: system.connectors(c) for c in system.ids}
    for comp, md in mds.items():
        variables = _variables(md)
        for n, kind in conns[comp]:
            if variables[n].causality != kind:
                raise SystemExit(f"{comp}.{n} is {variables[n].causality}, the connector says {kind}")
    order = list(system.ids)
    values = written_values(system, loaded)
    units = _units_used([mds[c] for c in order], [[n for n, _ in conns[c]] for c in order])
    param_units = _units_used([mds[c] for c in order], [[n for n, _, _ in values[c]] for c in order])
    all_units = dict(units, **param_units)
    params = system_parameters(system, loaded)
    ssvs = {system.ssv_resource: ssv_xml(params, all_units)}

    L = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" version="1.0" '
        f'name="{system.name}" generationTool="scripts/build_system.py">',
        f'  <ssd:System name="{system.name}" description={quoteattr(system.description)}>',
        "    <ssd:ParameterBindings>",
        f'      <ssd:ParameterBinding source="{system.ssv_resource}" '
        f'description="The case study of section 5: the FMUs\' default values, listed explicitly'
        + (", and the sensors' parameter set" if system.parameter_sets else "") + '"/>',
        "    </ssd:ParameterBindings>",
        "    <ssd:Elements>",
    ]
    for comp, fmu_id, desc in system.components:
        variables = _variables(mds[comp])
        L.append(f'      <ssd:Component name="{comp}" type="application/x-fmu-sharedlibrary" '
                 f'source="resources/{fmu_id}.fmu" description={quoteattr(desc)}>')
        L.append("        <ssd:Connectors>")
        L += [_connector_xml(variables[n], kind, "          ") for n, kind in conns[comp]]
        L.append("        </ssd:Connectors>")
        if comp in system.parameter_sets:
            resource = component_ssv_resource(system, comp)
            rows = [_ssv_parameter(n, v, value) for n, v, value in values[comp]]
            ssvs[resource] = ssv_xml(rows, all_units, name=system.parameter_sets[comp])
            L.append("        <ssd:ParameterBindings>")
            L.append(f'          <ssd:ParameterBinding source="{resource}" '
                     f'description="The same values as the system-level set, for importers that bind '
                     f'parameters per component"/>')
            L.append("        </ssd:ParameterBindings>")
        L.append("      </ssd:Component>")
    L.append("    </ssd:Elements>")
    L.append("    <ssd:Connections>")
    for s, sv, d, dv in system.connections:
        L.append(f'      <ssd:Connection startElement="{s}" startConnector="{sv}" '
                 f'endElement="{d}" endConnector="{dv}"/>')
    L.append("    </ssd:Connections>")
    L.append("  </ssd:System>")
    L.append("  <ssd:Units>")
    L += [_unit_xml(u, "    ") for u in all_units.values()]
    L.append("  </ssd:Units>")
    L.append(f'  <ssd:DefaultExperiment startTime="{START_TIME}" stopTime="{STOP_TIME}"/>')
    L.append("</ssd:SystemStructureDescription>")
    return "\n".join(L) + "\n", ssvs


def ssd_xml(plant_md, ctrl_md):
    """(SystemStructure.ssd, SSV) of today's two-FMU loop."""
    ssd, ssvs = system_ssd_xml(LOOP, {PLANT: (None, plant_md), CONTROLLER: (None, ctrl_md)})
    return ssd, ssvs[LOOP.ssv_resource]


def build_system_ssp(system, fmus, out_path, fmi_version="2.0"):
    """Write the SSP archive of the system's FMUs {component: path} (all of FMI `fmi_version`);
    validate it with fmpy's reader (SSD and SSV schemas). Returns the parsed fmpy
    SystemStructureDescription."""
    from fmpy.ssp.ssd import read_ssd

    out_path = Path(out_path)
    loaded = _load(system, fmus, fmi_version)
    ssd, ssvs = system_ssd_xml(system, loaded)

    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(out_path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        for resource, text in ssvs.items():
            zf.writestr(resource, text)
        # FMUs are zip files already: store them uncompressed
        for comp, fmu_id in system.ids.items():
            zf.write(loaded[comp][0], f"resources/{fmu_id}.fmu", compress_type=zipfile.ZIP_STORED)
    try:
        parsed = read_ssd(str(tmp), validate=True)  # raises with the schema errors
    except Exception:
        tmp.unlink()
        raise
    os.replace(tmp, out_path)
    return parsed


def build_ssp(plant_fmu, controller_fmu, out_path, fmi_version="2.0", sensors_fmu=None):
    """The SSP archive of the loop (with sensors_fmu: of the loop with sensors)."""
    system, fmus = _system_and_fmus(plant_fmu, controller_fmu, sensors_fmu)
    return build_system_ssp(system, fmus, out_path, fmi_version)


# ---------------------------------------------------------------------------
# Container FMU
# ---------------------------------------------------------------------------


def container_parameters(system, loaded):
    """[(container parameter, component, variable, value)]: the values of the bound FMU
    parameter sets (and the other written values of that component), so that the container
    runtime sets them on the component at instantiation."""
    values = written_values(system, loaded)
    return [(n, comp, n, value) for comp in system.parameter_sets for n, _, value in values[comp]]


def system_container_model_description(system, loaded):
    """The container's FMI 2.0 model description and its variable mappings
    [(container variable, component name, component variable)] in value-reference order."""
    from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

    comp_vars = {c: _variables(md) for c, (_, md) in loaded.items()}

    def copy_of(comp, name, new_name, causality):
        src = comp_vars[comp][name]
        integer = _is_integer(src)
        return ModelVariable(
            name=new_name,
            type="Integer" if integer else "Real",
            causality=causality,
            variability="fixed" if causality == "parameter" else ("discrete" if integer else "continuous"),
            description=f"{comp}.{name}: {src.description}" if src.description else f"{comp}.{name}",
            unit=None if integer else _unit_of(src),
            displayUnit=None if integer else src.displayUnit,
        )

    time = ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                         description="Simulation time")
    mapped = []
    for new_name, comp, name in CONTAINER_INPUTS:
        v = copy_of(comp, name, new_name, "input")
        v.start = _float_literal(Y_CMD_START) if new_name == "y_cmd" else comp_vars[comp][name].start
        mapped.append((v, comp, comp_vars[comp][name]))
    for new_name, comp, name, value in container_parameters(system, loaded):
        v = copy_of(comp, name, new_name, "parameter")
        v.initial = "exact"
        v.start = str(int(value)) if v.type == "Integer" else _float_literal(value)
        mapped.append((v, comp, comp_vars[comp][name]))
    for new_name, comp, name in system.container_outputs:
        v = copy_of(comp, name, new_name, "output")
        v.initial = "calculated"
        mapped.append((v, comp, comp_vars[comp][name]))

    order = list(system.ids)
    units = _units_used(
        [loaded[c][1] for c in order],
        [[v.name for _, comp, v in mapped if comp == c] for c in order],
    )
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL,
                                ":".join([system.name] + [loaded[c][1].guid for c in order]))) + "}"
    if system is LOOP:
        description = ("AUV depth control loop: AuvDepthPlant and NnDepthController in an fmpy container FMU, "
                       "fixed internal step 10 ms; Gauss-Seidel coupling: at each internal step the plant's "
                       "sensor outputs are copied to the controller, then the controller's delta_e (direct "
                       "feedthrough) to the plant, then both step; y_cmd is the depth command")
    else:
        description = ("AUV depth control loop with sensors: AuvDepthPlant, AuvSensors (parameters "
                       f"{system.parameter_sets[SENSORS_COMPONENT]}: sigma_*, bias_*, seed) and NnDepthController "
                       "in an fmpy container FMU, fixed internal step 10 ms; Gauss-Seidel coupling: at each "
                       "internal step the plant's outputs are copied to the sensors, the sensors' measurements "
                       "(no direct feedthrough: the samples taken by the previous steps) to the controller, "
                       "then the controller's delta_e (direct feedthrough) to the plant, then all three step; "
                       "y_cmd is the depth command")
    md = ModelDescription(
        fmiVersion="2.0",
        modelName=system.name,
        instantiationToken=guid,
        description=description,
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


def container_model_description(plant_md, ctrl_md):
    """The container's model description of today's two-FMU loop, and its variable mappings."""
    return system_container_model_description(LOOP, {PLANT: (None, plant_md), CONTROLLER: (None, ctrl_md)})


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


def build_system_container_fmu(system, fmus, out_path):
    """Write the system's container FMU with fmpy.container_fmu; returns fmpy.validation.validate_fmu's
    list of problems (empty when it finds none)."""
    import attrs
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.validation import validate_fmu

    fmus = {c: Path(p).resolve() for c, p in fmus.items()}
    loaded = _load(system, fmus)
    mds = {c: md for c, (_, md) in loaded.items()}
    _check_connection_types(system, mds)
    for comp, fmu_id in system.ids.items():
        # write_configuration takes each component's resource folder name from the file stem
        if fmus[comp].stem != fmu_id:
            raise SystemExit(f"the {comp} FMU file must be named {fmu_id}.fmu, not {fmus[comp].name}")

    md, mapped = system_container_model_description(system, loaded)
    components = {c: Component(name=c, filename=fmus[c], modelDescription=mds[c]) for c in system.ids}

    def f64(comp, name):  # see the module docstring: FMI 2 "Real" connections must be labelled Float64
        return attrs.evolve(_variables(mds[comp])[name], type="Float64")

    # Order matters: the runtime copies connections in this order before each step, so the
    # sensors first and delta_e last make it a Gauss-Seidel coupling (see the module docstring).
    connections = [Connection(components[s], [f64(s, sv)], components[d], [f64(d, dv)])
                   for s, sv, d, dv in system.connections]
    mappings = {v: [(components[comp], var)] for v, comp, var in mapped}  # insertion order = value refs 1..n
    config = Configuration(parallelDoStep=False, modelDescription=md, components=list(components.values()),
                           connections=connections, variableMappings=mappings)

    out_path = Path(out_path).resolve()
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


def build_container_fmu(plant_fmu, controller_fmu, out_path, sensors_fmu=None):
    """The container FMU of the loop (with sensors_fmu: of the loop with sensors)."""
    system, fmus = _system_and_fmus(plant_fmu, controller_fmu, sensors_fmu)
    return build_system_container_fmu(system, fmus, out_path)


# ---------------------------------------------------------------------------
# OSP system structure (libcosim)
# ---------------------------------------------------------------------------


def _osp_row(name, v, value):
    if v.type == "Real":
        return (name, "Real", _float_literal(value))
    if v.type == "Integer":
        return (name, "Integer", str(int(value)))
    if v.type == "Boolean":
        return (name, "Boolean", "true" if str(value).lower() in ("true", "1") else "false")
    raise SystemExit(f"{name}: type {v.type} is not written")


def system_osp_initial_values(system, loaded):
    """{component: [(variable, OSP type element, value literal)]}: the written values (the case
    study's parameters, bound parameter sets), y_cmd and known_terms."""
    values = written_values(system, loaded)
    out = {}
    for comp, (_, md) in loaded.items():
        variables = _variables(md)
        rows = [_osp_row(n, v, value) for n, v, value in values[comp]]
        for name in system.osp_extra_initial_values.get(comp, []):
            v = variables[name]
            if v.causality not in ("parameter", "input") or v.start is None:
                raise SystemExit(f"{comp}.{name} is not a parameter or input with a start value")
            rows.append(_osp_row(name, v, v.start))
        out[comp] = rows
    y_cmd = dict((n, val) for n, _, val in out[CONTROLLER])["y_cmd"]
    if float(y_cmd) != Y_CMD_START:
        raise SystemExit(f"controller.y_cmd starts at {y_cmd}, the case study commands {Y_CMD_START} m")
    return out


def osp_initial_values(plant_md, ctrl_md):
    return system_osp_initial_values(LOOP, {PLANT: (None, plant_md), CONTROLLER: (None, ctrl_md)})


def system_osp_xml(system, loaded):
    """OspSystemStructure.xml of the system: its FMUs (sources relative to the file), its
    connections, the written InitialValues, base step FIXED_STEP."""
    _check_connection_types(system, {c: md for c, (_, md) in loaded.items()})
    initial = system_osp_initial_values(system, loaded)
    L = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {system.name}: {system.description}; written by scripts/build_system.py -->",
        f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
        f"  <StartTime>{START_TIME!r}</StartTime>",
        f"  <EndTime>{STOP_TIME!r}</EndTime>",
        f"  <BaseStepSize>{FIXED_STEP!r}</BaseStepSize>",
        "  <Algorithm>fixedStep</Algorithm>",
        "  <Simulators>",
    ]
    for comp, fmu_id, _ in system.components:
        L.append(f'    <Simulator name="{comp}" source="{fmu_id}.fmu" stepSize="{FIXED_STEP!r}">')
        L.append("      <InitialValues>")
        for name, typ, value in initial[comp]:
            L.append(f'        <InitialValue variable={quoteattr(name)}><{typ} value="{value}"/></InitialValue>')
        L.append("      </InitialValues>")
        L.append("    </Simulator>")
    L.append("  </Simulators>")
    L.append("  <Connections>")
    for src, sv, dst, dv in system.connections:
        L.append(f'    <VariableConnection><Variable simulator="{src}" name="{sv}"/>'
                 f'<Variable simulator="{dst}" name="{dv}"/></VariableConnection>')
    L.append("  </Connections>")
    L.append("</OspSystemStructure>")
    return "\n".join(L) + "\n"


def osp_system_structure_xml(plant_md, ctrl_md):
    return system_osp_xml(LOOP, {PLANT: (None, plant_md), CONTROLLER: (None, ctrl_md)})


def build_system_osp(system, fmus, out_dir):
    """Write out_dir/OspSystemStructure.xml and copies of the system's FMUs beside it (replacing
    an older out_dir whole); returns the path of the XML file."""
    from xml.etree import ElementTree

    out_dir = Path(out_dir)
    loaded = _load(system, fmus)
    xml = system_osp_xml(system, loaded)
    root = ElementTree.fromstring(xml)  # well-formed, and what a reader sees
    if len(root.findall(f"{{{OSP_NS}}}Connections/{{{OSP_NS}}}VariableConnection")) != len(system.connections):
        raise SystemExit("OspSystemStructure.xml: wrong number of connections")

    out_dir.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}-", dir=out_dir.parent))
    try:
        os.chmod(work, 0o755)  # mkdtemp makes it private; the result is an ordinary folder
        for comp, fmu_id in system.ids.items():
            shutil.copyfile(loaded[comp][0], work / f"{fmu_id}.fmu")
        (work / OSP_FILE).write_text(xml, encoding="utf-8")
        if out_dir.exists():
            shutil.rmtree(out_dir)
        os.replace(work, out_dir)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out_dir / OSP_FILE


def build_osp(plant_fmu, controller_fmu, out_dir, sensors_fmu=None):
    """The OSP folder of the loop (with sensors_fmu: of the loop with sensors)."""
    system, fmus = _system_and_fmus(plant_fmu, controller_fmu, sensors_fmu)
    return build_system_osp(system, fmus, out_dir)


# ---------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------


def _build_fmi2(system, fmus, out_dir):
    """The FMI 2.0 SSP file, OSP folder and container FMU of the system; returns the exit code."""
    ssp = out_dir / f"{system.name}.ssp"
    ssd = build_system_ssp(system, fmus, ssp)
    comps = [e.name for e in ssd.system.elements]
    print(f"wrote {ssp}: read_ssd(validate=True) OK (SSD and SSV schemas); components {comps}, "
          f"{len(ssd.system.connections)} connections")

    osp = build_system_osp(system, fmus, out_dir / system.osp_dir)
    print(f"wrote {osp} (with copies of the FMUs beside it)")

    fmu = out_dir / f"{system.name}.fmu"
    problems = build_system_container_fmu(system, fmus, fmu)
    if problems:
        print(f"wrote {fmu}: fmpy.validation.validate_fmu reports {len(problems)} problem(s):")
        for p in problems:
            print("  " + p)
        return 1
    print(f"wrote {fmu}: fmpy.validation.validate_fmu reports no problems")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu-dir", default="target/fmu",
                    help="where AuvDepthPlant.fmu, NnDepthController.fmu (and AuvSensors.fmu) are")
    ap.add_argument("--out-dir", default="target/fmu",
                    help="where AuvDepthLoop.ssp, AuvDepthLoop-fmi3.ssp, AuvDepthLoop-osp/ and AuvDepthLoop.fmu "
                         "(and the AuvDepthLoopSensors ones) go")
    ap.add_argument("--fmi", choices=["2", "3", "both"], default="both",
                    help="2: the FMI 2.0 SSP file, OSP folder and container FMU; 3: the FMI 3.0 SSP file "
                         "(AuvDepthLoop-fmi3.ssp); both (default): all of them")
    ap.add_argument("--fmi3-dir", default=None, help="where the FMI 3.0 FMUs are (default: <fmu-dir>/fmi3)")
    args = ap.parse_args(argv)
    fmu_dir, out_dir = Path(args.fmu_dir), Path(args.out_dir)
    fmi3_dir = Path(args.fmi3_dir) if args.fmi3_dir else fmu_dir / "fmi3"
    fmus2 = {c: fmu_dir / f"{i}.fmu" for c, i in LOOP_SENSORS.ids.items()}
    fmus3 = {c: fmi3_dir / f"{i}.fmu" for c, i in LOOP_SENSORS.ids.items()}
    needed = ([fmus2[PLANT], fmus2[CONTROLLER]] if args.fmi != "3" else []) + \
             ([fmus3[PLANT], fmus3[CONTROLLER]] if args.fmi != "2" else [])
    for p in needed:
        if not p.is_file():
            raise SystemExit(f"{p} is missing: build it with `cargo run --release -p packaging`")

    def fmus_of(system, fmus):
        return {c: fmus[c] for c in system.ids}

    # the loop with sensors is written when the sensors FMU is there (of the FMI version asked)
    systems2 = [s for s in SYSTEMS if all(p.is_file() for p in fmus_of(s, fmus2).values())]
    systems3 = [s for s in SYSTEMS if all(p.is_file() for p in fmus_of(s, fmus3).values())]
    if args.fmi != "2":
        for system in systems3:
            ssp3 = out_dir / f"{system.name}-fmi3.ssp"
            ssd3 = build_system_ssp(system, fmus_of(system, fmus3), ssp3, fmi_version="3.0")
            print(f"wrote {ssp3} (FMI 3.0 components): read_ssd(validate=True) OK; components "
                  f"{[e.name for e in ssd3.system.elements]}, {len(ssd3.system.connections)} connections")
        if args.fmi == "3":
            return 0

    rc = 0
    for system in systems2:
        rc = max(rc, _build_fmi2(system, fmus_of(system, fmus2), out_dir))
    return rc


if __name__ == "__main__":
    sys.exit(main())
