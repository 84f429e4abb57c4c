"""DDSDDE is the consistent tangent of the update actually performed."""
import numpy as np
import pytest

import hmicro
from conftest import assert_tangent, loaded_point


CASES = {
    "elastic-isotropic": (None, [-2e-5, 1e-5, 0, 3e-6]),
    "sliding-compression": (0.01, [-1e-4, 4e-5, 0, 2e-5]),
    "sliding-with-shear": (0.01, [-3e-5, 2e-5, 0, -8e-5]),
    "post-peak": (0.04, [-1e-4, 6e-5, 0, 0]),
    "unloading": (0.01, [5e-5, -2e-5, 0, 1e-5]),
    "large-increment-substepped": (0.01, [-1.2e-3, 5e-4, 0, 3e-4]),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_ddsdde_equals_central_finite_difference(case):
    """DDSDDE equals a central finite difference of the update (h = 1e-8) to 1e-7 relative,
    in the elastic and sliding regimes, with shear increments, and through sub-increments."""
    # small sub-increments for the sub-incremented case, so that several are chained
    mat = hmicro.HModel.paper_table2(de_sub=2e-4 if case.startswith("large") else 0.0)
    strain, deps = CASES[case]
    point = hmicro.MaterialPoint(mat, p0=200e3) if strain is None else loaded_point(mat, 200e3, strain, 50)
    f = point.fabric()
    if case.startswith("sliding"):
        assert np.any(np.abs(f["regime"]) == 1), "the state should have sliding hexagons"
    assert_tangent(point, np.array(deps, dtype=float))
    if case == "large-increment-substepped":
        point.trial(np.array(deps))
        point.update(np.array(deps))
        assert point.nsub > 1


def test_ddsdde_ntens6_matches_ntens4():
    """With NTENS = 6 (CalculiX's expansion of plane strain) the in-plane tangent and stress
    are those of NTENS = 4, and the tangent is the finite difference of the update."""
    mat = hmicro.HModel.paper_table2()
    p4 = loaded_point(mat, 200e3, 0.01, 50)
    p6 = hmicro.MaterialPoint(mat, p0=200e3, ntens=6)
    p6.set_state(np.r_[p4.stress, 0.0, 0.0], p4.statev, np.r_[p4.strain, 0.0, 0.0])
    d4 = np.array([-1e-4, 4e-5, 0, 2e-5])
    d6 = np.array([-1e-4, 4e-5, 0, 2e-5, 0, 0])
    s4, dd4, _ = p4.trial(d4)
    s6, dd6, _ = p6.trial(d6)
    np.testing.assert_allclose(s6[:4], s4, rtol=1e-14, atol=0)
    np.testing.assert_allclose(dd6[np.ix_([0, 1, 3], [0, 1, 3])], dd4[np.ix_([0, 1, 3], [0, 1, 3])],
                               rtol=1e-14, atol=0)
    # in-plane columns equal the finite difference
    h = 1e-8
    for j in (0, 1, 3):
        e = np.zeros(6)
        e[j] = h
        fd = (p6.trial(d6 + e)[0] - p6.trial(d6 - e)[0])/(2*h)
        assert np.max(np.abs(fd - dd6[:, j])) <= 1e-7*np.max(np.abs(dd6))


def test_elastic_tangent_is_isotropic_at_the_isotropic_state():
    """At the isotropic initial state the in-plane tangent is isotropic: D11 = D22,
    D44 = (D11 - D12)/2 (engineering shear), no normal-shear coupling."""
    _, dd, _ = hmicro.MaterialPoint(hmicro.HModel.paper_table2(ndir=180), p0=200e3).trial(np.zeros(4))
    assert dd[0, 0] == pytest.approx(dd[1, 1], rel=1e-10)
    assert dd[3, 3] == pytest.approx(0.5*(dd[0, 0] - dd[0, 1]), rel=1e-8)
    assert abs(dd[0, 3]) <= 1e-10*dd[0, 0]
