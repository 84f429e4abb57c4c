"""Admissible forces along any path, equilibrium of every hexagon, re-entrancy."""
import subprocess
import threading

import numpy as np
import pytest

import hmicro
from umat_ctypes import call_umat


def check_fabric(point, mu):
    """Checks on the raw state (STATEV), not on the kernel's fabric output, which clamps
    forces at zero. From the stored cos, sin of alpha, T1, l1, l2 of every hexagon the branch
    lengths follow by Eqs 15-16 and the signed overlaps o = 2 rg - d; then:

    * a hexagon that can close (l2^2 + (l1 - 2 rg)^2 < (4 rg)^2) has both overlaps positive:
      compressive normal forces kn o (Eqs 17-18), |T1| <= tan(phi_g) kn o1 (Coulomb, Eq. 19)
      and equilibrium of grain 2 (Eq. 14);
    * a hexagon that cannot (a mechanism) has T1 = 0 and no compressed contact: min(o1, o2)
      <= 0 up to round-off.

    Forces are known to the round-off of an overlap, about kn 2 rg eps (2e-12 N here)."""
    m = point.material
    d0 = 2*m.rg
    n = m.ndir
    sv = point.statev
    assert np.all(np.isfinite(sv)) and np.all(np.isfinite(point.stress))
    c, s, t1, l1, l2 = (sv[7 + i*n:7 + (i + 1)*n] for i in range(5))
    d1 = l2/(2*s)                                      # Eq. 16
    d2 = l1 - 2*d1*c                                   # Eq. 15
    o1, o2 = d0 - d1, d0 - d2
    ftol = 8*m.kn*d0*np.finfo(float).eps
    otol = ftol/m.kn
    mech = l2**2 + (l1 - d0)**2 >= 4*d0**2
    closed = ~mech
    assert np.all(o1[closed] > -otol) and np.all(o2[closed] > -otol), "compression only"
    n1, n2 = m.kn*o1, m.kn*o2
    assert np.all(np.abs(t1[closed]) <= mu*n1[closed] + ftol), "Coulomb bound"
    resid = n2 - n1*c - t1*s                           # Eq. 14
    scale = max(np.max(np.abs(n1[closed]), initial=0.0), 1e-300)
    # Newton converges alpha to 1e-14 rad: a residual force of that times the stiffness kn 2 rg
    assert np.all(np.abs(resid[closed]) <= 1e-10*scale + 1e-13*m.kn*d0), "Eq. 14"
    assert np.all(t1[mech] == 0.0), "an open hexagon carries no tangential force"
    assert np.all(np.minimum(o1[mech], o2[mech]) <= otol), "an open hexagon has a gap"
    return mech


@pytest.mark.parametrize("seed", range(6))
def test_random_paths_keep_forces_admissible(seed):
    """On random strain paths (loading, unloading, shear, up to 1e-3 per increment)
    forces stay compressive and Coulomb-bounded, Eq. 14 holds, and no NaN appears."""
    rng = np.random.default_rng(seed)
    m = hmicro.HModel.paper_table2(ndir=36)
    mu = np.tan(np.radians(m.phi_g))
    point = hmicro.MaterialPoint(m, p0=200e3)
    direction = rng.normal(size=3)
    for step in range(300):
        if step % 25 == 0:
            direction = rng.normal(size=3)
        d = 10**rng.uniform(-6, -3)*direction/np.linalg.norm(direction)
        deps = np.array([d[0], d[1], 0.0, d[2]])
        point.update(deps)
        assert np.all(np.isfinite(point.stress)) and np.all(np.isfinite(point.ddsdde))
        if np.all(check_fabric(point, mu)):
            # the assembly has fallen apart (all hexagons open): stress must be zero
            assert np.allclose(point.stress, 0.0)
            break
    check_fabric(point, mu)


def test_loose_assembly_carries_no_tension():
    """Stretching the specimen opens every hexagon: stress goes to zero, never to tension."""
    point = hmicro.MaterialPoint(hmicro.HModel.paper_table2(), p0=200e3)
    for _ in range(50):
        point.update([2e-4, 2e-4, 0, 0])
    assert np.all(point.stress[:3] <= 0) and np.allclose(point.stress, 0, atol=1e-9)
    assert point.fraction_open == 1.0
    # and re-compression closes contacts again and builds stress back
    for _ in range(200):
        point.update([-2e-4, -2e-4, 0, 0])
    assert point.fraction_open < 1.0 and np.all(point.stress[:2] < 0)


def test_shared_library_exports_the_umat_symbol():
    out = subprocess.run(["nm", "-D", "--defined-only", hmicro.library_path()],
                         capture_output=True, text=True, check=True).stdout
    syms = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert "umat_" in syms and "hmicro_umat" in syms


def test_umat_is_reentrant_across_threads():
    """Eight threads calling umat_ concurrently (ctypes drops the GIL) on different points get
    exactly the results of sequential calls: no shared mutable state in the kernel."""
    m = hmicro.HModel.paper_table2()
    p = hmicro.MaterialPoint(m, p0=200e3)
    incs = [np.array([-1e-4*(1 + 0.1*k), 3e-5*k, 0, 1e-5*(k - 4)]) for k in range(8)]

    def run(k):
        s, sv = p.stress.copy(), p.statev.copy()
        for _ in range(60):
            s, sv, dd, pn, _ = call_umat(s, sv, incs[k], m.props, 3, 1)
        return s

    expected = [run(k) for k in range(8)]
    results = [None]*8

    def worker(k):
        results[k] = run(k)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(8):
        assert np.array_equal(results[k], expected[k])
    # and the UMAT gives the same as the Python path
    q = p.copy()
    for _ in range(60):
        q.update(incs[3])
    np.testing.assert_array_equal(q.stress, expected[3])


def test_sse_is_the_work_of_the_increment_from_the_initial_state():
    """umat_ adds to SSE the trapezoidal specific work (sigma_start + sigma_end)/2 : deps, where
    on the first call sigma_start is the initial state built from P0 (STRESS comes in as 0)."""
    m = hmicro.HModel.paper_table2()
    dstran = np.array([-1e-4, 2e-5, 0.0, 1e-5])
    s, sv, dd, pn, sse = call_umat(np.zeros(4), np.zeros(m.nstatv), dstran, m.props, 3, 1)
    s0 = np.array([-m.p0, -m.p0, -m.p0, 0.0])
    assert sse == pytest.approx(0.5*np.dot(s0 + s, dstran), rel=1e-12)
    s2, sv2, dd2, pn2, sse2 = call_umat(s, sv, dstran, m.props, 3, 1)
    assert sse2 == pytest.approx(0.5*np.dot(s + s2, dstran), rel=1e-12)
