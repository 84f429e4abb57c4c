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
then the replay. The same test is timed with MaterialPoint's C entry switched off (its f2py
entries instead), interleaved, to show what the C entry changes end to end.

Then the Python point path, per call, beyond the kernel: a loop of ``--calls`` calls from
four states of the test (0.5, 2, 4 and 9 % axial strain, each with its recorded increment),
against the same calls in the compiled loop ``hm_bench`` (the kernel's own time, the state
copied in as every trial does), interleaved, minima, summed over the four states:

* ``MaterialPoint.trial(d)`` (three new arrays), ``trial(d, out=...)`` (none);
* the same two the f2py way (``hm_trial``, ``hm_trial_into``: MaterialPoint before
  hmicro._point, its statements on plain attributes, class F2pyPoint);
* ``MaterialPoint.compiled()``: ``c.trial(d)`` (the state and the outputs in the point's own
  memory) and ``c.trial_into(stress0, statev0, d, *out)`` (a given state);
* the Python loop alone (``for`` over the same range, nothing called).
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


class F2pyEntries:
    """MaterialPoint without its C entry while installed: every call refused by a stand-in
    with a TypeError, so that MaterialPoint takes its f2py path (hm_trial, hm_trial_into)."""

    class _Off:
        def __init__(self, props, ntens, nstatv):
            self.info = np.zeros(4)

        def trial_from(self, *args):
            raise TypeError("off")

        trial_into = update_from = trial_from

    def __enter__(self):
        from hmicro.driver import point
        self._mod, self._c = point, point._Point
        point._Point = self._Off
        return self

    def __exit__(self, *exc):
        self._mod._Point = self._c


class F2pyPoint:
    """MaterialPoint before hmicro._point, for the same-run comparison: plain attributes and
    the f2py entries hm_trial / hm_trial_into, the statements of its trial, trial(out=) and
    update then."""

    def __init__(self, pt):
        self.stress, self.statev = pt.stress.copy(), pt.statev.copy()
        self.strain, self.ddsdde = pt.strain.copy(), pt.ddsdde.copy(order="K")
        self.nsub, self._shape, self._info = 0, (pt.ntens,), np.zeros(4)
        self._props, self._dstrain, self._refused = pt._props, pt._dstrain, pt._refused

    def update(self, d):
        if type(d) is not np.ndarray or d.shape != self._shape:
            d = self._dstrain(d)
        stress, statev, ddsdde, nsub, status = K.trial(self.stress, self.statev, d,
                                                       self._props, self._info)
        if status:
            self._refused(status)
        self.stress = stress
        self.statev = statev
        self.strain = self.strain + d
        self.ddsdde = ddsdde
        self.nsub = nsub
        return stress.copy(), ddsdde.copy(order="K")

    def trial(self, d, out=None):
        if type(d) is not np.ndarray or d.shape != self._shape:
            d = self._dstrain(d)
        if out is None:
            stress, statev, ddsdde, _nsub, status = K.trial(self.stress, self.statev, d,
                                                            self._props, self._info)
            if status:
                self._refused(status)
            return stress, ddsdde, statev
        stress, ddsdde, statev = out
        if stress is self.stress or statev is self.statev:
            raise ValueError("trial: out must not hold the point's own stress or statev")
        _nsub, status = K.trial_into(self.stress, self.statev, d, self._props, self._info,
                                     stress, statev, ddsdde)
        if status:
            self._refused(status)
        return out


def per_call(mat, full, ncalls: int, repeat: int) -> dict[str, float]:
    """Seconds per call of each way of calling the kernel from Python, summed over four
    states of the test (minima of interleaved repetitions)."""
    props = np.ascontiguousarray(mat.props)
    nst = mat.nstatv
    rng = range(ncalls)
    cases = []
    for strain in (0.005, 0.02, 0.04, 0.09):
        j = int(np.searchsorted(-full.strain[:, 0], strain))
        pt = hmicro.MaterialPoint(mat, p0=200e3)
        pt.set_state(full.stress[j - 1], full.statev(j - 1), full.strain[j - 1])
        d = np.ascontiguousarray(full.strain[j] - full.strain[j - 1])
        cases.append((pt, d, pt.compiled(), F2pyPoint(pt)))
    out = (np.empty(4), np.empty((4, 4), order="F"), np.empty(nst))
    names = ("kernel", "trial", "trial_out", "f2py_trial", "f2py_trial_out", "c_trial",
             "c_trial_into", "loop")
    best = {k: [np.inf]*len(cases) for k in names}
    clock = time.perf_counter
    for _ in range(repeat):
        for i, (pt, d, c, old) in enumerate(cases):
            t = {}
            sec, st = _testing.hm_bench(pt.stress, pt.statev, d, props, 3, 1, ncalls)
            assert st == 0, st
            t["kernel"] = sec*ncalls
            t0 = clock()
            for _ in rng:
                pt.trial(d)
            t["trial"] = clock() - t0
            t0 = clock()
            for _ in rng:
                pt.trial(d, out=out)
            t["trial_out"] = clock() - t0
            t0 = clock()
            for _ in rng:
                old.trial(d)
            t["f2py_trial"] = clock() - t0
            t0 = clock()
            for _ in rng:
                old.trial(d, out=out)
            t["f2py_trial_out"] = clock() - t0
            ctrial = c.trial
            t0 = clock()
            for _ in rng:
                ctrial(d)
            t["c_trial"] = clock() - t0
            cinto, s0, v0 = c.trial_into, pt.stress, pt.statev
            o0, o1, o2 = out
            t0 = clock()
            for _ in rng:
                cinto(s0, v0, d, o0, o1, o2)
            t["c_trial_into"] = clock() - t0
            t0 = clock()
            for _ in rng:
                pass
            t["loop"] = clock() - t0
            for k in names:
                best[k][i] = min(best[k][i], t[k]/ncalls)
        # the same numbers every way (checked once per repetition, outside the clocks)
        pt, d, c, old = cases[-1]
        a = pt.trial(d)
        assert c.trial(d) == 0
        assert np.array_equal(a[0], c.trial_stress) and np.array_equal(a[2], c.trial_statev)
        assert all(np.array_equal(x, y) for x, y in zip(a, old.trial(d)))
    return {k: float(np.sum(v)) for k, v in best.items()}


