"""The standard plot of a driver result (matplotlib, imported lazily, Agg backend), and the
small helpers the paper's figures share with it."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..driver.results import Result

__all__ = ["plot_result"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path, sink: list | None = None, rect=(0, 0, 1, 1)):
    """Lay out, write and close a figure; the closed Figure is kept in ``sink`` (tests
    inspect the drawn figures: curves on the scale, texts inside, legends clear of labels)."""
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=120)
    _plt().close(fig)
    if sink is not None:
        sink.append(fig)


def _stress_scale(unit: str) -> tuple[float, str]:
    """Display factor and unit for stresses given in ``unit``: Pa is shown in kPa, any other
    unit as it is."""
    if unit == "Pa":
        return 1e-3, "kPa"
    return 1.0, unit


def plot_result(res: Result, path: str | os.PathLike, title: str = "",
                stress_unit: str | None = None) -> Figure:
    """q and volumetric strain against axial strain, and the stress path.

    Strains in %; stresses in kPa when the result's stress unit is Pa, else in that unit
    (``res.units["q"]``; ``stress_unit`` overrides it, e.g. ``"kPa"`` for a material given in
    kN/m, m, kPa). The axis labels follow the result: 2D (biaxial, p = (s1 + s2)/2,
    q = s1 - s2) or 3D (triaxial, p = (s1 + 2 s3)/3, q = s1 - s3). Returns the (closed)
    matplotlib Figure.
    """
    plt = _plt()
    unit = stress_unit or res.units.get("q", "Pa")
    f, u = _stress_scale(unit)
    three_d = res.ntens == 6
    qlab = "q = s1 - s3" if three_d else "q = s1 - s2"
    plab = "p = (s1 + 2 s3)/3" if three_d else "p = (s1 + s2)/2"
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    e1 = 100*res.axial_strain
    ax[0].plot(e1, f*res.q)
    ax[0].set(xlabel="axial strain (%)", ylabel=f"{qlab} ({u})")
    ax[1].plot(e1, 100*res.volumetric_strain)
    ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0")
    ax[2].plot(f*res.p, f*res.q)
    ax[2].set(xlabel=f"{plab} ({u})", ylabel=f"q ({u})")
    for a in ax:
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return fig
