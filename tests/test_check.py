"""python -m auv_fmu check: the co-simulation check of a plant FMU and a controller FMU (CI).

It passes on our FMUs; it fails, with a message, on a real controller FMU with the wrong sign of the
control gain (an fmpy container FMU around NnDepthController whose k_hat projection range is
positive); a missing variable and an FMU error give exit code 2 and a one-line message; the JUnit
XML parses with xml.etree, validates against a JUnit schema (the usual testsuites/testsuite/testcase
subset, lxml) and its counts match its testcases.
"""

import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from auv_fmu import closed_loop
from auv_fmu.check import CRITERIA, SMOOTHNESS

CHECK = [sys.executable, "-m", "auv_fmu", "check"]

# Today's controller default is the paper's law, which chatters (README: "The paper's law chatters")
# and does not settle under Jacobi at 50 ms. Until the pitch-cascade default lands, the check of our
# FMUs runs without the smoothness criteria on the scenarios the paper's law passes. When it lands,
# set this to [] (all default scenarios, every criterion).
OUR_FMUS_CHECK_ARGS = []


def scenarios_of(args):
    if "--scenario" not in args:
        return ["gs-1ms", "gs-10ms", "gs-50ms", "jacobi-10ms", "jacobi-50ms"]
    i = args.index("--scenario") + 1
    out = []
    while i < len(args) and not args[i].startswith("--"):
        out.append(args[i])
        i += 1
    return out


K39 = 0.0126885  # the default vehicle's k39: the pitch cascade's prior k39_prior (README)
RIGHT_SIGN = {"k39_prior": K39}  # = the FMU's default
WRONG_SIGN = {"k39_prior": -K39}  # k_hat_t in [2, 0.5] x (-k39): g_hat = k_hat_t v^2 has the wrong sign


# ---------------------------------------------------------------------------
# Controller FMUs built here: fmpy container FMUs around NnDepthController.fmu
# ---------------------------------------------------------------------------


def container_controller(controller_fmu, out, parameters, renames=None, fixed_step=0.001):
    """An FMI 2.0 co-simulation container FMU (fmpy.container_fmu) holding NnDepthController with
    the given parameter values as the container's parameters (their start values are set on the
    component), its sensor inputs and y_cmd as inputs and delta_e, k_hat, e as outputs, variables
    renamed by renames {controller name: container name}. The container steps the controller in
    fixed internal steps (1 ms: 1, 10 and 50 ms communication steps are multiples of it)."""
    from fmpy import read_model_description
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration
    from fmpy.model_description import CoSimulation, ModelDescription, ModelVariable, Unknown

    renames = renames or {}
    controller_fmu = Path(controller_fmu).resolve()
    md = read_model_description(str(controller_fmu), validate=False)
    cv = {v.name: v for v in md.modelVariables}
    component = Component(name="controller", filename=controller_fmu, modelDescription=md)

    def copy_of(name, causality, variability, start=None, initial=None):
        # type Real: write_configuration maps it to the runtime's Float64 (the mislabelling of
        # FMI 2 "Real" only concerns connections, and this container has none)
        src = cv[name]
        v = ModelVariable(name=renames.get(name, name), type="Real", causality=causality, variability=variability,
                          unit=src.unit, description=f"controller.{name}: {src.description}")
        v.start, v.initial = start, initial
        return v

    sensors = ("y_e", "dy_e", "theta", "omega_z1", "v")
    mapped = [(copy_of(n, "input", "continuous", cv[n].start), cv[n]) for n in sensors]
    mapped.append((copy_of("y_cmd", "input", "continuous", cv["y_cmd"].start), cv["y_cmd"]))
    mapped += [(copy_of(n, "parameter", "fixed", repr(float(x))), cv[n]) for n, x in parameters.items()]
    mapped += [(copy_of(n, "output", "continuous", initial="calculated"), cv[n]) for n in ("delta_e", "k_hat_t", "e")]
    container = ModelDescription(
        fmiVersion="2.0", modelName="ControllerContainer", instantiationToken="{" + str(uuid.uuid4()) + "}",
        variableNamingConvention="flat", unitDefinitions=list(md.unitDefinitions),
        coSimulation=CoSimulation(modelIdentifier="container_fmu", canHandleVariableCommunicationStepSize=False,
                                  fixedInternalStepSize=fixed_step),
        modelVariables=[ModelVariable(name="time", type="Real", causality="independent", variability="continuous")]
        + [v for v, _ in mapped])
    inputs = [v for v, _ in mapped if v.causality == "input"]
    for v, _ in mapped:
        if v.causality == "output":  # the controller's outputs depend directly on its inputs
            container.outputs.append(Unknown(variable=v, dependencies=list(inputs),
                                             dependenciesKind=["dependent"] * len(inputs)))
            container.initialUnknowns.append(Unknown(variable=v))
    config = Configuration(parallelDoStep=False, modelDescription=container, components=[component],
                           connections=[], variableMappings={v: [(component, src)] for v, src in mapped})
    work = Path(tempfile.mkdtemp(prefix="container_"))
    try:
        unzipdir = work / "unzipped"
        unzipdir.mkdir()
        tmp = work / "container.fmu"
        create_container_fmu(config, unzipdir, tmp)
        # create_container_fmu archives the directory it writes the archive into: drop that entry
        with zipfile.ZipFile(tmp) as zin, zipfile.ZipFile(out, "w") as zout:
            for info in zin.infolist():
                if info.filename != "Container.zip":
                    zout.writestr(info, zin.read(info.filename), compress_type=zipfile.ZIP_DEFLATED)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return str(out)


