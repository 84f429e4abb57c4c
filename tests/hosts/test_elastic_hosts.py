"""MODEL = 0, isotropic linear elasticity, through every host path the project tests, against
the closed-form answer.

The model is sigma = sigma_0 + D deps with D = lambda 1 (x) 1 + 2 G I (Voigt 11, 22, 33, 12,
13, 23, engineering shear: the shear rows are G), G = E/(2 (1 + nu)),
lambda = E nu/((1 + nu)(1 - 2 nu)); PROPS = MODEL, E, NU, P0 and NSTATV = 3 (INIT, MODEL,
NDIR = 0); on the first call from STRESS = 0 the initial stress is -P0 (tension positive).

1. The kernel's entries (f2py hm_update / hm_trial, the C entry hmicro_update through ctypes,
   the C program tests/c/test_capi.c (hmicro_update_batch, hmicro_umat), and the Fortran umat_
   through ctypes): uniaxial strain, pure shear, volumetric strain for NTENS 4 and 6, DDSDDE,
   the first call from P0, the state header, and refused calls.
2. The FE hosts (CalculiX, OOFEM, Kratos GeoMechanics through its UMAT law, the single-file
   Abaqus source), each on boundary value problems solved in closed form: a homogeneous strain
   prescribed at every node (stress -P0 + D eps from the UMAT's first call at zero stress,
   the reactions sigma . n A; with P0 = 0 in OOFEM, whose first STRESS is not exactly zero:
   see its test), and uniaxial stress in plane strain from an initial stress -p0 held by a
   lateral pressure (the axial stress grows by E/(1 - nu^2) eps, the lateral strain is
   -nu/(1 - nu) eps, the out-of-plane stress grows by nu times the axial one), with the
   decks of hmicro.fe (calculix.single_element_deck, oofem.single_element_deck,
   kratos.single_element, single_element_3d, biaxial), which take any material with
   ``props`` and ``nstatv``.

What isotropic elasticity cannot see: a host that permutes the shear components consistently
in and out (Kratos' xy, yz, xz; OOFEM's 23, 13, 12) gives the same answer, because D commutes
with every permutation of the shear slots; that order is tested with the anisotropic
microdirectional model in tests/test_kratos.py. D is symmetric, so a row/column-major
confusion of DDSDDE is invisible too. The state header is checked where the host returns
STATEV (CalculiX's SDV, OOFEM, Kratos' STATE_VARIABLE_i).

Tolerances. The kernel paths are one IEEE evaluation of the same formulas: an entry of
-P0 + D de is a sum of at most 7 rounded terms, so the kernel's value and the reference
below (another order, the moduli written another way) each lie within gamma_7 = 7u/(1 - 7u)
(u = eps/2, Higham's bound for a sum of products) of the exact sum, relative to the sum S of
the magnitudes of the terms, and the moduli round to within 5u: the two differ by less
than (2 x 7 + 5)u = 9.5 eps S; 16 eps S (ULPS = 16) is asserted, per call and accumulated
over the calls of a path. DDSDDE is asserted to 1 ulp of D. A convention error (tensor instead of engineering
shear, a sign, P0 missing or applied twice, a slot confused) is an O(1) relative error.
The FE runs solve linear problems with the exact tangent, so one Newton correction reaches
the answer to the linear solver's round-off (cond(K) eps, below 1e-12 for these meshes);
asserted 1e-9 relative to the stress scale where the host returns full-precision numbers
(OOFEM, Kratos), and the print precision of CalculiX's .dat (7 significant digits: 5e-7
relative per number, asserted 1e-6 relative per number plus 1e-9 of the stress scale)."""
from __future__ import annotations

import ctypes as C
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import hmicro
import test_abaqus_single_file as _abaqus_tests
import test_calculix as _ccx_tests
import test_capi as _capi_tests
import umat_ctypes
from hmicro import _kernel
from hmicro.kernel import api as _kernelapi
from hmicro.fe import calculix as CX
from hmicro.fe import kratos as KR
from hmicro.fe import oofem as OO

EPS = np.finfo(float).eps
ULPS = 16

# Fixtures of the host test files, reused (their skip or require logic comes with them).
ccx = _ccx_tests.ccx                    # ccx built with the kernel (cached), or skip/require
capi_exe = _capi_tests.capi_exe         # tests/c/test_capi.c compiled against the header
abaqus_driver = _abaqus_tests.driver    # the single-file Abaqus UMAT with its stand-ins

_oofem_reason = OO.available()
if _oofem_reason is not None and os.environ.get("HMICRO_REQUIRE_OOFEM") == "1":
    raise RuntimeError(f"HMICRO_REQUIRE_OOFEM=1 but {_oofem_reason}")
needs_oofem = pytest.mark.skipif(_oofem_reason is not None, reason=str(_oofem_reason))
_kratos_reason = KR.available()
if _kratos_reason is not None and os.environ.get("HMICRO_REQUIRE_KRATOS") == "1":
    raise RuntimeError(f"HMICRO_REQUIRE_KRATOS=1 but {_kratos_reason}")
needs_kratos = pytest.mark.skipif(_kratos_reason is not None, reason=str(_kratos_reason))
needs_cc = pytest.mark.skipif(_capi_tests.CC is None, reason="no C compiler (gcc) on PATH")
needs_fc = pytest.mark.skipif(_abaqus_tests.FC is None, reason="gfortran not on PATH")


