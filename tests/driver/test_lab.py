"""The standard lab tests of hmicro.lab: the paper's features for Table 2 (36 directions:
the peak friction angle changes by less than 0.1 deg between 36 and 720,
docs/hmodel.md#direction-count)."""
import numpy as np
import pytest

import hmicro
from hmicro import lab
from hmicro import stability as stab

P0 = 200e3


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.fixture(scope="module")
def comp(mat):
    return lab.drained_biaxial(mat, P0, axial_strain=0.05, steps=500)


@pytest.fixture(scope="module")
def ext(mat):
    return lab.drained_biaxial(mat, P0, axial_strain=0.10, steps=500, extension=True)


def test_drained_compression_peak(comp):
    """Paper Fig. 9: peak of q between 1 % and 3 % axial strain, mobilised friction angle
    (sin phi = q/(2p)) between 28 and 35 deg (paper: about 2 %, 31 deg), then softening."""
    i = int(np.argmax(comp.q))
    assert 0.01 <= comp.axial_strain[i] <= 0.03
    phi = np.degrees(np.arcsin(comp.q[i]/(2*comp.p[i])))
    assert 28.0 <= phi <= 35.0
    assert comp.q[-1] < 0.95*comp.q[i]


def test_contraction_then_dilation(comp):
    """Paper Fig. 10: volumetric strain first positive (contraction) below 1 % axial strain,
    then decreasing to dilation (negative) by 5 %."""
    iv = int(np.argmax(comp.volumetric_strain))
    assert comp.volumetric_strain[iv] > 0 and comp.axial_strain[iv] < 0.01
    assert comp.volumetric_strain[-1] < 0
    assert np.all(np.diff(comp.volumetric_strain[iv + 1:]) < 0)


def test_extension_branch(ext):
    """Paper Fig. 12: q decreases, never below -p0 (sigma1 >= 0: contacts carry compression
    only), and levels off: over the last half of the path |dq/deps1| is below 5 % of the
    initial slope."""
    assert np.all(np.diff(ext.q[:10]) < 0)
    assert ext.q.min() >= -P0*(1 + 1e-9)
    s0 = (ext.q[1] - ext.q[0])/(ext.axial_strain[1] - ext.axial_strain[0])
    half = ext.axial_strain <= -0.05
    s = np.polyfit(ext.axial_strain[half], ext.q[half], 1)[0]
    assert abs(s) < 0.05*abs(s0)


@pytest.mark.xfail(strict=True, reason="known difference, docs/paper.md note c: our extension "
                   "branch is about 20 % softer than compression from the first increment")
def test_extension_initially_aligned_with_compression(comp, ext):
    """Paper Fig. 12: the extension branch is aligned with the initial part of the
    compression curve: initial slopes dq/deps1 within 10 %."""
    sc = (comp.q[1] - comp.q[0])/comp.axial_strain[1]
    se = (ext.q[1] - ext.q[0])/ext.axial_strain[1]
    assert se/sc == pytest.approx(1.0, abs=0.10)


def test_extension_more_dilatant(comp, ext):
    """Paper Fig. 13: extension dilates, with a larger dilatancy angle than compression
    (compared at |eps1| = 5 %)."""
    from hmicro.paper import dilatancy_angle
    assert ext.volumetric_strain[-1] < 0
    assert dilatancy_angle(ext, -0.05) > dilatancy_angle(comp, 0.05) > 0


def test_unload_reload_closes(mat):
    """Unloading to q = 0 at 1 % and reloading: the reload branch passes within 2 % of the
    unloading point's q at the same axial strain, and rejoins the monotonic curve (within
    1 % at 3 % axial strain)."""
    mono = lab.drained_biaxial(mat, P0, axial_strain=0.05, steps=500)
    ur = lab.drained_biaxial(mat, P0, axial_strain=0.05, steps=500, unload_reload=0.01)
    n1, nu = 100, 50
    assert abs(ur.q[n1 + nu]) <= 2*ur.stress_tolerance[n1 + nu], "unloaded to q = 0"
    assert ur.axial_strain[n1 + nu] < 0.01, "permanent axial strain left"
    rel = slice(n1 + nu, None)
    j = np.argmin(np.abs(ur.axial_strain[rel] - 0.01))
    assert ur.q[rel][j] == pytest.approx(ur.q[n1], rel=0.02)
    k = np.argmin(np.abs(ur.axial_strain[rel] - 0.03))
    assert ur.q[rel][k] == pytest.approx(mono.q[300], rel=0.01)


def test_isotropic_loading_is_reversible(mat):
    """Isotropic compression 200 -> 400 -> 200 kPa: stresses on target, contraction on
    loading, no contact slides, and the void ratio and volume come back (to 1e-9)."""
    r = lab.isotropic(mat, P0, 400e3, steps=20, unload=True)
    assert abs(r.p[20] - 400e3) <= r.stress_tolerance[20]
    assert abs(r.q[20]) <= 2*r.stress_tolerance[20]
    assert r.volumetric_strain[20] > 0
    assert np.all(r.fraction_sliding == 0)
    assert r.void_ratio[-1] == pytest.approx(r.void_ratio[0], abs=1e-9)
    assert abs(r.volumetric_strain[-1]) < 1e-9


def test_oedometer(mat):
    """Oedometer: lateral strain exactly zero; the lateral stress ratio K0 = s2/s1 lies
    in (0, 1) during loading and decreases as contacts slide."""
    r = lab.oedometer(mat, P0, axial_strain=0.01, steps=100)
    assert np.all(r.lateral_strain == 0.0)
    k0 = r.sigma2[1:]/r.sigma1[1:]
    assert np.all((k0 > 0) & (k0 < 1))
    assert k0[-1] < k0[0]


def test_cyclic(mat):
    """Drained cycles of +-0.2 % axial strain: lateral stress held, the strain comes back to
    zero after each cycle, q changes sign with the strain, and the loops are closed within 5 %
    from cycle 2 to cycle 3 (stabilised response)."""
    r = lab.cyclic(mat, P0, amplitude=0.002, cycles=3, steps_per_cycle=100)
    assert np.all(np.abs(r.sigma2 - P0)[1:] <= r.stress_tolerance[1:])
    ends = [100, 200, 300]
    assert np.all(np.abs(r.axial_strain[ends]) < 1e-15)
    assert r.q.max() > 0 > r.q.min()
    assert r.q[225] == pytest.approx(r.q[125], rel=0.05)


def test_proportional_paths(mat):
    """Paper Fig. 15: s1 + R s2 peaks (a limit state) for R = -1.7; for R = -1 (undrained,
    dense) it keeps growing to 5 %; for R = -2.5 the stresses vanish (p below 1 % of p0)."""
    r17 = lab.proportional_strain(mat, P0, R=-1.7, axial_strain=0.05, steps=250)
    r10 = lab.proportional_strain(mat, P0, R=-1.0, axial_strain=0.05, steps=250)
    r25 = lab.proportional_strain(mat, P0, R=-2.5, axial_strain=0.05, steps=250)
    assert stab.limit_state(r17, -1.7) is not None
    assert stab.limit_state(r10, -1.0) is None
    assert r25.p[-1] < 0.01*P0
