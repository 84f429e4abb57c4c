"""Contact 2 opens: Eq. 14 beyond the angle where the side branches stop pushing the axis grains
(docs/hmodel.md, "No tension: the side-force limit", "Contact 2 opens").

Equilibrium of side grain 2 along n (Eq. 14) is N2 = N1 cos(alpha) + T1 sin(alpha). Contact 2
carries compression only, so with both contacts closed it needs T1 >= -N1 cot(alpha); within
Coulomb (|T1| <= tan(phi_g) N1) a T1 below that exists only where alpha > 90 deg - phi_g. There
contact 2 opens and Eq. 14 reads N1 cos(alpha) + T1 sin(alpha) = 0 with T1 from the contact
law. Before this rule the solve stopped where contact 2 just touches with an Eq. 14 residual up
to 3 times the initial N1 (random paths up to 1e-3 per call, PHI_G = 80 deg, ALPHA0 = 30
deg). Table 2 never gets there (alpha would need to exceed 70 deg)."""
import numpy as np
import pytest

import hmicro
from conftest import fd_tangent, hexagon_state, load_testing_module

_testing = load_testing_module()

P0 = 200e3
MATERIALS = [(80.0, 30.0), (70.0, 35.0), (60.0, 30.0)]


def material(phi_g=80.0, alpha0=30.0, **kw):
    return hmicro.HModel(kn=1e6, kt=5e5, phi_g=phi_g, alpha0=alpha0, rg=1e-3, ndir=36, **kw)


def hexagons(point):
    """(cos, sin, T1, d1, d2) of every hexagon from the raw STATEV (Eqs 15-16)."""
    c, s, t1, l1, l2 = hexagon_state(point)
    d1 = l2/(2*s)
    return c, s, t1, d1, l1 - 2*d1*c


def contact2_open(point):
    """Hexagons carrying force with contact 2 open: contact 1 closed (d1 < 2 rg), d2 > 2 rg."""
    _, _, _, d1, d2 = hexagons(point)
    d0 = 2*point.material.rg
    return (d1 < d0) & (d2 > d0)


def check_state(point, n1_0):
    """On every call: no tensile principal stress beyond 1e-9 p0; for every hexagon whose
    contact 1 is closed, compression-only normal forces, the Coulomb bound, no tensile side
    force (8 kn 2 rg eps, the round-off of an overlap) and Eq. 14 with N2 = 0 where contact 2
    is open, to 1e-10 of the initial N1 plus 1e-13 kn 2 rg (tests/kernel/test_paths.py); the open
    hexagons carry no tangential force."""
    m = point.material
    mu = np.tan(np.radians(m.phi_g))
    s = point.stress
    smax = np.linalg.eigvalsh(np.array([[s[0], s[3]], [s[3], s[1]]])).max()
    assert smax <= 1e-9*P0 and s[2] <= 1e-9*P0, f"tensile principal stress {smax:.6g} Pa"
    f = point.fabric()
    n1, t1, n2, a = f["n1"], f["t1"], f["n2"], f["alpha"]
    ftol = 8*m.kn*2*m.rg*np.finfo(float).eps
    loaded = n1 > 0
    assert np.all(n2 >= 0) and np.all(t1[~loaded] == 0)
    assert np.all(np.abs(t1) <= mu*n1 + ftol), "Coulomb bound"
    f2 = n1*np.sin(a) - t1*np.cos(a)
    assert np.all(f2[loaded] >= -ftol), f"tensile side force {f2[loaded].min():.3g} N"
    resid = n2 - n1*np.cos(a) - t1*np.sin(a)
    tol = 1e-10*n1_0 + 1e-13*m.kn*2*m.rg
    assert np.all(np.abs(resid) <= tol), f"Eq. 14 residual {np.abs(resid).max()/n1_0:.3g} N1_0"


def random_path(mat, seed, steps=300):
    """Random strain path (loading, unloading, shear), 1e-6 to 1e-4 per call, direction changed
    every 25 calls, until every hexagon has opened; yields the point after each call."""
    rng = np.random.default_rng(seed)
    point = hmicro.MaterialPoint(mat, p0=P0)
    for step in range(steps):
        if step % 25 == 0:
            direction = rng.normal(size=3)
        d = 10**rng.uniform(-6, -4)*direction/np.linalg.norm(direction)
        point.update(np.array([d[0], d[1], 0.0, d[2]]))
        yield point
        if point.fraction_open == 1.0:
            break


