"""Closed loop: the depth plant FMU and the NN controller FMU co-simulated by auv_fmu.master
(closed_loop), the paper's case study (section 5) and the spec's acceptance figures (section 3).

Each configuration is simulated once per session (the closed_loop_run fixture caches the runs).
"""

import csv
import math
import subprocess
import sys

import numpy as np
import pytest

Y_CMD = 50.0
DELTA_MAX = math.radians(30.0)
SETTLED = 0.1  # m: |y_e - 50| over 50-60 s (the spec's settling criterion)
NOT_SETTLED = 1.0  # m: what the documented failures miss 50 m by, at least
SETTLING_WINDOW = (50.0, 60.0)

# configurations that must settle (spec section 3)
SETTLING = [("gauss-seidel", 0.001), ("gauss-seidel", 0.01), ("gauss-seidel", 0.05),
            ("jacobi", 0.001), ("jacobi", 0.01)]
IDS = [f"{m}-{h * 1000:g}ms" for m, h in SETTLING]

CASE_STUDY = [sys.executable, "-m", "auv_fmu", "case-study"]


# This file tests the paper's depth-channel law: structure 2 (the controller's default is the pitch cascade,
# tested in test_cascade_closed_loop.py).
PAPER_LAW = {"structure": 2}


@pytest.fixture(scope="module")
def closed_loop_run(closed_loop_run):
    def run(controller_start=None, **kwargs):
        return closed_loop_run(controller_start={**PAPER_LAW, **(controller_start or {})}, **kwargs)

    return run


def window(r, t0, t1):
    t = r["time"]
    return (t >= t0 - 1e-9) & (t <= t1 + 1e-9)


def settling_error(r):
    m = window(r, *SETTLING_WINDOW)
    assert m.sum() > 0 and r["time"][-1] >= SETTLING_WINDOW[1] - 1e-9
    return float(np.max(np.abs(r["plant.y_e"][m] - Y_CMD)))


def at(r, when):
    i = int(np.argmin(np.abs(r["time"] - when)))
    assert abs(r["time"][i] - when) < 1e-9, f"{when} s is not a communication point"
    return float(r["plant.y_e"][i])


def start_of(md, name):
    for v in md.modelVariables:
        if v.name == name:
            return float(v.start)
    raise KeyError(name)


@pytest.fixture(scope="module", params=SETTLING, ids=IDS)
def settling_run(request, closed_loop_run):
    master, h = request.param
    return master, h, closed_loop_run(step=h, master=master)


@pytest.fixture(scope="module")
def gs10(closed_loop_run):
    return closed_loop_run(step=0.01, master="gauss-seidel")


@pytest.fixture(scope="module")
def jacobi10(closed_loop_run):
    return closed_loop_run(step=0.01, master="jacobi")


@pytest.fixture(scope="module")
def jacobi50(closed_loop_run):
    return closed_loop_run(step=0.05, master="jacobi")


@pytest.fixture(scope="module")
def stern(closed_loop_run, stern_plane):
    return closed_loop_run(step=0.01, master="gauss-seidel", plant_start=stern_plane)


# ---------------------------------------------------------------------------
# The master itself
# ---------------------------------------------------------------------------


def test_records_every_output_at_every_communication_point(gs10, plant_md, controller_md):
    plant_out = [v.name for v in plant_md.modelVariables if v.causality == "output"]
    ctrl_out = [v.name for v in controller_md.modelVariables if v.causality == "output"]
    expected = {"time"} | {"plant." + n for n in plant_out} | {"controller." + n for n in ctrl_out}
    assert set(gs10) == expected
    t = gs10["time"]
    assert len(t) == 6001
    assert t[0] == 0.0 and t[-1] == 60.0
    # t_i = start + i*h exactly (no accumulated rounding)
    assert np.array_equal(t[:-1], np.arange(6000) * 0.01)
    for name, values in gs10.items():
        assert values.shape == t.shape, name


def test_progress_is_reported_from_0_to_1(cosim, plant_fmu, controller_fmu):
    seen = []
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=1.0, step=0.1, progress=seen.append)
    assert len(r["time"]) == 11
    assert seen[0] == 0.0 and seen[-1] == 1.0 and len(seen) == 11
    assert all(b > a for a, b in zip(seen, seen[1:]))


