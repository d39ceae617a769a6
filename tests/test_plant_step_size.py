"""The plant's results must not depend on the master's communication step (spec section 1):
driven by the same piecewise-constant delta_e, y_e(20 s) within 1e-6 m at 1 ms, 10 ms, 100 ms."""

import math

import numpy as np
import pytest

import reference_model as ref
from fmu_util import run_loop
from reference_model import OUTPUTS

# switches only at multiples of 100 ms
SCHEDULE = [
    (0.0, 0.0),
    (0.5, math.radians(8.0)),
    (2.2, -math.radians(4.0)),
    (4.9, math.radians(2.0)),
    (7.0, 0.0),
]
STEPS = [0.001, 0.01, 0.1]
T_END = 20.0


@pytest.fixture(scope="module")
def runs(plant_dir, plant_md):
    from auv_fmu import Slave

    out = {}
    for h in STEPS:
        p = Slave(plant_dir, plant_md, role="plant")
        try:
            p.initialize()
            times, values = run_loop(p, SCHEDULE, 0.0, T_END, h)
        finally:
            p.free()
        out[h] = (times, values)
    return out


def test_y_e_at_20s_independent_of_master_step(runs):
    y = {h: runs[h][1][-1, OUTPUTS.index("y_e")] for h in STEPS}
    spread = max(y.values()) - min(y.values())
    assert spread <= 1e-6, f"y_e(20 s) by master step: {y}"


def test_y_e_at_20s_matches_reference(runs):
    ref_y = ref.simulate_reference(ref.derive_coefficients(), [30.0, 0, 0, 0, 0, 0], SCHEDULE, [0.0, T_END])[-1]
    for h in STEPS:
        got = runs[h][1][-1]
        assert abs(got[OUTPUTS.index("y_e")] - ref_y[OUTPUTS.index("y_e")]) <= 1e-6, f"step {h}: {got} vs {ref_y}"
    assert abs(ref_y[OUTPUTS.index("y_e")]) > 1.0  # the input moved the vehicle


def test_all_outputs_on_the_common_100ms_grid_agree(runs):
    """At every 100 ms point, every output agrees across the three master steps."""
    base_t, base = runs[0.1]
    tol = np.array([1e-7, 1e-7, 1e-6, 1e-7, 1e-6, 1e-6, 1e-6, 1e-7])
    for h in (0.001, 0.01):
        t, v = runs[h]
        stride = int(round(0.1 / h))
        assert np.allclose(t[::stride], base_t, atol=1e-9)
        diff = np.abs(v[::stride] - base)
        worst = diff.max(axis=0)
        assert (worst <= tol).all(), f"step {h} vs 100 ms: max differences {dict(zip(OUTPUTS, worst))}"
