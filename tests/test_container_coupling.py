"""What the container FMU (scripts/build_system.py, fmpy.container_fmu) does, checked against
the independent fmpy master of tests/fmpy_master.py: a Gauss-Seidel coupling, as its
description says. Its runtime copies the connections in their listed order (the five sensors,
then delta_e, which depends directly on them) before stepping the components, so the plant is
given the controller's response to the current sensors.

Measured (h = 10 ms, 60 s, y_e): against the Gauss-Seidel master 7.5e-13 m over 0-10 s (the pitch cascade with its estimator) and
7.2e-8 m over 0-20 s (afterwards the chattering of the paper's law amplifies round-off:
1.2e-2 m over 20-60 s); against the Jacobi master 0.198 m within 5 s.
"""

import numpy as np
import pytest

import fmpy_master as fm  # noqa: E402

H = 0.01
STOP = 60.0
GAUSS_SEIDEL_TOLERANCES = [(0.0, 10.0, 1e-9), (0.0, 20.0, 1e-5), (20.0, 60.0, 0.05)]


@pytest.fixture(scope="module")
def container_fmu(bs, plant_fmu, controller_fmu, tmp_path_factory):
    path = tmp_path_factory.mktemp("container") / f"{bs.SYSTEM_NAME}.fmu"
    assert bs.build_container_fmu(plant_fmu, controller_fmu, path) == []
    return str(path)


@pytest.fixture(scope="module")
def container_run(container_fmu):
    from fmpy import simulate_fmu

    return simulate_fmu(container_fmu, stop_time=STOP, output_interval=H, output=["y_e", "delta_e"])


@pytest.fixture(scope="module")
def gauss_seidel(plant_fmu, controller_fmu):
    return fm.closed_loop(plant_fmu, controller_fmu, fm.grid(STOP, H), master="gauss-seidel")


@pytest.fixture(scope="module")
def jacobi(plant_fmu, controller_fmu):
    return fm.closed_loop(plant_fmu, controller_fmu, fm.grid(10.0, H), master="jacobi")


def test_container_description_says_gauss_seidel(container_fmu):
    from fmpy import read_model_description

    text = read_model_description(container_fmu).description
    assert "Gauss-Seidel" in text, text
    assert "Jacobi" not in text, text


@pytest.mark.parametrize("t0,t1,tol", GAUSS_SEIDEL_TOLERANCES)
def test_container_equals_a_gauss_seidel_master(container_run, gauss_seidel, t0, t1, tol):
    r = container_run
    np.testing.assert_allclose(r["time"], gauss_seidel["time"], rtol=0, atol=1e-9)
    err = fm.window_max(r["time"], r["y_e"] - gauss_seidel["plant.y_e"], t0, t1)
    assert err <= tol, f"[{t0}, {t1}] s: container vs Gauss-Seidel master, max |y_e difference| {err:.3e} m"


def test_container_delta_e_is_the_gauss_seidel_command(container_run, gauss_seidel):
    """The container's delta_e at t_i is the command for the sensors of t_i (Gauss-Seidel)."""
    err = fm.window_max(container_run["time"], container_run["delta_e"] - gauss_seidel["delta_e"], 0.0, 10.0)
    assert err <= 1e-9, f"container delta_e vs Gauss-Seidel master over 0-10 s: {err:.3e} rad"


def test_container_is_not_a_jacobi_coupling(container_run, jacobi):
    """The comparison tells the schemes apart: within 5 s a Jacobi master is 1.8e-7 m away with the
    pitch cascade (its measurement estimator passes the sensors to delta_e only through its states:
    3e-3 m with estimator = false, 0.2 m with the paper's chattering law), the Gauss-Seidel one 1e-12 m
    (test_container_equals_a_gauss_seidel_master: <= 1e-9 m over 0-10 s)."""
    n = len(jacobi["time"])
    err = fm.window_max(jacobi["time"], container_run["y_e"][:n] - jacobi["plant.y_e"], 0.0, 5.0)
    assert err > 1e-8, f"the container is within {err:.3e} m of a Jacobi master"


def test_container_settles_like_the_gauss_seidel_master(container_run, gauss_seidel):
    a = fm.settling_error(container_run["time"], container_run["y_e"])
    b = fm.settling_error(gauss_seidel["time"], gauss_seidel["plant.y_e"])
    assert a <= 0.1 and b <= 0.1, (a, b)
