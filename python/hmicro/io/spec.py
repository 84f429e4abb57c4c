"""Test specifications in TOML (``hmicro run spec.toml``), kept next to the data they are
compared with.

A spec has a ``[material]`` table: ``model = "hmodel"`` (the default) or ``"microdirectional"``,
and ``preset = "paper_table2"`` (H-model) or ``"paper_table1"`` (microdirectional model) and/or
the class's parameters,
an ``[initial]`` table (``p0``), an optional ``[driver]`` table (``tol``, ``max_iter``,
``max_cutbacks``, ``progress``), and either one ``[test]`` table naming a test of
:mod:`hmicro.lab` with its arguments, or a list of ``[[step]]`` tables (the fields of
:class:`~hmicro.driver.Step`). ``[output]`` names files (``csv``, ``npz``, ``png``) relative to
the spec's directory. Units: those of the material (SI for the preset); compression positive.
See ``examples/drained_biaxial.toml``.

Every table is checked against one schema (:data:`SCHEMA` and the material and test tables
built from :class:`~hmicro.HModel`, :class:`~hmicro.MicroDirectional` and the functions of
:mod:`hmicro.lab`): types, required keys, unknown keys (with the nearest valid key for a
typo) and ranges. A mismatch raises :class:`~hmicro.SpecError`, whose message reads
``FILE: [table] key: what is wrong; what is allowed``; errors of the kernel, the driver and
the output files while running a spec are raised as SpecError too, naming the table.
"""
from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
import numbers
import os
import re
import tomllib
from pathlib import Path

from .. import _options as _opt
from .. import lab
from .._errors import KernelError, OptionError, SpecError
from ..driver import DriverError, Step
from ..materials import HModel, MicroDirectional

__all__ = ["load_spec", "run_spec", "SCHEMA"]

_TESTS = {name: getattr(lab, name) for name in lab.__all__ if name != "run_steps"}
_MODELS = {"hmodel": (HModel, "paper_table2"), "microdirectional": (MicroDirectional, "paper_table1")}

#: value kinds of the schema and how they are described in messages
_KINDS = {
    "number": "a number",
    "positive": "a number > 0",
    "integer": "a whole number",
    "boolean": "true or false (a TOML boolean, without quotes)",
    "string": "a string in quotes",
    "numbers": "a list of numbers, e.g. [0.01, 200e3, 0.0]",
    "constraints": "a list of [coefficients, value] pairs, e.g. [[[1, 1, 0], 0.0]]",
    "fabric": 'a list of axial strains, e.g. [0.0, 0.02], or "all"',
    "table": "a table",
}

#: The tables of a spec: {table: {key: (kind, required, description)}}. [material] and [test]
#: depend on the model and the test name; their keys come from the classes and lab functions.
SCHEMA: dict[str, dict[str, tuple[str, bool, str]]] = {
    "": {
        "description": ("string", False, "a title for the run"),
        "material": ("table", True, "the material"),
        "initial": ("table", False, "the initial state"),
        "driver": ("table", False, "driver options"),
        "test": ("table", False, "a test of hmicro.lab (or [[step]] tables)"),
        "step": ("steps", False, "[[step]] tables (or one [test] table)"),
        "output": ("table", False, "output files"),
        "fabric_at": ("fabric", False, "axial strains at which the fabric is kept"),
    },
    "initial": {
        "p0": ("positive", False, "initial isotropic pressure (stress, compression positive)"),
    },
    "driver": {
        "tol": ("number", False, "Newton tolerance, relative to the stress scale, in (0, 1)"),
        "max_iter": ("integer", False, f"Newton iterations per increment, 1 to {_opt.MAX_ITER}"),
        "max_cutbacks": ("integer", False,
                         f"halvings of a failed increment, 0 to {_opt.MAX_CUTBACKS}"),
        "progress": ("boolean", False, "progress bar on standard error"),
    },
    "output": {
        "csv": ("string", False, "CSV file, relative to the spec's folder"),
        "npz": ("string", False, "NPZ file, relative to the spec's folder"),
        "png": ("string", False, "figure (PNG), relative to the spec's folder"),
    },
    "step": {
        "control": ("string", True, "one letter E/S/F per component (3 in 2D, 6 in 3D)"),
        "target": ("numbers", False, "end values, one per component"),
        "increments": ("integer", False, f"increments, 1 to {_opt.MAX_INCREMENTS:,}"),
        "isochoric": ("boolean", False, "deps_11 + deps_22 (+ deps_33) = 0"),
        "proportional": ("number", False, "R of deps_22 = R deps_11"),
        "constraints": ("constraints", False, "further linear constraints"),
        "relative": ("boolean", False, "targets are changes from the start of the step"),
        "name": ("string", False, "label of the step"),
    },
}


