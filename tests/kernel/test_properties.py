"""Property-based tests of the UMAT contract (hypothesis): random PROPS inside and outside the
valid ranges, random strain paths with host-style cutbacks, random STATEV corruption and odd
host arguments. Whatever is drawn:

* a refused call gives STRESS and STATEV back bit for bit;
* an accepted call returns finite stress, tangent and state;
* no accepted call of the H-model returns a tensile principal stress beyond round-off (the
  microdirectional model can: docs/microdir.md, "Tension", says when and why);
* contact forces stay admissible: compressive normal forces and Coulomb-bounded tangential
  ones (H-model |T1| <= tan(phi_g) N1, microdirectional |g_t| <= tan(phi_g) g_n);
* every message is printable, one line, without Fortran overflow asterisks;
* 8 threads with 256 KiB stacks give, bit for bit, the sequential results.

The draws are derandomised in CI (profile "ci"), so a CI failure is reproducible.
"""
from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

hyp = pytest.importorskip("hypothesis") if os.environ.get("CI") != "true" else \
    __import__("hypothesis")
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import hmicro  # noqa: E402
from hmicro import _kernel  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::hmicro.UnitWarning")  # hostile values on purpose

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") == "true" else "dev")

FINITE_JUNK = [0.0, -0.0, -1.0, 1e-300, 5e-324, 1e300, -1e300, np.finfo(float).max]
NONFINITE = [np.nan, np.inf, -np.inf]


def odd(values):
    """A strategy for hostile values: junk, non-finite, or anything."""
    return st.sampled_from(values + FINITE_JUNK + NONFINITE) | st.floats(allow_nan=True)


@st.composite
def hmodel_props(draw, valid_only=False):
    """PROPS of the H-model, most within the valid ranges, some outside (unless valid_only)."""
    good = {
        "MODEL": 1.0,
        "KN": draw(st.floats(1e4, 1e9)),
        "KT": draw(st.floats(1e3, 1e9)),
        "PHI_G": draw(st.floats(5.0, 85.0)),
        "ALPHA0": draw(st.floats(25.0, 70.0)),
        "RG": draw(st.floats(1e-4, 5e-3)),
        "NDIR": float(draw(st.integers(4, 48))),
        "P0": draw(st.floats(1e3, 1e6)),
        "DE_SUB": draw(st.sampled_from([0.0, 1e-3, 5e-3, 2e-2])),
        "DE_MAX": draw(st.sampled_from([0.0, 1e-2, 5e-2])),
    }
    props = np.array(list(good.values()))
    if not valid_only and draw(st.booleans()):
        i = draw(st.integers(0, len(props) - 1))
        props[i] = draw(odd([props[i]*10, props[i]/10, 90.0, 720.5, 1e-7]))
    return props


@st.composite
def microdir_props(draw, valid_only=False):
    good = [2.0, draw(st.floats(1e4, 1e8)), draw(st.floats(1e3, 1e8)),
            draw(st.floats(5.0, 45.0)), draw(st.sampled_from([0.0, 20.0, 40.0])),
            draw(st.floats(1.0, 100.0)), draw(st.floats(0.0, 20.0)),
            float(draw(st.sampled_from([7, 13, 19, 25, 43]))), draw(st.floats(1e3, 1e6)),
            0.0, 0.0]
    props = np.array(good)
    if not valid_only and draw(st.booleans()):
        i = draw(st.integers(0, len(props) - 1))
        props[i] = draw(odd([props[i]*10, 91.0, 12.0, 2000.0]))
    return props


@st.composite
def paths(draw, ntens):
    """Strain increments (tension positive): a random direction per stage, sizes from 1e-6
    to 3e-2, with unloading and shear; some increments NaN."""
    incs = []
    for _ in range(draw(st.integers(1, 4))):
        d = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=ntens, max_size=ntens)))
        if ntens == 4:
            d[2] = 0.0
        size = 10.0**draw(st.floats(-6.0, -1.5))
        nrm = np.max(np.abs(d))
        d = d/nrm*size if nrm > 0 else d
        incs += [d]*draw(st.integers(1, 8))
    if draw(st.integers(0, 9)) == 0:
        incs.insert(draw(st.integers(0, len(incs))), np.full(ntens, np.nan))
    return incs


