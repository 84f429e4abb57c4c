"""Speed of the kernel alone, and its ratio to a plain explicit update in the same run.

Kernel: a compiled loop of UMAT calls (hmicro._testing.hm_bench: umat_core, i.e. the UMAT
translation layer, validation, the material update with its consistent tangent), each from the
same sliding state with the same small loading increment.
Reference: a compiled loop of the straightforward explicit update of the same hexagons, without
a tangent (hmicro._testing.hm_bench_reference, fortran/testing/hm_reference.f90: Eq. 20 linearised and
solved per hexagon, built in the same build with the same flags), with the same copies per call.

Each figure is the minimum over interleaved repetitions (kernel, reference, kernel, ...): the
machines this runs on are shared, and drift by several per cent between runs. Needs the test
build (meson option -Dtesting=true; scripts/setup.sh test). Not a test: prints figures only.
Usage: python benchmarks/bench_kernel.py [--reps N]
"""
import argparse
import os
import platform
import time

import numpy as np

import hmicro
from hmicro import _testing


def sliding_path(mat, axial=0.01, steps=50):
    """The drained biaxial path to `axial` in `steps` steps (sigma_22 held at -200 kPa by
    Newton): yields the point and the step's increment after every step."""
    p = hmicro.MaterialPoint(mat, p0=200e3)
    d2 = 0.0
    for _ in range(steps):
        for _it in range(40):
            deps = np.array([-axial/steps, d2, 0, 0])
            s, dd, sv = p.trial(deps)
            r = s[1] + 200e3
            if abs(r) < 1e-10*200e3:
                break
            d2 -= r/dd[1, 1]
        p.set_state(s, sv, p.strain + deps, dd)
        yield p, deps


def sliding_state(mat, axial=0.01, steps=50):
    """The point at the end of sliding_path and its last increment."""
    *_, last = sliding_path(mat, axial, steps)
    return last


def kernel_time(p, dstran, props, ncalls):
    sec, status = _testing.hm_bench(p.stress, p.statev, dstran, props, 3, 1, ncalls)
    assert status == 0, status
    return sec


def reference_time(p, dstran, props, ncalls):
    sec, status = _testing.hm_bench_reference(1, p.stress, p.statev, dstran, props, ncalls)
    assert status == 0, status
    return sec


def interleaved(p, dstran, props, ncalls, reps):
    """Minimum seconds per call of the kernel and of the reference, interleaved."""
    tk = tr = np.inf
    for _ in range(reps):
        tk = min(tk, kernel_time(p, dstran, props, ncalls))
        tr = min(tr, reference_time(p, dstran, props, ncalls))
    return tk, tr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7, help="interleaved repetitions (minimum kept)")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.machine()}, {os.cpu_count()} cpus, load average {load:.2f} at start "
          f"(other processes share the machine: minima of {args.reps} interleaved repetitions)")
    print(f"{'ndir':>6} {'us/call':>9} {'ns/hexagon':>11} {'ref us':>8} {'ref ns/hex':>11} "
          f"{'ratio':>6} {'sliding':>8} {'open':>6}")
    for ndir in (36, 90, 180, 360):
        mat = hmicro.HModel.paper_table2(ndir=ndir)
        p, deps = sliding_state(mat)
        dstran = deps*0.1          # a small loading increment (one sub-increment)
        ncalls = max(2000, 2_000_000//ndir)
        tk, tr = interleaved(p, dstran, mat.props, ncalls, args.reps)
        print(f"{ndir:>6} {tk*1e6:>9.2f} {tk*1e9/ndir:>11.1f} {tr*1e6:>8.2f} {tr*1e9/ndir:>11.1f} "
              f"{tk/tr:>6.3f} {p.fraction_sliding:>8.2f} {p.fraction_open:>6.2f}")

    mat = hmicro.HModel.paper_table2()
    p, deps = sliding_state(mat)
    # the reference does the same work: its stress after the small increment is the kernel's
    # to first order in the increment
    s_ref, sv_ref = p.stress.copy(), p.statev.copy()
    _testing.hm_reference_update(1, s_ref, sv_ref, deps*0.1, mat.props)
    s_k, _, _ = p.trial(deps*0.1)
    print(f"reference vs kernel stress after the increment, ndir=90: largest difference "
          f"{np.max(np.abs(s_ref - s_k))/np.max(np.abs(s_k)):.1e} of the largest component")

    # MaterialPoint.trial against the compiled loop, in equally short runs, interleaved (a
    # long run has fewer chances of a quiet stretch of the shared machine than a short one)
    # (and with out=: into the caller's arrays, none made per call)
    n = 500
    tpy = tout = sec = np.inf
    dsmall = deps*0.1
    trial = p.trial
    out = (np.empty(4), np.empty((4, 4), order="F"), np.empty(p.statev.size))
    for _ in range(max(40, 6*args.reps)):
        t0 = time.perf_counter()
        for _ in range(n):
            trial(dsmall)
        tpy = min(tpy, (time.perf_counter() - t0)/n)
        t0 = time.perf_counter()
        for _ in range(n):
            trial(dsmall, out)
        tout = min(tout, (time.perf_counter() - t0)/n)
        sec = min(sec, kernel_time(p, dsmall, p._props, n))
    print(f"Python MaterialPoint.trial, ndir=90: {tpy*1e6:.2f} us per call "
          f"(kernel {sec*1e6:.2f} us, {1e6*(tpy - sec):.2f} us outside the kernel); "
          f"with out=: {tout*1e6:.2f} us ({1e6*(tout - sec):.2f} us outside)")

    # FE-sized increments: the default DE_SUB (1e-2) keeps them in one sub-increment; a small
    # DE_SUB chains sub-increments (scalar path, sensitivities carried through them). The
    # reference makes one explicit step whatever the size.
    for size in (1e-3, 1e-2):
        d = deps/np.max(np.abs(deps))*size
        for de_sub in (0.0, 1e-4 if size < 5e-3 else 1e-3):
            m2 = hmicro.HModel.paper_table2(de_sub=de_sub)
            tk, tr = interleaved(p, d, m2.props, 3000, max(3, args.reps//2))
            label = "default" if de_sub == 0.0 else f"{de_sub:g}"
            print(f"increment {size:g}, DE_SUB = {label}: {tk*1e6:.2f} us per call, "
                  f"{tk*1e9/90:.1f} ns/hexagon, ratio {tk/tr:.3f} to the reference")

    # the batch entry against single C calls, on copies of the same point
    for npt in (64, 256):
        ts = tb = np.inf
        for _ in range(args.reps):
            sec, st = _testing.hm_bench_batch(p.stress, p.statev, deps*0.1, mat.props, npt,
                                              max(5, 20000//npt), 0)
            assert st == 0
            ts = min(ts, sec)
            sec, st = _testing.hm_bench_batch(p.stress, p.statev, deps*0.1, mat.props, npt,
                                              max(5, 20000//npt), 1)
            assert st == 0
            tb = min(tb, sec)
        print(f"C entries, {npt} points, ndir=90: hmicro_update {ts*1e6:.2f} us per point, "
              f"hmicro_update_batch {tb*1e6:.2f} us per point ({100*(1 - tb/ts):.0f} % less)")


if __name__ == "__main__":
    main()
