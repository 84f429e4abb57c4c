"""CalculiX (ccx 2.20 from Debian's source package) compiled with the hmicro UMAT.

The ccx build (about 70 s on two cores) is cached under ~/.cache/hmicro (or $HMICRO_CACHE) and
shared by all tests; $HMICRO_CCX points the tests to an existing build. Without the build
dependencies the tests are skipped with the reason, unless HMICRO_REQUIRE_CCX=1 (CI), where a
failed build is an error."""
from __future__ import annotations

import os
import re
import sys

import numpy as np
import pytest

import hmicro
from hmicro import lab
from hmicro.fe import calculix as C

REQUIRE = os.environ.get("HMICRO_REQUIRE_CCX") == "1"


def _notice(config, text: str) -> None:
    """A line on the terminal now, whatever the output capture (-s or not)."""
    tr = config.pluginmanager.get_plugin("terminalreporter")
    capman = config.pluginmanager.get_plugin("capturemanager")
    if tr is not None and capman is not None:
        with capman.global_and_fixture_disabled():    # past the fd capture of the fixture
            tr.write_line("")
            tr.write_line(text, yellow=True, bold=True)
    else:
        print(text, file=sys.__stderr__, flush=True)


@pytest.fixture(scope="session")
def ccx(pytestconfig):
    try:
        if not os.environ.get("HMICRO_CCX") and C.cached_ccx() is None:
            _notice(pytestconfig, "test_calculix: building CalculiX 2.20 with the hmicro UMAT "
                    f"(about 70-90 s on 2 cores, once; cached in {C.cache_root()}) ...")
        return C.find_ccx()
    except C.CalculixError as exc:
        if REQUIRE:
            raise
        pytest.skip(f"CalculiX with the hmicro UMAT cannot be built here: {exc}")


@pytest.fixture(scope="module")
def single_element(ccx, tmp_path_factory):
    mat = hmicro.HModel.paper_table2()
    wd = tmp_path_factory.mktemp("ccx_single")
    res, dat = C.run(C.single_element_deck(mat, mat.p0, 0.04, 100), ccx=ccx, workdir=wd,
                     timeout=300)
    assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
    return mat, C.read_dat(dat)


def test_single_element_matches_material_point(single_element):
    """One CPE4 element, drained biaxial at 200 kPa to 4 % axial strain in 100 increments.
    The UMAT sees NTENS = 6 (ccx expands the element to C3D8) and each converged increment
    is one UMAT call from the previous state, so MaterialPoint driven by the strains ccx
    prints gives ccx's stresses to the print precision (7 digits): agreement to 1e-4
    relative at all 8 integration points and increments."""
    mat, dat = single_element
    p0 = mat.p0
    strain = dat["strain"].copy()
    strain[..., 3:] *= 2.0                       # ccx prints tensor shear
    assert np.abs(strain[..., 2]).max() == 0.0   # plane strain: no out-of-plane strain
    for ip in range(strain.shape[1]):
        dstran = np.diff(np.vstack([np.zeros(6), strain[:, ip]]), axis=0)
        pt = hmicro.MaterialPoint(mat, stress=[-p0, -p0, -p0, 0, 0, 0], ntens=6)
        ref = np.array([pt.update(de)[0] for de in dstran])
        np.testing.assert_allclose(dat["stress"][:, ip], ref, rtol=1e-4, atol=1e-4*p0)
    # the run is the drained biaxial test through its peak (kernel: 451 kPa at 1.75 %)
    r = C.dat_result(dat, p0=p0)
    k = int(np.argmax(r["q"]))
    assert 0.010 < r["axial_strain"][k] < 0.025
    assert 2.0*p0 < r["q"][k] < 2.5*p0
    np.testing.assert_allclose(r["sigma2"][2:], p0, rtol=1e-3)


def test_dat_result_names_and_state_variables(single_element):
    """The reader gives the Python driver's names in soil convention, and the SDV block
    holds our STATEV layout (INIT = 1, MODEL = 1, NDIR = 90, void ratio near the kernel's)."""
    mat, dat = single_element
    r = C.dat_result(dat, p0=mat.p0)
    for key in ("axial_strain", "lateral_strain", "volumetric_strain", "sigma1", "sigma2", "p",
                "q", "void_ratio", "stress", "strain"):
        assert key in r
    assert dat["sdv"].shape[2] == mat.nstatv
    np.testing.assert_array_equal(dat["sdv"][:, :, :3], np.broadcast_to([1.0, 1.0, 90.0],
                                                                       dat["sdv"][:, :, :3].shape))
    e0 = hmicro.MaterialPoint(mat, p0=mat.p0, ntens=6).void_ratio
    assert abs(r["void_ratio"][1] - e0) < 1e-3*e0
    assert r["axial_strain"][-1] == pytest.approx(0.04, rel=1e-6)


