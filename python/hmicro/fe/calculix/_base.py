"""What every part of the CalculiX support shares: its error, its cache folder, running a
command with a log."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

__all__ = ["CalculixError", "cache_root"]

class CalculixError(RuntimeError):
    """ccx could not be built or run; the message says what to do."""


# --------------------------------------------------------------------- build --
def cache_root() -> Path:
    """``$HMICRO_CACHE`` or ``~/.cache/hmicro`` (``$XDG_CACHE_HOME`` honoured)."""
    env = os.environ.get("HMICRO_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hmicro"


def _run(cmd, cwd=None, log=None, env=None):
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    if log is not None:
        with open(log, "a") as fh:
            fh.write(f"$ {' '.join(map(str, cmd))}\n{res.stdout}\n{res.stderr}\n")
    return res