def test_stop_time_off_the_step_grid_is_rejected(cosim, plant_fmu, controller_fmu):
    with pytest.raises(ValueError):
        cosim.closed_loop(plant_fmu, controller_fmu, stop_time=1.005, step=0.01)
    with pytest.raises(ValueError):
        cosim.closed_loop(plant_fmu, controller_fmu, stop_time=1.0, step=0.01, master="newton")


def test_prefilter_starts_at_the_plants_initial_depth(cosim, plant_fmu, controller_fmu):
    """Initialization exchange: the controller sees the plant's y_e(0) before it leaves
    initialization, so its reference starts at rest there (not at its own start value 0)."""
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=2.0, step=0.01, plant_start={"y_e_0": 10.0})
    t = r["time"]
    assert r["plant.y_e"][0] == 10.0
    assert r["controller.y_ref"][0] == pytest.approx(10.0, abs=1e-12)
    assert r["controller.dy_ref"][0] == pytest.approx(0.0, abs=1e-12)
    expected = 10.0 + 40.0 * (1.0 - (1.0 + t / 5.0) * np.exp(-t / 5.0))
    assert np.max(np.abs(r["controller.y_ref"] - expected)) <= 1e-6


def test_jacobi_feeds_the_controller_the_previous_sensors(jacobi10, gs10):
    """Jacobi: the controller's output at t_i was computed from the plant's outputs at t_i-1;
    Gauss-Seidel: from those at t_i."""
    e_j, y_j, ref_j = jacobi10["controller.e"], jacobi10["plant.y_e"], jacobi10["controller.y_ref"]
    assert np.max(np.abs(e_j[1:] - (y_j[:-1] - ref_j[1:]))) <= 1e-9
    assert np.max(np.abs(gs10["controller.e"] - (gs10["plant.y_e"] - gs10["controller.y_ref"]))) <= 1e-9
    assert not np.array_equal(jacobi10["plant.y_e"], gs10["plant.y_e"])


# ---------------------------------------------------------------------------
# Acceptance (spec section 3)
# ---------------------------------------------------------------------------


def test_settles_at_50m(settling_run):
    master, h, r = settling_run
    err = settling_error(r)
    assert err <= SETTLED, f"{master} h={h}: max |y_e - 50| over 50-60 s = {err:.4f} m"


def test_pitch_stays_below_45deg(settling_run):
    master, h, r = settling_run
    theta = math.degrees(float(np.max(np.abs(r["plant.theta"]))))
    assert theta < 45.0, f"{master} h={h}: max |theta| = {theta:.2f} deg"


def test_every_recorded_output_is_finite(settling_run):
    master, h, r = settling_run
    bad = [name for name, values in r.items() if not np.all(np.isfinite(values))]
    assert not bad, f"{master} h={h}: non-finite values in {bad}"


def test_delta_e_within_30deg(settling_run):
    master, h, r = settling_run
    d = r["controller.delta_e"]
    assert float(np.max(np.abs(d))) <= DELTA_MAX * (1 + 1e-12), f"{master} h={h}: max |delta_e| {np.degrees(np.abs(d).max())} deg"


@pytest.mark.parametrize("master", ["gauss-seidel", "jacobi"])
def test_spec_acceptance_points_at_10ms(master, gs10, jacobi10):
    r = gs10 if master == "gauss-seidel" else jacobi10
    assert at(r, 10.0) == pytest.approx(29.7, abs=1.0)
    assert at(r, 30.0) == pytest.approx(49.1, abs=1.0)


def test_delta_e_saturates_early(gs10):
    """Spec: 'delta_e saturating at 30 deg early on'."""
    early = window(gs10, 0.0, 5.0)
    assert float(np.max(np.abs(gs10["controller.delta_e"][early]))) == pytest.approx(DELTA_MAX, rel=1e-9)


# ---------------------------------------------------------------------------
# Documented limitations
# ---------------------------------------------------------------------------


def test_jacobi_at_50ms_does_not_settle(jacobi50):
    """Documented: with a one-step delay (Jacobi) at h = 50 ms the loop does not reach 50 m:
    max |y_e - 50| over 50-60 s exceeds 1 m."""
    err = settling_error(jacobi50)
    assert err > NOT_SETTLED, f"Jacobi 50 ms settled (max |y_e - 50| over 50-60 s = {err:.4f} m)"