def test_too_few_depvar_gives_our_message(ccx, tmp_path):
    """*DEPVAR one short: ccx does not finish and its output carries the kernel's message
    (NSTATV given, needed, and what to set)."""
    mat = hmicro.HModel.paper_table2()
    res, _ = C.run(C.single_element_deck(mat, mat.p0, 0.01, 5, nstatv=mat.nstatv - 1),
                   ccx=ccx, workdir=tmp_path, timeout=300)
    text = res.stdout + res.stderr
    assert "Job finished" not in text
    assert (f"too few state variables: NSTATV = {mat.nstatv - 1}, the model needs "
            f"{mat.nstatv} for NDIR = 90") in text
    assert "set *DEPVAR to at least that" in text
    assert f"material {C.MATERIAL_NAME}" in text or "material HMICRO" in text


def test_specimen_rough_platens_same_with_one_and_two_threads(ccx, tmp_path):
    """A 4 x 8 CPE4 specimen between rough platens, drained at 200 kPa, to 1.2 % axial strain
    (before the element test's peak at 1.75 %): ccx finishes with OMP_NUM_THREADS = 1 and 2,
    the UMAT being called from two threads in the second run, and the stress fields agree to
    1e-9 relative (the kernel is re-entrant; only the order of ccx's sums may differ). The
    platen friction makes the field non-homogeneous (axial stress varies by more than 10 %
    of its mean over the integration points)."""
    mat = hmicro.HModel.paper_table2()
    deck = C.specimen_deck(mat, mat.p0, 0.012, 24, nx=4, ny=8)
    out = {}
    for n in (1, 2):
        res, dat = C.run(deck, ccx=ccx, threads=n, workdir=tmp_path / f"t{n}", timeout=600)
        assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
        if n == 2 and (os.cpu_count() or 1) >= 2:      # ccx caps its threads at the cpu count
            assert "Using up to 2 cpu(s) for the stress calculation" in res.stdout
        out[n] = C.read_dat(dat)
    s1, s2 = out[1]["stress"], out[2]["stress"]
    assert s1.shape == (24, 4*8*8, 6)
    np.testing.assert_allclose(s2, s1, rtol=1e-9, atol=1e-9*np.abs(s1).max())
    axial = s1[-1, :, 1]
    assert axial.std() > 0.1*abs(axial.mean())


def _explicit(ccx, wd, rough, nx, ny, threads=1):
    mat = hmicro.HModel.paper_table2()
    eps, T = 0.04, 0.02
    deck = C.specimen_explicit_deck(mat, mat.p0, eps, T, 1e-5, nx, ny, rough=rough,
                                    frequency=100)
    res, dat = C.run(deck, ccx=ccx, threads=threads, workdir=wd, timeout=600)
    assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
    stable = float(re.search(r"stable time increment:(\S+)", res.stdout).group(1))
    chosen = float(re.search(r"SELECTED time increment:(\S+)", res.stdout).group(1))
    assert chosen == pytest.approx(1e-5) and chosen < stable
    r = C.specimen_response(dat, 0.05, 0.1, eps, T, mat.p0)
    ref = lab.drained_biaxial(mat, axial_strain=eps, steps=400)
    hom = np.interp(r["axial_strain"], ref["axial_strain"], ref["sigma1"])
    return mat, r, hom


def test_explicit_smooth_platens_follow_the_driver(ccx, tmp_path):
    """*DYNAMIC, EXPLICIT on a 1 x 2 CPE4 specimen between smooth platens, drained at 200 kPa,
    4 % axial strain in 0.02 s (2000 increments of 1e-5 s, below ccx's stable 6.5e-5 s): the
    specimen stays homogeneous, so the platen's axial stress is the drained biaxial response of
    the Python driver, through the peak and the softening, up to the inertia of a
    quasi-static run. Measured: within 4 kPa of the driver from 0.5 % on (asserted 1 % of
    sigma1), kinetic energy below 1e-2 of the platen work there, axial stress uniform to 1 %
    (asserted 3 %), peak at 1.7 % (driver 1.75 %)."""
    mat, r, hom = _explicit(ccx, tmp_path, False, 1, 2)
    late = r["axial_strain"] > 0.005
    np.testing.assert_allclose(r["sigma1"][late], hom[late], rtol=0.01)
    assert np.all(r["kinetic_energy"][late] < 1e-2*r["work"][late])
    assert np.all(r["cv_axial_stress"] < 0.03)
    k = int(np.argmax(r["sigma1"]))
    assert 0.014 < r["axial_strain"][k] < 0.021
    assert r["sigma1"][-1] < 0.95*r["sigma1"][k]


@pytest.fixture(scope="module")
def explicit_rough(ccx, tmp_path_factory):
    """The explicit 4 x 8 rough-platen run (2 threads), shared by two tests."""
    return _explicit(ccx, tmp_path_factory.mktemp("ccx_explicit_rough"), True, 4, 8, threads=2)


