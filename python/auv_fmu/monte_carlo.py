"""Monte Carlo robustness study of the depth loop: many random vehicles, the 60 s case study each.

The base vehicle is the plant FMU's parameter set forward-plane.json (--vehicle forward, the
defaults) or stern-plane.json (--vehicle stern: only the plane's force coefficient k29 differs), plus
fin-servo.json's values (tau_delta, delta_rate_max) with --fin-servo. Each run scales every plant
coefficient k that is nonzero by default (k11, k18, k21, k22, k232, k29, k31, k32, k37, k39) by its
own factor drawn from U[1 - spread, 1 + spread] (k = the base vehicle's value times the factor), sets
the constant disturbances k28 ~ U[-0.5, 0.5] and k38 ~ U[-0.2, 0.2] (0 by default), co-simulates the
paper's case study (auv_fmu.case_study's start values, 60 s, Gauss-Seidel, h = 10 ms) with
target/fmu/AuvDepthPlant.fmu and target/fmu/NnDepthController.fmu (the controller's defaults, the
pitch cascade, or --controller-parameters FILE.json and --controller NAME=VALUE over them), and
records: settled (|y_e - y_cmd| <= 0.1 m over 50-60 s, y_cmd = 50 m), the final error
y_e(60 s) - y_cmd, max |theta|, max |delta_e| and the smoothness of the fin command delta_e
(auv_fmu.metrics.judge_run): sign reversals/s and share at +-delta_max over 50-60 s, max fin command rate
after 10 s, smooth (<= 1 reversal/s and <= 60 deg/s). A run that raises counts as neither settled
nor smooth; its message goes into the CSV and the study goes on.

With --sensors SET (a parameter set of the sensors FMU, sensors-typical or sensors-noisy, or a JSON
file) every run has the sensors FMU between plant and controller (master.closed_loop's sensors), with
its own sensors seed sensors_seed(study seed, run index) (the first 31 bits of SHA-256 of
"<seed>:<index>"), so run i has the same vehicle and the same noise whatever the number of runs,
workers or the scheduling. The judging is of the true depth; the CSV adds the sensors_seed column, and
the summary the share of runs within 0.1 m with a fin command rate p99 after 10 s <= 10 deg/s (every
run's p99 and delta_e std over 50-60 s are in the CSV in any case).

All random numbers are drawn up front in this process from numpy.random.default_rng(seed): one
row of 12 uniforms per run (the 10 factors in the order above, then k28, then k38), so run i is
the same vehicle whatever the number of runs, workers or the scheduling, and has the same factors
and disturbances whatever --vehicle and --fin-servo.

The runs execute on Dask distributed: a LocalCluster of W single-threaded worker processes, or
the existing cluster at --scheduler ADDRESS (the FMUs, and this package where a worker lacks it,
are shipped to its workers). Each worker thread keeps one plant and one controller instance (extracted once per
worker) and reuses them across runs with fmi2Reset; each run is master.closed_loop (Gauss-Seidel)
recording only what the study needs.

Writes to --out (default out/monte_carlo):
  runs.csv         one row per run: run index, factors, disturbances, settled, errors, max |theta|,
                   max |delta_e|, reversals/s, share at the limit, max fin rate, smooth, message
  monte_carlo.png  pass (settled and smooth) / fail over the two drawn quantities most correlated
                   with failure, and a histogram of |final error| (log axis)
and prints a summary (settled %, smooth %, both %, worst final error, worst fin rate, max |theta|,
max |delta_e|, runs/s, wall time, workers, options). A progress bar goes to stderr. Exit code 0
when the study completed (whatever the pass rate), 2 on bad options.

Usage: python -m auv_fmu monte-carlo --runs 1000 --spread 0.3 --seed 1 --workers 2
           [--vehicle forward|stern] [--fin-servo] [--scheduler tcp://HOST:PORT]
           [--controller-parameters target/fmu/parameter-sets/NnDepthController/paper-law.json]
           [--controller NAME=VALUE ...] [--plant NAME=VALUE ...] [--out DIR] [--batch-size B] [--step 0.01]
           [--sensors sensors-typical|sensors-noisy|FILE.json] [--sensors-fmu PATH]
"""

import argparse
import atexit
import csv
import hashlib
import itertools
import math
import os
import shutil
import sys
import tempfile
import threading
import time
import zipfile

import numpy as np
from distributed import WorkerPlugin

from . import metrics as mt
from .defaults import (CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT, DEFAULT_DELTA_MAX, DEFAULT_STEP, FIN_SERVO, RATE_AFTER,
                       SETTLE_WINDOW, SETTLED_TOLERANCE, SMOOTH_RATE_DEG_S, SMOOTH_REVERSALS_PER_S, STOP_TIME, VEHICLES)
