"""Re-entrancy under real concurrency: POSIX threads calling the kernel's C entry for many
thousand increments each, with no Python (and no GIL) in between (tests/c/test_threads.c)."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

import hmicro

HERE = Path(__file__).resolve().parents[1]
CC = shutil.which("gcc") or shutil.which("cc")
REQUIRE = os.environ.get("HMICRO_REQUIRE_CC") == "1"


@pytest.fixture(scope="module")
def threads_exe(tmp_path_factory):
    if CC is None:
        if REQUIRE:
            raise RuntimeError("no C compiler (gcc) on PATH and HMICRO_REQUIRE_CC=1")
        pytest.skip("no C compiler (gcc) on PATH")
    lib = Path(hmicro.library_path())
    out = tmp_path_factory.mktemp("threads") / "test_threads"
    cmd = [CC, "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Wextra", "-Werror", "-O1",
           "-pthread", "-I", hmicro.include_path(), str(HERE / "c" / "test_threads.c"), "-o",
           str(out), str(lib), f"-Wl,-rpath,{lib.parent}", "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


@pytest.mark.parametrize("material, ntens", [
    (hmicro.HModel.paper_table2(), 4),
    (hmicro.HModel.paper_table2(lambda_h=10.0, alpha_birth=0.0, renew_rule=1), 4),
    (hmicro.MicroDirectional.paper_table1(ndir=43), 6),
], ids=["hmodel", "hmodel_renewal", "microdir"])
def test_concurrent_threads_match_sequential_bit_for_bit(threads_exe, material, ntens):
    """8 threads x 4000 increments released together by a barrier, 3 times: every thread's
    final stress equals, bit for bit, that of the same path run alone. Shared mutable state in
    the kernel would make them differ."""
    p0 = 200e3 if ntens == 4 else 109e3
    stdin = " ".join([str(len(material.props))] + [repr(float(x)) for x in material.props]
                     + [str(ntens), str(material.nstatv), repr(p0), "8", "4000", "3"])
    res = subprocess.run([str(threads_exe)], input=stdin + "\n", capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0 and res.stdout.startswith("OK"), res.stdout + res.stderr


# The largest direction count of each model, in threads with a 256 KiB stack (the kernel needs
# less, docs/contract.md gives the measured figures, 173 KiB with renewal; musl's default is
# 128 KiB), with a STATEV
# two million entries longer than needed: the extra entries are left as they were (a marker the
# harness checks) and cost no stack.
@pytest.mark.parametrize("material, ntens", [
    (hmicro.HModel.paper_table2(ndir=720), 4),
    (hmicro.HModel.paper_table2(ndir=720, lambda_h=10.0, alpha_birth=0.0, renew_rule=1), 4),
    (hmicro.MicroDirectional.paper_table1(ndir=295), 6),
], ids=["hmodel_720", "hmodel_renewal_720", "microdir_295"])
def test_small_stack_threads_at_the_largest_ndir(threads_exe, material, ntens):
    """8 threads with 256 KiB stacks, NSTATV = needed + 2,000,000: no crash, every thread's
    stress bit-identical to the sequential run, the extra STATEV entries untouched."""
    p0 = 200e3 if ntens == 4 else 109e3
    nstatv = material.nstatv + 2_000_000
    stdin = " ".join([str(len(material.props))] + [repr(float(x)) for x in material.props]
                     + [str(ntens), str(nstatv), repr(p0), "8", "60", "1", "256"])
    res = subprocess.run([str(threads_exe)], input=stdin + "\n", capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0 and res.stdout.startswith("OK"), \
        f"exit {res.returncode}: {res.stdout}{res.stderr}"
