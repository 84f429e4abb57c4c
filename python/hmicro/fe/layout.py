"""PROPS and STATEV tables for FE decks, read from the kernel (names, units, indices), as
Markdown or plain text: ``hmicro layout --markdown [--ndir N]``."""
from __future__ import annotations

from ..materials import HModel

__all__ = ["props_table", "statev_table", "deck_snippet", "layout_markdown"]

# The names, offsets, units and meanings are the kernel's (hmicro.kernel.Layout, from the
# model's STATEV table in fortran/models/NAME/*_state.f90), so a change of layout shows up here.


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
            rows.append((str(i + 1), name, entries[i].meaning))
            i += 1
        else:
            j = i
            while j + 1 < len(entries) and entries[j + 1].name.startswith(stem + "_") \
                    and entries[j + 1].name[-3:].isdigit():
                j += 1
            rows.append((f"{i + 1}..{j + 1}", f"{name}..{entries[j].name}",
                         entries[i].meaning))
            i = j + 1
    return rows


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
