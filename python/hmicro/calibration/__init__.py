"""Calibration: a material fitted to lab-data files by nonlinear least squares over the
standard lab tests (:mod:`~hmicro.calibration.fitting`; ``hmicro fit``). Many runs go through
the executors of :mod:`hmicro.lab.executors`."""
from __future__ import annotations

from .fitting import Fit, FitError, fit, simulate_test

__all__ = ["fit", "Fit", "FitError", "simulate_test"]
