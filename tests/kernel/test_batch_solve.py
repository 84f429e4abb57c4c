"""The kernel solves hexagons on two paths: a vectorised batch (one sub-increment, the common
case) and the robust scalar solve (several sub-increments, and every hexagon the batch cannot
finish). Both must give the same hexagon: the same root of Eq. 14 and the same sensitivities."""
import numpy as np
import pytest

import hmicro
from conftest import drained_biaxial_states, hexagon_state, load_testing_module

_testing = load_testing_module()


def hexagon_states(mat):
    """Hexagon states (cos, sin, T1, l1, l2) met along a drained biaxial test and a sheared,
    unloaded path: sticking, sliding both ways, open hexagons of both kinds."""
    rows = []
    for k, point in enumerate(drained_biaxial_states(mat, 200e3, 0.04, 40)):
        if k % 5 == 0:
            rows.append(hexagon_state(point))
    p = hmicro.MaterialPoint(mat, p0=200e3)
    for k in range(60):
        p.update([-1e-4, 2e-5, 0, 1.5e-4] if k < 40 else [5e-5, -1e-5, 0, -1e-4])
        if k % 10 == 9:
            rows.append(hexagon_state(p))
    return np.hstack(rows)


@pytest.mark.parametrize("size", [1e-6, 1e-4, 1e-3, 1e-2])
def test_batch_and_scalar_hexagon_solves_agree(size):
    """On hexagon states of real paths and random increments of a given size, the batch and
    the scalar solve give the same angle (1e-14), regime, tangential force and Love moments
    (1e-11 of the largest; measured 1e-12), volume (1e-13) and sensitivities (1e-6 of the
    largest; measured 1e-7: the batch takes them at its last evaluation, within 1e-7 rad of
    the root); both succeed everywhere."""
    mat = hmicro.HModel.paper_table2(ndir=36)
    st = hexagon_states(mat)
    rng = np.random.default_rng(int(-np.log10(size)))
    m = st.shape[1]
    en = size*rng.uniform(-1, 1, m)
    et = size*rng.uniform(-1, 1, m)
    c0, s0, t0, l1, l2 = (np.ascontiguousarray(x) for x in st)
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, np.tan(np.radians(mat.phi_g)),
                                              2*mat.rg, 2*mat.rg, en, et, l1, l2, c0, s0, t0)
    assert okb == 1 and oks == 1
    regimes = set(rs[3].astype(int))
    assert {0, 2} <= regimes and (1 in regimes or -1 in regimes), regimes
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)
    fscale = np.max(np.abs(rs[4:6]))
    np.testing.assert_allclose(rb[4:6], rs[4:6], rtol=0, atol=1e-11*fscale)
    np.testing.assert_allclose(rb[2], rs[2], rtol=0, atol=1e-11*np.max(np.abs(rs[2])))
    np.testing.assert_allclose(rb[6], rs[6], rtol=1e-13)
    np.testing.assert_array_equal(rb[3], rs[3])
    for rows in ((7, 9), (9, 11), (11, 13)):
        a, b = rb[rows[0]:rows[1]], rs[rows[0]:rows[1]]
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6*np.max(np.abs(b)))


def test_wide_open_hexagons_stay_finite_in_the_batch():
    """Open hexagons at least twice the grain diameter wide (l2 >= 2 d0: both contacts far
    open, as in the dilating zone of a footing) are solved by the batch as by the scalar solve:
    finite results, the same angle (1e-14), zero forces, the same volume (1e-13). (The batch's
    vectorised open-hexagon pass once computed an angle term for every lane that overflowed to
    0 * Inf = NaN there, refusing whole FE increments.)"""
    mat = hmicro.HModel.paper_table2(ndir=36)
    d0 = 2*mat.rg
    alpha = np.radians(np.repeat([35.0, 50.0, 65.0], 5))
    width = np.tile([2.0, 2.2, 3.0, 5.0, 20.0], 3)*d0
    c0, s0 = np.cos(alpha), np.sin(alpha)
    l2 = width
    l1 = 2*(l2/(2*s0))*c0 + 1.5*d0          # d2 = 1.5 d0: contact 2 open too
    t0 = np.zeros_like(l1)
    rng = np.random.default_rng(7)
    en, et = 1e-4*rng.uniform(-1, 1, l1.size), 1e-4*rng.uniform(-1, 1, l1.size)
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, np.tan(np.radians(mat.phi_g)),
                                              d0, d0, en, et, l1, l2, c0, s0, t0)
    assert okb == 1 and oks == 1
    assert np.all(np.isfinite(rb)) and np.all(np.isfinite(rs))
    np.testing.assert_array_equal(rb[3], rs[3])
    assert np.all(rs[3] == 2), rs[3]                      # open
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(rb[4:6], 0.0)
    np.testing.assert_allclose(rb[6], rs[6], rtol=1e-13)


@pytest.mark.parametrize("size", [1e-5, 1e-4, 1e-3])
def test_batch_start_from_alpha_a_agrees_with_the_scalar_solve(size):
    """Closed hexagons whose contact 1 is open at the old angle (hexagons born just touching,
    d1 = d2 = d0, then compressed along n and stretched along t, as the renewal update meets
    them at every increment) take the batch's start from alpha_a (open1, the renewal update's
    option) and end at the scalar solve's root: the same angle (1e-14), regime, volume (1e-13),
    sensitivities (1e-6 of the largest); T1 within 1e-13 kn d0 and the Love moments within
    1e-12 kn d0^2 (measured up to 3e-15 and 1.2e-13): the forces of these hexagons are only
    1e-6 to 1e-4 of kn d0, so a bound relative to them would ask for more than the angle
    tolerance gives (an angle error of 1e-14 rad moves a force by about 1e-14 kn d0)."""
    mat = hmicro.HModel.paper_table2(ndir=36)
    d0 = 2*mat.rg
    rng = np.random.default_rng(int(-np.log10(size)))
    alpha = np.radians(rng.uniform(40.0, 60.0, 60))
    c0, s0 = np.cos(alpha), np.sin(alpha)
    l1 = d0*(1 + 2*c0)
    l2 = 2*d0*s0
    t0 = np.where(np.arange(60) % 3 == 0, 0.0, mat.kn*d0*1e-4*rng.uniform(-1, 1, 60))
    en = size*rng.uniform(0.2, 1.0, 60)
    et = -size*rng.uniform(0.2, 1.0, 60)
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, np.tan(np.radians(mat.phi_g)),
                                              d0, d0, en, et, l1, l2, c0, s0, t0, open1=1)
    assert okb == 1 and oks == 1
    closed = rs[3] != 2
    assert closed.sum() >= 20, closed.sum()        # most close again: the case at stake
    np.testing.assert_array_equal(rb[3], rs[3])
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rb[4:6], rs[4:6], rtol=0, atol=1e-12*mat.kn*d0*d0)
    np.testing.assert_allclose(rb[2], rs[2], rtol=0, atol=1e-13*mat.kn*d0)
    np.testing.assert_allclose(rb[6], rs[6], rtol=1e-13)
    for rows in ((7, 9), (9, 11), (11, 13)):
        a, b = rb[rows[0]:rows[1]], rs[rows[0]:rows[1]]
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6*np.max(np.abs(b)))