@pytest.fixture(scope="module")
def wrong_sign_fmu(controller_fmu, tmp_path_factory):
    return container_controller(controller_fmu, tmp_path_factory.mktemp("wrong") / "WrongSign.fmu", WRONG_SIGN)


@pytest.fixture(scope="module")
def right_sign_fmu(controller_fmu, tmp_path_factory):
    return container_controller(controller_fmu, tmp_path_factory.mktemp("right") / "RightSign.fmu", RIGHT_SIGN)


@pytest.fixture(scope="module")
def renamed_fmu(controller_fmu, tmp_path_factory):
    return container_controller(controller_fmu, tmp_path_factory.mktemp("renamed") / "Renamed.fmu", RIGHT_SIGN,
                                renames={"y_e": "depth", "delta_e": "fin"})


# ---------------------------------------------------------------------------
# Running the check, reading its JUnit XML
# ---------------------------------------------------------------------------


def run_check(plant, controller, *args, junit=None):
    cmd = [*CHECK, "--plant", str(plant), "--controller", str(controller), *map(str, args)]
    if junit:
        cmd += ["--junit", str(junit)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


JUNIT_XSD = b"""<?xml version="1.0" encoding="UTF-8"?>
<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema" elementFormDefault="qualified">
  <xs:complexType name="result">
    <xs:simpleContent><xs:extension base="xs:string">
      <xs:attribute name="message" type="xs:string" use="required"/>
      <xs:attribute name="type" type="xs:string" use="required"/>
    </xs:extension></xs:simpleContent>
  </xs:complexType>
  <xs:element name="testsuites">
    <xs:complexType>
      <xs:sequence><xs:element ref="testsuite" maxOccurs="unbounded"/></xs:sequence>
      <xs:attribute name="name" type="xs:string"/>
      <xs:attribute name="tests" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="failures" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="errors" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="skipped" type="xs:nonNegativeInteger"/>
      <xs:attribute name="time" type="xs:decimal"/>
    </xs:complexType>
  </xs:element>
  <xs:element name="testsuite">
    <xs:complexType>
      <xs:sequence>
        <xs:element name="properties" minOccurs="0">
          <xs:complexType><xs:sequence>
            <xs:element name="property" minOccurs="0" maxOccurs="unbounded">
              <xs:complexType>
                <xs:attribute name="name" type="xs:string" use="required"/>
                <xs:attribute name="value" type="xs:string" use="required"/>
              </xs:complexType>
            </xs:element>
          </xs:sequence></xs:complexType>
        </xs:element>
        <xs:element name="testcase" minOccurs="0" maxOccurs="unbounded">
          <xs:complexType>
            <xs:choice minOccurs="0">
              <xs:element name="failure" type="result"/>
              <xs:element name="error" type="result"/>
              <xs:element name="skipped">
                <xs:complexType><xs:attribute name="message" type="xs:string"/></xs:complexType>
              </xs:element>
            </xs:choice>
            <xs:attribute name="name" type="xs:string" use="required"/>
            <xs:attribute name="classname" type="xs:string" use="required"/>
            <xs:attribute name="time" type="xs:decimal" use="required"/>
          </xs:complexType>
        </xs:element>
      </xs:sequence>
      <xs:attribute name="name" type="xs:string" use="required"/>
      <xs:attribute name="tests" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="failures" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="errors" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="skipped" type="xs:nonNegativeInteger" use="required"/>
      <xs:attribute name="time" type="xs:decimal" use="required"/>
      <xs:attribute name="timestamp" type="xs:dateTime" use="required"/>
      <xs:attribute name="hostname" type="xs:string" use="required"/>
    </xs:complexType>
  </xs:element>
</xs:schema>
"""


def read_junit(path):
    """The testcases of the JUnit file as [(classname, name, kind or None, message)], after checking
    it against JUNIT_XSD and that every count attribute equals what its testcases say."""
    from lxml import etree

    schema = etree.XMLSchema(etree.fromstring(JUNIT_XSD))
    doc = etree.parse(str(path))
    assert schema.validate(doc), schema.error_log
    root = ET.parse(path).getroot()  # the standard library parses it too
    assert root.tag == "testsuites"
    suites = root.findall("testsuite")
    assert len(suites) == 1
    cases = []
    for case in suites[0].findall("testcase"):
        results = list(case)
        assert len(results) <= 1
        kind = results[0].tag if results else None
        cases.append((case.get("classname"), case.get("name"), kind, results[0].get("message") if results else None))
        float(case.get("time"))
    for el in (root, suites[0]):
        assert int(el.get("tests")) == len(cases)
        assert int(el.get("failures")) == sum(k == "failure" for _, _, k, _ in cases)
        assert int(el.get("errors")) == sum(k == "error" for _, _, k, _ in cases)
        assert int(el.get("skipped")) == sum(k == "skipped" for _, _, k, _ in cases)
    return cases


# ---------------------------------------------------------------------------
# Our FMUs pass
# ---------------------------------------------------------------------------


def test_check_passes_on_our_fmus(plant_fmu, controller_fmu, tmp_path):
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, controller_fmu, *OUR_FMUS_CHECK_ARGS, junit=junit)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "check: PASSED" in proc.stdout
    scenarios = scenarios_of(OUR_FMUS_CHECK_ARGS)
    for name in scenarios:  # one row per scenario, every criterion pass (or skip)
        row = next(line for line in proc.stdout.splitlines() if line.startswith(name + " "))
        assert "FAIL" not in row and "ERROR" not in row and row.split()[-len(CRITERIA):].count("pass") >= 4, row
    cases = read_junit(junit)
    assert len(cases) == len(scenarios) * len(CRITERIA)
    assert {c for c, _, _, _ in cases} == {f"check.{s}" for s in scenarios}
    smooth_skipped = "--no-smoothness" in OUR_FMUS_CHECK_ARGS
    for classname, name, kind, _ in cases:
        assert kind == ("skipped" if smooth_skipped and name in SMOOTHNESS else None), (classname, name, kind)


