"""The documentation is self-contained: every page and section anchor that the docs and the code
cite exists in the repository, and nothing cites material outside it.

Anchors are GitHub's (and MyST's, ``myst_heading_anchors``): the heading text lowercased, spaces
turned into hyphens, every character other than a word character, a hyphen or a space dropped,
and -1, -2, ... appended to repeated slugs.
"""
from __future__ import annotations

import re
import subprocess
from functools import cache
from pathlib import Path

import pytest

import hmicro

ROOT = Path(__file__).resolve().parents[2]
TEXT_SUFFIXES = {".md", ".py", ".f90", ".h", ".c", ".toml", ".sh", ".inp", ".txt", ".rst",
                 ".build", ".options", ".yaml", ".cfg"}


def _tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
        files = [ROOT/f for f in out]
    except (OSError, subprocess.CalledProcessError):     # not a git checkout
        skip = {".venv", "build", "builddir", ".git", "_build", "auto_examples", ".cache"}
        files = [p for p in ROOT.rglob("*") if not skip.intersection(p.parts)]
    return [p for p in files if p.is_file() and (p.suffix in TEXT_SUFFIXES or p.name == "run")]


def github_slug(title: str) -> str:
    return re.sub(r"[^\w\- ]", "", title.lower().replace(" ", "-"))


def _heading_text(raw: str) -> str:
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", raw)     # [text](url) -> text
    return text.replace("`", "").replace("**", "").replace("*", "").strip()


@cache
def anchors(page: Path) -> frozenset[str]:
    """The heading anchors of a Markdown page (fenced code skipped)."""
    seen: dict[str, int] = {}
    out = set()
    fence = None
    for line in page.read_text().splitlines():
        m = re.match(r"^(```+|~~~+)", line)
        if m:
            if fence is None:
                fence = m.group(1)
            elif line.startswith(fence):
                fence = None
            continue
        if fence is not None:
            continue
        h = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if h:
            slug = github_slug(_heading_text(h.group(1)))
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            out.add(slug if n == 0 else f"{slug}-{n}")
    return frozenset(out)


# A citation in text: docs/<page>.md, optionally #anchor (code, docstrings, comments, pages).
CITE = re.compile(r"(?<![\w/.-])(docs/[\w./-]*?\.md)(?:#([\w-]+))?")
# A Markdown link target: [text](target).
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _citations():
    for f in _tracked_files():
        if f.parts[-2:] == ("tests", "test_docs_site.py"):
            continue
        text = f.read_text(errors="replace")
        for lineno, line in enumerate(text.splitlines(), start=1):
            for m in CITE.finditer(line):
                yield f, lineno, ROOT/m.group(1), m.group(2)
            if f.suffix == ".md":
                for m in LINK.finditer(line):
                    target = m.group(1)
                    if re.match(r"^[a-z][a-z0-9+.-]*:", target):   # http:, mailto:, ...
                        continue
                    path, _, anchor = target.partition("#")
                    page = (f.parent/path).resolve() if path else f
                    yield f, lineno, page, anchor or None


def test_cited_pages_and_anchors_exist():
    """Every docs/<page>.md[#anchor] cited anywhere, and every relative Markdown link, names a
    file of the repository and, for an anchor, a heading of that page."""
    missing = []
    count = 0
    for f, lineno, page, anchor in _citations():
        count += 1
        where = f"{f.relative_to(ROOT)}:{lineno}"
        if not page.exists():
            missing.append(f"{where}: {page.relative_to(ROOT) if page.is_relative_to(ROOT) else page}"
                           " does not exist")
        elif anchor and (page.suffix != ".md" or anchor not in anchors(page)):
            missing.append(f"{where}: no section #{anchor} in {page.relative_to(ROOT)}")
    assert count > 20          # the scan found the citations (it is not vacuous)
    assert not missing, "\n".join(missing)


def test_code_cites_model_sections():
    """The anchors the code relies on for the paper's gaps are there (restated in our words)."""
    cited = {(p.name, a) for _, _, p, a in _citations() if a}
    for page, anchor in [("hmodel.md", "length-scale"), ("hmodel.md", "initial-state"),
                         ("hmodel.md", "typos-in-the-paper"), ("hmodel.md", "residual-state"),
                         ("microdir.md", "undrained-liquefaction")]:
        assert anchor in anchors(ROOT/"docs"/page)
    assert ("hmodel.md", "length-scale") in cited


def test_nothing_cites_outside_material():
    """No file cites notes or sources that are not in the repository."""
    bad = re.compile("MODEL" + "_NOTES|\\.\\./shared/")     # split so this file is not a hit
    hits = [f"{f.relative_to(ROOT)}:{i}" for f in _tracked_files()
            if ".ci" not in f.relative_to(ROOT).parts
            for i, line in enumerate(f.read_text(errors="replace").splitlines(), start=1)
            if bad.search(line)]
    assert not hits, hits


@pytest.mark.parametrize("title, slug", [
    ("Length scale", "length-scale"),
    ("Plane strain in a 3D host", "plane-strain-in-a-3d-host"),
    ("Table 1 and section 2.3, reproduced", "table-1-and-section-23-reproduced"),
    ("Tests (`tests/models/test_microdir.py`)", "tests-testsmodelstest_microdirpy"),
])
def test_slug_rule(title, slug):
    """The slug rule is GitHub's (checked on headings of these pages)."""
    assert github_slug(_heading_text(title)) == slug


def test_version_is_meson_projects():
    """hmicro.__version__ is the installed metadata's, whose one source is meson.build."""
    m = re.search(r"project\('hmicro'.*?version:\s*'([^']+)'", (ROOT/"meson.build").read_text(),
                  re.S)
    assert m
    assert hmicro.__version__ == m.group(1)
    from importlib.metadata import version
    assert version("hmicro") == m.group(1)
