"""The H-microdirectional model (MODEL = 1): parameters -> PROPS, from the kernel's tables."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kernel import api as K
from .base import MODEL_HMICRO, MaterialBase

__all__ = ["HModel"]


@dataclass(frozen=True)
class HModel(MaterialBase):
    """The H-microdirectional model (Nicot & Darve, 2D, plane strain).

    Parameters
    ----------
    kn, kt : float
        Normal and tangential contact stiffness (force/length), Eqs 17-19.
    phi_g : float
        Contact friction angle (deg).
    alpha0 : float
        Initial opening angle of the hexagons (deg); dense for small, loose for large values
        (below 60 deg). Must make the initial forces admissible, see :meth:`alpha0_range`.
    rg : float
        Grain radius (length). Sets the free contact length 2 rg and the layer thickness
        2 rg, hence the ratio kn / (p rg) that governs the response (docs/hmodel.md#length-scale).
    ndir : int
        Number of hexagon directions over [0, pi).
    p0 : float
        Initial isotropic pressure (stress, compression positive), used by a UMAT whose first
        call brings a zero STRESS.
    de_sub : float
        Largest strain sub-increment inside one call (0: kernel default 1e-2).
    de_max : float
        Largest strain increment accepted (larger: cutback); 0: kernel default 0.05.
    lambda_h : float
        Hexagon renewal rate (beyond the paper, docs/critical_state.md): along each direction
        d omega/omega = lambda_h deps_nn. 0 (the default) is the paper model.
    alpha_birth : float
        Opening angle (deg) of the hexagons born in contractive directions when lambda_h > 0;
        0: the angle of a just-touching hexagon as dense as the hexagons carrying force.
    renew_rule : int
        Renewal rule when lambda_h > 0 (docs/critical_state.md#birth-rules-tried), the sum of
        1 (births at the angle of a just-touching hexagon at the packing's void ratio,
        (1 + e0) exp(-eps_v) - 1, which STATEV 4 then holds; needs alpha_birth = 0), 2 (in
        dilative directions the open hexagons are lost first) and 4 (with 1 only: the births
        carry the mean stress of the start of the increment instead of just touching, at the
        angle where the loaded hexagon has the packing's void ratio); 0 (the default) is
        none: 0, 1, 2, 3, 5 or 7.

    Notes
    -----
    Any consistent units: SI (N/m, m, Pa) or the paper's (kN/m, m, kPa).
    With ``lambda_h = alpha_birth = 0`` PROPS has the paper model's 10 entries, with
    ``renew_rule = 0`` 12.
    """

    kn: float
    kt: float
    phi_g: float
    alpha0: float
    rg: float = 1.0e-3
    ndir: int = 90
    p0: float = 0.0
    de_sub: float = 0.0
    de_max: float = 0.0
    lambda_h: float = 0.0
    alpha_birth: float = 0.0
    renew_rule: int = 0
    _nstatv: int = field(init=False, repr=False, compare=False)

    model = MODEL_HMICRO
    ntens = 4

    @classmethod
    def paper_table2(cls, **overrides: float) -> "HModel":
        """Table 2 of the paper in SI units: kn = 1000 kN/m, kt = 500 kN/m, phi_g = 20 deg,
        alpha0 = 42.8 deg; rg = 1 mm [choice: the paper gives no grain size,
        docs/hmodel.md#length-scale]."""
        args = dict(kn=1.0e6, kt=5.0e5, phi_g=20.0, alpha0=42.8, rg=1.0e-3, ndir=90, p0=200e3)
        args.update(overrides)
        return cls(**args)

    def _props_names(self) -> list[str]:
        # the paper model keeps its 10 entries (decks unchanged); renewal adds LAMBDA_H and
        # ALPHA_BIRTH
        names = [row[0] for row in self.prop_table()]
        if self.renew_rule == 0:
            names = [n for n in names if n != "RENEW_RULE"]
            if self.lambda_h == 0 and self.alpha_birth == 0:
                names = [n for n in names if n not in ("LAMBDA_H", "ALPHA_BIRTH")]
        return names

    @property
    def ncoh(self) -> int:
        """Cohorts of hexagons per direction in STATEV (1 without renewal)."""
        return self.layout.ncoh

    def alpha0_range(self) -> tuple[float, float]:
        """ALPHA0 range (deg) with admissible forces under isotropic stress."""
        return K.alpha0_range(self.phi_g)

    def fabric(self, statev: np.ndarray) -> dict[str, np.ndarray]:
        """Per-direction state of ``statev``: ``theta`` and ``alpha`` (rad), forces ``n1``,
        ``t1``, ``n2`` (compression positive), branch lengths ``d1``, ``d2``, ``regime``
        (0 stick, +1/-1 sliding, 2 open) and hexagon void ratio ``e``."""
        return K.hmodel_fabric(self.props, statev, self.ndir)


