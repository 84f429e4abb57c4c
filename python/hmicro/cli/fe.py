"""Sub-commands for FE hosts: ``hmicro calculix build``, ``hmicro kratos ...`` and
``hmicro layout``."""
from __future__ import annotations

import sys


def _calculix(args) -> int:
    from ..fe import calculix as C
    if args.action == "build":
        try:
            exe = C.build(source=args.source, output=args.output, jobs=args.jobs,
                          force=args.force, verbose=True)
        except C.CalculixError as exc:
            print(f"hmicro: error: calculix build: {exc}", file=sys.stderr)   # with its log
            return 1                              # not a usage mistake: the build failed
        print(exe)
        return 0
    if args.action == "decks":
        import hmicro
        from pathlib import Path
        mat = hmicro.HModel.paper_table2()
        out = Path(args.output or ".")
        out.mkdir(parents=True, exist_ok=True)
        (out / "biaxial_single.inp").write_text(C.single_element_deck(mat, mat.p0))
        (out / "biaxial_specimen.inp").write_text(C.specimen_deck(mat, mat.p0, 0.025, 50, nx=4, ny=8))
        (out / "biaxial_specimen_explicit.inp").write_text(
            C.specimen_explicit_deck(mat, mat.p0, 0.04, 0.02, 1e-5, nx=4, ny=8))
        print(out / "biaxial_single.inp", out / "biaxial_specimen.inp",
              out / "biaxial_specimen_explicit.inp")
        return 0
    return 2


def _layout(args) -> int:
    from ..fe import layout as L
    from .._errors import KernelError
    from ._common import UsageError
    from ..materials import HModel
    try:
        mat = HModel.paper_table2(ndir=args.ndir)
    except KernelError as exc:
        raise UsageError(f"--ndir {args.ndir}: {exc}") from exc
    if args.markdown:
        print(L.layout_markdown(args.ndir))
        print("\nInput-deck snippet (Table 2, SI units; CalculiX and Abaqus):\n\n```")
        print(L.deck_snippet(mat))
        print("```")
    else:
        for i, n, u, d, _v in L.props_table(mat):
            print(f"PROPS({i:2d}) {n:8s} {u:14s} {d}")
        for i, n, m in L.statev_table(args.ndir):
            print(f"STATEV({i}) {n} {m}")
        print(L.deck_snippet(mat))
    return 0


def add_fe_commands(sub) -> None:
    """Register ``calculix`` and ``layout`` on the argparse sub-parsers of hmicro.cli."""
    c = sub.add_parser("calculix", help="CalculiX with the hmicro UMAT compiled in")
    c.add_argument("action", choices=["build", "decks"],
                   help="build: compile ccx with our UMAT; decks: write the example decks")
    c.add_argument("--source", default=None,
                   help="CalculiX source tree (default: Debian's calculix-ccx via apt-get source)")
    c.add_argument("--output", default=None, help="where to put ccx (build) or the decks")
    c.add_argument("--jobs", type=int, default=None, help="make -j (default: all cores)")
    c.add_argument("--force", action="store_true", help="rebuild even if cached")
    c.set_defaults(func=_calculix)
    lay = sub.add_parser("layout", help="PROPS and STATEV tables and the deck snippet")
    lay.add_argument("--markdown", action="store_true", help="Markdown tables (for the docs)")
    lay.add_argument("--ndir", type=int, default=90, help="hexagon directions, 4 to 720")
    lay.set_defaults(func=_layout)
    from ..fe.kratos import add_command as add_kratos     # hmicro kratos ...
    add_kratos(sub)
