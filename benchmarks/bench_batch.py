"""The batch entry hmicro_update_batch against single hmicro_update calls: microseconds per point.

Both are looped in Fortran (hmicro._testing.hm_bench_points): mode "single", npt hmicro_update
calls; mode "batch", one hmicro_update_batch call of npt points (PROPS validated once, the
H-model's direction set made once; every point bit-identical to its single call,
tests/kernel/test_batch_entry.py). The points are states of their own: the states after the
last steps of the loading path of benchmarks/bench_kernel.py (a drained biaxial compression to
1 % axial strain in 50 steps: sliding contacts), each with the same small increment (the
speed-bar loading: a tenth of the path's last step, 2e-5), cycled when there are more points
than states; then the same at 1e-3 increments and at NDIR 36, the 64 points as copies of the
speed-bar state (as bench_kernel.py's last lines), and the microdirectional model (MODEL = 2,
NDIR 151) after the loading of benchmarks/bench_microdir.py.

For the H-model, the column "core/single" is the floor of any batch entry whose points are
bit-identical to single calls: the same points through the update alone (mode "core",
hm_testing:core_points: the H-model's hmodel_update_dirs point after point on a direction set
made once, without the layout, increment and state checks, the sign conversions and the 6x6
tangent; its STATEV is that of single calls bit for bit, tests/kernel/test_batch_entry.py).

Each figure is the minimum over interleaved repetitions (single, batch, single, ...): the
machines this runs on are shared. Needs the test build (-Dtesting=true). Not a test: prints
figures only.

Usage: python benchmarks/bench_batch.py [--reps N]
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

import numpy as np

import hmicro
from hmicro import _testing

sys.path.insert(0, str(Path(__file__).parent))
from bench_kernel import sliding_path  # noqa: E402

SIZES = (1, 16, 64, 256)


def hmodel_states(ndir: int, nstates: int = 32, axial: float = 0.01, steps: int = 50):
    """The states (stress, statev) after the last `nstates` steps of bench_kernel.py's path,
    and the path's last step."""
    mat = hmicro.HModel.paper_table2(ndir=ndir)
    out = [(p.stress.copy(), p.statev.copy(), deps)
           for p, deps in sliding_path(mat, axial, steps)]
    return mat, [(s, v) for s, v, _ in out[-nstates:]], out[-1][2]


def microdir_states(ndir: int = 151, nstates: int = 16):
    """States after bench_microdir.py's loading (and the steps before it)."""
    mat = hmicro.MicroDirectional.paper_table1(ndir=ndir, theta_e=32.0)
    p = hmicro.MaterialPoint(mat, ntens=6)
    out = []
    for _ in range(20):
        p.update(np.array([-1e-3, 4e-4, 4e-4, 0, 0, 0]))
        out.append((p.stress.copy(), p.statev.copy()))
    return mat, out[-nstates:]


def arrays(states, npt: int, dstran):
    """(ntens, npt) stress, (nstatv, npt) statev and increments: the states cycled."""
    stress = np.asfortranarray(np.stack([states[i % len(states)][0] for i in range(npt)], 1))
    statev = np.asfortranarray(np.stack([states[i % len(states)][1] for i in range(npt)], 1))
    de = np.asfortranarray(np.repeat(np.asarray(dstran, float)[:, None], npt, axis=1))
    return stress, statev, de


def per_point(states, dstran, props, reps: int, work: float, core: bool = False):
    """Minimum microseconds per point of single calls, of the batch and (core) of the update
    alone, for each of SIZES."""
    rows = []
    modes = (0, 1, 2) if core else (0, 1)
    for npt in SIZES:
        st, sv, de = arrays(states, npt, dstran)
        ncalls = max(3, int(10*work/npt))
        best = [np.inf]*3
        for _ in range(reps):
            for mode in modes:
                sec, status = _testing.hm_bench_points(st, sv, de, props, ncalls, mode)
                if status != 0:
                    raise RuntimeError(f"benchmark call failed with status {status}")
                best[mode] = min(best[mode], sec)
        rows.append((npt, best[0]*1e6, best[1]*1e6, best[2]*1e6))
    return rows


def report(title: str, rows) -> None:
    print(title)
    core = any(np.isfinite(tc) for *_, tc in rows)
    print(f"{'points':>8} {'single us/pt':>13} {'batch us/pt':>12} {'batch/single':>13}"
          + (f" {'core us/pt':>11} {'core/single':>12}" if core else ""))
    for npt, ts, tb, tc in rows:
        print(f"{npt:>8} {ts:>13.3f} {tb:>12.3f} {tb/ts:>13.3f}"
              + (f" {tc:>11.3f} {tc/ts:>12.3f}" if core else ""))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7, help="interleaved repetitions (minimum kept)")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.machine()}, {os.cpu_count()} cpus, load average {load:.2f} at start "
          f"(minima of {args.reps} interleaved repetitions, single and batch)")

    for ndir in (90, 36):
        mat, states, deps = hmodel_states(ndir)
        props = np.ascontiguousarray(mat.props)
        sizes = [("2e-5", deps*0.1)] + ([("1e-3", deps/np.max(np.abs(deps))*1e-3)]
                                         if ndir == 90 else [])
        for label, d in sizes:
            report(f"\nH-model (MODEL = 1), NDIR {ndir}, increments {label}, {len(states)} states "
                   f"of the sliding path", per_point(states, d, props, args.reps, 4e5/ndir,
                                                     core=True))
        if ndir == 90:
            st, sv = states[-1]
            rows = per_point([(st, sv)], deps*0.1, props, args.reps, 4e5/ndir, core=True)
            report("\nH-model, NDIR 90, increments 2e-5, copies of one state (bench_kernel.py)",
                   rows)

    mat, states = microdir_states()
    props = np.ascontiguousarray(mat.props)
    de = 1e-4
    report("\nmicrodirectional (MODEL = 2), NDIR 151, increments 1e-4, 16 states of the loading",
           per_point(states, np.array([-de, 0.4*de, 0.4*de, 0, 0, 0]), props, args.reps, 400))


if __name__ == "__main__":
    main()
