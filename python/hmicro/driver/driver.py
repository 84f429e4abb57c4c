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
the kernel's point driver (``fortran/hm_pointdriver.f90``, ``hmicro._kernel.hm_mixed_step``)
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

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from . import _kernel
from . import _kernelapi as K
from . import _options as _opt
from ._errors import KernelError, OptionError
from ._progress import Progress
from .point import MaterialPoint

__all__ = ["Step", "Driver", "DriverError", "run", "COMPONENTS", "COMPONENTS_3D"]

#: In-plane components addressed by a 2D step, and their positions in the NTENS = 4 Voigt vector.
COMPONENTS = ("11", "22", "12")
_VOIGT = (0, 1, 3)
_NTENS, _NDI, _NSHR = 4, 3, 1
#: point-driver status codes of the kernel (fortran/hm_pointdriver.f90)
_DRV_NO_CONVERGENCE, _DRV_SINGULAR = 101, 102
#: Components addressed by a 3D step (NTENS = 6 Voigt order, positions 0 ... 5).
COMPONENTS_3D = ("11", "22", "33", "12", "13", "23")
_VOIGT_3D = (0, 1, 2, 3, 4, 5)
#: layout by number of step components: (component names, Voigt positions, NTENS, NDI, NSHR)
_LAYOUTS = {3: (COMPONENTS, _VOIGT, 4, 3, 1), 6: (COMPONENTS_3D, _VOIGT_3D, 6, 3, 3)}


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

    def __init__(self, step: int, step_name: str, increment: int, reason: str, cause=None):
        label = f"step {step}" + (f" ({step_name!r})" if step_name else "")
        super().__init__(f"{label}, increment {increment}: {reason}")
        self.step = step
        self.step_name = step_name
        self.increment = increment
        self.reason = reason
        self.cause = cause


