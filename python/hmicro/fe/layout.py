"""PROPS and STATEV tables for FE decks, read from the kernel (names, units, indices), as
Markdown or plain text: ``hmicro layout --markdown [--ndir N]``."""
from __future__ import annotations

from ..kernel.layouts import Entry
from ..materials import HModel

__all__ = ["props_table", "statev_table", "deck_snippet", "layout_markdown"]

# Meaning of the STATEV entries by name stem, until the kernel exports them (the Layout's
# ``meaning``, empty today, is filled from an f2py entry hm_state_info once it exists; then
# this table goes). The names and offsets themselves are the kernel's (hmicro.kernel.Layout),
# so a change of layout shows up in the tables.
_MEANING = {
    "INIT": "0 before the first call, 1 once initialised",
    "MODEL": "model id the state was made for",
    "NDIR": "direction count the state was made for",
    "VOID_RATIO": "global void ratio of the hexagon assembly",
    "FRAC_SLIDE": "fraction of hexagons whose contact 1 slides",
    "FRAC_OPEN": "fraction of hexagons carrying no force (open)",
    "NSUB": "sub-increments used by the last call",
    "COSA": "cos(alpha) of hexagon k",
    "SINA": "sin(alpha) of hexagon k",
    "T1": "tangential force T1 of contact 1 of hexagon k (Eq. 19)",
    "L1": "hexagon length l1 along n (Eq. 15)",
    "L2": "hexagon width l2 along t (Eq. 16)",
}


def props_table(material: HModel | None = None) -> list[tuple[int, str, str, str, float]]:
    """(index, name, unit, description, value) of each PROPS entry."""
    mat = material or HModel.paper_table2()
    return [(i + 1, n, u, d, float(v)) for i, ((n, u, d), v) in
            enumerate(zip(mat.prop_table(), mat.props))]


def statev_table(ndir: int = 90) -> list[tuple[str, str, str]]:
    """(index or range, name or name range, meaning); per-direction blocks as ranges.
    Indices are the decks' (1-based, Fortran)."""
    entries = HModel.paper_table2(ndir=ndir).layout.statev
    rows, i = [], 0
    while i < len(entries):
        name = entries[i].name
        stem = name.split("_")[0] if name[-3:].isdigit() else name
        if stem == name:
            rows.append((str(i + 1), name, _meaning(entries[i], stem)))
            i += 1
        else:
            j = i
            while j + 1 < len(entries) and entries[j + 1].name.startswith(stem + "_") \
                    and entries[j + 1].name[-3:].isdigit():
                j += 1
            rows.append((f"{i + 1}..{j + 1}", f"{name}..{entries[j].name}",
                         _meaning(entries[i], stem)))
            i = j + 1
    return rows


def _meaning(entry: Entry, stem: str) -> str:
    return entry.meaning or _MEANING.get(stem, "")


def deck_snippet(material: HModel | None = None, name: str = "HMICRO") -> str:
    """``*MATERIAL`` block (Abaqus/CalculiX syntax) for a material."""
    mat = material or HModel.paper_table2()
    vals = [f"{x:.12g}" for x in mat.props]
    lines = [f"*MATERIAL, NAME={name}", f"*USER MATERIAL, CONSTANTS={len(vals)}"]
    lines += [", ".join(vals[k:k + 8]) for k in range(0, len(vals), 8)]
    lines += ["*DEPVAR", str(mat.nstatv)]
    return "\n".join(lines)


def layout_markdown(ndir: int = 90) -> str:
    mat = HModel.paper_table2(ndir=ndir)
    out = ["### PROPS (*USER MATERIAL, CONSTANTS=%d)" % len(mat.props), "",
           "| # | name | unit | meaning | Table 2 (SI) |", "|---|---|---|---|---|"]
    out += [f"| {i} | {n} | {u} | {d} | {v:.6g} |" for i, n, u, d, v in props_table(mat)]
    nhead, nblock = len(mat.layout.header), (mat.nstatv - len(mat.layout.header))//ndir
    out += ["", f"### STATEV (*DEPVAR = {mat.nstatv} for NDIR = {ndir}: {nhead} + {nblock}*NDIR)",
            "",
            "| # | name | meaning |", "|---|---|---|"]
    out += [f"| {i} | {n} | {m} |" for i, n, m in statev_table(ndir)]
    out += ["", "Units: any consistent system (SI above: N/m, m, Pa).", ""]
    return "\n".join(out)
