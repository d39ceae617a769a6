"""The co-simulation check (CI): co-simulate a plant FMU and a controller FMU through acceptance
scenarios and judge each run by the acceptance criteria.

    python -m auv_fmu check --plant P.fmu --controller C.fmu [--map CTRL=PLANT ...]
        [--plant-parameters F.json] [--controller-parameters F.json] [--scenario NAME ...]
        [--junit out.xml] [--no-smoothness] [--sensors SET [--sensors-seed N] [--sensors-fmu S.fmu]]
        [criteria options]

Scenarios: the case study (60 s, command 50 m from the FMUs' start values) with the Gauss-Seidel
master at h = 1, 10, 50 ms and the Jacobi master at h = 10, 50 ms by default (names gs-1ms, gs-10ms,
gs-50ms, jacobi-10ms, jacobi-50ms; any `gs-<h>ms` or `jacobi-<h>ms` is accepted).
With --sensors SET (a parameter set of the sensors FMU, sensors-typical or sensors-noisy, or a JSON
file) every scenario runs the three-FMU loop plant -> sensors -> controller -> plant
(master.closed_loop's sensors: the sensors' x_measured feed the controller's x), judged on the true
depth and pitch, and the fin by what a servo must follow under noise instead of the two smoothness
criteria of perfect sensors (a fin trimmed near 0 changes sign with any noise left):
  fin-std       std of delta_e over 50-60 s <= the set's goal (sensors-typical 0.05 deg; sensors-noisy: none)
  fin-rate-p99  99th percentile of |d delta_e/dt| after 10 s <= the set's goal (5 deg/s; 15 deg/s)
and settle with the set's goal (0.1 m; 0.15 m); a set given as a JSON file is held to sensors-typical's
goals. Each has an option.

Criteria of each run (the defaults; each has an option):
  settle      max |y_e - y_cmd| over 50-60 s <= 0.1 m
  pitch       max |theta| <= 30 deg
  fin-bound   max |delta_e| <= delta_max (the controller's delta_max, else the plant's, else 30 deg)
  finite      every recorded output finite
  reversals   no sign reversal of delta_e over 50-60 s (samples with |delta_e| <= 1e-6 rad skipped)
  fin-rate    max |d delta_e/dt| after 10 s <= 60 deg/s (finite differences of consecutive samples)
(reversals and fin-rate, or with --sensors fin-std and fin-rate-p99, are the smoothness criteria;
--no-smoothness skips them.)

Variables: the plant's outputs y_e, theta and input delta_e, the controller's output delta_e and its
command input y_cmd (--command-input); every other controller input must be fed by a plant output of
the same name. --map CTRL=PLANT connects controller variable CTRL with plant variable PLANT where the
names differ (the roles above then follow the mapping).

Prints a table (scenario, max |y_e - y_cmd| over the window, max |theta|, reversals/s, max fin rate,
its 99th percentile, pass/fail per criterion) and writes JUnit XML (--junit: one testcase per scenario and criterion).
Exit code: 0 when every criterion passed, 1 when one failed, 2 on an error: a missing variable, an
FMU that returned an error (a one-line message names the FMU, the function or the variable), bad
options; the JUnit XML is written in every case, with an error entry for an error.
"""

import argparse
import math
import os
import re
import socket
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from datetime import datetime, timezone
from types import SimpleNamespace
from typing import Optional

import numpy as np

from . import metrics as mt
from .defaults import (DEFAULT_DELTA_MAX, DEFAULT_SENSOR_GOALS, RATE_AFTER, SENSOR_GOALS, SETTLE_WINDOW,
                       SETTLED_TOLERANCE, SMOOTH_RATE_DEG_S, STOP_TIME, Y_CMD)
from .fmu import FmuError, MissingVariable, start_value
from .master import CONTROLLER_PREFIX, PLANT_PREFIX, closed_loop, connections, sensor_connections

