"""OOFEM (``pip install --pre oofem``, wheel 2.6.0.dev1) running our shared library's UMAT.

OOFEM's AbaqusUserMaterial dlopens hmicro.library_path() and calls umat_ with NTENS = 6. The
run is a child Python process (hmicro.fe.oofem.run), about 0.3 s. Skipped, with the reason,
only when the oofem module cannot be imported (scripts/setup.sh test installs it), unless
HMICRO_REQUIRE_OOFEM=1 (CI), where that is an error."""
from __future__ import annotations

import os
import re

import numpy as np
import pytest

import hmicro
from hmicro import lab
from hmicro.fe import oofem as O

_reason = O.available()
if _reason is not None and os.environ.get("HMICRO_REQUIRE_OOFEM") == "1":
    raise RuntimeError(f"HMICRO_REQUIRE_OOFEM=1 but {_reason}")
pytestmark = pytest.mark.skipif(_reason is not None, reason=str(_reason))

NINC = 40
AXIAL = 0.04


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    mat = hmicro.HModel.paper_table2()
    wd = tmp_path_factory.mktemp("oofem_single")
    res, data = O.run(O.single_element_deck(mat, mat.p0, AXIAL, NINC), workdir=wd, timeout=300)
    return mat, data


def test_single_element_follows_the_driver(single):
    """One plane-strain quadrilateral in OOFEM, drained biaxial at 200 kPa to 4 % axial strain
    in 40 steps (axial displacement control, lateral face free under the initial stress),
    against hmicro.lab.drained_biaxial on the same 40 increments (Python driver, NTENS = 4):
    the homogeneous element is one material point, so both solve the same equations and differ
    only by the two Newton tolerances (OOFEM rtolv 1e-8, driver 1e-5 relative on the lateral
    stress). Measured: axial stress 3e-7 p0, lateral strain 5e-10; asserted: 1e-5 p0 and 1e-7
    at every step and Gauss point; lateral stress at -p0 to 1e-6 p0; plane strain exactly;
    the run passes the peak (kernel: q = 451 kPa at 1.8 % on this path)."""
    mat, d = single
    p0 = mat.p0
    s, e = d["stress"], d["strain"]
    assert s.shape == (NINC, 4, 6)
    ref = lab.drained_biaxial(mat, axial_strain=AXIAL, steps=NINC)
    s1 = np.asarray(ref["sigma1"])[1:]
    e2 = np.asarray(ref["lateral_strain"])[1:]
    np.testing.assert_allclose(-e[:, :, 1], np.linspace(AXIAL/NINC, AXIAL, NINC)[:, None].repeat(4, 1),
                               rtol=1e-12)
    np.testing.assert_allclose(-s[:, :, 1], s1[:, None].repeat(4, 1), rtol=0, atol=1e-5*p0)
    np.testing.assert_allclose(-e[:, :, 0], e2[:, None].repeat(4, 1), rtol=0, atol=1e-7)
    np.testing.assert_allclose(-s[:, :, 0], p0, rtol=0, atol=1e-6*p0)
    assert np.all(e[:, :, 2] == 0.0)
    r = O.result(d, p0=p0)
    k = int(np.argmax(r["q"]))
    assert 0.015 < r["axial_strain"][k] < 0.025 and 2.0*p0 < r["q"][k] < 2.5*p0
    assert r["q"][-1] < 0.95*r["q"][k]                   # softening after the peak


def test_material_point_replays_oofem(single):
    """MaterialPoint (NTENS = 6, the f2py path) driven by the strains OOFEM hands to the UMAT
    at each Gauss point reproduces OOFEM's stresses to round-off (measured 2e-13 p0, asserted
    1e-9 p0): OOFEM calls umat_ once per step from the committed state with the whole step's
    increment, in Abaqus's component order, and its initialstress reaches the kernel as the
    initial stress; S33 is the kernel's (S11 + S22)/2."""
    mat, d = single
    p0 = mat.p0
    for ip in range(d["stress"].shape[1]):
        dstran = np.diff(np.vstack([np.zeros(6), d["strain"][:, ip]]), axis=0)
        pt = hmicro.MaterialPoint(mat, stress=[-p0, -p0, -p0, 0, 0, 0], ntens=6)
        ref = np.array([pt.update(de)[0] for de in dstran])
        np.testing.assert_allclose(d["stress"][:, ip], ref, rtol=0, atol=1e-9*p0)
    np.testing.assert_allclose(d["stress"][:, :, 2],
                               0.5*(d["stress"][:, :, 0] + d["stress"][:, :, 1]),
                               rtol=0, atol=1e-9*p0)


def test_state_vector_layout(single):
    """OOFEM keeps our STATEV (numstate 457): INIT = 1, MODEL = 1, NDIR = 90 at every point;
    the void ratio starts at the kernel's initial one (within 1e-3) and the fraction of
    sliding hexagons is positive once loaded."""
    mat, d = single
    v = d["statev"]
    assert v.shape == (NINC, 4, mat.nstatv)
    np.testing.assert_array_equal(v[:, :, :3], np.broadcast_to([1.0, 1.0, 90.0], v[:, :, :3].shape))
    e0 = hmicro.MaterialPoint(mat, p0=mat.p0, ntens=6).void_ratio
    assert abs(v[0, 0, 3] - e0) < 1e-3*e0
    assert v[-1, 0, 4] > 0.0


def test_too_few_state_variables_is_reported(tmp_path):
    """numstate one short: OOFEM ignores PNEWDT and would finish; the kernel's message is on
    the output and hmicro.fe.oofem.run raises with it (NSTATV given, needed, what to set)."""
    mat = hmicro.HModel.paper_table2()
    deck = O.single_element_deck(mat, mat.p0, 0.01, 3, nstatv=mat.nstatv - 1)
    with pytest.raises(O.OofemError, match=f"too few state variables: NSTATV = "
                                           f"{mat.nstatv - 1}, the model needs {mat.nstatv}"):
        O.run(deck, workdir=tmp_path, timeout=300)
    res, _ = O.run(deck, workdir=tmp_path, timeout=300, check=False)
    assert res.returncode == 0                    # OOFEM itself does not stop
    # OOFEM passes CMNAME as char[80] without Fortran's hidden length, and the UMAT reads no
    # further than the length it is given: the name is HMICRO cut at whatever that slot holds
    assert re.search(r"material (H(M(I(C(RO?)?)?)?)?)?, element 1, point 0",
                     res.stdout + res.stderr)
