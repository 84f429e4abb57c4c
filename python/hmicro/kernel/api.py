"""Thin, typed access to the compiled kernel (``hmicro._kernel``): string decoding and
status codes turned into exceptions. No physics here.

This is the one module of the package that imports ``hmicro._kernel`` and ``hmicro._point``
(the C entry of a material point over ``hmicro_update``): every other module reaches the
kernel through the functions below (or :mod:`hmicro.kernel.layouts`, built on them).
"""
from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from .. import _kernel, _point
from .._errors import error_class

__all__ = ["check", "message", "status_info", "prop_table",
           "state_row", "layout_of_props", "model_info", "models",
           "nstatv_for", "alpha0_range", "sphere_rules", "sphere_points", "trial", "trial_into",
           "update", "update_batch", "Point", "compiled_point",
           "mixed_step", "hmodel_fabric", "microdir_fabric", "extension_dir",
           "DRV_NO_CONVERGENCE", "DRV_SINGULAR"]

#: point-driver status codes of the kernel (fortran/driver/hm_pointdriver.f90)
DRV_NO_CONVERGENCE, DRV_SINGULAR = 101, 102


def _str(x) -> str:
    if isinstance(x, bytes):
        x = x.decode("ascii", "replace")
    return str(x).strip()


def status_info(status: int) -> tuple[str, bool]:
    """Name of a status code and whether it is recoverable."""
    name, rec = _kernel.hm_status_info(int(status))
    return _str(name), bool(rec)


def message(status: int, info, props) -> str:
    """The kernel's message for a status code."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    return _str(_kernel.hm_message(int(status), np.asarray(info, dtype=np.float64), props))


def check(status: int, info, props, context: str = "") -> None:
    """Raise the exception matching a non-zero status code."""
    if status == 0:
        return
    name, rec = status_info(status)
    msg = message(status, info, props)
    if context:
        msg = f"{context}: {msg}"
    raise error_class(name)(msg, status, name, rec, info)


def prop_table(model: int) -> list[tuple[str, str, str]]:
    """(name, unit, description) of every PROPS entry of a model, from the kernel's table."""
    return list(_prop_table(int(model)))


@cache
def _prop_table(model: int) -> tuple[tuple[str, str, str], ...]:
    rows = []
    for i in range(1, nprops(model) + 1):
        name, unit, desc = _kernel.hm_prop_info(model, i)
        rows.append((_str(name), _str(unit), _str(desc)))
    return tuple(rows)


def sphere_rules() -> dict[int, int]:
    """Half-sphere direction rules of the kernel: {ndir: polynomial degree}."""
    nr = int(_kernel.hm_sphere_count())
    ndirs, degrees = _kernel.hm_sphere_list(nr)
    return {int(n): int(d) for n, d in zip(ndirs, degrees)}


def sphere_points(ndir: int):
    """(n, t1, t2, w) of the kernel's half-sphere rule with ndir directions: unit directions,
    tangent bases (each 3 x ndir) and weights summing to 1."""
    if int(ndir) not in sphere_rules():
        raise ValueError(f"no half-sphere rule with {ndir} directions; "
                         f"available: {sorted(sphere_rules())}")
    n, t1, t2, w = _kernel.hm_sphere_points(int(ndir))
    return np.array(n), np.array(t1), np.array(t2), np.array(w)


def nstatv_for(props) -> int:
    """Validate PROPS in the kernel and return the state variables they need."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    nstatv, status, info = _kernel.hm_nstatv(props)
    check(status, info, props, "invalid material constants")
    return int(nstatv)


def alpha0_range(phi_g: float) -> tuple[float, float]:
    """Admissible ALPHA0 range (deg) under isotropic stress for a friction angle (deg)."""
    amin, amax = _kernel.hm_alpha0_range(float(phi_g))
    return float(amin), float(amax)


def extension_dir() -> Path:
    """Directory of the compiled extension ``hmicro._kernel`` (in an editable install the
    build directory, where the shared library lies too)."""
    return Path(_kernel.__file__).resolve().parent


#: One UMAT call from a state that is left as it is (``hm_trial``, the f2py entry that
#: :class:`~hmicro.MaterialPoint` takes for what :data:`Point` does not: an increment or a
#: state to convert first): ``trial(stress, statev, dstrain, props, info)`` returns
#: (stress, statev, ddsdde, nsub, status), the first three new arrays; ``info`` (float64,
#: 4 entries, the caller's buffer) receives the details of a refusal for :func:`check`.
#: NTENS = 4 or 6, with NDI = 3 and NSHR = NTENS - 3. The compiled function itself, with no
#: Python wrapper.
trial = _kernel.hm_trial

#: :data:`trial` into the caller's arrays: ``trial_into(stress, statev, dstrain, props, info,
#: stress_out, statev_out, ddsdde_out)`` returns (nsub, status); the three outputs (float64,
#: contiguous, ``ddsdde_out`` Fortran-ordered NTENS x NTENS) are written, none is made.
trial_into = _kernel.hm_trial_into


#: The C entry of a material point (``hmicro._point.Point(props, ntens, nstatv)``, a thin
#: layer over ``hmicro_update``): PROPS, a state (stress, statev, strain, ddsdde) and the outputs
#: of a trial in memory it owns, seen as NumPy views; ``trial(dstrain)``, ``update(dstrain)``,
#: ``commit()``, ``set_state(...)`` on its own state, ``trial_from(stress0, statev0, dstrain)``
#: (the arguments and results of :data:`trial`) and ``trial_into(stress0, statev0, dstrain,
#: stress, ddsdde, statev)`` from a given one. Every call returns the kernel's status; the
#: details of a refusal are in its ``info`` (for :func:`check`). Arguments of another type or
#: size are a TypeError or ValueError before the kernel is called. PROPS are not checked at
#: creation: :func:`compiled_point` does.
Point = _point.Point


def compiled_point(props, ntens: int, nstatv: int | None = None) -> Point:
    """A :data:`Point` for ``props``, validated once by the kernel (ConfigurationError when
    they are not admissible or ``nstatv`` is fewer than the state variables they need;
    default: that number)."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    need = nstatv_for(props)
    nstatv = need if nstatv is None else int(nstatv)
    if nstatv < need:
        raise error_class("NSTATV")(f"compiled_point: nstatv = {nstatv}, the material needs "
                                    f"{need} state variables", 23, "NSTATV", False)
    return Point(props, int(ntens), nstatv)


