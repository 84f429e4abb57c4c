"""Sphinx configuration of the hmicro documentation site.

Build with ``bash scripts/docs.sh`` (warnings are errors). The Markdown pages are read as they
are by myst-parser; the API reference comes from the numpydoc docstrings of the installed
package; the gallery runs ``examples/gallery/plot_*.py``; the PROPS and STATEV tables of the
layout page are generated from the installed kernel at build time (``_ext/kernel_tables.py``).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import hmicro

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

project = "hmicro"
author = "hmicro developers"
copyright = "hmicro developers"
release = hmicro.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "kernel_tables",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "auto_examples/*.ipynb", "auto_examples/*.py",
                    "auto_examples/*.zip", "auto_examples/*.json", "auto_examples/*.md5"]

# Markdown: the pages are plain CommonMark/GFM; headings get GitHub-style anchors so that the
# citations docs/hmodel.md#length-scale work on GitHub and here alike.
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

# Pages are found, not listed by hand: docs/hosts/*.md by the glob of hosts/index.md, and any
# other top-level page that index.md does not name (a calibration page, say) is added to its
# toctree in place of the line "%other-pages" (_other_pages below).

# API reference: numpydoc renders the docstrings; members are listed explicitly in api.md.
autodoc_default_options = {"members": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"          # numpydoc's Parameters sections carry the types
numpydoc_show_class_members = False
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": ["../examples/gallery"],
    "gallery_dirs": ["auto_examples"],
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
    "show_memory": False,
    "abort_on_example_error": True,
}

html_theme = "pydata_sphinx_theme"
html_title = f"hmicro {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 7,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
html_static_path: list[str] = []
html_sidebars = {"index": [], "api": [], "changelog": [], "contributing": [], "layout": [],
                 "hmodel": [], "microdir": [], "paper": [], "driver": []}


def _other_pages(app, docname, source):
    """Put every top-level page that index.md does not name into its toctree."""
    if docname != "index":
        return
    text = source[0]
    named = {m.group(1) for m in re.finditer(r"^(?:.*<)?([\w/]+)>?\s*$", text, re.M)}
    pages = sorted(p.stem for p in DOCS.glob("*.md")
                   if p.stem != "index" and p.stem not in named)
    source[0] = text.replace("%other-pages\n", "".join(f"{p}\n" for p in pages))


def _reread_index(app, env, added, changed, removed):
    """index.md's toctree depends on which pages exist: read it again when pages come or go."""
    return ["index"] if added or removed else []


def setup(app):
    app.connect("source-read", _other_pages)
    app.connect("env-get-outdated", _reread_index)
