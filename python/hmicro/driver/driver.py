"""Material-point driver: sequences of steps under mixed strain/stress control.

Each :class:`Step` says, for every component, whether it is strain-controlled (``'E'``),
stress-controlled (``'S'``) or free (``'F'``, fixed by a linear constraint on the strain
increment: isochoric, proportional or user-given). Two layouts, chosen by the number of
letters:

* **2D material** (the H-model, plane strain): 3 letters for the in-plane components 11, 22,
  12 (NTENS = 4 at the UMAT). The out-of-plane strain eps_33 is always zero; sigma_33 is a
  derived output of the kernel, never controlled.
* **3D material** (the microdirectional model): 6 letters for 11, 22, 33, 12, 13, 23
  (NTENS = 6), the same letters and constraints; ``isochoric`` then means
  deps_11 + deps_22 + deps_33 = 0.

A step's layout must match the material's (:class:`Driver` checks it).

Conventions of the step targets: **soil mechanics, compression positive**, the whole tensor
negated with respect to the UMAT (sigma_soil = -STRESS, eps_soil = -STRAN, shear included);
engineering shear strain for 12. Stresses in the material's stress unit (Pa for
``HModel.paper_table2``). Targets are values at the end of the step (reached linearly over the
increments); ``relative=True`` makes them changes from the start of the step.

Algorithm for one increment (what matmodlab2's ``run_step`` does, with constraints), solved in
the kernel's point driver (``fortran/driver/hm_pointdriver.f90``, ``hmicro._kernel.hm_mixed_step``)
for whole runs of increments, so that a lab test costs little more than its UMAT calls:

* unknowns x = strain increments of the 'S' and 'F' components; the 'E' increments are known;
* equations: sigma_S(eps + deps) = target_S (nonlinear) and C deps = g (linear constraints,
  written on the accumulated strain of the step, so that they never drift);
* predictor from the last converged DDSDDE, then Newton iterations with the DDSDDE of each
  trial (the kernel's consistent tangent) until max |sigma_S - target_S| <= tol * scale, with
  scale the largest of |stress| at the start of the step and |target_S|;
* a failed increment (no Newton convergence in ``max_iter``, a recoverable kernel error, i.e.
  the kernel asking for a cutback, PNEWDT < 1 in an FE host) is halved and retried, up to
  ``max_cutbacks`` times; a failure that persists raises :class:`DriverError` naming the step,
  the increment and the reason. Non-recoverable kernel errors (bad state, bad parameters)
  raise DriverError at once, without cutbacks, with the KernelError as ``cause``.

All the physics is in the Fortran kernel (reached through ``umat_core``, the same UMAT
translation layer FE hosts call); this module sets up the steps, cuts back failed increments
and records the results.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .. import _options as _opt
from .._errors import KernelError, OptionError
from .._progress import Progress
from ..kernel import api as K
from ..kernel.layouts import layout_of
from ..materials.base import Material
from .point import MaterialPoint
from .results import Result, _recorded_state
from .step import COMPONENTS, COMPONENTS_3D, LAYOUTS, Step

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["Step", "Driver", "DriverError", "run", "COMPONENTS", "COMPONENTS_3D"]


class DriverError(RuntimeError):
    """A step of the driver could not be completed.

    Not a :class:`~hmicro.KernelError`: the kernel may have refused an increment (then
    ``cause`` is that KernelError; recoverable ones only after the cutbacks), or the control
    equations did not converge.

    Attributes
    ----------
    step : int
        Index of the step (0-based) in the sequence given to :meth:`Driver.run`.
    step_name : str
        The step's name.
    increment : int
        Increment (1-based) within the step.
    reason : str
        What failed, after the cutbacks.
    cause : Exception or None
        The kernel error, if any.
    """

    def __init__(self, step: int, step_name: str, increment: int, reason: str,
                 cause: BaseException | None = None):
        label = f"step {step}" + (f" ({step_name!r})" if step_name else "")
        super().__init__(f"{label}, increment {increment}: {reason}")
        self.step = step
        self.step_name = step_name
        self.increment = increment
        self.reason = reason
        self.cause = cause


class Driver:
    """Runs steps on one material point and records the results.

    Parameters
    ----------
    material : HModel or MicroDirectional
        The material; a 2D one (the H-model) takes 3-component steps, a 3D one 6-component
        steps (NTENS = 6 at the kernel).
    p0 : float, optional
        Initial isotropic pressure (compression positive); default the material's p0.
    stress : array_like, optional
        Initial stress, compression positive (instead of p0): in-plane 11, 22, 12 for a 2D
        material (sigma_33 = mean of 11 and 22), 11, 22, 33, 12, 13, 23 for a 3D one.
    tol : float
        Newton tolerance on the stress-controlled components, relative to the stress scale,
        in (0, 1) (default 1e-5: 2 Pa at 200 kPa). Stress targets are absolute at every
        increment, so the residuals do not accumulate; a tighter tolerance usually costs one
        more kernel call per increment (benchmarks/bench_driver.py).
    max_iter : int
        Newton iterations per increment before a cutback, 1 to 1000.
    max_cutbacks : int
        Successive halvings of one increment before giving up (2**max_cutbacks pieces),
        0 to 60.
    progress : bool
        Progress bar on standard error (off by default).

    Raises
    ------
    OptionError
        (a ValueError) for an option of the wrong type or out of its range, naming the
        option and the range; a run of more than 10^6 increments is refused too.

    Every recorded increment has converged: the stress-controlled components are within
    the tolerance of their targets (checked again on the records, :class:`DriverError`
    otherwise).
    """

    def __init__(self, material: Material, p0: float | None = None,
                 stress: ArrayLike | None = None, tol: float = 1e-5, max_iter: int = 25,
                 max_cutbacks: int = 10, progress: bool = False):
        self.tol = _opt.real("tol", tol, 0.0, 1.0, hi_open=True,
                             allowed="a number > 0 and < 1 (relative to the stress scale)")
        self.max_iter = _opt.whole("max_iter", max_iter, 1, _opt.MAX_ITER)
        self.max_cutbacks = _opt.whole("max_cutbacks", max_cutbacks, 0, _opt.MAX_CUTBACKS)
        self.progress = _opt.flag("progress", progress)
        self.material = material
        self.three_d = material.ntens == 6
        nc = 6 if self.three_d else 3
        self.components, self._voigt, self.ntens, self._ndi, self._nshr = LAYOUTS[nc]
        if stress is not None:
            s = np.asarray(stress, dtype=float)
            if s.shape != (nc,):
                raise ValueError(f"stress must have the {nc} components "
                                 f"{', '.join(self.components)}")
            umat = np.zeros(self.ntens)
            umat[list(self._voigt)] = -s
            if not self.three_d:
                umat[2] = -0.5*(s[0] + s[1])
            self.point = MaterialPoint(material, stress=umat, ntens=self.ntens)
        else:
            self.point = MaterialPoint(material, p0=p0, ntens=self.ntens)
        if self.three_d:
            sp = self.point.stress
            self.p0 = -(float(sp[0]) + float(sp[1]) + float(sp[2]))/3.0   # as np.mean sums
        else:
            self.p0 = float(-0.5*(self.point.stress[0] + self.point.stress[1]))
        # PROPS once (the kernel validated them when the point was made; the material is
        # frozen): the same array for every kernel call of every run of this driver
        self._props = self.point._props
        # the STATEV entries recorded at every increment (void ratio or contact number,
        # fractions sliding and open, ...), by name from the material's layout; the kernel
        # takes their 1-based indices (at least one: f2py refuses empty arrays; the extra
        # column is dropped when there is none)
        lay = layout_of(self._props)
        self._head = lay.indices(n for _q, n in _recorded_state(lay))
        self._ihead = np.array([i + 1 for i in self._head] or [1], dtype=np.int32)

    # --------------------------------------------------------------------- run --
    def run(self, steps: Sequence[Step | Mapping], fabric_at: Sequence[int] | str = (),
            description: str = "") -> Result:
        """Run the steps from the current state and return a :class:`~hmicro.Result`.

        ``fabric_at``: record indices (0 = initial state, then one per increment) at which the
        per-direction fabric is kept, or ``"all"``; the final state is always kept.
        """
        steps = self._checked_steps(steps)
        nrec = 1 + sum(s.increments for s in steps)
        rec = _Records(nrec, self.ntens, len(self._ihead), self._kept(fabric_at, nrec))
        state = _State.of(self.point)
        self._record(rec, 0, -1, state)
        rec.keep_state(0, state.statev)
        bar = Progress(nrec - 1, enabled=self.progress, label=description or "hmicro")
        j = 0
        for istep, step in enumerate(steps):
            j = self._run_step(istep, step, state, rec, j, bar)
        bar.close()
        self.point.set_state(state.stress, state.statev, state.strain, state.ddf)
        meta = {"steps": [s.as_dict() for s in steps], "tol": self.tol,
                "max_iter": self.max_iter, "max_cutbacks": self.max_cutbacks,
                "p0": self.p0, "description": description, "ntens": self.ntens}
        return Result.from_records(self.material, rec.stress, rec.strain, rec.dd,
                                   rec.head[:, :len(self._head)], rec.step, rec.iters, rec.cuts,
                                   rec.snaps, meta, rec.tol, props=self._props)

    def _checked_steps(self, steps) -> list[Step]:
        """The steps as :class:`Step` objects, each with this material's layout, and at most
        MAX_INCREMENTS increments in all."""
        steps = [s if isinstance(s, Step) else Step(**s) for s in steps]
        for i, s in enumerate(steps):
            if s.ntens != self.ntens:
                kind = "3D" if self.three_d else "2D"
                raise ValueError(f"step {i} ({s.name!r}) has {len(s.control)} components; the "
                                 f"{kind} material {type(self.material).__name__} takes "
                                 f"{len(self.components)} ({', '.join(self.components)})")
        total = sum(s.increments for s in steps)
        if total > _opt.MAX_INCREMENTS:
            raise OptionError("increments", total,
                              f"at most {_opt.MAX_INCREMENTS:,} increments in one run (all "
                              "steps together; split longer histories into several runs)",
                              f"{total:,} increments in {len(steps)} step(s) is too many")
        return steps

    @staticmethod
    def _kept(fabric_at, nrec: int) -> set[int]:
        """Record indices whose STATEV is kept (``fabric_at``, and always the last one)."""
        if isinstance(fabric_at, str):
            if fabric_at != "all":
                raise ValueError("fabric_at must be a list of record indices or 'all'")
            keep = set(range(nrec))
        else:
            keep = {int(i) if i >= 0 else nrec + int(i) for i in fabric_at}
        keep.add(nrec - 1)
        return keep

    def _record(self, rec: "_Records", j: int, istep: int, state: "_State", iters: int = 0,
                cuts: int = 0, tol: float = 0.0) -> None:
        """Record ``j`` from the current state (the initial one, or after a cut-back
        increment)."""
        rec.stress[j] = state.stress
        rec.strain[j] = state.strain
        rec.dd[j] = state.ddf
        rec.head[j] = state.statev[self._ihead - 1]
        rec.step[j] = istep
        rec.iters[j] = iters
        rec.cuts[j] = cuts
        rec.tol[j] = tol

    def _plan(self, step: Step, state: "_State") -> "_Plan":
        """The kernel's arguments for ``step`` from the current state: control codes, start
        and end values in the UMAT convention, the constraints and the stress tolerance."""
        nt, voigt = self.ntens, self._voigt
        ctl = step.control
        S = [voigt[i] for i, c in enumerate(ctl) if c == "S"]
        codes = np.zeros(nt, dtype=np.int32)          # CTL_E = 0 (33 in 2D: eps_33 = 0)
        for i, c in enumerate(ctl):
            codes[voigt[i]] = {"E": 0, "S": 1, "F": 2}[c]
        tgt = np.zeros(nt)
        tgt[list(voigt)] = -np.asarray(step.target)   # UMAT convention
        eps0 = state.strain.copy()
        sig0 = state.stress.copy()
        eps_end = eps0 + tgt if step.relative else tgt.copy()
        if not self.three_d:
            eps_end[2] = eps0[2]                      # plane strain
        sig_end = sig0 + tgt if step.relative else tgt.copy()
        scale = max(float(np.max(np.abs(sig0[list(voigt)]))),
                    max((abs(sig_end[i]) for i in S), default=0.0), 1e-300)
        nc = len(step._g)
        cmat = np.zeros((max(nc, 1), nt), order="F")
        cmat[:nc] = step._C
        g = np.zeros(max(nc, 1))
        g[:nc] = step._g
        return _Plan(S, codes, eps0, eps_end, sig0, sig_end, nc, cmat, g, self.tol*scale,
                     scale)

    def _advance(self, plan: "_Plan", state: "_State", fa: float, fb: float, m: int,
                 rec: "_Records | None", j: int) -> tuple[int, int, np.ndarray, np.ndarray]:
        """``m`` increments from fraction ``fa`` to ``fb`` of the step in the kernel's point
        driver, recorded by the kernel in place as records ``j + 1`` ... ``j + nok`` of
        ``rec`` (``rec=None``: in a scratch record); the state is updated in place up to the
        last converged increment. Returns (nok, status, info, Newton iterations of the
        increments)."""
        if rec is None:
            rs, re_, rdd, rh, rit = self._scratch(m)
        else:
            a, b = j + 1, j + 1 + m
            # Fortran-ordered views of the record rows: the kernel writes the records
            rs, re_, rdd, rh = (rec.stress[a:b].T, rec.strain[a:b].T,
                                rec.dd[a:b].T, rec.head[a:b].T)
            rit = rec.iters[a:b]
        nok, status, info = K.mixed_step(
            self._props, self._ndi, self._nshr, state.stress, state.statev, state.strain,
            state.ddf, plan.eps0, plan.eps_end, plan.sig0, plan.sig_end, plan.codes, plan.nc,
            plan.cmat, plan.g, fa, fb, m, plan.atol, self.max_iter, self._ihead, rs, re_, rdd,
            rh, rit)
        return nok, status, info, rit

    def _scratch(self, m: int):
        """Record arrays for ``m`` increments that are not kept (the pieces of a cut-back
        increment), in the layout of :meth:`_advance`'s views."""
        nt, nh = self.ntens, len(self._ihead)
        return (np.empty((nt, m), order="F"), np.empty((nt, m), order="F"),
                np.empty((nt, nt, m), order="F"), np.empty((nh, m), order="F"),
                np.zeros(m, dtype=np.int32))

    def _run_step(self, istep: int, step: Step, state: "_State", rec: "_Records", j: int,
                  bar: Progress) -> int:
        """The increments of one step, recorded from record ``j + 1`` on; returns the last
        record written."""
        plan = self._plan(step, state)
        tol = plan.atol if plan.S else 0.0
        n = step.increments
        j_start = j
        k = 1                                         # next increment of the step
        while k <= n:
            # a run of increments up to the next record whose fabric is kept
            nxt = min((r for r in rec.keep if r > j), default=rec.n)
            m = min(n - k + 1, nxt - j)
            nok, _status, _info, _it = self._advance(plan, state, (k - 1)/n, (k - 1 + m)/n,
                                                     m, rec, j)
            rec.step[j + 1:j + 1 + nok] = istep
            rec.tol[j + 1:j + 1 + nok] = tol
            j += nok
            k += nok
            if nok < m:
                # increment k failed: halve it until its pieces pass (cutbacks)
                iters, cuts = self._cut_back(istep, step, k, plan, state, bar)
                j += 1
                self._record(rec, j, istep, state, iters, cuts, tol)
                k += 1
            rec.keep_state(j, state.statev)
            bar.update(j)
        if plan.S:
            self._check_converged(istep, step, rec.stress, j_start, j, plan.sig0,
                                  plan.sig_end, plan.S, plan.atol, plan.scale, bar)
        return j

    def _cut_back(self, istep: int, step: Step, k: int, plan: "_Plan", state: "_State",
                  bar: Progress) -> tuple[int, int]:
        """Increment ``k`` of the step in halves, quarters, ... until every piece converges;
        returns (Newton iterations, halvings). DriverError after ``max_cutbacks`` levels or
        at once for a kernel error that is not recoverable."""
        n = step.increments
        pending = [((k - 1)/n, k/n, 1)]
        iters = cuts = 0
        while pending:
            a_, b_, depth = pending.pop()
            nok, status, info, rit = self._advance(plan, state, a_, b_, 1, None, 0)
            if nok == 1:
                iters += int(rit[0])
                continue
            reason, recoverable, err = self._failure(status, info)
            if depth > self.max_cutbacks or not recoverable:
                bar.close()
                if not recoverable:
                    raise DriverError(istep, step.name, k, reason, err) from err
                raise DriverError(istep, step.name, k,
                                  f"{reason} (after {depth - 1} cutbacks)", err) from err
            mid = 0.5*(a_ + b_)
            pending.append((mid, b_, depth + 1))
            pending.append((a_, mid, depth + 1))
            cuts += 1
        return iters, cuts

    # ----------------------------------------------------------------- failures --
    @staticmethod
    def _check_converged(istep, step, rec_stress, j0, j1, sig0, sig_end, S, atol, scale, bar):
        """Every record of the step meets its stress targets (a guard: the kernel's point
        driver only returns converged increments; an unconverged one is never recorded)."""
        f = np.arange(1, j1 - j0 + 1)/step.increments
        s0 = sig0[S]
        tgt = s0 + f[:, None]*(sig_end[S] - s0)
        res = np.abs(rec_stress[j0 + 1:j1 + 1, S] - tgt).max(axis=1, initial=0.0)
        ok = res <= atol + 1e-9*scale
        if not ok.all():
            bar.close()
            k = int(np.argmin(ok))
            raise DriverError(istep, step.name, k + 1,
                              f"not converged: stress residual {res[k]:.3g} above the "
                              f"tolerance {atol:.3g}; the increment was not recorded")

    def _failure(self, status, info):
        """(reason, recoverable, KernelError or None) for a failed increment."""
        if status == K.DRV_NO_CONVERGENCE:
            return (f"Newton iterations did not converge in {self.max_iter} iterations "
                    f"(residual {info[0]:.3g}, tolerance {info[1]:.3g})", True, None)
        if status == K.DRV_SINGULAR:
            return ("singular tangent in the stress-controlled components", True, None)
        name, rec = K.status_info(status)
        try:
            K.check(status, info, self._props, "kernel")
        except KernelError as err:
            if rec:
                return (f"kernel refused the increment ({name}): {err}", True, err)
            return (f"kernel error ({name}): {err}", False, err)
        return (f"unknown status {status}", False, None)