DEFAULT_SCENARIOS = ("gs-1ms", "gs-10ms", "gs-50ms", "jacobi-10ms", "jacobi-50ms")
CRITERIA = ("settle", "pitch", "fin-bound", "finite", "reversals", "fin-rate")
SMOOTHNESS = ("reversals", "fin-rate")
# With --sensors the smoothness pair is judged as under noise (module docstring).
NOISE_SMOOTHNESS = ("fin-std", "fin-rate-p99")
NOISE_CRITERIA = CRITERIA[:4] + NOISE_SMOOTHNESS
THETA_MAX_DEG = 30.0  # the pitch criterion
SUITE = "auv-fmu check"
EXIT_PASSED, EXIT_FAILED, EXIT_ERROR = 0, 1, 2

_MASTER_NAMES = {"gs": "gauss-seidel", "gauss-seidel": "gauss-seidel", "jacobi": "jacobi"}
_SCENARIO_RE = re.compile(r"^(gs|gauss-seidel|jacobi)-(\d+(?:\.\d*)?|\.\d+)ms$")


class CheckError(Exception):
    """A problem that stops the check before or outside a simulation (exit code 2)."""


@dataclass(frozen=True)
class Scenario:
    name: str
    master: str
    step: float  # s


def parse_scenario(name):
    """'gs-10ms' -> Scenario('gs-10ms', 'gauss-seidel', 0.01); also gauss-seidel-<h>ms, jacobi-<h>ms."""
    m = _SCENARIO_RE.match(name.strip().lower())
    if not m:
        raise CheckError(f"unknown scenario {name!r}: expected gs-<h>ms or jacobi-<h>ms, "
                         f"e.g. {', '.join(DEFAULT_SCENARIOS)}")
    master = _MASTER_NAMES[m.group(1)]
    ms = float(m.group(2))
    if not ms > 0:
        raise CheckError(f"scenario {name!r}: the step must be positive")
    short = "gs" if master == "gauss-seidel" else "jacobi"
    return Scenario(f"{short}-{ms:g}ms", master, ms / 1000.0)


@dataclass
class Limits:
    settle_tol: float = SETTLED_TOLERANCE  # m
    window: tuple = SETTLE_WINDOW  # s
    theta_max_deg: float = THETA_MAX_DEG
    delta_max: float = DEFAULT_DELTA_MAX  # rad
    max_reversals_per_s: float = 0.0
    max_rate_deg_s: float = SMOOTH_RATE_DEG_S
    rate_after: float = RATE_AFTER  # s
    smoothness: bool = True
    noise: bool = False  # the loop has sensors: NOISE_CRITERIA instead of CRITERIA
    max_rate_p99_deg_s: float = SENSOR_GOALS[DEFAULT_SENSOR_GOALS]["p99"]
    max_fin_std_deg: Optional[float] = SENSOR_GOALS[DEFAULT_SENSOR_GOALS]["std"]  # None: not judged

    def criteria(self):
        return NOISE_CRITERIA if self.noise else CRITERIA

    def smoothness_criteria(self):
        return NOISE_SMOOTHNESS if self.noise else SMOOTHNESS


def sensor_goals(sensors):
    """The goals {settle, p99, std} of the --sensors argument: a shipped set's, else (a file) sensors-typical's."""
    return SENSOR_GOALS.get(sensors, SENSOR_GOALS[DEFAULT_SENSOR_GOALS])


@dataclass
class Roles:
    """The variables the check reads or sets, by FMU."""
    depth: str = "y_e"  # plant output
    pitch: str = "theta"  # plant output
    fin_in: str = "delta_e"  # plant input
    fin_out: str = "delta_e"  # controller output
    command: str = "y_cmd"  # controller input


@dataclass
class Outcome:
    criterion: str
    status: str  # "pass", "fail" or "skip"
    message: str = ""


@dataclass
class ScenarioResult:
    scenario: Scenario
    seconds: float = 0.0
    figures: Optional[mt.RunFigures] = None  # the run's (None after an error)
    non_finite: list = field(default_factory=list)  # the recorded outputs that went non-finite
    outcomes: list = field(default_factory=list)
    error: str = ""  # the one-line message of an FMU error (then no outcomes)
    error_type: str = ""


# ---------------------------------------------------------------------------
# Set-up: variables, mapping, start values
# ---------------------------------------------------------------------------


