"""Calibration: fit a material's parameters to laboratory tests (``hmicro.fit``).

Each :class:`~hmicro.LabTest` is simulated with the :mod:`hmicro.lab` function of its kind
(the kernel does all the physics), from its p0, at the data's own values of the loading
variable (axial strain; p for an isotropic test). ``scipy.optimize.least_squares`` (bounded
trust-region reflective) minimises

    cost = 1/2 sum_t sum_k sum_i [ w_tk (model_tki - data_tki) / (s_tk sqrt(n_t)) ]^2

over the free parameters: t the tests, k the fitted quantities of a test, i its n_t data
points, s_tk = max_i abs(data_tki) the scale of the quantity in that test (so that q in kPa and a
strain in % weigh alike, and a test weighs the same whatever its number of points), and w_tk
a weight, 1 unless ``weights`` says otherwise. Stiffnesses (kn, kt; dens of the
microdirectional model) are fitted as log10, the others as they are.

Standard errors and correlations come from the finite-difference Jacobian J at the optimum:
cov = s^2 (J^T J)^-1 with s^2 = 2 cost / (m - p) (m residuals, p free parameters), in the
fitted coordinates (log10 for the stiffnesses); natural-unit standard errors by the delta
method. A direction that the data do not determine (a flat direction of J^T J, a correlation
above 0.95, a parameter at a bound) is named in :meth:`Fit.report`.

The forward runs (the residuals, the Jacobian columns, the starts of a multi-start) go
through :mod:`hmicro.executors`: the same results, bit for bit, in this process, on local
processes or on a Dask cluster.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .. import lab
from .._errors import KernelError, UnitWarning
from ..driver import DriverError, Result
from ..io.labdata import VOCABULARY, LabTest
from ..lab.executors import SerialExecutor, get_executor, progress_enabled
from ..materials import HModel, Material, MicroDirectional

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fit", "Fit", "FitError", "FREE_PARAMETERS", "simulate_test"]

#: Parameters that can be free, per model (the others are fixed by the user).
FREE_PARAMETERS = {
    HModel: ("kn", "kt", "phi_g", "alpha0"),
    MicroDirectional: ("kn", "kt", "phi_g", "theta_e", "dens", "lam"),
}
#: Fitted as log10 by default (positive scale parameters).
LOG_PARAMETERS = ("kn", "kt", "dens")
#: The quantities fitted by default, per test kind: from each group, the first in the data.
DEFAULT_QUANTITIES = {
    "drained_triaxial": (("q", "sigma1"), ("volumetric_strain", "lateral_strain")),
    "drained_biaxial": (("q", "sigma1"), ("volumetric_strain", "lateral_strain",
                                          "void_ratio")),
    "undrained_triaxial": (("q", "sigma1"), ("p", "pore_pressure", "sigma3")),
    "undrained_biaxial": (("q", "sigma1"), ("p", "pore_pressure", "sigma2")),
    "oedometer": (("sigma1", "q", "p"), ("sigma2", "sigma3"), ("void_ratio",)),
    "isotropic": (("volumetric_strain", "axial_strain", "void_ratio"),),
    "proportional_strain": (("q", "sigma1"), ("p", "sigma2")),
}
_KINDS_2D = {"drained_biaxial", "undrained_biaxial", "proportional_strain", "oedometer",
             "isotropic"}
_KINDS_3D = {"drained_triaxial", "undrained_triaxial", "oedometer", "isotropic"}
#: Normalised residual given to every point of a test whose run failed at a trial point.
_PENALTY = 10.0
#: Thresholds of the identifiability diagnostics.
CORRELATION_LIMIT = 0.95
FLAT_LIMIT = 1e-2


class FitError(ValueError):
    """A fit that cannot start or be evaluated (bounds, start, data); the message says what
    and where."""


# ------------------------------------------------------------------ forward runs --
@dataclass(frozen=True)
class _TestSpec:
    """What a worker needs to simulate one test at its data points (picklable)."""
    label: str
    kind: str
    p0: float
    lab_args: tuple
    control: str
    x: np.ndarray
    steps: int
    uniform: bool
    quantities: tuple
    options: tuple


def _lateral(kind: str) -> str:
    return "sigma3" if kind.endswith("triaxial") else "sigma2"


def _model_series(res: Result, name: str, spec: _TestSpec) -> np.ndarray:
    if name == "pore_pressure":
        # excess pore pressure of a test at constant total cell pressure p0 (definition)
        return spec.p0 - np.asarray(res[_lateral(spec.kind)])
    return np.asarray(res[name])


def _run_lab(material, spec: _TestSpec) -> Result:
    fn = getattr(lab, spec.kind)
    return fn(material, p0=spec.p0, steps=spec.steps, **dict(spec.lab_args),
              **dict(spec.options))


def _resample(res: Result, spec: _TestSpec) -> Result:
    """The Result at the data points: itself when the run's records are the data points,
    else every array interpolated linearly in the loading variable."""
    if spec.uniform:
        return res
    xm = np.asarray(res[spec.control])
    sign = -1.0 if (spec.control == "axial_strain" and xm[-1] < 0) else 1.0
    data = {}
    for k, v in res.data.items():
        v = np.asarray(v)
        if v.ndim == 1:
            data[k] = np.interp(sign*spec.x, sign*xm, v.astype(float))
        elif v.ndim == 2:
            data[k] = np.column_stack([np.interp(sign*spec.x, sign*xm, v[:, j])
                                       for j in range(v.shape[1])])
    meta = dict(res.meta, resampled="linear in " + spec.control)
    return Result(data, meta, material=res.material)


def simulate_test(material, test: LabTest, steps: int | None = None, **options) -> Result:
    """The Result of ``material`` in ``test`` at the test's data points (the
    :mod:`hmicro.lab` function of the test's kind; see the module docstring)."""
    spec = _make_spec(test, {}, None, steps, options, material)
    return _resample(_run_lab(material, spec), spec)


