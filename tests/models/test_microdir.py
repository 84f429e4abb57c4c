"""Physics statements for the microdirectional model (MODEL = 2, paper section 2).

Each test states its expectation and tolerance in its docstring. The drained and undrained
triaxial tests use hmicro.lab (the material-point driver with six components).
"""
from __future__ import annotations

from math import prod

import numpy as np
import pytest

import hmicro
from hmicro import _kernel
from hmicro.kernel import api as K
from hmicro import lab
from umat_ctypes import call_umat

P0 = 109e3
KN, KT, PHI, DENS = 2.6e7, 1.1e7, 10.0, 2.0
EN, ET = KN*DENS, KT*DENS
MU = np.tan(np.radians(PHI))


def material(**kw):
    args = dict(kn=KN, kt=KT, phi_g=PHI, theta_e=32.0, dens=DENS, lam=2.0, ndir=151, p0=P0)
    args.update(kw)
    return hmicro.MicroDirectional(**args)


def elastic_lame(en=EN, et=ET):
    """Lame constants of the isotropic, all-elastic state: lambda = (En - Et)/15,
    mu = (2 En + 3 Et)/30 (from <n n n n> = (dd + dd + dd)/15)."""
    return (en - et)/15.0, (2*en + 3*et)/30.0


def isotropic_tangent(en=EN, et=ET, lam_fabric=0.0, p0=P0):
    """Tangent of the isotropic initial state: elastic contacts plus, with fabric evolution,
    the density term g0 dω = 3 p0 LAMBDA (n.deps.n) n n, i.e. 3 p0 LAMBDA <n n n n>."""
    lam, mu = elastic_lame(en + 3*p0*lam_fabric, et)
    d = np.zeros((6, 6))
    d[:3, :3] = lam
    d[:3, :3] += 2*mu*np.eye(3)
    d[3:, 3:] = mu*np.eye(3)
    return d


def sym_path(rng, n, scale=1e-3, bias=(1.0, 0.2, 0.2)):
    """A non-proportional strain path, mostly compressive (tension positive Voigt)."""
    out = []
    for _ in range(n):
        d = scale*rng.standard_normal(6)
        d[:3] -= scale*np.array(bias)
        out.append(d)
    return out


# ------------------------------------------------------------------ quadrature --
def _dfact(n):
    return prod(range(n, 0, -2)) if n > 0 else 1


def _sphere_mean(a, b, c):
    if a % 2 or b % 2 or c % 2:
        return 0.0
    return _dfact(a - 1)*_dfact(b - 1)*_dfact(c - 1)/_dfact(a + b + c + 1)


def _monomials(deg):
    return [(a, b, d - a - b) for d in range(0, deg + 1, 2) for a in range(d + 1)
            for b in range(d - a + 1)]


RULES = K.sphere_rules()


@pytest.mark.parametrize("ndir", sorted(RULES), ids=lambda n: f"ndir{n}")
def test_rule_exact_to_its_degree(ndir):
    """The half-sphere rule of degree d integrates every even monomial x^a y^b z^c of degree
    <= d - 1 exactly (the sphere mean, error < 1e-13), and does not integrate the zonal
    harmonic P_{d+1}(n.a) of degree d + 1 (mean 0) about a generic axis a (error > 1e-6): the
    stated degree is the true one. Weights are positive and sum to 1,
    points are unit vectors with one point per antipodal pair, tangent bases orthonormal."""
    deg = RULES[ndir]
    n, t1, t2, w = K.sphere_points(ndir)
    assert n.shape == (3, ndir) and np.all(w > 0) and abs(w.sum() - 1) < 1e-14
    assert np.allclose(np.linalg.norm(n, axis=0), 1, atol=1e-15)
    dots = n.T @ n
    assert dots.min() > -1 + 1e-9, "a point and its antipode are both in the half rule"
    for t in (t1, t2):
        assert np.allclose(np.einsum("ik,ik->k", t, n), 0, atol=1e-15)
        assert np.allclose(np.linalg.norm(t, axis=0), 1, atol=1e-15)
    assert np.allclose(np.einsum("ik,ik->k", t1, t2), 0, atol=1e-15)
    for a, b, c in _monomials(deg - 1):
        q = np.sum(w*n[0]**a*n[1]**b*n[2]**c)
        assert abs(q - _sphere_mean(a, b, c)) < 1e-13, (a, b, c)
    axis = np.array([0.3, 0.5, 0.81])/np.linalg.norm([0.3, 0.5, 0.81])
    coef = np.zeros(deg + 2)
    coef[-1] = 1.0
    assert abs(np.sum(w*np.polynomial.legendre.legval(axis @ n, coef))) > 1e-6
    coef = np.zeros(deg)
    coef[-1] = 1.0   # degree d - 1, even: exact
    assert abs(np.sum(w*np.polynomial.legendre.legval(axis @ n, coef))) < 1e-13


