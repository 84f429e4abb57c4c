"""``hmicro fit SPEC.toml --out DIR`` and ``hmicro sweep SPEC.toml``: the specs and the two
commands (registered in :mod:`hmicro.cli`).

A fit spec (see examples/fit_drained.toml)::

    description = "..."
    [material]                # the start, as for `hmicro run`: model, preset, parameters
    model = "hmodel"
    kn = 1e6
    ...
    [fit]
    free = { kn = [1e5, 1e8], phi_g = [5, 45] }   # free parameter = [lower, upper]
    multistart = 0            # optional: Latin-hypercube starts; seed = 0
    weights = { q = 1.0 }     # optional; quantities = ["q", "volumetric_strain"]; steps
    [driver]                  # optional: tol, max_iter, max_cutbacks
    [[data]]                  # one per test; paths relative to the spec
    file = "fit_data/db100.csv"
    # optional: label, test, p0 ("100 kPa" or Pa), columns = {...}, extension, R

writes DIR/material.toml (the fitted ``[material]`` table, ready for ``hmicro run``),
DIR/report.md, DIR/fit.png and DIR/<label>.csv (the simulated test at the data's points).

A sweep spec::

    [material]
    preset = "paper_table2"
    [test]                    # a hmicro.lab test and its arguments
    name = "drained_biaxial"
    p0 = 200e3
    [sweep]                   # parameter = [values] (a grid), or points = [{...}, ...]
    phi_g = [15, 20, 25]
    batch = 10                # optional: runs per task

prints the table (markdown) and writes DIR/sweep.csv and DIR/sweep.md.

``--scheduler tcp://HOST:PORT`` sends the runs to a Dask scheduler, ``--workers N`` to N
local processes, ``--workers 1`` runs them in this process.
"""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from ._errors import KernelError
from .calibration import FitError, fit
from .driver import DriverError
from .labdata import LabDataError, parse_quantity, read_lab_test
from .materials import HModel, MicroDirectional
from .sweep import sweep

__all__ = ["SpecError", "load_fit_spec", "load_sweep_spec", "add_commands", "cmd_fit",
           "cmd_sweep"]

_MODELS = {"hmodel": (HModel, "paper_table2"), "microdirectional": (MicroDirectional,
                                                                    "paper_table1")}
_FIT_KEYS = {"free", "multistart", "seed", "weights", "quantities", "steps", "diff_step",
             "max_nfev"}
_DATA_KEYS = {"file", "label", "test", "p0", "columns", "extension", "R"}
_DRIVER_KEYS = {"tol", "max_iter", "max_cutbacks"}


class SpecError(ValueError):
    """A fit or sweep spec that cannot be used; the message names the file, table and key."""


