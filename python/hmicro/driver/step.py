"""Loading steps of the material-point driver under mixed strain/stress control
(:class:`Step`): the control letters, the targets and the linear constraints, checked when the
step is made. See :mod:`hmicro.driver.driver` for the conventions and the algorithm."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .. import _options as _opt

__all__ = ["Step", "COMPONENTS", "COMPONENTS_3D", "LAYOUTS"]

#: In-plane components addressed by a 2D step, and their positions in the NTENS = 4 Voigt vector.
COMPONENTS = ("11", "22", "12")
_VOIGT = (0, 1, 3)
_NTENS, _NDI, _NSHR = 4, 3, 1
#: Components addressed by a 3D step (NTENS = 6 Voigt order, positions 0 ... 5).
COMPONENTS_3D = ("11", "22", "33", "12", "13", "23")
_VOIGT_3D = (0, 1, 2, 3, 4, 5)
#: layout by number of step components: (component names, Voigt positions, NTENS, NDI, NSHR)
LAYOUTS = {3: (COMPONENTS, _VOIGT, 4, 3, 1), 6: (COMPONENTS_3D, _VOIGT_3D, 6, 3, 3)}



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
        if len(self.control) not in LAYOUTS or any(c not in "ESF" for c in self.control):
            raise ValueError(f"control must be 3 letters from 'E', 'S', 'F' for components "
                             f"{COMPONENTS} (2D) or 6 for {COMPONENTS_3D} (3D), got "
                             f"{self.control!r}")
        nc = len(self.control)
        names, voigt, ntens, _, _ = LAYOUTS[nc]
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
        return LAYOUTS[len(self.control)][2]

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