# ------------------------------------------------------------------------ test data --
@dataclass(frozen=True)
class Elastic:
    """MODEL = 0 as the FE deck writers of hmicro.fe see a material (``props``, ``nstatv``,
    ``model``, ``two_dimensional``): test data, the PROPS put together by the names of the
    kernel's own table, NSTATV asked from the kernel."""

    e: float = 50e6           # Young's modulus (Pa)
    nu: float = 0.3           # Poisson's ratio
    p0: float = 100e3         # initial pressure used when the first call has STRESS = 0 (Pa)
    two_dimensional: bool = False   # which Kratos law (plane strain or 3D) the entry selects
    model: int = 0

    @property
    def props(self) -> np.ndarray:
        value = {"MODEL": 0.0, "E": self.e, "NU": self.nu, "P0": self.p0}
        return np.array([value[name] for name, _, _ in _kernelapi.prop_table(0)])

    @property
    def nstatv(self) -> int:
        return _kernelapi.nstatv_for(self.props)

    @property
    def layout(self):
        return hmicro.kernel.layout_of(self.props)

    # the closed forms
    @property
    def g(self) -> float:
        return self.e/(2.0*(1.0 + self.nu))

    @property
    def lam(self) -> float:
        return self.e*self.nu/((1.0 + self.nu)*(1.0 - 2.0*self.nu))

    @property
    def bulk(self) -> float:
        return self.e/(3.0*(1.0 - 2.0*self.nu))

    @property
    def oedometric(self) -> float:
        """Constrained modulus M = lambda + 2 G = E (1 - nu)/((1 + nu)(1 - 2 nu))."""
        return self.e*(1.0 - self.nu)/((1.0 + self.nu)*(1.0 - 2.0*self.nu))

    @property
    def plane_strain_modulus(self) -> float:
        """Axial stress per axial strain with one free lateral face, plane strain."""
        return self.e/(1.0 - self.nu**2)

    def stiffness(self, ntens: int = 6) -> np.ndarray:
        """D (Voigt, engineering shear), NTENS x NTENS, evaluated as the model's comment
        writes it (lambda + 2 G on the diagonal)."""
        d = np.zeros((6, 6))
        d[:3, :3] = self.lam
        d[[0, 1, 2], [0, 1, 2]] = self.lam + 2.0*self.g
        d[[3, 4, 5], [3, 4, 5]] = self.g
        return d[:ntens, :ntens]

    def initial(self, ntens: int) -> np.ndarray:
        """The stress of the first call from STRESS = 0: -P0 (tension positive)."""
        s = np.zeros(ntens)
        s[:3] = -self.p0
        return s


MAT = Elastic()


def test_the_package_material_writes_the_same_props():
    """hmicro.Elastic writes the PROPS this file assembles from the kernel's names."""
    m = hmicro.Elastic(E=MAT.e, nu=MAT.nu, p0=MAT.p0)
    assert np.array_equal(m.props, MAT.props) and m.nstatv == MAT.nstatv
    assert np.array_equal(m.stiffness(), MAT.stiffness())


def tolerance(stress0, dstran, mat: Elastic = MAT) -> np.ndarray:
    """ULPS ulps of the sum of the magnitudes of the terms of sigma_0 + D de, per component
    (and, for rows of steps, accumulated over the steps)."""
    dstran = np.atleast_2d(dstran)
    d = mat.stiffness(dstran.shape[1])
    terms = np.abs(dstran) @ np.abs(d).T
    return ULPS*EPS*(np.abs(stress0) + np.cumsum(terms, axis=0))


# the three loadings of the issue, in the UMAT's convention (tension positive, engineering shear)
def uniaxial_strain(ntens, axis=0, e=-1.2e-3):
    de = np.zeros(ntens)
    de[axis] = e
    return de


def pure_shear(ntens, slot=3, gamma=1.6e-3):
    de = np.zeros(ntens)
    de[slot] = gamma
    return de


def volumetric(ntens, e=-0.7e-3):
    de = np.zeros(ntens)
    de[:3] = e
    return de


def closed_form(kind: str, ntens: int, de: np.ndarray, mat: Elastic = MAT) -> np.ndarray:
    """The stress after one increment from STRESS = 0 written from the moduli, not from D."""
    s = mat.initial(ntens)
    if kind == "uniaxial":
        a = int(np.flatnonzero(de)[0])
        s[:3] += mat.lam*de[a]
        s[a] += 2.0*mat.g*de[a]                       # M = lambda + 2 G along the axis
    elif kind == "shear":
        k = int(np.flatnonzero(de)[0])
        s[k] = mat.g*de[k]                            # engineering shear: tau = G gamma
    elif kind == "volumetric":
        s[:3] += mat.bulk*de[:3].sum()                # p changes by K eps_v
    return s


# ------------------------------------------------------------- the kernel's entries --
def _p(a):
    return a.ctypes.data_as(C.POINTER(C.c_double))


@dataclass
class Call:
    stress: np.ndarray
    statev: np.ndarray
    ddsdde: np.ndarray
    status: int | None      # kernel status (None for umat_, which has PNEWDT instead)
    info: np.ndarray | None
    pnewdt: float | None


