"""auv_fmu.monte_carlo (python -m auv_fmu monte-carlo): the Monte Carlo robustness study on Dask
(small sweeps, like CI's: 8 runs each).

Each sweep runs the command in a subprocess (its own LocalCluster, or --scheduler with a cluster
this module starts); the CSV is checked against the study's definition: the draws, the ranges,
and rows re-simulated here, in this process, with auv_fmu.master.closed_loop on fresh instances
from the CSV's factors, their figures (settling and the smoothness of delta_e) computed here from
the definitions. Sweeps: the forward vehicle with the default controller (the pitch cascade), the
stern vehicle with the fin servo (the same draws), the paper's law (--controller-parameters
paper-law.json: it chatters), the depth law with known terms (depth-known-terms.json) and the
stern vehicle with the fin servo and sensors-typical (--sensors: each run its own sensors seed, the
same CSV whatever the workers and batches).
"""

import csv
import hashlib
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_fmu.defaults import CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT
from conftest import REPO_ROOT

STUDY = [sys.executable, "-m", "auv_fmu", "monte-carlo"]
CONTROLLER_SETS = REPO_ROOT / "target" / "fmu" / "parameter-sets" / "NnDepthController"
DELTA_MAX = math.radians(30.0)
OUTCOMES = ["settled", "final_error_m", "max_err_50_60_m", "max_abs_theta_deg", "max_abs_delta_e_deg",
            "reversals_per_s", "saturated_share", "max_rate_deg_s", "smooth", "rate_p99_deg_s", "delta_e_std_deg"]
SPREAD = 0.3
SEED = 7
NONZERO_K = ["k11", "k18", "k21", "k22", "k232", "k29", "k31", "k32", "k37", "k39"]
DISTURBANCES = {"k28": (-0.5, 0.5), "k38": (-0.2, 0.2)}


@pytest.fixture(scope="module")
def mc():
    from auv_fmu import monte_carlo

    return monte_carlo


def run_study(out, *args, check=True):
    cmd = [*STUDY, "--spread", str(SPREAD), "--out", str(out), *map(str, args)]
    proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True, timeout=300)
    if check:
        assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def factor_columns():
    return [f"factor_{k}" for k in NONZERO_K]


