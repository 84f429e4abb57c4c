"""Sphinx extension: the PROPS and STATEV tables of every model, read from the installed
kernel when the docs are built (``_generated/kernel_tables.md``, included by layout.md).

The names, units and meanings of PROPS and the names of STATEV are the kernel's own tables
(``hmicro.<Model>.prop_table()``, ``.statev_names``); the H-model's STATEV meanings are those
of ``hmicro.fe.layout``. Nothing here is typed by hand, so the pages cannot drift from the
kernel.
"""
from __future__ import annotations

from pathlib import Path

import hmicro
from hmicro.fe import layout

OUT = Path(__file__).resolve().parents[1] / "_generated" / "kernel_tables.md"


def _blocks(names: list[str]) -> list[tuple[str, str]]:
    """(index or index range, name or name range) with per-direction blocks collapsed."""
    rows, i = [], 0
    while i < len(names):
        name = names[i]
        if not name[-3:].isdigit():
            rows.append((str(i + 1), name))
            i += 1
            continue
        stem = name.rsplit("_", 1)[0]
        j = i
        while j + 1 < len(names) and names[j + 1].rsplit("_", 1)[0] == stem \
                and names[j + 1][-3:].isdigit():
            j += 1
        rows.append((f"{i + 1}..{j + 1}", f"{names[i]}..{names[j]}"))
        i = j + 1
    return rows


def _props(material) -> list[str]:
    out = ["| # | name | unit | meaning | value |", "|---|---|---|---|---|"]
    for i, ((name, unit, desc), value) in enumerate(zip(material.prop_table(), material.props),
                                                    start=1):
        out.append(f"| {i} | {name} | {unit} | {desc} | {value:.6g} |")
    return out


def tables_markdown() -> str:
    h = hmicro.HModel.paper_table2()
    m = hmicro.MicroDirectional.paper_table1()
    out = ["## MODEL = 1: the H-microdirectional model (2D)", "",
           f"### PROPS (CONSTANTS = {len(h.props)}; values: Table 2 in SI units)", ""]
    out += _props(h)
    out += ["", f"### STATEV (DEPVAR = {h.nstatv} for NDIR = {h.ndir})", "",
            "| # | name | meaning |", "|---|---|---|"]
    out += [f"| {i} | {n} | {meaning} |" for i, n, meaning in layout.statev_table(h.ndir)]
    out += ["", "## MODEL = 2: the microdirectional model (3D)", "",
            f"### PROPS (CONSTANTS = {len(m.props)}; values: Table 1 in SI units with this "
            "project's DENS and LAMBDA)", ""]
    out += _props(m)
    out += ["", f"### STATEV (DEPVAR = {m.nstatv} for NDIR = {m.ndir})", "",
            "Meanings: the STATEV table of [the microdirectional model](microdir.md).", "",
            "| # | name |", "|---|---|"]
    out += [f"| {i} | {n} |" for i, n in _blocks(m.statev_names)]
    out += ["", "Units: any consistent system (SI above: N/m, m, Pa).", ""]
    return "\n".join(out)


def _write(app) -> None:
    OUT.parent.mkdir(exist_ok=True)
    text = tables_markdown()
    if not OUT.is_file() or OUT.read_text() != text:
        OUT.write_text(text)


def setup(app):
    app.connect("builder-inited", _write)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
