"""Objectivity with respect to the loading frame, and independence of the increment size."""
import numpy as np
import pytest

import hmicro
from conftest import rot_voigt_strain, rot_voigt_stress


def run_path(mat, deps, n, beta=0.0):
    point = hmicro.MaterialPoint(mat, p0=200e3)
    d = rot_voigt_strain(np.asarray(deps, float), beta)
    for _ in range(n):
        point.update(d)
    return point.stress


PATH = ([-1e-4, 5e-5, 0.0, 3e-5], 150)   # compression with shear, into sliding


@pytest.mark.parametrize("k", [1, 7, 45])
def test_rotation_by_a_grid_angle_is_exact(k):
    """Rotating the loading frame by a multiple of pi/ndir permutes the hexagons: the stress
    is the rotated stress to round-off (1e-9 relative)."""
    mat = hmicro.HModel.paper_table2()
    beta = k*np.pi/mat.ndir
    s0 = run_path(mat, *PATH)
    s1 = run_path(mat, *PATH, beta=beta)
    np.testing.assert_allclose(rot_voigt_stress(s0, beta), s1, rtol=0, atol=1e-9*np.max(np.abs(s0)))


@pytest.mark.parametrize("ndir, tol", [(90, 5e-4), (360, 5e-5)])
def test_rotation_by_any_angle_to_the_discretisation(ndir, tol):
    """For an arbitrary rotation the stress is the rotated stress up to the error of the
    direction quadrature, which falls as ndir grows."""
    mat = hmicro.HModel.paper_table2(ndir=ndir)
    beta = 0.3712
    s0 = run_path(mat, *PATH)
    s1 = run_path(mat, *PATH, beta=beta)
    err = np.max(np.abs(rot_voigt_stress(s0, beta) - s1))/np.max(np.abs(s0))
    assert err <= tol, f"relative error {err:.2e}"


@pytest.mark.parametrize("deps, nsmall", [
    ([-1e-3, 4e-4, 0, 0], 100),           # into sliding from the isotropic state
    ([-1e-3, 6e-4, 0, 4e-4], 100),        # with shear
    ([-2e-3, 1.5e-3, 0, 0], 200),         # dilatant, contacts open
])
def test_one_large_increment_equals_many_small(deps, nsmall):
    """One UMAT call with a large increment and many calls with small ones give the same
    stress to well under 1 % (0.01 % of the largest stress component)."""
    mat = hmicro.HModel.paper_table2()
    deps = np.array(deps, float)
    big = hmicro.MaterialPoint(mat, p0=200e3)
    big.update(deps)
    small = hmicro.MaterialPoint(mat, p0=200e3)
    for _ in range(nsmall):
        small.update(deps/nsmall)
    err = np.max(np.abs(big.stress - small.stress))/np.max(np.abs(small.stress))
    assert err <= 1e-4, f"relative difference {err:.2e}"


def test_increment_size_along_a_long_path():
    """Along a 4 % strain path into the post-peak regime, increments of 1e-3 and of 1e-5
    give stresses within 0.5 %."""
    mat = hmicro.HModel.paper_table2()
    d = np.array([-1e-3, 7e-4, 0, 1e-4])
    a = hmicro.MaterialPoint(mat, p0=200e3)
    b = hmicro.MaterialPoint(mat, p0=200e3)
    worst = 0.0
    for _ in range(40):
        a.update(d)
        for _ in range(100):
            b.update(d/100)
        worst = max(worst, np.max(np.abs(a.stress - b.stress))/np.max(np.abs(b.stress)))
    assert worst <= 5e-3, f"worst relative difference {worst:.2e}"
