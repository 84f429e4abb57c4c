"""CalculiX with the hmicro UMAT compiled in: build, decks, runs and the .dat reader.

CalculiX (ccx) calls the routine ``umat`` for every material whose name starts with
``ABAQUS`` (umat_main.f -> umat_abaqus.f -> umat). The stock Debian ccx has no run-time loading
of user materials, so :func:`build` compiles ccx from its source with our kernel (the static
archive ``hmicro/libhmcore.a``, which defines ``umat_``) in place of ccx's example ``umat.f``.

Facts of ccx 2.20 that the decks and the kernel respect (docs/hosts/calculix.md):
plane-strain elements are expanded to 3D (C3D8, 8 integration points) and the UMAT always
sees NTENS = 6; PNEWDT arrives as -1 and a positive value triggers a retry with dt*PNEWDT;
DDSDDE is symmetrised by ccx; more than 21 PROPS overflow a buffer; the UMAT is called from
several threads when OMP_NUM_THREADS > 1.
"""
from __future__ import annotations

import glob
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["build", "cached_ccx", "find_ccx", "CalculixError", "single_element_deck",
           "specimen_deck", "specimen_explicit_deck", "specimen_response", "run", "read_dat", "dat_result", "MATERIAL_NAME", "MAX_PROPS"]

MATERIAL_NAME = "ABAQUSHMICRO"   #: ccx routes materials named ABAQUS* to the UMAT
MAX_PROPS = 21                   #: ccx 2.20 overflows a buffer beyond 21 ``*USER MATERIAL`` constants
BUILD_DEPS = ["gfortran", "make", "libarpack2-dev", "libspooles-dev", "liblapack-dev"]
SOURCE_PACKAGE = "calculix-ccx"
# Flags of Debian's package (debian/rules): SPOOLES and ARPACK solvers, multithreaded ccx.
CFLAGS = ("-O2 -I/usr/include/spooles -DARCH=\"Linux\" -DSPOOLES -DARPACK -DMATRIXSTORAGE "
          "-DUSE_MT=1")
FFLAGS = "-O2 -fallow-argument-mismatch"
LIBS = "-lspooles -lpthread -larpack -llapack -lblas -lm -lc"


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


# --------------------------------------------------------------------- decks --
def _material_block(material, nstatv: int | None = None) -> str:
    props = list(np.asarray(material.props, dtype=float))
    if len(props) > MAX_PROPS:
        raise ValueError(f"{len(props)} PROPS: ccx 2.20 accepts at most {MAX_PROPS}")
    lines = [f"*MATERIAL, NAME={MATERIAL_NAME}",
             f"*USER MATERIAL, CONSTANTS={len(props)}"]
    for i in range(0, len(props), 8):                   # at most 8 values per data line
        lines.append(", ".join(f"{x:.12g}" for x in props[i:i + 8]))
    lines += ["*DEPVAR", str(material.nstatv if nstatv is None else nstatv)]
    return "\n".join(lines)


def _initial_stress(elements, stress) -> str:
    s = ", ".join(f"{x:.12g}" for x in stress)
    lines = ["*INITIAL CONDITIONS, TYPE=STRESS",
             "** element, integration point (8 per element: ccx expands CPE4 to C3D8),",
             "** S11, S22, S33, S12, S13, S23 (tension positive)"]
    for e in elements:
        lines += [f"{e}, {k}, {s}" for k in range(1, 9)]
    return "\n".join(lines)