@dataclass
class Step:
    """One loading step under mixed control.

    Parameters
    ----------
    control : str
        One letter per component: ``'E'`` strain, ``'S'`` stress, ``'F'`` free (fixed by a
        constraint). Three letters for a 2D material (11, 22, 12), e.g. ``"ESE"`` a drained
        biaxial step (axial strain, lateral stress, no shear strain); six for a 3D material
        (11, 22, 33, 12, 13, 23), e.g. ``"ESSEEE"`` a drained triaxial step.
    target : sequence of floats, one per component
        End-of-step values, compression positive: strain (-) for 'E', stress for 'S'; ignored
        for 'F' (use 0). Default: all zero.
    increments : int
        Number of equal increments (recorded results: one row per increment).
    isochoric : bool
        Constraint deps_11 + deps_22 = 0 (2D, undrained; eps_33 = 0 always) or
        deps_11 + deps_22 + deps_33 = 0 (3D).
    proportional : float, optional
        R of the constraint deps_22 = R deps_11.
    constraints : sequence of (coefficients, value), optional
        Further linear constraints c . (eps - eps_step_start) = value * fraction of the step,
        c over the step's components (11, 22, 12 or 11, 22, 33, 12, 13, 23), engineering
        shear.
    relative : bool
        Targets are changes from the start of the step instead of end values.
    name : str
        Label used in results and error messages.

    Notes
    -----
    The number of 'F' components must equal the number of constraints.
    """

    control: str
    target: Sequence[float] | None = None
    increments: int = 100
    isochoric: bool = False
    proportional: float | None = None
    constraints: Sequence = ()
    relative: bool = False
    name: str = ""
    _C: np.ndarray = field(init=False, repr=False, compare=False)
    _g: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        self.control = str(self.control).upper()
        if len(self.control) not in _LAYOUTS or any(c not in "ESF" for c in self.control):
            raise ValueError(f"control must be 3 letters from 'E', 'S', 'F' for components "
                             f"{COMPONENTS} (2D) or 6 for {COMPONENTS_3D} (3D), got "
                             f"{self.control!r}")
        nc = len(self.control)
        names, voigt, ntens, _, _ = _LAYOUTS[nc]
        if self.target is None:
            self.target = (0.0,)*nc
        tgt = [float(t) for t in self.target]
        if len(tgt) != nc or not all(math.isfinite(t) for t in tgt):
            raise ValueError(f"target must be {nc} finite numbers (components {names}), "
                             f"got {self.target!r}")
        self.target = tuple(tgt)
        self.increments = _opt.whole("increments", self.increments, 1, _opt.MAX_INCREMENTS)
        self.isochoric = _opt.flag("isochoric", self.isochoric)
        self.relative = _opt.flag("relative", self.relative)
        if self.proportional is not None:
            self.proportional = _opt.real("proportional", self.proportional)
        self.name = str(self.name)
        rows, vals = [], []
        if self.isochoric:
            rows.append([1.0, 1.0] + [0.0]*(nc - 2) if nc == 3 else [1.0]*3 + [0.0]*3)
            vals.append(0.0)
        if self.proportional is not None:
            rows.append([-float(self.proportional), 1.0] + [0.0]*(nc - 2))
            vals.append(0.0)
        for c, v in self.constraints:
            c = [float(x) for x in c]
            if len(c) != nc:
                raise ValueError(f"constraint coefficients must have {nc} entries "
                                 f"({', '.join(names)})")
            rows.append(c)
            vals.append(float(v))
        nfree = self.control.count("F")
        if nfree != len(rows):
            raise ValueError(f"step {self.name!r}: {nfree} free ('F') component(s) but "
                             f"{len(rows)} constraint(s); they must match")
        C = np.zeros((len(rows), ntens))
        for i, r in enumerate(rows):
            C[i, list(voigt)] = r
        self._C = C
        self._g = np.asarray(vals, dtype=float)
        if len(rows):
            free = [voigt[i] for i, c in enumerate(self.control) if c == "F"]
            if abs(np.linalg.det(C[:, free])) < 1e-12:
                raise ValueError(f"step {self.name!r}: the constraints do not determine the "
                                 f"free components {[names[voigt.index(f)] for f in free]}")

    @property
    def ntens(self) -> int:
        """NTENS of the step's layout: 4 (2D, 3 components) or 6 (3D, 6 components)."""
        return _LAYOUTS[len(self.control)][2]

    def as_dict(self) -> dict:
        """Plain description (for metadata and TOML)."""
        d = {"name": self.name, "control": self.control, "target": list(self.target),
             "increments": self.increments}
        if self.isochoric:
            d["isochoric"] = True
        if self.proportional is not None:
            d["proportional"] = float(self.proportional)
        if self.constraints:
            d["constraints"] = [[list(map(float, c)), float(v)] for c, v in self.constraints]
        if self.relative:
            d["relative"] = True
        return d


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

    def __init__(self, material, p0: float | None = None, stress=None, tol: float = 1e-5,
                 max_iter: int = 25, max_cutbacks: int = 10, progress: bool = False):
        self.tol = _opt.real("tol", tol, 0.0, 1.0, hi_open=True,
                             allowed="a number > 0 and < 1 (relative to the stress scale)")
        self.max_iter = _opt.whole("max_iter", max_iter, 1, _opt.MAX_ITER)
        self.max_cutbacks = _opt.whole("max_cutbacks", max_cutbacks, 0, _opt.MAX_CUTBACKS)
        self.progress = _opt.flag("progress", progress)
        self.material = material
        self.three_d = not getattr(material, "two_dimensional", True)
        nc = 6 if self.three_d else 3
        self.components, self._voigt, self.ntens, self._ndi, self._nshr = _LAYOUTS[nc]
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
            self.p0 = float(-np.mean(self.point.stress[:3]))
        else:
            self.p0 = float(-0.5*(self.point.stress[0] + self.point.stress[1]))
        self._props = np.ascontiguousarray(material.props, dtype=np.float64)
        self._rec = {}

    # --------------------------------------------------------------------- run --
    def run(self, steps: Sequence[Step], fabric_at: Sequence[int] | str = (),
            description: str = "") -> "Result":
        """Run the steps from the current state and return a :class:`~hmicro.Result`.

        ``fabric_at``: record indices (0 = initial state, then one per increment) at which the
        per-direction fabric is kept, or ``"all"``; the final state is always kept.
        """
        from .results import Result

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
        nrec = 1 + total
        if isinstance(fabric_at, str):
            if fabric_at != "all":
                raise ValueError("fabric_at must be a list of record indices or 'all'")
            keep = set(range(nrec))
        else:
            keep = {int(i) if i >= 0 else nrec + int(i) for i in fabric_at}
        keep.add(nrec - 1)

        pt = self.point
        stress = np.array(pt.stress, dtype=np.float64)
        statev = np.array(pt.statev, dtype=np.float64)
        strain = np.array(pt.strain, dtype=np.float64)
        dd = np.array(pt.ddsdde, dtype=np.float64)

        nt = self.ntens
        rec_stress = np.empty((nrec, nt))
        rec_strain = np.empty((nrec, nt))
        rec_dd = np.empty((nrec, nt, nt))
        # 2D: void ratio, fraction sliding, fraction open; 3D: contact number, fraction
        # sliding, fraction open, fraction in the cone (STATEV 4-6 and 8)
        hdr_idx = [3, 4, 5, 7] if self.three_d else [3, 4, 5]
        rec_hdr = np.empty((nrec, len(hdr_idx)))
        rec_step = np.empty(nrec, dtype=np.int32)
        rec_iter = np.zeros(nrec, dtype=np.int32)
        rec_cut = np.zeros(nrec, dtype=np.int32)
        rec_tol = np.zeros(nrec)
        snaps = {}

        def record(j, istep):
            rec_stress[j] = stress
            rec_strain[j] = strain
            rec_dd[j] = dd
            rec_hdr[j] = statev[hdr_idx]
            rec_step[j] = istep
            if j in keep:
                snaps[j] = statev.copy()

        record(0, -1)
        bar = Progress(nrec - 1, enabled=self.progress, label=description or "hmicro")
        j = 0
        voigt = self._voigt
        nh = max(hdr_idx) + 1
        ddf = np.asfortranarray(dd)
        for istep, step in enumerate(steps):
            ctl = step.control
            S = [voigt[i] for i, c in enumerate(ctl) if c == "S"]
            codes = np.zeros(nt, dtype=np.int32)          # CTL_E = 0 (33 in 2D: eps_33 = 0)
            for i, c in enumerate(ctl):
                codes[voigt[i]] = {"E": 0, "S": 1, "F": 2}[c]
            tgt = np.zeros(nt)
            tgt[list(voigt)] = -np.asarray(step.target)   # UMAT convention
            eps0 = strain.copy()
            sig0 = stress.copy()
            eps_end = eps0 + tgt if step.relative else tgt.copy()
            if not self.three_d:
                eps_end[2] = eps0[2]                      # plane strain
            sig_end = sig0 + tgt if step.relative else tgt.copy()
            scale = max(float(np.max(np.abs(sig0[list(voigt)]))),
                        max((abs(sig_end[i]) for i in S), default=0.0), 1e-300)
            atol = self.tol*scale
            nc = len(step._g)
            cmat = np.zeros((max(nc, 1), nt), order="F")
            cmat[:nc] = step._C
            g = np.zeros(max(nc, 1))
            g[:nc] = step._g
            n = step.increments
            j_start = j

            def advance(fa, fb, m):
                """m increments from fraction fa to fb in the kernel's point driver."""
                nonlocal stress, statev, strain
                out = _kernel.hm_mixed_step(self._props, self._ndi, self._nshr, stress, statev,
                                            strain, ddf, eps0, eps_end, sig0, sig_end, codes,
                                            nc, cmat, g, fa, fb, m, atol, self.max_iter, nh)
                return out

            k = 1                                         # next increment of the step
            while k <= n:
                # a run of increments up to the next record whose fabric is kept
                nxt = min((r for r in keep if r > j), default=nrec)
                m = min(n - k + 1, nxt - j)
                rs, re_, rdd, rh, rit, nok, status, info = advance((k - 1)/n, (k - 1 + m)/n, m)
                for q in range(nok):
                    j += 1
                    rec_stress[j] = rs[:, q]
                    rec_strain[j] = re_[:, q]
                    rec_dd[j] = rdd[:, :, q]
                    rec_hdr[j] = rh[hdr_idx, q]
                    rec_step[j] = istep
                    rec_iter[j] = rit[q]
                    rec_tol[j] = atol if S else 0.0
                k += nok
                if nok < m:
                    # increment k failed: halve it until its pieces pass (cutbacks)
                    pending = [((k - 1)/n, k/n, 1)]
                    iters = cuts = 0
                    while pending:
                        a_, b_, depth = pending.pop()
                        rs, re_, rdd, rh, rit, nok, status, info = advance(a_, b_, 1)
                        if nok == 1:
                            iters += int(rit[0])
                            continue
                        reason = self._failure(status, info)
                        if depth > self.max_cutbacks or not reason[1]:
                            bar.close()
                            err = reason[2]
                            if not reason[1]:
                                raise DriverError(istep, step.name, k, reason[0], err) from err
                            raise DriverError(istep, step.name, k,
                                              f"{reason[0]} (after {depth - 1} cutbacks)",
                                              err) from err
                        mid = 0.5*(a_ + b_)
                        pending.append((mid, b_, depth + 1))
                        pending.append((a_, mid, depth + 1))
                        cuts += 1
                    j += 1
                    dd = np.array(ddf)
                    rec_stress[j] = stress
                    rec_strain[j] = strain
                    rec_dd[j] = dd
                    rec_hdr[j] = statev[hdr_idx]
                    rec_step[j] = istep
                    rec_iter[j] = iters
                    rec_cut[j] = cuts
                    rec_tol[j] = atol if S else 0.0
                    k += 1
                if j in keep:
                    snaps[j] = statev.copy()
                bar.update(j)
            if S:
                self._check_converged(istep, step, rec_stress, j_start, j, sig0, sig_end, S,
                                      atol, scale, bar)
        dd = np.array(ddf)
        bar.close()

        pt.set_state(stress, statev, strain, dd)
        meta = {"steps": [s.as_dict() for s in steps], "tol": self.tol,
                "max_iter": self.max_iter, "max_cutbacks": self.max_cutbacks,
                "p0": self.p0, "description": description, "ntens": nt}
        return Result.from_records(self.material, rec_stress, rec_strain, rec_dd, rec_hdr,
                                   rec_step, rec_iter, rec_cut, snaps, meta, rec_tol)

    # ----------------------------------------------------------------- failures --
    @staticmethod
    def _check_converged(istep, step, rec_stress, j0, j1, sig0, sig_end, S, atol, scale, bar):
        """Every record of the step meets its stress targets (a guard: the kernel's point
        driver only returns converged increments; an unconverged one is never recorded)."""
        n = step.increments
        f = (np.arange(j0 + 1, j1 + 1) - j0)/n
        tgt = sig0[S][None, :] + f[:, None]*(sig_end[S] - sig0[S])[None, :]
        res = np.abs(rec_stress[j0 + 1:j1 + 1][:, S] - tgt).max(axis=1, initial=0.0)
        bad = np.flatnonzero(~(res <= atol + 1e-9*scale))
        if bad.size:
            bar.close()
            k = int(bad[0]) + 1
            raise DriverError(istep, step.name, k,
                              f"not converged: stress residual {res[bad[0]]:.3g} above the "
                              f"tolerance {atol:.3g}; the increment was not recorded")

    def _failure(self, status, info):
        """(reason, recoverable, KernelError or None) for a failed increment."""
        if status == _DRV_NO_CONVERGENCE:
            return (f"Newton iterations did not converge in {self.max_iter} iterations "
                    f"(residual {info[0]:.3g}, tolerance {info[1]:.3g})", True, None)
        if status == _DRV_SINGULAR:
            return ("singular tangent in the stress-controlled components", True, None)
        name, rec = K.status_info(status)
        try:
            K.check(status, info, self._props, "kernel")
        except KernelError as err:
            if rec:
                return (f"kernel refused the increment ({name}): {err}", True, err)
            return (f"kernel error ({name}): {err}", False, err)
        return (f"unknown status {status}", False, None)


def run(material, steps: Sequence[Step], p0: float | None = None, stress=None,
        fabric_at: Sequence[int] | str = (), description: str = "", **options):
    """Run ``steps`` from an isotropic state ``p0`` (or a given ``stress``); a Result.

    ``options`` go to :class:`Driver` (tol, max_iter, max_cutbacks, progress).
    """
    drv = Driver(material, p0=p0, stress=stress, **options)
    return drv.run(steps, fabric_at=fabric_at, description=description)
