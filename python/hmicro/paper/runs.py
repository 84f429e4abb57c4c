"""The runs of the paper's sections 2 (the microdirectional model, Table 1, 3D) and 3.2 (the
H-model, Table 2, 2D), and the numbers extracted from them. Every number comes from the
driver and the kernel; nothing is fitted (DENS and LAMBDA of Table 1 are the documented
calibration of docs/microdir.md, not refitted here). Tables: :mod:`hmicro.paper.tables`;
figures: :mod:`hmicro.paper.figures`."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import lab
from .._errors import UnitWarning
from ..analysis import stability as stab
from ..driver.point import MaterialPoint
from ..materials import HModel, MicroDirectional

__all__ = ["compute", "critical_R", "PaperRuns", "FIG15_R", "PRESSURES", "compute_section2",
           "Section2Runs", "TABLE1_PRESSURES", "UNDRAINED_THETA", "phi_mobilised",
           "phi_triaxial", "dilatancy_angle"]

#: R values of the proportional strain paths of Fig. 15 (the paper does not list its own).
FIG15_R = (-1.0, -1.2, -1.4, -1.5, -1.7, -2.0, -2.5)
PRESSURES = (100e3, 200e3, 300e3, 400e3)


@dataclass
class PaperRuns:
    """Results of every run of section 3.2 and the numbers extracted from them."""
    material: HModel
    runs: dict = field(default_factory=dict)
    numbers: dict = field(default_factory=dict)
    fig8: dict = field(default_factory=dict)
    section2: "Section2Runs | None" = None


def phi_mobilised(q, p):
    """Mobilised friction angle (deg) in 2D: sin phi = (s1 - s2)/(s1 + s2) = q/(2p) (Eq. 25)."""
    return np.degrees(np.arcsin(np.clip(np.asarray(q)/(2*np.asarray(p)), -1, 1)))


def dilatancy_angle(res, at: float) -> float:
    """Dilatancy angle (deg) at axial strain ``at``: ``sin psi = -deps_v/|deps_1 - deps_2|``."""
    i = res.index_of("axial_strain", at)
    i = min(max(i, 1), len(res) - 1)
    dv = res.volumetric_strain[i] - res.volumetric_strain[i - 1]
    dg = abs((res.axial_strain[i] - res.lateral_strain[i])
             - (res.axial_strain[i - 1] - res.lateral_strain[i - 1]))
    return float(np.degrees(np.arcsin(np.clip(-dv/dg, -1, 1))))


def critical_R(material, p0: float, axial_strain: float, steps: int, lo: float = -2.0,
               hi: float = -1.0, tol: float = 0.01) -> float:
    """Largest R whose path deps2 = R deps1 reaches a peak of sigma1 + R sigma2 (a limit
    state) within ``axial_strain``, by bisection between lo (peak) and hi (no peak)."""
    def has_peak(R):
        r = lab.proportional_strain(material, p0, R, axial_strain, steps)
        return stab.limit_state(r, R) is not None
    if not has_peak(lo) or has_peak(hi):
        raise RuntimeError(f"critical R is not bracketed by [{lo}, {hi}]")
    while hi - lo > tol:
        mid = 0.5*(lo + hi)
        if has_peak(mid):
            lo = mid
        else:
            hi = mid
    return 0.5*(lo + hi)


def compute(material: HModel | None = None, quick: bool = False) -> PaperRuns:
    """Run everything of section 3.2; ``quick`` uses 36 directions and fewer increments
    (for tests; the features keep, the numbers move by a little)."""
    ndir = 36 if quick else 90
    mat = material or HModel.paper_table2(ndir=ndir)
    n = 250 if quick else 1000              # increments over 10 % axial strain
    p0 = 200e3
    out = PaperRuns(mat)
    R = out.runs
    num = out.numbers

    # Fig. 8: void ratio against alpha0, from material points at a very small pressure
    amin, amax = mat.alpha0_range()
    alphas = np.linspace(math.ceil(amin*10)/10 + 0.1, min(amax, 59.9), 8 if quick else 25)
    e_kernel = []
    with warnings.catch_warnings():
        # p0 = 1 Pa on purpose (the rigid-grain geometry of Eq. 24), not a unit slip
        warnings.simplefilter("ignore", UnitWarning)
        for a in alphas:
            m = HModel(kn=mat.kn, kt=mat.kt, phi_g=mat.phi_g, alpha0=float(a), rg=mat.rg,
                       ndir=mat.ndir)
            e_kernel.append(MaterialPoint(m, p0=1.0).void_ratio)
        num["e0_table2"] = MaterialPoint(mat, p0=1.0).void_ratio
    out.fig8 = {"alpha0": alphas, "e_kernel": np.array(e_kernel), "amin": amin, "amax": amax}

    # Figs 9-11: drained compression, fabric at 2 % axial strain
    comp = lab.drained_biaxial(mat, p0, 0.10, n, fabric_at=(0.0, 0.02))
    R["compression"] = comp
    i = int(np.argmax(comp.q))
    num["peak_axial_strain"] = float(comp.axial_strain[i])
    num["peak_q"] = float(comp.q[i])
    num["phi_peak"] = float(phi_mobilised(comp.q[i], comp.p[i]))
    num["qp_peak"] = float(comp.q[i]/comp.p[i])
    num["qp_10"] = float(comp.q[-1]/comp.p[-1])
    iv = int(np.argmax(comp.volumetric_strain))
    num["max_contraction"] = float(comp.volumetric_strain[iv])
    num["max_contraction_at"] = float(comp.axial_strain[iv])
    num["eps_v_10"] = float(comp.volumetric_strain[-1])
    num["psi_compression_5"] = dilatancy_angle(comp, 0.05)
    f0, f2 = comp.fabric(comp.index_of("axial_strain", 0.0)), \
        comp.fabric(comp.index_of("axial_strain", 0.02))
    k_ax = 0
    k_lat = int(np.argmin(np.abs(f2["theta"] - np.pi/2)))
    num["dalpha_axial_deg"] = float(np.degrees(f2["alpha"][k_ax] - f0["alpha"][k_ax]))
    num["dalpha_lateral_deg"] = float(np.degrees(f2["alpha"][k_lat] - f0["alpha"][k_lat]))
    num["open_2"] = float(comp.fraction_open[comp.index_of("axial_strain", 0.02)])

    # residual state: how far must the compression go? (no plateau: report q/p at 50 %)
    long = lab.drained_biaxial(mat, p0, 0.50, 5*n)
    R["compression_long"] = long
    num["qp_20"] = float(long.q[long.index_of("axial_strain", 0.2)]
                         / long.p[long.index_of("axial_strain", 0.2)])
    num["qp_50"] = float(long.q[-1]/long.p[-1])
    num["open_50"] = float(long.fraction_open[-1])

    # Figs 12-13: extension
    ext = lab.drained_biaxial(mat, p0, 0.10, n, extension=True, fabric_at="all")
    R["extension"] = ext
    j = int(np.argmin(ext.q))
    fe = ext.fabric(j)
    th_open = np.degrees(fe["theta"][fe["regime"] == 2])
    num["ext_open_halfwidth"] = float(np.max(np.minimum(th_open, 180.0 - th_open))) \
        if len(th_open) else 0.0
    num["ext_min_q"] = float(ext.q[j])
    num["ext_min_q_at"] = float(ext.axial_strain[j])
    num["ext_q_10"] = float(ext.q[-1])
    num["ext_min_s1"] = float(ext.sigma1[j])
    num["ext_open_min"] = float(ext.fraction_open[j])
    num["psi_extension_5"] = dilatancy_angle(ext, -0.05)
    k = 1                                    # initial slopes over the first increment
    s_c = (comp.q[k] - comp.q[0])/(comp.axial_strain[k] - comp.axial_strain[0])
    s_e = (ext.q[k] - ext.q[0])/(ext.axial_strain[k] - ext.axial_strain[0])
    num["initial_slope_ratio"] = float(s_e/s_c)

    # Fig. 14: q/p at 100-400 kPa
    qp10 = []
    for p in PRESSURES:
        r = comp if p == p0 else lab.drained_biaxial(mat, p, 0.10, n)
        R[f"p{int(p/1e3)}"] = r
        qp10.append(r.q[-1]/r.p[-1])
    num["qp_10_range"] = (float(min(qp10)), float(max(qp10)))
    num["qp_peak_range"] = tuple(float(f(np.max(R[f"p{int(p/1e3)}"].q/R[f"p{int(p/1e3)}"].p)
                                         for p in PRESSURES)) for f in (min, max))

    # Fig. 15: proportional strain paths and second-order work
    npr = 250 if quick else 1000
    peaks = {}
    for r_ in FIG15_R:
        res = lab.proportional_strain(mat, p0, r_, 0.10, npr, fabric_at="all")
        R[f"R{r_:g}"] = res
        ip = stab.limit_state(res, r_)
        w = stab.second_order_work(res)
        neg = np.nonzero(w < 0)[0]
        ev = stab.tangent_spectrum(res)["min_eig"]
        ne = np.nonzero(ev < 0)[0]
        peaks[r_] = {"peak": ip, "peak_axial": None if ip is None else float(res.axial_strain[ip]),
                     "first_neg_d2w": None if len(neg) == 0 else int(neg[0]),
                     "first_neg_eig_axial": None if len(ne) == 0 else float(res.axial_strain[ne[0]]),
                     "final_p": float(res.p[-1])}
    num["fig15"] = peaks
    num["critical_R_10"] = critical_R(mat, p0, 0.10, npr, tol=0.02 if quick else 0.01)
    num["critical_R_5"] = critical_R(mat, p0, 0.05, npr//2, tol=0.02 if quick else 0.01)
    # diffuse failure at the limit state of R = -1.5: cone of negative d2W there
    rr = R["R-1.5"]
    ip = peaks[-1.5]["peak"]
    if ip is not None:
        env = stab.response_envelope(rr.point(ip), ndirs=72)
        num["cone_at_peak_R-1.5"] = stab.negative_cone(env)
        R["envelope_R-1.5"] = env
    return out


# ====================================================================== section 2 --
#: Confining pressures of the calibration (Table 1) and validation (Fig. 5) runs.
TABLE1_PRESSURES = (109e3, 200e3, 300e3)
#: Cone half-angles of the undrained runs: large (the paper's "typically 30 deg") and small.
UNDRAINED_THETA = (30.0, 5.0)


@dataclass
class Section2Runs:
    """Results of the section 2 runs (microdirectional model, 3D) and their numbers."""
    material: MicroDirectional
    runs: dict = field(default_factory=dict)
    numbers: dict = field(default_factory=dict)


def phi_triaxial(q, s3):
    """Mobilised friction angle (deg) in triaxial compression: sin phi = (s1 - s3)/(s1 + s3)."""
    q, s3 = np.asarray(q), np.asarray(s3)
    return np.degrees(np.arcsin(np.clip(q/(q + 2*s3), -1, 1)))


def _slope(res, a, b, y="q"):
    e = res.axial_strain
    m = (e >= a - 1e-12) & (e <= b + 1e-12)
    return float(np.polyfit(e[m], res[y][m], 1)[0])


def compute_section2(material: MicroDirectional | None = None, quick: bool = False,
                     hmodel_compression=None) -> Section2Runs:
    """Run section 2: Table 1 calibration at 109 kPa (with the unload-reload loop at
    q = 200 kPa), the 200 and 300 kPa validation runs, undrained runs for a large and a small
    cone, and the cone switched off (Eq. 8) beside the H-model's drained compression at
    200 kPa (``hmodel_compression``: a section 3.2 run to reuse, else computed).
    ``quick``: a fifth of the increments (the features keep, the numbers move by a little)."""
    mat = material or MicroDirectional.paper_table1()
    n = 200 if quick else 1000              # increments over 20 % axial strain
    out = Section2Runs(mat)
    R = out.runs
    num = out.numbers

    # Figs 3-5: drained triaxial at 109 (calibration), 200 and 300 kPa (validation)
    for p in TABLE1_PRESSURES:
        r = lab.drained_triaxial(mat, p, 0.20, n)
        key = f"p{int(p/1e3)}"
        R[key] = r
        e, q, ev = r.axial_strain, r.q, r.volumetric_strain
        iv = int(np.argmax(ev))
        num[key] = {
            "q": {a: float(np.interp(a, e, q)) for a in (0.01, 0.02, 0.05, 0.10, 0.15, 0.20)},
            "monotonic": bool(np.all(np.diff(q) > 0)),
            "max_contraction": float(ev[iv]), "max_contraction_at": float(e[iv]),
            "ev": {a: float(np.interp(a, e, ev)) for a in (0.10, 0.15, 0.20)},
            "phi_15": float(phi_triaxial(np.interp(0.15, e, q), p)),
            "dilatancy_rate": _slope(r, 0.15, 0.20, "volumetric_strain"),
            "tangent": {a: _slope(r, a, a + 0.01) for a in (0.0, 0.04, 0.09, 0.14)},
        }
    num["kinematic_dilatancy_limit"] = -(2/math.tan(math.radians(mat.theta_e))**2 - 1)

    # Fig. 3: unload-reload at q = 200 kPa
    mono = R["p109"]
    e_ur = float(np.interp(200e3, mono.q, mono.axial_strain))
    nl = int(round(n*0.10/0.20))
    nu = max(10, nl//8)
    ur = lab.drained_triaxial(mat, 109e3, 0.10, nl, unload_reload=e_ur, unload_steps=nu)
    R["unload_reload"] = ur
    i0 = int(round(nl*e_ur/0.10))
    i1 = i0 + nu
    e, q = ur.axial_strain, ur.q
    k = max(2, nu//8)
    after = np.arange(len(q)) > i1
    j = np.nonzero(after & (q >= q[i0]))[0]
    num["ur"] = {"e_ur": e_ur, "q_ur": float(q[i0]),
                 "k_load": float((q[i0] - q[i0 - k])/(e[i0] - e[i0 - k])),
                 "k_unload": float((q[i0] - q[i0 + k])/(e[i0] - e[i0 + k])),
                 "e_q0": float(e[i1]),
                 "rejoin": None if len(j) == 0 else float(e[j[0]] - e[i0])}

    # section 2.2: undrained (isochoric) triaxial, large and small cone
    nun = 100 if quick else 500             # increments over 10 %
    num["undrained"] = {}
    for th in UNDRAINED_THETA + (60.0,):
        m = MicroDirectional(kn=mat.kn, kt=mat.kt, phi_g=mat.phi_g, theta_e=th, dens=mat.dens,
                             lam=mat.lam, ndir=mat.ndir, p0=mat.p0)
        r = lab.undrained_triaxial(m, 109e3, 0.10, nun)
        R[f"undrained_{th:g}"] = r
        i = int(np.argmin(r.p))
        num["undrained"][th] = {"p_min": float(r.p[i]), "p_min_at": float(r.axial_strain[i]),
                                "q_5": float(np.interp(0.05, r.axial_strain, r.q)),
                                "q_10": float(r.q[-1]), "p_10": float(r.p[-1]),
                                "q_peak_before_end": bool(np.argmax(r.q) < len(r.q) - 1),
                                "max_abs_ev": float(np.max(np.abs(r.volumetric_strain)))}
    # the fabric rate at the large cone (liquefaction study, note j)
    num["undrained_lambda"] = {}
    for lam in (0.0, mat.lam, 10.0):
        m = MicroDirectional(kn=mat.kn, kt=mat.kt, phi_g=mat.phi_g, theta_e=UNDRAINED_THETA[0],
                             dens=mat.dens, lam=lam, ndir=mat.ndir, p0=mat.p0)
        r = R[f"undrained_{UNDRAINED_THETA[0]:g}"] if lam == mat.lam else \
            lab.undrained_triaxial(m, 109e3, 0.10, nun)
        num["undrained_lambda"][lam] = float(r.p[-1])

    # section 2.2, Eq. 8: cone off at 200 kPa, beside the cone and the H-model
    p0 = 200e3
    m0 = MicroDirectional(kn=mat.kn, kt=mat.kt, phi_g=mat.phi_g, theta_e=0.0, dens=mat.dens,
                          lam=mat.lam, ndir=mat.ndir, p0=p0)
    n10 = n//2
    off = lab.drained_triaxial(m0, p0, 0.10, n10, fabric_at="all")
    R["cone_off"] = off
    f0 = off.fabric(0)
    ax = int(np.argmax(np.abs(f0["n"][:, 0])))
    gn_ax = np.array([off.fabric(i)["gn"][ax] for i in range(len(off))])
    reg_ax = np.array([off.fabric(i)["regime"][ax] for i in range(len(off))])
    R["cone_off_gn_axial"] = gn_ax
    en = mat.kn*mat.dens
    et = mat.kt*mat.dens
    en1 = en + 3*p0*mat.lam                 # initial tangent: the fabric term adds 3 p0 LAMBDA
    e_young = en1*(2*en1 + 3*et)/(3*(4*en1 + et))
    e1 = off.axial_strain
    num["eq8"] = {
        "En": en, "E_elastic": e_young,
        "slope_ratio": float((gn_ax[-1] - gn_ax[0])/e1[-1]/en),
        "max_dev": float(np.max(np.abs(gn_ax - gn_ax[0] - en*e1))/(en*e1[-1])),
        "axial_sticks": bool(np.all(reg_ax == 0)),
        "q_off": {a: float(np.interp(a, e1, off.q)) for a in (0.02, 0.05, 0.10)},
        "tangent_off_5": _slope(off, 0.045, 0.055),
        "q_on": {a: num["p200"]["q"][a] for a in (0.02, 0.05, 0.10)},
    }
    if hmodel_compression is None:
        hm = HModel.paper_table2(ndir=36 if quick else 90)
        hmodel_compression = lab.drained_biaxial(hm, p0, 0.10, 250 if quick else 1000)
    h = hmodel_compression
    R["hmodel"] = h
    ih = int(np.argmax(h.q))
    num["eq8"]["hmodel"] = {"peak_q": float(h.q[ih]), "peak_at": float(h.axial_strain[ih]),
                            "q_5": float(np.interp(0.05, h.axial_strain, h.q)),
                            "q_10": float(h.q[-1]), "tangent_5": _slope(h, 0.045, 0.055)}
    return out
