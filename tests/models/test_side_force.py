"""No tension from a granular model: the side-force limit of a hexagon (docs/hmodel.md, "No
tension: the side-force limit").

Grain 2 of a hexagon is held along t by contact 1 and by the external force
F2 = N1 sin(alpha) - T1 cos(alpha) of the surrounding material, which can only push: F2 >= 0,
so T1 <= N1 tan(alpha). With phi_g above alpha that is tighter than Coulomb, and without it an
extension path returned a tensile stress (issue 10, item 3: sigma11 = +372 Pa with PHI_G = 45,
ALPHA0 = 32, NDIR = 36). The material below is that example."""
import numpy as np
import pytest

import hmicro
from conftest import fd_tangent, hexagon_state, load_testing_module

_testing = load_testing_module()

P0 = 200e3
MU = 1.0  # tan(45 deg)


def material(**kw):
    args = dict(kn=1e6, kt=5e5, phi_g=45.0, alpha0=32.0, rg=1e-3, ndir=36)
    args.update(kw)
    return hmicro.HModel(**args)


def raw_forces(point):
    """Forces from the raw STATEV (cos, sin, T1, l1, l2 of every hexagon; Eqs 15-18), signed
    (not clamped at zero), with the mask of hexagons whose contacts can close."""
    m = point.material
    d0 = 2*m.rg
    c, s, t1, l1, l2 = hexagon_state(point)
    d1 = l2/(2*s)
    d2 = l1 - 2*d1*c
    closed = l2**2 + (l1 - d0)**2 < 4*d0**2
    return c, s, t1, m.kn*(d0 - d1), m.kn*(d0 - d2), closed


def on_side_limit(point, mu=MU):
    """Hexagons on the side-force limit: closed, T1 = N1 tan(alpha) < tan(phi_g) N1 (F2 = 0 to
    the round-off of an overlap)."""
    c, s, t1, n1, n2, closed = raw_forces(point)
    ftol = 8*point.material.kn*2*point.material.rg*np.finfo(float).eps
    return closed & (np.abs(n1*s - t1*c) <= ftol) & (s < mu*c) & (n1 > 0) & (n2 > 0)


def check_hexagons(point, mu=MU):
    """No tensile principal stress beyond round-off (1e-9 p0); on every hexagon that can close
    no tensile side force beyond the round-off of an overlap (8 kn 2 rg eps = 3.6e-12 N),
    compression-only contacts, the Coulomb bound and equilibrium of grain 2 (Eq. 14, 1e-10 of
    the largest N1 plus 1e-13 kn 2 rg, as tests/kernel/test_paths.py); and the kernel's fabric
    output gives the same side forces."""
    s = point.stress
    smax = np.linalg.eigvalsh(np.array([[s[0], s[3]], [s[3], s[1]]])).max()
    assert smax <= 1e-9*P0, f"tensile principal stress {smax:.6g} Pa"
    assert s[2] <= 1e-9*P0
    c, sn, t1, n1, n2, closed = raw_forces(point)
    m = point.material
    ftol = 8*m.kn*2*m.rg*np.finfo(float).eps
    f2 = n1*sn - t1*c
    assert np.all(f2[closed] >= -ftol), f"tensile side force {f2[closed].min():.3g} N"
    assert np.all(n1[closed] > -ftol) and np.all(n2[closed] > -ftol)
    assert np.all(np.abs(t1[closed]) <= mu*n1[closed] + ftol), "Coulomb bound"
    resid = (n2 - n1*c - t1*sn)[closed]
    scale = max(np.max(np.abs(n1[closed]), initial=0.0), 1e-300)
    assert np.all(np.abs(resid) <= 1e-10*scale + 1e-13*m.kn*2*m.rg), "Eq. 14"
    f = point.fabric()
    f2f = f["n1"]*np.sin(f["alpha"]) - f["t1"]*np.cos(f["alpha"])
    assert np.all(f2f >= -ftol)



def drained_extension(mat, de, steps):
    """Axial extension (axis 1 stretched by de per call) at a lateral stress held at -p0
    (Newton on the 22 strain); yields the point after each increment."""
    point = hmicro.MaterialPoint(mat, p0=P0)
    d2 = 0.0
    for _ in range(steps):
        for _it in range(40):
            deps = np.array([de, d2, 0.0, 0.0])
            stress, dd, statev = point.trial(deps)
            r = stress[1] + P0
            if abs(r) <= 1e-11*P0:
                break
            d2 -= r/dd[1, 1]
        assert abs(r) <= 1e-11*P0
        point.set_state(stress, statev, point.strain + deps, dd)
        yield point


