"""Stability analysis of material-point responses: second-order work and the symmetric part
of the tangent along a path, response envelopes and the cone of negative second-order work at
a state (Nicot & Darve; paper section 3.2, Fig. 15 and the discussion after it).

Second-order work d2W = dsigma : deps. With Voigt vectors and engineering shear it is the dot
product of the in-plane components (11, 22, 12) for the 2D model, of all six for a 3D one; it
is sign-convention invariant (both factors
change sign together). Normalised: ``d2W / (|dsigma| |deps|)``, the cosine of the angle between
the stress and strain increments.

The symmetric part K^s of the tangent is that of the kernel's consistent DDSDDE restricted to
the in-plane components; the quadratic form deps . K^s . deps is d2W to first order, so K^s
has a negative eigenvalue exactly when some strain direction gives d2W < 0 (for the loading
regime of that increment: the H-model is incrementally nonlinear, the tangent depends on the
direction; the response envelopes below probe every direction with the kernel itself).

Nothing here is constitutive: every stress response comes from the Fortran kernel.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..kernel import api as K

if TYPE_CHECKING:
    from ..driver.point import MaterialPoint
    from ..driver.results import Result

__all__ = ["second_order_work", "tangent_spectrum", "conjugate_stress", "limit_state",
           "response_envelope", "negative_cone"]

_INPLANE = (0, 1, 3)
_ALL3D = (0, 1, 2, 3, 4, 5)


def _components(result):
    """Voigt components of the work: in-plane (11, 22, 12) for the 2D model, all six in 3D."""
    return _ALL3D if np.shape(result["stress"])[1] == 6 else _INPLANE


def second_order_work(result: Result, normalized: bool = True) -> np.ndarray:
    """d2W of each increment along a path (length N - 1, increment k from record k to k+1).

    normalized : ``d2W / (|dsigma| |deps|)`` in [-1, 1]; otherwise dsigma : deps (stress unit).
    """
    comp = list(_components(result))
    ds = np.diff(result["stress"][:, comp], axis=0)
    de = np.diff(result["strain"][:, comp], axis=0)
    w = np.einsum("ij,ij->i", ds, de)
    if not normalized:
        return w
    den = np.linalg.norm(ds, axis=1)*np.linalg.norm(de, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, w/den, 0.0)


def tangent_spectrum(result: Result,
                     components: Sequence[int] | None = None) -> dict[str, np.ndarray]:
    """Smallest eigenvalue and determinant of the symmetric part of DDSDDE at every record.

    components : Voigt indices kept (default: the in-plane 11, 22, 12 for the 2D model, all
    six for a 3D one; ``(0, 1)`` for the normal block of coaxial paths). Returns ``min_eig``,
    ``det`` (stress unit, unit^n) and the eigenvector ``min_vec`` of the smallest eigenvalue
    (over ``components``).
    """
    idx = np.asarray(_components(result) if components is None else components)
    D = result["ddsdde"][:, idx[:, None], idx[None, :]]
    Ks = 0.5*(D + np.transpose(D, (0, 2, 1)))
    vals, vecs = np.linalg.eigh(Ks)
    return {"min_eig": vals[:, 0], "det": np.linalg.det(Ks), "min_vec": vecs[:, :, 0]}


def conjugate_stress(result: Result, R: float) -> np.ndarray:
    """sigma1 + R sigma2, the stress conjugate to eps1 on the path deps2 = R deps1."""
    return result["sigma1"] + R*result["sigma2"]


def limit_state(result: Result, R: float) -> int | None:
    """Record of the peak of sigma1 + R sigma2 (a limit state of the proportional path), or
    None when the conjugate stress is still increasing at the end of the path."""
    c = conjugate_stress(result, R)
    i = int(np.argmax(c))
    if i >= len(c) - 1:
        return None
    return i


def response_envelope(point: MaterialPoint, magnitude: float = 1e-5, ndirs: int = 72,
                      shear: bool = False,
                      beta: Sequence[float] | None = None) -> dict[str, np.ndarray]:
    """Stress responses of a state to strain probes of equal size in all directions.

    The probes are deps = magnitude (cos beta, sin beta) in the (eps_11, eps_22) plane,
    compression positive (``shear=True``: in the (eps_11, gamma_12) plane instead), each
    computed by the kernel from the state of ``point`` (which is not changed). ``beta``
    (rad) gives the probe directions explicitly instead of ``ndirs`` equal steps.

    Returns beta (rad), deps and dsigma (ndirs x 3, soil convention, 11 22 12), the
    normalised second-order work ``d2w`` = ``dsigma.deps/(|dsigma||deps|)`` and ``d2w_unit`` =
    ``dsigma.deps/|deps|^2`` (stress unit).
    """
    if point.ntens != 4:
        raise ValueError("response_envelope probes the plane of the 2D model (NTENS = 4); "
                         "it is not defined for a 3D material point")
    if beta is None:
        beta = np.linspace(0.0, 2*np.pi, ndirs, endpoint=False)
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    ndirs = len(beta)
    props = np.ascontiguousarray(point.material.props, dtype=np.float64)
    deps_soil = np.zeros((ndirs, 3))
    deps_soil[:, 0] = magnitude*np.cos(beta)
    deps_soil[:, 2 if shear else 1] = magnitude*np.sin(beta)
    dsig = np.empty((ndirs, 3))
    s0 = np.asarray(point.stress, dtype=np.float64)
    v0 = np.asarray(point.statev, dtype=np.float64)
    for k in range(ndirs):
        d = np.zeros(4)
        d[list(_INPLANE)] = -deps_soil[k]              # to the UMAT convention
        s = s0.copy()
        v = v0.copy()
        _dd, _n, status, _info = K.update(s, v, d, props, 3, 1)
        if status != 0:
            dsig[k] = np.nan
            continue
        dsig[k] = -(s - s0)[list(_INPLANE)]
    w = np.einsum("ij,ij->i", dsig, deps_soil)
    den = np.linalg.norm(dsig, axis=1)*np.linalg.norm(deps_soil, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        d2w = np.where(den > 0, w/den, 0.0)
    return {"beta": beta, "deps": deps_soil, "dsigma": dsig, "d2w": d2w,
            "d2w_unit": w/magnitude**2, "shear": shear}


def negative_cone(envelope: dict[str, np.ndarray]) -> list[tuple[float, float]]:
    """Angular intervals (deg, [start, end) on the probe grid) where d2W < 0 in a response
    envelope; empty when the second-order work is positive in every probed direction."""
    beta = np.degrees(envelope["beta"])
    neg = envelope["d2w"] < 0
    if not neg.any():
        return []
    n = len(beta)
    step = 360.0/n
    if neg.all():
        return [(0.0, 360.0)]
    start = int(np.argmin(neg))           # a positive direction: intervals do not wrap here
    cones = []
    k = 0
    while k < n:
        i = (start + k) % n
        if neg[i]:
            j = k
            while j < n and neg[(start + j) % n]:
                j += 1
            a = beta[i]
            b = a + (j - k)*step
            cones.append((float(a), float(b)))
            k = j
        else:
            k += 1
    return cones
