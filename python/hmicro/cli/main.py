"""Command line of hmicro.

  hmicro biaxial [--out DIR]     the paper's drained biaxial test (Table 2), CSV + PNG
  hmicro run SPEC.toml           run a test specification (see hmicro.spec)
  hmicro paper --out DIR         the paper's sections 2 and 3.2: figures (PNG), tables (markdown)
  hmicro layout [--markdown]     PROPS and STATEV tables and an input-deck snippet
  hmicro calculix build|decks    CalculiX with the hmicro UMAT compiled in
  hmicro fit SPEC.toml --out DIR fit a material to lab-data files (hmicro.cli_fit)
  hmicro sweep SPEC.toml         a lab test over a parameter grid, one summary table

A user mistake (a spec that does not match the schema, a parameter out of range, a missing
file, an output folder that cannot be written) is one line on standard error,
``hmicro: error: ...``, and exit status 2; ``--debug`` shows the traceback instead. Values that
look like a unit slip print ``hmicro: warning: ...`` (:class:`hmicro.UnitWarning`).
"""
from __future__ import annotations

import argparse
import sys
import warnings
from typing import Sequence

import numpy as np

from ._common import EXIT_USAGE, UsageError, _out_dir

__all__ = ["main", "COMMANDS", "UsageError"]

class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``hmicro: error: ...``, status 2)."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"hmicro: error: {self.prog}: {message} "
                              f"(see {self.prog} --help)\n")


def _material_error(exc, options: dict) -> UsageError:
    """A kernel error on a material built from command-line options, naming the option."""
    from ..io.spec import _kernel_key
    key = _kernel_key(str(exc))
    opt = options.get(key)
    return UsageError(f"{opt}: {exc}" if opt else str(exc))


# ---------------------------------------------------------------- commands --
def cmd_biaxial(args) -> int:
    from .. import lab
    from .._errors import KernelError, OptionError
    from ..materials import HModel
    try:
        mat = HModel.paper_table2(rg=args.rg, ndir=args.ndir)
    except KernelError as exc:
        raise _material_error(exc, {"rg": "--rg", "ndir": "--ndir"}) from exc
    if not (args.p0 > 0 and np.isfinite(args.p0)):
        raise UsageError(f"--p0 {args.p0:g}: the confining pressure must be finite and > 0 "
                         "(Pa, compression positive), e.g. --p0 200e3")
    out = _out_dir(args.out)
    try:
        res = lab.drained_biaxial(mat, p0=args.p0, axial_strain=args.axial_strain,
                                  steps=args.steps, progress=args.progress)
    except OptionError as exc:
        raise UsageError(f"--{exc.option.replace('_', '-')} {exc.value}: {exc.problem}; "
                         f"{exc.allowed}") from exc
    except KernelError as exc:
        raise _material_error(exc, {"p0": "--p0", "rg": "--rg", "ndir": "--ndir"}) from exc
    csv_path = out / "drained_biaxial.csv"
    res.to_csv(csv_path)
    written = [csv_path]
    png = out / "drained_biaxial.png"
    try:
        from ..analysis.plot import plot_result
        plot_result(res, png, title=f"drained biaxial compression, p0 = {args.p0/1e3:g} kPa "
                                    "(paper Figs 9 and 10)")
        written.append(png)
    except ImportError:
        print("hmicro: warning: matplotlib is not installed, no figure written "
              "(pip install matplotlib)", file=sys.stderr)
    i = int(np.argmax(res.q))
    s1, s2 = res.sigma1[i], res.sigma2[i]
    phi = np.degrees(np.arcsin((s1 - s2)/(s1 + s2)))
    print(f"peak q = {res.q[i]/1e3:.1f} kPa at axial strain {100*res.axial_strain[i]:.2f} %"
          f" (phi_m = {phi:.1f} deg; paper: about 2 %, 31 deg)")
    print(f"wrote {' and '.join(map(str, written))}")
    return 0


