"""The paper's numbers beside ours, as markdown tables with notes on the differences, from
the runs of :mod:`hmicro.paper.runs`."""
from __future__ import annotations

from .runs import FIG15_R, TABLE1_PRESSURES, UNDRAINED_THETA, PaperRuns, Section2Runs

__all__ = ["table_markdown", "section2_markdown"]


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
