"""Beyond the paper: drained and undrained biaxial compression with hexagon renewal towards a
critical state (docs/critical_state.md). One study that runs, tabulates and plots together
(``hmicro paper --beyond``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import lab
from ..materials import HModel

__all__ = ["beyond", "BEYOND_RULES", "BEYOND_ALPHA0", "BEYOND_P0"]


#: the renewal rules compared by :func:`beyond`: label -> HModel keywords over Table 2 (the
#: last one changes the material: contacts 100 times stiffer, the limit p/kn -> 0)
BEYOND_RULES = {
    "paper (no renewal)": dict(lambda_h=0.0, alpha_birth=0.0),
    "births at alpha_0": dict(lambda_h=10.0, alpha_birth=42.8),
    "births at 51 deg": dict(lambda_h=10.0, alpha_birth=51.0),
    "births from the void ratio": dict(lambda_h=10.0, alpha_birth=0.0),
    "births at the packing void ratio": dict(lambda_h=10.0, alpha_birth=0.0, renew_rule=1),
    "packing, births loaded": dict(lambda_h=10.0, alpha_birth=0.0, renew_rule=5),
    "packing void ratio, kn x 100": dict(lambda_h=10.0, alpha_birth=0.0, renew_rule=1,
                                         kn=1.0e8, kt=5.0e7)}
#: initial densities (alpha_0, deg) and pressures (Pa) of :func:`beyond`
BEYOND_ALPHA0 = (42.8, 50.0)
BEYOND_P0 = (100e3, 200e3, 400e3)


def beyond(out, axial_strain: float = 1.0, steps: int = 1000, ndir: int = 36) -> str:
    """Drained (and undrained) biaxial compression to ``axial_strain`` at 100, 200, 400 kPa
    from two initial densities, with and without hexagon renewal: figures
    ``beyond_drained.png``, ``beyond_undrained.png`` and the table ``beyond_results.md`` in
    ``out``. The void ratio is the macroscopic one, (1 + e0) exp(-eps_v) - 1. M is the mean
    q/p over the second half of the run and over its last 10 % of axial strain (that one's
    range in brackets: q/p waves as the renewed cohorts open and are replaced, so the long
    mean is the steadier figure). Returns the table (markdown)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    e_end = f"{100*axial_strain:.0f} %"
    e_win = f"{100*(axial_strain - 0.1):.0f}-{100*axial_strain:.0f} %"
    e_half = f"{50*axial_strain:.0f}-{100*axial_strain:.0f} %"
    marks = (axial_strain/3, 2*axial_strain/3, axial_strain)
    rows = [f"| rule | alpha_0 | p0 (kPa) | peak q/p | q/p at "
            f"{' / '.join(f'{100*x:.0f}' for x in marks)} % | M (mean q/p over {e_half}) | "
            f"mean q/p over {e_win} | "
            f"deps_v/deps_1 over {e_win} | e at {e_end} | p at {e_end} (kPa) |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    undrained = ["| rule | alpha_0 | p0 (kPa) | p at 10 / 20 % (kPa) | q/p at 10 / 20 % |",
                 "|---|---|---|---|---|"]
    nr = len(BEYOND_RULES)
    fig, ax = plt.subplots(3, nr, figsize=(4.2*nr, 10), squeeze=False)
    figu, axu = plt.subplots(1, nr, figsize=(4.2*nr, 3.6), squeeze=False)
    colors = {100e3: "tab:blue", 200e3: "tab:orange", 400e3: "tab:red"}
    for j, (label, kw) in enumerate(BEYOND_RULES.items()):
        for a0 in BEYOND_ALPHA0:
            ls = "-" if a0 == BEYOND_ALPHA0[0] else "--"
            ends = []
            for p0 in BEYOND_P0:
                m = HModel.paper_table2(ndir=ndir, alpha0=a0, **kw)
                r = lab.drained_biaxial(m, p0=p0, axial_strain=axial_strain, steps=steps)
                d = r.data
                ea, ev = np.abs(d["axial_strain"]), d["volumetric_strain"]
                eta = d["q"]/d["p"]
                e = (1.0 + d["void_ratio"][0])*np.exp(-ev) - 1.0
                at = [int(np.argmin(np.abs(ea - x))) for x in marks]
                i0 = int(np.argmin(np.abs(ea - (axial_strain - 0.1))))
                ih = int(np.argmin(np.abs(ea - 0.5*axial_strain)))
                dv = (ev[-1] - ev[i0])/(ea[-1] - ea[i0])
                w = eta[i0:]
                rows.append(f"| {label} | {a0:g} | {p0/1e3:.0f} | {eta.max():.3f} | "
                            f"{' / '.join(f'{eta[i]:.3f}' for i in at)} | {eta[ih:].mean():.3f} | "
                            f"{w.mean():.3f} "
                            f"[{w.min():.3f}, {w.max():.3f}] | "
                            f"{dv:+.3f} | {e[-1]:.4f} | {d['p'][-1]/1e3:.0f} |")
                ax[0, j].plot(100*ea, eta, ls, color=colors[p0], lw=1)
                ax[1, j].plot(100*ea, e, ls, color=colors[p0], lw=1)
                ends.append((d["p"][-1], e[-1]))
            pe = np.array(ends)
            ax[2, j].semilogx(pe[:, 0]/1e3, pe[:, 1], "o" + ls, color="k", mfc="none" if ls == "--" else "k",
                              label=f"alpha_0 = {a0:g} deg")
        for a0 in BEYOND_ALPHA0:
            for p0 in BEYOND_P0:
                m = HModel.paper_table2(ndir=ndir, alpha0=a0, **kw)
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
    fig.suptitle(f"drained biaxial to {e_end}: 100 (blue), 200 (orange), "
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