# --------------------------------------------------------------- initial state --
@pytest.mark.parametrize("ndir", sorted(RULES), ids=lambda n: f"ndir{n}")
def test_isotropic_initial_state_exact(ndir):
    """With every rule, the initial state at P0 gives sigma = -P0 I (tension positive) to
    1e-14 P0 and the isotropic tangent lambda = (En' - Et)/15, mu = (2 En' + 3 Et)/30 with
    En' = En + 3 P0 LAMBDA (the fabric term) to 1e-12 (rules of degree >= 5 integrate n n n n
    exactly)."""
    pt = hmicro.MaterialPoint(material(ndir=ndir))
    assert np.max(np.abs(pt.stress - [-P0, -P0, -P0, 0, 0, 0])) <= 1e-14*P0
    assert np.max(np.abs(pt.ddsdde - isotropic_tangent(lam_fabric=2.0))) <= 1e-12*EN


def test_anisotropic_initial_stress_reproduced():
    """A given initial stress (K0 = 0.6 with a shear part) is reproduced to 1e-13 by normal
    initial forces gn = n.B.n; the bound sigma_min >= 0.6 p is sharp: K0 = 0.34 is admissible,
    K0 = 0.32 (and 0.2) needs tensile contacts and raises InitialStateError naming the bound."""
    s0 = np.array([-100e3, -60e3, -70e3, 5e3, -3e3, 2e3])
    pt = hmicro.MaterialPoint(material(), stress=s0)
    assert np.max(np.abs(pt.stress - s0)) <= 1e-13*1e5
    assert np.all(pt.fabric()["gn"] > 0)
    hmicro.MaterialPoint(material(), stress=[-100e3, -34e3, -34e3, 0, 0, 0])
    for k0 in (0.32, 0.2):
        with pytest.raises(hmicro.InitialStateError, match="0.6 times the mean"):
            hmicro.MaterialPoint(material(), stress=[-100e3, -k0*1e5, -k0*1e5, 0, 0, 0])
    with pytest.raises(hmicro.InitialStateError):
        hmicro.MaterialPoint(material(), stress=[1e3, 1e3, 1e3, 0, 0, 0])


# -------------------------------------------------------------- tangent vs FD --
def _fd_tangent(pt, de, h=1e-8):
    d = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        sp, _, _ = pt.trial(de + e)
        sm, _, _ = pt.trial(de - e)
        d[:, j] = (sp - sm)/(2*h)
    return d


@pytest.mark.parametrize("case", ["elastic", "sliding_cone_fabric", "open_contacts"])
def test_tangent_equals_finite_difference(case):
    """DDSDDE equals the central finite difference of the stress update (h = 1e-8) to 1e-6 of
    its largest entry: from the initial state with a small increment (all contacts elastic, no
    cone: from the isotropic state the cone axis would be that of the increment itself),
    after a path with sliding contacts, an active cone and fabric change, and after a path
    that opens contacts."""
    rng = np.random.default_rng(3)
    pt = hmicro.MaterialPoint(material())
    if case == "elastic":
        # cone off: from the isotropic state the cone axis would be set by the increment itself
        pt = hmicro.MaterialPoint(material(theta_e=0.0))
        de = 1e-7*rng.standard_normal(6)
    elif case == "sliding_cone_fabric":
        for d in sym_path(rng, 20):
            pt.update(d)
        de = 1e-3*rng.standard_normal(6)
        assert pt.fraction_sliding > 0.1 and pt.statev[pt.material.layout.index("FRAC_CONE")] > 0.05
    else:
        for _ in range(20):
            pt.update([-1e-3, 6e-4, 6e-4, 0, 0, 0])
        de = np.array([-1e-3, 5e-4, 4e-4, 1e-4, 0, -1e-4])
        assert pt.fraction_open > 0.05
    _, dd, _ = pt.trial(de)
    dfd = _fd_tangent(pt, de)
    assert np.max(np.abs(dd - dfd)) <= 1e-6*np.max(np.abs(dd))
    if case == "elastic":
        assert np.max(np.abs(dd - isotropic_tangent(lam_fabric=2.0))) <= 1e-6*EN  # O(|deps|)