def layout(ntens):
    return (3, 1) if ntens == 4 else (3, 3)


def principal_tension(stress, ntens):
    """Largest principal stress (tension positive) and the stress scale."""
    s = np.zeros((3, 3))
    s[0, 0], s[1, 1], s[2, 2], s[0, 1] = stress[0], stress[1], stress[2], stress[3]
    if ntens == 6:
        s[0, 2], s[1, 2] = stress[4], stress[5]
    s = s + np.triu(s, 1).T
    return float(np.linalg.eigvalsh(s).max()), float(np.abs(s).max())


def check_message(status, info, props):
    msg = hmicro.kernel.api.message(status, info, props)
    assert "**" not in msg and msg.isprintable() and msg.strip() and "\n" not in msg, msg


def forces_admissible(props, statev, model):
    """Compressive normal forces, Coulomb-bounded tangential ones and, for the H-model, Eq. 14
    (through the kernel's own fabric entry, with the state the update returned)."""
    ndir = int(props[6] if model == 1 else props[7])
    mu = np.tan(np.radians(props[3]))
    if model == 1:
        theta, alpha, n1, t1, n2, d1, d2, reg, e, status = _kernel.hm_fabric(props, statev, ndir)
        assert status == 0
        kn, rg = props[1], props[5]
        # N1 = kn (2 rg - d1) is read back from the stored lengths (d1 = L2/(2 SINA)): its
        # round-off is a few kn 2 rg eps, absolute (the overlap is a difference of nearly equal
        # lengths), and it enters the Coulomb bound times tan(phi_g) (at PHI_G = 81.6 deg,
        # overlaps of 5e-7 of 2 rg: |T1| - tan(phi_g) N1 = 2.8e-9 N on a sliding contact,
        # 4e-10 relative, within 4 (1 + tan(phi_g)) kn 2 rg eps = 1.3e-8 N)
        tol = 4*(1.0 + mu)*kn*2*rg*np.finfo(float).eps + 1e-9*np.abs(n1)
        assert np.all(n1 >= 0) and np.all(n2 >= 0)
        assert np.all(np.abs(t1) <= mu*n1 + tol)
        # equilibrium of side grain 2 along n (Eq. 14), with N2 = 0 where contact 2 is open
        # (docs/hmodel.md), to the solves' tolerance: 1e-9 of the largest N1, plus 100 times
        # the angle tolerance (1e-14 rad) times the stiffness of Eq. 14 in alpha, of order
        # (kn + kt) 2 rg per radian (measured 3.4e-10 N at kt = 9.6e6 N/m, rg = 3.9 mm; before
        # the contact-2 rule the same case gave 1.7e-2 N at N1 = 0.09 N)
        resid = n2 - n1*np.cos(alpha) - t1*np.sin(alpha)
        tol14 = 1e-9*np.max(n1, initial=0.0) + 1e-12*(kn + props[2])*2*rg
        assert np.all(np.abs(resid) <= tol14), f"Eq. 14 residual {np.abs(resid).max():.3g} N"
    else:
        n, w, g, gn, om, reg, cone, status = _kernel.hm_md_fabric(props, statev, ndir)
        assert status == 0
        g = np.array(g).T
        n = np.array(n).T
        g = g/max(np.abs(g).max(), 1e-300)      # scaled: no overflow in the norms below
        gnp = np.einsum("ij,ij->i", g, n)
        gt = np.linalg.norm(g - gnp[:, None]*n, axis=1)
        assert np.all(gnp >= -1e-12)
        assert np.all(gt <= mu*np.maximum(gnp, 0)*(1 + 1e-9) + 1e-12)


