"""The CalculiX source: Debian's source package (deb-src enabled when missing), unpacked and
located."""
from __future__ import annotations

import glob
import os
import re
import shutil
from pathlib import Path

from ._base import CalculixError, _run

__all__ = ["fetch_source", "SOURCE_PACKAGE"]

SOURCE_PACKAGE = "calculix-ccx"


def _enable_deb_src() -> list[str]:
    """Add deb-src to the configured Debian archives (deb822 .sources files and the one-line
    sources.list format). Returns the files changed."""
    changed = []
    for f in glob.glob("/etc/apt/sources.list.d/*.sources"):
        text = Path(f).read_text()
        new = re.sub(r"^Types:\s*deb\s*$", "Types: deb deb-src", text, flags=re.M)
        if new != text:
            Path(f).write_text(new)
            changed.append(f)
    for f in ["/etc/apt/sources.list"] + glob.glob("/etc/apt/sources.list.d/*.list"):
        if not os.path.isfile(f):
            continue
        lines = Path(f).read_text().splitlines()
        have = {ln[len("deb-src"):].strip() for ln in lines if ln.startswith("deb-src ")}
        add = [f"deb-src {ln[4:].strip()}" for ln in lines
               if ln.startswith("deb ") and ln[4:].strip() not in have]
        if add:
            Path(f).write_text("\n".join(lines + add) + "\n")
            changed.append(f)
    return changed


def fetch_source(dest: Path, log: Path | None = None) -> Path:
    """``apt-get source calculix-ccx`` into ``dest`` (enabling deb-src entries if needed, which
    needs root); returns the ccx ``src`` directory."""
    dest.mkdir(parents=True, exist_ok=True)
    found = _find_src(dest)
    if found:
        return found
    if shutil.which("apt-get") is None:
        raise CalculixError("apt-get not found: give a CalculiX source tree with --source DIR")
    res = _run(["apt-get", "source", "-q", SOURCE_PACKAGE], cwd=dest, log=log)
    if res.returncode != 0:
        if os.geteuid() != 0:
            raise CalculixError(
                f"'apt-get source {SOURCE_PACKAGE}' failed and enabling deb-src entries needs "
                f"root. Run as root, or add deb-src lines for your archive, 'apt-get update', "
                f"or pass --source DIR. apt-get said:\n{res.stderr.strip()}")
        changed = _enable_deb_src()
        _run(["apt-get", "update", "-q"], log=log)
        res = _run(["apt-get", "source", "-q", SOURCE_PACKAGE], cwd=dest, log=log)
        if res.returncode != 0:
            raise CalculixError(f"'apt-get source {SOURCE_PACKAGE}' failed (deb-src enabled in "
                                f"{changed or 'no file'}):\n{res.stderr.strip()}")
    found = _find_src(dest)
    if not found:
        raise CalculixError(f"no ccx src/Makefile.inc under {dest} after apt-get source")
    return found


def _find_src(root: Path) -> Path | None:
    """The directory holding ccx's Makefile.inc and umat_abaqus.f under ``root``."""
    root = Path(root)
    cands = [root] + sorted(root.glob("*/src")) + sorted(root.glob("*/*/src")) + \
        sorted(root.glob("src"))
    for c in cands:
        if (c / "Makefile.inc").is_file() and (c / "umat_abaqus.f").is_file():
            return c
    return None


def _ccx_main(src: Path) -> str:
    mains = sorted(p.name for p in src.glob("ccx_2.*.c"))
    if not mains:
        raise CalculixError(f"no ccx_2.*.c main file in {src}")
    return mains[-1][:-2]          # e.g. ccx_2.20
