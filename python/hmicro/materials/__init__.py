"""Material definitions: parameters -> PROPS, NSTATV and names, read from the kernel's tables.
One module per model; :mod:`hmicro.materials.base` holds the :class:`Material` protocol and
the code the models share."""
from __future__ import annotations

from .base import MODEL_ELASTIC, MODEL_HMICRO, MODEL_MICRODIR, Material, MaterialBase
from .elastic import Elastic
from .hmodel import HModel
from .microdir import PAPER_DENS, PAPER_LAMBDA, MicroDirectional

__all__ = ["Material", "MaterialBase", "Elastic", "HModel", "MicroDirectional", "MODEL_ELASTIC",
           "MODEL_HMICRO",
           "MODEL_MICRODIR", "PAPER_DENS", "PAPER_LAMBDA"]
