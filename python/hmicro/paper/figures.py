"""The paper's figures (matplotlib, imported lazily, Agg backend) from the runs of
:mod:`hmicro.paper.runs`: section 3.2 (H-model) and section 2 (microdirectional model).
Figures depend on the runs, never the reverse."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import stability as stab
from ..analysis.plot import _plt, _save
from .runs import FIG15_R, PRESSURES, TABLE1_PRESSURES, UNDRAINED_THETA

__all__ = ["paper_figures", "section2_figures"]


def paper_figures(pr, out, figures: list | None = None) -> list[Path]:
    """The figures of section 3.2 from :func:`hmicro.paper.compute` results; the (closed)
    Figure objects are appended to ``figures`` if given."""
    plt = _plt()
    out = Path(out)
    R = pr.runs
    files = []

    # Fig. 8
    fig, ax = plt.subplots(figsize=(5, 4))
    a = np.linspace(20.0, 60.0, 200)
    ar = np.radians(a)
    ax.plot(a, 4*np.sin(ar)*(1 + np.cos(ar))/np.pi - 1, "k-",
            label="Eq. 24 (geometry, d1 = d2 = 2 rg)")
    ax.plot(pr.fig8["alpha0"], pr.fig8["e_kernel"], "o",
            label="kernel: MaterialPoint at p0 = 1 Pa")
    ax.axvline(pr.fig8["amin"], color="grey", ls=":", label="admissible alpha0 >= "
               f"{pr.fig8['amin']:.1f} deg (phi_g = {pr.material.phi_g:g})")
    ax.set(xlabel="initial opening angle alpha0 (deg)", ylabel="void ratio e",
           title="Fig. 8: void ratio of the hexagon assembly")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    files.append(out / "fig08_void_ratio.png")
    _save(fig, files[-1], figures)

    # Figs 9-10
    c = R["compression"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(100*c.axial_strain, c.q/1e3)
    ax[0].set(xlabel="axial strain (%)", ylabel="q = s1 - s2 (kPa)",
              title="Fig. 9: drained biaxial compression, 200 kPa")
    ax[1].plot(100*c.axial_strain, 100*c.volumetric_strain)
    ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0",
              title="Fig. 10")
    for x in ax:
        x.grid(alpha=0.3)
    files.append(out / "fig09_10_drained_compression.png")
    _save(fig, files[-1], figures)

    # Fig. 11 (polar): alpha against the hexagon direction; theta and theta + pi alike
    i0 = c.index_of("axial_strain", 0.0)
    i2 = c.index_of("axial_strain", 0.02)
    f0, f2 = c.fabric(i0), c.fabric(i2)
    th = np.concatenate([f0["theta"], f0["theta"] + np.pi, [f0["theta"][0] + 2*np.pi]])

    def ring(f):
        a_ = np.degrees(f["alpha"])
        return np.concatenate([a_, a_, a_[:1]])
    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="polar")
    ax.plot(th, ring(f0), "k--", label="initial (isotropic)")
    ax.plot(th, ring(f2), "b-", label=f"axial strain {100*c.axial_strain[i2]:.1f} %")
    op = np.concatenate([f2["regime"] == 2]*2 + [[f2["regime"][0] == 2]])
    ax.plot(th[op], ring(f2)[op], "r.", ms=3, label="open hexagons")
    allv = np.concatenate([ring(f0), ring(f2)])
    ax.set_rorigin(allv.min() - 4.0)
    ax.set_ylim(allv.min() - 1.0, allv.max() + 0.5)
    ax.set_rticks(np.round(np.linspace(allv.min(), allv.max(), 3), 1))
    ax.set_rlabel_position(112.5)                 # between the 90 and 135 deg labels
    ax.set_title("Fig. 11: opening angle alpha (deg) against direction theta\n"
                 "(axial direction x1 at theta = 0)", fontsize=9)
    # below the polar axes, clear of the angle labels
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3)
    files.append(out / "fig11_opening_angle.png")
    _save(fig, files[-1], figures)

    # Figs 12-13
    e = R["extension"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for r_, lab_ in ((c, "compression"), (e, "extension")):
        ax[0].plot(100*r_.axial_strain, r_.q/1e3, label=lab_)
        ax[1].plot(100*r_.axial_strain, 100*r_.volumetric_strain, label=lab_)
    ax[0].axhline(-200, color="grey", ls=":", label="q = -p0 (paper's plateau)")
    ax[0].set(xlabel="axial strain (%)", ylabel="q (kPa)", title="Fig. 12")
    ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0",
              title="Fig. 13")
    for x in ax:
        x.grid(alpha=0.3)
        x.legend(fontsize=8)
    files.append(out / "fig12_13_compression_extension.png")
    _save(fig, files[-1], figures)

    # Fig. 14
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for p in PRESSURES:
        r_ = R[f"p{int(p/1e3)}"]
        ax[0].plot(100*r_.axial_strain, r_.q/r_.p, label=f"{p/1e3:g} kPa")
    lg = R["compression_long"]
    l1, = ax[1].plot(100*lg.axial_strain, lg.q/lg.p, "C0-", label="q/p, 200 kPa (left axis)")
    ax1r = ax[1].twinx()                          # a second quantity: its own labelled axis
    l2, = ax1r.plot(100*lg.axial_strain, lg.fraction_open, "C1-",
                    label="fraction of open hexagons (right axis)")
    ax1r.set_ylabel("fraction of open hexagons (-)", color="C1")
    ax1r.tick_params(axis="y", colors="C1")
    ax1r.set_ylim(0, 1.05)
    ax[1].set_ylabel("q/p = 2(s1 - s2)/(s1 + s2)", color="C0")
    ax[1].tick_params(axis="y", colors="C0")
    ax[1].set_ylim(0, None)
    ax[0].axhline(1.0, color="grey", ls=":", label="paper's residual value")
    ax[0].set(xlabel="axial strain (%)", ylabel="q/p = 2(s1 - s2)/(s1 + s2)",
              title="Fig. 14: stress ratio at 100-400 kPa")
    ax[1].set(xlabel="axial strain (%)", title="200 kPa continued to 50 %: no residual plateau")
    ax[0].legend(fontsize=8)
    ax[1].legend(handles=[l1, l2], fontsize=8, loc="center right")
    for x in ax:
        x.grid(alpha=0.3)
    files.append(out / "fig14_stress_ratio.png")
    _save(fig, files[-1], figures)

    # Fig. 15 and the second-order work along its paths
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.4))
    fig2, ax2 = plt.subplots(1, 2, figsize=(10, 4))
    eig_lo, eig_hi = [], []
    for r in FIG15_R:
        r_ = R[f"R{r:g}"]
        cs = stab.conjugate_stress(r_, r)
        ax[0].plot(100*r_.axial_strain, cs/1e3, label=f"R = {r:g}")
        ax[1].plot(r_.p/1e3, r_.q/1e3, label=f"R = {r:g}")
        ip = stab.limit_state(r_, r)
        if ip is not None:
            ax[0].plot(100*r_.axial_strain[ip], cs[ip]/1e3, "k.", ms=7, zorder=3)
        w = stab.second_order_work(r_)
        ax2[0].plot(100*r_.axial_strain[1:], w, label=f"R = {r:g}")
        me = stab.tangent_spectrum(r_)["min_eig"]/1e6
        ax2[1].plot(100*r_.axial_strain, me, label=f"R = {r:g}")
        eig_lo.append(float(np.nanmin(me)))
        eig_hi.append(float(np.nanmax(me)))
    ax[0].plot([], [], "k.", ms=7, label="limit state (peak)")
    # every curve on the scale: R = -1 rises to several MPa, and for R < -1 the paths start
    # below zero (s1 + R s2 = (1 + R) p0): symmetric log beyond +-100 kPa
    ax[0].set_yscale("symlog", linthresh=100.0, linscale=1.0)
    ax[0].set(xlabel="axial strain (%)", ylabel="s1 + R s2 (kPa, log beyond +-100)",
              title="Fig. 15: strain paths deps2 = R deps1")
    ax[1].set(xlabel="p = (s1 + s2)/2 (kPa)", ylabel="q = s1 - s2 (kPa)",
              title="stress paths")
    ax2[0].axhline(0, color="k", lw=0.8)
    ax2[0].set(xlabel="axial strain (%)", ylabel="d2W / (|dsigma| |deps|)",
               title="second-order work, Fig. 15 paths")
    ax2[1].axhline(0, color="k", lw=0.8)
    # the first increments are elastic (tens of MPa): symmetric log scale above 1 MPa
    ax2[1].set_yscale("symlog", linthresh=1.0)
    lo_, hi_ = min(eig_lo), max(eig_hi)
    ax2[1].set_ylim(lo_ - 0.5*abs(lo_), hi_ + 0.5*abs(hi_))
    ax2[1].set(xlabel="axial strain (%)", ylabel="smallest eigenvalue of K^s (MPa)",
               title="tangent, symmetric part (log beyond 1 MPa)")
    for x in list(ax) + list(ax2):
        x.grid(alpha=0.3)
    for x in ax2:
        x.legend(fontsize=7)
    # one legend for both panels, below them, clear of the curves
    h, lab_ = ax[0].get_legend_handles_labels()
    fig.legend(h, lab_, loc="lower center", ncol=len(h), fontsize=8, frameon=False)
    files.append(out / "fig15_proportional.png")
    _save(fig, files[-1], figures, rect=(0, 0.07, 1, 1))
    files.append(out / "fig15_second_order_work.png")
    _save(fig2, files[-1], figures)

    if "envelope_R-1.5" in R:
        env = R["envelope_R-1.5"]
        fig = plt.figure(figsize=(5.5, 5))
        ax = fig.add_subplot(projection="polar")
        ax.plot(np.append(env["beta"], env["beta"][0]), np.append(env["d2w"], env["d2w"][0]))
        ax.plot(env["beta"], np.zeros_like(env["beta"]), "k:", lw=0.6)
        neg = env["d2w"] < 0
        ax.plot(env["beta"][neg], env["d2w"][neg], "r.", label="d2W < 0")
        b = np.arctan2(-1.5, 1.0)
        ax.plot([b, b], [-1, 1], "g-", label="path direction, R = -1.5")
        ax.set_rmin(-1)
        ax.set_rmax(1)
        ax.set_rticks([-0.5, 0.0, 0.5, 1.0])
        ax.set_rlabel_position(112.5)             # clear of the curve and the angle labels
        ax.set_title("normalised d2W for strain probes (eps1, eps2)\n"
                     "at the limit state of R = -1.5 (radius: d2W, centre -1)", fontsize=9)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2)
        files.append(out / "fig15_envelope.png")
        _save(fig, files[-1], figures)
    return files


def section2_figures(s2, out, figures: list | None = None) -> list[Path]:
    """The figures of section 2 (microdirectional model, Table 1) from
    :func:`hmicro.paper.compute_section2` results; the (closed) Figure objects are appended
    to ``figures`` if given."""
    plt = _plt()
    out = Path(out)
    R = s2.runs
    files = []

    # Figs 3-4: calibration at 109 kPa with the unload-reload loop
    m, ur = R["p109"], R["unload_reload"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(100*m.axial_strain, m.q/1e3, "k-", lw=0.8, label="monotonic")
    ax[0].plot(100*ur.axial_strain, ur.q/1e3, "C0-", label="unload-reload at q = 200 kPa")
    ax[0].set(xlabel="axial strain (%)", ylabel="q = s1 - s3 (kPa)",
              title="Fig. 3: Table 1, drained triaxial, 109 kPa")
    ax[1].plot(100*m.axial_strain, 100*m.volumetric_strain, "k-", lw=0.8)
    ax[1].plot(100*ur.axial_strain, 100*ur.volumetric_strain, "C0-")
    ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0",
              title="Fig. 4")
    ax[0].legend(fontsize=8)
    for x in ax:
        x.grid(alpha=0.3)
    files.append(out / "sec2_fig03_04_calibration.png")
    _save(fig, files[-1], figures)

    # Fig. 5: validation at 200 and 300 kPa
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for p in TABLE1_PRESSURES:
        r = R[f"p{int(p/1e3)}"]
        ax[0].plot(100*r.axial_strain, r.q/1e3, label=f"{p/1e3:g} kPa")
        ax[1].plot(100*r.axial_strain, 100*r.volumetric_strain, label=f"{p/1e3:g} kPa")
    ax[0].set(xlabel="axial strain (%)", ylabel="q (kPa)",
              title="Fig. 5: validation, same constants")
    ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0")
    for x in ax:
        x.legend(fontsize=8)
        x.grid(alpha=0.3)
    files.append(out / "sec2_fig05_validation.png")
    _save(fig, files[-1], figures)

    # section 2.2: undrained, large and small cone (and 60 deg > 54.7 deg for reference)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for th in UNDRAINED_THETA + (60.0,):
        r = R[f"undrained_{th:g}"]
        ls = ":" if th == 60.0 else "-"
        ax[0].plot(r.p/1e3, r.q/1e3, ls, label=f"theta_e = {th:g} deg")
        ax[1].plot(100*r.axial_strain, r.q/1e3, ls, label=f"theta_e = {th:g} deg")
    ax[0].set(xlabel="p' = (s1 + 2 s3)/3 (kPa)", ylabel="q (kPa)",
              title="undrained triaxial, 109 kPa (section 2.2)")
    ax[1].set(xlabel="axial strain (%)", ylabel="q (kPa)")
    for x in ax:
        x.legend(fontsize=8)
        x.grid(alpha=0.3)
    files.append(out / "sec2_undrained_theta_e.png")
    _save(fig, files[-1], figures)

    # Eq. 8: cone off, axial contact force and the response beside the cone and the H-model
    off, gn = R["cone_off"], R["cone_off_gn_axial"]
    e8 = s2.numbers["eq8"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    e1 = off.axial_strain
    ax[0].plot(100*e1, (gn - gn[0])/1e6, "o", ms=2, label="kernel: axial direction")
    ax[0].plot(100*e1, e8["En"]*e1/1e6, "k-", lw=0.8, label="Eq. 8: kn DENS e1")
    ax[0].set(xlabel="axial strain (%)", ylabel="scaled normal force increment (MPa)",
              title="Eq. 8, cone off, 200 kPa")
    ax[1].plot(100*e1, off.q/1e3, label="microdirectional, cone off (triaxial)")
    on = R["p200"]
    keep = on.axial_strain <= e1[-1] + 1e-12
    ax[1].plot(100*on.axial_strain[keep], on.q[keep]/1e3,
               label=f"microdirectional, theta_e = {s2.material.theta_e:g} deg")
    h = R["hmodel"]
    ax[1].plot(100*h.axial_strain, h.q/1e3, label="H-model, Table 2 (biaxial)")
    ax[1].set(xlabel="axial strain (%)", ylabel="q (kPa)", title="drained compression, 200 kPa")
    for x in ax:
        x.legend(fontsize=8)
        x.grid(alpha=0.3)
    files.append(out / "sec2_eq8_cone_off.png")
    _save(fig, files[-1], figures)
    return files