@pytest.mark.skipif("--no-smoothness" not in OUR_FMUS_CHECK_ARGS, reason="the default controller is smooth")
def test_smoothness_criteria_fail_the_chattering_papers_law(plant_fmu, controller_fmu, tmp_path):
    """While the default is the paper's law, the smoothness criteria (on by default) catch its
    chattering: delta_e reverses sign at almost every step over 50-60 s."""
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, controller_fmu, "--scenario", "gs-10ms", junit=junit)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert re.search(r"FAIL gs-10ms reversals: \d+ sign reversals of delta_e over 50-60 s", proc.stdout), proc.stdout
    assert "FAIL gs-10ms fin-rate: max |d delta_e/dt| after 10 s = " in proc.stdout
    failed = {(n, m) for _, n, k, m in read_junit(junit) if k == "failure"}
    assert {n for n, _ in failed} == set(SMOOTHNESS)


# ---------------------------------------------------------------------------
# A controller with the wrong sign fails
# ---------------------------------------------------------------------------


def test_wrong_sign_controller_drives_the_vehicle_up(plant_fmu, wrong_sign_fmu, right_sign_fmu):
    """The two containers differ only in the sign of the plane-moment prior k39_prior: with the FMU's
    own (positive) one the vehicle dives to 50 m, with the negative one g_hat = k_hat_t v^2 has the
    wrong sign, delta_e pitches the vehicle the other way and it climbs (y_e < 0: up) and loops."""
    right = closed_loop(plant_fmu, right_sign_fmu, stop_time=20.0, step=0.01)
    wrong = closed_loop(plant_fmu, wrong_sign_fmu, stop_time=20.0, step=0.01)
    assert right["plant.y_e"][-1] > 40.0
    assert np.all(right["controller.k_hat_t"] > 0)
    assert np.all(wrong["controller.k_hat_t"] < 0)
    assert wrong["plant.y_e"][500] < -10.0, wrong["plant.y_e"][500]  # at 5 s it is climbing