def _description(path, role):
    from fmpy import read_model_description

    if not os.path.isfile(path):
        raise CheckError(f"{role} FMU {path} not found")
    try:
        md = read_model_description(path, validate=False)
    except Exception as exc:
        raise CheckError(f"{role} FMU {path}: cannot read its model description: {' '.join(str(exc).split())}") \
            from None
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        raise CheckError(f"{role} FMU {path}: not an FMI 2.0 co-simulation FMU")
    return SimpleNamespace(md=md, variables={v.name: v for v in md.modelVariables},
                           label=f"{role} FMU {os.path.basename(path)}")


def parse_mapping(items):
    mapping = {}
    for item in items or []:
        ctrl, sep, plant = item.partition("=")
        ctrl, plant = ctrl.strip(), plant.strip()
        if not sep or not ctrl or not plant:
            raise CheckError(f"--map {item!r}: expected CONTROLLER_VARIABLE=PLANT_VARIABLE")
        if ctrl in mapping and mapping[ctrl] != plant:
            raise CheckError(f"--map {item!r}: {ctrl} is already mapped to {mapping[ctrl]}")
        mapping[ctrl] = plant
    return mapping


def resolve_roles(plant, ctrl, mapping, command_input):
    """The Roles after the mapping, checked against both model descriptions, and the connections.
    Raises MissingVariable / FmuError with a message naming the FMU and the variable."""
    for c_name, p_name in mapping.items():
        if c_name not in ctrl.variables:
            raise MissingVariable(f"--map {c_name}={p_name}: {ctrl.label} has no variable {c_name!r}")
        if p_name not in plant.variables:
            raise MissingVariable(f"--map {c_name}={p_name}: {plant.label} has no variable {p_name!r}")
    to_ctrl = {p: c for c, p in mapping.items()}
    roles = Roles(depth=mapping.get("y_e", "y_e"), pitch=mapping.get("theta", "theta"),
                  fin_in=mapping.get("delta_e", "delta_e"), fin_out=to_ctrl.get("delta_e", "delta_e"),
                  command=command_input)
    wanted = [(plant, roles.depth, "output", "the depth y_e"), (plant, roles.pitch, "output", "the pitch angle theta"),
              (plant, roles.fin_in, "input", "the fin deflection delta_e"),
              (ctrl, roles.fin_out, "output", "the fin command delta_e"),
              (ctrl, roles.command, "input", "the depth command (--command-input)")]
    for fmu, name, causality, what in wanted:
        v = fmu.variables.get(name)
        if v is None:
            raise MissingVariable(f"{fmu.label} has no variable {name!r} ({what}; --map CTRL=PLANT renames)")
        if v.causality != causality:
            raise FmuError(f"{fmu.label}: {name} ({what}) is {v.causality}, expected {causality}")
        if v.type != "Real":
            raise FmuError(f"{fmu.label}: {name} ({what}) is {v.type}, expected Real")
    try:
        sensors, actuators = connections(plant, ctrl, mapping)
    except ValueError as exc:
        raise FmuError(str(exc)) from None
    if (roles.fin_out, roles.fin_in) not in actuators:
        raise FmuError(f"{ctrl.label}: {roles.fin_out} does not feed the plant's {roles.fin_in} "
                       f"(--map {roles.fin_out}={roles.fin_in} connects them)")
    fed = {c for _, c in sensors}
    for v in ctrl.md.modelVariables:
        if v.causality == "input" and v.name != roles.command and v.name not in fed:
            p_name = mapping.get(v.name, v.name)
            raise MissingVariable(f"{ctrl.label}: input {v.name!r} is not connected: {plant.label} has no output "
                                  f"{p_name!r} (connect it with --map {v.name}=PLANT_OUTPUT)")
    return roles, sensors, actuators


def check_start_values(fmu, values, option):
    for name in values:
        if name not in fmu.variables:
            raise MissingVariable(f"{option}: {fmu.label} has no variable {name!r}")


def default_delta_max(plant, ctrl, plant_start, controller_start):
    """The controller's delta_max (its start value or the one given), else the plant's, else 30 deg."""
    for fmu, given in ((ctrl, controller_start), (plant, plant_start)):
        v = fmu.variables.get("delta_max")
        if v is not None and v.type == "Real":
            value = given.get("delta_max", start_value(v))
            if value is not None:
                return float(value)
    return DEFAULT_DELTA_MAX


