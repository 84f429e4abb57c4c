"""Laboratory test data: one documented CSV layout, read into a :class:`LabTest`.

The layout (docs/calibration.md) is the one :meth:`hmicro.Result.to_csv` writes, so that a
result written as CSV reads back as a LabTest:

* a header row of quantity names with units in brackets, ``axial_strain [%]``, ``q [kPa]``,
  from one vocabulary (the names of :class:`~hmicro.Result`, plus ``pore_pressure``);
* ``# key = value`` comment lines: ``test`` (one of :data:`TEST_KINDS`), ``p0`` with its unit
  (``p0 = 100 kPa``), and what the test needs (``extension = true``, ``R = -0.5``); other
  keys are kept as text in :attr:`LabTest.conditions`;
* the data rows, comma separated, soil-mechanics convention: **compression positive**
  (stresses, strains, contraction).

hmicro writes the header row first, then the comment lines, and never a comma inside a
comment line, so that ``numpy.genfromtxt(path, delimiter=",", names=True, comments="#")`` and
``pandas.read_csv(path, comment="#")`` read its files too (numpy takes the first line of the
file, commented or not, for the names). Reading, comment lines may also stand before the
header, as a laboratory's own export has them.

Units: strains ``-`` (or ``1``) and ``%``; stresses ``Pa``, ``kPa``, ``MPa``, ``GPa``;
other quantities ``-``. Everything is converted to SI (strain as a fraction, stress in Pa).

A laboratory's own export loads without editing: ``columns`` maps its headers to the
vocabulary (or to ``None`` to drop a column), ``test`` and ``p0`` give what the file does not::

    read_lab_test("dt100_lab.csv", columns={"Axial strain (%)": "axial_strain [%]",
                                            "Deviator (kPa)": "q [kPa]",
                                            "Time (s)": None},
                  test="drained_triaxial", p0="100 kPa")

Every mistake raises :class:`LabDataError` naming the file, the line and the column.
"""
from __future__ import annotations

import csv
import os
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..driver.results import QUANTITIES, QUANTITIES_3D, Result, _comment_value

__all__ = ["LabTest", "LabDataError", "read_lab_test", "TEST_KINDS", "VOCABULARY",
           "parse_quantity"]

#: The test kinds a file can name, each simulated by the hmicro.lab function of that name.
TEST_KINDS = ("drained_triaxial", "undrained_triaxial", "drained_biaxial", "undrained_biaxial",
              "oedometer", "isotropic", "proportional_strain")

_STRAINS = {"axial_strain", "lateral_strain", "shear_strain", "volumetric_strain"}
_VOIGT = ("11", "22", "33", "12", "13", "23")


def _vocabulary() -> dict[str, str]:
    voc = {}
    for table in (QUANTITIES, QUANTITIES_3D):
        for k, (kind, _desc) in table.items():
            voc[k] = "strain" if k in _STRAINS else ("stress" if kind == "stress" else "-")
    voc["pore_pressure"] = "stress"
    for c in _VOIGT:
        voc[f"stress_{c}"] = "stress"
        voc[f"strain_{c}"] = "strain"
    return voc


#: quantity name -> unit kind ("strain", "stress" or "-")
VOCABULARY = _vocabulary()

_UNITS = {
    "strain": {"-": 1.0, "1": 1.0, "": 1.0, "%": 1e-2},
    "stress": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9},
    "-": {"-": 1.0, "1": 1.0, "": 1.0},
}

#: what each test kind needs: its independent variable and at least one of the others
_NEEDS = {
    "drained_triaxial": ("axial_strain", ("q", "sigma1", "volumetric_strain",
                                          "lateral_strain")),
    "drained_biaxial": ("axial_strain", ("q", "sigma1", "volumetric_strain", "lateral_strain")),
    "undrained_triaxial": ("axial_strain", ("q", "sigma1", "p", "pore_pressure", "sigma3")),
    "undrained_biaxial": ("axial_strain", ("q", "sigma1", "p", "pore_pressure", "sigma2")),
    "oedometer": ("axial_strain", ("sigma1", "q", "p", "sigma2", "sigma3", "void_ratio")),
    "isotropic": ("p", ("volumetric_strain", "axial_strain", "void_ratio")),
    "proportional_strain": ("axial_strain", ("q", "sigma1", "sigma2", "p")),
}


