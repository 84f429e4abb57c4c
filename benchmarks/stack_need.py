"""Smallest thread stack on which the kernel runs, per model at its largest NDIR.

Compiles tests/c/test_threads.c against the installed shared library and bisects the stack
size (KiB) of one concurrent thread that makes the first call (the initial state) and 60
increments, with a STATEV two million entries longer than needed. A stack that is too small
crashes the child process (SIGSEGV on the guard page); the figure printed is the smallest size
that ran. Prints only; CI does not run it (tests/kernel/test_threads.py checks 256 KiB threads).

    python benchmarks/stack_need.py
"""
from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import hmicro

ROOT = Path(__file__).resolve().parents[1]


def build(tmp: Path) -> Path:
    cc = shutil.which("gcc") or shutil.which("cc")
    lib = Path(hmicro.library_path())
    exe = tmp / "test_threads"
    subprocess.run([cc, "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-O1", "-pthread", "-I",
                    hmicro.include_path(), str(ROOT / "tests" / "c" / "test_threads.c"), "-o",
                    str(exe), str(lib), f"-Wl,-rpath,{lib.parent}", "-lm"], check=True)
    return exe


def runs(exe: Path, material, ntens: int, p0: float, kib: int, extra: int) -> bool:
    stdin = " ".join([str(len(material.props))] + [repr(float(x)) for x in material.props]
                     + [str(ntens), str(material.nstatv + extra), repr(p0), "1", "60", "1",
                        str(kib)])
    res = subprocess.run([str(exe)], input=stdin + "\n", capture_output=True, text=True)
    return res.returncode == 0 and res.stdout.startswith("OK")


def need(exe, material, ntens, p0, extra=2_000_000) -> int:
    lo, hi = 16, 4096            # glibc's PTHREAD_STACK_MIN is 16 KiB
    if not runs(exe, material, ntens, p0, hi, extra):
        return -1
    while hi - lo > 1:
        mid = (lo + hi)//2
        if runs(exe, material, ntens, p0, mid, extra):
            hi = mid
        else:
            lo = mid
    return hi


def main():
    cases = [("H-model", hmicro.HModel.paper_table2(ndir=90), 4, 200e3),
             ("H-model", hmicro.HModel.paper_table2(ndir=720), 4, 200e3),
             ("H-model, renewal", hmicro.HModel.paper_table2(ndir=90, lambda_h=10.0,
                                                             alpha_birth=0.0, renew_rule=1),
              4, 200e3),
             ("H-model, renewal", hmicro.HModel.paper_table2(ndir=720, lambda_h=10.0,
                                                             alpha_birth=0.0, renew_rule=1),
              4, 200e3),
             ("microdirectional", hmicro.MicroDirectional.paper_table1(ndir=151), 6, 109e3),
             ("microdirectional", hmicro.MicroDirectional.paper_table1(ndir=295), 6, 109e3)]
    with tempfile.TemporaryDirectory() as d:
        exe = build(Path(d))
        print("smallest thread stack that runs (KiB), NSTATV = needed + 2,000,000")
        for name, mat, ntens, p0 in cases:
            print(f"  {name:17s} NDIR {mat.ndir:4d}: {need(exe, mat, ntens, p0):5d} KiB")


if __name__ == "__main__":
    main()
