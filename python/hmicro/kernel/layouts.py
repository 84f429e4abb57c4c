"""PROPS and STATEV layouts by name, read from the kernel's tables.

The kernel owns the layout of PROPS and STATEV (each model's props and state modules, fortran/models/NAME/);
Python asks for positions by name and never writes one down::

    lay = material.layout                   # or hmicro.kernel.layout(model, ndir, ncoh)
    point.statev[lay.index("VOID_RATIO")]
    props[lay.props_index("NDIR")]
    point.statev[lay.block("T1")]           # T1_001 ... T1_<ndir>, one per direction

Offsets are **0-based**, as numpy indexes a STATEV or PROPS array; the Fortran index is the
offset + 1.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from . import api

__all__ = ["Entry", "Layout", "layout", "layout_of", "header_index"]

_DIRECTION = re.compile(r"^(?P<stem>[A-Z][A-Z0-9]*?)(?:_(?P<coh>\d))?_(?P<dir>\d{3,})$")


@dataclass(frozen=True)
class Entry:
    """One PROPS or STATEV entry.

    Attributes
    ----------
    name : str
        The kernel's name (``"VOID_RATIO"``, ``"T1_017"``, ``"KN"``).
    offset : int
        0-based position in the array as numpy indexes it (Fortran index - 1).
    unit : str
        Unit, from the kernel's table.
    meaning : str
        Description, from the kernel's table.
    """

    name: str
    offset: int
    unit: str = ""
    meaning: str = ""


class Layout:
    """The PROPS and STATEV layout of one model for ``ndir`` directions and ``ncoh`` cohorts
    of hexagons per direction (H-model with renewal; 1 otherwise), from the kernel.

    Parameters
    ----------
    model : int
        Model id (PROPS(1)): 1 the H-model, 2 the microdirectional model.
    ndir : int
        Number of directions.
    ncoh : int
        Cohorts per direction (H-model with hexagon renewal); 1 otherwise.

    Notes
    -----
    Every offset is 0-based (numpy indexing of the PROPS and STATEV arrays).
    """

    def __init__(self, model: int, ndir: int, ncoh: int = 1):
        self.model = int(model)
        self.ndir = int(ndir)
        self.ncoh = int(ncoh)
        self.props: tuple[Entry, ...] = tuple(
            Entry(n, i, u, d) for i, (n, u, d) in enumerate(api.prop_table(self.model)))
        self.statev: tuple[Entry, ...] = tuple(
            Entry(n, i, u, d) for i, (n, u, d) in
            enumerate(_statev_rows(self.model, self.ndir, self.ncoh)))
        self._props_at = {e.name: e.offset for e in self.props}
        self._statev_at = {e.name: e.offset for e in self.statev}

    def __repr__(self) -> str:
        return (f"Layout(model={self.model}, ndir={self.ndir}, ncoh={self.ncoh}: "
                f"{self.nprops} PROPS, {self.nstatv} STATEV)")

    @property
    def nprops(self) -> int:
        """Number of PROPS entries the kernel names for the model (the longest PROPS)."""
        return len(self.props)

    @property
    def nstatv(self) -> int:
        """Number of STATEV entries (``*DEPVAR``)."""
        return len(self.statev)

    @property
    def prop_names(self) -> list[str]:
        return [e.name for e in self.props]

    @property
    def statev_names(self) -> list[str]:
        return [e.name for e in self.statev]

    @property
    def header(self) -> tuple[Entry, ...]:
        """The named STATEV entries before the per-direction blocks (INIT, MODEL, NDIR, ...;
        their number is the kernel's, ``hm_model_info``)."""
        return self.statev[:api.model_info(self.model)["nheader"]]

    def index(self, name: str) -> int:
        """0-based offset of the STATEV entry ``name`` (numpy indexing; Fortran index - 1)."""
        try:
            return self._statev_at[name]
        except KeyError:
            raise KeyError(f"model {self.model} has no STATEV entry {name!r}; header entries: "
                           f"{[e.name for e in self.header]}") from None

    def indices(self, names) -> list[int]:
        """0-based STATEV offsets of several names, in order."""
        return [self.index(n) for n in names]

    def props_index(self, name: str) -> int:
        """0-based offset of the PROPS entry ``name`` (numpy indexing; Fortran index - 1)."""
        try:
            return self._props_at[name]
        except KeyError:
            raise KeyError(f"model {self.model} has no PROPS entry {name!r}; entries: "
                           f"{self.prop_names}") from None

    def block(self, stem: str, cohort: int | None = None) -> slice:
        """0-based slice of the per-direction STATEV block ``stem`` (``"T1"``: T1_001 ...
        T1_<ndir>); with cohorts (renewal) the block of one ``cohort`` (1-based) or, when
        ``cohort`` is None, of all cohorts in the kernel's order."""
        at = []
        for e in self.statev:
            m = _DIRECTION.match(e.name)
            if m and m["stem"] == stem and (cohort is None or m["coh"] == str(cohort)):
                at.append(e.offset)
        if not at:
            raise KeyError(f"model {self.model} has no per-direction STATEV block {stem!r}"
                           + (f" for cohort {cohort}" if cohort is not None else ""))
        if at[-1] - at[0] + 1 != len(at):
            raise ValueError(f"STATEV block {stem!r} is not contiguous")
        return slice(at[0], at[-1] + 1)


def _statev_rows(model: int, ndir: int, ncoh: int) -> list[tuple[str, str, str]]:
    """(name, unit, meaning) of every STATEV entry, in order, until the kernel's names end."""
    rows = []
    i = 1
    while True:
        row = api.state_row(model, i, ndir, ncoh)
        if not row[0]:
            return rows
        rows.append(row)
        i += 1


@lru_cache(maxsize=64)
def layout(model: int, ndir: int, ncoh: int = 1) -> Layout:
    """The (cached) :class:`Layout` of a model for ``ndir`` directions and ``ncoh`` cohorts."""
    return Layout(model, ndir, ncoh)


def layout_of(props) -> Layout:
    """The :class:`Layout` that a PROPS vector implies (the kernel's ``hm_layout``: the
    model, its directions and cohorts)."""
    nstatv, ndir, ncoh = api.layout_of_props(props)
    lay = layout(int(props[0]), ndir, ncoh)
    if lay.nstatv != nstatv:
        raise ValueError(f"the kernel names {lay.nstatv} STATEV entries of model {props[0]:g} "
                         f"but needs {nstatv}")
    return lay


def header_index(model: int, name: str) -> int:
    """0-based STATEV offset of the header entry ``name`` of a model (the entries before the
    per-direction blocks, whose offsets do not depend on the number of directions): for
    host output whose direction count is not at hand."""
    lay = layout(model, 1)
    if name not in {e.name for e in lay.header}:
        raise KeyError(f"{name!r} is not a STATEV header entry of model {model}")
    return lay.index(name)