def test_stern_plane_loops_instead_of_diving_to_50m(stern):
    """Documented: with the stern-plane parameter set the vehicle loops (theta passes 90 deg)
    instead of diving to 50 m (it misses 50 m by more than 1 m over 50-60 s)."""
    theta = math.degrees(float(np.max(np.abs(stern["plant.theta"]))))
    assert theta > 90.0, f"max |theta| = {theta:.2f} deg"
    err = settling_error(stern)
    assert err > NOT_SETTLED, f"stern plane settled (max |y_e - 50| over 50-60 s = {err:.4f} m)"


def reversals_per_second(r, t0=50.0, t1=60.0):
    d = r["controller.delta_e"][window(r, t0, t1)]
    return float(np.sum(d[1:] * d[:-1] < 0)) / (t1 - t0)


def test_papers_law_chatters_at_full_deflection(gs10):
    """Documented: with the paper's law k_hat runs to k_max and, once S stays inside the boundary
    layer, delta_e switches between the limits: over 50-60 s more than 90 % of the samples are at
    +-delta_max and the sign reverses more than 20 times per second."""
    d = gs10["controller.delta_e"][window(gs10, *SETTLING_WINDOW)]
    at_limit = float(np.mean(np.abs(d) >= DELTA_MAX * (1 - 1e-9)))
    assert at_limit > 0.9, f"{at_limit:.1%} at the limits"
    assert reversals_per_second(gs10) > 20


@pytest.fixture(scope="module")
def known_terms10(closed_loop_run):
    return closed_loop_run(step=0.01, controller_start={"known_terms": True})


def test_known_terms_settles_without_chattering(known_terms10):
    """Documented: with known_terms = true the loop settles, delta_e stays well inside its limits
    after the first seconds and does not reverse sign over 50-60 s; theta stays below 10 deg."""
    r = known_terms10
    assert settling_error(r) <= SETTLED
    assert reversals_per_second(r) == 0.0
    late = window(r, 10.0, 60.0)
    assert float(np.max(np.abs(r["controller.delta_e"][late]))) < math.radians(5.0)
    assert math.degrees(float(np.max(np.abs(r["plant.theta"])))) < 10.0
    assert at(r, 10.0) == pytest.approx(29.7, abs=1.0)


# ---------------------------------------------------------------------------
# The controller's diagnostic outputs (Gauss-Seidel, 10 ms: its sensors are the recorded plant outputs)
# ---------------------------------------------------------------------------


def test_e_is_depth_minus_reference(gs10):
    e = gs10["controller.e"]
    assert np.max(np.abs(e - (gs10["plant.y_e"] - gs10["controller.y_ref"]))) <= 1e-9


def test_sliding_surface(gs10, controller_md):
    lam = start_of(controller_md, "lambda")
    assert lam == 4.0
    s = (gs10["plant.dy_e"] - gs10["controller.dy_ref"]) + lam * gs10["controller.e"]
    assert np.max(np.abs(gs10["controller.S"] - s)) <= 1e-9


def test_k_hat_stays_within_its_bounds_and_negative(gs10, controller_md):
    k_min, k_max = start_of(controller_md, "k_min"), start_of(controller_md, "k_max")
    assert k_min < k_max < 0.0
    k = gs10["controller.k_hat"]
    assert np.all(k >= k_min) and np.all(k <= k_max), f"k_hat in [{k.min()}, {k.max()}], bounds [{k_min}, {k_max}]"
    assert np.all(k < 0.0)


def test_reference_is_the_critically_damped_prefilter(gs10, controller_md):
    tau = start_of(controller_md, "tau_ref")
    assert tau == 5.0
    t = gs10["time"]
    assert gs10["plant.y_e"][0] == 0.0
    expected = Y_CMD * (1.0 - (1.0 + t / tau) * np.exp(-t / tau))
    assert np.max(np.abs(gs10["controller.y_ref"] - expected)) <= 1e-6


# ---------------------------------------------------------------------------
# The case-study script
# ---------------------------------------------------------------------------


