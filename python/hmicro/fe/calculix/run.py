"""Running ccx on a deck."""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from .build import find_ccx

__all__ = ["run"]

# ----------------------------------------------------------------------- run --
def run(deck: str | os.PathLike, ccx: str | os.PathLike | None = None, threads: int = 1,
        workdir: str | os.PathLike | None = None, timeout: float | None = None):
    """Run ccx on ``deck`` (a path to JOB.inp, or the text of one) in ``workdir``; returns
    (CompletedProcess, path of JOB.dat). OMP_NUM_THREADS = ``threads``."""
    exe = Path(ccx) if ccx else find_ccx()
    if isinstance(deck, str) and "\n" in deck:
        wd = Path(workdir or tempfile.mkdtemp(prefix="hmicro-ccx-"))
        wd.mkdir(parents=True, exist_ok=True)
        (wd / "job.inp").write_text(deck)
        job = wd / "job.inp"
    else:
        job = Path(deck).resolve()
        wd = Path(workdir) if workdir else job.parent
        if job.parent != wd.resolve():
            shutil.copy2(job, wd / job.name)
            job = wd / job.name
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_STIFFNESS=str(threads),
               CCX_NPROC_RESULTS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads))
    res = subprocess.run([str(exe), "-i", job.stem], cwd=wd, capture_output=True, text=True,
                         env=env, timeout=timeout)
    return res, wd / (job.stem + ".dat")
