"""The microdirectional model (MODEL = 2): parameters -> PROPS, from the kernel's tables."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kernel import api as K
from .base import MODEL_MICRODIR, MaterialBase

__all__ = ["MicroDirectional", "PAPER_DENS", "PAPER_LAMBDA"]


@dataclass(frozen=True)
class MicroDirectional(MaterialBase):
    """The microdirectional model (Nicot & Darve, paper section 2): 3D, contacts in every
    direction of the half sphere, affine kinematics (Eq. 4), Coulomb contacts (Eq. 5), an
    evolving fabric and an extinction cone. See docs/microdir.md for the choices made where the
    paper is silent.

    Parameters
    ----------
    kn, kt : float
        Normal and tangential contact stiffness (force/length), Eq. 5.
    phi_g : float
        Contact friction angle (deg).
    theta_e : float
        Half-angle of the extinction cone around the major principal strain direction (deg);
        0 switches the cone off.
    dens : float
        Contact density factor (2 r_g)^2 N_v (1/length), N_v contacts per unit volume: the
        stress scale, E_n = kn*dens. The paper does not give it [choice].
    lam : float
        Fabric rate lambda: d omega/omega = lam * deps_nn (0: no fabric evolution) [choice].
    ndir : int
        Directions on the half sphere: one of :meth:`rules` (Lebedev rules).
    p0, de_sub, de_max : float
        As for :class:`HModel`.

    Use with ``MaterialPoint(mat, ntens=6)`` (or 4 for plane strain/axisymmetric states).
    """

    kn: float
    kt: float
    phi_g: float
    theta_e: float
    dens: float
    lam: float = 0.0
    ndir: int = 151
    p0: float = 0.0
    de_sub: float = 0.0
    de_max: float = 0.0
    _nstatv: int = field(init=False, repr=False, compare=False)

    model = MODEL_MICRODIR
    ntens = 6
    _KEYWORDS = {"LAMBDA": "lam"}

    @classmethod
    def paper_table1(cls, **overrides: float) -> "MicroDirectional":
        """Table 1 of the paper in SI units: kn = 26000 kN/m, kt = 11000 kN/m, phi_g = 10 deg,
        theta_e = 32 deg, p0 = 109 kPa. The contact density factor and the fabric rate are not in
        the paper: dens and lam are this project's calibration [choice, docs/microdir.md]."""
        args = dict(kn=2.6e7, kt=1.1e7, phi_g=10.0, theta_e=32.0, dens=PAPER_DENS,
                    lam=PAPER_LAMBDA, ndir=151, p0=109e3)
        args.update(overrides)
        return cls(**args)

    @staticmethod
    def rules() -> dict[int, int]:
        """Available direction counts and the polynomial degree of each rule."""
        return K.sphere_rules()

    def fabric(self, statev: np.ndarray) -> dict[str, np.ndarray]:
        """Per-direction state of ``statev``: directions ``n`` (ndir x 3), weights ``w``,
        scaled force vectors ``g`` (ndir x 3, stress units, g = 2 r_g N_v F), signed normal
        force ``gn`` (negative: gap), relative density ``omega``, ``regime`` (0 stick,
        1 sliding, 2 open) and ``in_cone`` (fraction of the direction's cell inside the
        extinction cone)."""
        return K.microdir_fabric(self.props, statev, self.ndir)


#: Contact density factor (2 r_g)^2 N_v (1/m) and fabric rate used with Table 1 [choice].
PAPER_DENS = 2.0
PAPER_LAMBDA = 2.0