def update(stress, statev, dstrain, props, ndi: int, nshr: int):
    """One UMAT call in place (``hm_update``): ``stress`` and ``statev`` are updated (left as
    they came in when refused); returns (ddsdde, nsub, status, info)."""
    return _kernel.hm_update(stress, statev, dstrain, props, ndi, nshr)


def _points(a, name: str, npt: int | None = None) -> np.ndarray:
    """``a`` as it is if it is a float64, C-contiguous (npt, n) array (updated in place)."""
    if not (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 2
            and a.flags.c_contiguous and a.flags.writeable):
        raise ValueError(f"{name} must be a writeable, C-contiguous float64 array of shape "
                         f"(npt, n): it is updated in place")
    if npt is not None and a.shape[0] != npt:
        raise ValueError(f"{name} has {a.shape[0]} rows, stress has {npt} (one row a point)")
    return a


def update_batch(props, stress: np.ndarray, statev: np.ndarray, dstrain, ddsdde=None):
    """Many UMAT calls with the same PROPS in one kernel call (``hm_update_batch``, the C entry
    ``hmicro_update_batch``): what does not change between the points (the layout, PROPS, the
    H-model's direction set) is prepared once, and every point is updated exactly as one
    :func:`update` call would update it, bit for bit.

    Parameters
    ----------
    props : array_like
        PROPS, shared by all points.
    stress : numpy.ndarray
        (npt, ntens) float64, C-contiguous: row i is point i's STRESS (tension positive),
        updated in place. NTENS = 4 or 6 (NDI = 3, NSHR = NTENS - 3).
    statev : numpy.ndarray
        (npt, nstatv) float64, C-contiguous: row i is point i's STATEV, updated in place.
    dstrain : array_like
        (npt, ntens): the strain increments (engineering shear).
    ddsdde : numpy.ndarray, optional
        (npt, ntens, ntens) float64, C-contiguous, to write the tangents into (else made).

    Returns
    -------
    ddsdde : numpy.ndarray
        (npt, ntens, ntens): ``ddsdde[i]`` is point i's DDSDDE (the identity where refused); a
        transposed view of the array the kernel fills (Fortran order per point).
    status : numpy.ndarray
        (npt,) int32: 0, or the code of point i's refusal (its stress and state are then as
        they came in; the other points go on). The batch returns no details of a refusal:
        :func:`update` on that point's arrays gives them (its info) for :func:`message`.
    """
    stress = _points(stress, "stress")
    npt, ntens = stress.shape
    statev = _points(statev, "statev", npt)
    de = np.ascontiguousarray(dstrain, dtype=np.float64)
    if de.shape != stress.shape:
        raise ValueError(f"dstrain has shape {de.shape}, stress {stress.shape}")
    if ddsdde is None:
        ddsdde = np.empty((npt, ntens, ntens))
    elif not (isinstance(ddsdde, np.ndarray) and ddsdde.dtype == np.float64
              and ddsdde.shape == (npt, ntens, ntens) and ddsdde.flags.c_contiguous
              and ddsdde.flags.writeable):
        raise ValueError(f"ddsdde must be a writeable, C-contiguous float64 array of shape "
                         f"({npt}, {ntens}, {ntens})")
    # (stress, statev, ddsdde are written in place: one array over another's memory would
    # have the kernel read what it has just written)
    outs = {"stress": stress, "statev": statev, "ddsdde": ddsdde}
    for i, (a, x) in enumerate(outs.items()):
        for b, y in list(outs.items())[:i]:
            if np.may_share_memory(x, y):
                raise ValueError(f"update_batch: {a} and {b} share memory; give separate "
                                 "arrays")
    status = np.zeros(npt, dtype=np.int32)
    if npt > 0:
        _kernel.hm_update_batch(stress.T, statev.T, ddsdde.T, de.T,
                                np.ascontiguousarray(props, dtype=np.float64), status)
    return ddsdde.transpose(0, 2, 1), status