def along_path(mat, full, repeat: int) -> dict[str, float]:
    """Seconds for the test's 1000 recorded strain increments applied one after the other
    by MaterialPoint.update, the f2py way and a compiled point's update (in place), minima of
    interleaved repetitions."""
    incs = list(np.diff(full.strain, axis=0))
    start = (full.stress[0], full.statev(0), full.strain[0])
    best = {"update": np.inf, "f2py_update": np.inf, "c_update": np.inf}
    ends = {}
    for _ in range(repeat):
        for key in best:
            pt = hmicro.MaterialPoint(mat, p0=200e3)
            pt.set_state(*start)
            c, old = pt.compiled(), F2pyPoint(pt)
            f = {"update": pt.update, "c_update": c.update, "f2py_update": old.update}[key]
            t = time.perf_counter()
            for d in incs:
                f(d)
            best[key] = min(best[key], time.perf_counter() - t)
            ends[key] = {"update": pt, "c_update": c, "f2py_update": old}[key].stress.copy()
    assert all(np.array_equal(ends["update"], e) for e in ends.values())
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="interleaved repetitions")
    ap.add_argument("--ndir", type=int, default=90)
    ap.add_argument("--calls", type=int, default=2000, help="calls per loop of the per-call "
                    "timings")
    args = ap.parse_args()
    mat = hmicro.HModel.paper_table2(ndir=args.ndir)
    step = Step("ESE", (0.10, 200e3, 0.0), 1000, name="axial loading")   # lab's step

    res = fig9(mat)                                       # warm up
    # every record's STATEV, for the replay (the same run: checked below)
    full = Driver(mat, p0=200e3).run([step], fabric_at="all")
    assert np.array_equal(full.stress, res.stress) and np.array_equal(full.iterations,
                                                                      res.iterations)
    times, times_f2py, t_pd = [], [], np.inf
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
            with F2pyEntries():
                t = time.perf_counter()
                res_f2py = fig9(mat)
                times_f2py.append(time.perf_counter() - t)
            a, b = umat_replay(mat, full)
            t_init = min(t_init, a)
            t_inc = np.minimum(t_inc, b)
    assert np.array_equal(res_f2py.stress, res.stress)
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
    print(f"  with MaterialPoint's f2py entries instead of its C entry: best "
          f"{1e3*min(times_f2py):.2f} ms (the test calls MaterialPoint once; the increments "
          f"run in the kernel's point driver)")
    print(f"  peak q = {res.q[i]/1e3:.1f} kPa at {100*res.axial_strain[i]:.2f} %")

    pc = per_call(mat, full, args.calls, args.repeat)
    k = pc["kernel"]/4
    print(f"\nper call from Python beyond the kernel (us; four states of the test, "
          f"{args.calls} calls per loop, minima of {args.repeat} interleaved repetitions; "
          f"the kernel itself: {1e6*k:.3f} us per call in the compiled loop hm_bench)")
    rows = [("MaterialPoint.trial(d)", "trial", "f2py_trial"),
            ("MaterialPoint.trial(d, out=...)", "trial_out", "f2py_trial_out"),
            ("MaterialPoint.compiled(): c.trial(d)", "c_trial", None),
            ("c.trial_into(stress0, statev0, d, *out)", "c_trial_into", None)]
    for label, new_key, old_key in rows:
        line = f"  {label:42s} {1e6*(pc[new_key]/4 - k):6.3f}"
        if old_key:
            line += f"   (the f2py way: {1e6*(pc[old_key]/4 - k):.3f})"
        print(line)
    print(f"  {'the Python loop alone':42s} {1e6*pc['loop']/4:6.3f}")
    ap_ = along_path(mat, full, args.repeat)
    n = len(t_inc)
    k = float(t_inc.sum())
    print(f"the test's {n} strain increments one after the other (the kernel: {1e3*k:.2f} ms, "
          f"hm_bench from each recorded state), us per increment beyond the kernel:")
    print(f"  {'MaterialPoint.update(d)':42s} {1e6*(ap_['update'] - k)/n:6.3f}   "
          f"(the f2py way: {1e6*(ap_['f2py_update'] - k)/n:.3f})")
    print(f"  {'c.update(d) (in place: no state copy)':42s} {1e6*(ap_['c_update'] - k)/n:6.3f}   "
          f"(hm_bench copies STATEV in per call, an update in place does not)")


if __name__ == "__main__":
    main()
