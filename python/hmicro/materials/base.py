"""What every material shares: the :class:`Material` protocol that the driver, the lab tests
and the hosts rely on, and :class:`MaterialBase`, the part of HModel and MicroDirectional
that reads the kernel's tables (NSTATV, names, layout) and checks the units."""
from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from .. import _units
from ..kernel import api as K
from ..kernel.layouts import Layout, layout_of

__all__ = ["Material", "MaterialBase", "MODEL_ELASTIC", "MODEL_HMICRO", "MODEL_MICRODIR"]

#: Model ids (PROPS(1)) of the kernel's registry (fortran/material/hm_material.f90)
MODEL_ELASTIC = 0
MODEL_HMICRO = 1
MODEL_MICRODIR = 2


@runtime_checkable
class Material(Protocol):
    """What the package needs from a material.

    Attributes
    ----------
    model : int
        The kernel's model id (PROPS(1)).
    ntens : int
        NTENS of the material's natural layout: 4 for a 2D (plane-strain) model, 6 for a 3D
        one; the driver takes 3 (2D) or 6 (3D) step components accordingly.
    ndir : int
        Number of directions.
    p0 : float
        Initial isotropic pressure of the PROPS (compression positive; 0: none).
    props : ndarray
        The PROPS vector.
    nstatv : int
        Number of state variables.
    layout : Layout
        PROPS and STATEV by name (0-based offsets).
    """

    model: int
    ntens: int
    ndir: int
    p0: float

    @property
    def props(self) -> np.ndarray: ...

    @property
    def nstatv(self) -> int: ...

    @property
    def layout(self) -> Layout: ...

    @property
    def prop_names(self) -> list[str]: ...

    def fabric(self, statev: np.ndarray) -> dict[str, np.ndarray]:
        """Per-direction state of a STATEV vector of this material."""
        ...


class MaterialBase:
    """Shared by the material dataclasses (frozen; each declares a ``_nstatv`` field with
    ``init=False`` and the class attributes ``model`` and ``ntens``)."""

    model: int
    ntens: int

    def __post_init__(self) -> None:
        # unit slips warn (hmicro.UnitWarning, docs/driver.md) before the kernel checks PROPS:
        # a radian PHI_G would otherwise be blamed on ALPHA0
        self._check_units(stacklevel=5)
        object.__setattr__(self, "_nstatv", K.nstatv_for(self.props))

    def _check_units(self, stacklevel: int) -> None:
        """Unit-slip warnings of the granular models: angles in radians, kn and kt in
        different units, the pressure against the contact stiffness (a model without contact
        constants overrides this)."""
        _units.check_angles(self, stacklevel=stacklevel)
        _units.check_constants(self, stacklevel=stacklevel)
        if isinstance(self.p0, (int, float)) and self.p0 > 0:
            _units.check_pressure(self, self.p0, stacklevel=stacklevel)

    @property
    def nstatv(self) -> int:
        """Number of state variables (``*DEPVAR``) the UMAT needs."""
        return self._nstatv

    @property
    def layout(self) -> Layout:
        """PROPS and STATEV of this material by name (:class:`~hmicro.kernel.Layout`,
        0-based offsets), from the kernel."""
        return layout_of(self.props)

    #: PROPS names whose constructor keyword is not the lower-case name
    _KEYWORDS: dict[str, str] = {}

    @property
    def props(self) -> np.ndarray:
        """PROPS vector for the UMAT: the value of each of the kernel's PROPS names (the
        constructor's keyword of that name; :meth:`prop_names`), in the kernel's order."""
        return np.array([self.model if n == "MODEL" else
                         getattr(self, self._KEYWORDS.get(n, n.lower()))
                         for n in self._props_names()], dtype=np.float64)

    def _props_names(self) -> list[str]:
        """The PROPS names this material writes (all of the kernel's, unless a model leaves
        optional trailing entries out)."""
        return [row[0] for row in self.prop_table()]

    @classmethod
    def from_props(cls, props: Sequence[float]):
        """The material of a PROPS vector, by the kernel's PROPS names (the constructor's
        keywords are the names in lower case)."""
        kw = {}
        for (name, _unit, _desc), v in zip(cls.prop_table(), props):
            if name != "MODEL":
                kw[cls._KEYWORDS.get(name, name.lower())] = float(v)
        for key in ("ndir", "renew_rule"):
            if key in kw:
                kw[key] = int(kw[key])
        return cls(**kw)

    @classmethod
    def prop_table(cls) -> list[tuple[str, str, str]]:
        """(name, unit, description) of each PROPS entry, from the kernel."""
        return K.prop_table(cls.model)

    @property
    def prop_names(self) -> list[str]:
        """Names of the PROPS entries, from the kernel."""
        return [row[0] for row in self.prop_table()]

    @property
    def statev_names(self) -> list[str]:
        """Names of the state variables, from the kernel."""
        return self.layout.statev_names

    @property
    def two_dimensional(self) -> bool:
        """True for a 2D (plane-strain, NTENS = 4) model."""
        return self.ntens == 4