@pytest.fixture(scope="module")
def fin_servo(stern_plane_path):
    with open(Path(stern_plane_path).parent / "fin-servo.json", encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def sweep(plant_fmu, controller_fmu, tmp_path_factory):
    """8 runs, 2 workers, seed 7 (the forward vehicle, the controller's defaults: the pitch cascade)."""
    out = tmp_path_factory.mktemp("mc_sweep")
    proc = run_study(out, "--runs", 8, "--workers", 2, "--seed", SEED)
    return out, proc, read_csv(out / "runs.csv")


def test_nonzero_coefficients_are_the_scaled_ones(mc, plant_fmu):
    from fmpy import read_model_description

    assert mc.scaled_coefficients(read_model_description(plant_fmu)) == NONZERO_K


def test_sweep_writes_csv_figure_and_summary(sweep):
    out, proc, rows = sweep
    assert len(rows) == 8
    assert [int(r["run"]) for r in rows] == list(range(8))
    assert list(rows[0])[:1 + len(NONZERO_K) + 2] == ["run"] + factor_columns() + ["k28", "k38"]
    png = out / "monte_carlo.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "pass rate:" in proc.stdout and "runs/s" in proc.stdout and "workers:        2" in proc.stdout
    assert "monte carlo [" in proc.stderr  # the progress bar
    assert all(r["error"] == "" for r in rows)


def test_sweep_draws_are_in_range_and_from_the_seed(sweep, mc):
    _, _, rows = sweep
    factors, disturbances = mc.draw_runs(8, SPREAD, SEED, NONZERO_K)
    for i, r in enumerate(rows):
        f = [float(r[c]) for c in factor_columns()]
        assert all(1 - SPREAD <= x <= 1 + SPREAD for x in f)
        for name, (lo, hi) in DISTURBANCES.items():
            assert lo <= float(r[name]) <= hi
        assert f == list(factors[i])
        assert [float(r["k28"]), float(r["k38"])] == list(disturbances[i])
    # every factor really varies across the runs
    assert all(len({r[c] for r in rows}) == 8 for c in factor_columns())


def _outcome_from_closed_loop(cosim, plant_fmu, controller_fmu, base, row, controller_start=CASE_STUDY_CONTROLLER,
                              extra_plant=None, sensors=None, sensors_start=None):
    """Row `row` re-simulated: base {k: nominal} (a vehicle's parameter set) scaled by the row's factors,
    its disturbances, extra_plant (the fin servo) over it; figures from the definitions (settled: |y_e - 50|
    <= 0.1 m over 50-60 s; sign changes of delta_e between consecutive samples over 50-60 s, samples with
    |delta_e| <= 1e-6 rad having no sign, per second; share of samples at |delta_e| >= 30 deg; max
    |difference quotient| of delta_e over the samples from 10 s and its 99th percentile; smooth: <= 1/s and
    <= 60 deg/s; the std of delta_e over 50-60 s). With sensors (an FMU path), sensors_start."""
    start = dict(CASE_STUDY_PLANT)
    start.update(base)
    start.update(extra_plant or {})
    for k in NONZERO_K:
        start[k] = base[k] * float(row[f"factor_{k}"])
    start["k28"], start["k38"] = float(row["k28"]), float(row["k38"])
    res = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=60.0, step=0.01, master="gauss-seidel",
                            plant_start=start, controller_start=controller_start, sensors=sensors,
                            sensors_start=sensors_start)
    t, y, d = res["time"], res["plant.y_e"], res["controller.delta_e"]
    late = t >= 50.0 - 1e-9
    max_err = float(np.max(np.abs(y[late] - 50.0)))
    signed = d[late][np.abs(d[late]) > 1e-6]
    reversals = int(np.sum(np.sign(signed[1:]) != np.sign(signed[:-1]))) / 10.0
    after = t >= 10.0 - 1e-9
    rates = np.abs(np.diff(d[after]) / np.diff(t[after])) * 180.0 / math.pi
    rate = float(np.max(rates))
    return {
        "settled": max_err <= 0.1,
        "final_error_m": float(y[-1] - 50.0),
        "max_err_50_60_m": max_err,
        "max_abs_theta_deg": float(np.max(np.abs(res["plant.theta"]))) * 180.0 / math.pi,
        "max_abs_delta_e_deg": float(np.max(np.abs(d))) * 180.0 / math.pi,
        "reversals_per_s": reversals,
        "saturated_share": float(np.mean(np.abs(d[late]) >= DELTA_MAX * (1 - 1e-9))),
        "max_rate_deg_s": rate,
        "smooth": reversals <= 1.0 and rate <= 60.0,
        "rate_p99_deg_s": float(np.percentile(rates, 99.0)),
        "delta_e_std_deg": float(np.std(d[late])) * 180.0 / math.pi,
    }


def _assert_row_is(row, ref):
    for flag in ("settled", "smooth"):
        assert row[flag] == ("1" if ref[flag] else "0"), (row["run"], flag)
    assert float(row["final_error_m"]) == ref["final_error_m"], row["run"]
    assert float(row["max_err_50_60_m"]) == ref["max_err_50_60_m"], row["run"]
    for key in ("max_abs_theta_deg", "max_abs_delta_e_deg", "reversals_per_s", "saturated_share", "max_rate_deg_s",
                "rate_p99_deg_s", "delta_e_std_deg"):
        assert float(row[key]) == pytest.approx(ref[key], rel=1e-12, abs=1e-12), (row["run"], key)


def test_rows_match_closed_loop_rerun(sweep, cosim, plant_fmu, controller_fmu, forward_plane):
    """The first settled and the first unsettled row (where the sweep has them), re-simulated in
    this process with cosim.closed_loop from the CSV's factors: the same outcome, bit for bit."""
    _, _, rows = sweep
    assert list(rows[0])[1 + len(NONZERO_K) + 2:] == OUTCOMES + ["error"]
    picked = [next((r for r in rows if r["settled"] == flag), None) for flag in ("1", "0")]
    picked = [r for r in picked if r is not None]
    assert picked
    for row in picked:
        _assert_row_is(row, _outcome_from_closed_loop(cosim, plant_fmu, controller_fmu, forward_plane, row))