# ---------------------------------------------------------------------------
# Judging a run
# ---------------------------------------------------------------------------


def evaluate(result, roles, limits, y_cmd):
    """(RunFigures, names of the non-finite outputs, [Outcome per criterion]) of one closed-loop result."""
    f = mt.judge_run(result["time"], result[PLANT_PREFIX + roles.depth], result[PLANT_PREFIX + roles.pitch],
                     result[CONTROLLER_PREFIX + roles.fin_out], y_cmd, limits.delta_max, limits.window,
                     settle_tol=limits.settle_tol, rate_after=limits.rate_after)
    w0, w1 = f.window
    bad = [name for name, values in result.items() if not np.all(np.isfinite(values))]

    def judge(ok, text):
        return ("pass" if ok else "fail"), text

    err = f.max_err
    out = {
        "settle": judge(f.settled,
                        f"max |y_e - {y_cmd:g}| over {w0:g}-{w1:g} s = "
                        + (f"{err:.4g} m" if err is not None else "n/a (the run does not cover the window)")
                        + f" (limit {limits.settle_tol:g} m)"),
        "pitch": judge(f.max_abs_theta_deg <= limits.theta_max_deg,
                       f"max |theta| = {f.max_abs_theta_deg:.4g} deg (limit {limits.theta_max_deg:g} deg)"),
        "fin-bound": judge(f.max_abs_delta_e_deg <= limits.delta_max * mt.DEG * (1 + 1e-12),
                           f"max |delta_e| = {f.max_abs_delta_e_deg:.6g} deg "
                           f"(limit delta_max = {limits.delta_max * mt.DEG:.6g} deg)"),
        "finite": judge(not bad, "every recorded output finite" if not bad else
                        f"non-finite values in {', '.join(bad[:6])}" + (" ..." if len(bad) > 6 else "")),
        "reversals": judge(f.reversals_per_s <= limits.max_reversals_per_s,
                           f"{f.reversals} sign reversals of delta_e over {w0:g}-{w1:g} s "
                           f"({f.reversals_per_s:.4g}/s; limit {limits.max_reversals_per_s:g}/s)"),
        "fin-rate": judge(f.max_rate_deg_s <= limits.max_rate_deg_s,
                          f"max |d delta_e/dt| after {limits.rate_after:g} s = {f.max_rate_deg_s:.1f} deg/s "
                          f"(limit {limits.max_rate_deg_s:g} deg/s)"),
        "fin-rate-p99": judge(f.rate_p99_deg_s <= limits.max_rate_p99_deg_s,
                              f"99th percentile of |d delta_e/dt| after {limits.rate_after:g} s = "
                              f"{f.rate_p99_deg_s:.2f} deg/s (limit {limits.max_rate_p99_deg_s:g} deg/s)"),
    }
    std_text = f"std of delta_e over {w0:g}-{w1:g} s = {f.delta_e_std_deg:.4f} deg"
    out["fin-std"] = ("skip", std_text + " (no goal for this sensors set; --max-fin-std-deg sets one)") \
        if limits.max_fin_std_deg is None else \
        judge(f.delta_e_std_deg <= limits.max_fin_std_deg, std_text + f" (limit {limits.max_fin_std_deg:g} deg)")
    outcomes = []
    for criterion in limits.criteria():
        status, text = out[criterion]
        if criterion in limits.smoothness_criteria() and not limits.smoothness:
            status, text = "skip", "--no-smoothness (" + text + ")"
        outcomes.append(Outcome(criterion, status, text))
    return f, bad, outcomes


def run_scenario(sc, plant_fmu, controller_fmu, plant_start, controller_start, mapping, roles, limits, y_cmd,
                 sensors_fmu=None, sensors_start=None):
    res = ScenarioResult(sc)
    t0 = time.monotonic()
    try:
        result = closed_loop(plant_fmu, controller_fmu, stop_time=STOP_TIME, step=sc.step, master=sc.master,
                             plant_start=plant_start, controller_start=controller_start, mapping=mapping,
                             sensors=sensors_fmu, sensors_start=sensors_start)
    except Exception as exc:  # an FMI call failed (FmiError), a variable is missing, fmpy raised
        res.error, res.error_type = " ".join(str(exc).split()), type(exc).__name__
    else:
        res.figures, res.non_finite, res.outcomes = evaluate(result, roles, limits, y_cmd)
    res.seconds = time.monotonic() - t0
    return res


