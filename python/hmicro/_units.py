"""Unit-slip warnings: values that are almost certainly in the wrong unit.

Unit mistakes are the commonest error in geotechnical input: an angle in radians where degrees
are asked, a pressure in kPa typed as a number of Pa, a stiffness in kN/m beside pressures in
Pa, a grain radius in mm typed as metres. The kernel refuses only what is impossible; a
radian friction angle is possible (0.35 deg) and gives a material 1000 times too weak, which
the kernel then blames on ALPHA0. These checks warn (:class:`~hmicro.UnitWarning`) before the
kernel is called, naming the likely unit. No physics here: only orders of magnitude.

Rules (documented in docs/driver.md, "Unit checks"):

* an angle in degrees (PHI_G, ALPHA0, THETA_E) with 0 < value < 1.6 looks like radians
  (pi/2 = 1.571 rad; no sand has a contact friction angle or an opening angle below 1.6 deg);
* kt/kn below 1/200 or above 200 looks like kn and kt in different units (N/m and kN/m);
  DE_SUB or DE_MAX above 1 (a strain of 100 %) looks like a percentage;
* the stiffness number of the contacts against the pressure, kn / (2 rg p) for the H-model and
  kn DENS / p for the microdirectional model, more than a factor 400 away from the paper's
  calibration (2500 for Table 2 at 200 kPa, 477 for Table 1 at 109 kPa) means a pressure, a
  stiffness or a length in another unit than the others (kPa typed as Pa gives a factor 1000).
"""
from __future__ import annotations

import math
import warnings

from ._errors import UnitWarning

__all__ = ["check_angles", "check_constants", "check_pressure", "UnitWarning"]

#: largest value that looks like radians for an angle given in degrees (pi/2 = 1.571)
RADIAN_LIMIT = 1.6
#: factor away from the paper's stiffness number beyond which the units look mixed
RATIO_FACTOR = 400.0
#: kt/kn beyond this factor either way looks like kn and kt in different units
KT_KN_FACTOR = 200.0
#: stiffness number of the paper's calibrations: Table 2 (H-model) and Table 1 (3D model)
PAPER_RATIO = {1: 1.0e6/(2*1.0e-3*200.0e3), 2: 2.6e7*2.0/109.0e3}


def _warn(msg: str, stacklevel: int) -> None:
    warnings.warn(msg, UnitWarning, stacklevel=stacklevel + 1)


def check_angles(material, stacklevel: int = 2) -> None:
    """Warn for angles (deg) that look like radians."""
    names = ("phi_g", "alpha0") if material.model == 1 else ("phi_g", "theta_e")
    for name in names:
        v = getattr(material, name)
        try:
            v = float(v)
        except (TypeError, ValueError):
            continue
        if 0.0 < v < RADIAN_LIMIT:
            _warn(f"{name} = {v:g} looks like radians ({v:g} rad = {math.degrees(v):.1f} deg); "
                  f"{name.upper()} is in degrees, e.g. {name} = {math.degrees(v):.1f}",
                  stacklevel + 1)


def check_constants(material, stacklevel: int = 2) -> None:
    """Warn for kn and kt in visibly different units, and strain limits in percent."""
    try:
        kn, kt = float(material.kn), float(material.kt)
    except (TypeError, ValueError):
        kn = kt = float("nan")
    if kn > 0 and kt > 0 and not (1.0/KT_KN_FACTOR <= kt/kn <= KT_KN_FACTOR):
        _warn(f"kt/kn = {kt/kn:.3g} (kn = {kn:g}, kt = {kt:g}): contact stiffness ratios lie "
              f"near 0.1 to 1 (Table 2: 0.5); kn and kt look like different units (N/m and "
              f"kN/m?)", stacklevel + 1)
    for name in ("de_sub", "de_max"):
        try:
            v = float(getattr(material, name))
        except (TypeError, ValueError, AttributeError):
            continue
        if v > 1.0:
            _warn(f"{name} = {v:g} looks like a percentage: strains are dimensionless "
                  f"({v:g} % is {name} = {v/100:g})", stacklevel + 1)


def stiffness_number(material, p: float) -> float:
    """kn / (2 rg p) (H-model) or kn DENS / p (microdirectional model)."""
    if material.model == 1:
        return float(material.kn)/(2.0*float(material.rg)*p)
    return float(material.kn)*float(material.dens)/p


def check_pressure(material, p: float, what: str = "p0", stacklevel: int = 2) -> None:
    """Warn when the pressure p and the contact stiffness are in visibly different units."""
    try:
        p = float(p)
        r = stiffness_number(material, p)
    except (TypeError, ValueError, ZeroDivisionError, AttributeError):
        return
    if not (p > 0 and math.isfinite(r) and r > 0):
        return
    ref = PAPER_RATIO[material.model]
    if material.model == 1:
        form = f"kn/(2 rg {what}) = {r:.3g} (kn = {material.kn:g}, rg = {material.rg:g})"
        table = "Table 2"
    else:
        form = f"kn*dens/{what} = {r:.3g} (kn = {material.kn:g}, dens = {material.dens:g})"
        table = "Table 1"
    def plausible(x):
        return ref/RATIO_FACTOR <= x <= ref*RATIO_FACTOR

    if r > RATIO_FACTOR*ref:
        if p < 1.0e3 and plausible(r/1e3):
            likely = (f"{what} = {p:g} looks like kPa typed as Pa: {p:g} kPa is "
                      f"{what} = {p*1e3:g} Pa")
        elif p < 1.0e3 and plausible(r/1e6):
            likely = (f"{what} = {p:g} looks like MPa typed as Pa: {p:g} MPa is "
                      f"{what} = {p*1e6:g} Pa")
        elif p < 1.0e3:
            likely = "the pressure is far too small for the contact stiffness"
        else:
            likely = ("the stiffness looks too large for the pressure: kn in N/mm typed as "
                      "N/m, or a pressure in kPa or MPa beside a stiffness in N/m")
    elif r < ref/RATIO_FACTOR:
        if material.model == 1 and float(material.rg) >= 0.05:
            likely = (f"rg = {material.rg:g} looks like millimetres typed as metres "
                      f"(rg = {material.rg:g} mm is {float(material.rg)*1e-3:g} m)")
        elif p >= 1.0e3:
            likely = ("kn looks like kN/m beside a pressure in Pa "
                      f"(kn = {material.kn:g} kN/m is {float(material.kn)*1e3:g} N/m)")
        else:
            likely = "the pressure looks too large for the stiffness (mixed units)"
    else:
        return
    _warn(f"{what} = {p:g}: the stiffness number {form} is more than {RATIO_FACTOR:g} times "
          f"away from the paper's {table} ({ref:.0f}); {likely}. Use one consistent unit "
          f"system: SI (N/m, m, Pa) or kN/m, m, kPa", stacklevel + 1)
