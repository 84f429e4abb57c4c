"""Isotropic linear elasticity (MODEL = 0, docs/elastic.md): parameters -> PROPS, from the
kernel's tables. No soil model: an analytic reference for the driver and the FE hosts."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .base import MODEL_ELASTIC, MaterialBase

__all__ = ["Elastic"]


@dataclass(frozen=True)
class Elastic(MaterialBase):
    """Isotropic linear elasticity, sigma = sigma_0 + D deps (the kernel's MODEL = 0).

    Parameters
    ----------
    E : float
        Young's modulus (stress), > 0.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    p0 : float
        Initial isotropic pressure (compression positive), used when the first call's stress
        is zero.

    Use with ``MaterialPoint(mat)`` (NTENS = 6) or ``ntens=4`` (plane strain, axisymmetric).
    """

    E: float
    nu: float
    p0: float = 0.0
    _nstatv: int = field(init=False, repr=False, compare=False)

    model = MODEL_ELASTIC
    ntens = 6
    ndir = 0
    _KEYWORDS = {"E": "E"}

    def _check_units(self, stacklevel: int) -> None:
        """(no contact constants: nothing to compare)"""

    @property
    def shear_modulus(self) -> float:
        """G = E/(2 (1 + nu))."""
        return self.E/(2.0*(1.0 + self.nu))

    @property
    def lame_lambda(self) -> float:
        """lambda = E nu/((1 + nu)(1 - 2 nu))."""
        return self.E*self.nu/((1.0 + self.nu)*(1.0 - 2.0*self.nu))

    def stiffness(self) -> np.ndarray:
        """D (6 x 6, Voigt 11, 22, 33, 12, 13, 23, engineering shear): the closed form the
        kernel's DDSDDE must equal (for tests and hosts)."""
        d = np.zeros((6, 6))
        d[:3, :3] = self.lame_lambda
        d[range(3), range(3)] += 2.0*self.shear_modulus
        d[range(3, 6), range(3, 6)] = self.shear_modulus
        return d

    def fabric(self, statev: np.ndarray) -> dict[str, np.ndarray]:
        """No directions: an empty fabric."""
        return {}
