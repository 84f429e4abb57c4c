"""The paper's results reproduced (Nicot & Darve, H-microdirectional model): section 2 (the
microdirectional model, Table 1, 3D) and section 3.2 (the H-model, Table 2, 2D): the runs, the
numbers the paper states beside ours, markdown tables and the figures.

``hmicro paper --out DIR`` calls :func:`reproduce`. Every number comes from the driver and the
kernel; nothing is fitted (DENS and LAMBDA of Table 1 are the documented calibration of
docs/microdir.md, not refitted here). Where ours differ from the paper's, the notes say why.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import lab
from . import stability as stab
from ._errors import UnitWarning
from .materials import HModel, MicroDirectional
from .point import MaterialPoint

__all__ = ["compute", "table_markdown", "reproduce", "critical_R", "PaperRuns", "FIG15_R",
           "compute_section2", "section2_markdown", "Section2Runs", "TABLE1_PRESSURES"]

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
    """Dilatancy angle (deg) at axial strain ``at``: sin psi = -deps_v/|deps_1 - deps_2|."""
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


def _fmt(x, spec=".3g"):
    return "—" if x is None else format(x, spec)


def table_markdown(pr: PaperRuns) -> str:
    """The paper's numbers beside ours, with notes on differences."""
    n = pr.numbers
    m = pr.material
    f15 = n["fig15"]
    pk15 = f15.get(-1.5, {})
    rows = [
        ("Fig. 8", "e0 at alpha0 = 42.8 deg", "0.50 (Eq. 24)", f"{n['e0_table2']:.3f}", ""),
        ("Fig. 9", "axial strain at the peak of q", "about 2 %",
         f"{100*n['peak_axial_strain']:.2f} %", "a"),
        ("Fig. 9", "friction angle at the peak", "31 deg", f"{n['phi_peak']:.1f} deg", "a"),
        ("Fig. 9/14", "residual q/p (plateau)", "about 1 (30 deg)",
         f"no plateau: {n['qp_10']:.2f} at 10 %, {n['qp_20']:.2f} at 20 %, "
         f"{n['qp_50']:.2f} at 50 %; peak {n['qp_peak']:.2f}", "b"),
        ("Fig. 10", "contraction then dilation", "yes",
         f"yes: max contraction {100*n['max_contraction']:.3f} % at "
         f"{100*n['max_contraction_at']:.2f} % axial strain, eps_v = "
         f"{100*n['eps_v_10']:.2f} % at 10 %", ""),
        ("Fig. 11", "alpha along axial / lateral at 2 %", "increases / decreases",
         f"{n['dalpha_axial_deg']:+.2f} deg / {n['dalpha_lateral_deg']:+.2f} deg "
         f"({100*n['open_2']:.0f} % of hexagons open)", ""),
        ("Fig. 12", "extension: initial slope vs compression", "aligned",
         f"ratio {n['initial_slope_ratio']:.3f}", ""),
        ("Fig. 12", "extension plateau of q", "-p0 = -200 kPa, no softening",
         f"min {n['ext_min_q']/1e3:.0f} kPa ({n['ext_min_q']/200e3:.2f} p0) at "
         f"{100*n['ext_min_q_at']:.1f} %, {n['ext_q_10']/1e3:.0f} kPa at -10 %", "c"),
        ("Fig. 13", "dilatancy angle, extension > compression", "yes",
         f"{n['psi_extension_5']:.1f} deg vs {n['psi_compression_5']:.1f} deg at 5 % axial strain (magnitude)",
         ""),
        ("Fig. 14", "q/p at 100-400 kPa converge", "to about 1",
         f"peak {n['qp_peak_range'][0]:.2f}-{n['qp_peak_range'][1]:.2f}; at 10 %: "
         f"{n['qp_10_range'][0]:.2f}-{n['qp_10_range'][1]:.2f}", "b"),
        ("Fig. 15", "critical R (peak of s1 + R s2 for R below)", "-1.2",
         f"{n['critical_R_10']:.2f} (paths to 10 %), {n['critical_R_5']:.2f} (to 5 %)", "d"),
        ("Fig. 15", "liquefaction for low R", "stresses vanish",
         f"R = {min(FIG15_R):g}: p = {f15[min(FIG15_R)]['final_p']/1e3:.2f} kPa at 10 %", ""),
        ("after Fig. 15", "d2W = 0 at the limit state (R = -1.5)", "yes",
         f"peak at record {pk15.get('peak')}, first d2W < 0 on increment "
         f"{pk15.get('first_neg_d2w')}; K^s has a negative eigenvalue from "
         f"{_fmt(None if pk15.get('first_neg_eig_axial') is None else 100*pk15['first_neg_eig_axial'], '.2f')} % "
         f"(peak at {_fmt(None if pk15.get('peak_axial') is None else 100*pk15['peak_axial'], '.2f')} %); "
         f"cone of d2W < 0 at the peak: {n.get('cone_at_peak_R-1.5')} deg in (eps1, eps2)", "e"),
    ]
    lines = [
        "# Section 3.2 of the paper, reproduced",
        "",
        f"Material: Table 2 (kn = {m.kn:g} N/m, kt = {m.kt:g} N/m, phi_g = {m.phi_g:g} deg, "
        f"alpha0 = {m.alpha0:g} deg), rg = {m.rg:g} m [choice], {m.ndir} directions; "
        "p0 = 200 kPa unless stated; soil convention (compression positive).",
        "",
        "| figure | quantity | paper | hmicro | note |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {a} | {b} | {c} | {d} | {e} |" for a, b, c, d, e in rows]
    lines += [
        "",
        "Notes",
        "",
        "a. The paper gives no grain size; rg sets kn/(p rg) and hence the peak "
        "(docs/hmodel.md#length-scale). With rg = 1 mm the peak is slightly earlier and 1 deg "
        "higher than the paper's.",
        "b. Our drained compression softens without a residual plateau: after the peak, more and "
        "more hexagons along the lateral (extension) direction open and carry no force "
        f"({100*n['open_50']:.0f} % open at 50 % axial strain), and the strength keeps falling. "
        "With compression-only contacts a hexagon can carry force only while "
        "l2^2 + (l1 - 2 rg)^2 < (4 rg)^2, whatever angle an open hexagon is given (our [choice], "
        "docs/hmodel.md, only picks that angle); hexagons stretched laterally or widened "
        "axially leave that region one after the other and no hexagon forms anew, so the "
        "strength keeps falling. The paper does not say how its hexagons open; a residual "
        "state would need contacts that form anew, which the model as stated does not have. "
        "q/p near 1 is our *peak* value (30 to 33 deg) for all four pressures.",
        f"c. Our extension branch levels off at q = {n['ext_min_q']/200e3:.2f} p0: the axial "
        f"stress does not vanish but stays near {n['ext_min_s1']/1e3:.0f} kPa. There "
        f"{100*n['ext_open_min']:.0f} % of the hexagons are open, those within "
        f"{n['ext_open_halfwidth']:.0f} deg of the axial (extension) direction; the laterally "
        "oriented ones stay closed and still carry axial stress through their width (s2 term "
        "of Eq. 22). The paper's plateau at q = -p0 means a vanishing axial stress. Same "
        "opening rule as in b; an independent NumPy check of the model gave the same -0.7 p0. "
        "The extension branch is also softer from the first increment (initial slope ratio "
        f"{n['initial_slope_ratio']:.2f}): at alpha0 = 42.8 deg the contacts are 91 % "
        "mobilised (docs/hmodel.md#initial-state) and the response is incrementally "
        "nonlinear from the start.",
        "d. Critical R is the largest R whose conjugate stress s1 + R s2 peaks within the path "
        "(bisection); it depends on how far the paths go, which the paper does not say: "
        f"{n['critical_R_5']:.2f} for paths to 5 % and {n['critical_R_10']:.2f} for paths to "
        "10 % axial strain (near -1 the peak comes late). The paper's -1.2 lies between.",
        "e. On a proportional strain path d2W = deps1 d(s1 + R s2), so d2W changes sign on the "
        "first increment after the peak of s1 + R s2, as Nicot and Darve's limit-state argument "
        "says; the symmetric part of the tangent loses positive definiteness well before the "
        "peak (the bifurcation domain is entered first), and at the peak the cone of directions "
        "with d2W < 0 contains the path direction atan(R).",
    ]
    return "\n".join(lines) + "\n"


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


