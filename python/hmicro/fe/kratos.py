"""Kratos Multiphysics GeoMechanicsApplication with the hmicro kernel, through its UMAT laws
(``SmallStrainUMAT2DPlaneStrainLaw``, ``SmallStrainUMAT3DLaw``) or its PLAXIS-format UDSM laws
(``SmallStrainUDSM2DPlaneStrainLaw``, ``SmallStrainUDSM3DLaw``).

Facts of KratosGeoMechanicsApplication 10.4.4 (pip) that this module respects
(docs/hosts/kratos.md):

* ``UDSM_NAME`` is the library for both law families; dlopen does not search the working
  folder, so the path written is absolute. ``IS_FORTRAN_UDSM: true`` (symbols ``umat_``,
  ``user_mod``; DDSDDE and D read in column order).
* The UMAT laws pass NTENS = 6 with the shear in Kratos' order xy, yz, xz: the UMAT route uses
  ``libhmicro_kratos`` (:func:`umat_library`), whose ``umat_`` swaps the last two components
  around the same kernel. The UDSM route uses ``libhmicro_umat`` (:func:`udsm_library`), whose
  ``User_Mod`` converts the PLAXIS order xx, yy, zz, xy, yz, zx (the same as Kratos').
* ``UMAT_PARAMETERS`` is PROPS; ``STATE_VARIABLES`` (zeros, NSTATV long) the initial STATEV
  of the UMAT laws; ``UDSM_NUMBER`` = PROPS(1) (1: H-model, 2: microdirectional) for the UDSM.
* The UMAT's first call has STATEV zero and builds the state from the stress the element
  holds: zero (then P0 of PROPS, isotropic) or the stress of a previous stage (the K0 stage of
  :func:`footing`, solved with Kratos' own linear elastic law and its K0 procedure).
* Drained analyses: the ``U_Pw`` solver, quasi-static, WATER_PRESSURE fixed at 0 everywhere,
  ``GEO_DRAINAGE_TYPE: "CONSTANT_PW_FIELD"`` (10.4.4 translates the older
  ``IGNORE_UNDRAINED: true`` to it, and refuses both in one property set, which staged runs
  produce).

:func:`run` solves the stages in a separate Python process (``python -m hmicro.fe.kratos
CASE_DIR``), records every converged step (nodal displacements and reactions, stresses and
the state header at every integration point) and returns them as a :class:`KratosResult`.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["KratosError", "available", "umat_library", "udsm_library", "material_entry",
           "Mesh", "rectangle", "stage", "write_case", "run", "KratosResult",
           "single_element", "single_element_3d", "biaxial", "footing", "footing_curve",
           "run_footing", "plot_footing", "peak_friction_angle", "mobilised_friction",
           "bearing_capacity",
           "ERROR_MARKS"]

ERROR_MARKS = ("hmicro UMAT error", "hmicro UDSM error")
_INTERFACES = ("umat", "udsm")


class KratosError(RuntimeError):
    """Kratos could not run the case, or the kernel reported an error during the run."""


def available() -> str | None:
    """None if KratosMultiphysics with the GeoMechanicsApplication is installed, else the
    reason (the distributions are looked up, not imported: Kratos prints banners on import)."""
    from importlib import metadata
    try:
        for dist in ("KratosMultiphysics", "KratosGeoMechanicsApplication",
                     "KratosStructuralMechanicsApplication", "KratosLinearSolversApplication"):
            metadata.version(dist)
    except metadata.PackageNotFoundError as exc:
        return (f"Kratos is not installed ({exc}): pip install KratosMultiphysics "
                f"KratosGeoMechanicsApplication KratosStructuralMechanicsApplication "
                f"KratosLinearSolversApplication")
    return None


def _lib(name: str) -> str:
    import hmicro
    here = Path(hmicro.library_path()).parent
    ext = Path(hmicro.library_path()).suffix
    p = here / f"{name}{ext}"
    if not p.is_file():
        raise FileNotFoundError(f"{p} not found (rebuild hmicro)")
    return str(p.resolve())


def umat_library() -> str:
    """Absolute path of ``libhmicro_kratos``: the UMAT with Kratos' shear order."""
    return _lib("libhmicro_kratos")


def udsm_library() -> str:
    """Absolute path of ``libhmicro_umat``: the UDSM (``User_Mod``) and the standard UMAT."""
    import hmicro
    return str(Path(hmicro.library_path()).resolve())


# ----------------------------------------------------------------------------- materials --
def material_entry(material, interface: str = "umat", model_part: str = "PorousDomain.Soil",
                   properties_id: int = 1, density: float = 0.0, k0: float | None = None,
                   library: str | None = None) -> dict:
    """One entry of ``MaterialParameters.json`` for ``material`` (HModel or MicroDirectional).

    Parameters
    ----------
    interface : {"umat", "udsm"}
        Kratos' UMAT law (``libhmicro_kratos``) or its PLAXIS-format UDSM law
        (``libhmicro_umat``).
    density : float
        Dry density of the soil (kg/m3), for gravity (DENSITY_SOLID with POROSITY 0: the
        drained unit weight is density * g).
    k0 : float, optional
        K0_NC for Kratos' K0 procedure (only read by a stage that applies it).
    library : str, optional
        The shared library (default: :func:`umat_library` or :func:`udsm_library`).
    """
    if interface not in _INTERFACES:
        raise ValueError(f"interface must be one of {_INTERFACES}, not {interface!r}")
    dim2 = material.two_dimensional
    props = [float(x) for x in material.props]
    var = {
        "GEO_DRAINAGE_TYPE": "CONSTANT_PW_FIELD",
        "BIOT_COEFFICIENT": 1.0,
        "DENSITY_SOLID": float(density),
        "DENSITY_WATER": 1000.0,
        "POROSITY": 0.0,
        "BULK_MODULUS_SOLID": 1.0e12,
        "BULK_MODULUS_FLUID": 2.0e9,
        "PERMEABILITY_XX": 1.0e-12,
        "PERMEABILITY_YY": 1.0e-12,
        "PERMEABILITY_XY": 0.0,
        "DYNAMIC_VISCOSITY": 1.0e-3,
        "RETENTION_LAW": "SaturatedLaw",
        "SATURATED_SATURATION": 1.0,
        "RESIDUAL_SATURATION": 0.0,
        "UMAT_PARAMETERS": props,
        "IS_FORTRAN_UDSM": True,
    }
    if not dim2:
        var.update(PERMEABILITY_ZZ=1.0e-12, PERMEABILITY_YZ=0.0, PERMEABILITY_ZX=0.0)
    else:
        var["THICKNESS"] = 1.0
    if interface == "umat":
        law = "SmallStrainUMAT2DPlaneStrainLaw" if dim2 else "SmallStrainUMAT3DLaw"
        var["UDSM_NAME"] = library or umat_library()
        var["STATE_VARIABLES"] = [0.0]*material.nstatv
    else:
        law = "SmallStrainUDSM2DPlaneStrainLaw" if dim2 else "SmallStrainUDSM3DLaw"
        var["UDSM_NAME"] = library or udsm_library()
        var["UDSM_NUMBER"] = int(material.model)
    if k0 is not None:
        var["K0_MAIN_DIRECTION"] = 1
        var["K0_NC"] = float(k0)
    return {"model_part_name": model_part, "properties_id": properties_id,
            "Material": {"constitutive_law": {"name": law}, "Variables": var}, "Tables": {}}


