"""Benchmark: the drained biaxial test of Fig. 9 end to end from Python (10 % axial strain,
1000 increments, 90 directions, Table 2), as a ratio to the time of its own UMAT calls.

    python benchmarks/bench_driver.py [--repeat 20] [--ndir 90]

Prints figures; asserts nothing (benchmarks are not tests). Needs the test build
(hmicro._testing, meson option -Dtesting=true; scripts/setup.sh test).

Three times, each the minimum over interleaved repetitions (the machines this runs on are
shared and drift by several per cent between runs):

* end to end: ``hmicro.lab.drained_biaxial`` (steps, Driver, the kernel's point driver,
  Result);
* inside the kernel's point driver during the best end-to-end run (``hm_mixed_step``: the
  UMAT calls and the Newton bookkeeping, no Python; its calls are timed in the run);
* the UMAT calls alone, replayed: every increment's converged call from its recorded state
  (``hm_bench``, a compiled loop of UMAT calls), counted once per Newton iteration of the
  increment, plus the call that builds the initial state. The Newton trials before the last
  one start from the same state with a slightly different increment and are taken to cost
  the same.

The ratio is end to end / UMAT calls alone; the rest is split into the point driver's own
work (inside the point driver - UMAT calls alone) and Python (end to end - inside the point
driver). Each repetition runs the test three times back to back (as a sweep or a fit does),
then the replay.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

import hmicro
from hmicro import _testing, lab
from hmicro.driver import Driver, Step
from hmicro.kernel import api as K


def fig9(mat, **kw):
    """The Fig. 9 test as the benchmark times it."""
    return lab.drained_biaxial(mat, 200e3, 0.10, 1000, **kw)


class PointDriverClock:
    """Times the calls of the kernel's point driver (``hmicro.kernel.api.mixed_step``, which
    the Driver looks up at every call) while it is installed: ``seconds`` since ``reset``."""

    def __init__(self):
        self.seconds = 0.0
        self._call = K.mixed_step

    def __enter__(self):
        def timed(*args, **kw):
            t = time.perf_counter()
            try:
                return self._call(*args, **kw)
            finally:
                self.seconds += time.perf_counter() - t
        K.mixed_step = timed
        return self

    def __exit__(self, *exc):
        K.mixed_step = self._call

    def reset(self):
        self.seconds = 0.0


def umat_replay(mat, res, ncalls: int = 8):
    """Seconds of each of the test's UMAT calls alone: (seconds of the initial-state call,
    seconds per call of each increment's converged call from its recorded state)."""
    props = np.ascontiguousarray(mat.props)
    s0 = np.zeros(4)
    s0[:3] = -200e3
    sec0, st = _testing.hm_bench(s0, np.zeros(mat.nstatv), np.zeros(4), props, 3, 1, 1)
    assert st == 0, st
    n = len(res) - 1
    out = np.empty(n)
    for j in range(1, n + 1):
        d = res.strain[j] - res.strain[j - 1]
        sec, st = _testing.hm_bench(res.stress[j - 1], res.statev(j - 1), d, props, 3, 1,
                                    ncalls)
        assert st == 0, (j, st)
        out[j - 1] = sec
    return sec0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="interleaved repetitions")
    ap.add_argument("--ndir", type=int, default=90)
    args = ap.parse_args()
    mat = hmicro.HModel.paper_table2(ndir=args.ndir)
    step = Step("ESE", (0.10, 200e3, 0.0), 1000, name="axial loading")   # lab's step

    res = fig9(mat)                                       # warm up
    # every record's STATEV, for the replay (the same run: checked below)
    full = Driver(mat, p0=200e3).run([step], fabric_at="all")
    assert np.array_equal(full.stress, res.stress) and np.array_equal(full.iterations,
                                                                      res.iterations)
    times, t_pd = [], np.inf
    t_init, t_inc = np.inf, np.full(len(res) - 1, np.inf)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    with PointDriverClock() as clock:
        for _ in range(args.repeat):
            for _ in range(3):                            # back to back, as in a sweep
                clock.reset()
                t = time.perf_counter()
                res = fig9(mat)
                t = time.perf_counter() - t
                times.append(t)
                if t <= min(times):
                    t_pd = clock.seconds                  # inside the point driver, best run
            a, b = umat_replay(mat, full)
            t_init = min(t_init, a)
            t_inc = np.minimum(t_inc, b)
    best, med = min(times), float(np.median(times))
    iters = res.iterations[1:]
    ncalls = 1 + int(iters.sum())
    t_umat = t_init + float(np.dot(iters, t_inc))

    i = int(np.argmax(res.q))
    print(f"drained biaxial, Table 2, 200 kPa, 10 % axial strain, 1000 increments, "
          f"{args.ndir} directions (load average {load:.2f} at start; minima of "
          f"{args.repeat} interleaved repetitions)")
    print(f"  end to end from Python: best {1e3*best:.2f} ms, median {1e3*med:.2f} ms")
    print(f"  UMAT calls: {ncalls} (1 for the initial state, then {iters.mean():.2f} per "
          f"increment: Newton on sigma_22)")
    print(f"  the UMAT calls alone (hm_bench, each from its recorded state): "
          f"{1e3*t_umat:.2f} ms, {1e6*t_umat/ncalls:.2f} us per call "
          f"({1e9*t_umat/ncalls/args.ndir:.0f} ns per hexagon)")
    print(f"  ratio end to end / UMAT calls: {best/t_umat:.3f}")
    print(f"  outside the UMAT calls: {1e3*(best - t_umat):.2f} ms "
          f"({1e6*(best - t_umat)/1000:.2f} us per increment): in the point driver beside its "
          f"UMAT calls {1e3*(t_pd - t_umat):.2f} ms (inside the point driver {1e3*t_pd:.2f} ms "
          f"of the best run), Python (steps, Driver, Result) {1e3*(best - t_pd):.2f} ms")
    print(f"  per UMAT call end to end: {1e6*best/ncalls:.2f} us; a pure-Python implementation "
          f"needs several ms per call (docs/hmodel.md#other-implementations: 4-10 ms), i.e. "
          f"{4e-3*ncalls:.0f}-{10e-3*ncalls:.0f} s for this test: ratio "
          f"{4e-3*ncalls/best:.0f}-{10e-3*ncalls/best:.0f}")
    print(f"  peak q = {res.q[i]/1e3:.1f} kPa at {100*res.axial_strain[i]:.2f} %")


if __name__ == "__main__":
    main()
