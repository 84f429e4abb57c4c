"""Benchmark of calibration and sweeps (issue: fit < 5 s serially; sweep parallel efficiency
>= 80 % with 2 workers). Prints figures; asserts nothing.

    .venv/bin/python benchmarks/bench_fit.py [--repeats 3] [--points 1000] [--no-dask]

1. The three-test, four-parameter fit of examples/fit_drained.toml (H-model, NDIR 36, the
   issue's start): forward runs and wall time, serially and with 2 local worker processes
   (and 2 Dask workers), without and with a 4-point multi-start. The pool start-up is
   included in the 2-worker times (it is part of a call with executor=2).
2. A sweep of 1000 Fig. 9 tests (drained biaxial, p0 = 200 kPa, 10 % axial strain, 1000
   increments, NDIR 90) over a grid of phi_g and alpha0: wall time serially and with 2
   workers (processes; Dask LocalCluster), the parallel efficiency T1 / (2 T2), and the CPU
   seconds that this process and the workers spent (from /proc and time.process_time): their
   excess over the serial run's, per run, is the parallel machinery's overhead, which other
   load on a shared machine does not inflate (it does inflate wall times). The pools are
   started before the timing (a sweep of this size amortises them; see 1. for a cold call).

Every figure is the minimum over the repeats (the machine may be shared).
"""
from __future__ import annotations

import argparse
import itertools
import multiprocessing
import os
import time
from pathlib import Path

import numpy as np

import hmicro
from hmicro.lab.executors import ProcessExecutor, SerialExecutor

ROOT = Path(__file__).resolve().parents[1]


def _proc_cpu(pid: int) -> float:
    """utime + stime of a process (s), from /proc (Linux)."""
    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12]))/os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


def _half(mat, points, kw):
    hmicro.sweep(mat, "drained_biaxial", points=points, executor="serial", progress=False,
                 **kw)


def best(fn, repeats):
    ts, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return min(ts), out


def bench_fit(repeats, dask_client):
    from hmicro.cli.fit import load_fit_spec
    spec = load_fit_spec(ROOT / "examples" / "fit_drained.toml")
    print("## Fit: 3 drained biaxial tests (61 points each), 4 free parameters, NDIR 36")
    print()
    print("| executor | multi-start | forward runs | wall time (s) | cost |")
    print("|---|---|---|---|---|")
    execs = [("serial", "serial"), ("2 processes", 2)]
    if dask_client is not None:
        execs.append(("Dask, 2 workers", dask_client))
    ref = {}
    for ms in (0, 4):
        for name, ex in execs:
            t, f = best(lambda ex=ex, ms=ms: hmicro.fit(spec["material"], spec["tests"],
                                                        spec["free"], executor=ex,
                                                        multistart=ms, progress=False),
                        repeats)
            key = ms
            same = ""
            if key in ref:
                same = " (same bits)" if (f.params == ref[key].params
                                          and f.cost == ref[key].cost) else " (DIFFERENT)"
            else:
                ref[key] = f
            print(f"| {name} | {ms} | {f.forward_runs} | {t:.3f} | {f.cost:.6g}{same} |")
    print()
    print("target: under 5 s serially")
    print()


def bench_sweep(repeats, npoints, dask_client):
    mat = hmicro.HModel.paper_table2()                    # NDIR 90
    nphi = 25
    nalpha = max(1, npoints//nphi)
    params = {"phi_g": list(np.linspace(18.0, 26.0, nphi)),
              "alpha0": list(np.linspace(45.0, 55.0, nalpha))}
    n = nphi*nalpha
    kw = dict(p0=200e3, axial_strain=0.10, steps=1000)
    print(f"## Sweep: {n} Fig. 9 tests (drained biaxial, 1000 increments, NDIR 90)")
    print()
    serial = SerialExecutor()

    def run(ex):
        return hmicro.sweep(mat, "drained_biaxial", params=params, executor=ex,
                            progress=False, **kw)

    def once(ex, cpu_of):
        c0 = cpu_of()
        t = time.perf_counter()
        tab = run(ex)
        return time.perf_counter() - t, cpu_of() - c0, tab

    with ProcessExecutor(2) as pe:
        pe.map(abs, [1, 2])                               # start the workers
        pids = list(pe.pool._processes)

        def cpu_procs():
            return time.process_time() + sum(_proc_cpu(p) for p in pids)

        def cpu_dask():
            return time.process_time() + sum(dask_client.run(time.process_time).values())

        execs = [("serial", serial, time.process_time), ("2 processes", pe, cpu_procs)]
        if dask_client is not None:
            execs.append(("Dask, 2 workers", dask_client, cpu_dask))
        # the executors take turns in every repeat, so that they see the same machine load;
        # "ideal" is the same sweep as two halves in two plain processes (no executor): what
        # two workers can do on this machine at this load
        seen = {name: [] for name, _, _ in execs}
        seen["ideal"] = []
        pts = [dict(zip(params, v)) for v in itertools.product(*params.values())]
        ctx = multiprocessing.get_context("forkserver")
        for _ in range(repeats):
            for name, ex, cpu in execs:
                seen[name].append(once(ex, cpu))
            procs = [ctx.Process(target=_half, args=(mat, pts[k::2], kw)) for k in (0, 1)]
            t = time.perf_counter()
            for pr in procs:
                pr.start()
            for pr in procs:
                pr.join()
            seen["ideal"].append(time.perf_counter() - t)
    rows = [(name,) + min(seen[name], key=lambda x: x[0]) for name, _, _ in execs]
    t_ideal = min(seen["ideal"])
    t1, c1, ref = rows[0][1:]
    print(f"(wall times: minimum over {repeats} repeats; CPU times: of that repeat)")
    print()
    print("| executor | wall time (s) | parallel efficiency T1/(2 T2) | CPU time (s) | "
          "CPU overhead per run (ms) | wall time per run, serial (ms) | CPU time per run, "
          "serial (ms) | bit-identical to serial |")
    print("|---|---|---|---|---|---|---|---|")
    for name, t, c, tab in rows:
        eff = t1/(2*t) if name != "serial" else 1.0
        ovh = (c - c1)/n*1e3 if name != "serial" else 0.0
        same = all((np.array_equal(tab[k], ref[k], equal_nan=True) if k != "error"
                    else tab[k] == ref[k]) for k in ref.names)
        print(f"| {name} | {t:.3f} | {100*eff:.0f} % | {c:.3f} | {ovh:.3f} | "
              f"{t1/n*1e3:.3f} | {c1/n*1e3:.3f} | {'yes' if same else 'NO'} |")
    print()
    print(f"two plain processes, each running half of the sweep serially (no executor): "
          f"{t_ideal:.3f} s, i.e. this machine gave two workers an efficiency of "
          f"{100*t1/(2*t_ideal):.0f} % at this load; the executors relative to that: "
          + ", ".join(f"{name} {100*t_ideal/t:.0f} %" for name, t, _, _ in rows[1:]))
    errs = sum(1 for e in ref["error"] if e)
    print()
    print(f"{errs} of {n} points refused by the kernel; target: efficiency >= 80 % with 2 "
          f"workers")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    print(f"hmicro bench_fit: {os.cpu_count()} CPUs, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}; minimum of {args.repeats} "
          f"repeats")
    print()
    client = cluster = None
    if not args.no_dask:
        try:
            from distributed import Client, LocalCluster
            cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        except ImportError:
            print("(dask.distributed not installed: no Dask figures)")
    try:
        bench_fit(args.repeats, client)
        bench_sweep(args.repeats, args.points, client)
    finally:
        if client is not None:
            client.close()
            cluster.close()
    print()
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
