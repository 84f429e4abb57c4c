"""Sphinx extension: the PROPS and STATEV tables of every model of the kernel's registry,
read from the installed kernel when the docs are built (``_generated/kernel_tables.md``,
included by layout.md).

Names, units and meanings of PROPS and STATEV are the kernel's own tables (each model's
``prop_table()`` and ``layout``, from ``hm_prop_info`` and ``hm_state_info``); the list of
models is the registry's (``hmicro.kernel.api.models()``). Nothing here is typed by hand, so
the pages cannot drift from the kernel.
"""
from __future__ import annotations

from pathlib import Path

import hmicro
from hmicro.kernel import api as K

OUT = Path(__file__).resolve().parents[1] / "_generated" / "kernel_tables.md"


def _blocks(entries) -> list[tuple[str, str, str, str]]:
    """(index or index range, name or name range, unit, meaning) with per-direction blocks
    collapsed."""
    rows, i = [], 0
    while i < len(entries):
        e = entries[i]
        if not e.name[-3:].isdigit():
            rows.append((str(i + 1), e.name, e.unit, e.meaning))
            i += 1
            continue
        stem = e.name.rsplit("_", 1)[0]
        j = i
        while j + 1 < len(entries) and entries[j + 1].name.rsplit("_", 1)[0] == stem \
                and entries[j + 1].name[-3:].isdigit():
            j += 1
        rows.append((f"{i + 1}..{j + 1}", f"{e.name}..{entries[j].name}", e.unit, e.meaning))
        i = j + 1
    return rows


def _props(material) -> list[str]:
    out = ["| # | name | unit | meaning | value |", "|---|---|---|---|---|"]
    for i, ((name, unit, desc), value) in enumerate(zip(material.prop_table(), material.props),
                                                    start=1):
        out.append(f"| {i} | {name} | {unit} | {desc} | {value:.6g} |")
    return out


#: the material whose values the tables show, per model id (a model added to the registry
#: without one here fails the docs build)
EXAMPLES = {
    0: (lambda: hmicro.Elastic(E=50e6, nu=0.25, p0=100e3), "an example"),
    1: (hmicro.HModel.paper_table2, "Table 2 in SI units"),
    2: (hmicro.MicroDirectional.paper_table1,
        "Table 1 in SI units with this project's DENS and LAMBDA"),
}


def tables_markdown() -> str:
    out = []
    for model, title in K.models().items():
        make, what = EXAMPLES[model]
        mat = make()
        out += [f"## MODEL = {model}: {title}", "",
                f"### PROPS (CONSTANTS = {len(mat.props)}; values: {what})", ""]
        out += _props(mat)
        ndir = f" for NDIR = {mat.ndir}" if mat.ndir else ""
        out += ["", f"### STATEV (DEPVAR = {mat.nstatv}{ndir})", "",
                "| # | name | unit | meaning |", "|---|---|---|---|"]
        out += [f"| {i} | {n} | {u} | {m} |" for i, n, u, m in _blocks(mat.layout.statev)]
        out += [""]
    out += ["Units: any consistent system (SI above: N/m, m, Pa).", ""]
    return "\n".join(out)


def _write(app) -> None:
    OUT.parent.mkdir(exist_ok=True)
    text = tables_markdown()
    if not OUT.is_file() or OUT.read_text() != text:
        OUT.write_text(text)


def setup(app):
    app.connect("builder-inited", _write)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