def drive(props, ntens, incs, stress0=None):
    """Drive one point as a host would: the first call builds the state; a recoverable
    refusal is retried with the increment cut back (halved, up to 6 times); a fatal one, or a
    seventh refusal, ends the path. Every call is checked against the contract."""
    ndi, nshr = layout(ntens)
    model = int(props[0]) if np.isfinite(props[0]) else 0
    nst = 18 + 4*295 if ntens == 6 else 7 + 5*720
    stress = np.zeros(ntens) if stress0 is None else np.array(stress0, dtype=float)
    statev = np.zeros(nst)
    first = True
    queue = [(d, 0) for d in incs]          # (increment, cutbacks so far)
    if queue and first:
        queue.insert(0, (np.zeros(ntens), 0))
    accepted = 0
    while queue:
        d, cut = queue.pop(0)
        s_in, st_in = stress.copy(), statev.copy()
        s, stv = stress.copy(), statev.copy()
        ddsdde, nsub, status, info = _kernel.hm_update(s, stv, d, props, ndi, nshr)
        if status != 0:
            assert np.array_equal(s.view(np.uint64), s_in.view(np.uint64)), "stress changed"
            assert np.array_equal(stv.view(np.uint64), st_in.view(np.uint64)), "state changed"
            check_message(status, info, props)
            name, recoverable = hmicro.kernel.api.status_info(status)
            if recoverable and np.all(np.isfinite(d)) and cut < 6:
                queue[:0] = [(d/2, cut + 1), (d/2, cut + 1)]
                continue
            return accepted                     # fatal, or 6 cutbacks: the host stops
        first = False
        assert np.all(np.isfinite(s)) and np.all(np.isfinite(stv)) and \
            np.all(np.isfinite(ddsdde)), "non-finite result on success"
        if model == 1:
            tension, scale = principal_tension(s, ntens)
            assert tension <= 1e-7*scale + 1e-9, f"tensile principal stress {tension} ({scale})"
        forces_admissible(props, stv, model)
        stress, statev = s, stv
        accepted += 1
    return accepted


# the review's example: PHI_G = 45 above ALPHA0 = 32 (admissible at the isotropic start),
# then lateral extension: side forces would turn tensile (issue example: sigma11 = +372 Pa)
ISSUE_PROPS = np.array([1.0, 1e6, 5e5, 45.0, 32.0, 1e-3, 36.0, 200e3, 0.0, 0.0])


@settings(max_examples=500)
@given(props=hmodel_props(), incs=paths(4))
@example(props=ISSUE_PROPS, incs=[np.array([2e-4, -1e-4, 0.0, 0.0])]*60)
@example(props=ISSUE_PROPS, incs=[np.array([1e-3, 0.0, 0.0, 0.0])]*20)
# found by hypothesis: a steep friction angle, stiff contacts, tiny overlaps (the round-off of
# N1 read back from the state, times tan(phi_g), in the Coulomb check)
@example(props=np.array([1.0, 238649245.0, 1000.0, 81.625, 5.4, 0.004042237915294357, 13.0,
                         976841.0, 0.0, 0.0]),
         incs=[np.zeros(4), np.array([1e-5, 0.0, 0.0, 1e-5]), np.zeros(4)])
def test_hmodel_random_props_and_paths(props, incs):
    drive(props, 4, incs)


@settings(max_examples=120)
@given(props=microdir_props(), incs=paths(6))
def test_microdir_random_props_and_paths(props, incs):
    drive(props, 6, incs)


def corrupt_and_check(props, ntens, ncorrupt, data):
    """A valid state with random entries overwritten: either refused (nothing written) or
    accepted with every property above (corruption that is itself a valid state)."""
    model = int(props[0])
    ndi, nshr = layout(ntens)
    nst = 7 + 5*int(props[6]) if model == 1 else 18 + 4*int(props[7])
    stress = np.zeros(ntens)
    statev = np.zeros(nst)
    ddsdde, nsub, status, info = _kernel.hm_update(stress, statev, np.zeros(ntens), props, ndi,
                                                   nshr)
    if status != 0:
        return
    for _ in range(ncorrupt):
        i = data.draw(st.integers(0, nst - 1))
        with np.errstate(over="ignore"):   # (1.5 times an entry already corrupted to a huge one)
            statev[i] = data.draw(odd([statev[i]*-1, statev[i]*1.5, 0.5, 2.0]))
    d = np.array([-1e-4, 3e-5, 1e-5, 2e-5, 0.0, 1e-5])[:ntens]
    if ntens == 4:
        d[2] = 0.0
    s, stv = stress.copy(), statev.copy()
    ddsdde, nsub, status, info = _kernel.hm_update(s, stv, d, props, ndi, nshr)
    if status != 0:
        assert np.array_equal(s.view(np.uint64), stress.view(np.uint64))
        assert np.array_equal(stv.view(np.uint64), statev.view(np.uint64))
        check_message(status, info, props)
        return
    assert np.all(np.isfinite(s)) and np.all(np.isfinite(stv))
    if model == 1:
        tension, scale = principal_tension(s, ntens)
        assert tension <= 1e-7*scale + 1e-9
    forces_admissible(props, stv, model)