def call(path: str, stress, statev, dstran, props, ndi=3, nshr=None) -> Call:
    """One call of the kernel through `path` on copies of the arrays."""
    stress = np.array(stress, dtype=float)
    statev = np.array(statev, dtype=float)
    dstran = np.array(dstran, dtype=float)
    props = np.array(props, dtype=float)
    ntens = len(stress)
    nshr = ntens - 3 if nshr is None else nshr
    if path == "f2py_update":
        dd, _, status, info = _kernel.hm_update(stress, statev, dstran, props, ndi, nshr)
        return Call(stress, statev, np.array(dd), int(status), np.array(info), None)
    if path == "f2py_trial":
        s_in, v_in = stress.copy(), statev.copy()
        assert (ndi, nshr) == (3, ntens - 3)   # hm_trial takes the layouts NTENS = 4 and 6
        info = np.zeros(4)
        s, v, dd, _, status = _kernel.hm_trial(stress, statev, dstran, props, info)
        # hm_trial works on copies: the caller's arrays are left as they are
        assert stress.tobytes() == s_in.tobytes() and statev.tobytes() == v_in.tobytes()
        return Call(np.array(s), np.array(v), np.array(dd), int(status), np.array(info), None)
    if path == "c_update":
        lib = umat_ctypes.lib()
        dd = np.zeros((ntens, ntens), order="F")
        nsub, status, info = C.c_int(0), C.c_int(-1), np.zeros(4)
        lib.hmicro_update(C.c_int(ntens), C.c_int(len(statev)), C.c_int(len(props)),
                          _p(stress), _p(statev), _p(dd), _p(dstran), _p(props),
                          C.byref(nsub), C.byref(status), _p(info))
        return Call(stress, statev, dd, int(status.value), info, None)
    if path == "umat_":
        s, v, dd, pnewdt, _ = umat_ctypes.call_umat(stress, statev, dstran, props, ndi, nshr)
        return Call(s, v, dd, None, None, pnewdt)
    raise ValueError(path)


def c_message(status: int, info, props) -> str:
    """hmicro_message (the C entry) for a status."""
    buf = C.create_string_buffer(481)
    props = np.ascontiguousarray(props, dtype=float)
    info = np.ascontiguousarray(info, dtype=float)
    umat_ctypes.lib().hmicro_message(C.c_int(status), _p(info), _p(props),
                                     C.c_int(len(props)), buf, C.c_int(len(buf)))
    return buf.value.decode()


PATHS = ["f2py_update", "f2py_trial", "c_update", "umat_"]
LOADINGS = [("uniaxial", lambda n: uniaxial_strain(n, 0)),
            ("uniaxial", lambda n: uniaxial_strain(n, 1)),
            ("uniaxial", lambda n: uniaxial_strain(n, 2)),
            ("shear", lambda n: pure_shear(n, 3)),
            ("volumetric", volumetric)]
LOADINGS_6 = [("shear", lambda n: pure_shear(n, 4)), ("shear", lambda n: pure_shear(n, 5))]


def _loadings(ntens):
    return LOADINGS + (LOADINGS_6 if ntens == 6 else [])


@pytest.mark.parametrize("ntens", [4, 6])
@pytest.mark.parametrize("path", PATHS)
def test_first_call_from_p0_is_the_closed_form(path, ntens):
    """First call from STRESS = 0 and STATEV = 0 with an increment of uniaxial strain (along
    11, 22, 33), pure shear (gamma 12; and 13, 23 with NTENS = 6) or volumetric strain:
    STRESS = -P0 + the closed form (lambda eps_v + 2 G eps along the axis; G gamma; K eps_v),
    to ULPS ulps; DDSDDE is D (1 ulp), the state header (INIT, MODEL, NDIR) = (1, 0, 0)
    and, for umat_, PNEWDT is left at 1."""
    for kind, make in _loadings(ntens):
        de = make(ntens)
        r = call(path, np.zeros(ntens), np.zeros(MAT.nstatv), de, MAT.props)
        assert r.status in (0, None) and r.pnewdt in (1.0, None)
        ref = closed_form(kind, ntens, de)
        tol = tolerance(MAT.initial(ntens), de)[0]
        assert np.all(np.abs(r.stress - ref) <= tol), (kind, de, r.stress - ref, tol)
        d = MAT.stiffness(ntens)
        assert np.all(np.abs(r.ddsdde - d) <= np.spacing(np.abs(d))), r.ddsdde - d
        np.testing.assert_array_equal(r.statev, [1.0, 0.0, 0.0])


@pytest.mark.parametrize("ntens", [4, 6])
def test_tangent_is_the_isotropic_compliance_inverted(ntens):
    """DDSDDE, inverted, is the isotropic compliance written with E and nu only:
    1/E on the normal diagonal, -nu/E off it, 2 (1 + nu)/E = 1/G on the shear diagonal
    (engineering shear), zero elsewhere; to 1e-13 of 1/E (LU inversion error
    n cond(D) eps = 6 x 3.25 x 2.2e-16 = 4e-15 relative, cond(D) = 3K/2G for nu = 0.3)."""
    r = call("f2py_update", np.zeros(ntens), np.zeros(3), np.zeros(ntens), MAT.props)
    s = np.zeros((6, 6))
    s[:3, :3] = -MAT.nu/MAT.e
    s[[0, 1, 2], [0, 1, 2]] = 1.0/MAT.e
    s[[3, 4, 5], [3, 4, 5]] = 2.0*(1.0 + MAT.nu)/MAT.e
    np.testing.assert_allclose(np.linalg.inv(r.ddsdde), s[:ntens, :ntens], rtol=0,
                               atol=1e-13/MAT.e)


@pytest.mark.parametrize("ntens", [4, 6])
@pytest.mark.parametrize("path", PATHS)
def test_later_calls_add_d_deps_and_ignore_p0(path, ntens):
    """Three calls (uniaxial strain, then shear, then a general increment): each adds D de to
    the stress it is given, P0 is applied on the first call only; and a first call from a
    non-zero STRESS starts from that stress, not from P0."""
    rng = np.random.default_rng(7)
    steps = [uniaxial_strain(ntens, 1), pure_shear(ntens, ntens - 1),
             rng.uniform(-1e-3, 1e-3, ntens)]
    d = MAT.stiffness(ntens)
    stress, statev = np.zeros(ntens), np.zeros(3)
    for k, de in enumerate(steps):
        r = call(path, stress, statev, de, MAT.props)
        ref = MAT.initial(ntens) + d @ np.sum(steps[:k + 1], axis=0)
        tol = tolerance(MAT.initial(ntens), np.array(steps[:k + 1]))[-1]
        assert np.all(np.abs(r.stress - ref) <= tol), (k, r.stress - ref, tol)
        stress, statev = r.stress, r.statev
    s0 = np.array([-30e3, -50e3, -70e3, 5e3, -4e3, 2e3])[:ntens]   # a given initial stress
    r = call(path, s0, np.zeros(3), steps[2], MAT.props)
    ref = s0 + d @ steps[2]
    assert np.all(np.abs(r.stress - ref) <= tolerance(s0, steps[2])[0])


