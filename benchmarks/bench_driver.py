"""Benchmark: the drained biaxial test of Fig. 9 end to end from Python (10 % axial strain,
1000 increments, 90 directions, Table 2), and the share of the time spent in the kernel.

    python benchmarks/bench_driver.py [--repeat 20]

Prints figures; asserts nothing (benchmarks are not tests). The share spent in the kernel is
estimated as (number of UMAT calls) x (Fortran time per call from hm_bench, a compiled loop of
UMAT calls at a state near the peak); the rest is the point driver's Newton bookkeeping and
Python (steps, records, Result).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import hmicro
from hmicro import _testing, lab


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--ndir", type=int, default=90)
    args = ap.parse_args()
    mat = hmicro.HModel.paper_table2(ndir=args.ndir)

    lab.drained_biaxial(mat, 200e3, 0.10, 1000)            # warm up
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        res = lab.drained_biaxial(mat, 200e3, 0.10, 1000)
        times.append(time.perf_counter() - t)
    best, med = min(times), float(np.median(times))
    ncalls = int(res.iterations.sum())

    tot = best
    # Fortran alone, per call, from a state near the peak
    r = lab.drained_biaxial(mat, 200e3, 0.02, 200, fabric_at=(0.02,))
    pt = r.point(-1)
    d = np.diff(r.strain[-2:], axis=0)[0]
    sec, status = _testing.hm_bench(pt.stress, pt.statev, d, pt._props, 3, 1, 20000)

    i = int(np.argmax(res.q))
    print(f"drained biaxial, Table 2, 200 kPa, 10 % axial strain, 1000 increments, "
          f"{args.ndir} directions")
    print(f"  end to end from Python: best {1e3*best:.1f} ms, median {1e3*med:.1f} ms "
          f"({args.repeat} runs)")
    print(f"  kernel calls: {ncalls} ({ncalls/1000:.2f} per increment, Newton on sigma_22)")
    inside = sec*ncalls
    print(f"  Fortran UMAT alone (hm_bench): {1e6*sec:.1f} us per call "
          f"({1e9*sec/args.ndir:.0f} ns per hexagon); x {ncalls} calls = {1e3*inside:.1f} ms "
          f"= {100*inside/tot:.0f} % of the best run; outside the UMAT calls: "
          f"{100*(1 - inside/tot):.0f} %")
    print(f"  per material-point call end to end: {1e6*best/ncalls:.1f} us; a pure-Python "
          f"implementation needs several ms per call (docs/hmodel.md#other-implementations: 4-10 ms), i.e. "
          f"{4e-3*ncalls:.0f}-{10e-3*ncalls:.0f} s for this test: ratio "
          f"{4e-3*ncalls/best:.0f}-{10e-3*ncalls/best:.0f}")
    print(f"  peak q = {res.q[i]/1e3:.1f} kPa at {100*res.axial_strain[i]:.2f} %")


if __name__ == "__main__":
    main()