def test_check_fails_a_wrong_sign_controller(plant_fmu, wrong_sign_fmu, tmp_path):
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, wrong_sign_fmu, *OUR_FMUS_CHECK_ARGS, junit=junit)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "check: FAILED" in proc.stdout
    scenarios = scenarios_of(OUR_FMUS_CHECK_ARGS)
    for name in scenarios:
        pattern = rf"^FAIL {re.escape(name)} settle: max \|y_e - 50\| over 50-60 s = ([0-9.e+]+) m \(limit 0.1 m\)$"
        m = re.search(pattern, proc.stdout, re.M)
        assert m and float(m.group(1)) > 10.0, proc.stdout
    cases = read_junit(junit)
    failed = [(c, n, msg) for c, n, k, msg in cases if k == "failure"]
    assert {(c, n) for c, n, _ in failed} >= {(f"check.{s}", "settle") for s in scenarios}
    assert all("max |y_e - 50| over 50-60 s" in msg for _, n, msg in failed if n == "settle")
    assert not any(k == "error" for _, _, k, _ in cases)


def test_the_right_sign_container_passes(plant_fmu, right_sign_fmu):
    """The control: the same container with the FMU's own k range passes the check."""
    proc = run_check(plant_fmu, right_sign_fmu, *OUR_FMUS_CHECK_ARGS)
    assert proc.returncode == 0, proc.stdout + proc.stderr


# ---------------------------------------------------------------------------
# Name mapping
# ---------------------------------------------------------------------------


def test_mapping_connects_renamed_variables(plant_fmu, renamed_fmu, tmp_path):
    """A controller whose depth input is `depth` and whose fin command is `fin`: --map connects them
    to the plant's y_e and delta_e, and the check passes."""
    proc = run_check(plant_fmu, renamed_fmu, "--no-smoothness", "--scenario", "gs-10ms",
                     "--map", "depth=y_e", "--map", "fin=delta_e")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_unconnected_renamed_input_is_an_error(plant_fmu, renamed_fmu, tmp_path):
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, renamed_fmu, "--map", "fin=delta_e", junit=junit)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line
    assert "controller FMU Renamed.fmu: input 'depth' is not connected" in line and "--map depth=" in line, line
    assert [k for _, _, k, _ in read_junit(junit)] == ["error"]


# ---------------------------------------------------------------------------
# Errors: exit code 2, a one-line message, an error entry in the JUnit XML
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("args, expected", [
    (["--map", "y_ee=y_e"], "--map y_ee=y_e: controller FMU NnDepthController.fmu has no variable 'y_ee'"),
    (["--map", "y_e=depth"], "--map y_e=depth: plant FMU AuvDepthPlant.fmu has no variable 'depth'"),
    (["--command-input", "depth_cmd"], "controller FMU NnDepthController.fmu has no variable 'depth_cmd'"),
    ("controller-parameters", "--controller-parameters: controller FMU NnDepthController.fmu has no variable 'nope'"),
    (["--scenario", "newton-10ms"], "unknown scenario 'newton-10ms'"),
], ids=["map-controller", "map-plant", "command-input", "parameters", "scenario"])
def test_missing_variable_exits_2_with_a_one_line_message(plant_fmu, controller_fmu, tmp_path, args, expected):
    if args == "controller-parameters":
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps({"nope": 1.0}))
        args = ["--controller-parameters", str(bad)]
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, controller_fmu, *args, junit=junit)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("check: ") and expected in lines[0], proc.stderr
    cases = read_junit(junit)
    assert len(cases) == 1 and cases[0][:3] == ("check.setup", "setup", "error") and expected in cases[0][3]


