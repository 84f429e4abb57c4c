"""Reading ccx's .dat output into arrays and into the driver's Result."""
from __future__ import annotations

import os
import re

import numpy as np

from ...driver.results import STATE_QUANTITIES, Result
from ...kernel.layouts import header_index
from ...materials import MODEL_HMICRO

#: the Result quantities the decks' SDV output gives (the H-model's header), in column order
_HMODEL_STATE = ("void_ratio", "fraction_sliding", "fraction_open")

__all__ = ["read_dat", "dat_result", "specimen_response"]

_BLOCK_RE = re.compile(r"^\s*(stresses|strains|internal state variables|total force|"
                       r"kinetic energy)\s*\("
                       r"[^)]*\)\s*for set\s+(\S+)\s+and time\s+(\S+)", re.I)


def read_dat(path: str | os.PathLike) -> dict:
    """Parse the ``*EL PRINT`` (S, E, SDV) and ``*NODE PRINT, TOTALS=ONLY`` (RF) blocks of a ccx .dat.

    Returns a dict: ``time`` [ninc]; ``stress``, ``strain`` [ninc, npoint, 6] (ccx's order
    11, 22, 33, 12, 13, 23, tension positive, strain shear as ccx prints it: tensor
    components); ``sdv`` [ninc, npoint, nstatv] if printed; ``points`` [npoint, 2] (element,
    integration point); ``rf_total`` [ninc, 3] if printed. Only the last step's blocks of
    one element set are expected (the decks of this module)."""
    blocks: dict[str, dict[float, list]] = {}
    cur = None
    with open(path) as fh:
        for line in fh:
            m = _BLOCK_RE.match(line)
            if m:
                cur = blocks.setdefault(m.group(1).lower(), {}).setdefault(float(m.group(3)), [])
                continue
            tok = line.split()
            if not tok or cur is None:
                continue
            if len(tok) >= 2 and tok[0].isdigit() and tok[1].isdigit():
                cur.append([int(tok[0]), int(tok[1])] + [float(x) for x in tok[2:]])
            else:
                try:
                    vals = [float(x) for x in tok]
                except ValueError:
                    cur = None
                    continue
                if cur and isinstance(cur[-1][0], int):
                    cur[-1].extend(vals)              # continuation of a point's SDV line
                else:
                    cur.append(vals)                  # e.g. a 'total force' line
    out: dict = {}
    times = sorted(blocks.get("stresses", {}))
    out["time"] = np.array(times)
    if "stresses" in blocks:
        st = [blocks["stresses"][t] for t in times]
        out["points"] = np.array([r[:2] for r in st[0]], dtype=int)
        out["stress"] = np.array([[r[2:8] for r in inc] for inc in st])
    if "strains" in blocks:
        out["strain"] = np.array([[r[2:8] for r in blocks["strains"][t]] for t in times])
    if "internal state variables" in blocks:
        out["sdv"] = np.array([[r[2:] for r in blocks["internal state variables"][t]]
                               for t in times])
    if "kinetic energy" in blocks:
        out["elke"] = np.array([[r[1] for r in blocks["kinetic energy"][t]] for t in times])
    if "total force" in blocks:
        out["rf_total"] = np.array([blocks["total force"][t][0] for t in times])
    return out