def test_the_issue_example_gives_no_tension():
    """Issue 10, item 3: stretching axis 1 by 1e-4 per call at fixed axis 2 from p0 = 200 kPa
    gave sigma11 = +371.6 Pa at eps11 = 1.2e-3 (5 hexagons with F2 < 0). Now every call of
    the path, until every hexagon has opened (zero stress), has no tensile principal stress
    beyond 1e-9 p0; at 1.2e-3 the side-force limit holds the 5 remaining closed hexagons
    (measured sigma11 = -38.3 Pa)."""
    point = hmicro.MaterialPoint(material(), p0=P0)
    sides = []
    for _ in range(16):
        point.update([1e-4, 0.0, 0.0, 0.0])
        check_hexagons(point)
        sides.append(int(on_side_limit(point).sum()))
    assert sides[11] >= 3, sides           # eps11 = 1.2e-3: the state of the issue
    assert point.fraction_open == 1.0 and np.all(point.stress == 0.0)


def test_drained_extension_gives_no_tension():
    """Drained extension at sigma22 = -p0 held to 3 % axial strain (1e-4 per call): before the
    rule sigma11 became tensile (+15 kPa at 2.2 %); now sigma11 tends to zero from the
    compression side, the hexagons that still carry load sit on the side-force limit, and
    they count as sliding (FRAC_SLIDE)."""
    worst = -np.inf
    for k, point in enumerate(drained_extension(material(), 1e-4, 300)):
        check_hexagons(point)
        worst = max(worst, point.stress[0])
        if k >= 20:
            side = on_side_limit(point)
            assert side.sum() >= 3
            assert point.fraction_sliding >= side.sum()/point.material.ndir - 1e-12
    assert worst < 0.0


@pytest.mark.parametrize("de_sub", [0.0, 2e-6], ids=["one-sub-increment", "sub-incremented"])
@pytest.mark.parametrize("step", [16, 25])
@pytest.mark.parametrize("deps", [[1e-5, -4e-6, 0, 0], [1e-5, -3e-6, 0, 4e-6]],
                         ids=["extension", "with-shear"])
def test_tangent_on_the_side_limit(de_sub, step, deps):
    """DDSDDE equals a central finite difference of the update to 1e-7 relative (as
    tests/kernel/test_tangent.py) in states where hexagons sit on the side-force limit during the
    increment: after 16 calls of the drained extension (7 on the limit, 8 sticking, 2 of which
    reach the limit within the increment) and after 25 (every closed hexagon on the limit); in
    one sub-increment (the batch solve, which hands these hexagons to the scalar solve; h =
    1e-8, measured 5e-9 - 2e-8) and through 5-6 sub-increments (DE_SUB = 2e-6, the scalar
    solve with the sensitivities chained through the sub-increments). There the
    difference is dominated by round-off, which grows as 1/h (measured 1.5e-8, 1.7e-7, 1.5e-6
    for h = 1e-7, 1e-8, 1e-9 after 16 calls), so h = 1e-7 (truncation, of order h^2, is far
    below: 8e-10 - 1.5e-8 measured)."""
    mat = material(de_sub=de_sub, de_max=1e-2 if de_sub else 0.0)   # DE_SUB >= DE_MAX/10000
    for point in drained_extension(mat, 1e-4, step + 1):  # noqa: B007 (the last point is used below)
        pass
    deps = np.array(deps, dtype=float)
    _, dd, _ = point.trial(deps)
    after = point.copy()
    after.update(deps)
    assert on_side_limit(point).sum() >= 5 and on_side_limit(after).sum() >= 5
    assert (after.nsub > 1) if de_sub else (after.nsub == 1)
    fd = fd_tangent(point, deps, h=1e-7 if de_sub else 1e-8)
    cols = [0, 1, 3]
    err = np.max(np.abs(dd[:, cols] - fd[:, cols]))/np.max(np.abs(dd[:, cols]))
    assert err <= 1e-7, f"max |DDSDDE - FD| / max |DDSDDE| = {err:.2e}"


def hexagon_states(mat):
    """Hexagon states (cos, sin, T1, l1, l2) along the drained extension, before, across and
    after the onset of the side-force limit."""
    rows = [hexagon_state(p)
            for k, p in enumerate(drained_extension(mat, 1e-4, 40)) if k >= 10]
    return np.hstack(rows)