def test_a_plant_in_place_of_the_controller_is_an_error(plant_fmu, tmp_path):
    proc = run_check(plant_fmu, plant_fmu, junit=tmp_path / "check.xml")
    assert proc.returncode == 2
    assert "controller FMU AuvDepthPlant.fmu" in proc.stderr and "delta_e" in proc.stderr, proc.stderr
    read_junit(tmp_path / "check.xml")


def test_fmu_error_exits_2_naming_the_fmu_and_function(plant_fmu, controller_fmu, tmp_path):
    """A rate limit without the fin servo is rejected by the plant at fmi2ExitInitializationMode (a rule
    across two parameters; a value outside its own range is refused by the set): every scenario reports it."""
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"delta_rate_max": 0.5}))
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, controller_fmu, "--plant-parameters", bad, "--scenario", "gs-10ms", "jacobi-50ms",
                     junit=junit)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 2
    for line, name in zip(lines, ["gs-10ms", "jacobi-50ms"]):
        assert line.startswith(f"check: {name}: plant FMU AuvDepthPlant.fmu: fmi2ExitInitializationMode returned error")
        assert "delta_rate_max" in line
    cases = read_junit(junit)
    assert [(c, n, k) for c, n, k, _ in cases] == [("check.gs-10ms", "simulation", "error"),
                                                    ("check.jacobi-50ms", "simulation", "error")]
    assert "ERROR" in proc.stdout


def test_criteria_limits_are_options(plant_fmu, controller_fmu):
    """A limit tighter than what the run reaches fails that criterion only: the pitch cascade (the
    default) at GS 10 ms pitches to about 7.75 deg."""
    proc = run_check(plant_fmu, controller_fmu, "--no-smoothness", "--scenario", "gs-10ms", "--theta-max-deg", "5")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    fails = [line for line in proc.stdout.splitlines() if line.startswith("FAIL ")]
    assert len(fails) == 1 and fails[0].startswith("FAIL gs-10ms pitch: max |theta| = ")
    assert math.isclose(float(re.search(r"= ([0-9.]+) deg", fails[0]).group(1)), 7.75, abs_tol=0.1)


# ---------------------------------------------------------------------------
# The three-FMU system: --sensors
# ---------------------------------------------------------------------------