def test_case_study_script_end_to_end(tmp_path, plant_fmu, controller_fmu):
    out = tmp_path / "out"
    proc = subprocess.run(
        [*CASE_STUDY, "--stop-time", "5", "--out", str(out),
         "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "rise time" in proc.stdout and "max |theta|" in proc.stdout
    assert "100 %" in proc.stderr  # the progress bar ran to the end
    with open(out / "case_study.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[0] == "time"
    assert {"plant.y_e", "plant.theta", "controller.delta_e", "controller.y_ref", "controller.k_hat"} <= set(header)
    assert len(rows) == 1 + 501
    assert float(rows[-1][0]) == 5.0
    assert all(np.isfinite([float(x) for x in rows[-1]]))
    for name in ("fig4_depth.png", "fig5_delta_e.png", "adaptation.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    with open(out / "case_study_paper_law.csv", newline="") as f:
        paper = list(csv.reader(f))
    assert paper[0] == header and len(paper) == 1 + 501
    assert paper[1:] != rows[1:]  # another controller structure, another run
    assert "case study: pitch cascade (default)" in proc.stdout
    assert "case study: paper's law (structure 2)" in proc.stdout
    assert proc.stdout.count("sign reversals/s") == 2 and "side by side:" in proc.stdout


def test_case_study_script_without_the_paper_law(tmp_path, plant_fmu, controller_fmu):
    out = tmp_path / "out"
    proc = subprocess.run([*CASE_STUDY, "--stop-time", "1", "--out", str(out), "--no-paper-law",
                           "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (out / "case_study.csv").is_file() and not (out / "case_study_paper_law.csv").exists()
    assert "paper's law" not in proc.stdout and "side by side" not in proc.stdout


def _printed(block, pattern):
    import re

    found = re.search(pattern, block)
    assert found, f"{pattern!r} not in\n{block}"
    return found.groups()


def _smoothness_from_csv(path):
    """The smoothness of delta_e from the CSV, computed here from the definitions: sign changes between
    consecutive samples over 50-60 s (samples with |delta_e| <= 1e-6 rad have no sign) per second, share of
    the samples at |delta_e| >= 30 deg, max |difference quotient| over the samples at or after 10 s."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    col = {name: i for i, name in enumerate(rows[0])}
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    t, d = data[:, col["time"]], data[:, col["controller.delta_e"]]
    late = (t >= 50.0 - 1e-9) & (t <= 60.0 + 1e-9)
    x = d[late][np.abs(d[late]) > 1e-6]
    reversals = int(np.sum(np.sign(x[1:]) != np.sign(x[:-1])))
    after = t >= 10.0 - 1e-9
    rate = math.degrees(float(np.max(np.abs(np.diff(d[after]) / np.diff(t[after])))))
    share = float(np.mean(np.abs(d[late]) >= DELTA_MAX * (1 - 1e-9)))
    return reversals / 10.0, share, rate


def test_case_study_prints_the_smoothness_of_both_structures(tmp_path, plant_fmu, controller_fmu):
    """The full 60 s case study: the printed smoothness figures of delta_e equal those computed here from the
    two CSVs; the pitch cascade is smooth, the paper's law chatters (spec section 4)."""
    out = tmp_path / "out"
    proc = subprocess.run([*CASE_STUDY, "--out", str(out), "--plant-fmu", plant_fmu, "--controller-fmu",
                           controller_fmu], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    blocks = proc.stdout.split("\n\n")
    for block, csv_name, smooth in ((blocks[0], "case_study.csv", True),
                                    (blocks[1], "case_study_paper_law.csv", False)):
        per_s, share, rate = _smoothness_from_csv(out / csv_name)
        rev_txt, share_txt = _printed(block, r"delta_e, 50-60 s: +([0-9.]+) sign reversals/s, at \+-delta_max "
                                             r"([0-9.]+) % of the time")
        (rate_txt,) = _printed(block, r"max fin rate after 10 s: +([0-9.e+-]+) deg/s")
        (smooth_txt,) = _printed(block, r"smooth: +(yes|no) ")
        assert float(rev_txt) == pytest.approx(per_s, abs=0.05)
        assert float(share_txt) == pytest.approx(100 * share, abs=0.05)
        assert float(rate_txt) == pytest.approx(rate, rel=1e-3)
        assert smooth_txt == ("yes" if smooth else "no")
        assert (per_s <= 1.0 and rate <= 60.0) is smooth
    per_s, share, rate = _smoothness_from_csv(out / "case_study_paper_law.csv")
    assert per_s > 20 and share > 0.9  # the paper's law: a band of +-30 deg (README)


def test_case_study_script_fails_when_the_simulation_raises(tmp_path, plant_fmu, controller_fmu):
    bad = tmp_path / "bad.json"
    bad.write_text('{"no_such_parameter": 1.0}')
    proc = subprocess.run(
        [*CASE_STUDY, "--stop-time", "1", "--out", str(tmp_path / "out"),
         "--plant-parameters", str(bad), "--plant-fmu", plant_fmu, "--controller-fmu", controller_fmu],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode != 0
    assert "simulation failed" in proc.stderr