from .figures import plot_monte_carlo
from .fmu import FmiError, Slave
from .master import CONTROLLER_PREFIX, PLANT_PREFIX, closed_loop
from .util import (BUILD_HINT, check_start_values, default_controller_fmu, default_plant_fmu,  # noqa: F401
                   default_sensors_fmu, is_terminal, load_json, parameter_set, parse_assignments, sensors_parameters)

DEFAULT_PLANT_FMU = default_plant_fmu()
DEFAULT_CONTROLLER_FMU = default_controller_fmu()
DEFAULT_SENSORS_FMU = default_sensors_fmu()
P99_LIMIT_DEG_S = 10.0  # deg/s: the summary's share of runs whose fin command rate p99 after 10 s is at most this
DISTURBANCES = (("k28", -0.5, 0.5), ("k38", -0.2, 0.2))  # (name, low, high): constant, drawn per run
RECORD = (PLANT_PREFIX + "y_e", PLANT_PREFIX + "theta", CONTROLLER_PREFIX + "delta_e")  # what a run needs
# runs.csv's columns of a run's figures: column -> the field of metrics.RunFigures
OUTCOME_FIELDS = {"settled": "settled", "final_error_m": "final_error", "max_err_50_60_m": "max_err",
                  "max_abs_theta_deg": "max_abs_theta_deg", "max_abs_delta_e_deg": "max_abs_delta_e_deg",
                  "reversals_per_s": "reversals_per_s", "saturated_share": "saturated_share",
                  "max_rate_deg_s": "max_rate_deg_s", "smooth": "smooth", "rate_p99_deg_s": "rate_p99_deg_s",
                  "delta_e_std_deg": "delta_e_std_deg"}
OUTCOME_COLUMNS = list(OUTCOME_FIELDS)


# ---------------------------------------------------------------------------
# Model descriptions, options, draws (client side)
# ---------------------------------------------------------------------------


def _start(md, name):
    """The start value of md's variable name as a float (None if it has none or no such variable)."""
    for v in md.modelVariables:
        if v.name == name:
            return float(v.start) if v.start is not None else None
    return None


def scaled_coefficients(plant_md):
    """Names of the plant's coefficients k<digits> whose default start value is nonzero, in the
    model description's order, minus the disturbances (k28, k38)."""
    disturbed = {name for name, _, _ in DISTURBANCES}
    names = []
    for v in plant_md.modelVariables:
        if (v.name.startswith("k") and v.name[1:].isdigit() and v.name not in disturbed
                and v.start is not None and float(v.start) != 0.0):
            names.append(v.name)
    return names


def draw_runs(n_runs, spread, seed, coefficient_names):
    """The study's random numbers, all drawn here from default_rng(seed): one row of uniforms per
    run (the factors in coefficient_names' order, then each disturbance in DISTURBANCES' order).
    Returns (factors (n, nk), disturbances (n, nd)); run i does not depend on n_runs."""
    nk, nd = len(coefficient_names), len(DISTURBANCES)
    u = np.random.default_rng(seed).random((n_runs, nk + nd))
    factors = (1.0 - spread) + (2.0 * spread) * u[:, :nk]
    lows = np.array([lo for _, lo, _ in DISTURBANCES])
    highs = np.array([hi for _, _, hi in DISTURBANCES])
    disturbances = lows + (highs - lows) * u[:, nk:]
    return factors, disturbances


