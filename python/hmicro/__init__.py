"""hmicro: the micromechanical models of Nicot and Darve for granular soils.

One Fortran 2008 kernel (the H-microdirectional model) behind the standard Abaqus UMAT
interface, the same compiled code serving FE hosts (``library_path()``) and Python.

Quick start::

    import hmicro
    mat = hmicro.HModel.paper_table2()          # Table 2 of the paper, SI units
    point = hmicro.MaterialPoint(mat, p0=200e3)  # isotropic 200 kPa
    stress, ddsdde = point.update([-1e-4, 0, 0, 0])   # tension positive, like a UMAT

    res = hmicro.lab.drained_biaxial(mat, p0=200e3, axial_strain=0.10, steps=1000)
    res.q, res.volumetric_strain                 # soil convention: compression positive
    res.to_csv("biaxial.csv")

Mixed control: ``hmicro.Step("ESE", target=(0.10, 200e3, 0), increments=1000)`` and
``hmicro.run(mat, steps, p0=200e3)``; stability: ``hmicro.stability``; the paper's figures:
``hmicro paper --out DIR``.
"""
from __future__ import annotations

import sys
from importlib.metadata import PackageNotFoundError, version as _version
from pathlib import Path

from . import kernel
from ._errors import (ConfigurationError, IncrementError, InitialStateError, KernelError,
                      OptionError, SpecError, StateError, UnitWarning)
from .materials import Elastic, HModel, Material, MicroDirectional
from .driver import Driver, DriverError, MaterialPoint, Result, Step, run
from . import lab
from .analysis import stability
from .io.labdata import LabDataError, LabTest, read_lab_test
from .calibration import Fit, FitError, fit
from .lab.sweep import SweepTable, sweep

try:
    #: The installed package's version; its one source is ``project(version: ...)`` in meson.build.
    __version__ = _version("hmicro")
except PackageNotFoundError:   # not installed (a source tree on sys.path)
    __version__ = "0+unknown"

__all__ = [
    "HModel",
    "MicroDirectional",
    "Elastic",
    "Material",
    "MaterialPoint",
    "Step",
    "Driver",
    "DriverError",
    "run",
    "Result",
    "lab",
    "stability",
    "LabTest",
    "LabDataError",
    "read_lab_test",
    "fit",
    "Fit",
    "FitError",
    "sweep",
    "SweepTable",
    "KernelError",
    "ConfigurationError",
    "InitialStateError",
    "IncrementError",
    "StateError",
    "OptionError",
    "SpecError",
    "UnitWarning",
    "library_path",
    "include_path",
    "abaqus_source_path",
]

if sys.platform == "win32":
    _LIBNAME = "libhmicro_umat.dll"
elif sys.platform == "darwin":
    _LIBNAME = "libhmicro_umat.dylib"
else:
    _LIBNAME = "libhmicro_umat.so"


def _search_dirs() -> list[Path]:
    # Installed: everything in site-packages/hmicro/. Editable (meson-python): __file__ is in
    # the source tree while _kernel and the shared library are in the build directory.
    seen: list[Path] = []
    for d in (Path(__file__).resolve().parent, kernel.api.extension_dir()):
        if d not in seen:
            seen.append(d)
    return seen


def library_path() -> str:
    """Absolute path of the shared library that exports the UMAT (``umat_``, ``hmicro_umat``)."""
    for d in _search_dirs():
        p = d / _LIBNAME
        if p.is_file():
            return str(p)
    raise FileNotFoundError(f"{_LIBNAME} not found in {[str(d) for d in _search_dirs()]}")


def include_path() -> str:
    """Directory holding ``hmicro.h``, the C interface of the shared library."""
    for d in _search_dirs():
        if (d / "include" / "hmicro.h").is_file():
            return str(d / "include")
    src = Path(__file__).resolve().parents[2] / "include"   # editable install: source tree
    if (src / "hmicro.h").is_file():
        return str(src)
    raise FileNotFoundError(f"hmicro.h not found near {[str(d) for d in _search_dirs()]}")


def abaqus_source_path() -> str:
    """The single-file Fortran UMAT for Abaqus (``abaqus job=JOB user=<this file>``)."""
    for d in _search_dirs():
        p = d / "abaqus" / "hmicro_umat_abaqus.f"
        if p.is_file():
            return str(p)
        p = d / "hmicro_umat_abaqus.f"            # editable install: the build directory
        if p.is_file():
            return str(p)
    raise FileNotFoundError(f"hmicro_umat_abaqus.f not found in {[str(d) for d in _search_dirs()]}")


def core_library_path() -> str:
    """Static archive of the kernel (``libhmcore.a``, with ``umat_``) for linking into hosts."""
    for d in _search_dirs():
        p = d / "libhmcore.a"
        if p.is_file():
            return str(p)
    raise FileNotFoundError(f"libhmcore.a not found in {[str(d) for d in _search_dirs()]}")