def _bad(**kw):
    """PROPS (from the kernel's names) with some entries replaced."""
    p = Elastic(**{k: v for k, v in kw.items() if k in ("e", "nu", "p0")})
    return p.props


# (what is wrong, PROPS, NSTATV, strain increment, status, error class, text in the message)
REFUSALS = [
    ("NU = 0.5", lambda: _bad(nu=0.5), 3, None, 22, hmicro.ConfigurationError,
     ["PROPS(3) = NU = 0.5", "must be in (-1, 0.5)"]),
    ("NU = -1", lambda: _bad(nu=-1.0), 3, None, 22, hmicro.ConfigurationError,
     ["PROPS(3) = NU = -1", "must be in (-1, 0.5)"]),
    ("E = 0", lambda: _bad(e=0.0), 3, None, 22, hmicro.ConfigurationError,
     ["PROPS(2) = E = 0", "> 0"]),
    ("P0 < 0", lambda: _bad(p0=-1.0), 3, None, 22, hmicro.ConfigurationError,
     ["PROPS(4) = P0 = -1", ">= 0"]),
    ("NPROPS = 3", lambda: MAT.props[:3], 3, None, 20, hmicro.ConfigurationError,
     ["NPROPS = 3", "reads 4 (MODEL, E, NU, P0)"]),
    ("NSTATV = 2", lambda: MAT.props, 2, None, 23, hmicro.ConfigurationError,
     ["NSTATV = 2, the model needs 3"]),
    ("NaN strain", lambda: MAT.props, 3, np.nan, 10, hmicro.IncrementError,
     ["NaN or Inf", "stress and state unchanged"]),
    ("increment > DE_MAX", lambda: MAT.props, 3, -1.5, 11, hmicro.IncrementError,
     ["principal magnitude 1.5 exceeds DE_MAX = 1"]),
]


@pytest.mark.parametrize("start", ["first call", "loaded"])
@pytest.mark.parametrize("ntens", [4, 6])
@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("case", REFUSALS, ids=[c[0] for c in REFUSALS])
def test_refused_call_leaves_stress_and_state_bit_identical(case, path, ntens, start,
                                                             capfd):
    """A refused call (NU = 0.5 or -1, E = 0, P0 < 0, three PROPS, NSTATV = 2, a NaN strain,
    an increment above DE_MAX = 1) leaves STRESS and STATEV bit-identical, both on a first
    call (zero state: no header written, no P0 applied) and on a loaded state; DDSDDE is the
    identity; the status and its message (hmicro._kernelapi.message, hmicro_message, and
    umat_'s line on stderr for a fatal one) name the parameter and the range that works;
    hmicro._kernelapi.check raises the matching error class; umat_ asks for PNEWDT 1e-6
    (fatal) or a cutback in (0, 1) (recoverable)."""
    _, make_props, nstatv, bad_strain, status, cls, texts = case
    props = make_props()
    de = uniaxial_strain(ntens, 0, -1e-3)
    if bad_strain is not None:
        de[1] = bad_strain
    if start == "loaded":
        good = call("f2py_update", np.zeros(ntens), np.zeros(3), pure_shear(ntens), MAT.props)
        stress, statev = good.stress, good.statev[:nstatv]
    else:
        stress, statev = np.zeros(ntens), np.zeros(nstatv)
    r = call(path, stress, statev, de, props)
    assert r.stress.tobytes() == stress.tobytes()
    assert r.statev.tobytes() == statev.tobytes()
    np.testing.assert_array_equal(r.ddsdde, np.eye(ntens))
    if path == "umat_":
        err = capfd.readouterr().err
        if status >= 20:
            assert r.pnewdt == 1e-6
            line = next(ln for ln in err.splitlines() if "hmicro UMAT error" in ln)
            assert all(t in line for t in texts), line
        else:
            assert 0.0 < r.pnewdt < 1.0 and "hmicro UMAT error" not in err
        return
    assert r.status == status
    msg = _kernelapi.message(r.status, r.info, props)
    assert all(t in msg for t in texts), msg
    if path == "c_update":
        assert c_message(r.status, r.info, props) == msg
    with pytest.raises(cls) as exc:
        _kernelapi.check(r.status, r.info, props)
    assert str(exc.value) == msg


def test_plane_stress_layout_refused():
    """NTENS = 3 (plane stress: NDI 2, NSHR 1) is refused with the NTENS status, STRESS and
    STATEV unchanged: the model serves NTENS 4 (plane strain, axisymmetric) and 6."""
    stress, statev = np.array([-1e3, -2e3, 5e2]), np.zeros(3)
    r = call("f2py_update", stress, statev, [1e-4, 0.0, 0.0], MAT.props, ndi=2, nshr=1)
    assert r.status == 24
    assert r.stress.tobytes() == stress.tobytes() and r.statev.tobytes() == statev.tobytes()
    assert "NTENS = 3" in _kernelapi.message(r.status, r.info, MAT.props)


