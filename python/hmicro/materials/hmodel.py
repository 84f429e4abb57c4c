"""Material definitions: parameters -> PROPS, NSTATV and names, read from the kernel's tables."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _kernelapi as K
from . import _units

__all__ = ["HModel", "MicroDirectional", "MODEL_HMICRO", "MODEL_MICRODIR"]

MODEL_HMICRO = 1
MODEL_MICRODIR = 2


@dataclass(frozen=True)
class HModel:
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

    Notes
    -----
    Any consistent units: SI (N/m, m, Pa) or the paper's (kN/m, m, kPa).
    With ``lambda_h = alpha_birth = 0`` PROPS has the paper model's 10 entries.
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
    _nstatv: int = field(init=False, repr=False, compare=False)

    model = MODEL_HMICRO

    def __post_init__(self):
        # unit slips warn (hmicro.UnitWarning, docs/driver.md) before the kernel checks PROPS:
        # a radian PHI_G would otherwise be blamed on ALPHA0
        _units.check_angles(self, stacklevel=4)
        _units.check_constants(self, stacklevel=4)
        if isinstance(self.p0, (int, float)) and self.p0 > 0:
            _units.check_pressure(self, self.p0, stacklevel=4)
        object.__setattr__(self, "_nstatv", K.nstatv_for(self.props))

    @classmethod
    def paper_table2(cls, **overrides) -> "HModel":
        """Table 2 of the paper in SI units: kn = 1000 kN/m, kt = 500 kN/m, phi_g = 20 deg,
        alpha0 = 42.8 deg; rg = 1 mm [choice: the paper gives no grain size,
        docs/hmodel.md#length-scale]."""
        args = dict(kn=1.0e6, kt=5.0e5, phi_g=20.0, alpha0=42.8, rg=1.0e-3, ndir=90, p0=200e3)
        args.update(overrides)
        return cls(**args)

    @property
    def props(self) -> np.ndarray:
        """PROPS vector for the UMAT (see :meth:`prop_names`)."""
        base = [self.model, self.kn, self.kt, self.phi_g, self.alpha0, self.rg,
                self.ndir, self.p0, self.de_sub, self.de_max]
        # the paper model keeps its 10 entries (decks unchanged); renewal adds PROPS 11, 12
        if self.lambda_h != 0 or self.alpha_birth != 0:
            base += [self.lambda_h, self.alpha_birth]
        return np.array(base, dtype=np.float64)

    @property
    def ncoh(self) -> int:
        """Cohorts of hexagons per direction in STATEV (1 without renewal)."""
        return 1 if self.nstatv == 7 + 5*self.ndir else (self.nstatv - 7)//(6*self.ndir)

    @property
    def nstatv(self) -> int:
        """Number of state variables (``*DEPVAR``) the UMAT needs."""
        return self._nstatv

    @staticmethod
    def prop_table() -> list[tuple[str, str, str]]:
        """(name, unit, description) of each PROPS entry, from the kernel."""
        return K.prop_table(MODEL_HMICRO)

    @property
    def prop_names(self) -> list[str]:
        return [row[0] for row in self.prop_table()]

    @property
    def statev_names(self) -> list[str]:
        """Names of the state variables, from the kernel."""
        if self.ncoh > 1:
            return [K.state_name_coh(i, self.ndir, self.ncoh) for i in range(1, self.nstatv + 1)]
        return [K.state_name(i, self.ndir) for i in range(1, self.nstatv + 1)]

    def alpha0_range(self) -> tuple[float, float]:
        """ALPHA0 range (deg) with admissible forces under isotropic stress."""
        return K.alpha0_range(self.phi_g)

    @property
    def two_dimensional(self) -> bool:
        return True


@dataclass(frozen=True)
class MicroDirectional:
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

    def __post_init__(self):
        # unit slips warn (hmicro.UnitWarning, docs/driver.md) before the kernel checks PROPS:
        # a radian PHI_G would otherwise be blamed on ALPHA0
        _units.check_angles(self, stacklevel=4)
        _units.check_constants(self, stacklevel=4)
        if isinstance(self.p0, (int, float)) and self.p0 > 0:
            _units.check_pressure(self, self.p0, stacklevel=4)
        object.__setattr__(self, "_nstatv", K.nstatv_for(self.props))

    @classmethod
    def paper_table1(cls, **overrides) -> "MicroDirectional":
        """Table 1 of the paper in SI units: kn = 26000 kN/m, kt = 11000 kN/m, phi_g = 10 deg,
        theta_e = 32 deg, p0 = 109 kPa. The contact density factor and the fabric rate are not in
        the paper: dens and lam are this project's calibration [choice, docs/microdir.md]."""
        args = dict(kn=2.6e7, kt=1.1e7, phi_g=10.0, theta_e=32.0, dens=PAPER_DENS,
                    lam=PAPER_LAMBDA, ndir=151, p0=109e3)
        args.update(overrides)
        return cls(**args)

    @property
    def props(self) -> np.ndarray:
        """PROPS vector for the UMAT (see :meth:`prop_names`)."""
        return np.array([self.model, self.kn, self.kt, self.phi_g, self.theta_e, self.dens,
                         self.lam, self.ndir, self.p0, self.de_sub, self.de_max],
                        dtype=np.float64)

    @property
    def nstatv(self) -> int:
        """Number of state variables (``*DEPVAR``) the UMAT needs."""
        return self._nstatv

    @staticmethod
    def prop_table() -> list[tuple[str, str, str]]:
        """(name, unit, description) of each PROPS entry, from the kernel."""
        return K.prop_table(MODEL_MICRODIR)

    @property
    def prop_names(self) -> list[str]:
        return [row[0] for row in self.prop_table()]

    @property
    def statev_names(self) -> list[str]:
        """Names of the state variables, from the kernel."""
        return [K.state_name(i, self.ndir, MODEL_MICRODIR) for i in range(1, self.nstatv + 1)]

    @staticmethod
    def rules() -> dict[int, int]:
        """Available direction counts and the polynomial degree of each rule."""
        return K.sphere_rules()

    @property
    def two_dimensional(self) -> bool:
        return False


#: Contact density factor (2 r_g)^2 N_v (1/m) and fabric rate used with Table 1 [choice].
PAPER_DENS = 2.0
PAPER_LAMBDA = 2.0