def single_element_deck(material, p0: float, axial_strain: float = 0.04, nincs: int = 100,
                        nstatv: int | None = None, size: float = 1.0) -> str:
    """The paper's drained biaxial test on one plane-strain element (CPE4, side ``size``):
    isotropic initial stress -p0 (``*INITIAL CONDITIONS, TYPE=STRESS``), confining pressure p0
    on the right face by ``*DLOAD`` (constant amplitude, so it equilibrates the initial stress
    from the start), left and bottom faces on rollers, axial shortening of the top face by
    displacement control to ``axial_strain``, ``nincs`` fixed increments. Direction 2 is
    axial, 1 lateral. ``nstatv`` overrides ``*DEPVAR`` (to test the kernel's message)."""
    h = size
    u = -axial_strain*h
    return f"""** hmicro: drained biaxial test, one plane-strain element (generated by
** hmicro.fe.calculix.single_element_deck). Axial = 2 (vertical), lateral = 1.
*HEADING
hmicro single element drained biaxial, p0 = {p0:g}
*NODE, NSET=NALL
1, 0., 0.
2, {h:.12g}, 0.
3, {h:.12g}, {h:.12g}
4, 0., {h:.12g}
*ELEMENT, TYPE=CPE4, ELSET=EALL
1, 1, 2, 3, 4
*NSET, NSET=BOTTOM
1, 2
*NSET, NSET=TOP
3, 4
*NSET, NSET=LEFT
1, 4
{_material_block(material, nstatv)}
*SOLID SECTION, ELSET=EALL, MATERIAL={MATERIAL_NAME}
1.
{_initial_stress([1], [-p0, -p0, -p0, 0.0, 0.0, 0.0])}
*AMPLITUDE, NAME=CONST
0., 1., 1., 1.
*BOUNDARY
BOTTOM, 2, 2
LEFT, 1, 1
*STEP, INC=100000
*STATIC, DIRECT
{1.0/nincs:.12g}, 1.
*BOUNDARY
TOP, 2, 2, {u:.12g}
*DLOAD, AMPLITUDE=CONST
1, P2, {p0:.12g}
*EL PRINT, ELSET=EALL
S, E, SDV
*NODE PRINT, NSET=TOP, TOTALS=ONLY
RF
*END STEP
"""


def _specimen_mesh(nx, ny, width, height, p0):
    """Nodes and CPE4 elements of an nx x ny specimen (text lines), the node-set blocks of
    its bottom and top faces, the *DLOAD lines of the confining pressure p0 on its lateral
    faces, and the element count."""
    xs = np.linspace(0.0, width, nx + 1)
    ys = np.linspace(0.0, height, ny + 1)

    def nid(i, j):
        return 1 + i + j*(nx + 1)

    nodes = [f"{nid(i, j)}, {xs[i]:.12g}, {ys[j]:.12g}" for j in range(ny + 1)
             for i in range(nx + 1)]
    elems, left, right = [], [], []
    for j in range(ny):
        for i in range(nx):
            e = 1 + i + j*nx
            elems.append(f"{e}, {nid(i, j)}, {nid(i + 1, j)}, {nid(i + 1, j + 1)}, "
                         f"{nid(i, j + 1)}")
            if i == 0:
                left.append(e)
            if i == nx - 1:
                right.append(e)
    bottom = [nid(i, 0) for i in range(nx + 1)]
    top = [nid(i, ny) for i in range(nx + 1)]

    def block(ids):
        return "\n".join(", ".join(map(str, ids[k:k + 12])) for k in range(0, len(ids), 12))

    dl = "\n".join([f"{e}, P4, {p0:.12g}" for e in left] + [f"{e}, P2, {p0:.12g}" for e in right])
    return nodes, elems, block(bottom), block(top), dl, nx*ny


