"""Exceptions and warnings of hmicro.

Every failure of the Fortran kernel comes back as a status code; the messages are written by
the kernel itself (``hm_material:material_message``), so Python and FE hosts say the same.
The Python layer adds :class:`OptionError` (an option of the driver or of a lab test out of
its range), :class:`SpecError` (a TOML specification that does not match the schema) and the
:class:`UnitWarning` category (a value that is almost certainly in the wrong unit).
"""
from __future__ import annotations

import os
from typing import Sequence

__all__ = [
    "KernelError",
    "ConfigurationError",
    "InitialStateError",
    "IncrementError",
    "StateError",
    "OptionError",
    "SpecError",
    "UnitWarning",
]


class KernelError(RuntimeError):
    """A failure reported by the hmicro kernel.

    Attributes
    ----------
    status : int
        Kernel status code.
    name : str
        Short name of the code (``'NSTATV'``, ``'INCREMENT_TOO_LARGE'``, ...).
    recoverable : bool
        True when a smaller increment may succeed (an FE host would cut back).
    info : tuple of float
        The kernel's details for the message.
    """

    def __init__(self, message: str, status: int, name: str, recoverable: bool,
                 info: Sequence[float] = ()):
        super().__init__(message)
        self.status = int(status)
        self.name = name
        self.recoverable = bool(recoverable)
        self.info = tuple(float(x) for x in info)


class ConfigurationError(KernelError, ValueError):
    """Impossible parameters, too few state variables, unsupported NTENS, 3D strains."""


class InitialStateError(KernelError, ValueError):
    """The initial stress cannot be carried by admissible contact forces."""


class IncrementError(KernelError):
    """The increment was refused (NaN, too large, no convergence); state unchanged."""


class StateError(KernelError):
    """STATEV does not belong to this material or is corrupt."""


_CLASS_OF = {
    "NONFINITE_STRAIN": IncrementError,
    "INCREMENT_TOO_LARGE": IncrementError,
    "NO_CONVERGENCE": IncrementError,
    "NPROPS": ConfigurationError,
    "BAD_MODEL": ConfigurationError,
    "BAD_PARAMETER": ConfigurationError,
    "NSTATV": ConfigurationError,
    "NTENS": ConfigurationError,
    "OUT_OF_PLANE": ConfigurationError,
    "STIFFNESS_RANGE": ConfigurationError,
    "INADMISSIBLE_INITIAL": InitialStateError,
    "INITIAL_STRESS": InitialStateError,
    "STATE": StateError,
}


def error_class(name: str) -> type[KernelError]:
    """Exception class for a status name."""
    return _CLASS_OF.get(name, KernelError)


class OptionError(ValueError):
    """An option (of :class:`~hmicro.Driver`, a :class:`~hmicro.Step`, a lab test or the
    command line) outside its range.

    Attributes
    ----------
    option : str
        The option's name (``'max_iter'``, ``'steps'``, ...).
    value : object
        The value given.
    allowed : str
        What is allowed (``'a whole number from 1 to 1000'``).
    """

    def __init__(self, option: str, value: object, allowed: str, problem: str | None = None):
        self.option = option
        self.value = value
        self.allowed = allowed
        self.problem = problem or f"{value!r} is not allowed"
        super().__init__(f"{option}: {self.problem}; {allowed}")


class SpecError(ValueError):
    """A TOML test specification that does not match the schema (:mod:`hmicro.spec`).

    The message reads ``FILE: [table] key: what is wrong; what is allowed``.

    Attributes
    ----------
    path : str
        The spec file.
    table : str
        The table (``'material'``, ``'step 2'``, ...), or ``''`` for the top level.
    key : str
        The key, or ``''`` when the problem concerns the whole table or file.
    problem, allowed : str
        What is wrong, and what is allowed.
    """

    def __init__(self, path: str | os.PathLike, table: str, key: str, problem: str,
                 allowed: str = ""):
        self.path = str(path)
        self.table = table
        self.key = key
        self.problem = problem
        self.allowed = allowed
        where = (table if table.startswith("[") else f"[{table}]") if table else ""
        what = f" {key}: " if key and table else (f"{key}: " if key else
                                                     (": " if table else ""))
        tail = f"; {allowed}" if allowed else ""
        super().__init__(f"{self.path}: {where}{what}{problem}{tail}")


class UnitWarning(UserWarning):
    """A value that is almost certainly in the wrong unit (radians for degrees, Pa for kPa,
    a stiffness in kN/m beside a pressure in Pa, ...). The message names the likely unit.

    Silence it with ``warnings.simplefilter("ignore", hmicro.UnitWarning)`` when the value
    is meant; turn it into an error with ``"error"``."""
