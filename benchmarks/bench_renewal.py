"""Cost of one UMAT call with hexagon renewal (LAMBDA_H > 0, docs/critical_state.md) against
the paper model's, at NDIR = 90, from drained sliding states at 1 % and 10 % axial strain (the
second with renewed cohorts in every contractive direction), same increment (1e-3 axial), in
compiled loops (hmicro._testing), two measures:

- "along a path" (the issue's figure): stretches of STRETCH calls with the same increment, the
  state handed from call to call in place as an FE host does (STATEV is updated where it
  lies); each stretch starts again from the sliding state, copied outside the timed calls
  (hm_bench_path);
- "same state": every call from the same state, STRESS and STATEV copied back before each call
  inside the timed loop (hm_bench). The copy is the harness's, not the kernel's: no host
  restores STATEV; with renewal it moves 3.6 times the paper model's STATEV (1627 against 457
  entries).

Each figure is the minimum over interleaved repetitions (paper, renewal, paper, ...); the
spread of the per-repetition ratios is printed beside it. Needs the test build. Not a test:
prints figures only.
The renewal rule: births at 51 deg (RENEW_RULE 0, the default here) or, with --rule 1, births
at the packing's void ratio (RENEW_RULE 1, ALPHA_BIRTH 0), with --rule 5 the same with the
births loaded under the mean stress (RENEW_RULE 5).
Usage: python benchmarks/bench_renewal.py [--reps N] [--calls N] [--stretch N] [--scale X]
       [--rule 0|1|5]
"""
import argparse
import os
import sys
from pathlib import Path

import hmicro
from hmicro import _testing

sys.path.insert(0, str(Path(__file__).parent))
from bench_kernel import kernel_time, sliding_state  # noqa: E402


def path_time(p, dstran, props, nsteps, nstretch):
    """Seconds per call along stretches of nsteps calls, the state carried in place."""
    sec, status = _testing.hm_bench_path(p.stress, p.statev, dstran, props, 3, 1, nsteps,
                                         nstretch)
    assert status == 0, status
    return sec


def summary(times):
    best = {k: min(v) for k, v in times.items()}
    ratios = sorted(a/b for a, b in zip(times["renewal"], times["paper"]))
    return (f"paper {1e6*best['paper']:.2f} us/call, renewal {1e6*best['renewal']:.2f} us/call, "
            f"ratio of the minima {best['renewal']/best['paper']:.2f} (per repetition "
            f"{ratios[0]:.2f} to {ratios[-1]:.2f}, median {ratios[len(ratios)//2]:.2f})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5, help="interleaved repetitions")
    ap.add_argument("--calls", type=int, default=2000, help="calls per repetition")
    ap.add_argument("--stretch", type=int, default=10,
                    help="calls per stretch along the path (10: 1 %% of axial strain)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="the increment times this factor (1: 1e-3 axial)")
    ap.add_argument("--rule", type=int, default=0, choices=(0, 1, 5),
                    help="RENEW_RULE: 0 births at 51 deg, 1 at the packing's void ratio, "
                         "5 the same loaded under the mean stress")
    args = ap.parse_args()
    ab = 51.0 if args.rule == 0 else 0.0
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# NDIR 90, LAMBDA_H 10, ALPHA_BIRTH {ab:g}, RENEW_RULE {args.rule}; {args.reps} interleaved repetitions of "
          f"{args.calls} calls; path stretches of {args.stretch} calls; increment "
          f"{1e-3*args.scale:g} axial; load average "
          f"{load:.2f} at start")
    nstretch = max(1, args.calls//args.stretch)
    for axial in (0.01, 0.10):
        mats = {"paper": hmicro.HModel.paper_table2(ndir=90),
                "renewal": hmicro.HModel.paper_table2(ndir=90, lambda_h=10.0, alpha_birth=ab,
                                                       renew_rule=args.rule)}
        states = {k: sliding_state(m, axial=axial, steps=int(axial*1000)) for k, m in mats.items()}
        tpath = {k: [] for k in mats}
        tsame = {k: [] for k in mats}
        for _ in range(args.reps):
            for k, m in mats.items():
                p, d = states[k]
                d = d*args.scale
                tpath[k].append(path_time(p, d, m.props, args.stretch, nstretch))
                tsame[k].append(kernel_time(p, d, m.props, args.calls))
        print(f"axial {100*axial:.0f} %, along a path: {summary(tpath)}")
        print(f"axial {100*axial:.0f} %, same state (STATEV restored before every call): "
              f"{summary(tsame)}")


if __name__ == "__main__":
    main()
