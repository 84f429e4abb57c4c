"""Cost of one UMAT call with hexagon renewal (LAMBDA_H > 0, docs/critical_state.md) against
the paper model's, at NDIR = 90, from drained sliding states at 1 % and 10 % axial strain (the
second with renewed cohorts in every contractive direction), same small increment. Compiled
loop (hmicro._testing.hm_bench: umat_core per call); each figure is the minimum over
interleaved repetitions. Needs the test build. Not a test: prints figures only.
Usage: python benchmarks/bench_renewal.py [--reps N]
"""
import argparse
import sys
from pathlib import Path

import hmicro

sys.path.insert(0, str(Path(__file__).parent))
from bench_kernel import kernel_time, sliding_state  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--calls", type=int, default=2000)
    args = ap.parse_args()
    for axial in (0.01, 0.10):
        mats = {"paper": hmicro.HModel.paper_table2(ndir=90),
                "renewal": hmicro.HModel.paper_table2(ndir=90, lambda_h=10.0, alpha_birth=51.0)}
        states = {k: sliding_state(m, axial=axial, steps=int(axial*1000)) for k, m in mats.items()}
        times = {k: [] for k in mats}
        for _ in range(args.reps):
            for k, m in mats.items():
                p, d = states[k]
                times[k].append(kernel_time(p, d, m.props, args.calls))
        best = {k: min(v) for k, v in times.items()}
        ratios = sorted(a/b for a, b in zip(times["renewal"], times["paper"]))
        print(f"axial {100*axial:.0f} %: paper {1e6*best['paper']:.2f} us/call, renewal "
              f"{1e6*best['renewal']:.2f} us/call, ratio of the minima "
              f"{best['renewal']/best['paper']:.2f} (ratio per repetition: "
              f"{ratios[0]:.2f} to {ratios[-1]:.2f}, median {ratios[len(ratios)//2]:.2f}; "
              f"{args.reps} repetitions of {args.calls} calls)")

if __name__ == "__main__":
    main()