def section2_markdown(s2: Section2Runs) -> str:
    """Section 2: the paper's statements beside ours, with notes."""
    n = s2.numbers
    m = s2.material
    a, b, c = n["p109"], n["p200"], n["p300"]
    ur = n["ur"]
    u_big, u_small, u_wide = (n["undrained"][t] for t in UNDRAINED_THETA + (60.0,))
    tb, ts = UNDRAINED_THETA
    e8 = n["eq8"]
    hm = e8["hmodel"]
    lams = ", ".join(f"{k:g}" for k in n["undrained_lambda"])
    lam_p = ", ".join(f"{v/109e3:.2f}" for v in n["undrained_lambda"].values())
    kpa = lambda x: f"{x/1e3:.0f}"           # noqa: E731
    pct = lambda x: f"{100*x:.2f} %"         # noqa: E731
    rows = [
        ("Table 1, Fig. 3", "calibration at 109 kPa: q at 1, 2, 5, 10, 15, 20 % axial strain",
         "close to the test on Ticino sand (no numbers in the text)",
         ", ".join(kpa(a["q"][e]) for e in (0.01, 0.02, 0.05, 0.10, 0.15, 0.20)) + " kPa", "f"),
        ("Fig. 3", "hardening with a falling tangent modulus",
         "yes",
         ("yes, q rises at every increment" if a["monotonic"] else "NO: q falls somewhere")
         + "; dq/de1 over 1 % windows at 0, 4, 9, 14 %: "
         + ", ".join(f"{a['tangent'][x]/1e6:.1f}" for x in (0.0, 0.04, 0.09, 0.14)) + " MPa",
         ""),
        ("Fig. 3", "unload-reload at q = 200 kPa", "loop (shape in the figure only)",
         f"unloading at {pct(ur['e_ur'])}, {ur['k_unload']/ur['k_load']:.1f} times stiffer "
         f"than the loading before it ({ur['k_unload']/1e6:.1f} vs {ur['k_load']/1e6:.1f} MPa); "
         f"q = 0 at {pct(ur['e_q0'])}; reloading reaches q = 200 kPa again "
         + ("—" if ur["rejoin"] is None else f"{100*ur['rejoin']:+.2f} %")
         + " from the unloading point", "g"),
        ("Fig. 4", "volumetric strain: contraction then dilation (dense-like)",
         "yes; initial contraction and residual dilatancy overestimated",
         f"yes: max contraction {pct(a['max_contraction'])} at {pct(a['max_contraction_at'])}, "
         f"eps_v = {pct(a['ev'][0.15])} at 15 %; deps_v/de1 = {a['dilatancy_rate']:.2f} at "
         f"15-20 % (kinematic limit {n['kinematic_dilatancy_limit']:.1f})", "h"),
        ("Fig. 5", "plastic limit grows with the confining pressure",
         "yes (109, 200, 300 kPa)",
         "q at 10 %: " + ", ".join(kpa(x["q"][0.10]) for x in (a, b, c)) + " kPa; at 20 %: "
         + ", ".join(kpa(x["q"][0.20]) for x in (a, b, c)) + " kPa", "i"),
        ("Fig. 5", "monotonically increasing numerical curves beyond 7-8 %",
         "yes (no softening in a homogeneous point)",
         ", ".join(("yes" if x["monotonic"] else "no") + f" at {kpa(p)} kPa"
                   for x, p in zip((a, b, c), TABLE1_PRESSURES)), ""),
        ("Fig. 5", "mobilised friction at 15 %", "—",
         ", ".join(f"{x['phi_15']:.1f}" for x in (a, b, c)) + " deg at 109, 200, 300 kPa", "i"),
        ("2.2", f"undrained, large cone (theta_e = {tb:g} deg)",
         "loose: q through a peak, then liquefaction (stresses vanish)",
         f"p falls to {u_big['p_min']/109e3:.2f} p0 at {pct(u_big['p_min_at'])}, then rises: "
         f"p = {u_big['p_10']/109e3:.2f} p0, q = {kpa(u_big['q_10'])} kPa at 10 %; "
         + ("q peaks" if u_big["q_peak_before_end"] else "no peak of q")
         + "; no liquefaction", "j"),
        ("2.2", f"undrained, small cone (theta_e = {ts:g} deg)",
         "dense: stresses increase to the Mohr-Coulomb limit",
         f"p min {u_small['p_min']/109e3:.3f} p0, then p = {u_small['p_10']/109e3:.2f} p0, "
         f"q = {kpa(u_small['q_10'])} kPa at 10 %", ""),
        ("2.2", "undrained: isochoric", "eps_v = 0",
         f"max abs(eps_v) = {max(u_big['max_abs_ev'], u_small['max_abs_ev']):.1e}", ""),
        ("Eq. 8", "axial contacts elastic in triaxial compression: dF_n = 2 r_g kn de11",
         "yes (cone off)",
         f"axial direction sticks: {'yes' if e8['axial_sticks'] else 'no'}; "
         f"its scaled force grows as {e8['slope_ratio']:.6f} x kn DENS e1 "
         f"(largest deviation {e8['max_dev']:.1e})", "k"),
        ("2.2", "without the cone the model is too stiff", "yes",
         "at 200 kPa, q at 2, 5, 10 %: cone off "
         + ", ".join(kpa(e8["q_off"][x]) for x in (0.02, 0.05, 0.10)) + ", cone on "
         + ", ".join(kpa(e8["q_on"][x]) for x in (0.02, 0.05, 0.10)) + " kPa; tangent at 5 % "
         f"{e8['tangent_off_5']/1e6:.1f} MPa = {e8['tangent_off_5']/e8['E_elastic']:.0%} of "
         f"the initial elastic {e8['E_elastic']/1e6:.1f} MPa; H-model (Table 2, biaxial): peak "
         f"{kpa(hm['peak_q'])} kPa at {pct(hm['peak_at'])}, {kpa(hm['q_5'])} kPa at 5 %", "k"),
    ]
    lines = [
        "# Section 2 of the paper (microdirectional model), reproduced",
        "",
        f"Material: Table 1 (kn = {m.kn:g} N/m, kt = {m.kt:g} N/m, phi_g = {m.phi_g:g} deg, "
        f"theta_e = {m.theta_e:g} deg, p0 = 109 kPa), DENS = {m.dens:g} /m and LAMBDA = "
        f"{m.lam:g} [choices, docs/microdir.md], {m.ndir} directions; axisymmetric triaxial "
        "tests (`hmicro.lab`), p = (s1 + 2 s3)/3, q = s1 - s3, compression positive.",
        "",
        "| figure | quantity | paper | hmicro | note |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]} |" for r in rows]
    lines += [
        "",
        "Notes",
        "",
        "f. The paper gives no contact density and no numbers for its curves; DENS = 2 /m was "
        "chosen once (docs/microdir.md) so that q at 109 kPa is about 200 kPa at 5 % and "
        "300 kPa at 10 %, typical of Ticino sand at 45 % relative density. The absolute "
        "values are therefore not a test of the model; the shapes and trends are.",
        "g. The loop is nearly reversible: the normal forces depend on the total normal strain "
        "only (Eq. 5a, opening and closing reversible) and only the tangential forces carry "
        "history, so unloading recovers most of the strain. We cannot compare the loop with "
        "Fig. 3 (no data in the text); a real sand keeps most of that strain.",
        "h. The paper says its simulation overestimates both the initial contraction and the "
        "residual dilatancy; ours does both strongly. The dilatancy rate -deps_v/de1 keeps "
        "growing with the strain, bounded by the kinematic limit 2/tan^2 theta_e - 1 at which "
        "every direction outside the cone dilates.",
        "i. The response depends on kn DENS/p0: at a given strain q/p0 falls with p0, while the "
        "limit ratio depends on theta_e and phi_g only.",
        f"j. **Known difference.** Under isochoric axisymmetric compression dv_n = e1 (3 cos^2 "
        "theta - 1)/2 is contractive for every direction within arccos(1/sqrt 3) = 54.7 deg of "
        "the axis, and by Eq. 5a the normal forces of the directions between theta_e and "
        "54.7 deg grow without bound, so p rises again for every theta_e below 54.7 deg. We "
        "looked for a documented choice where the paper is silent that would give "
        "liquefaction at 30 deg and found none: the cone axis taken from the current increment "
        "instead of the accumulated strain is the same axis (x1) on a monotonic axisymmetric "
        "path; no direction leaves the cone on that path; the fabric rate only stiffens "
        f"(LAMBDA = {lams}: p at 10 % is {lam_p} p0 at {tb:g} deg); a cone wider than "
        f"54.7 deg makes p fall monotonically (60 deg: {u_wide['p_10']/109e3:.2f} p0 at "
        "10 %), to a floor set by the force the extinct contacts keep; and cone contacts "
        "losing their force would, by the same argument, also need theta_e > 54.7 deg (and "
        "make the stress jump by 0.36 p0 when the cone appears, docs/microdir.md). The "
        "trend with theta_e is reproduced (larger cone: deeper fall of p, softer response); "
        "the published liquefaction must come from an ingredient of the 2005 model that "
        "section 2 does not state.",
        "k. Eq. 8 holds exactly with the cone off: the axial direction never slides (du_t = 0, "
        "Eq. 7) and its scaled force grows as kn DENS e1 (dF_n = 2 r_g kn de11 times 2 r_g "
        "N_v). The whole response then stays close to elastic, the 'too stiff' model that "
        "motivated the cone. The H-model (section 3, 2D biaxial, Table 2) reaches its "
        "stiffness by sliding rearrangement of the hexagons, not by kn, and peaks and softens; "
        "the two are different tests (triaxial vs biaxial, different constants) and are set "
        "side by side for the shape only (figure `sec2_eq8_cone_off.png`).",
    ]
    return "\n".join(lines) + "\n"


