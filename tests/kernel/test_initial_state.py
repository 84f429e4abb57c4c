"""Initial state: exact isotropic stress, admissible forces, Eq. 24 void ratio."""
import numpy as np
import pytest

import hmicro


@pytest.mark.parametrize("ndir", [8, 37, 90, 360])
@pytest.mark.parametrize("alpha0", [42.8, 50.0, 60.0])
def test_isotropic_initial_state_is_exact(ndir, alpha0):
    """An isotropic p0 gives sigma = -p0 I (tension positive) to round-off, for any
    direction count: each hexagon carries s1 = s2 = p0 (Eqs 22-23). Round-off here is that of
    the overlaps 2 rg - d, about 3e-4 of d: 1e-16 on d is 4e-13 on a force."""
    mat = hmicro.HModel.paper_table2(ndir=ndir, alpha0=alpha0)
    point = hmicro.MaterialPoint(mat, p0=200e3)
    np.testing.assert_allclose(point.stress[:3], -200e3, rtol=1e-11)
    assert abs(point.stress[3]) <= 1e-11*200e3


@pytest.mark.parametrize("alpha0", [42.8, 55.0, 65.0])
def test_initial_forces_admissible_and_in_equilibrium(alpha0):
    """Initial forces are compressive, Coulomb-bounded, and satisfy Eq. 14 at every hexagon."""
    mat = hmicro.HModel.paper_table2(alpha0=alpha0)
    f = hmicro.MaterialPoint(mat, p0=200e3).fabric()
    mu = np.tan(np.radians(mat.phi_g))
    assert np.all(f["n1"] > 0) and np.all(f["n2"] > 0)
    assert np.all(np.abs(f["t1"]) <= mu*f["n1"])
    np.testing.assert_allclose(f["alpha"], np.radians(alpha0), rtol=1e-12)
    resid = f["n2"] - f["n1"]*np.cos(f["alpha"]) - f["t1"]*np.sin(f["alpha"])
    assert np.max(np.abs(resid)) <= 1e-11*np.max(f["n1"])


def test_anisotropic_initial_stress_is_reproduced():
    """A geostatic-like anisotropic stress with shear, given as STRESS on the first call,
    is reproduced to round-off (hexagons initialised by the documented rule)."""
    mat = hmicro.HModel.paper_table2(alpha0=52.0)
    s0 = np.array([-200e3, -150e3, -175e3, 10e3])
    point = hmicro.MaterialPoint(mat, stress=s0)
    np.testing.assert_allclose(point.stress[[0, 1, 3]], s0[[0, 1, 3]], rtol=0, atol=1e-11*200e3)
    # sigma33 follows the documented plane-strain rule: the 2D mean stress
    assert point.stress[2] == pytest.approx(0.5*(point.stress[0] + point.stress[1]), rel=1e-14)


@pytest.mark.filterwarnings("ignore::hmicro.UnitWarning")   # p0 = 1 mPa on purpose
@pytest.mark.parametrize("alpha0, e_paper", [(60.0, 0.654), (42.8, 0.500)])
def test_void_ratio_eq24(alpha0, e_paper):
    """Eq. 24, e = 4 sin a (1 + cos a)/pi - 1, at vanishing overlaps (p0 -> 0): 0.654 at
    60 deg (the maximum), 0.500 at 42.8 deg (Table 2). p0 = 0.1 Pa: overlaps of about 1e-10
    of the grain size, kn/(2 rg p0) = 5e9, near the largest the kernel accepts (1e10)."""
    mat = hmicro.HModel.paper_table2(alpha0=alpha0)
    point = hmicro.MaterialPoint(mat, p0=0.1)
    a = np.radians(alpha0)
    e24 = 4*np.sin(a)*(1 + np.cos(a))/np.pi - 1
    assert point.void_ratio == pytest.approx(e24, abs=1e-9)
    assert point.void_ratio == pytest.approx(e_paper, abs=6e-4)
    assert np.allclose(point.fabric()["e"], e24, atol=1e-9)


def test_alpha0_range_matches_the_closed_form():
    """The admissible ALPHA0 range under isotropic stress bounds |T1|/N1 by tan(phi_g):
    just inside it initialises, just outside it is refused (docs/hmodel.md#initial-state:
    41.83 deg for phi_g = 20 deg)."""
    amin, amax = hmicro.HModel.paper_table2().alpha0_range()
    assert 41.5 < amin < 42.5
    hmicro.MaterialPoint(hmicro.HModel.paper_table2(alpha0=amin + 0.01), p0=200e3)
    hmicro.MaterialPoint(hmicro.HModel.paper_table2(alpha0=amax - 0.01), p0=200e3)
    with pytest.raises(hmicro.InitialStateError):
        hmicro.MaterialPoint(hmicro.HModel.paper_table2(alpha0=amin - 0.05), p0=200e3)
    with pytest.raises(hmicro.InitialStateError):
        hmicro.MaterialPoint(hmicro.HModel.paper_table2(alpha0=amax + 0.05), p0=200e3)
