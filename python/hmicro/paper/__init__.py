"""The paper's results reproduced (Nicot & Darve, H-microdirectional model): the runs
(:mod:`~hmicro.paper.runs`), the numbers beside the paper's (:mod:`~hmicro.paper.tables`),
the figures (:mod:`~hmicro.paper.figures`) and a study beyond the paper
(:mod:`~hmicro.paper.renewal`).

``hmicro paper --out DIR`` calls :func:`reproduce`. Where ours differ from the paper's, the
notes of the tables say why. The figures depend on the runs, never the reverse.
"""
from __future__ import annotations

from pathlib import Path

from .renewal import beyond
from .runs import (FIG15_R, PRESSURES, TABLE1_PRESSURES, UNDRAINED_THETA, PaperRuns,
                   Section2Runs, compute, compute_section2, critical_R, dilatancy_angle,
                   phi_mobilised, phi_triaxial)
from .tables import section2_markdown, table_markdown

__all__ = ["reproduce", "compute", "compute_section2", "table_markdown", "section2_markdown",
           "critical_R", "dilatancy_angle", "phi_mobilised", "phi_triaxial", "beyond",
           "PaperRuns", "Section2Runs", "FIG15_R", "PRESSURES", "TABLE1_PRESSURES",
           "UNDRAINED_THETA"]


def reproduce(out: str | Path, quick: bool = False, progress: bool = False) -> PaperRuns:
    """Compute everything (sections 2 and 3.2), write the PNG figures and
    ``paper_results.md`` into ``out``. Returns the section 3.2 runs, with the section 2 runs
    as ``.section2``."""
    from . import figures
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pr = compute(quick=quick)
    s2 = compute_section2(quick=quick, hmodel_compression=pr.runs["compression"])
    pr.section2 = s2
    figures.paper_figures(pr, out)
    figures.section2_figures(s2, out)
    (out / "paper_results.md").write_text(table_markdown(pr) + "\n" + section2_markdown(s2))
    return pr