def _material_schema(model: str) -> dict[str, tuple[str, bool, str]]:
    """[material] keys of a model: model, preset and the class's fields (units and ranges from
    the kernel's PROPS table)."""
    cls, preset = _MODELS[model]
    rows = {name.lower(): (unit, desc) for name, unit, desc in cls.prop_table()}
    out = {"model": ("string", False, f"one of {', '.join(map(repr, _MODELS))}"),
           "preset": ("string", False, f"{preset!r}")}
    for f in dataclasses.fields(cls):
        if f.name.startswith("_"):
            continue
        unit, desc = rows.get(f.name, ("", ""))
        kind = "integer" if f.type in ("int", int) else "number"
        required = f.default is dataclasses.MISSING
        text = f"{desc} [{unit}]" if unit and unit != "-" else desc
        out[f.name] = (kind, required, text)
    return out


def _test_schema(name: str) -> dict[str, tuple[str, bool, str]]:
    """[test] keys of a lab test: name and the function's parameters (types from the
    annotations and defaults)."""
    out = {"name": ("string", True, f"one of {', '.join(sorted(_TESTS))}")}
    for pname, par in inspect.signature(_TESTS[name]).parameters.items():
        if pname == "material" or par.kind is inspect.Parameter.VAR_KEYWORD:
            continue
        ann = str(par.annotation) if par.annotation is not inspect.Parameter.empty else ""
        if pname == "p0":
            kind = "positive"
        elif pname == "fabric_at":
            kind = "fabric"
        elif ann.startswith("bool") or isinstance(par.default, bool):
            kind = "boolean"
        elif ann.startswith("int") or (isinstance(par.default, int) and not ann):
            kind = "integer"
        else:
            kind = "number"
        text = f"default {par.default!r}"
        if kind == "integer":
            text = f"from 1 to {_opt.MAX_INCREMENTS:,}; {text}"
        out[pname] = (kind, False, text)
    return out


# ------------------------------------------------------------------ checking --
def _typename(v) -> str:
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    return type(v).__name__


def _value(path, table, key, kind, v, text=""):
    """Check one value against its kind; the value as Python wants it."""
    allowed = _KINDS.get(kind, kind) + (f" ({text})" if text else "")

    def bad(problem):
        raise SpecError(path, table, key, problem, allowed)

    if kind in ("number", "positive", "integer"):
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            hint = ""
            if isinstance(v, str):
                try:
                    float(v)
                    hint = f" (write {key} = {v} without quotes)"
                except ValueError:
                    pass
            bad(f"{v!r} is {_typename(v)}, not a number{hint}")
        if not math.isfinite(v):
            bad(f"{v!r} is not finite")
        if kind == "positive" and not v > 0:
            bad(f"{v!r} is not > 0")
        if kind == "integer":
            if v != math.floor(v):
                bad(f"{v!r} is not a whole number")
            return int(v)
        return v
    if kind == "boolean":
        if not isinstance(v, bool):
            bad(f"{v!r} is {_typename(v)}, not a boolean")
        return v
    if kind == "string":
        if not isinstance(v, str):
            bad(f"{v!r} is {_typename(v)}, not a string")
        return v
    if kind == "numbers":
        if not isinstance(v, list) or not all(isinstance(x, numbers.Real)
                                              and not isinstance(x, bool) for x in v):
            bad(f"{v!r} is not a list of numbers")
        return v
    if kind == "fabric":
        if v == "all":
            return v
        if not isinstance(v, list) or not all(isinstance(x, numbers.Real)
                                              and not isinstance(x, bool) for x in v):
            bad(f"{v!r} is not a list of numbers or \"all\"")
        return v
    if kind == "constraints":
        ok = isinstance(v, list) and all(
            isinstance(c, list) and len(c) == 2 and isinstance(c[0], list)
            and all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in c[0])
            and isinstance(c[1], numbers.Real) and not isinstance(c[1], bool) for c in v)
        if not ok:
            bad(f"{v!r} is not a list of [coefficients, value] pairs")
        return [(tuple(c[0]), c[1]) for c in v]
    if kind == "table":
        if not isinstance(v, dict):
            bad(f"is {_typename(v)}; write it as a table [{key}]")
        return v
    if kind == "steps":
        if not isinstance(v, list) or not all(isinstance(s, dict) for s in v):
            bad("write the steps as [[step]] tables")
        return v
    raise AssertionError(kind)