# --------------------------------------------------------------- invariance --
def _rot(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return rz @ ry @ rx


def _v2t(v, eng):
    f = 0.5 if eng else 1.0
    return np.array([[v[0], f*v[3], f*v[4]], [f*v[3], v[1], f*v[5]], [f*v[4], f*v[5], v[2]]])


def _t2v(t, eng):
    f = 2.0 if eng else 1.0
    return np.array([t[0, 0], t[1, 1], t[2, 2], f*t[0, 1], f*t[0, 2], f*t[1, 2]])


def _rotation_error(mat, r, path):
    a = hmicro.MaterialPoint(mat)
    b = hmicro.MaterialPoint(mat)
    for de in path:
        sa, _ = a.update(de)
        sb, _ = b.update(_t2v(r @ _v2t(de, True) @ r.T, True))
    return np.max(np.abs(_t2v(r @ _v2t(sa, False) @ r.T, False) - sb))/np.max(np.abs(sa))


PATH = ([np.array([-1e-3, 3e-4, 2e-4, 2e-4, -1e-4, 1e-4])]*20
        + [np.array([5e-4, -1e-4, 0, 3e-4, 0, -2e-4])]*10)


@pytest.mark.parametrize("r", [_rot(np.pi/2, 0, 0), np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0.]])],
                         ids=["z90", "cyclic"])
def test_invariant_under_rule_symmetries(r):
    """Rotations of the octahedral group map the Lebedev points onto themselves (up to n -> -n):
    a rotated strain path gives the rotated stress to 1e-11 (cone, sliding, fabric on)."""
    assert _rotation_error(material(), r, PATH) < 1e-11


def test_rotation_invariance_up_to_rule_accuracy():
    """For a general rotation the error comes from the rule only: with the cone off it is below
    0.2 % at NDIR = 151 and decreases from NDIR = 43 to 295; with the cone (boundary smeared
    over one direction cell) it is below 0.5 % at NDIR = 151 and also decreases with NDIR."""
    r = _rot(0.3, 0.7, -0.4)
    off = [_rotation_error(material(theta_e=0.0, ndir=n), r, PATH) for n in (43, 151, 295)]
    on = [_rotation_error(material(ndir=n), r, PATH) for n in (43, 151, 295)]
    assert off[1] < 2e-3 and off[0] > off[1] > off[2]
    assert on[1] < 5e-3 and on[0] > on[1] > on[2]


def test_response_continuous_in_theta_e():
    """The smeared cone boundary makes the response depend continuously on THETA_E: in drained
    triaxial compression q at 5 % axial strain falls strictly from THETA_E = 26 to 34 deg in
    1 deg steps, and consecutive steps differ by less than a factor 2 (a sharp cut would repeat
    values while no direction crosses the boundary, then jump)."""
    q = [np.interp(0.05, r.axial_strain, r.q) for r in
         (lab.drained_triaxial(material(theta_e=t, lam=0.0), P0, 0.05, 50)
          for t in range(26, 35))]
    d = np.diff(q)
    assert np.all(d < 0)
    assert np.all(d[1:]/d[:-1] < 2) and np.all(d[1:]/d[:-1] > 0.5)


@pytest.mark.parametrize("theta_e", [0.0, 32.0], ids=["cone_off", "cone_on"])
def test_increment_size_independence(theta_e):
    """After a first increment, a second, non-proportional increment (|deps| = 5e-3) applied in
    one call or in 20 calls gives the same stress as a converged reference (DE_SUB = 1e-6) to
    5e-4 of the stress; the error of sub-increment integration is first order: DE_SUB = 1e-5
    is at least 5 times closer to the reference than the default 1e-4. (DE_MAX = 1e-2: a
    DE_SUB of 1e-6 is accepted only where an increment of DE_MAX needs at most 10000
    sub-increments.)"""
    first = np.array([-1e-2, 3e-3, 2e-3, 1e-3, 0, 0])
    second = np.array([-4e-3, -1e-3, 3e-3, -2e-3, 2e-3, 1e-3])
    out = []
    for n, de_sub in ((1, 0.0), (20, 0.0), (1, 1e-5), (1, 1e-6)):
        pt = hmicro.MaterialPoint(material(de_sub=de_sub, de_max=1e-2, theta_e=theta_e))
        for _ in range(10):
            pt.update(first/10)
        for _ in range(n):
            s, _ = pt.update(second/n)
        out.append(s)
    scale = np.max(np.abs(out[-1]))
    err = [np.max(np.abs(o - out[-1]))/scale for o in out[:3]]
    assert err[0] < 5e-4 and err[1] < 5e-4
    assert err[2] < err[0]/5