def elastic_entry(young: float, poisson: float, model_part: str, properties_id: int,
                  density: float = 0.0, k0: float | None = None, two_d: bool = True) -> dict:
    """A Kratos linear elastic soil (GeoLinearElasticPlaneStrain2DLaw), e.g. for a K0 stage
    or a footing plate."""
    var = {
        "GEO_DRAINAGE_TYPE": "CONSTANT_PW_FIELD", "BIOT_COEFFICIENT": 1.0,
        "DENSITY_SOLID": float(density),
        "DENSITY_WATER": 1000.0, "POROSITY": 0.0, "BULK_MODULUS_SOLID": 1.0e12,
        "BULK_MODULUS_FLUID": 2.0e9, "PERMEABILITY_XX": 1.0e-12, "PERMEABILITY_YY": 1.0e-12,
        "PERMEABILITY_XY": 0.0, "DYNAMIC_VISCOSITY": 1.0e-3, "RETENTION_LAW": "SaturatedLaw",
        "SATURATED_SATURATION": 1.0, "RESIDUAL_SATURATION": 0.0,
        "YOUNG_MODULUS": float(young), "POISSON_RATIO": float(poisson), "THICKNESS": 1.0,
    }
    if k0 is not None:
        var["K0_MAIN_DIRECTION"] = 1
        var["K0_NC"] = float(k0)
    law = "GeoLinearElasticPlaneStrain2DLaw" if two_d else "GeoIncrementalLinearElastic3DLaw"
    return {"model_part_name": model_part, "properties_id": properties_id,
            "Material": {"constitutive_law": {"name": law}, "Variables": var}, "Tables": {}}


# ---------------------------------------------------------------------------------- mesh --
@dataclass
class Mesh:
    """Nodes, elements (one Kratos element name per mesh) and named node and element sets.

    ``nodes`` is (n, 3); ``elements`` is (m, k) of 1-based node ids in Kratos' order;
    ``properties`` (m,) the property id of each element; ``node_sets`` / ``element_sets``
    map a sub-model-part name to 1-based ids.
    """

    nodes: np.ndarray
    elements: np.ndarray
    element_name: str
    properties: np.ndarray
    node_sets: dict[str, np.ndarray] = field(default_factory=dict)
    element_sets: dict[str, np.ndarray] = field(default_factory=dict)
    conditions: dict[str, np.ndarray] = field(default_factory=dict)
    condition_names: dict[str, str] = field(default_factory=dict)
    condition_name: str = "UPwFaceLoadCondition2D2N"

    def mdpa(self, tables: dict[int, tuple[str, np.ndarray]] | None = None,
             set_tables: dict[str, list[int]] | None = None) -> str:
        """The mesh as a Kratos .mdpa text; ``tables`` {id: (variable, [[t, v], ...])}."""
        out = []
        for pid in sorted(set(int(p) for p in self.properties)):
            out += [f"Begin Properties {pid}", "End Properties"]
        for tid, (var, rows) in (tables or {}).items():
            out.append(f"Begin Table {tid} TIME {var}")
            out += [f"  {t:.17g} {v:.17g}" for t, v in rows]
            out.append("End Table")
        out.append("Begin Nodes")
        out += [f"  {i + 1} {x:.17g} {y:.17g} {z:.17g}" for i, (x, y, z) in enumerate(self.nodes)]
        out.append("End Nodes")
        out.append(f"Begin Elements {self.element_name}")
        out += [f"  {i + 1} {int(p)} " + " ".join(str(int(n)) for n in e)
                for i, (e, p) in enumerate(zip(self.elements, self.properties))]
        out.append("End Elements")
        cond_ids, k = {}, 0
        for name, segs in self.conditions.items():
            out.append(f"Begin Conditions {self.condition_names.get(name, self.condition_name)}")
            cond_ids[name] = []
            for seg in segs:
                k += 1
                cond_ids[name].append(k)
                out.append(f"  {k} {int(self.properties[0])} " +
                           " ".join(str(int(n)) for n in seg))
            out.append("End Conditions")
        names = sorted(set(self.node_sets) | set(self.element_sets))
        for name in names:
            out.append(f"Begin SubModelPart {name}")
            out.append("  Begin SubModelPartTables")
            out += [f"    {t}" for t in (set_tables or {}).get(name, [])]
            out.append("  End SubModelPartTables")
            nodes = self.node_sets.get(name)
            els = self.element_sets.get(name)
            if nodes is None and els is not None:
                nodes = np.unique(self.elements[np.asarray(els) - 1])
            out.append("  Begin SubModelPartNodes")
            out += [f"    {int(n)}" for n in (nodes if nodes is not None else [])]
            out.append("  End SubModelPartNodes")
            out.append("  Begin SubModelPartElements")
            out += [f"    {int(e)}" for e in (els if els is not None else [])]
            out.append("  End SubModelPartElements")
            if name in cond_ids:
                out.append("  Begin SubModelPartConditions")
                out += [f"    {c}" for c in cond_ids[name]]
                out.append("  End SubModelPartConditions")
            out.append("End SubModelPart")
        return "\n".join(out) + "\n"


def rectangle(width: float, height: float, nx: int, ny: int, x0: float = 0.0,
              y0: float = 0.0, xs: Sequence[float] | None = None,
              ys: Sequence[float] | None = None) -> Mesh:
    """A structured mesh of 4-node plane-strain U-Pw quadrilaterals
    (``UPwSmallStrainElement2D4N``) over [x0, x0+width] x [y0, y0+height], or over the grid
    lines ``xs`` x ``ys`` when given. Node sets: ``left``, ``right``, ``bottom``, ``top``,
    ``all_nodes``; element set ``Soil``."""
    xs = np.asarray(xs, float) if xs is not None else x0 + np.linspace(0.0, width, nx + 1)
    ys = np.asarray(ys, float) if ys is not None else y0 + np.linspace(0.0, height, ny + 1)
    nx, ny = len(xs) - 1, len(ys) - 1
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    nodes = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])

    def nid(i, j):
        return j*(nx + 1) + i + 1

    els = np.array([[nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)]
                    for j in range(ny) for i in range(nx)])
    ids = np.arange(1, len(nodes) + 1)
    tol = 1e-9*max(xs[-1] - xs[0], ys[-1] - ys[0])
    sets = {
        "left": ids[np.abs(nodes[:, 0] - xs[0]) < tol],
        "right": ids[np.abs(nodes[:, 0] - xs[-1]) < tol],
        "bottom": ids[np.abs(nodes[:, 1] - ys[0]) < tol],
        "top": ids[np.abs(nodes[:, 1] - ys[-1]) < tol],
        "all_nodes": ids,
    }
    return Mesh(nodes, els, "UPwSmallStrainElement2D4N", np.ones(len(els), int), sets,
                {"Soil": np.arange(1, len(els) + 1)})


# --------------------------------------------------------------------------------- stages --
def _constraint(part: str, values, active, tables=(0, 0, 0), fixed=None,
                variable: str = "DISPLACEMENT") -> dict:
    return {"python_module": "apply_vector_constraint_table_process",
            "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
            "process_name": "ApplyVectorConstraintTableProcess",
            "Parameters": {"model_part_name": f"PorousDomain.{part}", "variable_name": variable,
                           "active": list(active),
                           "is_fixed": list(fixed if fixed is not None else active),
                           "value": [float(v) for v in values], "table": list(tables)}}