def specimen_deck(material, p0: float, axial_strain: float = 0.06, nincs: int = 150,
                  nx: int = 6, ny: int = 12, width: float = 0.05, height: float = 0.1,
                  correction_tolerance: float | None = 1.0) -> str:
    """A plane-strain specimen ``width`` x ``height`` of nx x ny CPE4 elements between rough
    platens (top and bottom nodes held laterally), confining pressure p0 on both lateral
    faces by ``*DLOAD``, axial shortening of the top platen to ``axial_strain`` in ``nincs``
    increments at most (automatic incrementation, cut back when Newton struggles): past the
    peak the platen friction makes the response non-homogeneous.
    The bottom-left node is the only lateral support besides the platens.

    ``correction_tolerance``: ccx's C_n^alpha (``*CONTROLS, PARAMETERS=FIELD``, second value),
    the largest displacement correction of the last iteration relative to the largest
    displacement increment of the increment; the force criterion stays ccx's default (largest
    residual force at most 0.5 % of the time-averaged force, R_n^alpha = 0.005). ccx's default
    0.01 (``None``: no ``*CONTROLS`` card) stops the run at 1.42 % axial strain on 4 x 8, where
    one integration point of each corner element (both layers) has just lost all its
    contacts (zero stress and tangent): from there the correction stays at 10-60 % of the
    increment, however small, with the residual force at 0.03-2 %. With 1.0 [choice] the
    increments are accepted on the force criterion and the run passes the peak; its platen
    curve is that of the explicit deck to 1.1 % (docs/hosts/calculix.md)."""
    nodes, elems, bottom, top, dl, ne = _specimen_mesh(nx, ny, width, height, p0)
    controls = "" if correction_tolerance is None else (
        "** accept increments on ccx's force criterion (R_n = 0.005, its default); the\n"
        "** displacement-correction criterion C_n is relaxed from 0.01, which stops the run\n"
        "** before the peak once points lose all contacts (docs/hosts/calculix.md)\n"
        f"*CONTROLS, PARAMETERS=FIELD\n0.005, {correction_tolerance:.12g}\n")
    return f"""** hmicro: drained biaxial test on a plane-strain specimen between rough platens
** (generated by hmicro.fe.calculix.specimen_deck): {nx} x {ny} CPE4, {width:g} x {height:g}.
*HEADING
hmicro specimen drained biaxial, rough platens, p0 = {p0:g}
*NODE, NSET=NALL
{chr(10).join(nodes)}
*ELEMENT, TYPE=CPE4, ELSET=EALL
{chr(10).join(elems)}
*NSET, NSET=BOTTOM
{bottom}
*NSET, NSET=TOP
{top}
{_material_block(material)}
*SOLID SECTION, ELSET=EALL, MATERIAL={MATERIAL_NAME}
1.
{_initial_stress(range(1, ne + 1), [-p0, -p0, -p0, 0.0, 0.0, 0.0])}
*AMPLITUDE, NAME=CONST
0., 1., 1., 1.
*BOUNDARY
BOTTOM, 1, 2
TOP, 1, 1
*STEP, INC=100000
*STATIC
{1.0/nincs:.12g}, 1., {1e-4/nincs:.12g}, {1.0/nincs:.12g}
{controls}*BOUNDARY
TOP, 2, 2, {-axial_strain*height:.12g}
*DLOAD, AMPLITUDE=CONST
{dl}
*EL PRINT, ELSET=EALL
S, E
*NODE PRINT, NSET=TOP, TOTALS=ONLY
RF
*END STEP
"""


