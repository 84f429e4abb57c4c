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

import tomllib
from pathlib import Path

from .._errors import SpecError
from ..calibration import FitError, fit
from ..io.labdata import parse_quantity, read_lab_test
from ..lab.sweep import sweep
from ._common import _out_dir

__all__ = ["load_fit_spec", "load_sweep_spec", "add_commands", "cmd_fit", "cmd_sweep"]

#: The tables of a fit spec and of a sweep spec besides [material], [test] and [driver],
#: which are those of `hmicro run` (hmicro.spec.SCHEMA): {key: (kind, required, text)}
FIT_SCHEMA = {
    "": {"description": ("string", False, "a title for the fit"),
         "material": ("table", True, "the start (the material of hmicro run)"),
         "fit": ("table", True, "free parameters and options of hmicro.fit"),
         "driver": ("table", False, "driver options"),
         "data": ("steps", True, "[[data]] tables, one per lab-data file")},
    "fit": {"free": ("table", True, "free parameter = [lower, upper]"),
            "multistart": ("integer", False, "further Latin-hypercube starts (default 0)"),
            "seed": ("integer", False, "seed of the Latin hypercube (default 0)"),
            "weights": ("table", False, "quantity = weight (default 1)"),
            "quantities": ("string list", False, "quantities to fit, e.g. [\"q\"]"),
            "steps": ("integer", False, "increments of every simulation"),
            "diff_step": ("positive", False, "finite-difference step (default 1e-3)"),
            "max_nfev": ("integer", False, "most residual evaluations of the optimiser")},
    "data": {"file": ("string", True, "the CSV file, relative to the spec's folder"),
             "label": ("string", False, "name in the report (default: the file's stem)"),
             "test": ("string", False, "the test kind, when the file has no # test line"),
             "p0": ("p0", False, "initial pressure in Pa, or a string with a unit "
                                 "(\"100 kPa\"), when the file has no # p0 line"),
             "columns": ("table", False, "the file's headers -> vocabulary names [units]"),
             "extension": ("boolean", False, "an extension test"),
             "R": ("number", False, "deps_2 = R deps_1 of a proportional path")},
}
SWEEP_SCHEMA = {
    "": {"description": ("string", False, "a title for the sweep"),
         "material": ("table", True, "the base material (the material of hmicro run)"),
         "test": ("table", True, "the lab test and its arguments (as for hmicro run)"),
         "sweep": ("table", True, "parameter = [values] (a grid), or points = [{...}]"),
         "driver": ("table", False, "driver options")},
}


