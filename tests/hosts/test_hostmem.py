"""Host memory at the UMAT and UDSM boundary, driven from C as a careless host would call:
NULL for every pointer Kratos GeoMechanics leaves NULL (PNEWDT, RPL, DDSDDT, DRPLDE, DRPLDT,
TEMP, DTEMP, PREDEF, DPRED, COORDS, DROT, CELENT, DFGRD0, DFGRD1, LAYER, KSPT), a CMNAME whose
hidden length is 1 or 3, and the PLAXIS-format User_Mod with NULL state pointers. Nothing may
crash, nothing is read past the length given, and the results are those of the same kernel
through hmicro_update, bit for bit."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

import hmicro

HERE = Path(__file__).resolve().parents[1]
CC = shutil.which("gcc") or shutil.which("cc")
if CC is None and os.environ.get("HMICRO_REQUIRE_CC") == "1":
    raise RuntimeError("no C compiler (gcc) on PATH and HMICRO_REQUIRE_CC=1")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (gcc) on PATH")

HMODEL = hmicro.HModel.paper_table2(alpha0=50.0)   # room for an anisotropic initial stress
MICRO = hmicro.MicroDirectional.paper_table1(ndir=73)


@pytest.fixture(scope="module")
def exe(tmp_path_factory):
    lib = Path(hmicro.library_path())
    out = tmp_path_factory.mktemp("hostmem") / "test_hostmem"
    cmd = [CC, "-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-I", hmicro.include_path(),
           str(HERE / "c" / "test_hostmem.c"), "-o", str(out), str(lib),
           f"-Wl,-rpath,{lib.parent}", "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def run(exe, mode: str, mat) -> tuple[dict[str, list[str]], str]:
    props = " ".join(f"{x:.17g}" for x in mat.props)
    res = subprocess.run([str(exe), mode], input=f"{len(mat.props)} {props}\n",
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    out = {}
    for line in res.stdout.splitlines():
        key, *vals = line.split()
        out.setdefault(key, vals)
    return out, res.stderr


@pytest.mark.parametrize("mat", [HMODEL, MICRO], ids=["hmodel", "microdir"])
def test_null_pointers_give_the_kernel_result(exe, mat):
    """umat_ with every optional pointer NULL returns what hmicro_update returns, bit for bit,
    and prints nothing."""
    out, err = run(exe, "ok", mat)
    assert out["same"] == ["1"]
    assert err == ""


@pytest.mark.parametrize("length, shown", [(1, "A"), (3, "ABC")])
def test_cmname_read_up_to_its_hidden_length(exe, length, shown):
    """A fatal call with CMNAME = "ABCDEFGH" in memory but a hidden length of 1 (Kratos passes
    one character) or 3 names the material as the first 1 or 3 characters only; without
    PNEWDT the message says so, and STRESS/STATEV are unchanged."""
    out, err = run(exe, f"fatal{length}", HMODEL)
    assert out["unchanged"] == ["1"]
    assert f"(material {shown}, element 0, point 0)" in err
    assert "ABCD"[:length + 1] not in err
    assert "KN" in err and "no PNEWDT" in err


def test_refused_increment_without_pnewdt(exe):
    """A recoverable refusal (strain increment 0.2 above DE_MAX) with PNEWDT NULL: the message
    instead of a cutback request, STRESS/STATEV bit for bit as they went in, and DDSDDE the
    tangent of a zero increment."""
    out, err = run(exe, "recover", HMODEL)
    assert out["unchanged"] == ["1"]
    assert "DE_MAX" in err and "no PNEWDT" in err
    # DDSDDE: the tangent of a zero increment (the host iterates on without a cutback)
    assert out["zero_tangent"] == ["1"]


def test_refused_increment_with_pnewdt(exe):
    """The same with a PNEWDT: a cutback in (0, 1), no message, and DDSDDE as umat_core left
    it (the identity: the host abandons the increment)."""
    out, err = run(exe, "pnewdt", HMODEL)
    assert out["zero_tangent"] == ["0"]
    assert out["unchanged"] == ["1"]
    assert 0.0 < float(out["pnewdt"][0]) < 1.0
    assert err == ""


def test_c_entry_with_nulls(exe):
    """hmicro_umat with NULL for everything but the arrays and sizes, CMNAME included; a
    refused increment then returns the zero-increment tangent as DDSDDE."""
    out, err = run(exe, "cumat", HMODEL)
    assert out["same"] == ["1"] and out["after_fatal"] == ["1"]
    assert out["refused_tangent"] == ["1"]
    assert "(material , element 0, point 0)" in err


@pytest.mark.parametrize("mat", [HMODEL, MICRO], ids=["hmodel", "microdir"])
def test_udsm_tasks(exe, mat):
    """User_Mod: tasks 4 and 5 with NULL state pointers; 1 initialises StVar0 as the UMAT's
    first call does, and leaves a built state alone; 3 and 2 on an increment with shear (yz for the 3D model) give the kernel's
    stress, tangent and state once the PLAXIS order xy, yz, zx is mapped to 12, 13, 23 (exact);
    a fatal parameter gives iAbort = 1 and Sig = Sig0."""
    out, err = run(exe, "udsm", mat)
    assert out["paramcount"][0] == str(len(mat.props))
    assert out["nstat"][:2] == [str(mat.nstatv)]*2 and out["nstat"][3] == "0"
    assert out["attributes"] == ["1", "1", "0", "1", "abort", "0"]
    assert out["init"] == ["abort", "0"] and out["init_same"] == ["1"]
    assert out["init_again_same"] == ["1"]       # IDTask 1 on a built state changes nothing
    assert out["stress"][:2] == ["abort", "0"]
    assert float(out["udsm_stress_diff"][0]) == 0.0 and float(out["udsm_stress_diff"][1]) > 1e5
    assert float(out["udsm_d_diff"][0]) == 0.0
    assert out["udsm_state_same"] == ["1"]
    sig = [float(x) for x in out["sig"]]
    if not mat.two_dimensional:
        assert abs(sig[4]) > 100.0      # the yz shear answered in the yz slot
    assert out["fatal"] == ["abort", "1", "sig_is_sig0", "1"]
    assert "hmicro UDSM error (IDTask 2" in err and "KN" in err


@pytest.mark.parametrize("mat", [HMODEL, MICRO], ids=["hmodel", "microdir"])
def test_plaxis_names(exe, mat):
    """PLAXIS' naming routines give the kernel's PROPS names and units as Pascal strings
    (first byte = length) and write no further than the 255 characters of the buffer."""
    out, err = run(exe, "names", mat)
    assert out["models"] == ["2"]
    assert "hmicro" in " ".join(out["model"][1:])
    res = subprocess.run([str(exe), "names"], input=f"{len(mat.props)} " +
                         " ".join(f"{x:.17g}" for x in mat.props) + "\n",
                         capture_output=True, text=True, timeout=60)
    params = [ln.split(maxsplit=3)[1:] for ln in res.stdout.splitlines()
              if ln.startswith("param ")]
    assert [(int(i), n, u) for i, n, u in params] == [
        (i, name, unit) for i, (name, unit, _) in
        enumerate(mat.prop_table()[:len(mat.props)], start=1)]  # UDSM: no renewal PROPS 11-12
    assert out["statevar4"][0] == mat.statev_names[3]
    assert out["statevar4"][-1] == "1"        # buf[255] untouched
