"""Thin, typed access to the compiled kernel (``hmicro._kernel``): string decoding and
status codes turned into exceptions. No physics here."""
from __future__ import annotations

import numpy as np

from . import _kernel
from ._errors import error_class

__all__ = ["check", "message", "status_info", "prop_table", "state_name", "nstatv_for",
           "alpha0_range", "sphere_rules", "sphere_points"]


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
    n = int(_kernel.hm_nprops(model))
    rows = []
    for i in range(1, n + 1):
        name, unit, desc = _kernel.hm_prop_info(model, i)
        rows.append((_str(name), _str(unit), _str(desc)))
    return rows


def state_name_coh(i: int, ndir: int, ncoh: int) -> str:
    """Name of STATEV(i) of the H-model with ncoh cohorts per direction (renewal)."""
    return _str(_kernel.hm_state_name_coh(i, ndir, ncoh))


def state_name(i: int, ndir: int, model: int = 1) -> str:
    """Name of STATEV(i) (1-based) of a model for ndir directions."""
    return _str(_kernel.hm_state_name_model(model, i, ndir))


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
