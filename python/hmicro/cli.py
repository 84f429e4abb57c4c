"""Command line of hmicro.

  hmicro biaxial [--out DIR]     the paper's drained biaxial test (Table 2), CSV + PNG
  hmicro run SPEC.toml           run a test specification (see hmicro.spec)
  hmicro paper --out DIR         the paper's sections 2 and 3.2: figures (PNG), tables (markdown)
  hmicro fit SPEC.toml --out DIR fit a material to lab-data files (hmicro.cli_fit)
  hmicro sweep SPEC.toml         a lab test over a parameter grid, one summary table
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from . import lab
from .materials import HModel

__all__ = ["main"]


def _write_csv(path: Path, data: dict, units: dict) -> None:
    keys = list(data)
    with open(path, "w", newline="") as fh:
        fh.write("# hmicro drained biaxial test, H-microdirectional model, Table 2 of the paper\n")
        fh.write("# soil-mechanics convention: compression positive; stresses in Pa\n")
        w = csv.writer(fh)
        w.writerow([f"{k} [{units[k]}]" for k in keys])
        for row in zip(*(data[k] for k in keys)):
            w.writerow([f"{x + 0.0:.10g}" for x in row])


def _plot(path: Path, data: dict, p0: float) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(100*data["axial_strain"], data["q"]/1e3)
    ax[0].set_xlabel("axial strain (%)")
    ax[0].set_ylabel("q = sigma1 - sigma2 (kPa)")
    ax[0].set_title(f"drained biaxial, p0 = {p0/1e3:g} kPa (paper Fig. 9)")
    ax[1].plot(100*data["axial_strain"], 100*data["volumetric_strain"])
    ax[1].set_xlabel("axial strain (%)")
    ax[1].set_ylabel("volumetric strain (%), contraction > 0")
    ax[1].set_title("paper Fig. 10")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def cmd_biaxial(args) -> int:
    mat = HModel.paper_table2(rg=args.rg, ndir=args.ndir)
    res = lab.drained_biaxial(mat, p0=args.p0, axial_strain=args.axial_strain,
                              steps=args.steps, progress=args.progress)
    keys = ("axial_strain", "lateral_strain", "volumetric_strain", "sigma1", "sigma2", "p",
            "q", "void_ratio")
    data = {k: res[k] for k in keys}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    units = {"axial_strain": "-", "lateral_strain": "-", "volumetric_strain": "-",
             "sigma1": "Pa", "sigma2": "Pa", "p": "Pa", "q": "Pa", "void_ratio": "-"}
    _write_csv(out / "drained_biaxial.csv", data, units)
    _plot(out / "drained_biaxial.png", data, args.p0)
    i = int(np.argmax(data["q"]))
    s1, s2 = data["sigma1"][i], data["sigma2"][i]
    phi = np.degrees(np.arcsin((s1 - s2)/(s1 + s2)))
    print(f"peak q = {data['q'][i]/1e3:.1f} kPa at axial strain {100*data['axial_strain'][i]:.2f} %"
          f" (phi_m = {phi:.1f} deg; paper: about 2 %, 31 deg)")
    print(f"wrote {out/'drained_biaxial.csv'} and {out/'drained_biaxial.png'}")
    return 0


def cmd_run(args) -> int:
    from .spec import run_spec
    res, spec = run_spec(args.spec, progress=args.progress or None)
    print(f"{spec['description']}: {len(res)} records")
    if "q" in res.names and len(res) > 1:
        i = int(np.argmax(res.q))
        print(f"max q = {res.q[i]:.6g} {res.units['q']} at axial strain "
              f"{100*res.axial_strain[i]:.3f} %; final p = {res.p[-1]:.6g} {res.units['p']}")
    for p in spec["written"]:
        print(f"wrote {p}")
    return 0


def cmd_paper(args) -> int:
    from .paper import reproduce
    out = Path(args.out)
    reproduce(out, quick=args.quick)
    print((out / "paper_results.md").read_text())
    print(f"wrote figures and paper_results.md in {out}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="hmicro", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("biaxial", help="drained biaxial test of the paper (Table 2), CSV + PNG")
    b.add_argument("--out", default="results", help="output directory")
    b.add_argument("--p0", type=float, default=200e3, help="confining pressure (Pa)")
    b.add_argument("--axial-strain", type=float, default=0.10)
    b.add_argument("--steps", type=int, default=1000)
    b.add_argument("--rg", type=float, default=1e-3, help="grain radius (m)")
    b.add_argument("--ndir", type=int, default=90)
    b.add_argument("--progress", action="store_true", help="progress bar on stderr")
    b.set_defaults(func=cmd_biaxial)
    r = sub.add_parser("run", help="run a TOML test specification")
    r.add_argument("spec", help="TOML file (see examples/drained_biaxial.toml)")
    r.add_argument("--progress", action="store_true", help="progress bar on stderr")
    r.set_defaults(func=cmd_run)
    p = sub.add_parser("paper", help="the paper's sections 2 and 3.2: figures and tables")
    p.add_argument("--out", default="paper", help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="36 directions, fewer increments (seconds; numbers move a little)")
    p.set_defaults(func=cmd_paper)
    from .fe.cli import add_fe_commands      # calculix build, layout
    add_fe_commands(sub)
    from .cli_fit import add_commands as add_fit_commands   # fit, sweep
    add_fit_commands(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