@pytest.mark.parametrize("size", [1e-6, 1e-5, 1e-4])
def test_batch_and_scalar_solves_agree_on_the_side_limit(size):
    """The batch solve (one sub-increment, the common path) and the scalar solve give the same
    hexagon on and around the side-force limit, to the tolerances of
    tests/kernel/test_batch_solve.py: angle 1e-14, regime exactly, T1 and Love moments 1e-11 of the
    largest, volume 1e-13, sensitivities 1e-6 of the largest. Many results are on the limit
    (s2 = 0 with s1 > 0, sliding); the batch hands every hexagon whose angle is near or below
    phi_g to the scalar solve, so those are the scalar solve's bit for bit. The side force of
    every result is compressive or zero to round-off."""
    mat = material()
    st = hexagon_states(mat)
    rng = np.random.default_rng(int(-np.log10(size)))
    m = st.shape[1]
    en = size*rng.uniform(-1, 1, m)
    et = size*rng.uniform(-1, 1, m)
    c0, s0, t0, l1, l2 = (np.ascontiguousarray(x) for x in st)
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, MU, 2*mat.rg, 2*mat.rg,
                                              en, et, l1, l2, c0, s0, t0)
    assert okb == 1 and oks == 1
    fscale = np.max(np.abs(rs[4:6]))
    side = (np.abs(rs[5]) <= 1e-12*fscale) & (rs[4] > 1e-6*fscale) & (rs[3] == 1)
    assert side.sum() >= 20, side.sum()
    np.testing.assert_array_equal(rb[:, side].view(np.uint64), rs[:, side].view(np.uint64))
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(rb[3], rs[3])
    np.testing.assert_allclose(rb[4:6], rs[4:6], rtol=0, atol=1e-11*fscale)
    np.testing.assert_allclose(rb[2], rs[2], rtol=0, atol=1e-11*np.max(np.abs(rs[2])))
    np.testing.assert_allclose(rb[6], rs[6], rtol=1e-13)
    for a, b in ((7, 9), (9, 11), (11, 13)):
        np.testing.assert_allclose(rb[a:b], rs[a:b], rtol=0, atol=1e-6*np.max(np.abs(rs[a:b])))
    assert np.all(rb[5] >= -1e-12*fscale) and np.all(rs[5] >= -1e-12*fscale)


def test_batch_fast_path_is_unchanged_away_from_the_side_limit():
    """Where every opening angle is well above phi_g (alpha_0 = 40 deg against phi_g = 20 deg)
    the side-force limit cannot bind: the batch keeps every closed hexagon on its fast path
    (its results differ from the scalar solve's in the last bits, which a hexagon handed to
    the scalar solve would not; measured: all 36 closed hexagons) and stays within the
    tolerances above."""
    mat = hmicro.HModel(kn=1e6, kt=5e5, phi_g=20.0, alpha0=45.0, rg=1e-3, ndir=36)
    p = hmicro.MaterialPoint(mat, p0=P0)
    for _ in range(10):
        p.update([-1e-4, 4e-5, 0, 2e-5])
    c0, s0, t0, l1, l2 = (np.ascontiguousarray(x) for x in hexagon_state(p))
    rng = np.random.default_rng(3)
    en, et = 1e-5*rng.uniform(-1, 1, 36), 1e-5*rng.uniform(-1, 1, 36)
    rb, rs, okb, oks = _testing.hm_hex_compare(mat.kn, mat.kt, np.tan(np.radians(20.0)),
                                              2*mat.rg, 2*mat.rg, en, et, l1, l2, c0, s0, t0)
    assert okb == 1 and oks == 1
    closed = rs[3] != 2
    differs = np.any(rb.view(np.uint64) != rs.view(np.uint64), axis=0)
    assert closed.sum() >= 30 and differs[closed].mean() >= 0.5
    np.testing.assert_allclose(rb[0:2], rs[0:2], rtol=0, atol=1e-14)