@pytest.mark.parametrize("de_sub", [0.0, 2e-6], ids=["one-sub-increment", "sub-incremented"])
@pytest.mark.parametrize("seed", [0, 1, 3])
@pytest.mark.parametrize("phi_g, alpha0", MATERIALS)
def test_random_paths_keep_eq14(phi_g, alpha0, seed, de_sub):
    """Random paths of materials with phi_g > 90 deg - alpha (80/30, 70/35 and 60/30 deg):
    every call satisfies check_state, and hexagons with contact 2 open are met on the way
    (before the rule: Eq. 14 residuals up to 0.66, 0.50 and 1.2e-4 times the initial N1)."""
    mat = material(phi_g, alpha0, **(dict(de_sub=de_sub, de_max=1e-2) if de_sub else {}))
    n1_0 = hmicro.MaterialPoint(mat, p0=P0).fabric()["n1"].max()
    nopen2 = 0
    for point in random_path(mat, seed):
        check_state(point, n1_0)
        nopen2 += int(contact2_open(point).sum())
    assert nopen2 > 0, "the path should open contact 2 in some hexagon"


def shear(mat, gamma, steps):
    """Simple shear from p0 (gamma per call); yields the point after each call."""
    point = hmicro.MaterialPoint(mat, p0=P0)
    for _ in range(steps):
        point.update([0.0, 0.0, 0.0, gamma])
        yield point


def test_simple_shear_opens_contact2_and_stays_compressive():
    """Simple shear of the 80/30 material to gamma = 1.5e-3: from about 4e-4 hexagons carry
    force with contact 2 open (measured up to 13 of 36); they report the regime of contact 1
    (not open: they carry the side force F2 = N1/sin(alpha)), their axis stress s1 is zero and
    FRAC_OPEN counts only the hexagons carrying nothing."""
    mat = material()
    n1_0 = hmicro.MaterialPoint(mat, p0=P0).fabric()["n1"].max()
    most = 0
    for point in shear(mat, 1e-5, 150):
        check_state(point, n1_0)
        o2 = contact2_open(point)
        most = max(most, int(o2.sum()))
        f = point.fabric()
        assert np.all(f["regime"][o2] != 2)
        assert point.fraction_open == pytest.approx(np.mean(f["n1"] <= 0), abs=1e-12)
        np.testing.assert_allclose(f["n1"][o2]/np.sin(f["alpha"][o2]),
                                   f["n1"][o2]*np.sin(f["alpha"][o2])
                                   - f["t1"][o2]*np.cos(f["alpha"][o2]), rtol=1e-9)
    assert most >= 8, most


@pytest.mark.parametrize("de_sub", [0.0, 2e-6], ids=["one-sub-increment", "sub-incremented"])
@pytest.mark.parametrize("step", [60, 90])
@pytest.mark.parametrize("deps", [[0, 0, 0, 1e-5], [3e-6, -2e-6, 0, 1e-5]],
                         ids=["shear", "shear-extension"])
def test_tangent_with_contact2_open(de_sub, step, deps):
    """DDSDDE equals a central finite difference of the update to 1e-7 relative (as
    tests/models/test_side_force.py) in simple-shear states where hexagons carry force with contact 2
    open before and after the increment, in one sub-increment (the batch hands these hexagons
    to the scalar solve; h = 1e-8, measured 9e-9 - 1.5e-8) and through 3-4 sub-increments
    (DE_SUB = 2e-6, the sensitivities chained through the sub-increments; h = 1e-7, measured
    4e-10 - 1.3e-9)."""
    mat = material(**(dict(de_sub=de_sub, de_max=1e-2) if de_sub else {}))
    *_, point = shear(mat, 1e-5, step)
    deps = np.array(deps, dtype=float)
    _, dd, _ = point.trial(deps)
    after = point.copy()
    after.update(deps)
    assert contact2_open(point).sum() >= 4 and contact2_open(after).sum() >= 4
    assert (after.nsub > 1) if de_sub else (after.nsub == 1)
    fd = fd_tangent(point, deps, h=1e-7 if de_sub else 1e-8)
    cols = [0, 1, 3]
    err = np.max(np.abs(dd[:, cols] - fd[:, cols]))/np.max(np.abs(dd[:, cols]))
    assert err <= 1e-7, f"max |DDSDDE - FD| / max |DDSDDE| = {err:.2e}"