def _load(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as err:
        raise SpecError(f"{path}: cannot read the spec ({err.strerror or err})") from None
    except tomllib.TOMLDecodeError as err:
        raise SpecError(f"{path}: not valid TOML: {err}") from None


def _unknown(path, table, got, known):
    bad = sorted(set(got) - set(known))
    if bad:
        import difflib
        hints = []
        for b in bad:
            m = difflib.get_close_matches(b, sorted(known), n=1)
            hints.append(f"{b!r}" + (f" (did you mean {m[0]!r}?)" if m else ""))
        raise SpecError(f"{path}: [{table}]: unknown key(s) {', '.join(hints)}; allowed: "
                        f"{', '.join(sorted(known))}")


def _material(path: Path, tab) -> object:
    if not isinstance(tab, dict):
        raise SpecError(f"{path}: [material] must be a table")
    tab = dict(tab)
    model = tab.pop("model", "hmodel")
    if model not in _MODELS:
        raise SpecError(f"{path}: [material] model = {model!r}: one of {', '.join(_MODELS)}")
    cls, known = _MODELS[model]
    preset = tab.pop("preset", None)
    import dataclasses
    fields = {f.name: f.type for f in dataclasses.fields(cls) if f.init}
    _unknown(path, "material", tab, fields)
    for k, v in tab.items():
        want_int = fields[k] in (int, "int")
        ok = (isinstance(v, int) if want_int else isinstance(v, (int, float)))
        if isinstance(v, bool) or not ok:
            kind = "an integer" if want_int else "a number"
            raise SpecError(f"{path}: [material] {k}: must be {kind}, got {v!r}")
    try:
        if preset is None:
            return cls(**tab)
        if preset != known:
            raise SpecError(f"{path}: [material] preset = {preset!r}: for model {model!r} the "
                            f"preset is {known!r}")
        return getattr(cls, preset)(**tab)
    except TypeError as err:
        raise SpecError(f"{path}: [material]: {err}") from None
    except KernelError as err:
        raise SpecError(f"{path}: [material]: {err}") from None


def _driver(path, doc) -> dict:
    d = doc.get("driver", {})
    if not isinstance(d, dict):
        raise SpecError(f"{path}: [driver] must be a table")
    _unknown(path, "driver", d, _DRIVER_KEYS)
    return dict(d)


def load_fit_spec(path) -> dict:
    """Parse a fit spec: material, tests (LabTest), fit keyword arguments."""
    path = Path(path)
    doc = _load(path)
    _unknown(path, "top level", doc, {"description", "material", "fit", "driver", "data"})
    for t in ("material", "fit", "data"):
        if t not in doc:
            raise SpecError(f"{path}: a [{t}] table is required"
                            + (" ([[data]], one per test file)" if t == "data" else ""))
    mat = _material(path, doc["material"])
    f = doc["fit"]
    if not isinstance(f, dict):
        raise SpecError(f"{path}: [fit] must be a table")
    _unknown(path, "fit", f, _FIT_KEYS)
    if "free" not in f or not isinstance(f["free"], dict) or not f["free"]:
        raise SpecError(f"{path}: [fit] free: give the free parameters as "
                        f"free = {{ kn = [1e5, 1e8], ... }}")
    free = {}
    for k, v in f["free"].items():
        if (not isinstance(v, list) or len(v) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise SpecError(f"{path}: [fit] free.{k}: must be [lower, upper] (two numbers), "
                            f"got {v!r}")
        free[k] = (float(v[0]), float(v[1]))
    kw = {k: f[k] for k in ("multistart", "seed", "steps", "diff_step", "max_nfev") if k in f}
    for k in ("multistart", "seed", "steps", "max_nfev"):
        if k in kw and (not isinstance(kw[k], int) or isinstance(kw[k], bool) or kw[k] < 0):
            raise SpecError(f"{path}: [fit] {k}: must be a non-negative integer, got {kw[k]!r}")
    if "weights" in f:
        if not isinstance(f["weights"], dict):
            raise SpecError(f"{path}: [fit] weights: a table quantity = weight")
        kw["weights"] = {k: float(v) for k, v in f["weights"].items()}
    if "quantities" in f:
        kw["quantities"] = list(f["quantities"])
    data = doc["data"]
    if not isinstance(data, list) or not data:
        raise SpecError(f"{path}: [[data]]: give one [[data]] table per test file")
    tests = []
    for i, d in enumerate(data):
        where = f"[[data]] #{i + 1}"
        if not isinstance(d, dict):
            raise SpecError(f"{path}: {where}: must be a table")
        _unknown(path, f"data #{i + 1}", d, _DATA_KEYS)
        if "file" not in d:
            raise SpecError(f"{path}: {where}: key file is required (the CSV, relative to the "
                            f"spec)")
        opts = {k: d[k] for k in ("label", "test", "columns", "extension", "R") if k in d}
        if "p0" in d:
            p0 = d["p0"]
            if isinstance(p0, str):
                p0 = parse_quantity(p0, f"{path}: {where} p0")[0]
            opts["p0"] = float(p0)
        tests.append(read_lab_test(path.parent / d["file"], **opts))
    return {"path": path, "description": doc.get("description", path.stem), "material": mat,
            "tests": tests, "free": free, "fit": kw, "driver": _driver(path, doc)}


def load_sweep_spec(path) -> dict:
    """Parse a sweep spec: material, test name and arguments, grid or points, batch."""
    from . import lab
    path = Path(path)
    doc = _load(path)
    _unknown(path, "top level", doc, {"description", "material", "test", "sweep", "driver"})
    for t in ("material", "test", "sweep"):
        if t not in doc:
            raise SpecError(f"{path}: a [{t}] table is required")
    mat = _material(path, doc["material"])
    t = dict(doc["test"])
    name = t.pop("name", None)
    tests = [n for n in lab.__all__ if n != "run_steps"]
    if name not in tests:
        raise SpecError(f"{path}: [test] name: one of {', '.join(tests)}, got {name!r}")
    sw = dict(doc["sweep"])
    batch = sw.pop("batch", None)
    points = sw.pop("points", None)
    if points is not None and sw:
        raise SpecError(f"{path}: [sweep]: give either points = [...] or parameter = [values], "
                        f"not both")
    for k, v in sw.items():
        if not isinstance(v, list) or not v:
            raise SpecError(f"{path}: [sweep] {k}: a list of values, got {v!r}")
    from .sweep import _check_arguments
    try:
        _check_arguments(name, t)
    except ValueError as err:
        raise SpecError(f"{path}: [test] {err}") from None
    t.update(_driver(path, doc))
    return {"path": path, "description": doc.get("description", path.stem), "material": mat,
            "test": name, "kwargs": t, "params": sw or None, "points": points, "batch": batch}


def _executor(args):
    if getattr(args, "scheduler", None):
        return args.scheduler
    if getattr(args, "workers", None) is not None:
        return "serial" if args.workers == 1 else args.workers
    return None


def _fail(err) -> int:
    if isinstance(err, OSError) and not isinstance(err, LabDataError) and err.filename:
        err = f"{err.filename}: {err.strerror or err}"
    print(f"hmicro: error: {err}", file=sys.stderr)
    return 2


def cmd_fit(args) -> int:
    try:
        spec = load_fit_spec(args.spec)
        res = fit(spec["material"], spec["tests"], spec["free"], executor=_executor(args),
                  progress=True if args.progress else None, **spec["fit"], **spec["driver"])
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "material.toml").write_text(res.to_toml())
        (out / "report.md").write_text(res.report())
        try:
            res.plot(out / "fit.png")
            figure = "fit.png"
        except ImportError:
            figure = "no figure (matplotlib is not installed: pip install 'hmicro[plot]')"
        for t, r in zip(res.tests, res.results):
            r.to_csv(out / f"{t.label}.csv")
    except (SpecError, FitError, LabDataError, KernelError, DriverError, OSError) as err:
        if getattr(args, "debug", False):
            raise
        if isinstance(err, FitError):
            return _fail(f"{args.spec}: [fit]: {err}")
        return _fail(err)
    print(res.report())
    print(f"wrote {out / 'material.toml'}, report.md, {figure} and a CSV per test in {out}")
    return 0


def cmd_sweep(args) -> int:
    try:
        spec = load_sweep_spec(args.spec)
        table = sweep(spec["material"], spec["test"], params=spec["params"],
                      points=spec["points"], executor=_executor(args),
                      progress=True if args.progress else None, batch=spec["batch"],
                      **spec["kwargs"])
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(out / "sweep.csv")
        (out / "sweep.md").write_text(table.to_markdown())
    except (SpecError, KernelError, DriverError, OSError, ValueError) as err:
        if getattr(args, "debug", False):
            raise
        return _fail(err)
    print(table.to_markdown(max_rows=50))
    print(f"{len(table)} runs of {spec['test']} in {table.wall_time:.2f} s on {table.executor}; "
          f"wrote {out / 'sweep.csv'} and {out / 'sweep.md'}")
    return 0


def add_commands(sub) -> None:
    """Register ``fit`` and ``sweep`` on the CLI's subparsers."""
    for name, func, helptext, default in (
            ("fit", cmd_fit, "fit a material to lab-data files (TOML spec)", "fit"),
            ("sweep", cmd_sweep, "run a lab test over a parameter grid (TOML spec)", "sweep")):
        p = sub.add_parser(name, help=helptext)
        example = "fit_drained" if name == "fit" else "sweep_biaxial"
        p.add_argument("spec", help=f"TOML file (see examples/{example}.toml)")
        p.add_argument("--out", default=default, help="output directory")
        p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on this Dask scheduler (the dask extra)")
        p.add_argument("--workers", type=int, default=None,
                       help="local worker processes (1: in this process; default: the CPUs)")
        p.add_argument("--progress", action="store_true", help="progress on stderr")
        p.add_argument("--debug", action="store_true", help="show tracebacks")
        p.set_defaults(func=func)