def _near(key, keys) -> str:
    m = difflib.get_close_matches(key, list(keys), n=1, cutoff=0.5)
    return m[0] if m else ""


def _table(path, table: str, tab: dict, schema: dict, label: str | None = None,
           required_note: str = "") -> dict:
    """Check a table against its schema: unknown keys (nearest valid one), types, required."""
    label = table if label is None else label
    for key in tab:
        if key not in schema:
            near = _near(key, schema)
            what = "unknown top-level table or key" if table == "" else "unknown key"
            if table == "" and not near:
                near = _near(key, [k for k in schema if schema[k][0] in ("table", "steps")])
            hint = f"did you mean {near}? " if near else ""
            extra = ""
            if table == "test" and key in SCHEMA["driver"]:
                extra = " (driver options go in the [driver] table)"
            raise SpecError(path, label, key, f"{what}{extra}",
                            f"{hint}allowed: {', '.join(schema)}")
    out = {}
    for key, (kind, required, text) in schema.items():
        if key in tab:
            out[key] = _value(path, label, key, kind, tab[key], text)
        elif required and kind == "table":
            raise SpecError(path, key, "", "missing", f"a spec needs a [{key}] table ({text})")
        elif required:
            raise SpecError(path, label, key, f"missing{required_note}",
                            f"give {key} = {_KINDS.get(kind, kind)}" + (f" ({text})"
                                                                          if text else ""))
    return out


_PROP_KEY = re.compile(r"PROPS\(\d+\) = (\w+)|(\w+) must lie in")


def _kernel_key(msg: str) -> str:
    m = _PROP_KEY.search(msg)
    return (m.group(1) or m.group(2)).lower() if m else ""


def _material(path, tab: dict):
    model = tab.get("model", "hmodel")
    if not isinstance(model, str) or model not in _MODELS:
        near = _near(str(model), _MODELS)
        raise SpecError(path, "material", "model", f"unknown material model {model!r}",
                        (f"did you mean {near!r}? " if near else "")
                        + f"known: {', '.join(map(repr, _MODELS))}")
    cls, known = _MODELS[model]
    schema = _material_schema(model)
    if "preset" in tab:
        schema = {k: (kind, False, t) for k, (kind, _, t) in schema.items()}
    args = _table(path, "material", tab, schema, required_note=" (no preset given: every "
                  f"constant of the {model!r} model is needed, or preset = {known!r})")
    args.pop("model", None)
    preset = args.pop("preset", None)
    if preset is not None and preset != known:
        raise SpecError(path, "material", "preset",
                        f"unknown preset {preset!r} for model {model!r}", f"known: {known!r}")
    try:
        if preset is None:
            return cls(**args)
        return getattr(cls, preset)(**args)
    except KernelError as exc:
        raise SpecError(path, "material", _kernel_key(str(exc)), str(exc)) from exc


