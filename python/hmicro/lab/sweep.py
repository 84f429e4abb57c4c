"""Parameter sweeps: one :mod:`hmicro.lab` test over a grid (or a list) of parameter values,
summarised in one table of what users read from a test (``hmicro.sweep``).

Columns of the table, soil convention (compression and contraction positive), SI units:

* the swept parameters;
* ``q_peak`` (Pa) and ``axial_strain_peak`` (-): the largest deviator (the most negative in
  extension) and its axial strain;
* ``phi_peak``, ``phi_end`` (deg): mobilised friction, sin phi = |s_a - s_l| / (s_a + s_l)
  with s_a the axial and s_l the lateral stress (sigma2 for a 2D material, sigma3 for a 3D
  one), at the peak and at the end;
* ``max_contraction`` (-): the largest volumetric strain (contraction positive);
* ``psi_peak``, ``psi_max`` (deg): dilatancy angle sin psi = -de_v / (2 de_a - de_v) from
  the axial and volumetric strain increments (plane strain: -(de_1 + de_2)/(de_1 - de_2);
  axisymmetric: zero at constant volume), at the peak (central difference over the records
  around it, the increment leading to it at a reversal) and its largest value along the
  path; NaN without distortion or where the axial direction is not the major principal one
  (isotropic paths);
* ``void_ratio_end`` (-): for a 2D material (NaN for the 3D one, which has no void ratio);
* ``q_end``, ``p_end`` (Pa);
* for ``proportional_strain``: ``limit_state`` (1 when the conjugate stress sigma1 + R sigma2
  peaks before the end of the path, :func:`hmicro.stability.limit_state`), and where:
  ``limit_axial_strain``, ``limit_q``;
* ``error``: empty, or the message of a point that could not run (the kernel's own).

Every run goes through one executor (:mod:`hmicro.executors`), in batches; the table is the
same, bit for bit, serially, on local processes or on Dask.
"""
from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import os
from typing import Any, Sequence

import numpy as np

from .._errors import KernelError
from ..analysis import stability
from ..driver import Driver, DriverError
from ..driver.results import _comment_value
from ..materials.base import Material
from . import standard as lab
from .executors import get_executor

__all__ = ["sweep", "SweepTable", "summarise", "SUMMARY_COLUMNS"]

_TESTS = [n for n in lab.__all__ if n != "run_steps"]
SUMMARY_COLUMNS = ("q_peak", "axial_strain_peak", "phi_peak", "phi_end", "max_contraction",
                   "psi_peak", "psi_max", "void_ratio_end", "q_end", "p_end")
_LIMIT_COLUMNS = ("limit_state", "limit_axial_strain", "limit_q")


def _phi(sa, sl):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.degrees(np.arcsin(np.clip(np.abs(sa - sl)/(sa + sl), 0.0, 1.0)))


def _psi(dea, del_, dev):
    """Dilatancy angle (deg) of strain increments, axial dea, lateral del_ and volumetric
    dev (compression and contraction positive): sin psi = -dev / (2 dea - dev); NaN without
    distortion (dea = del_) or where |sin psi| > 1 (the axial direction is then not the
    major principal one, as on an isotropic path)."""
    dea = np.asarray(dea, dtype=float)
    dev = np.asarray(dev, dtype=float)
    dist = np.abs(dea - np.asarray(del_, dtype=float))
    den = 2.0*dea - dev
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where((dist > 1e-9*np.abs(dev)) & (den != 0), -dev/den, np.nan)
        s = np.where(np.abs(s) <= 1.0 + 1e-12, np.clip(s, -1.0, 1.0), np.nan)
    return np.degrees(np.arcsin(s))