def test_forces_admissible_on_random_paths():
    """On random strain paths every contact is either open (a gap, GN <= 0, with no tangential
    force) or compressed and inside the Coulomb cone, |gt| <= tan(phi_g) GN (1 + 1e-12); some
    contacts open and some slide along the way."""
    rng = np.random.default_rng(11)
    pt = hmicro.MaterialPoint(material(ndir=73))
    for d in sym_path(rng, 60, scale=2e-3, bias=(1.5, -0.5, -0.3)):
        pt.update(d)
        # the raw state (STATEV blocks GN, GT1, GT2 after the header entries), not the
        # fabric output (which clamps): a gap (GN <= 0) carries no tangential force, a closed
        # contact stays inside the Coulomb cone of its own normal force
        lay = pt.material.layout
        raw_gn, gt1, gt2 = (pt.statev[lay.block(b)] for b in ("GN", "GT1", "GT2"))
        gt = np.hypot(gt1, gt2)
        gap = raw_gn <= 0
        assert np.all(gt[gap] == 0)
        assert np.all(gt[~gap] <= MU*raw_gn[~gap]*(1 + 1e-12) + 1e-9)
    assert pt.fraction_open > 0 and pt.fraction_sliding > 0


def test_fabric_law():
    """[choice] d omega/omega = LAMBDA deps_nn: under isotropic compression eps, every
    direction has omega = exp(LAMBDA eps) and NCONT = exp(LAMBDA eps) (1e-12); with the cone
    off, after a triaxial path omega_k = exp(LAMBDA n.eps.n) exactly (path independent)."""
    lam = 5.0
    pt = hmicro.MaterialPoint(material(lam=lam, theta_e=0.0))
    for _ in range(10):
        pt.update([-1e-3, -1e-3, -1e-3, 0, 0, 0])
    f = pt.fabric()
    assert np.allclose(f["omega"], np.exp(lam*1e-2), rtol=1e-12)
    assert abs(pt.contact_number - np.exp(lam*1e-2)) < 1e-12
    for _ in range(10):
        pt.update([-2e-3, 5e-4, 1e-3, 1e-3, 0, 0])
    eps = -pt.strain
    et = _v2t(eps, True)
    f = pt.fabric()
    enn = np.einsum("ki,ij,kj->k", f["n"], et, f["n"])
    assert np.allclose(f["omega"], np.exp(lam*enn), rtol=1e-12)


# ------------------------------------------------------------------ Eq. 8 --
def test_eq8_axial_stiffness_without_cone():
    """With the cone off, a drained triaxial compression is isotropic elastic at first: the
    tangent dq/de1 equals E = En (2 En + 3 Et)/(3 (4 En + Et)) with En = kn DENS (1e-6). Along
    the whole test to 5 % axial strain the axial contacts never slide (du_t = 0, Eq. 7) and
    their scaled normal force grows exactly as En e1: dF_n = 2 r_g kn de11 (Eq. 8) times the
    density factor 2 r_g N_v (1e-9). The response stays far stiffer than with the cone:
    q(5 %) is more than twice as large."""
    mat = material(theta_e=0.0, lam=0.0)
    r = lab.drained_triaxial(mat, P0, 1e-6, 4)
    e_young = EN*(2*EN + 3*ET)/(3*(4*EN + ET))
    assert abs(r.q[-1]/r.axial_strain[-1] - e_young) < 1e-6*e_young
    pt = hmicro.MaterialPoint(mat)
    f0 = pt.fabric()
    ax = np.argmax(np.abs(f0["n"][:, 0]))
    assert abs(abs(f0["n"][ax, 0]) - 1) < 1e-15
    rr = lab.drained_triaxial(mat, P0, 0.05, 100, fabric_at=[0.01, 0.02, 0.03, 0.04])
    for i in rr.fabric_indices:
        f = rr.fabric(i)
        assert f["regime"][ax] == 0
        assert abs(f["gn"][ax] - (3*P0 + EN*rr.axial_strain[i])) < 1e-9*EN*0.05
    cone = lab.drained_triaxial(material(lam=0.0), P0, 0.05, 100)
    assert rr.q[-1] > 2*cone.q[-1]


