"""The PROPS and STATEV tables users read are the kernel's tables (they cannot drift apart)."""
import re
from pathlib import Path

import hmicro

ROOT = Path(__file__).resolve().parents[2]


def _table_rows(text, first_header):
    rows = []
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("| index | name") and first_header in lines[i + 2]:
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip("|").split("|")])
            break
    return rows


def test_readme_props_table_is_the_kernels():
    """Each README PROPS row (index, name, unit, meaning) is what the kernel reports."""
    rows = _table_rows((ROOT/"README.md").read_text(), "MODEL")
    kernel = hmicro.HModel.prop_table()
    assert len(rows) == len(kernel)
    for i, (row, (name, unit, desc)) in enumerate(zip(rows, kernel), start=1):
        assert row == [str(i), name, unit, desc]


def test_statev_table_names_are_the_kernels():
    """The header names and block names of docs/hmodel.md are the kernel's STATEV names."""
    mat = hmicro.HModel.paper_table2(ndir=12)
    names = mat.statev_names
    rows = _table_rows((ROOT/"docs"/"hmodel.md").read_text(), "INIT")
    for row in rows:
        idx, name = row[0], row[1]
        if idx.isdigit():
            assert names[int(idx) - 1] == name
        else:
            m = re.fullmatch(r"(\d+)(?:\+(\d*)\s*NDIR)?", idx.split("..")[0].strip())
            start = int(m.group(1)) + (int(m.group(2) or 1)*12 if "NDIR" in idx.split("..")[0]
                                       else 0)
            assert names[start - 1] == name.replace("_k", "_001")
    assert len(names) == 7 + 5*12


def test_host_pages_carry_the_kernels_layout():
    """docs/hosts/{abaqus,c,calculix}.md embed the PROPS and STATEV tables that
    `hmicro layout --markdown` prints from the kernel, unchanged."""
    from hmicro.cli import main
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        main(["layout", "--markdown"])
    lay = buf.getvalue()
    block = lay[lay.index("### PROPS"):lay.index("Units: any consistent")].rstrip()
    for page in ("abaqus", "c", "calculix"):
        text = (ROOT/"docs"/"hosts"/f"{page}.md").read_text()
        assert block in text, f"docs/hosts/{page}.md: layout tables differ from the kernel's"


def test_readme_peak_is_what_the_main_job_prints():
    """The README quotes the main job's printed peak (Table 2, 200 kPa, 10 %, 1000 increments,
    90 directions); it is recomputed here and must read the same to the digits quoted."""
    text = (ROOT/"README.md").read_text()
    m = re.search(r"peak q = ([\d.]+) kPa at axial strain ([\d.]+) % \(phi_m = ([\d.]+) deg",
                  text)
    assert m, "README lost the main job's output line"
    r = hmicro.lab.drained_biaxial(hmicro.HModel.paper_table2(), 200e3, 0.10, 1000)
    import numpy as np
    i = int(np.argmax(r.q))
    s1, s2 = r.sigma1[i], r.sigma2[i]
    phi = np.degrees(np.arcsin((s1 - s2)/(s1 + s2)))
    assert f"{r.q[i]/1e3:.1f}" == m.group(1)
    assert f"{100*r.axial_strain[i]:.2f}" == m.group(2)
    assert f"{phi:.1f}" == m.group(3)