def summarise(result, test: str, R: float | None = None) -> dict:
    """The summary columns (module docstring) of one Result."""
    three_d = result.ntens == 6
    sa = np.asarray(result["sigma1"])
    sl = np.asarray(result["sigma3" if three_d else "sigma2"])
    q = np.asarray(result["q"])
    ea = np.asarray(result["axial_strain"])
    el = np.asarray(result["lateral_strain"])
    ev = np.asarray(result["volumetric_strain"])
    ext = bool((result.meta.get("test") or {}).get("extension"))
    i = int(np.argmin(q)) if ext else int(np.argmax(q))
    a, b = max(i - 1, 0), min(i + 1, len(q) - 1)
    if (ea[i] - ea[a])*(ea[b] - ea[i]) <= 0:       # a reversal at the peak: the increment
        b = i                                       # that leads to it
    psi_path = (_psi(np.diff(ea), np.diff(el), np.diff(ev)) if len(ea) > 1
                else np.array([np.nan]))
    out = {
        "q_peak": float(q[i]),
        "axial_strain_peak": float(ea[i]),
        "phi_peak": float(_phi(sa[i], sl[i])),
        "phi_end": float(_phi(sa[-1], sl[-1])),
        "max_contraction": float(np.max(ev)),
        "psi_peak": (float(_psi(ea[b] - ea[a], el[b] - el[a], ev[b] - ev[a])) if b > a
                     else math.nan),
        "psi_max": float(np.nanmax(psi_path)) if np.any(np.isfinite(psi_path)) else math.nan,
        "void_ratio_end": float(result["void_ratio"][-1]) if "void_ratio" in result
        else math.nan,
        "q_end": float(q[-1]),
        "p_end": float(result["p"][-1]),
    }
    if test == "proportional_strain":
        k = stability.limit_state(result, R)
        out["limit_state"] = 0 if k is None else 1
        out["limit_axial_strain"] = math.nan if k is None else float(ea[k])
        out["limit_q"] = math.nan if k is None else float(q[k])
    return out


def _columns(test: str) -> tuple:
    return SUMMARY_COLUMNS + (_LIMIT_COLUMNS if test == "proportional_strain" else ())


def _sweep_run(task) -> dict:
    """Worker: one point -> its summary (or NaNs and the error message)."""
    material, point, test, kwargs = task
    try:
        mat = dataclasses.replace(material, **point)
        res = getattr(lab, test)(mat, **kwargs)
        out = summarise(res, test, kwargs.get("R", -1.0))
        out["error"] = ""
    except (KernelError, DriverError, ValueError, TypeError) as err:
        out = {c: math.nan for c in _columns(test)}
        if test == "proportional_strain":
            out["limit_state"] = -1
        out["error"] = f"{type(err).__name__}: {err}"
    return out


class SweepTable:
    """The table of a sweep: one row per point; columns by name (``table["q_peak"]``).

    Attributes
    ----------
    params : list of str, the swept parameters (the first columns).
    columns : dict of str to ndarray (``error``: list of str).
    test : str, the lab test; ``kwargs`` its arguments; ``executor`` where it ran.
    """

    def __init__(self, params: list[str], columns: dict[str, np.ndarray], test: str,
                 kwargs: dict, material: Material, executor: str = "", wall_time: float = 0.0):
        self.params = list(params)
        self.columns = columns
        self.test = test
        self.kwargs = dict(kwargs)
        self.material = material
        self.executor = executor
        self.wall_time = wall_time

    def __len__(self) -> int:
        return len(self.columns["error"])

    def __getitem__(self, name):
        return self.columns[name]

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def rows(self) -> list[dict]:
        return [{k: self.columns[k][i] for k in self.columns} for i in range(len(self))]

    def to_pandas(self) -> "pandas.DataFrame":  # noqa: F821 (pandas is optional)
        """A pandas DataFrame of the table (pandas must be installed)."""
        import pandas as pd
        return pd.DataFrame({k: list(v) for k, v in self.columns.items()})

    def to_csv(self, path: str | os.PathLike) -> None:
        """CSV: the header row, ``# key = value`` comment lines (no commas), the rows."""
        names = list(self.columns)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            fh.write(f"# hmicro sweep of {self.test} over {' and '.join(self.params)}\n")
            fh.write(f"# material = {_comment_value(repr(self.material))}\n")
            for k, v in self.kwargs.items():
                fh.write(f"# {k} = {_comment_value(v)}\n")
            fh.write("# units = SI (Pa; strains as fractions); angles in degrees; "
                     "compression positive\n")
            for i in range(len(self)):
                w.writerow([_fmt(self.columns[k][i]) for k in names])

    def to_markdown(self, max_rows: int | None = None) -> str:
        """The table in markdown, stresses in kPa and strains in %."""
        names = [c for c in self.columns if c != "error"]
        show = {"q_peak": ("q peak (kPa)", 1e-3), "axial_strain_peak": ("eps_a at peak (%)", 100),
                "phi_peak": ("phi peak (deg)", 1), "phi_end": ("phi end (deg)", 1),
                "max_contraction": ("max contraction (%)", 100),
                "psi_peak": ("psi at peak (deg)", 1), "psi_max": ("psi max (deg)", 1),
                "void_ratio_end": ("e end", 1), "q_end": ("q end (kPa)", 1e-3),
                "p_end": ("p end (kPa)", 1e-3), "limit_state": ("limit state", 1),
                "limit_axial_strain": ("eps_a at limit (%)", 100),
                "limit_q": ("q at limit (kPa)", 1e-3)}
        head = [show.get(c, (c, 1))[0] for c in names] + ["error"]
        L = ["| " + " | ".join(head) + " |", "|" + "---|"*len(head)]
        n = len(self) if max_rows is None else min(len(self), max_rows)
        for i in range(n):
            cells = [f"{show.get(c, (c, 1))[1]*self.columns[c][i]:.4g}" for c in names]
            cells.append(self.columns["error"][i][:80])
            L.append("| " + " | ".join(cells) + " |")
        if n < len(self):
            L.append(f"| ... {len(self) - n} more rows |" + " |"*(len(head) - 1))
        return "\n".join(L) + "\n"

    def __repr__(self) -> str:
        return f"SweepTable({self.test}, {len(self)} points over {self.params})"


