"""Self-describing results of the material-point driver: named arrays with units and the
sign convention, CSV and NPZ export, per-direction fabric snapshots.

Two conventions live side by side, and each array says which:

* the soil quantities (``axial_strain``, ``sigma1``, ``p``, ``q``, ...) are **compression
  positive** (sigma_soil = -STRESS, eps_soil = -STRAN);
* the raw Voigt arrays ``stress``, ``strain`` (N x 4: 11, 22, 33, 12) and ``ddsdde``
  (N x 4 x 4) are the UMAT's: **tension positive**, engineering shear strain.

2D material (NTENS = 4): axial = direction x1, lateral = direction x2 (plane strain,
eps_33 = 0). ``sigma1`` and ``sigma2`` are the axial and lateral normal stresses; they are the
principal stresses of the paper's biaxial tests because those tests carry no shear.

3D material (NTENS = 6, ``meta["ntens"] == 6``): axial = x1, lateral = x2 and x3 (the
axisymmetric triaxial tests); ``lateral_strain`` and ``sigma3`` are the means of the 22 and 33
components, p = tr(sigma)/3 and q = sigma1 - sigma3, i.e. p = (s1 + 2 s3)/3 and q = s1 - s3;
the raw Voigt arrays have 6 columns (11, 22, 33, 12, 13, 23).
"""
from __future__ import annotations

import csv
import io
import json
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..kernel.layouts import layout_of
from ..materials.base import Material
from .point import MaterialPoint

__all__ = ["Result", "QUANTITIES", "QUANTITIES_3D", "STATE_QUANTITIES", "recorded_state"]