def reproduce(out, quick: bool = False, progress: bool = False) -> PaperRuns:
    """Compute everything (sections 2 and 3.2), write the PNG figures and
    ``paper_results.md`` into ``out``. Returns the section 3.2 runs, with the section 2 runs
    as ``.section2``."""
    from . import plotting
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pr = compute(quick=quick)
    s2 = compute_section2(quick=quick, hmodel_compression=pr.runs["compression"])
    pr.section2 = s2
    plotting.paper_figures(pr, out)
    plotting.section2_figures(s2, out)
    (out / "paper_results.md").write_text(table_markdown(pr) + "\n" + section2_markdown(s2))
    return pr


# --- beyond the paper: hexagon renewal and a critical state (docs/critical_state.md) --------

#: the renewal rules compared by :func:`beyond`: label -> (lambda_h, alpha_birth)
BEYOND_RULES = {"paper (no renewal)": (0.0, 0.0), "births at alpha_0": (10.0, 42.8),
                "births at 51 deg": (10.0, 51.0), "births from the void ratio": (10.0, 0.0)}
#: initial densities (alpha_0, deg) and pressures (Pa) of :func:`beyond`
BEYOND_ALPHA0 = (42.8, 50.0)
BEYOND_P0 = (100e3, 200e3, 400e3)