def specimen_explicit_deck(material, p0: float, axial_strain: float = 0.04,
                           duration: float = 0.02, dt: float = 1e-5, nx: int = 4, ny: int = 8,
                           width: float = 0.05, height: float = 0.1, density: float = 2000.0,
                           rough: bool = True, frequency: int = 100) -> str:
    """The specimen of :func:`specimen_deck` (nx x ny CPE4, ``width`` x ``height``, lateral
    confining pressure p0 by ``*DLOAD``, isotropic initial stress -p0) solved by explicit dynamics
    (``*DYNAMIC, EXPLICIT``: central differences with a lumped mass, one UMAT call per point and
    time increment, no global Newton), so that it can run through the peak into softening.

    The top platen moves down to ``axial_strain`` over ``duration``, its speed growing
    linearly from zero over the first tenth of it, then constant
    (fixed increment ``dt``, which must stay below the stable increment that ccx prints,
    1.6e-5 s for the defaults); ``density`` gives the mass. Quasi-static when ``duration``
    is long compared with the travel time of a wave through the specimen (height/c, with
    c = sqrt(M/density) of about 450-590 m/s here: 2e-4 s, a hundred times less than the
    default duration); check with the kinetic energy (ELKE, printed) against the work of the
    platen (:func:`specimen_response`). ``rough``: platen nodes held laterally (rough
    platens); otherwise smooth platens (vertical rollers, one node held laterally), where
    the specimen stays homogeneous. Output every ``frequency`` increments: S, E, ELKE of all
    points and the total reaction force on the top platen."""
    nodes, elems, bottom, top, dl, ne = _specimen_mesh(nx, ny, width, height, p0)
    fixed = "BOTTOM, 1, 2\nTOP, 1, 1" if rough else "BOTTOM, 2, 2\n1, 1, 1"   # node 1: (0, 0)
    kind = "rough" if rough else "smooth"
    # platen displacement / final: the speed grows linearly from 0 over the first tenth of
    # the duration (a jump of the speed would excite the specimen's axial mode), then stays
    tr = 0.1*duration
    ts = np.concatenate([np.linspace(0.0, tr, 11), [duration]])
    u = np.where(ts < tr, ts**2/(2*tr), ts - 0.5*tr)/(duration - 0.5*tr)
    ramp = "\n".join(", ".join(f"{t:.12g}, {a:.12g}" for t, a in zip(ts[k:k + 4], u[k:k + 4]))
                     for k in range(0, len(ts), 4))
    return f"""** hmicro: drained biaxial test on a plane-strain specimen between {kind} platens,
** explicit dynamics (generated by hmicro.fe.calculix.specimen_explicit_deck):
** {nx} x {ny} CPE4, {width:g} x {height:g}, density {density:g}, dt {dt:g}, duration {duration:g}.
*HEADING
hmicro specimen drained biaxial, {kind} platens, explicit dynamics, p0 = {p0:g}
*NODE, NSET=NALL
{chr(10).join(nodes)}
*ELEMENT, TYPE=CPE4, ELSET=EALL
{chr(10).join(elems)}
*NSET, NSET=BOTTOM
{bottom}
*NSET, NSET=TOP
{top}
{_material_block(material).replace("*DEPVAR", f"*DENSITY{chr(10)}{density:.12g}{chr(10)}*DEPVAR")}
*SOLID SECTION, ELSET=EALL, MATERIAL={MATERIAL_NAME}
1.
{_initial_stress(range(1, ne + 1), [-p0, -p0, -p0, 0.0, 0.0, 0.0])}
*AMPLITUDE, NAME=CONST
0., 1., {duration:.12g}, 1.
*AMPLITUDE, NAME=RAMP
{ramp}
*BOUNDARY
{fixed}
*STEP, INC=100000000
*DYNAMIC, EXPLICIT
{dt:.12g}, {duration:.12g}, {dt:.12g}, {dt:.12g}
*BOUNDARY, AMPLITUDE=RAMP
TOP, 2, 2, {-axial_strain*height:.12g}
*DLOAD, AMPLITUDE=CONST
{dl}
*EL PRINT, ELSET=EALL, FREQUENCY={frequency}
S, E, ELKE
*NODE PRINT, NSET=TOP, TOTALS=ONLY, FREQUENCY={frequency}
RF
*END STEP
"""