@settings(max_examples=300)
@given(props=hmodel_props(valid_only=True), ncorrupt=st.integers(1, 6), data=st.data())
def test_hmodel_random_state_corruption(props, ncorrupt, data):
    corrupt_and_check(props, 4, ncorrupt, data)


@settings(max_examples=150)
@given(props=microdir_props(valid_only=True), ncorrupt=st.integers(1, 6), data=st.data())
def test_microdir_random_state_corruption(props, ncorrupt, data):
    corrupt_and_check(props, 6, ncorrupt, data)


@settings(max_examples=150)
@given(ntens=st.integers(-2, 9), ndi=st.integers(-1, 4), nshr=st.integers(-1, 4),
       nstatv_extra=st.integers(-3, 50), props=hmodel_props(valid_only=True),
       nprops_cut=st.integers(0, 3))
def test_odd_host_arguments(ntens, ndi, nshr, nstatv_extra, props, nprops_cut):
    """Odd NTENS/NDI/NSHR, too short or too long STATEV, truncated PROPS: refused with a
    message, nothing written, or accepted with a finite result (NTENS = 4/6 layouts only)."""
    n = max(ntens, 1)
    need = 7 + 5*int(props[6])
    statev = np.zeros(max(need + nstatv_extra, 1))
    statev[need:] = 7.0
    stress = np.full(n, -1e5)
    p = props[:len(props) - nprops_cut]
    s, stv = stress.copy(), statev.copy()
    try:
        ddsdde, nsub, status, info = _kernel.hm_update(s, stv, np.zeros(n), p, ndi, nshr)
    except Exception as exc:            # f2py's own shape checks, before the kernel
        assert "dimension" in str(exc) or "shape" in str(exc) or "failed" in str(exc), exc
        return
    if status != 0:
        assert np.array_equal(s, stress) and np.array_equal(stv, statev)
        check_message(status, info, p)
    else:
        assert (n, ndi, nshr) in ((4, 3, 1), (6, 3, 3)) and len(p) >= 10
        assert np.all(np.isfinite(s)) and np.all(stv[need:] == 7.0)


CC = shutil.which("gcc") or shutil.which("cc")


@pytest.fixture(scope="module")
def threads_exe(tmp_path_factory):
    if CC is None:
        if os.environ.get("HMICRO_REQUIRE_CC") == "1":
            raise RuntimeError("no C compiler on PATH and HMICRO_REQUIRE_CC=1")
        pytest.skip("no C compiler")
    from pathlib import Path
    lib = Path(hmicro.library_path())
    out = tmp_path_factory.mktemp("props_threads") / "test_threads"
    subprocess.run([CC, "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-O1", "-pthread", "-I",
                    hmicro.include_path(), str(Path(__file__).resolve().parents[1] / "c" / "test_threads.c"),
                    "-o", str(out), str(lib), f"-Wl,-rpath,{lib.parent}", "-lm"], check=True)
    return out


@settings(max_examples=8)
@given(props=st.one_of(hmodel_props(valid_only=True), microdir_props(valid_only=True)))
def test_threads_with_small_stacks_are_bit_identical(threads_exe, props):
    """8 threads with 256 KiB stacks and an oversized STATEV, on drawn materials: each
    thread's stress equals the sequential one bit for bit (or every thread fails alike)."""
    ntens = 4 if props[0] == 1 else 6
    ndir = int(props[6] if ntens == 4 else props[7])
    need = 7 + 5*ndir if ntens == 4 else 18 + 4*ndir
    stdin = " ".join([str(len(props))] + [repr(float(x)) for x in props]
                     + [str(ntens), str(need + 1000), repr(float(props[7 if ntens == 4 else 8])),
                        "8", "200", "1", "256"])
    res = subprocess.run([str(threads_exe)], input=stdin + "\n", capture_output=True,
                         text=True, timeout=120)
    assert res.returncode in (0, 1), f"crash: exit {res.returncode} {res.stderr}"
    assert res.stdout.startswith("OK") or res.stdout.startswith("STATUS"), res.stdout