def _load(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as err:
        raise SpecError(path, "", "", f"cannot read the spec ({err.strerror or err})") from None
    except tomllib.TOMLDecodeError as err:
        raise SpecError(path, "", "", f"not valid TOML: {err}") from None


def _check(path, table, tab, schema, label=None) -> dict:
    """hmicro.spec's table check, with this module's own kinds handled here."""
    from ..io.spec import _table
    own = {k: v for k, v in schema.items() if v[0] in ("string list", "p0")}
    # own kinds are checked below; in the schema given to _table they only name the key
    plain = {k: (("string", False, v[2]) if k in own else v) for k, v in schema.items()}
    if not isinstance(tab, dict):
        raise SpecError(path, label or table, "", "must be a table")
    unknown = {k: v for k, v in tab.items() if k not in schema}
    out = _table(path, table, {**{k: v for k, v in tab.items() if k not in own}, **unknown},
                 plain, label)
    for k, (kind, _, text) in own.items():
        if k not in tab:
            continue
        v = tab[k]
        if kind == "string list" and not (isinstance(v, list)
                                          and all(isinstance(x, str) for x in v)):
            raise SpecError(path, label or table, k, f"{v!r} is not a list of strings", text)
        if kind == "p0":
            if isinstance(v, str):
                v = parse_quantity(v, f"{path}: [{label or table}] p0")[0]
            elif isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise SpecError(path, label or table, k, f"{v!r} is not a pressure", text)
        out[k] = v
    return out


def _unknown_top(path, doc, schema):
    from ..io.spec import _table
    if "data" in schema and "data" in doc and not (
            isinstance(doc["data"], list) and all(isinstance(d, dict) for d in doc["data"])):
        raise SpecError(path, "", "data", "write the test files as [[data]] tables",
                        'one per file: [[data]] then file = "db100.csv"')
    _table(path, "", doc, schema)


def load_fit_spec(path) -> dict:
    """Parse and check a fit spec: material, tests (LabTest), fit keyword arguments."""
    from ..io.spec import SCHEMA, _material
    path = Path(path)
    doc = _load(path)
    _unknown_top(path, doc, FIT_SCHEMA[""])
    mat = _material(path, doc["material"])
    f = _check(path, "fit", doc["fit"], FIT_SCHEMA["fit"])
    free = {}
    for k, v in f["free"].items():
        if (not isinstance(v, list) or len(v) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise SpecError(path, "fit", f"free.{k}", f"{v!r} is not [lower, upper]",
                            "two numbers, e.g. kn = [1e5, 1e8]")
        free[k] = (float(v[0]), float(v[1]))
    kw = {k: f[k] for k in ("multistart", "seed", "steps", "diff_step", "max_nfev",
                            "quantities") if k in f}
    if "weights" in f:
        for k, v in f["weights"].items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise SpecError(path, "fit", f"weights.{k}", f"{v!r} is not a number")
        kw["weights"] = {k: float(v) for k, v in f["weights"].items()}
    tests = []
    for i, d in enumerate(doc["data"]):
        d = _check(path, "data", d, FIT_SCHEMA["data"], label=f"[[data]] #{i + 1}")
        opts = {k: d[k] for k in ("label", "test", "columns", "extension", "R", "p0") if k in d}
        tests.append(read_lab_test(path.parent / d.pop("file"), **opts))
    driver = _check(path, "driver", doc.get("driver", {}), SCHEMA["driver"])
    driver.pop("progress", None)             # the fit's own status line (--progress)
    return {"path": path, "description": doc.get("description", path.stem), "material": mat,
            "tests": tests, "free": free, "fit": kw, "driver": driver}


def load_sweep_spec(path) -> dict:
    """Parse and check a sweep spec: material, test name and arguments, grid or points,
    batch."""
    from ..io.spec import SCHEMA, _TESTS, _material, _near, _test_schema
    path = Path(path)
    doc = _load(path)
    _unknown_top(path, doc, SWEEP_SCHEMA[""])
    mat = _material(path, doc["material"])
    t = doc["test"]
    if not isinstance(t, dict):
        raise SpecError(path, "test", "", "must be a table")
    name = t.get("name")
    if name not in _TESTS:
        near = _near(str(name), _TESTS)
        raise SpecError(path, "test", "name", f"unknown test {name!r}",
                        (f"did you mean {near!r}? " if near else "")
                        + f"one of {', '.join(sorted(_TESTS))}")
    args = _check(path, "test", t, _test_schema(name))
    args.pop("name")
    sw = dict(doc["sweep"])
    batch = sw.pop("batch", None)
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int)
                              or batch < 1):
        raise SpecError(path, "sweep", "batch", f"{batch!r} is not a whole number >= 1")
    points = sw.pop("points", None)
    if points is not None and sw:
        raise SpecError(path, "sweep", "", "give either points = [...] or parameter = "
                        "[values], not both")
    if points is not None and not (isinstance(points, list)
                                   and all(isinstance(p, dict) for p in points)):
        raise SpecError(path, "sweep", "points", "must be a list of tables",
                        "e.g. points = [{ phi_g = 20.0 }, { phi_g = 25.0, alpha0 = 50.0 }]")
    for k, v in sw.items():
        if not isinstance(v, list) or not v:
            raise SpecError(path, "sweep", k, f"{v!r} is not a list of values",
                            "e.g. phi_g = [15.0, 20.0, 25.0]")
    driver = _check(path, "driver", doc.get("driver", {}), SCHEMA["driver"])
    driver.pop("progress", None)             # the sweep's own progress bar (--progress)
    args.update(driver)
    return {"path": path, "description": doc.get("description", path.stem), "material": mat,
            "test": name, "kwargs": args, "params": sw or None, "points": points,
            "batch": batch}


def _executor(args):
    if getattr(args, "scheduler", None):
        return args.scheduler
    if getattr(args, "workers", None) is not None:
        return "serial" if args.workers == 1 else args.workers
    return None


def cmd_fit(args) -> int:
    spec = load_fit_spec(args.spec)
    out = _out_dir(args.out)
    try:
        res = fit(spec["material"], spec["tests"], spec["free"], executor=_executor(args),
                  progress=True if args.progress else None, **spec["fit"], **spec["driver"])
    except FitError as err:
        raise SpecError(spec["path"], "fit", "", str(err)) from err
    (out / "material.toml").write_text(res.to_toml())
    (out / "report.md").write_text(res.report())
    try:
        res.plot(out / "fit.png")
        figure = "fit.png"
    except ImportError:
        figure = "no figure (matplotlib is not installed: pip install 'hmicro[plot]')"
    for t, r in zip(res.tests, res.results):
        r.to_csv(out / f"{t.label}.csv")
    print(res.report())
    print(f"wrote {out / 'material.toml'}, report.md, {figure} and a CSV per test in {out}")
    return 0


def cmd_sweep(args) -> int:
    spec = load_sweep_spec(args.spec)
    out = _out_dir(args.out)
    table = sweep(spec["material"], spec["test"], params=spec["params"],
                  points=spec["points"], executor=_executor(args),
                  progress=True if args.progress else None, batch=spec["batch"],
                  **spec["kwargs"])
    table.to_csv(out / "sweep.csv")
    (out / "sweep.md").write_text(table.to_markdown())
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
        p.set_defaults(func=func)
