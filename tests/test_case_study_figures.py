"""The README's case-study table, pinned: the figures it prints for the case study (60 s, command 50 m,
Gauss-Seidel at h = 10 ms) for the default pitch cascade on each vehicle, with and without the fin
servo, for the paper's law (paper-law.json) and its known-terms variant (depth-known-terms.json). A change
that moves any of them by more than the tolerance below fails here and must update the README with it.
"""

import json

import numpy as np
import pytest

from auv_fmu import metrics
from auv_fmu.master import closed_loop
from conftest import FMU_DIR

PLANT_SETS = FMU_DIR / "parameter-sets" / "AuvDepthPlant"
CONTROLLER_SETS = FMU_DIR / "parameter-sets" / "NnDepthController"


def load(path):
    return json.loads(path.read_text())


# name: (plant sets, controller set, README figures)
# figures: y_e(10 s), y_e(30 s) [m], max |y_e - 50| over 50-60 s [m], max |theta| [deg], max |delta_e| [deg],
#          sign reversals of delta_e per second over 50-60 s, share at +-delta_max over 50-60 s
CASES = {
    "cascade, forward": ([], None, (30.480, 49.016, 0.0310, 7.75, 3.03, 0.0, 0.0)),
    "cascade, stern": (["stern-plane"], None, (30.700, 49.017, 0.0313, 8.05, 4.29, 0.0, 0.0)),
    "cascade, forward, fin servo": (["fin-servo"], None, (30.492, 49.018, 0.0309, 7.77, 3.35, 0.0, 0.0)),
    "cascade, stern, fin servo": (["stern-plane", "fin-servo"], None, (30.714, 49.017, 0.0312, 8.05, 4.54, 0.0, 0.0)),
    "paper law": ([], "paper-law", (29.696, 49.124, 0.0240, 20.70, 30.0, 64.8, 0.999)),
    "depth law, known terms": ([], "depth-known-terms", (29.625, 49.101, 0.0505, 7.07, 8.66, 0.0, 0.0)),
}
TOLERANCES = (0.005, 0.005, 0.002, 0.05, 0.05, 1.0, 0.002)


@pytest.mark.parametrize("name", CASES)
def test_case_study_figures_are_the_readme_s(name):
    plant_sets, controller_set, want = CASES[name]
    plant_start = {}
    for s in plant_sets:
        plant_start.update(load(PLANT_SETS / f"{s}.json"))
    controller_start = load(CONTROLLER_SETS / f"{controller_set}.json") if controller_set else {}
    r = closed_loop(FMU_DIR / "AuvDepthPlant.fmu", FMU_DIR / "NnDepthController.fmu", stop_time=60.0, step=0.01,
                    plant_start=plant_start, controller_start=controller_start)
    t, y, theta, delta = r["time"], r["plant.y_e"], r["plant.theta"], r["controller.delta_e"]
    got = (
        metrics.value_at(t, y, 10.0),
        metrics.value_at(t, y, 30.0),
        metrics.max_abs_error(t, y, 50.0),
        float(np.degrees(metrics.max_abs(theta))),
        float(np.degrees(metrics.max_abs(delta))),
        metrics.reversals_per_second(t, delta),
        metrics.saturated_share(t, delta, np.radians(30.0)),
    )
    labels = ("y_e(10 s)", "y_e(30 s)", "max |y_e - 50|", "max |theta|", "max |delta_e|", "reversals/s", "saturated")
    off = [f"{lab}: {g:.4f} (README {w})" for lab, g, w, tol in zip(labels, got, want, TOLERANCES) if abs(g - w) > tol]
    assert not off, f"{name}: " + "; ".join(off)
