"""One material point driven through the UMAT translation layer of the kernel."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _units
from ..kernel import api as K
from ..materials.base import Material

__all__ = ["MaterialPoint"]

_LAYOUT = {4: (3, 1), 6: (3, 3)}
_trial = K.trial
_trial_into = K.trial_into
_Point = K.Point


class MaterialPoint:
    """A material point: stress, strain and state variables, updated by UMAT calls.

    Conventions are the UMAT's: tension positive, Voigt order 11, 22, 33, 12 (NTENS = 4, plane
    strain) or 11, 22, 33, 12, 13, 23 (NTENS = 6), engineering shear strains.

    Parameters
    ----------
    material : HModel or MicroDirectional
        The material.
    stress : array_like, optional
        Initial stress (tension positive, NTENS components). The hexagons are initialised from
        its in-plane part, as an FE host's geostatic stress would be.
    p0 : float, optional
        Initial isotropic pressure (compression positive, > 0); used when ``stress`` is not
        given. Defaults to the material's ``p0``. A pressure that is not > 0 is refused
        (ValueError): the point never starts from a pressure that was not given.
        An all-zero ``stress`` follows the UMAT rule for hosts without initial conditions:
        the kernel starts from the material's P0 (refused when that is 0).
    ntens : int, optional
        4 (plane strain; axisymmetric for a 3D material) or 6 (3D, or 3D-expanded plane strain
        as CalculiX passes). Default: 4 for the 2D H-model, 6 for a 3D material.

    Raises
    ------
    ConfigurationError, InitialStateError
        When the material or the initial state is not admissible (the kernel's message).
    ValueError
        When neither ``p0`` nor ``stress`` is given and the material's ``p0`` is 0, or when
        ``p0`` is not a positive finite number.

    Warns
    -----
    UnitWarning
        When the pressure and the contact stiffness look like different units (200 typed
        for 200 kPa in Pa, say).
    """

    def __init__(self, material: Material, stress: ArrayLike | None = None,
                 p0: float | None = None, ntens: int | None = None):
        if ntens is None:
            ntens = material.ntens
        if ntens not in _LAYOUT:
            raise ValueError(f"ntens must be 4 or 6, not {ntens}")
        self.material = material
        self.ntens = ntens
        self._ndi, self._nshr = _LAYOUT[ntens]
        self._props = np.ascontiguousarray(material.props, dtype=np.float64)
        if stress is None:
            if p0 is None:
                p = float(material.p0)
                if not p > 0:
                    raise ValueError("MaterialPoint: no initial pressure: give p0 (> 0, "
                                     "compression positive) or stress, or a material with "
                                     f"p0 > 0 ({type(material).__name__}.p0 = {material.p0:g})")
            else:
                try:
                    p = float(p0)
                except (TypeError, ValueError):
                    p = float("nan")
                if isinstance(p0, (bool, str)) or not (p > 0 and np.isfinite(p)):
                    raise ValueError(f"MaterialPoint: p0 = {p0!r} is not a confining "
                                     "pressure: give a finite p0 > 0 (compression positive, "
                                     "in the material's stress unit)")
            stress = np.zeros(ntens)
            stress[:3] = -p
        self.stress = np.array(stress, dtype=np.float64)
        if self.stress.shape != (ntens,):
            raise ValueError(f"stress must have {ntens} components, got shape {self.stress.shape}")
        s = self.stress
        pm = -(float(s[0]) + float(s[1]) + float(s[2]))/3.0    # np.mean's sum and division
        if pm > 0 and pm != material.p0:
            _units.check_pressure(material, pm, "p0", stacklevel=3)
        self.statev = np.zeros(material.nstatv, dtype=np.float64)
        self.strain = np.zeros(ntens, dtype=np.float64)
        self.ddsdde = np.zeros((ntens, ntens), order="F")
        self.nsub = 0
        self._shape = (ntens,)
        self._engine()
        # The first call builds the state from the stress and applies a zero increment.
        self.update(np.zeros(ntens))

    def _engine(self) -> None:
        """The compiled entry of this point (``_c``, hmicro._point over hmicro_update), with
        the kernel's details of a refusal in its ``info`` (``_info``, which the f2py entries
        write too). Its sizes are the point's; a state of another size or type is left to
        the f2py entries (which convert it, or refuse it with the kernel's message)."""
        self._c = _Point(self._props, self.ntens, max(1, self.statev.size))
        self._info = self._c.info

    # ------------------------------------------------------------------- state --
    # The state lives in the compiled entry's memory after an update through it: stress,
    # statev, strain and ddsdde are then made (copied out) when they are first read, once per
    # update, so that an update makes no array for the point itself. An array read or given
    # (point.statev[i] = ..., point.stress = ...) is the state from then on, until the next
    # update: each update leaves new arrays, as a plain attribute would be rebound, and the
    # arrays read before keep their values.
    @property
    def stress(self) -> np.ndarray:
        """Stress (tension positive, NTENS components, Voigt order)."""
        s = self._s
        if s is None:
            s = self._s = self._c.stress.copy()
        return s

    @stress.setter
    def stress(self, value: np.ndarray) -> None:
        self._s = value

    @property
    def statev(self) -> np.ndarray:
        """State variables (STATEV, the material's layout)."""
        s = self._v
        if s is None:
            s = self._v = self._c.statev.copy()
        return s

    @statev.setter
    def statev(self, value: np.ndarray) -> None:
        self._v = value

    @property
    def strain(self) -> np.ndarray:
        """Strain since the start (engineering shear, NTENS components)."""
        s = self._e
        if s is None:
            s = self._e = self._c.strain.copy()
        return s

    @strain.setter
    def strain(self, value: np.ndarray) -> None:
        self._e = value

    @property
    def ddsdde(self) -> np.ndarray:
        """Consistent tangent of the last update (NTENS x NTENS, Fortran order)."""
        s = self._dd
        if s is None:
            s = self._dd = self._c.ddsdde.copy(order="F")
        return s

    @ddsdde.setter
    def ddsdde(self, value: np.ndarray) -> None:
        self._dd = value

    # ------------------------------------------------------------------ updates --
    # The updates call the C entry (self._c, hmicro._point): it checks the increment (float64,
    # NTENS entries, or a list or tuple of numbers) and the arrays of the state that Python
    # holds (float64, contiguous, their sizes; None: the state in its own memory), and calls
    # the kernel with no Python in between. Anything it does not take (an integer or float32
    # increment, a state that is not float64) goes the f2py way (K.trial, hm_trial), which
    # converts it as numpy does or refuses it as before: the same results bit for bit, the
    # same errors.
    def update(self, dstrain: ArrayLike, commit: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """One UMAT call with the Voigt strain increment ``dstrain``.

        Returns
        -------
        stress : ndarray
            New stress (tension positive).
        ddsdde : ndarray
            Consistent tangent d stress / d strain (NTENS x NTENS).

        With ``commit=False`` the point is left unchanged (a trial for Newton iterations).
        Raises a :class:`~hmicro.KernelError` subclass on failure; the point is then unchanged.
        """
        if not commit:
            stress, ddsdde, _statev = self.trial(dstrain)
            return stress, ddsdde
        try:
            status, stress, ddsdde, nsub = self._c.update_from(self._s, self._v, self._e,
                                                               dstrain)
        except (TypeError, ValueError):
            return self._update_f2py(dstrain)
        if status:
            self._refused(status)
        # the state is in the compiled entry's memory now; the caller has its own copies
        self._s = self._v = self._e = self._dd = None
        self.nsub = nsub
        return stress, ddsdde

    def _update_f2py(self, dstrain) -> tuple[np.ndarray, np.ndarray]:
        """update(dstrain) the f2py way (hm_trial), for what the C entry does not take."""
        dstrain = self._dstrain(dstrain)
        stress, statev, ddsdde, nsub, status = _trial(self.stress, self.statev, dstrain,
                                                      self._props, self._info)
        if status:
            self._refused(status)
        self.stress = stress
        self.statev = statev
        self.strain = self.strain + dstrain
        self.ddsdde = ddsdde
        self.nsub = nsub
        # the point keeps these arrays: the caller gets its own
        return stress.copy(), ddsdde.copy(order="K")

    def trial(self, dstrain: ArrayLike, out: tuple[np.ndarray, np.ndarray, np.ndarray] |
              None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Stress, tangent and state after ``dstrain`` without changing the point.

        Parameters
        ----------
        dstrain : array_like
            Voigt strain increment (NTENS components, engineering shear).
        out : tuple of ndarray, optional
            (stress, ddsdde, statev) arrays to write the result into, for loops of many
            trials: float64, contiguous, shapes (NTENS,), (NTENS, NTENS) in Fortran order
            (``np.empty((n, n), order="F")``) and (NSTATV,), sharing no memory with the
            point's own arrays nor with each other. No array is made then (when the call is
            refused they hold the start state). Without ``out`` the three are new arrays.

        Returns
        -------
        stress, ddsdde, statev : ndarray
            The new stress (tension positive), the consistent tangent and the state variables
            (``out`` itself when given).

        See Also
        --------
        compiled : a point whose arrays live in compiled memory, for the fastest loops.
        """
        if out is None:
            try:
                stress, statev, ddsdde, _nsub, status = self._c.trial_from(self._s, self._v,
                                                                           dstrain)
            except (TypeError, ValueError):
                stress, statev, ddsdde, _nsub, status = _trial(self.stress, self.statev,
                                                               self._dstrain(dstrain),
                                                               self._props, self._info)
            if status:
                self._refused(status)
            return stress, ddsdde, statev
        stress, ddsdde, statev = out
        try:
            status = self._c.trial_into(self._s, self._v, dstrain, stress, ddsdde, statev)
        except (TypeError, ValueError):
            status = self._trial_into(dstrain, out)
        if status:
            self._refused(status)
        return out

    def _trial_into(self, dstrain, out) -> int:
        """trial(dstrain, out) the f2py way (hm_trial_into), for what the C entry refuses:
        the errors of a bad ``out`` or ``dstrain``, or the call with a converted increment."""
        stress, ddsdde, statev = out
        arrays = [o for o in out if isinstance(o, np.ndarray)]
        # (the C entry refuses these too, then this way is taken: the check must be made here)
        if any(np.may_share_memory(o, x) for o in arrays for x in (self.stress, self.statev)) or \
                any(np.may_share_memory(a, b) for i, a in enumerate(arrays) for b in arrays[:i]):
            raise ValueError("trial: out must not share memory with the point's own stress "
                             "or statev nor with each other")
        dstrain = self._dstrain(dstrain)
        try:
            _nsub, status = _trial_into(self.stress, self.statev, dstrain, self._props,
                                        self._info, stress, statev, ddsdde)
        except (ValueError, TypeError) as err:
            n = self.ntens
            raise ValueError(f"trial: out must be float64 contiguous arrays (stress ({n},), "
                             f"ddsdde ({n}, {n}) in Fortran order, statev "
                             f"({self.statev.size},)), sharing no memory: {err}") from None
        return status

    def _dstrain(self, dstrain) -> np.ndarray:
        """``dstrain`` as float64 NTENS-vector (ValueError for another shape)."""
        d = np.ascontiguousarray(dstrain, dtype=np.float64)
        if d.shape != self._shape:
            raise ValueError(f"dstrain must have {self.ntens} components, got {d.shape}")
        return d

    def _refused(self, status: int) -> None:
        """Raise the kernel's error for a refused call (the point is unchanged)."""
        K.check(status, self._info.copy(), self._props, "material point update")

    def compiled(self) -> K.Point:
        """This point's state in a compiled point, for loops of many increments.

        The compiled point (:data:`hmicro.kernel.api.Point`) holds PROPS, its own copy of the
        state and the outputs of a trial in memory it owns, seen from Python as NumPy views
        that its calls update in place: ``c.update(dstrain)`` (the state), ``c.trial(dstrain)``
        (``c.trial_stress``, ``c.trial_ddsdde``, ``c.trial_statev``; the state is kept) and
        ``c.commit()`` (the last trial becomes the state). ``dstrain`` is a float64 array or
        a list or tuple of NTENS numbers. No array is made per call and only ``dstrain`` is
        checked: the cheapest way to call the kernel from Python, with the same results bit
        for bit as :meth:`update` and :meth:`trial`.

        Every call returns the kernel's status: 0, or the code of a refusal, after which the
        state is as it was and ``hmicro.kernel.api.check(status, c.info, c.props)`` raises
        the error :meth:`update` would raise. The views stay valid when the compiled point is
        deleted; this point is not changed by it (``set_state(c.stress, c.statev, c.strain,
        c.ddsdde)`` takes its state back).

        Returns
        -------
        hmicro.kernel.api.Point
            The compiled point in this point's state.
        """
        c = K.compiled_point(self._props, self.ntens, self.statev.size)
        c.set_state(self.stress, self.statev, self.strain, self.ddsdde)
        return c

    def set_state(self, stress: ArrayLike, statev: ArrayLike, strain: ArrayLike,
                  ddsdde: ArrayLike | None = None) -> None:
        """Overwrite the point's state (used by drivers to commit a converged trial)."""
        self.stress = np.array(stress, dtype=np.float64)
        self.statev = np.array(statev, dtype=np.float64)
        self.strain = np.array(strain, dtype=np.float64)
        if ddsdde is not None:
            self.ddsdde = np.array(ddsdde)

    def copy(self) -> "MaterialPoint":
        """An independent copy (same material)."""
        new = object.__new__(MaterialPoint)
        new.__dict__.update(self.__dict__)
        for key in ("stress", "statev", "strain", "ddsdde"):
            setattr(new, key, getattr(self, key).copy())
        new._engine()
        new._info[:] = self._info
        return new

    def __getstate__(self) -> dict:
        # the compiled entry is not pickled (it is made again): the state goes as arrays
        state = {k: v for k, v in self.__dict__.items() if k not in ("_c", "_info")}
        state.update(_s=self.stress, _v=self.statev, _e=self.strain, _dd=self.ddsdde)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._engine()

    # -------------------------------------------------------------- observables --
    def _header(self, name: str, what: str) -> float:
        """STATEV entry ``name`` of the material's layout (AttributeError naming ``what``
        when the model has no such entry)."""
        try:
            i = self.material.layout.index(name)
        except KeyError:
            raise AttributeError(f"{what}: the {type(self.material).__name__} state has no "
                                 f"{name} entry") from None
        return float(self.statev[i])

    @property
    def void_ratio(self) -> float:
        """Global void ratio of the hexagon assembly (H-model only; STATEV VOID_RATIO)."""
        return self._header("VOID_RATIO", "void_ratio (the microdirectional model has none: "
                                          "see contact_number)")

    @property
    def contact_number(self) -> float:
        """Microdirectional model: number of contacts relative to the initial state
        (STATEV NCONT)."""
        return self._header("NCONT", "contact_number (microdirectional model only)")

    @property
    def fraction_sliding(self) -> float:
        """Fraction of hexagons whose contact 1 slides (STATEV FRAC_SLIDE)."""
        return self._header("FRAC_SLIDE", "fraction_sliding")

    @property
    def fraction_open(self) -> float:
        """Fraction of hexagons with an open contact, carrying no force (STATEV FRAC_OPEN)."""
        return self._header("FRAC_OPEN", "fraction_open")

    def fabric(self) -> dict[str, np.ndarray]:
        """Per-direction state (the material's :meth:`fabric` of the point's STATEV).

        H-model: ``theta`` and ``alpha`` (rad), forces ``n1``, ``t1``, ``n2`` (compression
        positive), branch lengths ``d1``, ``d2``, ``regime`` (0 stick, +1/-1 sliding, 2 open)
        and hexagon void ratio ``e``.

        Microdirectional model: directions ``n`` (ndir x 3), weights ``w``, scaled force
        vectors ``g`` (ndir x 3, stress units, g = 2 r_g N_v F), signed normal force ``gn``
        (negative: gap), relative density ``omega``, ``regime`` (0 stick, 1 sliding, 2 open)
        and ``in_cone`` (fraction of the direction's cell inside the extinction cone)."""
        return self.material.fabric(self.statev)

    def __repr__(self) -> str:
        return f"MaterialPoint({self.material!r}, stress={self.stress.tolist()})"
