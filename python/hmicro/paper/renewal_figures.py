"""The paper's Figs 9, 10, 12, 14 and 15 (section 3.2, Table 2) with and without hexagon
renewal (docs/critical_state.md), side by side, with the paper's statements beside the numbers
of both models.

``hmicro paper --beyond --out DIR`` calls :func:`renewal_figures` (after
:func:`hmicro.paper.beyond`). Both models are Table 2 with the same directions and increments as
``hmicro paper`` (90 directions, 1000 increments per 10 % axial strain); the renewed model adds
``lambda_h``, ``alpha_birth`` and ``renew_rule`` (default: the best rule of
docs/critical_state.md, births at the packing's void ratio loaded under the mean stress,
RENEW_RULE = 5, LAMBDA_H = 10).
The runs go further than the paper's figures (to 100 % axial strain) so that the residual
state shows. Nothing is fitted.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import lab
from ..analysis import stability as stab
from ..materials import HModel
from .runs import FIG15_R, critical_R

__all__ = ["RENEWAL_RULE", "RenewalRuns", "compute_renewal", "renewal_markdown",
           "renewal_figures"]

#: the renewal rule of the comparison: (lambda_h, alpha_birth in deg, renew_rule); the
#: packing rule with loaded births (docs/critical_state.md#loaded-births) needs alpha_birth = 0
RENEWAL_RULE = (10.0, 0.0, 5)
#: confining pressures of Fig. 14 (Pa)
FIG14_P0 = (100e3, 200e3, 300e3, 400e3)
#: the two models compared (keys of RenewalRuns.runs and .numbers)
MODELS = ("paper model", "with renewal")


@dataclass
class RenewalRuns:
    """Runs of Figs 9-15 for the paper model and the renewed one, and their numbers."""
    materials: dict
    runs: dict = field(default_factory=dict)      # model -> name -> Result
    numbers: dict = field(default_factory=dict)   # model -> name -> value
    settings: dict = field(default_factory=dict)


def _at(res, x: float) -> int:
    return int(np.argmin(np.abs(np.abs(res.axial_strain) - x)))


def _slope_v(res, a: float, b: float) -> float:
    """deps_v/deps_1 between axial strains a and b (compression positive, < 0: dilation)."""
    i, j = _at(res, a), _at(res, b)
    return float((res.volumetric_strain[j] - res.volumetric_strain[i])
                 / (abs(res.axial_strain[j]) - abs(res.axial_strain[i])))


def _mean_qp(res, a: float) -> float:
    """Mean q/p from axial strain a to the end of the run."""
    i = _at(res, a)
    return float(np.mean(res.q[i:]/res.p[i:]))


def compute_renewal(lambda_h: float = RENEWAL_RULE[0], alpha_birth: float = RENEWAL_RULE[1],
                    ndir: int = 90, per10: int = 1000, strain: float = 1.0,
                    p0: float = 200e3, quick: bool = False,
                    renew_rule: int = RENEWAL_RULE[2]) -> RenewalRuns:
    """Run Figs 9, 10, 12, 14 and 15 with the paper model (Table 2) and with renewal.

    Parameters
    ----------
    lambda_h, alpha_birth : float
        The renewal rule (docs/critical_state.md).
    ndir : int
        Directions (both models).
    per10 : int
        Increments per 10 % axial strain.
    strain : float
        Axial strain of the drained compression, extension and Fig. 14 runs (the paper's
        figures stop at 10 %; the residual state needs more).
    p0 : float
        Confining pressure of Figs 9-12 and 15 (Pa).
    quick : bool
        36 directions, 250 increments per 10 %, coarse critical R (tests).
    renew_rule : int
        RENEW_RULE of the renewed model (0: births at ``alpha_birth``; 1: at the packing's
        void ratio, with ``alpha_birth = 0``; 5: the same, loaded under the mean stress;
        docs/critical_state.md#birth-rules-tried).

    Returns
    -------
    RenewalRuns
        The runs (``runs[model][name]``, names ``compression``, ``extension``, ``p100`` ...
        ``p400``, ``R-1`` ... ``R-2.5``) and their numbers.
    """
    if quick:
        ndir, per10 = 36, 250
    mats = {MODELS[0]: HModel.paper_table2(ndir=ndir),
            MODELS[1]: HModel.paper_table2(ndir=ndir, lambda_h=lambda_h,
                                           alpha_birth=alpha_birth, renew_rule=renew_rule)}
    out = RenewalRuns(mats, settings=dict(ndir=ndir, per10=per10, strain=strain, p0=p0,
                                          lambda_h=lambda_h, alpha_birth=alpha_birth,
                                          renew_rule=renew_rule))
    n = int(round(per10*strain/0.1))
    for key, mat in mats.items():
        R, num = {}, {}
        out.runs[key], out.numbers[key] = R, num
        # Figs 9-10: drained compression
        c = lab.drained_biaxial(mat, p0, strain, n)
        R["compression"] = c
        eta = c.q/c.p
        i = int(np.argmax(eta))
        num["qp_peak"] = float(eta[i])
        num["peak_at"] = float(c.axial_strain[i])
        num["phi_peak"] = float(np.degrees(np.arcsin(eta[i]/2)))
        for x in _qp_at(strain):
            num[f"qp_{x:g}"] = float(eta[_at(c, x)])
        iv = int(np.argmax(c.volumetric_strain))
        num["max_contraction"] = float(c.volumetric_strain[iv])
        num["max_contraction_at"] = float(c.axial_strain[iv])
        num["eps_v_end"] = float(c.volumetric_strain[-1])
        num["dv_end"] = _slope_v(c, strain - 0.1, strain)
        num["open_end"] = float(c.fraction_open[-1])
        # Fig. 12: extension
        e = lab.drained_biaxial(mat, p0, strain, n, extension=True)
        R["extension"] = e
        j = int(np.argmin(e.q))
        num["ext_min_q"] = float(e.q[j])
        num["ext_min_q_at"] = float(e.axial_strain[j])
        num["ext_q_10"] = float(e.q[_at(e, 0.1)])
        num["ext_q_end"] = float(e.q[-1])
        num["ext_dv_end"] = _slope_v(e, strain - 0.1, strain)
        # Fig. 14: q/p at 100-400 kPa
        for p in FIG14_P0:
            r = c if p == p0 else lab.drained_biaxial(mat, p, strain, n)
            R[f"p{p/1e3:.0f}"] = r
        pk = [float(np.max(R[f"p{p/1e3:.0f}"].q/R[f"p{p/1e3:.0f}"].p)) for p in FIG14_P0]
        q10 = [float(r.q[_at(r, 0.1)]/r.p[_at(r, 0.1)])
               for r in (R[f"p{p/1e3:.0f}"] for p in FIG14_P0)]
        qend = [float(r.q[-1]/r.p[-1]) for r in (R[f"p{p/1e3:.0f}"] for p in FIG14_P0)]
        num["fig14_peak"], num["fig14_10"], num["fig14_end"] = pk, q10, qend
        # M: the mean q/p over the second half of the run and over its last 10 % (q/p waves
        # with renewal: the long mean is the steadier one)
        num["fig14_M"] = [_mean_qp(R[f"p{p/1e3:.0f}"], 0.5*strain) for p in FIG14_P0]
        num["fig14_M10"] = [_mean_qp(R[f"p{p/1e3:.0f}"], strain - 0.1) for p in FIG14_P0]
        # Fig. 15: proportional strain paths, limit states, critical R
        f15 = {}
        for r_ in FIG15_R:
            res = lab.proportional_strain(mat, p0, r_, 0.10, per10)
            R[f"R{r_:g}"] = res
            ip = stab.limit_state(res, r_)
            f15[r_] = {"peak_axial": None if ip is None else float(res.axial_strain[ip]),
                       "final_p": float(res.p[-1])}
        num["fig15"] = f15
        tol = 0.04 if quick else 0.01
        # with renewal the undrained path (R = -1) peaks within 10 %: bracket up to -0.5
        num["critical_R_10"] = critical_R(mat, p0, 0.10, per10, hi=-0.5, tol=tol)
        num["critical_R_5"] = critical_R(mat, p0, 0.05, per10//2, hi=-0.5, tol=tol)
    return out


def _rule_text(s: dict) -> str:
    """', RENEW_RULE = n' when the rule is not 0 (the text of rule 0 is unchanged)."""
    return f", RENEW_RULE = {s['renew_rule']}" if s.get("renew_rule", 0) else ""


def _qp_at(st: float) -> list[float]:
    return sorted({x for x in (0.1, 0.2, 0.3, 0.4, 0.6) if x < st} | {st})


def _pair(rr: RenewalRuns, fmt) -> tuple[str, str]:
    return tuple(fmt(rr.numbers[k]) for k in MODELS)


def renewal_markdown(rr: RenewalRuns) -> str:
    """The paper's statements for Figs 9-15 beside the numbers of both models.

    Parameters
    ----------
    rr : RenewalRuns
        Runs from :func:`compute_renewal`.

    Returns
    -------
    str
        A markdown table: figure, quantity, the paper's statement, the paper model, with
        renewal.
    """
    s = rr.settings
    st = s["strain"]
    pc = f"{100*st:.0f} %"

    def rng(v):
        return f"{min(v):.2f}-{max(v):.2f}"
    rows = [
        ("Fig. 9", "axial strain at the peak of q/p", "about 2 %",
         *_pair(rr, lambda n: f"{100*n['peak_at']:.2f} %")),
        ("Fig. 9", "peak q/p (friction angle)", "31 deg",
         *_pair(rr, lambda n: f"{n['qp_peak']:.3f} ({n['phi_peak']:.1f} deg)")),
        ("Fig. 9/14", "q/p at " + " / ".join(f"{100*x:.0f}" for x in _qp_at(st)) + " %",
         "residual, about 1 (30 deg)",
         *_pair(rr, lambda n: " / ".join(f"{n[f'qp_{x:g}']:.3f}" for x in _qp_at(st)))),
        ("Fig. 10", "contraction then dilation", "yes",
         *_pair(rr, lambda n: f"max contraction {100*n['max_contraction']:.3f} % at "
                              f"{100*n['max_contraction_at']:.2f} %; eps_v = "
                              f"{100*n['eps_v_end']:.2f} % at {pc}")),
        ("Fig. 10", f"deps_v/deps_1 over {100*st - 10:.0f}-{pc} (< 0: dilation)",
         "(not stated)", *_pair(rr, lambda n: f"{n['dv_end']:+.3f}")),
        ("Fig. 9", f"fraction of hexagons open at {pc}", "(not stated)",
         *_pair(rr, lambda n: f"{n['open_end']:.2f}")),
        ("Fig. 12", "extension plateau of q", "-p0 = -200 kPa, no softening",
         *_pair(rr, lambda n: f"min {n['ext_min_q']/1e3:.0f} kPa at "
                              f"{100*n['ext_min_q_at']:.1f} %; {n['ext_q_10']/1e3:.0f} kPa at "
                              f"-10 %, {n['ext_q_end']/1e3:.0f} kPa at -{pc}")),
        ("Fig. 12", f"extension, deps_v/deps_1 over {100*st - 10:.0f}-{pc}", "(not stated)",
         *_pair(rr, lambda n: f"{n['ext_dv_end']:+.3f}")),
        ("Fig. 14", "peak q/p at 100-400 kPa", "(about 1)",
         *_pair(rr, lambda n: rng(n["fig14_peak"]))),
        ("Fig. 14", "q/p at 10 % at 100-400 kPa", "converge to about 1",
         *_pair(rr, lambda n: rng(n["fig14_10"]))),
        ("Fig. 14", f"q/p at {pc} at 100 / 200 / 300 / 400 kPa", "(beyond the figure)",
         *_pair(rr, lambda n: " / ".join(f"{x:.3f}" for x in n["fig14_end"]))),
        ("Fig. 14", f"M, the mean q/p over {50*st:.0f}-{pc}, at 100 / 200 / 300 / "
         "400 kPa", "(beyond the figure)",
         *_pair(rr, lambda n: " / ".join(f"{x:.3f}" for x in n["fig14_M"]))),
        ("Fig. 14", f"mean q/p over {100*st - 10:.0f}-{pc}, at 100 / 200 / 300 / 400 kPa",
         "(beyond the figure)",
         *_pair(rr, lambda n: " / ".join(f"{x:.3f}" for x in n["fig14_M10"]))),
        ("Fig. 15", "critical R (paths to 10 % / 5 %)", "-1.2",
         *_pair(rr, lambda n: f"{n['critical_R_10']:.2f} / {n['critical_R_5']:.2f}")),
        ("Fig. 15", f"R = {min(FIG15_R):g}: p at 10 %", "stresses vanish (liquefaction)",
         *_pair(rr, lambda n: f"{n['fig15'][min(FIG15_R)]['final_p']/1e3:.2f} kPa")),
        ("Fig. 15", "limit state (peak of s1 + R s2) at axial strain, R = "
         + ", ".join(f"{r:g}" for r in FIG15_R), "peak for R below the critical one",
         *_pair(rr, lambda n: ", ".join("none" if n["fig15"][r]["peak_axial"] is None
                                        else f"{100*n['fig15'][r]['peak_axial']:.2f} %"
                                        for r in FIG15_R))),
    ]
    lines = [
        "# Figs 9-15 of the paper with and without hexagon renewal",
        "",
        f"Table 2, {s['ndir']} directions, {s['per10']} increments per 10 % axial strain, "
        f"p0 = {s['p0']/1e3:.0f} kPa unless stated; renewal: LAMBDA_H = {s['lambda_h']:g}, "
        f"ALPHA_BIRTH = {s['alpha_birth']:g} deg{_rule_text(s)}. Soil convention "
        "(compression positive).",
        "",
        "| figure | quantity | paper | paper model | with renewal |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {a} | {b} | {c} | {d} | {e} |" for a, b, c, d, e in rows]
    return "\n".join(lines) + "\n"


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _same_ylim(axes):
    lo = min(a.get_ylim()[0] for a in axes)
    hi = max(a.get_ylim()[1] for a in axes)
    for a in axes:
        a.set_ylim(lo, hi)


def renewal_figures(out: str | Path, rr: RenewalRuns | None = None,
                    dpi: int = 90) -> list[Path]:
    """Write the side-by-side figures and the table.

    Parameters
    ----------
    out : str or Path
        Output directory (created if missing). Written: ``beyond_fig09_10.png``,
        ``beyond_fig12.png``, ``beyond_fig14.png``, ``beyond_fig15.png`` (left: the paper
        model, right: with renewal, on the same axes) and ``beyond_figs_results.md``
        (:func:`renewal_markdown`).
    rr : RenewalRuns, optional
        The runs; computed by :func:`compute_renewal` with its defaults if not given.
    dpi : int
        Resolution of the PNG files.

    Returns
    -------
    list of Path
        The files written, the table last.
    """
    plt = _plt()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rr = rr or compute_renewal()
    s = rr.settings
    files = []
    sub = f" (LAMBDA_H = {s['lambda_h']:g}, ALPHA_BIRTH = {s['alpha_birth']:g} deg{_rule_text(s)})"

    def titles(ax, what):
        ax[0].set_title(f"{what}: paper model", fontsize=9)
        ax[-1].set_title(f"{what}: with renewal", fontsize=9)

    # Figs 9-10
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), squeeze=False)
    for j, key in enumerate(MODELS):
        c = rr.runs[key]["compression"]
        ax[0, j].plot(100*c.axial_strain, c.q/1e3, "C0-")
        a2 = ax[0, j].twinx()
        a2.plot(100*c.axial_strain, c.q/c.p, "C1-", lw=0.8)
        a2.set_ylim(0, 1.3)
        a2.set_ylabel("q/p", color="C1")
        a2.tick_params(axis="y", colors="C1")
        ax[0, j].set(xlabel="axial strain (%)", ylabel="q = s1 - s2 (kPa)")
        ax[0, j].set_ylim(0, None)
        ax[0, j].axvspan(0, 10, color="0.92", zorder=0)
        ax[1, j].plot(100*c.axial_strain, 100*c.volumetric_strain, "C0-")
        ax[1, j].set(xlabel="axial strain (%)", ylabel="eps_v (%), contraction > 0")
        ax[1, j].axvspan(0, 10, color="0.92", zorder=0)
    titles(ax[0], "Fig. 9, drained compression, 200 kPa")
    titles(ax[1], "Fig. 10")
    _same_ylim(ax[0])
    _same_ylim(ax[1])
    for x in ax.flat:
        x.grid(alpha=0.3)
    fig.suptitle("grey: the range of the paper's figure; orange: q/p (right axis)" + sub,
                 fontsize=9)
    files.append(out/"beyond_fig09_10.png")
    _save(fig, files[-1], dpi)

    # Fig. 12 (compression and extension)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4), squeeze=False)
    for j, key in enumerate(MODELS):
        for name in ("compression", "extension"):
            r = rr.runs[key][name]
            ax[0, j].plot(100*r.axial_strain, r.q/1e3, label=name)
        ax[0, j].axhline(-s["p0"]/1e3, color="grey", ls=":", label="q = -p0 (paper's plateau)")
        ax[0, j].set(xlabel="axial strain (%)", ylabel="q (kPa)")
        ax[0, j].legend(fontsize=7)
        ax[0, j].grid(alpha=0.3)
    titles(ax[0], "Fig. 12, 200 kPa")
    _same_ylim(ax[0])
    files.append(out/"beyond_fig12.png")
    _save(fig, files[-1], dpi)

    # Fig. 14
    fig, ax = plt.subplots(1, 2, figsize=(10, 4), squeeze=False)
    for j, key in enumerate(MODELS):
        for p in FIG14_P0:
            r = rr.runs[key][f"p{p/1e3:.0f}"]
            ax[0, j].plot(100*r.axial_strain, r.q/r.p, lw=1, label=f"{p/1e3:g} kPa")
        ax[0, j].axhline(1.0, color="grey", ls=":", label="paper's residual value")
        ax[0, j].axvspan(0, 10, color="0.92", zorder=0)
        ax[0, j].set(xlabel="axial strain (%)", ylabel="q/p = 2(s1 - s2)/(s1 + s2)")
        ax[0, j].set_ylim(0, 1.2)
        ax[0, j].legend(fontsize=7)
        ax[0, j].grid(alpha=0.3)
    titles(ax[0], "Fig. 14, q/p at 100-400 kPa")
    files.append(out/"beyond_fig14.png")
    _save(fig, files[-1], dpi)

    # Fig. 15
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.4), squeeze=False)
    for j, key in enumerate(MODELS):
        for r_ in FIG15_R:
            res = rr.runs[key][f"R{r_:g}"]
            cs = stab.conjugate_stress(res, r_)
            ax[0, j].plot(100*res.axial_strain, cs/1e3, lw=1, label=f"R = {r_:g}")
            ip = stab.limit_state(res, r_)
            if ip is not None:
                ax[0, j].plot(100*res.axial_strain[ip], cs[ip]/1e3, "k.", ms=6, zorder=3)
        ax[0, j].set_yscale("symlog", linthresh=100.0, linscale=1.0)
        ax[0, j].set(xlabel="axial strain (%)", ylabel="s1 + R s2 (kPa, log beyond +-100)")
        ax[0, j].grid(alpha=0.3)
    titles(ax[0], "Fig. 15, deps2 = R deps1 (dots: limit states)")
    _same_ylim(ax[0])
    h, lab_ = ax[0, 0].get_legend_handles_labels()
    fig.legend(h, lab_, loc="lower center", ncol=len(h), fontsize=8, frameon=False)
    files.append(out/"beyond_fig15.png")
    _save(fig, files[-1], dpi, rect=(0, 0.07, 1, 1))

    files.append(out/"beyond_figs_results.md")
    files[-1].write_text(renewal_markdown(rr))
    return files


def _save(fig, path, dpi, rect=(0, 0, 1, 1)):
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)
