"""The standard laboratory tests on one material point, as driver steps.

Every test starts from the isotropic state ``p0`` (compression positive; the kernel's
closed-form initial state, docs/hmodel.md#initial-state) and returns a :class:`~hmicro.Result`
whose ``meta["test"]`` records the test and its parameters. Strains and stresses are in the
soil convention (compression positive).

* 2D material (the H-model): axial = x1, lateral = x2, plane strain (``drained_biaxial``,
  ``undrained_biaxial``, ``proportional_strain``, ``cyclic``, ``isotropic``, ``oedometer``).
* 3D material (the microdirectional model): axisymmetric tests, axial = x1, lateral = x2 and
  x3, no shear strain (``drained_triaxial``, ``undrained_triaxial``, ``isotropic``,
  ``oedometer``); the results have p = (s1 + 2 s3)/3 and q = s1 - s3.

``fabric_at`` takes axial strains (signed, compression positive) at which the per-direction
fabric is kept (the record closest to each on a strain-controlled branch); the final state is
always kept. Further keyword ``options`` go to :class:`~hmicro.driver.Driver` (``tol``,
``max_iter``, ``max_cutbacks``, ``progress``).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .. import _options as _opt
from ..driver import Driver, Result, Step
from ..materials.base import Material

__all__ = ["isotropic", "drained_biaxial", "undrained_biaxial", "proportional_strain",
           "oedometer", "cyclic", "drained_triaxial", "undrained_triaxial", "run_steps"]


def _p0(material, p0):
    p = material.p0 if p0 is None else p0
    return _opt.real("p0", p, 0.0, allowed="a confining pressure > 0 (compression positive; "
                     "the material's p0 when not given)")


def _is_3d(material) -> bool:
    return material.ntens == 6


def _need_2d(material, test, instead):
    if _is_3d(material):
        raise ValueError(f"{test} is a plane-strain test of a 2D material; "
                         f"{type(material).__name__} is 3D (use {instead})")


def _need_3d(material, test, instead):
    if not _is_3d(material):
        raise ValueError(f"{test} is an axisymmetric test of a 3D material; "
                         f"{type(material).__name__} is 2D (use {instead})")


def _planned_axial(steps: Sequence[Step]) -> np.ndarray:
    """Axial strain planned at each record on 11-strain-controlled steps (NaN elsewhere)."""
    out = [0.0]
    e = 0.0
    for st in steps:
        if st.control[0] == "E" and not st.relative:
            e1 = st.target[0]
            out.extend(e + (e1 - e)*np.arange(1, st.increments + 1)/st.increments)
            e = e1
        else:
            out.extend([np.nan]*st.increments)
            e = np.nan
    return np.asarray(out)


def _fabric_indices(steps, fabric_at) -> list[int]:
    if not fabric_at:
        return []
    if isinstance(fabric_at, str):
        return fabric_at
    planned = _planned_axial(steps)
    idx = []
    for a in fabric_at:
        d = np.abs(planned - float(a))
        if np.all(np.isnan(d)):
            raise ValueError("fabric_at needs an axial-strain-controlled branch")
        idx.append(int(np.nanargmin(d)))
    return idx


def run_steps(material: Material, steps: Sequence[Step], p0: float | None = None,
              fabric_at: Sequence[float] = (), test: dict | None = None, **options) -> Result:
    """Run driver steps from the isotropic state p0; ``fabric_at`` as axial strains."""
    p0 = _p0(material, p0)
    drv = Driver(material, p0=p0, **options)
    name = (test or {}).get("name", "steps")
    res = drv.run(steps, fabric_at=_fabric_indices(steps, fabric_at), description=name)
    res.meta["test"] = dict(test or {"name": name})
    res.meta["test"].setdefault("p0", p0)
    return res


def isotropic(material: Material, p0: float | None = None, p1: float = 400e3, steps: int = 100,
              unload: bool = False, **options) -> Result:
    """Isotropic compression from p0 to p1 (sigma1 = sigma2, and sigma3 for a 3D material; no
    shear strain), optionally unloaded back to p0 in as many increments."""
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    if _is_3d(material):
        st = [Step("SSSEEE", (p1, p1, p1, 0.0, 0.0, 0.0), steps, name="isotropic loading")]
        if unload:
            st.append(Step("SSSEEE", (p0, p0, p0, 0.0, 0.0, 0.0), steps,
                           name="isotropic unloading"))
    else:
        st = [Step("SSE", (p1, p1, 0.0), steps, name="isotropic loading")]
        if unload:
            st.append(Step("SSE", (p0, p0, 0.0), steps, name="isotropic unloading"))
    return run_steps(material, st, p0, test=dict(name="isotropic", p0=p0, p1=p1, steps=steps,
                                                  unload=unload), **options)


def drained_biaxial(material: Material, p0: float | None = None, axial_strain: float = 0.10,
                    steps: int = 1000, extension: bool = False,
                    unload_reload: float | None = None, unload_steps: int | None = None,
                    fabric_at: Sequence[float] = (), **options) -> Result:
    """Drained biaxial test: axial strain control, lateral stress held at p0, no shear.

    Parameters
    ----------
    axial_strain : float
        Final axial strain magnitude (compression; extension if ``extension``).
    steps : int
        Increments of the monotonic loading (the unload-reload cycle adds its own).
    extension : bool
        Axial extension (axial strain decreasing, q going negative) instead of compression.
    unload_reload : float, optional
        Axial strain magnitude at which the sample is unloaded to q = 0 (stress control on
        sigma1) and reloaded (strain control) to ``axial_strain``.
    unload_steps : int, optional
        Increments of the unloading (default steps // 10, at least 10).
    """
    _need_2d(material, "drained_biaxial", "drained_triaxial")
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    sgn = -1.0 if extension else 1.0
    if unload_reload is None:
        st = [Step("ESE", (sgn*axial_strain, p0, 0.0), steps, name="axial loading")]
    else:
        if not 0 < unload_reload < axial_strain:
            raise ValueError("unload_reload must lie between 0 and axial_strain")
        n1 = max(1, int(round(steps*unload_reload/axial_strain)))
        nu = unload_steps or max(10, steps//10)
        st = [Step("ESE", (sgn*unload_reload, p0, 0.0), n1, name="axial loading"),
              Step("SSE", (p0, p0, 0.0), nu, name="unloading to q = 0"),
              Step("ESE", (sgn*axial_strain, p0, 0.0), max(1, steps - n1), name="reloading")]
    test = dict(name="drained_biaxial", p0=p0, axial_strain=axial_strain, steps=steps,
                extension=extension, unload_reload=unload_reload)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


def undrained_biaxial(material: Material, p0: float | None = None, axial_strain: float = 0.05,
                      steps: int = 500, extension: bool = False, fabric_at: Sequence[float] = (),
                      **options) -> Result:
    """Undrained (isochoric) biaxial test: deps_1 + deps_2 = 0, axial strain control."""
    _need_2d(material, "undrained_biaxial", "undrained_triaxial")
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    sgn = -1.0 if extension else 1.0
    st = [Step("EFE", (sgn*axial_strain, 0.0, 0.0), steps, isochoric=True,
               name="isochoric loading")]
    test = dict(name="undrained_biaxial", p0=p0, axial_strain=axial_strain, steps=steps,
                extension=extension)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


def proportional_strain(material: Material, p0: float | None = None, R: float = -1.0,
                        axial_strain: float = 0.05, steps: int = 500,
                        fabric_at: Sequence[float] = (), **options) -> Result:
    """Proportional strain path deps_2 = R deps_1 after isotropic loading (paper Fig. 15);
    R = -1 is the undrained (isochoric) test. The conjugate stress is sigma1 + R sigma2."""
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    st = [Step("EFE", (axial_strain, 0.0, 0.0), steps, proportional=R,
               name=f"proportional R={R:g}")]
    test = dict(name="proportional_strain", p0=p0, R=R, axial_strain=axial_strain,
                steps=steps)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


def oedometer(material: Material, p0: float | None = None, axial_strain: float = 0.01,
              steps: int = 200, unload_to: float | None = None, unload_steps: int | None = None,
              fabric_at: Sequence[float] = (), **options) -> Result:
    """Oedometric compression (lateral strain zero: 22, and 33 for a 3D material), optionally
    unloaded to the axial stress ``unload_to`` (stress control on sigma1, lateral strain still
    zero)."""
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    if _is_3d(material):
        st = [Step("EEEEEE", (axial_strain, 0, 0, 0, 0, 0), steps, name="oedometric loading")]
        if unload_to is not None:
            st.append(Step("SEEEEE", (unload_to, 0, 0, 0, 0, 0), unload_steps or steps,
                           name="oedometric unloading"))
    else:
        st = [Step("EEE", (axial_strain, 0.0, 0.0), steps, name="oedometric loading")]
        if unload_to is not None:
            st.append(Step("SEE", (unload_to, 0.0, 0.0), unload_steps or steps,
                           name="oedometric unloading"))
    test = dict(name="oedometer", p0=p0, axial_strain=axial_strain, steps=steps,
                unload_to=unload_to)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


def cyclic(material: Material, p0: float | None = None, amplitude: float = 0.002,
           cycles: int = 3, steps_per_cycle: int = 200, drained: bool = True,
           fabric_at: Sequence[float] = (), **options) -> Result:
    """Axial-strain cycles 0 -> +a -> -a -> ... -> 0 (``cycles`` full cycles), lateral stress
    held at p0 (drained) or isochoric (undrained)."""
    p0 = _p0(material, p0)
    steps_per_cycle = _opt.whole("steps_per_cycle", steps_per_cycle, 1, _opt.MAX_INCREMENTS)
    q = max(1, steps_per_cycle//4)
    cycles = _opt.whole("cycles", cycles, 1, _opt.MAX_INCREMENTS//(4*q))
    ctl, kw = ("ESE", {}) if drained else ("EFE", {"isochoric": True})
    lat = p0 if drained else 0.0
    st = []
    for c in range(cycles):
        st.append(Step(ctl, (amplitude, lat, 0.0), q, name=f"cycle {c + 1} up", **kw))
        st.append(Step(ctl, (-amplitude, lat, 0.0), 2*q, name=f"cycle {c + 1} down", **kw))
        st.append(Step(ctl, (0.0, lat, 0.0), q, name=f"cycle {c + 1} back", **kw))
    test = dict(name="cyclic", p0=p0, amplitude=amplitude, cycles=cycles,
                steps_per_cycle=steps_per_cycle, drained=drained)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


# ------------------------------------------------------------------ 3D tests --
def drained_triaxial(material: Material, p0: float | None = None, axial_strain: float = 0.10,
                     steps: int = 1000, extension: bool = False,
                     unload_reload: float | None = None, unload_steps: int | None = None,
                     fabric_at: Sequence[float] = (), **options) -> Result:
    """Drained axisymmetric triaxial test of a 3D material: axial strain control on 11,
    lateral stresses sigma_22 = sigma_33 held at p0, no shear strain.

    Parameters as :func:`drained_biaxial`: ``unload_reload`` is the axial strain magnitude at
    which the sample is unloaded to q = 0 (stress control on the three normal stresses, back to
    the isotropic p0) and reloaded (strain control) to ``axial_strain``; ``unload_steps``
    increments for the unloading (default steps // 10, at least 10).
    """
    _need_3d(material, "drained_triaxial", "drained_biaxial")
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    sgn = -1.0 if extension else 1.0
    z = (0.0, 0.0, 0.0)
    if unload_reload is None:
        st = [Step("ESSEEE", (sgn*axial_strain, p0, p0) + z, steps, name="axial loading")]
    else:
        if not 0 < unload_reload < axial_strain:
            raise ValueError("unload_reload must lie between 0 and axial_strain")
        n1 = max(1, int(round(steps*unload_reload/axial_strain)))
        nu = unload_steps or max(10, steps//10)
        st = [Step("ESSEEE", (sgn*unload_reload, p0, p0) + z, n1, name="axial loading"),
              Step("SSSEEE", (p0, p0, p0) + z, nu, name="unloading to q = 0"),
              Step("ESSEEE", (sgn*axial_strain, p0, p0) + z, max(1, steps - n1),
                   name="reloading")]
    test = dict(name="drained_triaxial", p0=p0, axial_strain=axial_strain, steps=steps,
                extension=extension, unload_reload=unload_reload)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)


def undrained_triaxial(material: Material, p0: float | None = None, axial_strain: float = 0.05,
                       steps: int = 500, extension: bool = False,
                       fabric_at: Sequence[float] = (), **options) -> Result:
    """Undrained (isochoric) axisymmetric triaxial test of a 3D material: axial strain
    control, deps_22 = deps_33 and deps_11 + deps_22 + deps_33 = 0 (so eps_3 = -eps_1/2), no
    shear strain."""
    _need_3d(material, "undrained_triaxial", "undrained_biaxial")
    p0 = _p0(material, p0)
    steps = _opt.whole("steps", steps, 1, _opt.MAX_INCREMENTS)
    sgn = -1.0 if extension else 1.0
    st = [Step("EFFEEE", (sgn*axial_strain, 0, 0, 0, 0, 0), steps, isochoric=True,
               constraints=[((0, 1, -1, 0, 0, 0), 0.0)], name="isochoric loading")]
    test = dict(name="undrained_triaxial", p0=p0, axial_strain=axial_strain, steps=steps,
                extension=extension)
    return run_steps(material, st, p0, fabric_at=fabric_at, test=test, **options)
