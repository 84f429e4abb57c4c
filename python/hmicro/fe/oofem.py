"""OOFEM (the ``oofem`` Python wheel) with the hmicro UMAT loaded from our shared library.

OOFEM's material ``AbaqusUserMaterial`` dlopens the file given by its ``umat`` keyword and
calls the symbol ``umat_`` (``hmicro.library_path()`` exports it). Facts of the wheel
oofem 2.6.0.dev1 (``pip install --pre oofem``) that the deck and the reader respect
(docs/hosts/oofem.md):

* NTENS = 6 always (plane-strain elements included, out-of-plane strain increment zero);
  component order converted to Abaqus's 11, 22, 33, 12, 13, 23, engineering shear.
* ``initialstress`` (6 values, OOFEM's order 11, 22, 33, 23, 13, 12) is added to the stress
  OOFEM stores before each call and subtracted after: the internal forces see only the
  change of stress, so an initial stress needs no equilibrating load (a free face keeps it).
* PNEWDT is passed as 1 and ignored: a kernel failure (our message on standard output) does
  not stop OOFEM, which goes on with the stress unchanged; :func:`run` raises on it.
* NPT = 0 (the message names point 0), CMNAME is the ``name`` keyword NUL-padded.

:func:`run` solves in a separate Python process (``python -m hmicro.fe.oofem JOB.in OUT.npz``),
step by step through the oofem module, and returns the integration-point stresses, strains
and state variables of every step at full precision.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from ..kernel.layouts import header_index
from ..materials import MODEL_HMICRO

__all__ = ["OofemError", "available", "single_element_deck", "run", "result"]

#: OOFEM's Voigt order (11, 22, 33, 23, 13, 12) <-> Abaqus's (11, 22, 33, 12, 13, 23): one swap
_SWAP = [0, 1, 2, 5, 4, 3]
ERROR_MARK = "hmicro UMAT error"


class OofemError(RuntimeError):
    """OOFEM could not run the deck, or the kernel reported an error during the run."""


def available() -> str | None:
    """None if the ``oofem`` module can be imported, else the reason (to skip on)."""
    try:
        import oofem  # noqa: F401
    except ImportError as exc:
        return (f"the oofem module is not installed ({exc}); it is a pre-release: "
                f"pip install --pre oofem")
    return None


def _oofem_vector(abaqus6) -> list[float]:
    return [float(abaqus6[i]) for i in _SWAP]


def single_element_deck(material, p0: float, axial_strain: float = 0.04, nincs: int = 40,
                        library: str | os.PathLike | None = None, nstatv: int | None = None,
                        size: float = 1.0, output: str = "job.out") -> str:
    """The drained biaxial test on one 4-node plane-strain quadrilateral (quad1planestrain,
    2 x 2 Gauss points) of side ``size``: isotropic initial stress -p0 (``initialstress``,
    which OOFEM keeps out of the internal forces, so the free right face holds the lateral
    stress at -p0 without a load), bottom face on rollers, left face on rollers, top face
    shortened by displacement control to ``axial_strain`` in ``nincs`` equal steps
    (NonLinearStatic, Newton with the UMAT's tangent). Direction 2 is axial, 1 lateral, as in
    the CalculiX decks. ``library``: the shared library with ``umat_`` (default ours);
    ``nstatv`` overrides ``numstate`` (to see the kernel's message)."""
    import hmicro
    lib = Path(library or hmicro.library_path()).resolve()
    if " " in str(lib):
        raise ValueError(f"{lib}: OOFEM's input reader does not accept blanks in the path")
    props = list(np.asarray(material.props, dtype=float))
    ns = material.nstatv if nstatv is None else int(nstatv)
    s0 = _oofem_vector([-p0, -p0, -p0, 0.0, 0.0, 0.0])
    h = float(size)
    du = -axial_strain*h/nincs
    # step k (1..nincs) is solved at time k-1 (NonLinearStatic starts at t = 0), so the load
    # function is f(t) = t + 1 and the prescribed value is the per-step shortening
    return f"""{output}
hmicro single element drained biaxial, p0 = {p0:g} (hmicro.fe.oofem.single_element_deck)
NonLinearStatic nsteps {nincs} deltaT 1.0 rtolv 1e-8 MaxIter 100 stiffMode 1 controlmode 1 nmodules 0
domain 2dPlaneStress
OutputManager
ndofman 4 nelem 1 ncrosssect 1 nmat 1 nbc 4 nic 0 nltf 1 nset 5
node 1 coords 3 0.0 0.0 0.0
node 2 coords 3 {h:.12g} 0.0 0.0
node 3 coords 3 {h:.12g} {h:.12g} 0.0
node 4 coords 3 0.0 {h:.12g} 0.0
quad1planestrain 1 nodes 4 1 2 3 4
SimpleCS 1 thick 1.0 material 1 set 1
AbaqusUserMaterial 1 d 1.0 umat "{lib}" name "HMICRO" numstate {ns} properties {len(props)} {" ".join(f"{x:.12g}" for x in props)} initialstress 6 {" ".join(f"{x:.12g}" for x in s0)}
BoundaryCondition 1 loadTimeFunction 1 dofs 2 1 2 values 2 0.0 0.0 set 2
BoundaryCondition 2 loadTimeFunction 1 dofs 1 2 values 1 0.0 set 3
BoundaryCondition 3 loadTimeFunction 1 dofs 1 1 values 1 0.0 set 4
BoundaryCondition 4 loadTimeFunction 1 dofs 1 2 values 1 {du:.12g} set 5
PiecewiseLinFunction 1 t 2 0.0 {nincs - 1}.0 f(t) 2 1.0 {nincs}.0
Set 1 elements 1 1
Set 2 nodes 1 1
Set 3 nodes 1 2
Set 4 nodes 1 4
Set 5 nodes 2 3 4
"""


def run(deck: str | os.PathLike, workdir: str | os.PathLike | None = None,
        timeout: float | None = None, check: bool = True):
    """Solve ``deck`` (a path to JOB.in or the text of one) with the oofem module in a child
    Python process; returns (CompletedProcess, data). ``data``: ``time`` [nstep] (OOFEM's
    target time of each step); ``stress``, ``strain`` [nstep, npoint, 6] in Abaqus's order
    11, 22, 33, 12, 13, 23, tension positive, total stress (initial stress included),
    engineering shear strain; ``statev`` [nstep, npoint, numstate]; ``points`` [npoint, 2]
    (element, Gauss point). With ``check``, a failed run or a kernel message in the output
    raises :class:`OofemError` (OOFEM itself ignores the kernel's PNEWDT)."""
    reason = available()
    if reason:
        raise OofemError(reason)
    if isinstance(deck, str) and "\n" in deck:
        wd = Path(workdir or tempfile.mkdtemp(prefix="hmicro-oofem-"))
        wd.mkdir(parents=True, exist_ok=True)
        job = wd / "job.in"
        job.write_text(deck)
    else:
        job = Path(deck).resolve()
        wd = Path(workdir) if workdir else job.parent
        wd.mkdir(parents=True, exist_ok=True)
    out = wd / (job.stem + ".npz")
    out.unlink(missing_ok=True)
    res = subprocess.run([sys.executable, "-m", "hmicro.fe.oofem", str(job), str(out)],
                         cwd=wd, capture_output=True, timeout=timeout)
    # the kernel's message carries CMNAME, which OOFEM pads with NULs
    res = subprocess.CompletedProcess(res.args, res.returncode,
                                      res.stdout.decode(errors="replace").replace("\0", ""),
                                      res.stderr.decode(errors="replace").replace("\0", ""))
    text = res.stdout + res.stderr
    if check:
        if ERROR_MARK in text:
            line = next(ln for ln in text.splitlines() if ERROR_MARK in ln)
            raise OofemError(f"the kernel failed inside OOFEM (which goes on regardless): {line}")
        if res.returncode != 0 or not out.is_file():
            tail = "\n".join(text.strip().splitlines()[-20:])
            raise OofemError(f"OOFEM failed (exit code {res.returncode}):\n{tail}")
    data = dict(np.load(out)) if out.is_file() else {}
    return res, data


def result(data: dict, p0: float | None = None) -> dict:
    """The drained biaxial result in the Python driver's names (soil convention, compression
    positive, axial = direction 2, lateral = 1), mean over the integration points, with the
    initial state prepended when ``p0`` is given: axial_strain, lateral_strain,
    volumetric_strain, sigma1, sigma2, p, q, void_ratio, stress, strain (tension positive)."""
    stress = data["stress"].mean(axis=1)
    strain = data["strain"].mean(axis=1)
    e = data["statev"][:, :, header_index(MODEL_HMICRO, "VOID_RATIO")].mean(axis=1)
    if p0 is not None:
        stress = np.vstack([[-p0, -p0, -p0, 0, 0, 0], stress])
        strain = np.vstack([np.zeros(6), strain])
        e = np.concatenate([[np.nan], e])
    s1, s2 = -stress[:, 1], -stress[:, 0]
    e1, e2 = -strain[:, 1], -strain[:, 0]
    return {"axial_strain": e1, "lateral_strain": e2, "volumetric_strain": e1 + e2,
            "sigma1": s1, "sigma2": s2, "p": 0.5*(s1 + s2), "q": s1 - s2, "void_ratio": e,
            "stress": stress, "strain": strain}


def _solve(job: str, out: str) -> None:
    """Child process: solve every step of ``job`` and save the integration-point values."""
    import oofem
    dr = oofem.OOFEMTXTDataReader(job)
    pb = oofem.InstanciateProblem(dr, oofem.problemMode.processor, False, None, False)
    pb.init()
    dom = pb.giveDomain(1)
    IST = oofem.InternalStateType
    times, stress, strain, statev, points = [], [], [], [], None
    pb.initMetaStepAttributes(pb.giveMetaStep(1))
    # what EngngModel::solveYourself does for one metastep, with a read-out after each step
    for _ in range(pb.giveNumberOfSteps()):
        pb.preInitializeNextStep()
        pb.giveNextStep()
        ts = pb.giveCurrentStep()
        pb.initializeYourself(ts)
        pb.solveYourselfAt(ts)
        pb.updateYourself(ts)
        pb.terminate(ts)
        rows_s, rows_e, rows_v, pts = [], [], [], []
        for ie in range(1, dom.giveNumberOfElements() + 1):
            el = dom.giveElement(ie)
            ir = el.giveDefaultIntegrationRulePtr()
            for g in range(ir.giveNumberOfIntegrationPoints()):
                gp = ir.getIntegrationPoint(g)
                vals = []
                for t in (IST.IST_StressTensor, IST.IST_StrainTensor, IST.IST_AbaqusStateVector):
                    a = oofem.FloatArray()
                    el.giveIPValue(a, gp, t, ts)
                    vals.append(list(a))
                rows_s.append([vals[0][i] for i in _SWAP])
                rows_e.append([vals[1][i] for i in _SWAP])
                rows_v.append(vals[2])
                pts.append((el.giveNumber(), g + 1))
        times.append(ts.giveTargetTime())
        stress.append(rows_s)
        strain.append(rows_e)
        statev.append(rows_v)
        points = pts
    pb.terminateAnalysis()
    np.savez(out, time=np.array(times), stress=np.array(stress), strain=np.array(strain),
             statev=np.array(statev), points=np.array(points, dtype=int))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: python -m hmicro.fe.oofem JOB.in OUT.npz", file=sys.stderr)
        sys.exit(2)
    _solve(sys.argv[1], sys.argv[2])