# ---------------------------------------------------------------------------
# Reports
# ---------------------------------------------------------------------------


def _num(x, fmt):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def table(results, y_cmd, window=SETTLE_WINDOW, criteria=CRITERIA):
    head = ["scenario", f"max|y_e-{y_cmd:g}| {window[0]:g}-{window[1]:g}s", "max|theta|", "reversals/s",
            "max fin rate", "p99 fin rate", "fin std"] + list(criteria)
    rows = []
    for r in results:
        if r.error:
            rows.append([r.scenario.name, "-", "-", "-", "-", "-", "-"] + ["ERROR"] * len(criteria))
            continue
        f = r.figures
        marks = {"pass": "pass", "fail": "FAIL", "skip": "skip"}
        rows.append([r.scenario.name, _num(f.max_err, ".4f") + " m", _num(f.max_abs_theta_deg, ".2f") + " deg",
                     _num(f.reversals_per_s, ".2f"), _num(f.max_rate_deg_s, ".1f") + " deg/s",
                     _num(f.rate_p99_deg_s, ".1f") + " deg/s", _num(f.delta_e_std_deg, ".3f") + " deg"]
                    + [marks[o.status] for o in r.outcomes])
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(row, widths)).rstrip() for row in [head] + rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def junit_xml(results, setup_error=None, properties=None, stamp=None):
    """The JUnit XML tree: <testsuites><testsuite> with one <testcase> per scenario and criterion
    (a <failure> for a failed criterion, <skipped> for a skipped one), one testcase with an <error>
    for a scenario whose simulation raised, and one "setup" testcase with an <error> when the check
    could not start (setup_error = (type, message))."""
    cases = []  # (classname, name, seconds, kind or None, type, message, text)
    if setup_error:
        cases.append(("check.setup", "setup", 0.0, "error", setup_error[0], setup_error[1], setup_error[1]))
    for r in results:
        classname = f"check.{r.scenario.name}"
        if r.error:
            cases.append((classname, "simulation", r.seconds, "error", r.error_type, r.error,
                          f"{r.scenario.master}, h = {r.scenario.step:g} s: {r.error}"))
            continue
        share = r.seconds / max(len(r.outcomes), 1)
        for o in r.outcomes:
            kind = {"pass": None, "fail": "failure", "skip": "skipped"}[o.status]
            cases.append((classname, o.criterion, share, kind, "CriterionFailed", o.message,
                          f"{r.scenario.master}, h = {r.scenario.step:g} s: {o.message}"))
    counts = {"tests": len(cases), "failures": sum(c[3] == "failure" for c in cases),
              "errors": sum(c[3] == "error" for c in cases), "skipped": sum(c[3] == "skipped" for c in cases)}
    total = sum(c[2] for c in cases)
    root = ET.Element("testsuites", name=SUITE, time=f"{total:.3f}", **{k: str(v) for k, v in counts.items()})
    suite = ET.SubElement(root, "testsuite", name=SUITE, time=f"{total:.3f}",
                          timestamp=stamp or datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%S"),
                          hostname=socket.gethostname(), **{k: str(v) for k, v in counts.items()})
    if properties:
        props = ET.SubElement(suite, "properties")
        for k, v in properties.items():
            ET.SubElement(props, "property", name=k, value=str(v))
    for classname, name, seconds, kind, typ, message, text in cases:
        case = ET.SubElement(suite, "testcase", classname=classname, name=name, time=f"{seconds:.3f}")
        if kind == "skipped":
            ET.SubElement(case, "skipped", message=message)
        elif kind:
            el = ET.SubElement(case, kind, message=message, type=typ)
            el.text = text
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(path, tree):
    if not path:
        return
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tree.write(path, encoding="utf-8", xml_declaration=True)