def _comment_value(v) -> str:
    """A value for a ``# key = value`` comment line: no comma, no line break."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v).replace("\n", " ").replace(", ", "; ").replace(",", ";")


def _meta_enc(o) -> str:
    if isinstance(o, dict):
        return "{" + "; ".join(f"{_meta_enc(str(k))}: {_meta_enc(v)}" for k, v in o.items()) + "}"
    if isinstance(o, (list, tuple)):
        return "[" + "; ".join(_meta_enc(x) for x in o) + "]"
    if isinstance(o, str):
        # inside strings, escape the two separators so that the decoding is exact
        return json.dumps(o).replace(",", "\\u002c").replace(";", "\\u003b")
    if isinstance(o, (np.generic,)):
        o = o.item()
    return json.dumps(o)


def _meta_line(meta: dict) -> str:
    """JSON of ``meta`` with ``;`` for its separators and commas inside strings escaped
    (``\\u002c``): a CSV comment line without a comma. :func:`_read_meta_line` inverts it."""
    return _meta_enc(meta)


def _read_meta_line(text: str) -> dict:
    return json.loads(text.strip().replace(";", ","))


#: name -> (unit kind, description). Unit kind 'stress' takes the material's stress unit.
QUANTITIES = {
    "axial_strain": ("-", "eps_1 = -STRAN_11, compression positive"),
    "lateral_strain": ("-", "eps_2 = -STRAN_22, compression positive"),
    "shear_strain": ("-", "gamma_12 = -STRAN_12 (engineering), soil convention"),
    "volumetric_strain": ("-", "eps_v = eps_1 + eps_2 (eps_3 = 0), contraction positive"),
    "sigma1": ("stress", "axial stress -STRESS_11, compression positive"),
    "sigma2": ("stress", "lateral stress -STRESS_22, compression positive"),
    "sigma3": ("stress", "out-of-plane stress -STRESS_33 (derived, plane strain)"),
    "sigma12": ("stress", "shear stress -STRESS_12, soil convention"),
    "p": ("stress", "p = (sigma1 + sigma2)/2"),
    "q": ("stress", "q = sigma1 - sigma2"),
    "void_ratio": ("-", "global void ratio of the hexagon assembly"),
    "fraction_sliding": ("-", "fraction of hexagons whose contact 1 slides"),
    "fraction_open": ("-", "fraction of hexagons carrying no force"),
    "step": ("-", "step index (-1: initial state)"),
    "iterations": ("-", "Newton iterations (kernel calls) of the increment"),
    "cutbacks": ("-", "increment halvings needed"),
    "stress_tolerance": ("stress", "Newton tolerance on the stress-controlled components "
                         "(tol x stress scale of the step; 0 without stress control)"),
}
#: The 3D material's quantities (NTENS = 6) that differ from the 2D ones, and its own.
QUANTITIES_3D = {
    "axial_strain": ("-", "eps_1 = -STRAN_11, compression positive"),
    "lateral_strain": ("-", "eps_3 = -(STRAN_22 + STRAN_33)/2, compression positive"),
    "shear_strain": ("-", "gamma_12 = -STRAN_12 (engineering), soil convention"),
    "volumetric_strain": ("-", "eps_v = eps_11 + eps_22 + eps_33, contraction positive"),
    "sigma1": ("stress", "axial stress -STRESS_11, compression positive"),
    "sigma2": ("stress", "-STRESS_22, compression positive"),
    "sigma3": ("stress", "lateral stress -(STRESS_22 + STRESS_33)/2, compression positive"),
    "sigma12": ("stress", "shear stress -STRESS_12, soil convention"),
    "p": ("stress", "p = tr(sigma)/3 = (sigma1 + 2 sigma3)/3"),
    "q": ("stress", "q = sigma1 - sigma3"),
    "contact_number": ("-", "contacts relative to the initial state (STATEV NCONT)"),
    "fraction_sliding": ("-", "weight fraction of sliding contacts"),
    "fraction_open": ("-", "weight fraction of open contacts"),
    "fraction_cone": ("-", "weight fraction inside the extinction cone"),
}
#: Result quantities read from STATEV at every increment -> the kernel's STATEV name; a
#: material records those its layout has (the H-model: void ratio, fractions sliding and
#: open; the microdirectional model: contact number, the fractions and the cone fraction).
STATE_QUANTITIES = {
    "void_ratio": "VOID_RATIO",
    "contact_number": "NCONT",
    "fraction_sliding": "FRAC_SLIDE",
    "fraction_open": "FRAC_OPEN",
    "fraction_cone": "FRAC_CONE",
}


def recorded_state(material) -> dict[str, str]:
    """The :data:`STATE_QUANTITIES` that ``material``'s STATEV layout holds, in the order of
    the Result's columns: quantity -> STATEV name."""
    return dict(_recorded_state(material.layout))


@lru_cache(maxsize=64)
def _recorded_state(layout) -> tuple[tuple[str, str], ...]:
    """:func:`recorded_state` of a :class:`~hmicro.kernel.Layout` (the layouts are cached
    objects: one look through the STATEV names per layout)."""
    names = set(layout.statev_names)
    return tuple((q, n) for q, n in STATE_QUANTITIES.items() if n in names)


_RAW = {
    "stress": ("stress", "Voigt STRESS 11, 22, 33, 12; UMAT convention, tension positive"),
    "strain": ("-", "Voigt STRAN 11, 22, 33, 12 (engineering shear); tension positive"),
    "ddsdde": ("stress", "consistent tangent DDSDDE of the increment (NTENS x NTENS)"),
}
_VOIGT_NAMES = ("11", "22", "33", "12")
_VOIGT_NAMES_3D = ("11", "22", "33", "12", "13", "23")


def _voigt_names(ntens: int):
    return _VOIGT_NAMES_3D if ntens == 6 else _VOIGT_NAMES