@needs_cc
@pytest.mark.parametrize("ntens", [4, 6])
def test_c_program_batch_and_umat(capi_exe, ntens):
    """tests/c/test_capi.c (compiled against include/hmicro.h with -Wall -Werror) drives
    hmicro_update_batch on three points (uniaxial strain, pure shear in the last slot,
    volumetric strain, 5 equal increments each, from STRESS = 0) and hmicro_umat on point 0:
    after step k the stress is -P0 + D (k de), to ULPS ulps accumulated over the steps;
    hmicro_nstatv gives 3, and NSTATV = 2 is the NSTATV status with its message."""
    nsteps = 5
    de = np.array([uniaxial_strain(ntens, 1, -4e-4), pure_shear(ntens, ntens - 1, 5e-4),
                   volumetric(ntens, -3e-4)])
    dstran = np.broadcast_to(de, (nsteps, 3, ntens)).copy()
    rows, tail = _capi_tests.run_c(capi_exe, MAT, np.zeros((3, ntens)), dstran, MAT.nstatv)
    batch = rows[:, :3*ntens].reshape(nsteps, 3, ntens)
    d = MAT.stiffness(ntens)
    k = np.arange(1, nsteps + 1)[:, None]
    for p in range(3):
        ref = MAT.initial(ntens) + (k*de[p]) @ d.T
        tol = tolerance(MAT.initial(ntens), dstran[:, p])
        assert np.all(np.abs(batch[:, p] - ref) <= tol), batch[:, p] - ref
        if p == 0:
            assert np.all(np.abs(rows[:, 3*ntens:] - ref) <= tol)
    assert tail[0].split() == ["nstatv_needed", "3", "0"]
    assert tail[1].startswith("too_few 23 NSTATV 0:")
    assert "NSTATV = 2, the model needs 3" in tail[1]


# ----------------------------------------------------------------- the Abaqus source --
@needs_fc
@pytest.mark.parametrize("ntens", [4, 6])
def test_abaqus_single_file(abaqus_driver, ntens):
    """The single-file Abaqus UMAT with the stand-ins, 6 increments of a general strain
    increment (every component non-zero) from STRESS = 0: after step k the stress is
    -P0 + D (k de) (printed with 17 digits; asserted to ULPS ulps accumulated over the
    steps) and PNEWDT stays 1."""
    de = np.array([-4e-4, 2e-4, 1e-4, 6e-4, -3e-4, 5e-4])[:ntens]
    dstran = np.tile(de, (6, 1))
    res = _abaqus_tests.run(abaqus_driver, MAT.props, ntens, MAT.nstatv, np.zeros(ntens),
                            dstran)
    assert res.returncode == 0, res.stdout + res.stderr
    out = np.loadtxt(res.stdout.splitlines())
    ref = MAT.initial(ntens) + np.cumsum(dstran, axis=0) @ MAT.stiffness(ntens).T
    tol = tolerance(MAT.initial(ntens), dstran)
    assert np.all(np.abs(out[:, :ntens] - ref) <= tol), out[:, :ntens] - ref
    assert np.all(out[:, ntens] == 1.0)


@needs_fc
@pytest.mark.parametrize("what,props,nstatv,text", [
    ("NU = 0.5", _bad(nu=0.5), 3, "PROPS(3) = NU = 0.5 is out of range: must be in (-1, 0.5)"),
    ("NSTATV = 2", MAT.props, 2, "NSTATV = 2, the model needs 3"),
])
def test_abaqus_single_file_refusal_terminates_with_message(abaqus_driver, what, props,
                                                            nstatv, text):
    """A fatal refusal ends the analysis through STDB_ABQERR(-3) with the kernel's message,
    naming the parameter (NU and its range; NSTATV given and needed)."""
    res = _abaqus_tests.run(abaqus_driver, props, 4, nstatv, np.zeros(4),
                            np.array([[-1e-4, 0.0, 0.0, 0.0]]))
    assert res.returncode == 3, what
    assert "STDB_ABQERR -3: hmicro UMAT error (material HMICRO, element 1, point 1)" in res.stdout
    assert text in res.stdout


# ------------------------------------------------------------------------ CalculiX --
def homogeneous_strain_ccx_deck(mat: Elastic, strain, nincs: int = 2) -> str:
    """One C3D8 unit cube, every node moved by u = eps x (a homogeneous strain `strain`:
    11, 22, 33, 12, 13, 23, engineering shear) in `nincs` fixed increments, no initial stress
    (the UMAT's first call starts from P0). Prints S, E, SDV and the reaction on the top face
    (z = 1)."""
    e = np.asarray(strain, float)
    eps = np.array([[e[0], e[3]/2, e[4]/2], [e[3]/2, e[1], e[5]/2], [e[4]/2, e[5]/2, e[2]]])
    x = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    nodes = "\n".join(f"{i}, {a:g}, {b:g}, {c:g}" for i, (a, b, c) in enumerate(x, start=1))
    bc = "\n".join(f"{i}, {j + 1}, {j + 1}, {u[j]:.12g}" for i, u in enumerate(x @ eps.T, start=1)
                   for j in range(3))
    props = ", ".join(f"{v:.12g}" for v in mat.props)
    return f"""** hmicro test: MODEL = 0 under a homogeneous strain prescribed at every node
*HEADING
hmicro MODEL = 0 homogeneous strain
*NODE, NSET=NALL
{nodes}
*ELEMENT, TYPE=C3D8, ELSET=EALL
1, 1, 2, 3, 4, 5, 6, 7, 8
*NSET, NSET=TOP
5, 6, 7, 8
*MATERIAL, NAME={CX.MATERIAL_NAME}
*USER MATERIAL, CONSTANTS={len(mat.props)}
{props}
*DEPVAR
{mat.nstatv}
*SOLID SECTION, ELSET=EALL, MATERIAL={CX.MATERIAL_NAME}
*STEP
*STATIC, DIRECT
{1.0/nincs:.17g}, 1.
*BOUNDARY
{bc}
*EL PRINT, ELSET=EALL
S, E, SDV
*NODE PRINT, NSET=TOP, TOTALS=ONLY
RF
*END STEP
"""