@pytest.fixture(scope="module")
def stern_servo_sweep(sweep, scheduler, tmp_path_factory):
    """The same 8 draws (seed 7) on the stern vehicle with the fin servo."""
    out = tmp_path_factory.mktemp("mc_stern_servo")
    proc = run_study(out, "--runs", 8, "--seed", SEED, "--scheduler", scheduler, "--vehicle", "stern", "--fin-servo")
    return out, proc, read_csv(out / "runs.csv")


def test_draws_do_not_depend_on_the_vehicle(sweep, stern_servo_sweep):
    drawn = ["run"] + factor_columns() + list(DISTURBANCES)
    forward, stern = sweep[2], stern_servo_sweep[2]
    assert [[r[c] for c in drawn] for r in forward] == [[r[c] for c in drawn] for r in stern]
    # ... but another vehicle: the outcomes differ
    assert [r["final_error_m"] for r in forward] != [r["final_error_m"] for r in stern]
    assert "vehicle:        stern (stern-plane.json) + fin servo" in stern_servo_sweep[1].stdout
    assert "vehicle:        forward (forward-plane.json), no fin servo" in sweep[1].stdout


def test_stern_servo_rows_match_closed_loop_rerun(stern_servo_sweep, cosim, plant_fmu, controller_fmu, stern_plane,
                                                  forward_plane, fin_servo):
    """Two rows of the stern + servo sweep re-simulated here from the stern-plane set (k29 > 0, the
    forward set's opposite) and fin-servo.json; every run of the default controller settles and is smooth."""
    _, proc, rows = stern_servo_sweep
    assert stern_plane["k29"] == -forward_plane["k29"] > 0
    for row in (rows[0], rows[5]):
        _assert_row_is(row, _outcome_from_closed_loop(cosim, plant_fmu, controller_fmu, stern_plane, row,
                                                      extra_plant=fin_servo))
    assert all(r["settled"] == "1" and r["smooth"] == "1" and r["error"] == "" for r in rows), proc.stdout
    assert "both:           8/8 settled and smooth (100.0 %)" in proc.stdout


def test_paper_law_chatters(scheduler, tmp_path, cosim, plant_fmu, controller_fmu, forward_plane):
    """--controller-parameters paper-law.json ({"structure": 2}): delta_e is a +-30 deg band in every
    run (spec section 4), so no run is smooth; one row re-simulated here."""
    paper_law = CONTROLLER_SETS / "paper-law.json"
    proc = run_study(tmp_path, "--runs", 8, "--seed", SEED, "--scheduler", scheduler,
                     "--controller-parameters", paper_law)
    rows = read_csv(tmp_path / "runs.csv")
    assert all(r["smooth"] == "0" and r["error"] == "" for r in rows)
    # the settled ones chatter (a run that does not settle may instead sit at one limit)
    assert all(float(r["reversals_per_s"]) > 20 and float(r["saturated_share"]) > 0.9 for r in rows
               if r["settled"] == "1")
    assert "smooth:         0/8 smooth (0.0 %)" in proc.stdout and "controller:     paper-law.json" in proc.stdout
    row = next(r for r in rows if r["settled"] == "1")
    _assert_row_is(row, _outcome_from_closed_loop(cosim, plant_fmu, controller_fmu, forward_plane, row,
                                                  controller_start={**CASE_STUDY_CONTROLLER, "structure": 2}))


def test_same_seed_one_worker_gives_identical_rows(sweep, tmp_path):
    out, _, _ = sweep
    run_study(tmp_path, "--runs", 8, "--workers", 1, "--seed", SEED, "--batch-size", 3)
    assert (tmp_path / "runs.csv").read_text() == (out / "runs.csv").read_text()


@pytest.fixture(scope="module")
def scheduler():
    """An existing cluster (2 single-threaded worker processes) for --scheduler."""
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def test_different_seed_on_existing_cluster_gives_different_factors(sweep, scheduler, tmp_path):
    _, _, rows = sweep
    proc = run_study(tmp_path, "--runs", 3, "--seed", SEED + 1, "--scheduler", scheduler)
    assert f"scheduler {scheduler}" in proc.stdout
    other = read_csv(tmp_path / "runs.csv")
    assert len(other) == 3 and all(r["error"] == "" for r in other)
    for a, b in zip(rows, other):
        assert all(a[c] != b[c] for c in factor_columns() + ["k28", "k38"])