def sensors_seed(study_seed, index):
    """The sensors' seed of run index of the study with seed study_seed: the first 4 bytes of
    SHA-256("<study_seed>:<index>") as a little-endian integer, top bit cleared (a non-negative
    Integer); a function of the two alone, so each run's noise does not depend on the scheduling."""
    digest = hashlib.sha256(f"{int(study_seed)}:{int(index)}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def run_plant_start(base_plant, nominal, coefficient_names, factors_row, disturbances_row):
    """The plant start values of one run: the base ones, each scaled k = nominal * factor, and
    the disturbances."""
    start = dict(base_plant)
    for name, factor in zip(coefficient_names, factors_row):
        start[name] = nominal[name] * float(factor)
    for (name, _, _), value in zip(DISTURBANCES, disturbances_row):
        start[name] = float(value)
    return start


# ---------------------------------------------------------------------------
# Worker side: FMU instances kept per thread and reused with fmi2Reset
# ---------------------------------------------------------------------------

_LOCK = threading.Lock()
_FMU_DIRS = {}  # study key -> (plant_dir, plant_md, controller_dir, controller_md), extracted once per process
_TEMP_DIRS = []  # (study key, dir) extracted by this process without a plugin (removed at exit)
_TLS = threading.local()  # .pairs: {study key: _Pair}
_ALL_PAIRS = []  # (study key, _Pair) of this process, to free them at teardown
_names = itertools.count()


class _Pair:
    """A plant and a controller instance (Slaves on the extracted FMUs), and a sensors instance when
    the study has sensors, reused across runs."""

    def __init__(self, plant_dir, plant_md, controller_dir, controller_md, sensors_dir=None, sensors_md=None):
        self.dirs = (plant_dir, plant_md, controller_dir, controller_md, sensors_dir, sensors_md)
        self.plant = self.ctrl = self.sensors = None
        self._make()

    def _make(self):
        plant_dir, plant_md, controller_dir, controller_md, sensors_dir, sensors_md = self.dirs
        self.free()
        self.plant = Slave(plant_dir, plant_md, instance_name=f"plant-{os.getpid()}-{next(_names)}", role="plant")
        self.ctrl = Slave(controller_dir, controller_md, instance_name=f"controller-{os.getpid()}-{next(_names)}",
                          role="controller")
        if sensors_dir is not None:
            self.sensors = Slave(sensors_dir, sensors_md, instance_name=f"sensors-{os.getpid()}-{next(_names)}",
                                 role="sensors")
        self.fresh = True

    def instances(self):
        return [inst for inst in (self.plant, self.ctrl, self.sensors) if inst is not None]

    def free(self):
        for inst in self.instances():
            try:
                inst.free()
            except Exception:
                pass
        self.plant = self.ctrl = self.sensors = None

    def prepare(self):
        """fmi2Reset each (back to Instantiated, default values); a fresh pair needs none, and a
        pair whose reset fails is replaced by new instances."""
        if not self.fresh:
            try:
                for inst in self.instances():
                    inst.reset()
            except FmiError:
                self._make()
        self.fresh = False
        for inst in self.instances():
            inst.forget_messages()


def run_outcome(result, y_cmd, delta_max=DEFAULT_DELTA_MAX):
    """The study's record of one simulation result (closed_loop's, with at least RECORD): its
    metrics.judge_run figures over 50-60 s as runs.csv's columns (OUTCOME_FIELDS)."""
    f = mt.judge_run(result["time"], result[PLANT_PREFIX + "y_e"], result[PLANT_PREFIX + "theta"],
                     result[CONTROLLER_PREFIX + "delta_e"], y_cmd, delta_max, SETTLE_WINDOW)
    return {column: getattr(f, name) for column, name in OUTCOME_FIELDS.items()}


def _extract_once(key, plant_fmu, controller_fmu, sensors_fmu=None):
    """The study's FMUs extracted in this process: by the plugin, or else here from the paths."""
    with _LOCK:
        if key not in _FMU_DIRS:
            from fmpy import extract, read_model_description

            tmp = tempfile.mkdtemp(prefix="monte_carlo_fmus_")
            _TEMP_DIRS.append((key, tmp))
            _FMU_DIRS[key] = _extract_pair(tmp, plant_fmu, controller_fmu, extract, read_model_description,
                                           sensors_fmu)
        return _FMU_DIRS[key]


@atexit.register
def _remove_temp_dirs():
    for _, tmp in _TEMP_DIRS:
        shutil.rmtree(tmp, ignore_errors=True)


def _extract_pair(directory, plant_fmu, controller_fmu, extract, read_model_description, sensors_fmu=None):
    """(plant dir, md, controller dir, md, sensors dir or None, md or None)."""
    dirs = []
    for fmu, sub in ((plant_fmu, "plant"), (controller_fmu, "controller"), (sensors_fmu, "sensors")):
        if fmu is None:
            dirs.append((None, None))
            continue
        target = os.path.join(directory, sub)
        os.makedirs(target, exist_ok=True)
        dirs.append((extract(fmu, unzipdir=target), read_model_description(fmu, validate=False)))
    return tuple(x for pair in dirs for x in pair)


def _pair_for(key, plant_fmu, controller_fmu, sensors_fmu=None):
    pairs = getattr(_TLS, "pairs", None)
    if pairs is None:
        pairs = _TLS.pairs = {}
    pair = pairs.get(key)
    if pair is None or pair.plant is None:  # none yet, or freed by free_all
        pair = pairs[key] = _Pair(*_extract_once(key, plant_fmu, controller_fmu, sensors_fmu))
        with _LOCK:
            _ALL_PAIRS.append((key, pair))
    return pair


def run_batch(runs, study, plant_fmu, controller_fmu, controller_start, y_cmd, stop_time=STOP_TIME, step=DEFAULT_STEP,
              delta_max=DEFAULT_DELTA_MAX, sensors_fmu=None):
    """Simulate [(run index, plant start values), ...] on this thread's reused pair of instances,
    or [(run index, plant start values, sensors start values), ...] with the sensors FMU sensors_fmu
    between plant and controller. Returns [(run index, outcome dict with "error": "" or the message,
    and "cpu_s": the thread's CPU time for the run), ...]; never raises for a failing run."""
    pair = _pair_for(study, plant_fmu, controller_fmu, sensors_fmu)
    out = []
    for index, plant_start, *sensors_start in runs:
        cpu0 = time.thread_time()
        try:
            pair.prepare()
            result = closed_loop(pair.plant, pair.ctrl, stop_time=stop_time, step=step, master="gauss-seidel",
                                 plant_start=plant_start, controller_start=controller_start, record=RECORD,
                                 sensors=pair.sensors, sensors_start=sensors_start[0] if sensors_start else None)
            outcome = run_outcome(result, y_cmd, delta_max)
            outcome["error"] = ""
        except Exception as exc:  # the run failed: recorded, not settled; the next run resets
            outcome = failed_outcome(f"{type(exc).__name__}: {exc}")
        outcome["cpu_s"] = time.thread_time() - cpu0
        out.append((index, outcome))
    return out


def failed_outcome(message):
    """The record of a run that raised: neither settled nor smooth, every figure nan, the message."""
    outcome = {column: float("nan") for column in OUTCOME_COLUMNS}
    outcome.update(settled=False, smooth=False, error=" ".join(str(message).split()))
    return outcome


def free_all(key=None):
    """Free the instances this process made for the study key (all studies: None), and forget
    their extraction (removing the dirs this process made itself)."""
    with _LOCK:
        pairs = [p for k, p in _ALL_PAIRS if key is None or k == key]
        _ALL_PAIRS[:] = [(k, p) for k, p in _ALL_PAIRS if not (key is None or k == key)]
        for k, tmp in list(_TEMP_DIRS):
            if key is None or k == key:
                shutil.rmtree(tmp, ignore_errors=True)
                _TEMP_DIRS.remove((k, tmp))
        for k in list(_FMU_DIRS):
            if key is None or k == key:
                del _FMU_DIRS[k]
    for pair in pairs:
        pair.free()  # a thread that still holds it makes a new pair on its next batch


class FmuPlugin(WorkerPlugin):
    """Ships the two FMUs to every worker (also ones that join later) and extracts them once into
    the worker's local directory; frees the worker's instances when it closes."""

    def __init__(self, key, plant_bytes, controller_bytes, sensors_bytes=None):
        self.key = key
        self.name = f"auv-monte-carlo-fmus-{key}"
        self.plant_bytes = plant_bytes
        self.controller_bytes = controller_bytes
        self.sensors_bytes = sensors_bytes

    def setup(self, worker):
        from fmpy import extract, read_model_description

        directory = os.path.join(worker.local_directory, self.name)
        os.makedirs(directory, exist_ok=True)
        paths = []
        for data, fname in ((self.plant_bytes, "AuvDepthPlant.fmu"), (self.controller_bytes, "NnDepthController.fmu"),
                            (self.sensors_bytes, "AuvSensors.fmu")):
            if data is None:
                paths.append(None)
                continue
            path = os.path.join(directory, fname)
            with open(path, "wb") as f:
                f.write(data)
            paths.append(path)
        dirs = _extract_pair(directory, paths[0], paths[1], extract, read_model_description, paths[2])
        with _LOCK:
            _FMU_DIRS[self.key] = dirs

    def teardown(self, worker):
        free_all(self.key)
        shutil.rmtree(os.path.join(worker.local_directory, self.name), ignore_errors=True)


# ---------------------------------------------------------------------------
# Client side: cluster, progress, CSV, figure, summary
# ---------------------------------------------------------------------------


class Progress:
    """A textual bar on stderr: runs done, elapsed time, runs/s; on a terminal redrawn in place at most
    5 times a second, on anything else (a log) one line at the start and one at the end."""

    def __init__(self, total, width=30, stream=None):
        self.total, self.width, self.stream = total, width, stream or sys.stderr
        self.done = 0
        self.t0 = time.monotonic()
        self.tty = is_terminal(self.stream)
        self.last_draw = -1.0
        self.ended = False
        self.draw(force=True)

    def update(self, k):
        self.done += k
        self.draw(force=self.done >= self.total)

    def draw(self, force=False):
        now = time.monotonic()
        if not force and (not self.tty or now - self.last_draw < 0.2):
            return
        if not self.tty and self.ended:
            return
        self.last_draw = now
        self.ended = self.done >= self.total
        elapsed = now - self.t0
        filled = self.width * self.done // max(self.total, 1)
        rate = self.done / elapsed if elapsed > 0 else 0.0
        line = (f"monte carlo [{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} runs "
                f"{elapsed:6.1f} s {rate:5.1f} runs/s")
        self.stream.write(("\r" + line) if self.tty else (line + "\n"))
        self.stream.flush()

    def close(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def chunks(items, size):
    return [items[i:i + size] for i in range(0, len(items), size)]


def _ship_package(client):
    """Make this package importable on an external cluster's workers that lack it (a zip of it,
    uploaded with client.upload_file)."""
    def has_package():
        import importlib.util

        return importlib.util.find_spec("auv_fmu") is not None

    if all(client.run(has_package).values()):
        return
    here = os.path.dirname(os.path.abspath(__file__))
    tmp = tempfile.mkdtemp(prefix="auv_fmu_zip_")
    try:
        path = os.path.join(tmp, "auv_fmu.zip")
        with zipfile.ZipFile(path, "w") as zf:
            for name in sorted(os.listdir(here)):
                if name.endswith(".py"):
                    zf.write(os.path.join(here, name), f"auv_fmu/{name}")
        client.upload_file(path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def execute(client, batches, key, args, controller_start, y_cmd, progress, delta_max=DEFAULT_DELTA_MAX):
    """Submit the batches, collect [(run index, outcome)]; a batch whose task fails (e.g. a worker
    died) records its runs as failed with the task's error."""
    from distributed import as_completed

    futures = client.map(run_batch, batches, study=key, plant_fmu=os.path.abspath(args.plant_fmu),
                         controller_fmu=os.path.abspath(args.controller_fmu), controller_start=controller_start,
                         y_cmd=y_cmd, stop_time=STOP_TIME, step=args.step, delta_max=delta_max,
                         sensors_fmu=os.path.abspath(args.sensors_fmu) if args.sensors else None, pure=False)
    batch_of = {f.key: b for f, b in zip(futures, batches)}
    results = []
    for future in as_completed(futures):
        batch = batch_of[future.key]
        try:
            rows = future.result()
        except Exception as exc:
            rows = [(index, failed_outcome(f"task failed: {type(exc).__name__}: {exc}")) for index, _ in batch]
        results.extend(rows)
        progress.update(len(rows))
        future.release()
    return results


def worker_count(client):
    info = client.scheduler_info()
    workers = info.get("workers", {})
    return len(workers), sum(int(w.get("nthreads", 1)) for w in workers.values())


def point_biserial(x, passed):
    """Pearson correlation between x and the 0/1 outcome (nan when either is constant)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(passed, dtype=float)
    if len(x) < 2 or np.std(x) == 0 or np.std(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def ranking(columns, table, passed):
    """[(|r|, r, column)] sorted by |point-biserial correlation with settled|, largest first."""
    ranked = []
    for col in columns:
        r = point_biserial(table[col], passed)
        ranked.append((0.0 if math.isnan(r) else abs(r), r, col))
    ranked.sort(key=lambda x: -x[0])
    return ranked


def _fmt(value):
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def write_runs_csv(path, header, rows):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([_fmt(row[c]) for c in header])


def parse_args(argv=None, prog=None):
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="--controller/--plant: name=value start values, typed per the FMU's "
                                        "model description (Real, Integer, Boolean true/false), applied over "
                                        "the case study's and --controller-parameters; the controller's default "
                                        "is the pitch cascade (paper-law.json: the paper's depth law).")
    ap.add_argument("--runs", type=int, default=100, help="number of random vehicles (default 100)")
    ap.add_argument("--spread", type=float, default=0.3, help="factors ~ U[1-spread, 1+spread] (default 0.3)")
    ap.add_argument("--seed", type=int, default=0, help="seed of numpy.random.default_rng (default 0)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler (then --workers is ignored)")
    ap.add_argument("--vehicle", choices=sorted(VEHICLES), default="forward",
                    help="the base vehicle: the plant FMU's parameter set forward-plane (default) or stern-plane")
    ap.add_argument("--fin-servo", action="store_true",
                    help="add the plant FMU's parameter set fin-servo (tau_delta, delta_rate_max) to every run")
    ap.add_argument("--controller-parameters", metavar="FILE.json",
                    help="JSON {name: value} of controller start values, e.g. "
                         "target/fmu/parameter-sets/NnDepthController/paper-law.json")
    ap.add_argument("--controller", action="append", default=[], metavar="NAME=VALUE",
                    help="controller start value over --controller-parameters, e.g. sigma=0.1 (repeatable)")
    ap.add_argument("--plant", action="append", default=[], metavar="NAME=VALUE",
                    help="plant start value (repeatable); a scaled k's value is its nominal one")
    ap.add_argument("--out", default=os.path.join("out", "monte_carlo"), help="output directory")
    ap.add_argument("--batch-size", type=int, default=None,
                    help="runs per Dask task (default: about 8 tasks per worker, at most 25 runs each)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="communication step [s] (default 0.01)")
    ap.add_argument("--plant-fmu", default=DEFAULT_PLANT_FMU)
    ap.add_argument("--controller-fmu", default=DEFAULT_CONTROLLER_FMU)
    ap.add_argument("--sensors", metavar="SET",
                    help="put the sensors FMU between plant and controller with this parameter set (sensors-typical, "
                         "sensors-noisy or a JSON file); each run's seed is sensors_seed(--seed, run index)")
    ap.add_argument("--sensors-fmu", default=DEFAULT_SENSORS_FMU, metavar="PATH",
                    help="the sensors FMU (default target/fmu/AuvSensors.fmu)")
    return ap.parse_args(argv)


def main(argv=None, prog="auv-fmu monte-carlo"):
    t_start = time.monotonic()
    args = parse_args(argv, prog)
    from fmpy import read_model_description

    def bad(msg):
        print(f"monte_carlo: {msg}", file=sys.stderr)
        return 2

    if args.runs < 1:
        return bad("--runs must be at least 1")
    if not (0.0 <= args.spread < 1.0):
        return bad("--spread must be in [0, 1)")
    if args.scheduler is None and args.workers < 1:
        return bad("--workers must be at least 1")
    if args.batch_size is not None and args.batch_size < 1:
        return bad("--batch-size must be at least 1")
    for path, what in ((args.plant_fmu, "plant"), (args.controller_fmu, "controller")):
        if not os.path.isfile(path):
            return bad(f"the {what} FMU {path} is missing: {BUILD_HINT}")
    plant_md = read_model_description(args.plant_fmu, validate=False)
    controller_md = read_model_description(args.controller_fmu, validate=False)
    try:
        plant_opts = parse_assignments(args.plant, plant_md, "plant")
        controller_opts = parse_assignments(args.controller, controller_md, "controller")
        vehicle = check_start_values(parameter_set(args.plant_fmu, VEHICLES[args.vehicle]), plant_md, "plant",
                                     f"--vehicle {args.vehicle}")
        servo = check_start_values(parameter_set(args.plant_fmu, FIN_SERVO), plant_md, "plant", "--fin-servo") \
            if args.fin_servo else {}
        controller_file = {}
        if args.controller_parameters:
            controller_file = check_start_values(load_json(args.controller_parameters), controller_md, "controller",
                                                 f"--controller-parameters {args.controller_parameters}")
        sensors_base = None
        if args.sensors:
            if not os.path.isfile(args.sensors_fmu):
                return bad(f"the sensors FMU {args.sensors_fmu} is missing: {BUILD_HINT}")
            sensors_md = read_model_description(args.sensors_fmu, validate=False)
            sensors_base = check_start_values(sensors_parameters(args.sensors, args.sensors_fmu), sensors_md,
                                              "sensors", f"--sensors {args.sensors}")
    except (ValueError, OSError, zipfile.BadZipFile) as exc:
        return bad(str(exc))
    except SystemExit as exc:  # load_json: an unreadable file
        return bad(str(exc))
    drawn = [name for name, _, _ in DISTURBANCES if name in plant_opts]
    if drawn:
        return bad(f"--plant {', '.join(drawn)}: drawn by the study, cannot be set")

    # the factors scale the base vehicle's coefficients; which ones are scaled (and so the draws) does not
    # depend on the vehicle: the plant's nonzero defaults
    coefficient_names = scaled_coefficients(plant_md)
    base_plant = dict(CASE_STUDY_PLANT)
    base_plant.update(vehicle)
    base_plant.update(servo)
    base_plant.update(plant_opts)
    nominal = {name: float(base_plant[name]) if name in base_plant else float(_start(plant_md, name))
               for name in coefficient_names}
    controller_start = dict(CASE_STUDY_CONTROLLER)
    controller_start.update(controller_file)
    controller_start.update(controller_opts)
    y_cmd = float(controller_start["y_cmd"])
    delta_max = float(controller_start.get("delta_max", _start(controller_md, "delta_max") or DEFAULT_DELTA_MAX))

    factors, disturbances = draw_runs(args.runs, args.spread, args.seed, coefficient_names)
    runs = [(i, run_plant_start(base_plant, nominal, coefficient_names, factors[i], disturbances[i]))
            for i in range(args.runs)]
    seeds = [sensors_seed(args.seed, i) for i in range(args.runs)] if sensors_base is not None else None
    if seeds is not None:
        runs = [(i, plant_start, dict(sensors_base, seed=seeds[i])) for i, plant_start in runs]

    with open(args.plant_fmu, "rb") as f:
        plant_bytes = f.read()
    with open(args.controller_fmu, "rb") as f:
        controller_bytes = f.read()
    sensors_bytes = None
    if sensors_base is not None:
        with open(args.sensors_fmu, "rb") as f:
            sensors_bytes = f.read()
    key = hashlib.sha256(plant_bytes + b"\0" + controller_bytes + b"\0" + (sensors_bytes or b"")).hexdigest()[:16]

    from distributed import Client, LocalCluster

    cluster = None
    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=30)
        except (OSError, TimeoutError) as exc:
            return bad(f"cannot connect to the scheduler {args.scheduler}: {exc}")
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    plugin = FmuPlugin(key, plant_bytes, controller_bytes, sensors_bytes)
    try:
        if args.scheduler:
            _ship_package(client)
        client.register_plugin(plugin)
        n_workers, n_threads = worker_count(client)
        if n_threads < 1:
            client.wait_for_workers(1, timeout=60)
            n_workers, n_threads = worker_count(client)
        size = args.batch_size or max(1, min(25, math.ceil(args.runs / (8 * max(n_threads, 1)))))
        batches = chunks(runs, size)
        t_ready = time.monotonic()
        progress = Progress(args.runs)
        try:
            results = execute(client, batches, key, args, controller_start, y_cmd, progress, delta_max)
        finally:
            progress.close()
        t_done = time.monotonic()
    finally:
        if args.scheduler:
            try:
                client.unregister_worker_plugin(plugin.name)
            except Exception:
                pass
        client.close()
        if cluster is not None:
            cluster.close()

    outcomes = dict(results)
    factor_cols = [f"factor_{name}" for name in coefficient_names]
    dist_cols = [name for name, _, _ in DISTURBANCES]
    seed_cols = ["sensors_seed"] if seeds is not None else []
    result_cols = OUTCOME_COLUMNS + ["error"]
    header = ["run"] + factor_cols + dist_cols + seed_cols + result_cols
    rows = []
    for i in range(args.runs):
        row = {"run": i}
        row.update({c: float(factors[i, j]) for j, c in enumerate(factor_cols)})
        row.update({c: float(disturbances[i, j]) for j, c in enumerate(dist_cols)})
        if seeds is not None:
            row["sensors_seed"] = seeds[i]
        outcome = outcomes.get(i) or failed_outcome("no result")
        row.update({c: outcome[c] for c in result_cols})
        rows.append(row)

    os.makedirs(args.out, exist_ok=True)
    csv_path = os.path.join(args.out, "runs.csv")
    write_runs_csv(csv_path, header, rows)

    settled = np.array([r["settled"] for r in rows], dtype=bool)
    smooth = np.array([r["smooth"] for r in rows], dtype=bool)
    both = settled & smooth
    errored = np.array([bool(r["error"]) for r in rows], dtype=bool)
    numeric = ["final_error_m", "max_err_50_60_m", "max_abs_theta_deg", "max_abs_delta_e_deg", "reversals_per_s", "saturated_share",
               "max_rate_deg_s", "rate_p99_deg_s", "delta_e_std_deg"]
    table = {c: np.array([r[c] for r in rows], dtype=float) for c in factor_cols + dist_cols + numeric}
    ranked = ranking(factor_cols + dist_cols, table, both)
    vehicle_text = f"{args.vehicle} ({VEHICLES[args.vehicle]}.json)" + (
        f" + fin servo ({FIN_SERVO}.json: " + ", ".join(f"{k} {v:g}" for k, v in servo.items()) + ")"
        if servo else ", no fin servo")
    controller_text = " ".join(([os.path.basename(args.controller_parameters)] if args.controller_parameters else [])
                               + [f"--controller {x}" for x in args.controller]) or "defaults (pitch cascade)"
    sensors_text = f"{args.sensors} (seed per run: sensors_seed({args.seed}, run))" if args.sensors else \
        "none (the controller reads the true outputs)"
    options = f"vehicle {args.vehicle}{' + fin servo' if servo else ''}; controller {controller_text}" + (
        "; " + " ".join(f"--plant {x}" for x in args.plant) if args.plant else "") + (
        f"; sensors {args.sensors}" if args.sensors else "")
    p99_ok = table["rate_p99_deg_s"] <= P99_LIMIT_DEG_S
    settled_p99 = settled & p99_ok
    png_path = os.path.join(args.out, "monte_carlo.png")
    plot_monte_carlo(png_path, table, both, errored, ranked,
                     f"Monte Carlo: {args.runs} runs, spread {args.spread:g}, seed {args.seed}, "
                     f"{int(settled.sum())} settled, {int(smooth.sum())} smooth, {int(both.sum())} both\n{options}",
                     SETTLED_TOLERANCE, settled=settled)
    t_end = time.monotonic()

    compute = t_done - t_ready
    cpu = sum(o.get("cpu_s", 0.0) for o in outcomes.values())
    wall = t_end - t_start
    where = f"scheduler {args.scheduler}" if args.scheduler else "LocalCluster"

    def share(mask, what):
        return f"{int(mask.sum())}/{args.runs} {what} ({100.0 * mask.mean():.1f} %)"

    def worst(col, unit, digits=3, absolute=False, scale=1.0):
        x = table[col] * scale
        x = np.abs(x) if absolute else x
        ok = np.isfinite(x)
        if not ok.any():
            return "n/a"
        i = int(np.nanargmax(np.where(ok, x, -np.inf)))
        return f"{x[i]:.{digits}g} {unit} (run {i})"

    def correlated(outcome, what):
        r = ranking(factor_cols + dist_cols, table, outcome)
        if math.isnan(r[0][1]):
            return f"  most correlated with {what}: n/a (all runs had the same outcome)"
        return f"  most correlated with {what}: " + ", ".join(
            f"{col} {rr:+.2f}" for _, rr, col in r[:4] if not math.isnan(rr))

    finite = np.isfinite(table["final_error_m"])
    first_error = int(np.argmax(errored))
    lines = [
        f"monte carlo: {args.runs} runs, spread {args.spread:g}, seed {args.seed}, h = {args.step:g} s, "
        f"{STOP_TIME:g} s, gauss-seidel",
        f"  vehicle:        {vehicle_text}",
        f"  controller:     {controller_text}",
        f"  sensors:        {sensors_text}",
        f"  options:        {options}",
        f"  workers:        {n_workers} ({n_threads} threads, {where}), {len(batches)} tasks of up to {size} runs",
        f"  pass rate:      {share(settled, 'settled')}; |y_e - {y_cmd:g}| <= {SETTLED_TOLERANCE:g} m over "
        f"{SETTLE_WINDOW[0]:g}-{SETTLE_WINDOW[1]:g} s",
        f"  smooth:         {share(smooth, 'smooth')}; delta_e: <= {SMOOTH_REVERSALS_PER_S:g} sign reversal/s "
        f"over {SETTLE_WINDOW[0]:g}-{SETTLE_WINDOW[1]:g} s and fin command rate after {RATE_AFTER:g} s "
        f"<= {SMOOTH_RATE_DEG_S:g} deg/s",
        f"  both:           {share(both, 'settled and smooth')}",
        f"  fin rate p99:   {share(p99_ok, f'with a fin command rate p99 after {RATE_AFTER:g} s <= {P99_LIMIT_DEG_S:g} deg/s')}; "
        f"worst p99 {worst('rate_p99_deg_s', 'deg/s', digits=4)}, worst delta_e std "
        f"{SETTLE_WINDOW[0]:g}-{SETTLE_WINDOW[1]:g} s {worst('delta_e_std_deg', 'deg')}",
        f"  settled + p99:  {share(settled_p99, f'within {SETTLED_TOLERANCE:g} m and p99 <= {P99_LIMIT_DEG_S:g} deg/s')}",
        f"  raised:         {int(errored.sum())}"
        + (f" (first: run {first_error}: {rows[first_error]['error']})" if errored.any() else ""),
        (f"  |final error|:  median {np.median(np.abs(table['final_error_m'][finite])):.3g} m, worst "
         + worst("final_error_m", "m", absolute=True)) if finite.any() else "  |final error|:  n/a",
        f"  fin command:    worst rate after {RATE_AFTER:g} s {worst('max_rate_deg_s', 'deg/s', digits=4)}, "
        f"most reversals {worst('reversals_per_s', '/s')}, "
        f"most time at +-delta_max {worst('saturated_share', '%', scale=100.0)}",
        f"  max |theta|:    {worst('max_abs_theta_deg', 'deg')}; max |delta_e|: {worst('max_abs_delta_e_deg', 'deg')}",
        f"  throughput:     {args.runs / compute:.2f} runs/s ({compute:.2f} s computing)",
        f"  worker CPU:     {cpu:.2f} s in the runs ({1000.0 * cpu / args.runs:.1f} ms/run), "
        f"{100.0 * cpu / (compute * max(n_threads, 1)):.0f} % of {n_threads} worker thread(s) x the computing time"
        + (" (a low share: the machine was busy with other work)" if cpu < 0.75 * compute * max(n_threads, 1) else ""),
        f"  wall time:      {wall:.2f} s (cluster start and stop, CSV and figure included)",
        correlated(settled, "settling"),
        correlated(smooth, "smoothness"),
        f"wrote {csv_path}",
        f"wrote {png_path}",
    ]
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    # run as the importable module auv_fmu.monte_carlo, so that Dask ships its functions by reference and
    # each worker keeps its FMU instances in that module (not in a pickled copy of __main__)
    from auv_fmu import monte_carlo

    sys.exit(monte_carlo.main())
