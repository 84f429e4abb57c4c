"""Exceptions raised for kernel status codes.

Every failure of the Fortran kernel comes back as a status code; the messages are written by
the kernel itself (``hm_material:material_message``), so Python and FE hosts say the same.
"""
from __future__ import annotations

__all__ = [
    "KernelError",
    "ConfigurationError",
    "InitialStateError",
    "IncrementError",
    "StateError",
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

    def __init__(self, message: str, status: int, name: str, recoverable: bool, info=()):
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
