"""What is done with material-point results beyond running them: stability (second-order
work, tangent spectra, response envelopes; :mod:`hmicro.analysis.stability`) and the
standard plot of a result (:func:`~hmicro.analysis.plot.plot_result`)."""
from __future__ import annotations

from . import stability
from .plot import plot_result

__all__ = ["stability", "plot_result"]