def specimen_response(dat: dict | str | os.PathLike, width: float, height: float,
                      axial_strain: float, duration: float, p0: float) -> dict:
    """Global response and non-homogeneity of a :func:`specimen_explicit_deck` run, one row
    per printed frame with the initial state first (soil convention, compression positive):

    ``axial_strain`` (platen shortening / height), ``sigma1`` (top platen reaction / width,
    per unit thickness), ``kinetic_energy`` (sum of ELKE), ``work`` (of the top platen:
    width*height times the integral of sigma1 d(axial_strain), trapezoidal),
    ``cv_axial_stress`` (std/mean over the
    integration points of the axial stress) and ``cv_shear_increment`` (std/mean over the
    points of the increment, since the previous frame, of the in-plane maximum shear strain
    sqrt((de11 - de22)^2 + dg12^2); NaN in the first row): where the deformation
    concentrates (dead zones under rough platens, a sheared centre), this grows."""
    if not isinstance(dat, dict):
        dat = read_dat(dat)
    t = np.concatenate([[0.0], dat["time"]])
    tr = 0.1*duration                                         # the deck's speed ramp
    ea = axial_strain*np.where(t < tr, t**2/(2*tr), t - 0.5*tr)/(duration - 0.5*tr)
    s1 = np.concatenate([[p0], -dat["rf_total"][:, 1]/width])
    ke = np.concatenate([[0.0], dat["elke"].sum(axis=1)]) if "elke" in dat else None
    stress = dat["stress"]
    strain = np.concatenate([np.zeros((1,) + dat["strain"].shape[1:]), dat["strain"]])
    strain[..., 3:] *= 2.0                                    # tensor -> engineering shear
    de = np.diff(strain, axis=0)
    g = np.sqrt((de[..., 0] - de[..., 1])**2 + de[..., 3]**2)
    cvg = np.concatenate([[np.nan], g.std(axis=1)/g.mean(axis=1)])
    sax = -stress[..., 1]
    cvs = np.concatenate([[0.0], sax.std(axis=1)/sax.mean(axis=1)])
    work = np.concatenate([[0.0], np.cumsum(0.5*(s1[1:] + s1[:-1])*np.diff(ea))])
    work *= width*height
    out = {"time": t, "axial_strain": ea, "sigma1": s1, "work": work,
           "cv_axial_stress": cvs, "cv_shear_increment": cvg}
    if ke is not None:
        out["kinetic_energy"] = ke
    return out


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


# -------------------------------------------------------------------- reader --
_BLOCK_RE = re.compile(r"^\s*(stresses|strains|internal state variables|total force|"
                       r"kinetic energy)\s*\("
                       r"[^)]*\)\s*for set\s+(\S+)\s+and time\s+(\S+)", re.I)


def read_dat(path: str | os.PathLike) -> dict:
    """Parse the ``*EL PRINT`` (S, E, SDV) and ``*NODE PRINT, TOTALS=ONLY`` (RF) blocks of a ccx .dat.

    Returns a dict: ``time`` [ninc]; ``stress``, ``strain`` [ninc, npoint, 6] (ccx's order
    11, 22, 33, 12, 13, 23, tension positive, strain shear as ccx prints it: tensor
    components); ``sdv`` [ninc, npoint, nstatv] if printed; ``points`` [npoint, 2] (element,
    integration point); ``rf_total`` [ninc, 3] if printed. Only the last step's blocks of
    one element set are expected (the decks of this module)."""
    blocks: dict[str, dict[float, list]] = {}
    cur = None
    with open(path) as fh:
        for line in fh:
            m = _BLOCK_RE.match(line)
            if m:
                cur = blocks.setdefault(m.group(1).lower(), {}).setdefault(float(m.group(3)), [])
                continue
            tok = line.split()
            if not tok or cur is None:
                continue
            if len(tok) >= 2 and tok[0].isdigit() and tok[1].isdigit():
                cur.append([int(tok[0]), int(tok[1])] + [float(x) for x in tok[2:]])
            else:
                try:
                    vals = [float(x) for x in tok]
                except ValueError:
                    cur = None
                    continue
                if cur and isinstance(cur[-1][0], int):
                    cur[-1].extend(vals)              # continuation of a point's SDV line
                else:
                    cur.append(vals)                  # e.g. a 'total force' line
    out: dict = {}
    times = sorted(blocks.get("stresses", {}))
    out["time"] = np.array(times)
    if "stresses" in blocks:
        st = [blocks["stresses"][t] for t in times]
        out["points"] = np.array([r[:2] for r in st[0]], dtype=int)
        out["stress"] = np.array([[r[2:8] for r in inc] for inc in st])
    if "strains" in blocks:
        out["strain"] = np.array([[r[2:8] for r in blocks["strains"][t]] for t in times])
    if "internal state variables" in blocks:
        out["sdv"] = np.array([[r[2:] for r in blocks["internal state variables"][t]]
                               for t in times])
    if "kinetic energy" in blocks:
        out["elke"] = np.array([[r[1] for r in blocks["kinetic energy"][t]] for t in times])
    if "total force" in blocks:
        out["rf_total"] = np.array([blocks["total force"][t][0] for t in times])
    return out


