"""Files in: test specifications (TOML, :mod:`~hmicro.io.spec`, ``hmicro run``) and lab-data
files (CSV, :mod:`~hmicro.io.labdata`, :func:`~hmicro.io.labdata.read_lab_test`). The
driver's own CSV/NPZ results are written and read by :class:`hmicro.Result`."""
from __future__ import annotations

from .labdata import LabDataError, LabTest, parse_quantity, read_lab_test
from .spec import load_spec, run_spec

__all__ = ["LabDataError", "LabTest", "parse_quantity", "read_lab_test", "load_spec",
           "run_spec"]
