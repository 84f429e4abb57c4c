"""Laboratory tests on one material point (:mod:`~hmicro.lab.standard`: isotropic, drained
and undrained biaxial and triaxial, proportional strain, oedometer, cyclic), a lab test over
a parameter grid (:mod:`~hmicro.lab.sweep`) and the executors that spread many runs over
processes or a Dask cluster (:mod:`~hmicro.lab.executors`, used by the sweep and by
:mod:`hmicro.calibration`).

``hmicro.lab.__all__`` lists the standard tests only (the TOML specs and the sweep take a
test by that name)."""
from __future__ import annotations

from .standard import (cyclic, drained_biaxial, drained_triaxial, isotropic, oedometer,
                       proportional_strain, run_steps, undrained_biaxial, undrained_triaxial)

__all__ = ["isotropic", "drained_biaxial", "undrained_biaxial", "proportional_strain",
           "oedometer", "cyclic", "drained_triaxial", "undrained_triaxial", "run_steps"]