STRAIN6 = np.array([-1.0e-3, 0.4e-3, -0.3e-3, 0.8e-3, -0.5e-3, 0.6e-3])


def _print_tol(ref, scale):
    """ccx's .dat precision: 7 significant digits per number (plus a floor at 1e-9 of the
    stress scale for the solver's round-off on numbers near zero)."""
    return 1e-6*np.abs(ref) + 1e-9*scale


def test_calculix_homogeneous_strain_from_p0(ccx, tmp_path):
    """ccx (C3D8, NTENS = 6) with every node prescribed by a homogeneous strain with all six
    components, in 2 increments, from no initial stress: at each increment and all 8 points
    the strain ccx prints is the prescribed one (tensor shear = gamma/2), the stress is
    -P0 + D (t eps) (the UMAT's first call applied P0 once), the reaction on the top face is
    (sigma_13, sigma_23, sigma_33) A, and SDV = (INIT, MODEL, NDIR) = (1, 0, 0)."""
    res, datf = CX.run(homogeneous_strain_ccx_deck(MAT, STRAIN6), ccx=ccx, workdir=tmp_path,
                       timeout=120)
    assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
    dat = CX.read_dat(datf)
    np.testing.assert_allclose(dat["time"], [0.5, 1.0])
    scale = MAT.p0
    for k, t in enumerate(dat["time"]):
        e = t*STRAIN6
        strain = dat["strain"][k].copy()
        strain[:, 3:] *= 2.0
        np.testing.assert_allclose(strain, np.broadcast_to(e, strain.shape), rtol=1e-6,
                                   atol=1e-12)
        ref = MAT.initial(6) + MAT.stiffness() @ e
        assert np.all(np.abs(dat["stress"][k] - ref) <= _print_tol(ref, scale))
        rf = ref[[4, 5, 2]]
        assert np.all(np.abs(dat["rf_total"][k] - rf) <= _print_tol(rf, scale))
        np.testing.assert_array_equal(dat["sdv"][k], np.broadcast_to([1.0, 0.0, 0.0], (8, 3)))


# uniaxial stress in plane strain from an initial stress: the decks of the host modules
P0_HOST = 150e3          # the hosts' initial stress -p0, held by the lateral pressure
MAT_HOST = Elastic(p0=40e3, two_dimensional=True)   # PROPS' P0 differs: it must not be used
AXIAL = 2e-3


def plane_strain_uniaxial(mat: Elastic, eps_axial, p0):
    """Closed form of the plane-strain element with the lateral stress held at -p0 and the
    axial strain `eps_axial` (direction 2, tension positive), from the isotropic -p0:
    stress (11, 22, 33, 12, 13, 23) and the lateral strain."""
    eps_axial = np.asarray(eps_axial, float)
    ds = mat.plane_strain_modulus*eps_axial           # E/(1 - nu^2) eps
    s = np.zeros(eps_axial.shape + (6,))
    s[..., :3] = -p0
    s[..., 1] += ds
    s[..., 2] += mat.nu*ds                             # eps_33 = 0: sigma_33 = nu (s11 + s22)
    lateral = -mat.nu/(1.0 - mat.nu)*eps_axial
    return s, lateral


def test_calculix_uniaxial_stress_plane_strain(ccx, tmp_path):
    """hmicro.fe.calculix.single_element_deck with MODEL = 0: one CPE4 (ccx expands it to
    C3D8, NTENS = 6), initial stress -p0 (*INITIAL CONDITIONS), lateral pressure p0 on the
    right face, top shortened to 0.2 % in 4 increments: the lateral stress stays -p0, the
    axial stress is -p0 + E/(1 - nu^2) eps, sigma_33 = -p0 + nu E/(1 - nu^2) eps, the
    lateral strain -nu/(1 - nu) eps, the top reaction sigma_22 times the face (1 x 1); P0 of
    PROPS (40 kPa) is not used since the first call has a non-zero STRESS; each increment
    converges in ccx's two iterations (the tangent is exact)."""
    res, datf = CX.run(CX.single_element_deck(MAT_HOST, P0_HOST, AXIAL, 4), ccx=ccx,
                       workdir=tmp_path, timeout=120)
    assert res.returncode == 0 and "Job finished" in res.stdout, res.stdout[-2000:]
    dat = CX.read_dat(datf)
    eps = -AXIAL*dat["time"]
    ref, lateral = plane_strain_uniaxial(MAT_HOST, eps, P0_HOST)
    s = dat["stress"]
    assert s.shape == (4, 8, 6)
    tol = _print_tol(ref, P0_HOST)[:, None, :]
    assert np.all(np.abs(s - ref[:, None, :]) <= tol), np.abs(s - ref[:, None, :]).max()
    np.testing.assert_allclose(dat["strain"][..., 1], eps[:, None].repeat(8, 1), rtol=1e-6)
    np.testing.assert_allclose(dat["strain"][..., 0], lateral[:, None].repeat(8, 1), rtol=1e-6)
    rf = dat["rf_total"][:, 1]
    assert np.all(np.abs(rf - ref[:, 1]) <= _print_tol(ref[:, 1], P0_HOST))
    np.testing.assert_array_equal(dat["sdv"], np.broadcast_to([1.0, 0.0, 0.0], (4, 8, 3)))
    # DDSDDE is the stiffness: every increment converges at ccx's second iteration (the
    # first applies the prescribed displacement, the second finds the residual at round-off)
    its = [int(m) for m in re.findall(r"^ iteration (\d+)\s*$", res.stdout, re.M)]
    assert its.count(1) == 4 and max(its) == 2, its