def _forward(task):
    """Worker: (material, spec) -> {quantity: model values at the data points} or a failure
    (class name, message)."""
    material, spec = task
    try:
        res = _run_lab(material, spec)
    except (KernelError, DriverError, ValueError, FloatingPointError) as err:
        return ("error", type(err).__name__, str(err))
    if not spec.uniform:
        res = _resample(res, spec)
    return {q: _model_series(res, q, spec) for q in spec.quantities}


# ---------------------------------------------------------------------- set-up --
def _is_uniform(x: np.ndarray, x0: float) -> bool:
    d = np.diff(x)
    if abs(x[0] - x0) > 1e-9*max(abs(x[-1] - x0), 1e-300):
        return False
    return bool(np.all(np.abs(d - d.mean()) <= 1e-6*abs(d.mean())))


def _modelled(material, kind: str) -> set:
    probe = {"axial_strain", "lateral_strain", "volumetric_strain", "sigma1", "sigma2",
             "sigma3", "p", "q"}
    if material.two_dimensional:
        probe.add("void_ratio")
    if kind.startswith("undrained"):
        probe.add("pore_pressure")
    return probe


def _make_spec(test: LabTest, weights, quantities, steps, options, material) -> _TestSpec:
    kind = test.test
    x = np.asarray(test[test.control], dtype=float)
    x0 = test.p0 if test.control == "p" else 0.0
    uniform = _is_uniform(x, x0)
    n = len(x)
    if steps is None:
        steps = n - 1 if uniform else int(min(5000, max(200, 2*n)))
    else:
        uniform = False
    if quantities is None:
        ok = _modelled(material, kind)
        quantities = []
        for group in DEFAULT_QUANTITIES[kind]:
            for q in group:
                if q in test.data and q in ok and np.max(np.abs(test[q])) > 0:
                    quantities.append(q)
                    break
    return _TestSpec(test.label, kind, float(test.p0), tuple(test.lab_arguments().items()),
                     test.control, x, int(steps), uniform, tuple(quantities),
                     tuple(sorted(options.items())))


@dataclass
class _Problem:
    material: Any
    names: tuple
    log: tuple
    lo: np.ndarray
    hi: np.ndarray
    specs: tuple
    data: tuple          # per test: tuple of arrays (per quantity)
    factor: tuple        # per test: tuple of w/(s sqrt(n))
    scales: tuple        # per test: tuple of s

    def material_at(self, x) -> Any:
        vals = {}
        for name, lg, v in zip(self.names, self.log, x):
            vals[name] = float(10.0**v) if lg else float(v)
        # trial points of the optimiser are not the user's input: no unit-slip warnings for
        # them (the start and the bounds are the user's, and were checked as given)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnitWarning)
            return dataclasses.replace(self.material, **vals)

    def residuals(self, outs) -> tuple[np.ndarray, list]:
        parts, failed = [], []
        for spec, d, f, out in zip(self.specs, self.data, self.factor, outs):
            if isinstance(out, tuple):
                failed.append((spec.label, out[1], out[2]))
                for dk in d:
                    parts.append(np.full(len(dk), _PENALTY/math.sqrt(len(dk))))
                continue
            for q, dk, fk in zip(spec.quantities, d, f):
                parts.append(fk*(out[q] - dk))
        return np.concatenate(parts), failed


