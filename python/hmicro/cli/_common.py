"""What the sub-commands share: the user-mistake exception and its exit status, and the
output-folder check."""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["EXIT_USAGE", "UsageError"]

#: exit status of a user mistake (argparse's convention)
EXIT_USAGE = 2


class UsageError(Exception):
    """A user mistake found by a command; printed as one line, exit status 2."""


def _out_dir(path: str, option: str = "--out") -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{option} {path}: cannot create the folder: {exc.strerror}; give a "
                         "writable folder") from exc
    if not os.access(out, os.W_OK):
        raise UsageError(f"{option} {path}: the folder is not writable; give a writable "
                         "folder")
    return out
