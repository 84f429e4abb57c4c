"""Stability analysis: second-order work along proportional strain paths, the symmetric part
of the tangent, response envelopes (paper Fig. 15 and the diffuse-failure discussion)."""
import numpy as np
import pytest

import hmicro
from hmicro import lab
from hmicro import stability as stab

P0 = 200e3


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.fixture(scope="module", params=[-1.5, -1.7], ids=["R=-1.5", "R=-1.7"])
def path(request, mat):
    R = request.param
    return R, lab.proportional_strain(mat, P0, R=R, axial_strain=0.05, steps=500,
                                      fabric_at="all")


def test_second_order_work_vanishes_at_the_limit_state(path):
    """Nicot & Darve: at a limit state of a proportional strain path (peak of the conjugate
    stress s1 + R s2), d2W = deps1 d(s1 + R s2) = 0. Along the path d2W > 0 before the peak
    and the first negative d2W is the increment leaving the peak record."""
    R, res = path
    ip = stab.limit_state(res, R)
    assert ip is not None
    w = stab.second_order_work(res)
    assert np.all(w[:ip] > 0)
    assert np.nonzero(w < 0)[0][0] == ip
    # unnormalised: d2W = deps1 d(s1 + R s2) to round-off (deps2 = R deps1, no shear)
    wu = stab.second_order_work(res, normalized=False)
    dc = np.diff(stab.conjugate_stress(res, R))
    de1 = -np.diff(res.strain[:, 0])
    np.testing.assert_allclose(wu, de1*dc, rtol=1e-6, atol=1e-9*np.abs(wu).max())


def test_tangent_loses_definiteness_before_the_limit_state(path):
    """The symmetric part of the tangent is positive definite at the isotropic state and
    has a negative eigenvalue (the bifurcation domain) no later than the limit state."""
    R, res = path
    sp = stab.tangent_spectrum(res)
    ip = stab.limit_state(res, R)
    assert sp["min_eig"][0] > 0
    first = np.nonzero(sp["min_eig"] < 0)[0][0]
    assert first <= ip


def test_negative_cone_at_the_limit_state(path):
    """At the limit state the cone of strain directions with d2W < 0 exists and the
    direction of the path, atan2(R, 1) in (eps1, eps2), lies in it or within one probe
    spacing (5 deg) of it; at the isotropic initial state d2W > 0 in every direction."""
    R, res = path
    ip = stab.limit_state(res, R)
    env = stab.response_envelope(res.point(ip), ndirs=72)
    cones = stab.negative_cone(env)
    assert cones
    b = np.degrees(np.arctan2(R, 1.0)) % 360
    assert any(a - 5.0 <= b <= e + 5.0 for a, e in cones)
    env0 = stab.response_envelope(res.point(0), ndirs=72)
    assert stab.negative_cone(env0) == []
    assert np.all(env0["d2w"] > 0)


def test_envelope_probe_agrees_with_path(mat):
    """The probe in the direction of a path reproduces the path's own stress increment
    (same kernel, same state): relative difference below 1e-8."""
    res = lab.proportional_strain(mat, P0, R=-1.5, axial_strain=0.01, steps=100,
                                  fabric_at="all")
    de = 1e-4*np.hypot(1.0, 1.5)
    beta = np.arctan2(-1.5, 1.0)
    env = stab.response_envelope(res.point(50), magnitude=de, beta=[beta])
    ds_path = -(res.stress[51] - res.stress[50])[[0, 1, 3]]
    np.testing.assert_allclose(env["dsigma"][0], ds_path, rtol=1e-8, atol=1e-8*P0)
    assert env["d2w"][0] > 0


def test_negative_cone_helper():
    """negative_cone groups consecutive negative probes, also across 360 deg."""
    beta = np.radians(np.arange(0, 360, 10.0))
    d2w = np.ones(36)
    d2w[[35, 0, 1]] = -1
    d2w[[10, 11]] = -1
    cones = stab.negative_cone({"beta": beta, "d2w": d2w})
    assert sorted(cones) == [(100.0, 120.0), (350.0, 380.0)]


def test_second_order_work_of_a_3d_path_uses_all_components():
    """For a 3D material the second-order work is dsigma : deps over all six Voigt components
    (engineering shear), the 33 terms included: on an undrained triaxial path it equals
    sum_i dsigma_i deps_i computed from the raw records."""
    mat = hmicro.MicroDirectional.paper_table1(ndir=43)
    r = hmicro.lab.undrained_triaxial(mat, 109e3, 0.02, 40)
    w = hmicro.stability.second_order_work(r, normalized=False)
    ds, de = np.diff(r["stress"], axis=0), np.diff(r["strain"], axis=0)
    np.testing.assert_allclose(w, np.einsum("ij,ij->i", ds, de), rtol=1e-12, atol=0)
    assert np.any(np.abs(ds[:, 2]*de[:, 2]) > 1e-6*np.abs(w))   # the 33 terms matter here
    spec = hmicro.stability.tangent_spectrum(r)
    assert spec["min_vec"].shape[1] == 6
    with pytest.raises(ValueError, match="2D model"):
        hmicro.stability.response_envelope(hmicro.MaterialPoint(mat))