def beyond(out, axial_strain: float = 0.4, steps: int = 400, ndir: int = 36) -> str:
    """Drained (and undrained) biaxial compression to ``axial_strain`` at 100, 200, 400 kPa
    from two initial densities, with and without hexagon renewal: figures
    ``beyond_drained.png``, ``beyond_undrained.png`` and the table ``beyond_results.md`` in
    ``out``. The void ratio is the macroscopic one, (1 + e0) exp(-eps_v) - 1. Returns the
    table (markdown)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = ["| rule | alpha_0 | p0 (kPa) | peak q/p | q/p at 20 / 30 / 40 % | deps_v/deps_1 over "
            "30-40 % | e at 40 % | p at 40 % (kPa) |", "|---|---|---|---|---|---|---|---|"]
    undrained = ["| rule | alpha_0 | p0 (kPa) | p at 10 / 20 % (kPa) | q/p at 10 / 20 % |",
                 "|---|---|---|---|---|"]
    nr = len(BEYOND_RULES)
    fig, ax = plt.subplots(3, nr, figsize=(4.2*nr, 10), squeeze=False)
    figu, axu = plt.subplots(1, nr, figsize=(4.2*nr, 3.6), squeeze=False)
    colors = {100e3: "tab:blue", 200e3: "tab:orange", 400e3: "tab:red"}
    for j, (label, (lam, ab)) in enumerate(BEYOND_RULES.items()):
        for a0 in BEYOND_ALPHA0:
            ls = "-" if a0 == BEYOND_ALPHA0[0] else "--"
            ends = []
            for p0 in BEYOND_P0:
                m = HModel.paper_table2(ndir=ndir, alpha0=a0, lambda_h=lam, alpha_birth=ab)
                r = lab.drained_biaxial(m, p0=p0, axial_strain=axial_strain, steps=steps)
                d = r.data
                ea, ev = np.abs(d["axial_strain"]), d["volumetric_strain"]
                eta = d["q"]/d["p"]
                e = (1.0 + d["void_ratio"][0])*np.exp(-ev) - 1.0
                at = [int(np.argmin(np.abs(ea - x))) for x in (0.2, 0.3, axial_strain)]
                dv = (ev[at[2]] - ev[at[1]])/(ea[at[2]] - ea[at[1]])
                rows.append(f"| {label} | {a0:g} | {p0/1e3:.0f} | {eta.max():.3f} | "
                            f"{eta[at[0]]:.3f} / {eta[at[1]]:.3f} / {eta[at[2]]:.3f} | "
                            f"{dv:+.3f} | {e[-1]:.4f} | {d['p'][-1]/1e3:.0f} |")
                ax[0, j].plot(100*ea, eta, ls, color=colors[p0], lw=1)
                ax[1, j].plot(100*ea, e, ls, color=colors[p0], lw=1)
                ends.append((d["p"][-1], e[-1]))
            pe = np.array(ends)
            ax[2, j].semilogx(pe[:, 0]/1e3, pe[:, 1], "o" + ls, color="k", mfc="none" if ls == "--" else "k",
                              label=f"alpha_0 = {a0:g} deg")
        for a0 in BEYOND_ALPHA0:
            for p0 in BEYOND_P0:
                m = HModel.paper_table2(ndir=ndir, alpha0=a0, lambda_h=lam, alpha_birth=ab)
                r = lab.undrained_biaxial(m, p0=p0, axial_strain=0.2, steps=400)
                eta = r.data["q"]/r.data["p"]
                undrained.append(f"| {label} | {a0:g} | {p0/1e3:.0f} | "
                                 f"{r.data['p'][200]/1e3:.0f} / {r.data['p'][-1]/1e3:.0f} | "
                                 f"{eta[200]:.3f} / {eta[-1]:.3f} |")
                axu[0, j].loglog(r.data["p"][1:]/1e3, np.maximum(r.data["q"][1:], 1.0)/1e3,
                                 "-" if a0 == BEYOND_ALPHA0[0] else "--", color=colors[p0],
                                 lw=1, label=f"p0 = {p0/1e3:.0f} kPa" if a0 == BEYOND_ALPHA0[0]
                                 else None)
        ax[0, j].set_title(label, fontsize=10)
        ax[0, j].set_ylabel("q/p")
        ax[1, j].set_ylabel("void ratio e")
        ax[1, j].set_xlabel("axial strain (%)")
        ax[2, j].set_xlabel("p at the end (kPa)")
        ax[2, j].set_ylabel("e at the end")
        ax[2, j].legend(fontsize=8)
        axu[0, j].set_title(label, fontsize=10)
        axu[0, j].set_xlabel("p (kPa)")
        axu[0, j].set_ylabel("q (kPa)")
        axu[0, j].legend(fontsize=8)
    fig.suptitle(f"drained biaxial to {100*axial_strain:.0f} %: 100 (blue), 200 (orange), "
                 "400 kPa (red); alpha_0 = 42.8 (solid), 50 deg (dashed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out/"beyond_drained.png", dpi=90)
    figu.suptitle("undrained biaxial to 20 %: alpha_0 = 42.8 (solid), 50 deg (dashed)",
                  fontsize=10)
    figu.tight_layout()
    figu.savefig(out/"beyond_undrained.png", dpi=90)
    plt.close(fig)
    plt.close(figu)
    text = ("Drained biaxial compression\n\n" + "\n".join(rows)
            + "\n\nUndrained biaxial compression\n\n" + "\n".join(undrained) + "\n")
    (out/"beyond_results.md").write_text(text)
    return text