def mixed_step(props, ndi: int, nshr: int, stress, statev, strain, ddsdde, eps0, eps_end,
               sig0, sig_end, codes, nc: int, cmat, g, fa: float, fb: float, n: int,
               tol: float, max_iter: int, ihead, rec_stress, rec_strain, rec_dd, rec_head,
               rec_iter):
    """``n`` increments of a mixed-control step in the kernel's point driver
    (``hm_mixed_step``, fortran/driver/hm_pointdriver.f90). ``stress``, ``statev``, ``strain`` and
    ``ddsdde`` (Fortran order) are updated in place up to the last converged increment, and
    the records of the increments done are written in place: ``rec_stress``, ``rec_strain``
    (ntens x n), ``rec_dd`` (ntens x ntens x n, each DDSDDE transposed), ``rec_head``
    (STATEV at the 1-based indices ``ihead`` after each increment, len(ihead) x n) and
    ``rec_iter`` (int32, n), all Fortran-ordered: views ``a[j:j + n].T`` of row-major record
    arrays (n x ...), in which each DDSDDE then reads as itself. Only the records of the
    increments done are written. Returns (nok, status, info)."""
    return _kernel.hm_mixed_step(props, ndi, nshr, stress, statev, strain, ddsdde, eps0,
                                 eps_end, sig0, sig_end, codes, nc, cmat, g, fa, fb, tol,
                                 max_iter, ihead, rec_stress, rec_strain, rec_dd, rec_head,
                                 rec_iter, n=n)


#: keys of :func:`hmodel_fabric`, in the kernel's order (``hm_fabric``)
HMODEL_FABRIC_KEYS = ("theta", "alpha", "n1", "t1", "n2", "d1", "d2", "regime", "e")


def hmodel_fabric(props, statev, ndir: int) -> dict[str, np.ndarray]:
    """Per-direction state of the H-model (``hm_fabric``): theta, alpha (rad), forces n1,
    t1, n2 (compression positive), d1, d2, regime (0 stick, +1/-1 sliding, 2 open), e."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    *arrays, status = _kernel.hm_fabric(props, statev, int(ndir))
    if status != 0:
        check(status, np.zeros(4), props, "fabric")
    return {k: np.array(v) for k, v in zip(HMODEL_FABRIC_KEYS, arrays)}


def microdir_fabric(props, statev, ndir: int) -> dict[str, np.ndarray]:
    """Per-direction state of the microdirectional model (``hm_md_fabric``): directions n
    (ndir x 3), weights w, scaled forces g (ndir x 3), gn, omega, regime, in_cone."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    n, w, g, gn, om, reg, cone, status = _kernel.hm_md_fabric(props, statev, int(ndir))
    if status != 0:
        check(status, np.zeros(4), props, "fabric")
    return {"n": np.array(n).T, "w": np.array(w), "g": np.array(g).T, "gn": np.array(gn),
            "omega": np.array(om), "regime": np.array(reg), "in_cone": np.array(cone)}


def nprops(model: int) -> int:
    """Number of PROPS entries of a model (``hm_nprops``)."""
    return int(_kernel.hm_nprops(int(model)))


def state_row(model: int, i: int, ndir: int, ncoh: int = 1) -> tuple[str, str, str]:
    """(name, unit, meaning) of STATEV(i) (1-based) from the kernel's table of the model's
    state (``hm_state_info``); names are '' past the last entry."""
    name, unit, desc = _kernel.hm_state_info(int(model), int(i), int(ndir), int(ncoh))
    return _str(name), _str(unit), _str(desc)


def layout_of_props(props) -> tuple[int, int, int]:
    """(nstatv, ndir, ncoh) of the STATEV layout a PROPS vector implies (the kernel validates
    PROPS first: a bad entry raises :class:`~hmicro.ConfigurationError`)."""
    props = np.ascontiguousarray(props, dtype=np.float64)
    nstatv, ndir, ncoh, status, info = _kernel.hm_layout(props)
    check(status, info, props, "invalid material constants")
    return int(nstatv), int(ndir), int(ncoh)


@cache
def model_info(model: int) -> dict:
    """The registry's entry for a model id: ``title``, ``nprops_min``, ``nprops_max``,
    ``nheader`` (named STATEV entries before the per-direction blocks) and ``dims``
    (2: plane strain, 3: 3D); KeyError for an id not in use."""
    title, nmin, nmax, nheader, dims, found = _kernel.hm_model_info(int(model))
    if not found:
        raise KeyError(f"no model with id {model}; models: {models()}")
    return {"title": _str(title), "nprops_min": int(nmin), "nprops_max": int(nmax),
            "nheader": int(nheader), "dims": int(dims)}


def models() -> dict[int, str]:
    """{model id: title} of every model in the kernel's registry."""
    out = {}
    for i in range(int(_kernel.hm_model_id_max()) + 1):
        title, _a, _b, _c, _d, found = _kernel.hm_model_info(i)
        if found:
            out[i] = _str(title)
    return out