def cmd_run(args) -> int:
    from ..io.spec import run_spec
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
    from ..paper import reproduce
    out = _out_dir(args.out)
    if args.beyond:
        from ..paper import beyond
        from ..paper.renewal_figures import renewal_figures
        print(beyond(out))
        files = renewal_figures(out)
        print(files[-1].read_text())
        print(f"wrote beyond_drained.png, beyond_undrained.png, beyond_results.md, "
              f"{', '.join(f.name for f in files)} in {out}")
        return 0
    reproduce(out, quick=args.quick)
    print((out / "paper_results.md").read_text())
    print(f"wrote figures and paper_results.md in {out}")
    return 0


def _add_biaxial(sub) -> None:
    b = sub.add_parser("biaxial", help="drained biaxial test of the paper (Table 2), CSV + PNG")
    b.add_argument("--out", default="results", help="output directory")
    b.add_argument("--p0", type=float, default=200e3, help="confining pressure (Pa)")
    b.add_argument("--axial-strain", type=float, default=0.10)
    b.add_argument("--steps", type=int, default=1000)
    b.add_argument("--rg", type=float, default=1e-3, help="grain radius (m)")
    b.add_argument("--ndir", type=int, default=90)
    b.add_argument("--progress", action="store_true", help="progress bar on stderr")
    b.set_defaults(func=cmd_biaxial)


def _add_run(sub) -> None:
    r = sub.add_parser("run", help="run a TOML test specification")
    r.add_argument("spec", help="TOML file (see examples/drained_biaxial.toml)")
    r.add_argument("--progress", action="store_true", help="progress bar on stderr")
    r.set_defaults(func=cmd_run)


def _add_paper(sub) -> None:
    p = sub.add_parser("paper", help="the paper's sections 2 and 3.2: figures and tables")
    p.add_argument("--out", default="paper", help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="36 directions, fewer increments (seconds; numbers move a little)")
    p.add_argument("--beyond", action="store_true",
                   help="beyond the paper: hexagon renewal and a critical state "
                        "(docs/critical_state.md)")
    p.set_defaults(func=cmd_paper)


def _add_fe(sub) -> None:
    from .fe import add_fe_commands          # calculix build, layout, kratos
    add_fe_commands(sub)


def _add_fit(sub) -> None:
    from .fit import add_commands            # fit, sweep
    add_commands(sub)


#: Sub-command registration: each entry adds its parser(s) to the argparse sub-parsers and sets
#: ``func``; a new command is one more function in this list.
COMMANDS = [_add_biaxial, _add_run, _add_paper, _add_fe, _add_fit]


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("hmicro")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _parser() -> argparse.ArgumentParser:
    text = __doc__.replace("``", "").replace(":class:`hmicro.UnitWarning`", "hmicro.UnitWarning")
    parser = _Parser(prog="hmicro", description=text,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"hmicro {_version()}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an error instead of one line")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in COMMANDS:
        add(sub)
    for p in sub.choices.values():               # --debug after the command name too
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error instead of one line")
    return parser


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _error_text(exc: BaseException) -> str:
    """One line for a user mistake: the package's exceptions carry their own context."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    return _one_line(str(exc)) or type(exc).__name__


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"hmicro: warning: {_one_line(message)}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, or 2 for a user mistake)."""
    from .._errors import KernelError, OptionError, SpecError, UnitWarning
    from ..driver import DriverError
    from ..fe.calculix import CalculixError
    args = _parser().parse_args(argv)
    debug = getattr(args, "debug", False)
    user_errors = (SpecError, OptionError, KernelError, DriverError, CalculixError, UsageError,
                   OSError, ValueError)
    with warnings.catch_warnings():
        warnings.simplefilter("default", UnitWarning)
        if not debug:
            warnings.showwarning = _show_warning
        try:
            return args.func(args)
        except user_errors as exc:
            if debug:
                raise
            print(f"hmicro: error: {_error_text(exc)}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            if debug:
                raise
            print("hmicro: interrupted", file=sys.stderr)
            return 130


if __name__ == "__main__":
    sys.exit(main())