def dat_result(dat: dict | str | os.PathLike, points=None, p0: float | None = None,
               material=None):
    """The drained biaxial result of a ccx run as the Python driver's :class:`~hmicro.Result`,
    so that the two plot on one figure: ``time``, ``axial_strain``, ``lateral_strain``,
    ``volumetric_strain``, ``sigma1`` (axial), ``sigma2`` (lateral), ``p``, ``q``,
    ``void_ratio`` (if SDV printed), ... in soil convention (compression positive), and the raw
    Voigt ``stress`` and ``strain`` in the driver's layout (NTENS = 4, tension positive,
    engineering shear, axial first). The decks load along x2, so ccx's 22 is the driver's 11.
    Values are the mean over the integration points ``points`` (indices into dat['points'],
    default all), with the initial state (time 0: stress -p0, zero strain) prepended when
    ``p0`` is given."""

    if not isinstance(dat, dict):
        dat = read_dat(dat)
    sel = slice(None) if points is None else np.asarray(points)
    stress6 = dat["stress"][:, sel].mean(axis=1)
    strain6 = dat["strain"][:, sel].mean(axis=1).copy()
    strain6[:, 3:] *= 2.0                                     # tensor -> engineering shear
    time = dat["time"]
    # the H-model's recorded STATEV (VOID_RATIO, FRAC_SLIDE, FRAC_OPEN), by name
    names = list(STATE_QUANTITIES[q] for q in _HMODEL_STATE)
    hdr = np.full((len(time), len(names)), np.nan)
    if "sdv" in dat:
        hdr = dat["sdv"][:, sel, [header_index(MODEL_HMICRO, n) for n in names]].mean(axis=1)
    if p0 is not None:
        stress6 = np.vstack([np.array([-p0, -p0, -p0, 0, 0, 0], dtype=float), stress6])
        strain6 = np.vstack([np.zeros(6), strain6])
        time = np.concatenate([[0.0], time])
        hdr = np.vstack([np.full(len(names), np.nan), hdr])
    order = [1, 0, 2, 3]                                       # ccx (x2 axial) -> driver
    stress, strain = stress6[:, order], strain6[:, order]
    n = len(time)
    meta = {"source": "calculix", "description": "ccx .dat output, mean over points",
            "ntens": 4, "p0": p0}
    if material is not None:
        res = Result.from_records(material, stress, strain, np.full((n, 4, 4), np.nan), hdr,
                                  np.zeros(n, dtype=int), np.zeros(n, dtype=int),
                                  np.zeros(n, dtype=int), {}, meta)
    else:
        s, e = -stress, -strain
        res = Result({"axial_strain": e[:, 0], "lateral_strain": e[:, 1],
                      "shear_strain": e[:, 3], "volumetric_strain": e[:, 0] + e[:, 1],
                      "sigma1": s[:, 0], "sigma2": s[:, 1], "sigma3": s[:, 2],
                      "sigma12": s[:, 3], "p": 0.5*(s[:, 0] + s[:, 1]), "q": s[:, 0] - s[:, 1],
                      **{q: hdr[:, c] for c, q in enumerate(_HMODEL_STATE)},
                      "stress": stress, "strain": strain}, meta)
    res.data["time"] = np.asarray(time)
    res.units["time"] = "s"
    res.descriptions["time"] = "ccx step time"
    return res


def specimen_response(dat: dict | str | os.PathLike, width: float, height: float,
                      axial_strain: float, duration: float, p0: float) -> dict:
    """Global response and non-homogeneity of a :func:`specimen_explicit_deck` run, one row
    per printed frame with the initial state first (soil convention, compression positive):

    ``axial_strain`` (platen shortening / height), ``sigma1`` (top platen reaction / width,
    per unit thickness), ``kinetic_energy`` (sum of ELKE), ``work`` (of the top platen:
    width*height times the integral of sigma1 d(axial_strain), trapezoidal),
    ``cv_axial_stress`` (std/mean over the
    integration points of the axial stress) and ``cv_shear_increment`` (std/mean over the
    points of the increment, since the previous frame, of the in-plane maximum shear strain
    sqrt((de11 - de22)^2 + dg12^2); NaN in the first row): where the deformation
    concentrates (dead zones under rough platens, a sheared centre), this grows."""
    if not isinstance(dat, dict):
        dat = read_dat(dat)
    t = np.concatenate([[0.0], dat["time"]])
    tr = 0.1*duration                                         # the deck's speed ramp
    ea = axial_strain*np.where(t < tr, t**2/(2*tr), t - 0.5*tr)/(duration - 0.5*tr)
    s1 = np.concatenate([[p0], -dat["rf_total"][:, 1]/width])
    ke = np.concatenate([[0.0], dat["elke"].sum(axis=1)]) if "elke" in dat else None
    stress = dat["stress"]
    strain = np.concatenate([np.zeros((1,) + dat["strain"].shape[1:]), dat["strain"]])
    strain[..., 3:] *= 2.0                                    # tensor -> engineering shear
    de = np.diff(strain, axis=0)
    g = np.sqrt((de[..., 0] - de[..., 1])**2 + de[..., 3]**2)
    cvg = np.concatenate([[np.nan], g.std(axis=1)/g.mean(axis=1)])
    sax = -stress[..., 1]
    cvs = np.concatenate([[0.0], sax.std(axis=1)/sax.mean(axis=1)])
    work = np.concatenate([[0.0], np.cumsum(0.5*(s1[1:] + s1[:-1])*np.diff(ea))])
    work *= width*height
    out = {"time": t, "axial_strain": ea, "sigma1": s1, "work": work,
           "cv_axial_stress": cvs, "cv_shear_increment": cvg}
    if ke is not None:
        out["kinetic_energy"] = ke
    return out
