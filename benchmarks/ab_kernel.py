"""Kernel speed of two source trees, measured in the same run: a git revision against the
working tree (a refactoring must not slow the kernel down; issue "one model contract": within
3 %).

Both trees are built here the same way (meson, release, -Dtesting=true, the same compiler
and flags) into a temporary folder; each measurement is a fresh Python process that imports
one build and times compiled loops of UMAT calls (hmicro._testing.hm_bench) on the same
states and increments as benchmarks/bench_kernel.py and bench_microdir.py: the H-model at
NDIR 90 from a sliding state, and the microdirectional model at NDIR 73 after a loading path.
The processes alternate (A, B, A, B, ...) and each figure is the minimum over them: the machine
is shared, and drifts by several per cent between runs. Not a test: prints figures only.

Usage: python benchmarks/ab_kernel.py REV [--reps N]     (REV e.g. HEAD~3 or a commit)
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

MEASURE = r"""
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
import hmicro
from hmicro import _testing
def sliding(mat, axial=0.01, steps=50):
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
    return p, deps
out = []
mat = hmicro.HModel.paper_table2(ndir=90)
p, deps = sliding(mat)
t = min(_testing.hm_bench(p.stress, p.statev, deps*0.1, mat.props, 3, 1, 20000)[0] for _ in range(int(sys.argv[2])))
out.append(t)
md = hmicro.MicroDirectional.paper_table1(ndir=73)
q = hmicro.MaterialPoint(md, p0=100e3, ntens=6)
d = np.array([-1e-4, 5e-5, 5e-5, 0, 0, 0])
for _ in range(20):
    s, dd, sv = q.trial(d)
    q.set_state(s, sv, q.strain + d, dd)
t = min(_testing.hm_bench(q.stress, q.statev, d*0.1, md.props, 3, 3, 5000)[0] for _ in range(int(sys.argv[2])))
out.append(t)
print(" ".join(f"{x:.6e}" for x in out))
"""


def build(src: Path, work: Path) -> Path:
    """Build the tree at src; return a folder holding an importable hmicro package."""
    bdir = work / "build"
    subprocess.run([sys.executable, "-m", "mesonbuild.mesonmain", "setup", str(bdir), str(src), "--buildtype=release",
                    "-Dtesting=true"], check=True, capture_output=True)
    subprocess.run([shutil.which("ninja", path=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", "")) or "ninja", "-C", str(bdir)], check=True, capture_output=True)
    pkg = work / "pkg"
    shutil.copytree(src / "python" / "hmicro", pkg / "hmicro")
    for so in bdir.rglob("*.so"):
        if so.name.startswith(("_kernel", "_testing", "_point", "libhmicro")):
            shutil.copy(so, pkg / "hmicro" / so.name)
    return pkg


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", help="git revision to compare the working tree with")
    ap.add_argument("--reps", type=int, default=6, help="alternating processes per build")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="hmicro_ab_") as tmp:
        tmp = Path(tmp)
        old_src = tmp / "old_src"
        old_src.mkdir()
        arch = subprocess.run(["git", "-C", str(ROOT), "archive", a.rev], check=True,
                              capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(old_src)], input=arch, check=True)
        print(f"# building {a.rev} and the working tree (release, -Dtesting=true) ...", flush=True)
        pkgs = {a.rev: build(old_src, tmp / "old"), "working tree": build(ROOT, tmp / "new")}
        best = {k: [float("inf")] * 2 for k in pkgs}
        env = dict(os.environ, PYTHONPATH="")
        for _ in range(a.reps):
            for name, pkg in pkgs.items():
                r = subprocess.run([sys.executable, "-c", MEASURE, str(pkg), "5"], check=True,
                                   capture_output=True, text=True, env=env, cwd=tmp)
                vals = [float(x) for x in r.stdout.split()]
                best[name] = [min(b, v) for b, v in zip(best[name], vals)]
        load = os.getloadavg()[0]
        print(f"# minima over {a.reps} alternating processes, load average {load:.2f} at the end")
        print(f"{'build':>14} {'H-model 90 us':>14} {'microdir 73 us':>15}")
        for name, (th, tm) in best.items():
            print(f"{name:>14} {th*1e6:>14.3f} {tm*1e6:>15.2f}")
        (oh, om), (nh, nm) = best.values()
        print(f"{'new/old':>14} {nh/oh:>14.3f} {nm/om:>15.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