def test_known_terms_settles_all(scheduler, tmp_path):
    """The depth law with known terms (depth-known-terms.json; --controller over the file): settles and is
    smooth (spec section 4)."""
    proc = run_study(tmp_path, "--runs", 8, "--seed", SEED, "--scheduler", scheduler,
                     "--controller-parameters", CONTROLLER_SETS / "depth-known-terms.json",
                     "--controller", "known_terms=true")
    rows = read_csv(tmp_path / "runs.csv")
    assert len(rows) == 8
    assert all(r["settled"] == "1" and r["smooth"] == "1" and r["error"] == "" for r in rows), proc.stdout
    assert "depth-known-terms.json --controller known_terms=true" in proc.stdout
    assert (tmp_path / "monte_carlo.png").is_file()


def test_a_run_that_raises_is_recorded_and_the_study_completes(tmp_path):
    proc = run_study(tmp_path, "--runs", 2, "--workers", 1, "--seed", SEED, "--plant", "delta_rate_max=0.5")
    rows = read_csv(tmp_path / "runs.csv")
    assert len(rows) == 2
    for r in rows:
        assert r["settled"] == "0"
        # A rate limit without the servo: a rule across parameters, rejected at initialization.
        assert "delta_rate_max" in r["error"] and "rejected" in r["error"], r["error"]
        assert math.isnan(float(r["final_error_m"]))
    assert "0/2 settled" in proc.stdout
    assert (tmp_path / "monte_carlo.png").is_file()


def test_options_are_typed_by_the_model_description(mc, controller_md, plant_md):
    opts = mc.parse_assignments(["known_terms=true", "sigma=0.1", "hidden=8", "y_cmd=40"], controller_md, "controller")
    assert opts == {"known_terms": True, "sigma": 0.1, "hidden": 8, "y_cmd": 40.0}
    assert type(opts["known_terms"]) is bool and type(opts["hidden"]) is int and type(opts["sigma"]) is float
    assert mc.parse_assignments(["known_terms=False"], controller_md, "controller") == {"known_terms": False}
    assert mc.parse_assignments(["v_0=25"], plant_md, "plant") == {"v_0": 25.0}
    for bad in ("hidden=1.5", "known_terms=maybe", "nope=1", "delta_e=0.1", "sigma"):
        with pytest.raises(ValueError):
            mc.parse_assignments([bad], controller_md, "controller")


@pytest.mark.parametrize("args", [["--controller", "hidden=1.5"], ["--plant", "k28=0.1"], ["--plant", "nope=1"],
                                  ["--spread", "1.5"], ["--runs", "0"], ["--controller-parameters", "missing.json"],
                                  ["--sensors", "no-such-set"], ["--sensors", "BAD_NAME"],
                                  ["--controller-parameters", "BAD_NAME"], ["--controller-parameters", "BAD_TYPE"]])
def test_bad_options_exit_2_before_starting_a_cluster(tmp_path, args):
    (tmp_path / "BAD_NAME").write_text('{"structure": 2, "no_such_gain": 1.0}')
    (tmp_path / "BAD_TYPE").write_text('{"hidden": 2.5}')
    args = [str(tmp_path / a) if a.startswith("BAD_") else a for a in args]
    proc = run_study(tmp_path, "--runs", 2, *args, check=False)
    assert proc.returncode == 2, proc.stderr
    assert "monte_carlo:" in proc.stderr
    assert not (tmp_path / "runs.csv").exists()