class Result:
    """Results of a driver run: one row per record (initial state, then each increment).

    Access arrays by name: ``res["q"]`` or ``res.q``; ``res.names`` lists them,
    ``res.units[name]`` and ``res.descriptions[name]`` describe them, ``res.convention`` states
    the sign conventions, ``res.meta`` holds the material, the steps and the solver options.
    ``res.fabric(i)`` gives the per-direction state at a kept record ``i``
    (``res.fabric_indices``), ``res.point(i)`` a :class:`~hmicro.MaterialPoint` there.
    """

    convention = ("soil quantities compression positive (sigma = -STRESS, eps = -STRAN); "
                  "raw Voigt stress/strain/ddsdde tension positive (UMAT), engineering shear; "
                  "axial = x1, lateral = x2, plane strain eps_33 = 0")
    convention_3d = ("soil quantities compression positive (sigma = -STRESS, eps = -STRAN); "
                     "raw Voigt stress/strain/ddsdde tension positive (UMAT), engineering "
                     "shear, order 11, 22, 33, 12, 13, 23; axial = x1, lateral = mean of x2 "
                     "and x3; p = tr(sigma)/3, q = sigma1 - sigma3")

    def __init__(self, data: dict, meta: dict, snapshots: dict | None = None,
                 material: Material | None = None):
        self.data = {k: np.asarray(v) for k, v in data.items()}
        self.meta = dict(meta)
        self.snapshots = {int(k): np.asarray(v) for k, v in (snapshots or {}).items()}
        self._material = material
        su = self.meta.get("stress_unit", "Pa")
        self.ntens = int(self.meta.get("ntens", 4))
        if self.ntens == 6:
            self.convention = self.convention_3d
        table = QUANTITIES_3D if self.ntens == 6 else {}
        self.units = {}
        self.descriptions = {}
        for k in self.data:
            kind, desc = table.get(k) or QUANTITIES.get(k) or _RAW.get(k) or ("-", "")
            self.units[k] = su if kind == "stress" else kind
            self.descriptions[k] = desc

    # ------------------------------------------------------------ construction --
    @classmethod
    def from_records(cls, material: Material, stress: np.ndarray, strain: np.ndarray,
                     ddsdde: np.ndarray, hdr: np.ndarray, step: np.ndarray, iters: np.ndarray,
                     cuts: np.ndarray, snaps: dict, meta: dict,
                     tolerance: np.ndarray | None = None, *,
                     props: np.ndarray | None = None) -> "Result":
        """A Result from the driver's record arrays (UMAT convention). ``hdr`` holds one
        column per :func:`recorded_state` entry of ``material``, in that order. ``props``:
        the material's PROPS vector when the caller has it at hand (it is otherwise rebuilt
        from the material)."""
        e = -strain
        s = -stress
        meta = dict(meta)
        props = material.props if props is None else props
        state = {q: hdr[:, c] for c, (q, _n) in enumerate(_recorded_state(layout_of(props)))}
        if stress.shape[1] == 6:
            meta["ntens"] = 6
            s3 = 0.5*(s[:, 1] + s[:, 2])
            data = {
                "axial_strain": e[:, 0], "lateral_strain": 0.5*(e[:, 1] + e[:, 2]),
                "shear_strain": e[:, 3], "volumetric_strain": e[:, 0] + e[:, 1] + e[:, 2],
                "sigma1": s[:, 0], "sigma2": s[:, 1], "sigma3": s3, "sigma12": s[:, 3],
                "p": (s[:, 0] + s[:, 1] + s[:, 2])/3.0, "q": s[:, 0] - s3,
                **state,
                "step": step, "iterations": iters, "cutbacks": cuts,
                "stress_tolerance": np.zeros(len(step)) if tolerance is None else tolerance,
                "stress": stress, "strain": strain, "ddsdde": ddsdde,
            }
            return cls._finish(material, props, data, meta, snaps)
        data = {
            "axial_strain": e[:, 0], "lateral_strain": e[:, 1], "shear_strain": e[:, 3],
            "volumetric_strain": e[:, 0] + e[:, 1],
            "sigma1": s[:, 0], "sigma2": s[:, 1], "sigma3": s[:, 2], "sigma12": s[:, 3],
            "p": 0.5*(s[:, 0] + s[:, 1]), "q": s[:, 0] - s[:, 1],
            **state,
            "step": step, "iterations": iters, "cutbacks": cuts,
            "stress_tolerance": np.zeros(len(step)) if tolerance is None else tolerance,
            "stress": stress, "strain": strain, "ddsdde": ddsdde,
        }
        return cls._finish(material, props, data, meta, snaps)

    @classmethod
    def _finish(cls, material, props, data, meta, snaps):
        meta.setdefault("stress_unit", "Pa")
        meta["material"] = {"class": type(material).__name__,
                            "props": [float(x) for x in props],
                            "prop_names": list(material.prop_names)}
        return cls(data, meta, snaps, material)

    # ----------------------------------------------------------------- access --
    @property
    def names(self) -> list[str]:
        return list(self.data)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __contains__(self, name: str) -> bool:
        return name in self.data

    def __getattr__(self, name: str):
        data = self.__dict__.get("data")
        if data is not None and name in data:
            return data[name]
        raise AttributeError(name)

    def __len__(self) -> int:
        return len(self.data["p"])

    def __repr__(self) -> str:
        return (f"Result({len(self)} records, steps={len(self.meta.get('steps', []))}, "
                f"fabric at {self.fabric_indices})")

    @property
    def material(self) -> Material:
        """The material (rebuilt from the stored PROPS after loading from NPZ)."""
        if self._material is None:
            from ..materials import HModel, MicroDirectional
            m = self.meta["material"]
            cls = MicroDirectional if m.get("class") == "MicroDirectional" else HModel
            self._material = cls.from_props(m["props"])
        return self._material

    @property
    def fabric_indices(self) -> list[int]:
        return sorted(self.snapshots)

    def statev(self, i: int) -> np.ndarray:
        i = self._index(i)
        if i not in self.snapshots:
            raise KeyError(f"no state kept at record {i}; kept: {self.fabric_indices} "
                           f"(ask the driver with fabric_at=[...])")
        return self.snapshots[i]

    def _index(self, i: int) -> int:
        i = int(i)
        return i + len(self) if i < 0 else i

    def fabric(self, i: int = -1) -> dict[str, np.ndarray]:
        """Per-direction fabric at record ``i``: the keys of :meth:`MaterialPoint.fabric`
        (H-model: theta, alpha (rad), forces n1, t1, n2 (compression positive), d1, d2,
        regime (0 stick, +1/-1 sliding, 2 open), e; microdirectional model: n, w, g, gn,
        omega, regime, in_cone)."""
        if self.ntens == 6:
            return self.point(i).fabric()
        return self.material.fabric(self.statev(i))

    def point(self, i: int = -1) -> MaterialPoint:
        """A :class:`~hmicro.MaterialPoint` in the state of record ``i`` (kept records only)."""
        i = self._index(i)
        statev = self.statev(i)
        pt = MaterialPoint(self.material, p0=max(float(self.data["p"][0]), 1e-12),
                           ntens=self.ntens)
        pt.set_state(self.data["stress"][i], statev, self.data["strain"][i],
                     self.data["ddsdde"][i])
        return pt

    def index_of(self, name: str, value: float) -> int:
        """First record where the monotonic-in-time quantity ``name`` reaches ``value``
        (closest record)."""
        x = self.data[name]
        return int(np.argmin(np.abs(x - value)))

    # ------------------------------------------------------------------ export --
    def scalar_names(self) -> list[str]:
        return [k for k, v in self.data.items() if v.ndim == 1]

    def to_csv(self, path: str | os.PathLike) -> None:
        """CSV: the header row first, then ``# key = value`` comment lines, then the data.

        Columns: one per scalar quantity and the raw Voigt stress and strain as stress_11 ...
        strain_12, each named ``name [unit]``. The header row comes first and no comment line
        holds a comma, so that ``numpy.genfromtxt(path, delimiter=",", names=True,
        comments="#")``, ``pandas.read_csv(path, comment="#")`` and
        :func:`hmicro.read_lab_test` read the file as written (the lab-data layout of
        docs/calibration.md). The comment lines give the test (``test``, ``p0`` with its unit
        and the test's own arguments), the convention and the whole metadata (``meta``: JSON
        whose separators are written as ``;``, see :func:`_meta_line`).
        """
        cols, names = [], []
        for k in self.scalar_names():
            cols.append(self.data[k])
            names.append(f"{k} [{self.units[k]}]")
        for raw in ("stress", "strain"):
            for j, c in enumerate(_voigt_names(self.ntens)):
                cols.append(self.data[raw][:, j])
                names.append(f"{raw}_{c} [{self.units[raw]}]")
        meta = {k: v for k, v in self.meta.items()}
        su = self.meta.get("stress_unit", "Pa")
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            fh.write("# hmicro material-point driver results (Result.to_csv)\n")
            test = dict(meta.get("test") or {})
            if "name" in test:
                fh.write(f"# test = {_comment_value(test.pop('name'))}\n")
            if "p0" in test:
                fh.write(f"# p0 = {float(test.pop('p0'))!r} {su}\n")
            for k, v in test.items():
                if v is not None:
                    fh.write(f"# {k} = {_comment_value(v)}\n")
            fh.write(f"# convention = {_comment_value(self.convention)}\n")
            fh.write(f"# stress_unit = {su}\n")
            fh.write(f"# ntens = {self.ntens}\n")
            fh.write(f"# meta = {_meta_line(meta)}\n")
            for row in zip(*cols):
                w.writerow([repr(float(x)) for x in row])

    @classmethod
    def read_csv(cls, path: str | os.PathLike) -> "Result":
        """Read a file written by :meth:`to_csv` (no DDSDDE nor fabric snapshots)."""
        meta = {}
        lines = []
        with open(path) as fh:
            for line in fh:
                if line.startswith("# meta = "):
                    meta = _read_meta_line(line[len("# meta = "):])
                elif line.startswith("# meta: "):          # files written before 0.2
                    meta = json.loads(line[len("# meta: "):])
                elif not line.startswith("#"):
                    lines.append(line)
        rows = list(csv.reader(io.StringIO("".join(lines))))
        header = [h.split(" [")[0] for h in rows[0]]
        arr = np.array(rows[1:], dtype=float)
        data = {}
        vn = _voigt_names(int(meta.get("ntens", 4)))
        raw = {"stress": np.zeros((len(arr), len(vn))), "strain": np.zeros((len(arr), len(vn)))}
        for j, h in enumerate(header):
            base, _, comp = h.rpartition("_")
            if base in raw and comp in vn:
                raw[base][:, vn.index(comp)] = arr[:, j]
            else:
                data[h] = arr[:, j]
        for k in ("step", "iterations", "cutbacks"):
            if k in data:
                data[k] = data[k].astype(np.int32)
        data.update(raw)
        return cls(data, meta)

    def to_npz(self, path: str | os.PathLike) -> None:
        """NPZ with every array, the metadata (JSON) and the kept states (fabric)."""
        arrays = {f"data/{k}": v for k, v in self.data.items()}
        for i, v in self.snapshots.items():
            arrays[f"statev/{i}"] = v
        arrays["meta"] = np.array(json.dumps(self.meta))
        arrays["convention"] = np.array(self.convention)
        np.savez_compressed(path, **arrays)

    @classmethod
    def from_npz(cls, path: str | os.PathLike) -> "Result":
        with np.load(path, allow_pickle=False) as z:
            data = {k[5:]: z[k] for k in z.files if k.startswith("data/")}
            snaps = {int(k[7:]): z[k] for k in z.files if k.startswith("statev/")}
            meta = json.loads(str(z["meta"]))
        return cls(data, meta, snaps)

    def save(self, path: str | os.PathLike) -> None:
        """Write CSV or NPZ by the file suffix."""
        path = Path(path)
        if path.suffix == ".npz":
            self.to_npz(path)
        elif path.suffix == ".csv":
            self.to_csv(path)
        else:
            raise ValueError(f"unknown result format {path.suffix!r} (use .csv or .npz)")
