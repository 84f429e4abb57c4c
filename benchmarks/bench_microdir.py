"""Benchmark of the microdirectional model (MODEL = 2): microseconds per UMAT call and
nanoseconds per direction update (one contact step of one direction in one sub-increment), and
the ratio to a plain explicit update of the same directions without a tangent and without the
cone (hmicro._testing.hm_bench_reference, fortran/testing/hm_reference.f90), compiled in the same build.

The calls are looped in Fortran (hmicro._testing.hm_bench: the UMAT translation layer and the
material update, from the same state with the same increment each time), so Python overhead is
not measured. The state is taken after 2 % of drained-triaxial-like loading (sliding, open and
cone directions present). Minima of interleaved repetitions (kernel, reference, ...): the
machine may be shared. The reference takes one step whatever the increment; the kernel takes
NSUB sub-increments (the ratio at 1e-3 compares ten of the kernel's steps with one). Needs the
test build (-Dtesting=true). Not a test: prints figures only.

    python benchmarks/bench_microdir.py [--calls N] [--reps N]
"""
from __future__ import annotations

import argparse
import os
import platform

import numpy as np

import hmicro
from hmicro import _testing


def loaded_point(mat):
    pt = hmicro.MaterialPoint(mat, ntens=6)
    for _ in range(20):
        pt.update(np.array([-1e-3, 4e-4, 4e-4, 0, 0, 0]))
    return pt


def bench(mat, dstran, calls, repeat=7):
    """Seconds per call of the kernel and of the reference: the best of `repeat` interleaved
    loops of `calls` calls (the least disturbed by other processes on the machine), and the
    spread of the kernel's loops (slowest over fastest)."""
    pt = loaded_point(mat)
    props = np.ascontiguousarray(mat.props)
    d = np.asarray(dstran, float)
    ks, rs = [], []
    for _ in range(repeat):
        seconds, status = _testing.hm_bench(pt.stress, pt.statev, d, props, 3, 3, calls)
        if status != 0:
            raise RuntimeError(f"benchmark call failed with status {status}")
        ks.append(seconds)
        seconds, status = _testing.hm_bench_reference(2, pt.stress, pt.statev, d, props, calls)
        if status != 0:
            raise RuntimeError(f"reference call failed with status {status}")
        rs.append(seconds)
    _, _, sv = pt.trial(dstran)
    return min(ks), min(rs), max(ks)/min(ks), int(sv[6])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=7, help="interleaved repetitions (minimum kept)")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.processor() or platform.machine()}, {platform.python_version()}, "
          f"load average {load:.2f} at start (minima of {args.reps} interleaved repetitions; "
          f"spread: slowest over fastest kernel loop)")
    print(f"{'NDIR':>5} {'cone':>5} {'|deps|':>8} {'NSUB':>5} {'us/call':>9} {'ns/dir-update':>14} "
          f"{'ref us':>8} {'ref ns/dir':>11} {'ratio':>6} {'spread':>7}")
    for ndir in (43, 151, 295):
        for theta_e in (0.0, 32.0):
            mat = hmicro.MicroDirectional.paper_table1(ndir=ndir, theta_e=theta_e)
            for de in (1e-4, 1e-3):
                dstran = np.array([-de, 0.4*de, 0.4*de, 0, 0, 0])
                sec, ref, spread, nsub = bench(mat, dstran, max(10, args.calls//nsub_guess(de)),
                                               args.reps)
                print(f"{ndir:5d} {theta_e:5.0f} {de:8.0e} {nsub:5d} {sec*1e6:9.2f} "
                      f"{sec*1e9/(ndir*nsub):14.1f} {ref*1e6:8.2f} {ref*1e9/ndir:11.1f} "
                      f"{sec/ref:6.2f} {spread:7.2f}")


def nsub_guess(de):
    return max(1, int(round(de/1e-4)))


if __name__ == "__main__":
    main()
