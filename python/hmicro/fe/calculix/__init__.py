"""CalculiX with the hmicro UMAT compiled in: build, decks, runs and the .dat reader.

CalculiX (ccx) calls the routine ``umat`` for every material whose name starts with
``ABAQUS`` (umat_main.f -> umat_abaqus.f -> umat). The stock Debian ccx has no run-time loading
of user materials, so :func:`build` compiles ccx from its source with our kernel (the static
archive ``hmicro/libhmcore.a``, which defines ``umat_``) in place of ccx's example ``umat.f``.

Facts of ccx 2.20 that the decks and the kernel respect (docs/hosts/calculix.md):
plane-strain elements are expanded to 3D (C3D8, 8 integration points) and the UMAT always
sees NTENS = 6; PNEWDT arrives as -1 and a positive value triggers a retry with dt*PNEWDT;
DDSDDE is symmetrised by ccx; more than 21 PROPS overflow a buffer; the UMAT is called from
several threads when OMP_NUM_THREADS > 1.

The package: :mod:`.source` (fetching the source), :mod:`.build` (building and finding ccx),
:mod:`.decks` (input decks), :mod:`.run` (running a deck), :mod:`.dat` (reading the output).
"""
from __future__ import annotations

from ._base import CalculixError, cache_root
from .build import BUILD_DEPS, build, cached_ccx, find_ccx
from .dat import dat_result, read_dat, specimen_response
from .decks import MATERIAL_NAME, MAX_PROPS, single_element_deck, specimen_deck, specimen_explicit_deck
from .run import run
from .source import SOURCE_PACKAGE, fetch_source

__all__ = ["build", "cached_ccx", "find_ccx", "CalculixError", "single_element_deck",
           "specimen_deck", "specimen_explicit_deck", "specimen_response", "run", "read_dat",
           "dat_result", "MATERIAL_NAME", "MAX_PROPS", "cache_root", "fetch_source",
           "BUILD_DEPS", "SOURCE_PACKAGE"]