def _water_fixed(part: str) -> dict:
    return {"python_module": "apply_scalar_constraint_table_process",
            "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
            "process_name": "ApplyScalarConstraintTableProcess",
            "Parameters": {"model_part_name": f"PorousDomain.{part}",
                           "variable_name": "WATER_PRESSURE", "is_fixed": True,
                           "fluid_pressure_type": "Uniform", "value": 0.0, "table": 0}}


def _gravity(part: str, g: float = 9.81) -> dict:
    return {"python_module": "apply_vector_constraint_table_process",
            "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
            "process_name": "ApplyVectorConstraintTableProcess",
            "Parameters": {"model_part_name": f"PorousDomain.{part}",
                           "variable_name": "VOLUME_ACCELERATION",
                           "active": [False, True, False], "value": [0.0, -g, 0.0],
                           "table": [0, 0, 0]}}


def _line_load(part: str, qy: float, table: int = 0) -> dict:
    return {"python_module": "apply_vector_constraint_table_process",
            "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
            "process_name": "ApplyVectorConstraintTableProcess",
            "Parameters": {"model_part_name": f"PorousDomain.{part}", "variable_name": "LINE_LOAD",
                           "active": [False, True, False], "value": [0.0, float(qy), 0.0],
                           "table": [0, table, 0]}}


def stage(name: str, mdpa: str, materials: str, start: float, end: float, dt: float,
          constraints: list[dict], loads: list[dict], domain: list[str],
          processes: list[str], auxiliary: list[dict] | None = None, first: bool = True,
          max_iterations: int = 15, min_iterations: int = 6, number_cycles: int = 8,
          tolerance: float = 1e-6, reset_displacements: bool = False, dim: int = 2,
          strategy: str = "newton_raphson", max_dt_factor: float = 1.0) -> dict:
    """ProjectParameters of one GeoMechanics stage (U_Pw, quasi-static, Newton-Raphson with
    Kratos' automatic step cut on non-convergence, residual criterion)."""
    return {
        "problem_data": {"problem_name": name, "start_time": float(start), "end_time": float(end),
                         "echo_level": 0, "parallel_type": "OpenMP", "number_of_threads": 1},
        "solver_settings": {
            "solver_type": "U_Pw", "model_part_name": "PorousDomain", "domain_size": dim,
            "model_import_settings": ({"input_type": "mdpa", "input_filename": mdpa} if first
                                      else {"input_type": "use_input_model_part"}),
            "material_import_settings": {"materials_filename": materials},
            "time_stepping": {"time_step": float(dt), "max_delta_time_factor": max_dt_factor},
            "buffer_size": 2, "echo_level": 0, "clear_storage": False,
            "compute_reactions": True, "move_mesh_flag": False,
            "reform_dofs_at_each_step": False,
            "block_builder": True, "solution_type": "quasi_static", "scheme_type": "Newmark",
            "reset_displacements": reset_displacements, "strategy_type": strategy,
            "convergence_criterion": "residual_criterion",
            "residual_relative_tolerance": tolerance, "residual_absolute_tolerance": 1e-9,
            "displacement_relative_tolerance": 1e-6, "displacement_absolute_tolerance": 1e-12,
            "water_pressure_relative_tolerance": 1e-4, "water_pressure_absolute_tolerance": 1e-9,
            "min_iterations": min_iterations, "max_iterations": max_iterations,
            "number_cycles": number_cycles, "reduction_factor": 0.5, "increase_factor": 1.0,
            "calculate_reactions": True, "rotation_dofs": False,
            "linear_solver_settings": {"solver_type": "LinearSolversApplication.sparse_lu",
                                       "scaling": False},
            "problem_domain_sub_model_part_list": domain,
            "processes_sub_model_part_list": processes,
            "body_domain_sub_model_part_list": domain,
            "newmark_beta": 0.25, "newmark_gamma": 0.5, "newmark_theta": 0.5,
            "rayleigh_m": 0.0, "rayleigh_k": 0.0,
        },
        "output_processes": {},
        "processes": {"constraints_process_list": constraints, "loads_process_list": loads,
                      "auxiliary_process_list": auxiliary or []},
    }