def test_reused_instances_recover_after_a_failed_run(mc, cosim, plant_fmu, controller_fmu):
    """run_batch in this process: a run that fails in initialization, then a normal one on the same
    (reset) instances: the second equals a fresh closed_loop, bit for bit."""
    good = dict(CASE_STUDY_PLANT, k22=0.8, k28=0.1)
    bad = dict(good, delta_rate_max=0.5)  # a rate limit without the servo: refused at initialization
    try:
        out = mc.run_batch([(0, bad), (1, good), (2, good)], "test-recover", plant_fmu, controller_fmu,
                           CASE_STUDY_CONTROLLER, 50.0)
    finally:
        mc.free_all("test-recover")
    assert [i for i, _ in out] == [0, 1, 2]
    assert out[0][1]["settled"] is False and "fmi2ExitInitializationMode" in out[0][1]["error"]
    ref = mc.run_outcome(cosim.closed_loop(plant_fmu, controller_fmu, plant_start=good,
                                           controller_start=CASE_STUDY_CONTROLLER), 50.0)
    for _, outcome in out[1:]:
        assert outcome.pop("error") == ""
        assert outcome.pop("cpu_s") > 0
        assert outcome == ref


def _sensors_seed(study_seed, index):
    """The README's definition: the first 4 bytes of SHA-256("<seed>:<index>"), little-endian, top bit cleared."""
    return int.from_bytes(hashlib.sha256(f"{study_seed}:{index}".encode()).digest()[:4], "little") % 2**31


@pytest.fixture(scope="module")
def sensors_sweep(scheduler, tmp_path_factory):
    """The 8 draws of seed 7 on the stern vehicle with the fin servo and sensors-typical.json."""
    out = tmp_path_factory.mktemp("mc_sensors")
    proc = run_study(out, "--runs", 8, "--seed", SEED, "--scheduler", scheduler, "--vehicle", "stern", "--fin-servo",
                     "--sensors", "sensors-typical")
    return out, proc, read_csv(out / "runs.csv")


def test_sensors_sweep_seeds_each_run_and_rows_match_closed_loop_rerun(sensors_sweep, sweep, cosim, plant_fmu,
                                                                       controller_fmu, sensors_fmu, sensors_typical,
                                                                       stern_plane, fin_servo):
    """Each run's sensors seed is derived from (study seed, run index); two rows re-simulated here with
    the three-FMU loop and that seed give the CSV's figures bit for bit; the vehicles are the sweep's."""
    _, proc, rows = sensors_sweep
    drawn = ["run"] + factor_columns() + list(DISTURBANCES)
    assert [[r[c] for c in drawn] for r in rows] == [[r[c] for c in drawn] for r in sweep[2]]
    assert list(rows[0])[len(drawn)] == "sensors_seed"
    assert [int(r["sensors_seed"]) for r in rows] == [_sensors_seed(SEED, i) for i in range(8)]
    assert all(r["error"] == "" for r in rows)
    for row in (rows[1], rows[6]):
        ref = _outcome_from_closed_loop(cosim, plant_fmu, controller_fmu, stern_plane, row, extra_plant=fin_servo,
                                        sensors=sensors_fmu,
                                        sensors_start={**sensors_typical, "seed": int(row["sensors_seed"])})
        _assert_row_is(row, ref)
    # the noise is there and differs from run to run; the controller's measurement estimator keeps it
    # from the fin (without it every p99 was above 10 deg/s, 0/8 within)
    p99 = [float(r["rate_p99_deg_s"]) for r in rows]
    assert all(0.3 < x <= 10.0 for x in p99), p99
    assert len({r["delta_e_std_deg"] for r in rows}) == 8
    assert "sensors:        sensors-typical (seed per run: sensors_seed(7, run))" in proc.stdout
    # (with the retuned outer loop every draw settles; before it, run 1, the slowest theta -> Theta zero,
    # missed 0.1 m under noise with the estimator)
    within = [r["settled"] == "1" and float(r["rate_p99_deg_s"]) <= 10.0 for r in rows]
    assert all(within), [(r["max_err_50_60_m"], r["rate_p99_deg_s"]) for r in rows]
    assert "settled + p99:  8/8 within 0.1 m and p99 <= 10 deg/s" in proc.stdout


def test_sensors_sweep_does_not_depend_on_workers_or_batches(sensors_sweep, tmp_path):
    out, _, _ = sensors_sweep
    run_study(tmp_path, "--runs", 8, "--workers", 1, "--seed", SEED, "--batch-size", 3, "--vehicle", "stern",
              "--fin-servo", "--sensors", "sensors-typical")
    assert (tmp_path / "runs.csv").read_text() == (out / "runs.csv").read_text()