class _Status:
    """One status line on standard error (forward runs, cost), when enabled."""

    def __init__(self, enabled: bool, label: str = "fit"):
        self.enabled = enabled
        self.label = label
        self._last = 0.0

    def show(self, runs: int, cost: float, force: bool = False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if force or now - self._last > 0.1:
            self._last = now
            sys.stderr.write(f"\r{self.label}: {runs} forward runs, cost {cost:.6g}   ")
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


class _Evaluator:
    """Residuals and finite-difference Jacobians of a problem, through an executor; counts
    the forward runs."""

    def __init__(self, problem: _Problem, executor, diff_step: float, status: _Status):
        self.p = problem
        self.ex = executor
        self.h = float(diff_step)
        self.runs = 0
        self.status = status
        self._cache = None
        self.failed_last: list = []

    def _outs(self, xs: list) -> list[list]:
        tasks = [(self.p.material_at(x), spec) for x in xs for spec in self.p.specs]
        flat = self.ex.map(_forward, tasks)
        self.runs += len(tasks)
        nt = len(self.p.specs)
        return [flat[i*nt:(i + 1)*nt] for i in range(len(xs))]

    def fun(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if self._cache is not None and np.array_equal(self._cache[0], x):
            return self._cache[1]
        r, failed = self.p.residuals(self._outs([x])[0])
        self.failed_last = failed
        self._cache = (x.copy(), r)
        self.status.show(self.runs, 0.5*float(r @ r))
        return r

    def steps(self, x) -> np.ndarray:
        """Finite-difference steps: diff_step in log10 units for the log-scaled parameters
        (a relative change of 0.23 % for 1e-3), diff_step * max(1, abs(x)) for the others."""
        return np.array([self.h if lg else self.h*max(1.0, abs(v))
                         for v, lg in zip(x, self.p.log)])

    def jac_central(self, x) -> np.ndarray:
        """Central differences (second order; for the statistics at the optimum), one-sided
        where a bound or a failed run is in the way."""
        x = np.asarray(x, dtype=float)
        r0 = self.fun(x)
        h = self.steps(x)
        xs = []
        for j in range(len(x)):
            for s in (1.0, -1.0):
                xj = x.copy()
                xj[j] = min(max(x[j] + s*h[j], self.p.lo[j]), self.p.hi[j])
                xs.append(xj)
        outs = self._outs(xs)
        J = np.empty((len(r0), len(x)))
        for j in range(len(x)):
            rp, fp = self.p.residuals(outs[2*j])
            rm, fm = self.p.residuals(outs[2*j + 1])
            xp, xm = xs[2*j][j], xs[2*j + 1][j]
            if not fp and not fm and xp > xm:
                J[:, j] = (rp - rm)/(xp - xm)
            elif not fp and xp > x[j]:
                J[:, j] = (rp - r0)/(xp - x[j])
            elif not fm and xm < x[j]:
                J[:, j] = (r0 - rm)/(x[j] - xm)
            else:
                J[:, j] = 0.0
        self.status.show(self.runs, 0.5*float(r0 @ r0))
        return J

    def jac(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r0 = self.fun(x)
        n = len(x)
        steps = self.steps(x)
        sgn = np.where(x + steps > self.p.hi, -1.0, 1.0)
        xs = []
        for j in range(n):
            xj = x.copy()
            xj[j] += sgn[j]*steps[j]
            xs.append(xj)
        outs = self._outs(xs)
        J = np.empty((len(r0), n))
        retry = []
        for j, out in enumerate(outs):
            r, failed = self.p.residuals(out)
            if failed:
                retry.append(j)
                continue
            J[:, j] = (r - r0)/(sgn[j]*steps[j])
        if retry:
            xs = []
            for j in retry:
                xj = x.copy()
                xj[j] -= sgn[j]*steps[j]
                xs.append(xj)
            for j, out in zip(retry, self._outs(xs)):
                r, failed = self.p.residuals(out)
                J[:, j] = 0.0 if failed else (r - r0)/(-sgn[j]*steps[j])
        self.status.show(self.runs, 0.5*float(r0 @ r0))
        return J


def _least_squares(ev: _Evaluator, x0, lo, hi, ls_options):
    from scipy.optimize import least_squares
    return least_squares(ev.fun, x0, jac=ev.jac, bounds=(lo, hi), method="trf",
                         x_scale=hi - lo, **ls_options)


def _local_fit(task):
    """Worker of a multi-start: one serial least-squares fit from one start."""
    problem, x0, diff_step, ls_options = task
    ev = _Evaluator(problem, SerialExecutor(), diff_step, _Status(False))
    r0 = ev.fun(x0)
    if ev.failed_last:
        return ("error", ev.failed_last[0][1], ev.failed_last[0][2], ev.runs)
    del r0
    sol = _least_squares(ev, x0, problem.lo, problem.hi, ls_options)
    return ("ok", sol.x, float(sol.cost), int(sol.status), str(sol.message), ev.runs,
            int(sol.nfev), int(sol.njev or 0))


# ------------------------------------------------------------------ the fit --
def fit(material: Material, tests: Sequence[LabTest], free: dict, weights: dict | None = None,
        quantities: dict | Sequence[str] | None = None, executor: Any = None,
        multistart: int = 0, seed: int = 0, progress: bool | None = None,
        log_scale: Sequence[str] | None = None, diff_step: float = 1e-3,
        max_nfev: int | None = None, ftol: float = 1e-8, xtol: float = 1e-8,
        gtol: float = 1e-8, steps: int | None = None, **options) -> "Fit":
    """Fit the free parameters of ``material`` to laboratory tests.

    Parameters
    ----------
    material : HModel or MicroDirectional
        The start: its free parameters are the initial guess, the others stay fixed (for the
        H-model rg and ndir are always fixed: only kn/(p rg) matters).
    tests : sequence of LabTest
        The data (:func:`hmicro.read_lab_test`).
    free : dict
        Free parameter -> (lower, upper) bound: kn, kt, phi_g, alpha0 for HModel; kn, kt,
        phi_g, theta_e, dens, lam for MicroDirectional.
    weights : dict, optional
        Weight of a quantity (``{"q": 2.0}``) or of a quantity of one test
        (``{("dt100", "q"): 2.0}``, by label); default 1.
    quantities : sequence or dict, optional
        The quantities to fit (for every test, or per label); default
        :data:`DEFAULT_QUANTITIES`: q and the volumetric strain of a drained test, q and p of
        an undrained one.
    executor : optional
        Where the forward runs go (:mod:`hmicro.executors`): default local processes,
        ``"serial"``, a number of workers, a ``concurrent.futures.Executor``, a
        ``dask.distributed.Client`` or ``"tcp://HOST:PORT"``.
    multistart : int
        Further starts from a Latin hypercube of the bounds (``scipy.stats.qmc``, ``seed``);
        each is a whole fit (one task); the best cost wins.
    progress : bool, optional
        Status line on standard error (default: when it is a terminal).
    log_scale : sequence of str, optional
        Parameters fitted as log10 (default kn, kt, dens).
    diff_step : float
        Finite-difference step: in log10 units for the log-scaled parameters, times
        ``max(1, abs(x))`` for the others (fitted coordinates).
    max_nfev, ftol, xtol, gtol
        Passed to ``scipy.optimize.least_squares``.
    steps : int, optional
        Increments of every simulation (default: one per data interval when the data are
        evenly spaced from the start, else max(200, 2 n) and linear interpolation).
    **options
        Driver options of the lab functions (``tol`` default 1e-8: a smooth cost for the
        finite differences; ``max_iter``, ``max_cutbacks``).

    Returns
    -------
    Fit
    """
    t_start = time.perf_counter()
    tests = list(tests or [])
    if not tests:
        raise FitError("no data: give at least one LabTest (hmicro.read_lab_test)")
    cls = type(material)
    if cls not in FREE_PARAMETERS:
        raise FitError(f"fit takes an HModel or a MicroDirectional, not {cls.__name__}")
    if not free:
        raise FitError("no free parameter: give free={'name': (lower, upper), ...}")
    allowed = FREE_PARAMETERS[cls]
    log_scale = tuple(LOG_PARAMETERS if log_scale is None else log_scale)
    names, lg, lo, hi, x0 = [], [], [], [], []
    for name, bounds in free.items():
        if name not in allowed:
            why = (" (rg is fixed: the response depends on kn/(p rg) only, so fit kn with "
                   "rg fixed)" if name == "rg" else "")
            raise FitError(f"free: {name!r} cannot be fitted for {cls.__name__}{why}; "
                           f"free parameters: {', '.join(allowed)}")
        try:
            a, b = (float(v) for v in bounds)
        except (TypeError, ValueError):
            raise FitError(f"free[{name!r}]: bounds must be two numbers (lower, upper), got "
                           f"{bounds!r}") from None
        start = float(getattr(material, name))
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise FitError(f"free[{name!r}] = ({a:g}, {b:g}): need finite lower < upper")
        if not a <= start <= b:
            raise FitError(f"free[{name!r}] = ({a:g}, {b:g}) excludes the start {name} = "
                           f"{start:g}; widen the bounds or change the start")
        islog = name in log_scale
        if islog and a <= 0:
            raise FitError(f"free[{name!r}] = ({a:g}, {b:g}): {name} is fitted as log10, its "
                           f"lower bound must be > 0")
        names.append(name)
        lg.append(islog)
        lo.append(math.log10(a) if islog else a)
        hi.append(math.log10(b) if islog else b)
        x0.append(math.log10(start) if islog else start)
    options.setdefault("tol", 1e-8)
    two_d = material.two_dimensional
    specs, data, factor, scales = [], [], [], []
    weights = dict(weights or {})
    labels = [t.label for t in tests]
    if len(set(labels)) != len(labels):
        tests = [dataclasses.replace(t, label=f"{t.label}#{i + 1}") for i, t in enumerate(tests)]
    for t in tests:
        if not isinstance(t, LabTest):
            raise FitError(f"tests must be LabTest objects (hmicro.read_lab_test), got "
                           f"{type(t).__name__}")
        kinds = _KINDS_2D if two_d else _KINDS_3D
        if t.test not in kinds:
            raise FitError(f"test {t.label!r} is {t.test}, which {cls.__name__} "
                           f"({'2D' if two_d else '3D'}) cannot run; it runs "
                           f"{', '.join(sorted(kinds))}")
        qs = quantities.get(t.label) if isinstance(quantities, dict) else quantities
        spec = _make_spec(t, weights, qs, steps, options, material)
        if not spec.quantities:
            raise FitError(f"test {t.label!r}: no quantity to fit (the data have none of "
                           f"{DEFAULT_QUANTITIES[t.test]} with a non-zero value)")
        d, f, s = [], [], []
        for q in spec.quantities:
            if q not in t.data:
                raise FitError(f"test {t.label!r}: quantity {q!r} is not in the data "
                               f"({', '.join(t.names)})")
            dq = np.asarray(t[q], dtype=float)
            sq = float(np.max(np.abs(dq)))
            if sq <= 0:
                raise FitError(f"test {t.label!r}: {q} is zero everywhere; it cannot be "
                               f"normalised (leave it out with quantities=)")
            w = float(weights.get((t.label, q), weights.get(q, 1.0)))
            d.append(dq)
            s.append(sq)
            f.append(w/(sq*math.sqrt(len(dq))))
        specs.append(spec)
        data.append(tuple(d))
        factor.append(tuple(f))
        scales.append(tuple(s))
    problem = _Problem(material, tuple(names), tuple(lg), np.array(lo), np.array(hi),
                       tuple(specs), tuple(data), tuple(factor), tuple(scales))
    x0 = np.array(x0)
    ls_options = dict(ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_nfev)
    import scipy.optimize  # noqa: F401  (imported before forking workers: they inherit it)
    ex, owned = get_executor(executor)
    status = _Status(progress_enabled(progress))
    try:
        ev = _Evaluator(problem, ex, diff_step, status)
        # the start must run: an inadmissible start gets the kernel's own message
        for spec in specs:
            out = _forward((material, spec))
            ev.runs += 1
            if isinstance(out, tuple):
                raise FitError(f"the start cannot be simulated: test {spec.label!r} "
                               f"({spec.kind}): {out[2]}")
        starts = [{"x": x0, "origin": "given"}]
        if multistart:
            from scipy.stats import qmc
            u = qmc.LatinHypercube(d=len(names), seed=seed).random(int(multistart))
            for row in qmc.scale(u, problem.lo, problem.hi):
                starts.append({"x": np.asarray(row), "origin": "latin hypercube"})
        if len(starts) == 1:
            sol = _least_squares(ev, x0, problem.lo, problem.hi, ls_options)
            best = (sol.x, float(sol.cost), int(sol.status), str(sol.message), int(sol.nfev),
                    int(sol.njev or 0))
            starts[0].update(cost=best[1], status=best[2], x_end=sol.x)
        else:
            outs = ex.map(_local_fit, [(problem, s["x"], diff_step, ls_options)
                                        for s in starts], batch=1)
            best = None
            for s, o in zip(starts, outs):
                ev.runs += o[-1] if o[0] == "error" else o[5]
                if o[0] == "error":
                    s.update(cost=math.inf, error=f"{o[1]}: {o[2]}")
                    continue
                s.update(cost=o[2], status=o[3], x_end=o[1])
                if best is None or o[2] < best[1]:
                    best = (o[1], o[2], o[3], o[4], o[6], o[7])
            if best is None:
                raise FitError("no start of the multi-start could be simulated: "
                               + "; ".join(s.get("error", "") for s in starts))
        xbest = np.asarray(best[0])
        r = ev.fun(xbest)
        J = ev.jac_central(xbest)
        status.show(ev.runs, 0.5*float(r @ r), force=True)
    finally:
        status.close()
        if owned:
            ex.close()
    fitres = Fit._build(problem, tests, x0, xbest, r, J, best, starts, ev.runs, ex.name,
                        weights, options, time.perf_counter() - t_start)
    return fitres


# ---------------------------------------------------------------- the result --
@dataclass
class Fit:
    """The outcome of :func:`fit`.

    Attributes
    ----------
    material : the fitted material (fixed parameters as given).
    params, start : dict name -> value (free parameters, natural units).
    stderr : dict name -> standard error (natural units, delta method for log10 ones).
    stderr_fitted : dict name -> standard error in the fitted coordinates (log10 or not).
    correlation : ndarray (p x p), order :attr:`names`, in the fitted coordinates.
    cost : float, the least-squares cost at the optimum (module docstring).
    results : list of Result, one per test, at the data's points.
    misfit : list of dict per test: quantity -> (RMS misfit in SI, RMS / scale).
    diagnostics : list of str, what the data do not determine (empty when all is well).
    undetermined : list of parameter names named by the diagnostics.
    """

    material: Any
    names: list
    params: dict
    start: dict
    bounds: dict
    log: dict
    stderr: dict
    stderr_fitted: dict
    correlation: np.ndarray
    cost: float
    success: bool
    message: str
    forward_runs: int
    nfev: int
    njev: int
    tests: list
    results: list
    misfit: list
    diagnostics: list
    undetermined: list
    starts: list
    executor: str
    weights: dict
    scales: list
    quantities: list
    wall_time: float
    jacobian: np.ndarray = field(repr=False)
    dof: int = 0

    @classmethod
    def _build(cls, problem: _Problem, tests, x0, x, r, J, best, starts, runs, exname,
               weights, options, wall):
        names = list(problem.names)
        p = len(names)
        m = len(r)
        dof = max(m - p, 1)
        s2 = float(r @ r)/dof
        U, S, Vt = np.linalg.svd(J, full_matrices=False)
        smax = S[0] if len(S) else 0.0
        good = S > max(smax*1e-10, 1e-300)
        inv = np.where(good, 1.0/np.where(good, S, 1.0)**2, np.inf)
        cov = np.full((p, p), np.nan)
        with np.errstate(invalid="ignore", over="ignore"):
            if good.all():
                cov = s2*(Vt.T*inv) @ Vt
        se_fit = np.sqrt(np.diag(cov)) if good.all() else np.full(p, np.inf)
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov/np.outer(se_fit, se_fit)
        material = problem.material_at(x)
        params, start, se, se_f, bounds, log = {}, {}, {}, {}, {}, {}
        for j, (name, lg) in enumerate(zip(names, problem.log)):
            v = 10.0**x[j] if lg else float(x[j])
            params[name] = float(v)
            start[name] = float(10.0**x0[j] if lg else x0[j])
            se_f[name] = float(se_fit[j])
            se[name] = float(v*math.log(10.0)*se_fit[j]) if lg else float(se_fit[j])
            bounds[name] = ((10.0**problem.lo[j], 10.0**problem.hi[j]) if lg
                            else (float(problem.lo[j]), float(problem.hi[j])))
            log[name] = bool(lg)
        # identifiability
        diag, und = [], []
        cn = np.linalg.norm(J, axis=0)
        for j, name in enumerate(names):
            if cn[j] <= 1e-8*max(cn.max(), 1e-300):
                diag.append(f"{name}: the residuals do not change with {name} (a flat "
                            f"direction): the data do not determine it")
                und.append(name)
        if len(S):
            Jn = J/np.where(cn > 0, cn, 1.0)
            Sn, Vn = np.linalg.svd(Jn, full_matrices=False)[1:]
            for k in range(len(Sn)):
                if Sn[k] < FLAT_LIMIT*Sn[0]:
                    v = Vn[k]/np.where(cn > 0, cn, 1.0)      # the direction in fitted units
                    v = v/np.max(np.abs(v))
                    if v[np.argmax(np.abs(v))] < 0:
                        v = -v
                    who = [names[j] for j in range(p) if abs(v[j]) > 0.3]
                    along = " ".join(f"{v[j]:+.2f} {names[j]}" for j in range(p)
                                     if abs(v[j]) > 0.3)
                    diag.append(f"nearly flat direction (singular value {Sn[k]/Sn[0]:.2g} of "
                                f"the largest, column-normalised Jacobian) along {along} "
                                f"(fitted coordinates): the data determine a combination of "
                                f"{', '.join(who)}, not each")
                    und.extend(w for w in who if w not in und)
        for i in range(p):
            for j in range(i + 1, p):
                c = corr[i, j]
                if np.isfinite(c) and abs(c) > CORRELATION_LIMIT:
                    diag.append(f"{names[i]} and {names[j]} are strongly correlated "
                                f"(r = {c:+.3f}): the data determine a combination of them")
                    und.extend(w for w in (names[i], names[j]) if w not in und)
        for j, name in enumerate(names):
            span = problem.hi[j] - problem.lo[j]
            if x[j] - problem.lo[j] <= 1e-6*span or problem.hi[j] - x[j] <= 1e-6*span:
                side = "lower" if x[j] - problem.lo[j] <= 1e-6*span else "upper"
                diag.append(f"{name} ended at its {side} bound {bounds[name][side == 'upper']:g}:"
                            f" its standard error is not meaningful; widen the bound or fix it")
                if name not in und:
                    und.append(name)
            elif not np.isfinite(se_fit[j]) or se_fit[j] > 0.5*span:
                diag.append(f"{name}: standard error {se_fit[j]:.3g} (fitted coordinates) is "
                            f"larger than half its bounds' range: not determined by the data")
                if name not in und:
                    und.append(name)
        # results and misfit per test
        results, misfit, scales, quants = [], [], [], []
        for spec, d, sc in zip(problem.specs, problem.data, problem.scales):
            res = _resample(_run_lab(material, spec), spec)
            res.meta["fit_label"] = spec.label
            results.append(res)
            mf = {}
            for q, dq, sq in zip(spec.quantities, d, sc):
                e = _model_series(res, q, spec) - dq
                rms = float(np.sqrt(np.mean(e**2)))
                mf[q] = (rms, rms/sq, float(np.max(np.abs(e))))
            misfit.append(mf)
            scales.append(dict(zip(spec.quantities, sc)))
            quants.append(list(spec.quantities))
        return cls(material=material, names=names, params=params, start=start, bounds=bounds,
                   log=log, stderr=se, stderr_fitted=se_f, correlation=corr,
                   cost=float(0.5*(r @ r)), success=best[2] > 0, message=best[3],
                   forward_runs=int(runs), nfev=best[4], njev=best[5], tests=list(tests),
                   results=results, misfit=misfit, diagnostics=diag, undetermined=und,
                   starts=starts, executor=exname, weights=dict(weights), scales=scales,
                   quantities=quants, wall_time=float(wall), jacobian=J, dof=dof)

    # ------------------------------------------------------------------ output --
    def report(self) -> str:
        """Markdown: parameters with standard errors, correlation, misfit per test and
        quantity, the diagnostics, the settings."""
        mat = self.material
        L = [f"# hmicro fit: {type(mat).__name__}, {len(self.tests)} test(s)", ""]
        L.append(f"Optimiser: scipy.optimize.least_squares (trf, bounded): "
                 f"{'converged' if self.success else 'NOT converged'} ({self.message}); "
                 f"cost {self.cost:.6g}; {self.forward_runs} forward runs on {self.executor}; "
                 f"{self.wall_time:.2f} s.")
        L += ["", "## Parameters", "",
              "| parameter | start | fitted | std. error | std. error (%) | bounds | fitted as |",
              "|---|---|---|---|---|---|---|"]
        for n in self.names:
            v, se = self.params[n], self.stderr[n]
            rel = 100*se/abs(v) if v else math.inf
            lo, hi = self.bounds[n]
            L.append(f"| {n} | {self.start[n]:.6g} | {v:.6g} | {se:.3g} | {rel:.3g} | "
                     f"[{lo:.4g}, {hi:.4g}] | {'log10' if self.log[n] else 'linear'} |")
        fixed = [f"{f.name} = {getattr(mat, f.name)!r}" for f in dataclasses.fields(mat)
                 if f.init and f.name not in self.names]
        L += ["", "Fixed: " + "; ".join(fixed) + ".", "",
              "## Correlation (fitted coordinates)", "",
              "| | " + " | ".join(self.names) + " |",
              "|---|" + "---|"*len(self.names)]
        for i, n in enumerate(self.names):
            L.append(f"| {n} | " + " | ".join(f"{c:+.3f}" for c in self.correlation[i]) + " |")
        L += ["", "## Misfit", "",
              "Normalised by the scale s = max |data| of each quantity in each test.", "",
              "| test | kind | p0 (kPa) | points | quantity | scale | RMS misfit | RMS / scale "
              "| max misfit |", "|---|---|---|---|---|---|---|---|---|"]
        for t, mf, sc in zip(self.tests, self.misfit, self.scales):
            for q, (rms, rel, mx) in mf.items():
                L.append(f"| {t.label} | {t.test} | {t.p0/1e3:g} | {len(t)} | {q} | "
                         f"{sc[q]:.4g} | {rms:.4g} | {100*rel:.3g} % | {mx:.4g} |")
        L += ["", "## What the data do not determine", ""]
        if self.diagnostics:
            L += [f"- {d}" for d in self.diagnostics]
        else:
            L.append(f"Nothing flagged: no flat direction (singular values above "
                     f"{FLAT_LIMIT:g} of the largest), no correlation above "
                     f"{CORRELATION_LIMIT}, no parameter at a bound.")
        if len(self.starts) > 1:
            L += ["", "## Starts", "", "| start | origin | cost | note |", "|---|---|---|---|"]
            for i, s in enumerate(self.starts):
                L.append(f"| {i} | {s['origin']} | {s.get('cost', math.nan):.6g} | "
                         f"{s.get('error', '')} |")
        w = ", ".join(f"{k} = {v:g}" for k, v in self.weights.items()) or "all 1"
        L += ["", f"Weights: {w}. Standard errors from the Jacobian at the optimum with "
              f"s^2 = 2 cost / {self.dof} (residuals minus free parameters)."]
        return "\n".join(L) + "\n"

    def to_toml(self) -> str:
        """The fitted material as a TOML ``[material]`` table for ``hmicro run``."""
        mat = self.material
        model = "microdirectional" if isinstance(mat, MicroDirectional) else "hmodel"
        lines = ["# fitted by hmicro.fit (see the fit's report for the standard errors); with an",
                 "# [initial] p0 and a [test] (or [[step]]) table this is a spec for `hmicro run`",
                 "[material]", f'model = "{model}"']
        for f in dataclasses.fields(mat):
            if not f.init:
                continue
            v = getattr(mat, f.name)
            lines.append(f"{f.name} = {v!r}" if isinstance(v, int) and not isinstance(v, bool)
                         else f"{f.name} = {float(v)!r}")
        return "\n".join(lines) + "\n"

    def plot(self, path: str | os.PathLike | None = None) -> Figure:
        """Data (markers) and model (lines) for every test and fitted quantity; saved to
        ``path`` when given. Returns the matplotlib figure."""
        import matplotlib
        if path is not None:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        nq = max(len(q) for q in self.quantities)
        kinds = sorted({t.test for t in self.tests})
        groups = {}
        for i, t in enumerate(self.tests):
            groups.setdefault(t.test, []).append(i)
        fig, axes = plt.subplots(len(kinds), nq, figsize=(5.2*nq, 3.9*len(kinds)),
                                 squeeze=False)
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for row, kind in enumerate(kinds):
            for col in range(nq):
                ax = axes[row][col]
                used = False
                for c, i in enumerate(groups[kind]):
                    t, res, qs = self.tests[i], self.results[i], self.quantities[i]
                    if col >= len(qs):
                        continue
                    q = qs[col]
                    used = True
                    xs, xl = _axis(t.control)
                    ys, yl = _axis(q)
                    spec_x = np.asarray(t[t.control])
                    color = colors[c % len(colors)]
                    ax.plot(xs*spec_x, ys*np.asarray(t[q]), "o", ms=3, mfc="none",
                            color=color, label=f"{t.label} data")
                    ax.plot(xs*np.asarray(res[t.control]),
                            ys*_model_series(res, q, _spec_like(t)), "-", color=color,
                            label=f"{t.label} model")
                    ax.set_xlabel(xl)
                    ax.set_ylabel(yl)
                if not used:
                    ax.set_visible(False)
                    continue
                ax.grid(alpha=0.3)
                ax.set_title(kind.replace("_", " "), fontsize=10)
                if col == 0:
                    ax.legend(fontsize=7, ncol=2)
        fig.suptitle(f"hmicro fit: {type(self.material).__name__}, cost {self.cost:.3g}",
                     fontsize=11)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
            plt.close(fig)
        return fig


def _spec_like(t: LabTest):
    return _TestSpec(t.label, t.test, t.p0, (), t.control, np.empty(0), 0, True, (), ())


_AXES = {"strain": (100.0, "(%)"), "stress": (1e-3, "(kPa)")}


def _axis(name: str) -> tuple[float, str]:
    kind = VOCABULARY.get(name, "-")
    f, u = _AXES.get(kind, (1.0, "(-)"))
    label = name.replace("_", " ")
    if name == "volumetric_strain":
        label += ", contraction > 0"
    return f, f"{label} {u}"