# --------------------------------------------------------------------------- OOFEM --
def homogeneous_strain_oofem_deck(mat: Elastic, strain3, nincs: int = 2,
                                  output: str = "job.out") -> str:
    """One quad1planestrain unit square (as hmicro.fe.oofem.single_element_deck writes it),
    every node moved by the homogeneous in-plane strain `strain3` (11, 22, gamma_12) in
    `nincs` equal steps, no initialstress (the UMAT's first call starts from P0)."""
    lib = Path(hmicro.library_path()).resolve()
    exx, eyy, gxy = strain3
    x = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    u = np.column_stack([exx*x[:, 0] + 0.5*gxy*x[:, 1], 0.5*gxy*x[:, 0] + eyy*x[:, 1]])/nincs
    props = " ".join(f"{v:.17g}" for v in mat.props)
    bcs = "\n".join(f"BoundaryCondition {i} loadTimeFunction 1 dofs 2 1 2 values 2 "
                    f"{a:.17g} {b:.17g} set {i + 1}" for i, (a, b) in enumerate(u, start=1))
    return f"""{output}
hmicro MODEL = 0 homogeneous strain (tests/test_elastic_hosts.py)
NonLinearStatic nsteps {nincs} deltaT 1.0 rtolv 1e-8 MaxIter 100 stiffMode 1 controlmode 1 nmodules 0
domain 2dPlaneStress
OutputManager
ndofman 4 nelem 1 ncrosssect 1 nmat 1 nbc 4 nic 0 nltf 1 nset 5
node 1 coords 3 0.0 0.0 0.0
node 2 coords 3 1.0 0.0 0.0
node 3 coords 3 1.0 1.0 0.0
node 4 coords 3 0.0 1.0 0.0
quad1planestrain 1 nodes 4 1 2 3 4
SimpleCS 1 thick 1.0 material 1 set 1
AbaqusUserMaterial 1 d 1.0 umat "{lib}" name "HMICRO" numstate {mat.nstatv} properties {len(mat.props)} {props}
{bcs}
PiecewiseLinFunction 1 t 2 0.0 {nincs - 1}.0 f(t) 2 1.0 {nincs}.0
Set 1 elements 1 1
Set 2 nodes 1 1
Set 3 nodes 1 2
Set 4 nodes 1 3
Set 5 nodes 1 4
"""


@needs_oofem
def test_oofem_homogeneous_strain(tmp_path):
    """OOFEM (quad1planestrain, NTENS = 6) with every node prescribed by eps_11, eps_22 and
    gamma_12, 2 steps, no initial stress and P0 = 0: at every Gauss point and step the
    strain is the prescribed one and the stress D (k/2 eps) (1e-9 of its scale):
    sigma_12 = G gamma_12, sigma_33 = lambda (eps_11 + eps_22), no 13, 23; STATEV = (1, 0, 0).
    [P0 = 0: OOFEM 2.6.0.dev1 hands the first call a STRESS that is not exactly zero (measured
    with a logging UMAT: the 12 and 13 slots hold subnormal numbers, 2.4e-322 and 1.5e-323,
    also with ``initialstress 6 0 0 0 0 0 0``), so the kernel starts from that STRESS as its
    contract says and P0 never acts; OOFEM's initial stress is ``initialstress``, tested
    below.]"""
    mat = Elastic(p0=0.0)
    e3 = np.array([-1.0e-3, 0.3e-3, 0.9e-3])
    _, d = OO.run(homogeneous_strain_oofem_deck(mat, e3), workdir=tmp_path, timeout=120)
    assert d["stress"].shape == (2, 4, 6)
    e = np.zeros((2, 6))
    e[:, [0, 1, 3]] = np.array([[0.5], [1.0]])*e3
    np.testing.assert_allclose(d["strain"], e[:, None, :].repeat(4, 1), rtol=0,
                               atol=1e-12*np.abs(e3).max())
    ref = (e @ mat.stiffness().T)[:, None, :].repeat(4, 1)
    np.testing.assert_allclose(d["stress"], ref, rtol=0, atol=1e-9*np.abs(ref).max())
    np.testing.assert_allclose(d["stress"][-1, :, 3], mat.g*0.9e-3, rtol=1e-12)
    np.testing.assert_array_equal(d["statev"], np.broadcast_to([1.0, 0.0, 0.0], (2, 4, 3)))


@needs_oofem
def test_oofem_uniaxial_stress_plane_strain(tmp_path):
    """hmicro.fe.oofem.single_element_deck with MODEL = 0: initialstress -p0 (which OOFEM
    keeps out of the internal forces, so the free right face holds it), axial shortening to
    0.2 % in 4 steps: at every Gauss point the closed form of the plane-strain element with
    one free face (axial stress -p0 + E/(1 - nu^2) eps, lateral -p0, sigma_33 -p0 +
    nu E/(1 - nu^2) eps, lateral strain -nu/(1 - nu) eps), to 1e-9 of p0 (strains 1e-9 of
    eps); P0 of PROPS is not used."""
    _, d = OO.run(OO.single_element_deck(MAT_HOST, P0_HOST, AXIAL, 4), workdir=tmp_path,
                  timeout=120)
    eps = -AXIAL*np.arange(1, 5)/4
    ref, lateral = plane_strain_uniaxial(MAT_HOST, eps, P0_HOST)
    np.testing.assert_allclose(d["stress"], ref[:, None, :].repeat(4, 1), rtol=0,
                               atol=1e-9*P0_HOST)
    np.testing.assert_allclose(d["strain"][..., 1], eps[:, None].repeat(4, 1), rtol=0,
                               atol=1e-9*AXIAL)
    np.testing.assert_allclose(d["strain"][..., 0], lateral[:, None].repeat(4, 1), rtol=0,
                               atol=1e-9*AXIAL)
    np.testing.assert_array_equal(d["statev"], np.broadcast_to([1.0, 0.0, 0.0], (4, 4, 3)))