class LabDataError(ValueError):
    """A lab-data file (or its reading options) that cannot be used; the message names the
    file, the line and the column."""


def parse_quantity(text: str, where: str = "") -> tuple[float, str]:
    """``"100 kPa"`` -> (100000.0, "kPa"): a stress with its unit, in Pa. A bare number is Pa."""
    parts = str(text).split()
    try:
        value = float(parts[0])
    except (IndexError, ValueError):
        raise LabDataError(f"{where}: {text!r} is not a number with a unit "
                           f"(e.g. '100 kPa')") from None
    unit = parts[1] if len(parts) > 1 else "Pa"
    if unit not in _UNITS["stress"] or len(parts) > 2:
        raise LabDataError(f"{where}: unknown stress unit {unit!r} in {text!r}; use one of "
                           f"{', '.join(_UNITS['stress'])}")
    return value*_UNITS["stress"][unit], unit


def _bool(text: str, where: str) -> bool:
    t = str(text).strip().lower()
    if t in ("true", "yes", "1"):
        return True
    if t in ("false", "no", "0"):
        return False
    raise LabDataError(f"{where}: expected true or false, got {text!r}")


@dataclass(repr=False)
class LabTest:
    """One laboratory test: its kind, its conditions and the measured series in SI units.

    Attributes
    ----------
    test : str
        The test kind, one of :data:`TEST_KINDS` (the :mod:`hmicro.lab` function that
        simulates it).
    p0 : float
        Initial isotropic (effective) pressure, Pa, compression positive.
    data : dict of str to ndarray
        Measured series by quantity name (:data:`VOCABULARY`), SI: strains as fractions,
        stresses in Pa; soil convention (compression and contraction positive).
    conditions : dict
        What the test needs besides p0: ``extension`` (bool), ``R`` (float, proportional
        strain paths); other ``# key = value`` lines of the file as text.
    units : dict of str to str
        The unit each column had in the file (for reports and plots).
    label : str
        A name for reports (the file's stem by default).
    path : Path or None
        The file it was read from.
    """

    test: str
    p0: float
    data: dict
    conditions: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    label: str = ""
    path: Path | None = None

    def __post_init__(self):
        if self.test not in TEST_KINDS:
            raise LabDataError(f"{self._where()}: unknown test {self.test!r}; one of "
                               f"{', '.join(TEST_KINDS)}")
        if not (math.isfinite(self.p0) and self.p0 > 0):
            raise LabDataError(f"{self._where()}: p0 must be a positive pressure, got "
                               f"{self.p0!r} Pa")
        self.data = {k: np.asarray(v, dtype=float) for k, v in self.data.items()}
        for k in self.data:
            if k not in VOCABULARY:
                raise LabDataError(f"{self._where()}: unknown quantity {k!r}")
        xname, others = _NEEDS[self.test]
        if xname not in self.data:
            raise LabDataError(f"{self._where()}: a {self.test} test needs the column "
                               f"{xname} (the loading variable)")
        if not any(k in self.data for k in others):
            raise LabDataError(f"{self._where()}: a {self.test} test needs at least one of "
                               f"the columns {', '.join(others)}")
        if len(self.data[xname]) < 2:
            raise LabDataError(f"{self._where()}: no data (at least two rows are needed)")
        if not self.label:
            self.label = self.path.stem if self.path is not None else self.test

    def _where(self) -> str:
        return str(self.path) if getattr(self, "path", None) is not None else \
            (getattr(self, "label", "") or "lab test")

    # ---------------------------------------------------------------- access --
    def __repr__(self) -> str:
        cond = "".join(f", {k}={v!r}" for k, v in self.conditions.items()
                       if k in ("extension", "R"))
        return (f"LabTest({self.label!r}: {self.test}, p0={self.p0:g} Pa{cond}, {len(self)} "
                f"points of {', '.join(self.data)})")

    @property
    def names(self) -> list[str]:
        return list(self.data)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __contains__(self, name: str) -> bool:
        return name in self.data

    def __len__(self) -> int:
        return len(next(iter(self.data.values())))

    @property
    def control(self) -> str:
        """The loading variable: ``axial_strain`` (``p`` for an isotropic test)."""
        return _NEEDS[self.test][0]

    @property
    def extension(self) -> bool:
        return bool(self.conditions.get("extension", False))

    def lab_arguments(self) -> dict:
        """Keyword arguments of the :mod:`hmicro.lab` function for this test, besides the
        material, p0 and the number of increments: the end of the loading variable and the
        conditions the function takes."""
        x = self.data[self.control]
        if self.test == "isotropic":
            return {"p1": float(x[-1])}
        args = {"axial_strain": float(abs(x[-1]))}
        if self.test in ("drained_triaxial", "drained_biaxial", "undrained_triaxial",
                         "undrained_biaxial"):
            args["extension"] = self.extension
        if self.test == "proportional_strain":
            args["R"] = float(self.conditions["R"])
            args["axial_strain"] = float(x[-1])
        return args

    # ----------------------------------------------------------- construction --
    @classmethod
    def from_result(cls, result: Result, names: Sequence[str] | None = None,
                    label: str = "") -> "LabTest":
        """The LabTest of a :class:`~hmicro.Result` of a :mod:`hmicro.lab` test (for
        synthetic data): ``names`` picks the quantities (default: all in the vocabulary)."""
        t = dict(result.meta.get("test") or {})
        kind = t.get("name")
        if kind not in TEST_KINDS:
            raise LabDataError(f"result of {kind!r}: not one of the lab-data test kinds "
                               f"{', '.join(TEST_KINDS)}")
        keep = names or [k for k in result.scalar_names() if k in VOCABULARY]
        data = {k: np.array(result[k], dtype=float) for k in keep}
        cond = {}
        if t.get("extension"):
            cond["extension"] = True
        if "R" in t:
            cond["R"] = float(t["R"])
        return cls(kind, float(t.get("p0", result.p[0])), data, cond,
                   {k: ("Pa" if VOCABULARY[k] == "stress" else "-") for k in data},
                   label or kind)

    def to_csv(self, path: str | os.PathLike, comment: str = "", units: dict | None = None,
               digits: int | None = None) -> None:
        """Write the lab-data layout.

        ``units``: quantity -> unit of its column (default SI: Pa and -), e.g.
        ``{"q": "kPa", "axial_strain": "%"}``; ``comment``: free text (commas become ``;``);
        ``digits``: significant digits (default: exact, ``repr``)."""
        names = list(self.data)
        units = dict(units or {})
        facs = []
        heads = []
        for k in names:
            kind = VOCABULARY[k]
            u = units.get(k, "Pa" if kind == "stress" else "-")
            if u not in _UNITS[kind]:
                raise LabDataError(f"to_csv: unknown unit {u!r} for {k}; use one of "
                                   f"{', '.join(x for x in _UNITS[kind] if x)}")
            facs.append(_UNITS[kind][u])
            heads.append(f"{k} [{u}]")
        fmt = repr if digits is None else (lambda v: f"{v:.{int(digits)}g}")
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(heads)
            fh.write("# hmicro lab-test data (docs/calibration.md)\n")
            for line in str(comment).splitlines():
                fh.write(f"# {_comment_value(line)}\n")
            fh.write("# convention = soil mechanics: compression and contraction positive\n")
            fh.write(f"# test = {self.test}\n")
            fh.write(f"# p0 = {self.p0!r} Pa\n")
            for k, v in self.conditions.items():
                fh.write(f"# {k} = {_comment_value(v)}\n")
            for row in zip(*(self.data[k] for k in names)):
                w.writerow([fmt(float(v)/f + 0.0) for v, f in zip(row, facs)])