def dat_result(dat: dict | str | os.PathLike, points=None, p0: float | None = None,
               material=None):
    """The drained biaxial result of a ccx run as the Python driver's :class:`~hmicro.Result`,
    so that the two plot on one figure: ``time``, ``axial_strain``, ``lateral_strain``,
    ``volumetric_strain``, ``sigma1`` (axial), ``sigma2`` (lateral), ``p``, ``q``,
    ``void_ratio`` (if SDV printed), ... in soil convention (compression positive), and the raw
    Voigt ``stress`` and ``strain`` in the driver's layout (NTENS = 4, tension positive,
    engineering shear, axial first). The decks load along x2, so ccx's 22 is the driver's 11.
    Values are the mean over the integration points ``points`` (indices into dat['points'],
    default all), with the initial state (time 0: stress -p0, zero strain) prepended when
    ``p0`` is given."""
    from ..results import Result

    if not isinstance(dat, dict):
        dat = read_dat(dat)
    sel = slice(None) if points is None else np.asarray(points)
    stress6 = dat["stress"][:, sel].mean(axis=1)
    strain6 = dat["strain"][:, sel].mean(axis=1).copy()
    strain6[:, 3:] *= 2.0                                     # tensor -> engineering shear
    time = dat["time"]
    hdr = np.full((len(time), 3), np.nan)
    if "sdv" in dat:
        hdr = dat["sdv"][:, sel, 3:6].mean(axis=1)           # VOID_RATIO, FRAC_SLIDE, FRAC_OPEN
    if p0 is not None:
        stress6 = np.vstack([np.array([-p0, -p0, -p0, 0, 0, 0], dtype=float), stress6])
        strain6 = np.vstack([np.zeros(6), strain6])
        time = np.concatenate([[0.0], time])
        hdr = np.vstack([np.full(3, np.nan), hdr])
    order = [1, 0, 2, 3]                                       # ccx (x2 axial) -> driver
    stress, strain = stress6[:, order], strain6[:, order]
    n = len(time)
    meta = {"source": "calculix", "description": "ccx .dat output, mean over points",
            "ntens": 4, "p0": p0}
    if material is not None:
        res = Result.from_records(material, stress, strain, np.full((n, 4, 4), np.nan), hdr,
                                  np.zeros(n, dtype=int), np.zeros(n, dtype=int),
                                  np.zeros(n, dtype=int), {}, meta)
    else:
        s, e = -stress, -strain
        res = Result({"axial_strain": e[:, 0], "lateral_strain": e[:, 1],
                      "shear_strain": e[:, 3], "volumetric_strain": e[:, 0] + e[:, 1],
                      "sigma1": s[:, 0], "sigma2": s[:, 1], "sigma3": s[:, 2],
                      "sigma12": s[:, 3], "p": 0.5*(s[:, 0] + s[:, 1]), "q": s[:, 0] - s[:, 1],
                      "void_ratio": hdr[:, 0], "fraction_sliding": hdr[:, 1],
                      "fraction_open": hdr[:, 2], "stress": stress, "strain": strain}, meta)
    res.data["time"] = np.asarray(time)
    res.units["time"] = "s"
    res.descriptions["time"] = "ccx step time"
    return res