# ------------------------------------------------------------ lab features --
@pytest.fixture(scope="module")
def table1_runs():
    mat = hmicro.MicroDirectional.paper_table1()
    return {p: lab.drained_triaxial(mat, p, 0.15, 300) for p in (109e3, 200e3, 300e3)}


def test_drained_hardening_without_softening(table1_runs):
    """Table 1 at 109 kPa: q increases at every step up to 15 % axial strain (no softening) and
    the tangent modulus falls: fitted over 1 % windows, dq/de1 never rises from one window to
    the next by more than 1 % of the first window's (small rises come from the growth of the
    contact density while no contact changes regime) and the last window's is less than half
    the first's. The lateral stresses stay at p0 to the driver's tolerance (1e-5 p0)."""
    r = table1_runs[109e3]
    assert np.all(np.abs(r.stress[:, 1:3] + 109e3) <= 1e-5*109e3*(1 + 1e-9))
    assert np.all(np.diff(r.q) > 0)
    e1, q = r.axial_strain, r.q
    slopes = [np.polyfit(e1[(e1 >= a) & (e1 <= a + 0.01)], q[(e1 >= a) & (e1 <= a + 0.01)], 1)[0]
              for a in np.arange(0.0, 0.14, 0.01)]
    assert np.all(np.diff(slopes) < 1e-2*slopes[0])
    assert slopes[-1] < 0.5*slopes[0]


def test_drained_contraction_then_dilation(table1_runs):
    """Table 1 at 109 kPa: the volume first decreases (ev > 0.5 % at its maximum, reached
    between 1 and 8 % axial strain), then increases (ev at 15 % below its maximum by more
    than 1 %)."""
    r = table1_runs[109e3]
    ev = r.volumetric_strain
    i = np.argmax(ev)
    assert ev[i] > 5e-3 and 0.01 < r.axial_strain[i] < 0.08
    assert ev[-1] < ev[i] - 1e-2


def test_plastic_limit_grows_with_confining_pressure(table1_runs):
    """Same constants at 109, 200 and 300 kPa: q at 10 and 15 % axial strain grows with the
    confining pressure (by more than 10 % from each pressure to the next). The stress ratio
    q/p0 falls with p0 at a given strain: the response depends on kn DENS / p0, the limit
    ratio only on THETA_E and PHI_G (docs/microdir.md)."""
    for e in (0.10, 0.15):
        q = [np.interp(e, r.axial_strain, r.q)
             for r in (table1_runs[p] for p in (109e3, 200e3, 300e3))]
        assert q[1] > 1.1*q[0] and q[2] > 1.1*q[1]
        assert q[0]/109e3 > q[1]/200e3 > q[2]/300e3


def test_unload_reload_loop(table1_runs):
    """Table 1 with an unload-reload loop at q = 200 kPa (the axial strain where the monotonic
    run reaches it): unloading to q = 0 is stiffer than the loading just before it (by more
    than 2 times), leaves a permanent axial strain (> 0.1 %), and the reloading curve returns
    to the unloading point's q within 0.5 % axial strain of the unloading point."""
    mono = table1_runs[109e3]
    e_ur = float(np.interp(200e3, mono.q, mono.axial_strain))
    r = lab.drained_triaxial(hmicro.MicroDirectional.paper_table1(), P0, 0.08, 320,
                             unload_reload=e_ur, unload_steps=40)
    i0 = int(round(320*e_ur/0.08))
    i1 = i0 + 40
    assert r.q[i0] == pytest.approx(200e3, rel=0.01)
    e1, q = r.axial_strain, r.q
    k_load = (q[i0] - q[i0 - 4])/(e1[i0] - e1[i0 - 4])
    k_unl = (q[i0] - q[i0 + 4])/(e1[i0] - e1[i0 + 4])
    assert k_unl > 2*k_load
    assert abs(q[i1]) <= 2*r.stress_tolerance[i1] and e1[i1] > 1e-3
    after = np.arange(len(q)) > i1
    j = np.where(after & (q >= q[i0]))[0][0]
    assert abs(e1[j] - e1[i0]) < 5e-3


def test_undrained_large_cone_loose_small_cone_dense():
    """Undrained (isochoric) compression from 109 kPa. Large cone (theta_e = 30 deg): the mean
    stress falls by more than 15 % (loose-like contraction of the skeleton) before rising
    again. Small cone (5 deg): p never falls below 0.98 p0 and q at 5 % is more than twice
    that of the large cone. The stresses never vanish: complete liquefaction needs a cone
    wider than arccos(1/sqrt 3) = 54.7 deg (docs/microdir.md)."""
    big = lab.undrained_triaxial(material(theta_e=30.0), P0, 0.05, 250)
    small = lab.undrained_triaxial(material(theta_e=5.0), P0, 0.05, 250)
    assert big.p.min() < 0.85*P0 and big.p[-1] > big.p.min()
    assert small.p.min() > 0.98*P0
    assert small.q[-1] > 2*big.q[-1]
    assert big.p.min() > 0.5*P0