@pytest.mark.parametrize("size", [1e-6, 1e-5, 1e-4])
def test_batch_and_scalar_solves_agree_with_contact2_open(size):
    """The batch solve (one sub-increment) and the scalar solve agree on hexagon states along
    the simple shear, before, across and after contact 2 opens, to the tolerances of
    tests/models/test_side_force.py (angle 1e-14, regime exactly, T1 and Love moments 1e-11 of the
    largest, volume 1e-13, sensitivities 1e-6 of the largest); many results have contact 2
    open (s1 = 0 < s2, not open), and those are the scalar solve's bit for bit (the batch
    accepts only roots with both contacts closed)."""
    mat = material()
    st = np.hstack([hexagon_state(p)
                    for k, p in enumerate(shear(mat, 1e-5, 120)) if k >= 30])
    rng = np.random.default_rng(int(-np.log10(size)))
    m = st.shape[1]
    en = size*rng.uniform(-1, 1, m)
    et = size*rng.uniform(-1, 1, m)
    c0, s0, t0, l1, l2 = (np.ascontiguousarray(x) for x in st)
    mu = np.tan(np.radians(80.0))
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, mu, 2*mat.rg, 2*mat.rg,
                                              en, et, l1, l2, c0, s0, t0)
    assert okb == 1 and oks == 1
    fscale = np.max(np.abs(rs[4:6]))
    o2 = (rs[4] == 0) & (rs[5] > 1e-6*fscale) & (rs[3] != 2)
    assert o2.sum() >= 20, o2.sum()
    np.testing.assert_array_equal(rb[:, o2].view(np.uint64), rs[:, o2].view(np.uint64))
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(rb[3], rs[3])
    np.testing.assert_allclose(rb[4:6], rs[4:6], rtol=0, atol=1e-11*fscale)
    np.testing.assert_allclose(rb[2], rs[2], rtol=0, atol=1e-11*np.max(np.abs(rs[2])))
    np.testing.assert_allclose(rb[6], rs[6], rtol=1e-13)
    for a, b in ((7, 9), (9, 11), (11, 13)):
        np.testing.assert_allclose(rb[a:b], rs[a:b], rtol=0, atol=1e-6*np.max(np.abs(rs[a:b])))
    assert np.all(rs[4:6] >= -1e-12*fscale) and np.all(rb[4:6] >= -1e-12*fscale)


def test_increment_size_with_contact2_open():
    """Simple shear of the 80/30 material to gamma = 1.5e-3 (contact 2 opening from about 4e-4)
    with increments of 1e-4 and 1e-5 against 1e-6: stresses at equal strains agree to 5e-5 p0
    and converge (a decade of increment size divides the difference by at least 4; measured
    2.7e-6 and 2.5e-7)."""
    def record(g):
        every = int(round(1e-4/g))
        return np.array([p.stress[[0, 1, 3]] for k, p in
                         enumerate(shear(material(), g, 15*every)) if (k + 1) % every == 0])
    ref = record(1e-6)
    errs = [np.max(np.abs(record(g) - ref))/P0 for g in (1e-4, 1e-5)]
    assert errs[0] <= 5e-5, errs
    assert errs[1] <= errs[0]/4, errs


def test_hexagon_opens_at_alpha_c_when_t1_cannot_catch_up():
    """Beyond 90 deg, with T1 on the negative Coulomb limit and a tangential stiffness too small
    for T1 to reach -N1 cot(alpha) (kt = 1e-6 kn), f stays positive up to alpha_c = 180 deg -
    alpha_a, where contact 1 opens too: the solve ends there with every force vanishing
    (before the rule it stayed near alpha_old with T1 = -0.017 N, N1 = 0.02 N, and an Eq. 14
    residual), and the volume's sensitivities match finite differences (1e-6 relative)."""
    kn, kt, mu, d0 = 1e6, 1.0, np.tan(np.radians(40.0)), 2e-3
    a = np.radians(np.array([90.3, 91.0, 93.0]))
    d1, d2 = d0*(1 - 1e-5), d0*(1 - 1e-6)
    l1, l2 = d2 + 2*d1*np.cos(a), 2*d1*np.sin(a)
    n1_old = kn*(d0 - d1)
    t0 = -mu*n1_old*np.ones(3)
    z = np.zeros(3)

    def solve(en, et):
        return _testing.hm_hex_compare(kn, kt, mu, d0, d0, en, et, l1, l2, np.cos(a), np.sin(a),
                                      t0)
    rb, rs, okb, oks = solve(z, z)
    assert okb == 1 and oks == 1
    alpha_c = np.pi - np.arcsin(l2/(2*d0))
    np.testing.assert_allclose(np.arctan2(rs[1], rs[0]), alpha_c, rtol=0, atol=1e-10)
    assert np.all(np.abs(rs[2]) <= 1e-9*n1_old)
    assert np.all(rs[4] == 0) and np.all(np.abs(rs[5]) <= 1e-9*n1_old*d0)
    h = 1e-9
    for k, length in ((0, l1), (1, l2)):
        e = np.zeros(3) + h
        rp = solve(-e if k == 0 else z, -e if k == 1 else z)[1]   # l*exp(h)
        rm = solve(e if k == 0 else z, e if k == 1 else z)[1]
        np.testing.assert_allclose(rs[11 + k], (rp[6] - rm[6])/(2*h*length), rtol=1e-6)