def test_explicit_rough_platens_run_past_the_peak(explicit_rough):
    """The same explicit run on a 4 x 8 specimen between rough platens (2 threads), where the
    implicit run with ccx's default convergence criteria stalls at 1.42 %: it reaches 4 %
    axial strain, past the homogeneous peak strain (1.75 %) and past its own peak (measured
    801 kPa at 2.1 %, the homogeneous one 651 kPa at 1.75 %: the platens' friction confines
    the ends; 717 kPa at 1.7 % on
    8 x 16), softening to 743 kPa (asserted: below 0.95 of the peak), quasi-static (kinetic
    energy below 1e-2 of the platen work from 1 % on, measured 3e-3 and less). The field is
    non-homogeneous from the start (dead zones under the platens) and the non-homogeneity
    grows after the peak: the scatter (std/mean over the points) of the axial stress grows
    from 0.70 at the peak to 0.98 at 4 % (asserted: by a fifth), and that of the increment of
    shear strain between prints is larger after the peak (0.51-0.64, mean 0.56) than before
    the homogeneous peak (0.41-0.50 from 0.4 %, mean 0.46) (asserted: means 0.03 apart)."""
    mat, r, hom = explicit_rough
    e = r["axial_strain"]
    assert e[-1] == pytest.approx(0.04)
    k = int(np.argmax(r["sigma1"]))
    assert 0.0175 < e[k] < 0.03                      # the specimen's peak, after the element's
    assert r["sigma1"][-1] < 0.95*r["sigma1"][k]
    assert r["sigma1"][k] > hom.max()               # confinement by the rough platens
    assert np.all(r["kinetic_energy"][e > 0.01] < 1e-2*r["work"][e > 0.01])
    cvs, cvg = r["cv_axial_stress"], r["cv_shear_increment"]
    assert cvs[-1] > 1.2*cvs[k]
    pre = (e > 0.004) & (e < 0.0175)
    post = e > e[k]
    assert cvg[post].mean() > cvg[pre].mean() + 0.03


def test_dat_result_is_a_driver_result_on_the_same_curve(single_element):
    """The reader returns the driver's Result (same names, units, convention), and the ccx
    single-element curve lies on the Python driver's curve for the same drained biaxial test:
    q within 1e-4 of its peak at every increment (measured: 1.8e-5 p0; ccx's equilibrium
    tolerance and its 7-digit print are the difference)."""
    mat, dat = single_element
    r = C.dat_result(dat, p0=mat.p0, material=mat)
    assert isinstance(r, hmicro.Result)
    assert r.units["q"] == "Pa" and r.units["axial_strain"] == "-"
    ref = hmicro.lab.drained_biaxial(mat, mat.p0, 0.04, 100)
    assert len(r) == len(ref)
    np.testing.assert_allclose(r.axial_strain, ref.axial_strain, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(r.q, ref.q, rtol=0, atol=1e-4*ref.q.max())
    np.testing.assert_allclose(r.volumetric_strain, ref.volumetric_strain, rtol=0, atol=2e-6)


def test_implicit_rough_platens_pass_the_peak_on_the_explicit_curve(ccx, explicit_rough,
                                                                   tmp_path):
    """The implicit (*STATIC) 4 x 8 rough-platen specimen of specimen_deck, drained at 200 kPa,
    to 2.5 % axial strain (at most 50 increments of 0.05 %, automatic cutbacks). With ccx's
    default convergence criteria it stops at 1.42 %; the deck accepts increments on ccx's
    force criterion (residual at most 0.5 % of the time-averaged force) with the
    displacement-correction criterion relaxed (*CONTROLS, PARAMETERS=FIELD: 0.005, 1).
    Expected: ccx finishes at 2.5 %, past the homogeneous peak strain (1.75 %) and past the
    specimen's own peak (measured 799 kPa at 2.14 %; the explicit run: 801 kPa at 2.1 %),
    and the platen stress is the explicit run's (an independent solution method: no global
    Newton) within 2 % from 0.5 % to 2.5 % (measured: at most 7 kPa, 1.1 %)."""
    mat, rx, hom = explicit_rough
    eps = 0.025
    deck = C.specimen_deck(mat, mat.p0, eps, 50, nx=4, ny=8)
    assert "*CONTROLS, PARAMETERS=FIELD\n0.005, 1\n" in deck
    res, dat = C.run(deck, ccx=ccx, threads=1, workdir=tmp_path, timeout=600)
    assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
    d = C.read_dat(dat)
    e = d["time"]*eps
    s1 = -d["rf_total"][:, 1]/0.05
    assert e[-1] == pytest.approx(eps, rel=1e-6)
    k = int(np.argmax(s1))
    assert 0.0175 < e[k] < 0.024                    # an interior maximum, past the element's
    assert s1[-1] < s1[k]
    grid = np.linspace(0.005, eps, 21)
    np.testing.assert_allclose(np.interp(grid, e, s1),
                               np.interp(grid, rx["axial_strain"], rx["sigma1"]), rtol=0.02)