# ---------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 2)[2])
    ap.add_argument("--plant", required=True, metavar="P.fmu", help="the plant FMU")
    ap.add_argument("--controller", required=True, metavar="C.fmu", help="the controller FMU")
    ap.add_argument("--map", action="extend", nargs="+", default=[], metavar="CTRL=PLANT",
                    help="connect controller variable CTRL with plant variable PLANT (repeatable)")
    ap.add_argument("--command-input", default="y_cmd", help="the controller's depth command input (default y_cmd)")
    ap.add_argument("--command", type=float, default=Y_CMD, help="the depth command [m] (default 50)")
    ap.add_argument("--plant-parameters", metavar="F.json", help="JSON {name: value} of plant start values")
    ap.add_argument("--controller-parameters", metavar="F.json", help="JSON {name: value} of controller start values")
    ap.add_argument("--scenario", action="extend", nargs="+", default=[], metavar="NAME",
                    help=f"scenarios to run (default: {' '.join(DEFAULT_SCENARIOS)})")
    ap.add_argument("--junit", metavar="OUT.xml", help="write JUnit XML here")
    ap.add_argument("--settle-tol", type=float,
                    help="settle: max |y_e - y_cmd| over the window [m] (default 0.1; with --sensors the set's goal)")
    ap.add_argument("--window", type=float, nargs=2, default=list(Limits.window), metavar=("T0", "T1"),
                    help="the settling and reversal window [s] (default 50 60)")
    ap.add_argument("--theta-max-deg", type=float, default=Limits.theta_max_deg, help="pitch: max |theta| (default 30)")
    ap.add_argument("--delta-max-deg", type=float,
                    help="fin-bound: max |delta_e| (default: the controller's delta_max, else the plant's, else 30)")
    ap.add_argument("--max-reversals-per-s", type=float, default=Limits.max_reversals_per_s,
                    help="reversals: sign reversals of delta_e per second over the window (default 0: none)")
    ap.add_argument("--max-rate-deg-s", type=float, default=Limits.max_rate_deg_s,
                    help="fin-rate: max |d delta_e/dt| [deg/s] (default 60)")
    ap.add_argument("--rate-after", type=float, default=Limits.rate_after,
                    help="fin-rate: from this time on [s] (default 10)")
    ap.add_argument("--max-rate-p99-deg-s", type=float,
                    help="fin-rate-p99 (with --sensors): the 99th percentile of |d delta_e/dt| [deg/s] "
                         "(default: the set's goal, 5 for sensors-typical and files, 15 for sensors-noisy)")
    ap.add_argument("--max-fin-std-deg", type=float,
                    help="fin-std (with --sensors): the std of delta_e over the window [deg] "
                         "(default: the set's goal, 0.05 for sensors-typical and files, none for sensors-noisy)")
    ap.add_argument("--no-smoothness", action="store_true",
                    help="skip the smoothness criteria (reversals, fin-rate; with --sensors fin-std, fin-rate-p99)")
    from .util import add_sensors_options

    add_sensors_options(ap)
    return ap.parse_args(argv)


def _load(path, option):
    from .util import load_json

    try:
        return load_json(path)
    except SystemExit as exc:
        raise CheckError(f"{option}: {exc}") from None


