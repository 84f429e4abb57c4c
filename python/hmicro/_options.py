"""Checks of Python-side options (driver, steps, lab tests): type and range, with a message
naming the option and the range allowed (:class:`~hmicro.OptionError`). No physics here."""
from __future__ import annotations

import math
import numbers

from ._errors import OptionError

__all__ = ["whole", "real", "flag", "MAX_INCREMENTS", "MAX_ITER", "MAX_CUTBACKS"]

#: Most increments of one driver run (all steps together). The records take about 250 bytes
#: (2D) to 450 bytes (3D) each, and an increment costs a few microseconds to milliseconds:
#: 10^6 increments is 0.5 GB and seconds to minutes. Split longer histories into runs.
MAX_INCREMENTS = 1_000_000
#: Most Newton iterations per increment (the kernel's tangent converges in 2 to 5).
MAX_ITER = 1000
#: Most successive halvings of one increment (2**60 pieces is far below round-off).
MAX_CUTBACKS = 60


def whole(name: str, value, lo: int, hi: int | None = None) -> int:
    """``value`` as an int in [lo, hi]; whole floats (``1e3``) are accepted, 10.7 is not."""
    rng = f"a whole number from {lo:,}" + (f" to {hi:,}" if hi is not None else " up")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise OptionError(name, value, rng, f"{value!r} is not a number")
    if isinstance(value, numbers.Integral):
        v = int(value)
    else:
        f = float(value)
        if not math.isfinite(f) or f != math.floor(f):
            raise OptionError(name, value, rng, f"{value!r} is not a whole number")
        v = int(f)
    if v < lo or (hi is not None and v > hi):
        raise OptionError(name, value, rng, f"{value!r} is out of range")
    return v


def real(name: str, value, lo: float | None = None, hi: float | None = None,
         lo_open: bool = True, hi_open: bool = False, allowed: str | None = None) -> float:
    """``value`` as a finite float in the interval (lo, hi] (open/closed as asked)."""
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    rng = allowed or ("a finite number" + (" " + " and ".join(parts) if parts else ""))
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise OptionError(name, value, rng, f"{value!r} is not a number")
    v = float(value)
    ok = math.isfinite(v)
    if ok and lo is not None:
        ok = v > lo if lo_open else v >= lo
    if ok and hi is not None:
        ok = v < hi if hi_open else v <= hi
    if not ok:
        raise OptionError(name, value, rng, f"{value!r} is out of range")
    return v


def flag(name: str, value) -> bool:
    """``value`` as a bool: only True/False (and numpy bools), not ``"yes"`` or 1."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise OptionError(name, value, "true or false", f"{value!r} is not a boolean")