def write_case(folder: str | os.PathLike, mesh: Mesh, stages: list[dict],
               materials: list[list[dict]], tables=None, set_tables=None,
               record: dict | None = None) -> Path:
    """Write ``mesh.mdpa``, ``MaterialParameters_stageN.json``, ``ProjectParameters_stageN.json``
    and ``case.json`` (what :func:`run` records) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "mesh.mdpa").write_text(mesh.mdpa(tables, set_tables))
    names = []
    for k, (st, mats) in enumerate(zip(stages, materials), start=1):
        mname = f"MaterialParameters_stage{k}.json"
        st["solver_settings"]["material_import_settings"]["materials_filename"] = mname
        (folder / mname).write_text(json.dumps({"properties": mats}, indent=2))
        pname = f"ProjectParameters_stage{k}.json"
        (folder / pname).write_text(json.dumps(st, indent=2))
        names.append(pname)
    (folder / "case.json").write_text(json.dumps({"stages": names, "record": record or {}},
                                                 indent=2))
    return folder


# ------------------------------------------------------------------------------------ run --
@dataclass
class KratosResult:
    """What :func:`run` recorded at every converged step of every stage.

    Attributes
    ----------
    stage : ndarray (nsteps,)
        Stage number (1-based) of each step.
    time : ndarray (nsteps,)
        Kratos time at the end of each step.
    displacement, reaction : ndarray (nsteps, nnodes, 3)
        TOTAL_DISPLACEMENT and REACTION of every node.
    stress : ndarray (nsteps, nelements, ngauss, nstress)
        CAUCHY_STRESS_VECTOR (tension positive; Kratos' order xx, yy, zz, xy[, yz, xz]).
    statev : ndarray (nsteps, nelements, ngauss, nhead)
        The first ``nhead`` state variables at every point (UMAT laws; empty otherwise).
    strain : ndarray (nsteps, nelements, ngauss, nstress)
        GREEN_LAGRANGE_STRAIN_VECTOR (the small strain of these elements) at every point
        (Kratos' order, engineering shear).
    iterations : ndarray (nsteps,)
        Newton iterations of each step.
    wall : float
        Wall-clock seconds of the Kratos run (the child process, Kratos' import included).
    stage_seconds : ndarray (nstages,)
        Wall-clock seconds of each stage (set-up and solution, without the import).
    log : str
        Kratos' and the kernel's output.
    """

    stage: np.ndarray
    time: np.ndarray
    displacement: np.ndarray
    reaction: np.ndarray
    stress: np.ndarray
    statev: np.ndarray
    iterations: np.ndarray
    wall: float
    log: str
    nodes: np.ndarray | None = None
    elements: np.ndarray | None = None
    strain: np.ndarray | None = None
    stage_seconds: np.ndarray | None = None


def run(folder: str | os.PathLike, timeout: float = 1800.0, env: dict | None = None,
        check_messages: bool = True) -> KratosResult:
    """Run the case written by :func:`write_case` in a separate Python process.

    Raises
    ------
    KratosError
        Kratos failed (its last lines are in the message) or, with ``check_messages``, the
        kernel printed an error message during the run.
    """
    reason = available()
    if reason:
        raise KratosError(reason)
    folder = Path(folder).resolve()
    e = dict(os.environ)
    e.setdefault("OMP_NUM_THREADS", "1")
    if env:
        e.update(env)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "hmicro.fe.kratos", str(folder)], cwd=folder,
                          capture_output=True, text=True, timeout=timeout, env=e)
    wall = time.perf_counter() - t0
    log = proc.stdout + proc.stderr
    (folder / "kratos.log").write_text(log)
    if proc.returncode != 0 or not (folder / "result.npz").is_file():
        tail = "\n".join(log.strip().splitlines()[-15:])
        raise KratosError(f"Kratos failed in {folder} (exit {proc.returncode}):\n{tail}")
    if check_messages:
        bad = [ln for ln in log.splitlines() if ln.startswith(ERROR_MARKS)]
        if bad:
            raise KratosError(f"the kernel reported {len(bad)} error(s) in {folder}, first: "
                              f"{bad[0]}")
    with np.load(folder / "result.npz") as z:
        return KratosResult(z["stage"], z["time"], z["displacement"], z["reaction"],
                            z["stress"], z["statev"], z["iterations"], wall, log,
                            z["nodes"], z["elements"], z["strain"], z["stage_seconds"])


def _child(folder: str) -> None:
    """Run the stages of ``folder/case.json`` in this process (``python -m hmicro.fe.kratos``)."""
    import KratosMultiphysics as KM
    import KratosMultiphysics.GeoMechanicsApplication as KG  # noqa: F401
    import KratosMultiphysics.LinearSolversApplication  # noqa: F401
    from KratosMultiphysics.GeoMechanicsApplication.geomechanics_analysis import (
        GeoMechanicsAnalysis)

    os.chdir(folder)
    case = json.loads(Path("case.json").read_text())
    nhead = int(case["record"].get("statev_head", 0))
    head_vars = [KM.KratosGlobals.GetVariable(f"STATE_VARIABLE_{i}") for i in range(1, nhead + 1)]
    rec = dict(stage=[], time=[], displacement=[], reaction=[], stress=[], statev=[],
               iterations=[], strain=[])
    KM.Logger.GetDefaultOutput().SetSeverity(KM.Logger.Severity.WARNING)

    class Recorder(GeoMechanicsAnalysis):
        stage_no = 0

        def OutputSolutionStep(self):
            super().OutputSolutionStep()
            mp = self._GetSolver().GetComputingModelPart()
            info = mp.ProcessInfo
            rec["stage"].append(self.stage_no)
            rec["time"].append(info[KM.TIME])
            rec["iterations"].append(info[KM.NL_ITERATION_NUMBER])
            root = self.model["PorousDomain"]
            rec["displacement"].append(np.array(
                [n.GetSolutionStepValue(KG.TOTAL_DISPLACEMENT) for n in root.Nodes]))
            rec["reaction"].append(np.array(
                [n.GetSolutionStepValue(KM.REACTION) for n in root.Nodes]))
            st, sv, ep = [], [], []
            for el in root.Elements:
                ep.append([list(v) for v in el.CalculateOnIntegrationPoints(
                    KM.GREEN_LAGRANGE_STRAIN_VECTOR, info)])
                st.append([list(v) for v in el.CalculateOnIntegrationPoints(
                    KM.CAUCHY_STRESS_VECTOR, info)])
                if nhead:
                    # the header entries one by one (STATE_VARIABLE_i: the UMAT law's
                    # GetValue of a double; its vector STATE_VARIABLES reads back as zeros
                    # through the element)
                    cols = [list(el.CalculateOnIntegrationPoints(v, info)) for v in head_vars]
                    sv.append([list(row) for row in zip(*cols)])
            rec["stress"].append(np.array(st))
            rec["strain"].append(np.array(ep))
            rec["statev"].append(np.array(sv) if nhead else np.zeros((len(st), 0, 0)))

    model = KM.Model()
    seconds = []
    for k, name in enumerate(case["stages"], start=1):
        params = KM.Parameters(Path(name).read_text())
        t0 = time.perf_counter()
        an = Recorder(model, params)
        an.stage_no = k
        an.Run()
        seconds.append(time.perf_counter() - t0)
    root = model["PorousDomain"]
    nodes = np.array([[n.X0, n.Y0, n.Z0] for n in root.Nodes])
    elements = np.array([[n.Id for n in el.GetNodes()] for el in root.Elements])
    np.savez("result.npz", nodes=nodes, elements=elements, stage_seconds=np.array(seconds),
             **{k: np.array(v) for k, v in rec.items()})


# ------------------------------------------------------------------- the four problems --
def _table(rows) -> np.ndarray:
    return np.asarray(rows, dtype=float)


def single_element(material, folder: str | os.PathLike, interface: str = "umat",
                   oedometric: float = -0.004, shear: float = 0.01, steps: int = 20,
                   size: float = 1.0) -> dict:
    """Problem 1: one 4-node element with every displacement prescribed, oedometric
    compression (eps_yy from 0 to ``oedometric``, eps_xx = 0) in ``steps`` steps, then simple
    shear (gamma_xy from 0 to ``shear``) in ``steps`` steps. The first call builds the state
    from P0 (PROPS) since the element starts at zero stress.

    Returns the case description: ``strain`` (2*steps, 4) the total strain after each step
    (xx, yy, zz, gamma_xy), to replay through :class:`hmicro.MaterialPoint`.
    """
    if not material.two_dimensional:
        raise ValueError("single_element is a plane-strain case: use an HModel")
    mesh = rectangle(size, size, 1, 1)
    # every node its own sub-model part, with a table per displacement component
    tables, set_tables, cons = {}, {}, []
    t_end = 2.0
    times = np.linspace(0.0, t_end, 2*steps + 1)
    eyy = np.where(times <= 1.0, oedometric*times, oedometric)
    gxy = np.where(times <= 1.0, 0.0, shear*(times - 1.0))
    for i, (_x, y, _) in enumerate(mesh.nodes, start=1):
        part = f"node{i}"
        mesh.node_sets[part] = np.array([i])
        ux = gxy*y
        uy = eyy*y
        tables[2*i - 1] = ("DISPLACEMENT_X", np.column_stack([times, ux]))
        tables[2*i] = ("DISPLACEMENT_Y", np.column_stack([times, uy]))
        set_tables[part] = [2*i - 1, 2*i]
        cons.append(_constraint(part, [0, 0, 0], [True, True, True], (2*i - 1, 2*i, 0)))
    cons.append(_water_fixed("all_nodes"))
    parts = sorted(mesh.node_sets)
    st = stage("single_element", "mesh", "", 0.0, t_end, t_end/(2*steps), cons, [],
               ["Soil"], parts, max_iterations=10, min_iterations=1, number_cycles=1)
    write_case(folder, mesh, [st], [[material_entry(material, interface, "PorousDomain.Soil")]],
               tables, set_tables, record={"statev_head": len(material.layout.header)})
    strain = np.column_stack([np.zeros_like(eyy), eyy, np.zeros_like(eyy), gxy])[1:]
    return {"strain": strain, "times": times[1:]}


def single_element_3d(material, folder: str | os.PathLike, interface: str = "umat",
                      path: Sequence[tuple[int, Sequence[float]]] = (
                          (10, (0.0, -0.004, 0.0, 0.0, 0.0, 0.0)),
                          (10, (0.0, -0.004, 0.0, 0.0, 0.0, 0.008))),
                      size: float = 1.0) -> dict:
    """Problem 1 in 3D: one 8-node hexahedron (``UPwSmallStrainElement3D8N``), every
    displacement prescribed by a homogeneous strain. ``path`` lists (steps, total strain at the
    end of the leg) with the strain in the UMAT's order 11, 22, 33, 12, 13, 23 (engineering
    shear); the default is an oedometric compression along y, then a 23 (yz) shear, which
    Kratos carries in its 5th slot and the UMAT in its 6th: a wrong order would shear the 13
    plane instead, whose response differs in the anisotropic state the compression left.

    Returns ``strain`` (nsteps, 6), the total strain after each step in the UMAT's order."""
    if material.two_dimensional:
        raise ValueError("single_element_3d needs a 3D material (MicroDirectional)")
    c = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)*size
    mesh = Mesh(c, np.array([[1, 2, 3, 4, 5, 6, 7, 8]]), "UPwSmallStrainElement3D8N",
                np.ones(1, int), {"all_nodes": np.arange(1, 9)}, {"Soil": np.array([1])})
    times, strains = [0.0], [np.zeros(6)]
    t = 0.0
    for steps, target in path:
        start = strains[-1]
        for k in range(1, steps + 1):
            t += 1.0
            times.append(t)
            strains.append(start + (np.asarray(target, float) - start)*k/steps)
    times = np.array(times)
    strains = np.array(strains)
    tables, set_tables, cons = {}, {}, []
    for i, x in enumerate(mesh.nodes, start=1):
        part = f"node{i}"
        mesh.node_sets[part] = np.array([i])
        u = np.zeros((len(times), 3))
        for k, e in enumerate(strains):
            eps = np.array([[e[0], e[3]/2, e[4]/2], [e[3]/2, e[1], e[5]/2],
                            [e[4]/2, e[5]/2, e[2]]])
            u[k] = eps @ x
        ids = []
        for comp, var in enumerate(("DISPLACEMENT_X", "DISPLACEMENT_Y", "DISPLACEMENT_Z")):
            tid = 3*(i - 1) + comp + 1
            tables[tid] = (var, np.column_stack([times, u[:, comp]]))
            ids.append(tid)
        set_tables[part] = ids
        cons.append(_constraint(part, [0, 0, 0], [True, True, True], tuple(ids)))
    cons.append(_water_fixed("all_nodes"))
    parts = sorted(mesh.node_sets)
    st = stage("single_element_3d", "mesh", "", 0.0, times[-1], 1.0, cons, [], ["Soil"],
               parts, max_iterations=10, min_iterations=1, number_cycles=1, dim=3)
    write_case(folder, mesh, [st], [[material_entry(material, interface, "PorousDomain.Soil")]],
               tables, set_tables, record={"statev_head": 0})
    return {"strain": strains[1:], "times": times[1:]}

#: sign of NORMAL_CONTACT_STRESS for a compressive pressure (Kratos: compression positive)
NORMAL_SIGN = 1.0

#: Kratos' 3D Voigt order (xx, yy, zz, xy, yz, xz) -> the UMAT's (11, 22, 33, 12, 13, 23)
KRATOS_TO_UMAT = [0, 1, 2, 3, 5, 4]


def biaxial(material, folder: str | os.PathLike, p0: float, interface: str = "umat",
            axial_strain: float = 0.03, steps: int = 60, nx: int = 2, ny: int = 4,
            width: float = 0.05, height: float = 0.1, axial_stress: float | None = None,
            number_cycles: int = 8) -> dict:
    """Problem 2: a drained biaxial specimen (quarter model on rollers at x = 0 and y = 0):
    initial isotropic stress -p0 from Kratos' ``apply_initial_uniform_stress_field`` (so the
    UMAT's first call builds the state from it), the lateral pressure p0 on the right face
    (LINE_LOAD, balancing the initial stress), and the top pushed down to ``axial_strain``,
    or (``axial_stress`` given) loaded by a LINE_LOAD rising from p0 to ``axial_stress``."""
    mesh = rectangle(width, height, nx, ny)
    cons = [_constraint("left", [0, 0, 0], [True, False, False]),
            _constraint("bottom", [0, 0, 0], [False, True, False]),
            _water_fixed("all_nodes")]
    # the lateral pressure as a normal load on the right edge (NORMAL_CONTACT_STRESS: a
    # variable of its own, so that the corner node does not mix it with a top LINE_LOAD)
    loads = [_normal_load("right_edge", NORMAL_SIGN*p0)]
    if axial_stress is None:
        tables = {1: ("DISPLACEMENT_Y", _table([[0.0, 0.0], [1.0, -axial_strain*height]]))}
        set_tables = {"top": [1]}
        cons.append(_constraint("top", [0, 0, 0], [False, True, False], (0, 1, 0)))
    else:
        tables = {1: ("LINE_LOAD_Y", _table([[0.0, -p0], [1.0, -axial_stress]]))}
        set_tables = {"top_edge": [1]}
        loads.append(_line_load("top_edge", -p0, table=1))
    initial = {"python_module": "apply_initial_uniform_stress_field",
               "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
               "process_name": "ApplyInitialUniformStressField",
               "Parameters": {"model_part_name": "PorousDomain.Soil",
                              "value": [-p0, -p0, -p0, 0.0]}}
    st = stage("biaxial", "mesh", "", 0.0, 1.0, 1.0/steps, cons, loads, ["Soil"],
               ["left", "bottom", "top", "all_nodes", "right_edge", "top_edge"], [initial],
               max_iterations=25, min_iterations=1, number_cycles=number_cycles)
    _add_edge(mesh, "right_edge", "right", condition="UPwNormalFaceLoadCondition2D2N")
    _add_edge(mesh, "top_edge", "top", reverse=True)
    write_case(folder, mesh, [st], [[material_entry(material, interface, "PorousDomain.Soil")]],
               tables, set_tables, record={"statev_head": len(material.layout.header)})
    return {"width": width, "height": height, "p0": p0}


def _normal_load(part: str, sn: float) -> dict:
    """NORMAL_CONTACT_STRESS sn on the conditions of ``part`` (UPwNormalFaceLoadCondition2D2N)."""
    return {"python_module": "apply_scalar_constraint_table_process",
            "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
            "process_name": "ApplyScalarConstraintTableProcess",
            "Parameters": {"model_part_name": f"PorousDomain.{part}",
                           "variable_name": "NORMAL_CONTACT_STRESS", "is_fixed": False,
                           "value": float(sn), "table": 0}}


def _add_edge(mesh: Mesh, name: str, node_set: str, reverse: bool = False,
              condition: str = "UPwFaceLoadCondition2D2N") -> None:
    """Load conditions (``condition``: UPwFaceLoadCondition2D2N for LINE_LOAD,
    UPwNormalFaceLoadCondition2D2N for NORMAL_CONTACT_STRESS) on the segments of a straight
    node set, stored on the mesh as ``mesh.conditions[name]``; the segments run
    counter-clockwise around the domain as the element faces do (``reverse`` for the top and
    left edges). Both loads are nodal variables: two edges that share a node must carry
    different variables, or the corner node mixes their loads."""
    ids = mesh.node_sets[node_set]
    pts = mesh.nodes[ids - 1]
    axis = 1 if np.ptp(pts[:, 1]) > np.ptp(pts[:, 0]) else 0
    order = ids[np.argsort(pts[:, axis])]
    if reverse:
        order = order[::-1]
    segs = np.column_stack([order[:-1], order[1:]])
    mesh.conditions[name] = segs
    mesh.condition_names[name] = condition
    mesh.node_sets[name] = order


def footing(material, folder: str | os.PathLike, interface: str = "umat", b: float = 1.0,
            width: float = 6.0, depth: float = 4.0, q0: float = 20e3,
            density: float = 1800.0, k0: float = 0.98, settlement: float = 0.12,
            steps: int = 40, xs: Sequence[float] | None = None,
            ys: Sequence[float] | None = None, k0_young: float = 50e6) -> dict:
    """Problems 3 and 4: a rigid, rough strip footing of half-width ``b`` (B = 2b) on a drained
    layer of ``material`` (half model, symmetry at x = 0; rollers on the far side, fixed base).

    Stage 1 (K0 procedure): Kratos' linear elastic law under gravity (``density``) and the
    surcharge ``q0`` on the whole surface, then Kratos' ``ApplyK0ProcedureProcess`` sets
    sigma_xx = sigma_zz = k0 sigma_yy. Stage 2: the material (UMAT or UDSM law) takes over;
    its first call builds the contact state from the stage-1 stress, point by point; the
    surcharge stays on x > b and the footing nodes (x <= b, top) are pushed down to
    ``settlement`` with u_x = 0 (rough), in ``steps`` steps. The load is the vertical reaction
    of the footing nodes.

    The default mesh is 9 x 7 quadrilaterals (63 elements, 252 integration points), graded
    towards the footing edge. Returns the case description (``b``, ``q0``, ``gamma``...).
    """
    if not material.two_dimensional:
        raise ValueError("footing is a plane-strain case: use an HModel")
    xs = np.asarray(xs if xs is not None else
                    [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.75, 2.5, 4.0, 6.0], float)*width/6.0
    ys = np.asarray(ys if ys is not None else
                    [-4.0, -3.0, -2.0, -1.4, -0.9, -0.5, -0.2, 0.0], float)*depth/4.0
    if not np.any(np.isclose(xs, b)):
        raise ValueError("the grid lines xs must include the footing edge x = b")
    mesh = rectangle(width, depth, 0, 0, xs=xs, ys=ys)
    top = mesh.node_sets["top"]
    xt = mesh.nodes[top - 1, 0]
    mesh.node_sets["footing"] = top[xt <= b + 1e-9]
    mesh.node_sets["surface_out"] = top[xt >= b - 1e-9]
    _add_edge(mesh, "surface_all", "top", reverse=True)
    _add_edge(mesh, "surface_load", "surface_out", reverse=True)
    g = 9.81
    gamma = density*g
    t2 = 1.0
    tables = {1: ("DISPLACEMENT_Y", _table([[0.0, 0.0], [t2, -settlement]]))}
    set_tables = {"footing": [1]}
    parts = ["left", "right", "bottom", "all_nodes", "footing", "surface_all", "surface_load"]
    base = [_constraint("left", [0, 0, 0], [True, False, False]),
            _constraint("right", [0, 0, 0], [True, False, False]),
            _constraint("bottom", [0, 0, 0], [True, True, False]),
            _water_fixed("all_nodes")]
    k0proc = {"python_module": "apply_k0_procedure_process",
              "kratos_module": "KratosMultiphysics.GeoMechanicsApplication",
              "process_name": "ApplyK0ProcedureProcess",
              "Parameters": {"model_part_name": "PorousDomain.Soil",
                             "variable_name": "CAUCHY_STRESS_TENSOR"}}
    st1 = stage("K0", "mesh", "", -1.0, 0.0, 1.0, base,
                [_gravity("Soil", g), _line_load("surface_all", -q0)], ["Soil"], parts,
                [k0proc], max_iterations=15, min_iterations=1, strategy="linear",
                reset_displacements=True)
    st2 = stage("footing", "mesh", "", 0.0, t2, t2/steps,
                base + [_constraint("footing", [0, 0, 0], [True, True, False], (0, 1, 0))],
                [_gravity("Soil", g), _line_load("surface_load", -q0)], ["Soil"], parts,
                first=False, max_iterations=30, min_iterations=1, number_cycles=10,
                tolerance=1e-6, reset_displacements=True)
    m1 = [elastic_entry(k0_young, 0.3, "PorousDomain.Soil", 1, density, k0)]
    m2 = [material_entry(material, interface, "PorousDomain.Soil", 1, density, k0)]
    case = {"b": b, "B": 2*b, "q0": q0, "gamma": gamma, "k0": k0, "settlement": settlement,
            "steps": steps, "width": width, "depth": depth, "interface": interface,
            "props": [float(x) for x in material.props],
            "elements": len(mesh.elements), "points": 4*len(mesh.elements)}
    write_case(folder, mesh, [st1, st2], [m1, m2], tables, set_tables,
               record={"statev_head": len(material.layout.header), "footing": case})
    return case


def footing_curve(result: KratosResult, case: dict) -> tuple[np.ndarray, np.ndarray]:
    """(settlement, mean footing pressure) of the loading stage, from the vertical reactions
    of the footing nodes (half model: pressure = reaction / b)."""
    nodes = result.nodes
    foot = np.where((np.abs(nodes[:, 1]) < 1e-9) & (nodes[:, 0] <= case["b"] + 1e-9))[0]
    m = result.stage == 2
    load = result.reaction[m][:, foot, 1].sum(axis=1)
    s = -result.displacement[m][:, foot[0], 1]
    return np.r_[0.0, s], np.r_[case["q0"], -load/case["b"]]


def mobilised_friction(stress: np.ndarray) -> np.ndarray:
    """Mobilised friction angle (deg) of in-plane stresses (tension positive; xx, yy, zz, xy):
    arcsin((sigma1 - sigma3)/(sigma1 + sigma3)) with the in-plane principal compressions."""
    s = -np.asarray(stress, float)
    c = 0.5*(s[..., 0] + s[..., 1])
    r = np.sqrt((0.5*(s[..., 0] - s[..., 1]))**2 + s[..., 3]**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(c > 0, r/c, np.nan)
    return np.degrees(np.arcsin(np.clip(ratio, 0.0, 1.0)))


def bearing_capacity(phi_deg: float, gamma: float, width: float, q0: float) -> dict:
    """Classical bearing capacity of a rough strip footing on the surface of a cohesionless
    layer under a surcharge q0: q_ult = q0 N_q + 0.5 gamma B N_gamma, with Prandtl-Reissner's
    N_q = exp(pi tan phi) tan^2(45 + phi/2) and N_gamma = 2 (N_q + 1) tan phi (Vesic) and
    1.5 (N_q - 1) tan phi (Brinch Hansen)."""
    t = math.tan(math.radians(phi_deg))
    nq = math.exp(math.pi*t)*math.tan(math.radians(45.0 + 0.5*phi_deg))**2
    ng_vesic = 2.0*(nq + 1.0)*t
    ng_hansen = 1.5*(nq - 1.0)*t
    return {"phi": phi_deg, "Nq": nq, "Ngamma_vesic": ng_vesic, "Ngamma_hansen": ng_hansen,
            "q_vesic": q0*nq + 0.5*gamma*width*ng_vesic,
            "q_hansen": q0*nq + 0.5*gamma*width*ng_hansen}


# ------------------------------------------------------------------------ the footing run --
def peak_friction_angle(material, p0: float, axial_strain: float = 0.06,
                        steps: int = 600) -> float:
    """The model's own peak friction angle (deg) in a drained biaxial test at p0:
    max over the path of arcsin((sigma1 - sigma2)/(sigma1 + sigma2)) (in-plane stresses)."""
    from .. import lab
    r = lab.drained_biaxial(material, p0=p0, axial_strain=axial_strain, steps=steps)
    s1, s2 = r.data["sigma1"], r.data["sigma2"]
    return float(np.degrees(np.arcsin(np.max((s1 - s2)/(s1 + s2)))))


def _timer_library(folder: Path) -> str:
    """Compile the timing shim (kratos_umat_timer.c) into folder; needs a C compiler."""
    import shutil
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise KratosError("profile=True needs a C compiler (gcc) for the timing shim")
    src = Path(__file__).with_name("kratos_umat_timer.c")
    out = folder / "libumat_timer.so"
    subprocess.run([cc, "-O2", "-shared", "-fPIC", str(src), "-o", str(out), "-ldl"],
                   check=True, capture_output=True, text=True)
    return str(out.resolve())


def run_footing(output: str | os.PathLike, material=None, interface: str = "umat",
                steps: int = 40, settlement: float = 0.12, profile: bool = False,
                plot: bool = True, decks: str | os.PathLike | None = None,
                **options) -> dict:
    """Problem 3 (or 4 with ``interface="udsm"``): the strip footing of :func:`footing`, run,
    with the load-settlement curve (``footing_curve.csv``), the figure (``footing.png``:
    the curve and the deformed mesh with the mobilised-friction field), the limit load
    beside the classical bearing capacity with the model's own peak friction angle, and
    (``profile=True``) the share of the run time spent in the UMAT. Returns those figures.
    With ``decks`` (a folder written by :func:`write_footing_decks`, e.g. examples/kratos/
    footing_umat) those decks are run, in a copy under ``output``."""
    from ..materials import HModel
    out = Path(output)
    if decks is not None:
        interface = json.loads((Path(decks) / "case.json").read_text()
                               )["record"]["footing"]["interface"]
    case_dir = out / f"footing_{interface}"
    if decks is not None:
        # a deck folder as written by write_footing_decks (examples/kratos/footing_*): copied,
        # and a library path starting with ./ resolved by a link in the copy
        import shutil
        shutil.copytree(decks, case_dir, dirs_exist_ok=True)
        case = json.loads((case_dir / "case.json").read_text())["record"]["footing"]
        if material is None:
            material = HModel.from_props(case["props"])
        mats = json.loads((case_dir / "MaterialParameters_stage2.json").read_text())
        lib = mats["properties"][0]["Material"]["Variables"]["UDSM_NAME"]
        if lib.startswith("./"):
            link = case_dir / lib[2:]
            if link.is_symlink() or link.exists():
                link.unlink()
            link.symlink_to(umat_library() if interface == "umat" else udsm_library())
    else:
        material = material or HModel.paper_table2()
        case = footing(material, case_dir, interface, steps=steps, settlement=settlement,
                       **options)
    env = None
    if profile:
        if interface != "umat":
            raise KratosError("profile=True times the UMAT route (interface='umat')")
        shim = _timer_library(case_dir)
        mats = json.loads((case_dir / "MaterialParameters_stage2.json").read_text())
        mats["properties"][0]["Material"]["Variables"]["UDSM_NAME"] = shim
        (case_dir / "MaterialParameters_stage2.json").write_text(json.dumps(mats, indent=2))
        env = {"HMICRO_TIMED_LIBRARY": umat_library(),
               "HMICRO_TIMER_OUT": str((case_dir / "umat_time.txt").resolve())}
    res = run(case_dir, env=env)
    s, q = footing_curve(res, case)
    np.savetxt(out / f"footing_curve_{interface}.csv", np.column_stack([s, s/case["B"], q]),
               delimiter=",", header="settlement_m,settlement_over_B,pressure_Pa",
               comments="# ")
    ipk = int(np.nanargmax(q))
    # the friction angle at the initial mean stress a half-width below the footing
    p_ref = case["q0"] + case["gamma"]*case["b"]
    phi = peak_friction_angle(material, p_ref)
    classical = bearing_capacity(phi, case["gamma"], case["B"], case["q0"])
    summary = {
        "interface": interface, "elements": case["elements"], "points": case["points"],
        "b": case["b"], "B": case["B"], "q0": case["q0"], "gamma": case["gamma"], "k0": case["k0"],
        "steps": int(np.sum(res.stage == 2)),
        "iterations": int(res.iterations[res.stage == 2].sum()),
        "q_peak": float(q[ipk]), "s_peak": float(s[ipk]), "q_end": float(q[-1]),
        "s_end": float(s[-1]), "p_ref": p_ref, "phi_peak": phi,
        "phi_peak_at_q0": peak_friction_angle(material, case["q0"]),
        "phi_peak_at_200kPa": peak_friction_angle(material, 200e3),
        "classical": classical, "wall": res.wall,
        "stage_seconds": [float(x) for x in res.stage_seconds],
        "curve": {"settlement": s.tolist(), "pressure": q.tolist()},
    }
    if profile:
        calls, secs = (case_dir / "umat_time.txt").read_text().split()[1::2]
        summary.update(umat_calls=int(calls), umat_seconds=float(secs),
                       umat_share_of_stages=float(secs)/float(np.sum(res.stage_seconds)),
                       umat_share_of_run=float(secs)/res.wall)
    (out / f"footing_{interface}.json").write_text(json.dumps(summary, indent=2))
    if plot:
        plot_footing(res, case, summary, out / f"footing_{interface}.png")
    return summary


def plot_footing(result: KratosResult, case: dict, summary: dict,
                 path: str | os.PathLike, magnify: float | None = None) -> None:
    """The load-settlement curve (left) beside the classical bearing capacity, and the mesh
    deformed at the last step (displacements magnified) coloured by the mobilised friction
    angle, element average of the integration points (right)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    s, q = np.asarray(summary["curve"]["settlement"]), np.asarray(summary["curve"]["pressure"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12.5, 4.8),
                                 gridspec_kw={"width_ratios": [1.0, 1.45]})
    ax.plot(s/case["B"]*100.0, q/1e3, "o-", ms=3,
            label=f"Kratos + hmicro ({summary['interface'].upper()})")
    c = summary["classical"]
    ax.axhline(c["q_vesic"]/1e3, color="C3", ls="--",
               label=(r"$q_0 N_q + \frac{1}{2}\gamma B N_\gamma$ (Vesic), "
                      rf"$\varphi_{{peak}}$ = {c['phi']:.1f} deg"))
    ax.axhline(c["q_hansen"]/1e3, color="C2", ls=":",
               label=r"the same with Brinch Hansen's $N_\gamma$")
    ax.set_xlabel("settlement / B (%)")
    ax.set_ylabel("mean footing pressure (kPa)")
    ax.set_title("Strip footing, H-model (Table 2): load-settlement")
    ax.set_ylim(0, 1.15*max(np.nanmax(q), c["q_vesic"])/1e3)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)

    nodes = result.nodes[:, :2]
    u = result.displacement[-1][:, :2]
    if magnify is None:
        magnify = 0.08*case["width"]/max(np.abs(u).max(), 1e-12)
    xy = nodes + magnify*u
    with np.errstate(invalid="ignore"):
        phi_gp = mobilised_friction(result.stress[-1])
    # an element whose points all carry no compression (open contacts) is grey
    phi = np.array([np.nanmean(r) if np.any(np.isfinite(r)) else np.nan for r in phi_gp])
    polys = [xy[np.asarray(e) - 1] for e in result.elements]
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.8")
    pc = PolyCollection(polys, array=np.ma.masked_invalid(phi), cmap=cmap, edgecolors="k",
                        linewidths=0.3)
    bx.add_collection(pc)
    bx.plot(nodes[:, 0][nodes[:, 1] > -1e-9], nodes[:, 1][nodes[:, 1] > -1e-9], "k:", lw=0.6)
    bx.set_xlim(nodes[:, 0].min() - 0.1, nodes[:, 0].max() + 0.1)
    bx.set_ylim(nodes[:, 1].min() - 0.1, 0.6)
    bx.set_aspect("equal")
    yf = -magnify*s[-1]
    bx.plot([0, case["b"]], [yf + 0.06, yf + 0.06], color="C1", lw=5, solid_capstyle="butt")
    bx.text(0.5*case["b"], yf + 0.16, "footing (half)", ha="center", fontsize=8)
    bx.set_xlabel("x (m), symmetry axis at x = 0")
    bx.set_ylabel("y (m)")
    bx.set_title(f"deformed mesh (x{magnify:.0f}) at s/B = {100*s[-1]/case['B']:.1f} %")
    cb = fig.colorbar(pc, ax=bx, shrink=0.85)
    cb.set_label("mobilised friction angle (deg)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# ----------------------------------------------------------------------- command line --
def write_footing_decks(folder: str | os.PathLike, interface: str = "umat",
                        library: str = "./libhmicro_kratos.so", **options) -> dict:
    """The footing's Kratos input (mesh.mdpa, MaterialParameters_stage1/2.json,
    ProjectParameters_stage1/2.json, case.json) with ``UDSM_NAME`` = ``library`` as given
    (a path starting with ./ is resolved by dlopen against the working folder): portable
    decks, as in examples/kratos/. Returns the case description of :func:`footing`."""
    from ..materials import HModel
    case = footing(options.pop("material", None) or HModel.paper_table2(), folder, interface,
                   **options)
    path = Path(folder) / "MaterialParameters_stage2.json"
    mats = json.loads(path.read_text())
    mats["properties"][0]["Material"]["Variables"]["UDSM_NAME"] = library
    path.write_text(json.dumps(mats, indent=2))
    return case


def _cli(args) -> int:
    """``hmicro kratos {footing,single,biaxial,decks}``."""
    out = Path(args.output)
    if args.steps is not None and not 1 <= args.steps <= 10000:
        print(f"hmicro kratos: --steps {args.steps} is out of range: give 1 to 10000",
              file=sys.stderr)
        return 2
    if not 0.0 < args.settlement <= 1.0:
        print(f"hmicro kratos: --settlement {args.settlement} m is out of range: give a "
              f"settlement in (0, 1] m (the footing is 2 m wide)", file=sys.stderr)
        return 2
    reason = available()
    if reason and args.action != "decks":
        print(f"hmicro kratos: {reason}", file=sys.stderr)
        return 1
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"hmicro kratos: cannot create the output folder {out}: {exc.strerror}",
              file=sys.stderr)
        return 2
    from ..materials import HModel
    mat = HModel.paper_table2()
    try:
        if args.action == "footing":
            s = run_footing(out, mat, args.interface, steps=args.steps or 40,
                            settlement=args.settlement, profile=args.profile)
            c = s["classical"]
            print(f"footing ({args.interface}): {s['elements']} elements, {s['steps']} steps, "
                  f"{s['wall']:.1f} s")
            print(f"limit load {s['q_peak']/1e3:.0f} kPa at s/B = {100*s['s_peak']/s['B']:.2f} %; "
                  f"classical with phi_peak = {s['phi_peak']:.1f} deg: "
                  f"{c['q_hansen']/1e3:.0f} kPa (Brinch Hansen N_gamma), "
                  f"{c['q_vesic']/1e3:.0f} kPa (Vesic N_gamma)")
            if args.profile:
                print(f"UMAT: {s['umat_calls']} calls, {s['umat_seconds']:.2f} s, "
                      f"{100*s['umat_share_of_stages']:.0f} % of the Kratos stages")
            print(out / f"footing_{args.interface}.png")
        elif args.action == "decks":
            lib = "./libhmicro_kratos.so" if args.interface == "umat" else "./libhmicro_umat.so"
            write_footing_decks(out, args.interface, lib, steps=args.steps or 40,
                                settlement=args.settlement)
            print(out)
        elif args.action == "single":
            single_element(mat, out, args.interface, steps=args.steps or 20)
            r = run(out)
            print(f"one element ({args.interface}): {len(r.time)} steps; final stress (Pa) "
                  + " ".join(f"{x:.6g}" for x in r.stress[-1, 0, 0]))
        elif args.action == "biaxial":
            case = biaxial(mat, out, mat.p0, args.interface, steps=args.steps or 60)
            r = run(out)
            top = np.where(np.abs(r.nodes[:, 1] - case["height"]) < 1e-9)[0]
            s_ax = -r.reaction[:, top, 1].sum(axis=1)/case["width"]
            e_ax = -r.displacement[:, top[0], 1]/case["height"]
            np.savetxt(out / "biaxial_curve.csv", np.column_stack([e_ax, s_ax]), delimiter=",",
                       header="axial_strain,axial_stress_Pa", comments="# ")
            print(f"biaxial ({args.interface}): peak axial stress {s_ax.max()/1e3:.1f} kPa "
                  f"at {100*e_ax[np.argmax(s_ax)]:.2f} %; {out / 'biaxial_curve.csv'}")
    except KratosError as exc:
        print(f"hmicro kratos {args.action}: {str(exc).splitlines()[0]} "
              f"(log: {out}/**/kratos.log)", file=sys.stderr)
        return 1
    return 0


def add_command(sub) -> None:
    """Register ``kratos`` on the argparse sub-parsers of the hmicro command line."""
    k = sub.add_parser("kratos", help="Kratos GeoMechanics with the hmicro UMAT or UDSM")
    k.add_argument("action", choices=["footing", "single", "biaxial", "decks"],
                   help="footing: the strip footing (CSV, PNG, limit load); single: one "
                        "element; biaxial: a drained biaxial specimen; decks: write the "
                        "footing's Kratos input")
    k.add_argument("--output", default="kratos", help="output folder (default: kratos)")
    k.add_argument("--interface", choices=list(_INTERFACES), default="umat",
                   help="Kratos' UMAT law (default) or its PLAXIS-format UDSM law")
    k.add_argument("--steps", type=int, default=None, help="loading steps")
    k.add_argument("--settlement", type=float, default=0.12,
                   help="footing settlement (m) at the end (default 0.12, 6 %% of B)")
    k.add_argument("--profile", action="store_true",
                   help="time the UMAT calls (footing, UMAT; needs gcc)")
    k.set_defaults(func=_cli)


if __name__ == "__main__":
    _child(sys.argv[1])