def test_undrained_is_isochoric():
    """Undrained triaxial: eps_v = eps_11 + eps_22 + eps_33 = 0 and eps_22 = eps_33 to
    round-off (1e-15 of the axial strain) at every record, no shear strain, and the lateral
    strain is -eps_1/2."""
    r = lab.undrained_triaxial(material(), P0, 0.05, 100)
    assert np.max(np.abs(r.volumetric_strain)) <= 1e-15*0.05
    assert np.max(np.abs(r.strain[:, 1] - r.strain[:, 2])) <= 1e-15*0.05
    assert np.all(r.strain[:, 3:] == 0)
    np.testing.assert_allclose(r.lateral_strain, -0.5*r.axial_strain, rtol=0, atol=1e-15)


@pytest.mark.xfail(strict=True, reason="known difference (docs/microdir.md, Undrained): with "
                   "affine kinematics (Eq. 4) and Eq. 5a, the directions between theta_e and "
                   "54.7 deg gain normal force under isochoric compression, so p rises again")
def test_undrained_large_cone_liquefies():
    """Paper section 2.2: with a large cone (theta_e = 30 deg) the undrained compression
    liquefies: the mean stress falls below 5 % of p0 within 10 % axial strain."""
    r = lab.undrained_triaxial(material(theta_e=30.0), P0, 0.10, 200)
    assert r.p.min() < 0.05*P0


def test_undrained_no_liquefaction_mechanism():
    """What our model does instead (docs/microdir.md): at theta_e = 30 deg the mean stress
    rises above p0 again by 10 % axial strain for every fabric rate LAMBDA = 0, 2, 10 (the
    fabric law only stiffens, the contractive directions gain contacts); only a cone wider
    than the contractive zone, theta_e = 60 > 54.7 deg, makes p fall all the way to 10 %
    (monotonic after 1 %), and then it levels off near half p0, the force the extinct contacts
    keep (p(10 %) between 0.3 and 0.7 p0)."""
    for lam in (0.0, 2.0, 10.0):
        r = lab.undrained_triaxial(material(theta_e=30.0, lam=lam), P0, 0.10, 100)
        assert r.p[-1] > P0 > r.p.min()
    wide = lab.undrained_triaxial(material(theta_e=60.0), P0, 0.10, 100)
    after = wide.axial_strain >= 0.01
    assert np.all(np.diff(wide.p[after]) < 0)
    assert 0.3*P0 < wide.p[-1] < 0.7*P0


# ------------------------------------------------------------- 3D lab tests --
def test_isotropic_compression_closed_form():
    """Isotropic compression 109 -> 300 -> 109 kPa (three normal stresses controlled): no
    contact slides, no cone (isotropic strain has no major direction), q = 0 to the
    tolerance, and the response is the closed form of Eqs 2, 5a and the fabric law: with
    e = eps_v/3 the normal strain of every direction, p = exp(LAMBDA e) (3 p0 + En e)/3
    (1e-5 of p, the driver's tolerance); unloading returns to eps_v = 0 (1e-9)."""
    mat = material()
    r = lab.isotropic(mat, P0, 300e3, steps=20, unload=True)
    assert np.all(r.fraction_sliding == 0) and np.all(r.fraction_cone == 0)
    assert np.all(np.abs(r.q) <= 2*r.stress_tolerance + 1e-9)
    e = r.volumetric_strain/3
    p_closed = np.exp(2.0*e)*(3*P0 + EN*e)/3
    np.testing.assert_allclose(r.p, p_closed, rtol=1e-5)
    assert abs(r.p[20] - 300e3) <= r.stress_tolerance[20]
    assert r.volumetric_strain[20] > 0 and abs(r.volumetric_strain[-1]) < 1e-9