def load_spec(path) -> dict:
    """Parse and check a spec; returns material, p0, driver options, test or steps, output.

    Raises
    ------
    SpecError
        For a TOML syntax error or a table that does not match the schema; the message names
        the file, the table and the key, and says what is allowed.
    OSError
        When the file cannot be read.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        try:
            doc = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise SpecError(path, "", "", f"TOML syntax error: {exc}",
                            "see examples/drained_biaxial.toml and https://toml.io") from exc
    top = _table(path, "", doc, SCHEMA[""])
    initial = _table(path, "initial", top.get("initial", {}), SCHEMA["initial"])
    driver = _table(path, "driver", top.get("driver", {}), SCHEMA["driver"])
    try:
        driver_checked = dict(driver)
        if "tol" in driver:
            _opt.real("tol", driver["tol"], 0.0, 1.0, hi_open=True)
        if "max_iter" in driver:
            _opt.whole("max_iter", driver["max_iter"], 1, _opt.MAX_ITER)
        if "max_cutbacks" in driver:
            _opt.whole("max_cutbacks", driver["max_cutbacks"], 0, _opt.MAX_CUTBACKS)
    except OptionError as exc:
        raise SpecError(path, "driver", exc.option, exc.problem, exc.allowed) from exc
    output = _table(path, "output", top.get("output", {}), SCHEMA["output"])
    spec = {
        "path": path,
        "description": top.get("description", path.stem),
        "material": _material(path, top["material"]),
        "p0": initial.get("p0"),
        "driver": driver_checked,
        "output": output,
        "fabric_at": top.get("fabric_at", ()),
    }
    if ("test" in top) == ("step" in top):
        raise SpecError(path, "", "", "give either one [test] table or [[step]] tables",
                        "a [test] table names a test of hmicro.lab; [[step]] tables list "
                        "driver steps")
    if "test" in top:
        t = top["test"]
        name = t.get("name")
        if name not in _TESTS:
            near = _near(str(name), _TESTS) if isinstance(name, str) else ""
            raise SpecError(path, "test", "name",
                            "missing" if name is None else f"unknown test {name!r}",
                            (f"did you mean {near!r}? " if near else "")
                            + f"one of {', '.join(sorted(_TESTS))}")
        args = _table(path, "test", t, _test_schema(name))
        args.pop("name")
        spec["test"] = (name, args)
    else:
        steps = []
        for k, s in enumerate(top["step"]):
            label = f"[[step]] {k + 1}" + (f" ({s['name']!r})" if isinstance(s.get("name"), str)
                                        and s["name"] else "")
            args = _table(path, label, s, SCHEMA["step"])
            try:
                steps.append(Step(**args))
            except OptionError as exc:
                raise SpecError(path, label, exc.option, exc.problem, exc.allowed) from exc
            except ValueError as exc:
                raise SpecError(path, label, "", str(exc)) from exc
        spec["steps"] = steps
    total = sum(s.increments for s in spec.get("steps", ()))
    if total > _opt.MAX_INCREMENTS:
        raise SpecError(path, "[[step]]", "increments", f"{total:,} increments in all",
                        f"at most {_opt.MAX_INCREMENTS:,} in one run")
    return spec


def _outputs(spec) -> dict[str, Path]:
    """The output files, their folders created and checked writable before the run."""
    base = spec["path"].parent
    files = {}
    for kind, name in spec["output"].items():
        p = base / name
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SpecError(spec["path"], "output", kind,
                            f"cannot create the folder {p.parent}: {exc.strerror}",
                            "give a path in a writable folder (relative to the spec's "
                            "folder)") from exc
        if not os.access(p.parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
            raise SpecError(spec["path"], "output", kind, f"cannot write {p}: permission "
                            "denied", "give a path in a writable folder (relative to the "
                            "spec's folder)")
        files[kind] = p
    return files


def run_spec(path, progress: bool | None = None):
    """Run a spec; returns (Result, spec). Writes the outputs it names.

    Raises
    ------
    SpecError
        For a spec that does not match the schema, and for errors while running it (the
        kernel's, the driver's, an output file that cannot be written): the message names the
        file and the table; ``__cause__`` is the original exception.
    """
    spec = load_spec(path)
    opts = dict(spec["driver"])
    if progress is not None:
        opts["progress"] = progress
    mat = spec["material"]
    files = _outputs(spec)
    where = "test" if "test" in spec else "step"
    try:
        if "test" in spec:
            name, args = spec["test"]
            args = dict(args)
            if spec["p0"] is not None:
                args.setdefault("p0", spec["p0"])
            if spec["fabric_at"]:
                args.setdefault("fabric_at", spec["fabric_at"])
            res = _TESTS[name](mat, **args, **opts)
        else:
            res = lab.run_steps(mat, spec["steps"], p0=spec["p0"], fabric_at=spec["fabric_at"],
                                test={"name": spec["description"]}, **opts)
    except OptionError as exc:
        if exc.option == "p0" and spec["p0"] is None and "p0" not in spec.get("test", ("", {}))[1]:
            raise SpecError(path, "initial", "p0", "missing (and the material's p0 is 0)",
                            "give the confining pressure, e.g. p0 = 200e3 (Pa)") from exc
        table = "driver" if exc.option in SCHEMA["driver"] else where
        raise SpecError(path, table, exc.option, exc.problem, exc.allowed) from exc
    except KernelError as exc:
        raise SpecError(path, "material", _kernel_key(str(exc)), str(exc)) from exc
    except DriverError as exc:
        raise SpecError(path, where, "", str(exc),
                        "see docs/driver.md (tolerance, cutbacks, smaller increments)") from exc
    except ValueError as exc:           # lab-test arguments (unload_reload range, ...)
        raise SpecError(path, where, "", str(exc)) from exc
    res.meta["spec"] = str(spec["path"])
    written = []
    try:
        for kind in ("csv", "npz"):
            if kind in files:
                res.save(files[kind])
                written.append(files[kind])
        if "png" in files:
            from ..analysis.plot import plot_result
            plot_result(res, files["png"], title=spec["description"])
            written.append(files["png"])
    except OSError as exc:
        raise SpecError(path, "output", "", f"cannot write {exc.filename}: {exc.strerror}",
                        "give a path in a writable folder") from exc
    spec["written"] = written
    return res, spec
