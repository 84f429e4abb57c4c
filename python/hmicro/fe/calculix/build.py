"""Building ccx with the hmicro kernel in place of its example UMAT, and finding a build."""
from __future__ import annotations

import glob
import hashlib
import os
import re
import shutil
import tempfile
from pathlib import Path

from ._base import CalculixError, _run, cache_root
from .source import _ccx_main, _find_src, fetch_source

__all__ = ["build", "cached_ccx", "find_ccx", "BUILD_DEPS"]

BUILD_DEPS = ["gfortran", "make", "libarpack2-dev", "libspooles-dev", "liblapack-dev"]
CFLAGS = ("-O2 -I/usr/include/spooles -DARCH=\"Linux\" -DSPOOLES -DARPACK -DMATRIXSTORAGE "
          "-DUSE_MT=1")
FFLAGS = "-O2 -fallow-argument-mismatch"
LIBS = "-lspooles -lpthread -larpack -llapack -lblas -lm -lc"


def _check_deps() -> None:
    missing = []
    if not shutil.which("gfortran"):
        missing.append("gfortran")
    if not shutil.which("make"):
        missing.append("make")
    if not (os.path.isdir("/usr/include/spooles") or glob.glob("/usr/include/*/spooles")):
        missing.append("libspooles-dev")
    libdirs = ["/usr/lib", "/usr/lib64"] + glob.glob("/usr/lib/*-linux-gnu")
    for lib, pkg in (("libarpack.so", "libarpack2-dev"), ("liblapack.so", "liblapack-dev")):
        if not any(os.path.exists(os.path.join(d, lib)) for d in libdirs):
            missing.append(pkg)
    if missing:
        raise CalculixError("missing build dependencies of CalculiX: " + " ".join(missing) +
                            "\n  apt-get install " + " ".join(BUILD_DEPS))


def _digest(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, Path):
            h.update(p.read_bytes())
        else:
            h.update(str(p).encode())
    return h.hexdigest()[:16]


def build(source: str | os.PathLike | None = None, output: str | os.PathLike | None = None,
          jobs: int | None = None, force: bool = False, verbose: bool = False) -> Path:
    """A ``ccx`` executable with the hmicro UMAT linked in place of ccx's ``umat``.

    ``source``: a CalculiX source tree (the directory with ``Makefile.inc``, or one above it);
    by default Debian's source package ``calculix-ccx`` fetched with ``apt-get source``.
    The compiled ccx objects are cached per source tree under :func:`cache_root` and the
    executable per (source, kernel archive), so a second call only copies (a kernel change
    only relinks, about 2 s). Returns the executable's path (``output`` if given).
    """
    import hmicro
    _check_deps()
    core = Path(hmicro.core_library_path())
    root = cache_root()
    root.mkdir(parents=True, exist_ok=True)
    log = root / "ccx-build.log"
    if source is None:
        src = fetch_source(root / "ccx-source", log=log)
    else:
        src = _find_src(Path(source))
        if src is None:
            raise CalculixError(f"{source}: no CalculiX src directory (Makefile.inc, "
                                f"umat_abaqus.f) found")
    main = _ccx_main(src)
    fc_version = _run(["gfortran", "--version"]).stdout.splitlines()[0]
    src_key = _digest(str(src.resolve()), src / "Makefile.inc", src / "umat_abaqus.f", CFLAGS,
                      FFLAGS, fc_version)
    exe_key = _digest(src_key, core, LIBS)
    exe = root / f"ccx-{exe_key}" / "ccx"
    if force or not exe.is_file():
        bdir = root / f"ccx-objects-{src_key}"
        if force and bdir.exists():
            shutil.rmtree(bdir)
        if not (bdir / "Makefile.inc").is_file():
            tmp = Path(tempfile.mkdtemp(dir=root, prefix="ccx-objects-tmp-"))
            shutil.copytree(src, tmp, dirs_exist_ok=True)
            inc = (tmp / "Makefile.inc").read_text()
            new = re.sub(r"^umat\.f\s*\\\n", "", inc, flags=re.M)
            if new == inc:
                raise CalculixError(f"{src}/Makefile.inc has no 'umat.f \\' line to replace")
            (tmp / "Makefile.inc").write_text(new)
            (tmp / "umat.f").unlink(missing_ok=True)
            if bdir.exists():
                shutil.rmtree(bdir)
            tmp.rename(bdir)
        (bdir / main).unlink(missing_ok=True)
        libs = f"{core} {LIBS}"
        cmd = ["make", f"-j{jobs or os.cpu_count() or 2}", main, f"CFLAGS={CFLAGS}",
               f"FFLAGS={FFLAGS}", f"LIBS={libs}"]
        if verbose:
            print("building ccx in", bdir, "(about 70 s on two cores the first time)")
        res = _run(cmd, cwd=bdir, log=log)
        if res.returncode != 0 or not (bdir / main).is_file():
            tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-30:])
            raise CalculixError(f"ccx build failed (log: {log}):\n{tail}")
        nm = _run(["nm", str(bdir / main)]).stdout
        if "hm_umat_MOD_umat_core" not in nm:
            raise CalculixError("the built ccx does not contain the hmicro UMAT")
        exe.parent.mkdir(parents=True, exist_ok=True)
        tmp_exe = exe.with_suffix(".tmp")
        shutil.copy2(bdir / main, tmp_exe)
        tmp_exe.rename(exe)
    if output is not None:
        out = Path(output)
        if out.is_dir():
            out = out / "ccx"
        out.parent.mkdir(parents=True, exist_ok=True)
        if out.resolve() != exe.resolve():
            shutil.copy2(exe, out)
        return out
    return exe


def cached_ccx() -> Path | None:
    """The newest cached ccx built with the installed kernel, or None."""
    import hmicro
    core = Path(hmicro.core_library_path())
    root = cache_root()
    for d in sorted(root.glob("ccx-objects-*"), key=lambda p: p.stat().st_mtime, reverse=True):
        key = d.name[len("ccx-objects-"):]
        exe = root / f"ccx-{_digest(key, core, LIBS)}" / "ccx"
        if exe.is_file():
            return exe
    return None


def find_ccx() -> Path:
    """``$HMICRO_CCX`` if set, else a cached build for the installed kernel, else build one."""
    env = os.environ.get("HMICRO_CCX")
    if env:
        return Path(env)
    return cached_ccx() or build()