def _fmt(v) -> str:
    if isinstance(v, str):
        return v.replace(",", ";")
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def _check_arguments(test: str, kwargs: dict) -> None:
    """Unknown keyword arguments of the lab function (or the driver) are refused before any
    run, naming the nearest valid one."""
    import difflib
    import inspect
    known = set(inspect.signature(getattr(lab, test)).parameters) - {"material", "options"}
    known |= set(inspect.signature(Driver.__init__).parameters) - {"self", "material",
                                                                   "p0", "stress"}
    for k in kwargs:
        if k not in known:
            near = difflib.get_close_matches(k, sorted(known), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ValueError(f"{test}: unknown argument {k!r}{hint}; arguments: "
                             f"{', '.join(sorted(known))}")


def sweep(material: Material, test: str, params: dict | None = None,
          points: Sequence[dict] | None = None,
          executor: Any = None, progress: bool | None = None, batch: int | None = None,
          **test_kwargs) -> SweepTable:
    """Run ``test`` (a :mod:`hmicro.lab` function name) for every point and summarise.

    Parameters
    ----------
    material : HModel or MicroDirectional
        The base material; a point changes some of its parameters (by name).
    test : str
        ``"drained_biaxial"``, ``"proportional_strain"``, ... (any :mod:`hmicro.lab` test).
    params : dict, optional
        Parameter -> list of values: the grid of all combinations (the last parameter varies
        fastest).
    points : sequence of dict, optional
        The points themselves, instead of a grid.
    executor : optional
        Where the runs go (:mod:`hmicro.executors`; default local processes).
    progress : bool, optional
        Progress bar on standard error (default: when it is a terminal).
    batch : int, optional
        Runs per task (default: the points over four tasks per worker).
    **test_kwargs
        Arguments of the lab function (``p0``, ``axial_strain``, ``steps``, ``R``, driver
        options).

    Returns
    -------
    SweepTable
    """
    import time
    if test not in _TESTS:
        raise ValueError(f"unknown test {test!r}; one of {', '.join(_TESTS)}")
    _check_arguments(test, test_kwargs)
    if (params is None) == (points is None):
        raise ValueError("give either params={name: [values]} (a grid) or points=[{...}]")
    fields = {f.name for f in dataclasses.fields(material) if f.init}
    if params is not None:
        names = list(params)
        for n in names:
            if n not in fields:
                raise ValueError(f"params: {n!r} is not a parameter of "
                                 f"{type(material).__name__} ({', '.join(sorted(fields))})")
        pts = [dict(zip(names, vals)) for vals in itertools.product(*(params[n] for n in names))]
    else:
        pts = [dict(p) for p in points]
        names = list(dict.fromkeys(k for p in pts for k in p))
        for n in names:
            if n not in fields:
                raise ValueError(f"points: {n!r} is not a parameter of "
                                 f"{type(material).__name__} ({', '.join(sorted(fields))})")
    if not pts:
        raise ValueError("no points to run")
    t0 = time.perf_counter()
    ex, owned = get_executor(executor)
    try:
        outs = ex.map(_sweep_run, [(material, p, test, test_kwargs) for p in pts], batch=batch,
                      progress=progress, label=f"sweep {test}")
    finally:
        if owned:
            ex.close()
    cols: dict = {}
    for n in names:
        cols[n] = np.array([float(p.get(n, getattr(material, n))) for p in pts])
    for c in _columns(test):
        vals = [o[c] for o in outs]
        cols[c] = np.array(vals, dtype=np.int64 if c == "limit_state" else float)
    cols["error"] = [o["error"] for o in outs]
    return SweepTable(names, cols, test, test_kwargs, material, ex.name,
                      time.perf_counter() - t0)