def main(argv=None, prog="auv-fmu check"):
    args = parse_args(argv, prog)
    properties = {"plant": os.path.abspath(args.plant), "controller": os.path.abspath(args.controller),
                  "map": " ".join(args.map), "smoothness": str(not args.no_smoothness),
                  "sensors": args.sensors or ""}

    def fail_setup(exc):
        msg = " ".join(str(exc).split())
        print(f"check: {msg}", file=sys.stderr)
        write_junit(args.junit, junit_xml([], (type(exc).__name__, msg), properties))
        return EXIT_ERROR

    try:
        scenarios = [parse_scenario(s) for s in (args.scenario or DEFAULT_SCENARIOS)]
        scenarios = list(dict.fromkeys(scenarios))
        mapping = parse_mapping(args.map)
        plant = _description(args.plant, "plant")
        ctrl = _description(args.controller, "controller")
        roles, _, _ = resolve_roles(plant, ctrl, mapping, args.command_input)
        sensors_fmu, sensors_start = None, None
        if args.sensors:
            from .util import sensors_option

            sensors = _description(args.sensors_fmu, "sensors")
            try:
                sensors_fmu, sensors_start, _ = sensors_option(args)
                sensor_connections(plant, sensors, ctrl, mapping)
            except ValueError as exc:
                raise CheckError(f"--sensors {args.sensors}: {exc}") from None
        elif args.sensors_seed is not None:
            raise CheckError("--sensors-seed needs --sensors SET")
        for option, value in (("--max-rate-p99-deg-s", args.max_rate_p99_deg_s),
                              ("--max-fin-std-deg", args.max_fin_std_deg)):
            if value is not None and not args.sensors:
                raise CheckError(f"{option} needs --sensors SET (without sensors the fin is judged by "
                                 "--max-reversals-per-s and --max-rate-deg-s)")
        plant_start = _load(args.plant_parameters, "--plant-parameters") if args.plant_parameters else {}
        controller_start = _load(args.controller_parameters, "--controller-parameters") \
            if args.controller_parameters else {}
        check_start_values(plant, plant_start, "--plant-parameters")
        check_start_values(ctrl, controller_start, "--controller-parameters")
        controller_start = {roles.command: args.command, **controller_start}
        delta_max = math.radians(args.delta_max_deg) if args.delta_max_deg is not None else \
            default_delta_max(plant, ctrl, plant_start, controller_start)
        if not args.window[1] > args.window[0]:
            raise CheckError("--window T0 T1: T1 must be greater than T0")
    except (CheckError, FmuError) as exc:
        return fail_setup(exc)
    goals = sensor_goals(args.sensors) if sensors_fmu else {"settle": Limits.settle_tol}
    limits = Limits(settle_tol=goals["settle"] if args.settle_tol is None else args.settle_tol,
                    window=tuple(args.window), theta_max_deg=args.theta_max_deg,
                    delta_max=delta_max, max_reversals_per_s=args.max_reversals_per_s,
                    max_rate_deg_s=args.max_rate_deg_s, rate_after=args.rate_after,
                    smoothness=not args.no_smoothness, noise=sensors_fmu is not None)
    if sensors_fmu:
        limits.max_rate_p99_deg_s = goals["p99"] if args.max_rate_p99_deg_s is None else args.max_rate_p99_deg_s
        limits.max_fin_std_deg = goals["std"] if args.max_fin_std_deg is None else args.max_fin_std_deg

    print(f"check: plant {args.plant}, controller {args.controller}"
          + (f", map {' '.join(args.map)}" if args.map else "")
          + f"; {STOP_TIME:g} s, command {args.command:g} m, delta_max {delta_max * mt.DEG:g} deg"
          + ("" if limits.smoothness else "; smoothness not checked (--no-smoothness)")
          + (f"; sensors {args.sensors} (seed {sensors_start.get('seed', '?')}) between plant and controller"
             if sensors_fmu else ""))
    results = []
    for sc in scenarios:
        r = run_scenario(sc, args.plant, args.controller, plant_start, controller_start, mapping, roles, limits,
                         args.command, sensors_fmu, sensors_start)
        results.append(r)
        if r.error:
            print(f"check: {sc.name}: {r.error}", file=sys.stderr)
    print(table(results, args.command, limits.window, limits.criteria()))
    write_junit(args.junit, junit_xml(results, None, properties))

    errors = [r for r in results if r.error]
    failures = [(r, o) for r in results for o in r.outcomes if o.status == "fail"]
    for r, o in failures:
        print(f"FAIL {r.scenario.name} {o.criterion}: {o.message}")
    n = sum(len(r.outcomes) for r in results)
    skipped = sum(o.status == "skip" for r in results for o in r.outcomes)
    verdict = "ERROR" if errors else "FAILED" if failures else "PASSED"
    print(f"check: {verdict}: {len(scenarios)} scenario(s), {n} criteria checked"
          + (f" ({skipped} skipped)" if skipped else "") + f", {len(failures)} failed, {len(errors)} error(s)"
          + (f"; JUnit XML in {args.junit}" if args.junit else ""))
    return EXIT_ERROR if errors else EXIT_FAILED if failures else EXIT_PASSED


if __name__ == "__main__":
    sys.exit(main())
