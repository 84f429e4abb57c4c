"""The C interface (include/hmicro.h, libhmicro_umat.so) driven by a small C program gives the
same stresses as hmicro.MaterialPoint on the same strain paths: both call one kernel, so the
agreement must be to round-off (1e-12 relative), not to a modelling tolerance."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import hmicro

HERE = Path(__file__).resolve().parents[1]
CC = shutil.which("gcc") or shutil.which("cc")
if CC is None and os.environ.get("HMICRO_REQUIRE_CC") == "1":
    raise RuntimeError("no C compiler (gcc) on PATH and HMICRO_REQUIRE_CC=1")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (gcc) on PATH")


@pytest.fixture(scope="module")
def capi_exe(tmp_path_factory):
    """tests/c/test_capi.c compiled against the installed header and shared library."""
    lib = Path(hmicro.library_path())
    out = tmp_path_factory.mktemp("capi") / "test_capi"
    cmd = [CC, "-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-I", hmicro.include_path(),
           str(HERE / "c" / "test_capi.c"), "-o", str(out), str(lib),
           f"-Wl,-rpath,{lib.parent}"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def paths(ntens: int, nsteps: int) -> np.ndarray:
    """Three strain-controlled paths (tension positive, engineering shear), [step, point, i]:
    biaxial-like compression with lateral expansion, compression with shear, and shear with
    unloading halfway."""
    d = np.zeros((nsteps, 3, ntens))
    d[:, 0, 0], d[:, 0, 1] = -1e-4, 0.45e-4
    d[:, 1, 0], d[:, 1, 1], d[:, 1, 3] = -0.6e-4, -0.2e-4, 0.8e-4
    d[:, 2, 3] = 1.2e-4
    d[nsteps//2:, 2, 3] = -1.2e-4
    d[:, 2, 0] = -0.1e-4
    return d


def run_c(exe, mat, stress0, dstran, nstatv):
    nsteps, npt, ntens = dstran.shape
    lines = [str(len(mat.props)), " ".join(f"{x:.17g}" for x in mat.props),
             f"{ntens} {nstatv} {npt} {nsteps}",
             " ".join(f"{x:.17g}" for x in np.asarray(stress0).ravel())]
    lines += [" ".join(f"{x:.17g}" for x in dstran[k].ravel()) for k in range(nsteps)]
    res = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = res.stdout.strip().splitlines()
    rows = np.array([[float(x) for x in line.split()] for line in out[:nsteps]])
    return rows, out[nsteps:]


@pytest.mark.parametrize("ntens", [4, 6])
def test_c_batch_and_umat_reproduce_material_point(capi_exe, ntens):
    """hmicro_update_batch (3 points, one call per step) and hmicro_umat (point 0) reproduce
    MaterialPoint.update on 250 increments (2.5 % axial strain, through the peak) to 1e-12
    relative; NTENS = 6 is the 3D-expanded plane strain CalculiX passes."""
    # alpha0 = 50 deg (Table 2 has 42.8) leaves room for an anisotropic initial stress
    mat = hmicro.HModel.paper_table2(alpha0=50.0)
    p0 = mat.p0
    nsteps = 250
    dstran = paths(ntens, nsteps)
    stress0 = np.zeros((3, ntens))
    stress0[:, :3] = -p0
    stress0[1, :2] = [-1.1*p0, -0.92*p0]        # an anisotropic initial stress
    stress0[1, 2] = -1.005*p0
    ref = np.zeros((nsteps, 3, ntens))
    for p in range(3):
        mp = hmicro.MaterialPoint(mat, stress=stress0[p], ntens=ntens)
        for k in range(nsteps):
            ref[k, p], _ = mp.update(dstran[k, p])
    rows, tail = run_c(capi_exe, mat, stress0, dstran, mat.nstatv)
    batch = rows[:, :3*ntens].reshape(nsteps, 3, ntens)
    umat0 = rows[:, 3*ntens:]
    scale = p0
    np.testing.assert_allclose(batch, ref, rtol=1e-12, atol=1e-12*scale)
    np.testing.assert_allclose(umat0, ref[:, 0], rtol=1e-12, atol=1e-12*scale)
    # the paths are not trivial: the deviator grew well beyond its initial value
    q = np.abs(ref[:, 0, 0] - ref[:, 0, 1])
    assert q.max() > 1.0*p0

    assert tail[0].split() == ["nstatv_needed", str(mat.nstatv), "0"]
    assert tail[1].startswith("too_few 23 NSTATV 0:")
    assert f"NSTATV = {mat.nstatv - 1}" in tail[1] and "*DEPVAR" in tail[1]
    # hmicro_update_batch_info: every point's own message, that of its single call
    single = tail[1].split(":", 1)[1]
    batch = [t for t in tail if t.startswith("too_few_batch ")]
    assert len(batch) == 3
    for p, t in enumerate(batch):
        assert t.startswith(f"too_few_batch {p} 23 0:") and t.split(":", 1)[1] == single, t