def run(material: Material, steps: Sequence[Step | Mapping], p0: float | None = None,
        stress: ArrayLike | None = None, fabric_at: Sequence[int] | str = (),
        description: str = "", **options) -> Result:
    """Run ``steps`` from an isotropic state ``p0`` (or a given ``stress``); a Result.

    ``options`` go to :class:`Driver` (tol, max_iter, max_cutbacks, progress).
    """
    drv = Driver(material, p0=p0, stress=stress, **options)
    return drv.run(steps, fabric_at=fabric_at, description=description)


@dataclass
class _State:
    """The running state of a driver run (updated in place by the kernel's point driver)."""

    stress: np.ndarray
    statev: np.ndarray
    strain: np.ndarray
    ddf: np.ndarray            # DDSDDE, Fortran order

    @classmethod
    def of(cls, point: MaterialPoint) -> "_State":
        dd = np.array(point.ddsdde, dtype=np.float64)
        return cls(np.array(point.stress, dtype=np.float64),
                   np.array(point.statev, dtype=np.float64),
                   np.array(point.strain, dtype=np.float64), np.asfortranarray(dd))


@dataclass
class _Plan:
    """The kernel's arguments for one step (:meth:`Driver._plan`)."""

    S: list                    # Voigt positions of the stress-controlled components
    codes: np.ndarray
    eps0: np.ndarray
    eps_end: np.ndarray
    sig0: np.ndarray
    sig_end: np.ndarray
    nc: int
    cmat: np.ndarray
    g: np.ndarray
    atol: float
    scale: float


class _Records:
    """The arrays of a run, one row per record, and the STATEV kept at the records ``keep``."""

    def __init__(self, n: int, ntens: int, nhead: int, keep: set[int]):
        self.n = n
        self.keep = keep
        self.stress = np.empty((n, ntens))
        self.strain = np.empty((n, ntens))
        self.dd = np.empty((n, ntens, ntens))
        self.head = np.empty((n, nhead))
        self.step = np.empty(n, dtype=np.int32)
        self.iters = np.zeros(n, dtype=np.int32)
        self.cuts = np.zeros(n, dtype=np.int32)
        self.tol = np.zeros(n)
        self.snaps: dict[int, np.ndarray] = {}

    def keep_state(self, j: int, statev: np.ndarray) -> None:
        """Keep a copy of ``statev`` at record ``j`` if it is one of ``keep``."""
        if j in self.keep:
            self.snaps[j] = statev.copy()