# -------------------------------------------------------------------------- Kratos --
@needs_kratos
def test_kratos_umat_plane_strain_every_dof_prescribed(tmp_path):
    """hmicro.fe.kratos.single_element (SmallStrainUMAT2DPlaneStrainLaw, libhmicro_kratos)
    with MODEL = 0: oedometric compression to eps_yy = -0.2 % then simple shear to
    gamma_xy = 0.4 %, 4 + 4 steps, every DOF prescribed, from zero stress: the strains are
    the prescribed ones and at the four points the stress is -P0 + D eps (1e-9 of P0), with
    sigma_xy = G gamma_xy."""
    mat = Elastic(two_dimensional=True)
    case = KR.single_element(mat, tmp_path, "umat", oedometric=-2e-3, shear=4e-3, steps=4)
    r = KR.run(tmp_path)
    assert r.stress.shape == (8, 1, 4, 4)
    np.testing.assert_allclose(r.strain[:, 0], case["strain"][:, None, :].repeat(4, 1),
                               rtol=0, atol=1e-12)
    ref = MAT.initial(4) + case["strain"] @ MAT.stiffness(4).T
    np.testing.assert_allclose(r.stress[:, 0], ref[:, None, :].repeat(4, 1), rtol=0,
                               atol=1e-9*MAT.p0)
    np.testing.assert_allclose(r.stress[-1, 0, :, 3], MAT.g*4e-3, rtol=1e-12)
    np.testing.assert_array_equal(r.statev[:, 0], np.broadcast_to([1.0, 0.0, 0.0], (8, 4, 3)))


@needs_kratos
def test_kratos_umat_3d_every_dof_prescribed(tmp_path):
    """hmicro.fe.kratos.single_element_3d (SmallStrainUMAT3DLaw, NTENS = 6, Kratos' shear
    order xy, yz, xz) with MODEL = 0: a strain with all six components reached in 3 steps,
    then held for 2, every DOF prescribed, from zero stress: at the 8 points the stress is
    -P0 + D eps in Kratos' order (1e-9 of P0), unchanged while the strain is held.
    (Kratos' swap of 13 and 23 is invisible here: module docstring.)"""
    mat = Elastic(two_dimensional=False)
    case = KR.single_element_3d(mat, tmp_path, "umat",
                                path=((3, tuple(STRAIN6)), (2, tuple(STRAIN6))))
    r = KR.run(tmp_path)
    P = KR.KRATOS_TO_UMAT
    assert r.stress.shape == (5, 1, 8, 6)
    np.testing.assert_allclose(r.strain[:, 0], case["strain"][:, None, P].repeat(8, 1),
                               rtol=0, atol=1e-12)
    ref = (MAT.initial(6) + case["strain"] @ MAT.stiffness().T)[:, P]
    np.testing.assert_allclose(r.stress[:, 0], ref[:, None, :].repeat(8, 1), rtol=0,
                               atol=1e-9*MAT.p0)


@needs_kratos
def test_kratos_umat_uniaxial_stress_plane_strain(tmp_path):
    """hmicro.fe.kratos.biaxial with MODEL = 0: a 2 x 4 quarter specimen 0.05 x 0.1, initial
    stress -p0 (ApplyInitialUniformStressField), lateral pressure p0 on the right face, top
    shortened by 0.2 % in 4 steps: at every point the closed form of uniaxial stress in
    plane strain (1e-9 of p0); the top reaction is width sigma_22, the right face moves out
    by width nu/(1 - nu) |eps| (1e-9 relative); P0 of PROPS is not used; every step
    converges in one Newton iteration (the tangent is exact)."""
    case = KR.biaxial(MAT_HOST, tmp_path, P0_HOST, "umat", axial_strain=AXIAL, steps=4)
    r = KR.run(tmp_path)
    w, h = case["width"], case["height"]
    np.testing.assert_allclose(r.time, np.arange(1, 5)/4, rtol=1e-12)
    eps = -AXIAL*r.time
    ref, lateral = plane_strain_uniaxial(MAT_HOST, eps, P0_HOST)
    ne, ng = r.stress.shape[1:3]
    np.testing.assert_allclose(r.stress, ref[:, None, None, :4].repeat(ne, 1).repeat(ng, 2),
                               rtol=0, atol=1e-9*P0_HOST)
    top = np.where(np.abs(r.nodes[:, 1] - h) < 1e-9)[0]
    right = np.where(np.abs(r.nodes[:, 0] - w) < 1e-9)[0]
    np.testing.assert_allclose(r.reaction[:, top, 1].sum(axis=1), w*ref[:, 1], rtol=1e-9)
    np.testing.assert_allclose(r.displacement[:, right, 0],
                               (w*lateral)[:, None].repeat(len(right), 1), rtol=1e-9)
    np.testing.assert_allclose(r.displacement[:, top, 1],
                               (h*eps)[:, None].repeat(len(top), 1), rtol=1e-12)
    assert np.all(r.iterations == 1)      # DDSDDE is the stiffness: one Newton iteration