def test_check_with_sensors_judges_the_three_fmu_loop(plant_fmu, controller_fmu, sensors_fmu, sensors_typical,
                                                      tmp_path):
    """--sensors sensors-typical --sensors-seed 5: the figures are those of closed_loop(..., sensors=...)
    with that seed, and the fin is judged as under noise: fin-std and fin-rate-p99 against the set's goals
    (0.05 deg, 5 deg/s) instead of the sign reversals of perfect sensors (the little noise the estimator
    leaves still reverses a delta_e trimmed near 0 more than once a second); the JUnit XML names the set."""
    junit = tmp_path / "check.xml"
    proc = run_check(plant_fmu, controller_fmu, "--sensors", "sensors-typical", "--sensors-seed", 5,
                     "--scenario", "gs-10ms", junit=junit)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "sensors sensors-typical (seed 5) between plant and controller" in proc.stdout
    ref = closed_loop(plant_fmu, controller_fmu, stop_time=60.0, step=0.01, sensors=sensors_fmu,
                      sensors_start={**sensors_typical, "seed": 5})
    t, y, d = ref["time"], ref["plant.y_e"], ref["controller.delta_e"]
    late, after = t >= 50.0 - 1e-9, t >= 10.0 - 1e-9
    rates = np.abs(np.diff(d[after]) / np.diff(t[after])) * 180.0 / math.pi
    head = next(line for line in proc.stdout.splitlines() if line.startswith("scenario "))
    assert head.split()[-6:] == ["settle", "pitch", "fin-bound", "finite", "fin-std", "fin-rate-p99"]
    row = next(line for line in proc.stdout.splitlines() if line.startswith("gs-10ms ")).split()
    assert row[1] == f"{np.max(np.abs(y[late] - 50.0)):.4f}"  # max|y_e-50| of the true depth
    assert row[6] == f"{np.max(rates):.1f}" and row[8] == f"{np.percentile(rates, 99.0):.1f}"
    assert row[10] == f"{np.degrees(np.std(d[late])):.3f}"  # the std of delta_e over 50-60 s
    assert float(row[5]) > 1.0  # reversals/s: shown, not judged
    assert row[-6:] == ["pass"] * 6
    root = ET.parse(junit).getroot()
    assert root.find(".//property[@name='sensors']").get("value") == "sensors-typical"
    names = {c.get("name") for c in root.iter("testcase")}
    assert names == {"settle", "pitch", "fin-bound", "finite", "fin-std", "fin-rate-p99"}, names
    # Planted: goals the run does not meet fail, each naming its figure and limit.
    proc = run_check(plant_fmu, controller_fmu, "--sensors", "sensors-typical", "--sensors-seed", 5,
                     "--scenario", "gs-10ms", "--max-fin-std-deg", "0.005", "--max-rate-p99-deg-s", "0.5")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert f"FAIL gs-10ms fin-std: std of delta_e over 50-60 s = {np.degrees(np.std(d[late])):.4f} deg " \
           "(limit 0.005 deg)" in proc.stdout, proc.stdout
    assert f"FAIL gs-10ms fin-rate-p99: 99th percentile of |d delta_e/dt| after 10 s = " \
           f"{np.percentile(rates, 99.0):.2f} deg/s (limit 0.5 deg/s)" in proc.stdout, proc.stdout


def test_check_with_sensors_judges_the_true_depth(plant_fmu, controller_fmu):
    """sensors-typical passes at GS 50 ms and Jacobi 10 ms; three times the noise (sensors-noisy) is held
    to its own goals (0.15 m, p99 15 deg/s, no std goal): at GS 50 ms the true depth is about 0.10 m off
    over 50-60 s, settle passes against 0.15 m and fails against the 0.1 m of --settle-tol 0.05."""
    proc = run_check(plant_fmu, controller_fmu, "--sensors", "sensors-typical", "--scenario", "gs-50ms",
                     "jacobi-10ms")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    proc = run_check(plant_fmu, controller_fmu, "--sensors", "sensors-noisy", "--scenario", "gs-50ms")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    row = next(line for line in proc.stdout.splitlines() if line.startswith("gs-50ms ")).split()
    assert row[-6:] == ["pass", "pass", "pass", "pass", "skip", "pass"], row
    assert 0.05 < float(row[1]) < 0.15, row
    proc = run_check(plant_fmu, controller_fmu, "--sensors", "sensors-noisy", "--scenario", "gs-50ms",
                     "--settle-tol", "0.05")
    assert proc.returncode == 1 and "FAIL gs-50ms settle: max |y_e - 50| over 50-60 s = 0.0" in proc.stdout \
        and "(limit 0.05 m)" in proc.stdout, proc.stdout + proc.stderr


@pytest.mark.parametrize("args, text", [(["--sensors", "no-such-set"], "no parameter set 'no-such-set'"),
                                        (["--sensors-seed", "3"], "--sensors-seed needs --sensors"),
                                        (["--max-fin-std-deg", "0.1"], "--max-fin-std-deg needs --sensors"),
                                        (["--max-rate-p99-deg-s", "5"], "--max-rate-p99-deg-s needs --sensors")])
def test_bad_sensors_options_exit_2(plant_fmu, controller_fmu, args, text):
    proc = run_check(plant_fmu, controller_fmu, *args, "--scenario", "gs-10ms")
    assert proc.returncode == 2 and text in proc.stderr, proc.stdout + proc.stderr