def test_oedometer_3d():
    """Oedometer: both lateral strains exactly zero, K0 = s3/s1 in (0, 1) with s2 = s3 (to
    1e-9 of s1); with the cone off and from the isotropic state the first increment is
    elastic: d s3/d s1 = lambda/(lambda + 2 mu) = (En' - Et)/(3 En' + 2 Et), En' = En + 3 p0
    LAMBDA (1e-6)."""
    r = lab.oedometer(material(), P0, axial_strain=0.01, steps=50)
    assert np.all(r.strain[:, 1:] == 0.0)
    k0 = r.sigma3[1:]/r.sigma1[1:]
    assert np.all((k0 > 0) & (k0 < 1))
    assert np.max(np.abs(r.sigma2 - r.sigma3)/r.sigma1) < 1e-9
    el = lab.oedometer(material(theta_e=0.0), P0, axial_strain=1e-7, steps=1)
    en = EN + 3*P0*2.0
    ratio = (el.sigma3[1] - P0)/(el.sigma1[1] - P0)
    assert ratio == pytest.approx((en - ET)/(3*en + 2*ET), rel=1e-6)


def test_lab_refuses_wrong_dimension():
    """The triaxial tests need a 3D material and the biaxial ones a 2D material (ValueError
    naming the alternative); a 3-letter step on a 3D material is refused by the driver."""
    with pytest.raises(ValueError, match="drained_biaxial"):
        lab.drained_triaxial(hmicro.HModel.paper_table2(ndir=36), 200e3, 0.01, 2)
    with pytest.raises(ValueError, match="undrained_triaxial"):
        lab.undrained_biaxial(material(ndir=7), P0, 0.01, 2)
    with pytest.raises(ValueError, match="takes 6"):
        hmicro.driver.run(material(ndir=7), [hmicro.driver.Step("ESE", (0.01, P0, 0), 2)], P0)


def test_result_3d_export_round_trip(tmp_path):
    """A 3D result keeps its 6 Voigt columns through CSV and NPZ, says its convention
    (11, 22, 33, 12, 13, 23; p = (s1 + 2 s3)/3), and rebuilds the MicroDirectional material
    and a MaterialPoint of the final state from the NPZ file (fabric equal to 1e-12)."""
    r = lab.drained_triaxial(material(ndir=43), P0, 0.01, 10)
    assert r.stress.shape == (11, 6) and "p = tr(sigma)/3" in r.convention
    np.testing.assert_allclose(r.p, (r.sigma1 + 2*r.sigma3)/3, rtol=1e-14)
    r.save(tmp_path / "r.csv")
    c = hmicro.Result.read_csv(tmp_path / "r.csv")
    np.testing.assert_array_equal(c.stress, r.stress)
    r.save(tmp_path / "r.npz")
    z = hmicro.Result.from_npz(tmp_path / "r.npz")
    assert isinstance(z.material, hmicro.MicroDirectional) and z.material == r.material
    np.testing.assert_allclose(z.fabric(-1)["gn"], r.fabric(-1)["gn"], rtol=1e-12)
    assert z.point(-1).ntens == 6


# ------------------------------------------------------------ UMAT (ctypes) --
def _umat_path(mat, incs, n):
    s, sv = -P0*np.array([1.0, 1, 1, 0, 0, 0]), np.zeros(mat.nstatv)
    s, sv, *_ = call_umat(s, sv, np.zeros(6), mat.props, 3, 3)
    for _ in range(n):
        s, sv, dd, pn, _ = call_umat(s, sv, incs, mat.props, 3, 3)
    return s, sv, dd


def test_umat_library_equals_python_path():
    """The shared library's umat_ (MODEL = 2, NTENS = 6, called by reference through ctypes as
    an FE host does) gives bit for bit the stress, state and DDSDDE of MaterialPoint.update
    along 30 non-proportional increments with the cone active and sliding contacts."""
    mat = material(ndir=43)
    inc = np.array([-4e-4, 1e-4, 5e-5, 2e-4, -1e-4, 5e-5])
    s, sv, dd = _umat_path(mat, inc, 30)
    pt = hmicro.MaterialPoint(mat, ntens=6)
    for _ in range(30):
        pt.update(inc)
    assert pt.fraction_sliding > 0 and pt.statev[pt.material.layout.index("FRAC_CONE")] > 0
    np.testing.assert_array_equal(s, pt.stress)
    np.testing.assert_array_equal(sv, pt.statev)
    np.testing.assert_array_equal(dd, pt.ddsdde)


def test_umat_model2_is_reentrant_across_threads():
    """Eight threads calling umat_ concurrently (ctypes drops the GIL) with MODEL = 2 on
    different points get exactly the results of sequential calls: no shared mutable state in
    the microdirectional kernel."""
    import threading
    mat = material(ndir=43)
    incs = [np.array([-3e-4*(1 + 0.1*k), 1e-4, 2e-5*k, 1e-5*(k - 4), 0, 5e-6*k])
            for k in range(8)]
    expected = [_umat_path(mat, incs[k], 40)[0] for k in range(8)]
    results = [None]*8

    def worker(k):
        results[k] = _umat_path(mat, incs[k], 40)[0]

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(8):
        assert np.array_equal(results[k], expected[k])


