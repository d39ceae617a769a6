"""Small shared pieces of the command-line tools: default FMU locations, JSON parameter files,
name=value options typed from a model description, CSV output and a progress bar."""

import csv
import json
import os
import sys
import time
import zipfile
from pathlib import Path

from .fmu import convert


def repo_root():
    """The repository this package lives in (an editable install: python/auv_fmu/ of the repo), else
    the current directory."""
    here = Path(__file__).resolve().parents[2]
    return here if (here / "Cargo.toml").is_file() and (here / "packaging").is_dir() else Path.cwd()


def fmu_dir():
    """Where the built FMUs are: $AUV_FMU_DIR, else <repo>/target/fmu."""
    return Path(os.environ.get("AUV_FMU_DIR") or repo_root() / "target" / "fmu")


def default_plant_fmu():
    return str(fmu_dir() / "AuvDepthPlant.fmu")


def default_controller_fmu():
    return str(fmu_dir() / "NnDepthController.fmu")


def default_sensors_fmu():
    return str(fmu_dir() / "AuvSensors.fmu")


BUILD_HINT = "build it with `cargo run --release -p packaging`"


def read_json_set(path):
    """A JSON object {name: value} from path (a parameter set); ValueError with a message otherwise."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read a JSON parameter set: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object {{name: value}}, got {type(data).__name__}")
    return data


def load_json(path):
    """read_json_set, with SystemExit (the message) in place of ValueError: for the tools' options."""
    try:
        return read_json_set(path)
    except ValueError as exc:
        raise SystemExit(str(exc)) from None


PARAMETER_SETS = "resources/parameter-sets/"  # where packaging puts an FMU's parameter sets


def parameter_set(fmu_path, name):
    """The parameter set `name` ({name: value}) shipped in the FMU (resources/parameter-sets/name.json);
    ValueError naming the sets it has when it has no such set."""
    with zipfile.ZipFile(fmu_path) as zf:
        member = f"{PARAMETER_SETS}{name}.json"
        try:
            data = json.loads(zf.read(member))
        except KeyError:
            have = sorted(Path(n).stem for n in zf.namelist() if n.startswith(PARAMETER_SETS) and n.endswith(".json"))
            raise ValueError(f"{fmu_path} has no parameter set {name!r} (it has: {', '.join(have) or 'none'})") \
                from None
    if not isinstance(data, dict):
        raise ValueError(f"{fmu_path}: parameter set {name!r} is not a JSON object")
    return data


def named_or_file_set(fmu_path, name_or_path):
    """A parameter set {name: value}: the JSON file name_or_path when it names a file (or ends in
    .json), else the set of that name the FMU ships (e.g. "sensors-typical"); ValueError otherwise."""
    text = os.fspath(name_or_path)
    if os.path.isfile(text) or text.endswith(".json") or os.sep in text:
        return read_json_set(text)
    if not os.path.isfile(fmu_path):
        raise ValueError(f"{fmu_path} is missing ({BUILD_HINT}); cannot read its parameter set {text!r}")
    return parameter_set(fmu_path, text)


def sensors_parameters(name_or_path, sensors_fmu=None):
    """The sensors' start values {name: value} of a shipped parameter set ("sensors-typical",
    "sensors-noisy") or a JSON file: closed_loop(..., sensors_start={**sensors_parameters(...),
    "seed": 7})."""
    return named_or_file_set(sensors_fmu or default_sensors_fmu(), name_or_path)


def add_sensors_options(ap):
    """The sensors options of the tools: --sensors SET, --sensors-seed N, --sensors-fmu PATH."""
    ap.add_argument("--sensors", metavar="SET",
                    help="put the sensors FMU between plant and controller with this parameter set: the name of "
                         "one it ships (sensors-typical, sensors-noisy) or a JSON file {name: value}")
    ap.add_argument("--sensors-seed", type=int, metavar="N", help="the sensors' seed (default: the set's, else 80)")
    ap.add_argument("--sensors-fmu", default=default_sensors_fmu(), metavar="PATH",
                    help="the sensors FMU (default target/fmu/AuvSensors.fmu)")


