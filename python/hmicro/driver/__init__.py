"""One material point through the kernel: the point itself (:mod:`~hmicro.driver.point`, UMAT
calls on a state), loading steps under mixed control (:mod:`~hmicro.driver.step`), the
driver that runs them in the kernel's point driver (:mod:`~hmicro.driver.driver`) and its
self-describing results (:mod:`~hmicro.driver.results`)."""
from __future__ import annotations

from .driver import Driver, DriverError, run
from .point import MaterialPoint
from .results import QUANTITIES, QUANTITIES_3D, Result
from .step import COMPONENTS, COMPONENTS_3D, Step

__all__ = ["MaterialPoint", "Step", "Driver", "DriverError", "run", "Result", "QUANTITIES",
           "QUANTITIES_3D", "COMPONENTS", "COMPONENTS_3D"]