def test_increment_size_on_the_side_limit():
    """The drained extension to 1 % (into the side-force limit from 0.2 %) with increments of
    1e-3, 1e-4 and 1e-5 against 1e-6: stresses at equal strains agree to 5e-5 p0 (measured
    1.2e-5, 2.2e-6, 2.0e-7), converging at first order (each decade of increment size
    divides the difference by at least 4; measured 5 and 11)."""
    def record(de):
        every = int(round(1e-3/de))
        return np.array([p.stress[:2] for k, p in
                         enumerate(drained_extension(material(), de, 10*every))
                         if (k + 1) % every == 0])
    ref = record(1e-6)
    errs = [np.max(np.abs(record(de) - ref))/P0 for de in (1e-3, 1e-4, 1e-5)]
    assert errs[0] <= 5e-5, errs
    assert errs[1] <= errs[0]/4 and errs[2] <= errs[1]/4, errs


def test_isotropic_initial_states_stay_admissible():
    """Under isotropic stress every hexagon carries s2 = p > 0, hence F2 > 0: the side-force
    limit never refuses an isotropic initial state, over the whole Coulomb-admissible ALPHA0
    range for PHI_G = 45 deg (measured [26.95, 79.64] deg)."""
    lo, hi = material().alpha0_range()
    for a0 in np.linspace(lo + 0.05, hi - 0.05, 7):
        mat = hmicro.HModel(kn=1e6, kt=5e5, phi_g=45.0, alpha0=float(a0), rg=1e-3, ndir=36)
        point = hmicro.MaterialPoint(mat, p0=P0)
        np.testing.assert_allclose(point.stress[:3], -P0, rtol=1e-11)
        check_hexagons(point)


def test_initial_state_needing_a_tensile_side_force_is_refused():
    """An initial stress whose hexagon along axis 1 would need F2 < 0 (T1/N1 = 0.76 >
    tan(ALPHA0) = 0.62, within Coulomb) is refused as inadmissible, at that hexagon; an
    initial stress within the limit is accepted and reproduced."""
    with pytest.raises(hmicro.InitialStateError) as exc:
        hmicro.MaterialPoint(material(), stress=[-300e3, -90e3, -195e3, 0.0])
    assert exc.value.name == "INADMISSIBLE_INITIAL" and int(exc.value.info[0]) == 1
    assert np.tan(np.radians(32.0)) < exc.value.info[2] < MU
    point = hmicro.MaterialPoint(material(alpha0=40.0), stress=[-300e3, -150e3, -225e3, 0.0])
    np.testing.assert_allclose(point.stress[[0, 1]], [-300e3, -150e3], rtol=1e-11)
    check_hexagons(point)


def test_fabric_reports_side_limited_hexagons_as_sliding():
    """MaterialPoint.fabric()["regime"] is +1 (sliding) on the side-force limit, as the solves
    count them in FRAC_SLIDE."""
    for point in drained_extension(material(), 1e-4, 25):  # noqa: B007 (the last point is used below)
        pass
    side = on_side_limit(point)
    assert side.sum() >= 5
    assert np.all(point.fabric()["regime"][side] == 1)
    assert point.fraction_sliding == np.mean(np.abs(point.fabric()["regime"]) == 1)


@pytest.mark.parametrize("phi_g, alpha0", [(45.0, 32.0), (55.0, 28.0)])
@pytest.mark.parametrize("seed", range(3))
def test_random_paths_give_no_tension(phi_g, alpha0, seed):
    """On random strain paths (loading, unloading, shear; 1e-6 to 1e-3 per call, as
    tests/kernel/test_paths.py) of materials whose friction angle exceeds the opening angle, every
    call gives no tensile principal stress beyond 1e-9 p0, no tensile side force, Coulomb- and
    compression-bounded forces and equilibrium of grain 2 (Eq. 14, to the 1e-10 of
    tests/kernel/test_paths.py), and the side-force limit is reached on the way. (Above 90 deg - phi_g
    a T1 below -N1 cot(alpha) opens contact 2: tests/models/test_contact2_limit.py.)"""
    mat = material(phi_g=phi_g, alpha0=alpha0)
    mu = np.tan(np.radians(phi_g))
    rng = np.random.default_rng(seed)
    point = hmicro.MaterialPoint(mat, p0=P0)
    direction = rng.normal(size=3)
    nside = 0
    for step in range(300):
        if step % 25 == 0:
            direction = rng.normal(size=3)
        d = 10**rng.uniform(-6, -3)*direction/np.linalg.norm(direction)
        point.update(np.array([d[0], d[1], 0.0, d[2]]))
        check_hexagons(point, mu)
        nside += int(on_side_limit(point, mu).sum())
        if point.fraction_open == 1.0:
            break
    assert nside > 0, "the path should reach the side-force limit"
