"""The command line (``hmicro ...``, ``python -m hmicro ...``): the parser and the general
commands (:mod:`~hmicro.cli.main`), fit and sweep (:mod:`~hmicro.cli.fit`), the
finite-element hosts' commands (:mod:`~hmicro.cli.fe`)."""
from __future__ import annotations

from ._common import EXIT_USAGE, UsageError
from .main import COMMANDS, main

__all__ = ["main", "COMMANDS", "UsageError", "EXIT_USAGE"]
