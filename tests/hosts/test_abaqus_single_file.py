"""The single-file Abaqus source (hmicro/abaqus/hmicro_umat_abaqus.f, generated from the kernel
sources by the build) compiles with gfortran against a stand-in ABA_PARAM.INC and stand-in
utility routines, and at one integration point driven along the drained biaxial strain path it
gives the stresses of hmicro.MaterialPoint to round-off (1e-12 relative): it is the same code."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import hmicro
from fe_paths import drained_biaxial_increments, strain_controlled

HERE = Path(__file__).resolve().parents[1] / "abaqus"
FC = shutil.which("gfortran")
pytestmark = pytest.mark.skipif(FC is None, reason="gfortran not on PATH")


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    d = tmp_path_factory.mktemp("abaqus")
    src = Path(hmicro.abaqus_source_path())
    # the compile line of the docs (free form; Abaqus/ifort reads the !DIR$ FREEFORM line)
    subprocess.run([FC, "-ffree-form", "-O2", "-frecursive", "-I", str(HERE), "-c", str(src),
                    "-o", "umat.o"], cwd=d, check=True, capture_output=True, text=True)
    subprocess.run([FC, "-O2", str(HERE / "abaqus_standin.f90"), "umat.o", "-o", "drv"],
                   cwd=d, check=True, capture_output=True, text=True)
    return d / "drv"


def run(drv, props, ntens, nstatv, stress0, dstran):
    text = "\n".join([str(len(props)), " ".join(f"{x:.17g}" for x in props),
                      f"{ntens} {nstatv} {len(dstran)}", " ".join(f"{x:.17g}" for x in stress0)]
                     + [" ".join(f"{x:.17g}" for x in de) for de in dstran]) + "\n"
    return subprocess.run([str(drv)], input=text, capture_output=True, text=True, timeout=120)


def test_single_file_is_generated_free_form():
    """The file opens with the Intel free-form directive and holds no meson-only entry."""
    text = Path(hmicro.abaqus_source_path()).read_text()
    assert text.splitlines()[0] == "!DIR$ FREEFORM"
    assert text.lower().count("\nsubroutine umat(") == 1
    assert "include 'ABA_PARAM.INC'" in text
    assert "bind(C" not in text


@pytest.mark.parametrize("ntens", [4, 6])
def test_single_file_umat_matches_material_point(driver, ntens):
    """Drained biaxial path at 200 kPa to 4 % axial strain (through the peak and into
    softening), 200 increments: stress agrees with MaterialPoint to 1e-12 relative, PNEWDT is
    left alone, and the lateral stress stays at -p0 (the path is the drained one)."""
    mat = hmicro.HModel.paper_table2()
    p0 = mat.p0
    dstran = drained_biaxial_increments(mat, p0, 0.04, 200, ntens=ntens)
    stress0 = np.zeros(ntens)
    stress0[:3] = -p0
    ref = strain_controlled(mat, stress0, dstran)
    res = run(driver, mat.props, ntens, mat.nstatv, stress0, dstran)
    assert res.returncode == 0, res.stdout + res.stderr
    out = np.loadtxt(res.stdout.splitlines())
    np.testing.assert_allclose(out[:, :ntens], ref, rtol=1e-12, atol=1e-12*p0)
    assert np.all(out[:, ntens] == 1.0)
    np.testing.assert_allclose(out[:, 0], -p0, rtol=1e-9)
    q = out[:, 0] - out[:, 1]
    assert q.max() > 2.0*p0 and q[-1] < 0.98*q.max()   # peak then softening


def test_single_file_too_few_depvar_terminates_with_message(driver):
    """NSTATV one short: the UMAT ends the analysis through STDB_ABQERR(-3) with our message."""
    mat = hmicro.HModel.paper_table2()
    res = run(driver, mat.props, 4, mat.nstatv - 1, [-2e5, -2e5, -2e5, 0.0],
              np.zeros((1, 4)))
    assert res.returncode == 3
    assert "STDB_ABQERR -3: hmicro UMAT error (material HMICRO, element 1, point 1)" in res.stdout
    assert f"NSTATV = {mat.nstatv - 1}, the model needs {mat.nstatv}" in res.stdout