# ------------------------------------------------------------------ errors --
@pytest.mark.parametrize("kw, name", [
    (dict(ndir=100), "NDIR"), (dict(theta_e=90.0), "THETA_E"), (dict(theta_e=-1.0), "THETA_E"),
    (dict(dens=0.0), "DENS"), (dict(lam=-1.0), "LAMBDA"), (dict(phi_g=0.0), "PHI_G"),
    (dict(kn=float("nan")), "KN"), (dict(kt=-1.0), "KT"), (dict(p0=-1.0), "P0"),
], ids=lambda x: x if isinstance(x, str) else None)
def test_bad_constants_are_named(kw, name):
    """Every out-of-range constant raises ConfigurationError naming the PROPS entry."""
    with pytest.raises(hmicro.ConfigurationError, match=name):
        material(**kw)


def test_errors_at_the_umat_boundary():
    """Too few PROPS and STATEV are fatal with the required numbers in the message; a NaN or
    too large strain increment is recoverable and leaves the point unchanged; a state of the
    H-model is refused."""
    mat = material(ndir=43)
    props = mat.props
    stress = -P0*np.array([1, 1, 1, 0, 0, 0.])
    dd, nsub, status, info = _kernel.hm_update(stress.copy(), np.zeros(mat.nstatv),
                                               np.zeros(6), props[:9], 3, 3)
    assert K.status_info(status)[0] == "NPROPS" and "reads 11" in K.message(status, info, props)
    dd, nsub, status, info = _kernel.hm_update(stress.copy(), np.zeros(10), np.zeros(6), props,
                                               3, 3)
    assert K.status_info(status)[0] == "NSTATV"
    assert "18 + 4*NDIR" in K.message(status, info, props)
    pt = hmicro.MaterialPoint(mat)
    before = pt.statev.copy()
    with pytest.raises(hmicro.IncrementError) as e:
        pt.update([np.nan, 0, 0, 0, 0, 0])
    assert e.value.recoverable
    with pytest.raises(hmicro.IncrementError, match="DE_MAX"):
        pt.update([-0.2, 0, 0, 0, 0, 0])
    assert np.array_equal(pt.statev, before)
    h = hmicro.MaterialPoint(hmicro.HModel.paper_table2(ndir=36))
    sv = np.zeros(mat.nstatv)
    sv[:h.statev.size] = h.statev[:mat.nstatv]
    pt.statev = sv
    with pytest.raises(hmicro.StateError):
        pt.update(np.zeros(6))


def test_ntens4_axisymmetric_equals_3d():
    """NTENS = 4 (plane strain or axisymmetric elements: 13 and 23 zero by symmetry) gives the
    same 11, 22, 33, 12 stress and tangent as NTENS = 6 with zero 13, 23 increments (1e-12),
    and sigma_13 = sigma_23 = 0 there."""
    mat = material(ndir=73)
    a = hmicro.MaterialPoint(mat, ntens=4)
    b = hmicro.MaterialPoint(mat, ntens=6)
    rng = np.random.default_rng(5)
    for d in sym_path(rng, 15):
        sa, da = a.update(d[:4])
        sb, db = b.update(np.r_[d[:4], 0, 0])
    assert np.max(np.abs(sa - sb[:4])) < 1e-12*np.max(np.abs(sb))
    assert np.max(np.abs(sb[4:])) < 1e-12*np.max(np.abs(sb))
    assert np.max(np.abs(da - db[:4, :4])) < 1e-12*np.max(np.abs(db))


def test_names_from_kernel():
    """PROPS and STATEV names come from the kernel's tables: 11 PROPS, 18 + 4 NDIR state
    variables, the cone half-angle at PROPS(5) and GN_001 right after the header."""
    mat = material(ndir=7)
    assert mat.prop_names == ["MODEL", "KN", "KT", "PHI_G", "THETA_E", "DENS", "LAMBDA", "NDIR",
                              "P0", "DE_SUB", "DE_MAX"]
    assert mat.nstatv == 18 + 4*7
    names = mat.statev_names
    assert names[8] == "EPS11" and names[18] == "GN_001" and names[-1] == "OMEGA_007"