# ---------------------------------------------------------------------- reading --
def _split_header(cell: str) -> tuple[str, str | None]:
    cell = cell.strip()
    if cell.endswith("]") and "[" in cell:
        name, _, unit = cell[:-1].rpartition("[")
        return name.strip(), unit.strip()
    return cell, None


def read_lab_test(path: str | os.PathLike, columns: dict | None = None,
                  test: str | None = None, p0: float | str | None = None, label: str = "",
                  delimiter: str | None = None, **conditions) -> LabTest:
    """Read a lab-data CSV file into a :class:`LabTest` (layout: module docstring).

    Parameters
    ----------
    path : str or Path
        The file.
    columns : dict, optional
        The file's headers mapped to vocabulary names with units (``"Axial strain (%)":
        "axial_strain [%]"``), or to None to drop the column.
    test : str, optional
        The test kind, when the file has no ``# test = ...`` line (or to override it).
    p0 : float or str, optional
        Initial pressure, Pa or with a unit (``"100 kPa"``), when the file has no ``p0`` line.
    label : str, optional
        Name in reports (default: the file's stem).
    delimiter : str, optional
        Column separator (default: ``,``; ``;`` or a tab when the header has no comma).
    **conditions
        Further test conditions (``extension=True``, ``R=-0.5``), overriding the file's.

    Raises
    ------
    LabDataError
        Naming the file, the line and the column: an unknown column or unit, a column the
        test needs but lacks, an empty or non-numeric cell, a non-monotonic loading variable,
        a p0 that disagrees with the first row.
    """
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as err:
        raise LabDataError(f"{where}: cannot read the file ({err.strerror or err})") from None
    keys: dict[str, tuple[str, int]] = {}
    header = None
    rows: list[tuple[int, str]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            body = s.lstrip("#").strip()
            if "=" in body:
                k, _, v = body.partition("=")
                keys[k.strip()] = (v.strip(), lineno)
            continue
        if header is None:
            header = (lineno, line)
        else:
            rows.append((lineno, line))
    if header is None:
        raise LabDataError(f"{where}: no header row (the file is empty or all comments)")
    hline, htext = header
    if delimiter is None:
        delimiter = "," if "," in htext else (";" if ";" in htext else
                                             ("\t" if "\t" in htext else ","))
    cells = next(csv.reader([htext], delimiter=delimiter))
    columns = dict(columns or {})
    cols = []            # (position, name, unit, factor, header text)
    seen = {}
    for j, cell in enumerate(cells, start=1):
        raw = cell.strip()
        wc = f"{where}, line {hline} (header), column {j} {raw!r}"
        if raw in columns:
            target = columns[raw]
            if target is None:
                continue
            raw_target = str(target)
        else:
            raw_target = raw
        name, unit = _split_header(raw_target)
        if name not in VOCABULARY:
            raise LabDataError(f"{wc}: unknown quantity {name!r}; the names are those of "
                               f"hmicro.Result ({', '.join(sorted(VOCABULARY))}); map a "
                               f"laboratory's own headers with columns={{...}} (None drops "
                               f"a column)")
        kind = VOCABULARY[name]
        if unit is None:
            if kind != "-":
                raise LabDataError(f"{wc}: {name} needs a unit in brackets, e.g. "
                                   f"'{name} [{'kPa' if kind == 'stress' else '%'}]'")
            unit = "-"
        if unit not in _UNITS[kind]:
            raise LabDataError(f"{wc}: unknown unit {unit!r} for {name}; use one of "
                               f"{', '.join(u for u in _UNITS[kind] if u)}")
        if name in seen:
            raise LabDataError(f"{wc}: {name} appears twice (also column {seen[name]})")
        seen[name] = j
        cols.append((j - 1, name, unit, _UNITS[kind][unit], raw))
    if not rows:
        raise LabDataError(f"{where}: no data rows after the header (line {hline})")
    values = {name: np.empty(len(rows)) for _, name, _, _, _ in cols}
    for i, (lineno, line) in enumerate(rows):
        rc = next(csv.reader([line], delimiter=delimiter))
        for pos, name, _unit, fac, raw in cols:
            wc = f"{where}, line {lineno} (data row {i + 1}), column {pos + 1} {raw!r}"
            if pos >= len(rc) or not rc[pos].strip():
                raise LabDataError(f"{wc}: empty cell")
            try:
                v = float(rc[pos])
            except ValueError:
                raise LabDataError(f"{wc}: not a number: {rc[pos].strip()!r}") from None
            if not math.isfinite(v):
                raise LabDataError(f"{wc}: not a finite number: {rc[pos].strip()!r}")
            values[name][i] = v*fac
    # the test, p0 and the conditions
    kind = test if test is not None else keys.get("test", (None, 0))[0]
    if kind is None:
        raise LabDataError(f"{where}: no '# test = ...' line; give test= (one of "
                           f"{', '.join(TEST_KINDS)})")
    if kind not in TEST_KINDS:
        ln = keys.get("test", ("", 0))[1]
        raise LabDataError(f"{where}{f', line {ln}' if ln and test is None else ''}: unknown "
                           f"test {kind!r}; one of {', '.join(TEST_KINDS)}")
    if p0 is None:
        if "p0" not in keys:
            raise LabDataError(f"{where}: no '# p0 = ...' line (e.g. '# p0 = 100 kPa'); "
                               f"give p0=")
        v, ln = keys["p0"]
        p0v, _ = parse_quantity(v, f"{where}, line {ln}, key p0")
    elif isinstance(p0, str):
        p0v, _ = parse_quantity(p0, f"{where}: p0=")
    else:
        p0v = float(p0)
    cond: dict = {}
    for k, (v, ln) in keys.items():
        if k in ("test", "p0"):
            continue
        if k == "extension":
            cond[k] = _bool(v, f"{where}, line {ln}, key extension")
        elif k == "R":
            try:
                cond[k] = float(v)
            except ValueError:
                raise LabDataError(f"{where}, line {ln}, key R: not a number: {v!r}") from None
        else:
            cond[k] = v
    cond.update(conditions)
    if kind == "proportional_strain" and "R" not in cond:
        raise LabDataError(f"{where}: a proportional_strain test needs '# R = ...' "
                           f"(deps_2 = R deps_1) or R=")
    units = {name: unit for _, name, unit, _, _ in cols}
    lt = LabTest(kind, p0v, values, cond, units, label or path.stem, path)
    _check_series(lt, cols, rows, hline)
    return lt


def _check_series(lt: LabTest, cols, rows, hline) -> None:
    """Monotonic loading variable, first row consistent with p0."""
    where = str(lt.path)
    pos = {name: (j, raw) for j, name, _, _, raw in cols}
    xname = lt.control
    x = lt.data[xname]
    sign = -1.0 if (lt.extension and xname == "axial_strain") else 1.0
    d = np.diff(sign*x)
    bad = np.nonzero(d <= 0)[0]
    if len(bad):
        i = int(bad[0]) + 1
        j, raw = pos[xname]
        way = "decrease (extension)" if sign < 0 else "increase"
        raise LabDataError(f"{where}, line {rows[i][0]} (data row {i + 1}), column {j + 1} "
                           f"{raw!r}: {xname} must {way} strictly from row to row "
                           f"({x[i - 1]:.6g} then {x[i]:.6g}, SI)")
    # the first row is the isotropic initial state p0
    lateral = "sigma3" if lt.test.endswith("triaxial") else "sigma2"
    checks = [("p", 0.0), ("sigma1", 0.0), (lateral, 0.0)]
    for name, _ in checks:
        if name in lt.data:
            v = lt.data[name][0]
            if abs(v - lt.p0) > 0.02*lt.p0:
                j, raw = pos[name]
                raise LabDataError(f"{where}, line {rows[0][0]} (data row 1), column {j + 1} "
                                   f"{raw!r}: the first row has {name} = {v:.6g} Pa but p0 = "
                                   f"{lt.p0:.6g} Pa (the test starts from the isotropic p0; "
                                   f"2 % tolerance)")
    if "q" in lt.data and abs(lt.data["q"][0]) > 0.02*lt.p0:
        j, raw = pos["q"]
        raise LabDataError(f"{where}, line {rows[0][0]} (data row 1), column {j + 1} {raw!r}: "
                           f"the first row has q = {lt.data['q'][0]:.6g} Pa; the test starts "
                           f"from the isotropic p0 = {lt.p0:.6g} Pa (q = 0; 2 % tolerance)")

