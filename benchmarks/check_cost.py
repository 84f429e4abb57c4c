"""The cost of the kernel's per-call safety checks: the same tree built with and without them.

Two builds of this source tree go into a temporary folder, with the test module (meson option
-Dtesting=true) and the build machine's flags (meson's -Dmarch=auto unless --march is given):

- "with": the tree as it is;
- "without": a copy in which every block of fortran/ marked

      !<check-cost> without: CODE
      ...
      !</check-cost>

  is replaced by CODE. The marked blocks are the H-model's checks that run on every call: the
  state invariants before the update (hmod_model, hmod_update: hmod_state_ok) and the
  finiteness pass over the new state before it is committed (hmod_physics, hmodel_update).

Both test modules are loaded into this one process and timed in interleaved short rounds
(hmicro._testing.hm_bench: UMAT calls, each from the sliding state of bench_kernel.py with one
small loading increment; NDIR 90 unless --ndir). Rounds are short (a few hundred calls, under a
millisecond) so that on a shared machine the minimum over many of them is a round that no other
process interrupted; the order of the two builds alternates from round to round. Printed: the
minimum, the 5th percentile and the median per call of each build, the cost of the checks as
the ratio of the minima and of the 5th percentiles, and its spread over ten blocks of rounds.

Not a test: prints figures only. Needs a compiler, and meson, ninja and numpy in the running
Python (the test extra; scripts/setup.sh test). A build takes about a minute.
Usage: python benchmarks/check_cost.py [--ndir 90] [--rounds 3000] [--calls 200]
                                       [--increment 1e-3] [--march LEVEL] [--keep DIR]
"""
import argparse
import importlib.util
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kernel import sliding_state  # noqa: E402

import hmicro  # noqa: E402

MARKED = re.compile(r"^([ \t]*)!<check-cost> without:[ \t]*(.*?)[ \t]*\n.*?^[ \t]*!</check-cost>[ \t]*\n",
                    re.MULTILINE | re.DOTALL)
IGNORE = shutil.ignore_patterns(".git", ".venv", "venv", "build", "build-*", "dist", "__pycache__",
                                "*.so", "*.egg-info", ".pytest_cache", ".hypothesis")


def strip_checks(src: Path) -> int:
    """Replace every marked block under src/fortran by its CODE; return how many were replaced."""
    count = 0
    for f in sorted((src / "fortran").rglob("*.f90")):
        text = f.read_text()
        new, n = MARKED.subn(lambda m: m.group(1) + m.group(2) + "\n", text)
        if n:
            f.write_text(new)
            count += n
    return count


def build(src: Path, bdir: Path, march: str | None) -> Path:
    """Configure and build the test module of the tree src in bdir; return its path."""
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    meson = shutil.which("meson", path=env["PATH"])
    ninja = shutil.which("ninja", path=env["PATH"])
    if meson is None or ninja is None:
        sys.exit("check_cost: meson and ninja are needed (pip install '.[test]')")
    if not (bdir / "build.ninja").exists():
        opts = ["-Dtesting=true"] + ([f"-Dmarch={march}"] if march is not None else [])
        subprocess.run([meson, "setup", str(bdir), *opts], cwd=src, env=env, check=True,
                       stdout=subprocess.DEVNULL)
    found = list(bdir.glob("_testing*.so")) + list(bdir.glob("_testing*.pyd"))
    target = found[0].name if found else None
    cmd = [ninja, "-C", str(bdir)] + ([target] if target else [])
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    found = list(bdir.glob("_testing*.so")) + list(bdir.glob("_testing*.pyd"))
    if not found:
        sys.exit(f"check_cost: no _testing module built in {bdir}")
    return found[0]


def load(path: Path, name: str):
    """Import the extension module at path under its own name (both builds in one process)."""
    spec = importlib.util.spec_from_file_location(f"{name}._testing", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ndir", type=int, default=90, help="directions of the H-model (default 90)")
    ap.add_argument("--rounds", type=int, default=3000, help="interleaved rounds (default 3000)")
    ap.add_argument("--calls", type=int, default=200, help="UMAT calls per round (default 200)")
    ap.add_argument("--increment", type=float, default=None,
                    help="largest strain component of the increment (default: 0.1 of a step of "
                         "the sliding path, about 2e-5; 1e-3 is an FE-sized one)")
    ap.add_argument("--march", default=None, help="meson -Dmarch= for both builds (default: auto)")
    ap.add_argument("--keep", default=None,
                    help="build in this folder and keep it (reused when it holds the builds)")
    args = ap.parse_args(argv)

    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="hmicro-check-cost-"))
    work.mkdir(parents=True, exist_ok=True)
    mods = {}
    try:
        for name in ("with", "without"):
            src = work / f"src-{name}"
            if src.exists():
                shutil.rmtree(src)
            shutil.copytree(ROOT, src, ignore=IGNORE)
            if name == "without":
                n = strip_checks(src)
                if n == 0:
                    sys.exit("check_cost: no '!<check-cost> without:' block found under fortran/")
                print(f"# without: {n} marked blocks removed")
            print(f"# building '{name}' in {work / ('build-' + name)} ...", flush=True)
            mods[name] = load(build(src, work / f"build-{name}", args.march), f"cc_{name}")
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)

    mat = hmicro.HModel.paper_table2(ndir=args.ndir)
    p, deps = sliding_state(mat)
    d = deps*0.1                # a small loading increment (one sub-increment)
    if args.increment is not None:
        d = deps/np.max(np.abs(deps))*args.increment
    names = ("with", "without")
    t = {k: np.empty(args.rounds) for k in names}
    for r in range(args.rounds):
        for k in (names if r % 2 == 0 else names[::-1]):
            sec, st = mods[k].hm_bench(p.stress, p.statev, d, mat.props, 3, 1, args.calls)
            if st != 0:
                sys.exit(f"check_cost: status {st} from the '{k}' build")
            t[k][r] = sec

    load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.machine()}, {os.cpu_count()} cpus, load average {load_avg:.2f} at the "
          f"end; NDIR {args.ndir}, sliding state, increment {np.max(np.abs(d)):.2g}, "
          f"{args.rounds} rounds of {args.calls} calls")
    print(f"{'build':>8} {'min us':>8} {'p5 us':>8} {'median us':>10}")
    for k in names:
        print(f"{k:>8} {t[k].min()*1e6:>8.4f} {np.percentile(t[k], 5)*1e6:>8.4f} "
              f"{np.median(t[k])*1e6:>10.4f}")
    r_min = t["with"].min()/t["without"].min() - 1
    r_p5 = np.percentile(t["with"], 5)/np.percentile(t["without"], 5) - 1
    blocks = [b.min()/a.min() - 1 for a, b in zip(np.array_split(t["without"], 10),
                                                   np.array_split(t["with"], 10))]
    print(f"cost of the checks: {100*r_min:+.2f} % (minima), {100*r_p5:+.2f} % (5th percentiles); "
          f"over ten blocks of rounds (minima) {100*min(blocks):+.2f} % to {100*max(blocks):+.2f} %, "
          f"median {100*float(np.median(blocks)):+.2f} %")


if __name__ == "__main__":
    main()