def sensors_option(args):
    """(sensors FMU path or None, its start values, the set's tag for file names or "") from
    add_sensors_options' options; ValueError for a set that cannot be read."""
    if not args.sensors:
        if args.sensors_seed is not None:
            raise ValueError("--sensors-seed needs --sensors SET")
        return None, None, ""
    start = dict(sensors_parameters(args.sensors, args.sensors_fmu))
    if not os.path.isfile(args.sensors_fmu):
        raise ValueError(f"the sensors FMU {args.sensors_fmu} is missing: {BUILD_HINT}")
    from fmpy import read_model_description

    md = read_model_description(args.sensors_fmu, validate=False)
    start = check_start_values(start, md, "sensors", f"--sensors {args.sensors}")
    if args.sensors_seed is not None:
        start["seed"] = args.sensors_seed
    elif "seed" not in start:  # its start value, set explicitly (the same bits), so the printouts can name it
        seed = next((v for v in md.modelVariables if v.name == "seed"), None)
        if seed is not None and seed.start is not None:
            start["seed"] = convert(seed, seed.start)
    return args.sensors_fmu, start, Path(args.sensors).stem


def _settable(variables, name, what, source):
    v = variables.get(name)
    if v is None:
        settable = sorted(n for n, x in variables.items() if x.causality in ("parameter", "input"))
        raise ValueError(f"{source}: the {what} has no variable {name!r} "
                         f"(parameters and inputs: {', '.join(settable)})")
    if v.causality not in ("parameter", "input") or v.variability == "constant":
        raise ValueError(f"{source}: {name} is a {v.variability} {v.causality}, not settable")
    return v


def check_start_values(values, md, what, source):
    """{name: value} (e.g. a JSON parameter set) typed per the model description, like
    parse_assignments; ValueError naming source and the variable for an unknown or unsettable name or
    a value of the wrong type."""
    variables = {v.name: v for v in md.modelVariables}
    out = {}
    for name, value in values.items():
        v = _settable(variables, name, what, source)
        try:
            out[name] = convert(v, value)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{source}: {name} is {v.type}: {exc}") from None
    return out


def parse_assignments(items, md, what):
    """['name=value', ...] -> {name: value} typed per the model description (Real -> float,
    Integer/Enumeration -> int, Boolean -> bool, String -> str). Only parameters and inputs
    (variables with a start value the master may set before initialization) are accepted.
    Raises ValueError with a message naming the option."""
    variables = {v.name: v for v in md.modelVariables}
    out = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name:
            raise ValueError(f"--{what} {item!r}: expected name=value")
        v = _settable(variables, name, what, f"--{what} {item!r}")
        try:
            out[name] = convert(v, text)
        except ValueError as exc:
            msg = str(exc)
            if not msg.startswith(name):
                msg = f"{name} is {v.type}: {msg}"
            raise ValueError(f"--{what} {item!r}: {msg}") from None
    return out


def write_csv(path, result, columns):
    """columns of result (dict of equal-length arrays) as CSV, floats written with repr (exact)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in zip(*(result[c] for c in columns)):
            w.writerow([repr(float(x)) for x in row])


def is_terminal(stream):
    """Whether stream is a terminal (a progress bar redraws itself there with \\r; in a log it would
    leave one frame per redraw)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):  # no isatty, or a closed stream
        return False


class ProgressBar:
    """A textual bar on stderr: on a terminal redrawn in place when the fraction crosses a multiple of
    2 %; on anything else (a log, a pipe) one line when it starts and one when it ends."""

    def __init__(self, label, width=40, stream=None):
        self.label, self.width, self.stream = label, width, stream or sys.stderr
        self.tty = is_terminal(self.stream)
        self.shown = -1
        self.t0 = time.monotonic()

    def __call__(self, fraction):
        pct = int(fraction * 100 + 1e-9) // 2 * 2
        if pct == self.shown:
            return
        first = self.shown < 0
        self.shown = pct
        elapsed = time.monotonic() - self.t0
        if not self.tty:
            if first:
                self.stream.write(f"{self.label}: started\n")
                self.stream.flush()
            return
        filled = self.width * pct // 100
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {pct:3d} % {elapsed:6.1f} s")
        self.stream.flush()

    def close(self):
        if self.shown >= 0:
            if self.tty:
                self.stream.write("\n")
            else:
                self.stream.write(f"{self.label}: {self.shown} % after {time.monotonic() - self.t0:.1f} s\n")
            self.stream.flush()
