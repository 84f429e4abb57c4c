"""The Python/kernel boundary: the one place that calls the compiled kernel
(``hmicro._kernel``, through :mod:`hmicro.kernel.api`) and the PROPS/STATEV layouts by name
(:mod:`hmicro.kernel.layouts`)."""
from __future__ import annotations

from . import api
from .api import check, message, status_info
from .layouts import Entry, Layout, layout, layout_of

__all__ = ["api", "check", "message", "status_info", "Entry", "Layout", "layout",
           "layout_of"]
